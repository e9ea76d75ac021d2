//! Inputs: a wakesteer TOML case (`docs/case-format.md`) or a FLORIS v4 input YAML file.
//!
//! Both give a [`Case`]: farm, model, one or more conditions and yaw set-points. Unknown keys
//! are rejected with their key path ([`FlorisError::UnknownKey`]); FLORIS options we do not
//! implement are rejected by name ([`FlorisError::Unsupported`]).

mod floris_yaml;
mod toml_case;
mod wake_strings;

use std::path::Path;

use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use std::sync::Arc;

use crate::flow::{FlowConditions, HeterogeneousDirection, HeterogeneousInflow};
use crate::solver::{FarmEvaluator, FarmModel};

pub use floris_yaml::from_floris_yaml;
pub use toml_case::{CASE_KEYS, from_toml, from_toml_table};

/// A complete evaluation request.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Free-form name.
    pub name: String,
    /// Layout and turbines.
    pub farm: Farm,
    /// Wake model and grid.
    pub model: FarmModel,
    /// One condition per (wind direction, speed, TI) entry.
    pub conditions: Vec<FlowConditions>,
    /// Yaw set-points per turbine (input order), FLORIS sign; zeros unless given.
    pub yaw_deg: Vec<f64>,
    /// Row of each turbine (0 = front) when the layout was given as a regular grid; used to
    /// tie rows in yaw optimisation.
    pub rows: Option<Vec<usize>>,
    /// FLORIS's `heterogeneous_inflow_config`: one multiplier row per condition (or one row
    /// for all).
    pub heterogeneous_inflow: Option<Arc<HeterogeneousInflow>>,
    /// wakesteer's `heterogeneous_inflow_config.wind_direction_offsets`: a heterogeneous wind
    /// direction (one row per condition, or one for all), beyond FLORIS.
    pub heterogeneous_direction: Option<Arc<HeterogeneousDirection>>,
    /// The order the turbines are solved in per condition (input indices, upstream first; one
    /// order per condition, or one for all), e.g. FLORIS's `sorted_coord_indices`; `None`: the
    /// default rule (ascending x′, abreast turbines in input order). See
    /// [`FarmEvaluator::set_conditions_in_order`].
    pub solve_order: Option<Vec<Vec<usize>>>,
}

impl Case {
    /// Sets `ev` (built for this case's farm) to condition `k`, with its heterogeneous inflow
    /// row if the case has a map and its solve order if the case gives one. Use this rather
    /// than `ev.set_conditions(&case.conditions[k])` so neither is lost.
    pub fn set_condition(&self, ev: &mut FarmEvaluator, k: usize) -> Result<()> {
        let cond = self.conditions.get(k).ok_or(FlorisError::InvalidValue {
            field: "condition".into(),
            value: k as f64,
            reason: "index past the case's conditions",
        })?;
        ev.set_heterogeneous_inflow(self.inflow_row(k))?;
        if self.heterogeneous_direction.is_some() {
            ev.set_heterogeneous_direction(self.direction_row(k))?;
        }
        ev.set_conditions_in_order(cond, self.solve_order_of(k))
            .map_err(|e| match e {
                FlorisError::InvalidValue {
                    field,
                    value,
                    reason,
                } if field.starts_with("solve_order") => FlorisError::InvalidValue {
                    field: format!("flow.{field} (condition {k})"),
                    value,
                    reason,
                },
                FlorisError::WrongLength {
                    field,
                    expected,
                    got,
                } if field == "solve_order" => FlorisError::WrongLength {
                    field: format!("flow.solve_order (condition {k})"),
                    expected,
                    got,
                },
                other => other,
            })
    }

    /// The solve order of condition `k` (`None`: the default rule).
    pub fn solve_order_of(&self, k: usize) -> Option<&[usize]> {
        self.solve_order
            .as_ref()
            .map(|o| if o.len() == 1 { &o[0][..] } else { &o[k][..] })
    }

    /// The direction field and its row for condition `k` (`None` without one).
    pub fn direction_row(&self, k: usize) -> Option<(Arc<HeterogeneousDirection>, usize)> {
        self.heterogeneous_direction
            .as_ref()
            .map(|m| (m.clone(), if m.rows() == 1 { 0 } else { k }))
    }

    /// The heterogeneous inflow map and its row for condition `k` (`None` without a map).
    pub fn inflow_row(&self, k: usize) -> Option<(Arc<HeterogeneousInflow>, usize)> {
        self.heterogeneous_inflow
            .as_ref()
            .map(|m| (m.clone(), if m.rows() == 1 { 0 } else { k }))
    }
}

/// Reads a case file: `.toml` is a wakesteer case, `.yaml`/`.yml` a FLORIS v4 input file.
pub fn load(path: impl AsRef<Path>) -> Result<Case> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|error| FlorisError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => from_toml(&text, dir),
        Some("yaml" | "yml") => from_floris_yaml(&text, dir),
        other => Err(FlorisError::Unsupported {
            option: "case file extension".into(),
            value: other.unwrap_or("(none)").into(),
            hint: "use .toml (wakesteer case) or .yaml/.yml (FLORIS v4 input)",
        }),
    }
}

/// Resolves a turbine type name: built-in first, then `<dir>/<name>.yaml` (its data files in
/// `dir`), with the flow field's `multidim_conditions` if any.
pub(crate) fn resolve_turbine(
    name: &str,
    dir: &Path,
    multidim_conditions: Option<&std::collections::BTreeMap<String, f64>>,
) -> Result<crate::turbine::Turbine> {
    let context = crate::turbine::TurbineContext {
        data_dir: Some(dir),
        multidim_conditions,
    };
    match crate::library::turbine_in(name, &context) {
        Err(e @ FlorisError::UnknownTurbine { .. }) => {
            let file = dir.join(format!("{name}.yaml"));
            if file.is_file() {
                crate::turbine::Turbine::from_floris_yaml_file_in(file, &context)
            } else {
                Err(e)
            }
        }
        other => other,
    }
}

/// Builds the conditions from per-condition lists, FLORIS-style: all lists the same length,
/// except that a list of length 1 is repeated.
pub(crate) fn conditions_from_lists(
    speeds: &[f64],
    directions: &[f64],
    tis: &[f64],
    base: FlowConditions,
    names: [&str; 3],
    veer_supported: bool,
) -> Result<Vec<FlowConditions>> {
    let n = speeds.len().max(directions.len()).max(tis.len());
    for (name, list) in names.iter().zip([speeds, directions, tis]) {
        if list.len() != n && list.len() != 1 {
            return Err(FlorisError::WrongLength {
                field: (*name).to_string(),
                expected: n,
                got: list.len(),
            });
        }
    }
    let at = |v: &[f64], k: usize| if v.len() == 1 { v[0] } else { v[k] };
    let out: Vec<FlowConditions> = (0..n)
        .map(|k| FlowConditions {
            wind_speed_mps: at(speeds, k),
            wind_direction_deg: at(directions, k),
            turbulence_intensity: at(tis, k),
            ..base
        })
        .collect();
    for (k, c) in out.iter().enumerate() {
        c.validate_for(veer_supported).map_err(|e| match e {
            FlorisError::InvalidValue {
                field,
                value,
                reason,
            } => FlorisError::InvalidValue {
                field: format!("{field} (condition {k})"),
                value,
                reason,
            },
            other => other,
        })?;
    }
    Ok(out)
}
