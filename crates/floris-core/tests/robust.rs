//! Robust yaw set-points against FLORIS 4.7 (`tests/data/robust_refs.json`, made by
//! `scripts/gen_robust_refs.py`): the expected farm power over a Gaussian wind-direction
//! uncertainty as `UncertainFlorisModel` defines it (`fix_yaw_to_nominal_direction = True`),
//! and Serial-Refine on it as `YawOptimizationSR` runs it; a robust table node is at least as
//! good.

mod common;

use common::floats;
use floris_core::optimize::{
    ExpectedPower, Method, Objective, SerialRefine, YawBounds, serial_refine_expected,
};
use floris_core::table::{TableAxes, TableOptions, build_table_with};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlorisError, FlowConditions, library};
use serde_json::Value;

const REFS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robust_refs.json");

struct Case {
    name: String,
    farm: Farm,
    conditions: FlowConditions,
    sigma: f64,
    settings: SerialRefine,
    reference: Value,
}

fn cases() -> Vec<Case> {
    let doc = common::read_json(REFS);
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let bounds = floats(&c["bounds_deg"]);
            Case {
                name: c["name"].as_str().unwrap().to_string(),
                farm: Farm::new(
                    floats(&c["layout_x_m"]),
                    floats(&c["layout_y_m"]),
                    library::turbine("dtu_10MW").unwrap(),
                )
                .unwrap(),
                conditions: FlowConditions {
                    wind_direction_deg: c["wind_direction_deg"].as_f64().unwrap(),
                    wind_speed_mps: c["wind_speed_mps"].as_f64().unwrap(),
                    turbulence_intensity: c["turbulence_intensity"].as_f64().unwrap(),
                    ..FlowConditions::default()
                },
                sigma: c["direction_std_deg"].as_f64().unwrap(),
                settings: SerialRefine {
                    bounds_deg: YawBounds::Uniform([bounds[0], bounds[1]]),
                    ny_passes: c["ny_passes"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_u64().unwrap() as usize)
                        .collect(),
                    wake_centre_distance_m: None,
                },
                reference: c.clone(),
            }
        })
        .collect()
}

fn evaluator(case: &Case) -> FarmEvaluator {
    let mut ev = FarmEvaluator::new(&case.farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&case.conditions).unwrap();
    ev
}

fn relative(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

#[test]
fn sample_points_and_weights_are_florises() {
    for case in cases() {
        let expected = ExpectedPower::new(&evaluator(&case), case.sigma).unwrap();
        let (points, weights): (Vec<f64>, Vec<f64>) = expected.samples().unzip();
        assert_eq!(
            points,
            floats(&case.reference["wd_sample_points_deg"]),
            "{}",
            case.name
        );
        for (got, want) in weights.iter().zip(floats(&case.reference["weights"])) {
            assert!((got - want).abs() < 1e-15, "{}: {got} vs {want}", case.name);
        }
    }
}

#[test]
fn expected_power_is_florises() {
    let mut worst: f64 = 0.0;
    for case in cases() {
        let mut expected = ExpectedPower::new(&evaluator(&case), case.sigma).unwrap();
        for check in case.reference["expected_power_checks"].as_array().unwrap() {
            let yaw = floats(&check["yaw_deg"]);
            let want = check["expected_farm_power_w"].as_f64().unwrap();
            let got = expected.value_w(&yaw).unwrap();
            assert_eq!(got, expected.value_w_reusing(&yaw).unwrap());
            worst = worst.max(relative(got, want));
            assert!(
                relative(got, want) < 1e-9,
                "{} {}: {got} vs FLORIS {want}",
                case.name,
                check["label"]
            );
        }
    }
    eprintln!("worst relative error of the expected farm power: {worst:.2e}");
}

#[test]
fn robust_serial_refine_matches_florises_on_an_uncertain_model() {
    for case in cases() {
        let mut ev = evaluator(&case);
        let opt = serial_refine_expected(&mut ev, &case.settings, case.sigma).unwrap();
        let sr = &case.reference["serial_refine"];
        let want = sr["expected_farm_power_w"].as_f64().unwrap();
        let want_baseline = sr["expected_baseline_farm_power_w"].as_f64().unwrap();
        eprintln!(
            "{}: expected power {} vs FLORIS {want} (relative {:.2e}); yaw {:?} vs {:?}",
            case.name,
            opt.farm_power_w,
            relative(opt.farm_power_w, want),
            opt.yaw_deg,
            floats(&sr["yaw_deg"])
        );
        assert!(
            relative(opt.farm_power_w, want) < 1e-6,
            "{}: {} vs FLORIS {want}",
            case.name,
            opt.farm_power_w
        );
        assert!(relative(opt.baseline_farm_power_w, want_baseline) < 1e-6);
        // The same search: the same set-points (up to the mirror image of a farm aligned with
        // the wind, whose two branches FLORIS and floris-core may break differently).
        let mirrored_ok = case.conditions.wind_direction_deg == 270.0;
        let want_yaw = floats(&sr["yaw_deg"]);
        if !mirrored_ok {
            assert_eq!(opt.yaw_deg, want_yaw, "{}", case.name);
        }
    }
}

#[test]
fn a_robust_table_node_is_at_least_as_good_as_florises_search() {
    for case in cases() {
        let axes = TableAxes {
            wind_directions_deg: vec![case.conditions.wind_direction_deg],
            wind_speeds_mps: vec![case.conditions.wind_speed_mps],
            turbulence_intensities: vec![case.conditions.turbulence_intensity],
        };
        let options = TableOptions {
            direction_std_deg: case.sigma,
            continuity_tolerance_pct: Some(0.0),
            abreast: None,
        };
        let built = build_table_with(
            &case.farm,
            &FarmModel::default(),
            &case.conditions,
            &axes,
            &Method::SerialRefine(case.settings.clone()),
            &options,
            &|_, _| {},
        )
        .unwrap();
        let want = case.reference["serial_refine"]["expected_farm_power_w"]
            .as_f64()
            .unwrap();
        let got = built.table.farm_power_w[0][0][0];
        assert!(got >= want * (1.0 - 1e-6), "{}: {got} vs {want}", case.name);
        assert_eq!(built.table.direction_std_deg, case.sigma);
        // The table's power is the expectation at its set-points.
        let mut expected = ExpectedPower::new(&evaluator(&case), case.sigma).unwrap();
        let yaw = &built.table.yaw_deg[0][0][0];
        assert_eq!(got, expected.value_w(yaw).unwrap());
    }
}

#[test]
fn bad_sigma_is_a_typed_error() {
    let case = &cases()[0];
    let ev = evaluator(case);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ExpectedPower::new(&ev, bad),
            Err(FlorisError::InvalidValue { field, .. }) if field == "direction_std_deg"
        ));
    }
    // 2 sigma beyond what the yaw bounds leave below 90 degrees.
    let axes = TableAxes {
        wind_directions_deg: vec![270.0],
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
    };
    let r = build_table_with(
        &case.farm,
        &FarmModel::default(),
        &case.conditions,
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &TableOptions {
            direction_std_deg: 30.0,
            ..TableOptions::default()
        },
        &|_, _| panic!("no work before validation"),
    );
    assert!(
        matches!(&r, Err(FlorisError::InvalidValue { field, .. }) if field == "direction_std_deg"),
        "{r:?}"
    );
    // A robust brute force is refused, naming the key.
    let r = build_table_with(
        &case.farm,
        &FarmModel::default(),
        &case.conditions,
        &axes,
        &Method::BruteForce(Default::default()),
        &TableOptions {
            direction_std_deg: 2.0,
            ..TableOptions::default()
        },
        &|_, _| panic!("no work before validation"),
    );
    assert!(
        matches!(&r, Err(FlorisError::Unsupported { option, .. }) if option == "direction_std_deg"),
        "{r:?}"
    );
}
