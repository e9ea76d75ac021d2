//! Velocity-deficit models (`model_strings.velocity_model`).

pub mod cc;
pub mod empirical_gauss;
pub mod gauss;
pub mod jensen;
pub mod none;
pub mod turbopark;
pub mod turboparkgauss;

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
    /// Deficit fractions at points given by their offsets: `out[p]` at `dys[p]` to the left of
    /// the wake centre and `dzs[p]` above hub height ([`Self::slice_fraction`] at each; what
    /// lets [`VelocityModel`] pick the model once for a rotor's points).
    #[inline]
    fn slice_fraction_points(
        &self,
        slice: &Self::Slice,
        dys: &[f64],
        dzs: &[f64],
        out: &mut [f64],
    ) {
        for ((f, &dy), &dz) in out.iter_mut().zip(dys).zip(dzs) {
            *f = self.slice_fraction(slice, dy, dz);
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
    /// How far the wake reaches sideways, as a bound affine in the downstream distance: at
    /// every `dx ≥ 0` where [`Self::slice`] gives a cross-section, [`Self::slice_negligible`]
    /// holds there for every lateral distance beyond `reach.at_m(dx)`. Both coefficients are
    /// nondecreasing in the source's thrust coefficient and turbulence intensity and do not
    /// depend on its yaw or axial induction, so the component-wise larger of two sources'
    /// reaches ([`LateralReach::max`]) bounds every source whose parameters lie between theirs
    /// — what lets a simulator that interpolates wake states skip far points before building
    /// any cross-section. The default is unbounded: nothing is skipped.
    #[inline]
    fn lateral_reach(&self, prepared: &Self::Prepared, ln_inv_tolerance: f64) -> LateralReach {
        let _ = (prepared, ln_inv_tolerance);
        LateralReach::UNBOUNDED
    }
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

/// A bound on a wake's lateral reach `at_rotor_m + per_m·dx` (m) at `dx` downstream
/// ([`VelocityDeficit::lateral_reach`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralReach {
    /// The reach at the rotor (m).
    pub at_rotor_m: f64,
    /// Its growth per metre downstream.
    pub per_m: f64,
}

impl LateralReach {
    /// No bound: the wake may matter anywhere.
    pub const UNBOUNDED: Self = Self {
        at_rotor_m: f64::INFINITY,
        per_m: 0.0,
    };

    /// The reach `dx_m` downstream (m).
    #[inline]
    pub fn at_m(&self, dx_m: f64) -> f64 {
        self.at_rotor_m + self.per_m * dx_m
    }

    /// The component-wise larger of two bounds (a bound for both; NaN counts as unbounded).
    #[inline]
    pub fn max(self, other: Self) -> Self {
        let larger = |a: f64, b: f64| {
            if a.is_nan() || b.is_nan() {
                f64::INFINITY
            } else {
                a.max(b)
            }
        };
        Self {
            at_rotor_m: larger(self.at_rotor_m, other.at_rotor_m),
            per_m: larger(self.per_m, other.per_m),
        }
    }

    /// A Gaussian wake's reach for a lateral width bounded by `sigma_at_rotor_m +
    /// sigma_per_m·dx`, with a fraction ≤ `exp(−dy²/(2σ²) + ln_excess)`: the fraction is below
    /// `exp(−ln_inv_tolerance)` beyond `σ·sqrt(2(ln_inv_tolerance + ln_excess))`. The
    /// coefficients are widened by 1e-9 (relative) and 1 µm, far beyond the rounding of the
    /// cross-sections' widths and of the tests that use them; unbounded unless both are
    /// finite and non-negative.
    pub(crate) fn gaussian(
        sigma_at_rotor_m: f64,
        sigma_per_m: f64,
        ln_inv_tolerance: f64,
        ln_excess: f64,
    ) -> Self {
        if !(sigma_at_rotor_m >= 0.0
            && sigma_per_m >= 0.0
            && sigma_at_rotor_m.is_finite()
            && sigma_per_m.is_finite())
        {
            return Self::UNBOUNDED;
        }
        let scale = (2.0 * (ln_inv_tolerance + ln_excess).max(0.0)).sqrt() * (1.0 + 1e-9);
        Self {
            at_rotor_m: sigma_at_rotor_m * scale + 1e-6,
            per_m: sigma_per_m * scale,
        }
    }
}

/// The velocity-deficit models, keyed by FLORIS's model string.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum VelocityModel {
    /// `gauss`: Bastankhah & Porté-Agel (2016) with FLORIS's near-wake blend.
    Gauss(gauss::GaussVelocityDeficit),
    /// `jensen`: the top-hat Jensen/Park wake.
    Jensen(jensen::JensenVelocityDeficit),
    /// `turboparkgauss`: TurbOPark with a Gaussian profile (Pedersen et al. 2022).
    TurboparkGauss(turboparkgauss::TurboparkGaussVelocityDeficit),
    /// `empirical_gauss`: FLORIS's empirical Gaussian model (its own solver).
    EmpiricalGauss(empirical_gauss::EmpiricalGaussVelocityDeficit),
    /// `none`: no wakes.
    None(none::NoVelocityDeficit),
    /// `cc`: the cumulative Gauss-curl model, on its own solver (FLORIS's `cc_solver`).
    Cc(cc::CumulativeGaussCurlVelocityDeficit),
    /// `turbopark`: TurbOPark's rotor-overlap integral, on its own solver (FLORIS's
    /// `turbopark_solver`).
    Turbopark(turbopark::TurbOParkVelocityDeficit),
}

/// Which farm solver a velocity model runs on (FLORIS picks it from the velocity model).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverKind {
    /// `sequential_solver`: independent wakes, superposed by the combination model.
    Sequential,
    /// `empirical_gauss_solver`: the sequential solve of the empirical Gauss family, with its
    /// wake-induced mixing between turbines.
    EmpiricalGauss,
    /// `cc_solver`: the cumulative sum of `cc` wakes.
    Cc,
    /// `turbopark_solver`: each rotor's deficit from every upstream wake's overlap with it.
    Turbopark,
}

impl Default for VelocityModel {
    fn default() -> Self {
        Self::Gauss(gauss::GaussVelocityDeficit::default())
    }
}

/// Evaluates `$body` with `$m` the model and `$p` its matching per-source (or slice) variant.
macro_rules! dispatch {
    ($self:expr, $arg:expr, $enum:ident, |$m:ident, $p:ident| $body:expr) => {
        match ($self, $arg) {
            (VelocityModel::Gauss($m), $enum::Gauss($p)) => $body,
            (VelocityModel::Jensen($m), $enum::Jensen($p)) => $body,
            (VelocityModel::TurboparkGauss($m), $enum::TurboparkGauss($p)) => $body,
            (VelocityModel::EmpiricalGauss($m), $enum::EmpiricalGauss($p)) => $body,
            (VelocityModel::None($m), $enum::None($p)) => $body,
            // `cc` and `turbopark` have no single-wake form (their solvers compute the farm);
            // through this interface they prepare and act as `none`.
            (VelocityModel::Cc(_) | VelocityModel::Turbopark(_), $enum::None($p)) => {
                let $m = &none::NoVelocityDeficit;
                $body
            }
            _ => unreachable!("a prepared wake or slice of another velocity model"),
        }
    };
}

impl VelocityModel {
    /// FLORIS's model string.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Gauss(_) => "gauss",
            Self::Jensen(_) => "jensen",
            Self::TurboparkGauss(_) => "turboparkgauss",
            Self::EmpiricalGauss(_) => "empirical_gauss",
            Self::None(_) => "none",
            Self::Cc(_) => "cc",
            Self::Turbopark(_) => "turbopark",
        }
    }
    /// The farm solver FLORIS runs this model on.
    pub fn solver_kind(&self) -> SolverKind {
        match self {
            Self::EmpiricalGauss(_) => SolverKind::EmpiricalGauss,
            Self::Cc(_) => SolverKind::Cc,
            Self::Turbopark(_) => SolverKind::Turbopark,
            _ => SolverKind::Sequential,
        }
    }
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            Self::Gauss(m) => m.validate(),
            Self::Jensen(m) => m.validate(),
            Self::TurboparkGauss(m) => m.validate(),
            Self::EmpiricalGauss(m) => m.validate(),
            Self::None(_) => Ok(()),
            Self::Cc(m) => m.validate(),
            Self::Turbopark(m) => m.validate(),
        }
    }
    /// Sets the flow field's wind veer (deg) where the model takes it (`empirical_gauss`
    /// turns its Gaussian by it).
    pub(crate) fn set_wind_veer_deg(&mut self, wind_veer_deg: f64) {
        if let Self::EmpiricalGauss(m) = self {
            m.wind_veer_rad = wind_veer_deg.to_radians();
        }
    }
    /// A distance (m): no wake acts at `dx ≤` it (the model's downstream mask is stricter),
    /// so a solver may skip such rotors without evaluating anything. `+∞` for `none`.
    #[inline]
    pub fn no_reach_within_m(&self) -> f64 {
        match self {
            // FLORIS's near-wake mask `x > xR + 0.1`.
            Self::Gauss(_) => 0.1,
            Self::Jensen(_) => jensen::NUM_EPS,
            // `dx ≥ NUM_EPS` acts: only dx < 0.001 does not, and 0 ≤ that.
            Self::TurboparkGauss(_) => 0.0,
            // FLORIS's `x > x_i + 0.1`.
            Self::EmpiricalGauss(_) => 0.1,
            Self::None(_) | Self::Cc(_) | Self::Turbopark(_) => f64::INFINITY,
        }
    }
    /// Whether the deficit follows the deflected wake centre. FLORIS's `turboparkgauss`
    /// ignores the deflection field (its deficit is about the hub axis).
    #[inline]
    pub fn follows_deflection(&self) -> bool {
        !matches!(self, Self::TurboparkGauss(_))
    }
}

impl VelocityDeficit for VelocityModel {
    type Prepared = PreparedVelocity;
    type Slice = VelocitySlice;
    #[inline]
    fn prepare(&self, source: &WakeSource) -> PreparedVelocity {
        match self {
            Self::Gauss(m) => PreparedVelocity::Gauss(m.prepare(source)),
            Self::Jensen(m) => PreparedVelocity::Jensen(m.prepare(source)),
            Self::TurboparkGauss(m) => PreparedVelocity::TurboparkGauss(m.prepare(source)),
            Self::EmpiricalGauss(m) => PreparedVelocity::EmpiricalGauss(m.prepare(source)),
            Self::None(_) | Self::Cc(_) | Self::Turbopark(_) => PreparedVelocity::None(()),
        }
    }
    #[inline]
    fn slice(&self, p: &PreparedVelocity, dx_m: f64) -> Option<VelocitySlice> {
        match (self, p) {
            (Self::Gauss(m), PreparedVelocity::Gauss(p)) => {
                m.slice(p, dx_m).map(VelocitySlice::Gauss)
            }
            (Self::Jensen(m), PreparedVelocity::Jensen(p)) => {
                m.slice(p, dx_m).map(VelocitySlice::Jensen)
            }
            (Self::TurboparkGauss(m), PreparedVelocity::TurboparkGauss(p)) => {
                m.slice(p, dx_m).map(VelocitySlice::TurboparkGauss)
            }
            (Self::EmpiricalGauss(m), PreparedVelocity::EmpiricalGauss(p)) => {
                m.slice(p, dx_m).map(VelocitySlice::EmpiricalGauss)
            }
            (Self::None(m), PreparedVelocity::None(p)) => m.slice(p, dx_m).map(VelocitySlice::None),
            (Self::Cc(_) | Self::Turbopark(_), PreparedVelocity::None(_)) => None,
            _ => unreachable!("a prepared wake of another velocity model"),
        }
    }
    #[inline]
    fn slice_fraction(&self, s: &VelocitySlice, dy_m: f64, dz_m: f64) -> f64 {
        dispatch!(self, s, VelocitySlice, |m, s| m
            .slice_fraction(s, dy_m, dz_m))
    }
    #[inline]
    fn slice_fraction_grid(&self, s: &VelocitySlice, dys: &[f64], dzs: &[f64], out: &mut [f64]) {
        dispatch!(self, s, VelocitySlice, |m, s| m
            .slice_fraction_grid(s, dys, dzs, out))
    }
    #[inline]
    fn slice_fraction_points(&self, s: &VelocitySlice, dys: &[f64], dzs: &[f64], out: &mut [f64]) {
        dispatch!(self, s, VelocitySlice, |m, s| m
            .slice_fraction_points(s, dys, dzs, out))
    }
    #[inline]
    fn negligible_at(&self, p: &PreparedVelocity, dx_m: f64, dy_m: f64, ln_inv_tol: f64) -> bool {
        dispatch!(self, p, PreparedVelocity, |m, p| m
            .negligible_at(p, dx_m, dy_m, ln_inv_tol))
    }
    #[inline]
    fn slice_negligible(&self, s: &VelocitySlice, nearest_dy_m: f64, ln_inv_tol: f64) -> bool {
        dispatch!(self, s, VelocitySlice, |m, s| m.slice_negligible(
            s,
            nearest_dy_m,
            ln_inv_tol
        ))
    }
    #[inline]
    fn lateral_reach(&self, p: &PreparedVelocity, ln_inv_tol: f64) -> LateralReach {
        dispatch!(self, p, PreparedVelocity, |m, p| m
            .lateral_reach(p, ln_inv_tol))
    }
}

/// [`VelocityModel`]'s cross-sections.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum VelocitySlice {
    /// For [`VelocityModel::Gauss`].
    Gauss(gauss::GaussSlice),
    /// For [`VelocityModel::Jensen`].
    Jensen(jensen::JensenSlice),
    /// For [`VelocityModel::TurboparkGauss`].
    TurboparkGauss(turboparkgauss::TurboparkGaussSlice),
    /// For [`VelocityModel::EmpiricalGauss`].
    EmpiricalGauss(empirical_gauss::EmpiricalGaussSlice),
    /// For [`VelocityModel::None`].
    None(()),
}

/// [`VelocityModel`]'s per-source quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PreparedVelocity {
    /// For [`VelocityModel::Gauss`].
    Gauss(gauss::GaussPrepared),
    /// For [`VelocityModel::Jensen`].
    Jensen(jensen::JensenPrepared),
    /// For [`VelocityModel::TurboparkGauss`].
    TurboparkGauss(turboparkgauss::TurboparkGaussPrepared),
    /// For [`VelocityModel::EmpiricalGauss`].
    EmpiricalGauss(empirical_gauss::EmpiricalGaussPrepared),
    /// For [`VelocityModel::None`].
    None(()),
}
