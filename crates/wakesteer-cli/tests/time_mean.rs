//! The farm-power half of the turbulent plant's time-mean consistency (docs/validation.md,
//! "Meandering frame"): on configs/3x3.toml, through the plant `wakesteer sim` builds
//! (`closed_loop::sim_config`, lidar off as `--lidar off`), the time-mean farm at BL and at the
//! study's FF yaw against the steady model (floris-core = FLORIS = the laminar plant):
//!
//! - (a) the power of the time-mean field (`diagnostics::FarmMeans`) within 3 % of the steady
//!   model's, at BL and at FF;
//! - (c) the FF gain of the mean powers within 2 pp of the steady gain.
//!
//! The figures are seed means over `SEEDS` seeds × (`DURATION_S` − spin-up) s; each bound is
//! the documented one plus twice the standard error of the test's own seed mean (the sampling
//! error of a short test; it is printed, and must stay below half the bound so the test keeps
//! its force). The same test on the `point` meander plant (the plant before issue 11) must
//! fail both, as `wake-dyn-sim/tests/turbulent.rs` does for the deficit profile. A `wakesteer
//! sim` run of one seed gives the library's mean power to 1e-12, so the CLI and this test
//! cannot disagree.

mod common;

use std::process::Command;
use std::time::Instant;

use floris_core::optimize::Optimum;
use rayon::prelude::*;
use wake_dyn_sim::Meander;
use wake_dyn_sim::diagnostics::FarmMeans;
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;

const SEEDS: u64 = 8;
const DURATION_S: f64 = 3600.0;
/// Documented bound of (a), the power of the time-mean field vs the steady model (%).
const MEAN_FIELD_BOUND_PCT: f64 = 3.0;
/// Documented bound of (c), the FF gain vs the steady gain (pp).
const GAIN_BOUND_PP: f64 = 2.0;

/// One run's farm figures over t ≥ spin-up: (mean power, power of the mean field) (W), and the
/// mean power over the last half of the steps as `wakesteer sim` reports it.
struct Run {
    power_w: f64,
    mean_field_w: f64,
    last_half_power_w: f64,
}

fn run(study: &StudyConfig, meander: Meander, yaw_deg: &[f64], seed: u64) -> Run {
    let mut study = study.clone();
    study.turbulence.meander = meander;
    let mut config = sim_config(&study).unwrap();
    config.initial_yaw_deg = Some(yaw_deg.to_vec());
    config.lidar = None;
    let mut sim = wake_dyn_sim::Simulation::new(config, seed).unwrap();
    let dt_s = study.simulation.dt_s;
    let steps = (DURATION_S / dt_s).round() as usize;
    let mut means = FarmMeans::new(&sim);
    let (mut half_sum_w, mut half_n) = (0.0, 0usize);
    for step in 0..steps {
        let m = sim.step(dt_s, yaw_deg).unwrap();
        if step >= steps / 2 {
            half_sum_w += m.turbines.iter().map(|t| t.power_w).sum::<f64>();
            half_n += 1;
        }
        if sim.time_s() >= study.simulation.spin_up_s {
            means.record(&sim);
        }
    }
    Run {
        power_w: means.power_w().iter().sum(),
        mean_field_w: means.power_of_mean_field_w(&sim).iter().sum(),
        last_half_power_w: half_sum_w / half_n as f64,
    }
}

fn mean_and_standard_error(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// A statistic's seed mean against its steady value: (deviation, standard error, bound used).
#[derive(Debug)]
struct Check {
    what: &'static str,
    deviation: f64,
    standard_error: f64,
    documented: f64,
}

impl Check {
    fn new(what: &'static str, per_seed: &[f64], documented: f64) -> Self {
        let (deviation, standard_error) = mean_and_standard_error(per_seed);
        Self {
            what,
            deviation,
            standard_error,
            documented,
        }
    }
    fn bound(&self) -> f64 {
        self.documented + 2.0 * self.standard_error
    }
    fn holds(&self) -> bool {
        self.deviation.abs() <= self.bound()
    }
}

/// The checks on one plant, and its FF runs.
struct Checks {
    bl_mean_field: Check,
    ff_mean_field: Check,
    gain: Check,
    ff_runs: Vec<Run>,
}

impl Checks {
    fn all(&self) -> [&Check; 3] {
        [&self.bl_mean_field, &self.ff_mean_field, &self.gain]
    }
}

fn checks(study: &StudyConfig, meander: Meander, optimum: &Optimum) -> Checks {
    let (steady_bl, steady_ff) = (optimum.baseline_farm_power_w, optimum.farm_power_w);
    let ff_yaw_deg = &optimum.yaw_deg;
    let bl_yaw = vec![0.0; ff_yaw_deg.len()];
    let runs: Vec<(Run, Run)> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            (
                run(study, meander, &bl_yaw, seed),
                run(study, meander, ff_yaw_deg, seed),
            )
        })
        .collect();
    let pct = |x: f64| 100.0 * (x - 1.0);
    let per = |f: &dyn Fn(&(Run, Run)) -> f64| runs.iter().map(f).collect::<Vec<_>>();
    let bl_mean_field = Check::new(
        "(a) BL power of the mean field vs steady (%)",
        &per(&|(bl, _)| pct(bl.mean_field_w / steady_bl)),
        MEAN_FIELD_BOUND_PCT,
    );
    let ff_mean_field = Check::new(
        "(a) FF power of the mean field vs steady (%)",
        &per(&|(_, ff)| pct(ff.mean_field_w / steady_ff)),
        MEAN_FIELD_BOUND_PCT,
    );
    let gain = Check::new(
        "(c) FF gain − steady gain (pp)",
        &per(&|(bl, ff)| pct(ff.power_w / bl.power_w) - optimum.gain_pct),
        GAIN_BOUND_PP,
    );
    for c in [&bl_mean_field, &ff_mean_field, &gain] {
        eprintln!(
            "{meander:?}: {} {:+.2} ± {:.2} (SE of {SEEDS} seeds), bound {:.2}",
            c.what,
            c.deviation,
            c.standard_error,
            c.bound()
        );
    }
    let mean_power = |f: &dyn Fn(&(Run, Run)) -> f64| mean_and_standard_error(&per(f));
    let (bl, bl_se) = mean_power(&|(bl, _)| pct(bl.power_w / steady_bl));
    let (ff, ff_se) = mean_power(&|(_, ff)| pct(ff.power_w / steady_ff));
    eprintln!(
        "{meander:?}: mean power vs steady: BL {bl:+.2} ± {bl_se:.2} %, FF {ff:+.2} ± {ff_se:.2} %"
    );
    Checks {
        bl_mean_field,
        ff_mean_field,
        gain,
        ff_runs: runs.into_iter().map(|(_, ff)| ff).collect(),
    }
}

#[test]
fn turbulent_3x3_time_mean_farm_power_is_the_steady_model_and_point_meander_is_not() {
    let started = Instant::now();
    let study = StudyConfig::from_path(common::STUDY).unwrap();
    assert_eq!(study.turbulence.meander, Meander::WakeScale);
    // The study's fixed feedforward (brute force, tied rows), as `wakesteer study` runs it.
    let optimum = wakesteer::feedforward::optimum(&study).unwrap();
    let ff_yaw_deg = &optimum.yaw_deg;
    assert!(ff_yaw_deg.iter().any(|y| y.abs() > 10.0), "{ff_yaw_deg:?}");

    let wake_scale = checks(&study, Meander::WakeScale, &optimum);
    for c in wake_scale.all() {
        assert!(
            c.standard_error <= c.documented / 2.0,
            "too few seeds to test the bound: {c:?}"
        );
        assert!(c.holds(), "wake_scale: {c:?} exceeds {}", c.bound());
    }
    // The point plant's mean field at FF is within the bound too (docs: +1.1 %); at BL (+8 %)
    // and in the gain (−8 pp) it is not.
    let point = checks(&study, Meander::Point, &optimum);
    for c in [&point.bl_mean_field, &point.gain] {
        assert!(
            !c.holds(),
            "point meander passes {c:?}: the test has lost its force"
        );
    }

    // `wakesteer sim` on the same file, seed and yaw reports the same mean power.
    let yaw: Vec<String> = ff_yaw_deg.iter().map(|y| y.to_string()).collect();
    let out = Command::new(common::BIN)
        .args([
            "sim",
            common::STUDY,
            "--lidar",
            "off",
            "--json",
            "--seed",
            "0",
        ])
        .args(["--duration-s", &DURATION_S.to_string(), "--yaw-deg"])
        .arg(yaw.join(","))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", common::stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cli_w = report["farm_power_w"].as_f64().unwrap();
    let lib_w = wake_scale.ff_runs[0].last_half_power_w;
    assert!(
        (cli_w - lib_w).abs() <= 1e-12 * lib_w,
        "wakesteer sim {cli_w} W vs the library {lib_w} W"
    );
    eprintln!("time-mean test: {:.1} s", started.elapsed().as_secs_f64());
}
