//! Step 1 of the study: the feedforward yaw from floris-core (brute force, tied rows), and the
//! yaw table over wind directions for the scheduled feedforward.

use floris_core::grid::rotor_point_offset_m;
use floris_core::optimize::{BruteForce, Method, Optimum, SerialRefine, YawBounds};
use floris_core::table::{TableAxes, YawTable, build_table};
use floris_core::wake::turbulence::{within_downstream_reach, within_lateral_reach};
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

/// The yaw table for the scheduled feedforward over `[feedforward] table_directions_deg` at
/// the study's speed and TI. Serial-Refine per turbine (the table's many conditions make the
/// brute force too slow; FLORIS builds its tables the same way).
pub fn table(study: &StudyConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<YawTable> {
    let [first, _, step] = study.feedforward.table_directions_deg;
    let n = study.table_directions()?;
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
