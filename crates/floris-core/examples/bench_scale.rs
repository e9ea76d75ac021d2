//! The scale workload of issue 28, timed: Serial-Refine (FLORIS's `Ny_passes = [5, 4]`,
//! −40…40°) on grids of DTU 10 MW turbines 7 D downwind × 5 D across, 8 m/s from 275°, TI 6 %,
//! 3 × 3 rotor points, one condition per run, wall time on the default rayon threads.
//!
//! For each model (`gauss`: the classic Gauss model; `gch`: FLORIS's default, every GCH term
//! on) and size it prints the time per condition on the wake-reusing path (what
//! `serial_refine` runs), wall and CPU time, and on the prefix-restarting path it replaced
//! (`FarmEvaluator::set_wake_reuse(false)`), whether the two find the same set-points (to the
//! bit), and the growth exponent of the time with the number of turbines (least squares of
//! log t on log n). The machine's load average is printed beside: the machine may be shared.
//!
//! `cargo run --release -p floris-core --example bench_scale -- [--sizes 100,300,1000]
//! [--models gauss,gch] [--prefix-up-to N] [--peer-json FILE]`; `cargo xtask bench-scale` runs
//! it with FLORIS 4.7's Serial-Refine on the 100-turbine farm as the peer (`--peer-json`, from
//! `scripts/peer_scale.py`).

use floris_core::optimize::{SerialRefine, serial_refine};
use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};
use std::time::Instant;

/// The grid (rows downwind × columns across) of about `n` turbines.
fn grid_shape(n: usize) -> (usize, usize) {
    match n {
        100 => (10, 10),
        300 => (15, 20),
        1000 => (25, 40),
        1024 => (32, 32),
        _ => {
            let rows = (n as f64).sqrt().round().max(1.0) as usize;
            (rows, n.div_ceil(rows))
        }
    }
}

fn evaluator(n: usize, model: &FarmModel) -> FarmEvaluator {
    let (rows, cols) = grid_shape(n);
    let turbine = library::turbine("dtu_10MW").expect("built-in turbine");
    let farm = Farm::grid(rows, cols, 7.0, 5.0, turbine).expect("a grid");
    let mut ev = FarmEvaluator::new(&farm, model).expect("a valid model");
    ev.set_conditions(&FlowConditions {
        wind_direction_deg: 275.0,
        wind_speed_mps: 8.0,
        turbulence_intensity: 0.06,
        ..FlowConditions::default()
    })
    .expect("valid conditions");
    ev
}

/// One Serial-Refine on `ev`: wall and CPU time (s), set-points, farm power, evaluations.
fn time_serial_refine(ev: &mut FarmEvaluator) -> ((f64, f64), Vec<f64>, f64, u64) {
    let (t0, cpu0) = (Instant::now(), cpu_seconds());
    let opt = serial_refine(ev, &SerialRefine::default()).expect("Serial-Refine runs");
    (
        (t0.elapsed().as_secs_f64(), cpu_seconds() - cpu0),
        opt.yaw_deg,
        opt.farm_power_w,
        opt.evaluations,
    )
}

/// This process's user + system CPU time (s) from /proc/self/stat (NaN elsewhere): less
/// sensitive than the wall time to other jobs on a shared machine.
fn cpu_seconds() -> f64 {
    let ticks = std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // The fields after the command name (which may hold spaces) in parentheses.
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some(f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?)
        });
    // The kernel's USER_HZ is 100 on Linux.
    ticks.map_or(f64::NAN, |t| t / 100.0)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Peak resident memory of this process (MB), from /proc/self/status.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Least-squares slope of log t on log n.
fn growth_exponent(points: &[(usize, f64)]) -> f64 {
    let m = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points
        .iter()
        .map(|&(n, t)| ((n as f64).ln(), t.ln()))
        .unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / m, ly.iter().sum::<f64>() / m);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let sizes: Vec<usize> = value("--sizes")
        .unwrap_or_else(|| "100,300,1000".into())
        .split(',')
        .map(|s| s.trim().parse().expect("--sizes: integers"))
        .collect();
    let models: Vec<String> = value("--models")
        .unwrap_or_else(|| "gauss,gch".into())
        .split(',')
        .map(str::to_owned)
        .collect();
    let prefix_up_to: usize = value("--prefix-up-to")
        .map(|s| s.parse().expect("--prefix-up-to: an integer"))
        .unwrap_or(1024);

    println!(
        "Serial-Refine [5, 4], -40..40 deg, DTU 10 MW, 7 D x 5 D grid, 275 deg, 8 m/s, TI 6 %, \
         3x3 points; {} rayon threads",
        rayon::current_num_threads()
    );
    println!();
    println!(
        "| model | turbines | wake reuse: wall (CPU) s | prefix path: wall (CPU) s | speed-up (CPU) | same set-points | evaluations | load avg |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut ours_100_gauss = None;
    for name in &models {
        let model = match name.as_str() {
            "gauss" => FarmModel::default(),
            "gch" => FarmModel::gch(),
            other => panic!("--models: unknown model {other} (gauss, gch)"),
        };
        let mut points = Vec::new();
        for &n in &sizes {
            let mut ev = evaluator(n, &model);
            let reuses = ev.reuses_wakes();
            let ((t_new, cpu_new), yaw_new, p_new, evals) = time_serial_refine(&mut ev);
            let (t_old, same) = if reuses && n <= prefix_up_to {
                let mut old = evaluator(n, &model);
                old.set_wake_reuse(false);
                let ((t, cpu), yaw, p, _) = time_serial_refine(&mut old);
                (
                    format!("{t:.2} ({cpu:.2})"),
                    if yaw == yaw_new && p.to_bits() == p_new.to_bits() {
                        "yes".to_owned()
                    } else {
                        "NO".to_owned()
                    },
                )
            } else if reuses {
                ("not run".to_owned(), "-".to_owned())
            } else {
                ("(the same path: falls back)".to_owned(), "-".to_owned())
            };
            let speed_up = t_old
                .split(['(', ')'])
                .nth(1)
                .and_then(|cpu| cpu.parse::<f64>().ok())
                .map(|cpu| format!("{:.1}x", cpu / cpu_new))
                .unwrap_or_else(|| "-".into());
            println!(
                "| {name} | {n} | {t_new:.2} ({cpu_new:.2}) | {t_old} | {speed_up} | {same} | {evals} | {} |",
                load_average()
            );
            if name == "gauss" && n == 100 {
                ours_100_gauss = Some((t_new, yaw_new.clone()));
            }
            points.push((n, t_new, cpu_new));
        }
        if points.len() >= 2 {
            let wall: Vec<(usize, f64)> = points.iter().map(|&(n, t, _)| (n, t)).collect();
            let cpu: Vec<(usize, f64)> = points.iter().map(|&(n, _, c)| (n, c)).collect();
            println!(
                "| {name} | growth exponent over {:?} | {:.2} ({:.2}) | | | | | |",
                sizes,
                growth_exponent(&wall),
                growth_exponent(&cpu)
            );
        }
    }
    if let Some(mb) = peak_memory_mb() {
        println!();
        println!("peak resident memory of the run: {mb:.0} MB");
    }
    if let Some(path) = value("--peer-json") {
        println!();
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let peer: serde_json::Value = serde_json::from_str(&text).expect("peer JSON");
                let t_peer = peer["seconds"].as_f64().unwrap_or(f64::NAN);
                let yaw_peer: Vec<f64> = peer["yaw_deg"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|v| v.as_f64()).collect())
                    .unwrap_or_default();
                let (t_ours, yaw_ours) = match ours_100_gauss {
                    Some(o) => o,
                    None => {
                        let mut ev = evaluator(100, &FarmModel::default());
                        let ((t, _), y, _, _) = time_serial_refine(&mut ev);
                        (t, y)
                    }
                };
                let max_dyaw = yaw_peer
                    .iter()
                    .zip(&yaw_ours)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                println!(
                    "peer: FLORIS {} Serial-Refine, 100 turbines (gauss): {t_peer:.2} s; ours {t_ours:.3} s: \
                     {:.0}x; max |yaw difference| {max_dyaw:.3} deg",
                    peer["floris"].as_str().unwrap_or("?"),
                    t_peer / t_ours
                );
            }
            Err(e) => println!("peer: {path} not read ({e}): FLORIS not run"),
        }
    }
}
