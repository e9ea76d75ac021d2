//! The feedforward lookup table (docs/yaw-table-format.md): reading, validation and
//! allocation-free interpolation of yaw and desired wake centre over direction × speed × TI.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::angle::{wrap_180, wrap_360};
use crate::error::TableError;

/// The `format` string of a yaw table.
pub const TABLE_FORMAT: &str = "wakesteer-yaw-table";
/// The newest table version (the one floris-core writes).
pub const TABLE_VERSION: u64 = 2;
/// The table versions this reader understands: 1 (before `direction_std_deg`,
/// `continuity_tolerance_pct` and `node_method`) and 2.
pub const TABLE_VERSIONS: [u64; 2] = [1, 2];

/// A yaw table as written in the file (docs/yaw-table-format.md), before validation.
///
/// Build one in code to make a table without a file; [`YawTableFile::validate`] turns it into
/// a [`YawTable`]. Unknown keys are ignored, so `provenance` may hold anything.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YawTableFile {
    /// Must be [`TABLE_FORMAT`].
    pub format: String,
    /// One of [`TABLE_VERSIONS`].
    pub version: u64,
    /// Turbine names, in the order of the last index of `yaw_deg` and `wake_centre_m`.
    pub turbine_names: Vec<String>,
    /// Wind directions (meteorological, deg), strictly increasing in [0, 360).
    pub wind_directions_deg: Vec<f64>,
    /// Free-stream wind speeds (m/s), strictly increasing.
    pub wind_speeds_mps: Vec<f64>,
    /// Turbulence intensities (fraction), strictly increasing.
    pub turbulence_intensities: Vec<f64>,
    /// Downstream distance (m) at which `wake_centre_m` is given.
    pub wake_centre_distance_m: f64,
    /// `yaw_deg[i_wd][i_ws][i_ti][k]`: yaw of turbine k (FLORIS sign).
    pub yaw_deg: Vec<Vec<Vec<Vec<f64>>>>,
    /// `wake_centre_m[i_wd][i_ws][i_ti][k]`: desired lateral wake centre of turbine k (y', m).
    pub wake_centre_m: Vec<Vec<Vec<Vec<f64>>>>,
    /// Farm power at the optimum (W), `[i_wd][i_ws][i_ti]`; with `direction_std_deg` > 0 its
    /// expectation over the direction uncertainty.
    pub farm_power_w: Vec<Vec<Vec<f64>>>,
    /// Farm power at zero yaw (W), `[i_wd][i_ws][i_ti]` (an expectation as `farm_power_w`).
    pub baseline_farm_power_w: Vec<Vec<Vec<f64>>>,
    /// σ (deg) of the direction uncertainty the set-points are robust to; 0 when absent
    /// (version 1).
    #[serde(default)]
    pub direction_std_deg: f64,
    /// The tolerance (%) of a branch-consistent table; `None` for a per-node table or when
    /// absent (version 1).
    #[serde(default)]
    pub continuity_tolerance_pct: Option<f64>,
    /// `node_method[i_wd][i_ws][i_ti]`: what found each node's set-point, a label for people
    /// and diagnostics; absent in version 1.
    #[serde(default)]
    pub node_method: Option<Vec<Vec<Vec<String>>>>,
    /// Free-form information for people.
    #[serde(default)]
    pub provenance: serde_json::Value,
}

/// How the table is interpolated in turbulence intensity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TiInterpolation {
    /// Linear between the neighbouring nodes.
    #[default]
    Linear,
    /// The nearest node (the lower one at an exact midpoint).
    Nearest,
}

/// Atmospheric conditions at which the table is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// Wind direction, meteorological (deg); any value, wrapped to [0, 360).
    pub wind_direction_deg: f64,
    /// Wind speed (m/s).
    pub wind_speed_mps: f64,
    /// Turbulence intensity (fraction).
    pub turbulence_intensity: f64,
}

/// A validated yaw table, stored flat for fast lookup.
#[derive(Debug, Clone, PartialEq)]
pub struct YawTable {
    turbine_names: Vec<String>,
    wind_directions_deg: Vec<f64>,
    wind_speeds_mps: Vec<f64>,
    turbulence_intensities: Vec<f64>,
    /// True when the direction axis covers the circle, so the wrap gap last → first + 360° is
    /// interpolated across; false for a sector, whose outside takes the nearer edge.
    directions_periodic: bool,
    wake_centre_distance_m: f64,
    /// Flattened `[i_wd][i_ws][i_ti][k]`.
    yaw_deg: Vec<f64>,
    /// Flattened `[i_wd][i_ws][i_ti][k]`.
    wake_centre_m: Vec<f64>,
    /// Flattened `[i_wd][i_ws][i_ti]`.
    farm_power_w: Vec<f64>,
    /// Flattened `[i_wd][i_ws][i_ti]`.
    baseline_farm_power_w: Vec<f64>,
    direction_std_deg: f64,
    continuity_tolerance_pct: Option<f64>,
    /// Flattened `[i_wd][i_ws][i_ti]`, if the file has it.
    node_method: Option<Vec<String>>,
    /// `branch_switch[j]`: the set-points change branch between direction node j and the next
    /// (j + 1, or node 0 after the last on a full circle) in some (speed, TI) column.
    branch_switch: Vec<bool>,
    /// The `j` with `branch_switch[j]`, increasing.
    switch_intervals: Vec<usize>,
}

/// A sign change of one turbine's yaw between neighbouring nodes is a branch switch when at
/// least one of the two yaws is larger than this (deg) in magnitude (docs/yaw-table-format.md,
/// "Branches").
pub const SIGN_FLIP_MIN_DEG: f64 = 5.0;

/// Whether yaws `a` and `b` (deg) of one turbine are on different branches.
pub(crate) fn is_sign_flip(a: f64, b: f64) -> bool {
    a * b < 0.0 && a.abs().max(b.abs()) > SIGN_FLIP_MIN_DEG
}

/// The state of [`YawTable::interpolate_on_branch_into`]'s hysteresis: the side of a branch
/// switch the lookup holds while the direction is at it, and the last direction looked up.
/// Start from `BranchState::default()` (nothing held, no history).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BranchState {
    held: Option<HeldSide>,
    last_direction_deg: Option<f64>,
}

/// One side of a branch switch: the switch interval (its lower node's index) and whether the
/// upper node's values are held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HeldSide {
    interval: usize,
    upper: bool,
}

impl BranchState {
    /// The direction node whose values the lookup holds at a branch switch, if it holds one.
    pub fn held_node(&self, table: &YawTable) -> Option<usize> {
        self.held.map(|h| {
            if h.upper {
                table.upper_node(h.interval)
            } else {
                h.interval
            }
        })
    }
}

/// One axis' share of an interpolation: value = (1 − w)·node[lo] + w·node[hi].
#[derive(Debug, Clone, Copy, PartialEq)]
struct AxisWeight {
    lo: usize,
    hi: usize,
    w: f64,
}

impl YawTableFile {
    /// Parses a table from JSON text (no validation; see [`YawTableFile::validate`]).
    pub fn from_json_str(text: &str) -> Result<Self, TableError> {
        Ok(serde_json::from_str(text)?)
    }

    /// Checks every rule of docs/yaw-table-format.md and flattens the arrays.
    pub fn validate(self) -> Result<YawTable, TableError> {
        if self.format != TABLE_FORMAT {
            return Err(TableError::WrongFormat { found: self.format });
        }
        if !TABLE_VERSIONS.contains(&self.version) {
            return Err(TableError::WrongVersion {
                found: self.version,
            });
        }
        check_axis("wind_directions_deg", &self.wind_directions_deg)?;
        check_axis("wind_speeds_mps", &self.wind_speeds_mps)?;
        check_axis("turbulence_intensities", &self.turbulence_intensities)?;
        for (i, &d) in self.wind_directions_deg.iter().enumerate() {
            if !(0.0..360.0).contains(&d) {
                return Err(TableError::OutOfRange {
                    field: format!("wind_directions_deg[{i}]"),
                    value: d,
                    allowed: "0 <= direction < 360",
                });
            }
        }
        for (axis, values) in [
            ("wind_speeds_mps", &self.wind_speeds_mps),
            ("turbulence_intensities", &self.turbulence_intensities),
        ] {
            if let Some((i, &v)) = values.iter().enumerate().find(|(_, v)| **v < 0.0) {
                return Err(TableError::OutOfRange {
                    field: format!("{axis}[{i}]"),
                    value: v,
                    allowed: ">= 0",
                });
            }
        }
        if !self.wake_centre_distance_m.is_finite() {
            return Err(TableError::NonFinite {
                field: "wake_centre_distance_m".into(),
                value: self.wake_centre_distance_m,
            });
        }
        if self.wake_centre_distance_m <= 0.0 {
            return Err(TableError::OutOfRange {
                field: "wake_centre_distance_m".into(),
                value: self.wake_centre_distance_m,
                allowed: "> 0",
            });
        }
        check_finite(|| "direction_std_deg".into(), self.direction_std_deg)?;
        if self.direction_std_deg < 0.0 {
            return Err(TableError::OutOfRange {
                field: "direction_std_deg".into(),
                value: self.direction_std_deg,
                allowed: ">= 0",
            });
        }
        if let Some(t) = self.continuity_tolerance_pct {
            check_finite(|| "continuity_tolerance_pct".into(), t)?;
            if t < 0.0 {
                return Err(TableError::OutOfRange {
                    field: "continuity_tolerance_pct".into(),
                    value: t,
                    allowed: ">= 0",
                });
            }
        }
        if self.turbine_names.is_empty() {
            return Err(TableError::EmptyAxis {
                axis: "turbine_names",
            });
        }
        for (i, name) in self.turbine_names.iter().enumerate() {
            if self.turbine_names[..i].contains(name) {
                return Err(TableError::DuplicateTurbine { name: name.clone() });
            }
        }
        let dims = [
            self.wind_directions_deg.len(),
            self.wind_speeds_mps.len(),
            self.turbulence_intensities.len(),
        ];
        let n_turbines = self.turbine_names.len();
        let yaw_deg = flatten4("yaw_deg", &self.yaw_deg, dims, n_turbines)?;
        let wake_centre_m = flatten4("wake_centre_m", &self.wake_centre_m, dims, n_turbines)?;
        let farm_power_w = flatten3("farm_power_w", &self.farm_power_w, dims)?;
        let baseline_farm_power_w =
            flatten3("baseline_farm_power_w", &self.baseline_farm_power_w, dims)?;
        let node_method = match self.node_method {
            Some(m) => Some(flatten_labels("node_method", m, dims)?),
            None => None,
        };
        let directions_periodic = is_periodic(&self.wind_directions_deg);
        let branch_switch = branch_switches(&yaw_deg, dims, n_turbines, directions_periodic);
        let switch_intervals = switch_intervals(&branch_switch);
        Ok(YawTable {
            turbine_names: self.turbine_names,
            wind_directions_deg: self.wind_directions_deg,
            wind_speeds_mps: self.wind_speeds_mps,
            turbulence_intensities: self.turbulence_intensities,
            directions_periodic,
            wake_centre_distance_m: self.wake_centre_distance_m,
            yaw_deg,
            wake_centre_m,
            farm_power_w,
            baseline_farm_power_w,
            direction_std_deg: self.direction_std_deg,
            continuity_tolerance_pct: self.continuity_tolerance_pct,
            node_method,
            branch_switch,
            switch_intervals,
        })
    }
}

/// Per direction interval (node j → the next), whether some (speed, TI) column's set-points
/// change branch across it; the last interval is the wrap to node 0 on a full circle, never a
/// switch on a sector.
fn branch_switches(
    yaw_deg: &[f64],
    dims: [usize; 3],
    n_turbines: usize,
    periodic: bool,
) -> Vec<bool> {
    let [nd, ns, nt] = dims;
    let column = ns * nt * n_turbines;
    (0..nd)
        .map(|j| {
            let next = if j + 1 < nd {
                j + 1
            } else if periodic && nd > 1 {
                0
            } else {
                return false;
            };
            let (a, b) = (
                &yaw_deg[j * column..(j + 1) * column],
                &yaw_deg[next * column..(next + 1) * column],
            );
            a.iter().zip(b).any(|(&x, &y)| is_sign_flip(x, y))
        })
        .collect()
}

fn switch_intervals(branch_switch: &[bool]) -> Vec<usize> {
    (0..branch_switch.len())
        .filter(|&j| branch_switch[j])
        .collect()
}

fn check_axis(axis: &'static str, values: &[f64]) -> Result<(), TableError> {
    if values.is_empty() {
        return Err(TableError::EmptyAxis { axis });
    }
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(TableError::NonFinite {
                field: format!("{axis}[{i}]"),
                value: v,
            });
        }
        if i > 0 && v <= values[i - 1] {
            return Err(TableError::NonMonotoneAxis {
                axis,
                index: i,
                value: v,
                previous: values[i - 1],
            });
        }
    }
    Ok(())
}

fn check_len(
    field: impl FnOnce() -> String,
    expected: usize,
    found: usize,
) -> Result<(), TableError> {
    if expected == found {
        Ok(())
    } else {
        Err(TableError::ShapeMismatch {
            field: field(),
            expected,
            found,
        })
    }
}

fn check_finite(field: impl FnOnce() -> String, value: f64) -> Result<(), TableError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TableError::NonFinite {
            field: field(),
            value,
        })
    }
}

fn flatten3(name: &str, a: &[Vec<Vec<f64>>], dims: [usize; 3]) -> Result<Vec<f64>, TableError> {
    let mut out = Vec::with_capacity(dims.iter().product());
    check_len(|| name.to_string(), dims[0], a.len())?;
    for (i, b) in a.iter().enumerate() {
        check_len(|| format!("{name}[{i}]"), dims[1], b.len())?;
        for (j, c) in b.iter().enumerate() {
            check_len(|| format!("{name}[{i}][{j}]"), dims[2], c.len())?;
            for (l, &v) in c.iter().enumerate() {
                check_finite(|| format!("{name}[{i}][{j}][{l}]"), v)?;
                out.push(v);
            }
        }
    }
    Ok(out)
}

fn flatten_labels(
    name: &str,
    a: Vec<Vec<Vec<String>>>,
    dims: [usize; 3],
) -> Result<Vec<String>, TableError> {
    let mut out = Vec::with_capacity(dims.iter().product());
    check_len(|| name.to_string(), dims[0], a.len())?;
    for (i, b) in a.into_iter().enumerate() {
        check_len(|| format!("{name}[{i}]"), dims[1], b.len())?;
        for (j, c) in b.into_iter().enumerate() {
            check_len(|| format!("{name}[{i}][{j}]"), dims[2], c.len())?;
            out.extend(c);
        }
    }
    Ok(out)
}

fn flatten4(
    name: &str,
    a: &[Vec<Vec<Vec<f64>>>],
    dims: [usize; 3],
    n_turbines: usize,
) -> Result<Vec<f64>, TableError> {
    let mut out = Vec::with_capacity(dims.iter().product::<usize>() * n_turbines);
    check_len(|| name.to_string(), dims[0], a.len())?;
    for (i, b) in a.iter().enumerate() {
        check_len(|| format!("{name}[{i}]"), dims[1], b.len())?;
        for (j, c) in b.iter().enumerate() {
            check_len(|| format!("{name}[{i}][{j}]"), dims[2], c.len())?;
            for (l, d) in c.iter().enumerate() {
                check_len(|| format!("{name}[{i}][{j}][{l}]"), n_turbines, d.len())?;
                for (k, &v) in d.iter().enumerate() {
                    check_finite(|| format!("{name}[{i}][{j}][{l}][{k}]"), v)?;
                    out.push(v);
                }
            }
        }
    }
    Ok(out)
}

/// The direction axis covers the circle when its wrap gap (last → first + 360°) is no wider than
/// its widest interior step: a full-circle table at any resolution is periodic; a sector such as
/// 255…285° is not (its wrap gap of 330° is its outside).
fn is_periodic(directions_deg: &[f64]) -> bool {
    let n = directions_deg.len();
    if n < 2 {
        return false;
    }
    let widest_step = directions_deg
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0, f64::max);
    let wrap_gap = directions_deg[0] + 360.0 - directions_deg[n - 1];
    wrap_gap <= widest_step + 1e-9
}

/// Linear weight on an increasing axis, holding the edge values outside it.
fn clamped_weight(axis: &[f64], x: f64) -> AxisWeight {
    let n = axis.len();
    if n == 1 || x <= axis[0] {
        return AxisWeight {
            lo: 0,
            hi: 0,
            w: 0.0,
        };
    }
    if x >= axis[n - 1] {
        return AxisWeight {
            lo: n - 1,
            hi: n - 1,
            w: 0.0,
        };
    }
    // axis[lo] <= x < axis[lo + 1]
    let lo = axis.partition_point(|&a| a <= x) - 1;
    let w = (x - axis[lo]) / (axis[lo + 1] - axis[lo]);
    AxisWeight { lo, hi: lo + 1, w }
}

fn nearest_weight(axis: &[f64], x: f64) -> AxisWeight {
    let AxisWeight { lo, hi, w } = clamped_weight(axis, x);
    let i = if w > 0.5 { hi } else { lo };
    AxisWeight {
        lo: i,
        hi: i,
        w: 0.0,
    }
}

impl YawTable {
    /// Reads and validates a table file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, TableError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| TableError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_json_str(&text)
    }

    /// Parses and validates a table from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, TableError> {
        YawTableFile::from_json_str(text)?.validate()
    }

    /// Turbine names, in column order.
    pub fn turbine_names(&self) -> &[String] {
        &self.turbine_names
    }

    /// Number of turbines (columns).
    pub fn n_turbines(&self) -> usize {
        self.turbine_names.len()
    }

    /// The direction axis (deg).
    pub fn wind_directions_deg(&self) -> &[f64] {
        &self.wind_directions_deg
    }

    /// The speed axis (m/s).
    pub fn wind_speeds_mps(&self) -> &[f64] {
        &self.wind_speeds_mps
    }

    /// The TI axis (fraction).
    pub fn turbulence_intensities(&self) -> &[f64] {
        &self.turbulence_intensities
    }

    /// Whether the direction axis is read as the full circle (see docs/yaw-table-format.md).
    pub fn directions_periodic(&self) -> bool {
        self.directions_periodic
    }

    /// Downstream distance (m) of the desired wake centres.
    pub fn wake_centre_distance_m(&self) -> f64 {
        self.wake_centre_distance_m
    }

    /// σ (deg) of the direction uncertainty the set-points are robust to (0: nominal).
    pub fn direction_std_deg(&self) -> f64 {
        self.direction_std_deg
    }

    /// The tolerance (%) of a branch-consistent table; `None` for a per-node one.
    pub fn continuity_tolerance_pct(&self) -> Option<f64> {
        self.continuity_tolerance_pct
    }

    /// What found the set-point of one node (`None` past an axis or in a version-1 file).
    pub fn node_method(&self, i_wd: usize, i_ws: usize, i_ti: usize) -> Option<&str> {
        self.node(i_wd, i_ws, i_ti)?;
        let methods = self.node_method.as_ref()?;
        Some(&methods[self.node_offset(i_wd, i_ws, i_ti)])
    }

    fn node_offset(&self, i_wd: usize, i_ws: usize, i_ti: usize) -> usize {
        (i_wd * self.wind_speeds_mps.len() + i_ws) * self.turbulence_intensities.len() + i_ti
    }

    /// Yaw (deg) and desired wake centre (m) of every turbine at one node, or `None` past an axis.
    pub fn node(&self, i_wd: usize, i_ws: usize, i_ti: usize) -> Option<(&[f64], &[f64])> {
        if i_wd >= self.wind_directions_deg.len()
            || i_ws >= self.wind_speeds_mps.len()
            || i_ti >= self.turbulence_intensities.len()
        {
            return None;
        }
        let n = self.n_turbines();
        let start = self.node_offset(i_wd, i_ws, i_ti) * n;
        Some((
            &self.yaw_deg[start..start + n],
            &self.wake_centre_m[start..start + n],
        ))
    }

    /// Farm power at the optimum and at zero yaw (W) at one node, or `None` past an axis.
    pub fn node_power_w(&self, i_wd: usize, i_ws: usize, i_ti: usize) -> Option<(f64, f64)> {
        self.node(i_wd, i_ws, i_ti)?;
        let o = self.node_offset(i_wd, i_ws, i_ti);
        Some((self.farm_power_w[o], self.baseline_farm_power_w[o]))
    }

    /// A table with only the named turbines, in that order: the controller's turbine order.
    pub fn select_turbines<S: AsRef<str>>(&self, names: &[S]) -> Result<Self, TableError> {
        let columns = names
            .iter()
            .map(|name| {
                let name = name.as_ref();
                self.turbine_names
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| TableError::MissingTurbine {
                        name: name.to_string(),
                        available: self.turbine_names.clone(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (i, name) in names.iter().enumerate() {
            if names[..i].iter().any(|n| n.as_ref() == name.as_ref()) {
                return Err(TableError::DuplicateTurbine {
                    name: name.as_ref().to_string(),
                });
            }
        }
        let n_old = self.n_turbines();
        let n_nodes = self.farm_power_w.len();
        let pick = |flat: &[f64]| -> Vec<f64> {
            (0..n_nodes)
                .flat_map(|node| columns.iter().map(move |&c| flat[node * n_old + c]))
                .collect()
        };
        let yaw_deg = pick(&self.yaw_deg);
        let dims = [
            self.wind_directions_deg.len(),
            self.wind_speeds_mps.len(),
            self.turbulence_intensities.len(),
        ];
        let branch_switch = branch_switches(&yaw_deg, dims, names.len(), self.directions_periodic);
        Ok(Self {
            turbine_names: names.iter().map(|n| n.as_ref().to_string()).collect(),
            switch_intervals: switch_intervals(&branch_switch),
            branch_switch,
            yaw_deg,
            wake_centre_m: pick(&self.wake_centre_m),
            ..self.clone()
        })
    }

    fn direction_weight(&self, wind_direction_deg: f64) -> AxisWeight {
        let axis = &self.wind_directions_deg;
        let n = axis.len();
        let d = wrap_360(wind_direction_deg);
        if n == 1 {
            return AxisWeight {
                lo: 0,
                hi: 0,
                w: 0.0,
            };
        }
        if d >= axis[0] && d <= axis[n - 1] {
            return clamped_weight(axis, d);
        }
        if self.directions_periodic {
            // Between the last node and the first node + 360°.
            let span = axis[0] + 360.0 - axis[n - 1];
            let w = wrap_360(d - axis[n - 1]) / span;
            return AxisWeight {
                lo: n - 1,
                hi: 0,
                w,
            };
        }
        // Outside a sector: hold the angularly nearer edge.
        let edge = if wrap_180(d - axis[0]).abs() <= wrap_180(d - axis[n - 1]).abs() {
            0
        } else {
            n - 1
        };
        AxisWeight {
            lo: edge,
            hi: edge,
            w: 0.0,
        }
    }

    /// Interpolates yaw (deg) and desired wake centre (m) of every turbine at `conditions` into
    /// `yaw_deg` and `wake_centre_m` (each `n_turbines()` long). Linear in direction (across
    /// 360°/0° when the axis covers the circle) and speed, `ti` in TI; edge values are held
    /// outside the axes. Allocates nothing. Non-finite conditions are the caller's to reject.
    ///
    /// # Panics
    /// If an output slice is not `n_turbines()` long (a programming error, not bad data).
    pub fn interpolate_into(
        &self,
        conditions: &Conditions,
        ti: TiInterpolation,
        yaw_deg: &mut [f64],
        wake_centre_m: &mut [f64],
    ) {
        let wd = self.direction_weight(conditions.wind_direction_deg);
        self.interpolate_with(wd, conditions, ti, yaw_deg, wake_centre_m);
    }

    /// [`Self::interpolate_into`], but never across a **branch switch** (docs/yaw-table-format.md,
    /// "Branches"): in a direction interval across which the set-points change branch, the
    /// values are one node's — the nearer one's, and, once held, that node's until the direction
    /// is more than `hysteresis_deg` past the interval's midpoint (then the other node's), or
    /// back beyond the held node. `state` carries the held side from one call to the next
    /// (docs/farm-controller.md, "Branch hysteresis"). Allocates nothing.
    ///
    /// # Panics
    /// If an output slice is not `n_turbines()` long.
    pub fn interpolate_on_branch_into(
        &self,
        conditions: &Conditions,
        ti: TiInterpolation,
        hysteresis_deg: f64,
        state: &mut BranchState,
        yaw_deg: &mut [f64],
        wake_centre_m: &mut [f64],
    ) {
        let wd = self.branch_weight(conditions.wind_direction_deg, hysteresis_deg, state);
        self.interpolate_with(wd, conditions, ti, yaw_deg, wake_centre_m);
    }

    /// Whether the set-points change branch between direction node `j` and the next (node
    /// `j + 1`, or node 0 after the last on a full circle).
    pub fn is_branch_switch(&self, j: usize) -> bool {
        self.branch_switch.get(j).copied().unwrap_or(false)
    }

    /// The upper node of direction interval `j`.
    fn upper_node(&self, j: usize) -> usize {
        (j + 1) % self.wind_directions_deg.len()
    }

    /// The midpoint (deg) and half width of direction interval `j`.
    fn interval_midpoint(&self, j: usize) -> (f64, f64) {
        let lo = self.wind_directions_deg[j];
        let half_gap = 0.5 * wrap_360(self.wind_directions_deg[self.upper_node(j)] - lo);
        (lo + half_gap, half_gap)
    }

    /// The direction weight with the branch hysteresis (see
    /// [`Self::interpolate_on_branch_into`]): a held side is kept until the direction is more
    /// than `hysteresis_deg` past the switch's midpoint, or back beyond the held node; a switch
    /// the direction has crossed since the last lookup by no more than `hysteresis_deg` holds
    /// the side it came from; otherwise the nearer node of a switch interval is held.
    fn branch_weight(
        &self,
        wind_direction_deg: f64,
        hysteresis_deg: f64,
        state: &mut BranchState,
    ) -> AxisWeight {
        let d = wind_direction_deg;
        let previous = state.last_direction_deg.replace(d);
        state.held = self.held_side(d, previous, hysteresis_deg, state.held);
        match state.held {
            Some(HeldSide { interval, upper }) => {
                let i = if upper {
                    self.upper_node(interval)
                } else {
                    interval
                };
                AxisWeight {
                    lo: i,
                    hi: i,
                    w: 0.0,
                }
            }
            None => self.direction_weight(d),
        }
    }

    /// The side of a switch the lookup at `d` holds, given the last direction and held side.
    fn held_side(
        &self,
        d: f64,
        previous: Option<f64>,
        hysteresis_deg: f64,
        held: Option<HeldSide>,
    ) -> Option<HeldSide> {
        // A switch released because the direction is back beyond the held node: the lookup is on
        // that node's side of it, whatever the last direction was.
        let mut released = None;
        if let Some(HeldSide { interval, upper }) = held {
            let (mid, half_gap) = self.interval_midpoint(interval);
            // Position from the switch's midpoint, + toward the upper node.
            let p = wrap_180(d - mid);
            let upper = if upper {
                p >= -hysteresis_deg
            } else {
                p > hysteresis_deg
            };
            let beyond_own_node = if upper { p > half_gap } else { p < -half_gap };
            if !beyond_own_node {
                return Some(HeldSide { interval, upper });
            }
            released = Some(interval);
        }
        // Switches crossed since the last lookup (along the shorter arc): the one the direction
        // is least far past, if within the hysteresis, keeps the side it was crossed from.
        if let Some(previous) = previous {
            let travel = wrap_180(d - previous);
            let mut nearest: Option<(f64, usize)> = None;
            for &j in self
                .switch_intervals
                .iter()
                .filter(|&&j| Some(j) != released)
            {
                let (mid, _) = self.interval_midpoint(j);
                let t = wrap_180(mid - previous);
                let crossed = (travel > 0.0 && t > 0.0 && t < travel)
                    || (travel < 0.0 && t < 0.0 && t > travel);
                let past = (travel - t).abs();
                if crossed && past <= hysteresis_deg && nearest.is_none_or(|(p, _)| past < p) {
                    nearest = Some((past, j));
                }
            }
            if let Some((_, interval)) = nearest {
                return Some(HeldSide {
                    interval,
                    upper: travel < 0.0,
                });
            }
        }
        let wd = self.direction_weight(d);
        (wd.lo != wd.hi && self.branch_switch[wd.lo]).then_some(HeldSide {
            interval: wd.lo,
            upper: wd.w > 0.5,
        })
    }

    fn interpolate_with(
        &self,
        wd: AxisWeight,
        conditions: &Conditions,
        ti: TiInterpolation,
        yaw_deg: &mut [f64],
        wake_centre_m: &mut [f64],
    ) {
        let n = self.n_turbines();
        assert_eq!(yaw_deg.len(), n, "yaw_deg output length");
        assert_eq!(wake_centre_m.len(), n, "wake_centre_m output length");
        let ws = clamped_weight(&self.wind_speeds_mps, conditions.wind_speed_mps);
        let tw = match ti {
            TiInterpolation::Linear => clamped_weight(
                &self.turbulence_intensities,
                conditions.turbulence_intensity,
            ),
            TiInterpolation::Nearest => nearest_weight(
                &self.turbulence_intensities,
                conditions.turbulence_intensity,
            ),
        };
        yaw_deg.fill(0.0);
        wake_centre_m.fill(0.0);
        for (i_wd, w_wd) in [(wd.lo, 1.0 - wd.w), (wd.hi, wd.w)] {
            for (i_ws, w_ws) in [(ws.lo, 1.0 - ws.w), (ws.hi, ws.w)] {
                for (i_ti, w_ti) in [(tw.lo, 1.0 - tw.w), (tw.hi, tw.w)] {
                    let w = w_wd * w_ws * w_ti;
                    if w == 0.0 {
                        continue;
                    }
                    let start = self.node_offset(i_wd, i_ws, i_ti) * n;
                    let yaw = &self.yaw_deg[start..start + n];
                    let wake = &self.wake_centre_m[start..start + n];
                    for k in 0..n {
                        yaw_deg[k] += w * yaw[k];
                        wake_centre_m[k] += w * wake[k];
                    }
                }
            }
        }
    }
}
