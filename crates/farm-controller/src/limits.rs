//! Actuator limits: yaw bounds and yaw rate.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::pi::{check_finite, check_positive};

/// Bounds on the yaw misalignment and the actuator's slew rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorLimits {
    /// Lowest yaw (deg, FLORIS sign).
    pub yaw_min_deg: f64,
    /// Highest yaw (deg).
    pub yaw_max_deg: f64,
    /// Largest nacelle slew rate (deg/s).
    pub rate_deg_s: f64,
}

impl Default for ActuatorLimits {
    /// ±40° (the paper's optimisation bounds) and 0.3°/s (a typical multi-MW yaw drive).
    fn default() -> Self {
        Self {
            yaw_min_deg: -40.0,
            yaw_max_deg: 40.0,
            rate_deg_s: 0.3,
        }
    }
}

impl ActuatorLimits {
    /// Checks the bounds are finite and ordered and the rate positive.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_finite("actuator.yaw_min_deg", self.yaw_min_deg)?;
        check_finite("actuator.yaw_max_deg", self.yaw_max_deg)?;
        if self.yaw_max_deg < self.yaw_min_deg {
            return Err(ConfigError::InvalidValue {
                field: "actuator.yaw_max_deg".into(),
                value: self.yaw_max_deg,
                reason: "must be >= actuator.yaw_min_deg",
            });
        }
        check_positive("actuator.rate_deg_s", self.rate_deg_s)?;
        Ok(())
    }

    /// Clamps a yaw demand to the bounds.
    #[inline]
    pub fn saturate(&self, yaw_deg: f64) -> f64 {
        yaw_deg.clamp(self.yaw_min_deg, self.yaw_max_deg)
    }

    /// Largest change in one sample of `ts_s` (deg).
    #[inline]
    pub fn max_step_deg(&self, ts_s: f64) -> f64 {
        self.rate_deg_s * ts_s
    }

    /// Saturates `demand_deg` and moves from `previous_deg` toward it by at most one sample's
    /// rate: the output stays within the bounds whenever `previous_deg` is.
    #[inline]
    pub fn apply(&self, previous_deg: f64, demand_deg: f64, ts_s: f64) -> f64 {
        let step = self.max_step_deg(ts_s);
        previous_deg + (self.saturate(demand_deg) - previous_deg).clamp(-step, step)
    }
}
