//! Acceptance: with turbulence the wake meanders (truth and lidar estimate), the rotor speed's
//! long-run mean stays within 1 % of the laminar value, runs are reproducible given a seed.

mod common;

use common::*;
use lidar_fit::{FitConfig, Fitter, NoiseModel, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::diagnostics::{ChainMeander, ProfileProbe};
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

/// A lone DTU 10 MW turbine in the paper's inflow.
fn lone(turbulence: Option<TurbulenceConfig>, seed: u64) -> Simulation {
    let farm = floris_core::Farm::new(vec![0.0], vec![0.0], dtu10mw()).unwrap();
    let mut config = SimConfig::new(farm, &paper_flow()).unwrap();
    config.turbulence = turbulence;
    Simulation::new(config, seed).unwrap()
}

/// Time-mean deficit across the wind 7 D behind a lone turbine, hub height, t in
/// [600 s, duration_s): (depth, width), `wake_dyn_sim::diagnostics` as the long-run example.
fn mean_profile_7d(turbulence: Option<TurbulenceConfig>, seed: u64, duration_s: f64) -> (f64, f64) {
    let mut sim = lone(turbulence, seed);
    let d = sim.farm().turbine(0).rotor_diameter_m;
    let mut probe = ProfileProbe::behind(&sim, 0, 7.0 * d, 3.0 * d, 121);
    while sim.time_s() < duration_s {
        sim.step(1.0, &[0.0]).unwrap();
        if sim.time_s() >= 600.0 {
            probe.record(&sim);
        }
    }
    probe.depth_width()
}

/// Issue 11: the chain's realised meander (the std of its centreline's lateral position at
/// 3, 5 and 7 D) is the σ_m(x) the meandering frame subtracts. Each seed's chain samples one
/// line of a frozen periodic field (period 5120 m / 8 m/s = 640 s here), so one seed's
/// realised σ scatters by ≈ 15 % about the field's σ_m; 16 seeds × one period (after the
/// 600 s spin-up): the root-mean-square over seeds within 12 % (≈ 3 standard errors).
#[test]
fn realised_chain_meander_is_the_derived_sigma_m() {
    let config = TurbulenceConfig::default();
    let d = dtu10mw().rotor_diameter_m;
    let xs = [3.0 * d, 5.0 * d, 7.0 * d];
    let (mut realised2, mut derived2) = ([0.0; 3], [0.0; 3]);
    let seeds = 16;
    for seed in 0..seeds {
        let mut sim = lone(Some(config), seed);
        let mut chain = ChainMeander::new(&sim, 0, &xs);
        while sim.time_s() < 1240.0 {
            sim.step(1.0, &[0.0]).unwrap();
            if sim.time_s() >= 600.0 {
                chain.record(&sim);
            }
        }
        let p = sim.meander_profile().expect("wake_scale derives sigma_m");
        for (i, s) in chain.std_m().iter().enumerate() {
            assert!(chain.samples()[i] > 600, "chain reaches {} m", xs[i]);
            realised2[i] += s * s / seeds as f64;
            derived2[i] += p.sigma_m(xs[i]).powi(2) / seeds as f64;
        }
    }
    for i in 0..3 {
        let ratio = (realised2[i] / derived2[i]).sqrt();
        eprintln!(
            "{} D: realised {:.1} m, derived {:.1} m, ratio {ratio:.3}",
            [3, 5, 7][i],
            realised2[i].sqrt(),
            derived2[i].sqrt()
        );
        assert!(
            (ratio - 1.0).abs() < 0.12,
            "{} D: ratio {ratio}",
            [3, 5, 7][i]
        );
    }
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

/// Issue 11: the chain's mean wake is exactly its instantaneous wake spread by the meander
/// the chain realises — width² = σ_y² − σ_m² + realised² at 7 D, per seed, so the line a
/// seed's chain happens to sample cancels out. Before the wakes' yaw was taken against the
/// turbulence-free flow, each OP was also deflected by the point turbulence's yaw swing
/// (std ≈ 2°) and the width came out 4.3–6.5 % above this (seeds 0–5 × 3600 s); after,
/// 0.2–0.4 %. Two seeds × one field period (640 s) after the spin-up: within 1.5 %.
#[test]
fn mean_wake_width_is_the_instantaneous_wake_spread_by_the_realised_meander() {
    let (_, steady_width) = mean_profile_7d(None, 0, 610.0);
    let d = dtu10mw().rotor_diameter_m;
    for seed in [0, 1] {
        let mut sim = lone(Some(TurbulenceConfig::default()), seed);
        let mut probe = ProfileProbe::behind(&sim, 0, 7.0 * d, 3.0 * d, 121);
        let mut chain = ChainMeander::new(&sim, 0, &[7.0 * d]);
        while sim.time_s() < 1240.0 {
            sim.step(1.0, &[0.0]).unwrap();
            if sim.time_s() >= 600.0 {
                probe.record(&sim);
                chain.record(&sim);
            }
        }
        let sigma_m = sim.meander_profile().unwrap().sigma_m(7.0 * d);
        let realised = chain.std_m()[0];
        let predicted = (steady_width.powi(2) - sigma_m.powi(2) + realised.powi(2)).sqrt();
        let (_, width) = probe.depth_width();
        eprintln!(
            "seed {seed}: width {width:.2} m, predicted {predicted:.2} m (sigma_m {sigma_m:.1}, realised {realised:.1})"
        );
        assert!(
            (width / predicted - 1.0).abs() < 0.015,
            "seed {seed}: width {width} vs {predicted}"
        );
    }
}
