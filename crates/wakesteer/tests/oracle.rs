//! The oracle reference (issue 24 item 1) and the plant's keys (`[plant] expansion_scale`,
//! `vane_bias_deg`) through the closed loop, on the paper's 3×3 in laminar inflow (the checks
//! are about what each controller is handed, not about averages over turbulence), short runs.

use farm_controller::PiGains;
use lidar_fit::Frame;
use rayon::prelude::*;
use wakesteer::closed_loop::{RunSpec, Setup, feedback_mask, run, sim_config};
use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, FixedFeedforward};
use wakesteer::{feedforward, figures, oracle};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

/// The study laminar and short (the wakes reach the last row after ~300 s at 8 m/s), the
/// oracle's table over 269…271° (the true direction stays at 270° without a disturbance).
fn short_study() -> StudyConfig {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.turbulence.enabled = false;
    let s = &mut study.simulation;
    s.spin_up_s = 400.0;
    s.setpoint_window_s = 100.0;
    s.error_window_s = 200.0;
    s.end_time_s = 600.0;
    study.disturbance.start_time_s = 600.0;
    study.feedforward.oracle_directions_deg = [269.0, 271.0, 1.0];
    study.validate().unwrap();
    study
}

fn setup(study: &StudyConfig, oracle_table: Option<farm_controller::YawTable>) -> Setup {
    let optimum = feedforward::optimum(study).unwrap();
    Setup {
        study: study.clone(),
        fixed: FixedFeedforward::of_optimum(&optimum),
        table: None,
        // Not used: no case with feedback runs here.
        gains: PiGains {
            kp_deg_per_m: 0.0,
            ki_deg_per_m_s: 0.0,
        },
        oracle_table,
    }
}

fn spec(case: Case) -> RunSpec {
    RunSpec {
        case,
        cross_wind_mps: 0.0,
        snapshots: false,
        estimate_all: false,
        estimates_from_s: 0.0,
    }
}

/// The oracle's node at 270° is FF's optimum on the plant's true model (the brute force with
/// tied rows: the 3×3's rows are abreast there), both for the plant equal to the model and for
/// a plant that deflects its wakes 1.3× as far; and the two differ. With no continuity
/// tolerance the node is the brute force's set-point (or, the farm being symmetric at exactly
/// 270°, its mirror image); with the default 0.1 % it is the set-point nearest its
/// neighbours' among those within 0.1 % of that power.
#[test]
fn the_oracle_table_is_ffs_optimiser_on_the_plants_true_model() {
    let study = short_study();
    let mut strong = study.clone();
    strong.plant.deflection_scale = 1.3;
    let mut yaws = Vec::new();
    for s in [&study, &strong] {
        let mut on_plant = s.clone();
        on_plant.case.model = oracle::plant_model(s);
        let optimum = feedforward::optimum(&on_plant).unwrap();
        let tol = s.feedforward.continuity_tolerance_pct;
        let mut exact = s.clone();
        exact.feedforward.continuity_tolerance_pct = 0.0;
        for (study, tol_pct) in [(&exact, 0.0), (s, tol)] {
            let table = oracle::table(study, &|_, _| {}).unwrap();
            assert_eq!(table.wind_directions_deg[1], 270.0);
            let node = &table.yaw_deg[1][0][0];
            let power = table.farm_power_w[1][0][0];
            println!(
                "tolerance {tol_pct} %: {node:?}, {power} W vs {:?}, {} W",
                optimum.yaw_deg, optimum.farm_power_w
            );
            assert!(power <= optimum.farm_power_w * (1.0 + 1e-12), "{power} W");
            assert!(
                power >= optimum.farm_power_w * (1.0 - tol_pct / 100.0) * (1.0 - 1e-12),
                "{power} W"
            );
            if tol_pct == 0.0 {
                let sign = if node[0] * optimum.yaw_deg[0] < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                for (k, (a, b)) in node.iter().zip(&optimum.yaw_deg).enumerate() {
                    assert!(
                        (a - sign * b).abs() < 1e-9,
                        "T{}: table {a} vs brute force {b}",
                        k + 1
                    );
                }
                yaws.push(node.iter().map(|y| sign * y).collect::<Vec<_>>());
            }
        }
    }
    println!("oracle at 270°: model {:?}, ×1.3 {:?}", yaws[0], yaws[1]);
    assert!(
        yaws[0]
            .iter()
            .zip(&yaws[1])
            .any(|(a, b)| (a.abs() - b.abs()).abs() >= 1.0),
        "a 1.3× deflection moves the optimum: {yaws:?}"
    );
}

/// Under a vane bias of +6° the oracle is handed the true inflow direction and ends at its
/// table's 270° yaws; FF holds its yaws against the fixed 270° and BL holds its nacelles (the
/// paper's simulator set-up, `Baseline::Held`); the lidar's flow frame turns with the biased
/// vane, so FF's estimate in the flow frame moves by 3 D·sin 6° from the one in the 270°
/// reference frame, which it matches without the bias (laminar, steady: one fit, both
/// frames). The per-run figures: FF has tracking in both frames, BL and the oracle none.
#[test]
fn the_oracle_sees_the_true_direction_and_the_vane_bias_reaches_the_flow_frame() {
    let mut study = short_study();
    study.plant.vane_bias_deg = 6.0;
    study.plant.expansion_scale = 1.2;
    let config = sim_config(&study).unwrap();
    assert_eq!((config.vane_bias_deg, config.expansion_scale), (6.0, 1.2));
    let table = oracle::controller_table(&study, &|_, _| {}).unwrap();
    let node = oracle::table(&study, &|_, _| {}).unwrap().yaw_deg[1][0][0].clone();
    let setup = setup(&study, Some(table));
    let mut unbiased = setup.clone();
    unbiased.study.plant.vane_bias_deg = 0.0;
    let jobs = [
        (Case::Bl, &setup),
        (Case::Ff, &setup),
        (Case::Oracle, &setup),
        (Case::Ff, &unbiased),
    ];
    let runs: Vec<_> = jobs
        .par_iter()
        .map(|&(case, setup)| run(setup, spec(case), &|_| {}).unwrap())
        .collect();
    let last = |r: &wakesteer::closed_loop::Record, k: usize| *r.yaw_deg[k].last().unwrap();
    for (k, &oracle_deg) in node.iter().enumerate() {
        let (bl, ff, oracle) = (last(&runs[0], k), last(&runs[1], k), last(&runs[2], k));
        assert!(bl.abs() < 1e-9, "BL T{}: {bl}", k + 1);
        let ff_expected = setup.fixed.yaw_deg[k];
        assert!(
            (ff - ff_expected).abs() < 1e-6,
            "FF T{}: {ff} vs {ff_expected}",
            k + 1
        );
        assert!(
            (oracle - oracle_deg).abs() < 1e-6,
            "oracle T{}: {oracle} vs {}",
            k + 1,
            oracle_deg
        );
    }
    let included = feedback_mask(&study).unwrap();
    let shift_m = 3.0 * study.case.farm.turbine(0).rotor_diameter_m * 6f64.to_radians().sin();
    for (r, expected_m) in [(&runs[1], shift_m), (&runs[3], 0.0)] {
        for k in (0..9).filter(|&k| included[k]) {
            let (flow, reference) = (
                *figures::estimate_in(r, Frame::Flow)[k].last().unwrap(),
                *figures::estimate_in(r, Frame::Reference)[k].last().unwrap(),
            );
            let d = (flow - reference).abs();
            println!("T{}: flow {flow:.2} m, reference {reference:.2} m", k + 1);
            assert!(
                (d - expected_m).abs() < 0.1 * shift_m,
                "T{}: {d} vs {expected_m}",
                k + 1
            );
        }
    }
    let fig: Vec<_> = runs
        .iter()
        .map(|r| figures::run_figures(r, &study, &included))
        .collect();
    println!("{fig:#?}");
    assert!(fig[1].tracking_flow.is_some() && fig[1].tracking_reference.is_some());
    for f in [&fig[0], &fig[2]] {
        assert_eq!((f.tracking_flow, f.tracking_reference), (None, None));
    }
    // Laminar and steady after spin-up: no yaw moves in the counted window, and ±40° is
    // not reached.
    for f in &fig {
        assert!(f.yaw_travel_deg < 1e-6, "{f:?}");
        assert_eq!(f.time_at_bound_pct, 0.0, "{f:?}");
    }
}

/// `[controller] yaw_reference = "vane"` (the sweep's `vane_bias` and `direction_drift`
/// families): BL's nacelles follow their (biased) vanes, and FF's yaw is relative to them, so a
/// +6° vane bias turns both 6° clockwise of the true wind — the recorded yaw, against the true
/// 270°, is FF's less 6° — where under the default `ground` (the test above) neither moves.
#[test]
fn with_the_vane_reference_bl_and_ff_follow_the_biased_vane() {
    let mut study = short_study();
    study.plant.vane_bias_deg = 6.0;
    study.controller.yaw_reference = wakesteer::config::YawReference::Vane;
    let setup = setup(&study, None);
    let runs: Vec<_> = [Case::Bl, Case::Ff]
        .par_iter()
        .map(|&case| run(&setup, spec(case), &|_| {}).unwrap())
        .collect();
    for k in 0..9 {
        let (bl, ff) = (
            *runs[0].yaw_deg[k].last().unwrap(),
            *runs[1].yaw_deg[k].last().unwrap(),
        );
        assert!((bl + 6.0).abs() < 0.01, "BL T{}: {bl}", k + 1);
        let ff_expected = setup.fixed.yaw_deg[k] - 6.0;
        assert!(
            (ff - ff_expected).abs() < 0.01,
            "FF T{}: {ff} vs {ff_expected}",
            k + 1
        );
    }
}

/// Bad plant keys name the key and the value.
#[test]
fn bad_plant_keys_are_refused_by_name() {
    let grid = "[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n";
    for (key, value) in [
        ("expansion_scale", "0.0"),
        ("expansion_scale", "-1.0"),
        ("expansion_scale", "nan"),
        ("vane_bias_deg", "nan"),
        ("vane_bias_deg", "180.0"),
        ("deflection_scale", "nan"),
    ] {
        let text = format!("{grid}[plant]\n{key} = {value}\n");
        let e = StudyConfig::from_toml_str(&text, std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("plant.{key}"))
                && e.to_lowercase().contains(value.trim_end_matches(".0")),
            "{key} = {value}: {e}"
        );
    }
}
