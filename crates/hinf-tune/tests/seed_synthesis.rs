//! The seed problem: the paper's weights on the fitted seed plant, loop closed as u = −K e.

use hinf_tune::{
    BodeData, ControlLaw, Criterion, Options, Plant, Problem, Structure, Weights, fit_rational,
};
use std::time::Instant;

const MAG: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_mag.csv"
);
const PHASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_phase.csv"
);

fn seed_problem(criterion: Criterion, n: usize) -> Problem {
    let data = BodeData::from_csv_pair(MAG, PHASE).unwrap();
    let g = fit_rational(&data, 2, 5).unwrap().tf;
    let w = Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap();
    Problem::new(
        Plant::Tf(g),
        ControlLaw::Reversed,
        w,
        Structure::pi(),
        criterion,
        Problem::grid(1e-5, 1e2, n),
    )
    .unwrap()
}

#[test]
fn seed_optimum_stacked() {
    let p = seed_problem(Criterion::Stacked, 200);
    let t = Instant::now();
    let d = p.synthesize(&Options::default()).unwrap();
    println!("{:?} in {:?}", d, t.elapsed());
    let paper = p.kappa(&[3.94e-4, 0.0014]).unwrap();
    println!("paper kappa {paper}");
}

#[test]
fn seed_optimum_max() {
    let p = seed_problem(Criterion::MaxOfChannels, 200);
    let d = p.synthesize(&Options::default()).unwrap();
    println!("{:?}", d);
}
