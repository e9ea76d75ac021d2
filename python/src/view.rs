//! What `wakesteer.FlorisModel.core` (the read-only view with FLORIS's attribute names) needs
//! from floris-core beyond a solve: the rotor grid's geometry per condition, the floating
//! tilt of the turbines, the wake models' default parameters, and a count of the solves done
//! in this process (which shows that a FLORIS tool given a wakesteer model solved with
//! wakesteer).

use std::sync::atomic::{AtomicU64, Ordering};

use floris_core::grid::{RotorGrid, cubature_point, rotor_point_offset_m};
use floris_core::wake::deflection::{gauss::GaussDeflection, jimenez::JimenezDeflection};
use floris_core::wake::turbulence::{
    crespo_hernandez::CrespoHernandez, wake_induced_mixing::WakeInducedMixing,
};
use floris_core::wake::velocity::{
    cc::CumulativeGaussCurlVelocityDeficit, gauss::GaussVelocityDeficit,
    jensen::JensenVelocityDeficit, turbopark::TurbOParkVelocityDeficit,
    turboparkgauss::TurboparkGaussVelocityDeficit,
};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::core::{Core, vec1};
use crate::errors::{Kind, RustError, detached};

/// Farm solves (one condition, one set of set-points) done in this process.
static SOLVES: AtomicU64 = AtomicU64::new(0);

/// Counts `n` farm solves.
pub(crate) fn count_solves(n: usize) {
    SOLVES.fetch_add(n as u64, Ordering::Relaxed);
}

/// The number of farm solves (one condition at one set of set-points, a flow sample or plane
/// included) wakesteer has done in this process.
#[pyfunction]
pub fn solve_count() -> u64 {
    SOLVES.load(Ordering::Relaxed)
}

/// Each turbine's hub in FLORIS's rotated (wind) frame for each wind direction: (x′, y′),
/// each n_findex × n_turbines, input order (FLORIS's `rotate_coordinates_rel_west`, about the
/// layout's bounding-box centre).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn wind_frame<'py>(
    py: Python<'py>,
    core: PyRef<'py, Core>,
    wind_directions: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    let core: &Core = &core;
    let wd = vec1(&wind_directions, "wind_directions").map_err(|e| e.into_py(py))?;
    let nt = core.farm.len();
    let rows = detached(py, || -> Result<Vec<Vec<(f64, f64)>>, RustError> {
        let mut ev = floris_core::FarmEvaluator::new(&core.farm, &core.model)?;
        wd.iter()
            .map(|&d| {
                let conditions = floris_core::FlowConditions {
                    wind_direction_deg: d,
                    ..core.base
                };
                ev.set_conditions(&conditions)?;
                Ok((0..nt)
                    .map(|k| ev.to_wind_frame(core.farm.layout_x_m()[k], core.farm.layout_y_m()[k]))
                    .collect())
            })
            .collect()
    })?;
    let n = wd.len();
    let x: Vec<f64> = rows.iter().flatten().map(|p| p.0).collect();
    let y: Vec<f64> = rows.iter().flatten().map(|p| p.1).collect();
    Ok((
        PyArray1::from_vec(py, x).reshape([n, nt])?,
        PyArray1::from_vec(py, y).reshape([n, nt])?,
    ))
}

/// Each turbine's rotor points as offsets (m) from its hub under the model's grid (FLORIS's
/// `TurbineGrid` or `TurbineCubatureGrid`): lateral and vertical, each n_turbines × n × n
/// (point p = i·n + j at [k, i, j]), and the cubature weights (n², normalised to sum to n²;
/// `None` on the turbine grid).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn rotor_offsets<'py>(
    py: Python<'py>,
    core: PyRef<'py, Core>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Option<Bound<'py, PyArray1<f64>>>,
)> {
    let n = core.model.turbine_grid_points;
    let mut dy = Vec::with_capacity(core.farm.len() * n * n);
    let mut dz = Vec::with_capacity(core.farm.len() * n * n);
    let mut weights = vec![0.0; n * n];
    for k in 0..core.farm.len() {
        let d = core.farm.turbine(k).rotor_diameter_m;
        for i in 0..n {
            for j in 0..n {
                let (a, b) = match core.model.grid {
                    RotorGrid::Turbine => {
                        (rotor_point_offset_m(d, n, i), rotor_point_offset_m(d, n, j))
                    }
                    RotorGrid::Cubature => {
                        let (a, b, w) = cubature_point(d, n, i * n + j).ok_or_else(|| {
                            RustError::new(
                                Kind::Input,
                                format!("solver.turbine_grid_points = {n}: must be in 1..=10 (turbine_cubature_grid)"),
                            )
                            .into_py(py)
                        })?;
                        weights[i * n + j] = w;
                        (a, b)
                    }
                    other => {
                        return Err(RustError::new(
                            Kind::Unsupported,
                            format!(
                                "the rotor points of solver.type = {} are not supported",
                                other.name()
                            ),
                        )
                        .into_py(py));
                    }
                };
                dy.push(a);
                dz.push(b);
            }
        }
    }
    let cubature = core.model.grid == RotorGrid::Cubature;
    Ok((
        PyArray1::from_vec(py, dy),
        PyArray1::from_vec(py, dz),
        cubature.then(|| PyArray1::from_vec(py, weights)),
    ))
}

/// The tilt (deg) of each turbine at the given rotor speeds (n_findex × n_turbines, input
/// order): its floating tilt table where it has one (`floating_tilt_table` with
/// `correct_cp_ct_for_tilt`), else its reference tilt (`power_thrust_table.ref_tilt`, 0 when
/// it has none) — FLORIS's `Farm.calculate_tilt_for_eff_velocities`.
#[pyfunction]
pub fn tilt_deg<'py>(
    py: Python<'py>,
    core: PyRef<'py, Core>,
    velocities: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let shape = velocities.shape();
    let nt = core.farm.len();
    if shape[1] != nt {
        return Err(RustError::new(
            Kind::Input,
            format!(
                "velocities have {} columns, expected n_turbines = {nt}",
                shape[1]
            ),
        )
        .into_py(py));
    }
    let v = velocities.as_array();
    let out: Vec<f64> = v
        .rows()
        .into_iter()
        .flat_map(|row| {
            row.iter()
                .enumerate()
                .map(|(k, &s)| {
                    let t = core.farm.turbine(k);
                    match &t.tilt_correction {
                        Some(c) => c.tilt_deg(s),
                        None => t.ref_tilt_deg.unwrap_or(0.0),
                    }
                })
                .collect::<Vec<_>>()
        })
        .collect();
    PyArray1::from_vec(py, out).reshape([shape[0], nt])
}

/// floris-core's default parameters of each wake model, as FLORIS's input sections
/// (`wake_velocity_parameters`, `wake_deflection_parameters`, `wake_turbulence_parameters`):
/// JSON text. The empirical Gauss blocks are left out (floris-core reads them but has no
/// serialiser for them; an absent block takes the same defaults).
#[pyfunction]
pub fn default_wake_parameters(py: Python<'_>) -> PyResult<String> {
    let value = || -> Result<serde_json::Value, serde_json::Error> {
        Ok(serde_json::json!({
            "wake_velocity_parameters": {
                "gauss": serde_json::to_value(GaussVelocityDeficit::default())?,
                "jensen": serde_json::to_value(JensenVelocityDeficit::default())?,
                "cc": serde_json::to_value(CumulativeGaussCurlVelocityDeficit::default())?,
                "turbopark": serde_json::to_value(TurbOParkVelocityDeficit::default())?,
                "turboparkgauss": serde_json::to_value(TurboparkGaussVelocityDeficit::default())?,
            },
            "wake_deflection_parameters": {
                "gauss": serde_json::to_value(GaussDeflection::default())?,
                "jimenez": serde_json::to_value(JimenezDeflection::default())?,
            },
            "wake_turbulence_parameters": {
                "crespo_hernandez": serde_json::to_value(CrespoHernandez::default())?,
                "wake_induced_mixing": serde_json::to_value(WakeInducedMixing::default())?,
            },
        }))
    };
    value().map(|v| v.to_string()).map_err(|e| {
        RustError::new(
            Kind::Internal,
            format!("cannot write the default parameters: {e}"),
        )
        .into_py(py)
    })
}
