//! The seed problem: the paper's weights (W_S, W_U; no W_T) on the plant fitted to the paper's
//! Bode data, loop closed as u = −K e. The optimum is checked against a κ landscape and against
//! an independent derivative-free search on the exact κ; the paper's PI is scored, not targeted.

mod common;

use common::{nelder_mead, seed_plant};
use hinf_tune::{ControlLaw, Criterion, Frd, Options, Plant, Problem, Structure, Weights};

/// The paper's PI as printed (Kp = 3.94e-4, Ki = 0.0014).
const PAPER_PI: [f64; 2] = [3.94e-4, 0.0014];

fn seed_problem(plant: Plant, criterion: Criterion, n: usize) -> Problem {
    let w = Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap();
    Problem::new(
        plant,
        ControlLaw::Reversed,
        w,
        Structure::pi(),
        criterion,
        Problem::grid(1e-5, 1e2, n),
    )
    .unwrap()
}

#[test]
fn stacked_optimum_is_optimal_and_far_below_the_papers_pi() {
    let p = seed_problem(Plant::Tf(seed_plant()), Criterion::Stacked, 200);
    let d = p.synthesize(&Options::default()).unwrap();
    let [kp, ki] = [d.params[0], d.params[1]];
    println!(
        "stacked optimum: kp {kp:.6e} ki {ki:.6e} kappa {:.6} (grid {:.6}), {} iterations",
        d.kappa, d.kappa_grid, d.iterations
    );
    assert!(p.is_stable(&d.params).unwrap());
    assert!(
        (d.kappa - d.kappa_grid).abs() < 1e-4 * d.kappa,
        "grid and exact κ disagree"
    );

    // The paper's PI is stabilising but scores far worse on the stated criterion.
    let paper = p.kappa(&PAPER_PI).unwrap();
    println!("paper PI kappa {paper:.6}");
    assert!(p.is_stable(&PAPER_PI).unwrap());
    assert!(
        paper > 4.0 * d.kappa,
        "paper κ {paper} vs optimum {}",
        d.kappa
    );

    // Second method: Nelder–Mead from the paper's PI on a 4× denser grid reaches the same κ.
    let dense = seed_problem(Plant::Tf(seed_plant()), Criterion::Stacked, 800);
    let (x, fx) = nelder_mead(&dense, PAPER_PI, 400);
    let fx_exact = p.kappa(&x).unwrap();
    println!(
        "Nelder-Mead from the paper's PI: kp {:.6e} ki {:.6e} kappa {fx_exact:.6} (grid {fx:.6})",
        x[0], x[1]
    );
    assert!(
        fx_exact >= d.kappa * (1.0 - 1e-6),
        "Nelder–Mead found a better point {x:?}: {fx_exact}"
    );
    assert!(
        fx_exact <= d.kappa * (1.0 + 1e-3),
        "Nelder–Mead stalled at {fx_exact}"
    );
    assert!(
        (x[1] - ki).abs() < 0.01 * ki,
        "Ki differs: {} vs {ki}",
        x[1]
    );

    // Landscape: on the denser grid (a lower bound of the exact κ at each point), nothing in
    // a wide box around the optimum beats it.
    let kps: Vec<f64> = (0..41).map(|i| -kp + 5.0 * kp * i as f64 / 40.0).collect();
    let kis: Vec<f64> = (0..41)
        .map(|i| 0.1 * ki + 2.9 * ki * i as f64 / 40.0)
        .collect();
    let land = dense.landscape(&d.params, (0, 1), &kps, &kis).unwrap();
    let min = land.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    println!("landscape min {min:.6}");
    assert!(
        min >= d.kappa * (1.0 - 1e-3),
        "landscape holds κ {min} below the optimum {}",
        d.kappa
    );
}

#[test]
fn max_of_channels_optimum_is_below_stacked() {
    let plant = Plant::Tf(seed_plant());
    let stacked = seed_problem(plant.clone(), Criterion::Stacked, 200)
        .synthesize(&Options::default())
        .unwrap();
    let p = seed_problem(plant, Criterion::MaxOfChannels, 200);
    let d = p.synthesize(&Options::default()).unwrap();
    println!(
        "max optimum: kp {:.6e} ki {:.6e} kappa {:.6}; paper PI {:.6}",
        d.params[0],
        d.params[1],
        d.kappa,
        p.kappa(&PAPER_PI).unwrap()
    );
    // max_i ‖·‖ ≤ ‖stacked‖ for every controller, so the optimum can only be lower.
    assert!(d.kappa <= stacked.kappa * (1.0 + 1e-9));
    let dense = seed_problem(Plant::Tf(seed_plant()), Criterion::MaxOfChannels, 800);
    let (x, _) = nelder_mead(&dense, PAPER_PI, 400);
    let fx = p.kappa(&x).unwrap();
    assert!(
        fx >= d.kappa * (1.0 - 1e-6) && fx <= d.kappa * (1.0 + 1e-3),
        "Nelder–Mead {fx} vs {}",
        d.kappa
    );
}

#[test]
fn frd_design_matches_rational_design() {
    let data = common::seed_bode();
    let frd: Frd = data.to_frd();
    let p_frd = seed_problem(
        Plant::Frd {
            frd,
            unstable_poles: 0,
        },
        Criterion::Stacked,
        200,
    );
    let d_frd = p_frd.synthesize(&Options::default()).unwrap();
    let p_tf = seed_problem(Plant::Tf(seed_plant()), Criterion::Stacked, 200);
    let d_tf = p_tf.synthesize(&Options::default()).unwrap();
    // The FRD is interpolated between published points, so κ differs slightly; the FRD-designed
    // controller scored on the rational model is near-optimal.
    let cross = p_tf.kappa(&d_frd.params).unwrap();
    println!(
        "frd design {:?} kappa {:.6}; on the rational plant {cross:.6} vs {:.6}",
        d_frd.params, d_frd.kappa, d_tf.kappa
    );
    assert!((d_frd.kappa - d_tf.kappa).abs() < 0.01 * d_tf.kappa);
    assert!(cross < 1.01 * d_tf.kappa);
}
