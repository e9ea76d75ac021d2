//! Fits per second: 41 LOS points (the default ±1.5 D line at 3 D), N = 2, warm-started from the
//! previous scan as a controller does, and cold (multi-start) for comparison.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lidar_fit::{FitConfig, Fitter, Lidar, NoiseModel, ScanPattern, wind_angle_in_lidar_frame_deg};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const D_M: f64 = 178.3;
const SCANS: usize = 64;

/// 64 scans of two wakes drifting slowly, measured by a lidar yawed 10° with 1 % noise.
fn scans() -> (Vec<Point3<f64>>, Vec<Vec<f64>>, f64) {
    let pattern = ScanPattern::default_for_rotor(D_M).unwrap();
    let lidar = Lidar::new(Point3::new(0.0, 0.0, 119.0), 260.0, &pattern).unwrap();
    let noise = NoiseModel {
        sigma_mps: 0.08,
        ..NoiseModel::NONE
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let scans = (0..SCANS)
        .map(|k| {
            let drift = 10.0 * (k as f64 / SCANS as f64 * std::f64::consts::TAU).sin();
            let field = |p: Point3<f64>| {
                let y = p.y;
                let u = 8.0
                    - 3.0 * (-0.5 * ((y - 20.0 - drift) / 45.0f64).powi(2)).exp()
                    - 1.5 * (-0.5 * ((y + 150.0) / 40.0f64).powi(2)).exp();
                Vector3::new(u, 0.0, 0.0)
            };
            let mut v = vec![0.0; lidar.len()];
            lidar.measure(field, &mut v).unwrap();
            noise
                .apply(lidar.focal_distances_m(), &mut rng, &mut v)
                .unwrap();
            v
        })
        .collect();
    (
        lidar.focus_points_lidar_m().to_vec(),
        scans,
        wind_angle_in_lidar_frame_deg(270.0, 260.0),
    )
}

fn bench(c: &mut Criterion) {
    let (points, scans, angle) = scans();
    let mut warm = Fitter::new(FitConfig::for_rotor(D_M)).unwrap();
    let mut k = 0;
    c.bench_function("fit_los_41pts_n2_warm", |b| {
        b.iter(|| {
            k = (k + 1) % SCANS;
            black_box(warm.fit_los(&points, &scans[k], angle).unwrap());
        })
    });
    let mut cold = Fitter::new(FitConfig {
        warm_start: false,
        ..FitConfig::for_rotor(D_M)
    })
    .unwrap();
    c.bench_function("fit_los_41pts_n2_cold", |b| {
        b.iter(|| {
            k = (k + 1) % SCANS;
            black_box(cold.fit_los(&points, &scans[k], angle).unwrap());
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
