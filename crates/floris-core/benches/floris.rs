//! Hot paths of the steady wake model, on the peer-timing workloads of issue 2
//! (3×3 rotor points): 9 turbines × 1 condition, 100 turbines × 72 wind directions, 400
//! turbines × 72 directions — per model: classic Gauss and GCH (every GCH term on); and GCH's
//! own hot path, one source's vortices summed over 99 rotors downstream (3×3 points each).
//!
//! `cargo bench -p floris-core --bench floris -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use floris_core::wake::gch::{self, GridRotors, VortexSource, Vortices};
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

/// `Vortices::add_grid_sums` for a DTU 10 MW source, unyawed (the wake-rotation pair) and
/// yawed 20° (three pairs), on 99 rotors of a 10×10 grid seen at an angle (5 of them within
/// a core's reach, the rest far).
fn gch_vortex_sums(c: &mut Criterion) {
    let (d, hub) = (178.3, 119.0);
    let source = VortexSource {
        rotor_diameter_m: d,
        hub_height_m: hub,
        thrust_coefficient: 0.75,
        axial_induction: 0.25,
        tsr: 8.0,
        rotor_average_velocity_mps: 8.0,
        u_inf_mps: 8.0,
        shear_speed_ratios: gch::shear_speed_ratios(d, hub, 0.12),
    };
    let lambda = Vortices::mixing_lambda_m(d);
    let (mut x, mut y, mut z, mut decay) = (vec![], vec![], vec![], vec![]);
    for t in 0..99 {
        let (ix, iy) = ((t / 10) as f64, (t % 10) as f64);
        x.push(200.0 + ix * 900.0 + iy * 80.0);
        let hub_y = -4000.0 + iy * 890.0 + ix * 37.0;
        for column in 0..3 {
            for row in 0..3 {
                let offset = |i: usize| (i as f64 - 1.0) * 0.25 * d;
                y.push(hub_y + offset(column));
                z.push(hub + offset(row));
                decay.push(gch::decay_coefficient(
                    hub + offset(row),
                    0.12 * 8.0 / hub,
                    lambda,
                    8.0,
                ));
            }
        }
    }
    let rotors = GridRotors {
        x_m: &x,
        point_y_m: &y,
        point_z_m: &z,
        decay: &decay,
    };
    let (mut v, mut w) = (vec![0.0; 99], vec![0.0; 99]);
    for yaw_deg in [0.0, 20.0] {
        let vortices = Vortices::new(&source, f64::to_radians(yaw_deg));
        c.bench_function(
            &format!("gch: one source's vortices on 99 rotors (yaw {yaw_deg} deg)"),
            |b| {
                b.iter(|| {
                    black_box(&vortices).add_grid_sums(
                        3,
                        (0.0, 0.0),
                        black_box(&rotors),
                        &mut v,
                        &mut w,
                    )
                })
            },
        );
    }
}

criterion_group!(floris, benches, gch_vortex_sums);
criterion_main!(floris);
