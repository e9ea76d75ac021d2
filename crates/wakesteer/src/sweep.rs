//! The sweep (`wakesteer sweep`, `cargo xtask sweep`, issue 11): when do FF and FB pay?
//!
//! Two scenarios on the study's farm, every run in parallel:
//!
//! - **cross-wind**: each of `[sweep] cross_winds_mps` (0 = no disturbance) × `seeds` seeds ×
//!   the controllers BL, FF, FF+FB holding wake positions in the reference frame (the paper's
//!   reading), FF+FB in the flow frame, FFS, FFS+FB; set-points from the open-loop FF run;
//! - **model mismatch**: the plant's deflection scaled by each of `deflection_scales`
//!   (`[plant] deflection_scale`, never the FF model), no cross-wind; FF yaw from the
//!   unscaled model, FB set-points from the model (its wake centres at 3 D) or from the
//!   open-loop run of the scaled plant.
//!
//! Every gain is paired: against BL with the same seed, cross-wind and plant, over the
//! study's counted window (spin-up to end).

use std::path::Path;

use farm_controller::PiGains;
use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Record, RunSpec, Setup, run};
use crate::config::StudyConfig;
use crate::controller::Case;
use crate::error::{Result, StudyError};
use crate::report::{ensure_parent, write_text};
use crate::study::{self, Progress, energy, wake_error_rms_m};
use lidar_fit::Frame;

/// A controller of the sweep: a study case, and for FF+FB the frame it holds (the study's
/// `[lidar] frame` otherwise); `key` names its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Controller {
    /// The key in the rows.
    pub key: &'static str,
    /// The control case.
    pub case: Case,
    /// The frame of the estimate and set-point, where the sweep sets it.
    pub frame: Option<Frame>,
}

impl Controller {
    const fn new(key: &'static str, case: Case, frame: Option<Frame>) -> Self {
        Self { key, case, frame }
    }
}

/// Every controller of the sweep, in table order: BL, FF, FF+FB holding positions in the
/// reference frame (the paper's reading), FF+FB holding deflections in the flow frame, FFS,
/// FFS+FB (the study's frame).
pub const CONTROLLERS: [Controller; 6] = [
    Controller::new("bl", Case::Bl, None),
    Controller::new("ff", Case::Ff, None),
    Controller::new("ff_fb", Case::FfFb, Some(Frame::Reference)),
    Controller::new("ff_fb_flow", Case::FfFb, Some(Frame::Flow)),
    Controller::new("ffs", Case::Ffs, None),
    Controller::new("ffs_fb", Case::FfsFb, None),
];

/// The baseline every gain is paired against (first in [`CONTROLLERS`]).
const BASELINE: Controller = CONTROLLERS[0];

/// One row of the sweep's table (`--json`: `{"rows": [...]}`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// `crosswind` or `mismatch`.
    pub scenario: &'static str,
    /// Cross-wind (m/s).
    pub cross_wind_mps: f64,
    /// The plant's deflection over the model's.
    pub deflection_scale: f64,
    /// Where the FB set-points come from: `model` or `open_loop`.
    pub setpoints: &'static str,
    /// The controller's key.
    pub controller: &'static str,
    /// Seeds averaged.
    pub seeds: u64,
    /// Farm energy over the counted window, mean over seeds (MWh).
    pub energy_mwh_mean: f64,
    /// Its std over seeds (MWh).
    pub energy_mwh_std: f64,
    /// Every seed's farm energy (MWh), in seed order: what the mean, the std and the paired
    /// gains are computed from.
    pub energy_mwh_by_seed: Vec<SeedEnergy>,
    /// Paired gain over BL, mean over seeds (%).
    pub gain_pct_mean: f64,
    /// Its std over seeds (%).
    pub gain_pct_std: f64,
    /// RMS of wake estimate − set-point over the error window on the fed-back turbines, mean
    /// over seeds (m); `None` (null) for BL.
    pub wake_error_rms_m_mean: Option<f64>,
}

/// One seed's farm energy over the counted window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeedEnergy {
    /// The seed.
    pub seed: u64,
    /// Farm energy (MWh).
    pub energy_mwh: f64,
}

/// The sweep's result.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    /// Every row, cross-wind scenario first.
    pub rows: Vec<Row>,
}

/// One plant the runs share: its set-up (FF yaw, set-points, table) per set-point source.
struct Plant {
    deflection_scale: f64,
    /// (set-point source, set-up).
    setups: Vec<(&'static str, Setup)>,
}

/// One closed-loop run to do.
#[derive(Debug, Clone, Copy)]
struct Job {
    plant: usize,
    setup: usize,
    cross_wind_mps: f64,
    controller: Controller,
    seed: u64,
}

/// What a run gave.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    job: Job,
    energy_mwh: f64,
    wake_error_rms_m: f64,
}

fn plant_study(study: &StudyConfig, deflection_scale: f64) -> StudyConfig {
    let mut s = study.clone();
    s.plant.deflection_scale = deflection_scale;
    s
}

/// Runs the sweep of `study` (its `[sweep]` section) with the PI `gains`.
pub fn sweep(study: &StudyConfig, gains: PiGains, progress: &dyn Progress) -> Result<SweepResult> {
    let cfg = &study.sweep;
    cfg.validate()?;
    let quiet = study::Quiet;
    // Plant 0: the study's own (cross-wind scenario); then one per mismatch scale.
    let mut plants = Vec::new();
    // The feedforward (optimum and table) is the model's, the same for every plant: solve it
    // once.
    let (optimum, floris_table) = study::feedforward_solve(study, &quiet)?;
    let base = study::prepare_with(study, gains, optimum.clone(), &floris_table, &quiet)?;
    plants.push(Plant {
        deflection_scale: study.plant.deflection_scale,
        setups: vec![("open_loop", base.setup.clone())],
    });
    for &scale in &cfg.deflection_scales {
        let s = plant_study(study, scale);
        // FF yaw and table from the model (the unscaled one: the FF never sees [plant]);
        // open-loop set-points from the scaled plant's own open-loop FF run.
        let open_loop =
            study::prepare_with(&s, gains, optimum.clone(), &floris_table, &quiet)?.setup;
        let mut model = open_loop.clone();
        model.fixed.wake_centre_m = base.optimum.wake_centre_m.clone();
        plants.push(Plant {
            deflection_scale: scale,
            setups: vec![("model", model), ("open_loop", open_loop)],
        });
    }

    let seeds: Vec<u64> = (0..cfg.seeds).map(|i| study.seed + i).collect();
    let mut jobs = Vec::new();
    for &cross in &cfg.cross_winds_mps {
        for c in CONTROLLERS {
            for &seed in &seeds {
                jobs.push(Job {
                    plant: 0,
                    setup: 0,
                    cross_wind_mps: cross,
                    controller: c,
                    seed,
                });
            }
        }
    }
    // The mismatch scenario runs the fixed feedforward's controllers.
    let mismatch: Vec<Controller> = CONTROLLERS
        .into_iter()
        .filter(|c| !c.case.scheduled())
        .collect();
    for (p, plant) in plants.iter().enumerate().skip(1) {
        for &c in &mismatch {
            // BL and FF do not use the set-points: run them once (set-up 0).
            let setups = if !c.case.feedback() {
                0..1
            } else {
                0..plant.setups.len()
            };
            for setup in setups {
                for &seed in &seeds {
                    jobs.push(Job {
                        plant: p,
                        setup,
                        cross_wind_mps: 0.0,
                        controller: c,
                        seed,
                    });
                }
            }
        }
    }

    let steps = (study.simulation.end_time_s / study.simulation.dt_s).round() as u64;
    progress.stage(
        &format!("sweep: {} closed-loop runs", jobs.len()),
        steps * jobs.len() as u64,
    );
    let outcomes = jobs
        .par_iter()
        .map(|&job| {
            let (_, setup) = &plants[job.plant].setups[job.setup];
            let mut setup = setup.clone();
            setup.study.seed = job.seed;
            setup.study.lidar.frame = job.controller.frame.unwrap_or(study.lidar.frame);
            let spec = RunSpec {
                case: job.controller.case,
                cross_wind_mps: job.cross_wind_mps,
                snapshots: false,
                estimate_all: false,
            };
            let rec: Record = run(&setup, spec, &|n| progress.inc(n))?;
            let mask = crate::closed_loop::feedback_mask(&setup.study)?;
            Ok(Outcome {
                job,
                energy_mwh: energy(&rec, &setup.study).total_mwh,
                wake_error_rms_m: wake_error_rms_m(
                    &rec,
                    setup.study.simulation.error_window_s,
                    &mask,
                ),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();

    #[allow(
        clippy::float_cmp,
        reason = "the key is the very f64 copied from the job list"
    )]
    let find = |plant: usize, setup: usize, cross: f64, c: Controller, seed: u64| {
        outcomes.iter().find(|o| {
            o.job.plant == plant
                && o.job.setup == setup
                && o.job.cross_wind_mps == cross
                && o.job.controller == c
                && o.job.seed == seed
        })
    };
    let row = |scenario: &'static str,
               plant: usize,
               setup: usize,
               cross: f64,
               c: Controller|
     -> Result<Row> {
        let (mut energies, mut gains_pct, mut errors) = (vec![], vec![], vec![]);
        for &seed in &seeds {
            // BL and FF ran once per plant (set-up 0).
            let own_setup = if !c.case.feedback() { 0 } else { setup };
            let missing = || StudyError::NoData(format!("sweep run {} seed {seed}", c.key));
            let o = find(plant, own_setup, cross, c, seed).ok_or_else(missing)?;
            let bl = find(plant, 0, cross, BASELINE, seed).ok_or_else(missing)?;
            energies.push(o.energy_mwh);
            gains_pct.push(100.0 * (o.energy_mwh / bl.energy_mwh - 1.0));
            errors.push(o.wake_error_rms_m);
        }
        let (e, es) = mean_std(&energies);
        let (g, gs) = mean_std(&gains_pct);
        let finite: Vec<f64> = errors.into_iter().filter(|v| v.is_finite()).collect();
        let p = &plants[plant];
        Ok(Row {
            scenario,
            cross_wind_mps: cross,
            deflection_scale: p.deflection_scale,
            setpoints: p.setups[setup].0,
            controller: c.key,
            seeds: seeds.len() as u64,
            energy_mwh_mean: e,
            energy_mwh_std: es,
            energy_mwh_by_seed: seeds
                .iter()
                .zip(&energies)
                .map(|(&seed, &energy_mwh)| SeedEnergy { seed, energy_mwh })
                .collect(),
            gain_pct_mean: g,
            gain_pct_std: gs,
            wake_error_rms_m_mean: (c.case != Case::Bl && !finite.is_empty())
                .then(|| mean_std(&finite).0),
        })
    };
    let mut rows = Vec::new();
    for &cross in &cfg.cross_winds_mps {
        for c in CONTROLLERS {
            rows.push(row("crosswind", 0, 0, cross, c)?);
        }
    }
    for (p, plant) in plants.iter().enumerate().skip(1) {
        for setup in 0..plant.setups.len() {
            for &c in &mismatch {
                rows.push(row("mismatch", p, setup, 0.0, c)?);
            }
        }
    }
    Ok(SweepResult { rows })
}

/// Mean and sample standard deviation.
fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

/// Writes `sweep.json`, `sweep.csv` and `gain_vs_cross_wind.png` into `dir`.
pub fn write_outputs(dir: &Path, result: &SweepResult) -> Result<()> {
    let json =
        serde_json::to_string_pretty(result).map_err(|e| StudyError::NoData(e.to_string()))?;
    write_text(&dir.join("sweep.json"), &(json + "\n"))?;
    let mut csv = String::from(
        "scenario,cross_wind_mps,deflection_scale,setpoints,controller,seeds,energy_mwh_mean,\
         energy_mwh_std,gain_pct_mean,gain_pct_std,wake_error_rms_m_mean\n",
    );
    for r in &result.rows {
        csv += &format!(
            "{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{}\n",
            r.scenario,
            r.cross_wind_mps,
            r.deflection_scale,
            r.setpoints,
            r.controller,
            r.seeds,
            r.energy_mwh_mean,
            r.energy_mwh_std,
            r.gain_pct_mean,
            r.gain_pct_std,
            r.wake_error_rms_m_mean
                .map_or(String::new(), |v| format!("{v:.3}"))
        );
    }
    write_text(&dir.join("sweep.csv"), &csv)?;
    gain_plot(&dir.join("gain_vs_cross_wind.png"), result)
}

/// Gain over BL against the cross-wind, one series per controller, error bars ± 1 std.
fn gain_plot(path: &Path, result: &SweepResult) -> Result<()> {
    ensure_parent(path)?;
    let err = |e: String| StudyError::NoData(format!("{}: {e}", path.display()));
    let rows: Vec<&Row> = result
        .rows
        .iter()
        .filter(|r| r.scenario == "crosswind" && r.controller != "bl")
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (-0.1f64, 0.1f64, 0.0f64, 0.0f64);
    for r in &rows {
        x0 = x0.min(r.cross_wind_mps - 0.1);
        x1 = x1.max(r.cross_wind_mps + 0.1);
        y0 = y0.min(r.gain_pct_mean - r.gain_pct_std);
        y1 = y1.max(r.gain_pct_mean + r.gain_pct_std);
    }
    let pad = 0.05 * (y1 - y0).max(1.0);
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Energy gain over BL (paired seeds) vs cross-wind, mean ± std",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("cross-wind (m/s)")
        .y_desc("gain over BL (%)")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let colours = [BLUE, RED, GREEN, MAGENTA, BLACK];
    for (i, c) in CONTROLLERS[1..].iter().enumerate() {
        let colour = colours[i % colours.len()];
        // A small horizontal offset per controller keeps the error bars apart.
        let dx = (i as f64 - 2.0) * 0.02;
        let mut pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter(|r| r.controller == c.key)
            .map(|r| (r.cross_wind_mps + dx, r.gain_pct_mean, r.gain_pct_std))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.0, p.1)),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?
            .label(c.key)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|p| {
                PathElement::new(
                    vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)],
                    colour.stroke_width(1),
                )
            }))
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
            )
            .map_err(|e| err(e.to_string()))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// The rows as a Markdown table (gain mean ± std per controller and cross-wind, then the
/// mismatch rows).
pub fn table_text(result: &SweepResult) -> String {
    let mut t = String::from(
        "| scenario | cross-wind (m/s) | deflection scale | set-points | controller | energy (MWh) | gain over BL (%) | wake error RMS (m) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in &result.rows {
        t += &format!(
            "| {} | {:+.2} | {:.1} | {} | {} | {:.3} ± {:.3} | {:+.2} ± {:.2} | {} |\n",
            r.scenario,
            r.cross_wind_mps,
            r.deflection_scale,
            r.setpoints,
            r.controller,
            r.energy_mwh_mean,
            r.energy_mwh_std,
            r.gain_pct_mean,
            r.gain_pct_std,
            r.wake_error_rms_m_mean
                .map_or("–".to_string(), |v| format!("{v:.1}"))
        );
    }
    t
}
