//! Yaw optimisation and yaw tables: floris-core's brute force and Serial-Refine over the
//! findex axis (one optimum per condition, in parallel), and its table builder.

use floris_core::optimize::{BruteForce, Method, SerialRefine, YawBounds, serial_refine_in_order};
use floris_core::table::{TableAxes, build_table};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::core::{Core, orders2, vec1};
use crate::errors::{Kind, RustError, detached};
use crate::pool;

/// The method and its settings, from the Python arguments.
#[allow(clippy::too_many_arguments)]
fn method(
    nt: usize,
    method: &str,
    lower: &[f64],
    upper: &[f64],
    ny_passes: Vec<usize>,
    step: f64,
    tie_rows: bool,
    refine_step: Option<f64>,
    wake_centre_distance: Option<f64>,
) -> Result<Method, RustError> {
    let bounds = match (lower.len(), upper.len()) {
        (1, 1) => YawBounds::Uniform([lower[0], upper[0]]),
        (a, b) if a == b && a == nt => {
            YawBounds::PerTurbine(lower.iter().zip(upper).map(|(&l, &u)| [l, u]).collect())
        }
        (a, b) => {
            return Err(RustError::new(
                Kind::Input,
                format!(
                    "minimum_yaw_angle ({a} values) and maximum_yaw_angle ({b} values) must be scalars or one per turbine ({nt})"
                ),
            ));
        }
    };
    Ok(match method {
        "serial-refine" => Method::SerialRefine(SerialRefine {
            bounds_deg: bounds,
            ny_passes,
            wake_centre_distance_m: wake_centre_distance,
        }),
        "brute-force" => Method::BruteForce(BruteForce {
            bounds_deg: bounds,
            step_deg: step,
            tie_rows,
            refine_step_deg: refine_step,
            wake_centre_distance_m: wake_centre_distance,
            ..BruteForce::default()
        }),
        other => {
            return Err(RustError::new(
                Kind::Input,
                format!("unknown method `{other}` (serial-refine or brute-force)"),
            ));
        }
    })
}

/// The yaw optimum of every condition. Returns (yaw n_findex × n_turbines, optimal farm
/// power, baseline farm power, wake centres n_findex × n_turbines, evaluations).
/// `solve_order` (n_findex × n_turbines, FLORIS's `sorted_coord_indices`) orders the turbines
/// abreast in every solve; `visiting_order` (the same shape, FLORIS's
/// `YawOptimizationSR.turbines_ordered_array_subset`) is the order Serial-Refine visits them
/// in. `None`: floris-core's default rules.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
#[pyfunction]
#[pyo3(signature = (core, wind_directions, wind_speeds, turbulence_intensities, method_name, minimum_yaw_angle, maximum_yaw_angle, ny_passes=vec![5, 4], step=1.0, tie_rows=false, refine_step=None, wake_centre_distance=None, solve_order=None, visiting_order=None))]
pub fn optimize_yaw<'py>(
    py: Python<'py>,
    core: PyRef<'py, Core>,
    wind_directions: PyReadonlyArray1<'py, f64>,
    wind_speeds: PyReadonlyArray1<'py, f64>,
    turbulence_intensities: PyReadonlyArray1<'py, f64>,
    method_name: &str,
    minimum_yaw_angle: PyReadonlyArray1<'py, f64>,
    maximum_yaw_angle: PyReadonlyArray1<'py, f64>,
    ny_passes: Vec<usize>,
    step: f64,
    tie_rows: bool,
    refine_step: Option<f64>,
    wake_centre_distance: Option<f64>,
    solve_order: Option<PyReadonlyArray2<'py, i64>>,
    visiting_order: Option<PyReadonlyArray2<'py, i64>>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<u64>>,
)> {
    let core: &Core = &core;
    let nt = core.farm.len();
    let inputs = || -> Result<_, RustError> {
        let conditions = core.conditions(
            &vec1(&wind_directions, "wind_directions")?,
            &vec1(&wind_speeds, "wind_speeds")?,
            &vec1(&turbulence_intensities, "turbulence_intensities")?,
        )?;
        let m = method(
            nt,
            method_name,
            &vec1(&minimum_yaw_angle, "minimum_yaw_angle")?,
            &vec1(&maximum_yaw_angle, "maximum_yaw_angle")?,
            ny_passes,
            step,
            tie_rows,
            refine_step,
            wake_centre_distance,
        )?;
        let n = conditions.len();
        let solve = orders2(solve_order.as_ref(), "solve_order", nt, n)?;
        let visit = orders2(visiting_order.as_ref(), "visiting_order", nt, n)?;
        if visit.is_some() && !matches!(m, Method::SerialRefine(_)) {
            return Err(RustError::new(
                Kind::Input,
                "visiting_order is Serial-Refine's: give it with method serial-refine only",
            ));
        }
        Ok((conditions, m, solve, visit))
    };
    let (conditions, m, solve, visit) = inputs().map_err(|e| e.into_py(py))?;
    let n = conditions.len();
    let optima = detached(py, || {
        core.par_findex_in_order(&conditions, solve.as_deref(), |ev, k| {
            Ok(match (&m, &visit) {
                (Method::SerialRefine(s), Some(v)) => {
                    serial_refine_in_order(ev, s, Some(&v[k * nt..(k + 1) * nt]))?
                }
                _ => m.optimize(ev)?,
            })
        })
    })?;
    crate::view::count_solves(optima.iter().map(|o| o.evaluations as usize).sum());
    let yaw: Vec<f64> = optima.iter().flat_map(|o| o.yaw_deg.clone()).collect();
    let centres: Vec<f64> = optima
        .iter()
        .flat_map(|o| o.wake_centre_m.clone())
        .collect();
    Ok((
        PyArray1::from_vec(py, yaw).reshape([n, nt])?,
        PyArray1::from_vec(py, optima.iter().map(|o| o.farm_power_w).collect()),
        PyArray1::from_vec(py, optima.iter().map(|o| o.baseline_farm_power_w).collect()),
        PyArray1::from_vec(py, centres).reshape([n, nt])?,
        PyArray1::from_vec(py, optima.iter().map(|o| o.evaluations).collect()),
    ))
}

/// A yaw table over directions × speeds × TIs (floris-core's `build_table`), as the JSON
/// text of docs/yaw-table-format.md.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (core, wind_directions, wind_speeds, turbulence_intensities, method_name, minimum_yaw_angle, maximum_yaw_angle, ny_passes=vec![5, 4], step=1.0, tie_rows=false, refine_step=None, wake_centre_distance=None))]
pub fn yaw_table(
    py: Python<'_>,
    core: PyRef<'_, Core>,
    wind_directions: PyReadonlyArray1<'_, f64>,
    wind_speeds: PyReadonlyArray1<'_, f64>,
    turbulence_intensities: PyReadonlyArray1<'_, f64>,
    method_name: &str,
    minimum_yaw_angle: PyReadonlyArray1<'_, f64>,
    maximum_yaw_angle: PyReadonlyArray1<'_, f64>,
    ny_passes: Vec<usize>,
    step: f64,
    tie_rows: bool,
    refine_step: Option<f64>,
    wake_centre_distance: Option<f64>,
) -> PyResult<String> {
    let core: &Core = &core;
    let nt = core.farm.len();
    if core.inflow.is_some() || core.direction.is_some() {
        // A table sweeps conditions the map has no multiplier rows for (as `wakesteer table`).
        return Err(RustError::new(
            Kind::Unsupported,
            "yaw_table with a heterogeneous_inflow_config is not supported: its multiplier (or direction offset) rows belong to the model's findex conditions",
        )
        .into_py(py));
    }
    let inputs = || -> Result<_, RustError> {
        let axes = TableAxes {
            wind_directions_deg: vec1(&wind_directions, "wind_directions")?,
            wind_speeds_mps: vec1(&wind_speeds, "wind_speeds")?,
            turbulence_intensities: vec1(&turbulence_intensities, "turbulence_intensities")?,
        };
        let m = method(
            nt,
            method_name,
            &vec1(&minimum_yaw_angle, "minimum_yaw_angle")?,
            &vec1(&maximum_yaw_angle, "maximum_yaw_angle")?,
            ny_passes,
            step,
            tie_rows,
            refine_step,
            wake_centre_distance,
        )?;
        Ok((axes, m))
    };
    let (axes, m) = inputs().map_err(|e| e.into_py(py))?;
    detached(py, || -> Result<String, RustError> {
        let table = pool::install(|| {
            build_table(&core.farm, &core.model, &core.base, &axes, &m, &|_, _| {})
        })?;
        Ok(table.to_json_string()?)
    })
}
