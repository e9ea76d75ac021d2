//! The steady farm solver: FLORIS 4.7's `sequential_solver` on its `turbine_grid`, and for the
//! empirical Gauss family FLORIS's own `empirical_gauss_solver` (the `empirical_gauss`
//! submodule; [`FarmModel::is_empirical_gauss`] picks it, the prefix-reusing methods re-solve in
//! full there).
//!
//! [`FarmEvaluator`] separates **conditions** from **set-points**. [`FarmEvaluator::set_conditions`]
//! rotates the layout into the wind frame (FLORIS's `rotate_coordinates_rel_west`, about the
//! centre of the layout's bounding box), sorts turbines upstream to downstream, places the n×n
//! rotor points and evaluates the sheared inflow at them. [`FarmEvaluator::evaluate`] then costs
//! only the wake solve and allocates nothing.
//!
//! The solve follows `core/solver.py::sequential_solver` step by step, turbine by turbine in
//! sorted order:
//!
//! 1. the turbine's rotor-average speed (cubic mean over its points) gives Ct·cos γ and the
//!    axial induction (cosine-loss operation model);
//! 2. its wake's deflection and deficit are evaluated at every rotor point downstream and
//!    combined (`sosfs`) into the wake field;
//! 3. the Crespo–Hernández added TI, scaled by the fraction of a downstream rotor's points where
//!    this wake's deficit exceeds 0.05 m/s, raises that rotor's point TIs to
//!    `max(sqrt(TI+² + TI∞²), TI)` where the point is within 2 D laterally and 15 D downstream.
//!
//! A FLORIS detail kept on purpose: after the first turbine, FLORIS holds the TI **per rotor
//! point**, and when a turbine sheds its wake the TI of *its* point (iy, iz) sets the wake
//! expansion seen at point (iy, iz) of every downstream rotor (numpy broadcasting). We do the
//! same. The reported turbine TI is the mean over its points.
//!
//! Because the solve is sequential, the state before a sorted turbine depends only on the yaws
//! of the turbines before it. [`FarmEvaluator::farm_power_w_reusing_prefix`] and
//! [`FarmEvaluator::evaluate_reusing_prefix`] save that state and restart from it when only
//! downstream yaws changed (the `prefix` submodule), with the same bits as a fresh solve; the
//! brute-force search enumerates in the order that makes this pay.

mod cc;
mod cc_flow;
mod empirical_gauss;
mod inflow;
mod planes;
mod prefix;
mod setpoints;
mod turbopark;

pub use planes::{FlowPlane, PlaneBounds, PlaneNormal};
pub use setpoints::Setpoints;

use rayon::prelude::*;

use crate::error::{FlorisError, Result, finite};
use crate::farm::Farm;
use crate::flow::FlowConditions;
// `linspace` lives in `grid`; re-exported here for the optimisers that import it from `solver`.
pub(crate) use crate::grid::linspace;
use crate::grid::{RotorGrid, cubature_point, rotor_point_offset_m, rotor_point_reach_m};
use crate::turbine::OperatingPoint;
use crate::wake::combination::Combination;
use crate::wake::deflection::{Deflection, DeflectionModel, PreparedDeflection};
use crate::wake::gch::{self, GchTerms, VortexSource, Vortices};
use crate::wake::turbulence::{self, AddedTurbulence};
use crate::wake::velocity::{
    PreparedVelocity, SolverKind, VelocityDeficit, VelocityModel, VelocitySlice,
};
use crate::wake::{WakeModel, WakeSource};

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
}

/// Largest n of the n×n rotor grid we accept.
pub const MAX_TURBINE_GRID_POINTS: usize = 16;

impl FarmModel {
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
        if self.wake.velocity.solver_kind() == SolverKind::Turbopark {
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
        matches!(
            self.wake.velocity,
            crate::wake::velocity::VelocityModel::EmpiricalGauss(_)
        )
    }
}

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

/// A farm prepared for fast repeated evaluation. See the module documentation.
#[derive(Debug, Clone)]
pub struct FarmEvaluator {
    farm: Farm,
    model: FarmModel,
    n_points: usize,
    conditions: Option<FlowConditions>,
    reference_wind_height_m: f64,
    /// Centre of rotation (layout bounding-box centre), ground frame.
    centre_m: (f64, f64),
    /// Rotation from ground to wind frame: (cos θ, sin θ), θ = (wd − 270) mod 360.
    rotation: (f64, f64),
    // Per sorted turbine.
    order: Vec<usize>,
    /// Inverse of `order`: the sorted position of each input turbine.
    position: Vec<usize>,
    x_m: Vec<f64>,
    y_m: Vec<f64>,
    hub_m: Vec<f64>,
    diameter_m: Vec<f64>,
    // Per sorted turbine × rotor point (point p = iy·n + iz).
    point_y_m: Vec<f64>,
    point_z_m: Vec<f64>,
    u_initial_mps: Vec<f64>,
    // Solve state.
    wake_mps: Vec<f64>,
    u_mps: Vec<f64>,
    ti: Vec<f64>,
    ct: Vec<f64>,
    ai: Vec<f64>,
    yaw_rad: Vec<f64>,
    ti_mean: Vec<f64>,
    /// Cubic mean of the rotor-point speeds, per sorted turbine.
    rotor_average_mps: Vec<f64>,
    op: Vec<OperatingPoint>,
    /// Each turbine's wake prepared for flow sampling (rotor-mean TI).
    full_v: Vec<PreparedVelocity>,
    full_d: Vec<PreparedDeflection>,
    /// Per sorted source, the state its wake-added TI takes on the flow grid (the induction
    /// the flow solver sheds the wake with), from [`Self::solve_for_sampling`].
    full_sources: Vec<WakeSource>,
    /// Per sorted source, the `cc` model's flow-sampling state (empty for other models).
    cc_flow: Vec<cc_flow::CcFlowSource>,
    /// Per sorted source, the vortices the flow solver sheds on the flow grid (GCH transverse
    /// velocities; empty without them), from [`Self::solve_for_sampling`].
    flow_vortices: Vec<VortexSource>,
    prep_v: Vec<PreparedVelocity>,
    prep_d: Vec<PreparedDeflection>,
    slices: Vec<Option<VelocitySlice>>,
    delta_m: Vec<f64>,
    grid_dy_m: Vec<f64>,
    grid_dz_m: Vec<f64>,
    /// Every rotor point's offset from the wake centre (lateral, vertical), for a
    /// non-separable grid.
    point_dy_m: Vec<f64>,
    point_dz_m: Vec<f64>,
    fractions: Vec<f64>,
    /// Largest lateral offset of a rotor point from its hub, per sorted turbine.
    half_width_m: Vec<f64>,
    /// The cubature grid's normalised point weights (sum n²); unused on the turbine grid.
    point_weight: Vec<f64>,
    /// The rotor points' offsets from the hub (lateral, vertical; m) and their largest
    /// lateral one, for rotors of diameter `offsets_diameter_m` (NaN: none yet).
    point_offset_m: Vec<(f64, f64)>,
    offsets_half_width_m: f64,
    offsets_diameter_m: f64,
    // GCH state (empty when every GCH term is off).
    /// Spanwise and vertical velocity summed over each sorted turbine's rotor points (GCH uses
    /// them only as rotor means).
    v_sum_mps: Vec<f64>,
    w_sum_mps: Vec<f64>,
    /// Free-stream shear du/dz per sorted turbine × rotor point.
    dudz_per_s: Vec<f64>,
    /// The vortices' decay coefficient 4ν/U∞ per sorted turbine × rotor point, for the mixing
    /// length of a source of diameter `decay_diameter_m` (recomputed when a source's differs).
    decay_coefficient: Vec<f64>,
    decay_diameter_m: f64,
    /// Each sorted turbine's own vortices' spanwise speeds per unit circulation over its
    /// points, for its wake-added yaw (empty without secondary steering).
    own_vortex_shape: Vec<gch::OwnVortexShape>,
    /// Each sorted turbine's [`gch::shear_speed_ratios`] at the current conditions (empty
    /// when every GCH term is off).
    shear_speed_ratios: Vec<[f64; 2]>,
    /// Every rotor's points form the n×n grid [`Vortices::rotor_sums_grid`] takes (the
    /// lateral offset per column, the height and shear per row), at the current conditions.
    gch_grid_rows: bool,
    /// FLORIS's `x_i` as numpy computes it (the mean of the rotor points' x'), per sorted
    /// turbine: the transverse velocities' `dx ≥ 0` mask is taken against it.
    x_mean_m: Vec<f64>,
    /// FLORIS's `Uinf`: the mean free-stream speed over every rotor point.
    u_inf_mps: f64,
    /// The yaw the deflection model sees (set-point plus wake-added yaw), per sorted turbine.
    effective_yaw_rad: Vec<f64>,
    /// The solver arrays hold a solve at the current conditions (for the wake centres).
    solved: bool,
    /// Checkpoints of the solve for the `*_reusing_prefix` methods.
    checkpoints: prefix::Checkpoints,
    /// Power set-points and AWC settings beside yaw (`setpoints`).
    extra: setpoints::ExtraSetpoints,
    /// Heterogeneous inflow map and its multiplier row (`inflow`).
    inflow: Option<(std::sync::Arc<crate::flow::HeterogeneousInflow>, usize)>,
    // Empirical Gauss state (`empirical_gauss`; zeros and empty for the other models).
    /// The tilt each sorted turbine's wake sees (rad).
    tilt_rad: Vec<f64>,
    /// Each sorted turbine's wake-induced mixing as its wake was shed (FLORIS's `mixing_i`).
    wake_mixing: Vec<f64>,
    /// FLORIS's `mixing_factor`, n×n: entry `j·n + i` is sorted turbine i's contribution to
    /// sorted turbine j's mixing.
    mixing_factor: Vec<f64>,
    /// `cc`'s wake amplitudes (FLORIS's `Ctmp`): source m's C at every rotor point, index
    /// `m · n·np + point`; empty for the other models.
    cc_amplitude: Vec<f64>,
    /// `cc`: the upstream sources whose Λ term is not exactly 0 for the current source
    /// (capacity n, refilled per source).
    cc_active: Vec<usize>,
    /// `cc`: each sorted turbine's width constants per rotor point (n·np), a bound on its σ̃²
    /// over the rotors it reaches and whether its TI is the same at every point, stored at its
    /// turn; scratch per point for Λ and per distinct source TI for σ̃ and C's width term.
    cc_source: Vec<crate::wake::velocity::cc::CcSource>,
    /// `cc`: the same at each turbine's turn, kept for its own amplitudes; with its number of
    /// distinct point TIs then, its `ct·cos γ`, and which of its amplitudes on each rotor are
    /// computed (n·n: source-major).
    cc_own: Vec<crate::wake::velocity::cc::CcSource>,
    cc_own_nq: Vec<usize>,
    cc_ct_cos_yaw: Vec<f64>,
    cc_done: Vec<bool>,
    cc_width2_max: Vec<f64>,
    cc_uniform: Vec<bool>,
    cc_lambda: Vec<f64>,
    cc_sigma: Vec<f64>,
    cc_width_term: Vec<f64>,
    /// `turbopark`: how far laterally from its hub each sorted source's wake can reach a
    /// rotor (less that rotor's radius), set at its turn.
    turbopark_reach_m: Vec<f64>,
    /// `turbopark`: the sources within reach of the current rotor (a prefix of n slots).
    turbopark_near: Vec<usize>,
    /// `turbopark`: the sources done so far as (y′, sorted index), ordered by y′ (capacity
    /// n), and the largest of their reaches (NaN: one has no bound).
    turbopark_by_y: Vec<(f64, usize)>,
    turbopark_reach_max_m: f64,
    /// `turbopark`: each sorted source's σ constants per rotor point (n·np), set at its turn
    /// (its Ct and TI are final then); empty for the other models.
    turbopark_width: Vec<crate::wake::velocity::turbopark::TurbOParkWidth>,
}

/// `ln(1e12)`: a wake whose deficit is below 1e-12 of the free stream at every point of a
/// rotor is skipped for that rotor. That changes speeds by < 1e-12 relative (the parity
/// target is 1e-6), never crosses the 0.05 m/s overlap threshold, and so never changes TI.
const LN_INV_SKIP_TOLERANCE: f64 = 27.631021115928547;

impl FarmEvaluator {
    /// Prepares an evaluator for `farm` under `model`. Call [`Self::set_conditions`] next.
    pub fn new(farm: &Farm, model: &FarmModel) -> Result<Self> {
        model.validate()?;
        if model.is_empirical_gauss() {
            // The family's wakes take the turbine's tilt: its `ref_tilt` unless a floating
            // tilt table corrects it (FLORIS reads `ref_tilt` from every turbine file).
            for k in 0..farm.len() {
                let t = farm.turbine(k);
                if t.tilt_correction.is_none() && t.ref_tilt_deg.is_none() {
                    return Err(FlorisError::InvalidValue {
                        field: format!("turbine[{k}].power_thrust_table.ref_tilt"),
                        value: f64::NAN,
                        reason: "missing: the empirical_gauss models need the turbine's tilt",
                    });
                }
            }
        }
        let n = farm.len();
        let np = model.turbine_grid_points * model.turbine_grid_points;
        let gch_len = if model.gch.any() { n * np } else { 0 };
        let dummy = WakeSource {
            rotor_diameter_m: 1.0,
            thrust_coefficient: 0.5,
            axial_induction: 0.1,
            yaw_rad: 0.0,
            turbulence_intensity: 0.1,
            ambient_turbulence_intensity: 0.1,
            hub_height_m: 1.0,
            tilt_rad: 0.0,
            wake_induced_mixing: 0.0,
        };
        Ok(Self {
            farm: farm.clone(),
            model: *model,
            n_points: np,
            conditions: None,
            reference_wind_height_m: farm.mean_hub_height_m(),
            centre_m: (0.0, 0.0),
            rotation: (1.0, 0.0),
            order: (0..n).collect(),
            position: (0..n).collect(),
            x_m: vec![0.0; n],
            y_m: vec![0.0; n],
            hub_m: vec![0.0; n],
            diameter_m: vec![0.0; n],
            point_y_m: vec![0.0; n * np],
            point_z_m: vec![0.0; n * np],
            u_initial_mps: vec![0.0; n * np],
            wake_mps: vec![0.0; n * np],
            u_mps: vec![0.0; n * np],
            ti: vec![0.0; n * np],
            ct: vec![0.0; n],
            ai: vec![0.0; n],
            yaw_rad: vec![0.0; n],
            ti_mean: vec![0.0; n],
            rotor_average_mps: vec![0.0; n],
            op: vec![
                OperatingPoint {
                    thrust_coefficient: 0.0,
                    axial_induction: 0.0,
                    rotor_effective_velocity_mps: 0.0,
                    power_w: 0.0,
                };
                n
            ],
            full_v: vec![model.wake.velocity.prepare(&dummy); n],
            full_d: vec![model.wake.deflection.prepare(&dummy); n],
            full_sources: Vec::new(),
            cc_flow: Vec::new(),
            flow_vortices: Vec::new(),
            prep_v: vec![model.wake.velocity.prepare(&dummy); np],
            prep_d: vec![model.wake.deflection.prepare(&dummy); np],
            slices: vec![None; np],
            delta_m: vec![0.0; np],
            grid_dy_m: vec![0.0; model.turbine_grid_points],
            grid_dz_m: vec![0.0; model.turbine_grid_points],
            point_dy_m: vec![0.0; np],
            point_dz_m: vec![0.0; np],
            fractions: vec![0.0; np],
            half_width_m: vec![0.0; n],
            point_weight: vec![1.0; np],
            point_offset_m: vec![(0.0, 0.0); np],
            offsets_half_width_m: 0.0,
            offsets_diameter_m: f64::NAN,
            v_sum_mps: vec![0.0; if gch_len > 0 { n } else { 0 }],
            w_sum_mps: vec![0.0; if gch_len > 0 { n } else { 0 }],
            dudz_per_s: vec![0.0; gch_len],
            decay_coefficient: vec![0.0; gch_len],
            decay_diameter_m: f64::NAN,
            own_vortex_shape: vec![
                gch::OwnVortexShape::default();
                if model.gch.secondary_steering { n } else { 0 }
            ],
            shear_speed_ratios: vec![[1.0; 2]; if model.gch.any() { n } else { 0 }],
            gch_grid_rows: false,
            x_mean_m: vec![0.0; n],
            u_inf_mps: 0.0,
            effective_yaw_rad: vec![0.0; n],
            solved: false,
            checkpoints: prefix::Checkpoints::new(n, 2 * np + if gch_len > 0 { 2 } else { 0 }),
            extra: setpoints::ExtraSetpoints::new(
                n,
                farm.turbine_types()
                    .iter()
                    .any(|t| t.operation_model.depends_on_ti()),
            ),
            inflow: None,
            tilt_rad: vec![0.0; n],
            wake_mixing: vec![0.0; n],
            mixing_factor: vec![0.0; if model.is_empirical_gauss() { n * n } else { 0 }],
            cc_amplitude: match model.wake.velocity.solver_kind() {
                SolverKind::Cc => vec![0.0; n * n * np],
                _ => Vec::new(),
            },
            cc_active: Vec::with_capacity(n),
            cc_source: match model.wake.velocity {
                crate::wake::velocity::VelocityModel::Cc(m) => {
                    vec![m.source(0.5, 0.1, 1.0); n * np]
                }
                _ => Vec::new(),
            },
            cc_own: match model.wake.velocity {
                crate::wake::velocity::VelocityModel::Cc(m) => {
                    vec![m.source(0.5, 0.1, 1.0); n * np]
                }
                _ => Vec::new(),
            },
            cc_own_nq: vec![1; n],
            cc_ct_cos_yaw: vec![0.0; n],
            cc_done: match model.wake.velocity.solver_kind() {
                SolverKind::Cc => vec![false; n * n],
                _ => Vec::new(),
            },
            cc_width2_max: vec![0.0; n],
            cc_uniform: vec![true; n],
            cc_lambda: vec![0.0; np],
            cc_sigma: vec![0.0; np],
            cc_width_term: vec![0.0; np],
            turbopark_reach_m: vec![f64::NAN; n],
            turbopark_near: vec![0; n],
            turbopark_by_y: Vec::with_capacity(n),
            turbopark_reach_max_m: f64::NAN,
            turbopark_width: match model.wake.velocity {
                VelocityModel::Turbopark(m) => {
                    vec![m.width(0.5, 0.1, 1.0); n * np]
                }
                _ => Vec::new(),
            },
        })
    }

    /// The farm being evaluated.
    pub fn farm(&self) -> &Farm {
        &self.farm
    }

    /// The model in use.
    pub fn model(&self) -> &FarmModel {
        &self.model
    }

    /// The conditions last set, if any.
    pub fn conditions(&self) -> Option<&FlowConditions> {
        self.conditions.as_ref()
    }

    /// Sets the inflow: rotation, sorting, rotor points and sheared inflow, once per condition.
    pub fn set_conditions(&mut self, conditions: &FlowConditions) -> Result<()> {
        conditions.validate_for(self.model.takes_wind_veer())?;
        let farm = &self.farm;
        let n = farm.len();
        let np = self.n_points;
        let z_ref = conditions
            .reference_wind_height_m
            .unwrap_or_else(|| farm.mean_hub_height_m());
        self.reference_wind_height_m = z_ref;

        let (xs, ys) = (farm.layout_x_m(), farm.layout_y_m());
        let bbox_mid = |v: &[f64]| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo + hi) / 2.0
        };
        let (xc, yc) = (bbox_mid(xs), bbox_mid(ys));
        let theta = (conditions.wind_direction_deg - 270.0)
            .rem_euclid(360.0)
            .to_radians();
        let (s, c) = theta.sin_cos();
        self.centre_m = (xc, yc);
        self.rotation = (c, s);

        let mut rotated: Vec<(f64, f64)> = Vec::with_capacity(n);
        for k in 0..n {
            let (dx, dy) = (xs[k] - xc, ys[k] - yc);
            rotated.push((dx * c - dy * s + xc, dx * s + dy * c + yc));
        }
        // Stable sort by x': FLORIS's argsort; ties (same x') do not interact.
        self.order.clear();
        self.order.extend(0..n);
        self.order
            .sort_by(|&a, &b| rotated[a].0.total_cmp(&rotated[b].0));

        for (i, &k) in self.order.iter().enumerate() {
            self.position[k] = i;
            let t = farm.turbine(k);
            self.x_m[i] = rotated[k].0;
            self.y_m[i] = rotated[k].1;
            self.hub_m[i] = t.hub_height_m;
            self.diameter_m[i] = t.rotor_diameter_m;
            let d = t.rotor_diameter_m;
            // The rotor points' heights depend on the hub height and diameter alone (one
            // power per point otherwise, a tenth of a rotor-grid solve for the cheap models).
            let same_heights_as_previous = i > 0
                && self.hub_m[i - 1].to_bits() == t.hub_height_m.to_bits()
                && self.diameter_m[i - 1].to_bits() == d.to_bits();
            // The points' offsets from the hub depend on the diameter alone (a cubature point
            // costs a sine and a cosine): computed again only where it changes.
            if d.to_bits() != self.offsets_diameter_m.to_bits() {
                self.offsets_half_width_m = rotor_offsets(
                    &self.model,
                    d,
                    &mut self.point_offset_m,
                    &mut self.point_weight,
                );
                self.offsets_diameter_m = d;
            }
            self.half_width_m[i] = self.offsets_half_width_m;
            for (q, &(dy, dz)) in self.point_offset_m.iter().enumerate() {
                let p = i * np + q;
                self.point_y_m[p] = rotated[k].1 + dy;
                self.point_z_m[p] = t.hub_height_m + dz;
                if same_heights_as_previous {
                    // The same point heights as the turbine before: the same inflow.
                    self.u_initial_mps[p] = self.u_initial_mps[p - np];
                    if !self.dudz_per_s.is_empty() {
                        self.dudz_per_s[p] = self.dudz_per_s[p - np];
                    }
                    continue;
                }
                self.u_initial_mps[p] = conditions.speed_at_height_mps(self.point_z_m[p], z_ref);
                if !self.dudz_per_s.is_empty() {
                    self.dudz_per_s[p] = conditions.shear_at_height_per_s(self.point_z_m[p], z_ref);
                }
            }
            if !self.shear_speed_ratios.is_empty() {
                self.shear_speed_ratios[i] = if same_heights_as_previous {
                    self.shear_speed_ratios[i - 1]
                } else {
                    gch::shear_speed_ratios(d, t.hub_height_m, conditions.wind_shear)
                };
            }
            if !self.own_vortex_shape.is_empty() {
                self.own_vortex_shape[i] = if same_heights_as_previous {
                    self.own_vortex_shape[i - 1]
                } else {
                    let points = self.point_offset_m.iter();
                    let points = points.map(|&(dy, dz)| (dy, t.hub_height_m + dz));
                    gch::OwnVortexShape::new(d, t.hub_height_m, points)
                };
            }
            self.x_mean_m[i] = numpy_mean_of_copies(self.x_m[i], np);
        }
        self.apply_heterogeneous_inflow();
        self.model
            .wake
            .deflection
            .set_wind_veer_deg(conditions.wind_veer_deg);
        self.model
            .wake
            .velocity
            .set_wind_veer_deg(conditions.wind_veer_deg);
        self.u_inf_mps = self.u_initial_mps.iter().sum::<f64>() / self.u_initial_mps.len() as f64;
        self.decay_diameter_m = f64::NAN;
        self.gch_grid_rows = self.rotor_points_in_grid_rows();
        self.conditions = Some(*conditions);
        self.solved = false;
        self.checkpoints.reset();
        Ok(())
    }

    fn check_yaw(&self, yaw_deg: &[f64]) -> Result<()> {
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
                && self.position[k] + 1 == self.farm.len());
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

    fn current_conditions(&self) -> Result<FlowConditions> {
        self.conditions.ok_or_else(|| FlorisError::InvalidValue {
            field: "conditions".into(),
            value: f64::NAN,
            reason: "call set_conditions before evaluating",
        })
    }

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

    /// Sum of the turbine powers in input order, as FLORIS's farm power is.
    fn farm_power_sum_w(&self) -> f64 {
        (0..self.farm.len())
            .map(|k| self.op[self.position[k]].power_w)
            .sum()
    }

    /// The cubic mean of sorted turbine `i`'s rotor-point speeds.
    #[inline]
    fn cubic_mean(&self, i: usize) -> f64 {
        let np = self.n_points;
        let pts = &self.u_mps[i * np..(i + 1) * np];
        (pts.iter().map(|u| u * u * u).sum::<f64>() / np as f64).cbrt()
    }

    /// The rotor speed (m/s) FLORIS's power takes for turbine `k` (input order) at the last
    /// solve: the cubic mean of its rotor points on either grid (FLORIS 4.7's
    /// `get_turbine_powers` does not pass the cubature weights), so on the turbine grid it is
    /// the rotor average itself.
    pub(crate) fn power_speed_mps(&self, k: usize) -> f64 {
        let i = self.position[k];
        match self.model.grid {
            RotorGrid::Turbine => self.rotor_average_mps[i],
            _ => self.cubic_mean(i),
        }
    }

    /// FLORIS's rotor average: the cubic mean on the turbine grid, the weighted simple mean
    /// (`simple-cubature`) on the cubature grid.
    #[inline]
    fn rotor_average(&self, i: usize) -> f64 {
        let np = self.n_points;
        let pts = &self.u_mps[i * np..(i + 1) * np];
        match self.model.grid {
            RotorGrid::Turbine => self.cubic_mean(i),
            RotorGrid::Cubature => {
                pts.iter()
                    .zip(&self.point_weight)
                    .map(|(u, w)| u * w)
                    .sum::<f64>()
                    / np as f64
            }
        }
    }

    fn write_results(&self, yaw_deg: &[f64], out: &mut FarmResult) {
        let n = self.farm.len();
        out.turbines.resize(n, TurbineResult::default());
        for i in 0..n {
            let k = self.order[i];
            let op = &self.op[i];
            out.turbines[k] = TurbineResult {
                power_w: op.power_w,
                rotor_average_velocity_mps: self.rotor_average_mps[i],
                rotor_effective_velocity_mps: op.rotor_effective_velocity_mps,
                turbulence_intensity: self.ti_mean[i],
                thrust_coefficient: op.thrust_coefficient,
                axial_induction: op.axial_induction,
                yaw_deg: yaw_deg[k],
            };
        }
        // Sum in input order, as FLORIS's farm power does.
        out.farm_power_w = out.turbines.iter().map(|t| t.power_w).sum();
    }

    /// The wake source of sorted turbine `i` with turbulence intensity `ti`.
    #[inline]
    fn source(&self, i: usize, ti: f64, ambient_ti: f64) -> WakeSource {
        WakeSource {
            rotor_diameter_m: self.diameter_m[i],
            thrust_coefficient: self.ct[i],
            axial_induction: self.ai[i],
            yaw_rad: self.yaw_rad[i],
            turbulence_intensity: ti,
            ambient_turbulence_intensity: ambient_ti,
            hub_height_m: self.hub_m[i],
            tilt_rad: self.tilt_rad[i],
            wake_induced_mixing: self.wake_mixing[i],
        }
    }

    /// The wake source of sorted turbine `i` as the deflection model sees it: at its
    /// effective yaw (the set-point plus GCH's wake-added yaw).
    #[inline]
    fn deflection_source(&self, i: usize, ti: f64, ambient_ti: f64) -> WakeSource {
        WakeSource {
            yaw_rad: self.effective_yaw_rad[i],
            ..self.source(i, ti, ambient_ti)
        }
    }

    /// Sorted turbine `i` as a shedder of GCH vortices, at its operating point as it stands
    /// (see [`Self::gch_terms`] for `axial_induction` and `vortex_scale`).
    fn vortex_source(&self, i: usize, axial_induction: f64, vortex_scale: f64) -> VortexSource {
        VortexSource {
            rotor_diameter_m: self.diameter_m[i],
            hub_height_m: self.hub_m[i],
            // The circulation is linear in Ct and the scale a power of two: scaling Ct is
            // FLORIS's `scale * gamma(…)` to the bit.
            thrust_coefficient: vortex_scale * self.ct[i],
            axial_induction,
            tsr: self.farm.turbine(self.order[i]).tsr,
            rotor_average_velocity_mps: self.rotor_average_mps[i],
            u_inf_mps: self.u_inf_mps,
            shear_speed_ratios: self.shear_speed_ratios[i],
        }
    }

    /// Whether every rotor's points are an n×n grid in rows for [`Vortices::rotor_sums_grid`]:
    /// point `iy·n + iz` at its column's lateral offset and its row's height and shear (the
    /// turbine grid unless a heterogeneous inflow varies the shear across the rotor). The
    /// decay coefficients, a function of height and shear, then vary by row only.
    fn rotor_points_in_grid_rows(&self) -> bool {
        let (np, ng) = (self.n_points, self.model.turbine_grid_points);
        if self.dudz_per_s.is_empty() || ng * ng != np {
            return false;
        }
        (0..self.farm.len() * np).all(|p| {
            let (rotor, q) = (p / np * np, p % np);
            let (column, row) = (rotor + q / ng * ng, rotor + q % ng);
            self.point_y_m[p].to_bits() == self.point_y_m[column].to_bits()
                && self.point_z_m[p].to_bits() == self.point_z_m[row].to_bits()
                && self.dudz_per_s[p].to_bits() == self.dudz_per_s[row].to_bits()
        })
    }

    /// The GCH terms of sorted turbine `i` (input turbine `k` at `yaw_deg`), after its
    /// operating point is known: sets its effective yaw (secondary steering), adds its
    /// vortices' transverse velocities to the rotors after it, and returns the yaw-added
    /// mixing TI (0 when that term is off), which the caller adds to the rotor's TI.
    ///
    /// `axial_induction` is the induction the vortices take: the turbine's own in the
    /// sequential solver, its free-stream one in `cc_solver` (which evaluates it on the
    /// undisturbed flow). `vortex_scale` is FLORIS's `scale` on the top and bottom vortices'
    /// circulation: 1 in the sequential solver, 2 in `cc_solver`.
    fn gch_terms(
        &mut self,
        i: usize,
        yaw_deg: f64,
        axial_induction: f64,
        vortex_scale: f64,
    ) -> f64 {
        let np = self.n_points;
        let terms = self.model.gch;
        let vs = self.vortex_source(i, axial_induction, vortex_scale);
        let y_i = self.y_m[i];
        if terms.secondary_steering {
            let mean_v = self.v_sum_mps[i] / np as f64;
            let added_deg = gch::wake_added_yaw_deg(&vs, &self.own_vortex_shape[i], mean_v);
            // FLORIS adds degrees: effective_yaw = yaw + added.
            self.effective_yaw_rad[i] = (yaw_deg + added_deg).to_radians();
        }
        let (mut own_v, mut own_w) = (self.v_sum_mps[i], self.w_sum_mps[i]);
        if terms.transverse_velocities {
            let d = self.diameter_m[i];
            #[allow(
                clippy::float_cmp,
                reason = "a cache key: recompute unless the very same diameter"
            )]
            let other_diameter = d != self.decay_diameter_m;
            if other_diameter {
                let lambda = Vortices::mixing_lambda_m(d);
                for ((a, &z), &dudz) in self
                    .decay_coefficient
                    .iter_mut()
                    .zip(&self.point_z_m)
                    .zip(&self.dudz_per_s)
                {
                    *a = gch::decay_coefficient(z, dudz, lambda, self.u_inf_mps);
                }
                self.decay_diameter_m = d;
            }
            let vortices = Vortices::new(&vs, self.yaw_rad[i]);
            let layout = if self.gch_grid_rows {
                gch::RotorLayout::Grid(self.model.turbine_grid_points)
            } else {
                gch::RotorLayout::Points(np)
            };
            let (x_m, point_y_m, point_z_m, decay) = (
                &self.x_m,
                &self.point_y_m,
                &self.point_z_m,
                &self.decay_coefficient,
            );
            let rotors = |r: std::ops::Range<usize>| gch::GridRotors {
                x_m: &x_m[r.clone()],
                point_y_m: &point_y_m[r.start * np..r.end * np],
                point_z_m: &point_z_m[r.start * np..r.end * np],
                decay: &decay[r.start * np..r.end * np],
            };
            // FLORIS's `x_i`: the mean x′ of the rotor's points.
            let source = (self.x_mean_m[i], y_i);
            // This rotor's own points (dx = x' − mean x': 0 or one rounding either side, as in
            // FLORIS), for its mixing below, then every rotor after it.
            let (mut own_v_sum, mut own_w_sum) = ([own_v], [own_w]);
            vortices.add_sums(
                layout,
                source,
                &rotors(i..i + 1),
                &mut own_v_sum,
                &mut own_w_sum,
            );
            (own_v, own_w) = (own_v_sum[0], own_w_sum[0]);
            let n = self.farm.len();
            let (v_sum, w_sum) = (&mut self.v_sum_mps[i + 1..], &mut self.w_sum_mps[i + 1..]);
            vortices.add_sums(layout, source, &rotors(i + 1..n), v_sum, w_sum);
        }
        if terms.yaw_added_recovery {
            gch::yaw_added_mixing(
                self.rotor_average_mps[i],
                self.ti[i * np],
                own_v / np as f64,
                own_w / np as f64,
            )
        } else {
            0.0
        }
    }

    /// Sorted turbine `i`'s operating point from its inflow as it stands (final once every
    /// turbine upstream has shed its wake): yaw, rotor average, Ct, induction and power.
    fn operate_sorted(&mut self, i: usize, yaw_deg: &[f64], cond: &FlowConditions) {
        let k = self.order[i];
        self.yaw_rad[i] = yaw_deg[k].to_radians();
        self.rotor_average_mps[i] = self.rotor_average(i);
        let op =
            self.solver_operating_point(i, k, cond.air_density_kg_m3, cond.turbulence_intensity);
        self.ct[i] = op.thrust_coefficient;
        self.ai[i] = op.axial_induction;
        // The rotor's inflow is final now (only rotors upstream shed wakes onto it), so this
        // is also the turbine's reported operating point.
        self.op[i] = op;
        if self.model.grid == RotorGrid::Cubature {
            // FLORIS 4.7's `get_turbine_powers` does not pass the grid's averaging method:
            // on the cubature grid the power takes the plain cubic mean of the points, while
            // thrust, induction and the reported average take the cubature weights.
            let p = self.farm.turbine(k).operating_point(
                self.cubic_mean(i),
                self.yaw_rad[i],
                cond.air_density_kg_m3,
            );
            self.op[i].power_w = p.power_w;
            self.op[i].rotor_effective_velocity_mps = p.rotor_effective_velocity_mps;
        }
    }

    /// Combines one source's deficits, `self.fractions` × the free-stream speed, into rotor
    /// `row`'s wake deficits (the combination model) and speeds; returns how many of the points
    /// count as overlapped by it (FLORIS's overlap count, which scales the wake-added TI).
    #[inline]
    pub(crate) fn add_source_fractions(&mut self, row: std::ops::Range<usize>) -> usize {
        let combination = self.model.wake.combination;
        let mut overlap = 0usize;
        let rotor = self.wake_mps[row.clone()]
            .iter_mut()
            .zip(&mut self.u_mps[row.clone()])
            .zip(&self.u_initial_mps[row]);
        for (((w, u), &u0), &f) in rotor.zip(&self.fractions) {
            let deficit = f * u0;
            if turbulence::counts_as_overlap(deficit) {
                overlap += 1;
            }
            *w = combination.combine(*w, deficit);
            *u = u0 - *w;
        }
        overlap
    }

    /// How many of sorted turbine `i`'s rotor points need their own prepared wake: one when
    /// every point's TI is the same (the fast path), else one per point.
    #[inline]
    pub(crate) fn prepared_point_count(&self, i: usize) -> usize {
        let np = self.n_points;
        let ti_i = &self.ti[i * np..(i + 1) * np];
        #[allow(
            clippy::float_cmp,
            reason = "the fast path only where every point's TI is bit-identical"
        )]
        let uniform = ti_i.iter().all(|&t| t == ti_i[0]);
        if uniform { 1 } else { np }
    }

    /// A fresh solve of every turbine.
    fn solve(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        if self.model.is_empirical_gauss() {
            self.solve_empirical_gauss(yaw_deg, cond);
            return;
        }
        self.checkpoints.forget();
        // FLORIS picks the solver by the velocity model.
        match self.model.wake.velocity.solver_kind() {
            SolverKind::Sequential => {}
            SolverKind::Cc => return self.solve_cc(yaw_deg, cond),
            SolverKind::Turbopark => return self.solve_turbopark(yaw_deg, cond),
        }
        self.reset_rows(cond);
        self.solve_turbines_from(0, yaw_deg, cond, false);
    }

    /// A solve that restarts from the deepest saved state before the first changed turbine
    /// (see [`prefix`]) and saves the state where later calls will restart.
    fn solve_reusing_prefix(&mut self, yaw_deg: &[f64], cond: &FlowConditions) {
        if self.model.is_empirical_gauss() {
            // Its own solver keeps no checkpoints: a fresh solve (the same bits).
            self.solve_empirical_gauss(yaw_deg, cond);
            return;
        }
        if self.model.wake.velocity.solver_kind() != SolverKind::Sequential {
            // `cc` and `turbopark` keep no checkpoints: a full solve, the same bits.
            return self.solve(yaw_deg, cond);
        }
        let np = self.n_points;
        let start = self.checkpoints.restart_level(&self.order, yaw_deg);
        if start == 0 {
            self.reset_rows(cond);
        } else if start < self.farm.len() {
            let tail = start * np;
            let gch_tail = start.min(self.v_sum_mps.len());
            self.checkpoints.restore(
                start,
                &mut [
                    &mut self.wake_mps[tail..],
                    &mut self.ti[tail..],
                    &mut self.v_sum_mps[gch_tail..],
                    &mut self.w_sum_mps[gch_tail..],
                ],
            );
            // The speed is a function of the deficit (as the solve sets it), so it need not
            // be saved.
            for ((u, &u0), &w) in self.u_mps[start * np..]
                .iter_mut()
                .zip(&self.u_initial_mps[start * np..])
                .zip(&self.wake_mps[start * np..])
            {
                *u = u0 - w;
            }
        }
        self.solve_turbines_from(start, yaw_deg, cond, true);
        self.checkpoints.finished(start);
    }

    /// The state before any turbine has shed its wake.
    fn reset_rows(&mut self, cond: &FlowConditions) {
        self.wake_mps.fill(0.0);
        self.u_mps.copy_from_slice(&self.u_initial_mps);
        self.ti.fill(cond.turbulence_intensity);
        self.v_sum_mps.fill(0.0);
        self.w_sum_mps.fill(0.0);
    }

    /// The sequential solve of sorted turbines `start..` on the rows as they are; with
    /// `save_checkpoints`, the state is saved before each wanted level after `start`.
    fn solve_turbines_from(
        &mut self,
        start: usize,
        yaw_deg: &[f64],
        cond: &FlowConditions,
        save_checkpoints: bool,
    ) {
        let n = self.farm.len();
        let np = self.n_points;
        let ng = self.model.turbine_grid_points;
        let wake = self.model.wake;
        let ambient = cond.turbulence_intensity;
        let no_reach_m = wake.velocity.no_reach_within_m();
        let follows_deflection = wake.velocity.follows_deflection();
        let separable = self.model.grid == RotorGrid::Turbine;

        for i in start..n {
            if save_checkpoints && i > start && self.checkpoints.wants(i) {
                let gch_tail = i.min(self.v_sum_mps.len());
                self.checkpoints.save(
                    i,
                    &[
                        &self.wake_mps[i * np..],
                        &self.ti[i * np..],
                        &self.v_sum_mps[gch_tail..],
                        &self.w_sum_mps[gch_tail..],
                    ],
                );
            }
            let k = self.order[i];
            self.operate_sorted(i, yaw_deg, cond);
            // GCH: wake-added yaw, the vortices' transverse velocities downstream and the
            // yaw-added mixing, in `sequential_solver`'s order; `mixing_ti` is added to this
            // rotor's TI after the deflection model has taken it (FLORIS updates the TI array
            // between the two model calls).
            self.effective_yaw_rad[i] = self.yaw_rad[i];
            let mixing_ti = if self.model.gch.any() {
                self.gch_terms(i, yaw_deg[k], self.ai[i], 1.0)
            } else {
                0.0
            };
            let n_prep = self.prepared_point_count(i);
            // One prepared wake serves every point (np = 1 is uniform too).
            let uniform = n_prep == 1;
            // No rotor lies beyond the velocity model's downstream mask (the last sorted turbine
            // is the furthest downstream): this wake reaches nobody, nothing to prepare.
            let reaches_nobody = self.x_m[n - 1] <= self.x_m[i] + no_reach_m;
            if !reaches_nobody {
                for q in 0..n_prep {
                    let src = self.deflection_source(i, self.ti[i * np + q], ambient);
                    self.prep_d[q] = wake.deflection.prepare(&src);
                }
            }
            if mixing_ti != 0.0 {
                for t in &mut self.ti[i * np..(i + 1) * np] {
                    *t += gch::GCH_GAIN * mixing_ti;
                }
            }
            if reaches_nobody {
                continue;
            }
            for q in 0..n_prep {
                let src = self.source(i, self.ti[i * np + q], ambient);
                self.prep_v[q] = wake.velocity.prepare(&src);
            }
            let src_ambient = self.source(i, ambient, ambient);
            let (x_i, y_i, hub_i, d_i) =
                (self.x_m[i], self.y_m[i], self.hub_m[i], self.diameter_m[i]);
            // A bound on this wake's deflection anywhere over the farm, for the cheap skip test.
            let dx_last = self.x_m[n - 1] - x_i;
            let mut delta_bound = 0.0f64;
            for q in 0..n_prep {
                delta_bound =
                    delta_bound.max(wake.deflection.deflection_bound_m(&self.prep_d[q], dx_last));
            }

            for j in i + 1..n {
                let x_j = self.x_m[j];
                // The model's downstream mask (Gauss: FLORIS's `x > xR + 0.1`).
                if x_j <= x_i + no_reach_m {
                    continue;
                }
                let dx = x_j - x_i;
                // Cheap test first: the rotor lies laterally beyond the wake's reach even for the
                // largest deflection; it implies the exact test below.
                let nearest_bound = (self.y_m[j] - y_i).abs() - self.half_width_m[j] - delta_bound;
                if nearest_bound > 0.0
                    && (0..n_prep).all(|q| {
                        wake.velocity.negligible_at(
                            &self.prep_v[q],
                            dx,
                            nearest_bound,
                            LN_INV_SKIP_TOLERANCE,
                        )
                    })
                {
                    continue;
                }
                // One cross-section per distinct source TI (one when the TI is uniform).
                let mut reachable = false;
                for q in 0..n_prep {
                    let delta = if follows_deflection {
                        wake.deflection.deflection_m(&self.prep_d[q], dx)
                    } else {
                        0.0
                    };
                    self.delta_m[q] = delta;
                    self.slices[q] = wake.velocity.slice(&self.prep_v[q], dx);
                    let Some(slice) = self.slices[q] else {
                        continue;
                    };
                    // Nearest rotor point laterally: the hub's offset less the grid's half-width.
                    let nearest =
                        ((self.y_m[j] - y_i - delta).abs() - self.half_width_m[j]).max(0.0);
                    reachable |=
                        !wake
                            .velocity
                            .slice_negligible(&slice, nearest, LN_INV_SKIP_TOLERANCE);
                }
                if !reachable {
                    // Every deficit here is below 1e-12 of the free stream (see the constant).
                    continue;
                }
                // Rotor j's points.
                let row = j * np..(j + 1) * np;
                let (point_y_m, point_z_m) =
                    (&self.point_y_m[row.clone()], &self.point_z_m[row.clone()]);
                if uniform && separable {
                    // One cross-section for the whole rotor: evaluate it on the n×n grid.
                    if let Some(slice) = &self.slices[0] {
                        for (dy, &y) in self.grid_dy_m.iter_mut().zip(point_y_m.iter().step_by(ng))
                        {
                            *dy = y - y_i - self.delta_m[0];
                        }
                        for (dz, &z) in self.grid_dz_m.iter_mut().zip(&point_z_m[..ng]) {
                            *dz = z - hub_i;
                        }
                        wake.velocity.slice_fraction_grid(
                            slice,
                            &self.grid_dy_m,
                            &self.grid_dz_m,
                            &mut self.fractions,
                        );
                    } else {
                        self.fractions.fill(0.0);
                    }
                } else if uniform {
                    // One cross-section for every point of a non-separable grid: the model
                    // picked once for the rotor's points.
                    if let Some(slice) = &self.slices[0] {
                        for (dy, &y) in self.point_dy_m.iter_mut().zip(point_y_m) {
                            *dy = y - y_i - self.delta_m[0];
                        }
                        for (dz, &z) in self.point_dz_m.iter_mut().zip(point_z_m) {
                            *dz = z - hub_i;
                        }
                        wake.velocity.slice_fraction_points(
                            slice,
                            &self.point_dy_m,
                            &self.point_dz_m,
                            &mut self.fractions,
                        );
                    } else {
                        self.fractions.fill(0.0);
                    }
                } else {
                    // FLORIS's per-point TI: point p of this rotor sees the wake shaped by the
                    // source's TI at its own point p.
                    let points = point_y_m.iter().zip(point_z_m);
                    for (q, (f, (&y, &z))) in self.fractions.iter_mut().zip(points).enumerate() {
                        *f = match &self.slices[q] {
                            Some(slice) => wake.velocity.slice_fraction(
                                slice,
                                y - y_i - self.delta_m[q],
                                z - hub_i,
                            ),
                            None => 0.0,
                        };
                    }
                }
                let overlap = self.add_source_fractions(row.clone());
                if overlap > 0 && turbulence::within_downstream_reach(x_i, x_j, d_i) {
                    let added = turbulence::overlap_scaled(
                        overlap,
                        np,
                        wake.turbulence.added_ti(&src_ambient, dx),
                    );
                    let combined = turbulence::combine_with_ambient(added, ambient);
                    for (ti, &y) in self.ti[row.clone()]
                        .iter_mut()
                        .zip(&self.point_y_m[row.clone()])
                    {
                        if turbulence::within_lateral_reach(y_i - y, d_i) {
                            *ti = ti.max(combined);
                        }
                    }
                }
            }
        }
        // Rows before `start` are final and unchanged since they were last averaged.
        for i in start..n {
            self.ti_mean[i] = self.ti[i * np..(i + 1) * np].iter().sum::<f64>() / np as f64;
        }
        self.report_ti_dependent_points(start, cond.air_density_kg_m3);
        self.solved = true;
    }

    // ---- flow sampling (FLORIS's full_flow_sequential_solver semantics) ----

    /// Rotates a ground-frame point into the wind frame of the current conditions.
    pub fn to_wind_frame(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (xc, yc) = self.centre_m;
        let (c, s) = self.rotation;
        let (dx, dy) = (x_m - xc, y_m - yc);
        (dx * c - dy * s + xc, dx * s + dy * c + yc)
    }

    /// Rotates a wind-frame point back into the ground frame.
    pub fn to_ground_frame(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (xc, yc) = self.centre_m;
        let (c, s) = self.rotation;
        let (dx, dy) = (x_m - xc, y_m - yc);
        (dx * c + dy * s + xc, -dx * s + dy * c + yc)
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
            .position
            .get(k)
            .ok_or_else(|| FlorisError::InvalidValue {
                field: "turbine".into(),
                value: k as f64,
                reason: "index past the number of turbines",
            })?;
        crate::error::non_negative("distance_m", distance_m)?;
        if !self.solved {
            return Err(FlorisError::InvalidValue {
                field: "yaw_deg".into(),
                value: f64::NAN,
                reason: "no evaluation since set_conditions: evaluate before asking for wake centres",
            });
        }
        let src = WakeSource {
            wake_induced_mixing: self.full_flow_mixing(i),
            ..self.deflection_source(i, self.ti_mean[i], cond.turbulence_intensity)
        };
        Ok(self.model.wake.deflection_m(&src, distance_m))
    }

    /// The position of turbine `k` (input order) in the downstream order of the solve.
    pub(crate) fn sorted_position(&self, k: usize) -> usize {
        self.position[k]
    }

    /// Wind-frame speed at one wind-frame point after the last evaluation, skipping the wake of
    /// sorted turbine `skip` if given. `scratch` holds the `cc` model's amplitudes at the point
    /// (one allocation per sampling call, not per point).
    fn speed_wind_frame(
        &self,
        x_m: f64,
        y_m: f64,
        z_m: f64,
        skip: Option<usize>,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let cond = self.conditions.unwrap_or_default();
        let wake = self.model.wake;
        let u0 = cond.speed_at_height_mps(z_m, self.reference_wind_height_m)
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
        let dx = x_m - self.x_m[i];
        if dx <= wake.velocity.no_reach_within_m() {
            return None;
        }
        let (delta, delta_z) = if wake.velocity.follows_deflection() {
            (
                wake.deflection.deflection_m(&self.full_d[i], dx),
                wake.deflection.vertical_deflection_m(&self.full_d[i], dx),
            )
        } else {
            (0.0, 0.0)
        };
        Some(wake.velocity.deficit_fraction(
            &self.full_v[i],
            dx,
            y_m - self.y_m[i] - delta,
            z_m - self.hub_m[i] - delta_z,
        ))
    }

    /// The turbulence intensity at wind-frame point (x, y, z) after a sampling solve: FLORIS's
    /// flow-field TI (`sample_ti_at_points`). The ambient TI, raised by each source whose wake
    /// there is deep enough ([`turbulence::counts_as_overlap`] of its own deficit in the
    /// sequential solver, of the running `cc` sum in FLORIS's `full_flow_cc_solver`) and within
    /// the added TI's reach, to the largest of `sqrt(TI+² + TI∞²)`; the empirical Gauss flow
    /// solver keeps the ambient TI everywhere, as FLORIS's does.
    fn ti_wind_frame(&self, x_m: f64, y_m: f64, z_m: f64, scratch: &mut Vec<f64>) -> f64 {
        let cond = self.conditions.unwrap_or_default();
        let ambient = cond.turbulence_intensity;
        let wake = self.model.wake;
        if matches!(wake.velocity, VelocityModel::EmpiricalGauss(_)) {
            return ambient;
        }
        let u0 = cond.speed_at_height_mps(z_m, self.reference_wind_height_m)
            * self.speed_up_wind_frame(x_m, y_m, z_m);
        let mut ti = ambient;
        let mut add = |i: usize, wake_mps: f64| {
            // FLORIS's `x_i`: the mean x′ of the rotor's points.
            let (x_i, d_i) = (self.x_mean_m[i], self.diameter_m[i]);
            if turbulence::counts_as_overlap(wake_mps)
                && x_m > x_i
                && turbulence::within_lateral_reach(self.y_m[i] - y_m, d_i)
                && turbulence::within_downstream_reach(x_i, x_m, d_i)
            {
                let added = wake.turbulence.added_ti(&self.full_sources[i], x_m - x_i);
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

    /// The yaw (rad) the deflection model sees for each sorted turbine in FLORIS's flow-field
    /// solver, after a solve at `yaw_deg`: the set-point plus the wake-added yaw of the
    /// rotor's spanwise velocity as `full_flow_sequential_solver` reads it, the turbine grid's
    /// **final** `v` at the rotor (its `turbine_grid_flow_field.v_sorted`). The turbine solve
    /// takes `v` as it stands when it reaches the rotor (the vortices of the rotors before it);
    /// the final `v` also holds the rotor's own vortices (FLORIS's `dx ≥ 0` mask keeps them:
    /// `x′ − mean x′` is 0 or one rounding either side on the rotor's own points) and those of
    /// later rotors abreast. Without transverse velocities `v` is 0 at every rotor throughout
    /// and the turbine solve's effective yaw is the flow solver's.
    ///
    /// `shed` and `own` are [`Self::full_flow_vortex_sources`].
    fn full_flow_effective_yaw_rad(
        &self,
        yaw_deg: &[f64],
        shed: &[VortexSource],
        own: &[VortexSource],
    ) -> Vec<f64> {
        let terms = self.model.gch;
        if !(terms.secondary_steering && terms.transverse_velocities) {
            return self.effective_yaw_rad.clone();
        }
        let (n, np) = (self.farm.len(), self.n_points);
        let vortices: Vec<Vortices> = (0..n)
            .map(|s| Vortices::new(&shed[s], self.yaw_rad[s]))
            .collect();
        let mut decay = vec![0.0; np];
        (0..n)
            .map(|i| {
                let row = i * np..(i + 1) * np;
                // `v_sum_mps[i]` holds the vortices of the rotors before `i`; add the rest.
                let mut sum_v = self.v_sum_mps[i];
                for (s, vortices) in vortices.iter().enumerate().skip(i) {
                    let lambda = Vortices::mixing_lambda_m(self.diameter_m[s]);
                    for ((a, &z), &dudz) in decay
                        .iter_mut()
                        .zip(&self.point_z_m[row.clone()])
                        .zip(&self.dudz_per_s[row.clone()])
                    {
                        *a = gch::decay_coefficient(z, dudz, lambda, self.u_inf_mps);
                    }
                    sum_v += vortices
                        .rotor_sums(
                            self.x_m[i] - self.x_mean_m[s],
                            &self.point_y_m[row.clone()],
                            self.y_m[s],
                            &self.point_z_m[row.clone()],
                            &decay,
                        )
                        .0;
                }
                let shape = &self.own_vortex_shape[i];
                let added_deg = gch::wake_added_yaw_deg(&own[i], shape, sum_v / np as f64);
                // FLORIS adds degrees, as in the turbine solve.
                (yaw_deg[self.order[i]] + added_deg).to_radians()
            })
            .collect()
    }

    /// The GCH vortices of FLORIS's flow-field solver after a solve, per sorted turbine:
    /// `(shed, own)`, those each wake shed in the solve (they make the turbine grid's final
    /// spanwise velocity) and those of each rotor at its state after the solve (its wake-added
    /// yaw, and what it sheds on the flow grid). The same in the sequential solver; `cc`'s
    /// differ ([`Self::cc_flow_vortex_sources`]).
    fn full_flow_vortex_sources(&self) -> (Vec<VortexSource>, Vec<VortexSource>) {
        if self.model.wake.velocity.solver_kind() == SolverKind::Cc {
            return self.cc_flow_vortex_sources();
        }
        let sources: Vec<_> = (0..self.farm.len())
            .map(|s| self.vortex_source(s, self.ai[s], 1.0))
            .collect();
        (sources.clone(), sources)
    }

    /// Solves at `yaw_deg` and prepares every wake for flow sampling as FLORIS's flow-field
    /// solvers (`full_flow_*_solver`) do: the turbines solved on a 3×3 turbine grid whatever
    /// the input's solver grid (on another grid, a second solve), each wake shaped by the
    /// rotor-mean TI of its source (and, for the empirical Gauss family, the row **sum** of its
    /// mixing). The evaluator's own results stay those of its grid.
    ///
    /// `cc` samples through its own flow solver (the `cc_flow` submodule). `turbopark` is
    /// refused: its deficit exists only on the rotors its solver visits (an integral over each
    /// rotor; FLORIS has no flow-field solver for it either).
    fn solve_for_sampling(&mut self, yaw_deg: &[f64], cond: &FlowConditions) -> Result<()> {
        let velocity = self.model.wake.velocity;
        if velocity.solver_kind() == SolverKind::Turbopark {
            return Err(FlorisError::Unsupported {
                option: "wake.model_strings.velocity_model".into(),
                value: velocity.name().into(),
                hint: "flow sampling (points, planes, wake centres from the flow) has no form for turbopark, whose deficit is an integral over each rotor (FLORIS 4.7 has no flow solver for it either); turbine results are available",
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
            ev.inflow = self.inflow.clone();
            ev.extra = self.extra.clone();
            ev.set_conditions(cond)?;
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
                let ti = solved.ti_mean[i];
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
        self.flow_vortices = own;
        self.full_sources.clear();
        for (i, (source, v, d)) in prepared.into_iter().enumerate() {
            self.full_sources.push(source);
            self.full_v[i] = v;
            self.full_d[i] = d;
        }
        self.cc_flow.clear();
        for (i, (flow, d)) in cc_flow.into_iter().enumerate() {
            self.full_d[i] = wake.deflection.prepare(&d);
            // `full_flow_cc_solver`'s added TI takes the induction of this operating point.
            self.full_sources[i] = d;
            self.cc_flow.push(flow);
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

    /// The horizontal plane at `height_m` (FLORIS's `calculate_horizontal_plane`): a regular
    /// grid in the wind frame, by default over x' ∈ [min − 2D, max + 10D], y' ∈ [min − 2D,
    /// max + 2D] of the rotated layout (D the largest diameter). Every set-point but yaw at
    /// FLORIS's default (see [`Self::horizontal_plane_setpoints`]).
    pub fn horizontal_plane(
        &mut self,
        yaw_deg: &[f64],
        height_m: f64,
        resolution: (usize, usize),
        bounds_m: Option<((f64, f64), (f64, f64))>,
    ) -> Result<HorizontalPlane> {
        self.extra.clear();
        self.check_yaw(yaw_deg)?;
        self.horizontal_plane_loaded(yaw_deg, height_m, resolution, bounds_m)
    }

    /// [`Self::horizontal_plane`] at the set-points already loaded (yaw checked).
    pub(super) fn horizontal_plane_loaded(
        &mut self,
        yaw_deg: &[f64],
        height_m: f64,
        resolution: (usize, usize),
        bounds_m: Option<((f64, f64), (f64, f64))>,
    ) -> Result<HorizontalPlane> {
        for (field, r) in [
            ("x_resolution", resolution.0),
            ("y_resolution", resolution.1),
        ] {
            if r < 2 {
                return Err(FlorisError::InvalidValue {
                    field: field.into(),
                    value: r as f64,
                    reason: "must be >= 2",
                });
            }
        }
        let bounds = bounds_m.map_or((None, None), |(x, y)| (Some(x), Some(y)));
        let plane =
            self.flow_plane_loaded(yaw_deg, PlaneNormal::Z, height_m, resolution, bounds)?;
        Ok(HorizontalPlane {
            x_wind_m: plane.x1_m,
            y_wind_m: plane.x2_m,
            height_m,
            u_mps: plane.u_mps,
        })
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
            self.x_m[i] + distance_m,
            self.y_m[i],
            self.hub_m[i],
            self.diameter_m[i],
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
}

/// What flow sampling at points returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointQuantity {
    /// The streamwise speed (m/s), FLORIS's `sample_flow_at_points`.
    Speed,
    /// The turbulence intensity, FLORIS's `sample_ti_at_points`.
    TurbulenceIntensity,
}

/// A horizontal plane of streamwise speed, wind frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizontalPlane {
    /// Downstream coordinates x' (m).
    pub x_wind_m: Vec<f64>,
    /// Lateral coordinates y' (m).
    pub y_wind_m: Vec<f64>,
    /// Height of the plane.
    pub height_m: f64,
    /// Speed at (`x'[i]`, `y'[j]`) at index `i * y_wind_m.len() + j`.
    pub u_mps: Vec<f64>,
}

/// The rotor points' offsets (lateral, vertical; m) from the hub of a rotor of diameter `d_m`
/// under `model`'s grid, point p = iy·n + iz, into `offsets_m` (and, cubature grid, their
/// weights into `weights`); returns their largest lateral offset.
fn rotor_offsets(
    model: &FarmModel,
    d_m: f64,
    offsets_m: &mut [(f64, f64)],
    weights: &mut [f64],
) -> f64 {
    let ng = model.turbine_grid_points;
    let mut half_width_m = 0.0f64;
    for iy in 0..ng {
        for iz in 0..ng {
            let q = iy * ng + iz;
            offsets_m[q] = match model.grid {
                RotorGrid::Turbine => {
                    half_width_m = rotor_point_reach_m(d_m, ng);
                    (
                        rotor_point_offset_m(d_m, ng, iy),
                        rotor_point_offset_m(d_m, ng, iz),
                    )
                }
                RotorGrid::Cubature => {
                    let (dy, dz, w) =
                        cubature_point(d_m, ng, q).expect("n checked by FarmModel::validate");
                    weights[q] = w;
                    half_width_m = half_width_m.max(dy.abs());
                    (dy, dz)
                }
            };
        }
    }
    half_width_m
}

/// One-shot evaluation: `farm` under `model` and `conditions` at `yaw_deg`.
pub fn evaluate(
    farm: &Farm,
    model: &FarmModel,
    conditions: &FlowConditions,
    yaw_deg: &[f64],
) -> Result<FarmResult> {
    let mut ev = FarmEvaluator::new(farm, model)?;
    ev.set_conditions(conditions)?;
    let mut out = FarmResult::default();
    ev.evaluate(yaw_deg, &mut out)?;
    Ok(out)
}

/// Evaluates many conditions in parallel (rayon), the same yaw set-points for all. Results
/// in the order of `conditions`.
pub fn evaluate_many(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    yaw_deg: &[f64],
) -> Result<Vec<FarmResult>> {
    par_over_conditions(farm, model, conditions, |ev| {
        let mut out = FarmResult::default();
        ev.evaluate(yaw_deg, &mut out)?;
        Ok(out)
    })
}

/// Farm power (W) for many conditions in parallel, the same yaw set-points for all:
/// the allocation-light path for sweeps over wind roses.
pub fn farm_power_many(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    yaw_deg: &[f64],
) -> Result<Vec<f64>> {
    par_over_conditions(farm, model, conditions, |ev| ev.farm_power_w(yaw_deg))
}

/// Runs `work` on an evaluator set to each condition, in parallel (one evaluator clone per
/// rayon worker), results in the order of `conditions`.
fn par_over_conditions<T: Send>(
    farm: &Farm,
    model: &FarmModel,
    conditions: &[FlowConditions],
    work: impl Fn(&mut FarmEvaluator) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let template = FarmEvaluator::new(farm, model)?;
    conditions
        .par_iter()
        .map_init(
            || template.clone(),
            |ev, c| {
                ev.set_conditions(c)?;
                work(ev)
            },
        )
        .collect()
}

/// `numpy.mean` of `n` copies of `x`, bit for bit: numpy's pairwise summation (eight
/// accumulators up to 128 terms, halving above), then the division. FLORIS takes a turbine's
/// `x_i` as this mean of its rotor points' x', which can differ from x' by a rounding; the
/// transverse velocities' `dx >= 0` mask between turbines of equal x' depends on it.
pub(crate) fn numpy_mean_of_copies(x: f64, n: usize) -> f64 {
    fn pairwise(x: f64, n: usize) -> f64 {
        if n < 8 {
            let mut s = x;
            for _ in 1..n {
                s += x;
            }
            s
        } else if n <= 128 {
            let mut r = [x; 8];
            let mut i = 8;
            while i < n - n % 8 {
                for a in &mut r {
                    *a += x;
                }
                i += 8;
            }
            let mut s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
            for _ in n - n % 8..n {
                s += x;
            }
            s
        } else {
            let mut n2 = n / 2;
            n2 -= n2 % 8;
            pairwise(x, n2) + pairwise(x, n - n2)
        }
    }
    pairwise(x, n) / n as f64
}
