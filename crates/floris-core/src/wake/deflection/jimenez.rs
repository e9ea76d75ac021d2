//! FLORIS 4.7's `jimenez` deflection (`core/wake_deflection/jimenez.py`; Jiménez et al. 2010).
//!
//! With γ the (effective) yaw, `ct` FLORIS's `ct_i` and `s = 1 + 2·kd·dx/D`:
//! `ξ = cos γ·sin γ·ct/2`, and the wake-centre offset is
//! `ξ·(15 s⁴ + ξ²)/((30 kd/D)·s⁵) − ξ·D·(15 + ξ²)/(30 kd) + ad + bd·dx`
//! (0 at the rotor; it tends to `−ξ·D·(15 + ξ²)/(30 kd)` far downstream).

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::Deflection;

/// Parameters of the `jimenez` deflection model; the defaults are FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct JimenezDeflection {
    /// Wake-expansion rate of the deflection.
    pub kd: f64,
    /// Constant lateral offset (m).
    pub ad: f64,
    /// Lateral offset per metre downstream.
    pub bd: f64,
}

impl Default for JimenezDeflection {
    fn default() -> Self {
        Self {
            kd: 0.05,
            ad: 0.0,
            bd: 0.0,
        }
    }
}

impl JimenezDeflection {
    pub(crate) fn validate(&self) -> Result<()> {
        for (n, v) in [("kd", self.kd), ("ad", self.ad), ("bd", self.bd)] {
            check_param("wake_deflection_parameters.jimenez", n, v)?;
        }
        Ok(())
    }
}

/// Per-source quantities of the `jimenez` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JimenezPrepared {
    /// ξ, the initial deflection angle.
    pub xi: f64,
    /// Rotor diameter (m).
    pub diameter_m: f64,
}

impl Deflection for JimenezDeflection {
    type Prepared = JimenezPrepared;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> JimenezPrepared {
        let (sin, cos) = s.yaw_rad.sin_cos();
        JimenezPrepared {
            xi: cos * sin * s.thrust_coefficient / 2.0,
            diameter_m: s.rotor_diameter_m,
        }
    }

    #[inline]
    fn deflection_m(&self, p: &JimenezPrepared, dx_m: f64) -> f64 {
        let (kd, d, xi) = (self.kd, p.diameter_m, p.xi);
        let s = 2.0 * kd * dx_m / d + 1.0;
        let a = 15.0 * s.powi(4) + xi * xi;
        let b = 30.0 * kd / d * s.powi(5);
        let c = xi * d * (15.0 + xi * xi);
        xi * a / b - c / (30.0 * kd) + self.ad + self.bd * dx_m
    }

    #[inline]
    fn deflection_bound_m(&self, p: &JimenezPrepared, dx_max_m: f64) -> f64 {
        // The yaw term is monotonic in dx (from 0 at the rotor), so its largest magnitude is
        // at dx_max; the offsets add at most |ad| + |bd|·dx_max.
        let yaw_term = self.deflection_m(p, dx_max_m) - self.ad - self.bd * dx_max_m;
        yaw_term.abs() + self.ad.abs() + self.bd.abs() * dx_max_m.max(0.0) + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_at_the_rotor_and_away_from_positive_yaw() {
        let m = JimenezDeflection::default();
        let src = WakeSource {
            rotor_diameter_m: 126.0,
            thrust_coefficient: 0.7,
            axial_induction: 0.2,
            yaw_rad: 20f64.to_radians(),
            turbulence_intensity: 0.06,
            ambient_turbulence_intensity: 0.06,
            hub_height_m: 90.0,
            tilt_rad: 0.0,
            wake_induced_mixing: 0.0,
        };
        let p = m.prepare(&src);
        assert!(m.deflection_m(&p, 0.0).abs() < 1e-12);
        let far = m.deflection_m(&p, 1260.0);
        assert!(far < -10.0, "{far}");
        assert!(m.deflection_bound_m(&p, 1260.0) >= far.abs());
        assert!(m.deflection_m(&p, 630.0).abs() <= m.deflection_bound_m(&p, 1260.0));
    }
}
