//! Turbines abreast (equal downstream coordinate x′) against FLORIS 4.7, on the reference set
//! `scripts/gen_abreast_refs.py` wrote to `tests/data/abreast_refs.json`: 3×3, 6×6 and 10×10
//! grids at two spacings, with and without yaw, at the directions that align them (the
//! multiples of 45°) and 1° beside some, under gauss, GCH, jensen, turbopark, empirical Gauss
//! and cc.
//!
//! FLORIS solves abreast turbines in the order numpy's unstable `argsort` gives on the machine
//! that ran it; each case stores that order per condition (`solve_order`, FLORIS's
//! `sorted_coord_indices`). Given it ([`FarmEvaluator::set_conditions_in_order`]) every
//! turbine's power, rotor-average velocity and TI is FLORIS's to 1e-9 relative. Under our
//! default rule (ties in input order) the models where the order of abreast rotors matters
//! differ from FLORIS where its order differs from ours: GCH and cc (the transverse velocities
//! and cc's cumulative deficit reach a rotor solved after another at the same x′) and yawed
//! turbopark (FLORIS's deflection flips the sign of the farm's yaw array at every rotor in
//! turn, see docs/case-format.md); gauss, jensen and empirical Gauss do not depend on the
//! order of ties and match under either.

mod common;

use common::*;
use floris_core::optimize::{SerialRefine, YawBounds, serial_refine_in_order};
use floris_core::{FarmEvaluator, FarmResult};
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/abreast_refs.json");
const SR_DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/abreast_sr_refs.json"
);
const TOL: f64 = 1e-9;

/// A list of indices (an order) from JSON.
fn indices(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|i| i.as_u64().unwrap() as usize)
        .collect()
}

/// The largest relative error of (power, rotor-average velocity, TI) of one solve.
fn errors(r: &FarmResult, o: &Value, k: usize) -> f64 {
    let get = |f: fn(&floris_core::TurbineResult) -> f64| -> Vec<f64> {
        r.turbines.iter().map(f).collect()
    };
    [
        max_rel(&get(|t| t.power_w), &floats(&o["turbine_power_W"][k]), 1.0),
        max_rel(
            &get(|t| t.rotor_average_velocity_mps),
            &floats(&o["rotor_average_velocity_mps"][k]),
            1e-3,
        ),
        max_rel(
            &get(|t| t.turbulence_intensity),
            &floats(&o["turbine_effective_ti"][k]),
            1e-3,
        ),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Per model: (worst error in FLORIS's order, worst error under the default rule, conditions
/// whose FLORIS order is not the default one, conditions).
#[derive(Default, Debug)]
struct Tally {
    given: f64,
    default: f64,
    other_order: usize,
    conditions: usize,
}

#[test]
fn abreast_turbines_match_floris_in_its_order() {
    let doc = read_json(DATA);
    let mut tallies: std::collections::BTreeMap<String, Tally> = Default::default();
    let mut worst_at = String::new();
    for c in doc["cases"].as_array().unwrap() {
        let case = floris_input_case(c);
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        let t = tallies
            .entry(c["model"].as_str().unwrap().into())
            .or_default();
        for k in 0..case.conditions.len() {
            let yaw = floats(&c["yaw_deg"][k]);
            let order = indices(&c["solve_order"][k]);
            ev.set_conditions_in_order(&case.conditions[k], Some(&order))
                .unwrap();
            // Our x′ are numpy's to the bit: FLORIS's order is sorted in them exactly.
            let x_m: Vec<f64> = order
                .iter()
                .map(|&t| {
                    let farm = &case.farm;
                    ev.to_wind_frame(farm.layout_x_m()[t], farm.layout_y_m()[t])
                        .0
                })
                .collect();
            assert!(x_m.is_sorted(), "{} condition {k}", c["name"]);
            ev.evaluate(&yaw, &mut r).unwrap();
            let given = errors(&r, &c["outputs"], k);
            if given > t.given {
                t.given = given;
                worst_at = format!("{} condition {k}", c["name"]);
            }
            assert!(
                given < TOL,
                "{} condition {k} (wd {}): {given:e} in FLORIS's order",
                c["name"],
                case.conditions[k].wind_direction_deg
            );
            ev.set_conditions(&case.conditions[k]).unwrap();
            ev.evaluate(&yaw, &mut r).unwrap();
            t.default = t.default.max(errors(&r, &c["outputs"], k));
            t.other_order += usize::from(c["stable_sort"][k] != true);
            t.conditions += 1;
        }
    }
    for (model, t) in &tallies {
        eprintln!("{model}: {t:?}");
    }
    eprintln!("worst in FLORIS's order at {worst_at}");
    let names: Vec<&str> = tallies.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        ["cc", "emgauss", "gauss", "gch", "jensen", "turbopark"]
    );
    for (model, t) in &tallies {
        assert!(t.conditions >= 100, "{model}: {t:?}");
        // The set exercises the point: FLORIS's order differs from the default somewhere.
        assert!(t.other_order > 0, "{model}: {t:?}");
        if ["gch", "cc", "turbopark"].contains(&model.as_str()) {
            // The order of abreast turbines matters here: the default rule is off.
            assert!(t.default > 1e-4, "{model}: {t:?}");
        } else {
            assert!(t.default < TOL, "{model}: {t:?}");
        }
    }
}

/// A case's `flow.solve_order` is what the case's conditions are solved in: under GCH, a 2 × 2
/// farm at 270° (turbines 0, 1 abreast in front, yawed) gives other results with the front
/// pair swapped, and the same as the evaluator given that order.
#[test]
fn case_solve_order_is_honoured() {
    let text = |order: &str| {
        format!(
            "[farm]\ngrid = {{ rows = 2, columns = 2, spacing_x_d = 7.0, spacing_y_d = 3.0 }}\n\
             yaw_deg = [20.0, 20.0, 0.0, 0.0]\n[flow]\n{order}\n[model]\n\
             enable_secondary_steering = true\nenable_yaw_added_recovery = true\n\
             enable_transverse_velocities = true\n"
        )
    };
    let solve = |order: &str| {
        let case = floris_core::input::from_toml(&text(order), std::path::Path::new(".")).unwrap();
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        case.set_condition(&mut ev, 0).unwrap();
        let mut r = FarmResult::default();
        ev.evaluate(&case.yaw_deg, &mut r).unwrap();
        (r, ev, case)
    };
    let (default, _, _) = solve("");
    let (in_input_order, _, _) = solve("solve_order = [0, 1, 2, 3]");
    let (swapped, mut ev, case) = solve("solve_order = [[1, 0, 3, 2]]");
    assert_eq!(default, in_input_order);
    let change = max_rel(
        &swapped
            .turbines
            .iter()
            .map(|t| t.power_w)
            .collect::<Vec<_>>(),
        &default
            .turbines
            .iter()
            .map(|t| t.power_w)
            .collect::<Vec<_>>(),
        1.0,
    );
    assert!(change > 1e-6, "{change:e}");
    ev.set_conditions_in_order(&case.conditions[0], Some(&[1, 0, 3, 2]))
        .unwrap();
    let mut r = FarmResult::default();
    ev.evaluate(&case.yaw_deg, &mut r).unwrap();
    assert_eq!(r, swapped);
}

/// FLORIS's Serial-Refine (`YawOptimizationSR`, Ny_passes [5, 4], ±25°) on the 3×3 and 6×6
/// grids under GCH and cc at 0, 45, 90, 180 and 270°, given FLORIS's solve order and its
/// visiting order (`turbines_ordered_array_subset`, numpy's unstable `argsort` of its own
/// rotated coordinate): the same optimal yaw (to 1e-9°) and optimal and baseline farm power
/// (1e-9 relative). Under the default visiting order (a stable sort) the optimum differs where
/// FLORIS's order does.
#[test]
fn serial_refine_matches_floris_in_its_orders() {
    let doc = read_json(SR_DATA);
    let (mut worst_yaw, mut worst_power) = (0.0f64, 0.0f64);
    let (mut n, mut differs_by_default) = (0, 0);
    for c in doc["cases"].as_array().unwrap() {
        let case = floris_input_case(c);
        let bounds = floats(&c["bounds_deg"]);
        let settings = SerialRefine {
            bounds_deg: YawBounds::Uniform([bounds[0], bounds[1]]),
            ny_passes: indices(&c["ny_passes"]),
            ..SerialRefine::default()
        };
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        for k in 0..case.conditions.len() {
            ev.set_conditions_in_order(&case.conditions[k], Some(&indices(&c["solve_order"][k])))
                .unwrap();
            let visiting = indices(&c["visiting_order"][k]);
            let opt = serial_refine_in_order(&mut ev, &settings, Some(&visiting)).unwrap();
            let yaw = max_abs(&opt.yaw_deg, &floats(&c["yaw_deg"][k]));
            let power = [
                (opt.farm_power_w, &c["farm_power_w"][k]),
                (opt.baseline_farm_power_w, &c["baseline_farm_power_w"][k]),
            ]
            .map(|(ours, floris)| max_rel(&[ours], &[floris.as_f64().unwrap()], 1.0))
            .into_iter()
            .fold(0.0, f64::max);
            assert!(
                yaw < 1e-9 && power < TOL,
                "{} condition {k}: yaw {yaw:e} deg, farm power {power:e}",
                c["name"]
            );
            worst_yaw = worst_yaw.max(yaw);
            worst_power = worst_power.max(power);
            let default = serial_refine_in_order(&mut ev, &settings, None).unwrap();
            differs_by_default += usize::from(max_abs(&default.yaw_deg, &opt.yaw_deg) > 1e-9);
            n += 1;
        }
    }
    eprintln!(
        "serial refine: {n} conditions, worst yaw {worst_yaw:e} deg, farm power {worst_power:e}; \
         default visiting order differs at {differs_by_default}"
    );
    assert!(n >= 40, "{n} conditions");
    assert!(differs_by_default > 0);
}
