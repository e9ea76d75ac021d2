//! Turbine operation models, one module per FLORIS 4.7 `operation_model` string
//! (`core/turbine/operation_models.py`): what a turbine's power, thrust coefficient and axial
//! induction are at a rotor-average speed and its set-points.
//!
//! - `simple`: the tables at the rotor-average speed, no yaw or tilt ([`simple`]);
//! - `cosine-loss`: FLORIS's default, cosine losses in yaw and (floating) tilt ([`cosine_loss`]);
//! - `simple-derating`: `simple` capped at a power set-point ([`simple_derating`]);
//! - `mixed`: `cosine-loss` where yawed, `simple-derating` where derated, else `simple`
//!   ([`mixed`]);
//! - `awc`: `simple` with the helix active-wake-control losses ([`awc`]);
//! - `peak-shaving`: `simple` with the thrust capped above a TI threshold ([`peak_shaving`]).
//!
//! `controller-dependent` (Cp/Ct surfaces solved for pitch and tip-speed ratio) and
//! `unified-momentum` (an iterative momentum-theory solve) are refused by name.

pub mod awc;
pub mod cosine_loss;
pub mod mixed;
pub mod peak_shaving;
pub mod simple;
pub mod simple_derating;

use super::{OperatingPoint, Turbine};
use crate::error::{FlorisError, Result};

/// FLORIS's `POWER_SETPOINT_DEFAULT`: a set-point this large means "not derated".
pub const POWER_SETPOINT_DEFAULT_W: f64 = 1e12;
/// FLORIS's `POWER_SETPOINT_DISABLED`: a set-point at or below this switches the turbine off
/// (the `mixed` model then also ignores its yaw).
pub const POWER_SETPOINT_DISABLED_W: f64 = 0.001;

/// The operation model of a turbine type, keyed by FLORIS's `operation_model` string.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OperationModel {
    /// `simple`.
    Simple,
    /// `cosine-loss` (FLORIS's default).
    CosineLoss,
    /// `simple-derating`.
    SimpleDerating,
    /// `mixed`.
    Mixed,
    /// `awc`, with the turbine's helix parameters.
    Awc(awc::HelixParameters),
    /// `peak-shaving`, with its fraction and TI threshold.
    PeakShaving(peak_shaving::PeakShavingParameters),
}

impl OperationModel {
    /// FLORIS's string for the model.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Simple => "simple",
            Self::CosineLoss => "cosine-loss",
            Self::SimpleDerating => "simple-derating",
            Self::Mixed => "mixed",
            Self::Awc(_) => "awc",
            Self::PeakShaving(_) => "peak-shaving",
        }
    }

    /// Whether the operating point depends on the turbine's turbulence intensity (then the
    /// solver's point, taken at the ambient TI as FLORIS does, differs from the reported one,
    /// taken at the turbine's final rotor-mean TI).
    pub fn depends_on_ti(&self) -> bool {
        matches!(self, Self::PeakShaving(_))
    }

    /// The model named `name` (FLORIS's `operation_model` string), reading its parameters from
    /// the turbine file's `power_thrust_table` entries via `param` (`None` when absent).
    pub(crate) fn from_name(
        name: &str,
        param: &dyn Fn(&'static str) -> Option<f64>,
    ) -> Result<Self> {
        let need = |key: &'static str| -> Result<f64> {
            let v = param(key).ok_or_else(|| FlorisError::Parse {
                what: "turbine YAML".into(),
                message: format!(
                    "operation_model `{name}` needs `power_thrust_table.{key}`, which is missing"
                ),
            })?;
            crate::error::finite(&format!("power_thrust_table.{key}"), v)
        };
        Ok(match name {
            "simple" => Self::Simple,
            "cosine-loss" => Self::CosineLoss,
            "simple-derating" => Self::SimpleDerating,
            "mixed" => Self::Mixed,
            "awc" => Self::Awc(awc::HelixParameters {
                a: need("helix_a")?,
                power_b: need("helix_power_b")?,
                power_c: need("helix_power_c")?,
                thrust_b: need("helix_thrust_b")?,
                thrust_c: need("helix_thrust_c")?,
            }),
            "peak-shaving" => Self::PeakShaving(peak_shaving::PeakShavingParameters {
                fraction: need("peak_shaving_fraction")?,
                ti_threshold: need("peak_shaving_TI_threshold")?,
            }),
            "controller-dependent" => {
                return Err(FlorisError::Unsupported {
                    option: "operation_model".into(),
                    value: name.into(),
                    hint: "not implemented: it solves FLORIS's Cp/Ct surfaces (cp_ct_data_file, \
                           .npz) for blade pitch and tip-speed ratio per inflow, a controller \
                           model of its own; use cosine-loss, simple, simple-derating, mixed, awc \
                           or peak-shaving",
                });
            }
            "unified-momentum" => {
                return Err(FlorisError::Unsupported {
                    option: "operation_model".into(),
                    value: name.into(),
                    hint: "not implemented: the unified momentum model (Liew et al. 2024) solves \
                           a nonlinear fixed point for induction, outlet pressure and wake \
                           velocity per turbine; use cosine-loss, simple, simple-derating, mixed, \
                           awc or peak-shaving",
                });
            }
            other => {
                return Err(FlorisError::Unsupported {
                    option: "operation_model".into(),
                    value: other.into(),
                    hint: "FLORIS 4.7's operation models: simple, cosine-loss, simple-derating, \
                           mixed, awc, peak-shaving (controller-dependent and unified-momentum \
                           are not implemented)",
                });
            }
        })
    }
}

/// Active-wake-control mode of a turbine (FLORIS's `awc_modes` entries).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AwcMode {
    /// No active wake control (FLORIS's `"baseline"`).
    #[default]
    Baseline,
    /// The helix strategy (FLORIS's `"helix"`).
    Helix,
}

/// The set-points one turbine runs at, beside its inflow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controls {
    /// Yaw misalignment (rad, FLORIS sign).
    pub yaw_rad: f64,
    /// Power set-point (W); [`POWER_SETPOINT_DEFAULT_W`] means none.
    pub power_setpoint_w: f64,
    /// Active-wake-control mode.
    pub awc_mode: AwcMode,
    /// Active-wake-control amplitude (deg).
    pub awc_amplitude_deg: f64,
}

impl Controls {
    /// Yaw only: no derating, no active wake control.
    pub fn yaw(yaw_rad: f64) -> Self {
        Self {
            yaw_rad,
            power_setpoint_w: POWER_SETPOINT_DEFAULT_W,
            awc_mode: AwcMode::Baseline,
            awc_amplitude_deg: 0.0,
        }
    }
}

/// numpy's `minimum`: NaN if either is NaN (Rust's `f64::min` would drop the NaN).
#[inline]
pub(crate) fn np_minimum(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// FLORIS's axial induction of an aligned rotor, `(1 − sqrt(1 − Ct))/2`.
#[inline]
pub(crate) fn aligned_axial_induction(thrust_coefficient: f64) -> f64 {
    (1.0 - (1.0 - thrust_coefficient).sqrt()) / 2.0
}

impl Turbine {
    /// The operating point at a rotor-average speed, set-points, air density and the
    /// turbine's (rotor-mean) turbulence intensity, by the turbine's operation model.
    #[inline]
    pub fn operate(
        &self,
        rotor_average_velocity_mps: f64,
        controls: &Controls,
        air_density_kg_m3: f64,
        turbulence_intensity: f64,
    ) -> OperatingPoint {
        let v = rotor_average_velocity_mps;
        match &self.operation_model {
            OperationModel::CosineLoss => {
                cosine_loss::operate(self, v, controls.yaw_rad, air_density_kg_m3)
            }
            OperationModel::Simple => simple::operate(self, v, air_density_kg_m3),
            OperationModel::SimpleDerating => {
                simple_derating::operate(self, v, controls.power_setpoint_w, air_density_kg_m3)
            }
            OperationModel::Mixed => mixed::operate(self, v, controls, air_density_kg_m3),
            OperationModel::Awc(p) => awc::operate(self, p, v, controls, air_density_kg_m3),
            OperationModel::PeakShaving(p) => {
                peak_shaving::operate(self, p, v, air_density_kg_m3, turbulence_intensity)
            }
        }
    }
}
