//! `wakesteer sweep` through the built binary: a bad sweep setting — an unknown family or
//! controller (in the study file or on the command line), a seed count the pairs cannot use,
//! a NaN or out-of-range drift, bias, scale, dropout or condition — is refused before any
//! simulation with one line naming the key and the value, exit code 1.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{BIN, assert_refused};

/// Two turbines in a row, laminar; no study section the cases below add.
const TINY_STUDY: &str = r#"
name = "tiny 2x1"
[farm]
turbine_type = "dtu_10MW"
grid = { rows = 2, columns = 1, spacing_x_d = 7.0, spacing_y_d = 5.0 }
[turbulence]
enabled = false
[simulation]
spin_up_s = 250.0
setpoint_window_s = 100.0
end_time_s = 700.0
error_window_s = 200.0
"#;

fn sweep(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .arg("sweep")
        .args(args)
        .output()
        .expect("run wakesteer")
}

/// Refused with one line holding every needle.
fn refused_in_one_line(o: &Output, needles: &[&str]) {
    assert_refused(o, needles);
    let err = common::stderr(o);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

#[test]
fn bad_sweep_settings_are_refused_in_one_line_naming_key_and_value() {
    let dir = common::empty_dir("cli-sweep-bad");
    for (name, section, needles) in [
        (
            "scenario",
            "[sweep]\nscenarios = [\"crosswind\", \"gusts\"]",
            &["sweep.scenarios[1]", "gusts"][..],
        ),
        (
            "controller",
            "[sweep]\ncontrollers = [\"ff\", \"pid\"]",
            &["sweep.controllers[1]", "pid"],
        ),
        ("odd seeds", "[sweep]\nseeds = 5", &["sweep.seeds", "5"]),
        (
            "few seeds",
            "[sweep]\nseeds = 1\nantithetic = false",
            &["sweep.seeds", "1"],
        ),
        (
            "drift std",
            "[sweep]\ndrifts = [{ kind = \"ou\", std_deg = nan, time_scale_s = 600.0 }]",
            &["sweep.drifts[0].std_deg", "NaN"],
        ),
        (
            "drift time scale",
            "[sweep]\ndrifts = [{ kind = \"ou\", std_deg = 4.0, time_scale_s = 0.0 }]",
            &["sweep.drifts[0].time_scale_s", "0"],
        ),
        (
            "drift kind",
            "[sweep]\ndrifts = [{ kind = \"sine\", ramp_deg = 1.0, ramp_s = 1.0 }]",
            &["sweep.drifts[0]", "sine"],
        ),
        (
            "ramp",
            "[disturbance]\ndirection_drift = { kind = \"ramp\", ramp_deg = inf, ramp_s = 60.0 }",
            &["disturbance.direction_drift.ramp_deg", "inf"],
        ),
        (
            "vane bias",
            "[sweep]\nvane_biases_deg = [3.0, nan]",
            &["sweep.vane_biases_deg[1]", "NaN"],
        ),
        (
            "vane bias range",
            "[sweep]\nvane_biases_deg = [200.0]",
            &["sweep.vane_biases_deg[0]", "200"],
        ),
        (
            "expansion",
            "[sweep]\nexpansion_scales = [0.0]",
            &["sweep.expansion_scales[0]", "0"],
        ),
        (
            "deflection",
            "[sweep]\ndeflection_scales = [nan]",
            &["sweep.deflection_scales[0]", "NaN"],
        ),
        (
            "dropout",
            "[sweep]\ndropout_probabilities = [1.5]",
            &["sweep.dropout_probabilities[0]", "1.5"],
        ),
        (
            "scan dropout",
            "[lidar]\nscan_dropout_probability = -0.1",
            &["lidar.scan_dropout_probability", "-0.1"],
        ),
        (
            "wind speed",
            "[sweep]\nconditions = [{ wind_speed_mps = -6.0 }]",
            &["sweep.conditions[0].wind_speed_mps", "-6"],
        ),
        (
            "turbulence intensity",
            "[sweep]\nconditions = [{ turbulence_intensity = nan }]",
            &["sweep.conditions[0].turbulence_intensity", "NaN"],
        ),
        (
            "condition key",
            "[sweep]\nconditions = [{ wind_speed = 6.0 }]",
            &["sweep.conditions[0]", "wind_speed"],
        ),
    ] {
        let file = dir.join(format!("{}.toml", name.replace(' ', "_")));
        std::fs::write(&file, format!("{TINY_STUDY}{section}\n")).unwrap();
        let o = sweep(&dir, &[file.to_str().unwrap(), "--json"]);
        assert!(o.stdout.is_empty(), "{name}: printed before failing");
        refused_in_one_line(&o, needles);
    }
    let file = dir.join("good.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let good = file.to_str().unwrap();
    for (args, needles) in [
        (
            &["--scenarios", "crosswind,gusts"][..],
            &["--scenarios", "gusts"][..],
        ),
        (&["--controllers", "ff,pid"], &["--controllers", "pid"]),
    ] {
        let o = sweep(&dir, &[&[good][..], args].concat());
        refused_in_one_line(&o, needles);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
