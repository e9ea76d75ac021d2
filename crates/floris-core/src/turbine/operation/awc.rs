//! `awc` (FLORIS `AWCTurbine`): `simple`, and under the helix strategy power and thrust
//! reduced as `x·(1 − (b + c·x)·A^a)` with A the helix amplitude (deg) and x the baseline power
//! (W) or thrust coefficient. FLORIS refuses helix turbines at or near rated power
//! ([`near_rated`]).

use super::{AwcMode, Controls, aligned_axial_induction, simple};
use crate::turbine::{OperatingPoint, Turbine};

/// The helix parameters of a turbine file's `power_thrust_table` (`helix_a`, …).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelixParameters {
    /// `helix_a`: the amplitude exponent.
    pub a: f64,
    /// `helix_power_b`.
    pub power_b: f64,
    /// `helix_power_c` (per W).
    pub power_c: f64,
    /// `helix_thrust_b`.
    pub thrust_b: f64,
    /// `helix_thrust_c`.
    pub thrust_c: f64,
}

/// FLORIS's `AWC_model`.
#[inline]
fn awc_model(a: f64, b: f64, c: f64, base: f64, amplitude_deg: f64) -> f64 {
    base * (1.0 - (b + c * base) * amplitude_deg.powf(a))
}

/// The operating point of the `awc` model.
#[inline]
pub fn operate(
    t: &Turbine,
    p: &HelixParameters,
    v: f64,
    c: &Controls,
    air_density_kg_m3: f64,
) -> OperatingPoint {
    let base = simple::operate(t, v, air_density_kg_m3);
    if c.awc_mode == AwcMode::Baseline {
        return base;
    }
    let a = c.awc_amplitude_deg;
    let thrust_coefficient = awc_model(p.a, p.thrust_b, p.thrust_c, base.thrust_coefficient, a);
    OperatingPoint {
        thrust_coefficient,
        axial_induction: aligned_axial_induction(thrust_coefficient),
        rotor_effective_velocity_mps: base.rotor_effective_velocity_mps,
        power_w: awc_model(p.a, p.power_b, p.power_c, base.power_w, a),
    }
}

/// FLORIS's refusal: the baseline power (W) is `numpy.isclose` to the table's rated power,
/// where the helix model is not defined.
pub fn near_rated(t: &Turbine, baseline_power_w: f64) -> bool {
    let rated_kw = t.power_w.iter().copied().fold(f64::NEG_INFINITY, f64::max) / 1e3;
    (baseline_power_w / 1000.0 - rated_kw).abs() <= 1e-8 + 1e-5 * rated_kw.abs()
}
