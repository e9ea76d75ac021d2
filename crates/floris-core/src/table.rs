//! Yaw lookup tables: the optimum over a grid of wind directions × speeds × TIs, in the
//! `wakesteer-yaw-table` JSON format of `docs/yaw-table-format.md` (the contract with
//! `farm-controller`), written and read back with validation.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::FlowConditions;
use crate::optimize::Method;
use crate::solver::{FarmEvaluator, FarmModel};

/// The `format` string of the file.
pub const FORMAT: &str = "wakesteer-yaw-table";
/// The `version` this crate writes and reads.
pub const VERSION: u32 = 1;

/// The three axes of a table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TableAxes {
    /// Wind directions (deg, meteorological), strictly increasing, each in [0, 360).
    pub wind_directions_deg: Vec<f64>,
    /// Wind speeds, strictly increasing.
    pub wind_speeds_mps: Vec<f64>,
    /// Ambient turbulence intensities (fractions), strictly increasing.
    pub turbulence_intensities: Vec<f64>,
}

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
    /// Farm power at the optimum.
    pub farm_power_w: Vec<Vec<Vec<f64>>>,
    /// Farm power at zero yaw.
    pub baseline_farm_power_w: Vec<Vec<Vec<f64>>>,
    /// Free-form information for people.
    #[serde(default)]
    pub provenance: serde_json::Map<String, serde_json::Value>,
}

/// Progress callback: `(conditions done, conditions in total)`, called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Optimises every condition of `axes` (the other inflow settings from `base`) with `method`,
/// in parallel, reporting progress after each condition.
pub fn build_table(
    farm: &Farm,
    model: &FarmModel,
    base: &FlowConditions,
    axes: &TableAxes,
    method: &Method,
    progress: Progress<'_>,
) -> Result<YawTable> {
    check_axes(
        &axes.wind_directions_deg,
        &axes.wind_speeds_mps,
        &axes.turbulence_intensities,
    )?;
    let (nd, ns, nt) = (
        axes.wind_directions_deg.len(),
        axes.wind_speeds_mps.len(),
        axes.turbulence_intensities.len(),
    );
    let total = nd * ns * nt;
    let template = FarmEvaluator::new(farm, model)?;
    let done = AtomicUsize::new(0);
    progress(0, total);
    let optima = (0..total)
        .into_par_iter()
        .map_init(
            || template.clone(),
            |ev, flat| {
                let (i_wd, i_ws, i_ti) = (flat / (ns * nt), (flat / nt) % ns, flat % nt);
                ev.set_conditions(&FlowConditions {
                    wind_direction_deg: axes.wind_directions_deg[i_wd],
                    wind_speed_mps: axes.wind_speeds_mps[i_ws],
                    turbulence_intensity: axes.turbulence_intensities[i_ti],
                    ..*base
                })?;
                let opt = method.optimize(ev)?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                Ok(opt)
            },
        )
        .collect::<Result<Vec<_>>>()?;

    // Nested [direction][speed][TI] arrays, as the file format stores them.
    fn cube<T>(nd: usize, ns: usize, nt: usize, f: impl Fn(usize) -> T) -> Vec<Vec<Vec<T>>> {
        (0..nd)
            .map(|d| {
                (0..ns)
                    .map(|s| (0..nt).map(|t| f((d * ns + s) * nt + t)).collect())
                    .collect()
            })
            .collect()
    }
    let mut provenance = serde_json::Map::new();
    let names: Vec<&str> = farm
        .turbine_types()
        .iter()
        .map(|t| t.name.as_str())
        .collect();
    provenance.insert("turbine_type".into(), names.join(",").into());
    provenance.insert("wake_model".into(), model.wake.name().into());
    // wakesteer's model extensions, where they change the model.
    for (key, value) in [
        ("deflection_gain", model.deflection_gain),
        ("expansion_scale", model.expansion_scale),
    ] {
        #[allow(clippy::float_cmp, reason = "recorded unless exactly the default")]
        if value != 1.0 {
            provenance.insert(key.into(), value.into());
        }
    }
    provenance.insert("method".into(), method.name().into());
    match method {
        Method::BruteForce(b) => {
            provenance.insert("step_deg".into(), b.step_deg.into());
            provenance.insert("tie_rows".into(), b.tie_rows.into());
            if let Some(r) = b.refine_step_deg {
                provenance.insert("refine_step_deg".into(), r.into());
            }
        }
        Method::SerialRefine(s) => {
            provenance.insert("ny_passes".into(), serde_json::json!(s.ny_passes));
        }
    }
    let table = YawTable {
        format: FORMAT.into(),
        version: VERSION,
        turbine_names: (1..=farm.len()).map(|k| format!("T{k}")).collect(),
        wind_directions_deg: axes.wind_directions_deg.clone(),
        wind_speeds_mps: axes.wind_speeds_mps.clone(),
        turbulence_intensities: axes.turbulence_intensities.clone(),
        wake_centre_distance_m: optima[0].wake_centre_distance_m,
        yaw_deg: cube(nd, ns, nt, |i| optima[i].yaw_deg.clone()),
        wake_centre_m: cube(nd, ns, nt, |i| optima[i].wake_centre_m.clone()),
        farm_power_w: cube(nd, ns, nt, |i| optima[i].farm_power_w),
        baseline_farm_power_w: cube(nd, ns, nt, |i| optima[i].baseline_farm_power_w),
        provenance,
    };
    table.validate()?;
    Ok(table)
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

fn check_axes(wd: &[f64], ws: &[f64], ti: &[f64]) -> Result<()> {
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
        if self.version != VERSION {
            return Err(FlorisError::Unsupported {
                option: "version".into(),
                value: self.version.to_string(),
                hint: "this reader knows version 1",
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
        check_cube("baseline_farm_power_w", &self.baseline_farm_power_w, shape)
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
