//! H∞ norms: Hamiltonian-eigenvalue iteration (Bruinsma & Steinbuch 1990) for stable rational
//! systems, and a refined dense-grid peak for frequency-response data and delay systems.

use crate::error::NormError;
use crate::ss::StateSpace;
use crate::tf::Tf;
use faer::Mat;

/// An H∞ norm with the frequency where it is attained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// The norm: a lower bound attained at `peak_omega_rad_s`, within `rel_tol` of the upper bound.
    pub value: f64,
    /// Frequency of the peak (rad/s); `f64::INFINITY` when the peak is the feed-through.
    pub peak_omega_rad_s: f64,
    /// Upper bound certified by the Hamiltonian test (no imaginary eigenvalue above it).
    pub upper_bound: f64,
}

/// Relative gap between the lower and the certified upper bound.
const REL_TOL: f64 = 1e-10;

/// H∞ norm of a stable delay-free transfer function (the delay, which has unit gain, is ignored).
pub fn hinf_norm_tf(g: &Tf) -> Result<HinfNorm, NormError> {
    hinf_norm(&StateSpace::from_tf(g))
}

/// H∞ norm of the stable column [G₁; …; G_p]: sup_ω (Σ|G_i(jω)|²)^½ (the stacked criterion).
pub fn hinf_norm_column(gs: &[Tf]) -> Result<HinfNorm, NormError> {
    hinf_norm(&StateSpace::from_tf_column(gs))
}

/// H∞ norm of a stable single-input state-space model by the Bruinsma–Steinbuch iteration.
pub fn hinf_norm(ss: &StateSpace) -> Result<HinfNorm, NormError> {
    let ss = &ss.balanced();
    let n = ss.order();
    let d_norm = ss.d.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n == 0 {
        return Ok(HinfNorm {
            value: d_norm,
            peak_omega_rad_s: f64::INFINITY,
            upper_bound: d_norm,
        });
    }
    let poles =
        ss.a.eigenvalues()
            .map_err(|_| crate::error::ModelError::Eigen { what: "A" })?;
    if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
        return Err(NormError::Unstable { re: p.re, im: p.im });
    }
    // Initial lower bound: D, DC and the frequency of the most lightly damped pole.
    let mut best = (d_norm, f64::INFINITY);
    let lightly = poles
        .iter()
        .max_by(|a, b| (a.im / a.re).abs().total_cmp(&(b.im / b.re).abs()))
        .map(|p| p.norm())
        .unwrap_or(0.0);
    // A coarse log sweep over the poles' band too: near γ = ‖D‖ the Hamiltonian is ill-conditioned
    // (R = γ² − ‖D‖² → 0), so the start must already sit above ‖D‖ whenever the peak does.
    let pmin = poles
        .iter()
        .map(|p| p.norm())
        .fold(f64::INFINITY, f64::min)
        .max(1e-300);
    let pmax = poles.iter().map(|p| p.norm()).fold(0.0, f64::max).max(pmin);
    let sweep = log_grid(pmin * 0.1, pmax * 10.0, 32);
    for &w in [0.0, lightly].iter().chain(&sweep) {
        let g = ss.gain_at(w);
        if g > best.0 {
            best = (g, w);
        }
    }
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    for _ in 0..60 {
        let gamma = (1.0 + 2.0 * REL_TOL) * best.0.max(f64::MIN_POSITIVE);
        fill_hamiltonian(ss, gamma, &mut h);
        crate::balance::balance_in_place(&mut h);
        let ev = h
            .eigenvalues()
            .map_err(|_| crate::error::ModelError::Eigen {
                what: "Hamiltonian",
            })?;
        // Imaginary-axis eigenvalues jω mean σ(G(jω)) = γ. Rounding moves them off the axis (close
        // pairs around a sharp resonance split by ~√ε‖H‖), and near-axis stable modes (a weight
        // pole at −2e−9) look imaginary. So every nearly imaginary eigenvalue is only a probe: the
        // gain is maximised around it and around the intervals that verified crossings bound.
        let near_axis: Vec<f64> = ev
            .iter()
            .filter(|l| l.im >= 0.0 && l.re.abs() <= 0.1 * l.norm())
            .map(|l| l.im)
            .collect();
        let mut crossings: Vec<f64> = near_axis
            .iter()
            .copied()
            .filter(|&w| (ss.gain_at(w) - gamma).abs() <= 1e-4 * gamma)
            .collect();
        crossings.sort_by(f64::total_cmp);
        let before = best.0;
        let gain = |w: f64| ss.gain_at(w);
        // Probe only eigenvalues whose frequency already shows a gain near γ: a true crossing
        // (even one rounding moved off the axis) does; the plant's own damped modes do not.
        let mut brackets: Vec<(f64, f64, usize)> = near_axis
            .iter()
            .filter(|&&w| w > 0.0 && !crossings.contains(&w) && ss.gain_at(w) >= 0.9 * gamma)
            .map(|&w| (w / 1.05, w * 1.05, 6))
            .collect();
        if !crossings.is_empty() {
            // The peak lies in one of the intervals the crossings cut the axis into, including the
            // end intervals (a gain above γ all the way down to ω → 0 crosses once). Interior
            // intervals whose midpoint is below γ lie under γ throughout (Bruinsma–Steinbuch).
            let mut edges = Vec::with_capacity(crossings.len() + 2);
            edges.push(crossings[0].min(pmin) * 1e-6);
            edges.extend_from_slice(&crossings);
            edges.push(crossings[crossings.len() - 1].max(pmax) * 1e3);
            let last = edges.len() - 2;
            for (i, e) in edges.windows(2).enumerate() {
                let interior = i > 0 && i < last;
                if e[1] > e[0]
                    && e[0] > 0.0
                    && (!interior || ss.gain_at((e[0] * e[1]).sqrt()) > gamma)
                {
                    brackets.push((e[0], e[1], 12));
                }
            }
        }
        for (lo, hi, points) in brackets {
            let (g, w) = grid_peak(gain, &log_grid(lo, hi, points));
            if g > best.0 {
                best = (g, w);
            }
        }
        if best.0 <= before * (1.0 + REL_TOL) {
            // No eigenvalue leads above γ: γ bounds the norm (to the eigenvalue accuracy).
            return Ok(HinfNorm {
                value: best.0,
                peak_omega_rad_s: best.1,
                upper_bound: gamma,
            });
        }
    }
    Err(NormError::NoConvergence(60))
}

fn fill_hamiltonian(ss: &StateSpace, gamma: f64, h: &mut Mat<f64>) {
    // R = γ² − DᵀD (scalar for one input). H = [A + B R⁻¹DᵀC, B R⁻¹Bᵀ; −Cᵀ(I + D R⁻¹Dᵀ)C, −(A + B R⁻¹DᵀC)ᵀ].
    let n = ss.order();
    let p = ss.outputs();
    let r = gamma * gamma - ss.d.iter().map(|x| x * x).sum::<f64>();
    let dtc: Vec<f64> = (0..n)
        .map(|j| (0..p).map(|i| ss.d[i] * ss.c[(i, j)]).sum())
        .collect();
    for i in 0..n {
        for j in 0..n {
            let a = ss.a[(i, j)] + ss.b[i] * dtc[j] / r;
            h[(i, j)] = a;
            h[(n + j, n + i)] = -a;
            h[(i, n + j)] = ss.b[i] * ss.b[j] / r;
            let ctc: f64 = (0..p).map(|k| ss.c[(k, i)] * ss.c[(k, j)]).sum();
            h[(n + i, j)] = -(ctc + dtc[i] * dtc[j] / r);
        }
    }
}

/// Peak of a gain function over a log grid, refined by golden-section search around the best
/// grid points. Used for FRD and delay systems. Returns (peak, ω at peak).
pub fn grid_peak(gain: impl Fn(f64) -> f64, omega_rad_s: &[f64]) -> (f64, f64) {
    let vals: Vec<f64> = omega_rad_s.iter().map(|&w| gain(w)).collect();
    let mut best = (f64::NEG_INFINITY, f64::NAN);
    let n = vals.len();
    for i in 0..n {
        let is_local_max =
            (i == 0 || vals[i] >= vals[i - 1]) && (i + 1 == n || vals[i] >= vals[i + 1]);
        if !is_local_max {
            continue;
        }
        let (lo, hi) = (
            omega_rad_s[i.saturating_sub(1)],
            omega_rad_s[(i + 1).min(n - 1)],
        );
        let (v, w) = golden_max(&gain, lo.ln(), hi.ln(), vals[i], omega_rad_s[i]);
        if v > best.0 {
            best = (v, w);
        }
    }
    best
}

fn golden_max(gain: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, v0: f64, w0: f64) -> (f64, f64) {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut best = (v0, w0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (gain(c.exp()), gain(d.exp()));
    for _ in 0..60 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = gain(c.exp());
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = gain(d.exp());
        }
        // 1e−7 in log ω puts the value within ~1e−14 of the local maximum.
        if (b - a).abs() < 1e-7 {
            break;
        }
    }
    for (v, w) in [(fc, c.exp()), (fd, d.exp())] {
        if v > best.0 {
            best = (v, w);
        }
    }
    best
}

/// Log-spaced grid of `n` frequencies from `lo` to `hi` (rad/s).
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![lo];
    }
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}
