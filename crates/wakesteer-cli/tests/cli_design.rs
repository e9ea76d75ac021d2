//! `wakesteer design` through the built binary: the seed design writes its own directory and
//! never an identified design's gains; bad input is a one-line error naming the file, key or
//! value, with a non-zero exit and no panic. Only the fast seed design runs here.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{BIN, DESIGN, SEED_DATA, STUDY, assert_refused, read_json, stderr};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    common::empty_dir(&format!("cli-design-{name}"))
}

/// `wakesteer design <STUDY> <args>` run in `cwd`; `args` without `--design` or `--seed-data`
/// get the repository's.
fn design(cwd: &Path, args: &[&str]) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.current_dir(cwd).args(["design", STUDY]).args(args);
    for (flag, default) in [("--design", DESIGN), ("--seed-data", SEED_DATA)] {
        if !args.contains(&flag) {
            cmd.args([flag, default]);
        }
    }
    cmd.output().expect("run wakesteer")
}

#[test]
fn seed_design_writes_out_design_seed_and_prints_its_gains_file() {
    let dir = scratch("seed");
    let o = design(&dir, &["--plant", "seed", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // --json: the gains file on stdout and nothing on stderr (no progress bars).
    assert_eq!(stderr(&o), "");
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let out = dir.join("out/design-seed");
    assert_eq!(read_json(&out.join("gains.json")), printed);
    assert_eq!(printed["plant_source"], "seed");
    for key in ["kp", "ki", "kappa"] {
        let v = printed[key].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite() && v > 0.0, "{key} = {v}");
    }
    for file in [
        "report.md",
        "bode_g_k.png",
        "bode_g_phase.png",
        "sensitivities.png",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    // The identified design's directory (the study's default gains) is not touched.
    assert!(!dir.join("out/design").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn seed_design_refuses_to_overwrite_identified_gains() {
    let dir = scratch("overwrite");
    let gains = dir.join("gains.json");
    let identified = serde_json::json!({
        "kp": 0.0056, "ki": 0.009, "kappa": 2.1, "plant_source": "identified",
        "plant": [{"turbines": [0, 3], "fit": {"gain": -1.07, "time_constants_s": [36.2], "delay_s": 14.0,
                   "vaf_percent": 90.0, "rms_residual": 1.0}}],
        "margins": {"gain_margin": 3.0, "phase_crossover_rad_s": 0.02, "phase_margin_deg": 60.0,
                    "gain_crossover_rad_s": 0.006, "delay_margin_s": 150.0,
                    "peak_sensitivity": 1.5, "bandwidth_rad_s": 0.004}
    });
    let text = serde_json::to_string_pretty(&identified).unwrap();
    std::fs::write(&gains, &text).unwrap();
    let o = design(&dir, &["--plant", "seed", "--out", dir.to_str().unwrap()]);
    assert_refused(&o, &["refusing to overwrite", "gains.json", "identified"]);
    assert_eq!(std::fs::read_to_string(&gains).unwrap(), text);
    assert!(!dir.join("report.md").exists(), "refused before any output");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn design_input_errors_name_the_file_or_key() {
    let dir = scratch("errors");
    let missing = dir.join("no-such-study.toml");
    let o = Command::new(BIN)
        .current_dir(&dir)
        .args(["design", missing.to_str().unwrap(), "--plant", "seed"])
        .args(["--design", DESIGN, "--seed-data", SEED_DATA])
        .output()
        .unwrap();
    assert_refused(&o, &["no-such-study.toml"]);

    let o = design(
        &dir,
        &["--plant", "seed", "--design", "nowhere/design.toml"],
    );
    assert_refused(&o, &["nowhere/design.toml"]);

    std::fs::write(dir.join("design.toml"), "omega_b = 0.02\n").unwrap();
    let o = design(&dir, &["--plant", "seed", "--design", "design.toml"]);
    assert_refused(&o, &["design", "omega_b"]);

    std::fs::write(dir.join("design.toml"), "omega_b_rad_s = -0.02\n").unwrap();
    let o = design(&dir, &["--plant", "seed", "--design", "design.toml"]);
    assert_refused(&o, &["omega_b_rad_s", "-0.02"]);

    let o = design(
        &dir,
        &["--plant", "seed", "--seed-data", dir.to_str().unwrap()],
    );
    assert_refused(&o, &["plant_bode_mag.csv"]);

    // A bad flag value is clap's usage error (exit 2), not a panic.
    let o = design(&dir, &["--plant", "lab"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("identified, seed"), "{}", stderr(&o));
    assert!(!dir.join("out").exists(), "no output on an error");
    let _ = std::fs::remove_dir_all(&dir);
}
