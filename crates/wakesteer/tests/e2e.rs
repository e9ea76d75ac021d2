//! End-to-end: the whole pipeline on a shortened 3×3 scenario (feedforward, set-points from
//! the open-loop run, BL / FF / FF+FB with the cross-wind), with the PI tuned on the seed's
//! plant. Checks the two claims the study rests on, in laminar inflow.

use std::path::Path;

use farm_controller::PiGains;
use lidar_fit::Frame;
use rayon::prelude::*;
use wakesteer::closed_loop::{RunSpec, run};
use wakesteer::config::{DesignConfig, StudyConfig};
use wakesteer::controller::Case;
use wakesteer::study::{Quiet, energy, prepare, wake_error_rms_m};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
const SEED_DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

#[test]
fn shortened_study_ff_gains_and_feedback_holds_the_wake() {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    // Laminar inflow: the checks below are about the pipeline and the control, and the
    // turbulent wake meandering (±25 m at 3 D) would need hours of simulated time to average
    // out. Shortened: 500 s spin-up, disturbance at 900 s, 1300 s after it.
    study.turbulence.enabled = false;
    study.simulation.spin_up_s = 500.0;
    study.simulation.setpoint_window_s = 300.0;
    study.disturbance.start_time_s = 900.0;
    study.simulation.end_time_s = 2200.0;
    study.simulation.error_window_s = 600.0;
    study.feedforward.table_directions_deg = [265.0, 275.0, 5.0];

    let design = DesignConfig::default();
    let d = wakesteer::design::run(&study, &design, Some(Path::new(SEED_DATA)), &Quiet).unwrap();
    let gains = PiGains {
        kp_deg_per_m: d.gains.kp,
        ki_deg_per_m_s: d.gains.ki,
    };
    let prepared = prepare(&study, gains, &Quiet).unwrap();
    let floris_gain = prepared.optimum.gain_pct;

    // BL, FF, FF+FB in the default (flow) frame, then FF, FF+FB holding the wake at its
    // position in the 270° frame (in laminar flow the set-points of both frames are the same:
    // before the disturbance the local flow is the 270° mean).
    let mut in_reference = prepared.setup.clone();
    in_reference.study.lidar.frame = Frame::Reference;
    let jobs = [
        (Case::Bl, &prepared.setup),
        (Case::Ff, &prepared.setup),
        (Case::FfFb, &prepared.setup),
        (Case::Ff, &in_reference),
        (Case::FfFb, &in_reference),
    ];
    let runs: Vec<_> = jobs
        .par_iter()
        .map(|&(case, setup)| {
            let spec = RunSpec {
                case,
                // Toward −y: the drift adds to the steering, so the yaw that holds the wake
                // stays inside ±40° for the steered rows (toward +y it needs ~60°).
                cross_wind_mps: -study.disturbance.cross_wind_mps,
                snapshots: false,
                estimate_all: true,
                estimates_from_s: 0.0,
            };
            run(setup, spec, &|_| {}).unwrap()
        })
        .collect();
    let [bl, ff] = [&runs[0], &runs[1]].map(|r| energy(r, &study));

    // FF beats BL before the disturbance by FLORIS's steady gain: in laminar inflow the plant
    // is the steady model once the wakes have travelled through the farm (spin-up 500 s), so
    // the README's "+8.98 %" holds to a hundredth of a percentage point (measured: equal to 4 decimals).
    let gain_before = 100.0 * (ff.before_mwh / bl.before_mwh - 1.0);
    println!("FF gain before the disturbance {gain_before:.4} %, FLORIS {floris_gain:.4} %");
    assert!(
        (gain_before - floris_gain).abs() < 0.01,
        "FF gain before {gain_before} % vs FLORIS {floris_gain} %"
    );

    // The feedback holds the wake: its error after the disturbance is well below FF's. In the
    // 270° frame the cross-wind moves FF's wakes by ~3 D·tan 7° plus the change of deflection;
    // in the flow frame only the change of deflection with the yaw against the turned flow
    // counts, a few metres, so there the feedback need only do better than FF.
    let window_s = study.simulation.error_window_s;
    let error = |r| wake_error_rms_m(&runs[r], window_s, &prepared.feedback);
    let (e_ff, e_fb, e_ff_ref, e_fb_ref) = (error(1), error(2), error(3), error(4));
    println!(
        "wake-centre RMS error: flow frame FF {e_ff:.1} m, FF+FB {e_fb:.1} m; \
         270° frame FF {e_ff_ref:.1} m, FF+FB {e_fb_ref:.1} m"
    );
    assert!(
        e_fb_ref < 0.5 * e_ff_ref,
        "270° frame: FF+FB {e_fb_ref} m vs FF {e_ff_ref} m"
    );
    assert!(e_fb < e_ff, "flow frame: FF+FB {e_fb} m vs FF {e_ff} m");
}

#[test]
fn study_file_errors_name_the_key() {
    let dir = Path::new(".");
    let e = StudyConfig::from_toml_str("[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n[simulation]\nend_tim_s = 5.0", dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("simulation") && e.contains("end_tim_s"), "{e}");
    let e = StudyConfig::from_toml_str("[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n[lidar]\nscan_period_s = -1.0", dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("lidar.scan_period_s") && e.contains("-1"), "{e}");
    let e = StudyConfig::from_toml_str("[farm]\ngrid = { rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }\n[flow]\nwind_sheer = 0.1", dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("wind_sheer"), "{e}");
    for (key, value) in [("scan", "\"conical\""), ("centre_rule", "\"nearest\"")] {
        let e = StudyConfig::from_toml_str(&format!("[farm]\ngrid = {{ rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }}\n[lidar]\n{key} = {value}"), dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("lidar.{key}")) && e.contains(value.trim_matches('"')),
            "{e}"
        );
    }
    for value in ["0.0", "1.5"] {
        let e = StudyConfig::from_toml_str(&format!("[farm]\ngrid = {{ rows = 1, columns = 2, spacing_x_d = 5.0, spacing_y_d = 5.0 }}\n[lidar]\nmin_deficit_fraction = {value}"), dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("lidar.min_deficit_fraction") && e.contains(value.trim_end_matches(".0")),
            "{e}"
        );
    }
    let e = DesignConfig::from_toml_str("omega_b_rad_s = 0.0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("omega_b_rad_s"), "{e}");
    // The repository's study file parses, and its case part reads as the study's case (the
    // case commands take study files); floris-core alone refuses the study's sections.
    let study = StudyConfig::from_path(STUDY).unwrap();
    assert_eq!(study.case.farm.len(), 9);
    assert_eq!(wakesteer::config::load_case(STUDY).unwrap(), study.case);
    let e = floris_core::input::load(STUDY).unwrap_err().to_string();
    assert!(e.contains("controller"), "{e}");
    // A misspelt top-level section is an error naming it, whether a case key or a study one.
    let text = std::fs::read_to_string(STUDY).unwrap();
    for (from, to) in [("[flow]", "[flwo]"), ("[lidar]", "[lidr]")] {
        let e =
            StudyConfig::from_toml_str(&text.replace(from, to), std::path::Path::new("configs"))
                .unwrap_err()
                .to_string();
        assert!(e.contains(&to[1..to.len() - 1]), "{e}");
    }
}
