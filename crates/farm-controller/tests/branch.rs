//! Branch hysteresis on the feedforward table (docs/farm-controller.md, "Branch hysteresis"):
//! a table whose set-points change branch between two direction nodes (+25° → −25°) is never
//! interpolated across that switch, the side the lookup is on is held until the direction is
//! more than the hysteresis past the switch's midpoint, and a direction dithering around the
//! switch does not flip the feedforward yaw each sample.

mod common;

use farm_controller::{
    BranchState, ConditionFilterConfig, Conditions, ControllerConfig, FarmController,
    FeedforwardConfig, Measurements, Mode, TiInterpolation, TurbineMeasurement, YawTable,
    YawTableFile,
};
use proptest::prelude::*;

/// Directions 266…275° every 1°, two turbines: T1 at +25° up to 270° and −25° from 271° (the
/// mirror branch), T2 at 0°; wake centres mirror the yaws. The one switch is 270° → 271°.
fn switch_table() -> YawTable {
    let directions: Vec<f64> = (0..10).map(|i| 266.0 + i as f64).collect();
    let yaw = |d: f64| if d <= 270.0 { 25.0 } else { -25.0 };
    YawTableFile {
        format: "wakesteer-yaw-table".into(),
        version: 2,
        turbine_names: vec!["T1".into(), "T2".into()],
        yaw_deg: directions
            .iter()
            .map(|&d| vec![vec![vec![yaw(d), 0.0]]])
            .collect(),
        wake_centre_m: directions
            .iter()
            .map(|&d| vec![vec![vec![-1.6 * yaw(d), 0.0]]])
            .collect(),
        farm_power_w: vec![vec![vec![2e7]]; 10],
        baseline_farm_power_w: vec![vec![vec![1.9e7]]; 10],
        direction_std_deg: 0.0,
        continuity_tolerance_pct: Some(0.1),
        node_method: None,
        wind_directions_deg: directions,
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
        wake_centre_distance_m: 534.9,
        provenance: serde_json::Value::Null,
    }
    .validate()
    .unwrap()
}

const MIDPOINT_DEG: f64 = 270.5;

fn at(direction_deg: f64) -> Conditions {
    Conditions {
        wind_direction_deg: direction_deg,
        wind_speed_mps: 8.0,
        turbulence_intensity: 0.06,
    }
}

fn on_branch(table: &YawTable, d: f64, h: f64, state: &mut BranchState) -> f64 {
    let (mut yaw, mut wake) = ([0.0; 2], [0.0; 2]);
    table.interpolate_on_branch_into(
        &at(d),
        TiInterpolation::Linear,
        h,
        state,
        &mut yaw,
        &mut wake,
    );
    assert_eq!(wake[0], -1.6 * yaw[0], "wake centre from the same node");
    yaw[0]
}

fn linear(table: &YawTable, d: f64) -> f64 {
    let (mut yaw, mut wake) = ([0.0; 2], [0.0; 2]);
    table.interpolate_into(&at(d), TiInterpolation::Linear, &mut yaw, &mut wake);
    yaw[0]
}

#[test]
fn the_switch_is_found_and_never_interpolated_across() {
    let table = switch_table();
    let switches: Vec<usize> = (0..10).filter(|&j| table.is_branch_switch(j)).collect();
    assert_eq!(
        switches,
        [4],
        "270° → 271° only (a sector: no wrap interval)"
    );
    // Linear interpolation mixes the branches half way (0°); the branch lookup does not.
    assert_eq!(linear(&table, MIDPOINT_DEG), 0.0);
    let mut state = BranchState::default();
    assert_eq!(on_branch(&table, 270.4, 0.0, &mut state), 25.0);
    assert_eq!(state.held_node(&table), Some(4));
    assert_eq!(on_branch(&table, 270.6, 0.0, &mut state), -25.0);
    assert_eq!(state.held_node(&table), Some(5));
    // Away from the switch it is the linear interpolation, and nothing is held.
    for d in [266.0, 268.3, 269.99, 271.01, 274.5, 280.0, 250.0] {
        let mut state = BranchState::default();
        assert_eq!(
            on_branch(&table, d, 1.0, &mut state),
            linear(&table, d),
            "{d}"
        );
        assert_eq!(state.held_node(&table), None, "{d}");
    }
}

#[test]
fn the_held_side_changes_only_past_the_hysteresis() {
    let table = switch_table();
    for h in [0.2, 0.5, 1.0, 2.0] {
        // Up from 266°: the +25° branch is held until the direction is more than h past the
        // midpoint — beyond node 271° when h > 0.5 — then the −25° branch.
        let mut state = BranchState::default();
        let steps: Vec<f64> = (0..=180).map(|i| 266.0 + 0.05 * i as f64).collect();
        let first_negative = steps
            .iter()
            .find(|&&d| on_branch(&table, d, h, &mut state) < 0.0)
            .copied()
            .unwrap();
        assert!(
            first_negative > MIDPOINT_DEG + h && first_negative <= MIDPOINT_DEG + h + 0.05 + 1e-9,
            "h {h}: switched at {first_negative}"
        );
        // And down again: back on +25° only more than h below the midpoint.
        let first_positive = steps
            .iter()
            .rev()
            .find(|&&d| on_branch(&table, d, h, &mut state) > 0.0)
            .copied()
            .unwrap();
        assert!(
            first_positive < MIDPOINT_DEG - h && first_positive >= MIDPOINT_DEG - h - 0.05 - 1e-9,
            "h {h}: switched back at {first_positive}"
        );
    }
}

#[test]
fn a_switch_across_north_is_held_too() {
    // A full circle every 10°: +20° from 0° to 170°, −20° from 180° to 350°; switches at
    // 170° → 180° and across north, 350° → 0°.
    let directions: Vec<f64> = (0..36).map(|i| 10.0 * i as f64).collect();
    let yaw = |d: f64| if d < 175.0 { 20.0 } else { -20.0 };
    let grid = |f: &dyn Fn(f64) -> f64| -> Vec<Vec<Vec<Vec<f64>>>> {
        directions.iter().map(|&d| vec![vec![vec![f(d)]]]).collect()
    };
    let table = YawTableFile {
        format: "wakesteer-yaw-table".into(),
        version: 2,
        turbine_names: vec!["T1".into()],
        yaw_deg: grid(&yaw),
        wake_centre_m: grid(&|d| -yaw(d)),
        farm_power_w: vec![vec![vec![1e7]]; 36],
        baseline_farm_power_w: vec![vec![vec![1e7]]; 36],
        direction_std_deg: 0.0,
        continuity_tolerance_pct: None,
        node_method: None,
        wind_directions_deg: directions.clone(),
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
        wake_centre_distance_m: 534.9,
        provenance: serde_json::Value::Null,
    }
    .validate()
    .unwrap();
    assert!(table.directions_periodic());
    let switches: Vec<usize> = (0..36).filter(|&j| table.is_branch_switch(j)).collect();
    assert_eq!(switches, [17, 35]);
    let (mut y, mut w) = ([0.0], [0.0]);
    let mut state = BranchState::default();
    let mut look = |d: f64| {
        table.interpolate_on_branch_into(
            &at(d),
            TiInterpolation::Linear,
            3.0,
            &mut state,
            &mut y,
            &mut w,
        );
        y[0]
    };
    // From 350° (−20°) across north: held until more than 3° past 355°.
    assert_eq!(look(350.0), -20.0);
    assert_eq!(look(357.0), -20.0);
    assert_eq!(look(357.9), -20.0);
    assert_eq!(look(358.1), 20.0);
    assert_eq!(look(1.0), 20.0);
    // And back: +20° until more than 3° below 355°.
    assert_eq!(look(352.5), 20.0);
    assert_eq!(look(351.9), -20.0);
    // A jump from well past it straight back across: the side it came from, within 3°.
    assert_eq!(look(5.0), 20.0);
    assert_eq!(look(353.0), 20.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn no_mixing_and_no_flip_within_the_hysteresis(
        h in 0.0f64..3.0,
        directions in prop::collection::vec(262.0f64..279.0, 1..60),
    ) {
        let table = switch_table();
        let mut state = BranchState::default();
        let mut previous: Option<f64> = None;
        for &d in &directions {
            let yaw = on_branch(&table, d, h, &mut state);
            // Every value is one branch's: the table's only sign change is never mixed.
            prop_assert!(yaw == 25.0 || yaw == -25.0, "{d}: {yaw}");
            match previous {
                None => prop_assert_eq!(yaw, if d <= MIDPOINT_DEG { 25.0 } else { -25.0 }),
                Some(p) if p != yaw => {
                    if yaw < 0.0 {
                        prop_assert!(d > MIDPOINT_DEG + h, "to -25 at {}", d);
                    } else {
                        prop_assert!(d < MIDPOINT_DEG - h, "to +25 at {}", d);
                    }
                }
                _ => {}
            }
            previous = Some(yaw);
        }
    }
}

/// Two turbines on the switch table, scheduled on their own measured direction (no low-pass,
/// no direction hysteresis), with or without branch hysteresis.
fn controller(branch_hysteresis_deg: Option<f64>) -> FarmController {
    let config = ControllerConfig {
        ts_s: 1.0,
        mode: Mode::Feedforward,
        turbine_names: vec!["T1".into(), "T2".into()],
        baseline: Default::default(),
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Table {
            table: farm_controller::TableSource::InMemory,
            ti_interpolation: Default::default(),
        }),
        feedback: None,
        actuator: Default::default(),
        conditions: ConditionFilterConfig {
            branch_hysteresis_deg,
            ..Default::default()
        },
        base_dir: None,
    };
    FarmController::with_table(&config, switch_table()).unwrap()
}

/// A direction dithering ±0.9° around the switch's midpoint (a fixed pseudo-random sequence).
fn dithering(n: usize) -> Vec<f64> {
    common::dither::uniform_dither(12345, MIDPOINT_DEG, 0.9, n)
}

fn feedforward_yaws(controller: &mut FarmController, directions: &[f64]) -> Vec<f64> {
    directions
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let m = TurbineMeasurement {
                wind_direction_deg: d,
                wind_speed_mps: 8.0,
                turbulence_intensity: 0.06,
                nacelle_direction_deg: d,
                wake_centre_m: None,
            };
            let out = controller
                .step(
                    i as f64,
                    &Measurements {
                        turbines: vec![m; 2],
                    },
                )
                .unwrap();
            out.turbines[0].feedforward_yaw_deg
        })
        .collect()
}

#[test]
fn a_dithering_direction_does_not_flip_the_feedforward() {
    let directions = dithering(500);
    let sign_changes = |yaws: &[f64]| yaws.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    // Interpolated linearly, the feedforward follows the dither through 0° from one branch to
    // the other: the yaw changes sign hundreds of times.
    let linear = feedforward_yaws(&mut controller(None), &directions);
    assert!(sign_changes(&linear) > 100, "{}", sign_changes(&linear));
    // With the branch held (1°, wider than the dither's 0.9°): one branch throughout.
    let held = feedforward_yaws(&mut controller(Some(1.0)), &directions);
    assert_eq!(sign_changes(&held), 0);
    assert!(held.iter().all(|&y| y == held[0] && y.abs() == 25.0));
    // Without hysteresis the branch lookup still never mixes, but follows the dither across.
    let stepped = feedforward_yaws(&mut controller(Some(0.0)), &directions);
    assert!(stepped.iter().all(|&y| y.abs() == 25.0));
    assert!(sign_changes(&stepped) > 100);
}

#[test]
fn a_negative_branch_hysteresis_is_a_config_error() {
    let text = "ts_s = 1.0\nmode = \"baseline\"\nturbine_names = [\"T1\"]\n\
                [conditions]\nbranch_hysteresis_deg = -1.0\n";
    let config = ControllerConfig::from_toml_str(text).unwrap();
    let err = FarmController::new(&config).unwrap_err().to_string();
    assert!(err.contains("conditions.branch_hysteresis_deg"), "{err}");
}
