//! `wakesteer study` through the built binary, on a tiny laminar 2×1 farm (a second of
//! simulation): the gains come from `--gains` or the study's `[controller] gains_file`, the
//! identified design runs first when that file is missing, and a gains file the loop cannot
//! use — null or negative gains, gains that do not stabilise the loop, an unknown plant — is
//! refused before any simulation with an error naming the file and the key or value.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use proptest::prelude::*;
use serde_json::{Value, json};
use wakesteer::StudyError;
use wakesteer::gains::read as load_gains;
use wakesteer::study::Quiet;
use wakesteer::tasks::{Paths, Plant, design_task};

use common::{BIN, DESIGN, SEED_DATA, STUDY, assert_refused, read_json, stderr};

/// Two turbines in a row, laminar, 700 s; the gains file it names is `gains/pi.json`.
const TINY_STUDY: &str = r#"
name = "tiny 2x1"
seed = 3
[farm]
turbine_type = "dtu_10MW"
grid = { rows = 2, columns = 1, spacing_x_d = 7.0, spacing_y_d = 5.0 }
[flow]
wind_speed_mps = 8.0
wind_direction_deg = 270.0
turbulence_intensity = 0.06
[turbulence]
enabled = false
[disturbance]
start_time_s = 400.0
[feedforward]
table_directions_deg = [265.0, 275.0, 5.0]
[simulation]
spin_up_s = 250.0
setpoint_window_s = 100.0
end_time_s = 700.0
error_window_s = 200.0
[controller]
gains_file = "gains/pi.json"
"#;

/// One short identification experiment on T1.
const TINY_DESIGN: &str = "step_deg = -10.0\nstep_time_s = 250.0\nhold_s = 300.0\n\
                           seeds = [1]\nturbines = [0]\nmodel = \"fopdt\"\n";

/// A fresh directory holding `tiny.toml` and `design.toml`.
fn scratch(name: &str) -> PathBuf {
    let dir = common::empty_dir(&format!("cli-study-{name}"));
    std::fs::write(dir.join("tiny.toml"), TINY_STUDY).unwrap();
    std::fs::write(dir.join("design.toml"), TINY_DESIGN).unwrap();
    dir
}

/// The seed design's gains file (made once, by the library's design task).
fn seed_gains() -> &'static Value {
    static GAINS: OnceLock<Value> = OnceLock::new();
    GAINS.get_or_init(|| {
        let out = std::env::temp_dir().join(format!("wakesteer-cli-seed-{}", std::process::id()));
        let paths = Paths {
            study: STUDY.into(),
            design: DESIGN.into(),
            out: out.clone(),
        };
        design_task(&paths, &Plant::Seed(SEED_DATA.into()), &Quiet).expect("seed design");
        read_json(&out.join("gains.json"))
    })
}

/// `wakesteer study <args>` in `cwd`.
fn study(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .arg("study")
        .args(args)
        .output()
        .expect("run wakesteer")
}

fn summary(o: &Output) -> Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is the JSON summary")
}

#[test]
fn study_uses_the_gains_it_is_given_and_writes_its_outputs() {
    let dir = scratch("given");
    std::fs::write(dir.join("seed.json"), seed_gains().to_string()).unwrap();
    let o = study(
        &dir,
        &[
            "tiny.toml",
            "--gains",
            "seed.json",
            "--out",
            "res",
            "--json",
        ],
    );
    let s = summary(&o);
    assert_eq!(stderr(&o), "", "--json is quiet");
    assert_eq!(s["kp"], seed_gains()["kp"]);
    assert_eq!(s["ki"], seed_gains()["ki"]);
    for case in [
        "bl", "ff", "ff_fb", "ffs", "ffs_fb", "ffa", "ffa_fb", "oracle",
    ] {
        let e = s["energy_mwh"][case].as_f64().unwrap_or(f64::NAN);
        assert!(e.is_finite() && e > 0.0, "{case}: {e}");
    }
    assert_eq!(read_json(&dir.join("res/summary.json")), s);
    for file in ["table.txt", "timeseries_plus.csv", "timeseries_minus.csv"] {
        assert!(dir.join("res").join(file).is_file(), "{file} missing");
    }
    // Given gains: the study's own gains file is neither needed nor made.
    assert!(!dir.join("gains").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn study_runs_the_identified_design_first_when_its_gains_file_is_missing() {
    let dir = scratch("design-first");
    let o = study(
        &dir,
        &[
            "tiny.toml",
            "--design",
            "design.toml",
            "--out",
            "res",
            "--json",
        ],
    );
    let s = summary(&o);
    let gains = read_json(&dir.join("gains/pi.json"));
    assert_eq!(gains["plant_source"], "identified");
    assert_eq!(s["kp"], gains["kp"]);
    assert!(dir.join("gains/report.md").is_file());
    assert!(dir.join("gains/step_T1.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unusable_gains_files_are_refused_before_any_simulation() {
    let dir = scratch("bad-gains");
    let with = |changes: Value| {
        let mut g = seed_gains().clone();
        for (k, v) in changes.as_object().unwrap() {
            g[k] = v.clone();
        }
        g
    };
    let cases: [(&str, Value, &[&str]); 6] = [
        // serde_json writes a NaN gain as null.
        (
            "null",
            with(json!({"kp": null})),
            &["null.json", "`kp`", "null"],
        ),
        (
            "negative",
            with(json!({"ki": -0.001})),
            &["negative.json", "`ki` = -0.001"],
        ),
        (
            "unstable",
            with(json!({"kp": 50.0, "ki": 5.0})),
            &[
                "unstable.json",
                "Kp = 50",
                "Ki = 5",
                "do not stabilise",
                "seed",
            ],
        ),
        (
            "p-only-unstable",
            with(json!({"kp": 40.0, "ki": 0.0})),
            &["p-only-unstable.json", "do not stabilise"],
        ),
        (
            "unknown-plant",
            with(json!({"plant_source": "lab"})),
            &["unknown-plant.json", "plant_source", "`lab`"],
        ),
        (
            "no-model",
            with(json!({"plant": {"num": [1.0]}})),
            &["no-model.json", "plant", "den"],
        ),
    ];
    for (name, gains, needles) in cases {
        let file = format!("{name}.json");
        std::fs::write(dir.join(&file), gains.to_string()).unwrap();
        let o = study(&dir, &["tiny.toml", "--gains", &file, "--out", "res"]);
        assert_refused(&o, needles);
    }
    let o = study(
        &dir,
        &["tiny.toml", "--gains", "absent.json", "--out", "res"],
    );
    assert_refused(&o, &["absent.json"]);
    // The configured gains file holding bad gains is an error too, not a reason to redesign.
    std::fs::create_dir_all(dir.join("gains")).unwrap();
    std::fs::write(
        dir.join("gains/pi.json"),
        with(json!({"kp": -1.0})).to_string(),
    )
    .unwrap();
    let o = study(&dir, &["tiny.toml", "--out", "res"]);
    assert_refused(&o, &["gains/pi.json", "`kp` = -1"]);
    assert!(!dir.join("res").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn study_file_errors_name_the_file_or_key() {
    let dir = scratch("bad-study");
    let o = study(&dir, &["missing.toml"]);
    assert_refused(&o, &["missing.toml"]);
    std::fs::write(dir.join("typo.toml"), "[lidar]\nscan_perod_s = 1.0\n").unwrap();
    let o = study(&dir, &["typo.toml"]);
    assert_refused(&o, &["lidar.scan_perod_s"]);
    std::fs::write(
        dir.join("neg.toml"),
        TINY_STUDY.replace("[simulation]", "[simulation]\ndt_s = -1.0"),
    )
    .unwrap();
    let o = study(&dir, &["neg.toml"]);
    assert_refused(&o, &["simulation.dt_s", "-1"]);
    let _ = std::fs::remove_dir_all(&dir);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Scaling a PI by c scales the loop by c: the loop stays stable below the design's gain
    /// margin and not above it — the Nyquist check agrees with the margins computed from the
    /// frequency response.
    #[test]
    fn scaled_seed_gains_are_accepted_exactly_below_the_gain_margin(frac in 0.05f64..0.9, over in 1.1f64..8.0) {
        let g = seed_gains();
        let gm = g["margins"]["gain_margin"].as_f64().unwrap();
        let dir = std::env::temp_dir().join(format!("wakesteer-cli-scaled-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (c, stable) in [(frac * gm, true), (over * gm, false)] {
            let mut h = g.clone();
            h["kp"] = json!(c * g["kp"].as_f64().unwrap());
            h["ki"] = json!(c * g["ki"].as_f64().unwrap());
            let file = dir.join(format!("c{c}.json"));
            std::fs::write(&file, h.to_string()).unwrap();
            let r = load_gains(&file);
            prop_assert_eq!(r.is_ok(), stable, "c = {} (gain margin {}): {:?}", c, gm, r.err());
            if !stable {
                let unstable = matches!(r, Err(StudyError::UnstableGains { .. }));
                prop_assert!(unstable, "c = {}: not an UnstableGains error", c);
            }
        }
    }

    /// A negative gain is refused naming the field and the value.
    #[test]
    fn negative_gains_are_refused_by_name(value in -1e3f64..-1e-9, ki in any::<bool>()) {
        let field = if ki { "ki" } else { "kp" };
        let mut h = seed_gains().clone();
        h[field] = json!(value);
        let file = std::env::temp_dir().join(format!("wakesteer-cli-neg-{}.json", std::process::id()));
        std::fs::write(&file, h.to_string()).unwrap();
        match load_gains(&file) {
            Err(StudyError::InvalidGain { field: f, value: v, .. }) => {
                prop_assert_eq!(f, field);
                prop_assert_eq!(v, value);
            }
            other => prop_assert!(false, "{:?}", other.map(|g| g.kp)),
        }
    }
}
