//! Gaussian wake-pattern fitting through the lidar measurement equation (paper Eqs. 8–10).
//!
//! The model lives in the **wind frame relative to the lidar**: `x'` along the mean wind, `y'`
//! to its left, `z` up. With the wind at angle `δ` to the lidar x-axis (counter-clockwise, see
//! [`crate::wind_angle_in_lidar_frame_deg`]; `δ = −yaw`), the wind-frame unit vector in the
//! lidar frame is `ê = (cos δ, sin δ, 0)`, a focus point `p` (lidar frame) has lateral wind-frame
//! coordinate `y' = −x sin δ + y cos δ`, and Eq. 8 with `(u, v, w) = u(y') ê` becomes
//! `v_los = u(y') (ê · p)/|p|`. The fit minimises `Σ ρ(v_los,model − v_los,measured)`.

mod loss;
mod solver;
mod start;
mod upstream;

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

pub use loss::Loss;
use solver::{NP, Params, Problem};
use start::StartBuffers;
pub use upstream::Superposition;

use crate::centre::CentreRule;
use crate::error::FitError;
use crate::wake_model::{Gaussian, MAX_GAUSSIANS, WakeProfile};

/// A beam sees the wind when `|cos(beam, wind)|` is at least this (the beam within 78.5° of
/// the wind, or of the wind reversed): its LOS speed can be turned into an along-wind speed for
/// the starting guesses, with the noise amplified at most 5×. Beams below it still enter the
/// fit, through the measurement equation, but at least as many points as the model needs must
/// see the wind ([`FitError::BeamsAcrossWind`]).
const MIN_PROJECTION: f64 = 0.2;
/// Lateral positions closer than this fraction of `sigma_min_m` count as one (they sample even
/// the narrowest allowed wake at the same speed to within 0.1 %).
const LATERAL_RESOLUTION_PER_SIGMA_MIN: f64 = 1e-3;

/// The free-stream speed U∞: estimated with the wake, or given (e.g. from the nacelle
/// anemometer or an upstream lidar).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FreeStream {
    /// Fit U∞ with the deficits.
    #[default]
    Estimate,
    /// Hold U∞ at this value, m/s.
    Given(f64),
}

/// Settings of a [`Fitter`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitConfig {
    /// Gaussian components N, 1 or 2.
    pub gaussians: usize,
    /// Loss on the LOS residuals.
    pub loss: Loss,
    /// Scale `k` of the robust losses, m/s: residuals beyond it are downweighted.
    pub loss_scale_mps: f64,
    /// Lower bound on each σ, m (0.05 D by default).
    pub sigma_min_m: f64,
    /// Upper bound on each σ, m (2 D by default).
    pub sigma_max_m: f64,
    /// U∞ estimated or given.
    pub free_stream: FreeStream,
    /// Which component [`WakeFit::wake_centre_m`] reports, among the detectable ones (the
    /// weighted mean when none is detectable).
    pub centre_rule: CentreRule,
    /// The expected wake position (wind-frame lateral position relative to the lidar, m): the
    /// reference of the nearest rules ([`CentreRule::NearestSetpoint`], and
    /// [`CentreRule::Tracking`], whose previous estimate a caller of single fits holds and
    /// gives here); needed by them, unused by the others.
    #[serde(default)]
    pub expected_m: Option<f64>,
    /// Accepted Levenberg–Marquardt steps per start.
    pub max_iterations: usize,
    /// Start from the previous fit first, and keep it if it converges to a detectable wake.
    pub warm_start: bool,
    /// A wake is detected when the fitted profile's deficit across the scan exceeds
    /// `detection_factor × noise` (noise: 1.4826 × the median absolute residual) and
    /// `detection_factor` times its own standard error.
    pub detection_factor: f64,
    /// ... and also exceeds this absolute floor, m/s.
    pub min_deficit_mps: f64,
    /// How the own wake and the upstream wake combine when a background is given
    /// ([`Fitter::fit_los_with_background`]): the wake model's superposition.
    #[serde(default)]
    pub superposition: Superposition,
    /// With a background: how far the upstream wake's centre may move from the predicted one,
    /// as a fraction of its predicted width, in [0, 1] (meander; module `upstream`).
    #[serde(default = "default_upstream_shift_fraction")]
    pub upstream_shift_fraction: f64,
    /// With a background: the narrowest the upstream wake may be, as a fraction of its
    /// predicted width, in (0, 1] (a meandering wake is narrower than its time mean, with the
    /// same integral; 1 keeps the predicted width). Default 0.5: under a meander of standard
    /// deviation σₘ a scan sees the width σ √(1 − (σₘ/σ)²), which a wake 10–17 D downstream
    /// takes to 0.6–0.75 σ (docs/lidar-fit.md); 0.5 is where the meandering frame of
    /// wake-dyn-sim stops narrowing (σₘ ≥ 0.87 σ).
    #[serde(default = "default_upstream_min_width_fraction")]
    pub upstream_min_width_fraction: f64,
}

fn default_upstream_shift_fraction() -> f64 {
    0.25
}

fn default_upstream_min_width_fraction() -> f64 {
    0.5
}

impl FitConfig {
    /// Defaults for a rotor of diameter `rotor_diameter_m`: N = 2, plain least squares as in
    /// the paper, σ in [0.05 D, 2 D], U∞ estimated, weighted-mean centre, warm start on.
    pub fn for_rotor(rotor_diameter_m: f64) -> Self {
        FitConfig {
            gaussians: 2,
            loss: Loss::Linear,
            loss_scale_mps: 0.25,
            sigma_min_m: 0.05 * rotor_diameter_m,
            sigma_max_m: 2.0 * rotor_diameter_m,
            free_stream: FreeStream::Estimate,
            centre_rule: CentreRule::WeightedMean,
            expected_m: None,
            max_iterations: 200,
            warm_start: true,
            detection_factor: 4.0,
            min_deficit_mps: 0.05,
            superposition: Superposition::RootSumSquare,
            upstream_shift_fraction: default_upstream_shift_fraction(),
            upstream_min_width_fraction: default_upstream_min_width_fraction(),
        }
    }

    fn validate(&self) -> Result<(), FitError> {
        let bad = |field, value: f64, expected| {
            Err(FitError::InvalidConfig {
                field,
                value,
                expected,
            })
        };
        if !(1..=MAX_GAUSSIANS).contains(&self.gaussians) {
            return bad("gaussians", self.gaussians as f64, "1 or 2");
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.loss_scale_mps) {
            return bad("loss_scale_mps", self.loss_scale_mps, "finite and > 0");
        }
        if !positive(self.sigma_min_m) {
            return bad("sigma_min_m", self.sigma_min_m, "finite and > 0");
        }
        if !(self.sigma_max_m.is_finite() && self.sigma_max_m > self.sigma_min_m) {
            return bad("sigma_max_m", self.sigma_max_m, "finite and > sigma_min_m");
        }
        if let FreeStream::Given(u) = self.free_stream
            && !positive(u)
        {
            return bad("free_stream", u, "finite and > 0 m/s");
        }
        match self.expected_m {
            Some(x) if !x.is_finite() => return bad("expected_m", x, "finite"),
            None if self.centre_rule.needs_expected() => {
                return bad(
                    "expected_m",
                    f64::NAN,
                    "a position: the nearest centre rules need one",
                );
            }
            _ => {}
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "at least 1");
        }
        if !(self.detection_factor.is_finite() && self.detection_factor >= 0.0) {
            return bad("detection_factor", self.detection_factor, "finite and >= 0");
        }
        if !positive(self.min_deficit_mps) {
            return bad("min_deficit_mps", self.min_deficit_mps, "finite and > 0");
        }
        if !(0.0..=1.0).contains(&self.upstream_shift_fraction) {
            return bad(
                "upstream_shift_fraction",
                self.upstream_shift_fraction,
                "in [0, 1]",
            );
        }
        if !(self.upstream_min_width_fraction > 0.0 && self.upstream_min_width_fraction <= 1.0) {
            return bad(
                "upstream_min_width_fraction",
                self.upstream_min_width_fraction,
                "in (0, 1]",
            );
        }
        Ok(())
    }

    fn free(&self) -> [bool; NP] {
        let mut free = [false; NP];
        free[0] = matches!(self.free_stream, FreeStream::Estimate);
        for f in &mut free[1..1 + 3 * self.gaussians] {
            *f = true;
        }
        free
    }
}

/// Standard errors (one standard deviation) of the fitted parameters, from the Jacobian at
/// the solution: `cov = s² (Jᵀ W J)⁻¹`, `s² = Σ w r² / (m − p)`. Zero for a given U∞.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StdErrors {
    /// U∞, m/s.
    pub u_inf_mps: f64,
    /// Per component: amplitude (m/s), centre (m), width (m).
    pub components: [Gaussian; MAX_GAUSSIANS],
    /// The weighted-mean centre, propagated through its gradient, m.
    pub weighted_centre_m: f64,
}

/// A successful wake fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WakeFit {
    /// The fitted profile; components sorted by amplitude, deepest first.
    pub profile: WakeProfile,
    /// The wake centre chosen by [`FitConfig::centre_rule`], wind-frame lateral position
    /// relative to the lidar, m.
    pub wake_centre_m: f64,
    /// The amplitude-weighted mean of the component centres (paper Eq. 3 without 1/N), m.
    pub weighted_centre_m: f64,
    /// Parameter standard errors; `None` when the normal matrix is singular. The centre and
    /// width of a component whose amplitude is zero are undetermined: NaN.
    pub std_errors: Option<StdErrors>,
    /// Root-mean-square residual of the LOS speeds (of `u` for a profile fit), m/s.
    pub rmse_mps: f64,
    /// Coefficient of determination of the measured speeds.
    pub r_squared: f64,
    /// Finite measurements used.
    pub valid_points: usize,
    /// Levenberg–Marquardt steps of the start that won.
    pub iterations: usize,
    /// Starts tried.
    pub starts: usize,
    /// True when the previous fit's start was kept.
    pub warm_started: bool,
    /// The upstream wake beside the own one, fitted ([`Fitter::fit_los_with_background`]);
    /// `None` without a background.
    #[serde(default)]
    pub upstream: Option<Gaussian>,
}

/// A reusable wake fitter: holds its settings, the previous estimate for warm starts, and every
/// buffer a fit needs, so fitting scan after scan allocates nothing once the buffers have
/// grown to the scan size.
#[derive(Debug, Clone)]
pub struct Fitter {
    config: FitConfig,
    raw_y: Vec<f64>,
    raw_c: Vec<f64>,
    raw_m: Vec<f64>,
    /// Per valid point: the background deficit fraction (empty without one).
    raw_b: Vec<f64>,
    order: Vec<usize>,
    y: Vec<f64>,
    c: Vec<f64>,
    m: Vec<f64>,
    u_hat: Vec<f64>,
    /// With a background: the sorted background, the starts' own profile, and the predicted
    /// deficit's fit (unit beams, its speeds).
    b: Vec<f64>,
    u_own: Vec<f64>,
    ones: Vec<f64>,
    b_speed: Vec<f64>,
    abs_residual: Vec<f64>,
    start: StartBuffers,
    previous: Option<Params>,
}

impl Fitter {
    /// A fitter with validated settings.
    pub fn new(config: FitConfig) -> Result<Self, FitError> {
        config.validate()?;
        Ok(Fitter {
            config,
            raw_y: Vec::new(),
            raw_c: Vec::new(),
            raw_m: Vec::new(),
            raw_b: Vec::new(),
            order: Vec::new(),
            y: Vec::new(),
            c: Vec::new(),
            m: Vec::new(),
            u_hat: Vec::new(),
            b: Vec::new(),
            u_own: Vec::new(),
            ones: Vec::new(),
            b_speed: Vec::new(),
            abs_residual: Vec::new(),
            start: StartBuffers::default(),
            previous: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> &FitConfig {
        &self.config
    }

    /// Forgets the previous estimate: the next fit is a cold multi-start.
    pub fn reset_warm_start(&mut self) {
        self.previous = None;
    }

    /// Sets the warm start explicitly (e.g. from a model prediction), or clears it.
    pub fn set_warm_start(&mut self, fit: Option<&WakeProfile>) {
        self.previous = fit.map(profile_to_params);
    }

    /// Fits LOS measurements: focus points in the lidar frame (m), their measured speeds
    /// (m/s; NaN marks a dropout), and the wind angle in the lidar frame (degrees, `−yaw`).
    pub fn fit_los(
        &mut self,
        focus_points_lidar_m: &[Point3<f64>],
        vlos_mps: &[f64],
        wind_angle_deg: f64,
    ) -> Result<WakeFit, FitError> {
        self.fit_los_with_background(focus_points_lidar_m, vlos_mps, wind_angle_deg, None)
    }

    /// [`Fitter::fit_los`] beside a predicted upstream wake: `background_deficit` gives, per
    /// focus point, the deficit the *other* turbines' wakes are expected to cause there, as a
    /// fraction of the free stream in [0, 1) (a wake model's time-mean prediction for the
    /// upstream turbines' yaws). The fit then has one component for the own wake and one for
    /// the upstream wake: the predicted deficit's Gaussian, free to move by up to its width and
    /// to narrow to half of it with its integral fixed (how a meandering wake differs from its
    /// time mean), combined with the own wake by [`FitConfig::superposition`] (module
    /// `upstream` says why). The reported profile is the own wake alone (one component),
    /// [`WakeFit::upstream`] the fitted upstream wake. A background that is nowhere deeper than
    /// `min_deficit_mps` over the fastest speed, or `None`, is [`Fitter::fit_los`].
    pub fn fit_los_with_background(
        &mut self,
        focus_points_lidar_m: &[Point3<f64>],
        vlos_mps: &[f64],
        wind_angle_deg: f64,
        background_deficit: Option<&[f64]>,
    ) -> Result<WakeFit, FitError> {
        if focus_points_lidar_m.is_empty() {
            return Err(FitError::EmptyScan);
        }
        check_lengths("vlos_mps", focus_points_lidar_m.len(), vlos_mps.len())?;
        if let Some(b) = background_deficit {
            check_lengths("background_deficit", focus_points_lidar_m.len(), b.len())?;
            for (index, &value) in b.iter().enumerate() {
                if !value.is_finite() {
                    return Err(FitError::NonFinite {
                        field: "background_deficit",
                        index,
                        value,
                    });
                }
                if !(0.0..1.0).contains(&value) {
                    return Err(FitError::BackgroundOutOfRange { index, value });
                }
            }
        }
        if !wind_angle_deg.is_finite() {
            return Err(FitError::NonFinite {
                field: "wind_angle_deg",
                index: 0,
                value: wind_angle_deg,
            });
        }
        let (sin, cos) = wind_angle_deg.to_radians().sin_cos();
        self.clear_raw();
        for (index, (p, &v)) in focus_points_lidar_m.iter().zip(vlos_mps).enumerate() {
            if let Some(&value) = p.coords.iter().find(|c| !c.is_finite()) {
                return Err(FitError::NonFinite {
                    field: "focus_points_lidar_m",
                    index,
                    value,
                });
            }
            let f = p.coords.norm();
            if f == 0.0 {
                return Err(FitError::ZeroFocalDistance { index });
            }
            if v.is_finite() {
                self.raw_y.push(-p.x * sin + p.y * cos);
                self.raw_c.push((p.x * cos + p.y * sin) / f);
                self.raw_m.push(v);
                if let Some(b) = background_deficit {
                    self.raw_b.push(b[index]);
                }
            }
        }
        self.fit_prepared(wind_angle_deg)
    }

    /// Fits an already reconstructed profile `u(y)` (m/s at lateral positions `y_m`, m; NaN
    /// speeds are dropouts): the measurement equation with `v_los = u`.
    pub fn fit_profile(&mut self, y_m: &[f64], u_mps: &[f64]) -> Result<WakeFit, FitError> {
        if y_m.is_empty() {
            return Err(FitError::EmptyScan);
        }
        check_lengths("u_mps", y_m.len(), u_mps.len())?;
        self.clear_raw();
        for (index, (&y, &u)) in y_m.iter().zip(u_mps).enumerate() {
            if !y.is_finite() {
                return Err(FitError::NonFinite {
                    field: "y_m",
                    index,
                    value: y,
                });
            }
            if u.is_finite() {
                self.raw_y.push(y);
                self.raw_c.push(1.0);
                self.raw_m.push(u);
            }
        }
        // A reconstructed profile is measured along the wind: angle 0, every projection 1.
        self.fit_prepared(0.0)
    }

    fn clear_raw(&mut self) {
        self.raw_y.clear();
        self.raw_c.clear();
        self.raw_m.clear();
        self.raw_b.clear();
    }

    /// Checks that the valid points can determine the model, sorts them (so the result does
    /// not depend on their order), builds the bounds and starts, runs the solver and checks the
    /// outcome.
    fn fit_prepared(&mut self, wind_angle_deg: f64) -> Result<WakeFit, FitError> {
        let cfg = self.config;
        let free = cfg.free();
        let n_free = free.iter().filter(|&&f| f).count();
        let valid = self.raw_y.len();
        let required = n_free + 3;
        if valid < required {
            return Err(FitError::TooFewValidPoints { valid, required });
        }
        self.check_geometry(n_free, required, wind_angle_deg)?;
        self.order.clear();
        self.order.extend(0..valid);
        let (ry, rc, rm) = (&self.raw_y, &self.raw_c, &self.raw_m);
        self.order.sort_unstable_by(|&a, &b| {
            ry[a]
                .total_cmp(&ry[b])
                .then(rc[a].total_cmp(&rc[b]))
                .then(rm[a].total_cmp(&rm[b]))
        });
        self.y.clear();
        self.c.clear();
        self.m.clear();
        self.u_hat.clear();
        let mut u_scale: f64 = 0.0;
        for &i in &self.order {
            let (c, m) = (rc[i], rm[i]);
            self.y.push(ry[i]);
            self.c.push(c);
            self.m.push(m);
            // A beam looking against the wind (c < 0) reconstructs u as well as one looking
            // along it: v_los = c u either way.
            let u = if c.abs() >= MIN_PROJECTION {
                m / c
            } else {
                f64::NAN
            };
            self.u_hat.push(u);
            u_scale = u_scale.max(m.abs() / c.abs().max(MIN_PROJECTION));
        }
        let (y_min, y_max) = (self.y[0], self.y[valid - 1]);
        let u_given = match cfg.free_stream {
            FreeStream::Given(u) => Some(u),
            FreeStream::Estimate => None,
        };
        // A deficit cannot exceed the free stream (u ≥ 0), which cannot much exceed the fastest
        // reconstructed speed: both are bounded by 1.5 × that speed.
        let u_hi = 1.5 * u_scale.max(u_given.unwrap_or(0.0));
        if !self.raw_b.is_empty() {
            self.b.clear();
            self.b.extend(self.order.iter().map(|&i| self.raw_b[i]));
            let floor = cfg.min_deficit_mps / u_scale.max(f64::MIN_POSITIVE);
            if let Some(g) = upstream::predicted_gaussian(
                &self.y,
                &self.b,
                (cfg.sigma_min_m, cfg.sigma_max_m),
                floor,
                &mut self.ones,
                &mut self.b_speed,
            ) {
                return self.fit_beside_upstream(g, u_given, u_hi);
            }
        }
        // No upstream wake: its centre and width pinned (unused).
        let (lower, upper) = bounds(&cfg, u_given, u_hi, (y_min, y_max), [0.0, 0.0, 1.0, 1.0]);
        let problem = Problem {
            y: &self.y,
            c: &self.c,
            m: &self.m,
            gaussians: cfg.gaussians,
            loss: cfg.loss,
            loss_scale: cfg.loss_scale_mps,
            lower,
            upper,
            free,
            typical: Params::from_column_slice(&[
                u_hi,
                u_hi,
                y_max - y_min,
                y_max - y_min,
                u_hi,
                y_max - y_min,
                y_max - y_min,
                1.0,
                1.0,
            ]),
            upstream: None,
        };

        if let Some((fit, _)) = warm_fit(
            &problem,
            &cfg,
            u_given,
            &mut self.previous,
            &mut self.abs_residual,
        ) {
            return Ok(fit);
        }

        let starts = self.start.starts(
            &self.y,
            &self.u_hat,
            cfg.gaussians,
            u_given,
            (cfg.sigma_min_m, cfg.sigma_max_m),
        );
        let mut best: Option<solver::Solution> = None;
        let mut keep_best = |sol: solver::Solution| {
            if sol.converged && best.as_ref().is_none_or(|b| sol.cost < b.cost) {
                best = Some(sol);
            }
        };
        for start in &starts.points[..starts.count] {
            keep_best(problem.solve(start, cfg.max_iterations));
        }
        let mut tried = starts.count;
        if cfg.gaussians == 2 {
            // Greedy start: one Gaussian first, then a second at the residual's deepest dip.
            let mut single_free = free;
            single_free[4..].fill(false);
            let single = Problem {
                gaussians: 1,
                free: single_free,
                ..problem
            };
            let first = self.start.starts(
                &self.y,
                &self.u_hat,
                1,
                u_given,
                (cfg.sigma_min_m, cfg.sigma_max_m),
            );
            let one = single.solve(&first.points[0], cfg.max_iterations);
            let (greedy, count) = self.start.residual_starts(
                &self.y,
                &self.u_hat,
                &one.p,
                (cfg.sigma_min_m, cfg.sigma_max_m),
            );
            for start in &greedy[..count] {
                keep_best(problem.solve(start, cfg.max_iterations));
            }
            tried += count;
            // Global start: the best placement of both wakes on a grid over the scan.
            if let Some(start) = self.start.grid_start(
                &self.y,
                &self.c,
                &self.m,
                u_given,
                (cfg.sigma_min_m, cfg.sigma_max_m),
            ) {
                keep_best(problem.solve(&start, cfg.max_iterations));
                tried += 1;
            }
        }
        let Some(sol) = best else {
            return Err(FitError::DidNotConverge {
                iterations: cfg.max_iterations,
                starts: tried,
            });
        };
        let fit = finish(&problem, &cfg, &sol, tried, false, &mut self.abs_residual)?;
        self.previous = Some(sol.p);
        Ok(fit)
    }
}

impl Fitter {
    /// The degenerate geometries, each a typed outcome naming its numbers: too few valid points
    /// whose beam sees the wind ([`FitError::BeamsAcrossWind`]), or those points at too few
    /// distinct lateral positions across it ([`FitError::TooFewLateralPositions`]). Allocates
    /// nothing: `u_hat` is scratch here, refilled after the sort.
    fn check_geometry(
        &mut self,
        n_free: usize,
        required: usize,
        wind_angle_deg: f64,
    ) -> Result<(), FitError> {
        let mut max_projection: f64 = 0.0;
        self.u_hat.clear();
        for (&y, &c) in self.raw_y.iter().zip(&self.raw_c) {
            max_projection = max_projection.max(c.abs());
            if c.abs() >= MIN_PROJECTION {
                self.u_hat.push(y);
            }
        }
        let usable = self.u_hat.len();
        if usable < required {
            return Err(FitError::BeamsAcrossWind {
                usable,
                required,
                max_projection,
                threshold: MIN_PROJECTION,
                wind_angle_deg,
            });
        }
        // Lateral positions of the usable points, sorted; a model of p parameters through
        // fewer than p + 1 positions is fitted exactly or not determined at all.
        self.u_hat.sort_unstable_by(f64::total_cmp);
        let resolution = LATERAL_RESOLUTION_PER_SIGMA_MIN * self.config.sigma_min_m;
        let mut distinct = 1;
        let mut last = self.u_hat[0];
        for &y in &self.u_hat[1..] {
            if y - last > resolution {
                distinct += 1;
                last = y;
            }
        }
        let positions_required = n_free + 1;
        if distinct < positions_required {
            return Err(FitError::TooFewLateralPositions {
                distinct,
                required: positions_required,
                span_m: self.u_hat[usable - 1] - self.u_hat[0],
            });
        }
        Ok(())
    }
}

/// The fit from the previous solution, if warm starts are on, there is one, and it converges
/// to an accepted fit (then it becomes the previous solution); with the solution's parameters.
fn warm_fit(
    problem: &Problem<'_>,
    cfg: &FitConfig,
    u_given: Option<f64>,
    previous: &mut Option<Params>,
    abs_residual: &mut Vec<f64>,
) -> Option<(WakeFit, Params)> {
    let mut start = previous.filter(|_| cfg.warm_start)?;
    if let Some(u) = u_given {
        start[0] = u;
    }
    let sol = problem.solve(&start, cfg.max_iterations);
    if !sol.converged {
        return None;
    }
    let fit = finish(problem, cfg, &sol, 1, true, abs_residual).ok()?;
    *previous = Some(sol.p);
    Some((fit, sol.p))
}

/// The bounds `(lower, upper)` of `[U∞, A₁, μ₁, σ₁, A₂, μ₂, σ₂, μ_up, σ_up]`: U∞ given or in
/// `[0, u_hi]`, amplitudes in `[0, u_hi]`, centres across the scan `y_span_m`, widths within
/// the settings, the upstream wake's `[μ_lo, μ_hi, σ_lo, σ_hi]`.
fn bounds(
    cfg: &FitConfig,
    u_given: Option<f64>,
    u_hi: f64,
    y_span_m: (f64, f64),
    upstream: [f64; 4],
) -> (Params, Params) {
    let (y_min, y_max) = y_span_m;
    let [mu_lo, mu_hi, s_lo, s_hi] = upstream;
    let (w_lo, w_hi) = (cfg.sigma_min_m, cfg.sigma_max_m);
    (
        Params::from_column_slice(&[
            u_given.unwrap_or(0.0),
            0.0,
            y_min,
            w_lo,
            0.0,
            y_min,
            w_lo,
            mu_lo,
            s_lo,
        ]),
        Params::from_column_slice(&[
            u_given.unwrap_or(u_hi),
            u_hi,
            y_max,
            w_hi,
            u_hi,
            y_max,
            w_hi,
            mu_hi,
            s_hi,
        ]),
    )
}

fn check_lengths(field: &'static str, expected: usize, found: usize) -> Result<(), FitError> {
    if expected == found {
        Ok(())
    } else {
        Err(FitError::LengthMismatch {
            field,
            expected,
            found,
        })
    }
}

fn profile_to_params(p: &WakeProfile) -> Params {
    let mut out = Params::zeros();
    out[0] = p.u_inf_mps;
    for (j, g) in p.components().iter().enumerate() {
        out[1 + 3 * j] = g.amplitude_mps;
        out[2 + 3 * j] = g.centre_m;
        out[3 + 3 * j] = g.sigma_m;
    }
    out
}

/// Turns a converged solution into a [`WakeFit`], or the "no wake" outcome.
fn finish(
    problem: &Problem<'_>,
    cfg: &FitConfig,
    sol: &solver::Solution,
    starts: usize,
    warm_started: bool,
    abs_residual: &mut Vec<f64>,
) -> Result<WakeFit, FitError> {
    let p = &sol.p;
    let n = problem.y.len();
    let mut profile = WakeProfile {
        u_inf_mps: p[0],
        components: [Gaussian::default(); MAX_GAUSSIANS],
        gaussians: cfg.gaussians,
    };
    // Components deepest first; `slot[j]` remembers where each came from, for the errors.
    let mut slot = [0usize, 1];
    if cfg.gaussians == 2 && p[4] > p[1] {
        slot = [1, 0];
    }
    for (j, &s) in slot[..cfg.gaussians].iter().enumerate() {
        profile.components[j] = Gaussian {
            amplitude_mps: p[1 + 3 * s],
            centre_m: p[2 + 3 * s],
            sigma_m: p[3 + 3 * s],
        };
    }

    let (mut ss_res, mut mean) = (0.0, 0.0);
    abs_residual.clear();
    for i in 0..n {
        let r = problem.residual(p, i);
        ss_res += r * r;
        abs_residual.push(r.abs());
        mean += problem.m[i];
    }
    // Noise level for detection: 1.4826 × the median absolute residual, the standard deviation
    // for Gaussian noise, but unmoved by the outliers a robust loss is there to ignore.
    let noise_mps = 1.4826 * *abs_residual.select_nth_unstable_by(n / 2, f64::total_cmp).1;
    mean /= n as f64;
    let ss_tot: f64 = problem.m.iter().map(|m| (m - mean).powi(2)).sum();
    let rmse_mps = (ss_res / n as f64).sqrt();
    let r_squared = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        0.0
    };

    // The deficit the scan actually shows: the fitted profile's range over the measured
    // positions. A Gaussian much wider than the scan can have a large A and yet be flat here,
    // and one in a gap between points (dropouts) shows nothing that was measured.
    let (mut u_lo, mut u_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y_lo, mut y_hi) = (0.0, 0.0);
    for &y in problem.y {
        let u = profile.speed_mps(y);
        if u < u_lo {
            (u_lo, y_lo) = (u, y);
        }
        if u > u_hi {
            (u_hi, y_hi) = (u, y);
        }
    }
    let deficit_mps = u_hi - u_lo;
    let threshold_mps = cfg.min_deficit_mps.max(cfg.detection_factor * noise_mps);
    let no_wake = |deficit_mps, threshold_mps| FitError::NoWakeDetected {
        deficit_mps,
        threshold_mps,
    };
    let Some(weighted_centre_m) = profile
        .weighted_centre_m()
        .filter(|_| deficit_mps > threshold_mps)
    else {
        return Err(no_wake(deficit_mps, threshold_mps));
    };

    let covariance = problem.covariance(sol);
    let std_errors = covariance.map(|(cov, undetermined)| {
        let total: f64 = profile.components().iter().map(|g| g.amplitude_mps).sum();
        // Gradient of Σ A μ / Σ A: ∂/∂A_j = (μ_j − ȳ)/ΣA, ∂/∂μ_j = A_j/ΣA.
        let mut grad = Params::zeros();
        for j in 0..cfg.gaussians {
            grad[1 + 3 * j] = (p[2 + 3 * j] - weighted_centre_m) / total;
            grad[2 + 3 * j] = p[1 + 3 * j] / total;
        }
        let sd = |k: usize| {
            if undetermined[k] {
                f64::NAN
            } else {
                cov[(k, k)].max(0.0).sqrt()
            }
        };
        let mut e = StdErrors {
            u_inf_mps: sd(0),
            components: [Gaussian::default(); MAX_GAUSSIANS],
            weighted_centre_m: (grad.transpose() * cov * grad)[(0, 0)].max(0.0).sqrt(),
        };
        for (j, &s) in slot[..cfg.gaussians].iter().enumerate() {
            e.components[j] = Gaussian {
                amplitude_mps: sd(1 + 3 * s),
                centre_m: sd(2 + 3 * s),
                sigma_m: sd(3 + 3 * s),
            };
        }
        e
    });
    // The deficit must also be significant against its own standard error, that of the
    // difference of two fitted speeds: a Gaussian narrow enough to fit one noisy point shows
    // a deficit about as uncertain as that point. Fitted speeds stay well determined when the
    // parameters are not (e.g. two coincident components), so this is robust to degeneracy.
    if let Some((cov, _)) = &covariance {
        let (mut g_lo, mut g_hi) = (Params::zeros(), Params::zeros());
        problem.model(p, y_lo, &mut g_lo);
        problem.model(p, y_hi, &mut g_hi);
        let g = g_hi - g_lo;
        let se = (g.transpose() * cov * g)[(0, 0)].max(0.0).sqrt();
        if deficit_mps < cfg.detection_factor * se {
            return Err(no_wake(deficit_mps, cfg.detection_factor * se));
        }
    }
    // The same rule the estimator applies, among the detectable components; the caller's
    // expected position is also the previous estimate of the tracking rule.
    let expected_m = cfg.expected_m.unwrap_or(weighted_centre_m);
    let detectable = profile
        .components()
        .iter()
        .filter(|g| g.amplitude_mps >= threshold_mps)
        .map(|g| (g.centre_m, g.amplitude_mps));
    let wake_centre_m = cfg
        .centre_rule
        .pick(detectable, Some(weighted_centre_m), expected_m, expected_m)
        .unwrap_or(weighted_centre_m);

    Ok(WakeFit {
        profile,
        wake_centre_m,
        weighted_centre_m,
        std_errors,
        rmse_mps,
        r_squared,
        valid_points: n,
        iterations: sol.iterations,
        starts,
        warm_started,
        upstream: None,
    })
}
