//! The figures of one run that the study's and the sweep's tables are made of (issue 24 item
//! 2): the wake tracking in both frames, the yaw travel and the time at the yaw bounds. The
//! sweep averages them over seeds into its rows; nothing here knows a row.
//!
//! Every figure is taken over the turbines `included` (the ones under feedback,
//! `[controller] feedback_turbines`: the waking turbines, the ones wake steering yaws), so a
//! feedforward and its feedback are compared on the same wakes, and each turbine counts once
//! whatever its sample count.

use farm_controller::angle::wrap_180;
use lidar_fit::Frame;
use serde::Serialize;

use crate::closed_loop::Record;
use crate::config::StudyConfig;

/// How well a run held its wake-centre set-points in one frame, over the last
/// `[simulation] error_window_s` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tracking {
    /// Per turbine |mean(estimate − set-point)|, then the mean over the turbines: the offset
    /// a feedback's integrator can remove.
    pub bias_m: f64,
    /// Per turbine the RMS of estimate − set-point, then the mean over the turbines: the
    /// bias with the meander, which no PI of the feedback's bandwidth removes.
    pub rms_m: f64,
}

/// Every figure of one run ([`run_figures`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunFigures {
    /// Tracking in the flow frame; `None` for a case without set-points
    /// ([`crate::controller::Case::has_setpoints`]) or without an estimate in the window.
    pub tracking_flow: Option<Tracking>,
    /// The same in the reference frame.
    pub tracking_reference: Option<Tracking>,
    /// The nacelles' travel from the end of spin-up on, Σ|Δyaw| per turbine, the mean over
    /// the turbines (deg).
    pub yaw_travel_deg: f64,
    /// The share of the time from the end of spin-up on that the commanded yaw sits on
    /// `[controller] yaw_min_deg` or `yaw_max_deg`, the mean over the turbines (%).
    pub time_at_bound_pct: f64,
}

impl RunFigures {
    /// The tracking in `frame`.
    pub fn tracking(&self, frame: Frame) -> Option<Tracking> {
        match frame {
            Frame::Flow => self.tracking_flow,
            Frame::Reference => self.tracking_reference,
        }
    }
}

/// The figures of `rec`, a run of `study`, over the turbines `included`.
pub fn run_figures(rec: &Record, study: &StudyConfig, included: &[bool]) -> RunFigures {
    let window_s = study.simulation.error_window_s;
    let from_s = study.simulation.spin_up_s;
    let c = &study.controller;
    RunFigures {
        tracking_flow: tracking(rec, window_s, included, Frame::Flow),
        tracking_reference: tracking(rec, window_s, included, Frame::Reference),
        yaw_travel_deg: yaw_travel_deg(rec, from_s, included),
        time_at_bound_pct: time_at_bound_pct(rec, from_s, [c.yaw_min_deg, c.yaw_max_deg], included),
    }
}

/// The estimate of every turbine in `frame`.
pub fn estimate_in(rec: &Record, frame: Frame) -> &[Vec<f64>] {
    if frame == rec.frame {
        &rec.wake_estimate_m
    } else {
        &rec.wake_estimate_other_frame_m
    }
}

/// The tracking of `rec` in `frame` over the last `window_s` seconds on the turbines
/// `included` ([`Tracking`]); a turbine without a finite estimate − set-point in the window
/// is left out, and `None` if every one is.
pub fn tracking(rec: &Record, window_s: f64, included: &[bool], frame: Frame) -> Option<Tracking> {
    let t_end = rec.time_s.last().copied()?;
    let (mut bias, mut rms, mut turbines) = (0.0, 0.0, 0usize);
    let estimates = estimate_in(rec, frame);
    for ((est, sp), _) in estimates
        .iter()
        .zip(&rec.wake_setpoint_m)
        .zip(included)
        .filter(|(_, on)| **on)
    {
        let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0usize);
        for ((t, e), s) in rec.time_s.iter().zip(est).zip(sp) {
            let d = e - s;
            if *t > t_end - window_s && d.is_finite() {
                sum += d;
                sum_sq += d * d;
                n += 1;
            }
        }
        if n > 0 {
            bias += (sum / n as f64).abs();
            rms += (sum_sq / n as f64).sqrt();
            turbines += 1;
        }
    }
    (turbines > 0).then(|| Tracking {
        bias_m: bias / turbines as f64,
        rms_m: rms / turbines as f64,
    })
}

/// Σ|Δyaw| of each turbine `included` over the steps ending after `from_s`, the mean over
/// them (deg; 0 with none).
pub fn yaw_travel_deg(rec: &Record, from_s: f64, included: &[bool]) -> f64 {
    mean_over_included(rec, included, |yaw| {
        rec.time_s
            .iter()
            .skip(1)
            .zip(yaw.windows(2))
            .filter(|(t, _)| **t > from_s)
            .map(|(_, w)| wrap_180(w[1] - w[0]).abs())
            .sum()
    })
}

/// The share of the steps ending after `from_s` whose commanded yaw is on a bound of
/// `bounds_deg` (within 1e-9°), per turbine `included`, the mean over them (%; 0 with none).
pub fn time_at_bound_pct(
    rec: &Record,
    from_s: f64,
    bounds_deg: [f64; 2],
    included: &[bool],
) -> f64 {
    let on_bound = |y: f64| bounds_deg.iter().any(|b| (y - b).abs() <= 1e-9);
    let per_turbine: Vec<f64> = rec
        .yaw_command_deg
        .iter()
        .map(|yaw| {
            let (at, n) = rec
                .time_s
                .iter()
                .zip(yaw)
                .filter(|(t, _)| **t > from_s)
                .fold((0usize, 0usize), |(a, n), (_, &y)| {
                    (a + usize::from(on_bound(y)), n + 1)
                });
            if n == 0 {
                0.0
            } else {
                100.0 * at as f64 / n as f64
            }
        })
        .collect();
    let (sum, n) = per_turbine
        .iter()
        .zip(included)
        .filter(|(_, on)| **on)
        .fold((0.0, 0usize), |(s, n), (v, _)| (s + v, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// The mean of `f` over the yaw series of the turbines `included` (0 with none).
fn mean_over_included(rec: &Record, included: &[bool], f: impl Fn(&[f64]) -> f64) -> f64 {
    let (sum, n) = rec
        .yaw_deg
        .iter()
        .zip(included)
        .filter(|(_, on)| **on)
        .fold((0.0, 0usize), |(s, n), (yaw, _)| (s + f(yaw), n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of two turbines over four 1-s steps, by hand.
    fn record() -> Record {
        Record {
            time_s: vec![1.0, 2.0, 3.0, 4.0],
            frame: Frame::Flow,
            yaw_deg: vec![
                vec![0.0, 10.0, 5.0, 5.0],
                vec![179.0, -179.0, -179.0, 179.0],
            ],
            yaw_command_deg: vec![vec![40.0, 39.0, 40.0, -40.0], vec![0.0; 4]],
            // Flow frame: errors +2, +4, NaN, +6 on T1; T2 without an estimate.
            wake_estimate_m: vec![vec![2.0, 4.0, f64::NAN, 6.0], vec![f64::NAN; 4]],
            // Reference frame: errors −1, +1, −3, +3 on T1 (mean 0).
            wake_estimate_other_frame_m: vec![vec![-1.0, 1.0, -3.0, 3.0], vec![f64::NAN; 4]],
            wake_setpoint_m: vec![vec![0.0; 4], vec![0.0; 4]],
            ..Record::default()
        }
    }

    #[test]
    fn tracking_is_per_turbine_bias_and_rms_in_the_frame_asked_for() {
        let rec = record();
        let both = [true, true];
        let flow = tracking(&rec, 10.0, &both, Frame::Flow).unwrap();
        assert!((flow.bias_m - 4.0).abs() < 1e-12, "{flow:?}");
        let rms = ((4.0 + 16.0 + 36.0) / 3.0_f64).sqrt();
        assert!((flow.rms_m - rms).abs() < 1e-12, "{flow:?}");
        let reference = tracking(&rec, 10.0, &both, Frame::Reference).unwrap();
        assert!(reference.bias_m.abs() < 1e-12, "{reference:?}");
        assert!(
            (reference.rms_m - 5.0_f64.sqrt()).abs() < 1e-12,
            "{reference:?}"
        );
        // The last 1.5 s: only t = 3, 4 (flow: NaN and +6).
        let late = tracking(&rec, 1.5, &both, Frame::Flow).unwrap();
        assert!((late.bias_m - 6.0).abs() < 1e-12, "{late:?}");
        // No turbine with an estimate, or no set-point: none.
        assert_eq!(tracking(&rec, 10.0, &[false, true], Frame::Flow), None);
        let mut bl = record();
        bl.wake_setpoint_m = vec![vec![f64::NAN; 4]; 2];
        assert_eq!(tracking(&bl, 10.0, &both, Frame::Reference), None);
        // The record's own frame swaps which series is which.
        let mut swapped = record();
        swapped.frame = Frame::Reference;
        let flow_now = tracking(&swapped, 10.0, &both, Frame::Flow).unwrap();
        assert!(flow_now.bias_m.abs() < 1e-12, "{flow_now:?}");
    }

    #[test]
    fn yaw_travel_wraps_and_time_at_bound_counts_the_steps_on_either_bound() {
        let rec = record();
        // T1: 10 + 5 + 0 after t = 1; T2 across ±180: 2 + 0 + 2.
        assert!((yaw_travel_deg(&rec, 0.5, &[true, false]) - 15.0).abs() < 1e-12);
        assert!((yaw_travel_deg(&rec, 0.5, &[false, true]) - 4.0).abs() < 1e-12);
        assert!((yaw_travel_deg(&rec, 0.5, &[true, true]) - 9.5).abs() < 1e-12);
        // From t = 2.5 on: the steps ending at 3 and 4.
        assert!((yaw_travel_deg(&rec, 2.5, &[true, false]) - 5.0).abs() < 1e-12);
        assert_eq!(yaw_travel_deg(&rec, 0.5, &[false, false]), 0.0);
        let bounds = [-40.0, 40.0];
        // T1 on a bound at t = 1, 3, 4 (3 of 4); T2 never.
        assert!((time_at_bound_pct(&rec, 0.0, bounds, &[true, false]) - 75.0).abs() < 1e-12);
        assert!((time_at_bound_pct(&rec, 0.0, bounds, &[true, true]) - 37.5).abs() < 1e-12);
        assert!((time_at_bound_pct(&rec, 1.5, bounds, &[true, false]) - 200.0 / 3.0).abs() < 1e-12);
    }
}
