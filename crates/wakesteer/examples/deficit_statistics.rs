//! The statistics behind `[lidar] min_deficit_fraction` (docs/validation.md, "No estimate
//! before a wake reaches the scan"): the deepest fitted component of every lidar scan, as a
//! fraction of the fitted U∞, in scans that cannot hold a wake yet (T1, 0–40 s: the wake
//! reaches the 3 D scan at ≈ 65 s) and in scans of real wakes (T1–T6, 200 s to the end), on
//! the study's plant at the feedforward yaw, with the estimator's fit and acceptance rule.
//!
//! `cargo run -p wakesteer --release --example deficit_statistics [configs/3x3.toml]`

use lidar_fit::estimate::{is_wake, lateral_span_m};
use lidar_fit::{FitConfig, Fitter, wind_angle_in_lidar_frame_deg};
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() -> anyhow::Result<()> {
    let path = std::env::args().nth(1).unwrap_or("configs/3x3.toml".into());
    let study = StudyConfig::from_path(&path)?;
    let yaw = wakesteer::feedforward::optimum(&study)?.yaw_deg;
    let mut sim = wake_dyn_sim::Simulation::new(sim_config(&study)?, study.seed)?;
    let n = sim.farm().len();
    let mut fitters = (0..n)
        .map(|k| {
            let mut c = FitConfig::for_rotor(sim.farm().turbine(k).rotor_diameter_m);
            c.gaussians = study.lidar.gaussians;
            Fitter::new(c)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let threshold = study.lidar.min_deficit_fraction;
    let (mut no_wake, mut real) = (vec![], vec![]);
    let (mut early, mut early_accepted, mut real_accepted) = (0usize, 0usize, 0usize);
    let steps = (study.simulation.end_time_s / study.simulation.dt_s).round() as usize;
    for _ in 0..steps {
        sim.step(study.simulation.dt_s, &yaw)?;
        let t = sim.time_s();
        // T1–T6: the turbines whose wake reaches a downstream rotor.
        for (k, fitter) in fitters.iter_mut().enumerate().take(6) {
            let m = &sim.measurements();
            if !m.lidars[k].fresh {
                continue;
            }
            let lidar = sim.lidar(k).expect("lidar");
            let tm = &m.turbines[k];
            let angle = wind_angle_in_lidar_frame_deg(
                tm.local_wind_direction_deg,
                tm.nacelle_direction_deg,
            );
            let points = lidar.focus_points_lidar_m();
            let span = lateral_span_m(points, angle);
            let Ok(fit) = fitter.fit_los(points, &m.lidars[k].vlos_mps, angle) else {
                continue;
            };
            let u = fit.profile.u_inf_mps;
            let comps = fit.profile.components();
            let deepest = comps
                .iter()
                .map(|g| g.amplitude_mps / u)
                .fold(f64::MIN, f64::max);
            let accepted = comps.iter().any(|g| is_wake(g, u, threshold, span));
            if t <= 40.0 && k == 0 {
                no_wake.push(deepest);
            }
            if t <= 60.0 {
                early += 1;
                early_accepted += usize::from(accepted);
            }
            if t >= 200.0 {
                real.push(deepest);
                real_accepted += usize::from(accepted);
            }
        }
    }
    println!("| scans | n | A/U median | 5th pct | 95th pct | min–max |");
    println!("|---|---|---|---|---|---|");
    for (name, v) in [
        ("no wake yet (T1, 0–40 s)", &mut no_wake),
        ("real wakes (T1–T6, 200 s–end)", &mut real),
    ] {
        v.sort_by(f64::total_cmp);
        println!(
            "| {name} | {} | {:.3} | {:.3} | {:.3} | {:.3}–{:.3} |",
            v.len(),
            percentile(v, 0.5),
            percentile(v, 0.05),
            percentile(v, 0.95),
            v[0],
            v[v.len() - 1]
        );
    }
    println!(
        "min_deficit_fraction {threshold}: T1–T6 scans in 0–60 s accepted {:.1} % (n = {early}); real-wake scans accepted {:.1} %",
        100.0 * early_accepted as f64 / early.max(1) as f64,
        100.0 * real_accepted as f64 / real.len().max(1) as f64
    );
    Ok(())
}
