//! FLORIS 4.7's `empirical_gauss` deflection (`core/wake_deflection/empirical_gauss.py`,
//! `EmpiricalGaussVelocityDeflection`): lateral deflection from yaw and vertical deflection
//! from tilt, both of the same logarithmic shape,
//!
//! `δy = A_y·ln((x − r)/(x + r) + 2)`, `δz = A_z·ln(…)`, x = dx/D (0 unless `dx > 0.1 m`),
//! `A_y = g_y·D·ct·(−γ)/(1 + g_m·m)`, `A_z = g_z·D·ct·τ/(1 + g_m·m)`,
//!
//! with γ the yaw (FLORIS's sign flip, so a positive yaw deflects toward −y'), τ the tilt,
//! `ct` FLORIS's `ct_i`, m the source's wake-induced mixing, r `deflection_rate`, g_y
//! `horizontal_deflection_gain_d`, g_z `vertical_deflection_gain_d` (−1 means g_y) and g_m
//! `mixing_gain_deflection`. The deflection grows from 0 at the rotor to `A·ln 3` far
//! downstream. `yaw_added_mixing_gain` sets the yaw-added mixing the solver books
//! ([`EmpiricalGaussDeflection::yaw_added_mixing`]) when `wake.enable_yaw_added_recovery` is on.

use serde::Deserialize;

use crate::error::{FlorisError, Result};
use crate::wake::{WakeSource, check_param};

use super::Deflection;

const BLOCK: &str = "wake_deflection_parameters.empirical_gauss";

/// Parameters of the `empirical_gauss` deflection model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmpiricalGaussDeflection {
    /// Far-downstream lateral deflection gain, in rotor diameters.
    #[serde(rename = "horizontal_deflection_gain_D")]
    pub horizontal_deflection_gain_d: f64,
    /// Far-downstream vertical deflection gain, in rotor diameters; −1: the horizontal gain.
    #[serde(rename = "vertical_deflection_gain_D")]
    pub vertical_deflection_gain_d: f64,
    /// How fast the deflected centre approaches its far value (rotor diameters).
    pub deflection_rate: f64,
    /// Reduction of the deflection by wake-induced mixing.
    pub mixing_gain_deflection: f64,
    /// Gain of the yaw-added mixing.
    pub yaw_added_mixing_gain: f64,
}

impl Default for EmpiricalGaussDeflection {
    fn default() -> Self {
        Self {
            horizontal_deflection_gain_d: 3.0,
            vertical_deflection_gain_d: -1.0,
            deflection_rate: 22.0,
            mixing_gain_deflection: 0.0,
            yaw_added_mixing_gain: 0.0,
        }
    }
}

/// Per-source quantities of the `empirical_gauss` deflection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmpiricalGaussDeflectionPrepared {
    diameter_m: f64,
    a_y_m: f64,
    a_z_m: f64,
    rate: f64,
}

impl EmpiricalGaussDeflection {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [
            (
                "horizontal_deflection_gain_D",
                self.horizontal_deflection_gain_d,
            ),
            (
                "vertical_deflection_gain_D",
                self.vertical_deflection_gain_d,
            ),
            ("mixing_gain_deflection", self.mixing_gain_deflection),
            ("yaw_added_mixing_gain", self.yaw_added_mixing_gain),
        ] {
            check_param(BLOCK, n, v)?;
        }
        // r = 0 makes FLORIS's log term 0/0 at the rotor; a negative rate a log of a negative.
        if !(self.deflection_rate.is_finite() && self.deflection_rate > 0.0) {
            return Err(FlorisError::InvalidValue {
                field: format!("{BLOCK}.deflection_rate"),
                value: self.deflection_rate,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }

    /// The yaw-added mixing (FLORIS's `yaw_added_wake_mixing`) of a source with axial
    /// induction `axial_induction` and yaw `yaw_rad`, at `distance_d` rotor diameters:
    /// `a·gain·(1 − cos γ)/distance²`.
    #[inline]
    pub fn yaw_added_mixing(&self, axial_induction: f64, yaw_rad: f64, distance_d: f64) -> f64 {
        axial_induction * self.yaw_added_mixing_gain * (1.0 - yaw_rad.cos())
            / (distance_d * distance_d)
    }

    /// The lateral and vertical deflections at `dx_m` together ([`Deflection::deflection_m`],
    /// [`Deflection::vertical_deflection_m`]): one logarithm for both.
    #[inline]
    pub fn deflections_m(&self, p: &EmpiricalGaussDeflectionPrepared, dx_m: f64) -> (f64, f64) {
        let log = Self::log_term(p, dx_m);
        (p.a_y_m * log, p.a_z_m * log)
    }

    #[inline]
    fn log_term(p: &EmpiricalGaussDeflectionPrepared, dx_m: f64) -> f64 {
        // FLORIS's mask sets x to 0 where `dx ≤ 0.1 m`, where the log is ln(1) = 0.
        let x = if dx_m > 0.1 { dx_m / p.diameter_m } else { 0.0 };
        ((x - p.rate) / (x + p.rate) + 2.0).ln()
    }
}

impl Deflection for EmpiricalGaussDeflection {
    type Prepared = EmpiricalGaussDeflectionPrepared;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> EmpiricalGaussDeflectionPrepared {
        let d = s.rotor_diameter_m;
        let gain_y = self.horizontal_deflection_gain_d * d;
        // FLORIS's sentinel: exactly −1 means "the horizontal gain".
        #[allow(clippy::float_cmp, reason = "FLORIS's sentinel value is exactly -1")]
        let same_as_horizontal = self.vertical_deflection_gain_d == -1.0;
        let gain_z = if same_as_horizontal {
            gain_y
        } else {
            self.vertical_deflection_gain_d * d
        };
        let damping = 1.0 + self.mixing_gain_deflection * s.wake_induced_mixing;
        let ct = s.thrust_coefficient;
        EmpiricalGaussDeflectionPrepared {
            diameter_m: d,
            a_y_m: gain_y * ct * -s.yaw_rad / damping,
            a_z_m: gain_z * ct * s.tilt_rad / damping,
            rate: self.deflection_rate,
        }
    }

    #[inline]
    fn deflection_m(&self, p: &EmpiricalGaussDeflectionPrepared, dx_m: f64) -> f64 {
        p.a_y_m * Self::log_term(p, dx_m)
    }

    #[inline]
    fn vertical_deflection_m(&self, p: &EmpiricalGaussDeflectionPrepared, dx_m: f64) -> f64 {
        p.a_z_m * Self::log_term(p, dx_m)
    }

    fn deflection_bound_m(&self, p: &EmpiricalGaussDeflectionPrepared, dx_max_m: f64) -> f64 {
        // ln((3x + r)/(x + r)) increases with x ≥ 0 (from 0 toward ln 3).
        (p.a_y_m * Self::log_term(p, dx_max_m.max(0.0))).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(yaw_deg: f64, tilt_deg: f64) -> WakeSource {
        WakeSource::test_126m(yaw_deg, tilt_deg, 0.0)
    }

    /// Zero at the rotor, odd in yaw, growing toward `A·ln 3` downstream; tilt deflects
    /// vertically with the horizontal gain when `vertical_deflection_gain_d` is −1.
    #[test]
    fn deflection_shape() {
        let m = EmpiricalGaussDeflection::default();
        let (pos, neg) = (
            m.prepare(&source(20.0, 0.0)),
            m.prepare(&source(-20.0, 0.0)),
        );
        assert_eq!(m.deflection_m(&pos, 0.05), 0.0);
        assert_eq!(m.vertical_deflection_m(&pos, 500.0), 0.0);
        let mut last = 0.0;
        for k in 1..60 {
            let dx = 50.0 * k as f64;
            let d = m.deflection_m(&pos, dx);
            assert!(d < last, "positive yaw deflects toward -y, monotonically");
            assert_eq!(d, -m.deflection_m(&neg, dx));
            last = d;
        }
        let far = 3.0 * 126.0 * 0.76 * 20f64.to_radians() * 3f64.ln();
        assert!((m.deflection_m(&pos, 1e12) + far).abs() < 1e-6 * far);
        let tilted = m.prepare(&source(0.0, 20.0));
        assert_eq!(
            m.vertical_deflection_m(&tilted, 700.0),
            -m.deflection_m(&pos, 700.0)
        );
        assert!(m.deflection_bound_m(&pos, 3000.0) >= m.deflection_m(&pos, 2999.0).abs());
    }

    #[test]
    fn bad_rate_names_the_key() {
        let m = EmpiricalGaussDeflection {
            deflection_rate: 0.0,
            ..Default::default()
        };
        let e = m.validate().unwrap_err();
        assert!(e.to_string().contains("deflection_rate"), "{e}");
    }
}
