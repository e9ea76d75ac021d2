//! The simulation's own tests: the lidars' idle switch and the wake-skipping rules, on the
//! turbulent paper case.

use super::*;
use crate::config::LidarConfig;
use crate::inflow::InflowEvent;
use crate::turbulence::TurbulenceConfig;
use floris_core::FlowConditions;
use floris_core::wake::velocity::VelocityDeficit;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

fn paper_turbulent(seed: u64, meander: crate::turbulence::Meander) -> Simulation {
    paper_turbulent_with(seed, meander, false)
}

fn paper_turbulent_with(
    seed: u64,
    meander: crate::turbulence::Meander,
    lidars: bool,
) -> Simulation {
    let mut c = paper_laminar_config();
    c.turbulence = Some(TurbulenceConfig {
        meander,
        ..TurbulenceConfig::default()
    });
    c.events = vec![InflowEvent::cross_wind(300.0, 1.0)];
    if lidars {
        c.lidar = Some(LidarConfig::default());
    }
    Simulation::new(c, seed).unwrap()
}

/// The paper's 3×3 of DTU 10 MW turbines (7 D × 5 D) in 8 m/s from 270°, TI 6 %, shear 0.12;
/// laminar, no events, no lidars.
fn paper_laminar_config() -> SimConfig {
    let t = floris_core::Turbine::from_floris_yaml_file(format!(
        "{SHARED}/refs/floris/dtu10mw_floris.yaml"
    ))
    .unwrap();
    let farm = Farm::grid(3, 3, 7.0, 5.0, t).unwrap();
    let flow = FlowConditions {
        wind_speed_mps: 8.0,
        wind_direction_deg: 270.0,
        turbulence_intensity: 0.06,
        wind_shear: 0.12,
        ..FlowConditions::default()
    };
    SimConfig::new(farm, &flow).unwrap()
}

/// A lidar switched off stops scanning (its scans are never fresh), and nothing else
/// changes: the plant and the other lidars' scans are the same bits as with all on.
#[test]
fn an_idle_lidar_changes_nothing_else() {
    use crate::turbulence::Meander;
    let mut all = paper_turbulent_with(3, Meander::WakeScale, true);
    let mut some = all.clone();
    for k in [0, 4, 8] {
        some.set_lidar_scanning(k, false).unwrap();
    }
    let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
    for _ in 0..400 {
        all.step(1.0, &yaw).unwrap();
        some.step(1.0, &yaw).unwrap();
        let (a, b) = (all.measurements(), some.measurements());
        // Debug text: NaN (an unset wake centre) equals itself there, and every other
        // value prints in its shortest round-trip form, so equal text is equal bits.
        assert_eq!(format!("{:?}", a.turbines), format!("{:?}", b.turbines));
        for k in 0..9 {
            if [0, 4, 8].contains(&k) {
                assert!(!b.lidars[k].fresh);
            } else {
                let (x, y) = (&a.lidars[k], &b.lidars[k]);
                assert_eq!(
                    format!("{x:?}"),
                    format!("{y:?}"),
                    "lidar {k} at {} s",
                    a.time_s
                );
            }
        }
    }
    assert!(all.measurements().lidars[4].fresh);
    assert!(matches!(
        some.set_lidar_scanning(9, true),
        Err(SimError::OutOfRange { .. })
    ));
}

/// Issue 11 item 6: skipping the wakes that cannot reach a point (`WindField::prune`)
/// changes no result beyond rounding. A turbulent paper case with a cross-wind, yawed
/// rows, a yaw step and lidars, both meander models, stepped with and without the skip:
/// every power, rotor speed, TI, wake centre and line-of-sight speed agrees to 1e-13
/// (relative), and most are bit-identical (the skip leaves out deficits below 1e-17 of
/// the speed; see `LN_INV_NEGLIGIBLE`).
#[test]
fn skipping_unreachable_wakes_changes_nothing() {
    for meander in [
        crate::turbulence::Meander::WakeScale,
        crate::turbulence::Meander::Point,
    ] {
        let mut pruned = paper_turbulent_with(11, meander, true);
        let mut full = pruned.clone();
        full.field.prune = false;
        let (mut values, mut identical, mut skipped) = (0usize, 0usize, 0usize);
        for step in 0..700 {
            let yaw = if step < 350 {
                [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0]
            } else {
                [-10.0, 30.0, 0.0, 15.0, -20.0, 5.0, 0.0, 0.0, 0.0]
            };
            let a = pruned.step(1.0, &yaw).unwrap().clone();
            let b = full.step(1.0, &yaw).unwrap();
            let mut pairs: Vec<(f64, f64)> = Vec::new();
            for (ta, tb) in a.turbines.iter().zip(&b.turbines) {
                pairs.extend([
                    (ta.power_w, tb.power_w),
                    (ta.rotor_average_velocity_mps, tb.rotor_average_velocity_mps),
                    (ta.turbulence_intensity, tb.turbulence_intensity),
                    (ta.yaw_deg, tb.yaw_deg),
                    (ta.wake_centre_m, tb.wake_centre_m),
                ]);
            }
            for (la, lb) in a.lidars.iter().zip(&b.lidars) {
                pairs.extend(la.vlos_mps.iter().copied().zip(lb.vlos_mps.iter().copied()));
            }
            for (x, y) in pairs {
                values += 1;
                if x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()) {
                    identical += 1;
                } else {
                    assert!(
                        (x - y).abs() <= 1e-13 * y.abs(),
                        "{meander:?} step {step}: {x} (skipping) vs {y} (full)"
                    );
                }
            }
        }
        // The skip must have had something to skip: points where some located chain's
        // wake is negligible.
        let f = &pruned.field;
        for k in 0..9 {
            let lidar = pruned.lidar(k).unwrap();
            for p in lidar.focus_points_ground_m() {
                for (j, chain) in f.chains.iter().enumerate() {
                    if let Some(at) = chain.locate([p.x, p.y]) {
                        skipped += usize::from(f.located_wake(j, &at).is_none());
                    }
                }
            }
        }
        assert!(
            skipped > 100,
            "{meander:?}: only {skipped} skipped wakes at the lidar points"
        );
        assert!(
            identical * 10 >= values * 9,
            "{meander:?}: only {identical} of {values} values bit-identical"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// At random points and heights of a turbulent, yawed, cross-winded farm, the wind
    /// with unreachable wakes skipped equals the full evaluation to rounding.
    #[test]
    fn skipped_wind_equals_full_wind_at_random_points(
        steps in 200usize..900,
        points in proptest::collection::vec((0.0..1.0f64, 0.0..1.0f64, 30.0..210.0f64), 200),
    ) {
        let mut sim = paper_turbulent_with(4, crate::turbulence::Meander::WakeScale, false);
        let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
        for _ in 0..steps {
            sim.step(1.0, &yaw).unwrap();
        }
        let dom = sim.domain;
        let mut full = sim.field.clone();
        full.prune = false;
        for (fx, fy, z) in points {
            let p = [
                dom.x_min_m + fx * (dom.x_max_m - dom.x_min_m),
                dom.y_min_m + fy * (dom.y_max_m - dom.y_min_m),
            ];
            let (a, b) = (sim.field.wind_mps(p, z), full.wind_mps(p, z));
            let speed = b[0].hypot(b[1]);
            for c in 0..2 {
                proptest::prop_assert!(
                    (a[c] - b[c]).abs() <= 4.0 * f64::EPSILON * speed,
                    "at {p:?}, z {z}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

/// The wind at `p` as `WindField::wind_mps` computed it before the reach test
/// (`Chain::locate_in_reach`): every chain located, its wake pruned by `located_wake`.
fn wind_without_reach_test(f: &crate::field::WindField, p: [f64; 2], z_m: f64) -> [f64; 2] {
    let a = f.ambient_mps(p, f.shear_factor(z_m));
    let speed = (a[0] * a[0] + a[1] * a[1]).sqrt();
    let mut total = 0.0;
    for (j, chain) in f.chains.iter().enumerate() {
        if let Some(at) = chain.locate(p) {
            let fraction = f.located_wake(j, &at).map_or(0.0, |w| f.fraction(&w, z_m));
            total = f.wake.combination.combine(total, fraction * speed);
        }
    }
    let scale = (speed - total) / speed;
    [a[0] * scale, a[1] * scale]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
    /// Issue 11 item 6: the reach test, which skips chains before locating a point on
    /// them, never drops a wake whose deficit fraction exceeds the cutoff exp(−39.1) =
    /// 1e-17: at the lidar focus points and at random points and heights of a turbulent
    /// paper case (both meander models, yawed rows, a yaw step, the cross-wind at 300 s),
    /// every wake it drops is one `located_wake` prunes and the full evaluation puts
    /// below the cutoff, and the wind equals the one without the reach test bit for bit
    /// (and the unpruned one to rounding).
    #[test]
    fn reach_test_drops_no_wake_above_the_cutoff(
        wake_scale in proptest::bool::ANY,
        steps in 150usize..800,
        yaw_step_at in 0usize..800,
        points in proptest::collection::vec((0.0..1.0f64, 0.0..1.0f64, 30.0..210.0f64), 150),
    ) {
        let meander = if wake_scale {
            crate::turbulence::Meander::WakeScale
        } else {
            crate::turbulence::Meander::Point
        };
        let mut sim = paper_turbulent_with(5, meander, true);
        for step in 0..steps {
            let yaw = if step < yaw_step_at {
                [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0]
            } else {
                [-10.0, 30.0, 0.0, 15.0, -20.0, 5.0, 0.0, 0.0, 0.0]
            };
            sim.step(1.0, &yaw).unwrap();
        }
        let f = &sim.field;
        let mut full = f.clone();
        full.prune = false;
        let dom = sim.domain;
        let hub = sim.rotors[0].hub_height_m;
        let mut at: Vec<([f64; 2], f64)> = (0..9)
            .flat_map(|k| {
                sim.lidar(k).unwrap().focus_points_ground_m().iter().map(|p| ([p.x, p.y], p.z)).collect::<Vec<_>>()
            })
            .collect();
        at.extend(points.iter().map(|&(fx, fy, z)| {
            ([
                dom.x_min_m + fx * (dom.x_max_m - dom.x_min_m),
                dom.y_min_m + fy * (dom.y_max_m - dom.y_min_m),
            ], z)
        }));
        let mut dropped = 0usize;
        for &(p, z) in &at {
            for (j, chain) in f.chains.iter().enumerate() {
                let Some(located) = chain.locate(p) else { continue };
                if f.locate_for_wind(j, p).is_none() {
                    dropped += 1;
                    proptest::prop_assert!(f.located_wake(j, &located).is_none(), "chain {j} at {p:?}");
                    for dz in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                        let fraction = full.deficit_fraction(j, &located, hub + dz * 178.3);
                        proptest::prop_assert!(
                            fraction < (-crate::field::LN_INV_NEGLIGIBLE).exp(),
                            "chain {j} at {p:?}: dropped a fraction {fraction:e}"
                        );
                    }
                } else {
                    proptest::prop_assert_eq!(f.locate_for_wind(j, p), Some(located));
                }
            }
            let (new, old) = (f.wind_mps(p, z), wind_without_reach_test(f, p, z));
            proptest::prop_assert!(
                new[0].to_bits() == old[0].to_bits() && new[1].to_bits() == old[1].to_bits(),
                "at {p:?}, z {z}: {new:?} vs {old:?}"
            );
            let b = full.wind_mps(p, z);
            let speed = b[0].hypot(b[1]);
            for c in 0..2 {
                proptest::prop_assert!((new[c] - b[c]).abs() <= 4.0 * f64::EPSILON * speed);
            }
        }
        proptest::prop_assert!(dropped > 100, "only {dropped} wakes dropped");
    }
}

/// Distance from `p` to the chain's polyline (brute force over every segment).
fn distance_to_polyline(chain: &Chain, p: [f64; 2]) -> f64 {
    let ops = chain.ops();
    (0..ops.len() - 1)
        .map(|i| {
            let (a, b) = (ops[i].position_m, ops[i + 1].position_m);
            let d = crate::inflow::sub(b, a);
            let l2 = dot(d, d);
            let w = if l2 > 0.0 {
                (dot(crate::inflow::sub(p, a), d) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let f = [a[0] + w * d[0], a[1] + w * d[1]];
            (p[0] - f[0]).hypot(p[1] - f[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// Issue 11 item 5: at any instant no chain adds deficit at points farther than 4 σ_y of
/// its instantaneous Gaussian from its (deflected) centreline. Points on a grid over the
/// whole farm, at several instants of a turbulent run with a cross-wind, both meander
/// models.
#[test]
fn no_chain_adds_deficit_far_from_its_centreline() {
    for meander in [
        crate::turbulence::Meander::WakeScale,
        crate::turbulence::Meander::Point,
    ] {
        let mut sim = paper_turbulent(3, meander);
        let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
        let mut checked = 0usize;
        for instant in 0..6 {
            for _ in 0..150 {
                sim.step(1.0, &yaw).unwrap();
            }
            let f = &sim.field;
            let hub_z = sim.rotors[0].hub_height_m;
            let dom = sim.domain;
            for iy in 0..120 {
                for ix in 0..120 {
                    let p = [
                        dom.x_min_m + (dom.x_max_m - dom.x_min_m) * (ix as f64 + 0.5) / 120.0,
                        dom.y_min_m + (dom.y_max_m - dom.y_min_m) * (iy as f64 + 0.5) / 120.0,
                    ];
                    for (j, chain) in f.chains.iter().enumerate() {
                        let Some(at) = chain.locate(p) else { continue };
                        let src = f.source(j, &at.state);
                        let delta = f.deflection_m(j, &at.state, at.distance_m);
                        let v = &f.wake.velocity;
                        let Some(slice) = v.slice(&v.prepare(&src), at.distance_m) else {
                            continue;
                        };
                        let slice = f.instantaneous(slice, at.distance_m);
                        let sigma = match slice {
                            floris_core::wake::velocity::VelocitySlice::Gauss(s) => s.sigma_y_m,
                            _ => unreachable!(),
                        };
                        let deficit = f.deficit_fraction(j, &at, hub_z);
                        let far = distance_to_polyline(chain, p) - delta.abs();
                        checked += 1;
                        assert!(
                            far <= 4.0 * sigma || deficit < 1e-3,
                            "{meander:?} t = {} s, chain {j} at ({:.0}, {:.0}): deficit \
                             {deficit:.3} at {far:.0} m from its centreline, 4 sigma = {:.0} m \
                             (instant {instant})",
                            f.time_s,
                            p[0],
                            p[1],
                            4.0 * sigma
                        );
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked} located points");
    }
}

/// Issue 24 item 7, antithetic seeds: the run with `antithetic_turbulence` has the same
/// turbulence as the run of its seed with every fluctuation negated — at every point of the
/// point field and of the wake-scale field, bit for bit — and the same meander profile, so
/// the pair differs by that sign alone.
#[test]
fn the_antithetic_run_has_the_negated_fluctuations_at_every_point() {
    let config = |antithetic: bool| {
        let mut c = paper_laminar_config();
        c.turbulence = Some(TurbulenceConfig::default());
        c.antithetic_turbulence = antithetic;
        c
    };
    let mut drawn = Simulation::new(config(false), 12).unwrap();
    let mut negated = Simulation::new(config(true), 12).unwrap();
    assert_eq!(drawn.meander_profile(), negated.meander_profile());
    let yaw = [25.0, 25.0, 25.0, 20.0, 20.0, 20.0, 0.0, 0.0, 0.0];
    for _ in 0..50 {
        drawn.step(1.0, &yaw).unwrap();
        negated.step(1.0, &yaw).unwrap();
    }
    let (a, b) = (
        drawn.field.turbulence.as_ref().unwrap(),
        negated.field.turbulence.as_ref().unwrap(),
    );
    let dom = drawn.domain;
    let mut differ = 0usize;
    for iy in 0..80 {
        for ix in 0..80 {
            let p = [
                dom.x_min_m + (dom.x_max_m - dom.x_min_m) * (ix as f64 + 0.37) / 80.0,
                dom.y_min_m + (dom.y_max_m - dom.y_min_m) * (iy as f64 + 0.61) / 80.0,
            ];
            for (u, v) in [
                (a.sample(p), b.sample(p)),
                (a.sample_meander(p), b.sample_meander(p)),
            ] {
                assert_eq!((-u.0).to_bits(), v.0.to_bits(), "u' at {p:?}");
                assert_eq!((-u.1).to_bits(), v.1.to_bits(), "v' at {p:?}");
                differ += usize::from(u.1 != 0.0);
            }
        }
    }
    assert!(differ > 10_000);
    // The plants differ (the fluctuations moved the wakes the other way).
    assert_ne!(
        format!("{:?}", drawn.measurements().turbines),
        format!("{:?}", negated.measurements().turbines)
    );
}

/// Issue 24 item 5, direction drift (an OU process, 4° over 600 s): every turbine's true
/// inflow direction is the mean's turned by the process as it left the boundary one
/// advection time earlier; the same seed gives the same drift, another seed another.
#[test]
fn an_ou_drift_reaches_each_turbine_from_the_boundary_and_is_seeded() {
    use crate::drift::DirectionDrift;
    let run = |seed: u64| {
        let mut c = paper_laminar_config();
        c.direction_drift = Some(DirectionDrift::OrnsteinUhlenbeck {
            std_deg: 4.0,
            time_scale_s: 600.0,
        });
        let mut sim = Simulation::new(c, seed).unwrap();
        let (speed, direction) = (
            sim.mean_wind_now().speed_mps,
            sim.mean_wind_now().direction_deg,
        );
        let x_min = sim.domain.x_min_m;
        let mut directions = Vec::new();
        for _ in 0..900 {
            let m = sim.step(1.0, &[0.0; 9]).unwrap().clone();
            let drift = sim.field.drift.as_ref().unwrap();
            for (k, t) in m.turbines.iter().enumerate() {
                let x = sim.rotors[k].position_m[0];
                let expected = direction + drift.boundary_deg(m.time_s - (x - x_min) / speed);
                assert!(
                    (t.inflow_direction_deg - expected).abs() < 1e-9,
                    "turbine {k} at {} s: {} deg vs {expected}",
                    m.time_s,
                    t.inflow_direction_deg
                );
                directions.push(t.inflow_direction_deg);
            }
        }
        directions
    };
    let (a, b, other) = (run(4), run(4), run(5));
    assert_eq!(a, b);
    assert!(a.iter().zip(&other).any(|(x, y)| (x - y).abs() > 0.1));
    let spread = a.iter().fold(0.0f64, |m, d| m.max((d - a[0]).abs()));
    assert!(
        spread > 0.5,
        "the drift moved the direction by {spread} deg at most"
    );
}
