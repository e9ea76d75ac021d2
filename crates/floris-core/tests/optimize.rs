//! Yaw optimisation: Serial-Refine against FLORIS's own `YawOptimizationSR` and against brute
//! force, bounds, properties and bad input.

use floris_core::optimize::{
    BruteForce, Method, SerialRefine, YawBounds, brute_force, serial_refine,
};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlorisError, FlowConditions, library};
use proptest::prelude::*;

const REFS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/optimize_refs.json");

fn evaluator(xs: Vec<f64>, ys: Vec<f64>, conditions: &FlowConditions) -> FarmEvaluator {
    let farm = Farm::new(xs, ys, library::turbine("dtu_10MW").unwrap()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(conditions).unwrap();
    ev
}

/// Three turbines in a line along the wind, 6 D apart, slightly staggered.
fn line_of_three() -> FarmEvaluator {
    let d = 178.3;
    evaluator(
        vec![0.0, 6.0 * d, 12.0 * d],
        vec![0.0, 0.2 * d, -0.1 * d],
        &FlowConditions::default(),
    )
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn serial_refine_reproduces_floris() {
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(REFS).unwrap()).unwrap();
    let sr = &doc["serial_refine"];
    let bounds = floats(&sr["bounds_deg"]);
    let settings = SerialRefine {
        bounds_deg: YawBounds::Uniform([bounds[0], bounds[1]]),
        ny_passes: sr["ny_passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect(),
        wake_centre_distance_m: None,
    };
    for c in sr["conditions"].as_array().unwrap() {
        let cond = FlowConditions {
            wind_direction_deg: c["wind_direction_deg"].as_f64().unwrap(),
            wind_speed_mps: c["wind_speed_mps"].as_f64().unwrap(),
            turbulence_intensity: c["turbulence_intensity"].as_f64().unwrap(),
            ..FlowConditions::default()
        };
        let mut ev = evaluator(floats(&sr["layout_x_m"]), floats(&sr["layout_y_m"]), &cond);
        let opt = serial_refine(&mut ev, &settings).unwrap();
        let want = floats(&c["yaw_deg"]);
        for (k, (got, want)) in opt.yaw_deg.iter().zip(&want).enumerate() {
            assert!(
                (got - want).abs() < 1e-9,
                "wd {}: turbine {k}: yaw {got} vs FLORIS {want}",
                cond.wind_direction_deg
            );
        }
        for (name, got, want) in [
            (
                "farm",
                opt.farm_power_w,
                c["farm_power_w"].as_f64().unwrap(),
            ),
            (
                "baseline",
                opt.baseline_farm_power_w,
                c["baseline_farm_power_w"].as_f64().unwrap(),
            ),
        ] {
            assert!(
                ((got - want) / want).abs() < 1e-9,
                "{name} power {got} vs FLORIS {want}"
            );
        }
        assert!(opt.gain_pct > 0.0, "a waked farm gains from steering");
    }
}

#[test]
fn serial_refine_is_close_to_brute_force() {
    let bounds = YawBounds::Uniform([-30.0, 30.0]);
    let brute = brute_force(
        &mut line_of_three(),
        &BruteForce {
            bounds_deg: bounds.clone(),
            step_deg: 1.0,
            ..BruteForce::default()
        },
    )
    .unwrap();
    let sr = serial_refine(
        &mut line_of_three(),
        &SerialRefine {
            bounds_deg: bounds,
            ..SerialRefine::default()
        },
    )
    .unwrap();
    // SR's last grid step for [5, 4] over 60° is 60/4/2/4 = 1.875°: near the optimum farm
    // power is flat to second order, so SR must come within 0.1 % of the 1° brute force.
    assert!(
        sr.farm_power_w >= brute.farm_power_w * (1.0 - 1e-3),
        "SR {} vs brute {}",
        sr.farm_power_w,
        brute.farm_power_w
    );
    assert!(
        brute.gain_pct > 1.0,
        "the line gains from steering: {brute:?}"
    );
    // The last turbine wakes nobody: both leave it aligned.
    assert_eq!(brute.yaw_deg[2], 0.0);
    assert!(sr.yaw_deg[2].abs() < 1e-12);
    assert!(sr.evaluations < brute.evaluations / 100);
}

#[test]
fn bounds_are_respected() {
    let bounds = vec![[5.0, 20.0], [-15.0, -2.0], [3.0, 3.0]];
    let brute = brute_force(
        &mut line_of_three(),
        &BruteForce {
            bounds_deg: YawBounds::PerTurbine(bounds.clone()),
            step_deg: 1.0,
            ..BruteForce::default()
        },
    )
    .unwrap();
    let sr = serial_refine(
        &mut line_of_three(),
        &SerialRefine {
            bounds_deg: YawBounds::PerTurbine(bounds.clone()),
            ..SerialRefine::default()
        },
    )
    .unwrap();
    for opt in [&brute, &sr] {
        for (k, (y, [lo, hi])) in opt.yaw_deg.iter().zip(&bounds).enumerate() {
            assert!(lo <= y && y <= hi, "turbine {k}: {y} outside [{lo}, {hi}]");
        }
    }
    assert_eq!(brute.yaw_deg[2], 3.0);
}

#[test]
fn wake_centres_follow_the_yaw_sign() {
    let opt = brute_force(
        &mut line_of_three(),
        &BruteForce {
            bounds_deg: YawBounds::Uniform([-30.0, 30.0]),
            step_deg: 2.0,
            ..BruteForce::default()
        },
    )
    .unwrap();
    assert_eq!(opt.wake_centre_distance_m, 3.0 * 178.3);
    for (y, c) in opt.yaw_deg.iter().zip(&opt.wake_centre_m) {
        // Positive yaw deflects the wake toward −y' (docs/conventions.md); no yaw, no offset.
        if *y == 0.0 {
            assert_eq!(*c, 0.0);
        } else {
            assert_eq!(c.signum(), -y.signum(), "yaw {y}, wake centre {c}");
        }
    }
}

fn invalid_field(r: Result<impl std::fmt::Debug, FlorisError>) -> String {
    match r {
        Err(FlorisError::InvalidValue { field, .. }) => field,
        Err(FlorisError::WrongLength { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let b = |bounds_deg, step_deg| BruteForce {
        bounds_deg,
        step_deg,
        ..BruteForce::default()
    };
    let mut ev = line_of_three();
    let u = YawBounds::Uniform;
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([10.0, -10.0]), 1.0))),
        "bounds_deg[0].lo"
    );
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([-10.0, 10.0]), 0.0))),
        "step_deg"
    );
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([-10.0, 10.0]), -1.0))),
        "step_deg"
    );
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([-10.0, 10.0]), f64::NAN))),
        "step_deg"
    );
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([f64::NAN, 10.0]), 1.0))),
        "bounds_deg[0].lo"
    );
    assert_eq!(
        invalid_field(brute_force(&mut ev, &b(u([-10.0, 95.0]), 1.0))),
        "bounds_deg[0].hi"
    );
    assert_eq!(
        invalid_field(brute_force(
            &mut ev,
            &b(YawBounds::PerTurbine(vec![[0.0, 1.0]]), 1.0)
        )),
        "bounds_deg"
    );
    // 801³ combinations is more than one search may enumerate.
    let huge = BruteForce {
        separate_terminal_groups: false,
        ..b(u([-40.0, 40.0]), 0.1)
    };
    assert_eq!(invalid_field(brute_force(&mut ev, &huge)), "step_deg");
    let sr = |ny_passes| SerialRefine {
        ny_passes,
        ..SerialRefine::default()
    };
    assert_eq!(
        invalid_field(serial_refine(&mut ev, &sr(vec![5, 5]))),
        "ny_passes[1]"
    );
    assert_eq!(
        invalid_field(serial_refine(&mut ev, &sr(vec![1]))),
        "ny_passes[0]"
    );
    assert_eq!(
        invalid_field(serial_refine(&mut ev, &sr(vec![]))),
        "ny_passes"
    );
    let far = BruteForce {
        wake_centre_distance_m: Some(-1.0),
        step_deg: 10.0,
        ..BruteForce::default()
    };
    assert_eq!(
        invalid_field(Method::BruteForce(far).optimize(&mut ev)),
        "wake_centre_distance_m"
    );
}

/// Under `cc` and `turbopark`, whose wakes have no single-wake reach, brute force with its
/// default separation of the turbines that wake nobody finds the full enumeration's optimum,
/// a real gain (it once took every group for terminal: one solve, gain 0).
#[test]
fn brute_force_under_cc_and_turbopark_equals_the_full_enumeration() {
    use floris_core::wake::combination::CombinationModel;
    use floris_core::wake::velocity::{
        VelocityModel, cc::CumulativeGaussCurlVelocityDeficit, turbopark::TurbOParkVelocityDeficit,
    };
    let farm = Farm::grid(2, 2, 7.0, 5.0, library::turbine("dtu_10MW").unwrap()).unwrap();
    let mut cc = FarmModel::gch();
    cc.wake.velocity = VelocityModel::Cc(CumulativeGaussCurlVelocityDeficit::default());
    let mut turbopark = FarmModel::default();
    turbopark.wake.velocity = VelocityModel::Turbopark(TurbOParkVelocityDeficit::default());
    turbopark.wake.combination = CombinationModel::Fls;
    for model in [cc, turbopark] {
        let mut ev = FarmEvaluator::new(&farm, &model).unwrap();
        ev.set_conditions(&FlowConditions::default()).unwrap();
        let settings = BruteForce {
            bounds_deg: YawBounds::Uniform([-30.0, 30.0]),
            step_deg: 10.0,
            ..BruteForce::default()
        };
        let opt = brute_force(&mut ev, &settings).unwrap();
        let full = brute_force(
            &mut ev,
            &BruteForce {
                separate_terminal_groups: false,
                ..settings
            },
        )
        .unwrap();
        let name = model.wake.velocity.name();
        assert_eq!(opt.yaw_deg, full.yaw_deg, "{name}");
        assert_eq!(
            opt.farm_power_w.to_bits(),
            full.farm_power_w.to_bits(),
            "{name}"
        );
        assert_eq!(opt.evaluations, 7u64.pow(4), "{name}");
        assert!(opt.gain_pct > 0.1, "{name}: gain {} %", opt.gain_pct);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Mirroring the layout (y → −y) mirrors the optimum (yaw → −yaw) at the same power, and
    /// no point of the grid beats the optimum.
    #[test]
    fn optimum_mirrors_and_dominates(
        dx in 4.0f64..9.0, dy in -1.0f64..1.0, dx2 in 4.0f64..9.0, dy2 in -1.0f64..1.0,
        probe in proptest::collection::vec(0usize..13, 3),
    ) {
        let d = 178.3;
        let xs = vec![0.0, dx * d, (dx + dx2) * d];
        let ys = vec![0.0, dy * d, (dy + dy2) * d];
        let settings = BruteForce {
            bounds_deg: YawBounds::Uniform([-30.0, 30.0]),
            step_deg: 5.0,
            ..BruteForce::default()
        };
        let cond = FlowConditions::default();
        let mut ev = evaluator(xs.clone(), ys.clone(), &cond);
        let opt = brute_force(&mut ev, &settings).unwrap();
        let mut mirror = evaluator(xs, ys.iter().map(|y| -y).collect(), &cond);
        let mopt = brute_force(&mut mirror, &settings).unwrap();
        prop_assert!(((opt.farm_power_w - mopt.farm_power_w) / opt.farm_power_w).abs() < 1e-9);
        for (a, b) in opt.yaw_deg.iter().zip(&mopt.yaw_deg) {
            prop_assert_eq!(*a, -*b);
        }
        prop_assert!(opt.farm_power_w >= opt.baseline_farm_power_w);
        // Separating the turbine that wakes nobody is exact: full enumeration agrees.
        let full = brute_force(&mut ev, &BruteForce { separate_terminal_groups: false, ..settings }).unwrap();
        prop_assert_eq!(&full.yaw_deg, &opt.yaw_deg);
        prop_assert!(full.evaluations > opt.evaluations);
        let yaw: Vec<f64> = probe.iter().map(|&i| -30.0 + 5.0 * i as f64).collect();
        prop_assert!(ev.farm_power_w(&yaw).unwrap() <= opt.farm_power_w);
    }
}
