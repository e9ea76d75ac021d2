//! A small bounded Levenberg–Marquardt solver for the Gaussian wake pattern.
//!
//! Why hand-rolled: the `levenberg-marquardt` crate (a MINPACK port) has no bounds and no robust
//! loss, and its problem trait hands back dynamically sized Jacobians, i.e. allocates every
//! iteration. Here there are at most 7 parameters, so the normal equations are a stack-held 7×7
//! matrix accumulated point by point (the Jacobian is never stored) and solved by Cholesky.
//! Bounds are handled by projection with an active set: a parameter sitting on a bound whose
//! gradient pushes it outward is frozen for that step.

use nalgebra::{SMatrix, SVector};

use super::loss::Loss;
use super::upstream::Upstream;

/// Parameter count: `[U∞, A₁, μ₁, σ₁, A₂, μ₂, σ₂, μ_up, σ_up]`, the last two the upstream
/// wake's ([`Upstream`]; fixed without one).
pub(crate) const NP: usize = 9;
pub(crate) type Params = SVector<f64, NP>;
type Normal = SMatrix<f64, NP, NP>;

/// Relative step below which the iteration has converged.
const X_TOL: f64 = 1e-8;
/// Relative cost decrease below which the iteration has converged.
const F_TOL: f64 = 1e-9;
/// A start has stalled, and counts as converged, when `STALL_STEPS` accepted steps together
/// lower the cost by less than `STALL_TOL` (relative). This ends the creep along a flat valley,
/// where a wake seen by only a couple of points leaves a parameter combination undetermined.
const STALL_STEPS: usize = 10;
const STALL_TOL: f64 = 1e-6;
/// Mean squared residual (m²/s²) at which the fit is exact to rounding.
const EXACT_FIT: f64 = 1e-26;
/// Damping beyond which the iteration gives up: no cost-lowering step exists at machine
/// precision. It counts as converged only at a stationary point ([`Problem::stationary`]).
const LAMBDA_MAX: f64 = 1e12;
/// A point is stationary when the Gauss–Newton step it would take, `|H⁻¹ g|`, moves no free
/// parameter by more than this times its scale (`|p| + typical`).
const STATIONARY_TOL: f64 = 1e-6;

/// The data and settings of one fit: points in the wind frame, sorted.
pub(crate) struct Problem<'a> {
    /// Wind-frame lateral coordinate of each point, m.
    pub y: &'a [f64],
    /// Projection of the wind direction on the beam, `ê·d̂`: `v_los = c u`.
    pub c: &'a [f64],
    /// Measured LOS speeds, m/s (all finite).
    pub m: &'a [f64],
    pub gaussians: usize,
    pub loss: Loss,
    pub loss_scale: f64,
    pub lower: Params,
    pub upper: Params,
    /// Which parameters are estimated (U∞ may be given; N = 1 leaves the second Gaussian out).
    pub free: [bool; NP],
    /// Typical magnitude of each parameter (speed scale for U∞ and A, scan width for μ and
    /// σ): the step tolerance is relative to `|p| + typical`, so a centre near y = 0 converges.
    pub typical: Params,
    /// The upstream wake beside the own components ([`Upstream`]): centre `p[7]`, width
    /// `p[8]`, its amplitude tied to its width (`U∞ · area / σ_up`).
    pub upstream: Option<Upstream>,
}

pub(crate) struct Solution {
    pub p: Params,
    /// The IRLS normal matrix `Σ w J Jᵀ` at `p`, for the covariance.
    pub normal: Normal,
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
}

impl Problem<'_> {
    /// Model speed and its gradient with respect to the parameters at lateral position `y`:
    /// `U∞ − Σ A_j G_j`, or with an upstream wake `U∞ − comb(A₁ G₁, A₂ G₂)`.
    #[inline]
    pub fn model(&self, p: &Params, y: f64, grad: &mut Params) -> f64 {
        let mut u = p[0];
        grad[0] = 1.0;
        for j in 0..self.gaussians {
            let (a, mu, s) = (p[1 + 3 * j], p[2 + 3 * j], p[3 + 3 * j]);
            let d = y - mu;
            let e = (-0.5 * d * d / (s * s)).exp();
            u -= a * e;
            grad[1 + 3 * j] = -e;
            grad[2 + 3 * j] = -a * e * d / (s * s);
            grad[3 + 3 * j] = -a * e * d * d / (s * s * s);
        }
        if let Some(up) = &self.upstream {
            u = up.combine(p, y, u, grad);
        }
        u
    }

    /// Residual of point `i`: modelled minus measured LOS speed.
    #[inline]
    pub fn residual(&self, p: &Params, i: usize) -> f64 {
        let y = self.y[i];
        if self.upstream.is_some() {
            let mut grad = Params::zeros();
            return self.c[i] * self.model(p, y, &mut grad) - self.m[i];
        }
        let mut u = p[0];
        for j in 0..self.gaussians {
            let z = (y - p[2 + 3 * j]) / p[3 + 3 * j];
            u -= p[1 + 3 * j] * (-0.5 * z * z).exp();
        }
        self.c[i] * u - self.m[i]
    }

    /// Robust cost, the IRLS normal matrix `Σ w J Jᵀ` and gradient `Σ w r J` at `p`.
    fn normal_equations(&self, p: &Params, h: &mut Normal, g: &mut Params) -> f64 {
        h.fill(0.0);
        g.fill(0.0);
        let mut cost = 0.0;
        let mut jac = Params::zeros();
        for i in 0..self.y.len() {
            let u = self.model(p, self.y[i], &mut jac);
            jac *= self.c[i];
            let r = self.c[i] * u - self.m[i];
            cost += self.loss.rho(r, self.loss_scale);
            let w = self.loss.weight(r, self.loss_scale);
            // Only the lower triangle; mirrored once after the loop.
            for a in 0..NP {
                let wa = w * jac[a];
                g[a] += wa * r;
                for b in 0..=a {
                    h[(a, b)] += wa * jac[b];
                }
            }
        }
        h.fill_upper_triangle_with_lower_triangle();
        cost
    }

    fn clamp(&self, p: &Params) -> Params {
        Params::from_fn(|k, _| p[k].clamp(self.lower[k], self.upper[k]))
    }

    /// Minimises the robust cost from `start`, at most `max_iterations` accepted steps.
    pub fn solve(&self, start: &Params, max_iterations: usize) -> Solution {
        let mut p = self.clamp(start);
        let (mut h, mut g) = (Normal::zeros(), Params::zeros());
        let mut cost = self.normal_equations(&p, &mut h, &mut g);
        let (mut h_new, mut g_new) = (Normal::zeros(), Params::zeros());
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let mut converged = false;
        let (mut stall_reference, mut stalled) = (cost, false);
        while iterations < max_iterations && cost.is_finite() {
            if cost <= EXACT_FIT * self.y.len() as f64 {
                // Residuals at rounding level: nothing left to reduce.
                converged = true;
                break;
            }
            let mut a = h;
            let mut rhs = -g;
            let diag_max = (0..NP).map(|k| h[(k, k)]).fold(0.0, f64::max);
            for k in 0..NP {
                let pinned_low = p[k] <= self.lower[k] && g[k] > 0.0;
                let pinned_high = p[k] >= self.upper[k] && g[k] < 0.0;
                if !self.free[k] || pinned_low || pinned_high {
                    a.row_mut(k).fill(0.0);
                    a.column_mut(k).fill(0.0);
                    a[(k, k)] = 1.0;
                    rhs[k] = 0.0;
                } else {
                    // Marquardt's scaling, floored so a vanishing amplitude (whose μ and σ
                    // then have no gradient) cannot make the system singular.
                    a[(k, k)] += lambda * h[(k, k)].max(1e-12 * diag_max.max(1e-300));
                }
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                if lambda > LAMBDA_MAX {
                    // No step can be computed: the start failed, it did not converge.
                    break;
                }
                continue;
            };
            let step = chol.solve(&rhs);
            let trial = self.clamp(&(p + step));
            let trial_cost = self.normal_equations(&trial, &mut h_new, &mut g_new);
            if trial_cost.is_finite() && trial_cost < cost {
                iterations += 1;
                let small_step = (0..NP)
                    .all(|k| (trial[k] - p[k]).abs() <= X_TOL * (p[k].abs() + self.typical[k]));
                let small_decrease = cost - trial_cost <= F_TOL * cost;
                p = trial;
                cost = trial_cost;
                std::mem::swap(&mut h, &mut h_new);
                std::mem::swap(&mut g, &mut g_new);
                lambda = (lambda / 3.0).max(1e-12);
                if iterations % STALL_STEPS == 0 {
                    stalled = stall_reference - cost <= STALL_TOL * stall_reference;
                    stall_reference = cost;
                }
                if small_step || small_decrease || stalled {
                    converged = true;
                    break;
                }
            } else {
                lambda *= 4.0;
                if lambda > LAMBDA_MAX {
                    // Even a vanishing gradient step raises the cost: a stationary point at
                    // machine precision only if the projected gradient is negligible there;
                    // otherwise the iteration is stuck, which is not convergence (issue 13).
                    converged = self.stationary(&p, &h, &g);
                    break;
                }
            }
        }
        Solution {
            p,
            normal: h,
            cost,
            iterations,
            converged,
        }
    }

    /// Whether `p` is a stationary point of the cost: the undamped step over the free,
    /// unpinned parameters (normal matrix `h`, gradient `g` at `p`) is negligible against each
    /// parameter's scale. A singular normal matrix there is not stationary evidence.
    fn stationary(&self, p: &Params, h: &Normal, g: &Params) -> bool {
        let mut a = *h;
        let mut rhs = -g;
        for k in 0..NP {
            let pinned =
                (p[k] <= self.lower[k] && g[k] > 0.0) || (p[k] >= self.upper[k] && g[k] < 0.0);
            if !self.free[k] || pinned {
                a.row_mut(k).fill(0.0);
                a.column_mut(k).fill(0.0);
                a[(k, k)] = 1.0;
                rhs[k] = 0.0;
            }
        }
        // The solver's floor on the diagonal: a component of zero amplitude leaves its centre
        // and width without gradient, and they take no step rather than make `a` singular.
        let diag_max = (0..NP).map(|k| h[(k, k)]).fold(0.0, f64::max);
        for k in 0..NP {
            a[(k, k)] += 1e-12 * diag_max.max(1e-300);
        }
        let Some(step) = a.cholesky().map(|c| c.solve(&rhs)) else {
            return false;
        };
        (0..NP).all(|k| step[k].abs() <= STATIONARY_TOL * (p[k].abs() + self.typical[k]))
    }

    /// Covariance of the free parameters at the solution: `s² (Σ w J Jᵀ)⁻¹` with
    /// `s² = Σ w r² / (m − n_free)`, and which free parameters it cannot determine: the centre
    /// and width of a component of zero amplitude have no gradient. Rows of fixed and
    /// undetermined parameters are zero. `None` if the rest is singular too.
    pub fn covariance(&self, sol: &Solution) -> Option<(Normal, [bool; NP])> {
        let (p, mut h) = (&sol.p, sol.normal);
        let mut undetermined = [false; NP];
        for j in 0..self.gaussians {
            if p[1 + 3 * j] == 0.0 {
                undetermined[2 + 3 * j] = self.free[2 + 3 * j];
                undetermined[3 + 3 * j] = self.free[3 + 3 * j];
            }
        }
        let used = |k: usize| self.free[k] && !undetermined[k];
        let n_used = (0..NP).filter(|&k| used(k)).count();
        let dof = self.y.len().checked_sub(n_used).filter(|&d| d > 0)?;
        let s2 = (0..self.y.len())
            .map(|i| {
                let r = self.residual(p, i);
                self.loss.weight(r, self.loss_scale) * r * r
            })
            .sum::<f64>()
            / dof as f64;
        for k in (0..NP).filter(|&k| !used(k)) {
            h.row_mut(k).fill(0.0);
            h.column_mut(k).fill(0.0);
            h[(k, k)] = 1.0;
        }
        let mut cov = h.try_inverse()?;
        for k in (0..NP).filter(|&k| !used(k)) {
            cov.row_mut(k).fill(0.0);
            cov.column_mut(k).fill(0.0);
        }
        Some((cov * s2, undetermined))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One Gaussian on 21 noise-free points, U∞ free.
    fn with_problem<T>(f: impl FnOnce(&Problem<'_>, &Params) -> T) -> T {
        let truth = Params::from_column_slice(&[8.0, 3.0, 10.0, 40.0, 0.0, 0.0, 1.0, 0.0, 1.0]);
        let y: Vec<f64> = (0..21).map(|k| -200.0 + 20.0 * k as f64).collect();
        let c = vec![1.0; y.len()];
        let m: Vec<f64> = y
            .iter()
            .map(|&y| 8.0 - 3.0 * (-0.5 * ((y - 10.0) / 40.0f64).powi(2)).exp())
            .collect();
        let mut free = [false; NP];
        free[..4].fill(true);
        let problem = Problem {
            y: &y,
            c: &c,
            m: &m,
            gaussians: 1,
            loss: Loss::Linear,
            loss_scale: 0.25,
            lower: Params::from_column_slice(&[0.0, 0.0, -200.0, 5.0, 0.0, -200.0, 5.0, 0.0, 1.0]),
            upper: Params::from_column_slice(&[
                12.0, 12.0, 200.0, 400.0, 12.0, 200.0, 400.0, 0.0, 1.0,
            ]),
            free,
            typical: Params::from_column_slice(&[
                12.0, 12.0, 400.0, 400.0, 12.0, 400.0, 400.0, 1.0, 1.0,
            ]),
            upstream: None,
        };
        f(&problem, &truth)
    }

    #[test]
    fn the_truth_is_stationary_and_a_point_beside_it_is_not() {
        with_problem(|problem, truth| {
            let (mut h, mut g) = (Normal::zeros(), Params::zeros());
            problem.normal_equations(truth, &mut h, &mut g);
            assert!(problem.stationary(truth, &h, &g));
            let mut off = *truth;
            off[2] += 15.0;
            problem.normal_equations(&off, &mut h, &mut g);
            assert!(
                !problem.stationary(&off, &h, &g),
                "15 m off the centre is no stationary point, so a stop there is no convergence"
            );
        });
    }

    #[test]
    fn a_start_that_cannot_move_is_not_converged() {
        // Zero iterations allowed: the solver stops at the start, which is not a solution.
        with_problem(|problem, truth| {
            let mut start = *truth;
            start[2] += 60.0;
            let sol = problem.solve(&start, 0);
            assert!(!sol.converged);
            assert!(problem.solve(&start, 200).converged);
        });
    }
}
