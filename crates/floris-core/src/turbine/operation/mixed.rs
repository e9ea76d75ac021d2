//! `mixed` (FLORIS `MixedOperationTurbine`): per turbine, `cosine-loss` when yawed,
//! `simple-derating` when derated (set-point below [`POWER_SETPOINT_DEFAULT_W`]), `simple`
//! otherwise. A disabled turbine (set-point ≤ [`POWER_SETPOINT_DISABLED_W`]) runs unyawed.
//! Yawed *and* derated is an error (FLORIS raises); [`check`] tests for it before a solve.

use super::{
    Controls, POWER_SETPOINT_DEFAULT_W, POWER_SETPOINT_DISABLED_W, cosine_loss, simple,
    simple_derating,
};
use crate::error::{FlorisError, Result};
use crate::turbine::{OperatingPoint, Turbine};

/// The yaw the model sees: zero for a disabled turbine.
#[inline]
fn yaw_seen_rad(c: &Controls) -> f64 {
    if c.power_setpoint_w <= POWER_SETPOINT_DISABLED_W {
        0.0
    } else {
        c.yaw_rad
    }
}

/// The operating point of the `mixed` model.
#[inline]
pub fn operate(t: &Turbine, v: f64, c: &Controls, air_density_kg_m3: f64) -> OperatingPoint {
    let yaw_rad = yaw_seen_rad(c);
    if yaw_rad != 0.0 {
        cosine_loss::operate(t, v, yaw_rad, air_density_kg_m3)
    } else if c.power_setpoint_w < POWER_SETPOINT_DEFAULT_W {
        simple_derating::operate(t, v, c.power_setpoint_w, air_density_kg_m3)
    } else {
        simple::operate(t, v, air_density_kg_m3)
    }
}

/// FLORIS's incompatibility check: turbine `k` may not be both yawed and derated.
pub fn check(k: usize, c: &Controls) -> Result<()> {
    if yaw_seen_rad(c) != 0.0 && c.power_setpoint_w < POWER_SETPOINT_DEFAULT_W {
        return Err(FlorisError::InvalidValue {
            field: format!("power_setpoint_w[{k}]"),
            value: c.power_setpoint_w,
            reason: "the `mixed` operation model takes a yaw or a power set-point, not both: \
                     a yawed turbine's set-point must be >= 1e12 (none)",
        });
    }
    Ok(())
}
