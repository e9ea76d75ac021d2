//! The study's count limits (issue 13): the largest counts a study may ask for, and the
//! simulation-length rule, through floris-core's count helpers. The study's own counts
//! (steps, the controller's period in steps, the table's directions, the averaging window) are
//! [`crate::config::StudyConfig`]'s, checked with these when it is validated, before anything
//! is allocated. This module knows no study type.

use floris_core::count::{self, CountError};

/// Most simulator steps of one run: 24 simulated hours at 10 ms (each step records a few
/// numbers per turbine, ~1 GB for a 3×3 farm at this limit).
pub const MAX_SIM_STEPS: usize = 10_000_000;
/// Most rows of a yaw table (all axes together).
pub const MAX_TABLE_CONDITIONS: usize = 1_000_000;
/// Most scans in the estimator's averaging window (`[lidar] averaging_s / scan_period_s`).
pub const MAX_AVERAGING_SCANS: usize = 1_000_000;

/// Simulator steps over `duration_s` at `dt_s`; `dt_key` names the step in errors.
pub fn sim_steps(dt_key: &str, duration_s: f64, dt_s: f64) -> Result<usize, CountError> {
    count::steps_in(dt_key, duration_s, dt_s, MAX_SIM_STEPS)
}
