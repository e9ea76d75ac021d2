//! SISO transfer functions in s with an input delay: G(s) = num(s)/den(s) · e^{−s·delay_s}.

use crate::error::ModelError;
use crate::poly;
use faer::c64;
use serde::{Deserialize, Serialize};

/// Anything with a frequency response G(jω).
pub trait FrequencyResponse {
    /// G(jω) at `omega_rad_s` (rad/s).
    fn response(&self, omega_rad_s: f64) -> c64;
}

/// A proper SISO transfer function with input delay. Coefficients in descending powers of s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tf {
    num: Vec<f64>,
    den: Vec<f64>,
    delay_s: f64,
}

fn check_finite(field: &'static str, v: &[f64]) -> Result<(), ModelError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ModelError::NonFinite {
            field,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

impl Tf {
    /// Builds num/den·e^{−s·delay_s}; rejects non-finite, zero-denominator and improper input.
    /// The denominator is normalised to a monic polynomial.
    pub fn new(num: &[f64], den: &[f64], delay_s: f64) -> Result<Self, ModelError> {
        check_finite("num", num)?;
        check_finite("den", den)?;
        if !delay_s.is_finite() {
            return Err(ModelError::NonFinite {
                field: "delay_s",
                index: 0,
                value: delay_s,
            });
        }
        if delay_s < 0.0 {
            return Err(ModelError::NegativeDelay(delay_s));
        }
        if den.iter().all(|&c| c == 0.0) {
            return Err(ModelError::ZeroDenominator { len: den.len() });
        }
        let num = if num.is_empty() {
            vec![0.0]
        } else {
            poly::trim(num)
        };
        let den = poly::trim(den);
        let (nd, dd) = (num.len() - 1, den.len() - 1);
        if nd > dd && num.iter().any(|&c| c != 0.0) {
            return Err(ModelError::Improper {
                num_degree: nd,
                den_degree: dd,
            });
        }
        let lead = den[0];
        Ok(Self {
            num: poly::scale(&num, 1.0 / lead),
            den: poly::scale(&den, 1.0 / lead),
            delay_s,
        })
    }

    /// A delay-free rational transfer function.
    pub fn rational(num: &[f64], den: &[f64]) -> Result<Self, ModelError> {
        Self::new(num, den, 0.0)
    }

    /// The constant gain k.
    pub fn gain(k: f64) -> Result<Self, ModelError> {
        Self::new(&[k], &[1.0], 0.0)
    }

    /// Numerator coefficients (descending powers, denominator monic).
    pub fn num(&self) -> &[f64] {
        &self.num
    }

    /// Monic denominator coefficients (descending powers).
    pub fn den(&self) -> &[f64] {
        &self.den
    }

    /// Input delay in seconds.
    pub fn delay_s(&self) -> f64 {
        self.delay_s
    }

    /// Number of poles (degree of the denominator).
    pub fn order(&self) -> usize {
        self.den.len() - 1
    }

    /// The rational part num/den evaluated at complex s (no delay).
    pub fn eval_rational(&self, s: c64) -> c64 {
        poly::eval(&self.num, s) / poly::eval(&self.den, s)
    }

    /// G(s) at complex s, delay included.
    pub fn eval(&self, s: c64) -> c64 {
        let g = self.eval_rational(s);
        if self.delay_s == 0.0 {
            g
        } else {
            g * (-s * self.delay_s).exp()
        }
    }

    /// The same system with the delay removed.
    pub fn without_delay(&self) -> Self {
        Self {
            delay_s: 0.0,
            ..self.clone()
        }
    }

    /// −G.
    pub fn neg(&self) -> Self {
        Self {
            num: poly::scale(&self.num, -1.0),
            ..self.clone()
        }
    }

    /// k·G.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            num: poly::scale(&self.num, k),
            ..self.clone()
        }
    }

    /// The series connection G·H (delays add).
    pub fn series(&self, other: &Tf) -> Tf {
        Tf {
            num: poly::mul(&self.num, &other.num),
            den: poly::mul(&self.den, &other.den),
            delay_s: self.delay_s + other.delay_s,
        }
    }

    /// The parallel connection G + H of two delay-free systems.
    pub fn parallel(&self, other: &Tf) -> Result<Tf, ModelError> {
        if self.delay_s != 0.0 || other.delay_s != 0.0 {
            return Err(ModelError::NonFinite {
                field: "delay_s (parallel needs delay-free systems; use pade first)",
                index: 0,
                value: self.delay_s.max(other.delay_s),
            });
        }
        let num = poly::add(
            &poly::mul(&self.num, &other.den),
            &poly::mul(&other.num, &self.den),
        );
        Tf::rational(&num, &poly::mul(&self.den, &other.den))
    }

    /// Negative unit feedback around this loop transfer L: returns (S, T) = (1/(1+L), L/(1+L)).
    /// Needs a delay-free L (apply [`Tf::pade`] first for a delayed loop).
    pub fn sensitivities(&self) -> Result<(Tf, Tf), ModelError> {
        if self.delay_s != 0.0 {
            return Err(ModelError::NonFinite {
                field: "delay_s (closed-loop polynomials need a delay-free loop; use pade)",
                index: 0,
                value: self.delay_s,
            });
        }
        let char_poly = poly::add(&self.den, &self.num);
        Ok((
            Tf::rational(&self.den, &char_poly)?,
            Tf::rational(&self.num, &char_poly)?,
        ))
    }

    /// Poles (roots of den).
    pub fn poles(&self) -> Result<Vec<c64>, ModelError> {
        poly::roots(&self.den)
    }

    /// Finite zeros (roots of num).
    pub fn zeros(&self) -> Result<Vec<c64>, ModelError> {
        if self.num.iter().all(|&c| c == 0.0) {
            Ok(vec![])
        } else {
            poly::roots(&self.num)
        }
    }

    /// G(0) (infinite if there is a pole at the origin).
    pub fn dc_gain(&self) -> f64 {
        self.num[self.num.len() - 1] / self.den[self.den.len() - 1]
    }

    /// True when every pole has Re < 0.
    pub fn is_stable(&self) -> Result<bool, ModelError> {
        Ok(self.poles()?.iter().all(|p| p.re < 0.0))
    }

    /// Replaces the delay by its diagonal Padé approximation of the given order (1..=10).
    pub fn pade(&self, order: usize) -> Result<Tf, ModelError> {
        if order == 0 || order > 10 {
            return Err(ModelError::PadeOrder(order));
        }
        if self.delay_s == 0.0 {
            return Ok(self.clone());
        }
        let (n, d) = pade_coefficients(self.delay_s, order);
        Ok(self.without_delay().series(&Tf::rational(&n, &d)?))
    }
}

/// Diagonal Padé coefficients of e^{−sT}: (num, den) in descending powers.
fn pade_coefficients(delay_s: f64, order: usize) -> (Vec<f64>, Vec<f64>) {
    // c_k = (2n−k)! n! / ((2n)! k! (n−k)!), den = Σ c_k (sT)^k, num = Σ c_k (−sT)^k.
    let fact = |m: usize| (1..=m).map(|x| x as f64).product::<f64>();
    let n = order;
    let mut num = vec![0.0; n + 1];
    let mut den = vec![0.0; n + 1];
    for k in 0..=n {
        let c = fact(2 * n - k) * fact(n) / (fact(2 * n) * fact(k) * fact(n - k));
        let tk = delay_s.powi(k as i32);
        den[n - k] = c * tk;
        num[n - k] = c * tk * if k % 2 == 0 { 1.0 } else { -1.0 };
    }
    (num, den)
}

impl FrequencyResponse for Tf {
    fn response(&self, omega_rad_s: f64) -> c64 {
        self.eval(c64::new(0.0, omega_rad_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_improper_and_nonfinite() {
        assert!(matches!(
            Tf::rational(&[1.0, 0.0, 0.0], &[1.0, 1.0]),
            Err(ModelError::Improper { .. })
        ));
        assert!(matches!(
            Tf::rational(&[f64::NAN], &[1.0, 1.0]),
            Err(ModelError::NonFinite { field: "num", .. })
        ));
        assert!(matches!(
            Tf::rational(&[1.0], &[0.0, 0.0]),
            Err(ModelError::ZeroDenominator { .. })
        ));
        assert!(matches!(
            Tf::new(&[1.0], &[1.0, 1.0], -1.0),
            Err(ModelError::NegativeDelay(_))
        ));
    }

    #[test]
    fn pade_matches_delay_at_low_frequency() {
        let g = Tf::new(&[1.0], &[1.0, 1.0], 2.0).unwrap();
        let p = g.pade(4).unwrap();
        for w in [0.01, 0.1, 0.5] {
            assert!((g.response(w) - p.response(w)).norm() < 1e-6, "w = {w}");
        }
    }

    #[test]
    fn first_order_step_response() {
        let g = Tf::new(&[2.0], &[5.0, 1.0], 1.0).unwrap();
        let t = [0.5, 1.0, 6.0, 21.0];
        let y = g.step_response(&t).unwrap();
        for (ti, yi) in t.iter().zip(&y) {
            let exact = if *ti <= 1.0 {
                0.0
            } else {
                2.0 * (1.0 - (-(ti - 1.0) / 5.0).exp())
            };
            assert!((yi - exact).abs() < 1e-6, "t = {ti}: {yi} vs {exact}");
        }
    }

    #[test]
    fn sensitivities_sum_to_one() {
        let l = Tf::rational(&[1.0, 2.0], &[1.0, 3.0, 0.0]).unwrap();
        let (s, t) = l.sensitivities().unwrap();
        for w in [0.1, 1.0, 10.0] {
            assert!((s.response(w) + t.response(w) - 1.0).norm() < 1e-12);
        }
    }
}
