//! `Core`: one farm and wake model read by floris-core's FLORIS-YAML reader, evaluated over
//! arrays of conditions (FLORIS's `findex` axis) in parallel with the GIL released.
//!
//! The FLORIS-like behaviour (what `set()` keeps, array shapes, wind-data objects) is the
//! pure-Python `wakesteer.FlorisModel`; this type only evaluates.

use std::path::Path;
use std::sync::Arc;

use floris_core::flow::{HeterogeneousDirection, HeterogeneousInflow};
use floris_core::input::from_floris_yaml;
use floris_core::solver::Setpoints;
use floris_core::turbine::AwcMode;
use floris_core::{
    Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, PlaneNormal, PointQuantity,
};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::{Kind, RustError, detached};
use crate::pool;
use crate::view::count_solves;

/// A FLORIS v4 farm and wake model, prepared for evaluation (the Rust half of
/// `wakesteer.FlorisModel`).
#[pyclass(module = "wakesteer._wakesteer", frozen)]
#[derive(Clone)]
pub struct Core {
    pub(crate) farm: Farm,
    pub(crate) model: FarmModel,
    /// Air density, shear, veer and reference height of the input; speed, direction and TI
    /// are replaced per condition.
    pub(crate) base: FlowConditions,
    /// The conditions written in the input file.
    initial: Vec<FlowConditions>,
    /// FLORIS's `heterogeneous_inflow_config`: one multiplier row per findex, or one for all.
    pub(crate) inflow: Option<Arc<HeterogeneousInflow>>,
    /// wakesteer's `heterogeneous_inflow_config.wind_direction_offsets` (beyond FLORIS): one
    /// row per findex, or one for all.
    pub(crate) direction: Option<Arc<HeterogeneousDirection>>,
    name: String,
}

/// The row of a per-findex map (`rows` of them, named `key`) for findex `k` of `n_findex`:
/// FLORIS's one row per findex, or a single row for every findex.
fn findex_row(rows: usize, key: &str, k: usize, n_findex: usize) -> Result<usize, RustError> {
    if rows != 1 && rows != n_findex {
        return Err(RustError::new(
            Kind::Input,
            format!(
                "heterogeneous_inflow_config.{key} has {rows} rows, expected n_findex = {n_findex} (or 1 for every findex)"
            ),
        ));
    }
    Ok(if rows == 1 { 0 } else { k })
}

/// The flat contents of a contiguous 1-D array.
pub(crate) fn vec1(a: &PyReadonlyArray1<'_, f64>, name: &str) -> Result<Vec<f64>, RustError> {
    a.as_slice()
        .map(<[f64]>::to_vec)
        .map_err(|_| RustError::new(Kind::Input, format!("`{name}` must be a contiguous array")))
}

/// The rows of a contiguous 2-D array with `columns` columns.
fn vec2<T: numpy::Element + Copy>(
    a: &PyReadonlyArray2<'_, T>,
    name: &str,
    columns: usize,
) -> Result<(usize, Vec<T>), RustError> {
    let shape = a.shape();
    if shape[1] != columns {
        return Err(RustError::new(
            Kind::Input,
            format!(
                "`{name}` has {} columns, expected n_turbines = {columns}",
                shape[1]
            ),
        ));
    }
    let v = a
        .as_slice()
        .map(<[T]>::to_vec)
        .map_err(|_| RustError::new(Kind::Input, format!("`{name}` must be a contiguous array")))?;
    Ok((shape[0], v))
}

/// Turbine orders, one row of `columns` input indices per findex (numpy's `intp`), flat;
/// a negative entry is an error naming `name`. floris-core checks each row as it is used.
pub(crate) fn orders2(
    a: Option<&PyReadonlyArray2<'_, i64>>,
    name: &str,
    columns: usize,
    n_findex: usize,
) -> Result<Option<Vec<usize>>, RustError> {
    let Some(a) = a else {
        return Ok(None);
    };
    let (rows, v) = vec2(a, name, columns)?;
    if rows != n_findex {
        return Err(RustError::new(
            Kind::Input,
            format!("{name} has {rows} rows, expected n_findex = {n_findex}"),
        ));
    }
    let order = v
        .iter()
        .map(|&i| usize::try_from(i))
        .collect::<Result<Vec<usize>, _>>()
        .map_err(|_| RustError::new(Kind::Input, format!("{name} has a negative index")))?;
    Ok(Some(order))
}

impl Core {
    /// The conditions of FLORIS's findex axis: three equal-length lists on top of `base`.
    pub(crate) fn conditions(
        &self,
        wd: &[f64],
        ws: &[f64],
        ti: &[f64],
    ) -> Result<Vec<FlowConditions>, RustError> {
        if wd.len() != ws.len() || ti.len() != ws.len() {
            return Err(RustError::new(
                Kind::Input,
                format!(
                    "wind_directions ({}), wind_speeds ({}) and turbulence_intensities ({}) must have the same length",
                    wd.len(),
                    ws.len(),
                    ti.len()
                ),
            ));
        }
        if ws.is_empty() {
            return Err(RustError::new(
                Kind::Input,
                "wind_speeds is empty: at least one condition (findex) is needed",
            ));
        }
        let out: Vec<FlowConditions> = (0..ws.len())
            .map(|k| FlowConditions {
                wind_direction_deg: wd[k],
                wind_speed_mps: ws[k],
                turbulence_intensity: ti[k],
                ..self.base
            })
            .collect();
        // Wind veer is taken by the models that implement it (the empirical Gauss family).
        let veer = self.model.takes_wind_veer();
        for (k, c) in out.iter().enumerate() {
            c.validate_for(veer)
                .map_err(|e| with_findex(RustError::from(e), k))?;
        }
        Ok(out)
    }

    /// The heterogeneous inflow map's row for findex `k` of `n_findex`: FLORIS's one row per
    /// findex, or a single row for every findex.
    fn inflow_row(
        &self,
        k: usize,
        n_findex: usize,
    ) -> Result<Option<(Arc<HeterogeneousInflow>, usize)>, RustError> {
        let Some(map) = &self.inflow else {
            return Ok(None);
        };
        let row = findex_row(map.rows(), "speed_multipliers", k, n_findex)?;
        Ok(Some((map.clone(), row)))
    }

    /// The direction field's row for findex `k` of `n_findex`, as [`Self::inflow_row`].
    fn direction_row(
        &self,
        k: usize,
        n_findex: usize,
    ) -> Result<Option<(Arc<HeterogeneousDirection>, usize)>, RustError> {
        let Some(map) = &self.direction else {
            return Ok(None);
        };
        let row = findex_row(map.rows(), "wind_direction_offsets", k, n_findex)?;
        Ok(Some((map.clone(), row)))
    }

    /// Sets `ev` to findex `k` of `n_findex`: its heterogeneous inflow row, then its conditions,
    /// its turbines solved in `solve_order` when given (FLORIS's `sorted_coord_indices[k]`).
    fn set_findex(
        &self,
        ev: &mut FarmEvaluator,
        conditions: &FlowConditions,
        solve_order: Option<&[usize]>,
        k: usize,
        n_findex: usize,
    ) -> Result<(), RustError> {
        if self.inflow.is_some() {
            ev.set_heterogeneous_inflow(self.inflow_row(k, n_findex)?)?;
        }
        if self.direction.is_some() {
            ev.set_heterogeneous_direction(self.direction_row(k, n_findex)?)?;
        }
        ev.set_conditions_in_order(conditions, solve_order)?;
        Ok(())
    }

    /// Runs `work` on an evaluator set to each condition, in parallel on the package's pool;
    /// results in findex order.
    pub(crate) fn par_findex<T: Send>(
        &self,
        conditions: &[FlowConditions],
        work: impl Fn(&mut FarmEvaluator, usize) -> Result<T, RustError> + Sync,
    ) -> Result<Vec<T>, RustError> {
        self.par_findex_in_order(conditions, None, work)
    }

    /// [`Self::par_findex`] with each findex's turbines solved in its row of `solve_orders`
    /// (flat n_findex × n_turbines input indices; `None`: floris-core's default rule).
    pub(crate) fn par_findex_in_order<T: Send>(
        &self,
        conditions: &[FlowConditions],
        solve_orders: Option<&[usize]>,
        work: impl Fn(&mut FarmEvaluator, usize) -> Result<T, RustError> + Sync,
    ) -> Result<Vec<T>, RustError> {
        let nt = self.farm.len();
        let template = FarmEvaluator::new(&self.farm, &self.model)?;
        let n = conditions.len();
        // The maps' shapes are checked once, before the parallel loop.
        self.inflow_row(0, n)?;
        self.direction_row(0, n)?;
        pool::install(|| {
            (0..n)
                .into_par_iter()
                .map_init(
                    || template.clone(),
                    |ev, k| {
                        let order = solve_orders.map(|o| &o[k * nt..(k + 1) * nt]);
                        self.set_findex(ev, &conditions[k], order, k, n)
                            .map_err(|e| with_findex(e, k))?;
                        work(ev, k).map_err(|e| with_findex(e, k))
                    },
                )
                .collect()
        })
    }

    fn check_rows(&self, name: &str, n_findex: usize, rows: usize) -> Result<(), RustError> {
        if rows != n_findex {
            return Err(RustError::new(
                Kind::Input,
                format!("{name} has {rows} rows, expected n_findex = {n_findex}"),
            ));
        }
        Ok(())
    }

    fn check_yaw_rows(&self, n_findex: usize, rows: usize) -> Result<(), RustError> {
        self.check_rows("yaw_angles", n_findex, rows)
    }

    /// The optional n_findex × n_turbines set-point arrays of `run` and `sample_points`.
    fn setpoints_2d(
        &self,
        power: Option<&PyReadonlyArray2<'_, f64>>,
        helix: Option<&PyReadonlyArray2<'_, bool>>,
        amplitude: Option<&PyReadonlyArray2<'_, f64>>,
        n_findex: usize,
    ) -> Result<SetpointRows, RustError> {
        Ok(SetpointRows::new(
            self.setpoint_rows(power, "power_setpoints", n_findex)?,
            self.setpoint_rows(helix, "awc_modes", n_findex)?,
            self.setpoint_rows(amplitude, "awc_amplitudes", n_findex)?,
        ))
    }

    /// An optional n_findex × n_turbines set-point array, flat.
    fn setpoint_rows<T: numpy::Element + Copy>(
        &self,
        a: Option<&PyReadonlyArray2<'_, T>>,
        name: &str,
        n_findex: usize,
    ) -> Result<Option<Vec<T>>, RustError> {
        let Some(a) = a else {
            return Ok(None);
        };
        let (rows, v) = vec2(a, name, self.farm.len())?;
        self.check_rows(name, n_findex, rows)?;
        Ok(Some(v))
    }
}

/// Adds "(findex k)" to an error's message.
fn with_findex(e: RustError, k: usize) -> RustError {
    e.map_message(|m| format!("{m} (findex {k})"))
}

/// The set-points beside yaw of every findex, flat n_findex × n_turbines; `None` is FLORIS's
/// default for all (no derating, `baseline`, amplitude 0).
#[derive(Default)]
struct SetpointRows {
    power_w: Option<Vec<f64>>,
    awc_mode: Option<Vec<AwcMode>>,
    awc_amplitude_deg: Option<Vec<f64>>,
}

impl SetpointRows {
    fn new(
        power_w: Option<Vec<f64>>,
        helix: Option<Vec<bool>>,
        amplitude: Option<Vec<f64>>,
    ) -> Self {
        let awc_mode = helix.map(|h| {
            h.iter()
                .map(|&on| {
                    if on {
                        AwcMode::Helix
                    } else {
                        AwcMode::Baseline
                    }
                })
                .collect()
        });
        Self {
            power_w,
            awc_mode,
            awc_amplitude_deg: amplitude,
        }
    }

    /// Whether any is given (else the yaw-only methods run, FLORIS's defaults).
    fn any(&self) -> bool {
        self.power_w.is_some() || self.awc_mode.is_some() || self.awc_amplitude_deg.is_some()
    }

    /// Row `k` (of `nt` turbines) with its yaw row.
    fn at<'a>(&'a self, yaw_deg: &'a [f64], k: usize, nt: usize) -> Setpoints<'a> {
        let row = k * nt..(k + 1) * nt;
        Setpoints {
            yaw_deg,
            power_setpoint_w: self.power_w.as_ref().map(|p| &p[row.clone()]),
            awc_mode: self.awc_mode.as_ref().map(|m| &m[row.clone()]),
            awc_amplitude_deg: self.awc_amplitude_deg.as_ref().map(|a| &a[row]),
        }
    }
}

/// A floris-core set-point error with the Python argument's name (`power_setpoints`).
fn setpoint_error(e: floris_core::FlorisError) -> RustError {
    RustError::from(e).map_message(|m| m.replace("power_setpoint_w", "power_setpoints"))
}

/// A contiguous 1-D bool array's contents.
fn bools1(a: &PyReadonlyArray1<'_, bool>, name: &str) -> Result<Vec<bool>, RustError> {
    a.as_slice()
        .map(<[bool]>::to_vec)
        .map_err(|_| RustError::new(Kind::Input, format!("`{name}` must be a contiguous array")))
}

#[pymethods]
impl Core {
    /// Reads a FLORIS v4 input document (YAML or JSON text); turbine files are looked up
    /// relative to `dir`.
    #[new]
    fn new(py: Python<'_>, text: &str, dir: &str) -> PyResult<Self> {
        let text = text.to_owned();
        let dir = dir.to_owned();
        detached(py, move || -> Result<Self, RustError> {
            let case = from_floris_yaml(&text, Path::new(&dir))?;
            let base = case.conditions[0];
            Ok(Self {
                farm: case.farm,
                model: case.model,
                base,
                initial: case.conditions,
                inflow: case.heterogeneous_inflow,
                direction: case.heterogeneous_direction,
                name: case.name,
            })
        })
    }

    /// The input's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Number of turbines.
    #[getter]
    fn n_turbines(&self) -> usize {
        self.farm.len()
    }

    /// Turbine x (m, east), input order.
    #[getter]
    fn layout_x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.farm.layout_x_m())
    }

    /// Turbine y (m, north), input order.
    #[getter]
    fn layout_y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.farm.layout_y_m())
    }

    /// Hub height of each turbine (m).
    #[getter]
    fn hub_heights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = (0..self.farm.len())
            .map(|k| self.farm.turbine(k).hub_height_m)
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Rotor diameter of each turbine (m).
    #[getter]
    fn rotor_diameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = (0..self.farm.len())
            .map(|k| self.farm.turbine(k).rotor_diameter_m)
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// `turbine_type` name of each turbine.
    #[getter]
    fn turbine_names(&self) -> Vec<String> {
        (0..self.farm.len())
            .map(|k| self.farm.turbine(k).name.clone())
            .collect()
    }

    /// The reference wind height (m): the input's, or the mean hub height for FLORIS's −1.
    #[getter]
    fn reference_wind_height(&self) -> f64 {
        self.base
            .reference_wind_height_m
            .unwrap_or_else(|| self.farm.mean_hub_height_m())
    }

    /// Air density (kg/m³).
    #[getter]
    fn air_density(&self) -> f64 {
        self.base.air_density_kg_m3
    }

    /// Power-law shear exponent.
    #[getter]
    fn wind_shear(&self) -> f64 {
        self.base.wind_shear
    }

    /// Wind veer (deg).
    #[getter]
    fn wind_veer(&self) -> f64 {
        self.base.wind_veer_deg
    }

    /// n of the n×n rotor points.
    #[getter]
    fn turbine_grid_points(&self) -> usize {
        self.model.turbine_grid_points
    }

    /// FLORIS's `operation_model` string of each turbine (e.g. `cosine-loss`).
    #[getter]
    fn operation_models(&self) -> Vec<&'static str> {
        (0..self.farm.len())
            .map(|k| self.farm.turbine(k).operation_model.name())
            .collect()
    }

    /// Whether the input has a heterogeneous inflow map.
    #[getter]
    fn has_heterogeneous_inflow(&self) -> bool {
        self.inflow.is_some()
    }

    /// The wake model's name (e.g. `gauss/gauss/crespo_hernandez/sosfs`).
    #[getter]
    fn model_name(&self) -> String {
        self.model.wake.name()
    }

    /// The input file's conditions: (wind_directions, wind_speeds, turbulence_intensities).
    #[allow(clippy::type_complexity)]
    fn initial_conditions<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let col = |f: fn(&FlowConditions) -> f64| {
            PyArray1::from_vec(py, self.initial.iter().map(f).collect())
        };
        (
            col(|c| c.wind_direction_deg),
            col(|c| c.wind_speed_mps),
            col(|c| c.turbulence_intensity),
        )
    }

    /// Checks a set of conditions (equal lengths, each value valid), naming the findex.
    fn check_conditions(
        &self,
        py: Python<'_>,
        wind_directions: PyReadonlyArray1<'_, f64>,
        wind_speeds: PyReadonlyArray1<'_, f64>,
        turbulence_intensities: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let run = || -> Result<(), RustError> {
            self.conditions(
                &vec1(&wind_directions, "wind_directions")?,
                &vec1(&wind_speeds, "wind_speeds")?,
                &vec1(&turbulence_intensities, "turbulence_intensities")?,
            )
            .map(|_| ())
        };
        run().map_err(|e| e.into_py(py))
    }

    /// Solves every condition at its yaw row and, when given, its power set-points (W), AWC
    /// helix flags and AWC amplitudes (deg), each n_findex × n_turbines (`None`: FLORIS's
    /// defaults, the yaw-only fast path). Returns (powers W, rotor-average velocities, TIs,
    /// thrust coefficients, axial inductions), each n_findex × n_turbines. `solve_order`
    /// (n_findex × n_turbines input indices, FLORIS's `sorted_coord_indices`) orders the
    /// turbines abreast; `None`: floris-core's default rule.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    #[pyo3(signature = (wind_directions, wind_speeds, turbulence_intensities, yaw_angles, power_setpoints=None, awc_helix=None, awc_amplitudes=None, solve_order=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        wind_directions: PyReadonlyArray1<'py, f64>,
        wind_speeds: PyReadonlyArray1<'py, f64>,
        turbulence_intensities: PyReadonlyArray1<'py, f64>,
        yaw_angles: PyReadonlyArray2<'py, f64>,
        power_setpoints: Option<PyReadonlyArray2<'py, f64>>,
        awc_helix: Option<PyReadonlyArray2<'py, bool>>,
        awc_amplitudes: Option<PyReadonlyArray2<'py, f64>>,
        solve_order: Option<PyReadonlyArray2<'py, i64>>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let nt = self.farm.len();
        let inputs = || -> Result<_, RustError> {
            let conditions = self.conditions(
                &vec1(&wind_directions, "wind_directions")?,
                &vec1(&wind_speeds, "wind_speeds")?,
                &vec1(&turbulence_intensities, "turbulence_intensities")?,
            )?;
            let (rows, yaw) = vec2(&yaw_angles, "yaw_angles", nt)?;
            let n = conditions.len();
            self.check_yaw_rows(n, rows)?;
            let setpoints = self.setpoints_2d(
                power_setpoints.as_ref(),
                awc_helix.as_ref(),
                awc_amplitudes.as_ref(),
                n,
            )?;
            let order = orders2(solve_order.as_ref(), "solve_order", nt, n)?;
            Ok((conditions, yaw, setpoints, order))
        };
        let (conditions, yaw, setpoints, order) = inputs().map_err(|e| e.into_py(py))?;
        let n = conditions.len();
        let results = detached(py, || {
            self.par_findex_in_order(&conditions, order.as_deref(), |ev, k| {
                let mut out = FarmResult::default();
                let yaw_k = &yaw[k * nt..(k + 1) * nt];
                if setpoints.any() {
                    ev.evaluate_setpoints(&setpoints.at(yaw_k, k, nt), &mut out)
                        .map_err(setpoint_error)?;
                } else {
                    ev.evaluate(yaw_k, &mut out)?;
                }
                Ok(out)
            })
        })?;
        count_solves(n);
        let field = |f: fn(&floris_core::TurbineResult) -> f64| -> PyResult<_> {
            let v: Vec<f64> = results
                .iter()
                .flat_map(|r| r.turbines.iter().map(f))
                .collect();
            PyArray1::from_vec(py, v).reshape([n, nt])
        };
        Ok((
            field(|t| t.power_w)?,
            field(|t| t.rotor_average_velocity_mps)?,
            field(|t| t.turbulence_intensity)?,
            field(|t| t.thrust_coefficient)?,
            field(|t| t.axial_induction)?,
        ))
    }

    /// Streamwise speed at ground-frame points (x, y, z) for every condition at its set-points
    /// (as `run`): n_findex × n_points (FLORIS's `sample_flow_at_points`); with
    /// `turbulence_intensity` the flow field's TI there instead (FLORIS's
    /// `sample_ti_at_points`). `solve_order` as in `run`.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (wind_directions, wind_speeds, turbulence_intensities, yaw_angles, x, y, z, power_setpoints=None, awc_helix=None, awc_amplitudes=None, turbulence_intensity=false, solve_order=None))]
    fn sample_points<'py>(
        &self,
        py: Python<'py>,
        wind_directions: PyReadonlyArray1<'py, f64>,
        wind_speeds: PyReadonlyArray1<'py, f64>,
        turbulence_intensities: PyReadonlyArray1<'py, f64>,
        yaw_angles: PyReadonlyArray2<'py, f64>,
        x: PyReadonlyArray1<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
        z: PyReadonlyArray1<'py, f64>,
        power_setpoints: Option<PyReadonlyArray2<'py, f64>>,
        awc_helix: Option<PyReadonlyArray2<'py, bool>>,
        awc_amplitudes: Option<PyReadonlyArray2<'py, f64>>,
        turbulence_intensity: bool,
        solve_order: Option<PyReadonlyArray2<'py, i64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let nt = self.farm.len();
        let quantity = if turbulence_intensity {
            PointQuantity::TurbulenceIntensity
        } else {
            PointQuantity::Speed
        };
        let inputs = || -> Result<_, RustError> {
            let conditions = self.conditions(
                &vec1(&wind_directions, "wind_directions")?,
                &vec1(&wind_speeds, "wind_speeds")?,
                &vec1(&turbulence_intensities, "turbulence_intensities")?,
            )?;
            let (rows, yaw) = vec2(&yaw_angles, "yaw_angles", nt)?;
            self.check_yaw_rows(conditions.len(), rows)?;
            let (x, y, z) = (vec1(&x, "x")?, vec1(&y, "y")?, vec1(&z, "z")?);
            if x.len() != y.len() || x.len() != z.len() {
                return Err(RustError::new(
                    Kind::Input,
                    format!(
                        "x, y, and z must be the same size (got {}, {}, {})",
                        x.len(),
                        y.len(),
                        z.len()
                    ),
                ));
            }
            let points: Vec<[f64; 3]> = (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect();
            let setpoints = self.setpoints_2d(
                power_setpoints.as_ref(),
                awc_helix.as_ref(),
                awc_amplitudes.as_ref(),
                conditions.len(),
            )?;
            let order = orders2(solve_order.as_ref(), "solve_order", nt, conditions.len())?;
            Ok((conditions, yaw, points, setpoints, order))
        };
        let (conditions, yaw, points, setpoints, order) = inputs().map_err(|e| e.into_py(py))?;
        let (n, np) = (conditions.len(), points.len());
        let rows = detached(py, || {
            self.par_findex_in_order(&conditions, order.as_deref(), |ev, k| {
                let mut out = vec![0.0; np];
                let yaw_k = &yaw[k * nt..(k + 1) * nt];
                if setpoints.any() {
                    let at = setpoints.at(yaw_k, k, nt);
                    ev.sample_setpoints(&at, &points, quantity, &mut out)
                        .map_err(setpoint_error)?;
                } else {
                    ev.sample(yaw_k, &points, quantity, &mut out)?;
                }
                Ok(out)
            })
        })?;
        count_solves(n);
        PyArray1::from_vec(py, rows.concat()).reshape([n, np])
    }

    /// The plane normal to `normal` ("x", "y" or "z") at `coordinate` for one condition: a
    /// regular res1 × res2 grid in the wind frame (FLORIS's default for a bound not given).
    /// Returns (x ground, y ground, x1, x2, u, v, w), flat with index i·res2 + j: the ground
    /// frame's x, y of each point (horizontal planes; for the others the wind frame's x′, y′),
    /// the plane's own coordinates (wind frame), and the three speed components. `solve_order`
    /// (n_turbines input indices) as one row of `run`'s.
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    #[pyo3(signature = (wind_direction, wind_speed, turbulence_intensity, yaw_angles, normal, coordinate, res1, res2, bounds1=None, bounds2=None, findex=0, n_findex=1, power_setpoints=None, awc_helix=None, awc_amplitudes=None, solve_order=None))]
    fn flow_plane<'py>(
        &self,
        py: Python<'py>,
        wind_direction: f64,
        wind_speed: f64,
        turbulence_intensity: f64,
        yaw_angles: PyReadonlyArray1<'py, f64>,
        normal: &str,
        coordinate: f64,
        res1: usize,
        res2: usize,
        bounds1: Option<(f64, f64)>,
        bounds2: Option<(f64, f64)>,
        findex: usize,
        n_findex: usize,
        power_setpoints: Option<PyReadonlyArray1<'py, f64>>,
        awc_helix: Option<PyReadonlyArray1<'py, bool>>,
        awc_amplitudes: Option<PyReadonlyArray1<'py, f64>>,
        solve_order: Option<Vec<usize>>,
    ) -> PyResult<[Bound<'py, PyArray1<f64>>; 7]> {
        let nt = self.farm.len();
        let one_row = |v: Vec<f64>, name: &str| -> Result<Vec<f64>, RustError> {
            if v.len() != nt {
                return Err(RustError::new(
                    Kind::Input,
                    format!(
                        "`{name}` has {} entries, expected n_turbines = {nt}",
                        v.len()
                    ),
                ));
            }
            Ok(v)
        };
        let inputs = || -> Result<_, RustError> {
            let normal = match normal {
                "x" => PlaneNormal::X,
                "y" => PlaneNormal::Y,
                "z" => PlaneNormal::Z,
                other => {
                    return Err(RustError::new(
                        Kind::Input,
                        format!("normal_vector = {other:?}: expected \"x\", \"y\" or \"z\""),
                    ));
                }
            };
            let helix = awc_helix
                .as_ref()
                .map(|a| bools1(a, "awc_modes"))
                .transpose()?;
            if helix.as_ref().is_some_and(|h| h.len() != nt) {
                return Err(RustError::new(
                    Kind::Input,
                    format!("`awc_modes` must have n_turbines = {nt} entries"),
                ));
            }
            Ok((
                normal,
                one_row(vec1(&yaw_angles, "yaw_angles")?, "yaw_angles")?,
                SetpointRows::new(
                    power_setpoints
                        .as_ref()
                        .map(|a| one_row(vec1(a, "power_setpoints")?, "power_setpoints"))
                        .transpose()?,
                    helix,
                    awc_amplitudes
                        .as_ref()
                        .map(|a| one_row(vec1(a, "awc_amplitudes")?, "awc_amplitudes"))
                        .transpose()?,
                ),
            ))
        };
        let (normal, yaw, setpoints) = inputs().map_err(|e| e.into_py(py))?;
        let conditions = self
            .conditions(&[wind_direction], &[wind_speed], &[turbulence_intensity])
            .map_err(|e| e.into_py(py))?;
        let columns = detached(py, || -> Result<_, RustError> {
            let mut ev = FarmEvaluator::new(&self.farm, &self.model)?;
            self.set_findex(
                &mut ev,
                &conditions[0],
                solve_order.as_deref(),
                findex,
                n_findex,
            )?;
            let resolution = (res1, res2);
            let bounds = (bounds1, bounds2);
            count_solves(1);
            let plane = pool::install(|| {
                if setpoints.any() {
                    // One row: the findex's own set-points.
                    let at = setpoints.at(&yaw, 0, nt);
                    ev.flow_plane_setpoints(&at, normal, coordinate, resolution, bounds)
                        .map_err(setpoint_error)
                } else {
                    ev.flow_plane(&yaw, normal, coordinate, resolution, bounds)
                        .map_err(RustError::from)
                }
            })?;
            let (mut xg, mut yg, mut x1, mut x2) = (vec![], vec![], vec![], vec![]);
            for &a in &plane.x1_m {
                for &b in &plane.x2_m {
                    let (gx, gy) = match normal {
                        PlaneNormal::Z => ev.to_ground_frame(a, b),
                        PlaneNormal::X => (coordinate, a),
                        PlaneNormal::Y => (a, coordinate),
                    };
                    xg.push(gx);
                    yg.push(gy);
                    x1.push(a);
                    x2.push(b);
                }
            }
            Ok([xg, yg, x1, x2, plane.u_mps, plane.v_mps, plane.w_mps])
        })?;
        Ok(columns.map(|c| PyArray1::from_vec(py, c)))
    }
}

/// Wall time (s) of each of `repeats` solves of every condition, measured inside Rust (no
/// Python in the loop): the reference the benchmark compares `FlorisModel.run()` with.
#[pyfunction]
pub fn _time_run(
    py: Python<'_>,
    core: PyRef<'_, Core>,
    wind_directions: PyReadonlyArray1<'_, f64>,
    wind_speeds: PyReadonlyArray1<'_, f64>,
    turbulence_intensities: PyReadonlyArray1<'_, f64>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    let core: &Core = &core;
    let conditions = (|| {
        core.conditions(
            &vec1(&wind_directions, "wind_directions")?,
            &vec1(&wind_speeds, "wind_speeds")?,
            &vec1(&turbulence_intensities, "turbulence_intensities")?,
        )
    })()
    .map_err(|e| e.into_py(py))?;
    let yaw = vec![0.0; core.farm.len()];
    detached(py, || {
        (0..repeats)
            .map(|_| {
                let start = std::time::Instant::now();
                core.par_findex(&conditions, |ev, _| {
                    let mut out = FarmResult::default();
                    ev.evaluate(&yaw, &mut out)?;
                    Ok(out)
                })?;
                Ok(start.elapsed().as_secs_f64())
            })
            .collect::<Result<Vec<f64>, RustError>>()
    })
}
