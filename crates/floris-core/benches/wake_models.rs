//! The wake models beyond classic Gauss/GCH (incl. `cc` and `turbopark` on their own solvers)
//! on issue 12's speed workload: 100 turbines
//! (10×10 DTU 10 MW, 7 D × 5 D) × 72 wind directions, zero yaw, rayon over directions — one
//! benchmark per configuration as FLORIS's example files set them up
//! (`scripts/peer_timing.py --eval --model <name>` times FLORIS 4.7 on the same work).
//!
//! `cargo bench -p floris-core --bench wake_models -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use floris_core::{FarmModel, evaluate_many};
use std::hint::black_box;

mod common;
use common::{grid, wake_model_configurations, wind_rose};

fn benches(c: &mut Criterion) {
    let rose = wind_rose();
    let farm = grid(10, 10);
    let yaw = vec![0.0; farm.len()];
    let mut group = c.benchmark_group("wake models: 100 turbines x 72 directions (rayon)");
    group.sample_size(10);
    for (name, model) in wake_model_configurations() {
        let model: FarmModel = model;
        group.bench_function(name, |b| {
            b.iter(|| evaluate_many(&farm, &model, black_box(&rose), &yaw).unwrap())
        });
    }
    group.finish();
}

criterion_group!(wake_models, benches);
criterion_main!(wake_models);
