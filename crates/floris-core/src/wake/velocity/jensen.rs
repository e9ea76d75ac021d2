//! FLORIS 4.7's `jensen` velocity deficit (`core/wake_velocity/jensen.py`): the top-hat
//! Jensen/Park wake (Jensen 1983).
//!
//! With R = D/2, `we` the linear wake-expansion rate and `a` FLORIS's `axial_induction_i`:
//! downstream of the rotor (`dx > 0.001 m`, FLORIS's `NUM_EPS`) and inside the cone
//! `sqrt(dy² + dz²) < we·dx + R` (dy from the deflected wake centre), the deficit fraction is
//! `2a·(R/(R + we·dx + 0.001))²`; zero elsewhere.

use crate::error::Result;
use crate::wake::{WakeSource, check_param};

use super::VelocityDeficit;

/// FLORIS's `BaseModel.NUM_EPS` (m where it is a distance): the downstream mask `dx > NUM_EPS`
/// and the regularisation of the deficit's denominator.
pub const NUM_EPS: f64 = 0.001;

/// Parameters of the `jensen` velocity model; the default is FLORIS's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct JensenVelocityDeficit {
    /// Linear wake-expansion rate: the wake's radius is `R + we·dx`.
    pub we: f64,
}

impl Default for JensenVelocityDeficit {
    fn default() -> Self {
        Self { we: 0.05 }
    }
}

impl JensenVelocityDeficit {
    pub(crate) fn validate(&self) -> Result<()> {
        check_param("wake_velocity_parameters.jensen", "we", self.we)
    }
}

/// Per-source quantities of the `jensen` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JensenPrepared {
    /// Rotor radius R (m).
    pub radius_m: f64,
    /// `2a`, the deficit fraction at the rotor.
    pub two_a: f64,
}

/// A cross-section of the `jensen` wake: a disc of uniform deficit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JensenSlice {
    /// The wake's radius `we·dx + R` (m).
    pub wake_radius_m: f64,
    /// The deficit fraction inside it.
    pub fraction: f64,
}

impl VelocityDeficit for JensenVelocityDeficit {
    type Prepared = JensenPrepared;
    type Slice = JensenSlice;

    #[inline]
    fn prepare(&self, s: &WakeSource) -> JensenPrepared {
        JensenPrepared {
            radius_m: s.rotor_diameter_m / 2.0,
            two_a: 2.0 * s.axial_induction,
        }
    }

    #[inline]
    fn slice(&self, p: &JensenPrepared, dx_m: f64) -> Option<JensenSlice> {
        // Written so that NaN is rejected too.
        if dx_m.partial_cmp(&NUM_EPS) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let c = p.radius_m / (p.radius_m + self.we * dx_m + NUM_EPS);
        Some(JensenSlice {
            wake_radius_m: self.we * dx_m + p.radius_m,
            fraction: p.two_a * (c * c),
        })
    }

    #[inline]
    fn slice_fraction(&self, s: &JensenSlice, dy_m: f64, dz_m: f64) -> f64 {
        if (dy_m * dy_m + dz_m * dz_m).sqrt() < s.wake_radius_m {
            s.fraction
        } else {
            0.0
        }
    }

    #[inline]
    fn negligible_at(&self, p: &JensenPrepared, dx_m: f64, nearest_dy_m: f64, _: f64) -> bool {
        // Outside the cone laterally at every height: zero exactly.
        dx_m.partial_cmp(&NUM_EPS) != Some(std::cmp::Ordering::Greater)
            || nearest_dy_m >= self.we * dx_m + p.radius_m
    }

    #[inline]
    fn slice_negligible(&self, s: &JensenSlice, nearest_dy_m: f64, _: f64) -> bool {
        nearest_dy_m >= s.wake_radius_m
    }

    /// The top hat's radius `D/2 + we·dx` itself (nothing outside it), whatever the state.
    #[inline]
    fn lateral_reach(&self, p: &JensenPrepared, _: f64) -> super::LateralReach {
        super::LateralReach {
            at_rotor_m: p.radius_m,
            per_m: self.we,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_hat_inside_the_cone_zero_outside() {
        let m = JensenVelocityDeficit::default();
        let src = WakeSource {
            rotor_diameter_m: 126.0,
            thrust_coefficient: 0.75,
            axial_induction: 0.25,
            yaw_rad: 0.0,
            turbulence_intensity: 0.06,
            ambient_turbulence_intensity: 0.06,
            hub_height_m: 90.0,
            tilt_rad: 0.0,
            wake_induced_mixing: 0.0,
        };
        let p = m.prepare(&src);
        let s = m.slice(&p, 630.0).unwrap();
        let expected = 0.5 * (63.0f64 / (63.0 + 31.5 + 0.001)).powi(2);
        assert!((m.slice_fraction(&s, 0.0, 0.0) - expected).abs() < 1e-15);
        assert!((m.slice_fraction(&s, 94.0, 0.0) - expected).abs() < 1e-15);
        assert_eq!(m.slice_fraction(&s, 60.0, 80.0), 0.0);
        assert!(m.slice(&p, 0.001).is_none());
        assert!(m.negligible_at(&p, 630.0, 94.5, 0.0) && !m.negligible_at(&p, 630.0, 94.4, 0.0));
    }
}
