//! Flow sampling, FLORIS's flow-field solvers (`full_flow_*_solver`): the farm solved on the
//! 3×3 turbine grid, each wake prepared as those solvers shape it, then the speed and TI at
//! any point, and the wake centres (from the deflection model, or from the sampled flow).
//! Planes are in the `planes` submodule, `cc`'s own flow solver in `cc_flow`.

use super::{FarmEvaluator, FarmModel, cc_flow, placeholder_source};
use crate::error::{FlorisError, Result, finite};
use crate::flow::FlowConditions;
use crate::grid::{RotorGrid, linspace};
use crate::wake::WakeSource;
use crate::wake::combination::Combination;
use crate::wake::deflection::{Deflection, PreparedDeflection};
use crate::wake::gch::VortexSource;
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::{PreparedVelocity, SolverKind, VelocityDeficit, VelocityModel};

/// Every wake prepared for flow sampling, per sorted source, from
/// [`FarmEvaluator::solve_for_sampling`].
#[derive(Debug, Clone)]
pub(super) struct FlowSources {
    /// Each wake's velocity and deflection, prepared at its rotor-mean TI.
    pub(super) velocity: Vec<PreparedVelocity>,
    pub(super) deflection: Vec<PreparedDeflection>,
    /// The state each source's wake-added TI takes on the flow grid (the induction the flow
    /// solver sheds the wake with).
    pub(super) sources: Vec<WakeSource>,
    /// The `cc` model's flow-sampling state (empty for other models).
    pub(super) cc: Vec<cc_flow::CcFlowSource>,
    /// The vortices the flow solver sheds on the flow grid (GCH transverse velocities; empty
    /// without them).
    pub(super) vortices: Vec<VortexSource>,
}

impl FlowSources {
    pub(super) fn new(model: &FarmModel, n: usize) -> Self {
        let placeholder = placeholder_source();
        Self {
            velocity: vec![model.wake.velocity.prepare(&placeholder); n],
            deflection: vec![model.wake.deflection.prepare(&placeholder); n],
            sources: Vec::new(),
            cc: Vec::new(),
            vortices: Vec::new(),
        }
    }
}

impl FarmEvaluator {
    /// Solves at `yaw_deg` and prepares every wake for flow sampling as FLORIS's flow-field
    /// solvers (`full_flow_*_solver`) do: the turbines solved on a 3×3 turbine grid whatever
    /// the input's solver grid (on another grid, a second solve), each wake shaped by the
    /// rotor-mean TI of its source (and, for the empirical Gauss family, the row **sum** of its
    /// mixing). The evaluator's own results stay those of its grid.
    ///
    /// `cc` samples through its own flow solver (the `cc_flow` submodule). `turbopark` is
    /// refused: its deficit exists only on the rotors its solver visits (an integral over each
    /// rotor; FLORIS has no flow-field solver for it either).
    pub(super) fn solve_for_sampling(
        &mut self,
        yaw_deg: &[f64],
        cond: &FlowConditions,
    ) -> Result<()> {
        let velocity = self.model.wake.velocity;
        if velocity.solver_kind() == SolverKind::Turbopark {
            return Err(FlorisError::Unsupported {
                option: "wake.model_strings.velocity_model".into(),
                value: velocity.name().into(),
                hint: "flow sampling (points, planes, wake centres from the flow) has no form for turbopark, whose deficit is an integral over each rotor (FLORIS 4.7 has no flow solver for it either); turbine results are available",
            });
        }
        if self.curved.active {
            return Err(FlorisError::Unsupported {
                option: "flow_field.heterogeneous_inflow_config.wind_direction_offsets".into(),
                value: "(a direction field)".into(),
                hint: "flow sampling (points, planes, wake centres from the flow) does not yet follow curved wakes; turbine results do",
            });
        }
        self.solve(yaw_deg, cond);
        let floris_grid =
            self.model.grid == RotorGrid::Turbine && self.model.turbine_grid_points == 3;
        let resolved;
        let solved: &FarmEvaluator = if floris_grid {
            self
        } else {
            let model = FarmModel {
                grid: RotorGrid::Turbine,
                turbine_grid_points: 3,
                ..self.model
            };
            let mut ev = FarmEvaluator::new(&self.farm, &model)?;
            ev.inflow.heterogeneous = self.inflow.heterogeneous.clone();
            ev.extra = self.extra.clone();
            // The same turbine order as this solve (FLORIS's flow solvers sort the same
            // coordinates again).
            ev.set_conditions_in_order(cond, Some(&self.layout.order))?;
            ev.solve(yaw_deg, cond);
            resolved = ev;
            &resolved
        };
        let wake = self.model.wake;
        let ambient = cond.turbulence_intensity;
        // Only the transverse velocities read the vortices (the wake-added yaw from the final
        // spanwise velocity, and v, w on planes).
        let (shed, own) = if self.model.gch.transverse_velocities {
            solved.full_flow_vortex_sources()
        } else {
            (Vec::new(), Vec::new())
        };
        let effective_yaw_rad = solved.full_flow_effective_yaw_rad(yaw_deg, &shed, &own);
        let prepared: Vec<_> = (0..self.farm.len())
            .map(|i| {
                let mixing = solved.full_flow_mixing(i);
                let ti = solved.state.ti_mean[i];
                let v = WakeSource {
                    wake_induced_mixing: mixing,
                    ..solved.source(i, ti, ambient)
                };
                let d = WakeSource {
                    yaw_rad: effective_yaw_rad[i],
                    ..v
                };
                (v, wake.velocity.prepare(&v), wake.deflection.prepare(&d))
            })
            .collect();
        let cc_flow = match &velocity {
            VelocityModel::Cc(model) => solved.cc_flow_sources(model, &effective_yaw_rad),
            _ => Vec::new(),
        };
        // On the flow grid the flow solvers shed each rotor's vortices at its state after the
        // solve.
        self.flow.vortices = own;
        self.flow.sources.clear();
        for (i, (source, v, d)) in prepared.into_iter().enumerate() {
            self.flow.sources.push(source);
            self.flow.velocity[i] = v;
            self.flow.deflection[i] = d;
        }
        self.flow.cc.clear();
        for (i, (flow, d)) in cc_flow.into_iter().enumerate() {
            self.flow.deflection[i] = wake.deflection.prepare(&d);
            // `full_flow_cc_solver`'s added TI takes the induction of this operating point.
            self.flow.sources[i] = d;
            self.flow.cc.push(flow);
        }
        Ok(())
    }

    /// Streamwise speed (m/s) at ground-frame points `(x, y, z)` after solving at `yaw_deg`
    /// (FLORIS's `sample_flow_at_points`), every other set-point at FLORIS's default (see
    /// [`Self::sample_setpoints`]). `out` must have one slot per point.
    pub fn sample_points(
        &mut self,
        yaw_deg: &[f64],
        points_m: &[[f64; 3]],
        out: &mut [f64],
    ) -> Result<()> {
        self.sample(yaw_deg, points_m, PointQuantity::Speed, out)
    }

    /// The turbulence intensity at ground-frame points `(x, y, z)` after solving at `yaw_deg`
    /// (FLORIS's `sample_ti_at_points`): the ambient TI, raised by each wake whose deficit at
    /// the point exceeds 0.05 m/s (in `cc`, the running cumulative deficit) within its added
    /// TI's reach (beyond the rotor, `|Δy′| < 2 D`, up to 15 D downstream) to the largest
    /// `sqrt(TI+² + TI∞²)`; the ambient TI everywhere for the empirical Gauss model, as
    /// FLORIS's flow solvers give it. Set-points and errors as [`Self::sample_points`].
    pub fn sample_ti_points(
        &mut self,
        yaw_deg: &[f64],
        points_m: &[[f64; 3]],
        out: &mut [f64],
    ) -> Result<()> {
        self.sample(yaw_deg, points_m, PointQuantity::TurbulenceIntensity, out)
    }

    /// [`Self::sample_points`] or [`Self::sample_ti_points`], as `quantity` says.
    pub fn sample(
        &mut self,
        yaw_deg: &[f64],
        points_m: &[[f64; 3]],
        quantity: PointQuantity,
        out: &mut [f64],
    ) -> Result<()> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        self.sample_loaded(yaw_deg, points_m, quantity, out)
    }

    /// [`Self::sample_points`] or [`Self::sample_ti_points`] at the set-points already loaded
    /// (yaw checked).
    pub(super) fn sample_loaded(
        &mut self,
        yaw_deg: &[f64],
        points_m: &[[f64; 3]],
        quantity: PointQuantity,
        out: &mut [f64],
    ) -> Result<()> {
        let cond = self.current_conditions()?;
        if out.len() != points_m.len() {
            return Err(FlorisError::WrongLength {
                field: "out".into(),
                expected: points_m.len(),
                got: out.len(),
            });
        }
        for (k, p) in points_m.iter().enumerate() {
            for (c, v) in ["x", "y", "z"].iter().zip(p) {
                finite(&format!("points[{k}].{c}"), *v)?;
            }
            if p[2] < 0.0 {
                return Err(FlorisError::InvalidValue {
                    field: format!("points[{k}].z"),
                    value: p[2],
                    reason: "must be >= 0 (above ground)",
                });
            }
        }
        self.solve_for_sampling(yaw_deg, &cond)?;
        let mut scratch = Vec::with_capacity(self.farm.len());
        for (p, o) in points_m.iter().zip(out.iter_mut()) {
            let (xw, yw) = self.to_wind_frame(p[0], p[1]);
            *o = match quantity {
                PointQuantity::Speed => self.speed_wind_frame(xw, yw, p[2], None, &mut scratch),
                PointQuantity::TurbulenceIntensity => {
                    self.ti_wind_frame(xw, yw, p[2], &mut scratch)
                }
            };
        }
        Ok(())
    }

    /// The wake-centre offset y' (m) of turbine `k` (input order) `distance_m` downstream,
    /// from the deflection model, at the state of the last evaluation. FLORIS evaluates flow
    /// fields with the rotor-mean TI of the source, and so do we.
    ///
    /// Errors: `turbine` past the farm, `distance_m` negative or not finite, or no evaluation
    /// since the conditions were set (`yaw_deg`).
    pub fn wake_centre_from_model_m(&self, k: usize, distance_m: f64) -> Result<f64> {
        let cond = self.current_conditions()?;
        let &i = self
            .layout
            .position
            .get(k)
            .ok_or_else(|| FlorisError::InvalidValue {
                field: "turbine".into(),
                value: k as f64,
                reason: "index past the number of turbines",
            })?;
        crate::error::non_negative("distance_m", distance_m)?;
        if !self.state.solved {
            return Err(FlorisError::InvalidValue {
                field: "yaw_deg".into(),
                value: f64::NAN,
                reason: "no evaluation since set_conditions: evaluate before asking for wake centres",
            });
        }
        let src = WakeSource {
            wake_induced_mixing: self.full_flow_mixing(i),
            ..self.deflection_source(i, self.state.ti_mean[i], cond.turbulence_intensity)
        };
        let prepared = self.model.wake.deflection.prepare(&src);
        Ok(self.model.lateral_deflection_m(&prepared, distance_m))
    }

    /// The wake centre of turbine `k` (input order) `distance_m` downstream, from the sampled
    /// hub-height flow: the centroid of that turbine's own deficit (the flow without its wake
    /// minus the flow with it) over y' ∈ ±3 D around its hub, on 1201 points. Returns the
    /// offset y' (m, turbine frame). Solves at `yaw_deg` first.
    pub fn wake_centre_from_flow_m(
        &mut self,
        yaw_deg: &[f64],
        k: usize,
        distance_m: f64,
    ) -> Result<f64> {
        self.check_yaw(yaw_deg)?;
        let cond = self.current_conditions()?;
        if k >= self.farm.len() {
            return Err(FlorisError::InvalidValue {
                field: "turbine".into(),
                value: k as f64,
                reason: "index past the number of turbines",
            });
        }
        crate::error::positive("distance", distance_m)?;
        self.solve_for_sampling(yaw_deg, &cond)?;
        let i = self.sorted_position(k);
        let (x, y0, z, d) = (
            self.layout.x_m[i] + distance_m,
            self.layout.y_m[i],
            self.layout.hub_m[i],
            self.layout.diameter_m[i],
        );
        let n = 1201;
        let (mut sum_w, mut sum_wy) = (0.0, 0.0);
        let mut scratch = Vec::with_capacity(self.farm.len());
        for s in 0..n {
            let dy = linspace(-3.0 * d, 3.0 * d, n, s);
            let with = self.speed_wind_frame(x, y0 + dy, z, None, &mut scratch);
            let without = self.speed_wind_frame(x, y0 + dy, z, Some(i), &mut scratch);
            let w = (without - with).max(0.0);
            sum_w += w;
            sum_wy += w * dy;
        }
        Ok(if sum_w > 0.0 { sum_wy / sum_w } else { 0.0 })
    }

    /// Wind-frame speed at one wind-frame point after the last evaluation, skipping the wake of
    /// sorted turbine `skip` if given. `scratch` holds the `cc` model's amplitudes at the point
    /// (one allocation per sampling call, not per point).
    pub(super) fn speed_wind_frame(
        &self,
        x_m: f64,
        y_m: f64,
        z_m: f64,
        skip: Option<usize>,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let cond = self.inflow.conditions.unwrap_or_default();
        let wake = self.model.wake;
        let u0 = cond.speed_at_height_mps(z_m, self.inflow.reference_wind_height_m)
            * self.speed_up_wind_frame(x_m, y_m, z_m);
        if let VelocityModel::Cc(model) = &wake.velocity {
            return u0 - self.cc_deficit_mps(model, [x_m, y_m, z_m], u0, skip, scratch);
        }
        let mut total = 0.0;
        for i in 0..self.farm.len() {
            if Some(i) == skip {
                continue;
            }
            if let Some(fraction) = self.point_deficit_fraction(i, x_m, y_m, z_m) {
                total = wake.combination.combine(total, fraction * u0);
            }
        }
        u0 - total
    }

    /// Sorted source `i`'s deficit at wind-frame point (x, y, z) as a fraction of the free
    /// stream there, after a sampling solve; `None` within the model's upstream mask.
    #[inline]
    fn point_deficit_fraction(&self, i: usize, x_m: f64, y_m: f64, z_m: f64) -> Option<f64> {
        let wake = self.model.wake;
        let dx = x_m - self.layout.x_m[i];
        if dx <= wake.velocity.no_reach_within_m() {
            return None;
        }
        let (delta, delta_z) = if wake.velocity.follows_deflection() {
            (
                self.model
                    .lateral_deflection_m(&self.flow.deflection[i], dx),
                wake.deflection
                    .vertical_deflection_m(&self.flow.deflection[i], dx),
            )
        } else {
            (0.0, 0.0)
        };
        Some(wake.velocity.deficit_fraction(
            &self.flow.velocity[i],
            dx,
            y_m - self.layout.y_m[i] - delta,
            z_m - self.layout.hub_m[i] - delta_z,
        ))
    }

    /// The turbulence intensity at wind-frame point (x, y, z) after a sampling solve: FLORIS's
    /// flow-field TI (`sample_ti_at_points`). The ambient TI, raised by each source whose wake
    /// there is deep enough ([`turbulence::counts_as_overlap`] of its own deficit in the
    /// sequential solver, of the running `cc` sum in FLORIS's `full_flow_cc_solver`) and within
    /// the added TI's reach, to the largest of `sqrt(TI+² + TI∞²)`; the empirical Gauss flow
    /// solver keeps the ambient TI everywhere, as FLORIS's does.
    fn ti_wind_frame(&self, x_m: f64, y_m: f64, z_m: f64, scratch: &mut Vec<f64>) -> f64 {
        let cond = self.inflow.conditions.unwrap_or_default();
        let ambient = cond.turbulence_intensity;
        let wake = self.model.wake;
        if matches!(wake.velocity, VelocityModel::EmpiricalGauss(_)) {
            return ambient;
        }
        let u0 = cond.speed_at_height_mps(z_m, self.inflow.reference_wind_height_m)
            * self.speed_up_wind_frame(x_m, y_m, z_m);
        let mut ti = ambient;
        let mut add = |i: usize, wake_mps: f64| {
            // FLORIS's `x_i`: the mean x′ of the rotor's points.
            let (x_i, d_i) = (self.layout.x_mean_m[i], self.layout.diameter_m[i]);
            if turbulence::counts_as_overlap(wake_mps)
                && x_m > x_i
                && turbulence::within_lateral_reach(self.layout.y_m[i] - y_m, d_i)
                && turbulence::within_downstream_reach(x_i, x_m, d_i)
            {
                let added = wake.turbulence.added_ti(&self.flow.sources[i], x_m - x_i);
                ti = ti.max(turbulence::combine_with_ambient(added, ambient));
            }
        };
        if let VelocityModel::Cc(model) = &wake.velocity {
            self.cc_deficit_mps_each(model, [x_m, y_m, z_m], u0, None, scratch, &mut add);
        } else {
            for i in 0..self.farm.len() {
                if let Some(fraction) = self.point_deficit_fraction(i, x_m, y_m, z_m) {
                    add(i, fraction * u0);
                }
            }
        }
        ti
    }
}

/// What flow sampling at points returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointQuantity {
    /// The streamwise speed (m/s), FLORIS's `sample_flow_at_points`.
    Speed,
    /// The turbulence intensity, FLORIS's `sample_ti_at_points`.
    TurbulenceIntensity,
}
