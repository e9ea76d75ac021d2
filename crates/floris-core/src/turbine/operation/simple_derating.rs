//! `simple-derating` (FLORIS `SimpleDeratingTurbine`): `simple`, with power capped at the
//! set-point and the thrust coefficient scaled by the same fraction (never raised).

use super::{aligned_axial_induction, np_minimum, simple};
use crate::turbine::{OperatingPoint, Turbine};

/// The operating point of the `simple-derating` model at power set-point `setpoint_w`.
#[inline]
pub fn operate(t: &Turbine, v: f64, setpoint_w: f64, air_density_kg_m3: f64) -> OperatingPoint {
    let base = simple::operate(t, v, air_density_kg_m3);
    // FLORIS: fraction = set-point / base power (0/0 gives NaN there too).
    let fraction = setpoint_w / base.power_w;
    let thrust_coefficient =
        np_minimum(base.thrust_coefficient, fraction * base.thrust_coefficient);
    OperatingPoint {
        thrust_coefficient,
        axial_induction: aligned_axial_induction(thrust_coefficient),
        rotor_effective_velocity_mps: base.rotor_effective_velocity_mps,
        power_w: np_minimum(base.power_w, setpoint_w),
    }
}
