//! Starting points for the multi-start fit, from the local minima of the measured profile.

use super::solver::Params;

/// Most local minima kept as candidate wake centres.
pub(crate) const MAX_MINIMA: usize = 4;
/// Most starts for one fit: every pair of the dips, plus one split of the deepest.
pub(crate) const MAX_STARTS: usize = MAX_MINIMA * (MAX_MINIMA - 1) / 2 + 1;
/// Gaussian FWHM = 2√(2 ln 2) σ.
const FWHM_PER_SIGMA: f64 = 2.354_820_045_030_949;
/// Candidate centres of the two-Gaussian grid start, evenly spaced over the scan.
const GRID_CENTRES: usize = 16;
/// Candidate widths of the grid start, geometrically spaced.
const GRID_WIDTHS: usize = 4;
const GRID_BASES: usize = GRID_CENTRES * GRID_WIDTHS;

/// A dip of the profile: centre, depth below the free stream, width estimate.
#[derive(Debug, Clone, Copy, Default)]
struct Dip {
    centre_m: f64,
    depth_mps: f64,
    sigma_m: f64,
}

/// Reused buffers for building starts.
#[derive(Debug, Default, Clone)]
pub(crate) struct StartBuffers {
    y: Vec<f64>,
    u: Vec<f64>,
    smooth: Vec<f64>,
    scratch: Vec<f64>,
    /// Grid start: `c e_b(y_i)` of every candidate Gaussian `b`, point-major per basis.
    basis: Vec<f64>,
}

/// Starting points for one fit.
pub(crate) struct Starts {
    pub points: [Params; MAX_STARTS],
    pub count: usize,
}

impl StartBuffers {
    /// Builds starts from points sorted by `y` with reconstructed speeds `u` (NaN where the
    /// beam sees too little of the wind to reconstruct it). `u_inf_given` fixes U∞.
    pub fn starts(
        &mut self,
        y: &[f64],
        u: &[f64],
        gaussians: usize,
        u_inf_given: Option<f64>,
        sigma_bounds_m: (f64, f64),
    ) -> Starts {
        self.load(y, u, |_| 0.0);
        let n = self.y.len();
        // Free stream: the upper quartile, robust to a wake covering up to half the scan and to
        // speed-up shoulders beside it.
        let u_inf = u_inf_given.unwrap_or_else(|| {
            self.scratch.clear();
            self.scratch.extend_from_slice(&self.smooth);
            let q = (3 * (n - 1)) / 4;
            *self.scratch.select_nth_unstable_by(q, f64::total_cmp).1
        });

        let mut dips = [Dip::default(); MAX_MINIMA];
        let mut count = 0;
        for k in 0..n {
            let s = self.smooth[k];
            let left_ok = k == 0 || s <= self.smooth[k - 1];
            let right_ok = k + 1 == n || s < self.smooth[k + 1];
            if !(left_ok && right_ok) {
                continue;
            }
            let dip = self.dip_at(k, u_inf, sigma_bounds_m);
            insert_deepest(&mut dips, &mut count, dip);
        }
        if count == 0 {
            // A flat profile has no strict minimum: start from its lowest point.
            let k = (0..n)
                .min_by(|&a, &b| self.smooth[a].total_cmp(&self.smooth[b]))
                .unwrap_or(0);
            insert_deepest(&mut dips, &mut count, self.dip_at(k, u_inf, sigma_bounds_m));
        }

        let mut points = [Params::zeros(); MAX_STARTS];
        let mut starts = 0;
        let mut push = |p: Params| {
            if starts < MAX_STARTS {
                points[starts] = p;
                starts += 1;
            }
        };
        let d0 = dips[0];
        if gaussians == 1 {
            for d in &dips[..count] {
                push(params(u_inf, d, None));
            }
        } else {
            // Every pair of dips, deepest pairs first. Two dips closer than their half-depth
            // widths measure each other's width too: cap each σ at half their distance.
            for i in 0..count {
                for j in i + 1..count {
                    let cap =
                        (0.5 * (dips[i].centre_m - dips[j].centre_m).abs()).max(sigma_bounds_m.0);
                    let narrow = |d: Dip| Dip {
                        sigma_m: d.sigma_m.min(cap),
                        ..d
                    };
                    push(params(u_inf, &narrow(dips[i]), Some(&narrow(dips[j]))));
                }
            }
            // Two overlapping wakes inside the deepest dip.
            let half = |shift: f64| Dip {
                centre_m: d0.centre_m + shift * 0.5 * d0.sigma_m,
                depth_mps: 0.7 * d0.depth_mps,
                sigma_m: (0.6 * d0.sigma_m).max(sigma_bounds_m.0),
            };
            push(params(u_inf, &half(-1.0), Some(&half(1.0))));
            if count == 1 {
                // One dip only: a weak second component at the far end of the scan.
                let far = if (d0.centre_m - self.y[0]).abs() > (self.y[n - 1] - d0.centre_m).abs() {
                    self.y[0]
                } else {
                    self.y[n - 1]
                };
                let weak = Dip {
                    centre_m: far,
                    depth_mps: 0.1 * d0.depth_mps,
                    sigma_m: d0.sigma_m,
                };
                push(params(u_inf, &d0, Some(&weak)));
            }
        }
        Starts {
            points,
            count: starts,
        }
    }

    /// Keeps the points with a finite `u`, storing `u − baseline(y)` and its 3-point running
    /// median (which removes isolated outliers before dips are looked for).
    fn load(&mut self, y: &[f64], u: &[f64], baseline: impl Fn(f64) -> f64) {
        self.y.clear();
        self.u.clear();
        for (&y, &u) in y.iter().zip(u) {
            if u.is_finite() {
                self.y.push(y);
                self.u.push(u - baseline(y));
            }
        }
        let n = self.y.len();
        self.smooth.clear();
        for k in 0..n {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            self.smooth.push(median3(self.u[a], self.u[k], self.u[b]));
        }
    }

    /// The two-Gaussian start with the least squared LOS residual over a grid of centre
    /// pairs and widths, each pair's U∞ and amplitudes solved by linear least squares (the
    /// model is linear in them). The dip-based starts see only what the smoothed profile
    /// shows; when dropouts leave a wake on one or two points beside a gap, the profile's dips
    /// mislead every local start, while the grid looks at every placement of both wakes.
    /// Points `y` sorted, projections `c`, LOS speeds `m` (all finite). `None` when no grid
    /// cell has non-negative amplitudes.
    pub fn grid_start(
        &mut self,
        y: &[f64],
        c: &[f64],
        m: &[f64],
        u_inf_given: Option<f64>,
        (sigma_min, sigma_max): (f64, f64),
    ) -> Option<Params> {
        let n = y.len();
        let (y_lo, y_hi) = (*y.first()?, *y.last()?);
        let pitch = (y_hi - y_lo) / (GRID_CENTRES - 1) as f64;
        // Widths from half the centre pitch (a wake between two centres is still met) to a
        // quarter of the scan, inside the fit's bounds.
        let w_lo = (0.5 * pitch).clamp(sigma_min, sigma_max);
        let w_hi = (0.25 * (y_hi - y_lo)).clamp(w_lo, sigma_max);
        let ratio = (w_hi / w_lo).powf(1.0 / (GRID_WIDTHS - 1) as f64);
        let centre = |b: usize| y_lo + pitch * (b / GRID_WIDTHS) as f64;
        let width = |b: usize| w_lo * ratio.powi((b % GRID_WIDTHS) as i32);
        // Target: the LOS speed less the given free stream's share.
        let u_given = u_inf_given.unwrap_or(0.0);
        let target = |i: usize| m[i] - c[i] * u_given;
        self.basis.clear();
        let (mut s1, mut s2, mut s3) = ([0.0; GRID_BASES], [0.0; GRID_BASES], [0.0; GRID_BASES]);
        for b in 0..GRID_BASES {
            let (mu, s) = (centre(b), width(b));
            for i in 0..n {
                let x = c[i] * (-0.5 * ((y[i] - mu) / s).powi(2)).exp();
                self.basis.push(x);
                s1[b] += c[i] * x;
                s2[b] += x * x;
                s3[b] += target(i) * x;
            }
        }
        let (cc, cm, mm) = (0..n).fold((0.0, 0.0, 0.0), |(cc, cm, mm), i| {
            (
                cc + c[i] * c[i],
                cm + c[i] * target(i),
                mm + target(i) * target(i),
            )
        });
        let mut best: Option<(f64, Params)> = None;
        for b1 in 0..GRID_BASES {
            // Centres strictly ordered: each unordered pair once, never both at one centre.
            for b2 in (b1 / GRID_WIDTHS + 1) * GRID_WIDTHS..GRID_BASES {
                let (e1, e2) = (
                    &self.basis[b1 * n..(b1 + 1) * n],
                    &self.basis[b2 * n..(b2 + 1) * n],
                );
                let cross: f64 = e1.iter().zip(e2).map(|(a, b)| a * b).sum();
                // Regressors c, −c e₁, −c e₂ for (U∞, A₁, A₂); U∞ pinned when given.
                let mut h = nalgebra::Matrix3::new(
                    cc, -s1[b1], -s1[b2], -s1[b1], s2[b1], cross, -s1[b2], cross, s2[b2],
                );
                let mut rhs = nalgebra::Vector3::new(cm, -s3[b1], -s3[b2]);
                if u_inf_given.is_some() {
                    h.row_mut(0).fill(0.0);
                    h.column_mut(0).fill(0.0);
                    h[(0, 0)] = 1.0;
                    rhs[0] = 0.0;
                }
                let Some(beta) = h.cholesky().map(|ch| ch.solve(&rhs)) else {
                    continue;
                };
                if !(beta[1] >= 0.0 && beta[2] >= 0.0) {
                    continue;
                }
                // At the least-squares solution the residual sum is Σt² − βᵀ(Xᵀt).
                let ss = mm - beta.dot(&rhs);
                if best.as_ref().is_none_or(|(b, _)| ss < *b) {
                    let mut p = Params::zeros();
                    p[0] = u_inf_given.unwrap_or(beta[0]);
                    (p[1], p[2], p[3]) = (beta[1], centre(b1), width(b1));
                    (p[4], p[5], p[6]) = (beta[2], centre(b2), width(b2));
                    best = Some((ss, p));
                }
            }
        }
        best.map(|(_, p)| p)
    }

    /// Two-Gaussian starts from a one-Gaussian fit `single` (`[U∞, A, μ, σ, ..]`): its
    /// component plus a second one at the deepest dip of the residual profile. This finds a
    /// second wake that merges with the first into a single dip of the measured profile. The
    /// dip is taken from the median-smoothed residual and, where it lies elsewhere, also at the
    /// raw residual's deepest point: a wake seen by one point between dropouts is exactly what
    /// the median removes. Returns the starts and how many there are (1 or 2).
    pub fn residual_starts(
        &mut self,
        y: &[f64],
        u: &[f64],
        single: &Params,
        sigma_bounds_m: (f64, f64),
    ) -> ([Params; 2], usize) {
        let (u_inf, a, mu, sigma) = (single[0], single[1], single[2], single[3]);
        self.load(y, u, |y| {
            u_inf - a * (-0.5 * ((y - mu) / sigma).powi(2)).exp()
        });
        let first = Dip {
            centre_m: mu,
            depth_mps: a,
            sigma_m: sigma,
        };
        let deepest = |v: &[f64]| {
            (0..v.len())
                .min_by(|&i, &j| v[i].total_cmp(&v[j]))
                .unwrap_or(0)
        };
        let smoothed = self.dip_at(deepest(&self.smooth), 0.0, sigma_bounds_m);
        let mut out = [params(u_inf, &first, Some(&smoothed)), Params::zeros()];
        let raw = self.dip_at(deepest(&self.u), 0.0, sigma_bounds_m);
        // Both dips sit on a sample position: an equal centre is the same sample, whose second
        // start would repeat the first.
        #[allow(
            clippy::float_cmp,
            reason = "centres are sample positions, equal only at one sample"
        )]
        let same_sample = raw.centre_m == smoothed.centre_m;
        if same_sample {
            return (out, 1);
        }
        out[1] = params(u_inf, &first, Some(&raw));
        (out, 2)
    }

    /// The dip at sorted index `k`: depth below `u_inf`, width from the half-depth crossings.
    fn dip_at(&self, k: usize, u_inf: f64, (sigma_min, sigma_max): (f64, f64)) -> Dip {
        let depth = (u_inf - self.smooth[k]).max(1e-3);
        let half = u_inf - 0.5 * depth;
        let mut l = k;
        while l > 0 && self.smooth[l - 1] < half {
            l -= 1;
        }
        let mut r = k;
        while r + 1 < self.smooth.len() && self.smooth[r + 1] < half {
            r += 1;
        }
        // The crossings lie between the last point below half depth and the next one.
        let lo = if l > 0 {
            0.5 * (self.y[l] + self.y[l - 1])
        } else {
            self.y[l]
        };
        let hi = if r + 1 < self.y.len() {
            0.5 * (self.y[r] + self.y[r + 1])
        } else {
            self.y[r]
        };
        // The median flattens the bottom of a dip; its raw minimum nearby marks the centre.
        let bottom = (k.saturating_sub(1)..(k + 2).min(self.u.len()))
            .min_by(|&a, &b| self.u[a].total_cmp(&self.u[b]))
            .unwrap_or(k);
        Dip {
            centre_m: self.y[bottom],
            depth_mps: depth,
            sigma_m: ((hi - lo) / FWHM_PER_SIGMA).clamp(sigma_min, sigma_max),
        }
    }
}

fn params(u_inf: f64, a: &Dip, b: Option<&Dip>) -> Params {
    let mut p = Params::zeros();
    p[0] = u_inf;
    for (j, d) in std::iter::once(a).chain(b).enumerate() {
        p[1 + 3 * j] = d.depth_mps;
        p[2 + 3 * j] = d.centre_m;
        p[3 + 3 * j] = d.sigma_m;
    }
    p
}

fn median3(a: f64, b: f64, c: f64) -> f64 {
    a.max(b).min(a.min(b).max(c))
}

fn insert_deepest(dips: &mut [Dip; MAX_MINIMA], count: &mut usize, dip: Dip) {
    let pos = dips[..*count]
        .iter()
        .position(|d| dip.depth_mps > d.depth_mps)
        .unwrap_or(*count);
    if pos >= MAX_MINIMA {
        return;
    }
    let end = (*count).min(MAX_MINIMA - 1);
    dips.copy_within(pos..end, pos + 1);
    dips[pos] = dip;
    *count = (*count + 1).min(MAX_MINIMA);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_three() {
        assert_eq!(median3(1.0, 5.0, 3.0), 3.0);
        assert_eq!(median3(5.0, 1.0, 3.0), 3.0);
        assert_eq!(median3(3.0, 3.0, 1.0), 3.0);
    }

    #[test]
    fn finds_both_dips_deepest_first() {
        let y: Vec<f64> = (0..57).map(|k| 10.0 * k as f64).collect();
        let u: Vec<f64> = y
            .iter()
            .map(|&y| {
                8.0 - 3.0 * (-0.5 * ((y - 200.0) / 30.0f64).powi(2)).exp()
                    - 1.0 * (-0.5 * ((y - 420.0) / 30.0f64).powi(2)).exp()
            })
            .collect();
        let mut b = StartBuffers::default();
        let s = b.starts(&y, &u, 1, None, (9.0, 356.0));
        assert_eq!(s.count, 2);
        assert!((s.points[0][0] - 8.0).abs() < 0.05);
        assert_eq!(s.points[0][2], 200.0);
        assert_eq!(s.points[1][2], 420.0);
        // Half-depth width of a σ = 30 m Gaussian, read off a 10 m grid.
        assert!((s.points[0][3] - 30.0).abs() < 5.0, "{}", s.points[0][3]);
        let s2 = b.starts(&y, &u, 2, None, (9.0, 356.0));
        assert_eq!(s2.points[0][5], 420.0);
    }
}
