//! FLORIS 4.7's `none` wake-added turbulence (`core/wake_turbulence/none.py`): wakes add no
//! turbulence, every rotor sees the ambient TI.

use crate::wake::WakeSource;

use super::AddedTurbulence;

/// The `none` turbulence model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoAddedTurbulence;

impl AddedTurbulence for NoAddedTurbulence {
    #[inline]
    fn added_ti(&self, _: &WakeSource, _: f64) -> f64 {
        0.0
    }
}
