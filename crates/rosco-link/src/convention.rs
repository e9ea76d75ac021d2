//! ROSCO's angles and farm-controller's (docs/conventions.md, "ROSCO's ZeroMQ interface").
//!
//! ROSCO (2.10, `Controllers.f90::YawRateControl` with `Y_ControlMode = 1`) takes the wind
//! direction as `WindDir = NacHeading + NacVane` (deg) and steers the nacelle toward
//! `NacHeadingTarget = WindDir + ZMQ_YawOffset` (low-passed at `F_YawErr`, with a deadband
//! `Y_ErrThresh` and rate `Y_Rate`). farm-controller's yaw is FLORIS's
//! `yaw = wind direction − nacelle direction`, meteorological (clockwise from north).

use farm_controller::angle::wrap_360;

/// How the client's `NacHeading` and `NacVane` angles are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeadingConvention {
    /// ROSCO's registry: heading "w.r.t. north", compass sense (clockwise). Then the wind
    /// direction is meteorological as it is, and `ZMQ_YawOffset = −yaw`.
    #[default]
    Compass,
    /// Mathematical sense: angles counter-clockwise from the ground frame's +x (east) axis,
    /// about z up, as the nacelle yaw of a right-handed z-up simulator frame is. Then
    /// `wind direction (met) = 270° − (NacHeading + NacVane)` and `ZMQ_YawOffset = +yaw`.
    CounterClockwiseFromX,
}

impl HeadingConvention {
    /// The meteorological wind direction (deg, [0, 360)) a turbine measures.
    pub fn wind_direction_deg(self, nac_heading_deg: f64, nac_vane_deg: f64) -> f64 {
        match self {
            Self::Compass => wrap_360(nac_heading_deg + nac_vane_deg),
            Self::CounterClockwiseFromX => wrap_360(270.0 - (nac_heading_deg + nac_vane_deg)),
        }
    }

    /// The meteorological direction the rotor faces (deg, [0, 360)).
    pub fn nacelle_direction_deg(self, nac_heading_deg: f64) -> f64 {
        self.direction_deg(nac_heading_deg)
    }

    /// A direction in this convention (a heading, or a wind direction `NacHeading + NacVane`)
    /// as a meteorological one (deg, [0, 360); NaN stays NaN).
    pub fn direction_deg(self, angle_deg: f64) -> f64 {
        match self {
            Self::Compass => wrap_360(angle_deg),
            Self::CounterClockwiseFromX => wrap_360(270.0 - angle_deg),
        }
    }

    /// `ZMQ_YawOffset` (deg) that makes ROSCO hold the FLORIS yaw `yaw_deg`.
    pub fn yaw_offset_deg(self, yaw_deg: f64) -> f64 {
        match self {
            Self::Compass => -yaw_deg,
            Self::CounterClockwiseFromX => yaw_deg,
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Compass => "compass",
            Self::CounterClockwiseFromX => "ccw-from-x",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever the convention, ROSCO's target heading (WindDir + offset), read back in the
    /// convention, faces the meteorological direction wind − yaw.
    #[test]
    fn offset_reaches_the_floris_yaw() {
        for c in [
            HeadingConvention::Compass,
            HeadingConvention::CounterClockwiseFromX,
        ] {
            for (heading, vane, yaw) in [(-90.0, 3.0, 25.0), (10.0, -4.0, -12.5), (181.0, 0.0, 0.0)]
            {
                let wind = c.wind_direction_deg(heading, vane);
                let target = heading + vane + c.yaw_offset_deg(yaw);
                let nacelle = c.nacelle_direction_deg(target);
                let got = farm_controller::angle::wrap_180(wind - nacelle);
                assert!((got - yaw).abs() < 1e-9, "{c:?}: yaw {got} vs {yaw}");
            }
        }
        // ROSCO's -90 deg compass heading with the wind on the nose is wind from 270 deg.
        assert_eq!(
            HeadingConvention::Compass.wind_direction_deg(-90.0, 0.0),
            270.0
        );
        assert_eq!(
            HeadingConvention::CounterClockwiseFromX.wind_direction_deg(0.0, 0.0),
            270.0
        );
    }
}
