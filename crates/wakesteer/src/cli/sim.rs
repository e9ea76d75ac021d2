//! `wakesteer sim <case.toml|floris.yaml> [--yaw-deg a,b,...] [--duration-s T] [--dt-s S]
//! [--turbulence off] [--seed N] [--cross-wind-mps V] [--csv out.csv] [--png out.png] [--json]`:
//! an open-loop run of the dynamic wake simulator (`wake-dyn-sim`) with fixed yaw. The
//! report's `turbines[].power_w` is the mean over the last half of the run, so a steady case
//! can be held against `wakesteer eval` and FLORIS.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use lidar_fit::{FitConfig, Fitter, wind_angle_in_lidar_frame_deg};
use plotters::prelude::*;
use serde::Serialize;

use crate::report::{csv_cell, finite_range, table_cell};
use wake_dyn_sim::{InflowEvent, LidarConfig, SimConfig, Simulation};

/// On or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Switch {
    /// Enabled.
    On,
    /// Disabled.
    Off,
}

/// Arguments of `wakesteer sim`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// A wakesteer case (`.toml`) or a FLORIS v4 input file (`.yaml`); its first condition is
    /// the mean inflow.
    pub case: PathBuf,
    /// Yaw commands per turbine, comma-separated degrees (FLORIS sign); default: the case's.
    #[arg(long, allow_hyphen_values = true)]
    pub yaw_deg: Option<String>,
    /// Simulated time (s).
    #[arg(long, default_value_t = 1800.0)]
    pub duration_s: f64,
    /// Time step (s).
    #[arg(long, default_value_t = 1.0)]
    pub dt_s: f64,
    /// Synthetic turbulence (von Kármán field with the case's TI).
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub turbulence: Switch,
    /// Nacelle lidars scanning at 1 Hz, with a wake-centre fit per scan.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub lidar: Switch,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// A cross-wind (m/s, +y' to the left looking downwind) entering at the inflow boundary.
    #[arg(long, allow_hyphen_values = true)]
    pub cross_wind_mps: Option<f64>,
    /// When the cross-wind enters (s; the paper: 1000).
    #[arg(long, default_value_t = 1000.0)]
    pub cross_wind_start_s: f64,
    /// Write the time series here (CSV).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Plot power and wake centres here (PNG).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct TurbineReport {
    power_w: f64,
    rotor_average_velocity_mps: f64,
    yaw_deg: f64,
    wake_centre_m: f64,
    wake_centre_estimate_m: f64,
}

#[derive(Serialize)]
struct Report {
    case: String,
    duration_s: f64,
    dt_s: f64,
    seed: u64,
    turbulence: bool,
    averaged_from_s: f64,
    farm_power_w: f64,
    turbines: Vec<TurbineReport>,
}

/// One row of the time series.
struct Row {
    time_s: f64,
    /// Per turbine: power (W), yaw (deg), rotor speed (m/s), wake centre truth and estimate (m).
    values: Vec<[f64; 5]>,
}

/// Runs `wakesteer sim`.
pub fn run(args: Args) -> Result<()> {
    let (case, turbulence, plant) = crate::config::load_case_with_plant(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let n = case.farm.len();
    let yaw_deg = super::yaw_deg_or_case(args.yaw_deg.as_deref(), &case)?;
    if !(args.duration_s.is_finite() && args.duration_s > 0.0) {
        bail!(
            "--duration-s must be finite and > 0, got {}",
            args.duration_s
        );
    }
    let flow = case
        .conditions
        .first()
        .context("the case has no flow condition")?;
    let mut config = SimConfig::new(case.farm.clone(), flow)?;
    config.wake = case.model.wake;
    config.rotor_grid_points = case.model.turbine_grid_points;
    config.initial_yaw_deg = Some(yaw_deg.clone());
    // The case's `[turbulence]` settings (the flag switches it on or off) and `[plant]`.
    if args.turbulence == Switch::On {
        config.turbulence = Some(turbulence.sim_config());
    }
    config.deflection_scale = plant.deflection_scale;
    if args.lidar == Switch::On {
        config.lidar = Some(LidarConfig::default());
    }
    if let Some(v) = args.cross_wind_mps {
        config
            .events
            .push(InflowEvent::cross_wind(args.cross_wind_start_s, v));
    }
    let mut sim = Simulation::new(config, args.seed)?;
    let mut fitters = (0..n)
        .map(|k| Fitter::new(FitConfig::for_rotor(case.farm.turbine(k).rotor_diameter_m)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut estimate = vec![f64::NAN; n];

    let steps = crate::limits::sim_steps("--duration-s / --dt-s", args.duration_s, args.dt_s)?;
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        sim.step(args.dt_s, &yaw_deg)?;
        let m = sim.measurements();
        for (k, fitter) in fitters.iter_mut().enumerate() {
            let (Some(lidar), Some(scan)) = (sim.lidar(k), m.lidars.get(k)) else {
                continue;
            };
            if scan.fresh {
                let angle = wind_angle_in_lidar_frame_deg(
                    flow.wind_direction_deg,
                    lidar.nacelle_direction_deg(),
                );
                estimate[k] =
                    match fitter.fit_los(lidar.focus_points_lidar_m(), &scan.vlos_mps, angle) {
                        Ok(f) => f.wake_centre_m,
                        // A malformed scan is a bug, not a dropout.
                        Err(e) if e.is_caller_error() => return Err(e.into()),
                        Err(_) => f64::NAN,
                    };
            }
        }
        rows.push(Row {
            time_s: m.time_s,
            values: m
                .turbines
                .iter()
                .zip(&estimate)
                .map(|(t, &e)| {
                    [
                        t.power_w,
                        t.yaw_deg,
                        t.rotor_average_velocity_mps,
                        t.wake_centre_m,
                        e,
                    ]
                })
                .collect(),
        });
    }

    let half = &rows[rows.len() / 2..];
    let mean = |k: usize, i: usize| {
        let finite: Vec<f64> = half
            .iter()
            .map(|r| r.values[k][i])
            .filter(|v| v.is_finite())
            .collect();
        if finite.is_empty() {
            f64::NAN
        } else {
            finite.iter().sum::<f64>() / finite.len() as f64
        }
    };
    let turbines: Vec<TurbineReport> = (0..n)
        .map(|k| TurbineReport {
            power_w: mean(k, 0),
            yaw_deg: mean(k, 1),
            rotor_average_velocity_mps: mean(k, 2),
            wake_centre_m: mean(k, 3),
            wake_centre_estimate_m: mean(k, 4),
        })
        .collect();
    let report = Report {
        case: case.name.clone(),
        duration_s: args.duration_s,
        dt_s: args.dt_s,
        seed: args.seed,
        turbulence: args.turbulence == Switch::On,
        averaged_from_s: half[0].time_s,
        farm_power_w: turbines.iter().map(|t| t.power_w).sum(),
        turbines,
    };

    if let Some(path) = &args.csv {
        write_csv(path, &rows, n).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.png {
        plot(path, &rows, n).with_context(|| format!("writing {}", path.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "{}: {} s at {} s steps, turbulence {}, seed {}; means over t >= {:.0} s",
        report.case,
        report.duration_s,
        report.dt_s,
        if report.turbulence { "on" } else { "off" },
        report.seed,
        report.averaged_from_s
    );
    println!(" turbine  yaw_deg  power_MW  v_avg_mps  wake_centre_m  estimate_m");
    for (k, t) in report.turbines.iter().enumerate() {
        println!(
            " {k:7}  {}  {}  {}  {}  {}",
            table_cell(t.yaw_deg, 7, 2),
            table_cell(t.power_w / 1e6, 8, 4),
            table_cell(t.rotor_average_velocity_mps, 9, 4),
            table_cell(t.wake_centre_m, 13, 2),
            table_cell(t.wake_centre_estimate_m, 10, 2)
        );
    }
    println!("farm power {:.4} MW", report.farm_power_w / 1e6);
    Ok(())
}

fn write_csv(path: &PathBuf, rows: &[Row], n: usize) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    let mut header = vec!["time_s".to_string()];
    for k in 0..n {
        for name in [
            "power_w",
            "yaw_deg",
            "rotor_speed_mps",
            "wake_centre_m",
            "wake_centre_estimate_m",
        ] {
            header.push(format!("t{k}_{name}"));
        }
    }
    w.write_record(&header)?;
    for r in rows {
        let mut record = vec![r.time_s.to_string()];
        record.extend(r.values.iter().flatten().map(|&v| csv_cell(v)));
        w.write_record(&record)?;
    }
    w.flush()?;
    Ok(())
}

fn plot(path: &PathBuf, rows: &[Row], n: usize) -> Result<()> {
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(400);
    let t1 = rows.last().map_or(1.0, |r| r.time_s);
    // Each axis over the finite values only: an all-NaN series (the estimate with the lidars
    // off) once gave an axis to infinity, whose mesh never finished drawing (issue 13).
    let range =
        |i: usize| finite_range(rows.iter().flat_map(|r| r.values.iter().map(move |v| v[i])));
    let (p0, p1) = range(0).unwrap_or((-1.0, 1.0));
    let mut power = ChartBuilder::on(&top)
        .caption("turbine power (MW)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t1, p0 / 1e6..p1 / 1e6)?;
    power.configure_mesh().x_desc("time (s)").draw()?;
    for k in 0..n {
        let colour = Palette99::pick(k);
        power
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (r.time_s, r.values[k][0] / 1e6)),
                &colour,
            ))?
            .label(format!("T{k}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], Palette99::pick(k)));
    }
    power.configure_series_labels().border_style(BLACK).draw()?;
    let (c0, c1) = match (range(3), range(4)) {
        (Some((a, b)), Some((c, d))) => (a.min(c), b.max(d)),
        (Some(r), None) | (None, Some(r)) => r,
        (None, None) => (-1.0, 1.0),
    };
    let mut centre = ChartBuilder::on(&bottom)
        .caption(
            "wake centre at 3 D (m): truth (line), lidar estimate (dots)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t1, c0..c1)?;
    centre.configure_mesh().x_desc("time (s)").draw()?;
    for k in 0..n {
        let colour = Palette99::pick(k);
        centre.draw_series(LineSeries::new(
            rows.iter()
                .filter(|r| r.values[k][3].is_finite())
                .map(|r| (r.time_s, r.values[k][3])),
            &colour,
        ))?;
        centre.draw_series(
            rows.iter()
                .filter(|r| r.values[k][4].is_finite())
                .map(|r| Circle::new((r.time_s, r.values[k][4]), 1, colour.filled())),
        )?;
    }
    root.present()?;
    Ok(())
}
