//! The criterion for the waked rows' estimate (issue 24 item 2): open loop at the fixed
//! feedforward's yaw, turbulent, seeds 1–4 each as drawn and antithetic (`[turbulence]
//! antithetic`: the same field with every fluctuation negated, whose slow lateral offset — a
//! direction offset for a whole window — has the other sign), each turbine's averaged estimate
//! minus the simulator's truth over 900–1800 s, |mean over the 8 runs| ≤ 1.5 m on every turbine
//! with a lidar. The standard error is over the 4 pair means (docs/validation.md, "The upstream
//! wake in the scan"). `WAKE_BIAS_PAIRS=n` runs seeds 1–n instead (the convergence check there);
//! `--nocapture` prints each run. With the upstream wake's width floor at 0.75 σ row 2 read
//! −1.77/−2.62/−1.58 m (±0.29/0.68/0.47); at 0.5 σ, the narrowing the plant's meander really
//! gives (lidar-fit's default), −0.30/−1.28/−0.16 m (±0.25/0.69/0.42).

use floris_core::{FarmEvaluator, FarmResult};
use lidar_fit::Frame;
use wake_dyn_sim::Simulation;
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;
use wakesteer::estimator::WakeEstimator;
use wakesteer::sweep::stats::{mean_std, sem};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
const PAIRS: u64 = 4;
const STEPS: usize = 1800;
const FROM_S: f64 = 900.0;

/// One run's per-turbine means over 900–1800 s of (estimate − truth) and of (estimate − the
/// truth averaged over the estimate's own window), and the estimates' count.
struct Run {
    bias_m: Vec<f64>,
    bias_vs_window_m: Vec<f64>,
    count: Vec<usize>,
}

fn run(study: &StudyConfig, yaw_deg: &[f64], expected_m: &[f64], seed: u64, anti: bool) -> Run {
    let mut study = study.clone();
    study.seed = seed;
    study.turbulence.antithetic = anti;
    let window = study.lidar.averaging_scans().unwrap();
    let mut config = sim_config(&study).unwrap();
    config.initial_yaw_deg = Some(yaw_deg.to_vec());
    let mut sim = Simulation::new(config, seed).unwrap();
    let mut estimator = WakeEstimator::new(&sim, &study).unwrap();
    let reference_deg = study.flow().wind_direction_deg;
    let n = yaw_deg.len();
    let (mut sum, mut sum_w, mut count) = (vec![0.0; n], vec![0.0; n], vec![0usize; n]);
    let mut truths: Vec<Vec<f64>> = vec![Vec::with_capacity(STEPS); n];
    for _ in 0..STEPS {
        sim.step(1.0, yaw_deg).unwrap();
        for (k, &expected) in expected_m.iter().enumerate() {
            estimator.update(&sim, k, reference_deg, expected).unwrap();
            let truth = sim.measurements().turbines[k].wake_centre_m;
            truths[k].push(truth);
            if sim.time_s() > FROM_S
                && let Some(e) = estimator.estimate_m(k)
            {
                // The estimate averages the last `window` scans (one a second): the truth
                // over the same seconds, against an averaging lag under meander.
                let t = &truths[k][truths[k].len() - window..];
                sum[k] += e - truth;
                sum_w[k] += e - t.iter().sum::<f64>() / t.len() as f64;
                count[k] += 1;
            }
        }
    }
    Run {
        bias_m: (0..n).map(|k| sum[k] / count[k] as f64).collect(),
        bias_vs_window_m: (0..n).map(|k| sum_w[k] / count[k] as f64).collect(),
        count,
    }
}

#[test]
fn every_rows_estimate_is_unbiased_at_the_feedforward_yaw() {
    let pairs: u64 = std::env::var("WAKE_BIAS_PAIRS").map_or(PAIRS, |s| s.parse().unwrap());
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.turbulence.enabled = true;
    study.lidar.upstream_background = true;
    // The truth is y' in the frame of the 270° mean wind.
    study.lidar.frame = Frame::Reference;
    let yaw_deg = wakesteer::feedforward::optimum(&study).unwrap().yaw_deg;
    let mut ev = FarmEvaluator::new(&study.case.farm, &study.case.model).unwrap();
    ev.set_conditions(study.flow()).unwrap();
    ev.evaluate(&yaw_deg, &mut FarmResult::default()).unwrap();
    let distance_m = wakesteer::feedforward::wake_centre_distance_m(&study);
    let expected_m: Vec<f64> = (0..yaw_deg.len())
        .map(|k| ev.wake_centre_from_model_m(k, distance_m).unwrap())
        .collect();
    // Runs in seed order, each seed as drawn then antithetic (the sweep's order, which
    // `sem(.., true)` pairs). Two at a time: the machine is shared.
    let specs: Vec<(u64, bool)> = (1..=pairs).flat_map(|s| [(s, false), (s, true)]).collect();
    let runs: Vec<Run> = specs
        .chunks(2)
        .flat_map(|chunk| {
            std::thread::scope(|s| {
                let handles: Vec<_> = chunk
                    .iter()
                    .map(|&(seed, anti)| {
                        let (study, yaw_deg, expected_m) = (&study, &yaw_deg, &expected_m);
                        s.spawn(move || run(study, yaw_deg, expected_m, seed, anti))
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap())
                    .collect::<Vec<_>>()
            })
        })
        .collect();
    for ((seed, anti), r) in specs.iter().zip(&runs) {
        let tag = if *anti { "antithetic" } else { "as drawn" };
        println!(
            "seed {seed} {tag:>10}: {:+.2?}  (vs the window-mean truth {:+.2?})",
            r.bias_m, r.bias_vs_window_m
        );
    }
    let mut failures = Vec::new();
    for k in 0..yaw_deg.len() {
        let least = 0.8 * (STEPS as f64 - FROM_S);
        for ((seed, anti), r) in specs.iter().zip(&runs) {
            assert!(
                r.count[k] as f64 > least,
                "T{} seed {seed} antithetic {anti}: {} estimates",
                k + 1,
                r.count[k]
            );
        }
        let b: Vec<f64> = runs.iter().map(|r| r.bias_m[k]).collect();
        let w: Vec<f64> = runs.iter().map(|r| r.bias_vs_window_m[k]).collect();
        let (mean, std) = mean_std(&b);
        println!(
            "T{}: estimate − truth {mean:+.2} ± {:.2} m (SEM over {pairs} pair means; {:.2} \
             over the {} runs as independent; vs the window-mean truth {:+.2} m)",
            k + 1,
            sem(&b, true),
            std / (b.len() as f64).sqrt(),
            b.len(),
            mean_std(&w).0
        );
        if mean.abs() > 1.5 {
            failures.push(format!("T{}: {mean:+.2} m", k + 1));
        }
    }
    assert!(
        failures.is_empty(),
        "mean estimate − truth beyond 1.5 m: {failures:?}"
    );
}
