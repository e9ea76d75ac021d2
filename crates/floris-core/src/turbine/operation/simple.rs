//! `simple` (FLORIS `SimpleTurbine`): the tables at the rotor-average speed; yaw and tilt
//! are ignored, power sees the air-density correction only.

use crate::turbine::{OperatingPoint, Turbine};

use super::aligned_axial_induction;

/// The speed fed to the power table: `v·(ρ/ρ_ref)^(1/3)`.
#[inline]
pub(crate) fn effective_velocity_mps(t: &Turbine, v: f64, air_density_kg_m3: f64) -> f64 {
    v * crate::turbine::pow_unless_one(air_density_kg_m3 / t.ref_air_density_kg_m3, 1.0 / 3.0)
}

/// The operating point of the `simple` model.
#[inline]
pub fn operate(t: &Turbine, v: f64, air_density_kg_m3: f64) -> OperatingPoint {
    let thrust_coefficient = t.table_thrust_coefficient(v);
    let rotor_effective_velocity_mps = effective_velocity_mps(t, v, air_density_kg_m3);
    OperatingPoint {
        thrust_coefficient,
        axial_induction: aligned_axial_induction(thrust_coefficient),
        rotor_effective_velocity_mps,
        power_w: t.power_at_w(rotor_effective_velocity_mps),
    }
}
