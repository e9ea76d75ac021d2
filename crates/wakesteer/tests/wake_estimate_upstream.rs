//! The criterion for the waked rows' estimate (issue 24 item 2): open loop at the fixed
//! feedforward's yaw, turbulent, seeds 1–4, each turbine's averaged estimate minus the
//! simulator's truth over 900–1800 s, |mean| ≤ 1.5 m on every turbine. Without the model's
//! upstream wake in the fit the second row read −4.2…−4.6 m; with it −1.5…−3.0 m, row 3
//! within 0.2 m (docs/validation.md, "The upstream wake in the scan"). Not yet met on T5
//! (−2.99 m): ignored until it is, run with `--ignored --nocapture` for the figures (20–30 s).

use floris_core::{FarmEvaluator, FarmResult};
use lidar_fit::Frame;
use wake_dyn_sim::Simulation;
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;
use wakesteer::estimator::WakeEstimator;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
const SEEDS: [u64; 4] = [1, 2, 3, 4];
const STEPS: usize = 1800;
const FROM_S: f64 = 900.0;

/// Per turbine: the sum of (estimate − truth) over 900–1800 s and its count, for one seed.
fn errors(study: &StudyConfig, yaw_deg: &[f64], expected_m: &[f64], seed: u64) -> Vec<(f64, f64)> {
    let mut study = study.clone();
    study.seed = seed;
    let mut config = sim_config(&study).unwrap();
    config.initial_yaw_deg = Some(yaw_deg.to_vec());
    let mut sim = Simulation::new(config, seed).unwrap();
    let mut estimator = WakeEstimator::new(&sim, &study).unwrap();
    let reference_deg = study.flow().wind_direction_deg;
    let mut sums = vec![(0.0, 0.0); yaw_deg.len()];
    for _ in 0..STEPS {
        sim.step(1.0, yaw_deg).unwrap();
        for (k, &expected) in expected_m.iter().enumerate() {
            estimator.update(&sim, k, reference_deg, expected).unwrap();
            if sim.time_s() > FROM_S
                && let Some(e) = estimator.estimate_m(k)
            {
                sums[k].0 += e - sim.measurements().turbines[k].wake_centre_m;
                sums[k].1 += 1.0;
            }
        }
    }
    sums
}

#[test]
#[ignore = "issue 24 item 2 unfinished: T5 reads -2.99 m, T4/T6 -1.48/-1.54 m (criterion 1.5 m)"]
fn every_rows_estimate_is_unbiased_at_the_feedforward_yaw() {
    let mut study = StudyConfig::from_path(STUDY).unwrap();
    study.turbulence.enabled = true;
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
    let per_seed: Vec<Vec<(f64, f64)>> = std::thread::scope(|s| {
        let handles: Vec<_> = SEEDS
            .iter()
            .map(|&seed| {
                let (study, yaw_deg, expected_m) = (&study, &yaw_deg, &expected_m);
                s.spawn(move || errors(study, yaw_deg, expected_m, seed))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let bias_m: Vec<f64> = (0..yaw_deg.len())
        .map(|k| {
            let (sum, n) = per_seed
                .iter()
                .fold((0.0, 0.0), |(s, n), e| (s + e[k].0, n + e[k].1));
            assert!(
                n > 0.8 * (SEEDS.len() as f64) * (STEPS as f64 - FROM_S),
                "T{}: {n} estimates",
                k + 1
            );
            sum / n
        })
        .collect();
    println!("estimate − truth per turbine (m): {bias_m:+.2?}");
    for (i, e) in per_seed.iter().enumerate() {
        let b: Vec<f64> = e.iter().map(|(s, n)| s / n).collect();
        println!("seed {}: {b:+.2?}", SEEDS[i]);
    }
    for (k, b) in bias_m.iter().enumerate() {
        assert!(
            b.abs() <= 1.5,
            "T{}: mean estimate − truth {b:+.2} m",
            k + 1
        );
    }
}
