//! Diagnosis of issue 5 (the closed-loop wake estimate vs the simulator's truth): an open-loop,
//! laminar 3×3 at the paper's yaw (30/25/0°) with a +1 m/s cross-wind from 600 s, T1's scan
//! fitted every second the way the estimator does it, and alternatives. Run with
//! `cargo test -p wakesteer --release --test wake_estimate_diag -- --ignored --nocapture`.

use lidar_fit::{FitConfig, Fitter, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::{InflowEvent, Simulation};
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

fn unit_normal(direction_deg: f64) -> ([f64; 2], [f64; 2]) {
    let (s, c) = direction_deg.to_radians().sin_cos();
    ([-s, -c], [c, -s])
}

#[derive(Default)]
struct Acc {
    n: [f64; 6],
    sums: [f64; 6],
}

#[test]
#[ignore = "diagnostic; prints a table"]
fn t1_estimate_vs_truth_laminar_cross_wind() {
    for (steered, turbulent) in [(false, false), (true, false), (false, true), (true, true)] {
        let mut study = StudyConfig::from_path(STUDY).unwrap();
        study.turbulence.enabled = turbulent;
        let mut config = sim_config(&study).unwrap();
        if steered {
            config.lidar.as_mut().unwrap().pattern = None;
        }
        config.events = vec![InflowEvent::cross_wind(600.0, 1.0)];
        let mut sim = Simulation::new(config, 1).unwrap();
        let d = sim.farm().turbine(0).rotor_diameter_m;
        let mut cfg = FitConfig::for_rotor(d);
        cfg.gaussians = 2;
        let mut fit_ref = Fitter::new(cfg).unwrap();
        let mut fit_loc = Fitter::new(cfg).unwrap();
        let mut cfg1 = cfg;
        cfg1.gaussians = 1;
        let mut fit_one = Fitter::new(cfg1).unwrap();
        let yaw = [30.0, 30.0, 30.0, 25.0, 25.0, 25.0, 0.0, 0.0, 0.0];
        let setpoint = -34.5;
        let windows = [(200.0, 600.0), (1100.0, 1500.0)];
        let mut acc: Vec<Acc> = (0..2).map(|_| Acc::default()).collect();
        for _ in 0..1500 {
            sim.step(1.0, &yaw).unwrap();
            let t = sim.time_s();
            let Some(w) = windows.iter().position(|&(a, b)| t > a && t <= b) else {
                continue;
            };
            let m = sim.measurements();
            if !m.lidars[0].fresh {
                continue;
            }
            let tm = &m.turbines[0];
            let lidar = sim.lidar(0).unwrap();
            let pts = lidar.focus_points_lidar_m();
            let v = &m.lidars[0].vlos_mps;
            let nac = tm.nacelle_direction_deg;
            // As the estimator: against the fixed 270° reference.
            let a_ref = wind_angle_in_lidar_frame_deg(270.0, nac);
            let r = fit_ref.fit_los(pts, v, a_ref).ok();
            let weighted = r.as_ref().map(|r| r.weighted_centre_m);
            let nearest = r
                .as_ref()
                .and_then(|r| r.profile.nearest_centre_m(setpoint, cfg.min_deficit_mps));
            let one = fit_one
                .fit_los(pts, v, a_ref)
                .ok()
                .map(|f| f.weighted_centre_m);
            // Against the measured local flow direction, then rotated into the 270° frame at
            // the point of the scan line the centre lies on.
            let local = tm.local_wind_direction_deg;
            let a_loc = wind_angle_in_lidar_frame_deg(local, nac);
            let local_in_ref = fit_loc.fit_los(pts, v, a_loc).ok().and_then(|l| {
                let mu = l.profile.nearest_centre_m(setpoint, cfg.min_deficit_mps)?;
                let (s, c) = a_loc.to_radians().sin_cos();
                let xy: Vec<(f64, f64)> = pts
                    .iter()
                    .map(|p| (p.x * c + p.y * s, -p.x * s + p.y * c))
                    .collect();
                let (x0, y0) = xy[0];
                let (x1, y1) = xy[xy.len() - 1];
                let x_at = x0 + (mu - y0) * (x1 - x0) / (y1 - y0);
                let (ul, nl) = unit_normal(local);
                let (_, nr) = unit_normal(270.0);
                let p = [x_at * ul[0] + mu * nl[0], x_at * ul[1] + mu * nl[1]];
                Some(p[0] * nr[0] + p[1] * nr[1])
            });
            let a = &mut acc[w];
            for ((s, n), x) in a.sums.iter_mut().zip(a.n.iter_mut()).zip([
                Some(tm.wake_centre_m),
                weighted,
                nearest,
                one,
                local_in_ref,
                Some(local),
            ]) {
                if let Some(x) = x.filter(|x| x.is_finite()) {
                    *s += x;
                    *n += 1.0;
                }
            }
        }
        println!(
            "scan {}: window | truth | 270°: weighted, nearest, 1 Gaussian | local dir: nearest→270° frame | local dir (deg)",
            if steered {
                "steered (wake-dyn-sim default)"
            } else {
                "study (nacelle-fixed ±3 D)"
            }
        );
        println!("  turbulence {turbulent}");
        for (w, a) in windows.iter().zip(&acc) {
            let m: Vec<String> = a
                .sums
                .iter()
                .zip(&a.n)
                .map(|(s, n)| format!("{:+.1} ({n})", s / n))
                .collect();
            println!("  {:?}: {}", w, m.join(" | "));
        }
    }
}

#[test]
#[ignore = "diagnostic; prints a table"]
fn t1_truth_at_27_deg_laminar_and_turbulent_seeds() {
    let yaw = [27.0, 27.0, 27.0, 24.0, 24.0, 24.0, 0.0, 0.0, 0.0];
    for (turbulent, seed) in [(false, 1), (true, 1), (true, 2), (true, 3), (true, 4)] {
        let mut study = StudyConfig::from_path(STUDY).unwrap();
        study.turbulence.enabled = turbulent;
        let mut config = sim_config(&study).unwrap();
        config.lidar = None;
        let mut sim = Simulation::new(config, seed).unwrap();
        let windows = [(200.0, 600.0), (600.0, 1000.0), (1000.0, 1400.0)];
        let mut sums = [0.0; 3];
        let mut n = [0.0; 3];
        for _ in 0..1400 {
            sim.step(1.0, &yaw).unwrap();
            let t = sim.time_s();
            let c = sim.measurements().turbines[0].wake_centre_m;
            if let Some(w) = windows.iter().position(|&(a, b)| t > a && t <= b) {
                if c.is_finite() {
                    sums[w] += c;
                    n[w] += 1.0;
                }
            }
        }
        let m: Vec<String> = sums
            .iter()
            .zip(&n)
            .map(|(s, n)| format!("{:+.1}", s / n))
            .collect();
        println!(
            "turbulence {turbulent} seed {seed}: T1 truth 200–600 | 600–1000 | 1000–1400 s: {}",
            m.join(" | ")
        );
    }
}

#[test]
#[ignore = "diagnostic; the full turbulent FF and FF+FB runs, +1 m/s; prints T1 window means"]
fn closed_loop_t1_windows() {
    use farm_controller::PiGains;
    use wakesteer::closed_loop::{Case, RunSpec, run};
    use wakesteer::study::{Quiet, mean_over, prepare};
    let study = StudyConfig::from_path(STUDY).unwrap();
    let gains = PiGains {
        kp_deg_per_m: 0.005578865868736586,
        ki_deg_per_m_s: 0.00895982550032279,
    };
    let prepared = prepare(&study, gains, &Quiet).unwrap();
    println!("set-points {:?}", prepared.setup.setpoint_m);
    for case in [Case::Ff, Case::FfFb] {
        let spec = RunSpec {
            case,
            cross_wind_mps: 1.0,
            snapshots: false,
        };
        let r = run(&prepared.setup, spec, &|_| {}).unwrap();
        for w in [(600.0, 1000.0), (1500.0, 2000.0), (3000.0, 4000.0)] {
            let m = |v: &[f64]| mean_over(&r.time_s, v, w).unwrap_or(f64::NAN);
            println!(
                "{} {:?}: estimate {:+.1} truth {:+.1} yaw {:+.1}",
                case.key(),
                w,
                m(&r.wake_estimate_m[0]),
                m(&r.wake_truth_m[0]),
                m(&r.yaw_deg[0])
            );
        }
    }
}
