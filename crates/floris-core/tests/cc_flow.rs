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

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cc_flow_refs.json");
/// Relative tolerance on the sampled speeds: the same arithmetic as FLORIS's up to the order of
/// a few sums, so only rounding is left.
const TOL: f64 = 1e-10;

/// The planes of farms of more than two turbines are reported, not held: FLORIS's row quirk.
fn check_model(model: &str) -> [f64; 3] {
    check_flow_references(DATA, model, TOL, |n_turbines| n_turbines <= 2)
}

#[test]
fn cc_flow_sampling_with_gch_matches_floris() {
    check_model("gch");
}

#[test]
fn cc_flow_sampling_without_gch_matches_floris() {
    check_model("classic");
}
