//! Turbines: FLORIS v4 turbine files, power/thrust tables and the `cosine-loss` operation model.
//!
//! The operation model follows FLORIS 4.7 `core/turbine/operation_models.py::CosineLossTurbine`:
//! tables are interpolated linearly as `scipy.interpolate.interp1d` does (power filled with 0 and
//! Ct with 0.0001 outside the table; Ct clipped to [0.0001, 0.9999]), thrust is `Ct(v)·cos(yaw)`,
//! the power-table speed is `v·(ρ/ρ_ref)^(1/3)·cos(yaw)^(p/3)`. Tilt is held at the reference
//! tilt, as FLORIS does for fixed-bottom turbines, so it cancels out.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::error::{FlorisError, Result, finite, positive};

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
}

/// Lower and upper bounds FLORIS applies to the interpolated thrust coefficient.
const CT_MIN: f64 = 0.0001;
const CT_MAX: f64 = 0.9999;

impl Turbine {
    /// Parses a FLORIS v4 turbine YAML document (only the `cosine-loss` operation model).
    pub fn from_floris_yaml(text: &str) -> Result<Self> {
        let de = serde_norway::Deserializer::from_str(text);
        let file: TurbineFile =
            serde_path_to_error::deserialize(de).map_err(|e| parse_error("turbine YAML", &e))?;
        file.into_turbine()
    }

    /// Reads a FLORIS v4 turbine YAML file.
    pub fn from_floris_yaml_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| FlorisError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_floris_yaml(&text)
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
        let t = Self {
            name: name.into(),
            rotor_diameter_m,
            hub_height_m,
            tsr: 8.0,
            ref_air_density_kg_m3,
            cosine_loss_exponent_yaw,
            wind_speed_mps,
            power_w,
            thrust_coefficient,
        };
        t.validate()?;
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

    /// The operating point of the cosine-loss model at a rotor-average speed and yaw.
    #[inline]
    pub fn operating_point(
        &self,
        rotor_average_velocity_mps: f64,
        yaw_rad: f64,
        air_density_kg_m3: f64,
    ) -> OperatingPoint {
        let cos_yaw = yaw_rad.cos();
        let thrust_coefficient =
            self.table_thrust_coefficient(rotor_average_velocity_mps) * cos_yaw;
        // FLORIS: 0.5 / cos(yaw) * (1 - sqrt(1 - Ct·cos(yaw) · cos(yaw))).
        let axial_induction = 0.5 / cos_yaw * (1.0 - (1.0 - thrust_coefficient * cos_yaw).sqrt());
        let rotor_effective_velocity_mps = rotor_average_velocity_mps
            * pow_unless_one(air_density_kg_m3 / self.ref_air_density_kg_m3, 1.0 / 3.0)
            * pow_unless_one(cos_yaw, self.cosine_loss_exponent_yaw / 3.0);
        OperatingPoint {
            thrust_coefficient,
            axial_induction,
            rotor_effective_velocity_mps,
            power_w: self.power_at_w(rotor_effective_velocity_mps),
        }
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
fn pow_unless_one(base: f64, exponent: f64) -> f64 {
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

/// The FLORIS v4 turbine file. Keys used only by other operation models or by floating
/// turbines are accepted and ignored if they cannot change a `cosine-loss` result; the rest is
/// checked in [`TurbineFile::into_turbine`].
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
    #[allow(dead_code)]
    power_thrust_data_file: Option<serde_norway::Value>,
    #[allow(dead_code)]
    floating_tilt_table: Option<serde_norway::Value>,
    correct_cp_ct_for_tilt: Option<bool>,
    floating_correct_cp_ct_for_tilt: Option<bool>,
}

#[derive(Debug, Deserialize)]
struct PowerThrustTable {
    ref_air_density: f64,
    #[allow(dead_code)]
    ref_tilt: Option<f64>,
    cosine_loss_exponent_yaw: f64,
    #[allow(dead_code)]
    cosine_loss_exponent_tilt: Option<f64>,
    wind_speed: Vec<f64>,
    power: Vec<f64>,
    thrust_coefficient: Vec<f64>,
    /// Parameters of other operation models (helix, peak shaving, controller-dependent…).
    #[serde(flatten)]
    #[allow(dead_code)]
    other: BTreeMap<String, serde_norway::Value>,
}

impl TurbineFile {
    fn into_turbine(self) -> Result<Turbine> {
        let model = self.operation_model.as_deref().unwrap_or("cosine-loss");
        if model != "cosine-loss" {
            return Err(FlorisError::Unsupported {
                option: "operation_model".into(),
                value: model.into(),
                hint: "only `cosine-loss` is implemented",
            });
        }
        for (option, value) in [
            ("multi_dimensional_cp_ct", self.multi_dimensional_cp_ct),
            ("correct_cp_ct_for_tilt", self.correct_cp_ct_for_tilt),
            (
                "floating_correct_cp_ct_for_tilt",
                self.floating_correct_cp_ct_for_tilt,
            ),
        ] {
            if value == Some(true) {
                return Err(FlorisError::Unsupported {
                    option: option.into(),
                    value: "true".into(),
                    hint: "only fixed-bottom turbines with one power/thrust table are implemented",
                });
            }
        }
        let p = self.power_thrust_table;
        let mut t = Turbine::new(
            self.turbine_type,
            self.rotor_diameter,
            self.hub_height,
            p.ref_air_density,
            p.cosine_loss_exponent_yaw,
            p.wind_speed,
            p.power.iter().map(|kw| kw * 1e3).collect(),
            p.thrust_coefficient,
        )?;
        t.tsr = self.tsr.unwrap_or(8.0);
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
