//! The closed-loop fault soak (issue 13 item 5): the 3×3 FF+FB loop run for hours of
//! simulated time with every fault kind of [`crate::faults`] injected, each step checked.
//!
//! Checked at every step ([`SoakReport::violations`] lists what failed):
//! - every turbine's command is finite, its yaw within `[yaw_min_deg, yaw_max_deg]` and its
//!   nacelle command within `rate_deg_s · ts_s` of the previous one; the plant's nacelles move
//!   within `rate_deg_s · dt_s` per step;
//! - energy is accounted for: the farm power is finite, ≥ 0 and the sum of the turbines'; a
//!   shut-down turbine produces 0;
//! - a fault that leaves a fed-back turbine without a usable wake estimate (lidar dropout,
//!   NaN/±∞ line-of-sight speeds or nacelle direction, a shutdown) stops its feedback
//!   tracking within [`SoakLimits::hold_after_s`] of the fault's start (`averaging_s` + 2 s; one
//!   step for a shutdown), starts its decay to the feedforward `dropout_timeout_s` later, and the
//!   feedback tracks again within [`SoakLimits::resume_s`] of the fault's end (if it tracked at
//!   the start); a stuck drive whose command has left it by 2° for 10 s
//!   ([`crate::faults::Supervisor`]) stops its feedback, and no healthy drive is ever flagged;
//! - a biased vane is rejected within [`SoakLimits::vane_reject_s`] and for the rest of the
//!   fault, and readmitted within [`SoakLimits::vane_readmit_s`] of its end.

use std::time::Instant;

use farm_controller::{DirectionSource, FeedbackStatus, PiGains};
use serde::Serialize;

use crate::closed_loop::{RunSpec, Setup, StepView, run_observed};
use crate::config::StudyConfig;
use crate::controller::{Case, FixedFeedforward};
use crate::error::Result;
use crate::faults::{FaultKind, FaultSpec, NonFiniteValue, Quantity};
use farm_controller::angle::wrap_180;

/// The PI gains type (farm-controller's), re-exported for callers of [`setup`].
pub use farm_controller::PiGains as Gains;

/// The paper's PI (Raach et al.), used when no gains file is given.
pub const PAPER_GAINS: PiGains = PiGains {
    kp_deg_per_m: 3.94e-4,
    ki_deg_per_m_s: 0.0014,
};

/// The soak's fault schedule: from `first_s`, rounds of 3600 s until `duration_s`, each with
/// every fault kind at once on different turbines (the roles rotate by one turbine per round):
/// a 5° vane bias and a 2° lidar misalignment for 1500 s, a stuck drive and a shutdown for
/// 900 s, lidar dropout bursts of 30, 120, 300 and 600 s, and NaN, +∞ and −∞ bursts in each of
/// the six measured quantities. Faults that would end after `duration_s` are left out.
pub fn schedule(duration_s: f64, n: usize, first_s: f64) -> Vec<FaultSpec> {
    let spec = |kind, k: usize, start_s: f64, len_s: f64| FaultSpec {
        kind,
        turbines: vec![format!("T{}", k + 1)],
        start_s,
        end_s: start_s + len_s,
        quantity: None,
        value: None,
        bias_deg: None,
        offset_deg: None,
    };
    let burst = |q, v, k, start_s, len_s| FaultSpec {
        quantity: Some(q),
        value: Some(v),
        ..spec(FaultKind::NonFinite, k, start_s, len_s)
    };
    let values = [
        NonFiniteValue::Nan,
        NonFiniteValue::Inf,
        NonFiniteValue::NegInf,
    ];
    let mut out = Vec::new();
    let mut round = 0;
    loop {
        let r = first_s + 3600.0 * round as f64;
        if r >= duration_s {
            break;
        }
        let role = |i: usize| (i + round) % n;
        out.push(FaultSpec {
            bias_deg: Some(5.0),
            ..spec(FaultKind::VaneBias, role(0), r, 1500.0)
        });
        out.push(FaultSpec {
            offset_deg: Some(2.0),
            ..spec(FaultKind::LidarMisalignment, role(1), r, 1500.0)
        });
        out.push(spec(FaultKind::StuckYaw, role(2), r + 300.0, 900.0));
        out.push(spec(FaultKind::Shutdown, role(3), r + 300.0, 900.0));
        for (start, len) in [
            (0.0, 30.0),
            (600.0, 120.0),
            (1200.0, 300.0),
            (2400.0, 600.0),
        ] {
            out.push(spec(FaultKind::LidarDropout, role(4), r + start, len));
        }
        // Three bursts (NaN, +inf, -inf) per quantity, 60-300 s long, 900 s apart.
        let bursts = [
            (Quantity::LidarLos, role(5)),
            (Quantity::NacelleDirection, role(6)),
            (Quantity::WindDirection, role(7)),
            (Quantity::WindSpeed, role(8)),
            (Quantity::TurbulenceIntensity, role(8)),
            (Quantity::Power, role(8)),
        ];
        for (j, &(q, k)) in bursts.iter().enumerate() {
            for (i, &v) in values.iter().enumerate() {
                // Quantities sharing a turbine are staggered by 300 s.
                let start = r + 900.0 * i as f64 + 300.0 * j.saturating_sub(3) as f64;
                out.push(burst(q, v, k, start, 60.0 + 120.0 * i as f64));
            }
        }
        round += 1;
    }
    out.retain(|f| f.end_s <= duration_s);
    out
}

/// The bounds the soak checks, from the study's settings (docs/farm-controller.md).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SoakLimits {
    /// A fault without a usable estimate stops the feedback tracking this long after its start
    /// at the latest (s): the estimate expires after `averaging_s` of dropouts, seen at the
    /// next control step.
    pub hold_after_s: f64,
    /// A shutdown stops it this long after its start (s): the power reads 0 at the next step.
    pub shutdown_hold_after_s: f64,
    /// The controller's hold before the decay to the feedforward (s).
    pub dropout_timeout_s: f64,
    /// The feedback tracks again this long after the fault's end at the latest (s).
    pub resume_s: f64,
    /// A biased vane is rejected this long after the bias starts at the latest (s).
    pub vane_reject_s: f64,
    /// A rejected vane is readmitted this long after the bias ends at the latest (s).
    pub vane_readmit_s: f64,
}

impl SoakLimits {
    /// The limits for `study`.
    pub fn new(study: &StudyConfig) -> Self {
        let ts = study.controller.ts_s;
        let tau = study.controller.direction_time_constant_s;
        Self {
            hold_after_s: study.lidar.averaging_s + 2.0 * ts,
            shutdown_hold_after_s: 2.0 * ts,
            dropout_timeout_s: crate::controller::DROPOUT_TIMEOUT_S,
            // A shut-down turbine's wake must re-form and reach the scan 3 D downstream.
            resume_s: 300.0,
            // The low-pass brings a 5° bias 3° past the median after τ ln(5/2) ≈ 0.9 τ; the
            // turbulence moves the turbines' low-passed directions apart by about 1°.
            vane_reject_s: 2.5 * tau,
            vane_readmit_s: 2.5 * tau,
        }
    }
}

/// What happened to one fault.
#[derive(Debug, Clone, Serialize)]
pub struct FaultOutcome {
    /// The fault.
    pub fault: FaultSpec,
    /// Its turbine's feedback stopped tracking this long after the start (s), if it did.
    pub hold_after_s: Option<f64>,
    /// Its decay to the feedforward began this long after the start (s), if it did.
    pub decay_after_s: Option<f64>,
    /// The correction was back on the feedforward (|feedback| ≤ 0.1°) this long after the
    /// start (s), if it was before the fault ended.
    pub on_ff_after_s: Option<f64>,
    /// The feedback tracked again this long after the end (s), if it did.
    pub resumed_after_end_s: Option<f64>,
    /// A vane bias: rejected this long after the start (s).
    pub rejected_after_s: Option<f64>,
    /// A vane bias: readmitted this long after the end (s).
    pub readmitted_after_end_s: Option<f64>,
    /// Whether the turbine's feedback tracked at the fault's start.
    pub tracking_at_start: bool,
}

/// The soak's figures and the checks that failed.
#[derive(Debug, Clone, Serialize)]
pub struct SoakReport {
    /// Simulated time (s).
    pub duration_s: f64,
    /// Simulator steps.
    pub steps: usize,
    /// Faults injected, and per kind.
    pub faults_injected: usize,
    /// Faults per kind (`kind`, count).
    pub faults_by_kind: Vec<(&'static str, usize)>,
    /// The largest nacelle-command rate (deg/s) over all turbines and steps.
    pub worst_command_rate_deg_s: f64,
    /// The largest plant nacelle rate (deg/s).
    pub worst_plant_rate_deg_s: f64,
    /// The largest |commanded yaw| (deg).
    pub worst_command_yaw_deg: f64,
    /// The longest time from a fault's start to its turbine's feedback back on the
    /// feedforward (|feedback| ≤ 0.1°), over the faults that got there (s).
    pub worst_on_ff_after_s: Option<f64>,
    /// The longest hold delay over the faults that drop the feedback (s).
    pub worst_hold_after_s: Option<f64>,
    /// The longest resume delay after a fault's end (s).
    pub worst_resumed_after_end_s: Option<f64>,
    /// Farm energy over the run (MWh).
    pub energy_mwh: f64,
    /// Non-finite sensor samples handed on as missing.
    pub non_finite_samples: usize,
    /// Control steps at which a healthy turbine's vane was rejected (false alarms), of all
    /// healthy turbine control steps.
    pub healthy_vane_rejections: (usize, usize),
    /// Per fault.
    pub outcomes: Vec<FaultOutcome>,
    /// The bounds checked.
    pub limits: SoakLimits,
    /// Wall-clock time of the run (s).
    pub runtime_s: f64,
    /// Every check that failed (empty: the soak passed).
    pub violations: Vec<String>,
}

/// The soak's set-up: the feedforward optimum of the study (floris-core) with FLORIS's wake
/// centres as set-points, and `gains`. The vane check is on ([`SOAK_DIRECTION_OUTLIER_DEG`]
/// unless the study sets `[controller] direction_outlier_deg`): the soak injects a biased vane
/// and runs no travelling direction change, for which the farm median is sound.
pub fn setup(study: &StudyConfig, gains: PiGains) -> Result<Setup> {
    let optimum = crate::feedforward::optimum(study)?;
    let mut study = study.clone();
    study
        .controller
        .direction_outlier_deg
        .get_or_insert(SOAK_DIRECTION_OUTLIER_DEG);
    Ok(Setup {
        study,
        fixed: FixedFeedforward::of_optimum(&optimum),
        table: None,
        oracle_table: None,
        gains,
    })
}

/// The vane check's threshold in the soak (deg): above the ~1° spread of the turbines'
/// low-passed directions in the 6 % turbulence, below the 5° bias it must catch.
pub const SOAK_DIRECTION_OUTLIER_DEG: f64 = 3.0;

/// Per turbine and step, what the checks need from the run.
struct Trace {
    status: Vec<Vec<FeedbackStatus>>,
    feedback_deg: Vec<Vec<f64>>,
    direction: Vec<Vec<DirectionSource>>,
    yaw_flag: Vec<Vec<bool>>,
    time_s: Vec<f64>,
}

/// Runs the FF+FB case of `setup` (its study's `[[faults]]` injected, from t = 0 to its
/// `end_time_s`) and checks every step (module docs).
pub fn run(setup: &Setup, progress: &(dyn Fn(u64) + Sync)) -> Result<SoakReport> {
    let study = &setup.study;
    let n = study.case.farm.len();
    let c = &study.controller;
    let (ts, dt) = (c.ts_s, study.simulation.dt_s);
    let limits = SoakLimits::new(study);
    let fed_back = crate::closed_loop::feedback_mask(study)?;
    let resolve = |f: &FaultSpec| -> Vec<usize> {
        f.turbines
            .iter()
            .filter_map(|t| crate::faults::turbine_index(t, n))
            .collect()
    };
    let faults: Vec<(FaultSpec, Vec<usize>)> = study
        .faults
        .iter()
        .map(|f| (f.clone(), resolve(f)))
        .collect();
    let active_kind = |kind: FaultKind, k: usize, t: f64| {
        faults
            .iter()
            .any(|(f, ks)| f.kind == kind && ks.contains(&k) && f.active(t))
    };
    let tol = 1e-9;

    let mut violations: Vec<String> = Vec::new();
    let mut report = |v: String| {
        if violations.len() < 200 {
            violations.push(v);
        }
    };
    let mut trace = Trace {
        status: vec![Vec::new(); n],
        feedback_deg: vec![Vec::new(); n],
        direction: vec![Vec::new(); n],
        yaw_flag: vec![Vec::new(); n],
        time_s: Vec::new(),
    };
    let mut previous_command: Option<Vec<f64>> = None;
    let mut previous_nacelle: Option<Vec<f64>> = None;
    let (mut worst_cmd_rate, mut worst_plant_rate, mut worst_yaw) = (0.0f64, 0.0f64, 0.0f64);
    let mut energy_j = 0.0;
    let mut steps = 0;
    let start = Instant::now();
    let mut observe = |v: &StepView<'_>| {
        steps += 1;
        let p = v.plant;
        let t_end = p.time_s;
        let t_start = t_end - dt;
        // Energy: finite, non-negative, the sum of the turbines'; a shut-down turbine gives 0.
        let sum: f64 = p.turbines.iter().map(|t| t.power_w).sum();
        if !(p.farm_power_w.is_finite()
            && p.farm_power_w >= 0.0
            && (p.farm_power_w - sum).abs() <= 1e-9 * sum.abs() + 1e-6)
        {
            report(format!(
                "t = {t_end} s: farm power {} W is not the finite sum {sum} W",
                p.farm_power_w
            ));
        }
        energy_j += p.farm_power_w * dt;
        for (k, t) in p.turbines.iter().enumerate() {
            if active_kind(FaultKind::Shutdown, k, t_start) && t.power_w != 0.0 {
                report(format!(
                    "t = {t_end} s: T{} is shut down but produces {} W",
                    k + 1,
                    t.power_w
                ));
            }
        }
        // The plant's drives.
        let nacelle: Vec<f64> = p.turbines.iter().map(|t| t.nacelle_direction_deg).collect();
        if let Some(prev) = &previous_nacelle {
            for k in 0..n {
                let rate = wrap_180(nacelle[k] - prev[k]).abs() / dt;
                worst_plant_rate = worst_plant_rate.max(rate);
                // A NaN rate is a violation too.
                if rate.is_nan() || rate > c.rate_deg_s * (1.0 + tol) + tol {
                    report(format!(
                        "t = {t_end} s: T{} nacelle moved at {rate} deg/s",
                        k + 1
                    ));
                }
            }
        }
        previous_nacelle = Some(nacelle);
        if v.nacelle_command_deg.iter().any(|y| !y.is_finite()) {
            report(format!(
                "t = {t_end} s: non-finite nacelle command to the plant"
            ));
        }
        let Some(cmds) = v.commands else {
            return;
        };
        // The commands.
        let now: Vec<f64> = cmds
            .turbines
            .iter()
            .map(|c| c.nacelle_direction_deg)
            .collect();
        for (k, cmd) in cmds.turbines.iter().enumerate() {
            let yaw = cmd.yaw_deg;
            worst_yaw = worst_yaw.max(yaw.abs());
            if !(cmd.nacelle_direction_deg.is_finite()
                && yaw.is_finite()
                && cmd.feedback_yaw_deg.is_finite())
            {
                report(format!(
                    "t = {t_start} s: T{} command not finite: {cmd:?}",
                    k + 1
                ));
            } else if yaw < c.yaw_min_deg - tol || yaw > c.yaw_max_deg + tol {
                report(format!(
                    "t = {t_start} s: T{} yaw {yaw} deg out of bounds",
                    k + 1
                ));
            }
            if let Some(prev) = &previous_command {
                let rate = wrap_180(now[k] - prev[k]).abs() / ts;
                worst_cmd_rate = worst_cmd_rate.max(rate);
                // A NaN rate is a violation too.
                if rate.is_nan() || rate > c.rate_deg_s * (1.0 + tol) + tol {
                    report(format!(
                        "t = {t_start} s: T{} command moved at {rate} deg/s",
                        k + 1
                    ));
                }
            }
            let flagged = v.supervision[k].yaw_not_following;
            if flagged && fed_back[k] && cmd.feedback_status == FeedbackStatus::Tracking {
                report(format!(
                    "t = {t_start} s: T{}'s drive does not follow, but its feedback tracks",
                    k + 1
                ));
            }
            // A healthy drive follows its rate-limited command: no flag outside a stuck
            // fault and the catch-up after it.
            let stuck_lately = faults.iter().any(|(f, ks)| {
                f.kind == FaultKind::StuckYaw
                    && ks.contains(&k)
                    && f.start_s <= t_start
                    && t_start < f.end_s + limits.resume_s
            });
            if flagged && !stuck_lately {
                report(format!(
                    "t = {t_start} s: T{}'s healthy drive flagged as not following",
                    k + 1
                ));
            }
            trace.status[k].push(cmd.feedback_status);
            trace.feedback_deg[k].push(cmd.feedback_yaw_deg);
            trace.direction[k].push(cmd.measurement.direction);
            trace.yaw_flag[k].push(flagged);
        }
        trace.time_s.push(t_start);
        previous_command = Some(now);
    };
    let spec = RunSpec {
        case: Case::FfFb,
        cross_wind_mps: 0.0,
        snapshots: false,
        estimate_all: true,
        estimates_from_s: 0.0,
    };
    let rec = run_observed(setup, spec, progress, &mut observe)?;
    let runtime_s = start.elapsed().as_secs_f64();
    let duration_s = study.simulation.end_time_s;

    // The per-fault checks, on the control-step trace.
    let times = &trace.time_s;
    let first_at = |from_s: f64| times.partition_point(|&t| t < from_s - 1e-9);
    let mut outcomes = Vec::new();
    let mut healthy = (0usize, 0usize);
    let vane_faulty = |k: usize, t: f64| {
        faults.iter().any(|(f, ks)| {
            f.kind == FaultKind::VaneBias
                && ks.contains(&k)
                && f.start_s <= t
                && t < f.end_s + limits.vane_readmit_s
        })
    };
    for k in 0..n {
        for (i, &t) in times.iter().enumerate() {
            if !vane_faulty(k, t) {
                healthy.1 += 1;
                if trace.direction[k][i] == DirectionSource::Rejected {
                    healthy.0 += 1;
                }
            }
        }
    }
    for (f, ks) in &faults {
        for &k in ks {
            let name = format!(
                "{} on T{} [{}, {}) s",
                f.kind.key(),
                k + 1,
                f.start_s,
                f.end_s
            );
            let (i0, i1) = (first_at(f.start_s), first_at(f.end_s));
            let since = |i: usize| times[i] - f.start_s;
            let st = &trace.status[k];
            let tracking_at_start = i0 > 0 && st[i0 - 1] == FeedbackStatus::Tracking;
            let mut o = FaultOutcome {
                fault: f.clone(),
                hold_after_s: None,
                decay_after_s: None,
                on_ff_after_s: None,
                resumed_after_end_s: None,
                rejected_after_s: None,
                readmitted_after_end_s: None,
                tracking_at_start,
            };
            let drops = f.kind.drops_feedback(f.quantity) && fed_back[k];
            if drops && i0 < i1 {
                o.hold_after_s = (i0..i1)
                    .find(|&i| st[i] != FeedbackStatus::Tracking)
                    .map(since);
                o.decay_after_s = (i0..i1)
                    .find(|&i| st[i] == FeedbackStatus::Decaying)
                    .map(since);
                o.on_ff_after_s = (i0..i1)
                    .find(|&i| {
                        st[i] != FeedbackStatus::Tracking && trace.feedback_deg[k][i].abs() <= 0.1
                    })
                    .map(since);
                if f.kind != FaultKind::StuckYaw {
                    let hold_by = if f.kind == FaultKind::Shutdown {
                        limits.shutdown_hold_after_s
                    } else {
                        limits.hold_after_s
                    };
                    let decay_by = hold_by + limits.dropout_timeout_s + ts;
                    for (i, &status) in st.iter().enumerate().take(i1).skip(i0) {
                        let after = since(i);
                        if after >= hold_by && status == FeedbackStatus::Tracking {
                            report(format!("{name}: feedback still tracking {after} s in"));
                            break;
                        }
                        if after >= decay_by && status != FeedbackStatus::Decaying {
                            report(format!(
                                "{name}: feedback not decaying to FF {after} s in ({status:?})"
                            ));
                            break;
                        }
                    }
                }
                // Resumed after the end, unless the run or another such fault on the turbine
                // comes first.
                let window_end = f.end_s + limits.resume_s;
                let blocked = faults.iter().any(|(g, gs)| {
                    gs.contains(&k)
                        && g.kind.drops_feedback(g.quantity)
                        && g.start_s >= f.end_s
                        && g.start_s < window_end
                });
                o.resumed_after_end_s = (i1..first_at(window_end))
                    .find(|&i| st[i] == FeedbackStatus::Tracking)
                    .map(|i| times[i] - f.end_s);
                if tracking_at_start
                    && !blocked
                    && window_end <= duration_s
                    && o.resumed_after_end_s.is_none()
                {
                    report(format!(
                        "{name}: feedback not tracking again within {} s of the end",
                        limits.resume_s
                    ));
                }
            }
            if f.kind == FaultKind::VaneBias && i0 < i1 {
                let dir = &trace.direction[k];
                o.rejected_after_s = (i0..i1)
                    .find(|&i| dir[i] == DirectionSource::Rejected)
                    .map(since);
                let from = first_at(f.start_s + limits.vane_reject_s);
                if let Some(i) = (from..i1).find(|&i| dir[i] != DirectionSource::Rejected) {
                    report(format!(
                        "{name}: vane not rejected {} s in ({:?})",
                        since(i),
                        dir[i]
                    ));
                }
                let window_end = f.end_s + limits.vane_readmit_s;
                o.readmitted_after_end_s = (i1..first_at(window_end))
                    .find(|&i| dir[i] == DirectionSource::Measured)
                    .map(|i| times[i] - f.end_s);
                if window_end <= duration_s && o.readmitted_after_end_s.is_none() {
                    report(format!(
                        "{name}: vane not readmitted within {} s of the end",
                        limits.vane_readmit_s
                    ));
                }
            }
            outcomes.push(o);
        }
    }
    let worst = |get: fn(&FaultOutcome) -> Option<f64>| {
        outcomes
            .iter()
            .filter_map(get)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
    };
    let mut by_kind: Vec<(&'static str, usize)> = Vec::new();
    for (f, _) in &faults {
        match by_kind.iter_mut().find(|(k, _)| *k == f.kind.key()) {
            Some((_, c)) => *c += 1,
            None => by_kind.push((f.kind.key(), 1)),
        }
    }
    Ok(SoakReport {
        duration_s,
        steps,
        faults_injected: faults.len(),
        faults_by_kind: by_kind,
        worst_command_rate_deg_s: worst_cmd_rate,
        worst_plant_rate_deg_s: worst_plant_rate,
        worst_command_yaw_deg: worst_yaw,
        worst_on_ff_after_s: worst(|o| o.on_ff_after_s),
        worst_hold_after_s: worst(|o| o.hold_after_s),
        worst_resumed_after_end_s: worst(|o| o.resumed_after_end_s),
        energy_mwh: energy_j / 3.6e9,
        non_finite_samples: rec.non_finite_samples.iter().sum(),
        healthy_vane_rejections: healthy,
        outcomes,
        limits,
        runtime_s,
        violations,
    })
}

impl SoakReport {
    /// The report as pretty JSON (non-finite numbers as `null`).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The figures in a few lines.
    pub fn summary(&self) -> String {
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.0} s"));
        let kinds: Vec<String> = self
            .faults_by_kind
            .iter()
            .map(|(k, c)| format!("{k} {c}"))
            .collect();
        format!(
            "simulated {:.1} h, {} steps, {} faults injected ({})\n\
             worst nacelle-command rate {:.4} deg/s, plant {:.4} deg/s, worst |yaw| {:.2} deg\n\
             feedback off tracking after at most {}, back on FF (|fb| <= 0.1 deg) after at most {}, \
             tracking again at most {} after a fault's end\n\
             {} non-finite samples handed on as missing; healthy vanes rejected at {} of {} turbine-steps\n\
             energy {:.3} MWh; runtime {:.1} s; {} checks failed",
            self.duration_s / 3600.0,
            self.steps,
            self.faults_injected,
            kinds.join(", "),
            self.worst_command_rate_deg_s,
            self.worst_plant_rate_deg_s,
            self.worst_command_yaw_deg,
            opt(self.worst_hold_after_s),
            opt(self.worst_on_ff_after_s),
            opt(self.worst_resumed_after_end_s),
            self.non_finite_samples,
            self.healthy_vane_rejections.0,
            self.healthy_vane_rejections.1,
            self.energy_mwh,
            self.runtime_s,
            self.violations.len(),
        )
    }
}

/// `faults` as the study file's `[[faults]]` entries (TOML).
pub fn faults_toml(faults: &[FaultSpec]) -> String {
    #[derive(Serialize)]
    struct File<'a> {
        faults: &'a [FaultSpec],
    }
    toml::to_string(&File { faults }).unwrap_or_default()
}
