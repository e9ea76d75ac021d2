//! The farm controller: per step, for every turbine, yaw = feedforward(conditions) + feedback
//! (wake-centre error), saturated to the yaw bounds and rate-limited on the nacelle direction.

use crate::angle::{wrap_180, wrap_360};
use crate::conditions::{ConditionFilter, DirectionSource, SchedulingSupport, Wind};
use crate::config::{Baseline, ControllerConfig, FeedforwardConfig, Mode, TableSource};
use crate::error::{ConfigError, MeasurementError};
use crate::limits::ActuatorLimits;
use crate::pi::DiscretePi;
use crate::table::{BranchState, Conditions, TiInterpolation, YawTable};

/// What one turbine reports at a controller step. NaN marks a value that is missing (a lost
/// sensor): the step goes on and reports the turbine as degraded ([`MeasurementStatus`]). An
/// infinite or negative value is wrong, not missing, and rejects the step
/// ([`MeasurementError`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbineMeasurement {
    /// Measured wind direction at the turbine (meteorological, deg); NaN if missing.
    pub wind_direction_deg: f64,
    /// Measured wind speed (m/s), ≥ 0; NaN if missing.
    pub wind_speed_mps: f64,
    /// Measured turbulence intensity (fraction), ≥ 0; NaN if missing.
    pub turbulence_intensity: f64,
    /// Current nacelle direction in the ground frame (the meteorological direction the rotor
    /// faces, deg); the current yaw is `wind_direction_deg − nacelle_direction_deg`. Needed at
    /// the first step (the rate limit starts from it); later steps continue from the previous
    /// command, so NaN there is only reported.
    pub nacelle_direction_deg: f64,
    /// Estimated wake centre (m, turbine frame y', at the table's wake-centre distance); `None`
    /// or a non-finite value when there is no valid estimate (lidar "no wake", dropout).
    pub wake_centre_m: Option<f64>,
}

impl TurbineMeasurement {
    /// The current yaw misalignment (deg, FLORIS sign) against the measured direction.
    pub fn yaw_deg(&self) -> f64 {
        wrap_180(self.wind_direction_deg - self.nacelle_direction_deg)
    }
}

/// Every turbine's measurements, in the controller's turbine order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurements {
    /// One entry per turbine.
    pub turbines: Vec<TurbineMeasurement>,
}

/// The state of one turbine's feedback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackStatus {
    /// Feedback not active (mode, or turbine disabled); any old correction fades out.
    Off,
    /// Tracking a valid wake-centre estimate.
    Tracking,
    /// No valid estimate: integrator frozen, last correction held.
    Holding,
    /// No valid estimate for longer than the timeout: the correction decays to zero.
    Decaying,
}

/// Which of a turbine's measurements were missing (NaN) at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MissingFields {
    /// `wind_direction_deg` was NaN.
    pub wind_direction: bool,
    /// `wind_speed_mps` was NaN: the turbine is left out of the scheduling speed.
    pub wind_speed: bool,
    /// `turbulence_intensity` was NaN: the turbine is left out of the scheduling TI.
    pub turbulence_intensity: bool,
    /// `nacelle_direction_deg` was NaN (not used after the first step).
    pub nacelle_direction: bool,
}

impl MissingFields {
    /// Whether any field was missing.
    pub fn any(&self) -> bool {
        self.wind_direction
            || self.wind_speed
            || self.turbulence_intensity
            || self.nacelle_direction
    }
}

/// How a turbine's measurements entered a step: what was missing, and where its wind direction
/// (its yaw reference) came from instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeasurementStatus {
    /// The fields that were missing.
    pub missing: MissingFields,
    /// Where the turbine's wind direction came from.
    pub direction: DirectionSource,
}

impl MeasurementStatus {
    /// Whether the turbine ran on anything but its own measurements at this step.
    pub fn is_degraded(&self) -> bool {
        self.missing.any() || self.direction != DirectionSource::Measured
    }
}

/// The command for one turbine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawCommand {
    /// The command to the yaw drive: nacelle direction in the ground frame (deg, [0, 360)),
    /// moved at most `rate_deg_s · ts_s` from the previous command.
    pub nacelle_direction_deg: f64,
    /// The same command as a yaw misalignment (deg, FLORIS sign) against this turbine's
    /// reference direction (its filtered measured direction, or the fixed feedforward direction).
    pub yaw_deg: f64,
    /// The reference direction `yaw_deg` is taken against (deg).
    pub reference_direction_deg: f64,
    /// The feedforward part of the demand (deg).
    pub feedforward_yaw_deg: f64,
    /// The feedback correction (deg): `yaw_fb = −K(s)·(desired − estimated)`.
    pub feedback_yaw_deg: f64,
    /// The desired wake centre (m), where the feedforward provides one.
    pub wake_centre_setpoint_m: Option<f64>,
    /// The feedback's state.
    pub feedback_status: FeedbackStatus,
    /// What was missing from this turbine's measurements, and what replaced it.
    pub measurement: MeasurementStatus,
}

/// Every turbine's command.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct YawCommands {
    /// One entry per turbine.
    pub turbines: Vec<YawCommand>,
}

impl YawCommands {
    /// Indices of the turbines that ran on degraded measurements at this step
    /// ([`MeasurementStatus::is_degraded`]); allocates nothing.
    pub fn degraded(&self) -> impl Iterator<Item = usize> + '_ {
        self.turbines
            .iter()
            .enumerate()
            .filter(|(_, c)| c.measurement.is_degraded())
            .map(|(k, _)| k)
    }
}

/// Where the feedforward comes from, resolved.
#[derive(Debug, Clone)]
enum Feedforward {
    Table {
        /// Boxed: a table is much larger than the fixed variant.
        table: Box<YawTable>,
        ti: TiInterpolation,
    },
    Fixed {
        yaw_deg: Vec<f64>,
        wake_centre_m: Vec<f64>,
        wind_direction_deg: Option<f64>,
    },
}

/// One turbine's feedback state.
#[derive(Debug, Clone)]
struct TurbineFeedback {
    pi: DiscretePi,
    correction_deg: f64,
    last_valid_s: f64,
    /// False when the PI must be re-aligned to `correction_deg` before its next step.
    aligned: bool,
}

impl TurbineFeedback {
    /// One PI step on a valid estimate; `error` is estimated − desired, because
    /// `yaw_fb = −K(s)·(desired − estimated)` (docs/conventions.md). `apply` maps the correction
    /// demand to the correction the limits let through. Returns the applied correction.
    fn track(&mut self, time_s: f64, error: f64, apply: impl FnOnce(f64) -> f64) -> f64 {
        if !self.aligned {
            // Bumpless (re)start: continue from the current correction, no proportional kick.
            self.pi.align(self.correction_deg, error);
            self.aligned = true;
        }
        let applied = self.pi.step(error, apply);
        self.correction_deg = self.pi.integral() + self.pi.gains().kp_deg_per_m * error;
        self.last_valid_s = time_s;
        applied
    }

    /// No PI step (no valid estimate, or feedback off): the integrator is frozen; the correction
    /// is held within the dropout timeout, otherwise it decays by `decay_factor` per sample.
    fn idle(
        &mut self,
        feedback_on: bool,
        time_s: f64,
        timeout_s: f64,
        decay_factor: f64,
    ) -> FeedbackStatus {
        self.aligned = false;
        if feedback_on && time_s - self.last_valid_s <= timeout_s {
            return FeedbackStatus::Holding;
        }
        self.correction_deg *= decay_factor;
        if feedback_on {
            FeedbackStatus::Decaying
        } else {
            FeedbackStatus::Off
        }
    }
}

/// The farm controller. Build it from a [`ControllerConfig`]; call [`FarmController::step`] every
/// `ts_s`.
#[derive(Debug, Clone)]
pub struct FarmController {
    names: Vec<String>,
    ts_s: f64,
    mode: Mode,
    baseline: Baseline,
    enabled: Vec<bool>,
    limits: ActuatorLimits,
    feedforward: Option<Feedforward>,
    feedback: Vec<TurbineFeedback>,
    dropout_timeout_s: f64,
    /// exp(−Ts/τ_decay).
    decay_factor: f64,
    filter: ConditionFilter,
    /// The side of a table's branch switch the lookup holds (with `branch_hysteresis_deg`).
    branch: BranchState,
    /// Scratch for the table lookup (no allocation per step).
    ff_yaw_deg: Vec<f64>,
    ff_wake_m: Vec<f64>,
    previous_time_s: f64,
    commands: YawCommands,
}

/// The nacelle command and the yaw it gives, for a yaw demand against `reference_deg`.
#[inline]
fn actuate(
    limits: &ActuatorLimits,
    ts_s: f64,
    previous_nacelle_deg: f64,
    reference_deg: f64,
    yaw_demand_deg: f64,
) -> (f64, f64) {
    let target = reference_deg - limits.saturate(yaw_demand_deg);
    let step = limits.max_step_deg(ts_s);
    let nacelle =
        wrap_360(previous_nacelle_deg + wrap_180(target - previous_nacelle_deg).clamp(-step, step));
    (nacelle, wrap_180(reference_deg - nacelle))
}

impl FarmController {
    /// Builds the controller, reading the feedforward table from `table_path` if it has one.
    pub fn new(config: &ControllerConfig) -> Result<Self, ConfigError> {
        if let Some(FeedforwardConfig::Table {
            table: TableSource::InMemory,
            ..
        }) = &config.feedforward
        {
            return Err(ConfigError::TableNotInFile);
        }
        let table = match config.resolved_table_path() {
            Some(path) => Some(YawTable::from_path(path)?),
            None => None,
        };
        Self::build(config, table)
    }

    /// Builds the controller with a table already in memory (the config's table source is not
    /// read; [`TableSource::InMemory`] says so); the table must contain every turbine of `turbine_names`.
    pub fn with_table(config: &ControllerConfig, table: YawTable) -> Result<Self, ConfigError> {
        Self::build(config, Some(table))
    }

    fn build(config: &ControllerConfig, table: Option<YawTable>) -> Result<Self, ConfigError> {
        config.validate()?;
        let n = config.turbine_names.len();
        let feedforward = match (&config.feedforward, table) {
            (None, _) => None,
            (
                Some(FeedforwardConfig::Table {
                    ti_interpolation, ..
                }),
                Some(table),
            ) => Some(Feedforward::Table {
                table: Box::new(table.select_turbines(&config.turbine_names)?),
                ti: *ti_interpolation,
            }),
            (Some(FeedforwardConfig::Table { .. }), None) => {
                return Err(ConfigError::MissingSection {
                    mode: config.mode.name(),
                    section: "feedforward table",
                });
            }
            (
                Some(FeedforwardConfig::Fixed {
                    yaw_deg,
                    wake_centre_m,
                    wind_direction_deg,
                }),
                _,
            ) => Some(Feedforward::Fixed {
                yaw_deg: yaw_deg.clone(),
                wake_centre_m: wake_centre_m.clone(),
                wind_direction_deg: *wind_direction_deg,
            }),
        };
        let mut enabled = vec![true; n];
        for name in &config.disabled_turbines {
            enabled[config.index_of("disabled_turbines", name)?] = false;
        }
        let reference = match &config.conditions.reference_turbines {
            None => (0..n).collect(),
            Some(names) => names
                .iter()
                .map(|name| config.index_of("conditions.reference_turbines", name))
                .collect::<Result<Vec<_>, _>>()?,
        };
        let (feedback, dropout_timeout_s, decay_time_s) = match &config.feedback {
            Some(fb) => {
                let pi =
                    DiscretePi::new(fb.gains(), config.ts_s, fb.discretisation, fb.anti_windup)?;
                let state = TurbineFeedback {
                    pi,
                    correction_deg: 0.0,
                    last_valid_s: f64::NEG_INFINITY,
                    aligned: false,
                };
                (vec![state; n], fb.dropout_timeout_s, fb.decay_time_s)
            }
            None => (Vec::new(), 0.0, 0.0),
        };
        let decay_factor = if decay_time_s > 0.0 {
            (-config.ts_s / decay_time_s).exp()
        } else {
            0.0
        };
        Ok(Self {
            names: config.turbine_names.clone(),
            ts_s: config.ts_s,
            mode: config.mode,
            baseline: config.baseline,
            enabled,
            limits: config.actuator,
            feedforward,
            feedback,
            dropout_timeout_s,
            decay_factor,
            filter: ConditionFilter::new(&config.conditions, reference, n, config.ts_s),
            branch: BranchState::default(),
            ff_yaw_deg: vec![0.0; n],
            ff_wake_m: vec![0.0; n],
            previous_time_s: f64::NAN,
            commands: YawCommands {
                turbines: vec![
                    YawCommand {
                        nacelle_direction_deg: f64::NAN,
                        yaw_deg: 0.0,
                        reference_direction_deg: f64::NAN,
                        feedforward_yaw_deg: 0.0,
                        feedback_yaw_deg: 0.0,
                        wake_centre_setpoint_m: None,
                        feedback_status: FeedbackStatus::Off,
                        measurement: MeasurementStatus::default(),
                    };
                    n
                ],
            },
        })
    }

    /// Turbine names, in measurement and command order.
    pub fn turbine_names(&self) -> &[String] {
        &self.names
    }

    /// The sample time (s).
    pub fn ts_s(&self) -> f64 {
        self.ts_s
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Switches mode at the next step. Bumpless: the nacelle command moves from where it is at
    /// most one rate step a sample; the feedback correction continues from its value when the
    /// feedback engages (no proportional kick) and fades out with `decay_time_s` when it
    /// disengages. A mode whose config section is missing is refused.
    pub fn set_mode(&mut self, mode: Mode) -> Result<(), ConfigError> {
        if matches!(mode, Mode::Feedforward | Mode::FeedforwardFeedback)
            && self.feedforward.is_none()
        {
            return Err(ConfigError::MissingSection {
                mode: mode.name(),
                section: "feedforward",
            });
        }
        if mode == Mode::FeedforwardFeedback && self.feedback.is_empty() {
            return Err(ConfigError::MissingSection {
                mode: mode.name(),
                section: "feedback",
            });
        }
        self.mode = mode;
        Ok(())
    }

    /// Enables or disables wake steering for turbine `k` (a disabled turbine follows the
    /// baseline); returns false if there is no turbine `k`.
    pub fn set_enabled(&mut self, k: usize, enabled: bool) -> bool {
        match self.enabled.get_mut(k) {
            Some(e) => {
                *e = enabled;
                true
            }
            None => false,
        }
    }

    /// Whether turbine `k` is enabled.
    pub fn is_enabled(&self, k: usize) -> Option<bool> {
        self.enabled.get(k).copied()
    }

    /// The farm conditions the feedforward is scheduled on (after filter and hysteresis); zeros
    /// before the first step.
    pub fn scheduled_conditions(&self) -> Conditions {
        self.filter.scheduled()
    }

    /// How many reference turbines each scheduling quantity was averaged over at the last step
    /// (missing measurements are left out; 0 means the scheduled value was held).
    pub fn scheduling_support(&self) -> SchedulingSupport {
        self.filter.support()
    }

    /// Replaces the fixed feedforward's yaw and wake-centre set-point per turbine, from the
    /// next step on (the rate limit moves the nacelles there): the hook of a feedforward the
    /// caller computes, such as the model-adaptive one ([`crate::adapt::AdaptiveFeedforward`]).
    /// Refused — the controller unchanged — without a fixed feedforward, with a length that is
    /// not the turbine count, or with a yaw or set-point that is not finite. Allocates nothing.
    pub fn set_fixed_feedforward(
        &mut self,
        yaw_deg: &[f64],
        wake_centre_m: &[f64],
    ) -> Result<(), ConfigError> {
        let Some(Feedforward::Fixed {
            yaw_deg: yaw,
            wake_centre_m: centre,
            ..
        }) = &mut self.feedforward
        else {
            return Err(ConfigError::MissingSection {
                mode: self.mode.name(),
                section: "feedforward (fixed)",
            });
        };
        for (field, values) in [
            ("feedforward.yaw_deg", yaw_deg),
            ("feedforward.wake_centre_m", wake_centre_m),
        ] {
            if values.len() != self.names.len() {
                return Err(ConfigError::WrongLength {
                    field: field.into(),
                    expected: self.names.len(),
                    found: values.len(),
                });
            }
            if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
                return Err(ConfigError::InvalidValue {
                    field: field.into(),
                    value,
                    reason: "must be finite",
                });
            }
        }
        yaw.copy_from_slice(yaw_deg);
        centre.copy_from_slice(wake_centre_m);
        Ok(())
    }

    /// The last commands (NaN nacelle directions before the first step).
    pub fn commands(&self) -> &YawCommands {
        &self.commands
    }

    /// The checks of a measurement with a NaN, infinite or negative field. NaN is missing (the
    /// step goes on); ±∞ is a broken value and a negative speed or TI a wrong one, which no
    /// fallback should hide; a nacelle direction is needed at the first step.
    #[cold]
    fn check_incomplete(
        &self,
        k: usize,
        t: &TurbineMeasurement,
        first_step: bool,
    ) -> Result<(), MeasurementError> {
        let bad = |field, value, reason| MeasurementError::InvalidValue {
            turbine: k,
            name: self.names[k].clone(),
            field,
            value,
            reason,
        };
        if t.wind_direction_deg.is_infinite() {
            return Err(bad(
                "wind_direction_deg",
                t.wind_direction_deg,
                "infinite (NaN marks a missing value)",
            ));
        }
        if t.wind_speed_mps.is_infinite() || t.wind_speed_mps < 0.0 {
            return Err(bad(
                "wind_speed_mps",
                t.wind_speed_mps,
                "must be finite and >= 0 (NaN marks a missing value)",
            ));
        }
        if t.turbulence_intensity.is_infinite() || t.turbulence_intensity < 0.0 {
            return Err(bad(
                "turbulence_intensity",
                t.turbulence_intensity,
                "must be finite and >= 0 (NaN marks a missing value)",
            ));
        }
        if t.nacelle_direction_deg.is_infinite() {
            return Err(bad(
                "nacelle_direction_deg",
                t.nacelle_direction_deg,
                "infinite (NaN marks a missing value)",
            ));
        }
        if first_step && t.nacelle_direction_deg.is_nan() {
            return Err(bad(
                "nacelle_direction_deg",
                t.nacelle_direction_deg,
                "missing at the first step, which the rate limit starts from",
            ));
        }
        Ok(())
    }

    fn validate(&self, time_s: f64, m: &Measurements) -> Result<(), MeasurementError> {
        if !time_s.is_finite() || time_s <= self.previous_time_s {
            return Err(MeasurementError::Time {
                time_s,
                previous_s: self.previous_time_s,
            });
        }
        if m.turbines.len() != self.names.len() {
            return Err(MeasurementError::TurbineCount {
                expected: self.names.len(),
                found: m.turbines.len(),
            });
        }
        let first_step = self.previous_time_s.is_nan();
        for (k, t) in m.turbines.iter().enumerate() {
            // The common case in a few comparisons (each false for NaN); the rest is cold.
            let present = t.wind_direction_deg.is_finite()
                && t.wind_speed_mps.is_finite()
                && t.wind_speed_mps >= 0.0
                && t.turbulence_intensity.is_finite()
                && t.turbulence_intensity >= 0.0
                && t.nacelle_direction_deg.is_finite();
            if !present {
                self.check_incomplete(k, t, first_step)?;
            }
        }
        if !self.filter.started() {
            // The schedule needs a first value of each quantity from some reference turbine.
            let reference = self.filter.reference();
            let nobody = |value: fn(&TurbineMeasurement) -> f64| {
                reference.iter().all(|&k| value(&m.turbines[k]).is_nan())
            };
            let field = if nobody(|t| t.wind_direction_deg) {
                Some("wind_direction_deg")
            } else if nobody(|t| t.wind_speed_mps) {
                Some("wind_speed_mps")
            } else if nobody(|t| t.turbulence_intensity) {
                Some("turbulence_intensity")
            } else {
                None
            };
            if let Some(field) = field {
                return Err(MeasurementError::NoReferenceMeasurement { field });
            }
        }
        Ok(())
    }

    /// One controller step at time `time_s` (strictly after the previous step's; the controller
    /// integrates over its configured `ts_s`, so call it every `ts_s`). Wrong measurements
    /// (wrong turbine count, ±∞, a negative speed or TI, a time that does not advance) are
    /// rejected with the state untouched. Missing ones (NaN) are not: the turbine holds its last
    /// valid direction, then takes the farm's, is left out of the scheduling means, and is
    /// reported in [`YawCommand::measurement`]; a missing or non-finite wake estimate is a
    /// dropout. Allocates nothing.
    pub fn step(
        &mut self,
        time_s: f64,
        m: &Measurements,
    ) -> Result<&YawCommands, MeasurementError> {
        self.validate(time_s, m)?;
        let first_step = self.previous_time_s.is_nan();
        self.previous_time_s = time_s;
        self.filter.update(time_s, |k| {
            let t = &m.turbines[k];
            Wind {
                direction_deg: t.wind_direction_deg,
                speed_mps: t.wind_speed_mps,
                turbulence_intensity: t.turbulence_intensity,
            }
        });
        let steering = matches!(self.mode, Mode::Feedforward | Mode::FeedforwardFeedback);
        if let (true, Some(Feedforward::Table { table, ti })) = (steering, &self.feedforward) {
            let scheduled = self.filter.scheduled();
            match self.filter.branch_hysteresis_deg() {
                Some(h) => table.interpolate_on_branch_into(
                    &scheduled,
                    *ti,
                    h,
                    &mut self.branch,
                    &mut self.ff_yaw_deg,
                    &mut self.ff_wake_m,
                ),
                None => table.interpolate_into(
                    &scheduled,
                    *ti,
                    &mut self.ff_yaw_deg,
                    &mut self.ff_wake_m,
                ),
            }
        }
        let ts = self.ts_s;
        for k in 0..self.names.len() {
            let meas = &m.turbines[k];
            let measurement = MeasurementStatus {
                missing: MissingFields {
                    wind_direction: meas.wind_direction_deg.is_nan(),
                    wind_speed: meas.wind_speed_mps.is_nan(),
                    turbulence_intensity: meas.turbulence_intensity.is_nan(),
                    nacelle_direction: meas.nacelle_direction_deg.is_nan(),
                },
                direction: self.filter.direction_source(k),
            };
            let previous_nacelle = if first_step {
                wrap_360(meas.nacelle_direction_deg)
            } else {
                self.commands.turbines[k].nacelle_direction_deg
            };
            let own_direction = self.filter.direction_deg(k);
            let steer = steering && self.enabled[k];
            let (reference, ff_yaw, setpoint) = match (&self.feedforward, steer) {
                (Some(Feedforward::Table { .. }), true) => {
                    (own_direction, self.ff_yaw_deg[k], Some(self.ff_wake_m[k]))
                }
                (
                    Some(Feedforward::Fixed {
                        yaw_deg,
                        wake_centre_m,
                        wind_direction_deg,
                    }),
                    true,
                ) => (
                    wind_direction_deg.unwrap_or(own_direction),
                    yaw_deg[k],
                    Some(wake_centre_m[k]),
                ),
                _ => (own_direction, 0.0, None),
            };
            let feedback_on = steer && self.mode == Mode::FeedforwardFeedback;
            let estimate = meas.wake_centre_m.filter(|x| x.is_finite());
            let limits = &self.limits;
            let (nacelle, yaw, correction, status) = if !steer && self.baseline == Baseline::Held {
                if let Some(fb) = self.feedback.get_mut(k) {
                    fb.idle(false, time_s, self.dropout_timeout_s, self.decay_factor);
                }
                let nacelle = previous_nacelle;
                let yaw = wrap_180(own_direction - nacelle);
                (nacelle, yaw, 0.0, FeedbackStatus::Off)
            } else if let (true, Some(fb), Some(estimate), Some(desired)) =
                (feedback_on, self.feedback.get_mut(k), estimate, setpoint)
            {
                let mut out = (previous_nacelle, 0.0);
                let correction = fb.track(time_s, estimate - desired, |c| {
                    out = actuate(limits, ts, previous_nacelle, reference, ff_yaw + c);
                    out.1 - ff_yaw
                });
                (out.0, out.1, correction, FeedbackStatus::Tracking)
            } else {
                let (correction, status) = match self.feedback.get_mut(k) {
                    Some(fb) => {
                        let status = fb.idle(
                            feedback_on,
                            time_s,
                            self.dropout_timeout_s,
                            self.decay_factor,
                        );
                        (fb.correction_deg, status)
                    }
                    None => (0.0, FeedbackStatus::Off),
                };
                // The baseline carries no correction; plain feedforward carries only one fading
                // out after a switch from the feedback.
                let correction = if steer { correction } else { 0.0 };
                let (nacelle, yaw) =
                    actuate(limits, ts, previous_nacelle, reference, ff_yaw + correction);
                (nacelle, yaw, correction, status)
            };
            self.commands.turbines[k] = YawCommand {
                nacelle_direction_deg: nacelle,
                yaw_deg: yaw,
                reference_direction_deg: reference,
                feedforward_yaw_deg: ff_yaw,
                feedback_yaw_deg: correction,
                wake_centre_setpoint_m: setpoint,
                feedback_status: status,
                measurement,
            };
        }
        Ok(&self.commands)
    }
}
