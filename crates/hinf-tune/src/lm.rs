//! A small Levenberg–Marquardt least-squares solver (forward-difference Jacobian, QR steps),
//! shared by the rational FRD fit and the step-response identification.

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

/// Result of a least-squares fit.
#[derive(Debug, Clone)]
pub(crate) struct LmResult {
    pub x: Vec<f64>,
    #[allow(dead_code)] // kept for diagnostics
    pub cost: f64,
}

/// Least-squares solution of `a x ≈ b` with column equilibration (column-pivoted QR).
pub(crate) fn lstsq(a: &Mat<f64>, b: &[f64]) -> Vec<f64> {
    let (m, n) = (a.nrows(), a.ncols());
    let scale: Vec<f64> = (0..n)
        .map(|j| {
            let s = (0..m).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>().sqrt();
            if s > 0.0 { s } else { 1.0 }
        })
        .collect();
    let a_s = Mat::<f64>::from_fn(m, n, |i, j| a[(i, j)] / scale[j]);
    let rhs = Mat::<f64>::from_fn(m, 1, |i, _| b[i]);
    let x = a_s.col_piv_qr().solve_lstsq(&rhs);
    (0..n).map(|j| x[(j, 0)] / scale[j]).collect()
}

/// Minimises ½‖r(x)‖² from `x0`. `residual(x, r)` fills `r` (length `m`) and returns false when x is
/// outside the model's domain (the step is then rejected).
pub(crate) fn levenberg_marquardt(
    residual: impl Fn(&[f64], &mut [f64]) -> bool,
    x0: &[f64],
    m: usize,
    max_iter: usize,
) -> LmResult {
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut r = vec![0.0; m];
    if !residual(&x, &mut r) {
        return LmResult {
            x,
            cost: f64::INFINITY,
        };
    }
    let mut cost = r.iter().map(|v| v * v).sum::<f64>();
    let mut lambda: f64 = 1e-3;
    let mut rp = vec![0.0; m];
    let mut j = Mat::<f64>::zeros(m, n);
    let mut xt = x.clone();
    for _ in 0..max_iter {
        for k in 0..n {
            let h = 1e-7 * x[k].abs().max(1e-8);
            xt.copy_from_slice(&x);
            xt[k] += h;
            if !residual(&xt, &mut rp) {
                xt[k] = x[k] - h;
                residual(&xt, &mut rp);
                for i in 0..m {
                    j[(i, k)] = (r[i] - rp[i]) / h;
                }
            } else {
                for i in 0..m {
                    j[(i, k)] = (rp[i] - r[i]) / h;
                }
            }
        }
        let diag: Vec<f64> = (0..n)
            .map(|k| {
                (0..m)
                    .map(|i| j[(i, k)] * j[(i, k)])
                    .sum::<f64>()
                    .sqrt()
                    .max(1e-300)
            })
            .collect();
        let mut improved = false;
        for _ in 0..12 {
            // [J; √λ D] dx = [−r; 0]
            let aug = Mat::<f64>::from_fn(m + n, n, |i, k| {
                if i < m {
                    j[(i, k)]
                } else if i - m == k {
                    lambda.sqrt() * diag[k]
                } else {
                    0.0
                }
            });
            let mut rhs: Vec<f64> = r.iter().map(|v| -v).collect();
            rhs.extend(std::iter::repeat_n(0.0, n));
            let dx = lstsq(&aug, &rhs);
            for k in 0..n {
                xt[k] = x[k] + dx[k];
            }
            if residual(&xt, &mut rp) {
                let c = rp.iter().map(|v| v * v).sum::<f64>();
                if c.is_finite() && c < cost {
                    let rel = (cost - c) / cost.max(1e-300);
                    x.copy_from_slice(&xt);
                    r.copy_from_slice(&rp);
                    cost = c;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = rel > 1e-15;
                    break;
                }
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    LmResult { x, cost }
}
