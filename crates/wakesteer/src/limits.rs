//! The study's counts, checked once through floris-core's count helpers before anything is
//! allocated: simulation steps, the controller's sample period as a whole number of simulator
//! steps, the feedforward and oracle tables' directions (issue 13).

use floris_core::count::{self, CountError};

use crate::config::{LidarSection, StudyConfig};

/// Most simulator steps of one run: 24 simulated hours at 10 ms (each step records a few
/// numbers per turbine, ~1 GB for a 3×3 farm at this limit).
pub const MAX_SIM_STEPS: usize = 10_000_000;
/// Most rows of a yaw table (all axes together).
pub const MAX_TABLE_CONDITIONS: usize = 1_000_000;

/// Simulator steps over `duration_s` at `dt_s`; `key` names the duration (the step is named
/// as `dt_key`).
pub fn sim_steps(dt_key: &str, duration_s: f64, dt_s: f64) -> Result<usize, CountError> {
    count::steps_in(dt_key, duration_s, dt_s, MAX_SIM_STEPS)
}

/// The feedforward table's direction count (`[feedforward] table_directions_deg`).
pub fn table_directions(study: &StudyConfig) -> Result<usize, CountError> {
    let [first, last, step] = study.feedforward.table_directions_deg;
    count::grid_points(
        "feedforward.table_directions_deg",
        first,
        last,
        step,
        MAX_TABLE_CONDITIONS,
    )
}

/// The oracle table's direction count (`[feedforward] oracle_directions_deg`).
pub fn oracle_directions(study: &StudyConfig) -> Result<usize, CountError> {
    let [first, last, step] = study.feedforward.oracle_directions_deg;
    count::grid_points(
        "feedforward.oracle_directions_deg",
        first,
        last,
        step,
        MAX_TABLE_CONDITIONS,
    )
}

/// Simulator steps of the study's runs (`[simulation] end_time_s / dt_s`).
pub fn study_steps(study: &StudyConfig) -> Result<usize, CountError> {
    let s = &study.simulation;
    sim_steps("simulation.dt_s", s.end_time_s, s.dt_s)
}

/// Simulator steps per controller sample: `[controller] ts_s` must be a whole multiple of
/// `[simulation] dt_s` within [`count::MULTIPLE_TOLERANCE`] (a silent rounding would run the PI
/// at one period while it integrates over another).
pub fn controller_every(study: &StudyConfig) -> Result<usize, CountError> {
    count::whole_multiple(
        "controller.ts_s",
        study.controller.ts_s,
        "simulation.dt_s",
        study.simulation.dt_s,
    )
}

/// Most scans in the estimator's averaging window (`[lidar] averaging_s / scan_period_s`).
pub const MAX_AVERAGING_SCANS: usize = 1_000_000;

/// Lidar scans in the estimator's averaging window, rounded, at least 1.
pub fn averaging_scans(lidar: &LidarSection) -> Result<usize, CountError> {
    count::steps_in(
        "lidar.averaging_s / lidar.scan_period_s",
        lidar.averaging_s,
        lidar.scan_period_s,
        MAX_AVERAGING_SCANS,
    )
}

/// Every count of the study, checked (called by [`StudyConfig::validate`]).
pub fn check(study: &StudyConfig) -> Result<(), CountError> {
    study_steps(study)?;
    controller_every(study)?;
    table_directions(study)?;
    oracle_directions(study)?;
    averaging_scans(&study.lidar)?;
    Ok(())
}
