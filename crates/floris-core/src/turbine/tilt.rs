//! Floating tilt (`floating_tilt_table` with `correct_cp_ct_for_tilt: true`): the platform's
//! mean tilt as a function of wind speed, which the `cosine-loss` model applies to thrust and
//! power relative to the tilt the tables were made at (`ref_tilt`).

use crate::error::{FlorisError, Result, finite};

/// The tilt table of a floating turbine whose Cp/Ct are corrected for tilt.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltCorrection {
    /// Table wind speeds (m/s), strictly increasing.
    pub wind_speed_mps: Vec<f64>,
    /// Platform tilt at each speed (deg).
    pub tilt_deg: Vec<f64>,
    /// `ref_tilt`: the tilt the power and thrust tables were made at (deg).
    pub ref_tilt_deg: f64,
    /// `cos(ref_tilt)`, once.
    pub cos_ref_tilt: f64,
    /// `cosine_loss_exponent_tilt`.
    pub cosine_loss_exponent_tilt: f64,
}

impl TiltCorrection {
    /// Checks the table (naming `floating_tilt_table.*`) and builds the correction.
    pub fn new(
        wind_speed_mps: Vec<f64>,
        tilt_deg: Vec<f64>,
        ref_tilt_deg: f64,
        cosine_loss_exponent_tilt: f64,
    ) -> Result<Self> {
        finite("power_thrust_table.ref_tilt", ref_tilt_deg)?;
        finite(
            "power_thrust_table.cosine_loss_exponent_tilt",
            cosine_loss_exponent_tilt,
        )?;
        if wind_speed_mps.len() < 2 {
            return Err(FlorisError::WrongLength {
                field: "floating_tilt_table.wind_speed".into(),
                expected: 2,
                got: wind_speed_mps.len(),
            });
        }
        if tilt_deg.len() != wind_speed_mps.len() {
            return Err(FlorisError::WrongLength {
                field: "floating_tilt_table.tilt".into(),
                expected: wind_speed_mps.len(),
                got: tilt_deg.len(),
            });
        }
        for (i, &t) in tilt_deg.iter().enumerate() {
            finite(&format!("floating_tilt_table.tilt[{i}]"), t)?;
        }
        for (i, &v) in wind_speed_mps.iter().enumerate() {
            finite(&format!("floating_tilt_table.wind_speed[{i}]"), v)?;
            if i > 0 && v <= wind_speed_mps[i - 1] {
                return Err(FlorisError::InvalidValue {
                    field: format!("floating_tilt_table.wind_speed[{i}]"),
                    value: v,
                    reason: "wind speeds must be strictly increasing",
                });
            }
        }
        Ok(Self {
            wind_speed_mps,
            tilt_deg,
            ref_tilt_deg,
            cos_ref_tilt: ref_tilt_deg.to_radians().cos(),
            cosine_loss_exponent_tilt,
        })
    }

    /// The tilt (deg) at `speed_mps`: FLORIS's `interp1d(fill_value=(0.0, tilt[-1]))` — 0
    /// below the table, the last tilt above it (NaN stays NaN).
    #[inline]
    pub fn tilt_deg(&self, speed_mps: f64) -> f64 {
        let xs = &self.wind_speed_mps;
        if speed_mps < xs[0] {
            0.0
        } else if speed_mps > xs[xs.len() - 1] {
            self.tilt_deg[xs.len() - 1]
        } else {
            super::interp1d(xs, &self.tilt_deg, speed_mps, f64::NAN)
        }
    }
}
