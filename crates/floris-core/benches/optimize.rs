//! Yaw optimisation on the peer-timing workloads of issue 2: brute force over the 81³ tied-row
//! yaw combinations of the paper's 3×3 farm (every combination solved, each solve restarted
//! from the saved state before its first changed row; and with the back row separated), and
//! Serial-Refine on a 10×10 farm (100 turbines). `scripts/peer_timing.py` runs FLORIS 4.7 on
//! the same inputs. The per-solve cost of prefix reuse is in the first group: one 9-turbine
//! solve with only the back row's yaw changed, fresh and restarted.
//!
//! `cargo bench -p floris-core --bench optimize -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use floris_core::FarmEvaluator;
use floris_core::optimize::{BruteForce, SerialRefine, YawBounds, brute_force, serial_refine};
use std::hint::black_box;

mod common;

/// A `rows × columns` grid of DTU 10 MW turbines, 7 D downwind × 5 D across, 8 m/s from 270°.
fn grid(rows: usize, columns: usize) -> FarmEvaluator {
    common::evaluator(&common::grid(rows, columns))
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("one 9-turbine solve, back row yaw changed");
    let mut ev = grid(3, 3);
    let mut yaw = [26.0, 26.0, 26.0, 24.0, 24.0, 24.0, 0.0, 0.0, 0.0];
    let mut step = 0usize;
    let mut next_back_row = move || {
        step = (step + 1) % 81;
        for v in &mut yaw[6..] {
            *v = step as f64 - 40.0;
        }
        yaw
    };
    group.bench_function("farm_power_w (fresh solve)", |b| {
        b.iter(|| ev.farm_power_w(black_box(&next_back_row())).unwrap())
    });
    group.bench_function(
        "farm_power_w_reusing_prefix (restart at the back row)",
        |b| {
            b.iter(|| {
                ev.farm_power_w_reusing_prefix(black_box(&next_back_row()))
                    .unwrap()
            })
        },
    );
    group.finish();

    let mut group = c.benchmark_group("yaw optimisation");
    group.sample_size(10);

    let mut ev = grid(3, 3);
    let brute = common::paper_brute_force();
    group.bench_function(
        "brute force, 3x3 tied rows, 81^2 solves + back row separated",
        |b| b.iter(|| brute_force(&mut ev, black_box(&brute)).unwrap()),
    );
    let full = BruteForce {
        separate_terminal_groups: false,
        ..brute.clone()
    };
    group.bench_function(
        "brute force, 3x3 tied rows, full 81^3 enumeration with prefix reuse",
        |b| b.iter(|| brute_force(&mut ev, black_box(&full)).unwrap()),
    );

    let mut ev = grid(10, 10);
    let sr = SerialRefine {
        bounds_deg: YawBounds::Uniform([-25.0, 25.0]),
        ny_passes: vec![5, 4],
        ..SerialRefine::default()
    };
    group.bench_function("serial-refine, 10x10 (100 turbines), Ny [5, 4]", |b| {
        b.iter(|| serial_refine(&mut ev, black_box(&sr)).unwrap())
    });
    group.finish();
}

criterion_group!(optimize, benches);
criterion_main!(optimize);
