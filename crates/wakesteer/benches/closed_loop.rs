//! The pipeline's hot path: one closed-loop FF+FB run of the 3×3 study (simulator step, nine
//! lidar fits, controller step per second), 600 s of simulated time in turbulent inflow.

use criterion::{Criterion, criterion_group, criterion_main};
use farm_controller::PiGains;
use wakesteer::closed_loop::{RunSpec, Setup, run};
use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, FixedFeedforward};

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

fn bench(c: &mut Criterion) {
    let mut study = StudyConfig::from_path(STUDY).expect("study");
    study.simulation.end_time_s = 600.0;
    // The paper's feedforward and FLORIS's wake centres; the run does not need the optimiser.
    let setup = Setup {
        study,
        fixed: FixedFeedforward {
            yaw_deg: vec![27.0, 27.0, 27.0, 24.0, 24.0, 24.0, 0.0, 0.0, 0.0],
            wake_centre_m: vec![-34.5, -34.5, -34.5, -34.8, -34.8, -34.8, 0.0, 0.0, 0.0],
        },
        table: None,
        oracle_table: None,
        gains: PiGains {
            kp_deg_per_m: 5.6e-3,
            ki_deg_per_m_s: 9.0e-3,
        },
    };
    let spec = RunSpec {
        case: Case::FfFb,
        cross_wind_mps: 1.0,
        snapshots: false,
        estimate_all: true,
        estimates_from_s: 0.0,
    };
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    g.bench_function("3x3_ff_fb_600s_dt1", |b| {
        b.iter(|| run(&setup, spec, &|_| {}).expect("run").farm_power_w.len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
