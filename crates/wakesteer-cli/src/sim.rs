//! `wakesteer sim <case.toml|floris.yaml> [--yaw-deg a,b,...] [--duration-s T] [--dt-s S]
//! [--turbulence off] [--seed N] [--cross-wind-mps V] [--csv out.csv] [--png out.png] [--json]`:
//! an open-loop run of the dynamic wake simulator (`wake-dyn-sim`) with fixed yaw: the study's
//! plant ([`wakesteer::closed_loop::sim_config`]) and wake-centre estimator
//! ([`wakesteer::estimator::WakeEstimator`]), so what `sim` shows is what the study's loop sees. The
//! report's `turbines[].power_w` is the mean over the last half of the run, so a steady case
//! can be held against `wakesteer eval` and FLORIS.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, ValueEnum};
use floris_core::{FarmEvaluator, FarmResult};
use plotters::prelude::*;
use serde::Serialize;
use wake_dyn_sim::Simulation;

use wakesteer::closed_loop::{cross_wind_event, sim_config};
use wakesteer::config::StudyConfig;
use wakesteer::controller::turbine_names;
use wakesteer::estimator::WakeEstimator;
use wakesteer::report::{csv_cell, finite_range, table_cell};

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
    /// A wakesteer case or study (`.toml`; its `[turbulence]`, `[plant]`, `[lidar]`,
    /// `[controller]` limits, `[disturbance]` timing and `[simulation]` settings apply) or a
    /// FLORIS v4 input file (`.yaml`, every study section at its default); its first condition
    /// is the mean inflow.
    pub case: PathBuf,
    /// Yaw commands per turbine, comma-separated degrees (FLORIS sign); default: the case's.
    #[arg(long, allow_hyphen_values = true)]
    pub yaw_deg: Option<String>,
    /// Simulated time (s).
    #[arg(long, default_value_t = 1800.0)]
    pub duration_s: f64,
    /// Time step (s); default: `[simulation] dt_s`.
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Synthetic turbulence (von Kármán field with the case's TI); default: `[turbulence]
    /// enabled`.
    #[arg(long, value_enum)]
    pub turbulence: Option<Switch>,
    /// The nacelle lidars of `[lidar]`, with the study's wake-centre estimator.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub lidar: Switch,
    /// Seed of every random stream; default: the study's `seed`.
    #[arg(long)]
    pub seed: Option<u64>,
    /// A cross-wind (m/s, +y' to the left looking downwind) entering at the inflow boundary,
    /// with `[disturbance] rise_time_s`.
    #[arg(long, allow_hyphen_values = true)]
    pub cross_wind_mps: Option<f64>,
    /// When the cross-wind enters (s); default: `[disturbance] start_time_s` (the paper's
    /// 1000).
    #[arg(long)]
    pub cross_wind_start_s: Option<f64>,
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
    name: String,
    power_w: f64,
    rotor_average_velocity_mps: f64,
    yaw_deg: f64,
    wake_centre_m: f64,
    wake_centre_estimate_m: f64,
    lidar_scans: usize,
    lidar_dropouts: usize,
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
    let mut study = StudyConfig::load(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    if let Some(t) = args.turbulence {
        study.turbulence.enabled = t == Switch::On;
    }
    if let Some(dt_s) = args.dt_s {
        study.simulation.dt_s = dt_s;
    }
    if let Some(seed) = args.seed {
        study.seed = seed;
    }
    if let Some(start_s) = args.cross_wind_start_s {
        study.disturbance.start_time_s = start_s;
    }
    study.validate()?;
    let case = &study.case;
    let n = case.farm.len();
    let names = turbine_names(n);
    let yaw_deg = crate::yaw_deg_or_case(args.yaw_deg.as_deref(), case)?;
    let dt_s = study.simulation.dt_s;
    let steps = wakesteer::limits::sim_steps("--duration-s / --dt-s", args.duration_s, dt_s)?;
    let flow = study.flow();
    // The study's plant (one place: the closed loop's), with these yaw commands from t = 0.
    let mut config = sim_config(&study)?;
    config.initial_yaw_deg = Some(yaw_deg.clone());
    if args.lidar == Switch::Off {
        config.lidar = None;
    }
    if let Some(v) = args.cross_wind_mps {
        config.events.push(cross_wind_event(&study, v));
    }
    let mut sim = Simulation::new(config, study.seed)?;
    // The study's estimator, seeded (its tracking rule's first reference) with the steady
    // model's wake centres for these yaws at the estimator's distance.
    let mut estimator = WakeEstimator::new(&sim, &study)?;
    let expected_m = model_wake_centres_m(&study, &yaw_deg)?;

    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        sim.step(dt_s, &yaw_deg)?;
        for (k, &expected) in expected_m.iter().enumerate() {
            estimator.update(&sim, k, flow.wind_direction_deg, expected)?;
        }
        let m = sim.measurements();
        rows.push(Row {
            time_s: m.time_s,
            values: m
                .turbines
                .iter()
                .enumerate()
                .map(|(k, t)| {
                    [
                        t.power_w,
                        t.yaw_deg,
                        t.rotor_average_velocity_mps,
                        t.wake_centre_m,
                        estimator.estimate_m(k).unwrap_or(f64::NAN),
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
            name: names[k].clone(),
            power_w: mean(k, 0),
            yaw_deg: mean(k, 1),
            rotor_average_velocity_mps: mean(k, 2),
            wake_centre_m: mean(k, 3),
            wake_centre_estimate_m: mean(k, 4),
            lidar_scans: estimator.scans(k),
            lidar_dropouts: estimator.dropouts(k),
        })
        .collect();
    let report = Report {
        case: case.name.clone(),
        duration_s: args.duration_s,
        dt_s,
        seed: study.seed,
        turbulence: study.turbulence.enabled,
        averaged_from_s: half[0].time_s,
        farm_power_w: turbines.iter().map(|t| t.power_w).sum(),
        turbines,
    };

    if let Some(path) = &args.csv {
        write_csv(path, &rows, &names).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.png {
        plot(path, &rows, &names).with_context(|| format!("writing {}", path.display()))?;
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
    println!(" turbine  yaw_deg  power_MW  v_avg_mps  wake_centre_m  estimate_m  dropouts");
    for t in &report.turbines {
        println!(
            " {:>7}  {}  {}  {}  {}  {}  {:>4}/{:<4}",
            t.name,
            table_cell(t.yaw_deg, 7, 2),
            table_cell(t.power_w / 1e6, 8, 4),
            table_cell(t.rotor_average_velocity_mps, 9, 4),
            table_cell(t.wake_centre_m, 13, 2),
            table_cell(t.wake_centre_estimate_m, 10, 2),
            t.lidar_dropouts,
            t.lidar_scans
        );
    }
    println!("farm power {:.4} MW", report.farm_power_w / 1e6);
    Ok(())
}

/// The steady model's wake centre of every turbine at the estimator's distance for `yaw_deg`.
fn model_wake_centres_m(study: &StudyConfig, yaw_deg: &[f64]) -> Result<Vec<f64>> {
    let mut ev = FarmEvaluator::new(&study.case.farm, &study.case.model)?;
    ev.set_conditions(study.flow())?;
    let mut result = FarmResult::default();
    ev.evaluate(yaw_deg, &mut result)?;
    let distance_m = wakesteer::feedforward::wake_centre_distance_m(study);
    (0..yaw_deg.len())
        .map(|k| Ok(ev.wake_centre_from_model_m(k, distance_m)?))
        .collect()
}

fn write_csv(path: &PathBuf, rows: &[Row], names: &[String]) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    let mut header = vec!["time_s".to_string()];
    for turbine in names {
        for name in [
            "power_w",
            "yaw_deg",
            "rotor_speed_mps",
            "wake_centre_m",
            "wake_centre_estimate_m",
        ] {
            header.push(format!("{turbine}_{name}"));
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

fn plot(path: &PathBuf, rows: &[Row], names: &[String]) -> Result<()> {
    let n = names.len();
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
    for (k, name) in names.iter().enumerate() {
        let colour = Palette99::pick(k);
        power
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (r.time_s, r.values[k][0] / 1e6)),
                &colour,
            ))?
            .label(name.as_str())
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
