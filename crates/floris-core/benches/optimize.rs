//! Yaw optimisation on the peer-timing workloads of issue 2: brute force over the 81³ tied-row
//! yaw combinations of the paper's 3×3 farm (every combination solved, each solve restarted
//! from the saved state before its first changed row; and with the back row separated), and
//! Serial-Refine on a 10×10 farm (100 turbines). `scripts/peer_timing.py` runs FLORIS 4.7 on
//! the same inputs. The per-solve cost of reuse is in the first groups: one 9-turbine solve
//! with only the back row's yaw changed, fresh, restarted from the prefix and re-solving only
//! what the back row reaches; one 1024-turbine solve with one turbine's yaw changed, fresh and
//! re-solving only what that yaw reaches (issue 28).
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
    group.bench_function(
        "farm_power_w_reusing_wakes (re-solve what the back row reaches)",
        |b| {
            b.iter(|| {
                ev.farm_power_w_reusing_wakes(black_box(&next_back_row()))
                    .unwrap()
            })
        },
    );
    group.finish();

    // Serial-Refine's step at scale: one turbine's yaw changed in a 32 × 32 farm (1024
    // turbines) at 275°, a fresh solve against re-solving only what that yaw reaches.
    let mut group = c.benchmark_group("one 1024-turbine solve, one turbine's yaw changed");
    group.sample_size(10);
    let mut ev = common::evaluator(&common::grid(32, 32));
    ev.set_conditions(&floris_core::FlowConditions {
        wind_direction_deg: 275.0,
        ..floris_core::FlowConditions::default()
    })
    .unwrap();
    let mut yaw = vec![0.0; 1024];
    let mut step = 0usize;
    let mut next_yaw = move || {
        step += 1;
        // A turbine in the middle of the front half, its yaw through five values.
        yaw[8 * 32 + 16] = (step % 5) as f64 * 10.0 - 20.0;
        yaw.clone()
    };
    group.bench_function("farm_power_w (fresh solve)", |b| {
        b.iter(|| ev.farm_power_w(black_box(&next_yaw())).unwrap())
    });
    group.bench_function("farm_power_w_reusing_wakes", |b| {
        b.iter(|| {
            ev.farm_power_w_reusing_wakes(black_box(&next_yaw()))
                .unwrap()
        })
    });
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
