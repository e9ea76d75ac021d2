//! Velocity-deficit models (`model_strings.velocity_model`).

pub mod gauss;

use crate::error::Result;
use crate::wake::WakeSource;

/// A velocity-deficit model: the deficit of one wake at a point, as a fraction of the
/// free-stream speed there.
///
/// Evaluation is split in three stages so a solver pays for each only once: per source
/// ([`Self::prepare`]), per downstream distance ([`Self::slice`]: the wake's widths and amplitude
/// at `dx`), and per point ([`Self::slice_fraction`]). [`Self::deficit_fraction`] chains them.
pub trait VelocityDeficit {
    /// Per-source quantities, computed once per source and reused for every point.
    type Prepared: Copy + std::fmt::Debug;
    /// The wake's cross-section at one downstream distance.
    type Slice: Copy + std::fmt::Debug;
    /// Computes the per-source quantities.
    fn prepare(&self, source: &WakeSource) -> Self::Prepared;
    /// The cross-section `dx_m` downstream of the hub; `None` where the wake does not act
    /// (upstream of, or within 0.1 m of, the rotor).
    fn slice(&self, prepared: &Self::Prepared, dx_m: f64) -> Option<Self::Slice>;
    /// The deficit fraction in a cross-section, `dy_from_centre_m` to the left of the
    /// (deflected) wake centre and `dz_m` above hub height.
    fn slice_fraction(&self, slice: &Self::Slice, dy_from_centre_m: f64, dz_m: f64) -> f64;
    /// Whether the deficit fraction in this cross-section is below `exp(-ln_inv_tolerance)`
    /// at every point at least `nearest_dy_m` from the wake centre laterally, at any height —
    /// used to skip rotors the wake cannot reach.
    fn slice_negligible(
        &self,
        slice: &Self::Slice,
        nearest_dy_m: f64,
        ln_inv_tolerance: f64,
    ) -> bool;
    /// Deficit fractions on a rectangular grid of points (a rotor's n×n points):
    /// `out[iy * dzs.len() + iz]` at `dys[iy]` to the left of the wake centre and `dzs[iz]` above
    /// hub height. The default evaluates point by point; a separable model can do better.
    #[inline]
    fn slice_fraction_grid(&self, slice: &Self::Slice, dys: &[f64], dzs: &[f64], out: &mut [f64]) {
        for (iy, &dy) in dys.iter().enumerate() {
            for (iz, &dz) in dzs.iter().enumerate() {
                out[iy * dzs.len() + iz] = self.slice_fraction(slice, dy, dz);
            }
        }
    }
    /// Like [`Self::slice_negligible`] but from the source alone, without building the
    /// cross-section: a cheap first test (it must never say `true` where the slice test would
    /// say `false`).
    fn negligible_at(
        &self,
        prepared: &Self::Prepared,
        dx_m: f64,
        nearest_dy_m: f64,
        ln_inv_tolerance: f64,
    ) -> bool;
    /// The deficit fraction at `dx_m` downstream of the hub, `dy_from_centre_m` to the left of
    /// the (deflected) wake centre, `dz_m` above hub height. Zero upstream of the rotor.
    #[inline]
    fn deficit_fraction(
        &self,
        prepared: &Self::Prepared,
        dx_m: f64,
        dy_from_centre_m: f64,
        dz_m: f64,
    ) -> f64 {
        match self.slice(prepared, dx_m) {
            Some(s) => self.slice_fraction(&s, dy_from_centre_m, dz_m),
            None => 0.0,
        }
    }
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
    type Slice = VelocitySlice;
    #[inline]
    fn prepare(&self, source: &WakeSource) -> PreparedVelocity {
        match self {
            Self::Gauss(m) => PreparedVelocity::Gauss(m.prepare(source)),
        }
    }
    #[inline]
    fn slice(&self, p: &PreparedVelocity, dx_m: f64) -> Option<VelocitySlice> {
        match (self, p) {
            (Self::Gauss(m), PreparedVelocity::Gauss(p)) => {
                m.slice(p, dx_m).map(VelocitySlice::Gauss)
            }
        }
    }
    #[inline]
    fn slice_fraction(&self, s: &VelocitySlice, dy_m: f64, dz_m: f64) -> f64 {
        match (self, s) {
            (Self::Gauss(m), VelocitySlice::Gauss(s)) => m.slice_fraction(s, dy_m, dz_m),
        }
    }
    #[inline]
    fn slice_fraction_grid(&self, s: &VelocitySlice, dys: &[f64], dzs: &[f64], out: &mut [f64]) {
        match (self, s) {
            (Self::Gauss(m), VelocitySlice::Gauss(s)) => m.slice_fraction_grid(s, dys, dzs, out),
        }
    }
    #[inline]
    fn negligible_at(&self, p: &PreparedVelocity, dx_m: f64, dy_m: f64, ln_inv_tol: f64) -> bool {
        match (self, p) {
            (Self::Gauss(m), PreparedVelocity::Gauss(p)) => {
                m.negligible_at(p, dx_m, dy_m, ln_inv_tol)
            }
        }
    }
    #[inline]
    fn slice_negligible(&self, s: &VelocitySlice, nearest_dy_m: f64, ln_inv_tol: f64) -> bool {
        match (self, s) {
            (Self::Gauss(m), VelocitySlice::Gauss(s)) => {
                m.slice_negligible(s, nearest_dy_m, ln_inv_tol)
            }
        }
    }
}

/// [`VelocityModel`]'s cross-sections.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum VelocitySlice {
    /// For [`VelocityModel::Gauss`].
    Gauss(gauss::GaussSlice),
}

/// [`VelocityModel`]'s per-source quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PreparedVelocity {
    /// For [`VelocityModel::Gauss`].
    Gauss(gauss::GaussPrepared),
}
