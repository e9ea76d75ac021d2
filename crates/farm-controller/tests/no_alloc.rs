//! `FarmController::step` allocates nothing, with dropouts and missing measurements too, nor
//! do the adaptive feedforward's `observe` and `update` (a counting global allocator in this
//! test binary, counting per thread so that the tests may run in parallel).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::optimizer::QuadraticFarm;
use common::synthetic::{Scenario, SyntheticFarm, model, no_observations};
use farm_controller::adapt::{AdaptiveConfig, AdaptiveFeedforward};

use farm_controller::{
    ConditionFilterConfig, ControllerConfig, FarmController, FeedbackConfig, FeedforwardConfig,
    Measurements, Mode, TurbineMeasurement, YawTable,
};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Allocations made by this thread so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the thread's counter may already be gone while the thread exits.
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
fn step_allocates_nothing() {
    let table = YawTable::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/two_turbines.json"
    ))
    .unwrap();
    let config = ControllerConfig {
        ts_s: 1.0,
        mode: Mode::FeedforwardFeedback,
        turbine_names: vec!["T1".into(), "T2".into()],
        baseline: Default::default(),
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Table {
            table: farm_controller::TableSource::InMemory,
            ti_interpolation: Default::default(),
        }),
        feedback: Some(FeedbackConfig {
            kp_deg_per_m: 0.1,
            ki_deg_per_m_s: 0.01,
            discretisation: Default::default(),
            anti_windup: Default::default(),
            dropout_timeout_s: 5.0,
            decay_time_s: 10.0,
        }),
        actuator: Default::default(),
        // The fixture changes branch between 270° (+30°) and 280° (−10°), where the directions
        // below pass: the branch lookup's hysteresis runs too.
        conditions: ConditionFilterConfig {
            branch_hysteresis_deg: Some(2.0),
            ..Default::default()
        },
        base_dir: None,
    };
    let mut c = FarmController::with_table(&config, table).unwrap();
    let mut m = Measurements {
        turbines: vec![
            TurbineMeasurement {
                wind_direction_deg: 270.0,
                wind_speed_mps: 8.0,
                turbulence_intensity: 0.06,
                nacelle_direction_deg: 270.0,
                wake_centre_m: Some(-30.0),
            };
            2
        ],
    };
    c.step(0.0, &m).unwrap();
    let before = allocations();
    for i in 1..500 {
        m.turbines[0].wind_direction_deg = 265.0 + (i % 21) as f64;
        m.turbines[1].wake_centre_m = if i % 7 < 3 { None } else { Some(-20.0) };
        // Lost sensors: held, then the farm's direction, and left out of the schedule.
        m.turbines[1].wind_direction_deg = if i % 13 < 8 { f64::NAN } else { 270.0 };
        m.turbines[0].wind_speed_mps = if i % 5 == 0 { f64::NAN } else { 8.0 };
        if i == 250 {
            c.set_mode(Mode::Feedforward).unwrap();
        }
        c.step(i as f64, &m).unwrap();
    }
    assert_eq!(allocations() - before, 0);
}

#[test]
fn adaptive_feedforward_allocates_nothing() {
    let config = AdaptiveConfig::default();
    let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
    let mut farm = SyntheticFarm::new(Scenario::three_by_three(), 3);
    let mut optimizer = QuadraticFarm::three_by_three();
    let mut obs = no_observations(9);
    let before = allocations();
    let mut applied = 0;
    // Long enough for the estimates to come into use and the yaws to be re-applied.
    for i in 0..(3.0 * config.estimator.forgetting_time_s) as usize {
        let t = i as f64;
        farm.observe(1.0, 4.0, 0.8, &mut obs);
        ffa.observe(t, &obs, &mut model).unwrap();
        if let Some(u) = ffa.update(t, 270.0, &mut optimizer).unwrap() {
            applied += usize::from(u.applied);
        }
    }
    assert_eq!(allocations() - before, 0);
    assert!(applied >= 2, "the test did not exercise a re-application");
}
