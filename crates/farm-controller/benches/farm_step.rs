//! One farm step for 100 turbines (feedforward table + feedback, filtered conditions), the same
//! with 5 % of the wind sensors lost, and the table lookup alone. Target: a farm step ≤ 10 µs.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use farm_controller::{
    ConditionFilterConfig, Conditions, ControllerConfig, FarmController, FeedbackConfig,
    FeedforwardConfig, Measurements, Mode, TiInterpolation, TurbineMeasurement, YawTable,
    YawTableFile,
};

const N: usize = 100;

/// A full-circle table: 72 directions × 11 speeds × 3 TI × 100 turbines.
fn table() -> YawTable {
    let dirs: Vec<f64> = (0..72).map(|i| i as f64 * 5.0).collect();
    let speeds: Vec<f64> = (0..11).map(|i| 4.0 + i as f64).collect();
    let tis = vec![0.04, 0.08, 0.12];
    let names: Vec<String> = (0..N).map(|k| format!("T{k}")).collect();
    let cell = |i: usize, j: usize, l: usize, s: f64| -> Vec<f64> {
        (0..N)
            .map(|k| ((i + 3 * j + 5 * l + 7 * k) as f64 + s).sin() * 25.0)
            .collect()
    };
    let grid = |s: f64| -> Vec<Vec<Vec<Vec<f64>>>> {
        (0..dirs.len())
            .map(|i| {
                (0..speeds.len())
                    .map(|j| (0..tis.len()).map(|l| cell(i, j, l, s)).collect())
                    .collect()
            })
            .collect()
    };
    let power = vec![vec![vec![1e8; tis.len()]; speeds.len()]; dirs.len()];
    YawTableFile {
        format: "wakesteer-yaw-table".into(),
        version: 1,
        turbine_names: names,
        yaw_deg: grid(0.0),
        wake_centre_m: grid(1.0),
        farm_power_w: power.clone(),
        baseline_farm_power_w: power,
        wind_directions_deg: dirs,
        wind_speeds_mps: speeds,
        turbulence_intensities: tis,
        wake_centre_distance_m: 534.9,
        direction_std_deg: 0.0,
        continuity_tolerance_pct: None,
        node_method: None,
        provenance: serde_json::Value::Null,
    }
    .validate()
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let table = table();
    let config = ControllerConfig {
        ts_s: 1.0,
        mode: Mode::FeedforwardFeedback,
        turbine_names: table.turbine_names().to_vec(),
        baseline: Default::default(),
        disabled_turbines: vec![],
        feedforward: Some(FeedforwardConfig::Table {
            table: farm_controller::TableSource::InMemory,
            ti_interpolation: TiInterpolation::Linear,
        }),
        feedback: Some(FeedbackConfig {
            kp_deg_per_m: 3.94e-4,
            ki_deg_per_m_s: 0.0014,
            discretisation: Default::default(),
            anti_windup: Default::default(),
            dropout_timeout_s: 60.0,
            decay_time_s: 120.0,
        }),
        actuator: Default::default(),
        conditions: ConditionFilterConfig {
            time_constant_s: 30.0,
            hysteresis_deg: 0.0,
            ..Default::default()
        },
        base_dir: None,
    };
    let mut controller = FarmController::with_table(&config, table.clone()).unwrap();
    let mut m = Measurements {
        turbines: (0..N)
            .map(|k| TurbineMeasurement {
                wind_direction_deg: 268.0 + (k % 7) as f64,
                wind_speed_mps: 8.3,
                turbulence_intensity: 0.06,
                nacelle_direction_deg: 265.0,
                // Every tenth lidar drops out.
                wake_centre_m: (k % 10 != 0).then_some(-30.0 + k as f64 * 0.1),
            })
            .collect(),
    };
    let mut t = 0.0f64;
    c.bench_function("farm_step_100_turbines", |b| {
        b.iter(|| {
            t += 1.0;
            // The wind jitters so the schedule and the nacelles keep moving.
            m.turbines[0].wind_direction_deg = 268.0 + (t * 0.1).sin() * 3.0;
            let out = controller.step(t, black_box(&m)).unwrap();
            black_box(out.turbines[N - 1].nacelle_direction_deg)
        })
    });
    // The same with 5 % of the turbines' wind vanes and anemometers lost (held, then the
    // farm's direction; left out of the schedule).
    let mut lost = m.clone();
    for k in (3..N).step_by(20) {
        lost.turbines[k].wind_direction_deg = f64::NAN;
        lost.turbines[k].wind_speed_mps = f64::NAN;
    }
    c.bench_function("farm_step_100_turbines_5pct_wind_missing", |b| {
        b.iter(|| {
            t += 1.0;
            lost.turbines[0].wind_direction_deg = 268.0 + (t * 0.1).sin() * 3.0;
            let out = controller.step(t, black_box(&lost)).unwrap();
            black_box(out.turbines[N - 1].nacelle_direction_deg)
        })
    });
    let (mut yaw, mut wake) = (vec![0.0; N], vec![0.0; N]);
    let conditions = Conditions {
        wind_direction_deg: 357.3,
        wind_speed_mps: 8.3,
        turbulence_intensity: 0.07,
    };
    c.bench_function("table_lookup_100_turbines", |b| {
        b.iter(|| {
            table.interpolate_into(
                black_box(&conditions),
                TiInterpolation::Linear,
                &mut yaw,
                &mut wake,
            );
            black_box(yaw[N - 1])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
