//! FLORIS 4.7's `crespo_hernandez` wake-added turbulence
//! (`core/wake_turbulence/crespo_hernandez.py`):
//! `TI+ = constant · a^ai · TI∞^initial · (dx/D)^downstream`.
//!
//! **The `constant` trap.** FLORIS's code default is `constant = 0.9`, but its default input file
//! (`default_inputs.yaml`, which every FLORIS user starts from, and the reference cases) sets
//! 0.5. Our default follows the input file: 0.5. Set it explicitly to get the code default.

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::AddedTurbulence;

/// Parameters of the `crespo_hernandez` model. Defaults: FLORIS's default *input file*.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrespoHernandez {
    /// Exponent on the ambient TI.
    pub initial: f64,
    /// Scale of the added TI (0.5 in FLORIS's input file, 0.9 in its code).
    pub constant: f64,
    /// Exponent on the axial induction.
    pub ai: f64,
    /// Exponent on the downstream distance in diameters.
    pub downstream: f64,
}

impl Default for CrespoHernandez {
    fn default() -> Self {
        Self {
            initial: 0.1,
            constant: 0.5,
            ai: 0.8,
            downstream: -0.32,
        }
    }
}

impl CrespoHernandez {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("initial", self.initial),
            ("constant", self.constant),
            ("ai", self.ai),
            ("downstream", self.downstream),
        ] {
            check_param("wake_turbulence_parameters.crespo_hernandez", n, v)?;
        }
        Ok(())
    }
}

impl AddedTurbulence for CrespoHernandez {
    #[inline]
    fn added_ti(&self, s: &WakeSource, dx_m: f64) -> f64 {
        // FLORIS's masks: points with dx ≤ −0.1 get 0; points with −0.1 < dx ≤ 0.1 are
        // evaluated at dx + 1 m (its way of avoiding 0^negative).
        if dx_m <= -0.1 {
            return 0.0;
        }
        let dx = if dx_m <= 0.1 { dx_m + 1.0 } else { dx_m };
        let ti = self.constant
            * s.axial_induction.powf(self.ai)
            * s.ambient_turbulence_intensity.powf(self.initial)
            * (dx / s.rotor_diameter_m).powf(self.downstream);
        // FLORIS applies nan_to_num(posinf=0).
        if ti.is_finite() { ti } else { 0.0 }
    }
}
