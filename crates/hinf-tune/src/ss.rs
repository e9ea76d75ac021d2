//! State-space realisations with one input and p outputs: ẋ = A x + B u, y = C x + D u.

// Public here since before the balancing had its own module.
pub use crate::balance::balance_in_place;
use crate::error::ModelError;
use crate::tf::Tf;
use faer::{Mat, c64};

/// A single-input, multi-output state-space model (dense matrices).
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// n×n state matrix.
    pub a: Mat<f64>,
    /// Input column (length n).
    pub b: Vec<f64>,
    /// p×n output matrix.
    pub c: Mat<f64>,
    /// Feed-through (length p).
    pub d: Vec<f64>,
}

impl StateSpace {
    /// Controllable canonical realisation of a delay-free transfer function (the delay is ignored).
    pub fn from_tf(g: &Tf) -> Self {
        Self::from_tf_column(std::slice::from_ref(g))
    }

    /// Realises the column [G₁; …; G_p] (one input) by stacking the channels' canonical forms
    /// block-diagonally. Not minimal when channels share poles, which the H∞ norm tolerates.
    pub fn from_tf_column(gs: &[Tf]) -> Self {
        let n: usize = gs.iter().map(Tf::order).sum();
        let p = gs.len();
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = vec![0.0; n];
        let mut c = Mat::<f64>::zeros(p, n);
        let mut d = vec![0.0; p];
        let mut off = 0;
        for (k, g) in gs.iter().enumerate() {
            let den = g.den(); // monic
            let m = den.len() - 1;
            let mut num = vec![0.0; m + 1 - g.num().len()];
            num.extend_from_slice(g.num());
            d[k] = num[0];
            for j in 0..m {
                a[(off, off + j)] = -den[j + 1];
                c[(k, off + j)] = num[j + 1] - den[j + 1] * num[0];
            }
            for j in 1..m {
                a[(off + j, off + j - 1)] = 1.0;
            }
            if m > 0 {
                b[off] = 1.0;
            }
            off += m;
        }
        Self { a, b, c, d }
    }

    /// A diagonal similarity D⁻¹AD (powers of two, Parlett–Reinsch) that equalises the row and
    /// column norms of A; B and C follow. Same transfer function, better-conditioned eigenvalues.
    pub fn balanced(&self) -> Self {
        let mut out = self.clone();
        let d = balance_in_place(&mut out.a);
        for (i, &f) in d.iter().enumerate() {
            out.b[i] /= f;
            for k in 0..out.outputs() {
                out.c[(k, i)] *= f;
            }
        }
        out
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.d.len()
    }

    /// y = C x + D u.
    pub fn output(&self, x: &[f64], u: f64) -> Vec<f64> {
        (0..self.outputs())
            .map(|i| {
                (0..self.order())
                    .map(|j| self.c[(i, j)] * x[j])
                    .sum::<f64>()
                    + self.d[i] * u
            })
            .collect()
    }

    fn derivative(&self, x: &[f64], u: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = x
                .iter()
                .enumerate()
                .map(|(j, xj)| self.a[(i, j)] * xj)
                .sum::<f64>()
                + self.b[i] * u;
        }
    }

    /// One classical RK4 step of length h with constant input u; `k` (4 rows) and `tmp` are scratch.
    fn rk4_step(&self, x: &mut [f64], u: f64, h: f64, k: &mut [Vec<f64>], tmp: &mut [f64]) {
        let n = self.order();
        self.derivative(x, u, &mut k[0]);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k[0][i];
        }
        self.derivative(tmp, u, &mut k[1]);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k[1][i];
        }
        self.derivative(tmp, u, &mut k[2]);
        for i in 0..n {
            tmp[i] = x[i] + h * k[2][i];
        }
        self.derivative(tmp, u, &mut k[3]);
        for i in 0..n {
            x[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
    }

    /// Euclidean norm of the response column ‖G(jω)‖₂ (the largest singular value for one input).
    pub fn gain_at(&self, omega_rad_s: f64) -> f64 {
        self.response(omega_rad_s)
            .iter()
            .map(|z| z.norm_sqr())
            .sum::<f64>()
            .sqrt()
    }

    /// G(jω) = C (jωI − A)⁻¹ B + D, by Gaussian elimination with partial pivoting.
    pub fn response(&self, omega_rad_s: f64) -> Vec<c64> {
        let n = self.order();
        let s = c64::new(0.0, omega_rad_s);
        let mut m: Vec<c64> = (0..n * n)
            .map(|idx| {
                let (i, j) = (idx / n, idx % n);
                let diag = if i == j { s } else { c64::new(0.0, 0.0) };
                diag - self.a[(i, j)]
            })
            .collect();
        let mut x: Vec<c64> = self.b.iter().map(|&v| c64::new(v, 0.0)).collect();
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&i, &j| l1(m[i * n + col]).total_cmp(&l1(m[j * n + col])))
                .unwrap_or(col);
            if piv != col {
                for j in 0..n {
                    m.swap(col * n + j, piv * n + j);
                }
                x.swap(col, piv);
            }
            let p = m[col * n + col];
            for i in col + 1..n {
                let f = m[i * n + col] / p;
                if f.re != 0.0 || f.im != 0.0 {
                    for j in col..n {
                        let v = m[col * n + j];
                        m[i * n + j] -= f * v;
                    }
                    let v = x[col];
                    x[i] -= f * v;
                }
            }
        }
        for col in (0..n).rev() {
            let mut acc = x[col];
            for j in col + 1..n {
                acc -= m[col * n + j] * x[j];
            }
            x[col] = acc / m[col * n + col];
        }
        (0..self.outputs())
            .map(|i| (0..n).map(|j| x[j] * self.c[(i, j)]).sum::<c64>() + self.d[i])
            .collect()
    }
}

/// The step response lives here rather than in `tf`: it is simulated on the state-space
/// realisation (and `tf` needs nothing of `ss`).
impl Tf {
    /// Unit-step response at the given times (s), simulated from the state-space realisation by
    /// classical RK4 with sub-steps finer than the fastest pole; the delay shifts the response.
    pub fn step_response(&self, time_s: &[f64]) -> Result<Vec<f64>, ModelError> {
        let ss = StateSpace::from_tf(&self.without_delay());
        let fastest = self.poles()?.iter().map(|p| p.norm()).fold(1e-12, f64::max);
        let h_max = 0.05 / fastest;
        let n = ss.order();
        let mut x = vec![0.0; n];
        let mut t = 0.0;
        let mut out = Vec::with_capacity(time_s.len());
        let mut k = vec![vec![0.0; n]; 4];
        let mut tmp = vec![0.0; n];
        for &ti in time_s {
            let target = ti - self.delay_s();
            if target <= 0.0 {
                out.push(0.0);
                continue;
            }
            while t < target {
                let h = (target - t).min(h_max);
                ss.rk4_step(&mut x, 1.0, h, &mut k, &mut tmp);
                t += h;
            }
            out.push(ss.output(&x, 1.0)[0]);
        }
        Ok(out)
    }
}

/// |re| + |im|: a cheap magnitude for pivot choice.
fn l1(z: c64) -> f64 {
    z.re.abs() + z.im.abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::FrequencyResponse;

    #[test]
    fn realisation_reproduces_frequency_response() {
        let g = Tf::rational(&[2.0, 3.0, 1.0], &[1.0, 0.4, 2.0, 0.7]).unwrap();
        let h = Tf::rational(&[1.0], &[1.0, 1.0]).unwrap();
        let ss = StateSpace::from_tf_column(&[g.clone(), h.clone()]);
        for w in [0.01, 0.3, 1.4, 20.0] {
            let r = ss.response(w);
            assert!((r[0] - g.response(w)).norm() < 1e-12);
            assert!((r[1] - h.response(w)).norm() < 1e-12);
        }
    }
}
