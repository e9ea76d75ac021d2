//! Flow sampling under the Gauss-Curl Hybrid terms against FLORIS 4.7's
//! `full_flow_sequential_solver`, on the reference set `scripts/gen_gch_flow_refs.py` wrote to
//! `tests/data/gch_flow_refs.json`: a yawed 3-turbine row (three conditions; and on a 2×2
//! turbine grid, which FLORIS's flow solver re-solves on 3×3), a grid with turbines abreast, and
//! the row under a heterogeneous map (two shears), each with every GCH term on, each term alone
//! and each pair (so a failure names the term), plus the classic model as a check of the test.
//! Points (`sample_flow_at_points`, every condition), the hub-height plane
//! (`calculate_horizontal_plane`, FLORIS's planar grid) and the vertical planes
//! (`calculate_y_plane` at two y′, `calculate_cross_plane` 5 D behind the first rotor) are held
//! to 1e-10 relative, the planes' u, v and w (v and w relative to the plane's largest): the same
//! arithmetic as FLORIS's, so only rounding is left (it is < 1e-14 here).

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmResult};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/gch_flow_refs.json");
/// Relative tolerance on the sampled speeds.
const TOL: f64 = 1e-10;

/// Worst relative errors of one configuration: (turbine power, sampled points, planes); fails
/// after every case has been checked.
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
        let points = sampled_points(o);
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        let mut u = vec![0.0; points.len()];
        for k in 0..case.conditions.len() {
            case.set_condition(&mut ev, k).unwrap();
            let yaw = floats(&c["yaw_deg"][k]);
            ev.evaluate(&yaw, &mut r).unwrap();
            let power: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
            let p = max_rel(&power, &floats(&o["turbine_power_W"][k]), 1.0);
            assert!(p < 1e-9, "{} condition {k}: turbine power {p:e}", c["name"]);
            ev.sample_points(&yaw, &points, &mut u).unwrap();
            let e = max_rel(&u, &floats(&o["sampled_u_mps"][k]), 1e-3);
            eprintln!("{} condition {k}: points {e:.2e}", c["name"]);
            worst[0] = worst[0].max(p);
            if e > worst[1] {
                worst[1] = e;
                worst_at[1] = format!("{} condition {k}", c["name"]);
            }
        }
        let planes = o["horizontal_plane"].as_array().unwrap();
        for hp in planes
            .iter()
            .chain(o["vertical_planes"].as_array().unwrap())
        {
            let k = hp["condition"].as_u64().unwrap() as usize;
            case.set_condition(&mut ev, k).unwrap();
            let e = flow_plane_errors(&mut ev, &floats(&c["yaw_deg"][k]), hp);
            let what = hp["normal"].as_str().unwrap_or("z");
            eprintln!(
                "{} condition {k}: plane {what} (u, v, w) {:.2e} {:.2e} {:.2e}",
                c["name"], e[0], e[1], e[2]
            );
            let e = e.into_iter().fold(0.0, f64::max);
            if e > worst[2] {
                worst[2] = e;
                worst_at[2] = format!("{} condition {k} plane {what}", c["name"]);
            }
        }
        n_cases += 1;
    }
    assert!(n_cases >= 4, "{model}: only {n_cases} cases");
    eprintln!("{model}: worst (power, points, plane) {worst:?}");
    // Every case is checked before failing, so the message has the worst of all.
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

#[test]
fn gch_flow_sampling_matches_floris() {
    check_model("gch");
}

#[test]
fn secondary_steering_alone_flow_sampling_matches_floris() {
    check_model("steering");
}

#[test]
fn yaw_added_recovery_alone_flow_sampling_matches_floris() {
    check_model("recovery");
}

#[test]
fn transverse_velocities_alone_flow_sampling_matches_floris() {
    check_model("transverse");
}

// The pairs: the wake-added yaw reads the transverse velocities, the yaw-added mixing both.
#[test]
fn secondary_steering_with_transverse_velocities_flow_sampling_matches_floris() {
    check_model("steering_transverse");
}

#[test]
fn secondary_steering_with_yaw_added_recovery_flow_sampling_matches_floris() {
    check_model("steering_recovery");
}

#[test]
fn yaw_added_recovery_with_transverse_velocities_flow_sampling_matches_floris() {
    check_model("recovery_transverse");
}

#[test]
fn classic_flow_sampling_matches_floris() {
    check_model("classic");
}
