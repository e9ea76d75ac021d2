//! The oracle reference (`oracle`, issue 24 item 1): what FF's optimiser would set if it knew
//! the plant and the wind.
//!
//! Its set-points are FF's optimiser's ([`crate::feedforward::optimise`]: the brute force with
//! the rows tied where rows are abreast of the wind — the 3×3 at 270° — and Serial-Refine to
//! FF's step elsewhere, FF's bounds) on the **plant's true model**: floris-core's model with
//! the plant's deflection scale as `deflection_gain` and its expansion scale as
//! `expansion_scale` ([`plant_model`]). They are tabulated once per plant over
//! `[feedforward] oracle_directions_deg` (default 250…290° every 0.25°, the directions the
//! scenarios reach: the ±1 m/s cross-wind turns the flow 7.1°, the drift's 4° standard
//! deviation over hours reaches about 3σ), branch-consistent within
//! `[feedforward] continuity_tolerance_pct` (a step-by-step tracker should not flip between
//! the mirror branches at every node), and looked up at every controller update at the **true**
//! inflow direction at the front row (the simulator's `inflow_direction_deg`: no turbulence, no
//! vane bias, no filter lag), with no hysteresis and, inside an interval where the branches
//! swap, the nearer node's set-points. The commands go through the same bounds and rate limit
//! as every controller's ([`crate::controller`]).
//!
//! It is the **steady optimum tracked step by step, not a strict upper bound**: the plant is
//! dynamic and turbulent, the rate limit makes the oracle lag a moving optimum, and a dynamic
//! controller may beat the steady optimum (a yaw that leads a direction change, a wake held
//! where the meander puts it), so `oracle_fraction` (a controller's gain over the oracle's) may
//! exceed 1. Outside the table's directions its edges are held.

use floris_core::optimize::Method;
use floris_core::solver::FarmModel;
use floris_core::table::{TableOptions, YawTable, build_table_with};

use crate::config::StudyConfig;
use crate::error::Result;
use crate::feedforward;

/// The plant's true wake model: the study's model with the plant's `[plant]
/// deflection_scale` as floris-core's `deflection_gain` and `expansion_scale` as its
/// `expansion_scale` (the same numbers wake-dyn-sim scales the plant by; wake-dyn-sim's
/// `tests/scenarios.rs` holds the two equal in steady flow).
pub fn plant_model(study: &StudyConfig) -> FarmModel {
    FarmModel {
        deflection_gain: study.case.model.deflection_gain * study.plant.deflection_scale,
        expansion_scale: study.case.model.expansion_scale * study.plant.expansion_scale,
        ..study.case.model
    }
}

/// The oracle's table for the plant of `study` (module documentation); `progress` as
/// floris-core's table builder reports it.
pub fn table(study: &StudyConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<YawTable> {
    let f = &study.feedforward;
    let n = study.oracle_directions()?;
    let bounds = feedforward::feedforward_bounds(study);
    let options = TableOptions {
        direction_std_deg: 0.0,
        continuity_tolerance_pct: Some(f.continuity_tolerance_pct),
        abreast: Some(feedforward::abreast_brute_force(study, bounds)),
    };
    let method = Method::SerialRefine(feedforward::serial_refine(study, bounds));
    let axes = feedforward::single_condition_axes(
        study,
        feedforward::directions(f.oracle_directions_deg, n),
    );
    Ok(build_table_with(
        &study.case.farm,
        &plant_model(study),
        study.flow(),
        &axes,
        &method,
        &options,
        progress,
    )?
    .table)
}

/// The oracle's table ([`table`]) as farm-controller's, for [`crate::closed_loop::Setup`]'s
/// `oracle_table`.
pub fn controller_table(
    study: &StudyConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<farm_controller::YawTable> {
    feedforward::controller_table(&table(study, progress)?)
}
