//! Step 1 of the study: the feedforward yaw from floris-core (brute force, tied rows), the yaw
//! table over wind directions for the scheduled feedforward, and the optimiser settings the
//! oracle and the model-adaptive feedforward share with them (one definition of "FF's
//! optimiser": [`brute_force`], [`serial_refine`], [`optimise`]).

use floris_core::grid::rotor_point_offset_m;
use floris_core::optimize::{
    BruteForce, Method, Optimum, SerialRefine, YawBounds, brute, detect_rows,
};
use floris_core::table::{AbreastBruteForce, TableAxes, TableOptions, YawTable, build_table_with};
use floris_core::wake::turbulence::{within_downstream_reach, within_lateral_reach};
use floris_core::{FarmEvaluator, FlowConditions};

use crate::config::StudyConfig;
use crate::error::Result;

/// The fixed feedforward of the paper: the farm-power optimum for the study's inflow.
pub fn optimum(study: &StudyConfig) -> Result<Optimum> {
    let mut ev = FarmEvaluator::new(&study.case.farm, &study.case.model)?;
    ev.set_conditions(study.flow())?;
    Ok(floris_core::optimize::brute_force(
        &mut ev,
        &brute_force(study, feedforward_bounds(study)),
    )?)
}

/// The feedforward's yaw bounds (deg): `[feedforward] bounds_deg` within the actuator's
/// `[controller] yaw_min_deg`, `yaw_max_deg` (what the controller would saturate anyway).
pub fn feedforward_bounds(study: &StudyConfig) -> [f64; 2] {
    let [lo, hi] = study.feedforward.bounds_deg;
    let c = &study.controller;
    [lo.max(c.yaw_min_deg), hi.min(c.yaw_max_deg)]
}

/// FF's brute force over `bounds_deg`: `[feedforward] step_deg`, the rows tied (the paper
/// ties the three turbines of each row: they see the same inflow), wake centres at 3 D.
pub fn brute_force(study: &StudyConfig, bounds_deg: [f64; 2]) -> BruteForce {
    BruteForce {
        bounds_deg: YawBounds::Uniform(bounds_deg),
        step_deg: study.feedforward.step_deg,
        tie_rows: true,
        wake_centre_distance_m: Some(wake_centre_distance_m(study)),
        ..BruteForce::default()
    }
}

/// Serial-Refine over `bounds_deg` refined to FF's step: FLORIS's passes `[5, 4]`, then more
/// passes of 4 until the last pass's grid spacing is at most `[feedforward] step_deg` (each
/// pass after the first has a quarter of the previous spacing: over ±40° the spacings are 20,
/// 5, 1.25, 0.31°, so four passes for a 1° step). FLORIS's two passes alone end at 5°, which
/// is how the first FFS table held 25/25/0° at 270° where the 1° brute force finds 27/24/0°.
pub fn serial_refine(study: &StudyConfig, bounds_deg: [f64; 2]) -> SerialRefine {
    let first = 5usize;
    let mut spacing = (bounds_deg[1] - bounds_deg[0]) / (first - 1) as f64;
    let mut ny_passes = vec![first];
    while spacing > study.feedforward.step_deg && ny_passes.len() < 12 {
        ny_passes.push(4);
        spacing /= 4.0;
    }
    SerialRefine {
        bounds_deg: YawBounds::Uniform(bounds_deg),
        ny_passes,
        wake_centre_distance_m: Some(wake_centre_distance_m(study)),
    }
}

/// The brute force the oracle's table and the adaptive feedforward use where rows are
/// abreast of the wind (FF's, [`brute_force`]), within floris-core's default budget.
pub fn abreast_brute_force(study: &StudyConfig, bounds_deg: [f64; 2]) -> AbreastBruteForce {
    AbreastBruteForce {
        settings: brute_force(study, bounds_deg),
        ..AbreastBruteForce::default()
    }
}

/// FF's optimiser at the conditions of `ev` over `bounds_deg`: the brute force with the rows
/// tied where rows are abreast of the wind (some row of two or more turbines; the 3×3 at
/// exactly 270°) and its enumeration is within budget, otherwise Serial-Refine to FF's step —
/// the rule of floris-core's table builder (`AbreastBruteForce`), so a single optimisation
/// and a table node agree. Returns the optimum and whether the brute force made it.
pub fn optimise(
    ev: &mut FarmEvaluator,
    study: &StudyConfig,
    bounds_deg: [f64; 2],
) -> Result<(Optimum, bool)> {
    let abreast = abreast_brute_force(study, bounds_deg);
    let rows_abreast = detect_rows(ev, abreast.settings.row_tolerance_m)
        .iter()
        .any(|row| row.len() > 1);
    if rows_abreast && brute::combinations(ev, &abreast.settings)? <= abreast.max_combinations {
        Ok((
            floris_core::optimize::brute_force(ev, &abreast.settings)?,
            true,
        ))
    } else {
        Ok((
            floris_core::optimize::serial_refine(ev, &serial_refine(study, bounds_deg))?,
            false,
        ))
    }
}

/// floris-core's yaw table as farm-controller's: the one bridge between the two, which share
/// no Rust type (farm-controller depends on no project crate; their contract is the yaw-table
/// file, docs/yaw-table-format.md). Field for field, no text in between, so every node's yaw
/// and wake centre keeps its bits; farm-controller checks the table as it checks a file.
pub fn controller_table(table: &YawTable) -> Result<farm_controller::YawTable> {
    let file = farm_controller::YawTableFile {
        format: table.format.clone(),
        version: u64::from(table.version),
        turbine_names: table.turbine_names.clone(),
        wind_directions_deg: table.wind_directions_deg.clone(),
        wind_speeds_mps: table.wind_speeds_mps.clone(),
        turbulence_intensities: table.turbulence_intensities.clone(),
        wake_centre_distance_m: table.wake_centre_distance_m,
        yaw_deg: table.yaw_deg.clone(),
        wake_centre_m: table.wake_centre_m.clone(),
        farm_power_w: table.farm_power_w.clone(),
        baseline_farm_power_w: table.baseline_farm_power_w.clone(),
        direction_std_deg: table.direction_std_deg,
        continuity_tolerance_pct: table.continuity_tolerance_pct,
        node_method: table.node_method.as_ref().map(|wd| {
            wd.iter()
                .map(|ws| {
                    ws.iter()
                        .map(|ti| ti.iter().map(|m| m.name().to_string()).collect())
                        .collect()
                })
                .collect()
        }),
        provenance: serde_json::Value::Object(table.provenance.clone()),
    };
    Ok(file.validate()?)
}

/// The downstream distance of the wake centre: 3 D (the paper's), from the simulator's setting.
pub fn wake_centre_distance_m(study: &StudyConfig) -> f64 {
    floris_core::optimize::default_wake_centre_distance_m(&study.case.farm)
}

/// The directions `[first, last, step]` of a table axis, wrapped into [0, 360).
pub fn directions(range_deg: [f64; 3], count: usize) -> Vec<f64> {
    let [first, _, step] = range_deg;
    (0..count)
        .map(|i| (first + i as f64 * step).rem_euclid(360.0))
        .collect()
}

/// The yaw table for the scheduled feedforward over `[feedforward] table_directions_deg` at
/// the study's speed and TI: Serial-Refine to FF's step ([`serial_refine`]; the table's many
/// conditions make the brute force too slow; FLORIS builds its tables the same way),
/// **branch-consistent** (`[feedforward] continuity_tolerance_pct`: at each direction the
/// set-point nearest the neighbouring node's among those within the tolerance of the node's
/// best, so the yaws are continuous in direction except where the branches must swap) and
/// **robust** (`[feedforward] direction_std_deg` = σ: the expected farm power over a Gaussian
/// direction uncertainty, FLORIS's `UncertainFlorisModel` with the yaws fixed to the nominal
/// direction), floris-core's `build_table_with`. Its wake centres are the model's.
pub fn table(study: &StudyConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<YawTable> {
    let f = &study.feedforward;
    let n = study.table_directions()?;
    let options = TableOptions {
        direction_std_deg: f.direction_std_deg,
        continuity_tolerance_pct: Some(f.continuity_tolerance_pct),
        abreast: None,
    };
    let method = Method::SerialRefine(serial_refine(study, feedforward_bounds(study)));
    let axes = single_condition_axes(study, directions(f.table_directions_deg, n));
    Ok(build_table_with(
        &study.case.farm,
        &study.case.model,
        study.flow(),
        &axes,
        &method,
        &options,
        progress,
    )?
    .table)
}

/// Table axes over `directions_deg` at the study's one speed and TI.
pub fn single_condition_axes(study: &StudyConfig, directions_deg: Vec<f64>) -> TableAxes {
    let flow: &FlowConditions = study.flow();
    TableAxes {
        wind_directions_deg: directions_deg,
        wind_speeds_mps: vec![flow.wind_speed_mps],
        turbulence_intensities: vec![flow.turbulence_intensity],
    }
}

/// `table` with every node's wake centre of turbine k moved by `offset_m[k]`: a table whose
/// set-points are what the lidar saw in the open-loop run rather than the model's
/// (`closed_loop::Setup::setpoint_offset_m`).
pub fn shifted(table: &YawTable, offset_m: &[f64]) -> YawTable {
    let mut shifted = table.clone();
    for wd in &mut shifted.wake_centre_m {
        for ws in wd {
            for ti in ws {
                for (c, o) in ti.iter_mut().zip(offset_m) {
                    *c += o;
                }
            }
        }
    }
    shifted
}

/// Per turbine: whether its wake reaches a downstream rotor of the farm at the study's wind
/// direction, by floris-core's (FLORIS's) reach rules for a wake's influence — a rotor point
/// downstream within 15 D and laterally within 2 D of the source's axis. A turbine whose wake
/// reaches nobody gains nothing from holding its wake (at the 3×3 case: the third row).
pub fn waking_turbines(study: &StudyConfig) -> Result<Vec<bool>> {
    let farm = &study.case.farm;
    let mut ev = FarmEvaluator::new(farm, &study.case.model)?;
    ev.set_conditions(study.flow())?;
    let (xs, ys) = (farm.layout_x_m(), farm.layout_y_m());
    let wind: Vec<(f64, f64)> = (0..farm.len())
        .map(|k| ev.to_wind_frame(xs[k], ys[k]))
        .collect();
    let points = study.simulation.rotor_grid_points;
    Ok((0..farm.len())
        .map(|k| {
            let (xk, yk) = wind[k];
            let dk = farm.turbine(k).rotor_diameter_m;
            (0..farm.len()).any(|j| {
                let (xj, yj) = wind[j];
                let dj = farm.turbine(j).rotor_diameter_m;
                xj > xk
                    && within_downstream_reach(xk, xj, dk)
                    && (0..points).any(|i| {
                        within_lateral_reach(yj + rotor_point_offset_m(dj, points, i) - yk, dk)
                    })
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::waking_turbines;
    use crate::config::StudyConfig;

    fn study(direction_deg: f64) -> StudyConfig {
        let text = format!(
            "[farm]\ngrid = {{ rows = 3, columns = 3, spacing_x_d = 7.0, spacing_y_d = 5.0 }}\n\
             [flow]\nwind_direction_deg = {direction_deg}"
        );
        StudyConfig::from_toml_str(&text, std::path::Path::new(".")).unwrap()
    }

    #[test]
    fn the_last_row_downwind_wakes_nobody() {
        // From the west: rows 1 and 2 wake the rows behind them (7 D and 14 D ≤ 15 D), the
        // columns 5 D apart are beyond the 2 D lateral reach, the third row has nobody behind.
        let waking = waking_turbines(&study(270.0)).unwrap();
        assert_eq!(
            waking,
            [true, true, true, true, true, true, false, false, false]
        );
        // From the north the flow runs along the columns (−y): the southernmost turbines wake
        // nobody, every other turbine wakes the one 5 D south of it.
        let s = study(0.0);
        let y = s.case.farm.layout_y_m();
        let south = y.iter().copied().fold(f64::INFINITY, f64::min);
        let waking = waking_turbines(&s).unwrap();
        for (k, &w) in waking.iter().enumerate() {
            assert_eq!(w, y[k] > south + 1.0, "T{} at y = {} m", k + 1, y[k]);
        }
    }
}
