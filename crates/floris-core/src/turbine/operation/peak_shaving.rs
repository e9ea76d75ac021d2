//! `peak-shaving` (FLORIS `PeakShavingTurbine`): where the turbine's TI reaches the
//! threshold, its thrust `Ct·v²` is capped at `(1 − fraction)` of the table's peak, and power
//! is scaled by the ratio of `Ct·(1 − a)` capped to uncapped.

use super::{aligned_axial_induction, simple};
use crate::turbine::{OperatingPoint, Turbine};

/// `peak_shaving_fraction` and `peak_shaving_TI_threshold` of a turbine file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakShavingParameters {
    /// Fraction of the peak thrust removed.
    pub fraction: f64,
    /// TI at or above which the cap applies.
    pub ti_threshold: f64,
}

/// The capped thrust coefficient.
#[inline]
fn thrust_coefficient(
    t: &Turbine,
    p: &PeakShavingParameters,
    v: f64,
    base_ct: f64,
    turbulence_intensity: f64,
) -> f64 {
    if turbulence_intensity >= p.ti_threshold {
        // FLORIS floors the speed at 0.01 m/s against a division by zero.
        let v = v.max(0.01);
        let max_allowed = (1.0 - p.fraction) * t.peak_thrust_prime / (v * v);
        super::np_minimum(base_ct, max_allowed)
    } else {
        base_ct
    }
}

/// The operating point of the `peak-shaving` model at the turbine's rotor-mean TI.
#[inline]
pub fn operate(
    t: &Turbine,
    p: &PeakShavingParameters,
    v: f64,
    air_density_kg_m3: f64,
    turbulence_intensity: f64,
) -> OperatingPoint {
    let base = simple::operate(t, v, air_density_kg_m3);
    let ct = thrust_coefficient(t, p, v, base.thrust_coefficient, turbulence_intensity);
    let axial_induction = aligned_axial_induction(ct);
    let fraction =
        (ct * (1.0 - axial_induction)) / (base.thrust_coefficient * (1.0 - base.axial_induction));
    OperatingPoint {
        thrust_coefficient: ct,
        axial_induction,
        rotor_effective_velocity_mps: base.rotor_effective_velocity_mps,
        power_w: fraction * base.power_w,
    }
}
