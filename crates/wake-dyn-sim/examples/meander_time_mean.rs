//! Issue 11's long-run check: the turbulent plant's time mean against its own steady model.
//!
//! `cargo run -p wake-dyn-sim --release --example meander_time_mean [seeds] [duration_s]
//! [filter_sigma_m]` (defaults 6 seeds × 3600 s, the derived filter). For each meander model
//! ("wake_scale", the default, and "point", the plant before issue 11) and seed, without any
//! disturbance, means over t ≥ 600 s (the measurements are `wake_dyn_sim::diagnostics`, the
//! ones the short tests in `tests/turbulent.rs` use):
//!
//! - 7 D behind a lone DTU 10 MW turbine: the time-averaged hub-height deficit profile's depth
//!   and width against the laminar (steady) one, and the realised meander of its chain at
//!   3/5/7 D (std of the centreline's lateral position) against the σ_m(x) the meandering
//!   frame subtracts;
//! - the paper's 3×3 farm at BL (yaw 0) and at the FF yaw (27/24/0 by row), against the
//!   laminar run (= FLORIS): (a) the power of the time-mean field (FLORIS's rotor average and
//!   operation model on the time-mean wind at each rotor point), (b) the cubic allowance, mean
//!   power / power of the mean field, and (c) the FF gain, per row and for the farm.
//!
//! Prints Markdown tables (the figures in docs/validation.md); ± is the std over seeds.

use floris_core::{Farm, FlowConditions, Turbine};
use wake_dyn_sim::diagnostics::{ChainMeander, FarmMeans, ProfileProbe};
use wake_dyn_sim::{Meander, SimConfig, Simulation, TurbulenceConfig};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");
const SPIN_UP_S: f64 = 600.0;
const FF_YAW_BY_ROW_DEG: [f64; 3] = [27.0, 24.0, 0.0];
/// Distances of the meander probe, in rotor diameters.
const MEANDER_AT_D: [f64; 3] = [3.0, 5.0, 7.0];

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

/// Per turbine over t ≥ SPIN_UP_S: (mean power, power of the mean field) (W).
struct FarmRun {
    power_w: Vec<f64>,
    mean_field_w: Vec<f64>,
}

impl FarmRun {
    fn farm(v: &[f64]) -> f64 {
        v.iter().sum()
    }
    fn row(v: &[f64], row: usize) -> f64 {
        v[3 * row..3 * row + 3].iter().sum()
    }
}

fn farm_run(yaw_deg: &[f64], meander: Option<Meander>, seed: u64, duration_s: f64) -> FarmRun {
    let farm = Farm::grid(3, 3, 7.0, 5.0, turbine()).expect("farm");
    let mut sim = Simulation::new(config(farm, yaw_deg, meander), seed).expect("sim");
    let mut means = FarmMeans::new(&sim);
    while sim.time_s() < duration_s {
        sim.step(1.0, yaw_deg).expect("step");
        if sim.time_s() >= SPIN_UP_S {
            means.record(&sim);
        }
    }
    FarmRun {
        power_w: means.power_w(),
        mean_field_w: means.power_of_mean_field_w(&sim),
    }
}

/// The lone turbine: 7 D (depth, width), and at MEANDER_AT_D the realised and derived σ_m (m).
struct LoneRun {
    depth: f64,
    width_m: f64,
    realised_m: Vec<f64>,
    derived_m: Vec<f64>,
}

fn lone_run(meander: Option<Meander>, seed: u64, duration_s: f64) -> LoneRun {
    let t = turbine();
    let d = t.rotor_diameter_m;
    let farm = Farm::new(vec![0.0], vec![0.0], t).expect("farm");
    let mut sim = Simulation::new(config(farm, &[0.0], meander), seed).expect("sim");
    let distances: Vec<f64> = MEANDER_AT_D.iter().map(|x| x * d).collect();
    let mut probe = ProfileProbe::behind(&sim, 0, 7.0 * d, 3.0 * d, 121);
    let mut chain = ChainMeander::new(&sim, 0, &distances);
    while sim.time_s() < duration_s {
        sim.step(1.0, &[0.0]).expect("step");
        if sim.time_s() >= SPIN_UP_S {
            probe.record(&sim);
            chain.record(&sim);
        }
    }
    let (depth, width_m) = probe.depth_width();
    LoneRun {
        depth,
        width_m,
        realised_m: chain.std_m(),
        derived_m: distances
            .iter()
            .map(|&x| sim.meander_profile().map_or(0.0, |p| p.sigma_m(x)))
            .collect(),
    }
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

fn pct(x: f64) -> f64 {
    100.0 * (x - 1.0)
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
    let steady_bl = farm_run(&bl, None, 0, 1200.0);
    let steady_ff = farm_run(&ff, None, 0, 1200.0);
    let steady_lone = lone_run(None, 0, SPIN_UP_S + 10.0);
    let (sb, sf) = (
        FarmRun::farm(&steady_bl.power_w),
        FarmRun::farm(&steady_ff.power_w),
    );
    let steady_gain = pct(sf / sb);
    println!(
        "steady (laminar): BL {:.3} MW, FF {:.3} MW, FF gain {steady_gain:+.2} %; 7 D profile \
         depth {:.4}, width {:.1} m",
        sb / 1e6,
        sf / 1e6,
        steady_lone.depth,
        steady_lone.width_m
    );

    let mut results = Vec::new();
    for (name, meander) in [
        ("wake_scale", Meander::WakeScale),
        ("point", Meander::Point),
    ] {
        let runs: Vec<(FarmRun, FarmRun, LoneRun)> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..seeds)
                .map(|seed| {
                    let (bl, ff) = (&bl, &ff);
                    s.spawn(move || {
                        (
                            farm_run(bl, Some(meander), seed, duration_s),
                            farm_run(ff, Some(meander), seed, duration_s),
                            lone_run(Some(meander), seed, duration_s),
                        )
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("run"))
                .collect()
        });
        results.push((name, runs));
    }
    let col = |runs: &[(FarmRun, FarmRun, LoneRun)],
               f: &dyn Fn(&(FarmRun, FarmRun, LoneRun)) -> f64| {
        mean_std(&runs.iter().map(f).collect::<Vec<_>>())
    };

    println!();
    println!(
        "{seeds} seeds × {duration_s:.0} s, means over t ≥ {SPIN_UP_S:.0} s; ± = std over seeds."
    );
    println!();
    println!(
        "| plant | BL farm power (MW) | FF farm power (MW) | FF gain (%) | BL power of the mean field / steady | FF power of the mean field / steady | FF gain of the mean fields (%) | 7 D depth / steady | 7 D width / steady |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| steady model (laminar = FLORIS) | {:.3} | {:.3} | {steady_gain:+.2} | 1 | 1 | {steady_gain:+.2} | 1 | 1 |",
        sb / 1e6,
        sf / 1e6
    );
    for (name, runs) in &results {
        let (b, bs) = col(runs, &|r| FarmRun::farm(&r.0.power_w) / 1e6);
        let (f, fs) = col(runs, &|r| FarmRun::farm(&r.1.power_w) / 1e6);
        let (g, gs) = col(runs, &|r| {
            pct(FarmRun::farm(&r.1.power_w) / FarmRun::farm(&r.0.power_w))
        });
        let (bm, bms) = col(runs, &|r| FarmRun::farm(&r.0.mean_field_w) / sb);
        let (fm, fms) = col(runs, &|r| FarmRun::farm(&r.1.mean_field_w) / sf);
        let (gm, gms) = col(runs, &|r| {
            pct(FarmRun::farm(&r.1.mean_field_w) / FarmRun::farm(&r.0.mean_field_w))
        });
        let (dep, deps) = col(runs, &|r| r.2.depth / steady_lone.depth);
        let (wid, wids) = col(runs, &|r| r.2.width_m / steady_lone.width_m);
        println!(
            "| {name} | {b:.3} ± {bs:.3} ({:+.1} %) | {f:.3} ± {fs:.3} ({:+.1} %) | {g:+.2} ± {gs:.2} | {bm:.3} ± {bms:.3} | {fm:.3} ± {fms:.3} | {gm:+.2} ± {gms:.2} | {dep:.3} ± {deps:.3} | {wid:.3} ± {wids:.3} |",
            pct(b * 1e6 / sb),
            pct(f * 1e6 / sf),
        );
    }

    println!();
    println!(
        "Per row: (a) power of the time-mean field / steady, (b) the cubic allowance = mean power / power of the mean field, and mean power / steady = (a)·(b)."
    );
    println!();
    println!(
        "| plant | case | row | (a) mean field / steady | (b) allowance | mean power / steady |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, runs) in &results {
        for (case, steady, pick) in [("BL", &steady_bl, 0usize), ("FF", &steady_ff, 1usize)] {
            let get = |r: &(FarmRun, FarmRun, LoneRun)| -> (Vec<f64>, Vec<f64>) {
                let fr = if pick == 0 { &r.0 } else { &r.1 };
                (fr.power_w.clone(), fr.mean_field_w.clone())
            };
            for row in 0..4 {
                let part = |v: &[f64]| {
                    if row == 3 {
                        FarmRun::farm(v)
                    } else {
                        FarmRun::row(v, row)
                    }
                };
                let s = part(&steady.power_w);
                let (a, as_) = col(runs, &|r| part(&get(r).1) / s);
                let (b, bs) = col(runs, &|r| part(&get(r).0) / part(&get(r).1));
                let (m, ms) = col(runs, &|r| part(&get(r).0) / s);
                let label = if row == 3 {
                    "farm".to_string()
                } else {
                    format!("{}", row + 1)
                };
                println!(
                    "| {name} | {case} | {label} | {a:.3} ± {as_:.3} | {b:.3} ± {bs:.3} | {m:.3} ± {ms:.3} |"
                );
            }
        }
    }

    println!();
    println!(
        "Realised meander of the lone turbine's chain (std of its centreline's lateral position) against the derived σ_m(x):"
    );
    println!();
    println!("| plant | x | realised (m) | derived σ_m (m) | realised / derived |");
    println!("|---|---|---|---|---|");
    for (name, runs) in &results {
        for (i, x) in MEANDER_AT_D.iter().enumerate() {
            let (r, rs) = col(runs, &|r| r.2.realised_m[i]);
            let (dm, dms) = col(runs, &|r| r.2.derived_m[i]);
            // The ratio of the seed-mean variances: the mean wake's width² is σ_i² + realised².
            let rv = runs.iter().map(|r| r.2.realised_m[i].powi(2)).sum::<f64>();
            let dv = runs.iter().map(|r| r.2.derived_m[i].powi(2)).sum::<f64>();
            if dv > 0.0 {
                println!(
                    "| {name} | {x} D | {r:.1} ± {rs:.1} | {dm:.1} ± {dms:.1} | {:.3} |",
                    (rv / dv).sqrt()
                );
            } else {
                // The point plant subtracts no meander.
                println!("| {name} | {x} D | {r:.1} ± {rs:.1} | – | – |");
            }
        }
    }
}
