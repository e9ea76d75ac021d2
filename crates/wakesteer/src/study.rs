//! The 3×3 study (`cargo xtask sim-3x3`): feedforward, desired wake positions from an
//! open-loop run, then every case under both signs of the cross-wind, in parallel.

use std::collections::BTreeMap;

use farm_controller::PiGains;
use floris_core::optimize::Optimum;
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Record, RunSpec, Setup, run};
use crate::config::{CrossWindSign, StudyConfig};
use crate::controller::{Case, FixedFeedforward};
use crate::error::{Result, StudyError};
use crate::feedforward;

/// The paper's table (Raach et al., Table "comparison-total-energy") as printed there — energy
/// (MWh) and its stated increase over BL (%) — shown beside ours in reports, never used in a
/// computation.
pub const PAPER_ENERGY_MWH: [(&str, f64); 3] = [("bl", 12.4), ("ff", 13.8), ("ff_fb", 14.5)];
const PAPER_INCREASE_PCT: [(&str, f64); 2] = [("ff", 11.2), ("ff_fb", 16.9)];

/// Progress hooks: a named stage with a length, and steps done in it.
pub trait Progress: Sync {
    /// A new stage of `len` units.
    fn stage(&self, name: &str, len: u64);
    /// `n` units done in the current stage.
    fn inc(&self, n: u64);
    /// The stage is done.
    fn finish(&self);
}

/// Progress that reports nothing (tests, `--json`).
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _: &str, _: u64) {}
    fn inc(&self, _: u64) {}
    fn finish(&self) {}
}

/// The study prepared for its closed-loop runs.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The feedforward optimum (floris-core).
    pub optimum: Optimum,
    /// The open-loop, undisturbed feedforward run the set-points come from.
    pub reference: Record,
    /// What every run shares.
    pub setup: Setup,
    /// Per turbine: whether it gets the feedback (`[controller] feedback_turbines`).
    pub feedback: Vec<bool>,
}

/// Steps 1 and 2: feedforward yaw and table (floris-core), then the desired wake positions as
/// the steady part of an open-loop feedforward run without the disturbance (the paper's choice).
pub fn prepare(study: &StudyConfig, gains: PiGains, progress: &dyn Progress) -> Result<Prepared> {
    let (optimum, floris_table) = feedforward_solve(study, progress)?;
    prepare_with(study, gains, optimum, &floris_table, progress)
}

/// Step 1: the feedforward optimum and FLORIS's yaw table (floris-core). They depend on the
/// model alone, never on `[plant]`, so plants that differ only there share them (the sweep's
/// mismatch scenario).
pub fn feedforward_solve(
    study: &StudyConfig,
    progress: &dyn Progress,
) -> Result<(Optimum, floris_core::table::YawTable)> {
    progress.stage("feedforward (brute force, tied rows)", 1);
    let optimum = feedforward::optimum(study)?;
    progress.finish();

    let conditions = study.table_directions()? as u64;
    progress.stage("yaw table (Serial-Refine)", conditions);
    let floris_table = feedforward::table(study, &|_, _| progress.inc(1))?;
    progress.finish();
    Ok((optimum, floris_table))
}

/// Step 2 of [`prepare`] from step 1's results ([`feedforward_solve`]).
pub fn prepare_with(
    study: &StudyConfig,
    gains: PiGains,
    optimum: Optimum,
    floris_table: &floris_core::table::YawTable,
    progress: &dyn Progress,
) -> Result<Prepared> {
    let mut setup = Setup {
        study: study.clone(),
        fixed: FixedFeedforward::of_optimum(&optimum),
        table: None,
        oracle_table: None,
        gains,
    };
    let steps = study.steps()? as u64;
    progress.stage("open-loop FF run (set-points)", steps);
    let spec = RunSpec {
        case: Case::Ff,
        cross_wind_mps: 0.0,
        snapshots: false,
        estimate_all: true,
        estimates_from_s: 0.0,
    };
    let reference = run(&setup, spec, &|n| progress.inc(n))?;
    progress.finish();

    let s = &study.simulation;
    let window = (s.spin_up_s, s.spin_up_s + s.setpoint_window_s);
    let setpoint_m: Vec<f64> = reference
        .wake_estimate_m
        .iter()
        .enumerate()
        .map(|(k, est)| {
            mean_over(&reference.time_s, est, window).ok_or_else(|| {
                StudyError::NoData(format!(
                    "no lidar wake estimate of turbine T{} in the set-point window",
                    k + 1
                ))
            })
        })
        .collect::<Result<_>>()?;
    // The scheduled table's set-points get the same per-turbine correction from FLORIS's
    // prediction to what the lidar sees in the simulator.
    let offset_m: Vec<f64> = setpoint_m
        .iter()
        .zip(&optimum.wake_centre_m)
        .map(|(s, f)| s - f)
        .collect();
    let mut shifted = floris_table.clone();
    for wd in &mut shifted.wake_centre_m {
        for ws in wd {
            for ti in ws {
                for (c, o) in ti.iter_mut().zip(&offset_m) {
                    *c += o;
                }
            }
        }
    }
    setup.table = Some(feedforward::controller_table(&shifted)?);
    setup.fixed.wake_centre_m = setpoint_m;
    // The oracle's table is the plant's (its `[plant]`), so each plant has its own.
    progress.stage(
        "oracle table (the plant's true model)",
        study.oracle_directions()? as u64,
    );
    setup.oracle_table = Some(crate::oracle::controller_table(study, &|_, _| {
        progress.inc(1)
    })?);
    progress.finish();
    Ok(Prepared {
        optimum,
        reference,
        setup,
        feedback: crate::closed_loop::feedback_mask(study)?,
    })
}

/// The mean of the finite `values` whose time is in `[lo, hi]`.
pub fn mean_over(time_s: &[f64], values: &[f64], (lo, hi): (f64, f64)) -> Option<f64> {
    let (sum, n) = time_s
        .iter()
        .zip(values)
        .filter(|(t, v)| **t >= lo && **t <= hi && v.is_finite())
        .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// One run of the study.
#[derive(Debug, Clone)]
pub struct CaseRun {
    /// The cross-wind sign.
    pub sign: CrossWindSign,
    /// The case.
    pub case: Case,
    /// What it recorded.
    pub record: Record,
}

/// Step 3: every case under both cross-wind signs, in parallel.
pub fn run_cases(prepared: &Prepared, progress: &dyn Progress) -> Result<Vec<CaseRun>> {
    let study = &prepared.setup.study;
    let specs: Vec<(CrossWindSign, Case)> = CrossWindSign::BOTH
        .into_iter()
        .flat_map(|sign| Case::ALL.into_iter().map(move |c| (sign, c)))
        .collect();
    let steps = (study.simulation.end_time_s / study.simulation.dt_s).round() as u64;
    progress.stage(
        &format!("closed-loop runs ({} cases x 2 signs)", Case::ALL.len()),
        steps * specs.len() as u64,
    );
    let runs = specs
        .par_iter()
        .map(|&(sign, case)| {
            let spec = RunSpec {
                case,
                cross_wind_mps: sign.factor() * study.disturbance.cross_wind_mps,
                snapshots: sign == study.disturbance.default_sign,
                estimate_all: true,
                estimates_from_s: 0.0,
            };
            let record = run(&prepared.setup, spec, &|n| progress.inc(n))?;
            Ok(CaseRun { sign, case, record })
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();
    Ok(runs)
}

/// Energies of one case (MWh).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Energy {
    /// From the end of spin-up to the end.
    pub total_mwh: f64,
    /// From the end of spin-up to the disturbance.
    pub before_mwh: f64,
    /// From the disturbance to the end.
    pub after_mwh: f64,
}

/// The energy of a record over the counted windows.
pub fn energy(rec: &Record, study: &StudyConfig) -> Energy {
    let dt = study.simulation.dt_s;
    let (t0, t1) = (study.simulation.spin_up_s, study.disturbance.start_time_s);
    let mut e = [0.0; 2];
    for (&t, &p) in rec.time_s.iter().zip(&rec.farm_power_w) {
        // A step's energy is counted in the window holding its end time.
        if t > t0 {
            e[usize::from(t > t1)] += p * dt;
        }
    }
    let to_mwh = 1.0 / 3.6e9;
    Energy {
        total_mwh: (e[0] + e[1]) * to_mwh,
        before_mwh: e[0] * to_mwh,
        after_mwh: e[1] * to_mwh,
    }
}

/// RMS of estimate − set-point over the turbines `included` (the ones under feedback, so FF
/// and FF+FB are compared on the same wakes) and the last `window_s` seconds (m).
pub fn wake_error_rms_m(rec: &Record, window_s: f64, included: &[bool]) -> f64 {
    let t_end = rec.time_s.last().copied().unwrap_or(0.0);
    let (mut sum, mut n) = (0.0, 0usize);
    let turbines = rec
        .wake_estimate_m
        .iter()
        .zip(&rec.wake_setpoint_m)
        .zip(included)
        .filter(|(_, on)| **on);
    for ((est, sp), _) in turbines {
        for ((t, e), s) in rec.time_s.iter().zip(est).zip(sp) {
            let d = e - s;
            if *t > t_end - window_s && d.is_finite() {
                sum += d * d;
                n += 1;
            }
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}

/// The results for one sign of the cross-wind.
#[derive(Debug, Clone, Serialize)]
pub struct SignSummary {
    /// Total counted energy per case (MWh).
    pub energy_mwh: BTreeMap<&'static str, f64>,
    /// Before / after the disturbance, per case.
    pub windows: BTreeMap<&'static str, Energy>,
    /// Increase of the total over BL (%), per case.
    pub gain_pct: BTreeMap<&'static str, f64>,
    /// RMS wake-centre error over the last window (m), per case with a set-point.
    pub wake_error_rms_m: BTreeMap<&'static str, f64>,
    /// Per case with a set-point, per turbine: fresh lidar scans that gave no estimate.
    pub lidar_dropouts: BTreeMap<&'static str, Vec<usize>>,
    /// Per case with a set-point, per turbine: fresh lidar scans seen.
    pub lidar_scans: BTreeMap<&'static str, Vec<usize>>,
}

/// The machine-readable summary of `sim-3x3 --json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Energies of the default sign (MWh).
    pub energy_mwh: BTreeMap<&'static str, f64>,
    /// Gains of the default sign over BL (%).
    pub gain_pct: BTreeMap<&'static str, f64>,
    /// Wake error of the default sign (m): `ff`, `ff_fb` (and the scheduled cases), over
    /// the turbines under feedback.
    pub wake_error_rms_m: BTreeMap<&'static str, f64>,
    /// The turbines under feedback (`[controller] feedback_turbines`).
    pub feedback_turbines: Vec<String>,
    /// The default sign.
    pub default_sign: CrossWindSign,
    /// Per sign, keyed `"+1"` / `"-1"`.
    pub by_sign: BTreeMap<String, SignSummary>,
    /// Feedforward yaw per turbine (deg, FLORIS sign).
    pub ff_yaw_deg: Vec<f64>,
    /// FLORIS's steady gain of the feedforward (%).
    pub floris_gain_pct: f64,
    /// Desired wake centres (m) from the open-loop run.
    pub setpoint_m: Vec<f64>,
    /// FLORIS's predicted wake centres at the optimum (m).
    pub floris_wake_centre_m: Vec<f64>,
    /// PI gains used.
    pub kp: f64,
    /// See `kp`.
    pub ki: f64,
    /// The paper's energies (MWh), for comparison.
    pub paper_energy_mwh: BTreeMap<&'static str, f64>,
    /// Counted time: spin-up end, disturbance, end (s).
    pub windows_s: [f64; 3],
}

/// Step 4: the table per sign and the JSON summary.
pub fn summarize(prepared: &Prepared, runs: &[CaseRun]) -> Summary {
    let study = &prepared.setup.study;
    let mut by_sign = BTreeMap::new();
    for sign in CrossWindSign::BOTH {
        let mut s = SignSummary {
            energy_mwh: BTreeMap::new(),
            windows: BTreeMap::new(),
            gain_pct: BTreeMap::new(),
            wake_error_rms_m: BTreeMap::new(),
            lidar_dropouts: BTreeMap::new(),
            lidar_scans: BTreeMap::new(),
        };
        for r in runs.iter().filter(|r| r.sign == sign) {
            let e = energy(&r.record, study);
            s.energy_mwh.insert(r.case.key(), e.total_mwh);
            s.windows.insert(r.case.key(), e);
            if r.case != Case::Bl {
                s.lidar_dropouts
                    .insert(r.case.key(), r.record.lidar_dropouts.clone());
                s.lidar_scans
                    .insert(r.case.key(), r.record.lidar_scans.clone());
                if r.case.has_setpoints() {
                    s.wake_error_rms_m.insert(
                        r.case.key(),
                        wake_error_rms_m(
                            &r.record,
                            study.simulation.error_window_s,
                            &prepared.feedback,
                        ),
                    );
                }
            }
        }
        if let Some(&bl) = s.energy_mwh.get("bl") {
            for (&k, &e) in &s.energy_mwh {
                if k != "bl" {
                    s.gain_pct.insert(k, 100.0 * (e / bl - 1.0));
                }
            }
        }
        by_sign.insert(sign.key().to_string(), s);
    }
    let default = &by_sign[study.disturbance.default_sign.key()];
    Summary {
        energy_mwh: default.energy_mwh.clone(),
        gain_pct: default.gain_pct.clone(),
        wake_error_rms_m: default.wake_error_rms_m.clone(),
        feedback_turbines: crate::controller::turbine_names(prepared.feedback.len())
            .into_iter()
            .zip(&prepared.feedback)
            .filter(|(_, on)| **on)
            .map(|(name, _)| name)
            .collect(),
        default_sign: study.disturbance.default_sign,
        by_sign: by_sign.clone(),
        ff_yaw_deg: prepared.optimum.yaw_deg.clone(),
        floris_gain_pct: prepared.optimum.gain_pct,
        setpoint_m: prepared.setup.fixed.wake_centre_m.clone(),
        floris_wake_centre_m: prepared.optimum.wake_centre_m.clone(),
        kp: prepared.setup.gains.kp_deg_per_m,
        ki: prepared.setup.gains.ki_deg_per_m_s,
        paper_energy_mwh: PAPER_ENERGY_MWH.into_iter().collect(),
        windows_s: [
            study.simulation.spin_up_s,
            study.disturbance.start_time_s,
            study.simulation.end_time_s,
        ],
    }
}

/// The energy table as text: per sign, total and windows, increase vs BL, next to the paper.
pub fn table_text(summary: &Summary) -> String {
    let mut out = String::new();
    for (sign, s) in &summary.by_sign {
        out += &format!(
            "cross-wind {sign} m/s (counted {:.0}..{:.0} s; disturbance at {:.0} s)\n",
            summary.windows_s[0], summary.windows_s[2], summary.windows_s[1]
        );
        out += &format!(
            "feedback on {} (wake error over them)\n",
            summary.feedback_turbines.join(", ")
        );
        out += "case     total MWh  incr %   before MWh  incr %   after MWh  incr %   paper MWh (incr %)\n";
        let bl = s.windows.get("bl").copied();
        for case in Case::ALL {
            let Some(e) = s.windows.get(case.key()) else {
                continue;
            };
            let pct = |x: f64, b: Option<f64>| match (case, b) {
                (Case::Bl, _) | (_, None) => "     -".to_string(),
                (_, Some(b)) => format!("{:+6.1}", 100.0 * (x / b - 1.0)),
            };
            let paper = PAPER_ENERGY_MWH
                .iter()
                .find(|(k, _)| *k == case.key())
                .map(|(k, v)| {
                    let pct = PAPER_INCREASE_PCT.iter().find(|(p, _)| p == k);
                    match pct {
                        Some((_, p)) => format!("{v:.1} ({p:+.1})"),
                        None => format!("{v:.1}"),
                    }
                })
                .unwrap_or_else(|| "-".into());
            out += &format!(
                "{:<8} {:>9.2} {}   {:>10.2} {}   {:>9.2} {}   {}\n",
                case.label(),
                e.total_mwh,
                pct(e.total_mwh, bl.map(|b| b.total_mwh)),
                e.before_mwh,
                pct(e.before_mwh, bl.map(|b| b.before_mwh)),
                e.after_mwh,
                pct(e.after_mwh, bl.map(|b| b.after_mwh)),
                paper
            );
        }
        let errors: Vec<String> = Case::ALL
            .iter()
            .filter_map(|c| {
                Some(format!(
                    "{} {:.1}",
                    c.label(),
                    s.wake_error_rms_m.get(c.key())?
                ))
            })
            .collect();
        out += &format!(
            "wake-centre RMS error (m, estimate - set-point): {}\n\n",
            errors.join(", ")
        );
    }
    out
}
