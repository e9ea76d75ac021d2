//! The speed figures: the paper's 3×3 case for 3600 s at 1 s steps with all nine
//! lidars scanning at 1 Hz (target < 3.6 s, ≥ 1000× real time), and a 100-turbine farm
//! (target ≥ 20× real time), both with turbulence, on one core.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use floris_core::{Farm, FlowConditions, Turbine};
use wake_dyn_sim::{InflowEvent, LidarConfig, SimConfig, Simulation, TurbulenceConfig};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

fn grid_farm(columns: usize, rows: usize) -> Farm {
    let t = Turbine::from_floris_yaml_file(format!("{SHARED}/refs/floris/dtu10mw_floris.yaml"))
        .expect("DTU 10 MW turbine file");
    Farm::grid(columns, rows, 7.0, 5.0, t).expect("farm")
}

fn config(farm: Farm, lidars: bool) -> SimConfig {
    let flow = FlowConditions {
        wind_speed_mps: 8.0,
        wind_direction_deg: 270.0,
        turbulence_intensity: 0.06,
        wind_shear: 0.12,
        ..FlowConditions::default()
    };
    let mut c = SimConfig::new(farm, &flow).expect("config");
    c.turbulence = Some(TurbulenceConfig::default());
    c.events = vec![InflowEvent::cross_wind(1000.0, 1.0)];
    if lidars {
        c.lidar = Some(LidarConfig::default());
    }
    c
}

/// Builds and runs a whole simulation (construction, including the turbulence FFT, counts).
fn simulate(config: &SimConfig, duration_s: f64) -> f64 {
    let n = config.farm.len();
    let yaw = vec![0.0; n];
    let mut sim = Simulation::new(config.clone(), 7).expect("simulation");
    let mut energy = 0.0;
    for _ in 0..duration_s as usize {
        energy += sim.step(1.0, &yaw).expect("step").farm_power_w;
    }
    energy
}

fn bench(c: &mut Criterion) {
    let paper = config(grid_farm(3, 3), true);
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    g.bench_function("3x3_lidars_3600s_dt1", |b| {
        b.iter(|| simulate(&paper, 3600.0))
    });
    // The 100-turbine farm once its wakes span it (1800 s warm-up, not timed): 300 s of steps.
    for (name, lidars) in [
        ("10x10_no_lidar_300s_dt1_warm", false),
        ("10x10_lidars_300s_dt1_warm", true),
    ] {
        let c = config(grid_farm(10, 10), lidars);
        let mut warm = Simulation::new(c, 7).expect("simulation");
        let yaw = vec![0.0; 100];
        for _ in 0..1800 {
            warm.step(1.0, &yaw).expect("step");
        }
        g.bench_function(name, |b| {
            b.iter_batched(
                || warm.clone(),
                |mut sim| {
                    for _ in 0..300 {
                        sim.step(1.0, &yaw).expect("step");
                    }
                    sim.measurements().farm_power_w
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
