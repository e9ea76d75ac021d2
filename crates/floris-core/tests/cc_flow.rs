//! Flow sampling of the cumulative Gauss-curl model (`cc`) against FLORIS 4.7's
//! `full_flow_cc_solver`, on the reference set `scripts/gen_cc_flow_refs.py` wrote to
//! `tests/data/cc_flow_refs.json`: a yawed five-turbine row (two conditions), a yawed 3 × 3
//! grid (two directions, turbines abreast), the row under the peak-shaving operation model
//! (thrust depends on the rotor-mean TI, which the flow solver takes after the solve), and a
//! yawed pair, each with FLORIS's cc.yaml GCH terms on and with them off.
//!
//! FLORIS's flow solver places the upstream sources of its cumulative term at the flow grid's
//! own rows (see `solver::cc_flow`); each point set therefore starts with the hubs in FLORIS's
//! sorted order, where FLORIS's rows are the turbines, so its numbers are the physical ones
//! and every point must match. Planes: the pair's (no row quirk with two sources) must match;
//! the row's is compared and its difference reported (docs/validation.md), not held.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmResult};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cc_flow_refs.json");
/// Relative tolerance on the sampled speeds: the same arithmetic as FLORIS's up to the order of
/// a few sums, so only rounding is left.
const TOL: f64 = 1e-10;

/// Worst relative errors of one configuration (turbine power, points, the planes that must
/// match), failing after every case has been checked.
fn check_model(model: &str) -> [f64; 3] {
    let doc = read_json(DATA);
    let mut worst = [0.0f64; 3];
    let mut worst_at = [String::new(), String::new(), String::new()];
    let mut n_cases = 0;
    for c in doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["model"] == model)
    {
        assert!(
            c["stable_sort"]
                .as_array()
                .unwrap()
                .iter()
                .all(|s| s == true),
            "{}: FLORIS's turbine order is not the stable one",
            c["name"]
        );
        let case = floris_input_case(c);
        let o = &c["outputs"];
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for k in 0..case.conditions.len() {
            case.set_condition(&mut ev, k).unwrap();
            let yaw = floats(&c["yaw_deg"][k]);
            ev.evaluate(&yaw, &mut r).unwrap();
            let power: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
            let p = max_rel(&power, &floats(&o["turbine_power_W"][k]), 1.0);
            assert!(p < 1e-9, "{} condition {k}: turbine power {p:e}", c["name"]);
            let points = sampled_points_of(&o["sampled_points_m"][k]);
            let mut u = vec![0.0; points.len()];
            ev.sample_points(&yaw, &points, &mut u).unwrap();
            let e = max_rel(&u, &floats(&o["sampled_u_mps"][k]), 1e-3);
            eprintln!("{} condition {k}: points {e:.2e}", c["name"]);
            worst[0] = worst[0].max(p);
            if e > worst[1] {
                worst[1] = e;
                worst_at[1] = format!("{} condition {k}", c["name"]);
            }
        }
        for hp in o["horizontal_plane"].as_array().unwrap() {
            let k = hp["condition"].as_u64().unwrap() as usize;
            case.set_condition(&mut ev, k).unwrap();
            let e = plane_error(&mut ev, &floats(&c["yaw_deg"][k]), hp);
            let held = case.farm.len() <= 2;
            eprintln!(
                "{} condition {k}: plane {e:.2e}{}",
                c["name"],
                if held {
                    ""
                } else {
                    " (FLORIS's row quirk: reported, not held)"
                }
            );
            if held && e > worst[2] {
                worst[2] = e;
                worst_at[2] = format!("{} condition {k}", c["name"]);
            }
        }
        n_cases += 1;
    }
    assert!(n_cases >= 4, "{model}: only {n_cases} cases");
    eprintln!("{model}: worst (power, points, plane) {worst:?}");
    assert!(
        worst[1] < TOL,
        "{model}: sampled points {:e} at {}",
        worst[1],
        worst_at[1]
    );
    assert!(
        worst[2] < TOL,
        "{model}: plane {:e} at {}",
        worst[2],
        worst_at[2]
    );
    worst
}

/// The points of one condition, `[point][xyz]`.
fn sampled_points_of(v: &serde_json::Value) -> Vec<[f64; 3]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = floats(p);
            [p[0], p[1], p[2]]
        })
        .collect()
}

#[test]
fn cc_flow_sampling_with_gch_matches_floris() {
    check_model("gch");
}

#[test]
fn cc_flow_sampling_without_gch_matches_floris() {
    check_model("classic");
}
