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

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/gch_flow_refs.json");
/// Relative tolerance on the sampled speeds.
const TOL: f64 = 1e-10;

fn check_model(model: &str) -> [f64; 3] {
    check_flow_references(DATA, model, TOL, |_| true)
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
