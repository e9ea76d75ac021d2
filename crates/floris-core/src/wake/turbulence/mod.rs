//! Wake-added turbulence models (`model_strings.turbulence_model`).

pub mod crespo_hernandez;

use crate::error::Result;
use crate::wake::WakeSource;

/// A wake-added turbulence model.
pub trait AddedTurbulence {
    /// The turbulence intensity the source's wake adds at `dx_m` downstream (before FLORIS's
    /// area-overlap and reach rules, which the solver applies). 0 upstream.
    fn added_ti(&self, source: &WakeSource, dx_m: f64) -> f64;
}

/// The wake-added turbulence models, keyed by FLORIS's model string.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum TurbulenceModel {
    /// `crespo_hernandez`: Crespo & Hernández (1996) as FLORIS implements it.
    CrespoHernandez(crespo_hernandez::CrespoHernandez),
}

impl Default for TurbulenceModel {
    fn default() -> Self {
        Self::CrespoHernandez(crespo_hernandez::CrespoHernandez::default())
    }
}

impl TurbulenceModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::CrespoHernandez(_) => "crespo_hernandez",
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            Self::CrespoHernandez(m) => m.validate(),
        }
    }
}

impl AddedTurbulence for TurbulenceModel {
    #[inline]
    fn added_ti(&self, source: &WakeSource, dx_m: f64) -> f64 {
        match self {
            Self::CrespoHernandez(m) => m.added_ti(source, dx_m),
        }
    }
}
