//! `wakesteer sim` through the built binary: it runs the study's plant and wake estimator
//! (issue 15 item 3), reads the case's own `[turbulence]` switch, names turbines T1…Tn as the
//! study does, and refuses what the simulator cannot run.

mod common;

use std::process::Command;

use common::{BIN, STUDY, assert_refused, empty_dir, stderr};

fn sim(args: &[&str]) -> std::process::Output {
    Command::new(BIN).arg("sim").args(args).output().unwrap()
}

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON report")
}

/// The study file with `[turbulence] enabled = false`, in a scratch directory.
fn laminar_study(name: &str) -> std::path::PathBuf {
    let dir = empty_dir(name);
    let text = std::fs::read_to_string(STUDY).unwrap();
    let laminar = text.replacen(
        "[turbulence]\nenabled = true",
        "[turbulence]\nenabled = false",
        1,
    );
    assert_ne!(
        laminar, text,
        "configs/3x3.toml no longer starts [turbulence] with `enabled`"
    );
    let path = dir.join("laminar.toml");
    // The study's turbine file and gains paths are relative to the configs directory.
    std::fs::write(&path, laminar).unwrap();
    path
}

#[test]
fn sim_follows_the_case_turbulence_switch_and_names_turbines_t1_to_tn() {
    let laminar = laminar_study("sim-laminar");
    let yaw = "25,25,25,20,20,20,0,0,0";
    let o = sim(&[
        laminar.to_str().unwrap(),
        "--yaw-deg",
        yaw,
        "--duration-s",
        "600",
        "--json",
    ]);
    let r = json(&o);
    assert_eq!(
        r["turbulence"], false,
        "the case's `[turbulence] enabled = false` is obeyed"
    );
    assert_eq!(r["seed"], 1, "the study's seed by default");
    let turbines = r["turbines"].as_array().unwrap();
    let names: Vec<&str> = turbines
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T9"]
    );
    // Laminar flow: the study's estimator (steered scan, two Gaussians, tracking rule) reads
    // the yawed front row's wake centre at 3 D within a few metres of the simulator's truth.
    for t in &turbines[..3] {
        let (truth, est) = (
            t["wake_centre_m"].as_f64().unwrap(),
            t["wake_centre_estimate_m"].as_f64().unwrap(),
        );
        assert!(truth < -20.0, "a 25° yaw deflects the wake to −y': {truth}");
        assert!(
            (est - truth).abs() < 3.0,
            "{}: estimate {est} vs truth {truth}",
            t["name"]
        );
        assert!(t["lidar_scans"].as_u64().unwrap() >= 599, "{t}");
    }
    // The flag still overrides the file, both ways.
    let o = sim(&[
        STUDY,
        "--turbulence",
        "off",
        "--lidar",
        "off",
        "--duration-s",
        "60",
        "--json",
    ]);
    assert_eq!(json(&o)["turbulence"], false);
    let o = sim(&[
        laminar.to_str().unwrap(),
        "--turbulence",
        "on",
        "--lidar",
        "off",
        "--duration-s",
        "60",
        "--json",
    ]);
    assert_eq!(json(&o)["turbulence"], true);
}

#[test]
fn sim_writes_the_study_turbine_names_in_its_csv() {
    let dir = empty_dir("sim-csv");
    let csv = dir.join("series.csv");
    let o = sim(&[
        STUDY,
        "--lidar",
        "off",
        "--turbulence",
        "off",
        "--duration-s",
        "20",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let header = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(
        header.starts_with("time_s,T1_power_w,T1_yaw_deg"),
        "{header}"
    );
    assert!(
        header.contains("T9_wake_centre_estimate_m") && !header.contains("T0_"),
        "{header}"
    );
}

/// Issue 12 item 6: a case with FLORIS's GCH terms runs through the plant, and they change
/// what a yawed farm's back rows get against the classic model (FLORIS 4.7: +19 % in power
/// for the last row at this yaw), not the front row's power.
#[test]
fn sim_runs_a_gch_case_and_refuses_what_the_simulator_cannot_run() {
    let laminar = laminar_study("sim-gch");
    let text = std::fs::read_to_string(&laminar).unwrap();
    let gch = text.replacen(
        "[model]\n",
        "[model]\nenable_secondary_steering = true\nenable_yaw_added_recovery = true\n\
         enable_transverse_velocities = true\n",
        1,
    );
    assert_ne!(gch, text);
    let gch_path = laminar.with_file_name("gch.toml");
    std::fs::write(&gch_path, gch).unwrap();
    let run = |case: &std::path::Path| {
        json(&sim(&[
            case.to_str().unwrap(),
            "--yaw-deg",
            "25,25,25,20,20,20,0,0,0",
            "--lidar",
            "off",
            "--duration-s",
            "800",
            "--json",
        ]))
    };
    let (classic, gch) = (run(&laminar), run(&gch_path));
    let power = |r: &serde_json::Value, k: usize| r["turbines"][k]["power_w"].as_f64().unwrap();
    for k in 0..3 {
        assert_eq!(power(&gch, k), power(&classic, k), "T{}", k + 1);
    }
    for k in 6..9 {
        let gain = power(&gch, k) / power(&classic, k) - 1.0;
        assert!(gain > 0.1, "T{}: GCH {gain:+.3} against classic", k + 1);
    }

    let jensen = text.replacen(
        "velocity_model = \"gauss\"",
        "velocity_model = \"jensen\"",
        1,
    );
    assert_ne!(jensen, text);
    let jensen_path = laminar.with_file_name("jensen.toml");
    std::fs::write(&jensen_path, jensen).unwrap();
    let o = sim(&[jensen_path.to_str().unwrap(), "--duration-s", "10"]);
    assert_refused(&o, &["velocity_model", "jensen", "wake-dyn-sim"]);
    let o = sim(&[STUDY, "--dt-s", "0", "--duration-s", "10"]);
    assert_refused(&o, &["dt_s"]);
}
