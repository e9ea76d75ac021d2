//! Bad input gives typed errors naming the reason.

use hinf_tune::{
    ControlLaw, Criterion, Options, Plant, Problem, Structure, SynthError, Tf, Weights,
};

fn grid() -> Vec<f64> {
    Problem::grid(1e-3, 1e3, 100)
}

fn lag() -> Plant {
    Plant::Tf(Tf::rational(&[1.0], &[1.0, 1.0]).unwrap())
}

fn ws_only(ws: Tf) -> Weights {
    Weights {
        ws: Some(ws),
        ..Weights::default()
    }
}

#[test]
fn no_weights() {
    let e = Problem::new(
        lag(),
        ControlLaw::Direct,
        Weights::default(),
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    );
    assert!(matches!(e, Err(SynthError::NoWeights)));
}

#[test]
fn unstable_weight() {
    let w = ws_only(Tf::rational(&[1.0], &[1.0, -0.1]).unwrap());
    let e = Problem::new(
        lag(),
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    );
    assert!(
        matches!(e, Err(SynthError::BadWeight { name: "ws", .. })),
        "{e:?}"
    );
}

#[test]
fn bad_grid() {
    let w = ws_only(Tf::rational(&[0.5, 1.0], &[1.0, 1e-4]).unwrap());
    let e = Problem::new(
        lag(),
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        vec![1.0, 0.5],
    );
    assert!(matches!(e, Err(SynthError::BadGrid(_))));
}

#[test]
fn no_stabilising_pi_exists() {
    // 1/(s² − 1) under PI: s³ + (Kp − 1)s + Ki lacks the s² term, so no PI stabilises it.
    let g = Plant::Tf(Tf::rational(&[1.0], &[1.0, 0.0, -1.0]).unwrap());
    let w = ws_only(Tf::rational(&[0.5, 1.0], &[1.0, 1e-4]).unwrap());
    let p = Problem::new(
        g,
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    assert!(matches!(
        p.synthesize(&Options::default()),
        Err(SynthError::NoStabilisingStart { .. })
    ));
}

#[test]
fn start_that_does_not_stabilise() {
    let w = ws_only(Tf::rational(&[0.5, 1.0], &[1.0, 1e-4]).unwrap());
    let p = Problem::new(
        lag(),
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    let opts = Options {
        start: Some(vec![-5.0, -1.0]),
        ..Options::default()
    };
    assert!(matches!(
        p.synthesize(&opts),
        Err(SynthError::StartNotStabilising { .. })
    ));
    let opts = Options {
        start: Some(vec![1.0]),
        ..Options::default()
    };
    assert!(matches!(
        p.synthesize(&opts),
        Err(SynthError::ParamCount {
            expected: 2,
            got: 1,
            ..
        })
    ));
}

#[test]
fn weights_that_make_the_problem_infeasible() {
    // W_S = 1/s demands S(0) = 0, which a proportional controller cannot give.
    let w = ws_only(Tf::rational(&[1.0], &[1.0, 0.0]).unwrap());
    let p_only = Structure::linear("p", vec!["kp".into()], vec![Tf::gain(1.0).unwrap()]);
    let p = Problem::new(
        lag(),
        ControlLaw::Direct,
        w.clone(),
        p_only,
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    let r = p.synthesize(&Options::default());
    assert!(matches!(r, Err(SynthError::Infeasible(_))), "{r:?}");
    // With integral action the same weight is fine.
    let p = Problem::new(
        lag(),
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    assert!(p.synthesize(&Options::default()).is_ok());
}

#[test]
fn wrong_loop_sign_finds_no_stabilising_start_for_negative_plant_with_rhp_zeros() {
    // The seed plant has G(0) < 0; designing as if u = K e must not silently return a result that
    // is unstable. Here a simple negative-gain lag with a RHP zero: −(1 − s)/(s + 1)².
    let g = Plant::Tf(Tf::rational(&[1.0, -1.0], &[1.0, 2.0, 1.0]).unwrap());
    let w = ws_only(Tf::rational(&[0.5, 0.1], &[1.0, 1e-5]).unwrap());
    let p = Problem::new(
        g.clone(),
        ControlLaw::Reversed,
        w.clone(),
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    let d = p.synthesize(&Options::default()).unwrap();
    assert!(p.is_stable(&d.params).unwrap());
    // Under the direct law the same numbers destabilise the loop.
    let q = Problem::new(
        g,
        ControlLaw::Direct,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid(),
    )
    .unwrap();
    assert!(!q.is_stable(&d.params).unwrap());
}
