//! Issue 11's long-run check: the turbulent plant's time mean against its own steady model.
//!
//! `cargo run -p wake-dyn-sim --release --example meander_time_mean [seeds] [duration_s]`
//! (defaults 6 seeds × 3600 s). For each meander model ("wake_scale", the default, and
//! "point", the plant before issue 11) and seed, without any disturbance:
//!
//! - the time-averaged hub-height deficit profile 7 D behind a lone DTU 10 MW turbine: depth
//!   (peak) and width (second moment about the centroid) against the laminar (steady) one;
//! - the paper's 3×3 farm at BL (yaw 0) and at the FF yaw (27/24/0 by row): mean farm power
//!   over t ≥ 600 s against the laminar run (= FLORIS), and the FF gain.
//!
//! Prints a Markdown table (the figures in docs/validation.md).

use floris_core::{Farm, FlowConditions, Turbine};
use wake_dyn_sim::{Meander, SimConfig, Simulation, TurbulenceConfig};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");
const SPIN_UP_S: f64 = 600.0;
const FF_YAW_BY_ROW_DEG: [f64; 3] = [27.0, 24.0, 0.0];

fn turbine() -> Turbine {
    Turbine::from_floris_yaml_file(format!("{SHARED}/refs/floris/dtu10mw_floris.yaml"))
        .expect("DTU 10 MW turbine file")
}

fn flow() -> FlowConditions {
    FlowConditions {
        wind_speed_mps: 8.0,
        wind_direction_deg: 270.0,
        turbulence_intensity: 0.06,
        wind_shear: 0.12,
        ..FlowConditions::default()
    }
}

fn config(farm: Farm, yaw_deg: &[f64], meander: Option<Meander>) -> SimConfig {
    let mut c = SimConfig::new(farm, &flow()).expect("config");
    c.initial_yaw_deg = Some(yaw_deg.to_vec());
    // An optional third argument overrides the wake-scale filter (m), to see its effect.
    let filter = std::env::args()
        .nth(3)
        .map(|s| s.parse().expect("filter sigma (m)"));
    c.turbulence = meander.map(|meander| TurbulenceConfig {
        meander,
        meander_filter_sigma_m: filter,
        ..TurbulenceConfig::default()
    });
    c
}

/// One seed's results: BL and FF farm means, 7 D profile depth and width.
type SeedRun = (FarmMeans, FarmMeans, f64, f64);

/// Means over t ≥ SPIN_UP_S of the 3×3 farm: farm power (W), power per row (W), and the
/// power of the mean field: each turbine's power at its time-mean rotor speed and yaw (W).
struct FarmMeans {
    power_w: f64,
    row_power_w: [f64; 3],
    power_of_mean_field_w: f64,
}

fn farm_means(yaw_deg: &[f64], meander: Option<Meander>, seed: u64, duration_s: f64) -> FarmMeans {
    let farm = Farm::grid(3, 3, 7.0, 5.0, turbine()).expect("farm");
    let mut sim = Simulation::new(config(farm, yaw_deg, meander), seed).expect("sim");
    let (mut sum, mut n) = (0.0, 0usize);
    let (mut rows, mut speed, mut yaw) = ([0.0; 3], [0.0; 9], [0.0; 9]);
    for _ in 0..duration_s as usize {
        let m = sim.step(1.0, yaw_deg).expect("step");
        if m.time_s >= SPIN_UP_S {
            sum += m.farm_power_w;
            for (k, t) in m.turbines.iter().enumerate() {
                rows[k / 3] += t.power_w;
                speed[k] += t.rotor_average_velocity_mps;
                yaw[k] += t.yaw_deg;
            }
            n += 1;
        }
    }
    let nf = n as f64;
    let farm = sim.farm();
    let power_of_mean_field_w = (0..9)
        .map(|k| {
            farm.turbine(k)
                .operating_point(speed[k] / nf, (yaw[k] / nf).to_radians(), 1.225)
                .power_w
        })
        .sum();
    FarmMeans {
        power_w: sum / nf,
        row_power_w: rows.map(|r| r / nf),
        power_of_mean_field_w,
    }
}

/// Time-mean deficit fraction across the wind 7 D behind a lone turbine: (y, deficit).
fn profile(meander: Option<Meander>, seed: u64, duration_s: f64) -> Vec<(f64, f64)> {
    let t = turbine();
    let (d, z) = (t.rotor_diameter_m, t.hub_height_m);
    let farm = Farm::new(vec![0.0], vec![0.0], t).expect("farm");
    let mut sim = Simulation::new(config(farm, &[0.0], meander), seed).expect("sim");
    let ys: Vec<f64> = (-60..=60).map(|i| i as f64 * d / 20.0).collect();
    let mut sum = vec![0.0; ys.len()];
    let mut n = 0usize;
    for _ in 0..duration_s as usize {
        sim.step(1.0, &[0.0]).expect("step");
        if sim.time_s() < SPIN_UP_S {
            continue;
        }
        for (s, &y) in sum.iter_mut().zip(&ys) {
            let w = sim.wind_at_mps(7.0 * d, y, z);
            let a = sim.ambient_wind_at_mps(7.0 * d, y, z);
            *s += 1.0 - w[0].hypot(w[1]) / a[0].hypot(a[1]);
        }
        n += 1;
    }
    ys.into_iter()
        .zip(sum)
        .map(|(y, s)| (y, s / n as f64))
        .collect()
}

/// (depth, width): the peak and the second-moment width about the centroid.
fn depth_width(p: &[(f64, f64)]) -> (f64, f64) {
    let depth = p.iter().map(|&(_, d)| d).fold(0.0, f64::max);
    let m0: f64 = p.iter().map(|&(_, d)| d).sum();
    let c = p.iter().map(|&(y, d)| y * d).sum::<f64>() / m0;
    let m2 = p.iter().map(|&(y, d)| (y - c).powi(2) * d).sum::<f64>() / m0;
    (depth, m2.sqrt())
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).map_or(6, |s| s.parse().expect("seeds"));
    let duration_s: f64 = args
        .get(2)
        .map_or(3600.0, |s| s.parse().expect("duration_s"));
    let bl = [0.0; 9];
    let ff: Vec<f64> = (0..9).map(|k| FF_YAW_BY_ROW_DEG[k / 3]).collect();

    // Steady (laminar = FLORIS): the farm reaches it once the wakes have crossed the farm.
    let steady_bl_run = farm_means(&bl, None, 0, 1200.0);
    let steady_ff_run = farm_means(&ff, None, 0, 1200.0);
    let (steady_bl, steady_ff) = (steady_bl_run.power_w, steady_ff_run.power_w);
    let (steady_depth, steady_width) = depth_width(&profile(None, 0, SPIN_UP_S + 10.0));
    println!(
        "steady (laminar): BL {:.3} MW, FF {:.3} MW, FF gain {:+.2} %; 7 D profile depth {:.4}, width {:.1} m",
        steady_bl / 1e6,
        steady_ff / 1e6,
        100.0 * (steady_ff / steady_bl - 1.0),
        steady_depth,
        steady_width
    );
    println!();
    println!(
        "| meander | BL farm power (MW) | FF farm power (MW) | FF gain (%) | 7 D depth / steady | 7 D width / steady |"
    );
    println!("|---|---|---|---|---|---|");
    println!(
        "| steady model (laminar = FLORIS) | {:.3} | {:.3} | {:+.2} | 1 | 1 |",
        steady_bl / 1e6,
        steady_ff / 1e6,
        100.0 * (steady_ff / steady_bl - 1.0)
    );
    let mut details = Vec::new();
    for (name, meander) in [
        ("wake_scale", Meander::WakeScale),
        ("point", Meander::Point),
    ] {
        let runs: Vec<SeedRun> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..seeds)
                .map(|seed| {
                    let (bl, ff) = (&bl, &ff);
                    s.spawn(move || {
                        let b = farm_means(bl, Some(meander), seed, duration_s);
                        let f = farm_means(ff, Some(meander), seed, duration_s);
                        let (dep, wid) = depth_width(&profile(Some(meander), seed, duration_s));
                        (b, f, dep, wid)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("run"))
                .collect()
        });
        let col = |f: &dyn Fn(&SeedRun) -> f64| mean_std(&runs.iter().map(f).collect::<Vec<_>>());
        let (b, bs) = col(&|r| r.0.power_w / 1e6);
        let (f, fs) = col(&|r| r.1.power_w / 1e6);
        let (g, gs) = col(&|r| 100.0 * (r.1.power_w / r.0.power_w - 1.0));
        let (dep, deps) = col(&|r| r.2 / steady_depth);
        let (wid, wids) = col(&|r| r.3 / steady_width);
        println!(
            "| {name}, {seeds} seeds × {duration_s:.0} s | {b:.3} ± {bs:.3} ({:+.1} %) | {f:.3} ± {fs:.3} ({:+.1} %) | {g:+.2} ± {gs:.2} | {dep:.3} ± {deps:.3} | {wid:.3} ± {wids:.3} |",
            100.0 * (b * 1e6 / steady_bl - 1.0),
            100.0 * (f * 1e6 / steady_ff - 1.0),
        );
        details.push((name, runs));
    }
    println!();
    println!(
        "Per row, turbulent mean / steady, and the power of the mean field (each turbine at its"
    );
    println!("time-mean rotor speed and yaw) / steady: the rest is the cubic allowance.");
    println!();
    println!("| meander | case | row 1 | row 2 | row 3 | farm | power of the mean field |");
    println!("|---|---|---|---|---|---|---|");
    for (name, runs) in &details {
        for (case, steady, pick) in [
            ("BL", &steady_bl_run, 0usize),
            ("FF", &steady_ff_run, 1usize),
        ] {
            fn get(r: &SeedRun, pick: usize) -> &FarmMeans {
                if pick == 0 { &r.0 } else { &r.1 }
            }
            let ratio = |f: &dyn Fn(&FarmMeans) -> f64| {
                mean_std(
                    &runs
                        .iter()
                        .map(|r| f(get(r, pick)) / f(steady))
                        .collect::<Vec<_>>(),
                )
                .0
            };
            println!(
                "| {name} | {case} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                ratio(&|m| m.row_power_w[0]),
                ratio(&|m| m.row_power_w[1]),
                ratio(&|m| m.row_power_w[2]),
                ratio(&|m| m.power_w),
                ratio(&|m| m.power_of_mean_field_w),
            );
        }
    }
}
