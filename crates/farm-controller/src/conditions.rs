//! Conditioning of the measured wind: a first-order low-pass per turbine, the farm's
//! scheduling conditions (the mean over reference turbines) and a hysteresis band on them, so
//! the feedforward yaw does not chatter when the measured direction jitters.
//!
//! Missing measurements (NaN) are expected: a turbine that loses a sensor holds its last valid
//! value, is left out of the scheduling mean for that quantity, and after
//! `missing_timeout_s` without a valid direction takes the farm's direction instead.
//!
//! The scheduling direction's hysteresis keeps the direction still; `branch_hysteresis_deg`
//! adds one where it matters most, at the table's branch switches (the lookup's, see
//! [`crate::YawTable::interpolate_on_branch_into`]).
//!
//! A *wrong* direction (a biased vane) is caught by its disagreement with the others: with
//! `direction_outlier_deg` set, a turbine whose low-passed measured direction is further than
//! that from the median over every turbine that measured one is rejected
//! ([`DirectionSource::Rejected`]): left out of the farm mean, it takes the farm's direction.

use serde::{Deserialize, Serialize};

use crate::angle::{wrap_180, wrap_360};
use crate::error::ConfigError;
use crate::pi::check_non_negative;
use crate::table::Conditions;

/// Settings of the condition filter. The default passes the measurements through (no filter,
/// no hysteresis, all turbines) and holds a missing direction for 60 s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConditionFilterConfig {
    /// Time constant (s) of the first-order low-pass on each turbine's measured direction, speed
    /// and TI (backward Euler: x += Ts/(τ+Ts)·(m − x)); 0 means no filtering.
    pub time_constant_s: f64,
    /// The scheduling direction moves only once the filtered farm direction is more than this
    /// far (deg) from it.
    pub hysteresis_deg: f64,
    /// Hysteresis band on the scheduling speed (m/s).
    pub hysteresis_mps: f64,
    /// Hysteresis band on the scheduling TI (fraction).
    pub hysteresis_ti: f64,
    /// Hysteresis (deg) on the table's **branch**: at a direction interval across which the
    /// table's set-points change branch (±25° mirror images), the feedforward holds the side it
    /// is on until the scheduling direction is more than this past the interval's midpoint
    /// ([`crate::YawTable::interpolate_on_branch_into`]; docs/farm-controller.md, "Branch
    /// hysteresis"). `None` (default): interpolate linearly across the switch, as between any
    /// two nodes.
    pub branch_hysteresis_deg: Option<f64>,
    /// Turbines whose (filtered) measurements are averaged into the farm's scheduling conditions;
    /// `None` means all. The front row is the natural choice.
    pub reference_turbines: Option<Vec<String>>,
    /// How long (s) a turbine whose wind direction is missing (NaN) holds its last valid one;
    /// after that it takes the farm's direction ([`DirectionSource::Farm`]).
    pub missing_timeout_s: f64,
    /// Reject a turbine whose low-passed measured direction is more than this (deg) from the
    /// median of every turbine's that measured one at this step (at least 3 must have); it is
    /// readmitted once it is back within half of it. `None` (default): no rejection.
    pub direction_outlier_deg: Option<f64>,
}

impl Default for ConditionFilterConfig {
    fn default() -> Self {
        Self {
            time_constant_s: 0.0,
            hysteresis_deg: 0.0,
            hysteresis_mps: 0.0,
            hysteresis_ti: 0.0,
            branch_hysteresis_deg: None,
            reference_turbines: None,
            missing_timeout_s: 60.0,
            direction_outlier_deg: None,
        }
    }
}

impl ConditionFilterConfig {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("conditions.time_constant_s", self.time_constant_s),
            ("conditions.hysteresis_deg", self.hysteresis_deg),
            ("conditions.hysteresis_mps", self.hysteresis_mps),
            ("conditions.hysteresis_ti", self.hysteresis_ti),
            ("conditions.missing_timeout_s", self.missing_timeout_s),
        ] {
            check_non_negative(field, v)?;
        }
        if let Some(v) = self.direction_outlier_deg {
            crate::pi::check_positive("conditions.direction_outlier_deg", v)?;
        }
        if let Some(v) = self.branch_hysteresis_deg {
            check_non_negative("conditions.branch_hysteresis_deg", v)?;
        }
        Ok(())
    }
}

/// Where a turbine's wind direction came from at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum DirectionSource {
    /// Measured at this step.
    #[default]
    Measured,
    /// Missing at this step: the turbine's last valid direction, held for up to
    /// `conditions.missing_timeout_s`.
    Held,
    /// Missing for longer than the timeout, or never measured: the farm's direction, the mean
    /// over the reference turbines that measured one at this step (or, if none did, the
    /// scheduled direction, itself held).
    Farm,
    /// Measured, but further than `conditions.direction_outlier_deg` from the median of the
    /// turbines' (low-passed) directions: a wrong vane. The turbine is left out of the farm
    /// mean and takes the farm's direction, as [`DirectionSource::Farm`].
    Rejected,
}

/// How many reference turbines each scheduling quantity was averaged over at the last step;
/// 0 means no reference turbine measured it, and the scheduled value was held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SchedulingSupport {
    /// Reference turbines with a valid wind direction.
    pub wind_direction: usize,
    /// Reference turbines with a valid wind speed.
    pub wind_speed: usize,
    /// Reference turbines with a valid turbulence intensity.
    pub turbulence_intensity: usize,
}

/// One turbine's measured wind, as the filter sees it; NaN marks a missing value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wind {
    pub direction_deg: f64,
    pub speed_mps: f64,
    pub turbulence_intensity: f64,
}

/// One turbine's filter state.
#[derive(Debug, Clone, Copy)]
struct TurbineWind {
    /// Low-passed wind (initialised by the first sample: a = 1).
    filtered: Wind,
    /// The last valid direction measurement (NaN if there was none).
    last_direction_deg: f64,
    /// When the direction was last measured (−∞ if never).
    last_direction_s: f64,
    /// Low-pass of the turbine's own measured direction (what the outlier test compares),
    /// kept while the turbine is rejected and its `filtered` direction follows the farm's.
    own_direction_deg: f64,
    /// Rejected as an outlier at the last step.
    rejected: bool,
    /// Which fields were measured at this step.
    measured: [bool; 3],
    source: DirectionSource,
}

/// The filter's state.
#[derive(Debug, Clone)]
pub(crate) struct ConditionFilter {
    /// Ts/(τ+Ts).
    alpha: f64,
    branch_hysteresis_deg: Option<f64>,
    hysteresis: Conditions,
    missing_timeout_s: f64,
    outlier_deg: Option<f64>,
    /// Scratch for the median of the directions (capacity n: the step allocates nothing).
    offsets_deg: Vec<f64>,
    reference: Vec<usize>,
    turbines: Vec<TurbineWind>,
    scheduled: Conditions,
    support: SchedulingSupport,
    started: bool,
}

impl ConditionFilter {
    pub(crate) fn new(
        config: &ConditionFilterConfig,
        reference: Vec<usize>,
        n: usize,
        ts_s: f64,
    ) -> Self {
        let state = TurbineWind {
            filtered: Wind {
                direction_deg: 0.0,
                speed_mps: 0.0,
                turbulence_intensity: 0.0,
            },
            last_direction_deg: f64::NAN,
            last_direction_s: f64::NEG_INFINITY,
            own_direction_deg: f64::NAN,
            rejected: false,
            measured: [false; 3],
            source: DirectionSource::Farm,
        };
        Self {
            alpha: ts_s / (config.time_constant_s + ts_s),
            branch_hysteresis_deg: config.branch_hysteresis_deg,
            hysteresis: Conditions {
                wind_direction_deg: config.hysteresis_deg,
                wind_speed_mps: config.hysteresis_mps,
                turbulence_intensity: config.hysteresis_ti,
            },
            missing_timeout_s: config.missing_timeout_s,
            outlier_deg: config.direction_outlier_deg,
            offsets_deg: Vec::with_capacity(n),
            reference,
            turbines: vec![state; n],
            scheduled: Conditions {
                wind_direction_deg: 0.0,
                wind_speed_mps: 0.0,
                turbulence_intensity: 0.0,
            },
            support: SchedulingSupport::default(),
            started: false,
        }
    }

    /// The reference turbines' indices.
    pub(crate) fn reference(&self) -> &[usize] {
        &self.reference
    }

    /// Whether the filter has had its first sample.
    pub(crate) fn started(&self) -> bool {
        self.started
    }

    /// Feeds one sample of every turbine's wind (`wind(k)`, NaN where missing) at `time_s`.
    /// The first sample initialises; on it every quantity must be measured by at least one
    /// reference turbine (the caller checks), and a turbine missing one starts from the farm's.
    pub(crate) fn update(&mut self, time_s: f64, wind: impl Fn(usize) -> Wind) {
        let first_sample = !self.started;
        self.started = true;
        let a = if first_sample { 1.0 } else { self.alpha };
        let mut borrowing = 0;
        for (k, t) in self.turbines.iter_mut().enumerate() {
            let m = wind(k);
            t.measured = [
                !m.direction_deg.is_nan(),
                !m.speed_mps.is_nan(),
                !m.turbulence_intensity.is_nan(),
            ];
            // A missing speed or TI leaves its filter where it was (it enters no mean meanwhile).
            let f = &mut t.filtered;
            if t.measured[1] {
                f.speed_mps += a * (m.speed_mps - f.speed_mps);
            }
            if t.measured[2] {
                f.turbulence_intensity += a * (m.turbulence_intensity - f.turbulence_intensity);
            }
            if t.measured[0] {
                let own = &mut t.own_direction_deg;
                *own = if own.is_nan() {
                    m.direction_deg
                } else {
                    wrap_360(*own + a * wrap_180(m.direction_deg - *own))
                };
            }
        }
        if let Some(threshold) = self.outlier_deg {
            self.reject_outliers(threshold);
        }
        for (k, t) in self.turbines.iter_mut().enumerate() {
            let m = wind(k);
            // A missing direction holds the last valid one, fed to the filter, until the
            // timeout; then the farm's (below). A rejected one takes the farm's at once.
            if t.rejected {
                t.source = DirectionSource::Rejected;
                borrowing += 1;
                continue;
            } else if t.measured[0] {
                t.last_direction_deg = m.direction_deg;
                t.last_direction_s = time_s;
                t.source = DirectionSource::Measured;
            } else if time_s - t.last_direction_s <= self.missing_timeout_s {
                t.source = DirectionSource::Held;
            } else {
                t.source = DirectionSource::Farm;
                borrowing += 1;
                continue;
            }
            let f = &mut t.filtered;
            f.direction_deg =
                wrap_360(f.direction_deg + a * wrap_180(t.last_direction_deg - f.direction_deg));
        }

        // Farm means over the reference turbines that measured each quantity at this step; the
        // direction as a mean offset from the first reference turbine's (the first one that
        // measured it, at the first sample), which is the circular mean for any spread below
        // 180°.
        let origin = if first_sample {
            let k = self
                .reference
                .iter()
                .find(|&&k| self.turbines[k].measured[0]);
            k.map_or(0.0, |&k| self.turbines[k].filtered.direction_deg)
        } else {
            self.turbines[self.reference[0]].filtered.direction_deg
        };
        let (mut d, mut s, mut ti) = (0.0, 0.0, 0.0);
        let mut support = SchedulingSupport::default();
        for &k in &self.reference {
            let t = &self.turbines[k];
            if t.measured[0] {
                d += wrap_180(t.filtered.direction_deg - origin);
                support.wind_direction += 1;
            }
            if t.measured[1] {
                s += t.filtered.speed_mps;
                support.wind_speed += 1;
            }
            if t.measured[2] {
                ti += t.filtered.turbulence_intensity;
                support.turbulence_intensity += 1;
            }
        }
        self.support = support;
        let mean = |sum: f64, count: usize| (count > 0).then(|| sum / count as f64);
        let mean_direction = mean(d, support.wind_direction).map(|d| wrap_360(origin + d));
        let mean_speed = mean(s, support.wind_speed);
        let mean_ti = mean(ti, support.turbulence_intensity);

        // Turbines without a direction of their own follow the farm's.
        if borrowing > 0 {
            let farm = mean_direction.unwrap_or(self.scheduled.wind_direction_deg);
            for t in &mut self.turbines {
                if matches!(t.source, DirectionSource::Farm | DirectionSource::Rejected) {
                    let f = &mut t.filtered;
                    f.direction_deg =
                        wrap_360(f.direction_deg + a * wrap_180(farm - f.direction_deg));
                }
            }
        }
        if first_sample {
            // A speed or TI missing at the first sample starts from the farm's.
            for t in &mut self.turbines {
                if !t.measured[1] {
                    t.filtered.speed_mps = mean_speed.unwrap_or(0.0);
                }
                if !t.measured[2] {
                    t.filtered.turbulence_intensity = mean_ti.unwrap_or(0.0);
                }
            }
        }

        let (h, sch) = (&self.hysteresis, &mut self.scheduled);
        if let Some(dir) = mean_direction
            && (first_sample || wrap_180(dir - sch.wind_direction_deg).abs() > h.wind_direction_deg)
        {
            sch.wind_direction_deg = dir;
        }
        if let Some(speed) = mean_speed
            && (first_sample || (speed - sch.wind_speed_mps).abs() > h.wind_speed_mps)
        {
            sch.wind_speed_mps = speed;
        }
        if let Some(ti) = mean_ti
            && (first_sample || (ti - sch.turbulence_intensity).abs() > h.turbulence_intensity)
        {
            sch.turbulence_intensity = ti;
        }
    }

    /// Marks the turbines whose own low-passed direction is more than `threshold_deg` from
    /// the median over the turbines that measured one (readmitted within half of it), and
    /// leaves them out of this step's means. Fewer than 3 measuring turbines: no median to
    /// trust, nobody is rejected.
    fn reject_outliers(&mut self, threshold_deg: f64) {
        let origin = match self.turbines.iter().find(|t| t.measured[0]) {
            Some(t) => t.own_direction_deg,
            None => return,
        };
        self.offsets_deg.clear();
        for t in self.turbines.iter().filter(|t| t.measured[0]) {
            self.offsets_deg
                .push(wrap_180(t.own_direction_deg - origin));
        }
        let count = self.offsets_deg.len();
        if count < 3 {
            for t in &mut self.turbines {
                t.rejected = false;
            }
            return;
        }
        self.offsets_deg.sort_unstable_by(f64::total_cmp);
        let median = if count % 2 == 1 {
            self.offsets_deg[count / 2]
        } else {
            0.5 * (self.offsets_deg[count / 2 - 1] + self.offsets_deg[count / 2])
        };
        for t in &mut self.turbines {
            if !t.measured[0] {
                // A missing vane is handled as missing (held, then the farm's).
                t.rejected = false;
                continue;
            }
            let off = (wrap_180(t.own_direction_deg - origin) - median).abs();
            let limit = if t.rejected {
                0.5 * threshold_deg
            } else {
                threshold_deg
            };
            t.rejected = off > limit;
            if t.rejected {
                t.measured[0] = false;
            }
        }
    }

    /// Turbine k's filtered direction (deg).
    pub(crate) fn direction_deg(&self, k: usize) -> f64 {
        self.turbines[k].filtered.direction_deg
    }

    /// Where turbine k's direction came from at the last step.
    pub(crate) fn direction_source(&self, k: usize) -> DirectionSource {
        self.turbines[k].source
    }

    /// The farm's scheduling conditions.
    pub(crate) fn scheduled(&self) -> Conditions {
        self.scheduled
    }

    /// The hysteresis on the table's branch, if the lookup holds branches.
    pub(crate) fn branch_hysteresis_deg(&self) -> Option<f64> {
        self.branch_hysteresis_deg
    }

    /// How many reference turbines each scheduling quantity was averaged over at the last step.
    pub(crate) fn support(&self) -> SchedulingSupport {
        self.support
    }
}
