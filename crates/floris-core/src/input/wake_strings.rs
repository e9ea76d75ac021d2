//! FLORIS's model strings → our models: the one registry both input formats go through
//! (`wake.model_strings.*` of a FLORIS YAML file, `[model]` of a TOML case).

use crate::error::{FlorisError, Result};
use crate::grid::RotorGrid;
use crate::wake::WakeModel;
use crate::wake::combination::CombinationModel;
use crate::wake::deflection::{
    DeflectionModel, empirical_gauss::EmpiricalGaussDeflection, gauss::GaussDeflection,
    jimenez::JimenezDeflection, none::NoDeflection,
};
use crate::wake::turbulence::{
    TurbulenceModel, crespo_hernandez::CrespoHernandez, none::NoAddedTurbulence,
    wake_induced_mixing::WakeInducedMixing,
};
use crate::wake::velocity::{
    VelocityModel, empirical_gauss::EmpiricalGaussVelocityDeficit, gauss::GaussVelocityDeficit,
    jensen::JensenVelocityDeficit, none::NoVelocityDeficit,
    turboparkgauss::TurboparkGaussVelocityDeficit,
};
use crate::wake::velocity::{
    cc::CumulativeGaussCurlVelocityDeficit, turbopark::TurbOParkVelocityDeficit,
};

/// Where the parameter blocks of the selected models come from; each returns the model's
/// defaults when its block is absent.
pub(crate) trait ParamBlocks {
    fn gauss_velocity(&self) -> Result<GaussVelocityDeficit>;
    fn jensen(&self) -> Result<JensenVelocityDeficit>;
    fn turboparkgauss(&self) -> Result<TurboparkGaussVelocityDeficit>;
    fn gauss_deflection(&self) -> Result<GaussDeflection>;
    fn jimenez(&self) -> Result<JimenezDeflection>;
    fn crespo_hernandez(&self) -> Result<CrespoHernandez>;
    fn empirical_gauss_velocity(&self) -> Result<EmpiricalGaussVelocityDeficit>;
    fn empirical_gauss_deflection(&self) -> Result<EmpiricalGaussDeflection>;
    fn wake_induced_mixing(&self) -> Result<WakeInducedMixing>;
    fn cc(&self) -> Result<CumulativeGaussCurlVelocityDeficit>;
    fn turbopark(&self) -> Result<TurbOParkVelocityDeficit>;
}

/// FLORIS model strings we know but do not implement yet.
const NOT_YET: [&str; 1] = ["multidim_cp_ct"];

fn refuse(option: String, value: &str, implemented: &'static str) -> FlorisError {
    FlorisError::Unsupported {
        option,
        value: value.into(),
        hint: if NOT_YET.contains(&value) {
            "a FLORIS model floris-core does not implement yet"
        } else {
            implemented
        },
    }
}

/// The four model kinds from their strings; `prefix` names the options in errors (e.g.
/// `wake.model_strings.`).
pub(crate) fn wake_model(
    prefix: &str,
    [velocity, deflection, turbulence, combination]: [&str; 4],
    params: &impl ParamBlocks,
) -> Result<WakeModel> {
    let velocity = match velocity {
        "gauss" => VelocityModel::Gauss(params.gauss_velocity()?),
        "jensen" => VelocityModel::Jensen(params.jensen()?),
        "turboparkgauss" => VelocityModel::TurboparkGauss(params.turboparkgauss()?),
        "empirical_gauss" => VelocityModel::EmpiricalGauss(params.empirical_gauss_velocity()?),
        "none" => VelocityModel::None(NoVelocityDeficit),
        "cc" => VelocityModel::Cc(params.cc()?),
        "turbopark" => VelocityModel::Turbopark(params.turbopark()?),
        v => {
            return Err(refuse(
                format!("{prefix}velocity_model"),
                v,
                "implemented velocity models: gauss, jensen, turboparkgauss, empirical_gauss, cc, turbopark, none",
            ));
        }
    };
    let deflection = match deflection {
        "gauss" => DeflectionModel::Gauss(params.gauss_deflection()?),
        "jimenez" => DeflectionModel::Jimenez(params.jimenez()?),
        "empirical_gauss" => DeflectionModel::EmpiricalGauss(params.empirical_gauss_deflection()?),
        "none" => DeflectionModel::None(NoDeflection),
        v => {
            return Err(refuse(
                format!("{prefix}deflection_model"),
                v,
                "implemented deflection models: gauss, jimenez, empirical_gauss, none",
            ));
        }
    };
    let turbulence = match turbulence {
        "crespo_hernandez" => TurbulenceModel::CrespoHernandez(params.crespo_hernandez()?),
        "wake_induced_mixing" => TurbulenceModel::WakeInducedMixing(params.wake_induced_mixing()?),
        "none" => TurbulenceModel::None(NoAddedTurbulence),
        v => {
            return Err(refuse(
                format!("{prefix}turbulence_model"),
                v,
                "implemented turbulence models: crespo_hernandez, wake_induced_mixing, none",
            ));
        }
    };
    let combination = match combination {
        "sosfs" => CombinationModel::Sosfs,
        "fls" => CombinationModel::Fls,
        "max" => CombinationModel::Max,
        v => {
            return Err(refuse(
                format!("{prefix}combination_model"),
                v,
                "implemented combination models: sosfs, fls, max",
            ));
        }
    };
    let model = WakeModel {
        velocity,
        deflection,
        turbulence,
        combination,
    };
    model.check_family(prefix)?;
    Ok(model)
}

/// The rotor grid from FLORIS's `solver.type` string (`option` names it in errors).
pub(crate) fn rotor_grid(option: &str, value: &str) -> Result<RotorGrid> {
    match value {
        "turbine_grid" => Ok(RotorGrid::Turbine),
        "turbine_cubature_grid" => Ok(RotorGrid::Cubature),
        v @ ("flow_field_grid" | "flow_field_planar_grid" | "points_grid") => {
            Err(FlorisError::Unsupported {
                option: option.into(),
                value: v.into(),
                hint: "a flow grid gives no turbine results; solve on turbine_grid or turbine_cubature_grid and sample the flow (wakesteer flow --plane/--csv, FarmEvaluator::flow_plane / sample_points, Python's calculate_*_plane / sample_flow_at_points)",
            })
        }
        v => Err(FlorisError::Unsupported {
            option: option.into(),
            value: v.into(),
            hint: "implemented solver types: turbine_grid, turbine_cubature_grid",
        }),
    }
}
