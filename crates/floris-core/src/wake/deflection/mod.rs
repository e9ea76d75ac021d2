//! Wake-deflection models (`model_strings.deflection_model`).

pub mod empirical_gauss;
pub mod gauss;
pub mod jimenez;
pub mod none;

use crate::error::Result;
use crate::wake::WakeSource;

/// A deflection model: the lateral offset y' of the wake centre downstream of its rotor.
pub trait Deflection {
    /// Per-source quantities, computed once per source.
    type Prepared: Copy + std::fmt::Debug;
    /// Computes the per-source quantities.
    fn prepare(&self, source: &WakeSource) -> Self::Prepared;
    /// The wake-centre offset y' (m, turbine frame) at `dx_m` downstream; 0 upstream.
    fn deflection_m(&self, prepared: &Self::Prepared, dx_m: f64) -> f64;
    /// The wake centre's vertical offset (m, up) at `dx_m` downstream: a tilted rotor's wake
    /// moves vertically under `empirical_gauss`; the other models keep it at hub height.
    #[inline]
    fn vertical_deflection_m(&self, _prepared: &Self::Prepared, _dx_m: f64) -> f64 {
        0.0
    }
    /// An upper bound of |deflection| over `0 ≤ dx ≤ dx_max_m` (used to skip rotors cheaply).
    fn deflection_bound_m(&self, prepared: &Self::Prepared, dx_max_m: f64) -> f64;
}

/// The deflection models, keyed by FLORIS's model string.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum DeflectionModel {
    /// `gauss`: Bastankhah & Porté-Agel (2016) / King et al. (2019).
    Gauss(gauss::GaussDeflection),
    /// `jimenez`: Jiménez et al. (2010).
    Jimenez(jimenez::JimenezDeflection),
    /// `empirical_gauss`: FLORIS's empirical Gaussian deflection (yaw and tilt).
    EmpiricalGauss(empirical_gauss::EmpiricalGaussDeflection),
    /// `none`: no deflection (yaw must be zero).
    None(none::NoDeflection),
}

impl Default for DeflectionModel {
    fn default() -> Self {
        Self::Gauss(gauss::GaussDeflection::default())
    }
}

impl DeflectionModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Gauss(_) => "gauss",
            Self::Jimenez(_) => "jimenez",
            Self::EmpiricalGauss(_) => "empirical_gauss",
            Self::None(_) => "none",
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            Self::Gauss(m) => m.validate(),
            Self::Jimenez(m) => m.validate(),
            Self::EmpiricalGauss(m) => m.validate(),
            Self::None(_) => Ok(()),
        }
    }
    /// Sets the flow field's wind veer (deg) where the model takes it (`gauss`'s σy0).
    pub(crate) fn set_wind_veer_deg(&mut self, wind_veer_deg: f64) {
        match self {
            Self::Gauss(m) => m.cos_wind_veer = wind_veer_deg.to_radians().cos(),
            // FLORIS's Jiménez deflection does not take the veer; `none` has nothing to turn.
            // `empirical_gauss`'s deflection takes no veer in FLORIS either.
            Self::Jimenez(_) | Self::EmpiricalGauss(_) | Self::None(_) => {}
        }
    }
}

impl Deflection for DeflectionModel {
    type Prepared = PreparedDeflection;
    fn prepare(&self, source: &WakeSource) -> PreparedDeflection {
        match self {
            Self::Gauss(m) => PreparedDeflection::Gauss(m.prepare(source)),
            Self::Jimenez(m) => PreparedDeflection::Jimenez(m.prepare(source)),
            Self::EmpiricalGauss(m) => PreparedDeflection::EmpiricalGauss(m.prepare(source)),
            Self::None(_) => PreparedDeflection::None(()),
        }
    }
    #[inline]
    fn deflection_m(&self, p: &PreparedDeflection, dx_m: f64) -> f64 {
        match (self, p) {
            (Self::Gauss(m), PreparedDeflection::Gauss(p)) => m.deflection_m(p, dx_m),
            (Self::Jimenez(m), PreparedDeflection::Jimenez(p)) => m.deflection_m(p, dx_m),
            (Self::EmpiricalGauss(m), PreparedDeflection::EmpiricalGauss(p)) => {
                m.deflection_m(p, dx_m)
            }
            (Self::None(m), PreparedDeflection::None(p)) => m.deflection_m(p, dx_m),
            _ => unreachable!("a prepared wake of another deflection model"),
        }
    }
    #[inline]
    fn vertical_deflection_m(&self, p: &PreparedDeflection, dx_m: f64) -> f64 {
        match (self, p) {
            (Self::EmpiricalGauss(m), PreparedDeflection::EmpiricalGauss(p)) => {
                m.vertical_deflection_m(p, dx_m)
            }
            _ => 0.0,
        }
    }
    #[inline]
    fn deflection_bound_m(&self, p: &PreparedDeflection, dx_max_m: f64) -> f64 {
        match (self, p) {
            (Self::Gauss(m), PreparedDeflection::Gauss(p)) => m.deflection_bound_m(p, dx_max_m),
            (Self::Jimenez(m), PreparedDeflection::Jimenez(p)) => m.deflection_bound_m(p, dx_max_m),
            (Self::EmpiricalGauss(m), PreparedDeflection::EmpiricalGauss(p)) => {
                m.deflection_bound_m(p, dx_max_m)
            }
            (Self::None(m), PreparedDeflection::None(p)) => m.deflection_bound_m(p, dx_max_m),
            _ => unreachable!("a prepared wake of another deflection model"),
        }
    }
}

/// [`DeflectionModel`]'s per-source quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PreparedDeflection {
    /// For [`DeflectionModel::Gauss`].
    Gauss(gauss::GaussDeflectionPrepared),
    /// For [`DeflectionModel::Jimenez`].
    Jimenez(jimenez::JimenezPrepared),
    /// For [`DeflectionModel::EmpiricalGauss`].
    EmpiricalGauss(empirical_gauss::EmpiricalGaussDeflectionPrepared),
    /// For [`DeflectionModel::None`].
    None(()),
}
