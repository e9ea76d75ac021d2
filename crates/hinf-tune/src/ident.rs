//! Identification of low-order models with delay from step-response data (time, input, output),
//! by Levenberg–Marquardt least squares on the analytic step responses.
//!
//! The input must hold one step (from its first value to its last); the step time is the first
//! sample where the input has moved by more than half the step.

use crate::error::{IdentError, ModelError};
use crate::lm::levenberg_marquardt;
use crate::tf::Tf;
use serde::Serialize;

/// Model structure to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StepModel {
    /// K e^{−θs}/(τs + 1).
    Fopdt,
    /// K e^{−θs}/((τ₁s + 1)(τ₂s + 1)), real time constants τ₁ ≥ τ₂.
    Sopdt,
    /// K e^{−θs}/(τs + 1)^n, n ≥ 1 equal lags.
    EqualLags(u32),
}

/// A fitted step model.
#[derive(Debug, Clone, Serialize)]
pub struct StepFit {
    /// Static gain K (output units per input unit).
    pub gain: f64,
    /// Time constants (s), largest first.
    pub time_constants_s: Vec<f64>,
    /// Dead time θ (s).
    pub delay_s: f64,
    /// Variance accounted for (%) of the output by the model.
    pub vaf_percent: f64,
    /// Root-mean-square residual (output units).
    pub rms_residual: f64,
}

impl StepFit {
    /// The fitted model as a transfer function.
    pub fn tf(&self) -> Result<Tf, ModelError> {
        let mut den = vec![1.0];
        for &tau in &self.time_constants_s {
            den = crate::poly::mul(&den, &[tau, 1.0]);
        }
        Tf::new(&[self.gain], &den, self.delay_s)
    }
}

fn check(field: &'static str, v: &[f64], n: usize) -> Result<(), IdentError> {
    if v.len() != n || n < 8 {
        return Err(IdentError::TooFewSamples {
            field,
            len: v.len(),
            need: n.max(8),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(IdentError::NonFinite {
            field,
            index: i,
            value: v[i],
        }),
        None => Ok(()),
    }
}

/// Unit-step response shape (0 → 1) of the structure at time t' after the delayed step.
fn shape(model: StepModel, taus: &[f64], t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    match model {
        StepModel::Fopdt => 1.0 - (-t / taus[0]).exp(),
        StepModel::Sopdt => {
            let (a, b) = (taus[0], taus[1]);
            if (a - b).abs() <= 1e-9 * a {
                // Repeated pole: the limit of the two-lag formula.
                1.0 - (1.0 + t / a) * (-t / a).exp()
            } else {
                1.0 - (a * (-t / a).exp() - b * (-t / b).exp()) / (a - b)
            }
        }
        StepModel::EqualLags(n) => {
            let x = t / taus[0];
            let mut term = 1.0;
            let mut sum = 1.0;
            for k in 1..n {
                term *= x / k as f64;
                sum += term;
            }
            1.0 - (-x).exp() * sum
        }
    }
}

/// Fits `model` to a step response.
pub fn fit_step(
    time_s: &[f64],
    input: &[f64],
    output: &[f64],
    model: StepModel,
) -> Result<StepFit, IdentError> {
    let n = time_s.len();
    check("time_s", time_s, n)?;
    check("input", input, n)?;
    check("output", output, n)?;
    if let Some(i) = (1..n).find(|&i| time_s[i] <= time_s[i - 1]) {
        return Err(IdentError::NonMonotoneTime {
            index: i,
            value: time_s[i],
        });
    }
    if let StepModel::EqualLags(0) = model {
        return Err(IdentError::BadOrder {
            num_degree: 0,
            den_degree: 0,
            points: n,
        });
    }
    let (u0, u1) = (input[0], input[n - 1]);
    let du = u1 - u0;
    let max_du = input.iter().map(|u| (u - u0).abs()).fold(0.0, f64::max);
    if du.abs() <= 1e-12 * max_du.max(1.0) || du == 0.0 {
        return Err(IdentError::NoStep(max_du));
    }
    let i_step = (0..n)
        .find(|&i| (input[i] - u0).abs() > 0.5 * du.abs())
        .unwrap_or(0);
    let t0 = time_s[i_step];
    let pre = &output[..i_step.max(1)];
    let y0 = pre.iter().sum::<f64>() / pre.len() as f64;
    let tail = &output[n - (n / 10).max(1)..];
    let y_inf = tail.iter().sum::<f64>() / tail.len() as f64;
    let k0 = (y_inf - y0) / du;
    // Smith's two-point start: 28.3 % and 63.2 % of the rise.
    let cross = |frac: f64| {
        (i_step..n)
            .find(|&i| ((output[i] - y0) / (y_inf - y0)) >= frac)
            .map_or(time_s[n - 1], |i| time_s[i])
            - t0
    };
    let (t28, t63) = (cross(0.283), cross(0.632));
    let tau0 = (1.5 * (t63 - t28)).max(1e-3 * (time_s[n - 1] - t0));
    let theta0 = (t63 - tau0).max(0.0);
    let x0: Vec<f64> = match model {
        StepModel::Fopdt => vec![k0, tau0, theta0],
        StepModel::Sopdt => vec![k0, 0.7 * tau0, 0.3 * tau0, 0.5 * theta0],
        StepModel::EqualLags(m) => vec![k0, tau0 / m as f64, 0.5 * theta0],
    };
    let ntau = x0.len() - 2;
    let residual = |x: &[f64], r: &mut [f64]| -> bool {
        let taus = &x[1..1 + ntau];
        let theta = x[1 + ntau];
        if taus.iter().any(|&t| t <= 0.0) || theta < 0.0 {
            return false;
        }
        for i in 0..n {
            r[i] = y0 + x[0] * du * shape(model, taus, time_s[i] - t0 - theta) - output[i];
        }
        true
    };
    let res = levenberg_marquardt(residual, &x0, n, 300);
    let x = res.x;
    let mut r = vec![0.0; n];
    if !residual(&x, &mut r) {
        // The solver returns its start unchanged when the start is outside the domain.
        return Err(IdentError::FitFailed {
            what: "step response",
            reason: "a time constant is not positive or the delay is negative",
        });
    }
    let mean = output.iter().sum::<f64>() / n as f64;
    let var: f64 = output.iter().map(|y| (y - mean).powi(2)).sum();
    let ss: f64 = r.iter().map(|v| v * v).sum();
    let vaf_percent = 100.0 * (1.0 - ss / var);
    if !(vaf_percent.is_finite() && ss.is_finite() && x.iter().all(|v| v.is_finite())) {
        return Err(IdentError::FitFailed {
            what: "step response",
            reason: "a parameter or the VAF is not finite (a constant output has no VAF)",
        });
    }
    let mut taus = x[1..1 + ntau].to_vec();
    taus.sort_by(|a, b| b.total_cmp(a));
    if let StepModel::EqualLags(m) = model {
        taus = vec![taus[0]; m as usize];
    }
    Ok(StepFit {
        gain: x[0],
        time_constants_s: taus,
        delay_s: x[1 + ntau],
        vaf_percent,
        rms_residual: (ss / n as f64).sqrt(),
    })
}
