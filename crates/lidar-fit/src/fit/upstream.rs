//! The upstream turbines' wake beside the own one ([`crate::Fitter::fit_los_with_background`]).
//!
//! A waked turbine's scan shows its own wake and, beside it, the wake of the turbines upstream,
//! older, wider and (when they are yawed) deflected further. Two free Gaussians describe both,
//! but when they overlap the fitted pair shares the deficit between them: the "own" component
//! is pulled toward the upstream wake (docs/lidar-fit.md, "A waked turbine's scan"). The caller
//! knows more than the scan does — a wake model's predicted deficit of the other wakes at the
//! focus points — and hands it over as data. Its time mean is not what one scan sees: in
//! turbulence the upstream wake meanders, an instantaneous wake narrower than the mean one
//! (σᵢ² = σ² − σₘ² for a meander of std σₘ) and displaced from it. What meandering keeps is the
//! wake's deficit integrated across it (its momentum deficit): a narrowed Gaussian averaged over
//! its displacement is the mean one only if `A σ` is the same. So the upstream wake enters the fit
//! as the predicted Gaussian (fitted to the given deficit), free to move by a fraction of its
//! width and to narrow, its integral fixed: `A_up = U∞ · a σ / σ_up`
//! ([`crate::FitConfig::upstream_shift_fraction`], [`crate::FitConfig::upstream_min_width_fraction`]),
//! combined with the own components by the model's superposition. The own components then
//! describe what the upstream wake's physics does not explain: the deficit the prediction
//! leaves, not whichever component lies nearer a set-point.

use serde::{Deserialize, Serialize};

use super::loss::Loss;
use super::solver::{NP, Params, Problem, Solution};
use super::{FitConfig, Fitter, WakeFit, bounds, finish, warm_fit};
use crate::error::FitError;
use crate::wake_model::Gaussian;

/// How the wakes' deficits combine: the wake model's superposition, for the own wake and the
/// upstream wake of [`crate::Fitter::fit_los_with_background`]. Without a background it does
/// not matter (a profile's own components sum, paper Eq. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Superposition {
    /// The deficits add: `u = U∞ − (d_own + d_up)` (FLORIS's `fls`).
    Linear,
    /// The deficits add in quadrature: `u = U∞ − √(d_own² + d_up²)` (FLORIS's `sosfs`, its
    /// default and the study's).
    #[default]
    RootSumSquare,
}

impl Superposition {
    /// The own wake's speed `U∞ − d_own` that, beside an upstream deficit `d_up` (m/s), gives the
    /// speed `u`: the starts' profile with the predicted upstream wake taken out (no negative
    /// deficit).
    pub(crate) fn own_speed(self, u_inf: f64, d_up: f64, u: f64) -> f64 {
        let d = u_inf - u;
        if d_up <= 0.0 || d <= 0.0 {
            return u;
        }
        match self {
            Superposition::Linear => u + d_up.min(d),
            Superposition::RootSumSquare => u_inf - (d * d - d_up * d_up).max(0.0).sqrt(),
        }
    }
}

/// The upstream wake in a fit: its centre `p[7]` and width `p[8]` are free (within bounds the
/// caller sets), its amplitude tied to the width by the fixed integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Upstream {
    /// The predicted deficit's amplitude × width, a fraction of U∞ times metres: `A₂ σ₂ / U∞`.
    pub area_m: f64,
    /// How it combines with the own wake.
    pub superposition: Superposition,
}

impl Upstream {
    /// The amplitude (m/s) of an upstream wake of width `sigma_m` under a free stream `u_inf`.
    pub fn amplitude_mps(&self, u_inf: f64, sigma_m: f64) -> f64 {
        u_inf * self.area_m / sigma_m
    }

    /// The speed at `y` with the upstream wake, from the own profile's speed `u_own` there and
    /// its gradient `grad` (with respect to `[U∞, A₁, μ₁, σ₁, …]`), which becomes the combined
    /// speed's.
    #[inline]
    pub fn combine(&self, p: &Params, y: f64, u_own: f64, grad: &mut Params) -> f64 {
        let (mu, s) = (p[7], p[8]);
        let z = y - mu;
        let e = (-0.5 * z * z / (s * s)).exp();
        let d_up = self.amplitude_mps(p[0], s) * e;
        // ∂d_up/∂U∞, ∂d_up/∂μ₂, ∂d_up/∂σ₂ (the amplitude falls as 1/σ₂).
        let (du0, du_mu, du_s) = (
            self.area_m / s * e,
            d_up * z / (s * s),
            d_up * (z * z / (s * s) - 1.0) / s,
        );
        match self.superposition {
            Superposition::Linear => {
                grad[0] -= du0;
                grad[7] = -du_mu;
                grad[8] = -du_s;
                u_own - d_up
            }
            Superposition::RootSumSquare => {
                // The own deficit does not depend on U∞: u_own = U∞ − d_own.
                let d_own = p[0] - u_own;
                let r = d_own.hypot(d_up);
                let (f_own, f_up) = if r > 0.0 {
                    (d_own / r, d_up / r)
                } else {
                    (0.0, 0.0)
                };
                for g in &mut grad.as_mut_slice()[1..7] {
                    *g *= f_own;
                }
                grad[0] = 1.0 - f_up * du0;
                grad[7] = -f_up * du_mu;
                grad[8] = -f_up * du_s;
                p[0] - r
            }
        }
    }
}

/// The Gaussian of a predicted deficit: `background` (fractions of U∞) at the sorted lateral
/// positions `y` fitted with one Gaussian on a unit free stream (`ones` and `speed` are scratch,
/// grown to the scan). Amplitude as a fraction; `None` when the deficit is nowhere above
/// `floor` (no upstream wake in this scan) or the fit fails.
pub(crate) fn predicted_gaussian(
    y: &[f64],
    background: &[f64],
    sigma_bounds_m: (f64, f64),
    floor: f64,
    ones: &mut Vec<f64>,
    speed: &mut Vec<f64>,
) -> Option<Gaussian> {
    let (k_max, &b_max) = background
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if b_max <= floor || b_max.is_nan() {
        return None;
    }
    ones.clear();
    ones.resize(y.len(), 1.0);
    speed.clear();
    speed.extend(background.iter().map(|b| 1.0 - b));
    // Width from the deficit's integral over its peak (trapezoids), within the bounds.
    let integral: f64 = y
        .windows(2)
        .zip(background.windows(2))
        .map(|(y, b)| 0.5 * (b[0] + b[1]) * (y[1] - y[0]))
        .sum();
    let (s_lo, s_hi) = sigma_bounds_m;
    let sigma0 = (integral / (b_max * (2.0 * std::f64::consts::PI).sqrt())).clamp(s_lo, s_hi);
    let (y_lo, y_hi) = (y[0], y[y.len() - 1]);
    let mut free = [false; NP];
    free[1..4].fill(true);
    let problem = Problem {
        y,
        c: ones,
        m: speed,
        gaussians: 1,
        loss: Loss::Linear,
        loss_scale: 1.0,
        lower: Params::from_column_slice(&[1.0, 0.0, y_lo, s_lo, 0.0, y_lo, s_lo, 0.0, 1.0]),
        upper: Params::from_column_slice(&[1.0, 1.0, y_hi, s_hi, 0.0, y_hi, s_hi, 0.0, 1.0]),
        free,
        typical: Params::from_column_slice(&[
            1.0,
            1.0,
            y_hi - y_lo,
            y_hi - y_lo,
            1.0,
            1.0,
            1.0,
            1.0,
            1.0,
        ]),
        upstream: None,
    };
    let mut start = Params::zeros();
    start[0] = 1.0;
    start[1] = b_max;
    start[2] = y[k_max];
    start[3] = sigma0;
    start[6] = sigma0;
    start[8] = 1.0;
    let sol = problem.solve(&start, 200);
    (sol.converged && sol.p[1] > floor).then(|| Gaussian {
        amplitude_mps: sol.p[1],
        centre_m: sol.p[2],
        sigma_m: sol.p[3],
    })
}

impl Fitter {
    /// The fit beside the upstream wake `g` (the predicted deficit's Gaussian, amplitude a
    /// fraction of U∞), on the sorted points: one own component (its starts found in the
    /// profile with the predicted upstream deficit taken out) and the upstream wake.
    pub(super) fn fit_beside_upstream(
        &mut self,
        g: Gaussian,
        u_given: Option<f64>,
        u_hi: f64,
    ) -> Result<WakeFit, FitError> {
        // The own wake is one component: with a second one free beside the upstream wake the
        // pair again shares a deficit between them (docs/lidar-fit.md has the measurements).
        let cfg = FitConfig {
            gaussians: 1,
            ..self.config
        };
        let n = self.y.len();
        let (y_min, y_max) = (self.y[0], self.y[n - 1]);
        let up = Upstream {
            area_m: g.amplitude_mps * g.sigma_m,
            superposition: cfg.superposition,
        };
        // Meandering displaces the wake and narrows it (σᵢ ≤ σ), its integral kept: the centre
        // within ±`upstream_shift_fraction` σ of the prediction, the width between
        // `upstream_min_width_fraction` σ and σ.
        let cf = cfg.upstream_shift_fraction;
        let sigma_hi = g.sigma_m;
        let sigma_lo = (cfg.upstream_min_width_fraction * g.sigma_m)
            .max(cfg.sigma_min_m)
            .min(sigma_hi);
        let mut free = cfg.free();
        free[7] = cf > 0.0;
        free[8] = sigma_lo < sigma_hi;
        let (lower, upper) = bounds(
            &cfg,
            u_given,
            u_hi,
            (y_min, y_max),
            [
                g.centre_m - cf * g.sigma_m,
                g.centre_m + cf * g.sigma_m,
                sigma_lo,
                sigma_hi,
            ],
        );
        let span = y_max - y_min;
        let problem = Problem {
            y: &self.y,
            c: &self.c,
            m: &self.m,
            gaussians: 1,
            loss: cfg.loss,
            loss_scale: cfg.loss_scale_mps,
            lower,
            upper,
            free,
            typical: Params::from_column_slice(&[
                u_hi, u_hi, span, span, u_hi, span, span, span, span,
            ]),
            upstream: Some(up),
        };
        let with_upstream = |mut fit: WakeFit, p: &Params| {
            fit.upstream = Some(Gaussian {
                amplitude_mps: up.amplitude_mps(p[0], p[8]),
                centre_m: p[7],
                sigma_m: p[8],
            });
            fit
        };

        if let Some((fit, p)) = warm_fit(
            &problem,
            &cfg,
            u_given,
            &mut self.previous,
            &mut self.abs_residual,
        ) {
            return Ok(with_upstream(fit, &p));
        }

        // Starts: the dips of the profile the predicted upstream wake leaves, the upstream
        // component where it is predicted.
        let u0 = u_given.unwrap_or_else(|| upper_quartile(&self.u_hat, &mut self.u_own));
        self.u_own.clear();
        for (&y, &u) in self.y.iter().zip(&self.u_hat) {
            let z = (y - g.centre_m) / g.sigma_m;
            let d_up = u0 * g.amplitude_mps * (-0.5 * z * z).exp();
            self.u_own.push(cfg.superposition.own_speed(u0, d_up, u));
        }
        let starts = self.start.starts(
            &self.y,
            &self.u_own,
            cfg.gaussians,
            u_given,
            (cfg.sigma_min_m, cfg.sigma_max_m),
        );
        let mut best: Option<Solution> = None;
        for start in &starts.points[..starts.count] {
            let mut start = *start;
            start[7] = g.centre_m;
            start[8] = g.sigma_m;
            let sol = problem.solve(&start, cfg.max_iterations);
            if sol.converged && best.as_ref().is_none_or(|b| sol.cost < b.cost) {
                best = Some(sol);
            }
        }
        let Some(sol) = best else {
            return Err(FitError::DidNotConverge {
                iterations: cfg.max_iterations,
                starts: starts.count,
            });
        };
        let fit = finish(
            &problem,
            &cfg,
            &sol,
            starts.count,
            false,
            &mut self.abs_residual,
        )?;
        self.previous = Some(sol.p);
        Ok(with_upstream(fit, &sol.p))
    }
}

/// The upper quartile of the finite values of `u` (`scratch` holds them), the first
/// free-stream guess of the starts; NaN when none is finite.
fn upper_quartile(u: &[f64], scratch: &mut Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend(u.iter().copied().filter(|u| u.is_finite()));
    let n = scratch.len();
    if n == 0 {
        return f64::NAN;
    }
    *scratch
        .select_nth_unstable_by((3 * (n - 1)) / 4, f64::total_cmp)
        .1
}
