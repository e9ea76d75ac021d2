//! Real polynomials with coefficients in **descending** powers of s (MATLAB/FLORIS order).

use crate::error::ModelError;
use faer::{Mat, c64};

/// Evaluates p(s) by Horner's rule.
pub fn eval(p: &[f64], s: c64) -> c64 {
    p.iter().fold(c64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Evaluates p(s) and p'(s) together.
pub fn eval_with_derivative(p: &[f64], s: c64) -> (c64, c64) {
    let mut v = c64::new(0.0, 0.0);
    let mut d = c64::new(0.0, 0.0);
    for &c in p {
        d = d * s + v;
        v = v * s + c;
    }
    (v, d)
}

/// Removes leading zeros (keeps at least one coefficient).
pub fn trim(p: &[f64]) -> Vec<f64> {
    let first = p
        .iter()
        .position(|&c| c != 0.0)
        .unwrap_or(p.len().saturating_sub(1));
    if p.is_empty() {
        vec![0.0]
    } else {
        p[first..].to_vec()
    }
}

/// Degree of a trimmed polynomial.
pub fn degree(p: &[f64]) -> usize {
    trim(p).len() - 1
}

/// Product of two polynomials.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials (aligned at the constant term).
pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (i, &x) in a.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    for (i, &x) in b.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    out
}

/// p scaled by k.
pub fn scale(p: &[f64], k: f64) -> Vec<f64> {
    p.iter().map(|c| c * k).collect()
}

/// Roots of p: eigenvalues of its balanced companion matrix (faer).
pub fn roots(p: &[f64]) -> Result<Vec<c64>, ModelError> {
    let p = trim(p);
    // Roots at the origin are exact: strip trailing zeros first.
    let nz = p
        .iter()
        .rev()
        .take_while(|&&c| c == 0.0)
        .count()
        .min(p.len() - 1);
    let q = &p[..p.len() - nz];
    let n = q.len() - 1;
    let mut out = vec![c64::new(0.0, 0.0); nz];
    if n == 0 {
        return Ok(out);
    }
    let lead = q[0];
    let mut comp = Mat::<f64>::from_fn(n, n, |i, j| {
        if i == 0 {
            -q[j + 1] / lead
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    crate::balance::balance_in_place(&mut comp);
    let ev = comp.eigenvalues().map_err(|_| ModelError::Eigen {
        what: "polynomial roots",
    })?;
    out.extend(ev);
    Ok(out)
}

/// Monic real polynomial with the given roots (complex roots must come in conjugate pairs).
pub fn from_roots(r: &[c64]) -> Vec<f64> {
    let mut p = vec![c64::new(1.0, 0.0)];
    for &z in r {
        let mut next = vec![c64::new(0.0, 0.0); p.len() + 1];
        for (i, &c) in p.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * z;
        }
        p = next;
    }
    p.iter().map(|c| c.re).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_quadratic() {
        let mut r = roots(&[1.0, -3.0, 2.0]).unwrap();
        r.sort_by(|a, b| a.re.total_cmp(&b.re));
        assert!((r[0].re - 1.0).abs() < 1e-12 && (r[1].re - 2.0).abs() < 1e-12);
    }

    #[test]
    fn roots_at_origin_are_exact() {
        let r = roots(&[1.0, 1.0, 0.0]).unwrap();
        assert!(r.iter().any(|z| z.norm() == 0.0));
    }

    #[test]
    fn mul_add_roundtrip() {
        assert_eq!(mul(&[1.0, 1.0], &[1.0, -1.0]), vec![1.0, 0.0, -1.0]);
        assert_eq!(add(&[1.0, 0.0, 0.0], &[2.0]), vec![1.0, 0.0, 2.0]);
        let p = from_roots(&[c64::new(-1.0, 2.0), c64::new(-1.0, -2.0)]);
        assert!((p[1] - 2.0).abs() < 1e-14 && (p[2] - 5.0).abs() < 1e-14);
    }
}
