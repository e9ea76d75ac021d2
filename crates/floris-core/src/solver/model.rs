//! The farm model ([`FarmModel`]): the wake models and the solver's grid, their validation
//! and which of FLORIS's solvers runs them.

use crate::error::{FlorisError, Result};
use crate::grid::RotorGrid;
use crate::wake::WakeModel;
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
}

impl Default for FarmModel {
    fn default() -> Self {
        Self {
            wake: WakeModel::default(),
            turbine_grid_points: 3,
            grid: RotorGrid::Turbine,
            gch: GchTerms::CLASSIC,
            active_wake_mixing: false,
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

    /// The farm solver FLORIS runs this model on (it picks it by the velocity model).
    #[inline]
    pub fn solver(&self) -> SolverKind {
        self.wake.velocity.solver_kind()
    }
}
