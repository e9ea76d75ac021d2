//! Multi-model synthesis: one controller for a set of plants (`Problem::new_multi`). Checked
//! against the single-plant design, against each plant's own problem, against an analytic
//! trade-off (a plant and twice it) and against a derivative-free search.

mod common;

use common::{nelder_mead, seed_plant};
use hinf_tune::{
    ControlLaw, Criterion, Frd, FrequencyResponse, ModelError, Options, Plant, Problem, Structure,
    SynthError, Tf, Weights,
};
use proptest::prelude::*;

fn paper_weights() -> Weights {
    Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap()
}

/// A first-order lag with delay: gain/(τ s + 1)·e^{−s·delay}.
fn fopdt(gain: f64, tau_s: f64, delay_s: f64) -> Plant {
    Plant::Tf(Tf::new(&[gain], &[tau_s, 1.0], delay_s).unwrap())
}

/// Two models like wakesteer's identified front-row and second-row turbines (m/deg): a short
/// lag behind a long delay and a long lag behind a short one.
fn turbine_pair() -> Vec<Plant> {
    vec![fopdt(-0.75, 4.3, 34.8), fopdt(-1.02, 66.5, 13.0)]
}

fn problem(plants: Vec<Plant>, n: usize) -> Problem {
    Problem::new_multi(
        plants,
        ControlLaw::Reversed,
        paper_weights(),
        Structure::pi(),
        Criterion::Stacked,
        Problem::grid(1e-5, 1e2, n),
    )
    .unwrap()
}

fn single(plant: Plant, n: usize) -> Problem {
    Problem::new(
        plant,
        ControlLaw::Reversed,
        paper_weights(),
        Structure::pi(),
        Criterion::Stacked,
        Problem::grid(1e-5, 1e2, n),
    )
    .unwrap()
}

#[test]
fn a_set_of_one_plant_is_the_single_plant_design() {
    for plant in [Plant::Tf(seed_plant()), fopdt(-1.02, 66.5, 13.0)] {
        let a = single(plant.clone(), 200)
            .synthesize(&Options::default())
            .unwrap();
        let b = problem(vec![plant], 200)
            .synthesize(&Options::default())
            .unwrap();
        assert_eq!(a.params, b.params);
        assert_eq!(a.kappa.to_bits(), b.kappa.to_bits());
        assert_eq!(a.kappa_grid.to_bits(), b.kappa_grid.to_bits());
        assert_eq!(a.iterations, b.iterations);
        assert_eq!(a.margins, b.margins);
        assert_eq!(b.plant_kappa, vec![b.kappa]);
        assert_eq!(b.plant_margins, vec![b.margins]);
    }
}

/// The multi-model design on `plants`, checked against each plant's own problem.
fn check_pair(plants: Vec<Plant>, what: &str) {
    let multi = problem(plants.clone(), 200);
    let d = multi.synthesize(&Options::default()).unwrap();
    let singles: Vec<Problem> = plants.iter().map(|p| single(p.clone(), 200)).collect();
    let optima: Vec<f64> = singles
        .iter()
        .map(|p| p.synthesize(&Options::default()).unwrap().kappa)
        .collect();
    // Each plant's κ of the common PI, computed by that plant's own problem.
    let own: Vec<f64> = singles
        .iter()
        .map(|p| p.kappa(&d.params).unwrap())
        .collect();
    println!(
        "{what}: kp {:.6e} ki {:.6e} kappa {:.6} per plant {:?} (own problems {own:?}); single optima {optima:?}",
        d.params[0], d.params[1], d.kappa, d.plant_kappa
    );
    for (p, s) in singles.iter().enumerate() {
        assert!(
            s.is_stable(&d.params).unwrap(),
            "{what}: plant {p} unstable"
        );
        assert!(
            d.kappa >= optima[p] * (1.0 - 1e-6),
            "{what}: κ {} below plant {p}'s own optimum {}",
            d.kappa,
            optima[p]
        );
        // The design verifies on its refined grid (one frequency more), so a delay plant's
        // dense-grid peak may differ in the last digits.
        assert!(
            (d.plant_kappa[p] - own[p]).abs() <= 1e-9 * own[p],
            "{what}: plant {p}: {} vs its own problem's {}",
            d.plant_kappa[p],
            own[p]
        );
    }
    let max = d.plant_kappa.iter().copied().fold(0.0, f64::max);
    assert_eq!(d.kappa.to_bits(), max.to_bits(), "{what}: κ is not the max");
    // One PI for both costs something: it cannot reach the harder plant's optimum when the
    // optima differ, but it is not much worse than the harder plant alone.
    let hardest = optima.iter().copied().fold(0.0, f64::max);
    assert!(
        d.kappa < 1.5 * hardest,
        "{what}: κ {} vs {hardest}",
        d.kappa
    );

    // A derivative-free search on the max over plants of the grid κ (4× denser) from the
    // harder plant's optimum does not beat it.
    let dense = problem(plants, 800);
    let worst_start = singles
        .iter()
        .zip(&optima)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(p, _)| p.synthesize(&Options::default()).unwrap().params)
        .unwrap();
    let (x, _) = nelder_mead(&dense, [worst_start[0], worst_start[1]], 300);
    let fx = multi.kappa(&x).unwrap();
    println!(
        "{what}: Nelder-Mead kp {:.6e} ki {:.6e} kappa {fx:.6}",
        x[0], x[1]
    );
    assert!(
        fx >= d.kappa * (1.0 - 1e-4),
        "{what}: Nelder–Mead found κ {fx} < {} at {x:?}",
        d.kappa
    );
}

#[test]
fn two_delay_plants_kappa_is_the_max_over_plants_and_above_each_optimum() {
    check_pair(turbine_pair(), "turbine pair");
}

#[test]
fn two_rational_plants_kappa_is_the_max_over_plants_and_above_each_optimum() {
    // The seed plant and a slower, smaller copy: both verified by the Hamiltonian norm.
    let g = seed_plant();
    let h = g
        .scaled(0.6)
        .series(&Tf::rational(&[1.0], &[20.0, 1.0]).unwrap());
    check_pair(vec![Plant::Tf(g), Plant::Tf(h)], "seed pair");
}

/// G = 1/s under K = k with W_S = 1/s and W_T = cΩ s/(s + Ω), max of channels:
/// ‖W_S S‖∞ = 1/k (at ω = 0) and ‖W_T T‖∞ = c k Ω/(Ω + k) (at ω² = kΩ), so on {G, 2G} the
/// worst channels are 1/k (on G) and 2ckΩ/(Ω + 2k) (on 2G), equal at
/// k = (1 + √(1 + 2cΩ²))/(2cΩ); alone, G's optimum is k = (1 + √(1 + 4cΩ²))/(2cΩ).
#[test]
fn plant_and_twice_it_recover_the_analytic_trade_off() {
    let (c, om) = (0.25, 10.0);
    let weights = Weights {
        ws: Some(Tf::rational(&[1.0], &[1.0, 0.0]).unwrap()),
        wt: Some(Tf::rational(&[c * om, 0.0], &[1.0, om]).unwrap()),
        wu: None,
    };
    let g = Tf::rational(&[1.0], &[1.0, 0.0]).unwrap();
    let p_only = Structure::linear("p", vec!["kp".into()], vec![Tf::gain(1.0).unwrap()]);
    let make = |plants: Vec<Plant>| {
        Problem::new_multi(
            plants,
            ControlLaw::Direct,
            weights.clone(),
            p_only.clone(),
            Criterion::MaxOfChannels,
            Problem::grid(1e-4, 1e4, 200),
        )
        .unwrap()
    };
    let one = make(vec![Plant::Tf(g.clone())])
        .synthesize(&Options::default())
        .unwrap();
    let both = make(vec![Plant::Tf(g.clone()), Plant::Tf(g.scaled(2.0))])
        .synthesize(&Options::default())
        .unwrap();
    let k_one = (1.0 + (1.0 + 4.0 * c * om * om).sqrt()) / (2.0 * c * om);
    let k_both = (1.0 + (1.0 + 2.0 * c * om * om).sqrt()) / (2.0 * c * om);
    println!(
        "one plant: k {:.8} (analytic {k_one:.8}) kappa {:.8}; G and 2G: k {:.8} (analytic {k_both:.8}) kappa {:.8} per plant {:?}",
        one.params[0], one.kappa, both.params[0], both.kappa, both.plant_kappa
    );
    assert!((one.params[0] - k_one).abs() < 1e-4 * k_one);
    assert!((one.kappa - 1.0 / k_one).abs() < 1e-4 / k_one);
    assert!((both.params[0] - k_both).abs() < 1e-4 * k_both);
    assert!((both.kappa - 1.0 / k_both).abs() < 1e-4 / k_both);
    // The trade-off: both plants bind (G through S, 2G through T) at the same κ.
    for &kp in &both.plant_kappa {
        assert!(
            (kp - both.kappa).abs() < 1e-4 * both.kappa,
            "{:?}",
            both.plant_kappa
        );
    }
}

#[test]
fn empty_set_and_non_finite_plants_are_typed_errors() {
    let w = paper_weights();
    let e = Problem::new_multi(
        vec![],
        ControlLaw::Reversed,
        w.clone(),
        Structure::pi(),
        Criterion::Stacked,
        Problem::grid(1e-3, 1e2, 50),
    );
    assert!(matches!(e, Err(SynthError::NoPlants)), "{e:?}");
    // NaN cannot enter a plant: the models refuse it, naming the field and index.
    let e = Tf::new(&[-1.0], &[f64::NAN, 1.0], 5.0);
    assert!(
        matches!(
            e,
            Err(ModelError::NonFinite {
                field: "den",
                index: 0,
                value
            }) if value.is_nan()
        ),
        "{e:?}"
    );
    assert!(matches!(
        Frd::new(
            vec![1.0, 2.0],
            &[faer::c64::new(1.0, 0.0), faer::c64::new(f64::NAN, 0.0)]
        ),
        Err(ModelError::NonFinite {
            field: "response",
            index: 1,
            ..
        })
    ));
    // A valid model whose response overflows on the grid is refused by plant and frequency.
    let huge = Plant::Tf(Tf::rational(&[1e308, 1e308], &[1.0, 1.0]).unwrap());
    let grid = Problem::grid(1e-3, 1e2, 50);
    let first_bad = grid
        .iter()
        .copied()
        .find(|&w| !huge.response(w).norm().is_finite())
        .expect("the numerator overflows above ω ≈ 1");
    let e = Problem::new_multi(
        vec![fopdt(-1.0, 30.0, 5.0), huge],
        ControlLaw::Reversed,
        w,
        Structure::pi(),
        Criterion::Stacked,
        grid,
    );
    match e {
        Err(SynthError::NonFinitePlant {
            plant: 1,
            omega_rad_s,
            ..
        }) => assert_eq!(omega_rad_s, first_bad),
        other => panic!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// For any two lag-delay plants and any PI, the set's grid κ is the larger of the two
    /// plants' grid κ and the set is stable exactly when both loops are.
    #[test]
    fn set_kappa_is_the_max_and_stability_is_the_and(
        g in prop::array::uniform2(-2.0f64..-0.2),
        tau in prop::array::uniform2(1.0f64..100.0),
        delay in prop::array::uniform2(0.0f64..40.0),
        kp in 0.0f64..0.2,
        ki in 1e-4f64..0.05,
    ) {
        let plants: Vec<Plant> = (0..2).map(|i| fopdt(g[i], tau[i], delay[i])).collect();
        let multi = problem(plants.clone(), 60);
        let one: Vec<Problem> = plants.into_iter().map(|p| single(p, 60)).collect();
        let params = [kp, ki];
        let max = one[0].kappa_grid(&params).max(one[1].kappa_grid(&params));
        prop_assert_eq!(multi.kappa_grid(&params).to_bits(), max.to_bits());
        let both = one[0].is_stable(&params).unwrap() && one[1].is_stable(&params).unwrap();
        prop_assert_eq!(multi.is_stable(&params).unwrap(), both);
        let each = multi.plant_stability(&params).unwrap();
        prop_assert_eq!(each, vec![one[0].is_stable(&params).unwrap(), one[1].is_stable(&params).unwrap()]);
    }
}
