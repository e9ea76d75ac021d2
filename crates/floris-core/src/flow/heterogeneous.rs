//! Heterogeneous inflow (FLORIS's `flow_field.heterogeneous_inflow_config`): speed
//! multipliers given at points of the ground frame (x, y, and optionally z), one row of
//! multipliers per wind condition, that scale the sheared free stream (and its shear du/dz)
//! at every rotor point.
//!
//! FLORIS interpolates with `scipy.interpolate.LinearNDInterpolator` (piecewise linear on the
//! Delaunay triangulation of the points, 2D or 3D) and fills 1.0 outside their convex hull, or
//! with `NearestNDInterpolator` when `interp_method: nearest`. We triangulate once, by testing
//! every candidate simplex for an empty circumsphere (exact Delaunay for points in general
//! position; its cost grows as N^(d+2), so the number of points is capped). Where d+2 or more
//! points are co-spherical (e.g. the four corners of a rectangle) the Delaunay triangulation is
//! not unique and Qhull's choice cannot be reproduced; the interpolant then agrees with FLORIS
//! wherever the multipliers are linear over such a cell.

use crate::error::{FlorisError, Result, finite};

/// How multipliers are interpolated between the given points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InterpMethod {
    /// Piecewise linear on the Delaunay triangulation, 1.0 outside the hull (FLORIS's default).
    Linear,
    /// The nearest given point's multiplier, everywhere.
    Nearest,
}

/// Largest `C(N, d+1)·N` (candidate simplices × points tested) the triangulation accepts.
const MAX_TRIANGULATION_WORK: f64 = 2e8;

/// A heterogeneous inflow map. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct HeterogeneousInflow {
    /// Coordinates of the given points (m, ground frame): `[x, y]` or `[x, y, z]` each.
    points: Vec<[f64; 3]>,
    dim: usize,
    /// `speed_multipliers[row][point]`, one row per wind condition.
    speed_multipliers: Vec<Vec<f64>>,
    method: InterpMethod,
    /// Delaunay simplices (indices into `points`; `dim + 1` used).
    simplices: Vec<[usize; 4]>,
}

impl HeterogeneousInflow {
    /// Checks the inputs (naming `heterogeneous_inflow_config.*`) and triangulates.
    pub fn new(
        x_m: Vec<f64>,
        y_m: Vec<f64>,
        z_m: Option<Vec<f64>>,
        speed_multipliers: Vec<Vec<f64>>,
        method: InterpMethod,
    ) -> Result<Self> {
        Self::with_values(
            "speed_multipliers",
            x_m,
            y_m,
            z_m,
            speed_multipliers,
            method,
        )
    }

    /// [`Self::new`] for rows of any values at the points, named `values_key` in errors (the
    /// speed multipliers, or [`super::HeterogeneousDirection`]'s direction offsets).
    pub(crate) fn with_values(
        values_key: &str,
        x_m: Vec<f64>,
        y_m: Vec<f64>,
        z_m: Option<Vec<f64>>,
        speed_multipliers: Vec<Vec<f64>>,
        method: InterpMethod,
    ) -> Result<Self> {
        const F: &str = "flow_field.heterogeneous_inflow_config";
        let n = x_m.len();
        let dim = if z_m.is_some() { 3 } else { 2 };
        for (name, len) in [("y", y_m.len()), ("z", z_m.as_ref().map_or(n, Vec::len))] {
            if len != n {
                return Err(FlorisError::WrongLength {
                    field: format!("{F}.{name}"),
                    expected: n,
                    got: len,
                });
            }
        }
        if n < dim + 1 {
            return Err(FlorisError::WrongLength {
                field: format!("{F}.x"),
                expected: dim + 1,
                got: n,
            });
        }
        if speed_multipliers.is_empty() {
            return Err(FlorisError::WrongLength {
                field: format!("{F}.{values_key}"),
                expected: 1,
                got: 0,
            });
        }
        for (r, row) in speed_multipliers.iter().enumerate() {
            if row.len() != n {
                return Err(FlorisError::WrongLength {
                    field: format!("{F}.{values_key}[{r}]"),
                    expected: n,
                    got: row.len(),
                });
            }
            for (k, &m) in row.iter().enumerate() {
                finite(&format!("{F}.{values_key}[{r}][{k}]"), m)?;
            }
        }
        let mut points = Vec::with_capacity(n);
        for k in 0..n {
            let z = z_m.as_ref().map_or(0.0, |z| z[k]);
            finite(&format!("{F}.x[{k}]"), x_m[k])?;
            finite(&format!("{F}.y[{k}]"), y_m[k])?;
            finite(&format!("{F}.z[{k}]"), z)?;
            points.push([x_m[k], y_m[k], z]);
        }
        let mut map = Self {
            points,
            dim,
            speed_multipliers,
            method,
            simplices: Vec::new(),
        };
        if method == InterpMethod::Linear {
            let work = binomial(n, dim + 1) * n as f64;
            if work > MAX_TRIANGULATION_WORK {
                return Err(FlorisError::InvalidValue {
                    field: format!("{F}.x"),
                    value: n as f64,
                    reason: "too many points for the triangulation (at most ~200 in 2D, ~80 in 3D)",
                });
            }
            map.simplices = map.delaunay();
            if map.simplices.is_empty() {
                return Err(FlorisError::InvalidValue {
                    field: format!("{F}.x"),
                    value: n as f64,
                    reason: "the points are collinear (coplanar in 3D): nothing to interpolate on",
                });
            }
        }
        Ok(map)
    }

    /// Number of multiplier rows (wind conditions).
    pub fn rows(&self) -> usize {
        self.speed_multipliers.len()
    }

    /// 2 or 3: whether the map varies with height.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The speed multiplier of row `row` at ground-frame point `(x, y, z)`.
    pub fn speed_up(&self, row: usize, x_m: f64, y_m: f64, z_m: f64) -> f64 {
        // Outside the hull: the free stream.
        self.value_at(row, x_m, y_m, z_m).unwrap_or(1.0)
    }

    /// Row `row`'s values interpolated at ground-frame point `(x, y, z)`; `None` outside the
    /// hull of the points (linear interpolation).
    pub(crate) fn value_at(&self, row: usize, x_m: f64, y_m: f64, z_m: f64) -> Option<f64> {
        let values = &self.speed_multipliers[row];
        let p = [x_m, y_m, if self.dim == 3 { z_m } else { 0.0 }];
        match self.method {
            InterpMethod::Nearest => {
                let mut best = (f64::INFINITY, 0usize);
                for (k, q) in self.points.iter().enumerate() {
                    let d: f64 = (0..self.dim).map(|a| (p[a] - q[a]).powi(2)).sum();
                    if d < best.0 {
                        best = (d, k);
                    }
                }
                Some(values[best.1])
            }
            InterpMethod::Linear => {
                let d = self.dim;
                for s in &self.simplices {
                    if let Some(b) = barycentric(&self.points, &s[..=d], &p, d) {
                        return Some((0..=d).map(|a| b[a] * values[s[a]]).sum());
                    }
                }
                None
            }
        }
    }

    /// Every simplex whose circumsphere holds no other point strictly inside.
    fn delaunay(&self) -> Vec<[usize; 4]> {
        let n = self.points.len();
        let d = self.dim;
        let scale = self
            .points
            .iter()
            .flat_map(|p| p[..d].iter())
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1.0);
        let mut out = Vec::new();
        let mut idx = [0usize; 4];
        let mut visit = |idx: &[usize; 4]| {
            let s = &idx[..=d];
            let Some((centre, r2)) = circumsphere(&self.points, s, d, scale) else {
                return;
            };
            let tol = 1e-10 * r2.max(scale * scale * 1e-12);
            let empty = (0..n).filter(|k| !s.contains(k)).all(|k| {
                let q = &self.points[k];
                let dist2: f64 = (0..d).map(|a| (q[a] - centre[a]).powi(2)).sum();
                dist2 >= r2 - tol
            });
            if empty {
                out.push(*idx);
            }
        };
        // All (d+1)-subsets in lexicographic order.
        for i in 0..n {
            idx[0] = i;
            for j in i + 1..n {
                idx[1] = j;
                for k in j + 1..n {
                    idx[2] = k;
                    if d == 2 {
                        visit(&idx);
                        continue;
                    }
                    for l in k + 1..n {
                        idx[3] = l;
                        visit(&idx);
                    }
                }
            }
        }
        out
    }
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Solves the d×d system `m·x = b` by Gaussian elimination with partial pivoting; `None` when
/// singular to within `tol` relative.
// Index loops over rows and columns read as the elimination is written.
#[allow(clippy::needless_range_loop)]
fn solve(m: &mut [[f64; 3]; 3], b: &mut [f64; 3], d: usize) -> Option<[f64; 3]> {
    let norm = m
        .iter()
        .take(d)
        .flat_map(|r| r[..d].iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    if norm == 0.0 {
        return None;
    }
    for c in 0..d {
        let piv = (c..d).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[piv][c].abs() <= 1e-12 * norm {
            return None;
        }
        m.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..d {
            let f = m[r][c] / m[c][c];
            for k in c..d {
                m[r][k] -= f * m[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..d).rev() {
        let s: f64 = (c + 1..d).map(|k| m[c][k] * x[k]).sum();
        x[c] = (b[c] - s) / m[c][c];
    }
    Some(x)
}

/// Centre and squared radius of the circumsphere of simplex `s`; `None` if degenerate.
fn circumsphere(pts: &[[f64; 3]], s: &[usize], d: usize, _scale: f64) -> Option<([f64; 3], f64)> {
    let p0 = pts[s[0]];
    let mut m = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for r in 0..d {
        let p = pts[s[r + 1]];
        let mut sq = 0.0;
        for a in 0..d {
            let e = p[a] - p0[a];
            m[r][a] = 2.0 * e;
            sq += e * e;
        }
        b[r] = sq;
    }
    let x = solve(&mut m, &mut b, d)?;
    let mut centre = [0.0; 3];
    let mut r2 = 0.0;
    for a in 0..d {
        centre[a] = p0[a] + x[a];
        r2 += x[a] * x[a];
    }
    Some((centre, r2))
}

/// Barycentric coordinates of `p` in simplex `s` if `p` lies in it (scipy's tolerance,
/// 100 ulps), else `None`.
fn barycentric(pts: &[[f64; 3]], s: &[usize], p: &[f64; 3], d: usize) -> Option<[f64; 4]> {
    let last = pts[s[d]];
    let mut m = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for r in 0..d {
        for c in 0..d {
            m[r][c] = pts[s[c]][r] - last[r];
        }
        b[r] = p[r] - last[r];
    }
    let x = solve(&mut m, &mut b, d)?;
    let eps = 100.0 * f64::EPSILON;
    let mut out = [0.0; 4];
    let mut sum = 0.0;
    for a in 0..d {
        if x[a] < -eps || x[a] > 1.0 + eps {
            return None;
        }
        out[a] = x[a];
        sum += x[a];
    }
    out[d] = 1.0 - sum;
    if out[d] < -eps {
        return None;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_data_is_reproduced_and_outside_is_one() {
        // FLORIS's example: 2 at y = −300, 1 at y = 300, over x ∈ [−300, 2600].
        let m = HeterogeneousInflow::new(
            vec![-300.0, -300.0, 2600.0, 2600.0],
            vec![-300.0, 300.0, -300.0, 300.0],
            None,
            vec![vec![2.0, 1.0, 2.0, 1.0]],
            InterpMethod::Linear,
        )
        .unwrap();
        assert!((m.speed_up(0, 0.0, 0.0, 90.0) - 1.5).abs() < 1e-14);
        assert!((m.speed_up(0, 1000.0, 150.0, 90.0) - 1.25).abs() < 1e-14);
        assert_eq!(m.speed_up(0, 3000.0, 0.0, 90.0), 1.0);
    }

    #[test]
    fn three_dimensional_map_interpolates_in_height() {
        let (mut x, mut y, mut z, mut v) = (vec![], vec![], vec![], vec![]);
        for &xx in &[-500.0, 500.0] {
            for &yy in &[-500.0, 500.0] {
                for &zz in &[0.0, 200.0] {
                    x.push(xx);
                    y.push(yy);
                    z.push(zz);
                    v.push(1.0 + zz / 400.0 + xx / 5000.0);
                }
            }
        }
        let m = HeterogeneousInflow::new(x, y, Some(z), vec![v], InterpMethod::Linear).unwrap();
        let want = 1.0 + 90.0 / 400.0 + 100.0 / 5000.0;
        assert!((m.speed_up(0, 100.0, 30.0, 90.0) - want).abs() < 1e-12);
        assert_eq!(m.speed_up(0, 100.0, 30.0, 250.0), 1.0);
    }

    #[test]
    fn bad_maps_are_errors() {
        let e = HeterogeneousInflow::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, 2.0],
            None,
            vec![vec![1.0; 3]],
            InterpMethod::Linear,
        )
        .unwrap_err();
        assert!(e.to_string().contains("collinear"), "{e}");
        let e = HeterogeneousInflow::new(
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            None,
            vec![vec![1.0, f64::NAN, 1.0]],
            InterpMethod::Linear,
        )
        .unwrap_err();
        assert!(e.to_string().contains("speed_multipliers[0][1]"), "{e}");
    }
}
