//! The hot path allocates nothing: once conditions are set and the result buffer sized,
//! `evaluate` and `farm_power_w` make no heap allocation (counted by a wrapping allocator, per
//! thread, so that tests running in parallel do not count each other's allocations).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};

struct Counting;
thread_local! {
    // `const` initialisation: reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Heap allocations made so far by the calling thread.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the slot may already be gone while a thread shuts down.
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn evaluate_and_farm_power_do_not_allocate() {
    use floris_core::wake::deflection::{
        DeflectionModel, empirical_gauss::EmpiricalGaussDeflection,
    };
    use floris_core::wake::turbulence::{TurbulenceModel, wake_induced_mixing::WakeInducedMixing};
    use floris_core::wake::velocity::{
        VelocityModel, empirical_gauss::EmpiricalGaussVelocityDeficit,
    };
    let mut emgauss = FarmModel::default();
    emgauss.wake.velocity = VelocityModel::EmpiricalGauss(EmpiricalGaussVelocityDeficit::default());
    emgauss.wake.deflection = DeflectionModel::EmpiricalGauss(EmpiricalGaussDeflection::default());
    emgauss.wake.turbulence = TurbulenceModel::WakeInducedMixing(WakeInducedMixing::default());
    // The sequential solver and the empirical Gauss solver.
    for model in [FarmModel::default(), emgauss] {
        hot_path_does_not_allocate(&model);
    }
}

fn hot_path_does_not_allocate(model: &FarmModel) {
    let t = library::turbine("dtu_10MW").unwrap();
    let d = t.rotor_diameter_m;
    let x: Vec<f64> = (0..16).map(|k| (k / 4) as f64 * 6.0 * d).collect();
    let y: Vec<f64> = (0..16)
        .map(|k| (k % 4) as f64 * 4.0 * d + (k / 4) as f64 * 30.0)
        .collect();
    let farm = Farm::new(x, y, t).unwrap();
    let mut ev = FarmEvaluator::new(&farm, model).unwrap();
    ev.set_conditions(&FlowConditions {
        wind_direction_deg: 275.0,
        ..Default::default()
    })
    .unwrap();
    let mut out = FarmResult::default();
    let mut yaw = vec![0.0; 16];
    ev.evaluate(&yaw, &mut out).unwrap(); // sizes `out`
    let before = allocations();
    let mut total = 0.0;
    for step in 0..50 {
        yaw.iter_mut()
            .enumerate()
            .for_each(|(k, v)| *v = ((k + step) % 7) as f64 * 4.0 - 12.0);
        ev.evaluate(&yaw, &mut out).unwrap();
        total += ev.farm_power_w(&yaw).unwrap() - out.farm_power_w;
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "allocations in the hot path ({})",
        model.wake.name()
    );
    // Both paths agree exactly.
    assert_eq!(total, 0.0);
}

#[test]
fn prefix_reusing_solves_do_not_allocate_once_their_levels_are_seen() {
    reusing_solves_do_not_allocate_once_warm(false);
}

/// Nor do solves that re-solve only what a yaw reaches, once each rotor's list of wakes has
/// held its most.
#[test]
fn wake_reusing_solves_do_not_allocate_once_warm() {
    reusing_solves_do_not_allocate_once_warm(true);
}

/// A 3 × 3 farm swept twice through the same yaws by the prefix-reusing (or, with `wakes`,
/// the wake-reusing) methods: the second sweep allocates nothing and gives the same powers.
fn reusing_solves_do_not_allocate_once_warm(wakes: bool) {
    let t = library::turbine("dtu_10MW").unwrap();
    let d = t.rotor_diameter_m;
    let (mut x, mut y) = (vec![], vec![]);
    for k in 0..9 {
        x.push((k / 3) as f64 * 7.0 * d);
        y.push((k % 3) as f64 * 5.0 * d);
    }
    let farm = Farm::new(x, y, t).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut out = FarmResult::default();
    let power = |ev: &mut FarmEvaluator, yaw: &[f64]| {
        if wakes {
            ev.farm_power_w_reusing_wakes(yaw).unwrap()
        } else {
            ev.farm_power_w_reusing_prefix(yaw).unwrap()
        }
    };
    // A lexicographic sweep over the three rows' yaws (back row fastest), then single turbines
    // changing anywhere: restarts at every level.
    let sweep = |ev: &mut FarmEvaluator, out: &mut FarmResult| {
        let mut total = 0.0;
        let mut yaw = [0.0; 9];
        for idx in 0..5 * 5 * 5 {
            let row_yaw = [idx / 25, (idx / 5) % 5, idx % 5].map(|i| i as f64 * 10.0 - 20.0);
            for (k, v) in yaw.iter_mut().enumerate() {
                *v = row_yaw[k / 3];
            }
            total += power(ev, &yaw);
            if wakes {
                ev.evaluate_reusing_wakes(&yaw, out).unwrap();
            } else {
                ev.evaluate_reusing_prefix(&yaw, out).unwrap();
            }
            total -= out.farm_power_w;
        }
        for step in 0..50 {
            yaw[8 - step % 9] = (step % 5) as f64 * 3.0;
            total += power(ev, &yaw);
        }
        total
    };
    // The first sweep learns the restart levels (sizes the wake lists) once.
    let first = sweep(&mut ev, &mut out);
    let before = allocations();
    let second = sweep(&mut ev, &mut out);
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "allocations in the reusing path (wakes: {wakes})"
    );
    assert_eq!(second, first);
    // The counter does count this thread's allocations.
    drop(std::hint::black_box(vec![0u8; 8]));
    assert_eq!(allocations(), after + 1);
}

/// `cc` (with its GCH terms) and `turbopark` on their own solvers allocate nothing either
/// (turbopark's overlap table is allocated once per process, on first use, before counting).
#[test]
fn cc_and_turbopark_solves_do_not_allocate() {
    use floris_core::wake::gch::GchTerms;
    use floris_core::wake::velocity::{VelocityModel, cc, turbopark};
    let t = library::turbine("nrel_5MW").unwrap();
    let d = t.rotor_diameter_m;
    let x: Vec<f64> = (0..12).map(|k| (k / 3) as f64 * 6.0 * d).collect();
    let y: Vec<f64> = (0..12)
        .map(|k| (k % 3) as f64 * 3.0 * d + (k / 3) as f64 * 20.0)
        .collect();
    let farm = Farm::new(x, y, t).unwrap();
    let mut cc_model = FarmModel {
        gch: GchTerms::ALL,
        ..FarmModel::default()
    };
    cc_model.wake.velocity = VelocityModel::Cc(cc::CumulativeGaussCurlVelocityDeficit::default());
    let mut tp_model = FarmModel::default();
    tp_model.wake.velocity =
        VelocityModel::Turbopark(turbopark::TurbOParkVelocityDeficit::default());
    for model in [cc_model, tp_model] {
        let mut ev = FarmEvaluator::new(&farm, &model).unwrap();
        ev.set_conditions(&FlowConditions {
            wind_direction_deg: 272.0,
            ..Default::default()
        })
        .unwrap();
        let mut out = FarmResult::default();
        let mut yaw = vec![0.0; 12];
        ev.evaluate(&yaw, &mut out).unwrap();
        let before = allocations();
        for step in 0..20 {
            yaw.iter_mut()
                .enumerate()
                .for_each(|(k, v)| *v = ((k + step) % 5) as f64 * 5.0 - 10.0);
            ev.evaluate(&yaw, &mut out).unwrap();
            assert!(out.farm_power_w.is_finite() && out.farm_power_w > 0.0);
        }
        assert_eq!(
            allocations() - before,
            0,
            "{}: allocations in the hot path",
            model.wake.velocity.name()
        );
    }
}

#[test]
fn curved_wakes_do_not_allocate() {
    // A heterogeneous wind direction: the centrelines are traced in set_conditions, the solve
    // along them allocates nothing.
    use floris_core::flow::{HeterogeneousDirection, InterpMethod};
    let t = library::turbine("dtu_10MW").unwrap();
    let d = t.rotor_diameter_m;
    let x: Vec<f64> = (0..16).map(|k| (k / 4) as f64 * 6.0 * d).collect();
    let y: Vec<f64> = (0..16).map(|k| (k % 4) as f64 * 4.0 * d).collect();
    let farm = Farm::new(x, y, t).unwrap();
    let field = HeterogeneousDirection::new(
        vec![-5000.0, 9000.0, -5000.0, 9000.0],
        vec![-5000.0, -5000.0, 9000.0, 9000.0],
        vec![vec![-6.0, 10.0, -2.0, 14.0]],
        InterpMethod::Linear,
    )
    .unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_heterogeneous_direction(Some((std::sync::Arc::new(field), 0)))
        .unwrap();
    ev.set_conditions(&FlowConditions::default()).unwrap();
    let mut out = FarmResult::default();
    let mut yaw = vec![0.0; 16];
    ev.evaluate(&yaw, &mut out).unwrap();
    let before = allocations();
    for step in 0..20 {
        yaw.iter_mut()
            .enumerate()
            .for_each(|(k, v)| *v = ((k + step) % 7) as f64 * 4.0 - 12.0);
        ev.evaluate(&yaw, &mut out).unwrap();
        ev.farm_power_w(&yaw).unwrap();
    }
    assert_eq!(allocations() - before, 0, "allocations on the curved path");
}
