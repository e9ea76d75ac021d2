//! The hot path allocates nothing: once conditions are set and the result buffer sized,
//! `evaluate` and `farm_power_w` make no heap allocation (counted by a wrapping allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use floris_core::{Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, library};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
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
    let t = library::turbine("dtu_10MW").unwrap();
    let d = t.rotor_diameter_m;
    let x: Vec<f64> = (0..16).map(|k| (k / 4) as f64 * 6.0 * d).collect();
    let y: Vec<f64> = (0..16)
        .map(|k| (k % 4) as f64 * 4.0 * d + (k / 4) as f64 * 30.0)
        .collect();
    let farm = Farm::new(x, y, t).unwrap();
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    ev.set_conditions(&FlowConditions {
        wind_direction_deg: 275.0,
        ..Default::default()
    })
    .unwrap();
    let mut out = FarmResult::default();
    let mut yaw = vec![0.0; 16];
    ev.evaluate(&yaw, &mut out).unwrap(); // sizes `out`
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut total = 0.0;
    for step in 0..50 {
        yaw.iter_mut()
            .enumerate()
            .for_each(|(k, v)| *v = ((k + step) % 7) as f64 * 4.0 - 12.0);
        ev.evaluate(&yaw, &mut out).unwrap();
        total += ev.farm_power_w(&yaw).unwrap() - out.farm_power_w;
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations in the hot path");
    // Both paths agree exactly.
    assert_eq!(total, 0.0);
}
