//! `cargo xtask design`: identification experiments in the simulator, the plant (yaw → wake
//! centre at 3 D) identified with delay, and the PI tuned by fixed-structure H∞ with the
//! paper's weights — on every stepped turbine's model at once (`plants = "per_turbine"`,
//! multi-model H∞) or on the fit to their pooled mean response (`plants = "pooled"`).

use std::path::Path;

use hinf_tune::c64;
use hinf_tune::{
    BodeData, ControlLaw, Criterion, Design, FrequencyResponse, Margins, Options, Plant, Problem,
    StepFit, StepModel, Structure, Tf, Weights, fit_rational, fit_step,
};
use rayon::prelude::*;
use serde::Serialize;
use wake_dyn_sim::Simulation;

use crate::closed_loop::sim_config;
use crate::config::{DesignConfig, IdentModel, Plants, StudyConfig};
use crate::error::{Result, StudyError};
use crate::estimator::WakeEstimator;
use crate::gains::{
    DesignPlants, Gains, IdentifiedModel, ModelRecord, Rational, RecordedPlant, VERSION,
};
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

/// Everything the design produced.
#[derive(Debug, Clone)]
pub struct DesignResult {
    /// The gains file content.
    pub gains: Gains,
    /// The design model: the plant the PI was designed on (for `per_turbine`, the turbine model
    /// on which its κ is largest).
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
    let mut est = WakeEstimator::new(&sim, study)?;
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
        est.update(&sim, k, direction, expected_m)?;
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
    match design.model {
        IdentModel::Fopdt => StepModel::Fopdt,
        IdentModel::Sopdt => StepModel::Sopdt,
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
    // Checked before any experiment allocates its record (issue 13).
    let steps = crate::limits::sim_steps(
        "simulation.dt_s (over design.step_time_s + 2 × design.hold_s)",
        design.step_time_s + 2.0 * design.hold_s,
        dt,
    )? as u64;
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

/// The H∞ problem on a set of plants (one PI for all; loop closed as u = −K e, the plants'
/// gains being negative).
fn problem(plants: &[Tf], design: &DesignConfig) -> Result<(Problem, Weights)> {
    let weights = Weights::paper(
        design.omega_b_rad_s,
        design.a,
        design.m,
        design.omega_d_rad_s,
        design.r,
    )?;
    let problem = Problem::new_multi(
        plants.iter().cloned().map(Plant::Tf).collect(),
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
    Ok((problem, weights))
}

/// Step 3: the PI by fixed-structure H∞ on `plants` at once (κ the largest over them; one
/// plant for the pooled or the seed design).
pub fn synthesize(plants: &[Tf], design: &DesignConfig) -> Result<(Design, Weights)> {
    let (problem, weights) = problem(plants, design)?;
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
    let seed = match seed_dir {
        Some(dir) => {
            let data = BodeData::from_csv_pair(
                dir.join("plant_bode_mag.csv"),
                dir.join("plant_bode_phase.csv"),
            )?;
            // The seed plant: an exact 5-pole / 2-zero rational model (data/README.md).
            Some(fit_rational(&data, 2, 5)?)
        }
        None => None,
    };
    let (responses, fits) = match seed {
        Some(_) => (Vec::new(), Vec::new()),
        None => identify(study, design, progress)?,
    };
    // The identified models: each turbine's fit, then the pooled fit (last).
    let models = fits
        .iter()
        .map(|f| f.fit.tf())
        .collect::<Result<Vec<_>, _>>()?;
    let per_turbine = design.plants == Plants::PerTurbine;
    let designed_on: Vec<Tf> = match &seed {
        Some(fit) => vec![fit.tf.clone()],
        None if per_turbine => models[..models.len() - 1].to_vec(),
        None => vec![models[models.len() - 1].clone()],
    };
    progress.stage("H-infinity synthesis", 1);
    let (d, weights) = synthesize(&designed_on, design)?;
    progress.finish();
    let controller = Tf::rational(&[d.params[0], d.params[1]], &[1.0, 0.0])?;
    let plant = designed_on[binding(&d)].clone();
    let (recorded, models, per_turbine_margins, mode) = match &seed {
        Some(fit) => {
            let rational = Rational {
                num: fit.tf.num().to_vec(),
                den: fit.tf.den().to_vec(),
                delay_s: fit.tf.delay_s(),
                dc_gain: fit.tf.dc_gain(),
                max_mag_err_db: fit.max_mag_err_db,
                max_phase_err_deg: fit.max_phase_err_deg,
            };
            let seed = RecordedPlant::Seed(rational);
            (seed, Vec::new(), Vec::new(), DesignPlants::Seed)
        }
        None => {
            let r = record_identified(&fits, &d, per_turbine, design)?;
            let mode = match design.plants {
                Plants::PerTurbine => DesignPlants::PerTurbine,
                Plants::Pooled => DesignPlants::Pooled,
            };
            (r.plant, r.models, r.per_turbine_margins, mode)
        }
    };
    let gains = Gains {
        version: VERSION,
        kp: d.params[0],
        ki: d.params[1],
        kappa: d.kappa,
        plant: recorded,
        margins: d.margins.into(),
        design_plants: Some(mode),
        models,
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

/// The design model among the plants designed on: the only one, or the one on which κ is
/// largest (the binding plant).
fn binding(d: &Design) -> usize {
    (0..d.plant_kappa.len())
        .max_by(|&a, &b| d.plant_kappa[a].total_cmp(&d.plant_kappa[b]))
        .unwrap_or(0)
}

/// What a gains file records of an identified design (see [`record_identified`]).
struct Recorded {
    /// `Gains::plant`: the fits, the design model last.
    plant: RecordedPlant,
    /// `Gains::models`: the PI on every model, in the order of `plant`.
    models: Vec<ModelRecord>,
    /// (turbine, margins) on each turbine's model.
    per_turbine_margins: Vec<(usize, Margins)>,
}

/// The identified part of the gains file for design `d` on `fits` (each turbine's, then the
/// pooled one): the fits with the design model last (the study's check reads the last), the PI
/// on every model (turbines, designed_on, verified κ, margins) in the same order, and the
/// margins on each turbine's model.
fn record_identified(
    fits: &[Identified],
    d: &Design,
    per_turbine: bool,
    design: &DesignConfig,
) -> Result<Recorded> {
    let models = fits
        .iter()
        .map(|f| f.fit.tf())
        .collect::<Result<Vec<_>, _>>()?;
    // One multi-model problem over every model: verified κ and margins per model.
    let (all, _) = problem(&models, design)?;
    let kappas = all.plant_kappa(&d.params)?;
    let margins = all.plant_margins(&d.params)?;
    let pooled = fits.len() - 1;
    let design_index = if per_turbine { binding(d) } else { pooled };
    let is_designed_on = |i: usize| (i < pooled) == per_turbine;
    // The models not designed on, then those designed on, the design model last.
    let mut order: Vec<usize> = (0..fits.len()).filter(|&i| !is_designed_on(i)).collect();
    order.extend((0..fits.len()).filter(|&i| is_designed_on(i) && i != design_index));
    order.push(design_index);
    let plant = RecordedPlant::Identified(
        order
            .iter()
            .map(|&i| IdentifiedModel {
                turbines: fits[i].turbines.clone(),
                fit: (&fits[i].fit).into(),
            })
            .collect(),
    );
    let models = order
        .iter()
        .map(|&i| ModelRecord {
            turbines: fits[i].turbines.clone(),
            designed_on: is_designed_on(i),
            kappa: kappas[i],
            margins: margins[i].into(),
        })
        .collect();
    let per_turbine_margins = (0..pooled)
        .map(|i| (fits[i].turbines[0], margins[i]))
        .collect();
    Ok(Recorded {
        plant,
        models,
        per_turbine_margins,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(gain: f64, tau_s: f64, delay_s: f64) -> StepFit {
        StepFit {
            gain,
            time_constants_s: vec![tau_s],
            delay_s,
            vaf_percent: f64::NAN,
            rms_residual: f64::NAN,
        }
    }

    /// The 4-seed fits of T1, T4 and their pooled mean (out/design/gains.json, rounded).
    fn fits() -> Vec<Identified> {
        vec![
            Identified {
                turbines: vec![0],
                fit: fit(-0.750, 4.33, 34.8),
            },
            Identified {
                turbines: vec![3],
                fit: fit(-1.022, 66.5, 13.0),
            },
            Identified {
                turbines: vec![0, 3],
                fit: fit(-0.873, 42.2, 14.0),
            },
        ]
    }

    #[test]
    fn per_turbine_design_records_its_binding_model_last() {
        let config = DesignConfig::default();
        let fits = fits();
        let turbines: Vec<Tf> = fits[..2].iter().map(|f| f.fit.tf().unwrap()).collect();
        let (d, _) = synthesize(&turbines, &config).unwrap();
        let r = record_identified(&fits, &d, true, &config).unwrap();
        let (RecordedPlant::Identified(plant), models, margins) =
            (r.plant, r.models, r.per_turbine_margins)
        else {
            panic!("an identified design records identified models");
        };
        // Pooled first (not designed on), then the turbines, the binding one last.
        assert_eq!(plant[0].turbines, vec![0, 3]);
        assert!(!models[0].designed_on);
        let last = models.last().unwrap();
        assert!(last.designed_on);
        assert_eq!(last.turbines, plant.last().unwrap().turbines);
        // κ of the design is the largest over the models designed on and is the last one's.
        // (verified on the design's refined grid there, one frequency more: equal to 1e-9)
        assert!((last.kappa - d.kappa).abs() <= 1e-9 * d.kappa);
        for m in &models[1..] {
            assert!(m.kappa <= d.kappa * (1.0 + 1e-9));
        }
        // The last entry is the model the study's Nyquist check reads: the PI stabilises it,
        // and every turbine model.
        let k = Tf::rational(&[d.params[0], d.params[1]], &[1.0, 0.0]).unwrap();
        for f in &fits[..2] {
            let l = f.fit.tf().unwrap().neg().series(&k);
            assert!(hinf_tune::stable_by_nyquist_tf(&l).unwrap());
        }
        assert_eq!(margins.iter().map(|m| m.0).collect::<Vec<_>>(), vec![0, 3]);
        assert!(
            margins
                .iter()
                .all(|(_, m)| m.gain_margin > 1.0 && m.phase_margin_deg > 0.0)
        );
    }

    #[test]
    fn pooled_design_records_the_pooled_model_last() {
        let config = DesignConfig::default();
        let fits = fits();
        let (d, _) = synthesize(&[fits[2].fit.tf().unwrap()], &config).unwrap();
        let r = record_identified(&fits, &d, false, &config).unwrap();
        let RecordedPlant::Identified(plant) = r.plant else {
            panic!("an identified design records identified models");
        };
        assert_eq!(plant.last().unwrap().turbines, vec![0, 3]);
        assert_eq!(r.models.iter().filter(|m| m.designed_on).count(), 1);
        assert!((r.models.last().unwrap().kappa - d.kappa).abs() <= 1e-9 * d.kappa);
    }

    #[test]
    fn unknown_plants_mode_is_a_typed_error_naming_the_key() {
        let e = DesignConfig::from_toml_str("plants = \"both\"\n").unwrap_err();
        let text = e.to_string();
        assert!(text.contains("plants") && text.contains("both"), "{text}");
        assert_eq!(
            DesignConfig::from_toml_str("plants = \"pooled\"\n")
                .unwrap()
                .plants,
            Plants::Pooled
        );
    }
}
