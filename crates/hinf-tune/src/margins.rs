//! Closed-loop stability (poles and Nyquist), stability margins, peak |S| and bandwidth of a
//! negative-feedback loop with loop transfer L(jω) (the caller applies the plant's sign).

use crate::error::ModelError;
use crate::norm::{grid_peak, log_grid};
use crate::poly;
use crate::tf::{FrequencyResponse, Tf};
use faer::c64;
use serde::Serialize;
use std::f64::consts::PI;

/// Classical margins of a loop L (negative feedback, u = −y through L).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Factor by which the loop gain may grow before instability (∞ without phase crossover).
    pub gain_margin: f64,
    /// Frequency of that phase crossover (rad/s; NaN if none).
    pub phase_crossover_rad_s: f64,
    /// Phase margin (degrees) at the worst gain crossover (∞ without gain crossover).
    pub phase_margin_deg: f64,
    /// Gain-crossover frequency of the worst phase margin (rad/s; NaN if none).
    pub gain_crossover_rad_s: f64,
    /// Smallest extra loop delay that destabilises the loop (s), min over gain crossovers.
    pub delay_margin_s: f64,
    /// max_ω |S(jω)|.
    pub peak_sensitivity: f64,
    /// Lowest frequency where |S| first reaches 1/√2 from below (rad/s), Skogestad's ω_B.
    pub bandwidth_rad_s: f64,
}

impl Margins {
    /// The margins of a loop that crosses neither 0 dB nor −180° on the grid (the start of
    /// [`margins`]' scan, and the worst of no loops).
    const NO_CROSSING: Margins = Margins {
        gain_margin: f64::INFINITY,
        phase_crossover_rad_s: f64::NAN,
        phase_margin_deg: f64::INFINITY,
        gain_crossover_rad_s: f64::NAN,
        delay_margin_s: f64::INFINITY,
        peak_sensitivity: 0.0,
        bandwidth_rad_s: f64::NAN,
    };

    /// The worst of several loops' margins, field by field: the smallest gain, phase and delay
    /// margins (each with the crossover frequency of the loop that has it), the largest peak
    /// sensitivity and the lowest bandwidth — each a guarantee for every loop. One loop's margins
    /// come back unchanged; an empty slice gives the margins of no loop (∞ margins, Ms 0).
    pub fn worst(all: &[Margins]) -> Margins {
        let mut w = match all.first() {
            Some(m) => *m,
            None => Margins::NO_CROSSING,
        };
        for m in all.iter().skip(1) {
            if m.gain_margin < w.gain_margin {
                w.gain_margin = m.gain_margin;
                w.phase_crossover_rad_s = m.phase_crossover_rad_s;
            }
            if m.phase_margin_deg < w.phase_margin_deg {
                w.phase_margin_deg = m.phase_margin_deg;
                w.gain_crossover_rad_s = m.gain_crossover_rad_s;
            }
            w.delay_margin_s = w.delay_margin_s.min(m.delay_margin_s);
            w.peak_sensitivity = w.peak_sensitivity.max(m.peak_sensitivity);
            // NaN (|S| never reaches 1/√2) loses to any measured bandwidth.
            if !m.bandwidth_rad_s.is_nan()
                && (w.bandwidth_rad_s.is_nan() || m.bandwidth_rad_s < w.bandwidth_rad_s)
            {
                w.bandwidth_rad_s = m.bandwidth_rad_s;
            }
        }
        w
    }
}

/// Margins of loop `l` evaluated on `omega_rad_s` (a dense log grid), crossings refined by bisection.
pub fn margins(l: &impl FrequencyResponse, omega_rad_s: &[f64]) -> Margins {
    let resp: Vec<c64> = omega_rad_s.iter().map(|&w| l.response(w)).collect();
    let mut m = Margins::NO_CROSSING;
    for k in 1..omega_rad_s.len() {
        let (w0, w1) = (omega_rad_s[k - 1], omega_rad_s[k]);
        let (a, b) = (resp[k - 1], resp[k]);
        // Phase crossover: L crosses the negative real axis.
        if a.im.signum() != b.im.signum() && (a.re < 0.0 || b.re < 0.0) {
            let w = bisect(|w| l.response(w).im, w0, w1);
            let z = l.response(w);
            if z.re < 0.0 && z.norm() < 1.0 && 1.0 / z.norm() < m.gain_margin {
                m.gain_margin = 1.0 / z.norm();
                m.phase_crossover_rad_s = w;
            }
        }
        // Gain crossover: |L| = 1.
        if (a.norm() - 1.0).signum() != (b.norm() - 1.0).signum() {
            let w = bisect(|w| l.response(w).norm() - 1.0, w0, w1);
            let z = l.response(w);
            let pm_deg = 180.0 + z.arg().to_degrees();
            let pm_deg = if pm_deg > 180.0 {
                pm_deg - 360.0
            } else {
                pm_deg
            };
            if pm_deg < m.phase_margin_deg {
                m.phase_margin_deg = pm_deg;
                m.gain_crossover_rad_s = w;
            }
            if pm_deg > 0.0 {
                m.delay_margin_s = m.delay_margin_s.min(pm_deg.to_radians() / w);
            }
        }
    }
    let s_mag = |w: f64| 1.0 / (1.0 + l.response(w)).norm();
    m.peak_sensitivity = grid_peak(s_mag, omega_rad_s).0;
    let target = std::f64::consts::FRAC_1_SQRT_2;
    for k in 1..omega_rad_s.len() {
        let (w0, w1) = (omega_rad_s[k - 1], omega_rad_s[k]);
        if s_mag(w0) < target && s_mag(w1) >= target {
            m.bandwidth_rad_s = bisect(|w| s_mag(w) - target, w0, w1);
            break;
        }
    }
    m
}

fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    for _ in 0..80 {
        let mid = (lo * hi).sqrt();
        if f(mid).signum() == flo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-14 {
            break;
        }
    }
    (lo * hi).sqrt()
}

/// Closed-loop poles of the delay-free loop L = n/d under negative unit feedback: roots of d + n.
pub fn closed_loop_poles(l: &Tf) -> Result<Vec<c64>, ModelError> {
    poly::roots(&poly::add(l.den(), l.num()))
}

/// Pole test: every closed-loop pole has Re < 0 (delay-free loops only).
pub fn stable_by_poles(l: &Tf) -> Result<bool, ModelError> {
    Ok(closed_loop_poles(l)?.iter().all(|p| p.re < 0.0))
}

/// Nyquist test for a loop known only by its frequency response.
///
/// `unstable_poles`: open-loop poles with Re > 0; `integrators`: poles at s = 0 (the D-contour
/// passes them on the right). Between `omega_lo` and `omega_hi` the winding of 1 + L is
/// followed with adaptive refinement; below `omega_lo` L must behave as c/s^q and above
/// `omega_hi` |L| must be small.
pub fn stable_by_nyquist(
    l: &impl FrequencyResponse,
    unstable_poles: usize,
    integrators: usize,
    omega_lo: f64,
    omega_hi: f64,
) -> bool {
    let grid = log_grid(omega_lo, omega_hi, 400);
    let mut winding = 0.0;
    for w in grid.windows(2) {
        winding += arg_change(l, w[0], w[1], 0);
    }
    // Whole contour: both frequency halves plus the small arc around the origin (−qπ).
    let total = 2.0 * winding - integrators as f64 * PI;
    let clockwise = -total / (2.0 * PI);
    let z = clockwise + unstable_poles as f64;
    z.round() == 0.0 && (z - z.round()).abs() < 0.25
}

fn arg_change(l: &impl FrequencyResponse, w0: f64, w1: f64, depth: usize) -> f64 {
    let a = c64::new(1.0, 0.0) + l.response(w0);
    let b = c64::new(1.0, 0.0) + l.response(w1);
    let d = (b / a).arg();
    if d.abs() > PI / 8.0 && depth < 30 {
        let mid = (w0 * w1).sqrt();
        arg_change(l, w0, mid, depth + 1) + arg_change(l, mid, w1, depth + 1)
    } else {
        d
    }
}

/// Nyquist test for a transfer-function loop (delay allowed): counts its open-loop RHP poles and
/// integrators from the poles and chooses the frequency range from the poles and zeros.
pub fn stable_by_nyquist_tf(l: &Tf) -> Result<bool, ModelError> {
    let poles = l.poles()?;
    let zeros = l.zeros()?;
    let tiny = 1e-12;
    let integrators = poles.iter().filter(|p| p.norm() <= tiny).count();
    let unstable = poles
        .iter()
        .filter(|p| p.re > 0.0 && p.norm() > tiny)
        .count();
    let mags: Vec<f64> = poles
        .iter()
        .chain(&zeros)
        .map(|p| p.norm())
        .filter(|&m| m > tiny)
        .collect();
    let lo = mags.iter().copied().fold(1.0, f64::min) * 1e-4;
    let mut hi = mags.iter().copied().fold(1.0, f64::max) * 1e4;
    if l.delay_s() > 0.0 {
        hi = hi.max(1e3 / l.delay_s());
    }
    Ok(stable_by_nyquist(l, unstable, integrators, lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(gm: f64, pm: f64, dm: f64, ms: f64, bw: f64) -> Margins {
        Margins {
            gain_margin: gm,
            phase_crossover_rad_s: gm * 10.0,
            phase_margin_deg: pm,
            gain_crossover_rad_s: pm * 10.0,
            delay_margin_s: dm,
            peak_sensitivity: ms,
            bandwidth_rad_s: bw,
        }
    }

    #[test]
    fn worst_takes_each_field_from_the_loop_that_has_it() {
        let a = m(3.0, 40.0, 100.0, 1.5, f64::NAN);
        let b = m(5.0, 30.0, 120.0, 1.2, 0.01);
        assert_eq!(Margins::worst(&[b]), b);
        let w = Margins::worst(&[a, b]);
        assert_eq!((w.gain_margin, w.phase_crossover_rad_s), (3.0, 30.0));
        assert_eq!((w.phase_margin_deg, w.gain_crossover_rad_s), (30.0, 300.0));
        assert_eq!(w.delay_margin_s, 100.0);
        assert_eq!(w.peak_sensitivity, 1.5);
        assert_eq!(w.bandwidth_rad_s, 0.01);
        assert_eq!(Margins::worst(&[]).gain_margin, f64::INFINITY);
    }
}
