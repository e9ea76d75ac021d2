//! The model-adaptive feedforward's logic, physics-free: every update period it asks a
//! re-optimiser ([`SetpointOptimizer`], the caller's wake model) for new yaws at the estimated
//! true direction and deflection gain, and applies them only when their predicted farm power
//! beats the yaws in use by more than `min_power_gain` (hysteresis); a divergent estimate falls
//! back to the model's values (b = 0, k = 1) with an [`AdaptiveEvent`].

use serde::{Deserialize, Serialize};

use crate::adapt::error::{AdaptiveError, EstimatorError};
use crate::adapt::estimator::{
    DeflectionModel, Estimate, EstimatorConfig, OffsetGainEstimator, WakeObservation,
};
use crate::angle::{wrap_180, wrap_360};
use crate::error::ConfigError;
use crate::pi::{check_non_negative, check_positive};

/// The adaptive feedforward's settings. Every field has a default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveConfig {
    /// Time between re-optimisations (s), > 0. Default 60 s.
    pub update_period_s: f64,
    /// Hysteresis: new yaws are applied only if their predicted farm power exceeds that of the
    /// yaws in use (both at the parameters of this update) by more than this fraction, ≥ 0.
    /// Default 0.001 (0.1 %); docs/farm-controller.md says why.
    pub min_power_gain: f64,
    /// A gain estimate below this has diverged (> 0). Default 0.2.
    pub min_deflection_gain: f64,
    /// A gain estimate above this has diverged. Default 3.
    pub max_deflection_gain: f64,
    /// An offset estimate beyond ± this (deg) has diverged (> 0). Default 20°.
    pub max_offset_deg: f64,
    /// The estimator's settings.
    pub estimator: EstimatorConfig,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        Self {
            update_period_s: 60.0,
            min_power_gain: 0.001,
            min_deflection_gain: 0.2,
            max_deflection_gain: 3.0,
            max_offset_deg: 20.0,
            estimator: EstimatorConfig::default(),
        }
    }
}

impl AdaptiveConfig {
    /// Checks every field; the error names the key and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("update_period_s", self.update_period_s)?;
        check_non_negative("min_power_gain", self.min_power_gain)?;
        check_positive("min_deflection_gain", self.min_deflection_gain)?;
        check_positive("max_deflection_gain", self.max_deflection_gain)?;
        if self.max_deflection_gain <= self.min_deflection_gain {
            return Err(ConfigError::InvalidValue {
                field: "max_deflection_gain".into(),
                value: self.max_deflection_gain,
                reason: "must be > min_deflection_gain",
            });
        }
        check_positive("max_offset_deg", self.max_offset_deg)?;
        self.estimator.validate()
    }
}

/// The re-optimiser the caller implements with its wake model (the orchestrator: floris-core,
/// the oracle's method, with the deflection gain as a model option). Yaws are FLORIS-sign
/// misalignments against the **true** direction given, one per turbine in the caller's order.
pub trait SetpointOptimizer {
    /// The optimiser's error.
    type Error: std::error::Error;

    /// Writes the optimal yaws (deg) for the wind from `direction_deg` and the deflection gain
    /// `deflection_gain` into `yaw_deg`, and returns their predicted farm power (W).
    /// `offset_deg` is the offset in use (the measured direction minus `direction_deg`): each
    /// yaw will be commanded as `yaw + offset_deg` against the measured direction, so yaw
    /// bounds on the command are the optimiser's bounds shifted by `−offset_deg`.
    fn optimise(
        &mut self,
        direction_deg: f64,
        offset_deg: f64,
        deflection_gain: f64,
        yaw_deg: &mut [f64],
    ) -> Result<f64, Self::Error>;

    /// The predicted farm power (W) of the yaws `yaw_deg` for the wind from `direction_deg` and
    /// the deflection gain `deflection_gain`.
    fn farm_power_w(
        &mut self,
        direction_deg: f64,
        deflection_gain: f64,
        yaw_deg: &[f64],
    ) -> Result<f64, Self::Error>;
}

/// Why an estimate was judged divergent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Divergence {
    /// The offset or the gain is not finite.
    NonFinite,
    /// |offset| > `max_offset_deg`.
    Offset,
    /// The gain is outside [`min_deflection_gain`, `max_deflection_gain`].
    Gain,
}

/// Which estimated parameters an update used (the others are the model's: b = 0, k = 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EstimatesUsed {
    /// The offset estimate was used.
    pub offset: bool,
    /// The gain estimate was used.
    pub gain: bool,
}

/// Something for the caller's log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AdaptiveEvent {
    /// The estimate diverged: this update used the model's values, and the estimator restarted
    /// from the prior (the data that drove it there would stay in its memory for a forgetting
    /// time).
    Diverged {
        /// Why.
        reason: Divergence,
        /// The divergent offset (deg).
        offset_deg: f64,
        /// The divergent gain.
        deflection_gain: f64,
    },
    /// The set of estimated parameters in use changed (an estimate became determined, or lost
    /// its determination after a long dropout).
    EstimatesUsedChanged {
        /// Before this update.
        from: EstimatesUsed,
        /// From this update on.
        to: EstimatesUsed,
    },
}

/// What one re-optimisation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveUpdate {
    /// When (s).
    pub time_s: f64,
    /// The offset used (deg): the estimate, or 0.
    pub offset_deg: f64,
    /// The deflection gain used: the estimate, or 1.
    pub deflection_gain: f64,
    /// Which of the two were estimates.
    pub used: EstimatesUsed,
    /// The estimated true direction given to the optimiser: measured − offset (deg).
    pub direction_deg: f64,
    /// Predicted farm power of the new yaws (W).
    pub optimised_power_w: f64,
    /// Predicted farm power of the yaws in use before this update, at the same direction and
    /// gain (W); NaN at the first update.
    pub held_power_w: f64,
    /// Whether the new yaws were applied (always at the first update).
    pub applied: bool,
    /// An event for the log, if any.
    pub event: Option<AdaptiveEvent>,
}

impl AdaptiveUpdate {
    /// The predicted relative gain of the new yaws over the held ones (NaN at the first update).
    pub fn predicted_gain(&self) -> f64 {
        self.optimised_power_w / self.held_power_w - 1.0
    }
}

/// The model-adaptive feedforward: the estimator plus the re-optimisation with hysteresis and
/// fallback. Call [`AdaptiveFeedforward::observe`] and [`AdaptiveFeedforward::update`] every
/// control step; read the yaws with [`AdaptiveFeedforward::yaw_deg`].
#[derive(Debug, Clone)]
pub struct AdaptiveFeedforward {
    config: AdaptiveConfig,
    estimator: OffsetGainEstimator,
    /// The yaws in use, against the measured direction (deg).
    yaw_deg: Vec<f64>,
    /// Scratch: the optimiser's yaws (true direction).
    candidate_deg: Vec<f64>,
    /// Scratch: the yaws in use as true yaws under this update's offset.
    held_true_deg: Vec<f64>,
    has_yaw: bool,
    used: EstimatesUsed,
    next_update_s: f64,
    last_time_s: f64,
}

impl AdaptiveFeedforward {
    /// The adaptive feedforward for `turbines` turbines.
    pub fn new(config: AdaptiveConfig, turbines: usize) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            estimator: OffsetGainEstimator::new(config.estimator, turbines)?,
            yaw_deg: vec![0.0; turbines],
            candidate_deg: vec![0.0; turbines],
            held_true_deg: vec![0.0; turbines],
            has_yaw: false,
            used: EstimatesUsed::default(),
            next_update_s: f64::NEG_INFINITY,
            last_time_s: f64::NAN,
        })
    }

    /// The settings.
    pub fn config(&self) -> &AdaptiveConfig {
        &self.config
    }

    /// The estimator.
    pub fn estimator(&self) -> &OffsetGainEstimator {
        &self.estimator
    }

    /// The estimator's update ([`OffsetGainEstimator::update`]); call it every control step
    /// with every turbine's observation. Allocates nothing.
    pub fn observe(
        &mut self,
        time_s: f64,
        observations: &[WakeObservation],
        model: &mut impl DeflectionModel,
    ) -> Result<&Estimate, EstimatorError> {
        self.estimator.update(time_s, observations, model)
    }

    /// The yaws in use (deg, FLORIS sign), one per turbine, each against the turbine's
    /// **measured** direction (the optimiser's true yaws plus the offset used); `None` before
    /// the first update.
    pub fn yaw_deg(&self) -> Option<&[f64]> {
        self.has_yaw.then_some(&self.yaw_deg[..])
    }

    /// Re-optimises if an update is due (the first call, then every `update_period_s`), else
    /// returns `Ok(None)`. `measured_direction_deg` is the farm's measured direction (the one
    /// the table feedforward schedules on). On an error the yaws in use are kept and the next
    /// update is one period later. Allocates nothing itself.
    pub fn update<O: SetpointOptimizer>(
        &mut self,
        time_s: f64,
        measured_direction_deg: f64,
        optimizer: &mut O,
    ) -> Result<Option<AdaptiveUpdate>, AdaptiveError<O::Error>> {
        if !time_s.is_finite() || time_s <= self.last_time_s {
            return Err(AdaptiveError::Time {
                time_s,
                previous_s: self.last_time_s,
            });
        }
        if !measured_direction_deg.is_finite() {
            return Err(AdaptiveError::Direction(measured_direction_deg));
        }
        self.last_time_s = time_s;
        if time_s < self.next_update_s {
            return Ok(None);
        }
        self.next_update_s = time_s + self.config.update_period_s;

        let estimate = *self.estimator.estimate();
        let divergence = self.divergence(&estimate);
        let used = match divergence {
            Some(_) => EstimatesUsed::default(),
            None => EstimatesUsed {
                offset: estimate.offset_determined(),
                gain: estimate.gain_determined(),
            },
        };
        let offset_deg = if used.offset {
            estimate.offset_deg
        } else {
            0.0
        };
        let deflection_gain = if used.gain {
            estimate.deflection_gain
        } else {
            1.0
        };
        let direction_deg = wrap_360(measured_direction_deg - offset_deg);

        let optimised_power_w = optimizer
            .optimise(
                direction_deg,
                offset_deg,
                deflection_gain,
                &mut self.candidate_deg,
            )
            .map_err(AdaptiveError::Optimiser)?;
        if let Some((turbine, &value)) = self
            .candidate_deg
            .iter()
            .enumerate()
            .find(|(_, y)| !y.is_finite())
        {
            return Err(AdaptiveError::NonFiniteYaw { turbine, value });
        }
        check_power("optimised_power_w", optimised_power_w)?;
        let held_power_w = if self.has_yaw {
            for (t, &y) in self.held_true_deg.iter_mut().zip(&self.yaw_deg) {
                *t = wrap_180(y - offset_deg);
            }
            let p = optimizer
                .farm_power_w(direction_deg, deflection_gain, &self.held_true_deg)
                .map_err(AdaptiveError::Optimiser)?;
            check_power("held_power_w", p)?;
            p
        } else {
            f64::NAN
        };
        let applied = !self.has_yaw
            || optimised_power_w - held_power_w > self.config.min_power_gain * held_power_w;

        // Everything checked: commit.
        if applied {
            for (y, &c) in self.yaw_deg.iter_mut().zip(&self.candidate_deg) {
                *y = wrap_180(c + offset_deg);
            }
            self.has_yaw = true;
        }
        let event = if let Some(reason) = divergence {
            self.estimator.reset();
            Some(AdaptiveEvent::Diverged {
                reason,
                offset_deg: estimate.offset_deg,
                deflection_gain: estimate.deflection_gain,
            })
        } else if used != self.used {
            Some(AdaptiveEvent::EstimatesUsedChanged {
                from: self.used,
                to: used,
            })
        } else {
            None
        };
        self.used = used;
        Ok(Some(AdaptiveUpdate {
            time_s,
            offset_deg,
            deflection_gain,
            used,
            direction_deg,
            optimised_power_w,
            held_power_w,
            applied,
            event,
        }))
    }

    fn divergence(&self, e: &Estimate) -> Option<Divergence> {
        let c = &self.config;
        if !(e.offset_deg.is_finite() && e.deflection_gain.is_finite()) {
            Some(Divergence::NonFinite)
        } else if e.offset_deg.abs() > c.max_offset_deg {
            Some(Divergence::Offset)
        } else if !(c.min_deflection_gain..=c.max_deflection_gain).contains(&e.deflection_gain) {
            Some(Divergence::Gain)
        } else {
            None
        }
    }
}

fn check_power<E>(field: &'static str, value: f64) -> Result<(), AdaptiveError<E>> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(AdaptiveError::InvalidPower { field, value })
    }
}
