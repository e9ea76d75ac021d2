//! Turbines: FLORIS v4 turbine files, power/thrust tables, and the operation models
//! ([`operation`], one module per FLORIS `operation_model` string).
//!
//! Tables are interpolated linearly as `scipy.interpolate.interp1d` does (power filled with 0 and
//! Ct with 0.0001 outside the table; Ct clipped to [0.0001, 0.9999]). A turbine file may instead
//! give a multi-dimensional table ([`multidim`], selected by the flow field's
//! `multidim_conditions` when the file is read) and a floating tilt table ([`tilt`]).

pub mod multidim;
pub mod operation;
pub mod tilt;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{FlorisError, Result, finite, positive};
pub use operation::{AwcMode, Controls, OperationModel};
pub use tilt::TiltCorrection;

/// A wind turbine as the wake model sees it. Tables are in SI (power in W).
#[derive(Debug, Clone, PartialEq)]
pub struct Turbine {
    /// FLORIS `turbine_type` name.
    pub name: String,
    /// Rotor diameter D.
    pub rotor_diameter_m: f64,
    /// Hub height above ground.
    pub hub_height_m: f64,
    /// Tip-speed ratio (stored for completeness; the classic Gauss model does not use it).
    pub tsr: f64,
    /// Air density the power table refers to.
    pub ref_air_density_kg_m3: f64,
    /// Exponent p of the yaw cosine loss (`cosine_loss_exponent_yaw`).
    pub cosine_loss_exponent_yaw: f64,
    /// Table wind speeds, strictly increasing.
    pub wind_speed_mps: Vec<f64>,
    /// Electrical power at each table speed (W; FLORIS files store kW).
    pub power_w: Vec<f64>,
    /// Thrust coefficient at each table speed.
    pub thrust_coefficient: Vec<f64>,
    /// The operation model (`operation_model`; FLORIS's default `cosine-loss`).
    pub operation_model: OperationModel,
    /// The floating tilt correction (`floating_tilt_table` with `correct_cp_ct_for_tilt:
    /// true`); `None` for a turbine at its reference tilt.
    pub tilt_correction: Option<TiltCorrection>,
    /// `power_thrust_table.ref_tilt` (deg), the tilt the tables were made at; the empirical
    /// Gauss wake models take it as the rotor's tilt when no tilt table corrects it. `None`
    /// for a turbine built from tables alone.
    pub ref_tilt_deg: Option<f64>,
    /// `max(wind_speed²·Ct)` over the table: the peak thrust the `peak-shaving` model caps.
    pub peak_thrust_prime: f64,
}

/// Lower and upper bounds FLORIS applies to the interpolated thrust coefficient.
const CT_MIN: f64 = 0.0001;
const CT_MAX: f64 = 0.9999;

impl Turbine {
    /// Parses a FLORIS v4 turbine YAML document with no multi-dimensional conditions and
    /// data files from the built-in library only.
    pub fn from_floris_yaml(text: &str) -> Result<Self> {
        Self::from_floris_yaml_in(text, &TurbineContext::default())
    }

    /// Parses a FLORIS v4 turbine YAML document in `context` (where its data files are, the
    /// flow field's `multidim_conditions`).
    pub fn from_floris_yaml_in(text: &str, context: &TurbineContext<'_>) -> Result<Self> {
        let de = serde_norway::Deserializer::from_str(text);
        let file: TurbineFile =
            serde_path_to_error::deserialize(de).map_err(|e| parse_error("turbine YAML", &e))?;
        file.into_turbine(context)
    }

    /// Reads a FLORIS v4 turbine YAML file (data files beside it or built in).
    pub fn from_floris_yaml_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_floris_yaml_file_in(
            path,
            &TurbineContext {
                data_dir: Some(dir),
                ..TurbineContext::default()
            },
        )
    }

    /// Reads a FLORIS v4 turbine YAML file in `context`.
    pub fn from_floris_yaml_file_in(
        path: impl AsRef<Path>,
        context: &TurbineContext<'_>,
    ) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| FlorisError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_floris_yaml_in(&text, context)
    }

    /// Builds a turbine from tables, checking every value.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        rotor_diameter_m: f64,
        hub_height_m: f64,
        ref_air_density_kg_m3: f64,
        cosine_loss_exponent_yaw: f64,
        wind_speed_mps: Vec<f64>,
        power_w: Vec<f64>,
        thrust_coefficient: Vec<f64>,
    ) -> Result<Self> {
        let mut t = Self {
            name: name.into(),
            rotor_diameter_m,
            hub_height_m,
            tsr: 8.0,
            ref_air_density_kg_m3,
            cosine_loss_exponent_yaw,
            wind_speed_mps,
            power_w,
            thrust_coefficient,
            operation_model: OperationModel::CosineLoss,
            tilt_correction: None,
            ref_tilt_deg: None,
            peak_thrust_prime: 0.0,
        };
        t.validate()?;
        t.peak_thrust_prime = t
            .wind_speed_mps
            .iter()
            .zip(&t.thrust_coefficient)
            .map(|(v, ct)| v * v * ct)
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(t)
    }

    /// Checks every field; called by the constructors.
    pub fn validate(&self) -> Result<()> {
        positive("rotor_diameter", self.rotor_diameter_m)?;
        positive("hub_height", self.hub_height_m)?;
        positive(
            "power_thrust_table.ref_air_density",
            self.ref_air_density_kg_m3,
        )?;
        finite(
            "power_thrust_table.cosine_loss_exponent_yaw",
            self.cosine_loss_exponent_yaw,
        )?;
        let n = self.wind_speed_mps.len();
        if n < 2 {
            return Err(FlorisError::WrongLength {
                field: "power_thrust_table.wind_speed".into(),
                expected: 2,
                got: n,
            });
        }
        for (field, v) in [
            ("power_thrust_table.power", &self.power_w),
            (
                "power_thrust_table.thrust_coefficient",
                &self.thrust_coefficient,
            ),
        ] {
            if v.len() != n {
                return Err(FlorisError::WrongLength {
                    field: field.into(),
                    expected: n,
                    got: v.len(),
                });
            }
            for (i, &x) in v.iter().enumerate() {
                crate::error::non_negative(&format!("{field}[{i}]"), x)?;
            }
        }
        for (i, w) in self.wind_speed_mps.windows(2).enumerate() {
            finite(&format!("power_thrust_table.wind_speed[{i}]"), w[0])?;
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(FlorisError::InvalidValue {
                    field: format!("power_thrust_table.wind_speed[{}]", i + 1),
                    value: w[1],
                    reason: "wind speeds must be finite and strictly increasing",
                });
            }
        }
        Ok(())
    }

    /// Power (W) at a rotor-effective speed, FLORIS's `interp1d(fill_value=0.0)`.
    #[inline]
    pub fn power_at_w(&self, rotor_effective_velocity_mps: f64) -> f64 {
        interp1d(
            &self.wind_speed_mps,
            &self.power_w,
            rotor_effective_velocity_mps,
            0.0,
        )
    }

    /// The table thrust coefficient at a rotor-average speed, filled and clipped as FLORIS does
    /// (no yaw factor).
    #[inline]
    pub fn table_thrust_coefficient(&self, rotor_average_velocity_mps: f64) -> f64 {
        interp1d(
            &self.wind_speed_mps,
            &self.thrust_coefficient,
            rotor_average_velocity_mps,
            CT_MIN,
        )
        .clamp(CT_MIN, CT_MAX)
    }

    /// The operating point at a rotor-average speed and yaw, no other set-point, by the
    /// turbine's operation model ([`Self::operate`] with [`Controls::yaw`]; a TI-dependent
    /// model sees `turbulence_intensity`).
    #[inline]
    pub fn operating_point(
        &self,
        rotor_average_velocity_mps: f64,
        yaw_rad: f64,
        air_density_kg_m3: f64,
    ) -> OperatingPoint {
        self.operate(
            rotor_average_velocity_mps,
            &Controls::yaw(yaw_rad),
            air_density_kg_m3,
            f64::NAN,
        )
    }
}

/// What the operation model gives for one turbine at one inflow and yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// FLORIS's `thrust_coefficient`: `Ct(v)·cos(yaw)`. This is what the wake models take.
    pub thrust_coefficient: f64,
    /// FLORIS's `axial_induction`.
    pub axial_induction: f64,
    /// The speed fed to the power table.
    pub rotor_effective_velocity_mps: f64,
    /// Electrical power.
    pub power_w: f64,
}

/// `base.powf(exponent)`, skipping the libm call when `base` is exactly 1 (reference air
/// density, zero yaw: the common case), where `powf` returns exactly 1 for any exponent.
#[inline]
#[allow(clippy::float_cmp, reason = "only an exact 1 gives powf's exact 1")]
pub(crate) fn pow_unless_one(base: f64, exponent: f64) -> f64 {
    if base == 1.0 {
        1.0
    } else {
        base.powf(exponent)
    }
}

/// Linear interpolation exactly as `scipy.interpolate.interp1d(kind="linear",
/// bounds_error=False, fill_value=fill)` computes it: outside `[x0, xn]` (or NaN) gives `fill`.
#[inline]
pub(crate) fn interp1d(xs: &[f64], ys: &[f64], x: f64, fill: f64) -> f64 {
    let n = xs.len();
    if !(x >= xs[0] && x <= xs[n - 1]) {
        return fill;
    }
    // searchsorted(side="left"), clipped to [1, n-1].
    let hi = xs.partition_point(|&v| v < x).clamp(1, n - 1);
    let lo = hi - 1;
    let slope = (ys[hi] - ys[lo]) / (xs[hi] - xs[lo]);
    slope * (x - xs[lo]) + ys[lo]
}

pub(crate) fn parse_error<E: std::fmt::Display>(
    what: &str,
    e: &serde_path_to_error::Error<E>,
) -> FlorisError {
    let path = e.path().to_string();
    let inner = e.inner().to_string();
    if let Some((_, rest)) = inner.split_once("unknown field `") {
        let key = rest.split('`').next().unwrap_or(rest);
        let full = if path == "." || path.is_empty() {
            key.to_string()
        } else if path.ends_with(key) {
            path
        } else {
            format!("{path}.{key}")
        };
        return FlorisError::UnknownKey { path: full };
    }
    FlorisError::Parse {
        what: what.to_string(),
        message: if path == "." || path.is_empty() {
            inner
        } else {
            format!("at `{path}`: {inner}")
        },
    }
}

/// Where a turbine file is read: FLORIS's `turbine_library_path` (for
/// `power_thrust_data_file`) and the flow field's `multidim_conditions`.
#[derive(Debug, Clone, Copy, Default)]
pub struct TurbineContext<'a> {
    /// Folder searched first for data files; the built-in library's files are the fallback.
    pub data_dir: Option<&'a Path>,
    /// `flow_field.multidim_conditions`: selects a multi-dimensional turbine's table.
    pub multidim_conditions: Option<&'a BTreeMap<String, f64>>,
}

impl TurbineContext<'_> {
    /// The text of data file `file`: `<data_dir>/<file>`, else the built-in library's.
    fn data_file(&self, file: &str) -> Result<String> {
        let path = self.data_dir.map(|d| d.join(file));
        if let Some(p) = path.as_ref().filter(|p| p.is_file()) {
            return std::fs::read_to_string(p).map_err(|error| FlorisError::Io {
                path: p.clone(),
                error,
            });
        }
        multidim::built_in_data_file(file)
            .map(str::to_string)
            .ok_or_else(|| FlorisError::Io {
                path: path.unwrap_or_else(|| PathBuf::from(file)),
                error: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "power_thrust_data_file not found beside the turbine file nor built in",
                ),
            })
    }
}

/// The FLORIS v4 turbine file. Keys of other operation models' parameters are accepted and
/// ignored, as FLORIS ignores them.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TurbineFile {
    turbine_type: String,
    hub_height: f64,
    rotor_diameter: f64,
    #[serde(rename = "TSR")]
    tsr: Option<f64>,
    operation_model: Option<String>,
    power_thrust_table: PowerThrustTable,
    multi_dimensional_cp_ct: Option<bool>,
    /// FLORIS 4.7 reads it from `power_thrust_table`; an older top-level key is accepted.
    power_thrust_data_file: Option<String>,
    floating_tilt_table: Option<TiltTable>,
    correct_cp_ct_for_tilt: Option<bool>,
    floating_correct_cp_ct_for_tilt: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TiltTable {
    tilt: Vec<f64>,
    wind_speed: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct PowerThrustTable {
    ref_air_density: f64,
    ref_tilt: Option<f64>,
    cosine_loss_exponent_yaw: f64,
    cosine_loss_exponent_tilt: Option<f64>,
    wind_speed: Option<Vec<f64>>,
    power: Option<Vec<f64>>,
    thrust_coefficient: Option<Vec<f64>>,
    power_thrust_data_file: Option<String>,
    /// Parameters of the operation models (helix, peak shaving, controller-dependent…).
    #[serde(flatten)]
    other: BTreeMap<String, serde_norway::Value>,
}

impl TurbineFile {
    fn into_turbine(self, context: &TurbineContext<'_>) -> Result<Turbine> {
        let p = self.power_thrust_table;
        let model_name = self.operation_model.as_deref().unwrap_or("cosine-loss");
        let param = |key: &'static str| p.other.get(key).and_then(serde_norway::Value::as_f64);
        let operation_model = OperationModel::from_name(model_name, &param)?;
        if self.floating_correct_cp_ct_for_tilt == Some(true) {
            return Err(FlorisError::Unsupported {
                option: "floating_correct_cp_ct_for_tilt".into(),
                value: "true".into(),
                hint: "a FLORIS v3 key; FLORIS 4 reads `correct_cp_ct_for_tilt`",
            });
        }
        let (wind_speed, power_kw, thrust_coefficient) =
            if self.multi_dimensional_cp_ct == Some(true) {
                let file = p
                    .power_thrust_data_file
                    .or(self.power_thrust_data_file)
                    .ok_or_else(|| FlorisError::Parse {
                        what: "turbine YAML".into(),
                        message: "`multi_dimensional_cp_ct: true` needs \
                              `power_thrust_table.power_thrust_data_file`"
                            .into(),
                    })?;
                let text = context.data_file(&file)?;
                let t = multidim::select(&file, &text, context.multidim_conditions)?;
                (t.wind_speed_mps, t.power_kw, t.thrust_coefficient)
            } else {
                let missing = |key: &str| FlorisError::Parse {
                    what: "turbine YAML".into(),
                    message: format!("missing `power_thrust_table.{key}`"),
                };
                (
                    p.wind_speed.ok_or_else(|| missing("wind_speed"))?,
                    p.power.ok_or_else(|| missing("power"))?,
                    p.thrust_coefficient
                        .ok_or_else(|| missing("thrust_coefficient"))?,
                )
            };
        let tilt_correction = if self.correct_cp_ct_for_tilt == Some(true) {
            let table = self.floating_tilt_table.ok_or_else(|| FlorisError::Parse {
                what: "turbine YAML".into(),
                message: "`correct_cp_ct_for_tilt: true` needs a `floating_tilt_table`".into(),
            })?;
            let need = |key: &str, v: Option<f64>| {
                v.ok_or_else(|| FlorisError::Parse {
                    what: "turbine YAML".into(),
                    message: format!(
                        "`correct_cp_ct_for_tilt: true` needs `power_thrust_table.{key}`"
                    ),
                })
            };
            Some(TiltCorrection::new(
                table.wind_speed,
                table.tilt,
                need("ref_tilt", p.ref_tilt)?,
                need("cosine_loss_exponent_tilt", p.cosine_loss_exponent_tilt)?,
            )?)
        } else {
            // FLORIS builds no tilt interpolant then: the turbine stays at its reference tilt.
            None
        };
        let mut t = Turbine::new(
            self.turbine_type,
            self.rotor_diameter,
            self.hub_height,
            p.ref_air_density,
            p.cosine_loss_exponent_yaw,
            wind_speed,
            power_kw.iter().map(|kw| kw * 1e3).collect(),
            thrust_coefficient,
        )?;
        t.tsr = self.tsr.unwrap_or(8.0);
        t.operation_model = operation_model;
        t.tilt_correction = tilt_correction;
        if let Some(tilt) = p.ref_tilt {
            t.ref_tilt_deg = Some(finite("power_thrust_table.ref_tilt", tilt)?);
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interp_matches_scipy_rules() {
        let xs = [0.0, 1.0, 3.0];
        let ys = [0.0, 10.0, 30.0];
        assert_eq!(interp1d(&xs, &ys, 2.0, -1.0), 20.0);
        assert_eq!(interp1d(&xs, &ys, 1.0, -1.0), 10.0);
        assert_eq!(interp1d(&xs, &ys, 0.0, -1.0), 0.0);
        assert_eq!(interp1d(&xs, &ys, 3.0, -1.0), 30.0);
        assert_eq!(interp1d(&xs, &ys, 3.5, -1.0), -1.0);
        assert_eq!(interp1d(&xs, &ys, -0.5, -1.0), -1.0);
        assert_eq!(interp1d(&xs, &ys, f64::NAN, -1.0), -1.0);
    }

    #[test]
    fn pow_shortcut_is_powf() {
        for exponent in [1.0 / 3.0, 1.88 / 3.0, 0.0, -2.5, f64::NAN] {
            assert_eq!(pow_unless_one(1.0, exponent), 1.0f64.powf(exponent));
            for base in [0.0, 0.5, 0.999_999_999, 1.000_000_001, 1.2] {
                let (a, b) = (pow_unless_one(base, exponent), base.powf(exponent));
                assert!(a == b || (a.is_nan() && b.is_nan()), "{base}^{exponent}");
            }
        }
    }
}
