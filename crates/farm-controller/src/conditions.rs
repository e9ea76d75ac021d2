//! Conditioning of the measured wind: a first-order low-pass per turbine, the farm's
//! scheduling conditions (the mean over reference turbines) and a hysteresis band on them, so
//! the feedforward yaw does not chatter when the measured direction jitters.

use serde::{Deserialize, Serialize};

use crate::angle::{wrap_180, wrap_360};
use crate::error::ConfigError;
use crate::pi::check_non_negative;
use crate::table::Conditions;

/// Settings of the condition filter. All zero (the default) passes the measurements through.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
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
    /// Turbines whose (filtered) measurements are averaged into the farm's scheduling conditions;
    /// `None` means all. The front row is the natural choice.
    pub reference_turbines: Option<Vec<String>>,
}

impl ConditionFilterConfig {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("conditions.time_constant_s", self.time_constant_s),
            ("conditions.hysteresis_deg", self.hysteresis_deg),
            ("conditions.hysteresis_mps", self.hysteresis_mps),
            ("conditions.hysteresis_ti", self.hysteresis_ti),
        ] {
            check_non_negative(field, v)?;
        }
        Ok(())
    }
}

/// One turbine's measured wind, as the filter sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wind {
    pub direction_deg: f64,
    pub speed_mps: f64,
    pub turbulence_intensity: f64,
}

/// The filter's state.
#[derive(Debug, Clone)]
pub(crate) struct ConditionFilter {
    /// Ts/(τ+Ts).
    alpha: f64,
    hysteresis: Conditions,
    reference: Vec<usize>,
    filtered: Vec<Wind>,
    scheduled: Conditions,
    started: bool,
}

impl ConditionFilter {
    pub(crate) fn new(
        config: &ConditionFilterConfig,
        reference: Vec<usize>,
        n: usize,
        ts_s: f64,
    ) -> Self {
        let zero = Wind {
            direction_deg: 0.0,
            speed_mps: 0.0,
            turbulence_intensity: 0.0,
        };
        Self {
            alpha: ts_s / (config.time_constant_s + ts_s),
            hysteresis: Conditions {
                wind_direction_deg: config.hysteresis_deg,
                wind_speed_mps: config.hysteresis_mps,
                turbulence_intensity: config.hysteresis_ti,
            },
            reference,
            filtered: vec![zero; n],
            scheduled: Conditions {
                wind_direction_deg: 0.0,
                wind_speed_mps: 0.0,
                turbulence_intensity: 0.0,
            },
            started: false,
        }
    }

    /// Feeds one sample of every turbine's wind (`wind(k)`); the first sample initialises.
    pub(crate) fn update(&mut self, wind: impl Fn(usize) -> Wind) {
        let a = if self.started { self.alpha } else { 1.0 };
        for (k, f) in self.filtered.iter_mut().enumerate() {
            let m = wind(k);
            f.direction_deg =
                wrap_360(f.direction_deg + a * wrap_180(m.direction_deg - f.direction_deg));
            f.speed_mps += a * (m.speed_mps - f.speed_mps);
            f.turbulence_intensity += a * (m.turbulence_intensity - f.turbulence_intensity);
        }
        // Farm mean over the reference turbines; the direction as a mean offset from the first,
        // which is the circular mean for any spread below 180°.
        let first = self.filtered[self.reference[0]].direction_deg;
        let (mut d, mut s, mut t) = (0.0, 0.0, 0.0);
        for &k in &self.reference {
            let f = &self.filtered[k];
            d += wrap_180(f.direction_deg - first);
            s += f.speed_mps;
            t += f.turbulence_intensity;
        }
        let n = self.reference.len() as f64;
        let mean = Conditions {
            wind_direction_deg: wrap_360(first + d / n),
            wind_speed_mps: s / n,
            turbulence_intensity: t / n,
        };
        if !self.started {
            self.scheduled = mean;
            self.started = true;
            return;
        }
        let h = &self.hysteresis;
        let sch = &mut self.scheduled;
        if wrap_180(mean.wind_direction_deg - sch.wind_direction_deg).abs() > h.wind_direction_deg {
            sch.wind_direction_deg = mean.wind_direction_deg;
        }
        if (mean.wind_speed_mps - sch.wind_speed_mps).abs() > h.wind_speed_mps {
            sch.wind_speed_mps = mean.wind_speed_mps;
        }
        if (mean.turbulence_intensity - sch.turbulence_intensity).abs() > h.turbulence_intensity {
            sch.turbulence_intensity = mean.turbulence_intensity;
        }
    }

    /// Turbine k's filtered direction (deg).
    pub(crate) fn direction_deg(&self, k: usize) -> f64 {
        self.filtered[k].direction_deg
    }

    /// The farm's scheduling conditions.
    pub(crate) fn scheduled(&self) -> Conditions {
        self.scheduled
    }
}
