//! The wakesteer TOML case format (documented in `docs/case-format.md`).

use std::path::Path;

use serde::Deserialize;

use super::wake_strings::{self, ParamBlocks};
use super::{Case, conditions_from_lists, resolve_turbine};
use crate::error::{FlorisError, Result};
use crate::farm::Farm;
use crate::flow::FlowConditions;
use crate::solver::FarmModel;
use crate::turbine::{Turbine, parse_error};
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
struct TomlCase {
    name: Option<String>,
    farm: FarmSection,
    #[serde(default)]
    flow: FlowSection,
    #[serde(default)]
    model: ModelSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FarmSection {
    turbine_type: Option<String>,
    turbine_file: Option<String>,
    layout_x_m: Option<Vec<f64>>,
    layout_y_m: Option<Vec<f64>>,
    grid: Option<Grid>,
    yaw_deg: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Grid {
    rows: usize,
    columns: usize,
    spacing_x_d: f64,
    spacing_y_d: f64,
}

/// A number or a list of numbers.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

impl OneOrMany {
    fn to_vec(&self) -> Vec<f64> {
        match self {
            Self::One(x) => vec![*x],
            Self::Many(v) => v.clone(),
        }
    }
}

/// One order (a list of turbine indices) for every condition, or a list of them, one each.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
enum Orders {
    One(Vec<usize>),
    Many(Vec<Vec<usize>>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct FlowSection {
    wind_speed_mps: OneOrMany,
    wind_direction_deg: OneOrMany,
    turbulence_intensity: OneOrMany,
    air_density_kg_m3: f64,
    wind_shear: f64,
    wind_veer_deg: f64,
    reference_wind_height_m: Option<f64>,
    /// The turbines' solve order: one list of input indices per condition, or one for all.
    solve_order: Option<Orders>,
}

impl Default for FlowSection {
    fn default() -> Self {
        let d = FlowConditions::default();
        Self {
            wind_speed_mps: OneOrMany::One(d.wind_speed_mps),
            wind_direction_deg: OneOrMany::One(d.wind_direction_deg),
            turbulence_intensity: OneOrMany::One(d.turbulence_intensity),
            air_density_kg_m3: d.air_density_kg_m3,
            wind_shear: d.wind_shear,
            wind_veer_deg: d.wind_veer_deg,
            reference_wind_height_m: None,
            solve_order: None,
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ModelSection {
    velocity_model: Option<String>,
    deflection_model: Option<String>,
    turbulence_model: Option<String>,
    combination_model: Option<String>,
    turbine_grid_points: Option<usize>,
    /// FLORIS's GCH switches, under FLORIS's names.
    #[serde(default)]
    enable_secondary_steering: bool,
    #[serde(default)]
    enable_yaw_added_recovery: bool,
    #[serde(default)]
    enable_transverse_velocities: bool,
    /// wakesteer's extensions beyond FLORIS (`FarmModel::deflection_gain`,
    /// `FarmModel::expansion_scale`).
    deflection_gain: Option<f64>,
    expansion_scale: Option<f64>,
    #[serde(default)]
    gauss_velocity: Option<GaussVelocityDeficit>,
    #[serde(default)]
    gauss_deflection: Option<GaussDeflection>,
    #[serde(default)]
    crespo_hernandez: Option<CrespoHernandez>,
    #[serde(default)]
    jensen: Option<JensenVelocityDeficit>,
    #[serde(default)]
    turboparkgauss: Option<TurboparkGaussVelocityDeficit>,
    #[serde(default)]
    jimenez: Option<JimenezDeflection>,
    /// FLORIS's `wake_velocity_parameters.empirical_gauss`.
    #[serde(default)]
    empirical_gauss_velocity: Option<EmpiricalGaussVelocityParams>,
    /// FLORIS's `wake_deflection_parameters.empirical_gauss`.
    #[serde(default)]
    empirical_gauss_deflection: Option<EmpiricalGaussDeflection>,
    #[serde(default)]
    wake_induced_mixing: Option<WakeInducedMixing>,
    /// FLORIS's `wake.enable_active_wake_mixing` (empirical_gauss only).
    #[serde(default)]
    enable_active_wake_mixing: bool,
    #[serde(default)]
    cc: Option<CumulativeGaussCurlVelocityDeficit>,
    #[serde(default)]
    turbopark: Option<TurbOParkVelocityDeficit>,
    /// FLORIS's `solver.type`.
    solver_type: Option<String>,
}

impl ParamBlocks for ModelSection {
    fn gauss_velocity(&self) -> Result<GaussVelocityDeficit> {
        Ok(self.gauss_velocity.unwrap_or_default())
    }
    fn jensen(&self) -> Result<JensenVelocityDeficit> {
        Ok(self.jensen.unwrap_or_default())
    }
    fn turboparkgauss(&self) -> Result<TurboparkGaussVelocityDeficit> {
        Ok(self.turboparkgauss.unwrap_or_default())
    }
    fn gauss_deflection(&self) -> Result<GaussDeflection> {
        Ok(self.gauss_deflection.unwrap_or_default())
    }
    fn jimenez(&self) -> Result<JimenezDeflection> {
        Ok(self.jimenez.unwrap_or_default())
    }
    fn crespo_hernandez(&self) -> Result<CrespoHernandez> {
        Ok(self.crespo_hernandez.unwrap_or_default())
    }
    fn empirical_gauss_velocity(&self) -> Result<EmpiricalGaussVelocityDeficit> {
        EmpiricalGaussVelocityDeficit::from_params(
            &self.empirical_gauss_velocity.clone().unwrap_or_default(),
        )
    }
    fn empirical_gauss_deflection(&self) -> Result<EmpiricalGaussDeflection> {
        Ok(self.empirical_gauss_deflection.unwrap_or_default())
    }
    fn wake_induced_mixing(&self) -> Result<WakeInducedMixing> {
        Ok(self.wake_induced_mixing.unwrap_or_default())
    }
    fn cc(&self) -> Result<CumulativeGaussCurlVelocityDeficit> {
        Ok(self.cc.unwrap_or_default())
    }
    fn turbopark(&self) -> Result<TurbOParkVelocityDeficit> {
        Ok(self.turbopark.unwrap_or_default())
    }
}

/// The top-level keys of a wakesteer TOML case: the only keys floris-core reads. A program that
/// embeds a case in a larger file (the `wakesteer` study) hands [`from_toml_table`] the entries
/// under these keys and owns the rest itself.
pub const CASE_KEYS: [&str; 4] = ["name", "farm", "flow", "model"];

/// Parses a wakesteer TOML case document; relative `turbine_file` paths are taken from `dir`.
/// Every top-level key must be one of [`CASE_KEYS`].
pub fn from_toml(text: &str, dir: &Path) -> Result<Case> {
    let table = text
        .parse::<toml::Table>()
        .map_err(|e| FlorisError::Parse {
            what: "TOML case".into(),
            message: e.to_string(),
        })?;
    from_toml_table(&table, dir)
}

/// Parses a wakesteer TOML case from a parsed table holding only [`CASE_KEYS`] (any other key
/// is an [`FlorisError::UnknownKey`]); relative `turbine_file` paths are taken from `dir`.
pub fn from_toml_table(table: &toml::Table, dir: &Path) -> Result<Case> {
    let case: TomlCase = serde_path_to_error::deserialize(toml::Value::Table(table.clone()))
        .map_err(|e| parse_error("TOML case", &e))?;
    let model = model_from(&case.model)?;

    let turbine: Turbine = match (&case.farm.turbine_type, &case.farm.turbine_file) {
        (Some(name), None) => resolve_turbine(name, dir, None)?,
        (None, Some(file)) => Turbine::from_floris_yaml_file(dir.join(file))?,
        (None, None) => resolve_turbine("dtu_10MW", dir, None)?,
        (Some(_), Some(_)) => {
            return Err(FlorisError::Parse {
                what: "TOML case".into(),
                message: "give farm.turbine_type or farm.turbine_file, not both".into(),
            });
        }
    };
    let (farm, rows) = match (
        &case.farm.grid,
        &case.farm.layout_x_m,
        &case.farm.layout_y_m,
    ) {
        (Some(g), None, None) => {
            let farm = Farm::grid(g.rows, g.columns, g.spacing_x_d, g.spacing_y_d, turbine)?;
            // Turbine k = row·columns + column (Farm::grid's order).
            let rows = (0..g.rows * g.columns).map(|k| k / g.columns).collect();
            (farm, Some(rows))
        }
        (None, Some(x), Some(y)) => (Farm::new(x.clone(), y.clone(), turbine)?, None),
        _ => {
            return Err(FlorisError::Parse {
                what: "TOML case".into(),
                message: "give either farm.grid or both farm.layout_x_m and farm.layout_y_m".into(),
            });
        }
    };
    let yaw_deg = case
        .farm
        .yaw_deg
        .clone()
        .unwrap_or_else(|| vec![0.0; farm.len()]);
    if yaw_deg.len() != farm.len() {
        return Err(FlorisError::WrongLength {
            field: "farm.yaw_deg".into(),
            expected: farm.len(),
            got: yaw_deg.len(),
        });
    }
    let f = &case.flow;
    let base = FlowConditions {
        air_density_kg_m3: f.air_density_kg_m3,
        wind_shear: f.wind_shear,
        wind_veer_deg: f.wind_veer_deg,
        reference_wind_height_m: f.reference_wind_height_m,
        ..FlowConditions::default()
    };
    let conditions = conditions_from_lists(
        &f.wind_speed_mps.to_vec(),
        &f.wind_direction_deg.to_vec(),
        &f.turbulence_intensity.to_vec(),
        base,
        [
            "flow.wind_speed_mps",
            "flow.wind_direction_deg",
            "flow.turbulence_intensity",
        ],
        model.takes_wind_veer(),
    )?;
    let solve_order = f.solve_order.clone().map(|o| match o {
        Orders::One(order) => vec![order],
        Orders::Many(orders) => orders,
    });
    if let Some(orders) = &solve_order
        && orders.len() != 1
        && orders.len() != conditions.len()
    {
        return Err(FlorisError::WrongLength {
            field: "flow.solve_order".into(),
            expected: conditions.len(),
            got: orders.len(),
        });
    }
    Ok(Case {
        name: case.name.clone().unwrap_or_else(|| "case".into()),
        farm,
        model,
        conditions,
        yaw_deg,
        rows,
        heterogeneous_inflow: None,
        heterogeneous_direction: None,
        solve_order,
    })
}

fn model_from(m: &ModelSection) -> Result<FarmModel> {
    let wake = wake_strings::wake_model(
        "model.",
        [
            m.velocity_model.as_deref().unwrap_or("gauss"),
            m.deflection_model.as_deref().unwrap_or("gauss"),
            m.turbulence_model.as_deref().unwrap_or("crespo_hernandez"),
            m.combination_model.as_deref().unwrap_or("sosfs"),
        ],
        m,
    )?;
    let grid = wake_strings::rotor_grid(
        "model.solver_type",
        m.solver_type.as_deref().unwrap_or("turbine_grid"),
    )?;
    let model = FarmModel {
        wake,
        turbine_grid_points: m.turbine_grid_points.unwrap_or(3),
        grid,
        gch: GchTerms {
            secondary_steering: m.enable_secondary_steering,
            yaw_added_recovery: m.enable_yaw_added_recovery,
            transverse_velocities: m.enable_transverse_velocities,
        },
        active_wake_mixing: m.enable_active_wake_mixing,
        deflection_gain: m.deflection_gain.unwrap_or(1.0),
        expansion_scale: m.expansion_scale.unwrap_or(1.0),
    };
    model.validate()?;
    Ok(model)
}
