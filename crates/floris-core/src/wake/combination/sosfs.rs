//! FLORIS 4.7's `sosfs` (`core/wake_combination/sosfs.py`): `total = hypot(total, deficit)`,
//! deficits being free-stream-scaled (fraction × `u_initial`).

use super::Combination;

/// Sum of squares, free-stream superposition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sosfs;

impl Combination for Sosfs {
    #[inline]
    fn combine(&self, total_mps: f64, deficit_mps: f64) -> f64 {
        total_mps.hypot(deficit_mps)
    }
}
