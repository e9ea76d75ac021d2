//! FLORIS 4.7's `none` deflection (`core/wake_deflection/none.py`): wakes stay on the hub axis.
//! FLORIS raises when a turbine is yawed under it; [`crate::FarmEvaluator`] refuses such yaw
//! with an error naming it.

use crate::wake::WakeSource;

use super::Deflection;

/// The `none` deflection model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoDeflection;

impl Deflection for NoDeflection {
    type Prepared = ();
    #[inline]
    fn prepare(&self, _: &WakeSource) {}
    #[inline]
    fn deflection_m(&self, _: &(), _: f64) -> f64 {
        0.0
    }
    #[inline]
    fn deflection_bound_m(&self, _: &(), _: f64) -> f64 {
        0.0
    }
}
