//! The forgetting time's trade-off, measured on the synthetic 3×3 (rows 1–2 yawed 25°, row 3
//! unyawed, every turbine with a lidar, meander 12 m over 30 s, 30 % dropouts; the stand-in
//! wake of `tests/common/synthetic.rs`): for each forgetting time T, the estimate's scatter
//! for constant parameters, its reported standard deviation, the lag after a step, and how
//! often the pair is identified. docs/farm-controller.md quotes the table.
//!
//! Run: `cargo run -p farm-controller --release --example adapt_forgetting`

#[path = "../tests/common/synthetic.rs"]
mod synthetic;

use farm_controller::adapt::{EstimatorConfig, Identifiability, OffsetGainEstimator};
use synthetic::{Scenario, SyntheticFarm, run};

const SEEDS: u64 = 16;
/// The plant before the step, and the step's size in offset and in gain.
const OFFSET_DEG: f64 = 2.0;
const GAIN: f64 = 1.0;
const OFFSET_STEP_DEG: f64 = 4.0;
const GAIN_STEP: f64 = -0.3;

/// Mean over seeds of the estimate's trajectory after a step at `t_step` in offset (or gain).
struct Trajectory {
    offset_deg: Vec<f64>,
    gain: Vec<f64>,
}

/// The first time (s after the step) the mean trajectory covers `fraction` of the step.
fn crossing_s(trajectory: &[f64], before: f64, step: f64, fraction: f64) -> f64 {
    trajectory
        .iter()
        .position(|&v| (v - before) / step >= fraction)
        .map_or(f64::NAN, |i| i as f64)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "T (s) | scatter b (deg) | scatter k | reported std b | reported std k | t63 b (s) | t90 b (s) | t63 k (s) | identified (%) | box, worst meander: max std k | identified (%)"
    );
    println!("---|---|---|---|---|---|---|---|---|---|---");
    for forgetting_time_s in [60.0, 120.0, 300.0, 600.0, 900.0, 1200.0, 1800.0] {
        let config = EstimatorConfig {
            forgetting_time_s,
            ..Default::default()
        };
        let t_step = 6.0 * forgetting_time_s;
        let after = 5.0 * forgetting_time_s;
        let samples = after as usize;
        // Scatter and identification over [3T, 6T) of constant parameters, sampled every T/4
        // (the errors of one run are correlated over about T).
        let (mut sq_b, mut sq_k, mut std_b, mut std_k, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut identified, mut steps) = (0usize, 0usize);
        let mut mean = |step_offset: bool| -> Result<Trajectory, Box<dyn std::error::Error>> {
            let mut sum = Trajectory {
                offset_deg: vec![0.0; samples],
                gain: vec![0.0; samples],
            };
            for seed in 0..SEEDS {
                let mut estimator = OffsetGainEstimator::new(config, 9)?;
                let mut farm = SyntheticFarm::new(Scenario::three_by_three(), seed + 1000);
                let plant = |t: f64| match (t >= t_step, step_offset) {
                    (false, _) => (OFFSET_DEG, GAIN),
                    (true, true) => (OFFSET_DEG + OFFSET_STEP_DEG, GAIN),
                    (true, false) => (OFFSET_DEG, GAIN + GAIN_STEP),
                };
                let sample_every = (forgetting_time_s / 4.0) as usize;
                run(
                    &mut estimator,
                    &mut farm,
                    0.0,
                    t_step + after,
                    plant,
                    |t, e| {
                        if t >= t_step {
                            let i = (t - t_step) as usize;
                            sum.offset_deg[i] += e.offset_deg / SEEDS as f64;
                            sum.gain[i] += e.deflection_gain / SEEDS as f64;
                        } else if t >= 3.0 * forgetting_time_s && step_offset {
                            steps += 1;
                            identified +=
                                usize::from(e.identifiability == Identifiability::Identified);
                            if (t as usize).is_multiple_of(sample_every) {
                                sq_b += (e.offset_deg - OFFSET_DEG).powi(2);
                                sq_k += (e.deflection_gain - GAIN).powi(2);
                                std_b += e.offset_std_deg;
                                std_k += e.gain_std;
                                n += 1.0;
                            }
                        }
                    },
                )?;
            }
            Ok(sum)
        };
        let offset_step = mean(true)?;
        let gain_step = mean(false)?;
        // The study's worst meander (15 m over 60 s), the estimator told so, over the box of
        // plants the tests draw from (b ±8°, k 0.5–1.5): the largest reported gain std over
        // [3T, 6T) and how often the pair is identified there.
        let worst = Scenario {
            meander_std_m: 15.0,
            meander_time_s: 60.0,
            ..Scenario::three_by_three()
        };
        let worst_config = EstimatorConfig {
            meander_std_m: 15.0,
            meander_time_s: 60.0,
            ..config
        };
        let (mut worst_std_k, mut worst_identified, mut worst_steps) = (0.0f64, 0usize, 0usize);
        for offset_deg in [-8.0, -4.0, 0.0, 4.0, 8.0] {
            for gain in [0.5, 1.0, 1.5] {
                let mut estimator = OffsetGainEstimator::new(worst_config, 9)?;
                let mut farm = SyntheticFarm::new(worst.clone(), 7);
                run(
                    &mut estimator,
                    &mut farm,
                    0.0,
                    6.0 * forgetting_time_s,
                    |_| (offset_deg, gain),
                    |t, e| {
                        if t >= 3.0 * forgetting_time_s {
                            worst_std_k = worst_std_k.max(e.gain_std);
                            worst_steps += 1;
                            worst_identified +=
                                usize::from(e.identifiability == Identifiability::Identified);
                        }
                    },
                )?;
                let e = estimator.estimate();
                if e.identifiability != Identifiability::Identified {
                    eprintln!(
                        "T {forgetting_time_s} s, b {offset_deg}°, k {gain}: {:?}, std k {:.3}",
                        e.identifiability, e.gain_std
                    );
                }
            }
        }
        println!(
            "{forgetting_time_s:.0} | {:.3} | {:.4} | {:.3} | {:.4} | {:.0} | {:.0} | {:.0} | {:.1} | {:.4} | {:.1}",
            (sq_b / n).sqrt(),
            (sq_k / n).sqrt(),
            std_b / n,
            std_k / n,
            crossing_s(&offset_step.offset_deg, OFFSET_DEG, OFFSET_STEP_DEG, 0.632),
            crossing_s(&offset_step.offset_deg, OFFSET_DEG, OFFSET_STEP_DEG, 0.9),
            crossing_s(&gain_step.gain, GAIN, GAIN_STEP, 0.632),
            100.0 * identified as f64 / steps as f64,
            worst_std_k,
            100.0 * worst_identified as f64 / worst_steps as f64,
        );
    }
    Ok(())
}
