//! Yaw optimisation: the yaw set-points that maximise farm power for one inflow condition.
//!
//! Two methods, one result type:
//!
//! - [`brute_force`]: every combination of a regular yaw grid, per turbine or with the rows of a
//!   regular farm tied together (as the paper does), in parallel with rayon; optionally refined
//!   on a finer grid around the coarse optimum.
//! - [`serial_refine()`]: FLORIS 4.7's `YawOptimizationSR` (Fleming et al. 2022), turbine by
//!   turbine from upstream to downstream, a few passes of shrinking grids — for large farms.
//!
//! Both maximise an [`Objective`]: the farm power, or (Serial-Refine) its expectation over an
//! uncertain wind direction ([`ExpectedPower`], [`serial_refine_expected`]: FLORIS's
//! `UncertainFlorisModel`). [`branch`] says when two set-points are mirror-image branches, and
//! [`brute_force_nearest`] finds the grid combination nearest a given one within a power floor;
//! the yaw-table builder uses both (`crate::table::build`).
//!
//! Both report the [`Optimum`]: yaw per turbine, baseline (zero-yaw) and optimal farm power,
//! the gain, and each turbine's wake centre a fixed distance downstream (3 D by default) from
//! the deflection model at the optimum.
//!
//! ```
//! use floris_core::optimize::{SerialRefine, serial_refine};
//! use floris_core::{Farm, FarmEvaluator, FarmModel, FlowConditions, library};
//!
//! let turbine = library::turbine("dtu_10MW")?;
//! let farm = Farm::new(vec![0.0, 7.0 * 178.3], vec![0.0, 0.0], turbine)?;
//! let mut ev = FarmEvaluator::new(&farm, &FarmModel::default())?;
//! ev.set_conditions(&FlowConditions::default())?;
//! let opt = serial_refine(&mut ev, &SerialRefine::default())?;
//! // Steering the front turbine's wake off the back one raises the farm's power.
//! assert!(opt.yaw_deg[0].abs() > 10.0 && opt.gain_pct > 0.0);
//! # Ok::<(), floris_core::FlorisError>(())
//! ```

pub mod branch;
pub mod brute;
pub mod objective;
pub mod rows;
pub mod serial_refine;

pub use brute::{BruteForce, brute_force, brute_force_nearest};
pub use objective::{ExpectedPower, Objective};
pub use rows::detect_rows;
pub use serial_refine::{
    SerialRefine, serial_refine, serial_refine_expected, serial_refine_in_order,
};

use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::solver::{FarmEvaluator, FarmResult};

/// Yaw bounds (degrees, FLORIS sign), the same for every turbine or one pair per turbine.
#[derive(Debug, Clone, PartialEq)]
pub enum YawBounds {
    /// `[lo, hi]` for every turbine.
    Uniform([f64; 2]),
    /// `[lo, hi]` of each turbine, input order.
    PerTurbine(Vec<[f64; 2]>),
}

impl Default for YawBounds {
    /// −40…40°, the paper's range.
    fn default() -> Self {
        Self::Uniform([-40.0, 40.0])
    }
}

impl YawBounds {
    /// One checked `[lo, hi]` per turbine: finite, `lo ≤ hi`, inside (−90, 90).
    pub fn per_turbine(&self, n_turbines: usize) -> Result<Vec<[f64; 2]>> {
        let pairs = match self {
            Self::Uniform(b) => vec![*b; n_turbines],
            Self::PerTurbine(v) => {
                if v.len() != n_turbines {
                    return Err(FlorisError::WrongLength {
                        field: "bounds_deg".into(),
                        expected: n_turbines,
                        got: v.len(),
                    });
                }
                v.clone()
            }
        };
        for (k, &[lo, hi]) in pairs.iter().enumerate() {
            for (end, value) in [("lo", lo), ("hi", hi)] {
                if !value.is_finite() || value.abs() >= 90.0 {
                    return Err(FlorisError::InvalidValue {
                        field: format!("bounds_deg[{k}].{end}"),
                        value,
                        reason: "must be finite, in (-90, 90)",
                    });
                }
            }
            if lo > hi {
                return Err(FlorisError::InvalidValue {
                    field: format!("bounds_deg[{k}].lo"),
                    value: lo,
                    reason: "lower bound above the upper bound",
                });
            }
        }
        Ok(pairs)
    }
}

/// The result of a yaw optimisation for one condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Optimum {
    /// Optimal yaw of each turbine (input order, FLORIS sign).
    pub yaw_deg: Vec<f64>,
    /// Farm power at zero yaw.
    pub baseline_farm_power_w: f64,
    /// Farm power at `yaw_deg`.
    pub farm_power_w: f64,
    /// `100 · (farm_power_w / baseline_farm_power_w − 1)`.
    pub gain_pct: f64,
    /// Wake-centre offset y' (m, turbine frame) of each turbine `wake_centre_distance_m`
    /// downstream, from the deflection model at the optimum.
    pub wake_centre_m: Vec<f64>,
    /// The downstream distance of `wake_centre_m`.
    pub wake_centre_distance_m: f64,
    /// How many farm evaluations the search made.
    pub evaluations: u64,
}

/// Where the wake centre is measured and held, in rotor diameters downstream: the paper's
/// lidar measurement distance (3 D). wake-dyn-sim's truth and the study's set-points use it.
pub const WAKE_CENTRE_DISTANCE_D: f64 = 3.0;

/// The default wake-centre distance: [`WAKE_CENTRE_DISTANCE_D`] rotor diameters of the largest
/// turbine.
pub fn default_wake_centre_distance_m(farm: &Farm) -> f64 {
    WAKE_CENTRE_DISTANCE_D
        * farm
            .turbine_types()
            .iter()
            .map(|t| t.rotor_diameter_m)
            .fold(0.0, f64::max)
}

/// Evaluates baseline and optimum on `ev` (conditions already set) and fills an [`Optimum`].
pub(crate) fn finish(
    ev: &mut FarmEvaluator,
    yaw_deg: Vec<f64>,
    wake_centre_distance_m: Option<f64>,
    evaluations: u64,
) -> Result<Optimum> {
    let n = ev.farm().len();
    let mut out = FarmResult::default();
    ev.evaluate(&vec![0.0; n], &mut out)?;
    let baseline_farm_power_w = out.farm_power_w;
    finish_with(
        ev,
        yaw_deg,
        baseline_farm_power_w,
        None,
        wake_centre_distance_m,
        evaluations,
    )
}

/// An [`Optimum`] with the objective's value at zero yaw given, and at `yaw_deg` given or (`None`)
/// the farm power there; the wake centres from `ev` (conditions set) at `yaw_deg`.
pub(crate) fn finish_with(
    ev: &mut FarmEvaluator,
    yaw_deg: Vec<f64>,
    baseline_farm_power_w: f64,
    farm_power_w: Option<f64>,
    wake_centre_distance_m: Option<f64>,
    evaluations: u64,
) -> Result<Optimum> {
    let distance_m = match wake_centre_distance_m {
        Some(d) => crate::error::positive("wake_centre_distance_m", d)?,
        None => default_wake_centre_distance_m(ev.farm()),
    };
    let mut out = FarmResult::default();
    ev.evaluate(&yaw_deg, &mut out)?;
    let farm_power_w = farm_power_w.unwrap_or(out.farm_power_w);
    let wake_centre_m = (0..yaw_deg.len())
        .map(|k| ev.wake_centre_from_model_m(k, distance_m))
        .collect::<Result<_>>()?;
    Ok(Optimum {
        yaw_deg,
        baseline_farm_power_w,
        farm_power_w,
        gain_pct: 100.0 * (farm_power_w / baseline_farm_power_w - 1.0),
        wake_centre_m,
        wake_centre_distance_m: distance_m,
        evaluations,
    })
}

/// A yaw-optimisation method with its settings.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// Exhaustive grid search ([`brute_force`]).
    BruteForce(BruteForce),
    /// FLORIS's Serial-Refine ([`serial_refine()`]).
    SerialRefine(SerialRefine),
}

impl Method {
    /// Runs the method on `ev`, whose conditions must be set.
    pub fn optimize(&self, ev: &mut FarmEvaluator) -> Result<Optimum> {
        match self {
            Self::BruteForce(b) => brute_force(ev, b),
            Self::SerialRefine(s) => serial_refine(ev, s),
        }
    }

    /// A short name for provenance records (`brute-force`, `serial-refine`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::BruteForce(_) => "brute-force",
            Self::SerialRefine(_) => "serial-refine",
        }
    }

    /// The method's yaw bounds.
    pub fn bounds_deg(&self) -> &YawBounds {
        match self {
            Self::BruteForce(b) => &b.bounds_deg,
            Self::SerialRefine(s) => &s.bounds_deg,
        }
    }

    /// The method's wake-centre distance (`None`: 3 D of the largest rotor).
    pub fn wake_centre_distance_m(&self) -> Option<f64> {
        match self {
            Self::BruteForce(b) => b.wake_centre_distance_m,
            Self::SerialRefine(s) => s.wake_centre_distance_m,
        }
    }
}
