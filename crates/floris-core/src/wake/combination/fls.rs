//! FLORIS 4.7's `fls` (`core/wake_combination/fls.py`): freestream linear superposition,
//! `total = total + deficit`.

use super::Combination;

/// Freestream linear superposition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fls;

impl Combination for Fls {
    #[inline]
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64 {
        total_mps + deficit_mps
    }
}
