//! Hot paths: a PI synthesis on a 200-point grid (the seed problem), a two-plant PI synthesis
//! (multi-model) and the H∞ norm of a 10-state system.

use criterion::{Criterion, criterion_group, criterion_main};
use faer::c64;
use hinf_tune::{
    BodeData, ControlLaw, Criterion as Kappa, Options, Plant, Problem, Structure, Tf, Weights,
    fit_rational, hinf_norm_tf,
};
use std::hint::black_box;

const MAG: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_mag.csv"
);
const PHASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_phase.csv"
);

fn bench(c: &mut Criterion) {
    let g = fit_rational(&BodeData::from_csv_pair(MAG, PHASE).unwrap(), 2, 5)
        .unwrap()
        .tf;
    let w = Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap();
    let p = Problem::new(
        Plant::Tf(g),
        ControlLaw::Reversed,
        w,
        Structure::pi(),
        Kappa::Stacked,
        Problem::grid(1e-5, 1e2, 200),
    )
    .unwrap();
    c.bench_function("pi_synthesis_seed_200pt", |b| {
        b.iter(|| black_box(p.synthesize(&Options::default()).unwrap()))
    });
    let start = p.stabilising_start().unwrap();
    let opts = Options {
        start: Some(start),
        ..Options::default()
    };
    c.bench_function("pi_synthesis_seed_200pt_given_start", |b| {
        b.iter(|| black_box(p.synthesize(&opts).unwrap()))
    });

    // One PI for two plants (a first-row and a second-row turbine's identified FOPDT models,
    // m/deg), as `wakesteer design` with `plants = "per_turbine"`: delay plants, so every
    // stability test is a Nyquist count and κ is verified on the dense grid.
    let pair = vec![
        Plant::Tf(Tf::new(&[-0.75], &[4.3, 1.0], 34.8).unwrap()),
        Plant::Tf(Tf::new(&[-1.02], &[66.5, 1.0], 13.0).unwrap()),
    ];
    let two = Problem::new_multi(
        pair,
        ControlLaw::Reversed,
        Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap(),
        Structure::pi(),
        Kappa::Stacked,
        Problem::grid(1e-5, 1e2, 200),
    )
    .unwrap();
    c.bench_function("pi_synthesis_two_plants_200pt", |b| {
        b.iter(|| black_box(two.synthesize(&Options::default()).unwrap()))
    });

    // 10 states: five lightly to moderately damped modes and four zeros.
    let poles: Vec<c64> = [(0.05, 1.0), (0.2, 3.0), (0.1, 7.0), (0.5, 12.0), (1.0, 0.5)]
        .iter()
        .flat_map(|&(re, im)| [c64::new(-re, im), c64::new(-re, -im)])
        .collect();
    let zeros: Vec<c64> = [(0.3, 2.0), (-0.4, 5.0)]
        .iter()
        .flat_map(|&(re, im)| [c64::new(re, im), c64::new(re, -im)])
        .collect();
    let g10 = Tf::rational(
        &hinf_tune::poly::from_roots(&zeros),
        &hinf_tune::poly::from_roots(&poles),
    )
    .unwrap();
    assert_eq!(g10.order(), 10);
    c.bench_function("hinf_norm_10_states", |b| {
        b.iter(|| black_box(hinf_norm_tf(black_box(&g10)).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
