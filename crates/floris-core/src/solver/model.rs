//! The farm model ([`FarmModel`]): the wake models and the solver's grid, their validation
//! and which of FLORIS's solvers runs them.

use crate::error::{FlorisError, Result};
use crate::grid::RotorGrid;
use crate::wake::WakeModel;
use crate::wake::deflection::{Deflection, PreparedDeflection};
use crate::wake::gch::GchTerms;
use crate::wake::velocity::SolverKind;

/// The wake model plus the solver's grid setting (FLORIS's `solver` section).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FarmModel {
    /// The four wake-model kinds.
    pub wake: WakeModel,
    /// n of the n×n rotor points (`solver.turbine_grid_points`, FLORIS default 3).
    pub turbine_grid_points: usize,
    /// The rotor-point layout (`solver.type`).
    pub grid: RotorGrid,
    /// The Gauss-Curl Hybrid terms of the sequential solver (FLORIS's `wake.enable_*`); off by
    /// default (the classic Gauss model; FLORIS's default input file turns them on).
    pub gch: GchTerms,
    /// FLORIS's `wake.enable_active_wake_mixing`: a helix turbine's AWC amplitude adds to its
    /// own wake-induced mixing (the empirical Gauss models only; off by default).
    pub active_wake_mixing: bool,
    /// A wakesteer extension beyond FLORIS (docs/models.md): the multiplier on every wake's
    /// lateral deflection δ, wherever the solver, the flow sampling and the wake centres take
    /// it ([`Self::lateral_deflection_m`]); what wake-dyn-sim's `deflection_scale` multiplies
    /// in the plant. Not FLORIS's `dm`, which scales θc0 inside the Gauss deflection's
    /// logarithm. Finite and > 0; 1 (the default) is FLORIS's model to the bit.
    pub deflection_gain: f64,
    /// A wakesteer extension beyond FLORIS (docs/models.md): the multiplier on the wake
    /// expansion rates `ka`, `kb` of the `gauss` velocity and `gauss` deflection models
    /// ([`WakeModel::with_expansion_scale`]); > 1 a wake that widens and recovers faster.
    /// Finite and > 0; 1 (the default) is FLORIS's model to the bit.
    pub expansion_scale: f64,
}

impl Default for FarmModel {
    fn default() -> Self {
        Self {
            wake: WakeModel::default(),
            turbine_grid_points: 3,
            grid: RotorGrid::Turbine,
            gch: GchTerms::CLASSIC,
            active_wake_mixing: false,
            deflection_gain: 1.0,
            expansion_scale: 1.0,
        }
    }
}

impl FarmModel {
    /// FLORIS's default configuration: the classic models with every GCH term on.
    pub fn gch() -> Self {
        Self {
            gch: GchTerms::ALL,
            ..Self::default()
        }
    }

    /// Checks the settings and every model parameter.
    pub fn validate(&self) -> Result<()> {
        let n = self.turbine_grid_points;
        if n == 0 || n > self.grid.max_points() {
            return Err(FlorisError::InvalidValue {
                field: "solver.turbine_grid_points".into(),
                value: n as f64,
                reason: match self.grid {
                    RotorGrid::Turbine => "must be in 1..=16 (turbine_grid)",
                    _ => "must be in 1..=10 (turbine_cubature_grid)",
                },
            });
        }
        self.wake.check_family("wake.model_strings.")?;
        crate::error::positive("model.deflection_gain", self.deflection_gain)?;
        crate::error::positive("model.expansion_scale", self.expansion_scale)?;
        #[allow(
            clippy::float_cmp,
            reason = "only the exact default may go without a model it acts on"
        )]
        let scaled = self.expansion_scale != 1.0;
        if scaled && !self.wake.has_expansion_rates() {
            return Err(FlorisError::InvalidValue {
                field: "model.expansion_scale".into(),
                value: self.expansion_scale,
                reason: "scales the gauss velocity and gauss deflection models' ka, kb, and \
                         neither is in use: leave it at 1",
            });
        }
        let refuse = |terms: &[(&str, bool)], hint: &'static str| -> Result<()> {
            match terms.iter().find(|(_, on)| *on) {
                Some((option, _)) => Err(FlorisError::Unsupported {
                    option: (*option).into(),
                    value: "true".into(),
                    hint,
                }),
                None => Ok(()),
            }
        };
        if self.is_empirical_gauss() {
            // FLORIS's `empirical_gauss_solver` raises NotImplementedError for these two.
            refuse(
                &[
                    (
                        "wake.enable_secondary_steering",
                        self.gch.secondary_steering,
                    ),
                    (
                        "wake.enable_transverse_velocities",
                        self.gch.transverse_velocities,
                    ),
                ],
                "not available for the empirical_gauss model (FLORIS raises too)",
            )?;
        } else if self.active_wake_mixing {
            return Err(FlorisError::Unsupported {
                option: "wake.enable_active_wake_mixing".into(),
                value: "true".into(),
                hint: "active wake mixing acts on the empirical_gauss model only; set it to false",
            });
        }
        if self.solver() == SolverKind::Turbopark {
            // FLORIS's `turbopark_solver` raises for each GCH term.
            refuse(
                &[
                    (
                        "wake.enable_secondary_steering",
                        self.gch.secondary_steering,
                    ),
                    (
                        "wake.enable_yaw_added_recovery",
                        self.gch.yaw_added_recovery,
                    ),
                    (
                        "wake.enable_transverse_velocities",
                        self.gch.transverse_velocities,
                    ),
                ],
                "the `turbopark` velocity model takes no GCH terms (FLORIS raises NotImplementedError); set it to false",
            )?;
        }
        self.wake.validate()
    }

    /// Whether the model takes a wind veer ≠ 0: the empirical Gauss deficit turns its Gaussian
    /// by it as FLORIS does; the `gauss` deficit's turn is not implemented.
    #[inline]
    pub fn takes_wind_veer(&self) -> bool {
        self.is_empirical_gauss()
    }

    /// Whether the model runs on FLORIS's `empirical_gauss_solver` (the velocity model
    /// `empirical_gauss`; the input readers keep its deflection and turbulence models with it).
    #[inline]
    pub fn is_empirical_gauss(&self) -> bool {
        self.solver() == SolverKind::EmpiricalGauss
    }

    /// The wake's lateral deflection δ (m) at `dx_m` downstream, from its prepared deflection:
    /// the deflection model's, times [`Self::deflection_gain`].
    #[inline]
    pub fn lateral_deflection_m(&self, prepared: &PreparedDeflection, dx_m: f64) -> f64 {
        self.deflection_gain * self.wake.deflection.deflection_m(prepared, dx_m)
    }

    /// A bound on |δ| over `0 ≤ dx ≤ dx_max_m` ([`Self::lateral_deflection_m`]): the
    /// deflection model's bound, times the gain.
    #[inline]
    pub fn deflection_bound_m(&self, prepared: &PreparedDeflection, dx_max_m: f64) -> f64 {
        self.deflection_gain * self.wake.deflection.deflection_bound_m(prepared, dx_max_m)
    }

    /// The model a solver runs: the expansion scale folded into the wake models' `ka`, `kb`
    /// (and set to 1), so that a model built from it again is scaled once.
    pub(super) fn with_expansion_applied(&self) -> Self {
        Self {
            wake: self.wake.with_expansion_scale(self.expansion_scale),
            expansion_scale: 1.0,
            ..*self
        }
    }

    /// The farm solver FLORIS runs this model on (it picks it by the velocity model).
    #[inline]
    pub fn solver(&self) -> SolverKind {
        self.wake.velocity.solver_kind()
    }
}
