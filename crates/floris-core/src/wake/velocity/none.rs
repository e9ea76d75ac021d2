//! FLORIS 4.7's `none` velocity model (`core/wake_velocity/none.py`): no wake deficit anywhere.

use crate::wake::WakeSource;

use super::VelocityDeficit;

/// The `none` velocity model: wakes disabled.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoVelocityDeficit;

impl VelocityDeficit for NoVelocityDeficit {
    type Prepared = ();
    type Slice = ();
    #[inline]
    fn prepare(&self, _: &WakeSource) {}
    #[inline]
    fn slice(&self, _: &(), _: f64) -> Option<()> {
        None
    }
    #[inline]
    fn slice_fraction(&self, _: &(), _: f64, _: f64) -> f64 {
        0.0
    }
    #[inline]
    fn negligible_at(&self, _: &(), _: f64, _: f64, _: f64) -> bool {
        true
    }
    #[inline]
    fn slice_negligible(&self, _: &(), _: f64, _: f64) -> bool {
        true
    }
    /// No wake anywhere.
    #[inline]
    fn lateral_reach(&self, _: &(), _: f64) -> super::LateralReach {
        super::LateralReach {
            at_rotor_m: 0.0,
            per_m: 0.0,
        }
    }
}
