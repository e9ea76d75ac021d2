//! Wake centres 3 D downstream in the paper's 3×3 case at FLORIS's optimum (26.6°, 24.0°, 0°).
//!
//! FLORIS 4.7's gauss deflection puts the yawed rows' wake centres at about −34 m; the paper's
//! −43.2 / −44.4 / −11.7 m are not FLORIS 4's numbers (they look like a deflection fed Ct
//! without the cos γ of FLORIS 4's thrust), so we check against FLORIS physics, not the paper.

use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};

fn paper_case() -> (Farm, Vec<f64>) {
    let t = library::turbine("dtu_10MW").unwrap();
    let d = t.rotor_diameter_m;
    let (mut x, mut y) = (vec![], vec![]);
    for ix in 0..3 {
        for iy in 0..3 {
            x.push(ix as f64 * 7.0 * d);
            y.push(iy as f64 * 5.0 * d);
        }
    }
    let yaw: Vec<f64> = (0..9).map(|k| [26.6, 24.0, 0.0][k / 3]).collect();
    (Farm::new(x, y, t).unwrap(), yaw)
}

#[test]
fn paper_case_wake_centres_at_3d_are_floris_minus_34_m() {
    let (farm, yaw) = paper_case();
    let d = farm.turbine(0).rotor_diameter_m;
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut r = FarmResult::default();
    ev.evaluate(&yaw, &mut r).unwrap();
    for k in 0..9 {
        let model = ev.wake_centre_from_model_m(k, 3.0 * d).unwrap();
        let flow = ev.wake_centre_from_flow_m(&yaw, k, 3.0 * d).unwrap();
        eprintln!(
            "turbine {k}: yaw {:5.1}  model {model:8.3} m  flow {flow:8.3} m",
            yaw[k]
        );
        match k / 3 {
            0 | 1 => assert!((-36.0..=-32.0).contains(&model), "turbine {k}: {model}"),
            _ => assert!(model.abs() < 1e-9, "unyawed turbine {k}: {model}"),
        }
        // The centroid of the sampled deficit agrees with the model centre to well under a
        // metre (the Gaussian is symmetric about the deflected centre; the ±3 D window trims
        // a little of one flank).
        if k / 3 == 0 {
            // An unwaked rotor: its own deficit in the flow is one Gaussian about the deflected
            // centre, so the sampled centroid is the model centre.
            assert!(
                (flow - model).abs() < 0.01,
                "turbine {k}: flow {flow} vs model {model}"
            );
        } else {
            // A waked rotor: with sum-of-squares superposition its own share of the deficit is
            // smaller where the upstream wakes (deflected toward −y') are strong, so the sampled
            // centroid lies on the +y' side of the model centre.
            assert!(
                flow > model + 1.0,
                "turbine {k}: flow {flow} vs model {model}"
            );
        }
    }
    // Far from the paper's −43.2 / −44.4 / −11.7 m: we follow FLORIS, not the paper.
    assert!(ev.wake_centre_from_model_m(0, 3.0 * d).unwrap() > -40.0);
}
