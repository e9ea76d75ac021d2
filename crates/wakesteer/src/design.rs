//! `cargo xtask design`: identification experiments in the simulator, the plant (yaw → wake
//! centre at 3 D) identified with delay, and the PI tuned by fixed-structure H∞ with the
//! paper's weights.

use std::path::Path;

use faer::c64;
use hinf_tune::{
    BodeData, ControlLaw, Criterion, Design, FrequencyResponse, Margins, Options, Plant, Problem,
    StepFit, StepModel, Structure, Tf, Weights, fit_rational, fit_step,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use wake_dyn_sim::Simulation;

use crate::closed_loop::sim_config;
use crate::config::{DesignConfig, StudyConfig};
use crate::error::{Result, StudyError};
use crate::estimator::WakeEstimator;
use crate::study::Progress;

/// A measured step response: the ensemble mean over seeds and over the step and the step
/// back (the latter negated), relative to the level before the step.
#[derive(Debug, Clone, Serialize)]
pub struct StepResponse {
    /// The stepped turbine (0-based).
    pub turbine: usize,
    /// Time since the step command (s).
    pub time_s: Vec<f64>,
    /// Commanded yaw change (deg): 0 before the step, the step after.
    pub input_deg: Vec<f64>,
    /// Mean wake-centre change (m).
    pub output_m: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

/// One identified model.
#[derive(Debug, Clone, Serialize)]
pub struct Identified {
    /// The turbine(s) it was fitted to.
    pub turbines: Vec<usize>,
    /// The fit (gain m/deg, time constants, delay, VAF).
    pub fit: StepFit,
}

/// The gains file `sim-3x3` reads, and `design --json`'s output.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Gains {
    /// Kp (deg/m).
    pub kp: f64,
    /// Ki (deg/(m s)).
    pub ki: f64,
    /// The H∞ bound κ reached.
    pub kappa: f64,
    /// Where the plant came from: `identified` or `seed`.
    pub plant_source: String,
    /// The plant model (JSON of the identified fit, or the seed fit's poles/zeros summary).
    pub plant: serde_json::Value,
    /// Margins of the loop −G K.
    pub margins: serde_json::Value,
}

/// Everything the design produced.
#[derive(Debug, Clone)]
pub struct DesignResult {
    /// The gains file content.
    pub gains: Gains,
    /// The plant the PI was designed on.
    pub plant: Tf,
    /// The controller.
    pub controller: Tf,
    /// The weights.
    pub weights: Weights,
    /// Measured step responses (empty for `--plant seed`).
    pub responses: Vec<StepResponse>,
    /// Per-turbine fits and the pooled fit (last), empty for `--plant seed`.
    pub fits: Vec<Identified>,
    /// Margins of the designed loop on each per-turbine model (turbine, margins).
    pub per_turbine_margins: Vec<(usize, Margins)>,
    /// The synthesis result.
    pub design: Design,
}

/// One experiment: the fixed feedforward yaw, turbine `k` stepped by `step_deg` at
/// `step_time_s` and back after `hold_s`; returns (time, command of k, raw lidar estimate of k).
fn experiment(
    study: &StudyConfig,
    design: &DesignConfig,
    ff_yaw_deg: &[f64],
    expected_m: f64,
    k: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut config = sim_config(study)?;
    config.initial_yaw_deg = Some(ff_yaw_deg.to_vec());
    let mut sim = Simulation::new(config, seed)?;
    let mut est = WakeEstimator::new(&sim, &study.lidar)?;
    let dt = study.simulation.dt_s;
    let t_end = design.step_time_s + 2.0 * design.hold_s;
    let steps = (t_end / dt).round() as usize;
    let direction = study.flow().wind_direction_deg;
    let mut yaw = ff_yaw_deg.to_vec();
    let (mut t, mut u, mut y) = (
        Vec::with_capacity(steps),
        Vec::with_capacity(steps),
        Vec::with_capacity(steps),
    );
    for _ in 0..steps {
        let now = sim.time_s();
        let on = now >= design.step_time_s && now < design.step_time_s + design.hold_s;
        yaw[k] = ff_yaw_deg[k] + if on { design.step_deg } else { 0.0 };
        est.update(&sim, k, direction, expected_m);
        t.push(now);
        u.push(yaw[k]);
        y.push(est.raw_m(k));
        sim.step(dt, &yaw)?;
        progress.inc(1);
    }
    Ok((t, u, y))
}

/// The ensemble-mean response of one turbine over its experiments.
fn mean_response(
    k: usize,
    runs: &[(Vec<f64>, Vec<f64>, Vec<f64>)],
    design: &DesignConfig,
    dt: f64,
) -> Result<StepResponse> {
    let pre_s = 0.25 * design.hold_s;
    let len = (design.hold_s / dt).round() as usize;
    let pre = (pre_s / dt).round() as usize;
    let mut sum = vec![0.0; pre + len];
    let mut count = vec![0usize; pre + len];
    let mut segments = 0;
    for (t, _, y) in runs {
        for (edge_s, sign) in [
            (design.step_time_s, 1.0),
            (design.step_time_s + design.hold_s, -1.0),
        ] {
            let Some(i0) = t.iter().position(|&x| x >= edge_s - 1e-9) else {
                continue;
            };
            if i0 < pre || i0 + len > y.len() {
                continue;
            }
            let base: Vec<f64> = y[i0 - pre..i0]
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            if base.is_empty() {
                continue;
            }
            let level = base.iter().sum::<f64>() / base.len() as f64;
            for j in 0..pre + len {
                let v = y[i0 - pre + j];
                if v.is_finite() {
                    sum[j] += sign * (v - level);
                    count[j] += 1;
                }
            }
            segments += 1;
        }
    }
    if segments == 0 || count.iter().all(|&c| c == 0) {
        return Err(StudyError::NoData(format!(
            "no usable wake estimates for turbine T{}",
            k + 1
        )));
    }
    // Gaps (every segment a dropout) hold the previous mean.
    let mut output = Vec::with_capacity(sum.len());
    let mut last = 0.0;
    for (s, c) in sum.iter().zip(&count) {
        if *c > 0 {
            last = s / *c as f64;
        }
        output.push(last);
    }
    let time_s: Vec<f64> = (0..pre + len)
        .map(|j| (j as f64 - pre as f64) * dt)
        .collect();
    let input_deg = time_s
        .iter()
        .map(|&t| if t >= 0.0 { design.step_deg } else { 0.0 })
        .collect();
    Ok(StepResponse {
        turbine: k,
        time_s,
        input_deg,
        output_m: output,
        segments,
    })
}

fn step_model(design: &DesignConfig) -> StepModel {
    match design.model.as_str() {
        "fopdt" => StepModel::Fopdt,
        _ => StepModel::Sopdt,
    }
}

/// Steps 1–2: the experiments and the identified models (per turbine, then pooled).
pub fn identify(
    study: &StudyConfig,
    design: &DesignConfig,
    progress: &dyn Progress,
) -> Result<(Vec<StepResponse>, Vec<Identified>)> {
    let optimum = crate::feedforward::optimum(study)?;
    let n = study.case.farm.len();
    if let Some(&k) = design.turbines.iter().find(|&&k| k >= n) {
        return Err(StudyError::InvalidValue {
            field: "turbines".into(),
            value: k as f64,
            expected: "a turbine index of the farm",
        });
    }
    let jobs: Vec<(usize, u64)> = design
        .turbines
        .iter()
        .flat_map(|&k| design.seeds.iter().map(move |&s| (k, s)))
        .collect();
    let dt = study.simulation.dt_s;
    let steps = ((design.step_time_s + 2.0 * design.hold_s) / dt).round() as u64;
    progress.stage("identification experiments", steps * jobs.len() as u64);
    let runs = jobs
        .par_iter()
        .map(|&(k, seed)| {
            experiment(
                study,
                design,
                &optimum.yaw_deg,
                optimum.wake_centre_m[k],
                k,
                seed,
                progress,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();

    let model = step_model(design);
    let mut responses = Vec::new();
    let mut fits = Vec::new();
    for &k in &design.turbines {
        let mine: Vec<_> = jobs
            .iter()
            .zip(&runs)
            .filter(|((j, _), _)| *j == k)
            .map(|(_, r)| r.clone())
            .collect();
        let r = mean_response(k, &mine, design, dt)?;
        let fit = fit_step(&r.time_s, &r.input_deg, &r.output_m, model)?;
        fits.push(Identified {
            turbines: vec![k],
            fit,
        });
        responses.push(r);
    }
    // The design model: the fit to the mean of every turbine's response (one PI for all, as
    // in the paper).
    let m = responses.len() as f64;
    let pooled: Vec<f64> = (0..responses[0].output_m.len())
        .map(|j| responses.iter().map(|r| r.output_m[j]).sum::<f64>() / m)
        .collect();
    let fit = fit_step(
        &responses[0].time_s,
        &responses[0].input_deg,
        &pooled,
        model,
    )?;
    fits.push(Identified {
        turbines: design.turbines.clone(),
        fit,
    });
    Ok((responses, fits))
}

/// Step 3: the PI by fixed-structure H∞ on `plant` (loop closed as u = −K e, the plant's gain
/// being negative).
pub fn synthesize(plant: &Tf, design: &DesignConfig) -> Result<(Design, Weights)> {
    let weights = Weights::paper(
        design.omega_b_rad_s,
        design.a,
        design.m,
        design.omega_d_rad_s,
        design.r,
    )?;
    let problem = Problem::new(
        Plant::Tf(plant.clone()),
        ControlLaw::Reversed,
        weights.clone(),
        Structure::pi(),
        Criterion::Stacked,
        Problem::grid(
            design.grid_rad_s[0],
            design.grid_rad_s[1],
            design.grid_points,
        ),
    )?;
    Ok((problem.synthesize(&Options::default())?, weights))
}

/// The whole design on the identified plant (`seed_dir = None`) or on the seed's Bode data
/// in `seed_dir` (`plant_bode_mag.csv`, `plant_bode_phase.csv`).
pub fn run(
    study: &StudyConfig,
    design: &DesignConfig,
    seed_dir: Option<&Path>,
    progress: &dyn Progress,
) -> Result<DesignResult> {
    let (plant, responses, fits, plant_json, source) = match seed_dir {
        Some(dir) => {
            let data = BodeData::from_csv_pair(
                dir.join("plant_bode_mag.csv"),
                dir.join("plant_bode_phase.csv"),
            )?;
            // The seed plant: an exact 5-pole / 2-zero rational model (data/README.md).
            let fit = fit_rational(&data, 2, 5)?;
            let json = serde_json::json!({
                "num": fit.tf.num(), "den": fit.tf.den(), "delay_s": fit.tf.delay_s(),
                "dc_gain": fit.tf.dc_gain(), "max_mag_err_db": fit.max_mag_err_db,
                "max_phase_err_deg": fit.max_phase_err_deg,
            });
            (fit.tf, Vec::new(), Vec::new(), json, "seed")
        }
        None => {
            let (responses, fits) = identify(study, design, progress)?;
            let pooled = fits.last().expect("identify returns the pooled fit");
            let json = serde_json::to_value(&fits).unwrap_or_default();
            (pooled.fit.tf()?, responses, fits, json, "identified")
        }
    };
    progress.stage("H-infinity synthesis", 1);
    let (d, weights) = synthesize(&plant, design)?;
    progress.finish();
    let controller = Tf::rational(&[d.params[0], d.params[1]], &[1.0, 0.0])?;
    let grid = Problem::grid(design.grid_rad_s[0], design.grid_rad_s[1], 2000);
    let per_turbine_margins = fits
        .iter()
        .filter(|f| f.turbines.len() == 1)
        .map(|f| {
            let l = f.fit.tf()?.neg().series(&controller);
            Ok((f.turbines[0], hinf_tune::margins(&l, &grid)))
        })
        .collect::<Result<Vec<_>>>()?;
    let gains = Gains {
        kp: d.params[0],
        ki: d.params[1],
        kappa: d.kappa,
        plant_source: source.into(),
        plant: plant_json,
        margins: serde_json::to_value(d.margins).unwrap_or_default(),
    };
    Ok(DesignResult {
        gains,
        plant,
        controller,
        weights,
        responses,
        fits,
        per_turbine_margins,
        design: d,
    })
}

/// Bode data of a response on `omega_rad_s`: (frequency Hz, magnitude dB, phase deg).
pub fn bode(f: &impl FrequencyResponse, omega_rad_s: &[f64]) -> Vec<(f64, f64, f64)> {
    omega_rad_s
        .iter()
        .map(|&w| {
            let r: c64 = f.response(w);
            (
                w / (2.0 * std::f64::consts::PI),
                20.0 * r.norm().log10(),
                r.arg().to_degrees(),
            )
        })
        .collect()
}

/// The fitted model's response to a unit step at t = 0 (analytic, so a stiff fitted lag
/// cannot slow it down).
pub fn unit_step(fit: &StepFit, time_s: f64) -> f64 {
    let t = time_s - fit.delay_s;
    if t <= 0.0 {
        return 0.0;
    }
    let shape = match fit.time_constants_s.as_slice() {
        [] => 1.0,
        [a] => 1.0 - (-t / a).exp(),
        [a, b, ..] if (a - b).abs() > 1e-9 * a => {
            1.0 - (a * (-t / a).exp() - b * (-t / b).exp()) / (a - b)
        }
        [a, ..] => 1.0 - (1.0 + t / a) * (-t / a).exp(),
    };
    fit.gain * shape
}

/// Reads a gains file.
pub fn read_gains(path: &Path) -> Result<Gains> {
    let text = std::fs::read_to_string(path).map_err(|source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| StudyError::Parse {
        what: path.display().to_string(),
        path: ".".into(),
        message: e.to_string(),
    })
}
