//! Yaw lookup tables: the optimum over a grid of wind directions × speeds × TIs, in the
//! `wakesteer-yaw-table` JSON format of `docs/yaw-table-format.md` (the contract with
//! `farm-controller`), written and read back with validation. [`build`] makes them: per node,
//! or branch-consistent and robust to direction uncertainty.

pub mod build;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{FlorisError, Result};

pub use build::{
    AbreastBruteForce, Candidate, NodeMethod, NodeReport, Progress, TableAxes, TableBuild,
    TableOptions, build_table, build_table_with,
};

/// The `format` string of the file.
pub const FORMAT: &str = "wakesteer-yaw-table";
/// The `version` this crate writes.
pub const VERSION: u32 = 2;
/// The versions this crate reads: 1 (before `direction_std_deg`, `continuity_tolerance_pct` and
/// `node_method`) and 2.
pub const READ_VERSIONS: [u32; 2] = [1, 2];

/// A yaw lookup table, field for field the documented JSON document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YawTable {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// One name per turbine, the layout's input order.
    pub turbine_names: Vec<String>,
    /// Axis 0.
    pub wind_directions_deg: Vec<f64>,
    /// Axis 1.
    pub wind_speeds_mps: Vec<f64>,
    /// Axis 2.
    pub turbulence_intensities: Vec<f64>,
    /// Downstream distance of `wake_centre_m`.
    pub wake_centre_distance_m: f64,
    /// `yaw_deg[i_wd][i_ws][i_ti][k]`, FLORIS sign.
    pub yaw_deg: Vec<Vec<Vec<Vec<f64>>>>,
    /// `wake_centre_m[i_wd][i_ws][i_ti][k]`: wake-centre offset y' at the optimum.
    pub wake_centre_m: Vec<Vec<Vec<Vec<f64>>>>,
    /// The objective at the set-points: the farm power, or with `direction_std_deg` > 0 its
    /// expectation over the direction uncertainty.
    pub farm_power_w: Vec<Vec<Vec<f64>>>,
    /// The objective at zero yaw.
    pub baseline_farm_power_w: Vec<Vec<Vec<f64>>>,
    /// σ (deg) of the wind-direction uncertainty whose expected farm power the set-points
    /// maximise (FLORIS's `UncertainFlorisModel`, `fix_yaw_to_nominal_direction`); 0 = the
    /// nominal power (and the value of a version-1 file).
    #[serde(default)]
    pub direction_std_deg: f64,
    /// The tolerance (% of a node's best) of a branch-consistent table; `None` (null) when each
    /// node holds its optimiser's result alone (and in a version-1 file).
    #[serde(default)]
    pub continuity_tolerance_pct: Option<f64>,
    /// `node_method[i_wd][i_ws][i_ti]`: what found each node's set-point ([`NodeMethod`]);
    /// absent in a version-1 file.
    #[serde(default)]
    pub node_method: Option<Vec<Vec<Vec<NodeMethod>>>>,
    /// Free-form information for people.
    #[serde(default)]
    pub provenance: serde_json::Map<String, serde_json::Value>,
}

fn check_axis(field: &str, axis: &[f64], range: Option<(f64, f64)>) -> Result<()> {
    if axis.is_empty() {
        return Err(FlorisError::WrongLength {
            field: field.into(),
            expected: 1,
            got: 0,
        });
    }
    for (i, &v) in axis.iter().enumerate() {
        let bad = |reason| {
            Err(FlorisError::InvalidValue {
                field: format!("{field}[{i}]"),
                value: v,
                reason,
            })
        };
        if !v.is_finite() {
            return bad("must be finite");
        }
        if let Some((lo, hi)) = range
            && !(lo..hi).contains(&v)
        {
            return bad("outside the axis range");
        }
        if i > 0 && v <= axis[i - 1] {
            return bad("axis must be strictly increasing");
        }
    }
    Ok(())
}

pub(crate) fn check_axes(wd: &[f64], ws: &[f64], ti: &[f64]) -> Result<()> {
    check_axis("wind_directions_deg", wd, Some((0.0, 360.0)))?;
    check_axis("wind_speeds_mps", ws, Some((0.0, f64::INFINITY)))?;
    check_axis(
        "turbulence_intensities",
        ti,
        Some((f64::MIN_POSITIVE, f64::INFINITY)),
    )
}

fn check_len(field: &str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(FlorisError::WrongLength {
            field: field.into(),
            expected,
            got,
        })
    }
}

fn check_cube(field: &str, v: &[Vec<Vec<f64>>], shape: (usize, usize, usize)) -> Result<()> {
    check_len(field, v.len(), shape.0)?;
    for (d, a) in v.iter().enumerate() {
        check_len(&format!("{field}[{d}]"), a.len(), shape.1)?;
        for (s, b) in a.iter().enumerate() {
            check_len(&format!("{field}[{d}][{s}]"), b.len(), shape.2)?;
            for (t, &x) in b.iter().enumerate() {
                if !x.is_finite() {
                    return Err(FlorisError::InvalidValue {
                        field: format!("{field}[{d}][{s}][{t}]"),
                        value: x,
                        reason: "must be finite",
                    });
                }
            }
        }
    }
    Ok(())
}

fn check_cube4(
    field: &str,
    v: &[Vec<Vec<Vec<f64>>>],
    shape: (usize, usize, usize, usize),
) -> Result<()> {
    check_len(field, v.len(), shape.0)?;
    for (d, a) in v.iter().enumerate() {
        check_cube(&format!("{field}[{d}]"), a, (shape.1, shape.2, shape.3))?;
    }
    Ok(())
}

impl YawTable {
    /// Checks the document against the format: `format`/`version`, monotone axes, shapes,
    /// finite numbers.
    pub fn validate(&self) -> Result<()> {
        if self.format != FORMAT {
            return Err(FlorisError::Unsupported {
                option: "format".into(),
                value: self.format.clone(),
                hint: "expected `wakesteer-yaw-table`",
            });
        }
        if !READ_VERSIONS.contains(&self.version) {
            return Err(FlorisError::Unsupported {
                option: "version".into(),
                value: self.version.to_string(),
                hint: "this reader knows versions 1 and 2",
            });
        }
        check_axes(
            &self.wind_directions_deg,
            &self.wind_speeds_mps,
            &self.turbulence_intensities,
        )?;
        crate::error::positive("wake_centre_distance_m", self.wake_centre_distance_m)?;
        let nk = self.turbine_names.len();
        if nk == 0 {
            return Err(FlorisError::WrongLength {
                field: "turbine_names".into(),
                expected: 1,
                got: 0,
            });
        }
        let shape = (
            self.wind_directions_deg.len(),
            self.wind_speeds_mps.len(),
            self.turbulence_intensities.len(),
        );
        for (field, v) in [
            ("yaw_deg", &self.yaw_deg),
            ("wake_centre_m", &self.wake_centre_m),
        ] {
            check_cube4(field, v, (shape.0, shape.1, shape.2, nk))?;
        }
        check_cube("farm_power_w", &self.farm_power_w, shape)?;
        check_cube("baseline_farm_power_w", &self.baseline_farm_power_w, shape)?;
        crate::error::non_negative("direction_std_deg", self.direction_std_deg)?;
        if let Some(t) = self.continuity_tolerance_pct {
            crate::error::non_negative("continuity_tolerance_pct", t)?;
        }
        if let Some(m) = &self.node_method {
            check_len("node_method", m.len(), shape.0)?;
            for (d, a) in m.iter().enumerate() {
                check_len(&format!("node_method[{d}]"), a.len(), shape.1)?;
                for (s, b) in a.iter().enumerate() {
                    check_len(&format!("node_method[{d}][{s}]"), b.len(), shape.2)?;
                }
            }
        }
        Ok(())
    }

    /// The JSON document (pretty-printed).
    pub fn to_json_string(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| FlorisError::Parse {
            what: "yaw table".into(),
            message: e.to_string(),
        })
    }

    /// Parses and validates a JSON document.
    pub fn from_json_str(text: &str) -> Result<Self> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let table: Self = serde_path_to_error::deserialize(de).map_err(|e| FlorisError::Parse {
            what: "yaw table".into(),
            message: format!("{}: {}", e.path(), e.inner()),
        })?;
        table.validate()?;
        Ok(table)
    }

    /// Writes the JSON document to `path`.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json_string()?).map_err(|error| FlorisError::Io {
            path: path.to_path_buf(),
            error,
        })
    }

    /// Reads and validates the JSON document at `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| FlorisError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_json_str(&text)
    }
}
