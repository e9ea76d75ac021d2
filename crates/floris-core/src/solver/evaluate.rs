//! Evaluation at yaw set-points: the results' types, the checks of the set-points, the choice
//! of solver and the results as FLORIS reports them.

use super::FarmEvaluator;
use crate::error::{FlorisError, Result};
use crate::flow::FlowConditions;
use crate::grid::RotorGrid;
use crate::wake::deflection::DeflectionModel;
use crate::wake::velocity::SolverKind;

/// Results of one turbine, FLORIS's quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TurbineResult {
    /// Electrical power (`get_turbine_powers`).
    pub power_w: f64,
    /// Cubic mean of the rotor-point speeds (`turbine_average_velocities`).
    pub rotor_average_velocity_mps: f64,
    /// The speed fed to the power table: average·(ρ/ρref)^(1/3)·cos(γ)^(p/3).
    pub rotor_effective_velocity_mps: f64,
    /// Local TI, ambient combined with wake-added (`get_turbine_TIs`).
    pub turbulence_intensity: f64,
    /// Ct·cos γ (`get_turbine_thrust_coefficients`).
    pub thrust_coefficient: f64,
    /// Axial induction (`get_turbine_ais`).
    pub axial_induction: f64,
    /// The yaw set-point the turbine ran at.
    pub yaw_deg: f64,
}

/// Results of one farm evaluation; `turbines` in input order.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct FarmResult {
    /// One entry per turbine, input order.
    pub turbines: Vec<TurbineResult>,
    /// Sum of the turbine powers.
    pub farm_power_w: f64,
}

impl FarmEvaluator {
    /// Solves the farm at yaw set-points `yaw_deg` (input order, FLORIS sign) and writes the
    /// results into `out` (resized on first use only). Allocates nothing when `out` already has
    /// the farm's length.
    pub fn evaluate(&mut self, yaw_deg: &[f64], out: &mut FarmResult) -> Result<()> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve(yaw_deg, &cond);
        self.write_results(yaw_deg, out);
        Ok(())
    }

    /// Farm power only (W), for optimisers; allocation-free.
    pub fn farm_power_w(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve(yaw_deg, &cond);
        Ok(self.farm_power_sum_w())
    }

    /// [`Self::evaluate`], re-solving only from the first turbine (in downstream order) whose
    /// yaw differs from the previous call of a `*_reusing_prefix` method: the results are the
    /// same bits as [`Self::evaluate`]'s. For enumerations whose downstream set-points change
    /// fastest (a lexicographic grid with the most upstream group most significant). See
    /// [`Self::farm_power_w_reusing_prefix`].
    pub fn evaluate_reusing_prefix(&mut self, yaw_deg: &[f64], out: &mut FarmResult) -> Result<()> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve_reusing_prefix(yaw_deg, &cond);
        self.write_results(yaw_deg, out);
        Ok(())
    }

    /// [`Self::farm_power_w`], re-solving only from the first turbine (in downstream order)
    /// whose yaw differs from the previous call of a `*_reusing_prefix` method; the same bits
    /// as [`Self::farm_power_w`].
    ///
    /// The state before a sorted turbine depends only on the yaws of the turbines before it,
    /// so the evaluator saves it there (levels are learned: a level is saved from the first
    /// call that wanted to restart at it) and restores it instead of re-solving the unchanged
    /// upstream part. Any other solve and [`Self::set_conditions`] discard the saved state.
    /// Allocation-free once each restart level has been seen.
    ///
    /// ```
    /// use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};
    ///
    /// let farm = Farm::new(vec![0.0, 630.0, 1260.0], vec![0.0; 3], library::turbine("nrel_5MW")?)?;
    /// let mut ev = FarmEvaluator::new(&farm, &FarmModel::default())?;
    /// ev.set_conditions(&FlowConditions::default())?;
    /// let mut fresh = ev.clone();
    /// for back_yaw_deg in [-10.0, 0.0, 10.0] {
    ///     // Only the last turbine changes: the two upstream ones are not re-solved.
    ///     let yaw = [20.0, 10.0, back_yaw_deg];
    ///     assert_eq!(ev.farm_power_w_reusing_prefix(&yaw)?, fresh.farm_power_w(&yaw)?);
    /// }
    /// # Ok::<(), floris_core::FlorisError>(())
    /// ```
    pub fn farm_power_w_reusing_prefix(&mut self, yaw_deg: &[f64]) -> Result<f64> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        self.solve_reusing_prefix(yaw_deg, &cond);
        Ok(self.farm_power_sum_w())
    }

    pub(super) fn check_yaw(&self, yaw_deg: &[f64]) -> Result<()> {
        if yaw_deg.len() != self.farm.len() {
            return Err(FlorisError::WrongLength {
                field: "yaw_deg".into(),
                expected: self.farm.len(),
                got: yaw_deg.len(),
            });
        }
        for (k, &y) in yaw_deg.iter().enumerate() {
            // `!(… < 90)` also catches NaN.
            if !y.is_finite() || y.abs() >= 90.0 {
                return Err(FlorisError::InvalidValue {
                    field: format!("yaw_deg[{k}]"),
                    value: y,
                    reason: "must be finite, in (-90, 90)",
                });
            }
            // FLORIS's `none` deflection raises for any |yaw| > 0.001°: a yawed rotor whose
            // wake cannot move is a contradiction in the input, not a result. Its
            // `turbopark_solver` asks the deflection model about upstream sources only, so the
            // last rotor in the downstream order may be yawed there (a lone turbine, say).
            let asked = !(self.model.wake.velocity.solver_kind() == SolverKind::Turbopark
                && self.layout.position[k] + 1 == self.farm.len());
            if matches!(self.model.wake.deflection, DeflectionModel::None(_))
                && asked
                && y.abs() > 0.001
            {
                return Err(FlorisError::InvalidValue {
                    field: format!("yaw_deg[{k}]"),
                    value: y,
                    reason: "the deflection model `none` takes zero yaw only (as FLORIS)",
                });
            }
        }
        Ok(())
    }

    pub(super) fn current_conditions(&self) -> Result<FlowConditions> {
        self.inflow
            .conditions
            .ok_or_else(|| FlorisError::InvalidValue {
                field: "conditions".into(),
                value: f64::NAN,
                reason: "call set_conditions before evaluating",
            })
    }

    /// A fresh solve of every turbine, on the solver FLORIS picks for the model.
    pub(super) fn solve(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        self.checkpoints.forget();
        self.links.forget();
        match self.model.solver() {
            SolverKind::Sequential if self.curved.active => {
                self.reset_rows(cond);
                self.solve_curved(yaw_deg, cond);
            }
            SolverKind::Sequential => {
                self.reset_rows(cond);
                self.solve_turbines_from(0, yaw_deg, cond, false);
            }
            SolverKind::EmpiricalGauss => self.solve_empirical_gauss(yaw_deg, cond),
            SolverKind::Cc => self.solve_cc(yaw_deg, cond),
            SolverKind::Turbopark => self.solve_turbopark(yaw_deg, cond),
        }
    }

    /// A solve that restarts from the deepest saved state before the first changed turbine
    /// and saves the state where later calls will restart (the sequential solver); the other
    /// solvers keep no checkpoints and solve afresh (the same bits).
    pub(super) fn solve_reusing_prefix(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        match self.model.solver() {
            SolverKind::Sequential if !self.curved.active => {
                self.solve_sequential_reusing_prefix(yaw_deg, cond)
            }
            _ => self.solve(yaw_deg, cond),
        }
    }

    /// Sum of the turbine powers in input order, as FLORIS's farm power is.
    pub(super) fn farm_power_sum_w(&self) -> f64 {
        (0..self.farm.len())
            .map(|k| self.state.op[self.layout.position[k]].power_w)
            .sum()
    }

    /// The rotor speed (m/s) FLORIS's power takes for turbine `k` (input order) at the last
    /// solve: the cubic mean of its rotor points on either grid (FLORIS 4.7's
    /// `get_turbine_powers` does not pass the cubature weights), so on the turbine grid it is
    /// the rotor average itself.
    pub(crate) fn power_speed_mps(&self, k: usize) -> f64 {
        let i = self.layout.position[k];
        match self.model.grid {
            RotorGrid::Turbine => self.state.rotor_average_mps[i],
            _ => self.cubic_mean(i),
        }
    }

    pub(super) fn write_results(&self, yaw_deg: &[f64], out: &mut FarmResult) {
        let n = self.farm.len();
        out.turbines.resize(n, TurbineResult::default());
        for i in 0..n {
            let k = self.layout.order[i];
            let op = &self.state.op[i];
            out.turbines[k] = TurbineResult {
                power_w: op.power_w,
                rotor_average_velocity_mps: self.state.rotor_average_mps[i],
                rotor_effective_velocity_mps: op.rotor_effective_velocity_mps,
                turbulence_intensity: self.state.ti_mean[i],
                thrust_coefficient: op.thrust_coefficient,
                axial_induction: op.axial_induction,
                yaw_deg: yaw_deg[k],
            };
        }
        // Sum in input order, as FLORIS's farm power does.
        out.farm_power_w = out.turbines.iter().map(|t| t.power_w).sum();
    }
}
