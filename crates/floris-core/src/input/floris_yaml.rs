//! FLORIS v4 input YAML files (the schema of FLORIS's `default_inputs.yaml`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use serde_norway::Value;

use super::wake_strings::{self, ParamBlocks};
use super::{Case, conditions_from_lists, resolve_turbine};
use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::FlowConditions;
use crate::solver::FarmModel;
use crate::turbine::{Turbine, TurbineContext, parse_error};
use crate::wake::deflection::{
    empirical_gauss::EmpiricalGaussDeflection, gauss::GaussDeflection, jimenez::JimenezDeflection,
};
use crate::wake::gch::GchTerms;
use crate::wake::turbulence::{
    crespo_hernandez::CrespoHernandez, wake_induced_mixing::WakeInducedMixing,
};
use crate::wake::velocity::{
    cc::CumulativeGaussCurlVelocityDeficit,
    empirical_gauss::{EmpiricalGaussVelocityDeficit, EmpiricalGaussVelocityParams},
    gauss::GaussVelocityDeficit,
    jensen::JensenVelocityDeficit,
    turbopark::TurbOParkVelocityDeficit,
    turboparkgauss::TurboparkGaussVelocityDeficit,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlorisInput {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    #[allow(dead_code)]
    floris_version: Option<Value>,
    #[allow(dead_code)]
    logging: Option<Value>,
    solver: Solver,
    farm: FarmSection,
    flow_field: FlowField,
    wake: Wake,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Solver {
    #[serde(rename = "type")]
    kind: String,
    turbine_grid_points: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FarmSection {
    layout_x: Vec<f64>,
    layout_y: Vec<f64>,
    turbine_type: Vec<Value>,
    turbine_library_path: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlowField {
    air_density: f64,
    reference_wind_height: f64,
    turbulence_intensities: Vec<f64>,
    wind_directions: Vec<f64>,
    wind_shear: f64,
    wind_speeds: Vec<f64>,
    wind_veer: f64,
    heterogeneous_inflow_config: Option<Value>,
    /// Selects a multi-dimensional turbine's table (FLORIS ignores it for other turbines).
    multidim_conditions: Option<Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Wake {
    model_strings: ModelStrings,
    enable_secondary_steering: bool,
    enable_yaw_added_recovery: bool,
    enable_transverse_velocities: bool,
    enable_active_wake_mixing: Option<bool>,
    enable_turbine_turbulence_grid: Option<bool>,
    wake_deflection_parameters: Option<BTreeMap<String, Value>>,
    wake_velocity_parameters: Option<BTreeMap<String, Value>>,
    wake_turbulence_parameters: Option<BTreeMap<String, Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelStrings {
    combination_model: String,
    deflection_model: String,
    turbulence_model: String,
    velocity_model: String,
}

fn unsupported(option: &str, value: impl ToString, hint: &'static str) -> FlorisError {
    FlorisError::Unsupported {
        option: option.into(),
        value: value.to_string(),
        hint,
    }
}

/// Reads one model's parameter block (e.g. `wake.wake_velocity_parameters.gauss`), strictly.
fn params<T: serde::de::DeserializeOwned + Default>(
    blocks: &Option<BTreeMap<String, Value>>,
    section: &str,
    model: &str,
) -> Result<T> {
    // An absent block, or one given empty (`jensen:`), takes the model's defaults.
    let Some(v) = blocks
        .as_ref()
        .and_then(|b| b.get(model))
        .filter(|v| !v.is_null())
    else {
        return Ok(T::default());
    };
    serde_path_to_error::deserialize(v.clone()).map_err(|e| match parse_error("FLORIS input", &e) {
        FlorisError::UnknownKey { path } => FlorisError::UnknownKey {
            path: format!("wake.{section}.{model}.{path}"),
        },
        other => other,
    })
}

/// The parameter blocks of `wake.wake_*_parameters`, read for the selected models only (FLORIS
/// ignores the others).
impl ParamBlocks for Wake {
    fn gauss_velocity(&self) -> Result<GaussVelocityDeficit> {
        params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "gauss",
        )
    }
    fn jensen(&self) -> Result<JensenVelocityDeficit> {
        params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "jensen",
        )
    }
    fn turboparkgauss(&self) -> Result<TurboparkGaussVelocityDeficit> {
        params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "turboparkgauss",
        )
    }
    fn gauss_deflection(&self) -> Result<GaussDeflection> {
        params(
            &self.wake_deflection_parameters,
            "wake_deflection_parameters",
            "gauss",
        )
    }
    fn jimenez(&self) -> Result<JimenezDeflection> {
        params(
            &self.wake_deflection_parameters,
            "wake_deflection_parameters",
            "jimenez",
        )
    }
    fn crespo_hernandez(&self) -> Result<CrespoHernandez> {
        params(
            &self.wake_turbulence_parameters,
            "wake_turbulence_parameters",
            "crespo_hernandez",
        )
    }
    fn empirical_gauss_velocity(&self) -> Result<EmpiricalGaussVelocityDeficit> {
        let p: EmpiricalGaussVelocityParams = params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "empirical_gauss",
        )?;
        EmpiricalGaussVelocityDeficit::from_params(&p)
    }
    fn empirical_gauss_deflection(&self) -> Result<EmpiricalGaussDeflection> {
        params(
            &self.wake_deflection_parameters,
            "wake_deflection_parameters",
            "empirical_gauss",
        )
    }
    fn wake_induced_mixing(&self) -> Result<WakeInducedMixing> {
        params(
            &self.wake_turbulence_parameters,
            "wake_turbulence_parameters",
            "wake_induced_mixing",
        )
    }
    fn cc(&self) -> Result<CumulativeGaussCurlVelocityDeficit> {
        params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "cc",
        )
    }
    fn turbopark(&self) -> Result<TurbOParkVelocityDeficit> {
        params(
            &self.wake_velocity_parameters,
            "wake_velocity_parameters",
            "turbopark",
        )
    }
}

/// Parses a FLORIS v4 input YAML document. Turbine types are built-in names, files
/// `<turbine_library_path or dir>/<name>.yaml`, or inline turbine definitions.
pub fn from_floris_yaml(text: &str, dir: &Path) -> Result<Case> {
    let de = serde_norway::Deserializer::from_str(text);
    let input: FlorisInput =
        serde_path_to_error::deserialize(de).map_err(|e| parse_error("FLORIS input YAML", &e))?;

    let grid = wake_strings::rotor_grid("solver.type", &input.solver.kind)?;
    let w = &input.wake;
    let ms = &w.model_strings;
    let wake = wake_strings::wake_model(
        "wake.model_strings.",
        [
            &ms.velocity_model,
            &ms.deflection_model,
            &ms.turbulence_model,
            &ms.combination_model,
        ],
        w,
    )?;
    if w.enable_turbine_turbulence_grid.unwrap_or(false) {
        return Err(unsupported(
            "wake.enable_turbine_turbulence_grid",
            "true",
            "the turbine turbulence grid is not implemented; set it to false",
        ));
    }
    let gch = GchTerms {
        secondary_steering: w.enable_secondary_steering,
        yaw_added_recovery: w.enable_yaw_added_recovery,
        transverse_velocities: w.enable_transverse_velocities,
    };
    let f = &input.flow_field;
    let model = FarmModel {
        wake,
        turbine_grid_points: input.solver.turbine_grid_points.unwrap_or(3),
        grid,
        gch,
        // `FarmModel::validate` refuses it for models other than empirical_gauss.
        active_wake_mixing: w.enable_active_wake_mixing.unwrap_or(false),
        // wakesteer's extensions have no key in a FLORIS file (FLORIS would refuse one): set
        // them on the model after reading, or use a TOML case (docs/case-format.md).
        deflection_gain: 1.0,
        expansion_scale: 1.0,
    };
    model.validate()?;

    let lib_dir = input
        .farm
        .turbine_library_path
        .as_ref()
        .map(|p| dir.join(p))
        .unwrap_or_else(|| dir.to_path_buf());
    let multidim = multidim_conditions(f.multidim_conditions.as_ref())?;
    let context = TurbineContext {
        data_dir: Some(&lib_dir),
        multidim_conditions: multidim.as_ref(),
    };
    let mut types: Vec<Turbine> = Vec::new();
    let mut index = Vec::new();
    for (k, v) in input.farm.turbine_type.iter().enumerate() {
        let t = match v {
            Value::String(name) => resolve_turbine(name, &lib_dir, multidim.as_ref())?,
            // FLORIS's `!include <file>` (relative to the input file), e.g. the floating examples.
            Value::Tagged(t) if t.tag == "include" => match &t.value {
                Value::String(file) => Turbine::from_floris_yaml_file_in(dir.join(file), &context)?,
                _ => {
                    return Err(FlorisError::Parse {
                        what: format!("farm.turbine_type[{k}]"),
                        message: "`!include` takes a file name".into(),
                    });
                }
            },
            Value::Mapping(_) => {
                let text = serde_norway::to_string(v).map_err(|e| FlorisError::Parse {
                    what: format!("farm.turbine_type[{k}]"),
                    message: e.to_string(),
                })?;
                Turbine::from_floris_yaml_in(&text, &context)?
            }
            _ => {
                return Err(FlorisError::Parse {
                    what: format!("farm.turbine_type[{k}]"),
                    message: "expected a turbine name or a turbine definition".into(),
                });
            }
        };
        let pos = types.iter().position(|u| *u == t).unwrap_or_else(|| {
            types.push(t);
            types.len() - 1
        });
        index.push(pos);
    }
    let n = input.farm.layout_x.len();
    let index = match index.len() {
        1 => vec![index[0]; n],
        m if m == n => index,
        m => {
            return Err(FlorisError::WrongLength {
                field: "farm.turbine_type".into(),
                expected: n,
                got: m,
            });
        }
    };
    let farm = Farm::with_types(
        input.farm.layout_x,
        input.farm.layout_y.clone(),
        types,
        index,
    )?;

    // FLORIS: reference_wind_height −1 means "the hub height".
    let z_ref = if (f.reference_wind_height + 1.0).abs() < 1e-6 {
        None
    } else {
        Some(f.reference_wind_height)
    };
    let base = FlowConditions {
        air_density_kg_m3: f.air_density,
        wind_shear: f.wind_shear,
        wind_veer_deg: f.wind_veer,
        reference_wind_height_m: z_ref,
        ..FlowConditions::default()
    };
    // FLORIS requires the three lists to have equal lengths.
    let n_cond = f.wind_speeds.len();
    for (field, len) in [
        ("flow_field.wind_directions", f.wind_directions.len()),
        (
            "flow_field.turbulence_intensities",
            f.turbulence_intensities.len(),
        ),
    ] {
        if len != n_cond {
            return Err(FlorisError::WrongLength {
                field: field.into(),
                expected: n_cond,
                got: len,
            });
        }
    }
    if n_cond == 0 {
        return Err(FlorisError::WrongLength {
            field: "flow_field.wind_speeds".into(),
            expected: 1,
            got: 0,
        });
    }
    let conditions = conditions_from_lists(
        &f.wind_speeds,
        &f.wind_directions,
        &f.turbulence_intensities,
        base,
        [
            "flow_field.wind_speeds",
            "flow_field.wind_directions",
            "flow_field.turbulence_intensities",
        ],
        model.takes_wind_veer(),
    )?;
    let (heterogeneous_inflow, heterogeneous_direction) =
        heterogeneous_inflow(f.heterogeneous_inflow_config.as_ref(), conditions.len())?;
    Ok(Case {
        name: input.name.unwrap_or_else(|| "FLORIS input".into()),
        yaw_deg: vec![0.0; farm.len()],
        farm,
        model,
        conditions,
        rows: None,
        heterogeneous_inflow,
        heterogeneous_direction,
        solve_order: None,
    })
}

/// `flow_field.multidim_conditions`: one number per condition key. FLORIS also takes a list per
/// key (one value per condition); that form is refused by name.
fn multidim_conditions(v: Option<&Value>) -> Result<Option<BTreeMap<String, f64>>> {
    let Some(Value::Mapping(m)) = v else {
        return match v {
            None | Some(Value::Null) => Ok(None),
            Some(_) => Err(FlorisError::Parse {
                what: "flow_field.multidim_conditions".into(),
                message: "expected a mapping of condition keys to numbers".into(),
            }),
        };
    };
    let mut out = BTreeMap::new();
    for (key, value) in m {
        let key = key.as_str().ok_or_else(|| FlorisError::Parse {
            what: "flow_field.multidim_conditions".into(),
            message: "condition keys must be strings".into(),
        })?;
        let x = match value {
            Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
            Value::Sequence(_) => {
                return Err(unsupported(
                    &format!("flow_field.multidim_conditions.{key}"),
                    "(a list)",
                    "one value per key (the same conditions for every wind condition)",
                ));
            }
            _ => {
                return Err(FlorisError::Parse {
                    what: format!("flow_field.multidim_conditions.{key}"),
                    message: "expected a number".into(),
                });
            }
        };
        out.insert(
            key.to_string(),
            crate::error::finite(&format!("flow_field.multidim_conditions.{key}"), x)?,
        );
    }
    Ok(Some(out))
}

/// FLORIS's `heterogeneous_inflow_config` block, with wakesteer's `wind_direction_offsets`
/// (deg; a heterogeneous wind direction, which FLORIS 4.7 does not have).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HeterogeneousInflowConfig {
    speed_multipliers: Option<Vec<Vec<f64>>>,
    wind_direction_offsets: Option<Vec<Vec<f64>>>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Option<Vec<f64>>,
    interp_method: Option<String>,
}

/// The heterogeneous speed map and direction field of a case.
type HeterogeneousMaps = (
    Option<std::sync::Arc<crate::flow::HeterogeneousInflow>>,
    Option<std::sync::Arc<crate::flow::HeterogeneousDirection>>,
);

/// `flow_field.heterogeneous_inflow_config`: the speed map and the direction field, each with
/// one row per condition (FLORIS's rule) or one row for every condition. At least one of
/// `speed_multipliers` and `wind_direction_offsets`; the offsets take the points' x and y.
fn heterogeneous_inflow(v: Option<&Value>, n_conditions: usize) -> Result<HeterogeneousMaps> {
    use crate::flow::{HeterogeneousDirection, HeterogeneousInflow, InterpMethod};
    let Some(v) = v.filter(|v| !v.is_null()) else {
        return Ok((None, None));
    };
    let c: HeterogeneousInflowConfig =
        serde_path_to_error::deserialize(v.clone()).map_err(|e| {
            match parse_error("FLORIS input", &e) {
                FlorisError::UnknownKey { path } => FlorisError::UnknownKey {
                    path: format!("flow_field.heterogeneous_inflow_config.{path}"),
                },
                other => other,
            }
        })?;
    let method = match c.interp_method.as_deref() {
        None | Some("linear") => InterpMethod::Linear,
        Some("nearest") => InterpMethod::Nearest,
        Some(other) => {
            return Err(unsupported(
                "flow_field.heterogeneous_inflow_config.interp_method",
                other,
                "FLORIS's methods: linear, nearest",
            ));
        }
    };
    for (key, rows) in [
        (
            "speed_multipliers",
            c.speed_multipliers.as_ref().map(Vec::len),
        ),
        (
            "wind_direction_offsets",
            c.wind_direction_offsets.as_ref().map(Vec::len),
        ),
    ] {
        if let Some(rows) = rows
            && rows != 1
            && rows != n_conditions
        {
            return Err(FlorisError::WrongLength {
                field: format!("flow_field.heterogeneous_inflow_config.{key}"),
                expected: n_conditions,
                got: rows,
            });
        }
    }
    if c.speed_multipliers.is_none() && c.wind_direction_offsets.is_none() {
        return Err(FlorisError::WrongLength {
            field: "flow_field.heterogeneous_inflow_config.speed_multipliers".into(),
            expected: n_conditions,
            got: 0,
        });
    }
    let direction = match c.wind_direction_offsets {
        Some(offsets) => Some(std::sync::Arc::new(HeterogeneousDirection::new(
            c.x.clone(),
            c.y.clone(),
            offsets,
            method,
        )?)),
        None => None,
    };
    let speed = match c.speed_multipliers {
        Some(m) => Some(std::sync::Arc::new(HeterogeneousInflow::new(
            c.x, c.y, c.z, m, method,
        )?)),
        None => None,
    };
    Ok((speed, direction))
}
