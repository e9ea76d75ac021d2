//! Velocity-deficit models (`model_strings.velocity_model`).

pub mod gauss;

use crate::error::Result;
use crate::wake::WakeSource;

/// A velocity-deficit model: the deficit of one wake at a point, as a fraction of the
/// free-stream speed there.
pub trait VelocityDeficit {
    /// Per-source quantities, computed once per source and reused for every point.
    type Prepared: Copy + std::fmt::Debug;
    /// Computes the per-source quantities.
    fn prepare(&self, source: &WakeSource) -> Self::Prepared;
    /// The deficit fraction at `dx_m` downstream of the hub, `dy_from_centre_m` to the left of
    /// the (deflected) wake centre, `dz_m` above hub height. Zero upstream of the rotor.
    fn deficit_fraction(
        &self,
        prepared: &Self::Prepared,
        dx_m: f64,
        dy_from_centre_m: f64,
        dz_m: f64,
    ) -> f64;
    /// A distance (m) from the wake centre beyond which the deficit fraction at `dx_m` is below
    /// `tolerance` everywhere — used to skip points the wake cannot reach.
    fn reach_m(&self, prepared: &Self::Prepared, dx_m: f64, tolerance: f64) -> f64;
}

/// The velocity-deficit models, keyed by FLORIS's model string.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum VelocityModel {
    /// `gauss`: Bastankhah & Porté-Agel (2016) with FLORIS's near-wake blend.
    Gauss(gauss::GaussVelocityDeficit),
}

impl Default for VelocityModel {
    fn default() -> Self {
        Self::Gauss(gauss::GaussVelocityDeficit::default())
    }
}

impl VelocityModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Gauss(_) => "gauss",
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            Self::Gauss(m) => m.validate(),
        }
    }
}

impl VelocityDeficit for VelocityModel {
    type Prepared = PreparedVelocity;
    fn prepare(&self, source: &WakeSource) -> PreparedVelocity {
        match self {
            Self::Gauss(m) => PreparedVelocity::Gauss(m.prepare(source)),
        }
    }
    fn deficit_fraction(&self, p: &PreparedVelocity, dx_m: f64, dy_m: f64, dz_m: f64) -> f64 {
        match (self, p) {
            (Self::Gauss(m), PreparedVelocity::Gauss(p)) => m.deficit_fraction(p, dx_m, dy_m, dz_m),
        }
    }
    fn reach_m(&self, p: &PreparedVelocity, dx_m: f64, tolerance: f64) -> f64 {
        match (self, p) {
            (Self::Gauss(m), PreparedVelocity::Gauss(p)) => m.reach_m(p, dx_m, tolerance),
        }
    }
}

/// [`VelocityModel`]'s per-source quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PreparedVelocity {
    /// For [`VelocityModel::Gauss`].
    Gauss(gauss::GaussPrepared),
}
