//! The sweep (`wakesteer sweep`, `cargo xtask sweep`, issues 11 and 24): which controller pays,
//! in which inflow, and by how much against the oracle.
//!
//! The families of [`crate::scenario`] on the study's farm, each variant one departure from
//! the study (`[sweep]`); every controller of `[sweep] controllers` in every variant, every
//! run in parallel:
//!
//! - `crosswind`: the study's cross-wind event of each size (0 = no disturbance: the study
//!   itself, every family's neutral point); `direction_drift`: the inflow direction drifting
//!   from the inflow boundary. Set-points from the study's open-loop FF run;
//! - `mismatch`, `recovery_mismatch`: the plant's deflection or its wake expansion scaled,
//!   the feedforward from the unscaled model; FB set-points from the model (its wake centres
//!   at 3 D) or from the open-loop FF run of the scaled plant;
//! - `vane_bias`, `lidar_dropout`: biased vanes, lost scans; `conditions`: another wind speed
//!   or turbulence intensity, the feedforward re-solved for it. Set-points from each plant's
//!   own open-loop FF run.
//!
//! A row's runs are `[sweep] seeds` runs: seeds as antithetic pairs (the seed's turbulence as
//! drawn and negated, `[turbulence] antithetic`), or independent. Every gain is paired
//! against BL with the same seed, pair member and variant, over the study's counted window
//! (spin-up to end); its standard error is over the pair means ([`stats`]).

mod output;
pub mod stats;

use std::collections::HashMap;

use farm_controller::PiGains;
use lidar_fit::Frame;
use rayon::prelude::*;
use serde::Serialize;
use wake_dyn_sim::DirectionDrift;

pub use self::output::{table_text, variant_label, write_outputs};
pub use self::stats::{VarianceReduction, Verdict};
use crate::closed_loop::{RunSpec, Setup, feedback_mask, run};
use crate::config::{StudyConfig, YawReference};
use crate::controller::Case;
use crate::error::{Result, StudyError};
use crate::figures::{RunFigures, run_figures};
pub use crate::scenario::{Scenario, SweepController};
use crate::study::{self, Progress, energy};

impl SweepController {
    /// The study case the loop runs, and for FF+FB the frame it holds (the study's `[lidar]
    /// frame` otherwise).
    pub const fn case_and_frame(self) -> (Case, Option<Frame>) {
        match self {
            Self::Bl => (Case::Bl, None),
            Self::Ff => (Case::Ff, None),
            Self::FfFb => (Case::FfFb, Some(Frame::Reference)),
            Self::FfFbFlow => (Case::FfFb, Some(Frame::Flow)),
            Self::Ffs => (Case::Ffs, None),
            Self::FfsFb => (Case::FfsFb, None),
            Self::Ffa => (Case::Ffa, None),
            Self::FfaFb => (Case::FfaFb, None),
            Self::Oracle => (Case::Oracle, None),
        }
    }

    /// Whether its rows name a set-point source: every controller but `ffa` and `ffa_fb`
    /// (whose set-points are the adapted model's, moved with its estimates) and the oracle
    /// (which holds none); BL's is the plant's first source, the one its runs share with FF's
    /// and FFS's.
    fn labelled(self) -> bool {
        !matches!(self, Self::Ffa | Self::FfaFb | Self::Oracle)
    }

    fn feedback(self) -> bool {
        self.case_and_frame().0.feedback()
    }
}

/// The baseline every gain is paired against.
const BASELINE: SweepController = SweepController::Bl;

/// Where a feedback controller's wake-centre set-points come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Setpoints {
    /// The mean lidar estimates of the plant's own open-loop FF run (no disturbance).
    OpenLoop,
    /// The model's wake centres at 3 D (FLORIS's prediction, the scheduled table's unshifted).
    Model,
}

impl Setpoints {
    /// The name in rows and files.
    pub fn key(self) -> &'static str {
        match self {
            Self::OpenLoop => "open_loop",
            Self::Model => "model",
        }
    }
}

/// A drift as a row shows it: every parameter key present, null where the kind has none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriftRow {
    /// `ou` (Ornstein–Uhlenbeck) or `ramp`.
    pub kind: &'static str,
    /// The OU's standard deviation (deg).
    pub std_deg: Option<f64>,
    /// The OU's time scale (s).
    pub time_scale_s: Option<f64>,
    /// The ramp's change of direction (deg).
    pub ramp_deg: Option<f64>,
    /// The ramp's duration (s).
    pub ramp_s: Option<f64>,
    /// When the ramp starts at the inflow boundary (s).
    pub start_time_s: Option<f64>,
}

impl DriftRow {
    fn of(d: &DirectionDrift) -> Self {
        match *d {
            DirectionDrift::OrnsteinUhlenbeck {
                std_deg,
                time_scale_s,
            } => Self {
                kind: "ou",
                std_deg: Some(std_deg),
                time_scale_s: Some(time_scale_s),
                ramp_deg: None,
                ramp_s: None,
                start_time_s: None,
            },
            DirectionDrift::Ramp {
                start_time_s,
                ramp_deg,
                ramp_s,
            } => Self {
                kind: "ramp",
                std_deg: None,
                time_scale_s: None,
                ramp_deg: Some(ramp_deg),
                ramp_s: Some(ramp_s),
                start_time_s: Some(start_time_s),
            },
        }
    }
}

/// A variant's parameters, every one in every row (the study's value where the family does
/// not change it), read from the study its runs ran.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Params {
    /// Cross-wind (m/s).
    pub cross_wind_mps: f64,
    /// The plant's deflection over the model's.
    pub deflection_scale: f64,
    /// The plant's wake expansion rates over the model's.
    pub expansion_scale: f64,
    /// Every vane's bias (deg, > 0 = measured clockwise of the true).
    pub vane_bias_deg: f64,
    /// Probability that a lidar scan is lost (`[lidar] scan_dropout_probability`).
    pub dropout_probability: f64,
    /// Mean wind speed (m/s).
    pub wind_speed_mps: f64,
    /// Ambient turbulence intensity.
    pub turbulence_intensity: f64,
    /// The direction drift, if any.
    pub drift: Option<DriftRow>,
    /// What the nacelles were steered against ([`Scenario::yaw_reference`]).
    pub yaw_reference: YawReference,
}

impl Params {
    fn of(study: &StudyConfig, cross_wind_mps: f64) -> Self {
        let flow = study.flow();
        Self {
            cross_wind_mps,
            deflection_scale: study.plant.deflection_scale,
            expansion_scale: study.plant.expansion_scale,
            vane_bias_deg: study.plant.vane_bias_deg,
            dropout_probability: study.lidar.scan_dropout_probability,
            wind_speed_mps: flow.wind_speed_mps,
            turbulence_intensity: flow.turbulence_intensity,
            drift: study.disturbance.direction_drift.as_ref().map(DriftRow::of),
            yaw_reference: study.controller.yaw_reference,
        }
    }
}

/// One row of the sweep's table (`--json`: `{"rows": [...]}`): a controller in a variant,
/// with one set-point source.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The family.
    pub scenario: Scenario,
    /// The variant's parameters (flat keys in JSON).
    #[serde(flatten)]
    pub params: Params,
    /// Where the set-points come from; `None` (null) for a controller that holds none.
    pub setpoints: Option<Setpoints>,
    /// The controller.
    pub controller: SweepController,
    /// Runs averaged (seeds × pair members).
    pub seeds: u64,
    /// Farm energy over the counted window, mean over runs (MWh).
    pub energy_mwh_mean: f64,
    /// Its std over runs (MWh).
    pub energy_mwh_std: f64,
    /// Every run's farm energy (MWh), in run order: what the means, stds and the paired
    /// gains are computed from.
    pub energy_mwh_by_seed: Vec<SeedEnergy>,
    /// Paired gain over BL, mean over runs (%).
    pub gain_pct_mean: f64,
    /// Its std over runs (%).
    pub gain_pct_std: f64,
    /// Its standard error (%): over the pair means for antithetic pairs, else over runs.
    pub gain_pct_sem: f64,
    /// This gain over the oracle's in the same variant; null on BL and the oracle, without
    /// an oracle row, or where the oracle gains nothing (≤ 0). The oracle is the steady
    /// optimum tracked step by step, not a bound: a dynamic controller may exceed 1.
    pub oracle_fraction: Option<f64>,
    /// |mean(estimate − set-point)| in the flow frame over the last `error_window_s`, mean
    /// over the fed-back turbines, then over runs (m); null where the run has none, and for a
    /// controller with feedback in the frame it does not hold (issue 24 item 2: FF and FFS
    /// rows carry both frames, FB rows their own).
    pub wake_bias_flow_m_mean: Option<f64>,
    /// The same in the reference frame (m).
    pub wake_bias_reference_m_mean: Option<f64>,
    /// RMS of estimate − set-point in the flow frame, likewise (m).
    pub wake_error_rms_flow_m_mean: Option<f64>,
    /// The same in the reference frame (m).
    pub wake_error_rms_reference_m_mean: Option<f64>,
    /// Yaw travel over the counted window, per turbine, mean over runs (deg).
    pub yaw_travel_deg_mean: f64,
    /// Share of the counted window the turbines' commanded yaw sits on a bound, mean over
    /// runs (%).
    pub time_at_bound_pct: f64,
    /// The variant the row belongs to (the targets compare rows of one variant).
    #[serde(skip)]
    pub(crate) variant: usize,
    /// The frame a controller with feedback holds its set-points in; `None` without one.
    #[serde(skip)]
    pub(crate) held_frame: Option<Frame>,
    /// Every run's figures, in run order.
    #[serde(skip)]
    pub(crate) runs: Vec<RunMetrics>,
}

/// One run's farm energy over the counted window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeedEnergy {
    /// The seed.
    pub seed: u64,
    /// Whether the run is the seed's antithetic partner (its turbulence negated).
    pub antithetic: bool,
    /// Farm energy (MWh).
    pub energy_mwh: f64,
}

/// The sweep's result.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    /// Every row, family by family in `[sweep] scenarios` order.
    pub rows: Vec<Row>,
    /// The targets, evaluated ([`Verdict`]).
    pub targets: Vec<Verdict>,
    /// What the antithetic pairs bought, per family and overall (none without pairs).
    pub variance_reduction: Vec<VarianceReduction>,
}

/// What one run gave: the figures its row averages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RunMetrics {
    pub energy_mwh: f64,
    /// Tracking, yaw travel and time at bound over the fed-back turbines
    /// ([`crate::figures::run_figures`]).
    pub figures: RunFigures,
}

impl RunMetrics {
    /// The bias in `frame` (m), where the run has set-points and estimates.
    pub fn bias_m(&self, frame: Frame) -> Option<f64> {
        self.figures.tracking(frame).map(|t| t.bias_m)
    }

    /// The RMS in `frame` (m), likewise.
    pub fn rms_m(&self, frame: Frame) -> Option<f64> {
        self.figures.tracking(frame).map(|t| t.rms_m)
    }
}

/// A plant the runs share: the study with a variant's departures (no disturbance), its
/// set-ups per set-point source (the open-loop one first) and its fed-back turbines.
struct Plant {
    setups: Vec<(Setpoints, Setup)>,
    fed_back: Vec<bool>,
}

/// What a plant is before its set-ups are made.
struct PlantSpec {
    study: StudyConfig,
    sources: &'static [Setpoints],
    /// Whether the feedforward is solved for this plant's own inflow (`conditions`) rather
    /// than the study's (the model's, whatever the plant's wakes and sensors do).
    own_feedforward: bool,
}

/// One parameter set of a family: its plant and the disturbance its runs add.
struct Variant {
    scenario: Scenario,
    plant: usize,
    cross_wind_mps: f64,
    drift: Option<DirectionDrift>,
}

const OPEN_LOOP: &[Setpoints] = &[Setpoints::OpenLoop];
const BOTH_SOURCES: &[Setpoints] = &[Setpoints::OpenLoop, Setpoints::Model];

/// The plants and variants of `[sweep]`: plant 0 is the study itself.
fn plan(study: &StudyConfig) -> (Vec<PlantSpec>, Vec<Variant>) {
    let cfg = &study.sweep;
    let mut plants = vec![PlantSpec {
        study: study.clone(),
        sources: OPEN_LOOP,
        own_feedforward: false,
    }];
    let mut variants = Vec::new();
    let mut own_plant = |scenario, study: StudyConfig, sources, own_feedforward| {
        plants.push(PlantSpec {
            study,
            sources,
            own_feedforward,
        });
        Variant {
            scenario,
            plant: plants.len() - 1,
            cross_wind_mps: 0.0,
            drift: None,
        }
    };
    let with = |change: &dyn Fn(&mut StudyConfig)| {
        let mut s = study.clone();
        change(&mut s);
        s
    };
    for &scenario in &cfg.scenarios {
        match scenario {
            Scenario::Crosswind => {
                for &cross_wind_mps in &cfg.cross_winds_mps {
                    variants.push(Variant {
                        scenario,
                        plant: 0,
                        cross_wind_mps,
                        drift: None,
                    });
                }
            }
            Scenario::DirectionDrift => {
                for &drift in &cfg.drifts {
                    variants.push(Variant {
                        scenario,
                        plant: 0,
                        cross_wind_mps: 0.0,
                        drift: Some(drift),
                    });
                }
            }
            Scenario::Mismatch => {
                for &v in &cfg.deflection_scales {
                    let s = with(&|s| s.plant.deflection_scale = v);
                    variants.push(own_plant(scenario, s, BOTH_SOURCES, false));
                }
            }
            Scenario::RecoveryMismatch => {
                for &v in &cfg.expansion_scales {
                    let s = with(&|s| s.plant.expansion_scale = v);
                    variants.push(own_plant(scenario, s, BOTH_SOURCES, false));
                }
            }
            Scenario::VaneBias => {
                for &v in &cfg.vane_biases_deg {
                    // Its open-loop set-points from an FF whose nacelles follow the vanes too.
                    let s = with(&|s| {
                        s.plant.vane_bias_deg = v;
                        s.controller.yaw_reference = scenario.yaw_reference();
                    });
                    variants.push(own_plant(scenario, s, OPEN_LOOP, false));
                }
            }
            Scenario::LidarDropout => {
                for &v in &cfg.dropout_probabilities {
                    let s = with(&|s| s.lidar.scan_dropout_probability = v);
                    variants.push(own_plant(scenario, s, OPEN_LOOP, false));
                }
            }
            Scenario::Conditions => {
                for c in &cfg.conditions {
                    let s = with(&|s| {
                        let flow = &mut s.case.conditions[0];
                        if let Some(v) = c.wind_speed_mps {
                            flow.wind_speed_mps = v;
                        }
                        if let Some(v) = c.turbulence_intensity {
                            flow.turbulence_intensity = v;
                        }
                    });
                    variants.push(own_plant(scenario, s, OPEN_LOOP, true));
                }
            }
        }
    }
    (plants, variants)
}

/// One closed-loop run to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Job {
    variant: usize,
    setup: usize,
    controller: SweepController,
    seed: u64,
    antithetic: bool,
}

/// The controllers of `[sweep] controllers`, in table order, with the baseline.
fn controllers(study: &StudyConfig) -> Vec<SweepController> {
    SweepController::ALL
        .into_iter()
        .filter(|c| *c == BASELINE || study.sweep.controllers.contains(c))
        .collect()
}

/// Every run of a row, in order: (seed, antithetic).
fn runs_of(study: &StudyConfig) -> Vec<(u64, bool)> {
    let cfg = &study.sweep;
    if cfg.antithetic {
        (0..cfg.seeds / 2)
            .flat_map(|i| [(study.seed + i, false), (study.seed + i, true)])
            .collect()
    } else {
        (0..cfg.seeds).map(|i| (study.seed + i, false)).collect()
    }
}

/// The set-ups a controller runs on in a plant of `sources` (indices): a feedback on a
/// set-up's set-points runs on each.
fn setups_of(c: SweepController, sources: usize) -> std::ops::Range<usize> {
    if c.feedback() && c.labelled() {
        0..sources
    } else {
        0..1
    }
}

/// Flow-axis time constants before the tracking window that the lidars of FF and FFS start
/// scanning (their estimates feed nothing but the tracking figures): the flow frame's
/// low-passed axis starts at its first scan's direction and has settled to e⁻⁵ (0.7 %) of
/// that start by the window.
pub const TRACKING_LEAD_IN_TIME_CONSTANTS: f64 = 5.0;

/// When FF's and FFS's lidars start scanning in the sweep (s): the tracking window (the last
/// `error_window_s`) less the averaging window and [`TRACKING_LEAD_IN_TIME_CONSTANTS`] flow-axis
/// time constants, or 0. The plant is the same bits; only fits that feed nothing are saved.
pub fn tracking_lead_in_start_s(study: &StudyConfig) -> f64 {
    let (s, l) = (&study.simulation, &study.lidar);
    let lead_s = l.averaging_s + TRACKING_LEAD_IN_TIME_CONSTANTS * l.flow_time_constant_s;
    (s.end_time_s - s.error_window_s - lead_s).max(0.0)
}

/// The seeds of `--quick`: two antithetic pairs per row, every family.
pub const QUICK_SEEDS: u64 = 4;

/// What a command line changes of `[sweep]` (`--quick`, `--scenarios`, `--controllers`).
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Runs per row.
    pub seeds: Option<u64>,
    /// The families.
    pub scenarios: Option<Vec<Scenario>>,
    /// The controllers (the baseline is always run).
    pub controllers: Option<Vec<SweepController>>,
}

impl Overrides {
    /// `study` with these changes to its `[sweep]`, checked.
    pub fn apply(&self, study: &mut StudyConfig) -> Result<()> {
        let s = &mut study.sweep;
        if let Some(v) = self.seeds {
            s.seeds = v;
        }
        if let Some(v) = &self.scenarios {
            s.scenarios.clone_from(v);
        }
        if let Some(v) = &self.controllers {
            s.controllers.clone_from(v);
        }
        s.validate()
    }
}

/// Runs the sweep of `study` (its `[sweep]` section) with the PI `gains`.
pub fn sweep(study: &StudyConfig, gains: PiGains, progress: &dyn Progress) -> Result<SweepResult> {
    study.sweep.validate()?;
    let quiet = study::Quiet;
    let (specs, variants) = plan(study);
    let controllers = controllers(study);
    // The study's feedforward (optimum and table) is the model's, the same for every plant
    // but those of other inflow conditions: solve it once. (Each plant's set-up holds the
    // oracle's table on its own true model, `study::prepare_with`.)
    let base_ff = study::feedforward_solve(study, &quiet)?;
    progress.stage(
        &format!("sweep: {} plants (open-loop set-points)", specs.len()),
        specs.len() as u64,
    );
    let plants = specs
        .par_iter()
        .map(|spec| {
            let own;
            let (optimum, floris_table) = if spec.own_feedforward {
                own = study::feedforward_solve(&spec.study, &quiet)?;
                (&own.0, &own.1)
            } else {
                (&base_ff.0, &base_ff.1)
            };
            let open_loop =
                study::prepare_with(&spec.study, gains, optimum.clone(), floris_table, &quiet)?
                    .setup;
            let mut setups = Vec::new();
            for &source in spec.sources {
                let setup = match source {
                    Setpoints::OpenLoop => open_loop.clone(),
                    Setpoints::Model => {
                        let mut model = open_loop.clone();
                        model.fixed.wake_centre_m = optimum.wake_centre_m.clone();
                        model.table = Some(crate::feedforward::controller_table(floris_table)?);
                        model
                    }
                };
                setups.push((source, setup));
            }
            progress.inc(1);
            Ok(Plant {
                setups,
                fed_back: feedback_mask(&spec.study)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();

    let runs = runs_of(study);
    let mut jobs = Vec::new();
    for (v, variant) in variants.iter().enumerate() {
        for &controller in &controllers {
            for setup in setups_of(controller, plants[variant.plant].setups.len()) {
                for &(seed, antithetic) in &runs {
                    jobs.push(Job {
                        variant: v,
                        setup,
                        controller,
                        seed,
                        antithetic,
                    });
                }
            }
        }
    }

    let steps = study.steps()? as u64;
    progress.stage(
        &format!("sweep: {} closed-loop runs", jobs.len()),
        steps * jobs.len() as u64,
    );
    let outcomes: HashMap<Job, RunMetrics> = jobs
        .par_iter()
        .map(|&job| {
            let variant = &variants[job.variant];
            let plant = &plants[variant.plant];
            let mut setup = plant.setups[job.setup].1.clone();
            let s = &mut setup.study;
            s.seed = job.seed;
            s.turbulence.antithetic = job.antithetic;
            s.disturbance.direction_drift = variant.drift;
            s.controller.yaw_reference = variant.scenario.yaw_reference();
            let (case, frame) = job.controller.case_and_frame();
            if let Some(frame) = frame {
                s.lidar.frame = frame;
            }
            let spec = RunSpec {
                case,
                cross_wind_mps: variant.cross_wind_mps,
                snapshots: false,
                estimate_all: false,
                estimates_from_s: tracking_lead_in_start_s(&setup.study),
            };
            let rec = run(&setup, spec, &|n| progress.inc(n))?;
            let metrics = RunMetrics {
                energy_mwh: energy(&rec, &setup.study).total_mwh,
                figures: run_figures(&rec, &setup.study, &plant.fed_back),
            };
            Ok((job, metrics))
        })
        .collect::<Result<_>>()?;
    progress.finish();

    let mut rows = Vec::new();
    for (v, variant) in variants.iter().enumerate() {
        let plant = &plants[variant.plant];
        let mut run_study = plant.setups[0].1.study.clone();
        run_study.disturbance.direction_drift = variant.drift;
        run_study.controller.yaw_reference = variant.scenario.yaw_reference();
        let params = Params::of(&run_study, variant.cross_wind_mps);
        let metrics = |controller, setup| -> Result<Vec<RunMetrics>> {
            runs.iter()
                .map(|&(seed, antithetic)| {
                    let job = Job {
                        variant: v,
                        setup,
                        controller,
                        seed,
                        antithetic,
                    };
                    outcomes
                        .get(&job)
                        .copied()
                        .ok_or_else(|| StudyError::NoData(format!("sweep run {job:?}")))
                })
                .collect()
        };
        let baseline = metrics(BASELINE, 0)?;
        for &controller in &controllers {
            for setup in setups_of(controller, plant.setups.len()) {
                let own = metrics(controller, setup)?;
                // A feedback holds the frame its controller names, or the study's.
                let held_frame = controller
                    .feedback()
                    .then(|| controller.case_and_frame().1.unwrap_or(study.lidar.frame));
                rows.push(stats::row(stats::RowInput {
                    held_frame,
                    scenario: variant.scenario,
                    params,
                    setpoints: controller.labelled().then_some(plant.setups[setup].0),
                    controller,
                    variant: v,
                    runs: &runs,
                    own,
                    baseline: &baseline,
                    antithetic: study.sweep.antithetic,
                }));
            }
        }
    }
    stats::set_oracle_fractions(&mut rows);
    let targets = stats::targets(&rows, study.sweep.antithetic);
    let variance_reduction = if study.sweep.antithetic {
        stats::variance_reduction(&rows)
    } else {
        Vec::new()
    };
    Ok(SweepResult {
        rows,
        targets,
        variance_reduction,
    })
}
