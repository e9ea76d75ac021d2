//! FLORIS 4.7's `wake_induced_mixing` (`core/wake_turbulence/wake_induced_mixing.py`), the
//! turbulence model of the empirical Gauss family. It adds no turbulence intensity: it gives
//! each wake's contribution `a_i / x²` (a the source's axial induction, x the downstream
//! distance in the **target's** rotor diameters, at least 0.1) to a downstream turbine's
//! wake-induced mixing, which FLORIS's `empirical_gauss_solver` books per pair of turbines and
//! the empirical Gauss velocity and deflection models take. `atmospheric_ti_gain` seeds each
//! turbine's own mixing with `gain · TI∞` (FLORIS warns that a nonzero gain is unvetted).

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::AddedTurbulence;

/// Parameters of `wake_induced_mixing`; the default is FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct WakeInducedMixing {
    /// The ambient TI's contribution to each turbine's own mixing.
    pub atmospheric_ti_gain: f64,
}

impl WakeInducedMixing {
    pub(crate) fn validate(&self) -> Result<()> {
        check_param(
            "wake_turbulence_parameters.wake_induced_mixing",
            "atmospheric_ti_gain",
            self.atmospheric_ti_gain,
        )
    }

    /// One wake's contribution to a downstream turbine's mixing (before FLORIS's area-overlap
    /// scaling): `axial_induction / distance_d²`.
    #[inline]
    pub fn mixing(&self, axial_induction: f64, distance_d: f64) -> f64 {
        axial_induction / (distance_d * distance_d)
    }
}

impl AddedTurbulence for WakeInducedMixing {
    /// No added TI: FLORIS's empirical Gauss solver leaves the TI field at the ambient TI.
    #[inline]
    fn added_ti(&self, _source: &WakeSource, _dx_m: f64) -> f64 {
        0.0
    }
}
