//! Acceptance: with turbulence the wake meanders (truth and lidar estimate), the rotor speed's
//! long-run mean stays within 1 % of the laminar value, runs are reproducible given a seed.

mod common;

use common::*;
use lidar_fit::{FitConfig, Fitter, NoiseModel, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::{LidarConfig, SimConfig, Simulation, TurbulenceConfig};

fn turbulent(seed: u64, noise: NoiseModel) -> Simulation {
    let mut config = SimConfig::new(paper_farm(), &paper_flow()).unwrap();
    config.turbulence = Some(TurbulenceConfig::default());
    config.lidar = Some(LidarConfig {
        noise,
        ..LidarConfig::default()
    });
    Simulation::new(config, seed).unwrap()
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn wake_meanders_and_the_mean_rotor_speed_holds() {
    // Front-row middle turbine (index 1): its lidar sees only its own wake.
    let k = 1;
    let mut sim = turbulent(42, NoiseModel::NONE);
    let d = sim.farm().turbine(k).rotor_diameter_m;
    let mut fitter = Fitter::new(FitConfig::for_rotor(d)).unwrap();
    let (mut truth, mut estimate, mut speed) = (vec![], vec![], vec![]);
    let duration_s = 3600.0;
    for _ in 0..duration_s as usize {
        let m = sim.step(1.0, &[0.0; 9]).unwrap();
        let t = m.turbines[k];
        speed.push(t.rotor_average_velocity_mps);
        // Skip the start-up, while the wake grows to 3 D.
        if m.time_s < 100.0 || !m.lidars[k].fresh {
            continue;
        }
        let lidar = sim.lidar(k).unwrap();
        let angle = wind_angle_in_lidar_frame_deg(270.0, lidar.nacelle_direction_deg());
        let scan = &sim.measurements().lidars[k].vlos_mps;
        if let Ok(fit) = fitter.fit_los(lidar.focus_points_lidar_m(), scan, angle) {
            truth.push(t.wake_centre_m);
            estimate.push(fit.wake_centre_m);
        }
    }
    let laminar_speed = {
        let mut l = laminar(paper_farm(), &paper_flow(), &[0.0; 9]);
        run(&mut l, 10.0, 1.0, &[0.0; 9]);
        l.measurements().turbines[k].rotor_average_velocity_mps
    };
    let mean_speed = speed.iter().sum::<f64>() / speed.len() as f64;
    let (s_truth, s_est) = (std_dev(&truth), std_dev(&estimate));
    let n = truth.len() as f64;
    let (mt, me) = (
        truth.iter().sum::<f64>() / n,
        estimate.iter().sum::<f64>() / n,
    );
    let corr = truth
        .iter()
        .zip(&estimate)
        .map(|(a, b)| (a - mt) * (b - me))
        .sum::<f64>()
        / (n * s_truth * s_est);
    eprintln!(
        "3 D wake centre of T{k}: std truth {s_truth:.1} m, lidar estimate {s_est:.1} m \
         (corr {corr:.3}, rms error {:.1} m, {} fits); mean rotor speed {mean_speed:.4} vs laminar {laminar_speed:.4} m/s",
        (truth
            .iter()
            .zip(&estimate)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n)
            .sqrt(),
        truth.len()
    );
    assert!(
        truth.len() > 3000,
        "the fits must mostly succeed: {}",
        truth.len()
    );
    assert!(s_truth > 2.0 && s_truth < 0.5 * d, "truth std {s_truth} m");
    // The estimate also carries the ambient turbulence the lidar sees across its scan, so it
    // follows the truth only in part; it must do so far beyond chance (1/sqrt(n) ≈ 0.02).
    assert!(
        corr > 10.0 / n.sqrt(),
        "the lidar must see the meander: correlation {corr}"
    );
    assert!((mean_speed / laminar_speed - 1.0).abs() < 0.01);
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    let noise = NoiseModel {
        sigma_mps: 0.1,
        dropout_probability: 0.05,
        cnr: None,
    };
    let series = |seed: u64| {
        let mut sim = turbulent(seed, noise);
        let mut bits = vec![];
        for _ in 0..200 {
            let m = sim.step(1.0, &[10.0; 9]).unwrap();
            bits.extend(m.turbines.iter().map(|t| t.power_w.to_bits()));
            bits.extend(m.turbines.iter().map(|t| t.wake_centre_m.to_bits()));
            bits.extend(
                m.lidars
                    .iter()
                    .flat_map(|l| l.vlos_mps.iter().map(|v| v.to_bits())),
            );
        }
        bits
    };
    let a = series(3);
    assert_eq!(a, series(3));
    let b = series(4);
    assert_eq!(a.len(), b.len());
    let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(
        differ > a.len() / 2,
        "only {differ} of {} values differ",
        a.len()
    );
}

/// Time-mean deficit across the wind 7 D behind a lone DTU 10 MW turbine, hub height,
/// t in [600 s, duration_s): (depth = peak, width = second moment about the centroid).
fn mean_profile_7d(turbulence: Option<TurbulenceConfig>, seed: u64, duration_s: f64) -> (f64, f64) {
    let t = dtu10mw();
    let (d, z) = (t.rotor_diameter_m, t.hub_height_m);
    let farm = floris_core::Farm::new(vec![0.0], vec![0.0], t).unwrap();
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    config.turbulence = turbulence;
    let mut sim = Simulation::new(config, seed).unwrap();
    let ys: Vec<f64> = (-60..=60).map(|i| i as f64 * d / 20.0).collect();
    let mut sum = vec![0.0; ys.len()];
    let mut n = 0;
    while sim.time_s() < duration_s {
        sim.step(1.0, &[0.0]).unwrap();
        if sim.time_s() < 600.0 {
            continue;
        }
        for (s, &y) in sum.iter_mut().zip(&ys) {
            let w = sim.wind_at_mps(7.0 * d, y, z);
            let a = sim.ambient_wind_at_mps(7.0 * d, y, z);
            *s += 1.0 - w[0].hypot(w[1]) / a[0].hypot(a[1]);
        }
        n += 1;
    }
    let p: Vec<f64> = sum.iter().map(|s| s / n as f64).collect();
    let depth = p.iter().copied().fold(0.0, f64::max);
    let m0: f64 = p.iter().sum();
    let c = ys.iter().zip(&p).map(|(y, v)| y * v).sum::<f64>() / m0;
    let m2 = ys
        .iter()
        .zip(&p)
        .map(|(y, v)| (y - c).powi(2) * v)
        .sum::<f64>()
        / m0;
    (depth, m2.sqrt())
}

/// Issue 11: in the meandering frame (the default) the time-mean wake 7 D downstream is the
/// steady model's (depth and width), while the point-meander plant it replaces is wider and
/// shallower. Short run (2 seeds × 1500 s, 900 s averaged): ±8 %, the seed-to-seed scatter of
/// so short a mean being ~2 %; the long run is `examples/meander_time_mean.rs` (±5 % target,
/// docs/validation.md).
#[test]
fn time_mean_wake_is_the_steady_model() {
    let (steady_depth, steady_width) = mean_profile_7d(None, 0, 610.0);
    let mut ratios = vec![];
    for meander in [
        wake_dyn_sim::Meander::WakeScale,
        wake_dyn_sim::Meander::Point,
    ] {
        let config = TurbulenceConfig {
            meander,
            ..TurbulenceConfig::default()
        };
        let (mut depth, mut width) = (0.0, 0.0);
        for seed in [1, 2] {
            let (dd, ww) = mean_profile_7d(Some(config), seed, 1500.0);
            depth += dd / 2.0;
            width += ww / 2.0;
        }
        ratios.push((depth / steady_depth, width / steady_width));
    }
    let (depth, width) = ratios[0];
    assert!((depth - 1.0).abs() < 0.08, "wake_scale depth ratio {depth}");
    assert!((width - 1.0).abs() < 0.08, "wake_scale width ratio {width}");
    let (depth, width) = ratios[1];
    assert!(
        width > 1.1 && depth < 0.92,
        "point: depth {depth}, width {width}"
    );
}
