//! Step 1 of the study: the feedforward yaw from floris-core (brute force, tied rows), and the
//! yaw table over wind directions for the scheduled feedforward.

use floris_core::optimize::{BruteForce, Method, Optimum, SerialRefine, YawBounds};
use floris_core::table::{TableAxes, YawTable, build_table};
use floris_core::{FarmEvaluator, FlowConditions};

use crate::config::StudyConfig;
use crate::error::Result;

/// The fixed feedforward of the paper: the farm-power optimum for the study's inflow.
pub fn optimum(study: &StudyConfig) -> Result<Optimum> {
    let mut ev = FarmEvaluator::new(&study.case.farm, &study.case.model)?;
    ev.set_conditions(study.flow())?;
    let f = &study.feedforward;
    let settings = BruteForce {
        bounds_deg: YawBounds::Uniform(f.bounds_deg),
        step_deg: f.step_deg,
        // The paper ties the three turbines of each row (they see the same inflow).
        tie_rows: true,
        wake_centre_distance_m: Some(wake_centre_distance_m(study)),
        ..BruteForce::default()
    };
    Ok(floris_core::optimize::brute_force(&mut ev, &settings)?)
}

/// The downstream distance of the wake centre: 3 D (the paper's), from the simulator's setting.
pub fn wake_centre_distance_m(study: &StudyConfig) -> f64 {
    floris_core::optimize::default_wake_centre_distance_m(&study.case.farm)
}

/// The yaw table for the scheduled feedforward over `[feedforward] table_directions_deg` at
/// the study's speed and TI. Serial-Refine per turbine (the table's many conditions make the
/// brute force too slow; FLORIS builds its tables the same way).
pub fn table(study: &StudyConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<YawTable> {
    let [first, last, step] = study.feedforward.table_directions_deg;
    let n = ((last - first) / step + 1e-9).floor() as usize + 1;
    let flow: &FlowConditions = study.flow();
    let axes = TableAxes {
        wind_directions_deg: (0..n)
            .map(|i| (first + i as f64 * step).rem_euclid(360.0))
            .collect(),
        wind_speeds_mps: vec![flow.wind_speed_mps],
        turbulence_intensities: vec![flow.turbulence_intensity],
    };
    let method = Method::SerialRefine(SerialRefine {
        bounds_deg: YawBounds::Uniform(study.feedforward.bounds_deg),
        wake_centre_distance_m: Some(wake_centre_distance_m(study)),
        ..SerialRefine::default()
    });
    Ok(build_table(
        &study.case.farm,
        &study.case.model,
        flow,
        &axes,
        &method,
        progress,
    )?)
}
