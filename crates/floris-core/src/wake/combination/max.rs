//! FLORIS 4.7's `max` (`core/wake_combination/max.py`): the largest deficit wins,
//! `total = max(total, deficit)` (numpy's `maximum`).

use super::Combination;

/// Maximum-deficit superposition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Max;

impl Combination for Max {
    #[inline]
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64 {
        // numpy's `maximum` propagates NaN; deficits here are finite, so `f64::max` agrees.
        total_mps.max(deficit_mps)
    }
}
