//! Reuse is exact: a solve restarted from a saved prefix, and a solve that re-solves only what
//! the changed yaws reach (`*_reusing_wakes`), give the same bits as a fresh solve, on random
//! layouts, wind directions, yaws and change points; the full brute-force enumeration (which
//! reuses every solve) finds the optimum a naive one finds, and so does Serial-Refine — for
//! every wake model the sequential solver runs ([`models`]: classic Gauss, GCH, whose solve
//! also carries the transverse velocities, GCH without them, Jensen, TurbOPark-Gauss, Jiménez,
//! fls/max, the cubature grid).

use floris_core::flow::{HeterogeneousDirection, HeterogeneousInflow, InterpMethod};
use floris_core::grid::RotorGrid;
use floris_core::optimize::{BruteForce, SerialRefine, YawBounds, brute_force, serial_refine};
use floris_core::wake::combination::CombinationModel;
use floris_core::wake::deflection::{DeflectionModel, jimenez::JimenezDeflection};
use floris_core::wake::velocity::{
    VelocityModel, jensen::JensenVelocityDeficit, turboparkgauss::TurboparkGaussVelocityDeficit,
};
use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};
use proptest::prelude::*;

const D: f64 = 178.3;

/// A random layout of `n` DTU 10 MW turbines at least 2 D apart, close enough to interact.
fn layout(n: std::ops::Range<usize>) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    n.prop_flat_map(|n| {
        proptest::collection::vec((0.0..2500.0f64, -500.0..500.0f64), n).prop_filter_map(
            "turbines too close",
            |pts| {
                for i in 0..pts.len() {
                    for j in i + 1..pts.len() {
                        if (pts[i].0 - pts[j].0).hypot(pts[i].1 - pts[j].1) < 2.0 * D {
                            return None;
                        }
                    }
                }
                Some((
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                ))
            },
        )
    })
}

/// A larger farm: a grid of `rows × cols` sites 4–8 D apart, each turbine moved up to 1 D
/// either way and about one site in five left empty, so that some wakes reach only part of it.
fn sparse_grid(
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (rows, cols, 4.0..8.0f64, 4.0..8.0f64).prop_flat_map(|(rows, cols, sx, sy)| {
        let site = (0.0..1.0f64, -D..D, -D..D);
        proptest::collection::vec(site, rows * cols).prop_map(move |sites| {
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for (s, &(keep, jx, jy)) in sites.iter().enumerate() {
                if keep < 0.2 {
                    continue;
                }
                xs.push((s / cols) as f64 * sx * D + jx);
                ys.push((s % cols) as f64 * sy * D + jy);
            }
            (xs, ys)
        })
    })
}

/// The yawable models of the sequential solver the properties draw from.
fn models() -> Vec<FarmModel> {
    let classic = FarmModel::default();
    let with = |f: &dyn Fn(&mut FarmModel)| {
        let mut m = classic;
        f(&mut m);
        m
    };
    vec![
        classic,
        FarmModel::gch(),
        with(&|m| {
            m.gch = floris_core::wake::gch::GchTerms {
                transverse_velocities: false,
                ..floris_core::wake::gch::GchTerms::ALL
            }
        }),
        with(&|m| {
            m.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
            m.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
        }),
        with(&|m| {
            m.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
            m.wake.combination = CombinationModel::Max;
        }),
        with(&|m| {
            m.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
            m.wake.combination = CombinationModel::Fls;
        }),
        with(&|m| {
            m.wake.velocity =
                VelocityModel::TurboparkGauss(TurboparkGaussVelocityDeficit::default());
            m.grid = RotorGrid::Cubature;
            m.turbine_grid_points = 4;
        }),
        with(&|m| {
            m.grid = RotorGrid::Cubature;
            m.turbine_grid_points = 3;
        }),
    ]
}

const N_MODELS: usize = 8;

fn evaluator(xs: Vec<f64>, ys: Vec<f64>, wind_direction_deg: f64, model: usize) -> FarmEvaluator {
    let farm = Farm::new(xs, ys, library::turbine("dtu_10MW").unwrap()).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &models()[model]).unwrap();
    ev.set_conditions(&FlowConditions {
        wind_direction_deg,
        ..FlowConditions::default()
    })
    .unwrap();
    ev
}

/// Downstream coordinate x' of each turbine (input order) under `ev`'s conditions.
fn downstream_m(ev: &FarmEvaluator) -> Vec<f64> {
    let farm = ev.farm();
    (0..farm.len())
        .map(|k| {
            ev.to_wind_frame(farm.layout_x_m()[k], farm.layout_y_m()[k])
                .0
        })
        .collect()
}

/// One step of a yaw sequence: new yaws for the turbines at or downstream of a turbine
/// (a lexicographic-enumeration step), for a random subset, a repeat, or a fresh plain solve.
#[derive(Debug, Clone)]
enum Step {
    FromTurbine(usize, Vec<f64>),
    Subset(Vec<bool>, Vec<f64>),
    Repeat,
    /// A plain `evaluate` at other yaws in between: it must discard the saved state.
    PlainEvaluate(Vec<f64>),
    /// New conditions in between.
    NewDirection(f64),
}

fn steps(n: usize) -> impl Strategy<Value = Vec<Step>> {
    let yaws = move || proptest::collection::vec(-35.0..35.0f64, n);
    let step = prop_oneof![
        6 => (0..n, yaws()).prop_map(|(k, y)| Step::FromTurbine(k, y)),
        2 => (proptest::collection::vec(any::<bool>(), n), yaws())
            .prop_map(|(m, y)| Step::Subset(m, y)),
        1 => Just(Step::Repeat),
        1 => yaws().prop_map(Step::PlainEvaluate),
        1 => (0.0..360.0f64).prop_map(Step::NewDirection),
    ];
    proptest::collection::vec(step, 1..40)
}

/// A heterogeneous inflow over a square around the farm, given at its four corners: speed
/// multipliers, direction offsets (deg), either or both.
#[derive(Debug, Clone, Default)]
struct Inflow {
    speed_multipliers: Option<Vec<f64>>,
    direction_offsets_deg: Option<Vec<f64>>,
}

/// Which reuse a sequence of solves takes.
#[derive(Debug, Clone, Copy)]
enum Reuse {
    Prefix,
    Wakes,
}

/// Solves along `steps` reusing `how`, each checked against a fresh solve bit for bit (the farm
/// power, or with `use_evaluate` every turbine's results) and the wake centres read after it,
/// under the heterogeneous `inflow` given.
#[allow(clippy::too_many_arguments)]
fn reused_solves_equal_fresh_solves(
    xs: Vec<f64>,
    ys: Vec<f64>,
    wd: f64,
    start_yaw: Vec<f64>,
    steps: Vec<Step>,
    use_evaluate: bool,
    model: usize,
    how: Reuse,
    inflow: Inflow,
) -> Result<(), TestCaseError> {
    let mut reuse = evaluator(xs.clone(), ys.clone(), wd, model);
    let mut fresh = evaluator(xs, ys, wd, model);
    let corners = || {
        (
            vec![-5000.0, 15000.0, -5000.0, 15000.0],
            vec![-5000.0, -5000.0, 15000.0, 15000.0],
        )
    };
    let c = FlowConditions {
        wind_direction_deg: wd,
        ..FlowConditions::default()
    };
    if let Some(offsets) = inflow.direction_offsets_deg {
        let (x, y) = corners();
        let field = std::sync::Arc::new(
            HeterogeneousDirection::new(x, y, vec![offsets], InterpMethod::Linear).unwrap(),
        );
        // Only where the model takes a direction field (the curved path refuses GCH terms).
        if reuse
            .set_heterogeneous_direction(Some((field.clone(), 0)))
            .is_ok()
        {
            fresh.set_heterogeneous_direction(Some((field, 0))).unwrap();
            for ev in [&mut reuse, &mut fresh] {
                ev.set_conditions(&c).unwrap();
            }
        }
    }
    if let Some(multipliers) = inflow.speed_multipliers {
        let (x, y) = corners();
        let map = std::sync::Arc::new(
            HeterogeneousInflow::new(x, y, None, vec![multipliers], InterpMethod::Linear).unwrap(),
        );
        for ev in [&mut reuse, &mut fresh] {
            ev.set_heterogeneous_inflow(Some((map.clone(), 0))).unwrap();
            ev.set_conditions(&c).unwrap();
        }
    }
    let (mut got, mut want) = (FarmResult::default(), FarmResult::default());
    let mut yaw = start_yaw;
    for step in std::iter::once(Step::Repeat).chain(steps) {
        match step {
            Step::FromTurbine(k, new) => {
                let x = downstream_m(&reuse);
                for j in 0..yaw.len() {
                    if x[j] >= x[k] {
                        yaw[j] = new[j];
                    }
                }
            }
            Step::Subset(mask, new) => {
                for j in 0..yaw.len() {
                    if mask[j] {
                        yaw[j] = new[j];
                    }
                }
            }
            Step::Repeat => {}
            Step::PlainEvaluate(other) => {
                reuse.evaluate(&other, &mut got).unwrap();
            }
            Step::NewDirection(wd) => {
                let c = FlowConditions {
                    wind_direction_deg: wd,
                    ..FlowConditions::default()
                };
                reuse.set_conditions(&c).unwrap();
                fresh.set_conditions(&c).unwrap();
            }
        }
        if use_evaluate {
            match how {
                Reuse::Prefix => reuse.evaluate_reusing_prefix(&yaw, &mut got).unwrap(),
                Reuse::Wakes => reuse.evaluate_reusing_wakes(&yaw, &mut got).unwrap(),
            }
            fresh.evaluate(&yaw, &mut want).unwrap();
            prop_assert_eq!(&got, &want, "yaw {:?}", &yaw);
        } else {
            let p = match how {
                Reuse::Prefix => reuse.farm_power_w_reusing_prefix(&yaw).unwrap(),
                Reuse::Wakes => reuse.farm_power_w_reusing_wakes(&yaw).unwrap(),
            };
            prop_assert_eq!(
                p.to_bits(),
                fresh.farm_power_w(&yaw).unwrap().to_bits(),
                "yaw {:?}",
                &yaw
            );
        }
        // The wake centres read the state a restored solve left.
        let c = reuse.wake_centre_from_model_m(0, 3.0 * D).unwrap();
        prop_assert_eq!(
            c.to_bits(),
            fresh
                .wake_centre_from_model_m(0, 3.0 * D)
                .unwrap()
                .to_bits()
        );
    }
    Ok(())
}

#[test]
fn the_model_list_is_complete() {
    assert_eq!(models().len(), N_MODELS);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every prefix-reusing solve equals a fresh solve bit for bit: the farm power, and
    /// (through `evaluate_reusing_prefix`) every turbine's results.
    #[test]
    fn restored_prefix_solves_equal_fresh_solves(
        ((xs, ys), wd, start_yaw, steps) in (layout(2..9), 0.0..360.0f64)
            .prop_flat_map(|(l, wd)| {
                let n = l.0.len();
                (Just(l), Just(wd), proptest::collection::vec(-35.0..35.0f64, n), steps(n))
            }),
        use_evaluate in any::<bool>(),
        model in 0..N_MODELS,
    ) {
        reused_solves_equal_fresh_solves(xs, ys, wd, start_yaw, steps, use_evaluate, model, Reuse::Prefix, Inflow::default())?;
    }

    /// Every solve that re-solves only what the changed yaws reach equals a fresh solve bit
    /// for bit, on farms as above and on larger, sparser ones where some wakes reach only part
    /// of the farm (up to 144 turbines: several of the blocks of 32 sorted rotors in which the
    /// solve looks for the rotors a wake may reach), with and without a heterogeneous inflow (and under GCH's transverse
    /// velocities and a heterogeneous wind direction, where it restarts from the prefix or
    /// solves afresh).
    #[test]
    fn reused_wakes_equal_fresh_solves(
        ((xs, ys), wd, start_yaw, steps) in prop_oneof![
            3 => layout(2..9),
            2 => sparse_grid(3..7, 3..8),
            1 => sparse_grid(8..13, 8..13),
        ]
            .prop_flat_map(|l| {
                let n = l.0.len();
                (Just(l), 0.0..360.0f64, proptest::collection::vec(-35.0..35.0f64, n), steps(n))
            }),
        use_evaluate in any::<bool>(),
        model in 0..N_MODELS,
        heterogeneous in proptest::option::of(proptest::collection::vec(0.8..1.2f64, 4)),
        direction in proptest::option::of(proptest::collection::vec(-10.0..10.0f64, 4)),
    ) {
        let inflow = Inflow { speed_multipliers: heterogeneous, direction_offsets_deg: direction };
        reused_solves_equal_fresh_solves(xs, ys, wd, start_yaw, steps, use_evaluate, model, Reuse::Wakes, inflow)?;
    }
    /// The full enumeration (every solve restarted from a saved prefix) finds the optimum of a
    /// naive enumeration with fresh solves, in the same lexicographic order (upstream turbine
    /// most significant), on random non-grid layouts, every turbine free; and separating the
    /// turbines that wake nobody gives the same optimum.
    #[test]
    fn full_enumeration_equals_naive_and_separated(
        (xs, ys) in layout(3..5),
        wd in 250.0..290.0f64,
        model in 0..N_MODELS,
    ) {
        let mut ev = evaluator(xs, ys, wd, model);
        let n = ev.farm().len();
        let settings = BruteForce {
            bounds_deg: YawBounds::Uniform([-30.0, 30.0]),
            step_deg: 10.0,
            separate_terminal_groups: false,
            ..BruteForce::default()
        };
        let full = brute_force(&mut ev, &settings).unwrap();
        prop_assert_eq!(full.evaluations, 7u64.pow(n as u32));

        // Naive: upstream turbine most significant, a fresh solve per combination.
        let x = downstream_m(&ev);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut fresh = ev.clone();
        let (mut best_w, mut best_yaw) = (f64::NEG_INFINITY, vec![0.0; n]);
        let mut yaw = vec![0.0; n];
        for idx in 0..full.evaluations {
            let mut rest = idx;
            for &k in order.iter().rev() {
                yaw[k] = -30.0 + 10.0 * (rest % 7) as f64;
                rest /= 7;
            }
            let p = fresh.farm_power_w(&yaw).unwrap();
            if p > best_w {
                best_w = p;
                best_yaw.copy_from_slice(&yaw);
            }
        }
        prop_assert_eq!(&full.yaw_deg, &best_yaw);
        prop_assert_eq!(full.farm_power_w.to_bits(), best_w.to_bits());

        let separated = brute_force(&mut ev, &BruteForce { separate_terminal_groups: true, ..settings }).unwrap();
        prop_assert_eq!(&separated.yaw_deg, &full.yaw_deg);
        prop_assert!(separated.evaluations < full.evaluations);
    }

    /// Serial-Refine (its candidates solved reusing the wakes, or the prefix under GCH's
    /// transverse velocities) finds the set-points of a naive Serial-Refine with a fresh solve
    /// per candidate, the same bits, on random layouts (small, and larger sparse grids),
    /// directions and models.
    #[test]
    fn serial_refine_equals_naive(
        (xs, ys) in prop_oneof![layout(2..9), sparse_grid(3..7, 3..8)],
        wd in 0.0..360.0f64,
        model in 0..N_MODELS,
    ) {
        let mut ev = evaluator(xs, ys, wd, model);
        let settings = SerialRefine {
            bounds_deg: YawBounds::Uniform([-25.0, 30.0]),
            ..SerialRefine::default()
        };
        let opt = serial_refine(&mut ev, &settings).unwrap();
        let (yaw, power) = naive_serial_refine(&mut ev.clone(), wd, [-25.0, 30.0], &settings.ny_passes);
        prop_assert_eq!(&opt.yaw_deg, &yaw);
        prop_assert_eq!(opt.farm_power_w.to_bits(), power.to_bits());
    }
}

/// FLORIS's `YawOptimizationSR` written out plainly (docs of `optimize::serial_refine`), every
/// candidate a fresh solve: the set-points and the farm power there.
fn naive_serial_refine(
    ev: &mut FarmEvaluator,
    wd: f64,
    [lo, hi]: [f64; 2],
    ny_passes: &[usize],
) -> (Vec<f64>, f64) {
    let farm = ev.farm().clone();
    let n = farm.len();
    let theta = (wd - 270.0) * std::f64::consts::PI / 180.0;
    let (s, c) = theta.sin_cos();
    let x: Vec<f64> = (0..n)
        .map(|k| c * farm.layout_x_m()[k] - s * farm.layout_y_m()[k])
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let linspace = |a: f64, b: f64, num: usize, i: usize| {
        if i == num - 1 {
            b
        } else {
            i as f64 * ((b - a) / (num - 1) as f64) + a
        }
    };
    let mut yaw = vec![0.0f64.clamp(lo, hi); n];
    let mut window = vec![[lo, hi]; n];
    let mut power = ev.farm_power_w(&yaw).unwrap();
    for (pass, &ny) in ny_passes.iter().enumerate() {
        for &k in &order {
            let (lb, ub) = (window[k][0], window[k][1]);
            let cands: Vec<f64> = if pass == 0 {
                (0..ny).map(|i| linspace(lb, ub, ny, i)).collect()
            } else {
                (0..=ny)
                    .filter(|&i| i != ny / 2)
                    .map(|i| linspace(lb, ub, ny + 1, i))
                    .collect()
            };
            let (mut best, mut best_power) = (0, f64::NEG_INFINITY);
            for (i, &cand) in cands.iter().enumerate() {
                let p = if (cand - yaw[k]).abs() < 0.01 {
                    power
                } else {
                    let mut trial = yaw.clone();
                    trial[k] = cand;
                    ev.farm_power_w(&trial).unwrap()
                };
                if p > best_power {
                    (best, best_power) = (i, p);
                }
            }
            if best_power > power {
                power = best_power;
                yaw[k] = cands[best];
                let dx = cands[1] - cands[0];
                window[k] = [
                    (yaw[k] - 0.5 * dx).clamp(lo, hi),
                    (yaw[k] + 0.5 * dx).clamp(lo, hi),
                ];
            }
        }
    }
    (yaw.clone(), ev.farm_power_w(&yaw).unwrap())
}
