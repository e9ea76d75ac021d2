//! `cosine-loss` (FLORIS 4.7 `CosineLossTurbine`, the default): thrust `Ct(v)·cos γ·cos τ/cos τ_ref`,
//! power-table speed `v·(ρ/ρ_ref)^(1/3)·cos(γ)^(p_γ/3)·(cos τ/cos τ_ref)^(p_τ/3)`.
//!
//! τ is the tilt: the reference tilt for a fixed-bottom turbine (the tilt factors are then 1
//! and are skipped), or, with `correct_cp_ct_for_tilt`, the floating tilt table at the
//! rotor-average speed for thrust and at the yaw- and density-corrected speed for power, as
//! FLORIS evaluates them. FLORIS's axial induction divides by `cos γ·cos τ_ref/cos τ_ref`
//! (it passes the reference tilt there, not the table's), i.e. by `cos γ`.

use crate::turbine::{OperatingPoint, Turbine, pow_unless_one};

/// The operating point of the `cosine-loss` model.
#[inline]
pub fn operate(t: &Turbine, v: f64, yaw_rad: f64, air_density_kg_m3: f64) -> OperatingPoint {
    let cos_yaw = yaw_rad.cos();
    let mut thrust_coefficient = t.table_thrust_coefficient(v) * cos_yaw;
    let tilt = t.tilt_correction.as_ref();
    if let Some(tilt) = tilt {
        thrust_coefficient =
            thrust_coefficient * tilt.tilt_deg(v).to_radians().cos() / tilt.cos_ref_tilt;
    }
    // FLORIS: 0.5 / cos(yaw) * (1 - sqrt(1 - Ct·cos(yaw))).
    let axial_induction = 0.5 / cos_yaw * (1.0 - (1.0 - thrust_coefficient * cos_yaw).sqrt());
    let mut rotor_effective_velocity_mps = v
        * pow_unless_one(air_density_kg_m3 / t.ref_air_density_kg_m3, 1.0 / 3.0)
        * pow_unless_one(cos_yaw, t.cosine_loss_exponent_yaw / 3.0);
    if let Some(tilt) = tilt {
        let cos_tilt = tilt
            .tilt_deg(rotor_effective_velocity_mps)
            .to_radians()
            .cos();
        rotor_effective_velocity_mps *=
            (cos_tilt / tilt.cos_ref_tilt).powf(tilt.cosine_loss_exponent_tilt / 3.0);
    }
    OperatingPoint {
        thrust_coefficient,
        axial_induction,
        rotor_effective_velocity_mps,
        power_w: t.power_at_w(rotor_effective_velocity_mps),
    }
}
