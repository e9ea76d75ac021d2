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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum TurbulenceModel {
    /// `crespo_hernandez`: Crespo & Hernández (1996) as FLORIS implements it.
    #[default]
    CrespoHernandez,
    /// `crespo_hernandez` with explicit parameters.
    CrespoHernandezWith(crespo_hernandez::CrespoHernandez),
}

impl TurbulenceModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        "crespo_hernandez"
    }
    /// The Crespo–Hernández parameters in force.
    pub fn crespo_hernandez(&self) -> crespo_hernandez::CrespoHernandez {
        match self {
            Self::CrespoHernandez => crespo_hernandez::CrespoHernandez::default(),
            Self::CrespoHernandezWith(m) => *m,
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        self.crespo_hernandez().validate()
    }
}

impl AddedTurbulence for TurbulenceModel {
    #[inline]
    fn added_ti(&self, source: &WakeSource, dx_m: f64) -> f64 {
        match self {
            Self::CrespoHernandez => {
                crespo_hernandez::CrespoHernandez::default().added_ti(source, dx_m)
            }
            Self::CrespoHernandezWith(m) => m.added_ti(source, dx_m),
        }
    }
}
