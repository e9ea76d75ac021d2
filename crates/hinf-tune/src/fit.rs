//! Rational models fitted to Bode data: Sanathanan–Koerner iterations for a start, then
//! Levenberg–Marquardt on the published points themselves (log-magnitude on the magnitude grid,
//! phase on the phase grid), so no interpolation error enters the final fit.

use crate::error::{IdentError, ModelError};
use crate::frd::BodeData;
use crate::lm::{levenberg_marquardt, lstsq};
use crate::poly;
use crate::tf::Tf;
use faer::{Mat, c64};
use std::f64::consts::PI;

/// A rational fit and its quality on the published points.
#[derive(Debug, Clone)]
pub struct RationalFit {
    /// The fitted model (delay-free, monic denominator).
    pub tf: Tf,
    /// Largest |model − data| magnitude error over the magnitude points (dB).
    pub max_mag_err_db: f64,
    /// Largest |model − data| phase error over the phase points (deg).
    pub max_phase_err_deg: f64,
    /// Variance accounted for (%) on the complex response over the merged grid.
    pub vaf_percent: f64,
}

/// Coefficients in ascending powers of the scaled variable ŝ = s/ω₀: b₀..b_nb, a₀..a_{na−1} (a_na = 1).
fn eval_asc(c: &[f64], s: c64) -> c64 {
    c.iter()
        .rev()
        .fold(c64::new(0.0, 0.0), |acc, &v| acc * s + v)
}

/// Fits num (degree `num_degree`) / den (degree `den_degree`) to the Bode data.
pub fn fit_rational(
    data: &BodeData,
    num_degree: usize,
    den_degree: usize,
) -> Result<RationalFit, IdentError> {
    let frd = data.to_frd();
    let w = frd.omega_rad_s();
    let npar = num_degree + 1 + den_degree;
    if den_degree == 0 || num_degree > den_degree || 2 * w.len() < npar {
        return Err(IdentError::BadOrder {
            num_degree,
            den_degree,
            points: w.len(),
        });
    }
    // Scale frequency so powers of ŝ stay O(1) across the band.
    let w0 = (w[0] * w[w.len() - 1]).sqrt();
    let h: Vec<c64> = frd
        .mag_db()
        .iter()
        .zip(frd.phase_deg())
        .map(|(m, p)| c64::from_polar(10f64.powf(m / 20.0), p.to_radians()))
        .collect();
    let s: Vec<c64> = w.iter().map(|&wi| c64::new(0.0, wi / w0)).collect();

    // Sanathanan–Koerner: B − H·A ≈ H ŝ^na, weighted by 1/|A_prev|.
    let mut theta = vec![0.0; npar];
    let mut weight = vec![1.0; s.len()];
    for _ in 0..30 {
        let rows = 2 * s.len();
        let mut a = Mat::<f64>::zeros(rows, npar);
        let mut b = vec![0.0; rows];
        for (k, (&sk, &hk)) in s.iter().zip(&h).enumerate() {
            let mut sp = c64::new(1.0, 0.0);
            for i in 0..=den_degree {
                let wk = weight[k];
                if i <= num_degree {
                    a[(2 * k, i)] = (sp * wk).re;
                    a[(2 * k + 1, i)] = (sp * wk).im;
                }
                if i < den_degree {
                    let v = -hk * sp * wk;
                    a[(2 * k, num_degree + 1 + i)] = v.re;
                    a[(2 * k + 1, num_degree + 1 + i)] = v.im;
                } else {
                    let v = hk * sp * wk;
                    b[2 * k] = v.re;
                    b[2 * k + 1] = v.im;
                }
                sp *= sk;
            }
        }
        theta = lstsq(&a, &b);
        let den = den_asc(&theta, num_degree);
        for (k, &sk) in s.iter().enumerate() {
            weight[k] = 1.0 / eval_asc(&den, sk).norm().max(1e-300);
        }
    }

    // Levenberg–Marquardt on the published points.
    let sm: Vec<c64> = data
        .mag_freq_hz
        .iter()
        .map(|f| c64::new(0.0, 2.0 * PI * f / w0))
        .collect();
    let sp: Vec<c64> = data
        .phase_freq_hz
        .iter()
        .map(|f| c64::new(0.0, 2.0 * PI * f / w0))
        .collect();
    let target_ln_mag: Vec<f64> = data.mag_db.iter().map(|m| m * 10f64.ln() / 20.0).collect();
    let target_phase: Vec<f64> = data.phase_deg.iter().map(|p| p.to_radians()).collect();
    let m = sm.len() + sp.len();
    let residual = |th: &[f64], r: &mut [f64]| -> bool {
        let den = den_asc(th, num_degree);
        let num = &th[..=num_degree];
        for (k, &sk) in sm.iter().enumerate() {
            r[k] = (eval_asc(num, sk) / eval_asc(&den, sk)).norm().ln() - target_ln_mag[k];
        }
        let phases = unwrapped_phase(num, &den, &sp, target_phase[0]);
        for (k, p) in phases.iter().enumerate() {
            r[sm.len() + k] = p - target_phase[k];
        }
        r.iter().all(|v| v.is_finite())
    };
    let res = levenberg_marquardt(residual, &theta, m, 200);
    let theta = res.x;
    let mut r = vec![0.0; m];
    if !residual(&theta, &mut r) {
        return Err(IdentError::FitFailed {
            what: "rational",
            reason: "the model's response is not finite at a data point (a pole on the axis or overflow)",
        });
    }
    let max_mag_err_db = max_abs(&r[..sm.len()]) * 20.0 / 10f64.ln();
    let max_phase_err_deg = max_abs(&r[sm.len()..]).to_degrees();

    // Unscale: coefficient of s^i is θ_i / ω₀^i; store descending.
    let num_desc: Vec<f64> = (0..=num_degree)
        .rev()
        .map(|i| theta[i] / w0.powi(i as i32))
        .collect();
    let den = den_asc(&theta, num_degree);
    let den_desc: Vec<f64> = (0..=den_degree)
        .rev()
        .map(|i| den[i] / w0.powi(i as i32))
        .collect();
    let tf = Tf::rational(&num_desc, &den_desc).map_err(IdentError::from)?;

    let model: Vec<c64> = w.iter().map(|&wi| tf.eval(c64::new(0.0, wi))).collect();
    let err: f64 = model.iter().zip(&h).map(|(a, b)| (a - b).norm_sqr()).sum();
    let mean = h.iter().sum::<c64>() / h.len() as f64;
    let var: f64 = h.iter().map(|v| (v - mean).norm_sqr()).sum();
    let vaf_percent = 100.0 * (1.0 - err / var);
    if !(vaf_percent.is_finite() && max_mag_err_db.is_finite() && max_phase_err_deg.is_finite()) {
        return Err(IdentError::FitFailed {
            what: "rational",
            reason: "a quality figure (VAF, magnitude or phase error) is not finite",
        });
    }
    Ok(RationalFit {
        tf,
        max_mag_err_db,
        max_phase_err_deg,
        vaf_percent,
    })
}

/// The largest magnitude in `v`; NaN if any element is NaN (a plain `fold(0.0, f64::max)`
/// would skip a NaN and report 0).
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |acc: f64, x| {
        if x.is_nan() || acc.is_nan() {
            f64::NAN
        } else {
            acc.max(x.abs())
        }
    })
}

fn den_asc(theta: &[f64], num_degree: usize) -> Vec<f64> {
    let mut d = theta[num_degree + 1..].to_vec();
    d.push(1.0);
    d
}

/// Phase of num/den along an increasing grid, unwrapped and aligned to `first` within ±π.
fn unwrapped_phase(num: &[f64], den: &[f64], s: &[c64], first: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(s.len());
    for &sk in s {
        let mut p = (eval_asc(num, sk) / eval_asc(den, sk)).arg();
        let reference = out.last().copied().unwrap_or(first);
        p += 2.0 * PI * ((reference - p) / (2.0 * PI)).round();
        out.push(p);
    }
    out
}

/// Roots of a fitted model's numerator and denominator, for reporting.
pub fn describe(tf: &Tf) -> Result<(Vec<c64>, Vec<c64>), ModelError> {
    Ok((poly::roots(tf.num())?, poly::roots(tf.den())?))
}

#[cfg(test)]
mod tests {
    use super::max_abs;

    #[test]
    fn max_abs_keeps_a_nan() {
        assert_eq!(max_abs(&[1.0, -3.0, 2.0]), 3.0);
        assert!(max_abs(&[1.0, f64::NAN, 2.0]).is_nan());
        assert_eq!(max_abs(&[]), 0.0);
    }
}
