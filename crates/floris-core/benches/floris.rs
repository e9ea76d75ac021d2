//! Hot paths of the steady wake model, on the peer-timing workloads of issue 2
//! (3×3 rotor points): 9 turbines × 1 condition, 100 turbines × 72 wind directions, 400
//! turbines × 72 directions — per model: classic Gauss and GCH (every GCH term on).
//!
//! `cargo bench -p floris-core --bench floris -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use floris_core::{FarmEvaluator, FarmModel, FarmResult, FlowConditions, evaluate_many};
use std::hint::black_box;

mod common;
use common::{grid, wind_rose};

fn benches(c: &mut Criterion) {
    for (name, model) in [("classic", FarmModel::default()), ("gch", FarmModel::gch())] {
        let farm9 = grid(3, 3);
        let yaw9: Vec<f64> = (0..9).map(|k| [26.6, 24.0, 0.0][k / 3]).collect();
        let mut ev = FarmEvaluator::new(&farm9, &model).unwrap();
        ev.set_conditions(&FlowConditions::default()).unwrap();
        let mut out = FarmResult::default();
        c.bench_function(
            &format!("{name}: 9 turbines, 1 condition: evaluate (set-points only)"),
            |b| b.iter(|| ev.evaluate(black_box(&yaw9), &mut out).unwrap()),
        );
        c.bench_function(
            &format!("{name}: 9 turbines, 1 condition: set_conditions + evaluate"),
            |b| {
                b.iter(|| {
                    ev.set_conditions(black_box(&FlowConditions::default()))
                        .unwrap();
                    ev.evaluate(black_box(&yaw9), &mut out).unwrap()
                })
            },
        );

        let rose = wind_rose();
        let mut group = c.benchmark_group(format!("{name}: wind rose (72 directions, rayon)"));
        group.sample_size(10);
        for (rows, cols) in [(10, 10), (20, 20)] {
            let farm = grid(rows, cols);
            let yaw = vec![0.0; farm.len()];
            group.bench_function(format!("{} turbines x 72 directions", farm.len()), |b| {
                b.iter(|| evaluate_many(&farm, &model, black_box(&rose), &yaw).unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(floris, benches);
criterion_main!(floris);
