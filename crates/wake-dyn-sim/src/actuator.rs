//! Yaw actuator: turns the nacelle towards its command at a limited rate, within bounds.
//!
//! The drive turns toward a nacelle heading (meteorological direction). A controller commands
//! the heading itself (`Simulation::step_to_headings`: its yaw bounds are its own, against its
//! reference direction); an open-loop run holds a FLORIS-sign yaw against the current *mean*
//! wind direction (`Simulation::step`: heading = mean direction − yaw, the yaw saturated to
//! [`YawActuatorConfig`]'s bounds). Either way the command is converted to a heading once. The
//! misalignment that enters the wake model is then taken against the local flow at the rotor.

use crate::error::{SimError, finite, positive};

/// Rate limit and bounds of every turbine's yaw drive.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct YawActuatorConfig {
    /// Largest yaw rate (deg/s).
    pub rate_limit_deg_s: f64,
    /// Smallest yaw held against the mean direction (`Simulation::step`, `initial_yaw_deg`);
    /// smaller yaws saturate here (deg). Nacelle headings are not bounded.
    pub min_yaw_deg: f64,
    /// Largest yaw held against the mean direction; larger yaws saturate here (deg).
    pub max_yaw_deg: f64,
}

impl Default for YawActuatorConfig {
    fn default() -> Self {
        Self {
            rate_limit_deg_s: 0.3,
            min_yaw_deg: -40.0,
            max_yaw_deg: 40.0,
        }
    }
}

impl YawActuatorConfig {
    pub(crate) fn validate(&self) -> Result<(), SimError> {
        positive("actuator.rate_limit_deg_s", self.rate_limit_deg_s)?;
        finite("actuator.min_yaw_deg", self.min_yaw_deg)?;
        finite("actuator.max_yaw_deg", self.max_yaw_deg)?;
        if self.max_yaw_deg < self.min_yaw_deg {
            return Err(SimError::OutOfRange {
                field: "actuator.max_yaw_deg".into(),
                value: self.max_yaw_deg,
                expected: ">= actuator.min_yaw_deg",
            });
        }
        Ok(())
    }

    /// The command saturated to the bounds (deg).
    pub fn saturate_deg(&self, yaw_deg: f64) -> f64 {
        yaw_deg.clamp(self.min_yaw_deg, self.max_yaw_deg)
    }
}

/// One nacelle's yaw drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawActuator {
    /// Meteorological direction the rotor faces (rad).
    nacelle_rad: f64,
    /// A stuck drive (a fault): the nacelle does not move.
    stuck: bool,
}

impl YawActuator {
    /// A drive facing `nacelle_direction_deg`.
    pub fn new(nacelle_direction_deg: f64) -> Self {
        Self {
            nacelle_rad: nacelle_direction_deg.to_radians(),
            stuck: false,
        }
    }

    /// The meteorological direction the rotor faces (rad).
    pub fn nacelle_rad(&self) -> f64 {
        self.nacelle_rad
    }

    /// Sticks (or frees) the drive.
    pub fn set_stuck(&mut self, stuck: bool) {
        self.stuck = stuck;
    }

    /// Whether the drive is stuck.
    pub fn is_stuck(&self) -> bool {
        self.stuck
    }

    /// Turns towards `target_rad` along the shorter way, at most `max_step_rad` (not at all
    /// while stuck).
    pub fn advance(&mut self, target_rad: f64, max_step_rad: f64) {
        if self.stuck {
            return;
        }
        let error = wrap_pi(target_rad - self.nacelle_rad);
        self.nacelle_rad += error.clamp(-max_step_rad, max_step_rad);
    }
}

/// An angle difference wrapped to [−π, π): the workspace's one convention for angle
/// differences (docs/conventions.md; farm-controller's `wrap_180` in degrees).
pub fn wrap_pi(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = (angle_rad + PI).rem_euclid(TAU);
    // rem_euclid can round up to TAU for a tiny negative remainder.
    (if a >= TAU { 0.0 } else { a }) - PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rate_limit_turns_point_three_degrees_per_second() {
        let mut a = YawActuator::new(270.0);
        let step = 0.3f64.to_radians();
        a.advance(240f64.to_radians(), step);
        assert!((a.nacelle_rad().to_degrees() - 269.7).abs() < 1e-9);
        for _ in 0..200 {
            a.advance(240f64.to_radians(), step);
        }
        assert!((a.nacelle_rad().to_degrees() - 240.0).abs() < 1e-9);
    }

    #[test]
    fn a_stuck_drive_does_not_move_until_freed() {
        let mut a = YawActuator::new(270.0);
        a.set_stuck(true);
        a.advance(240f64.to_radians(), 1f64.to_radians());
        assert_eq!(a.nacelle_rad(), 270f64.to_radians());
        a.set_stuck(false);
        a.advance(240f64.to_radians(), 1f64.to_radians());
        assert!((a.nacelle_rad().to_degrees() - 269.0).abs() < 1e-9);
    }

    #[test]
    fn turns_the_short_way_through_north() {
        let mut a = YawActuator::new(355.0);
        a.advance(5f64.to_radians(), 1f64.to_radians());
        assert!((wrap_pi(a.nacelle_rad() - 356f64.to_radians())).abs() < 1e-12);
    }

    #[test]
    fn bounds_saturate_and_bad_bounds_are_errors() {
        let c = YawActuatorConfig::default();
        assert_eq!(c.saturate_deg(55.0), 40.0);
        assert_eq!(c.saturate_deg(-55.0), -40.0);
        let bad = YawActuatorConfig {
            rate_limit_deg_s: 0.0,
            ..c
        };
        assert!(matches!(bad.validate(), Err(SimError::OutOfRange { .. })));
    }

    #[test]
    fn wrap_pi_maps_into_the_half_open_range() {
        use std::f64::consts::PI;
        assert_eq!(wrap_pi(PI), -PI);
        assert_eq!(wrap_pi(-PI), -PI);
        assert_eq!(wrap_pi(0.0), 0.0);
        assert!((wrap_pi(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
        assert!(wrap_pi(-1e-18) < PI);
    }

    proptest! {
        #[test]
        fn never_exceeds_the_rate(start in 0.0..360.0f64, target in 0.0..360.0f64, step in 0.01..5.0f64) {
            let mut a = YawActuator::new(start);
            let before = a.nacelle_rad();
            a.advance(target.to_radians(), step.to_radians());
            prop_assert!(wrap_pi(a.nacelle_rad() - before).abs() <= step.to_radians() + 1e-12);
            let remaining = wrap_pi(target.to_radians() - a.nacelle_rad()).abs();
            let initial = wrap_pi(target.to_radians() - before).abs();
            prop_assert!(remaining <= initial + 1e-12);
        }
    }
}
