//! Hot paths allocate nothing once their buffers have grown: measuring a scan, corrupting it
//! with noise, and fitting it (warm and cold, N = 1 and 2).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use lidar_fit::{FitConfig, Fitter, Lidar, NoiseModel, ScanPattern};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Counts allocations made on the thread that asked for counting.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn measuring_and_fitting_allocate_nothing() {
    let pattern = ScanPattern::default_for_rotor(178.3).unwrap();
    let mut lidar = Lidar::new(Point3::new(0.0, 0.0, 119.0), 262.0, &pattern).unwrap();
    let field = |p: Point3<f64>| {
        let u = 8.0
            - 3.0 * (-0.5 * ((p.y - 30.0) / 50.0f64).powi(2)).exp()
            - 1.5 * (-0.5 * ((p.y + 160.0) / 40.0f64).powi(2)).exp();
        Vector3::new(u, 0.0, 0.0)
    };
    let noise = NoiseModel {
        sigma_mps: 0.1,
        dropout_probability: 0.05,
        cnr: None,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut v = vec![0.0; lidar.len()];
    let mut fitters: Vec<Fitter> = [(1, true), (2, true), (2, false)]
        .into_iter()
        .map(|(gaussians, warm_start)| {
            Fitter::new(FitConfig {
                gaussians,
                warm_start,
                ..FitConfig::for_rotor(178.3)
            })
            .unwrap()
        })
        .collect();
    // First pass grows every buffer.
    lidar.measure(field, &mut v).unwrap();
    for f in &mut fitters {
        f.fit_los(lidar.focus_points_lidar_m(), &v, 8.0).unwrap();
    }
    let n = allocations(|| {
        for k in 0..20 {
            lidar
                .set_pose(Point3::new(0.0, 0.0, 119.0), 262.0 + 0.1 * k as f64)
                .unwrap();
            lidar.measure(field, &mut v).unwrap();
            noise
                .apply(lidar.focal_distances_m(), &mut rng, &mut v)
                .unwrap();
            for f in &mut fitters {
                // Outcomes may vary with the noise; either way nothing is allocated.
                let _ = f.fit_los(lidar.focus_points_lidar_m(), &v, 8.0 - 0.1 * k as f64);
            }
        }
    });
    assert_eq!(n, 0, "allocations in the hot path");
}
