//! Wake-added turbulence models (`model_strings.turbulence_model`).

pub mod crespo_hernandez;
pub mod none;
pub mod wake_induced_mixing;

use crate::error::Result;
use crate::wake::WakeSource;

/// FLORIS's threshold (m/s): a rotor point lies inside a wake when that wake's deficit there
/// exceeds it (`sequential_solver`'s `area_overlap` counts such points).
pub const OVERLAP_DEFICIT_MPS: f64 = 0.05;

/// FLORIS's lateral reach of wake-added turbulence, in the source's rotor diameters.
pub const ADDED_TI_LATERAL_REACH_D: f64 = 2.0;

/// FLORIS's downstream reach of wake-added turbulence, in the source's rotor diameters.
pub const ADDED_TI_DOWNSTREAM_REACH_D: f64 = 15.0;

/// Whether a wake deficit (m/s) at a rotor point counts toward the wake's area overlap.
#[inline]
pub fn counts_as_overlap(deficit_mps: f64) -> bool {
    deficit_mps > OVERLAP_DEFICIT_MPS
}

/// The added TI seen by a rotor, scaled by the wake's area overlap: the fraction of the
/// rotor's `n_points` points where [`counts_as_overlap`] holds (`overlap_points`).
#[inline]
pub fn overlap_scaled(overlap_points: usize, n_points: usize, added_ti: f64) -> f64 {
    overlap_points as f64 / n_points as f64 * added_ti
}

/// Whether a rotor at `x_target_m` is within the downstream reach of the added TI of a source
/// at `x_source_m` with rotor diameter `source_diameter_m` (along the wake, m). Written as
/// FLORIS writes it, `x ≤ 15 D + x_i`, so that points at the limit fall the same side.
#[inline]
pub fn within_downstream_reach(x_source_m: f64, x_target_m: f64, source_diameter_m: f64) -> bool {
    x_target_m <= ADDED_TI_DOWNSTREAM_REACH_D * source_diameter_m + x_source_m
}

/// Whether a rotor point `dy_m` across the source's wake axis (either sign) is within the
/// lateral reach of its added TI: `|dy| < 2 D`.
#[inline]
pub fn within_lateral_reach(dy_m: f64, source_diameter_m: f64) -> bool {
    dy_m.abs() < ADDED_TI_LATERAL_REACH_D * source_diameter_m
}

/// The point TI from one wake's (overlap-scaled) added TI and the ambient TI: FLORIS's root
/// sum of squares, `sqrt(TI+² + TI∞²)`. A point keeps the largest over the wakes reaching it.
#[inline]
pub fn combine_with_ambient(added_ti: f64, ambient_ti: f64) -> f64 {
    (added_ti * added_ti + ambient_ti * ambient_ti).sqrt()
}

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
    /// `wake_induced_mixing`: the empirical Gauss family's mixing bookkeeping (no added TI).
    WakeInducedMixing(wake_induced_mixing::WakeInducedMixing),
    /// `none`: wakes add no turbulence.
    None(none::NoAddedTurbulence),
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
            Self::WakeInducedMixing(_) => "wake_induced_mixing",
            Self::None(_) => "none",
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            Self::CrespoHernandez(m) => m.validate(),
            Self::WakeInducedMixing(m) => m.validate(),
            Self::None(_) => Ok(()),
        }
    }
}

impl AddedTurbulence for TurbulenceModel {
    #[inline]
    fn added_ti(&self, source: &WakeSource, dx_m: f64) -> f64 {
        match self {
            Self::CrespoHernandez(m) => m.added_ti(source, dx_m),
            Self::WakeInducedMixing(m) => m.added_ti(source, dx_m),
            Self::None(m) => m.added_ti(source, dx_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn farm_rules_match_floris_masks() {
        assert!(counts_as_overlap(0.050_001) && !counts_as_overlap(0.05));
        assert!((overlap_scaled(3, 9, 0.3) - 0.1).abs() < 1e-15);
        assert!(within_downstream_reach(100.0, 100.0 + 15.0 * 126.0, 126.0));
        assert!(!within_downstream_reach(100.0, 100.1 + 15.0 * 126.0, 126.0));
        assert!(within_lateral_reach(-251.9, 126.0) && !within_lateral_reach(252.0, 126.0));
        assert!((combine_with_ambient(0.08, 0.06) - 0.1).abs() < 1e-15);
    }
}
