//! The steady farm solver: FLORIS 4.7's solvers on its rotor grids, behind one evaluator.
//!
//! [`FarmEvaluator`] separates **conditions** from **set-points**. [`FarmEvaluator::set_conditions`]
//! rotates the layout into the wind frame (FLORIS's `rotate_coordinates_rel_west`, about the
//! centre of the layout's bounding box), sorts turbines upstream to downstream (turbines abreast
//! in input order, or in an order given: [`FarmEvaluator::set_conditions_in_order`]), places the
//! n×n rotor points and evaluates the sheared inflow at them. [`FarmEvaluator::evaluate`] then
//! costs only the wake solve and allocates nothing.
//!
//! FLORIS picks the solver by the velocity model ([`FarmModel::solver`]), and so do we:
//! `sequential_solver` for the independent wakes of the combination model (the `sequential`
//! submodule), `empirical_gauss_solver`, `cc_solver` and `turbopark_solver` for their models
//! (the submodules of those names). The sequential solve follows
//! `core/solver.py::sequential_solver` step by step, turbine by turbine in sorted order:
//!
//! 1. the turbine's rotor-average speed (cubic mean over its points) gives Ct·cos γ and the
//!    axial induction (the turbine's operation model);
//! 2. its wake's deflection and deficit are evaluated at every rotor point downstream and
//!    combined (the combination model, `sosfs` by default) into the wake field;
//! 3. the added TI, scaled by the fraction of a downstream rotor's points where this wake's
//!    deficit exceeds 0.05 m/s, raises that rotor's point TIs to `max(sqrt(TI+² + TI∞²), TI)`
//!    where the point is within 2 D laterally and 15 D downstream.
//!
//! With the Gauss-Curl Hybrid terms on, each turbine's turn also takes its wake-added yaw, adds
//! its vortices' transverse velocities to the rotors after it and its yaw-added mixing to its
//! own TI (the `gch_terms` submodule).
//!
//! A FLORIS detail kept on purpose: after the first turbine, FLORIS holds the TI **per rotor
//! point**, and when a turbine sheds its wake the TI of *its* point (iy, iz) sets the wake
//! expansion seen at point (iy, iz) of every downstream rotor (numpy broadcasting). We do the
//! same. The reported turbine TI is the mean over its points.
//!
//! Because the solve is sequential, the state before a sorted turbine depends only on the yaws
//! of the turbines before it. [`FarmEvaluator::farm_power_w_reusing_prefix`] and
//! [`FarmEvaluator::evaluate_reusing_prefix`] save that state and restart from it when only
//! downstream yaws changed (the `prefix` submodule), with the same bits as a fresh solve. The
//! solve is also a graph of wakes between rotors: [`FarmEvaluator::farm_power_w_reusing_wakes`]
//! and [`FarmEvaluator::evaluate_reusing_wakes`] keep it and re-solve only the turbines the
//! changed yaws reach, again the same bits (the `reach` submodule; what Serial-Refine and the
//! brute-force search run). The other solvers re-solve in full there.
//!
//! With a heterogeneous wind direction ([`FarmEvaluator::set_heterogeneous_direction`], beyond
//! FLORIS) the sequential solve carries each wake along the field's streamline from its rotor,
//! deficit and deflection in the wake's local frame (the `curved` submodule).
//!
//! The flow between the rotors (points, planes, wake centres from the flow) is sampled as
//! FLORIS's flow-field solvers do (the `sampling`, `planes` and `cc_flow` submodules); the
//! one-shot and parallel forms over many conditions are in the `batch` submodule.
//!
//! The evaluator's state is grouped by what sets it: the inflow and the sorted layout per
//! condition (`conditions`), the solve's values per rotor and point (`SolveState`), the
//! scratch of one wake (`Scratch`), the GCH terms' cached shapes and sums (`gch_terms`), the
//! wakes prepared for sampling (`sampling`) and each model's own solver state (`cc`,
//! `turbopark`, the empirical Gauss mixing).

mod batch;
mod cc;
mod cc_flow;
mod conditions;
mod curved;
mod empirical_gauss;
mod evaluate;
mod gch_terms;
mod model;
mod planes;
mod prefix;
mod reach;
mod sampling;
mod sequential;
mod setpoints;
mod turbopark;

pub use batch::{evaluate, evaluate_many, farm_power_many};
pub use conditions::SOLVE_ORDER_TOLERANCE_M;
pub use curved::STEPS_PER_DIAMETER;
pub use evaluate::{FarmResult, TurbineResult};
pub use model::FarmModel;
pub use planes::{FlowPlane, HorizontalPlane, PlaneBounds, PlaneNormal};
pub use sampling::PointQuantity;
pub use setpoints::Setpoints;

use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::FlowConditions;
use crate::turbine::OperatingPoint;
use crate::wake::WakeSource;
use crate::wake::deflection::{Deflection, PreparedDeflection};
use crate::wake::velocity::{PreparedVelocity, VelocityDeficit, VelocitySlice};

/// A farm prepared for fast repeated evaluation. See the module documentation.
#[derive(Debug, Clone)]
pub struct FarmEvaluator {
    farm: Farm,
    model: FarmModel,
    /// Rotor points per turbine, n².
    n_points: usize,
    /// The conditions, the frame and the free stream at the rotor points.
    inflow: conditions::Inflow,
    /// The turbines and their rotor points in the wind frame, sorted downstream.
    layout: conditions::Layout,
    /// The solve's values per sorted turbine and rotor point.
    state: SolveState,
    /// One wake's prepared forms and its deficit fractions on one rotor.
    scratch: Scratch,
    /// The GCH terms' shapes per condition and sums per solve (empty when every term is off).
    gch: gch_terms::GchState,
    /// Every wake prepared for flow sampling, from [`Self::solve_for_sampling`].
    flow: sampling::FlowSources,
    /// Checkpoints of the solve for the `*_reusing_prefix` methods.
    checkpoints: prefix::Checkpoints,
    /// The wakes between the rotors for the `*_reusing_wakes` methods (empty until used).
    links: reach::WakeLinks,
    /// Power set-points and AWC settings beside yaw (`setpoints`).
    extra: setpoints::ExtraSetpoints,
    /// The empirical Gauss solver's FLORIS `mixing_factor`, n×n: entry `j·n + i` is sorted
    /// turbine i's contribution to sorted turbine j's mixing (empty for the other models).
    mixing_factor: Vec<f64>,
    /// `cc_solver`'s amplitudes and width constants (empty for the other models).
    cc: cc::CcState,
    /// `turbopark_solver`'s reaches and widths (empty for the other models).
    turbopark: turbopark::TurboparkState,
    /// A heterogeneous wind direction and the wakes' centrelines in it (`curved`).
    curved: curved::CurvedWakes,
}

/// The solve's values per sorted turbine (index i) and per rotor point (index `i·n² + q`).
#[derive(Debug, Clone)]
struct SolveState {
    /// Combined wake deficit per point (m/s).
    wake_mps: Vec<f64>,
    /// Streamwise speed per point (m/s).
    u_mps: Vec<f64>,
    /// Turbulence intensity per point.
    ti: Vec<f64>,
    /// Thrust coefficient and axial induction per turbine, as its wake takes them.
    ct: Vec<f64>,
    ai: Vec<f64>,
    /// Yaw set-point per turbine (rad).
    yaw_rad: Vec<f64>,
    /// The yaw the deflection model sees (set-point plus wake-added yaw), per turbine.
    effective_yaw_rad: Vec<f64>,
    /// Mean of the point TIs per turbine (the reported TI).
    ti_mean: Vec<f64>,
    /// The rotor average of the point speeds per turbine (the grid's averaging method).
    rotor_average_mps: Vec<f64>,
    /// Each turbine's reported operating point.
    op: Vec<OperatingPoint>,
    /// The tilt each turbine's wake sees (rad; empirical Gauss, 0 otherwise).
    tilt_rad: Vec<f64>,
    /// Each turbine's wake-induced mixing as its wake was shed (FLORIS's `mixing_i`;
    /// empirical Gauss, 0 otherwise).
    wake_mixing: Vec<f64>,
    /// The arrays hold a solve at the current conditions (for the wake centres).
    solved: bool,
}

impl SolveState {
    fn new(n: usize, np: usize) -> Self {
        Self {
            wake_mps: vec![0.0; n * np],
            u_mps: vec![0.0; n * np],
            ti: vec![0.0; n * np],
            ct: vec![0.0; n],
            ai: vec![0.0; n],
            yaw_rad: vec![0.0; n],
            effective_yaw_rad: vec![0.0; n],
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
            tilt_rad: vec![0.0; n],
            wake_mixing: vec![0.0; n],
            solved: false,
        }
    }
}

/// One source's wake as the solve evaluates it on one rotor: its prepared forms and
/// cross-sections per distinct point TI (one when the source's TI is uniform), the deflection
/// there, and the deficit fractions at the rotor's points.
#[derive(Debug, Clone)]
struct Scratch {
    prep_v: Vec<PreparedVelocity>,
    prep_d: Vec<PreparedDeflection>,
    slices: Vec<Option<VelocitySlice>>,
    delta_m: Vec<f64>,
    /// The rotor grid's lateral and vertical offsets from the wake centre (separable grid).
    grid_dy_m: Vec<f64>,
    grid_dz_m: Vec<f64>,
    /// Every rotor point's offset from the wake centre (lateral, vertical), for a
    /// non-separable grid.
    point_dy_m: Vec<f64>,
    point_dz_m: Vec<f64>,
    /// The deficit as a fraction of the free stream at each of the rotor's points.
    fractions: Vec<f64>,
}

impl Scratch {
    fn new(model: &FarmModel) -> Self {
        let ng = model.turbine_grid_points;
        let np = ng * ng;
        let placeholder = placeholder_source();
        Self {
            prep_v: vec![model.wake.velocity.prepare(&placeholder); np],
            prep_d: vec![model.wake.deflection.prepare(&placeholder); np],
            slices: vec![None; np],
            delta_m: vec![0.0; np],
            grid_dy_m: vec![0.0; ng],
            grid_dz_m: vec![0.0; ng],
            point_dy_m: vec![0.0; np],
            point_dz_m: vec![0.0; np],
            fractions: vec![0.0; np],
        }
    }
}

/// A wake source that fills the prepared-wake buffers until a solve sets them.
fn placeholder_source() -> WakeSource {
    WakeSource {
        rotor_diameter_m: 1.0,
        thrust_coefficient: 0.5,
        axial_induction: 0.1,
        yaw_rad: 0.0,
        turbulence_intensity: 0.1,
        ambient_turbulence_intensity: 0.1,
        hub_height_m: 1.0,
        tilt_rad: 0.0,
        wake_induced_mixing: 0.0,
    }
}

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
        let gch = gch_terms::GchState::new(model, n, np);
        Ok(Self {
            farm: farm.clone(),
            model: model.with_expansion_applied(),
            n_points: np,
            inflow: conditions::Inflow::new(farm, n * np, model.gch.any()),
            layout: conditions::Layout::new(n, np),
            state: SolveState::new(n, np),
            scratch: Scratch::new(model),
            checkpoints: prefix::Checkpoints::new(n, 2 * np + gch.checkpoint_floats()),
            links: reach::WakeLinks::default(),
            gch,
            flow: sampling::FlowSources::new(model, n),
            extra: setpoints::ExtraSetpoints::new(
                n,
                farm.turbine_types()
                    .iter()
                    .any(|t| t.operation_model.depends_on_ti()),
            ),
            mixing_factor: vec![0.0; if model.is_empirical_gauss() { n * n } else { 0 }],
            cc: cc::CcState::new(model, n, np),
            turbopark: turbopark::TurboparkState::new(model, n, np),
            curved: curved::CurvedWakes::default(),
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
        self.inflow.conditions.as_ref()
    }
}
