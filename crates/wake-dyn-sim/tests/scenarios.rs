//! The plant side of the controllers issue's scenarios (issue 24 items 5 and 7): a plant whose
//! wakes expand faster or slower than the model's, vanes that read the direction biased, the
//! inflow direction drifting in from the inflow boundary, and lidars that lose whole scans.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmModel, FarmResult};
use wake_dyn_sim::inflow::flow_unit;
use wake_dyn_sim::{DirectionDrift, InflowEvent, LidarConfig, SimConfig, Simulation};

const PAPER_YAW: [f64; 9] = [30.0, 30.0, 30.0, 25.0, 25.0, 25.0, 0.0, 0.0, 0.0];

/// A laminar paper 3×3 starting at `yaw_deg`.
fn paper_laminar_config(yaw_deg: &[f64]) -> SimConfig {
    let mut c = SimConfig::new(paper_farm(), &paper_flow()).unwrap();
    c.initial_yaw_deg = Some(yaw_deg.to_vec());
    c
}

/// floris-core's steady solve of the paper 3×3 at `PAPER_YAW` with `model`: turbine powers (W)
/// and model wake centres 3 D downstream (m).
fn steady(model: &FarmModel) -> (Vec<f64>, Vec<f64>) {
    let farm = paper_farm();
    let d = farm.turbine(0).rotor_diameter_m;
    let mut ev = FarmEvaluator::new(&farm, model).unwrap();
    ev.set_conditions(&paper_flow()).unwrap();
    let mut r = FarmResult::default();
    ev.evaluate(&PAPER_YAW, &mut r).unwrap();
    let centres = (0..9)
        .map(|k| ev.wake_centre_from_model_m(k, 3.0 * d).unwrap())
        .collect();
    (r.turbines.iter().map(|t| t.power_w).collect(), centres)
}

/// The plant's two scales mean what floris-core's model options of the same purpose mean
/// (one definition for plant, feedforward model and oracle): the settled laminar plant with
/// `expansion_scale` s (the Gauss velocity deficit's and deflection's `ka`, `kb` × s) is
/// floris-core's steady solve with `FarmModel::expansion_scale` s, and with
/// `deflection_scale` g (every δ × g) the solve with `FarmModel::deflection_gain` g — the same
/// equations, so only rounding is left in the powers (< 1e-12) and the wake centres at 3 D
/// (< 1e-9 m) — while each scale moves the powers by more than 1 % against the unscaled model
/// (so the check could fail).
#[test]
fn expansion_and_deflection_scales_are_floris_cores_model_options() {
    let (unscaled, _) = steady(&FarmModel::default());
    for (expansion, deflection) in [(0.8, 1.0), (1.2, 1.0), (1.0, 0.7), (1.0, 1.3)] {
        let model = FarmModel {
            expansion_scale: expansion,
            deflection_gain: deflection,
            ..FarmModel::default()
        };
        let (powers, centres) = steady(&model);
        let mut c = paper_laminar_config(&PAPER_YAW);
        c.expansion_scale = expansion;
        c.deflection_scale = deflection;
        let mut sim = Simulation::new(c, 1).unwrap();
        run(&mut sim, 600.0, 1.0, &PAPER_YAW);
        let (mut moved, mut worst_power, mut worst_centre) = (0.0f64, 0.0f64, 0.0f64);
        for (k, t) in sim.measurements().turbines.iter().enumerate() {
            let e = (t.power_w / powers[k] - 1.0).abs();
            let label = format!("expansion x{expansion}, deflection x{deflection}, turbine {k}");
            assert!(e < 1e-12, "{label}: power error {e:e}");
            assert!(
                (t.wake_centre_m - centres[k]).abs() < 1e-9,
                "{label}: wake centre {} m vs {} m",
                t.wake_centre_m,
                centres[k]
            );
            moved = moved.max((powers[k] / unscaled[k] - 1.0).abs());
            worst_power = worst_power.max(e);
            worst_centre = worst_centre.max((t.wake_centre_m - centres[k]).abs());
        }
        eprintln!(
            "expansion x{expansion}, deflection x{deflection}: worst power error \
             {worst_power:.1e}, wake centre {worst_centre:.1e} m; powers moved up to {:.1} % \
             against x1",
            100.0 * moved
        );
        assert!(moved > 0.01, "the scales moved the powers by only {moved}");
    }
}

/// `vane_bias_deg`: what the vanes read (the local wind direction and the relative wind, the
/// yaw misalignment) is offset by the bias, every other value is the unbiased plant's bit for
/// bit, and the steered lidar line is aimed across the direction the vane gives: its middle
/// focus point 3 D from the hub along the measured direction.
#[test]
fn vane_bias_offsets_what_the_vane_reads_and_the_lidar_aim() {
    let d = paper_farm().turbine(0).rotor_diameter_m;
    let config = |bias: f64| {
        let mut c = paper_laminar_config(&PAPER_YAW);
        c.events = vec![InflowEvent::cross_wind(100.0, 1.0)];
        c.lidar = Some(LidarConfig::default());
        c.vane_bias_deg = bias;
        c
    };
    for bias in [6.0, -3.0] {
        let mut true_sim = Simulation::new(config(0.0), 2).unwrap();
        let mut biased = Simulation::new(config(bias), 2).unwrap();
        for _ in 0..300 {
            let a = true_sim.step(1.0, &PAPER_YAW).unwrap().clone();
            let b = biased.step(1.0, &PAPER_YAW).unwrap();
            for (k, (ta, tb)) in a.turbines.iter().zip(&b.turbines).enumerate() {
                let local = (ta.local_wind_direction_deg + bias).rem_euclid(360.0);
                assert_eq!(tb.local_wind_direction_deg, local, "turbine {k}");
                assert!((tb.yaw_deg - (ta.yaw_deg + bias)).abs() < 1e-12);
                for (x, y) in [
                    (ta.power_w, tb.power_w),
                    (ta.rotor_average_velocity_mps, tb.rotor_average_velocity_mps),
                    (ta.nacelle_direction_deg, tb.nacelle_direction_deg),
                    (ta.inflow_direction_deg, tb.inflow_direction_deg),
                    (ta.turbulence_intensity, tb.turbulence_intensity),
                ] {
                    assert_eq!(x.to_bits(), y.to_bits(), "turbine {k}");
                }
                assert!(ta.wake_centre_m.to_bits() == tb.wake_centre_m.to_bits());
            }
        }
        for (sim, measured_deg) in [(&true_sim, 270.0), (&biased, 270.0 + bias)] {
            let u = flow_unit(f64::to_radians(measured_deg));
            for k in 0..9 {
                let farm = sim.farm();
                let hub = [farm.layout_x_m()[k], farm.layout_y_m()[k]];
                let points = sim.lidar(k).unwrap().focus_points_ground_m();
                let middle = points[points.len() / 2];
                let expected = [hub[0] + 3.0 * d * u[0], hub[1] + 3.0 * d * u[1]];
                assert!(
                    (middle.x - expected[0]).hypot(middle.y - expected[1]) < 1e-6,
                    "bias {bias}, lidar {k}: middle focus point ({}, {}) vs {expected:?}",
                    middle.x,
                    middle.y
                );
            }
        }
    }
}

/// `direction_drift`, a ramp (10° over 600 s from t = 200 s at the west boundary): it reaches
/// each turbine one advection time x/U after the boundary, in the true inflow direction and in
/// what the vane reads (laminar: the rotor's local flow is the inflow turned), so the back row
/// still sees 270° while the front row has turned.
#[test]
fn a_direction_ramp_arrives_downstream_with_the_advection_delay() {
    let mut c = paper_laminar_config(&[0.0; 9]);
    let ramp = |t: f64| 10.0 * ((t - 200.0) / 600.0).clamp(0.0, 1.0);
    c.direction_drift = Some(DirectionDrift::Ramp {
        start_time_s: 200.0,
        ramp_deg: 10.0,
        ramp_s: 600.0,
    });
    let mut sim = Simulation::new(c, 1).unwrap();
    let x_boundary = sim.domain().x_min_m;
    let x: Vec<f64> = sim.farm().layout_x_m().to_vec();
    let mut front_turned_back_not = false;
    for _ in 0..1400 {
        let m = sim.step(1.0, &[0.0; 9]).unwrap();
        for (k, t) in m.turbines.iter().enumerate() {
            let expected = 270.0 + ramp(m.time_s - (x[k] - x_boundary) / 8.0);
            assert!(
                (t.inflow_direction_deg - expected).abs() < 1e-9,
                "t {} s, turbine {k}: inflow {} deg vs {expected}",
                m.time_s,
                t.inflow_direction_deg
            );
            assert!((t.local_wind_direction_deg - expected).abs() < 1e-9);
        }
        let (front, back) = (&m.turbines[0], &m.turbines[6]);
        front_turned_back_not |=
            front.inflow_direction_deg > 272.0 && (back.inflow_direction_deg - 270.0).abs() < 1e-12;
    }
    assert!(front_turned_back_not);
    assert!((sim.measurements().turbines[8].inflow_direction_deg - 280.0).abs() < 1e-9);
}

/// Whole scans lost (`LidarConfig::scan_dropout_probability`): a lost scan is fresh and all
/// NaN, a kept one the same bits as with no scan lost, the plant unchanged; the share lost
/// over 9 lidars × 800 scans lies within three binomial standard errors of the probability;
/// and a larger probability loses every scan a smaller one did, and more (one draw per scan).
#[test]
fn lost_scans_are_seeded_per_scan_and_leave_the_rest_alone() {
    let run_with = |p: f64| {
        let mut c = paper_laminar_config(&PAPER_YAW);
        c.events = vec![InflowEvent::cross_wind(300.0, 1.0)];
        let mut l = LidarConfig::default();
        l.noise.sigma_mps = 0.1;
        l.noise.dropout_probability = 0.05;
        l.scan_dropout_probability = p;
        c.lidar = Some(l);
        let mut sim = Simulation::new(c, 9).unwrap();
        (0..800)
            .map(|_| sim.step(1.0, &PAPER_YAW).unwrap().clone())
            .collect::<Vec<_>>()
    };
    let (none, some, more) = (run_with(0.0), run_with(0.3), run_with(0.5));
    let mut lost = [0usize; 2];
    let mut scans = 0usize;
    for ((a, b), c) in none.iter().zip(&some).zip(&more) {
        assert_eq!(format!("{:?}", a.turbines), format!("{:?}", b.turbines));
        for k in 0..9 {
            let (la, lb, lc) = (&a.lidars[k], &b.lidars[k], &c.lidars[k]);
            assert!(la.fresh && lb.fresh && lc.fresh);
            scans += 1;
            let all_nan = |v: &[f64]| v.iter().all(|x| x.is_nan());
            for (i, l) in [lb, lc].into_iter().enumerate() {
                if all_nan(&l.vlos_mps) && !all_nan(&la.vlos_mps) {
                    lost[i] += 1;
                } else {
                    assert_eq!(format!("{:?}", l.vlos_mps), format!("{:?}", la.vlos_mps));
                }
            }
            if all_nan(&lb.vlos_mps) {
                assert!(all_nan(&lc.vlos_mps), "lost at 0.3 but kept at 0.5");
            }
        }
    }
    for (i, p) in [0.3, 0.5].into_iter().enumerate() {
        let share = lost[i] as f64 / scans as f64;
        let se = (p * (1.0 - p) / scans as f64).sqrt();
        assert!(
            (share - p).abs() < 3.0 * se,
            "p {p}: {share} of {scans} scans lost"
        );
    }
    assert!(lost[1] > lost[0]);
}
