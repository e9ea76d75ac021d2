//! One discrete PI controller, u = Kp·e + Ki·∫e, with back-calculation anti-windup.
//!
//! Discretisation (default Tustin, the trapezoidal rule):
//! `I_k = I_{k−1} + Ki·Ts·(e_k + e_{k−1})/2`, `u_k = Kp·e_k + I_k`. It integrates a ramp exactly
//! and runs Ki·Ts/2 ahead of a step; backward Euler (`I_k = I_{k−1} + Ki·Ts·e_k`) is offered too and
//! runs Ki·Ts ahead. Both are O(Ts) from the continuous response
//! (tests/pi_analytic.rs checks this against the analytic step and ramp responses).
//!
//! Anti-windup by back-calculation: after the limiter turns the demand u into the applied
//! output u_a, `I_k += (Ts/Tt)·(u_a − u)`. With the default tracking time Tt = Ts the integrator
//! is reset to exactly what the actuator delivered, so a long saturation stores no windup and
//! the output leaves the bound on the first sample the demand asks it to.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Continuous PI gains, K(s) = Kp + Ki/s, from wake-centre error (m) to yaw (deg): the units of
/// the paper's identified plant (m/deg) inverted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PiGains {
    /// Proportional gain Kp (deg/m).
    pub kp_deg_per_m: f64,
    /// Integral gain Ki (deg/(m·s)).
    pub ki_deg_per_m_s: f64,
}

/// How the continuous integrator is discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Discretisation {
    /// Trapezoidal rule (Tustin / bilinear).
    #[default]
    Tustin,
    /// Backward Euler (rectangle at the new sample).
    BackwardEuler,
}

/// Anti-windup scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AntiWindup {
    /// Back-calculation with tracking time constant `tracking_time_s` (≥ Ts; `None` means Ts).
    BackCalculation {
        /// Tracking time constant Tt (s); Ts/Tt is the share of the saturation excess removed
        /// from the integrator each sample.
        #[serde(default)]
        tracking_time_s: Option<f64>,
    },
    /// No anti-windup: the integrator ignores the limiter. Only for comparison — it winds up.
    None,
}

impl Default for AntiWindup {
    fn default() -> Self {
        Self::BackCalculation {
            tracking_time_s: None,
        }
    }
}

/// A discrete PI controller with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscretePi {
    gains: PiGains,
    ts_s: f64,
    method: Discretisation,
    /// Ts/Tt, 0 without anti-windup.
    tracking_gain: f64,
    integral: f64,
    previous_error: f64,
}

pub(crate) fn check_positive(field: &str, value: f64) -> Result<f64, ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ConfigError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Finite (else "must be finite") and not negative (else "must be >= 0").
pub(crate) fn check_non_negative(field: &str, value: f64) -> Result<f64, ConfigError> {
    check_finite(field, value)?;
    if value < 0.0 {
        return Err(ConfigError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be >= 0",
        });
    }
    Ok(value)
}

pub(crate) fn check_finite(field: &str, value: f64) -> Result<f64, ConfigError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ConfigError::InvalidValue {
            field: field.to_string(),
            value,
            reason: "must be finite",
        })
    }
}

impl DiscretePi {
    /// A PI at rest (zero integral, zero previous error) for sample time `ts_s`.
    pub fn new(
        gains: PiGains,
        ts_s: f64,
        method: Discretisation,
        anti_windup: AntiWindup,
    ) -> Result<Self, ConfigError> {
        check_positive("ts_s", ts_s)?;
        check_finite("feedback.kp_deg_per_m", gains.kp_deg_per_m)?;
        check_finite("feedback.ki_deg_per_m_s", gains.ki_deg_per_m_s)?;
        let tracking_gain = match anti_windup {
            AntiWindup::None => 0.0,
            AntiWindup::BackCalculation { tracking_time_s } => {
                let tt = tracking_time_s.unwrap_or(ts_s);
                if !(tt.is_finite() && tt >= ts_s) {
                    return Err(ConfigError::InvalidValue {
                        field: "feedback.anti_windup.tracking_time_s".into(),
                        value: tt,
                        reason: "must be finite and >= ts_s (a shorter one over-corrects)",
                    });
                }
                ts_s / tt
            }
        };
        Ok(Self {
            gains,
            ts_s,
            method,
            tracking_gain,
            integral: 0.0,
            previous_error: 0.0,
        })
    }

    /// The gains.
    pub fn gains(&self) -> PiGains {
        self.gains
    }

    /// The sample time (s).
    pub fn ts_s(&self) -> f64 {
        self.ts_s
    }

    /// The integrator state (deg).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    fn integral_after(&self, error: f64) -> f64 {
        let ki_ts = self.gains.ki_deg_per_m_s * self.ts_s;
        match self.method {
            Discretisation::Tustin => self.integral + ki_ts * 0.5 * (error + self.previous_error),
            Discretisation::BackwardEuler => self.integral + ki_ts * error,
        }
    }

    /// Advances one sample with error `error`; `limit` maps the demand to what is applied
    /// (saturation, rate limit, ...); returns the applied output. The integrator is
    /// back-calculated from the difference.
    pub fn step(&mut self, error: f64, limit: impl FnOnce(f64) -> f64) -> f64 {
        let integral = self.integral_after(error);
        let demand = self.gains.kp_deg_per_m * error + integral;
        let applied = limit(demand);
        self.integral = integral + self.tracking_gain * (applied - demand);
        self.previous_error = error;
        applied
    }

    /// Sets the state so that the next output for `error` continues from `output` with no jump
    /// (bumpless start or resume): the integral absorbs the difference.
    pub fn align(&mut self, output: f64, error: f64) {
        self.integral = output - self.gains.kp_deg_per_m * error;
        self.previous_error = error;
    }
}
