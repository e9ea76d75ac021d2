//! One update of the offset/gain estimator (`farm_controller::adapt::OffsetGainEstimator`)
//! for 9 turbines (the 3×3: rows 1–2 yawed 25°, row 3 unyawed) and 100 (a 10×10: rows 1–9
//! yawed, row 10 unyawed), every turbine with a lidar, meander 12 m / 30 s, 30 % dropouts; the
//! model is the tests' stand-in deflection (a few sines and cosines per turbine, as cheap as a
//! wake model's deflection at one point is not: the orchestrator's model call is not measured).
//! The observations are drawn beforehand and cycled, so only the update is timed. The
//! `_linear_model` variants take δ = −1.4 m/deg·γ instead, to show the estimator's own cost.

#[path = "../tests/common/synthetic.rs"]
mod synthetic;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use farm_controller::adapt::{Deflection, EstimatorConfig, OffsetGainEstimator, WakeObservation};
use synthetic::{Scenario, SyntheticFarm, model, no_observations};

/// Observation sets drawn in advance (cycled).
const SETS: usize = 1024;

fn observations(scenario: Scenario) -> Vec<Vec<WakeObservation>> {
    let n = scenario.turbines();
    let mut farm = SyntheticFarm::new(scenario, 1);
    (0..SETS)
        .map(|_| {
            let mut obs = no_observations(n);
            farm.observe(1.0, 3.0, 0.8, &mut obs);
            obs
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ten_by_ten = Scenario {
        yaw_deg: (0..100).map(|k| if k < 90 { 25.0 } else { 0.0 }).collect(),
        lidar: vec![true; 100],
        ..Scenario::three_by_three()
    };
    for (name, scenario) in [
        ("estimator_update_9_turbines", Scenario::three_by_three()),
        ("estimator_update_100_turbines", ten_by_ten),
    ] {
        let sets = observations(scenario);
        let mut linear = |_: usize, yaw_deg: f64| Deflection {
            deflection_m: -1.4 * yaw_deg,
            slope_m_per_deg: -1.4,
        };
        for (variant, use_linear) in [("", false), ("_linear_model", true)] {
            let mut estimator = OffsetGainEstimator::new(EstimatorConfig::default(), sets[0].len())
                .expect("default config");
            let mut t = 0.0f64;
            c.bench_function(&format!("{name}{variant}"), |b| {
                b.iter(|| {
                    t += 1.0;
                    let obs = black_box(&sets[t as usize % SETS]);
                    let e = if use_linear {
                        estimator.update(t, obs, &mut linear)
                    } else {
                        estimator.update(t, obs, &mut model)
                    }
                    .expect("valid observations");
                    black_box(e.offset_deg)
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
