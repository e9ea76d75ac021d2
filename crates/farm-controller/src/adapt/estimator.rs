//! The online estimator of the farm's direction offset `b` and deflection gain `k` from lidar
//! wake-centre estimates: an extended recursive least squares (the EKF of a constant parameter
//! pair) with exponential forgetting and a Gaussian prior at the model's values (b = 0, k = 1).
//!
//! The geometry (docs/farm-controller.md, "Model-adaptive feedforward"): a turbine with yaw `γ`
//! against its measured direction has the true yaw `γ − b`; its wake travels along the true
//! direction and sits `k·δ(γ − b)` to the left of it; in the measured-flow frame, `x` metres
//! downstream, that is
//!
//! ```text
//! y = x·tan b + k·δ(γ − b) / cos b
//! ```
//!
//! with `δ` the model's deflection at the scan distance (supplied by the caller through
//! [`DeflectionModel`]) and `b > 0` when the measured direction is clockwise of the true one.

use serde::{Deserialize, Serialize};

use crate::adapt::error::EstimatorError;
use crate::angle::wrap_180;
use crate::error::ConfigError;
use crate::pi::{check_non_negative, check_positive};

/// The estimator's settings. Every field has a default (`EstimatorConfig::default()`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Exponential forgetting time (s), > 0: data `t` seconds old weigh `exp(−t / T)`; without
    /// new data the information decays at that rate and the covariance grows toward the prior.
    /// The default, 1800 s, comes from the trade-off measured in docs/farm-controller.md
    /// (tracking lag ≈ 0.9 T, scatter ∝ 1/√T): the shortest forgetting time measured there
    /// that identifies both parameters of the synthetic 3×3 over offsets ±8° and gains
    /// 0.5–1.5 at the worst meander of the study (15 m over 60 s).
    pub forgetting_time_s: f64,
    /// Standard deviation (m) of the lidar estimates about the steady wake centre: meander and
    /// fit noise, modelled as a first-order (AR(1)) process; > 0. Default 12 m (the study's
    /// 10–15 m, issue 24).
    pub meander_std_m: f64,
    /// Correlation time (s) of that noise, ≥ 0: samples closer than this carry little new
    /// information. Default 30 s ("tens of seconds").
    pub meander_time_s: f64,
    /// Prior standard deviation of the offset (deg) about 0, > 0. Default 10°.
    pub prior_offset_std_deg: f64,
    /// Prior standard deviation of the gain about 1, > 0. Default 0.5.
    pub prior_gain_std: f64,
    /// The offset counts as determined once its posterior standard deviation is at most this
    /// (deg), > 0. Default 1°: a 1° error of the offset moves the re-optimised yaws by about 1°,
    /// which costs a small fraction of a percent near the optimum.
    pub max_offset_std_deg: f64,
    /// The gain counts as determined once its posterior standard deviation is at most this, > 0.
    /// Default 0.1.
    pub max_gain_std: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            forgetting_time_s: 1800.0,
            meander_std_m: 12.0,
            meander_time_s: 30.0,
            prior_offset_std_deg: 10.0,
            prior_gain_std: 0.5,
            max_offset_std_deg: 1.0,
            max_gain_std: 0.1,
        }
    }
}

impl EstimatorConfig {
    /// Checks every field; the error names the key (`estimator.<field>`) and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("estimator.forgetting_time_s", self.forgetting_time_s)?;
        check_positive("estimator.meander_std_m", self.meander_std_m)?;
        check_non_negative("estimator.meander_time_s", self.meander_time_s)?;
        check_positive("estimator.prior_offset_std_deg", self.prior_offset_std_deg)?;
        check_positive("estimator.prior_gain_std", self.prior_gain_std)?;
        check_positive("estimator.max_offset_std_deg", self.max_offset_std_deg)?;
        check_positive("estimator.max_gain_std", self.max_gain_std)?;
        Ok(())
    }
}

/// What one turbine contributes at an estimator update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeObservation {
    /// The turbine's yaw (deg, FLORIS sign) against the measured direction whose flow frame
    /// `wake_centre_m` is given in (for the study's lidar estimate, the hub's low-passed flow
    /// axis). NaN: no yaw known, the turbine is skipped; ±∞ is an error.
    pub yaw_deg: f64,
    /// The lidar wake-centre estimate (m): the lateral position y of the wake centre, to the left
    /// looking downwind, in the measured-flow frame, `scan_distance_m` downstream of the hub.
    /// `None` or a non-finite value: no estimate (a dropout, or a turbine without lidar).
    pub wake_centre_m: Option<f64>,
    /// Downstream distance of the estimate (m, along the measured flow), finite and > 0.
    pub scan_distance_m: f64,
}

impl WakeObservation {
    /// The estimate, if this observation can be used: a finite estimate and a known yaw.
    fn usable_estimate_m(&self) -> Option<f64> {
        self.wake_centre_m
            .filter(|y| y.is_finite() && !self.yaw_deg.is_nan())
    }
}

/// The model's deflection of one turbine's wake at the scan distance, at unit gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deflection {
    /// δ (m): the lateral deflection of the wake centre from the hub's downwind axis (y', left
    /// looking downwind; a positive yaw gives a negative δ), the quantity the deflection gain
    /// multiplies (wake-dyn-sim's `[plant] deflection_scale`).
    pub deflection_m: f64,
    /// dδ/dγ (m/deg) at the same yaw.
    pub slope_m_per_deg: f64,
}

/// The wake model's prediction, supplied by the caller (the orchestrator, with floris-core):
/// turbine `turbine`'s [`Deflection`] at its scan distance for the **true** yaw `true_yaw_deg`
/// (deg, FLORIS sign) at the current operating point. The estimator asks for it at the yaw
/// against the measured direction minus the current offset estimate, so the caller needs no
/// knowledge of the estimate. Any `FnMut(usize, f64) -> Deflection` is one.
pub trait DeflectionModel {
    /// δ and dδ/dγ of turbine `turbine` at the true yaw `true_yaw_deg`.
    fn deflection(&mut self, turbine: usize, true_yaw_deg: f64) -> Deflection;
}

impl<F: FnMut(usize, f64) -> Deflection> DeflectionModel for F {
    fn deflection(&mut self, turbine: usize, true_yaw_deg: f64) -> Deflection {
        self(turbine, true_yaw_deg)
    }
}

/// What the data determine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Identifiability {
    /// Both the offset and the gain are within their `max_*_std`.
    Identified,
    /// Only the offset is determined: the observed wakes carry (almost) no gain information —
    /// all observed turbines unyawed (their deflection δ(−b) is small), or the gain's
    /// information has decayed.
    OffsetOnly,
    /// Only the gain is determined (the offset's information has decayed or is missing).
    GainOnly,
    /// Neither parameter is determined, although the data determine one combination of them
    /// to within the thresholds, and the data's own information has a correlation of offset
    /// and gain of at least [`TRADE_OFF_CORRELATION`]: the observed turbines are all at one yaw
    /// level (or the second level weighs too little), where a change of the offset and a
    /// change of the gain move the wakes alike. Needs a second yaw level: an unyawed turbine
    /// with a lidar, or a yaw dither.
    TradeOff,
    /// Not enough data: start-up, or a long dropout.
    Undetermined,
}

/// The estimator's current estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Offset b (deg): the measured direction minus the direction the wakes travel (> 0: the
    /// measured direction is clockwise of the true one, as a positive vane bias).
    pub offset_deg: f64,
    /// Deflection gain k: the plant's wake deflection / the model's.
    pub deflection_gain: f64,
    /// Posterior standard deviation of the offset (deg), under the forgetting's model of how
    /// the parameters may change (it grows during dropouts). For constant parameters the
    /// estimate's actual scatter is about 1/√2 of this (docs/farm-controller.md).
    pub offset_std_deg: f64,
    /// Posterior standard deviation of the gain.
    pub gain_std: f64,
    /// Posterior correlation of offset and gain, in [−1, 1].
    pub correlation: f64,
    /// What the data determine.
    pub identifiability: Identifiability,
    /// Wake estimates used at the last update.
    pub observations: usize,
}

impl Estimate {
    /// Whether the offset is determined (`Identified` or `OffsetOnly`).
    pub fn offset_determined(&self) -> bool {
        matches!(
            self.identifiability,
            Identifiability::Identified | Identifiability::OffsetOnly
        )
    }

    /// Whether the gain is determined (`Identified` or `GainOnly`).
    pub fn gain_determined(&self) -> bool {
        matches!(
            self.identifiability,
            Identifiability::Identified | Identifiability::GainOnly
        )
    }
}

/// A symmetric 2×2 matrix over (offset in rad, gain): `[bb, bk, kk]`.
type Sym2 = [f64; 3];

/// |correlation| of the data's own information at and above which the data carry one
/// combination of offset and gain only ([`Identifiability::TradeOff`]).
pub const TRADE_OFF_CORRELATION: f64 = 0.99;

/// The model's value of (offset rad, gain).
const PRIOR_MEAN: [f64; 2] = [0.0, 1.0];

/// The estimator of the farm's shared (offset, deflection gain); see the module docs.
#[derive(Debug, Clone)]
pub struct OffsetGainEstimator {
    config: EstimatorConfig,
    /// The prior's information (diagonal: rad⁻², 1).
    prior_info: [f64; 2],
    /// The data's information, forgotten: Σ w·JᵀJ/R.
    info: Sym2,
    /// Σ w·Jᵀz/R with z the linearised observation (`y − h(θ̂) + J·θ̂`).
    rhs: [f64; 2],
    /// (offset rad, gain).
    theta: [f64; 2],
    last_time_s: f64,
    /// Per turbine, the time of its last estimate used (for the noise's correlation).
    last_valid_s: Vec<f64>,
    estimate: Estimate,
}

impl OffsetGainEstimator {
    /// An estimator for `turbines` turbines (the length of every update's observations), at
    /// the prior (b = 0, k = 1).
    pub fn new(config: EstimatorConfig, turbines: usize) -> Result<Self, ConfigError> {
        config.validate()?;
        let prior_info = [
            config.prior_offset_std_deg.to_radians().powi(-2),
            config.prior_gain_std.powi(-2),
        ];
        let mut estimator = Self {
            config,
            prior_info,
            info: [0.0; 3],
            rhs: [0.0; 2],
            theta: PRIOR_MEAN,
            last_time_s: f64::NAN,
            last_valid_s: vec![f64::NEG_INFINITY; turbines],
            estimate: Estimate {
                offset_deg: 0.0,
                deflection_gain: 1.0,
                offset_std_deg: f64::NAN,
                gain_std: f64::NAN,
                correlation: 0.0,
                identifiability: Identifiability::Undetermined,
                observations: 0,
            },
        };
        estimator.solve(0);
        Ok(estimator)
    }

    /// The settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The current estimate (the prior before the first update).
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// Forgets every datum: back to the prior (b = 0, k = 1). Time goes on from the last update.
    pub fn reset(&mut self) {
        self.info = [0.0; 3];
        self.rhs = [0.0; 2];
        self.theta = PRIOR_MEAN;
        self.last_valid_s.fill(f64::NEG_INFINITY);
        self.solve(0);
    }

    /// One update at `time_s` (strictly after the previous update's) with one observation per
    /// turbine: the old data are forgotten by `exp(−Δt / T)`, each valid wake estimate is
    /// added, linearised at the current estimate with the model's δ and dδ/dγ at the true yaw
    /// `yaw − b̂`, and the estimate is solved again. A turbine without a valid estimate (or with
    /// a NaN yaw) adds nothing. Wrong input (a count that differs, a time that does not
    /// advance, ±∞ yaw, a bad scan distance, a non-finite model value, an estimate so large
    /// that the update overflows) is an error naming the field, and leaves the state
    /// untouched. Allocates nothing.
    pub fn update(
        &mut self,
        time_s: f64,
        observations: &[WakeObservation],
        model: &mut impl DeflectionModel,
    ) -> Result<&Estimate, EstimatorError> {
        if !time_s.is_finite() || time_s <= self.last_time_s {
            return Err(EstimatorError::Time {
                time_s,
                previous_s: self.last_time_s,
            });
        }
        if observations.len() != self.last_valid_s.len() {
            return Err(EstimatorError::TurbineCount {
                expected: self.last_valid_s.len(),
                found: observations.len(),
            });
        }
        let [b, k] = self.theta;
        let (cos_b, tan_b) = (b.cos(), b.tan());
        let (noise_var, correlation_time_s) = (
            self.config.meander_std_m.powi(2),
            self.config.meander_time_s,
        );
        let mut d_info: Sym2 = [0.0; 3];
        let mut d_rhs = [0.0; 2];
        let mut used = 0;
        for (turbine, o) in observations.iter().enumerate() {
            if o.yaw_deg.is_infinite() {
                return Err(EstimatorError::InvalidObservation {
                    turbine,
                    field: "yaw_deg",
                    value: o.yaw_deg,
                    reason: "infinite (NaN marks a missing value)",
                });
            }
            if !(o.scan_distance_m.is_finite() && o.scan_distance_m > 0.0) {
                return Err(EstimatorError::InvalidObservation {
                    turbine,
                    field: "scan_distance_m",
                    value: o.scan_distance_m,
                    reason: "must be finite and > 0",
                });
            }
            let Some(y) = o.usable_estimate_m() else {
                continue;
            };
            let d = model.deflection(turbine, wrap_180(o.yaw_deg - b.to_degrees()));
            for (field, value) in [
                ("deflection_m", d.deflection_m),
                ("slope_m_per_deg", d.slope_m_per_deg),
            ] {
                if !value.is_finite() {
                    return Err(EstimatorError::InvalidModel {
                        turbine,
                        field,
                        value,
                    });
                }
            }
            let x = o.scan_distance_m;
            let (delta, slope_per_rad) = (d.deflection_m, d.slope_m_per_deg.to_degrees());
            // h = x·tan b + k·δ(γ − b)/cos b and its gradient in (b, k).
            let h = observation_m(x, tan_b, cos_b, k, delta);
            let j_b = x / (cos_b * cos_b) + k * (delta * tan_b - slope_per_rad) / cos_b;
            let j_k = delta / cos_b;
            let z = y - h + j_b * b + j_k * k;
            // An AR(1) noise sampled Δt apart carries (1 − ρ)/(1 + ρ) of an independent
            // sample's information about a constant, ρ = exp(−Δt/τ): about Δt/2τ for dense
            // samples, 1 for samples far apart; Δt is per turbine, so dropouts thin the samples
            // without changing the information per unit time.
            let rho = if correlation_time_s > 0.0 {
                (-(time_s - self.last_valid_s[turbine]) / correlation_time_s).exp()
            } else {
                0.0
            };
            let w = (1.0 - rho) / ((1.0 + rho) * noise_var);
            let contribution = [w * j_b * j_b, w * j_b * j_k, w * j_k * j_k];
            let rhs = [w * j_b * z, w * j_k * z];
            if !contribution.iter().chain(&rhs).all(|v| v.is_finite()) {
                // A finite estimate so large (or a model value so large) that the update would
                // overflow: a broken data path, which no estimate should absorb.
                return Err(EstimatorError::InvalidObservation {
                    turbine,
                    field: "wake_centre_m",
                    value: y,
                    reason: "so large that the update overflows",
                });
            }
            for (a, c) in d_info.iter_mut().zip(contribution) {
                *a += c;
            }
            for (g, r) in d_rhs.iter_mut().zip(rhs) {
                *g += r;
            }
            used += 1;
        }
        // Validated: commit.
        let lambda = if self.last_time_s.is_nan() {
            1.0
        } else {
            (-(time_s - self.last_time_s) / self.config.forgetting_time_s).exp()
        };
        for (a, d) in self.info.iter_mut().zip(d_info) {
            *a = lambda * *a + d;
        }
        for (g, d) in self.rhs.iter_mut().zip(d_rhs) {
            *g = lambda * *g + d;
        }
        for (last, o) in self.last_valid_s.iter_mut().zip(observations) {
            if o.usable_estimate_m().is_some() {
                *last = time_s;
            }
        }
        self.last_time_s = time_s;
        self.solve(used);
        Ok(&self.estimate)
    }

    /// θ̂ = (A + I_p)⁻¹ (g + I_p θ_p), its covariance (A + I_p)⁻¹, and what it determines.
    fn solve(&mut self, used: usize) {
        let [pb, pk] = self.prior_info;
        let s = [self.info[0] + pb, self.info[1], self.info[2] + pk];
        let det = s[0] * s[2] - s[1] * s[1];
        let cov = [s[2] / det, -s[1] / det, s[0] / det];
        let r = [
            self.rhs[0] + pb * PRIOR_MEAN[0],
            self.rhs[1] + pk * PRIOR_MEAN[1],
        ];
        self.theta = [cov[0] * r[0] + cov[1] * r[1], cov[1] * r[0] + cov[2] * r[1]];
        let offset_std_deg = cov[0].sqrt().to_degrees();
        let gain_std = cov[2].sqrt();
        let offset_ok = offset_std_deg <= self.config.max_offset_std_deg;
        let gain_ok = gain_std <= self.config.max_gain_std;
        let identifiability = match (offset_ok, gain_ok) {
            (true, true) => Identifiability::Identified,
            (true, false) => Identifiability::OffsetOnly,
            (false, true) => Identifiability::GainOnly,
            (false, false) => {
                // The best-determined combination, in units of the thresholds: the largest
                // eigenvalue of D·S·D with D = diag(max_offset_std, max_gain_std); ≥ 1 means
                // some combination is known to within the thresholds.
                let (db, dk) = (
                    self.config.max_offset_std_deg.to_radians(),
                    self.config.max_gain_std,
                );
                let (a, c, off) = (s[0] * db * db, s[2] * dk * dk, s[1] * db * dk);
                let largest = 0.5 * (a + c) + (0.25 * (a - c).powi(2) + off * off).sqrt();
                // The data's own information is (almost) rank one: 1 − ρ² of the data alone,
                // which forgetting does not change (it scales the information uniformly), so
                // a memory that has merely decayed is not mistaken for a trade-off.
                let scale = self.info[0] * self.info[2];
                let one_minus_rho2 = if scale > 0.0 {
                    (self.info[0] * self.info[2] - self.info[1] * self.info[1]) / scale
                } else {
                    0.0
                };
                if largest >= 1.0 && one_minus_rho2 <= 1.0 - TRADE_OFF_CORRELATION.powi(2) {
                    Identifiability::TradeOff
                } else {
                    Identifiability::Undetermined
                }
            }
        };
        self.estimate = Estimate {
            offset_deg: self.theta[0].to_degrees(),
            deflection_gain: self.theta[1],
            offset_std_deg,
            gain_std,
            correlation: cov[1] / (cov[0] * cov[2]).sqrt(),
            identifiability,
            observations: used,
        };
    }
}

/// The observation model: where a wake sits in the measured-flow frame `scan_distance_m`
/// downstream, for offset `offset_deg`, gain `deflection_gain` and the model's deflection
/// `deflection_m` at the true yaw: `x·tan b + k·δ / cos b` (m). Exposed so that callers and
/// tests use the one definition.
pub fn observed_wake_centre_m(
    scan_distance_m: f64,
    offset_deg: f64,
    deflection_gain: f64,
    deflection_m: f64,
) -> f64 {
    let b = offset_deg.to_radians();
    observation_m(
        scan_distance_m,
        b.tan(),
        b.cos(),
        deflection_gain,
        deflection_m,
    )
}

/// `x·tan b + k·δ / cos b`, with tan b and cos b given (the estimator computes them once per
/// update).
#[inline]
fn observation_m(x_m: f64, tan_b: f64, cos_b: f64, gain: f64, deflection_m: f64) -> f64 {
    x_m * tan_b + gain * deflection_m / cos_b
}
