//! The flow field's turbulence intensity at points (`FarmEvaluator::sample_ti_points`, FLORIS's
//! `sample_ti_at_points`) against FLORIS 4.7 on the reference set `scripts/gen_ti_points_refs.py`
//! wrote to `tests/data/ti_points_refs.json`: FLORIS's example input files for GCH, classic
//! Gauss, Jensen, TurbOPark-Gauss, `cc` and empirical Gauss, a yawed row of three and a yawed
//! 2 × 3 grid, on points around the rotors and along each wake (where the added TI's overlap and
//! reach switch on and off). The speeds at the same points are checked too.

mod common;

use common::*;
use floris_core::{FarmEvaluator, FarmResult};

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/ti_points_refs.json"
);

/// Per configuration: (worst TI error, worst relative speed error, points above ambient).
fn check(model: &str) -> (f64, f64, usize) {
    let doc = read_json(DATA);
    let (mut worst_ti, mut worst_u, mut raised, mut cases) = (0.0f64, 0.0f64, 0, 0);
    for c in doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["model"] == model)
    {
        let case = floris_input_case(c);
        let o = &c["outputs"];
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for k in 0..case.conditions.len() {
            let (yaw, _) = solve_condition_checking_power(&case, c, &mut ev, &mut r, k);
            let points = points_of(&o["sampled_points_m"][k]);
            let mut ti = vec![0.0; points.len()];
            ev.sample_ti_points(&yaw, &points, &mut ti).unwrap();
            let floris_ti = floats(&o["sampled_ti"][k]);
            let e_ti = max_abs(&ti, &floris_ti);
            let ambient = case.conditions[k].turbulence_intensity;
            raised += floris_ti.iter().filter(|&&t| t > ambient + 1e-6).count();
            let mut u = vec![0.0; points.len()];
            ev.sample_points(&yaw, &points, &mut u).unwrap();
            let e_u = max_rel(&u, &floats(&o["sampled_u_mps"][k]), 1e-3);
            eprintln!("{} condition {k}: TI {e_ti:.2e}, u {e_u:.2e}", c["name"]);
            worst_ti = worst_ti.max(e_ti);
            worst_u = worst_u.max(e_u);
        }
        cases += 1;
    }
    assert_eq!(cases, 2, "{model}: cases");
    eprintln!("{model}: worst TI {worst_ti:e}, u {worst_u:e}, {raised} points above ambient");
    assert!(worst_ti < 1e-12, "{model}: TI off FLORIS's by {worst_ti:e}");
    assert!(
        worst_u < 1e-10,
        "{model}: speed off FLORIS's by {worst_u:e}"
    );
    (worst_ti, worst_u, raised)
}

/// The wakes raise the TI at many points: the comparison is not of ambient values alone.
fn check_raised(model: &str) {
    let (_, _, raised) = check(model);
    assert!(raised > 50, "{model}: only {raised} points above ambient");
}

#[test]
fn gch_ti_at_points_matches_floris() {
    check_raised("gch");
}

#[test]
fn classic_gauss_ti_at_points_matches_floris() {
    check_raised("classic");
}

#[test]
fn jensen_ti_at_points_matches_floris() {
    check_raised("jensen");
}

/// FLORIS's turboparkgauss.yaml sets the turbulence model to `none`: ambient everywhere.
#[test]
fn turboparkgauss_ti_at_points_matches_floris() {
    let (_, _, raised) = check("turboparkgauss");
    assert_eq!(raised, 0);
}

#[test]
fn cc_ti_at_points_matches_floris() {
    check_raised("cc");
}

/// FLORIS's empirical Gauss flow solver keeps the ambient TI at every point.
#[test]
fn empirical_gauss_ti_at_points_is_ambient_as_in_floris() {
    let (_, _, raised) = check("empirical_gauss");
    assert_eq!(raised, 0);
}
