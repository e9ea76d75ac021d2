//! Flow conditions: the free stream one farm evaluation sees, heterogeneous inflow maps
//! ([`heterogeneous`]) and heterogeneous wind direction ([`direction`]).

pub mod direction;
pub mod heterogeneous;
pub use direction::HeterogeneousDirection;
pub use heterogeneous::{HeterogeneousInflow, InterpMethod};

use crate::error::{FlorisError, Result, finite, non_negative, positive};

/// One inflow condition. Angles in degrees (converted once, in the evaluator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowConditions {
    /// Hub-reference wind speed (speed at `reference_wind_height_m`).
    pub wind_speed_mps: f64,
    /// Meteorological direction the wind comes from (270 = from the west = flow along +x).
    pub wind_direction_deg: f64,
    /// Ambient turbulence intensity, a fraction (0.06, not 6).
    pub turbulence_intensity: f64,
    /// Air density.
    pub air_density_kg_m3: f64,
    /// Power-law shear exponent: `u(z) = U·(z/z_ref)^shear`.
    pub wind_shear: f64,
    /// Wind veer (deg); only 0 is supported (see [`Self::validate`]).
    pub wind_veer_deg: f64,
    /// Height z_ref of `wind_speed_mps`. `None` means the farm's mean hub height (FLORIS's −1).
    pub reference_wind_height_m: Option<f64>,
}

impl Default for FlowConditions {
    /// FLORIS's defaults: 8 m/s from 270°, TI 6 %, ρ 1.225, shear 0.12, veer 0, z_ref = hub.
    fn default() -> Self {
        Self {
            wind_speed_mps: 8.0,
            wind_direction_deg: 270.0,
            turbulence_intensity: 0.06,
            air_density_kg_m3: 1.225,
            wind_shear: 0.12,
            wind_veer_deg: 0.0,
            reference_wind_height_m: None,
        }
    }
}

impl FlowConditions {
    /// Checks every field, naming the first bad one; wind veer ≠ 0 is refused (see
    /// [`Self::validate_for`]).
    pub fn validate(&self) -> Result<()> {
        self.validate_for(false)
    }

    /// [`Self::validate`] for a model that does or does not take wind veer
    /// (`veer_supported`: the empirical Gauss models, `FarmModel::takes_wind_veer`).
    pub fn validate_for(&self, veer_supported: bool) -> Result<()> {
        non_negative("wind_speed", self.wind_speed_mps)?;
        finite("wind_direction", self.wind_direction_deg)?;
        positive("turbulence_intensity", self.turbulence_intensity)?;
        positive("air_density", self.air_density_kg_m3)?;
        finite("wind_shear", self.wind_shear)?;
        finite("wind_veer", self.wind_veer_deg)?;
        if self.wind_veer_deg != 0.0 && !veer_supported {
            return Err(FlorisError::Unsupported {
                option: "flow_field.wind_veer".into(),
                value: self.wind_veer_deg.to_string(),
                hint: "wind_veer = 0 only, except under empirical_gauss: FLORIS's gauss velocity \
                       deficit turns its elliptic Gaussian by the veer (only the deflection's \
                       cos(veer) is in place)",
            });
        }
        if let Some(h) = self.reference_wind_height_m {
            positive("reference_wind_height", h)?;
        }
        Ok(())
    }

    /// The free-stream speed at height `z_m` (power law), FLORIS's `u_initial`.
    #[inline]
    pub fn speed_at_height_mps(&self, z_m: f64, reference_wind_height_m: f64) -> f64 {
        self.wind_speed_mps * (z_m / reference_wind_height_m).powf(self.wind_shear)
    }

    /// The free stream's shear du/dz (1/s) at height `z_m`, FLORIS's `dudz_initial`:
    /// `U·α·(1/z_ref)^α·z^(α−1)`.
    #[inline]
    pub fn shear_at_height_per_s(&self, z_m: f64, reference_wind_height_m: f64) -> f64 {
        self.wind_speed_mps
            * (self.wind_shear
                * (1.0 / reference_wind_height_m).powf(self.wind_shear)
                * z_m.powf(self.wind_shear - 1.0))
    }
}
