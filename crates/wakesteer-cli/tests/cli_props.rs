//! Random flags and values for every `wakesteer` subcommand, run through the built binary under
//! a timeout (issue 13 item 2): the exit status is 0, 1 or 2 — never a panic (101), a signal or
//! a hang. The values mix ones that work (on a tiny 2×1 laminar study, so a valid run ends in
//! seconds) with the nasty ones: 0, negatives, 1e±300, NaN, ±inf, empty, non-numbers, huge
//! integers, bad ranges and paths that cannot be written.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use common::{BIN, SEED_DATA};

/// A run that takes longer than this is a hang (every valid input here finishes in seconds).
const TIMEOUT: Duration = Duration::from_secs(30);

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
start_time_s = 150.0
[feedforward]
table_directions_deg = [265.0, 275.0, 5.0]
[sweep]
scenarios = ["crosswind", "mismatch"]
cross_winds_mps = [0.0]
seeds = 2
antithetic = false
deflection_scales = [1.3]
[simulation]
spin_up_s = 100.0
setpoint_window_s = 50.0
end_time_s = 200.0
error_window_s = 50.0
[controller]
gains_file = "gains.json"
"#;

const TINY_DESIGN: &str = "step_deg = -10.0\nstep_time_s = 100.0\nhold_s = 100.0\n\
                           seeds = [1]\nturbines = [0]\nmodel = \"fopdt\"\n";

/// The paper's seed-plant PI and plant (a valid, stabilising gains file).
const GAINS: &str = r#"{"version": 1, "kp": 0.000394, "ki": 0.0014, "kappa": 1.2,
  "plant_source": "seed",
  "plant": {"num": [-1.4], "den": [60.0, 1.0], "delay_s": 67.0, "dc_gain": -1.4,
            "max_mag_err_db": 0.1, "max_phase_err_deg": 1.0},
  "margins": {"gain_margin": 5.0, "phase_crossover_rad_s": 0.02, "phase_margin_deg": 60.0,
              "gain_crossover_rad_s": 0.005, "delay_margin_s": 100.0,
              "peak_sensitivity": 1.3, "bandwidth_rad_s": 0.004},
  "models": []}"#;

const SCAN: &str = "y_m,u_mps\n-200,8\n-100,7.9\n-50,6\n0,4.5\n50,6\n100,7.9\n200,8\n";
const TF: &str = "num = [-1.4]\nden = [60.0, 1.0]\ndelay_s = 67.0\n";

/// The scratch directory every run works in (made once).
fn dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = common::empty_dir("cli-props");
        for (name, text) in [
            ("tiny.toml", TINY_STUDY),
            ("design.toml", TINY_DESIGN),
            ("gains.json", GAINS),
            ("scan.csv", SCAN),
            ("tf.toml", TF),
            ("garbage.toml", "[farm\nrows = = 3\n\u{0}"),
            ("empty.csv", ""),
        ] {
            std::fs::write(dir.join(name), text).unwrap();
        }
        std::fs::copy(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../configs/weights_paper.toml"
            ),
            dir.join("weights.toml"),
        )
        .unwrap();
        dir
    })
}

/// Values every flag may get besides its own valid ones.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "-0",
    "1e300",
    "-1e300",
    "1e-300",
    "NaN",
    "inf",
    "-inf",
    "",
    "abc",
    "1,2,3",
    "18446744073709551616",
    "0:359:1e-9",
    "1:0:1",
    ",",
    "--json",
];

const CASES: &[&str] = &["tiny.toml", "garbage.toml", "missing.toml", "scan.csv", ""];

/// One subcommand: its name, the positional choices and `(flag, valid values)`; an empty value
/// list is a switch.
struct Sub {
    name: &'static str,
    positional: &'static [&'static str],
    flags: &'static [(&'static str, &'static [&'static str])],
}

static SUBS: &[Sub] = &[
    Sub {
        name: "eval",
        positional: CASES,
        flags: &[("--yaw-deg", &["10,0", "-40,40", "1"]), ("--json", &[])],
    },
    Sub {
        name: "optimize",
        positional: CASES,
        flags: &[
            ("--method", &["brute", "serial-refine", "sr"]),
            ("--step-deg", &["5", "10", "40"]),
            ("--refine-step-deg", &["1", "5"]),
            ("--bounds-deg", &["-40,40", "0,20", "20,0"]),
            ("--tie-rows", &[]),
            ("--enumerate-all", &[]),
            ("--ny-passes", &["5,4", "1", "0,0"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "table",
        positional: CASES,
        flags: &[
            ("--directions-deg", &["265:275:5", "270", "0:360:90"]),
            ("--speeds-mps", &["8", "6,8"]),
            ("--tis", &["0.06", "0.06,0.1"]),
            ("--method", &["serial-refine", "brute"]),
            ("--step-deg", &["5", "10"]),
            ("--direction-std-deg", &["1.5", "-1", "nan"]),
            ("--continuity-tolerance-pct", &["0.1", "-0.1"]),
            ("--out", &["t.json", "/nonexistent/dir/t.json"]),
        ],
    },
    Sub {
        name: "flow",
        positional: CASES,
        flags: &[
            ("--yaw-deg", &["10,0"]),
            ("--png", &["f.png", "/nonexistent/dir/f.png"]),
            ("--csv", &["f.csv", "/nonexistent/dir/f.csv"]),
            ("--plane", &["z", "y", "x", "w"]),
            ("--at-m", &["100", "-50", "nan", "1e400"]),
            ("--resolution", &["40,20", "1,1", "100000,100000", "0,0"]),
        ],
    },
    Sub {
        name: "sim",
        positional: CASES,
        flags: &[
            ("--yaw-deg", &["10,0"]),
            ("--duration-s", &["30", "120", "0.5"]),
            ("--dt-s", &["1", "2", "0.5", "7"]),
            ("--turbulence", &["on", "off"]),
            ("--lidar", &["on", "off"]),
            ("--seed", &["1", "4294967296"]),
            ("--cross-wind-mps", &["1", "-1"]),
            ("--cross-wind-start-s", &["10", "1e9"]),
            ("--csv", &["s.csv", "/nonexistent/dir/s.csv"]),
            ("--png", &["s.png", "/nonexistent/dir/s.png"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "tune",
        positional: &[],
        flags: &[
            (
                "--plant",
                &[
                    "tf.toml",
                    "scan.csv",
                    "empty.csv",
                    "weights.toml",
                    "missing.toml",
                ],
            ),
            ("--weights", &["weights.toml", "tf.toml", "garbage.toml"]),
            ("--structure", &["pi", "pid"]),
            ("--filter-time-constant-s", &["1", "10"]),
            ("--criterion", &["stacked", "max"]),
            ("--law", &["auto", "direct", "reversed"]),
            ("--fit", &["1/2", "2/5", "x", "99/99"]),
            ("--points", &["50", "10", "1"]),
            ("--json", &[]),
            ("--plot", &["plots", "/nonexistent/dir"]),
            ("--plot-unit", &["hz", "rad-s"]),
            ("--plot-format", &["png", "svg"]),
        ],
    },
    Sub {
        name: "lidar-fit",
        positional: &["scan.csv", "empty.csv", "tiny.toml", "missing.csv"],
        flags: &[
            ("--gaussians", &["1", "2", "3"]),
            ("--loss", &["linear", "huber", "soft-l1"]),
            ("--loss-scale-mps", &["0.25", "1"]),
            ("--rotor-diameter-m", &["178.3", "50"]),
            ("--wind-angle-deg", &["0", "10", "-90"]),
            ("--expected-m", &["0", "-30"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "design",
        positional: CASES,
        flags: &[
            ("--design", &["design.toml", "garbage.toml", "missing.toml"]),
            ("--plant", &["seed", "identified"]),
            ("--seed-data", &[SEED_DATA, "missing"]),
            ("--out", &["d", "/nonexistent/dir"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "study",
        positional: CASES,
        flags: &[
            ("--gains", &["gains.json", "tiny.toml", "missing.json"]),
            ("--design", &["design.toml", "garbage.toml"]),
            ("--out", &["st", "/nonexistent/dir"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "serve",
        positional: CASES,
        flags: &[
            (
                "--zmq",
                &["ipc://serve.sock", "tcp://127.0.0.1:0", "nonsense"],
            ),
            ("--estimates", &["ipc://est.sock", "nonsense"]),
            ("--mode", &["ffs", "ff", "baseline"]),
            ("--gains", &["gains.json", "missing.json"]),
            ("--heading", &["compass", "rosco"]),
            ("--timeout-s", &["0.2", "1"]),
            ("--log", &["serve.log", "/nonexistent/dir/l"]),
            ("--json", &[]),
        ],
    },
    Sub {
        name: "sweep",
        positional: CASES,
        flags: &[
            ("--gains", &["gains.json", "missing.json"]),
            ("--design", &["design.toml"]),
            ("--out", &["sw", "/nonexistent/dir"]),
            ("--quick", &[]),
            (
                "--scenarios",
                &["crosswind", "mismatch,lidar_dropout", "gusts", ",", ""],
            ),
            ("--controllers", &["ff,bl", "ffs_fb", "pid", ""]),
            ("--json", &[]),
        ],
    },
];

/// Arguments for `sub`: maybe a positional, then each flag maybe, with a value drawn from its
/// own valid ones or the nasty ones.
fn args(sub: &'static Sub) -> impl Strategy<Value = Vec<String>> {
    let positional = prop::option::weighted(
        0.9,
        prop::sample::select(if sub.positional.is_empty() {
            &[""][..]
        } else {
            sub.positional
        }),
    );
    let flags: Vec<_> = sub
        .flags
        .iter()
        .map(|&(flag, valid)| {
            let values: Vec<&'static str> = if valid.is_empty() {
                vec![""]
            } else {
                valid.iter().chain(valid).chain(NASTY).copied().collect()
            };
            let switch = valid.is_empty();
            prop::option::weighted(0.5, prop::sample::select(values)).prop_map(move |v| {
                v.map(|v| {
                    if switch {
                        vec![flag.to_string()]
                    } else {
                        vec![flag.to_string(), v.to_string()]
                    }
                })
            })
        })
        .collect();
    (positional, flags).prop_map(move |(p, flags)| {
        let mut out = vec![sub.name.to_string()];
        if let Some(p) = p.filter(|_| !sub.positional.is_empty()) {
            out.push(p.to_string());
        }
        out.extend(flags.into_iter().flatten().flatten());
        out
    })
}

/// Runs the binary with `args` in the scratch directory; the failure message if it panicked,
/// was killed by a signal, exited with another status or did not end within [`TIMEOUT`].
fn run(args: &[String]) -> Result<(), String> {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("spawn: {e}"))?;
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "wakesteer {}: no exit after {TIMEOUT:?}",
                args.join(" ")
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    if let Some(mut s) = child.stderr.take() {
        use std::io::Read;
        let _ = s.read_to_string(&mut err);
    }
    match status.code() {
        Some(0..=2) if !err.contains("panicked") => Ok(()),
        Some(code) => Err(format!("wakesteer {}: exit {code}: {err}", args.join(" "))),
        None => Err(format!(
            "wakesteer {}: killed by a signal: {err}",
            args.join(" ")
        )),
    }
}

fn config() -> ProptestConfig {
    // Each case spawns the binary: a few per subcommand keep the whole file within CI's minute.
    ProptestConfig {
        cases: 6,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

macro_rules! subcommand_props {
    ($($test:ident => $index:expr),* $(,)?) => {$(
        proptest! {
            #![proptest_config(config())]
            #[test]
            fn $test(a in args(&SUBS[$index])) {
                prop_assert_eq!(SUBS[$index].name, a[0].as_str());
                if let Err(e) = run(&a) {
                    return Err(TestCaseError::fail(e));
                }
            }
        }
    )*};
}

subcommand_props! {
    eval_never_panics_or_hangs => 0,
    optimize_never_panics_or_hangs => 1,
    table_never_panics_or_hangs => 2,
    flow_never_panics_or_hangs => 3,
    sim_never_panics_or_hangs => 4,
    tune_never_panics_or_hangs => 5,
    lidar_fit_never_panics_or_hangs => 6,
    design_never_panics_or_hangs => 7,
    study_never_panics_or_hangs => 8,
    serve_never_panics_or_hangs => 9,
    sweep_never_panics_or_hangs => 10,
}

#[test]
fn every_subcommand_is_covered() {
    let help = Command::new(BIN).arg("--help").output().unwrap();
    let text = String::from_utf8_lossy(&help.stdout);
    let listed: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    let covered: Vec<&str> = SUBS.iter().map(|s| s.name).collect();
    assert_eq!(listed, covered, "{text}");
}
