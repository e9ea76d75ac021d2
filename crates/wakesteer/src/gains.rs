//! The gains file (`gains.json`): the contract between the design, which writes it, and the
//! study, the CLI (`study`, `serve`), the Python bindings and the examples, which read it.
//!
//! One typed, versioned schema and one reader, [`read`], which validates what it reads: finite,
//! non-negative gains and a PI that stabilises the loop −G·K on **every** model the file
//! records (the seed's rational fit, or each identified fit). A file without `version` is
//! version 1 (the format written before the field existed, which is also today's); any other
//! version is an error naming it.
//!
//! Non-finite numbers (an infinite gain margin, a NaN fit quality) are written by serde_json
//! as `null`; they read back as NaN.

use std::path::Path;

use hinf_tune::{Margins, StepFit, Tf};
use serde::{Deserialize, Deserializer, Serialize};

use crate::error::{Result, StudyError};

/// The schema version this build writes and reads.
pub const VERSION: u32 = 1;

/// A gains file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// Schema version ([`VERSION`]; absent in files written before it was recorded: 1).
    #[serde(default = "version_1")]
    pub version: u32,
    /// Kp (deg/m).
    pub kp: f64,
    /// Ki (deg/(m s)).
    pub ki: f64,
    /// The H∞ bound κ reached.
    pub kappa: f64,
    /// The plant the PI was designed on (`plant_source` and `plant` in the file).
    #[serde(flatten)]
    pub plant: RecordedPlant,
    /// Margins of the loop −G K (for `per_turbine`: the worst over the turbines' models, field
    /// by field).
    pub margins: RecordedMargins,
    /// What the PI was designed on (absent in older files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_plants: Option<DesignPlants>,
    /// The PI on each identified model, in the order of [`RecordedPlant::Identified`]; empty
    /// for the seed.
    #[serde(default)]
    pub models: Vec<ModelRecord>,
}

fn version_1() -> u32 {
    1
}

/// The recorded plant: `plant_source` names the variant, `plant` holds its content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "plant_source", content = "plant", rename_all = "snake_case")]
pub enum RecordedPlant {
    /// The paper's plant: the rational fit of its Bode data.
    Seed(Rational),
    /// Identified in the simulator: each turbine's fit and the pooled fit, the design model
    /// **last** (the pooled fit for `pooled`, the binding turbine model for `per_turbine`).
    Identified(Vec<IdentifiedModel>),
}

impl RecordedPlant {
    /// `seed` or `identified`, as the file spells it.
    pub fn source(&self) -> &'static str {
        match self {
            RecordedPlant::Seed(_) => "seed",
            RecordedPlant::Identified(_) => "identified",
        }
    }
}

/// A rational model `num(s)/den(s) · e^{−s delay}` (coefficients highest power first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rational {
    /// Numerator coefficients.
    pub num: Vec<f64>,
    /// Denominator coefficients.
    pub den: Vec<f64>,
    /// Delay (s).
    pub delay_s: f64,
    /// Static gain (m/deg).
    #[serde(default = "nan", deserialize_with = "nullable")]
    pub dc_gain: f64,
    /// Largest magnitude error of the fit to the Bode data (dB).
    #[serde(default = "nan", deserialize_with = "nullable")]
    pub max_mag_err_db: f64,
    /// Largest phase error of the fit (deg).
    #[serde(default = "nan", deserialize_with = "nullable")]
    pub max_phase_err_deg: f64,
}

/// One identified model: the turbine(s) it was fitted to and the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedModel {
    /// The turbines (0-based): one for a turbine's model, several for the pooled one.
    pub turbines: Vec<usize>,
    /// The step-response fit.
    pub fit: Fit,
}

impl IdentifiedModel {
    /// How errors name the model: `T1` or `pooled T1+T4`.
    pub fn label(&self) -> String {
        let names: Vec<String> = self
            .turbines
            .iter()
            .map(|k| format!("T{}", k + 1))
            .collect();
        match names.as_slice() {
            [one] => format!("identified {one} model"),
            many => format!("identified pooled {} model", many.join("+")),
        }
    }
}

/// A step-response fit `K e^{−θs} / Π(τᵢ s + 1)`: one time constant FOPDT, two SOPDT.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// Static gain K (m/deg).
    pub gain: f64,
    /// Time constants (s), largest first.
    pub time_constants_s: Vec<f64>,
    /// Dead time θ (s).
    pub delay_s: f64,
    /// Variance accounted for (%).
    #[serde(default = "nan", deserialize_with = "nullable")]
    pub vaf_percent: f64,
    /// Root-mean-square residual (m).
    #[serde(default = "nan", deserialize_with = "nullable")]
    pub rms_residual: f64,
}

impl From<&StepFit> for Fit {
    fn from(f: &StepFit) -> Self {
        Fit {
            gain: f.gain,
            time_constants_s: f.time_constants_s.clone(),
            delay_s: f.delay_s,
            vaf_percent: f.vaf_percent,
            rms_residual: f.rms_residual,
        }
    }
}

impl From<&Fit> for StepFit {
    fn from(f: &Fit) -> Self {
        StepFit {
            gain: f.gain,
            time_constants_s: f.time_constants_s.clone(),
            delay_s: f.delay_s,
            vaf_percent: f.vaf_percent,
            rms_residual: f.rms_residual,
        }
    }
}

/// What the PI was designed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignPlants {
    /// The seed plant.
    Seed,
    /// The fit to the pooled mean response.
    Pooled,
    /// Every stepped turbine's model at once (multi-model H∞).
    PerTurbine,
}

/// The PI on one identified model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelRecord {
    /// The model's turbines (as in [`IdentifiedModel::turbines`]).
    pub turbines: Vec<usize>,
    /// Whether the PI was designed on this model.
    pub designed_on: bool,
    /// κ of the PI on this model.
    pub kappa: f64,
    /// Margins of −G K on this model.
    pub margins: RecordedMargins,
}

/// [`hinf_tune::Margins`] as the file records them (`null` for a non-finite value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecordedMargins {
    /// Gain margin (factor).
    #[serde(deserialize_with = "nullable")]
    pub gain_margin: f64,
    /// Phase-crossover frequency (rad/s).
    #[serde(deserialize_with = "nullable")]
    pub phase_crossover_rad_s: f64,
    /// Phase margin (deg).
    #[serde(deserialize_with = "nullable")]
    pub phase_margin_deg: f64,
    /// Gain-crossover frequency (rad/s).
    #[serde(deserialize_with = "nullable")]
    pub gain_crossover_rad_s: f64,
    /// Delay margin (s).
    #[serde(deserialize_with = "nullable")]
    pub delay_margin_s: f64,
    /// Peak |S|.
    #[serde(deserialize_with = "nullable")]
    pub peak_sensitivity: f64,
    /// Bandwidth (rad/s).
    #[serde(deserialize_with = "nullable")]
    pub bandwidth_rad_s: f64,
}

impl From<Margins> for RecordedMargins {
    fn from(m: Margins) -> Self {
        RecordedMargins {
            gain_margin: m.gain_margin,
            phase_crossover_rad_s: m.phase_crossover_rad_s,
            phase_margin_deg: m.phase_margin_deg,
            gain_crossover_rad_s: m.gain_crossover_rad_s,
            delay_margin_s: m.delay_margin_s,
            peak_sensitivity: m.peak_sensitivity,
            bandwidth_rad_s: m.bandwidth_rad_s,
        }
    }
}

fn nan() -> f64 {
    f64::NAN
}

/// A number or `null` (NaN).
fn nullable<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// How errors name a gains file.
fn label(path: &Path) -> String {
    format!("gains file `{}`", path.display())
}

/// Reads the gains file at `path` and validates it ([`Gains::validate`]). Every error names
/// the file and the key, the value or the model.
pub fn read(path: &Path) -> Result<Gains> {
    let text = std::fs::read_to_string(path).map_err(|error| StudyError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let gains = parse(&text, path)?;
    gains.validate(path)?;
    Ok(gains)
}

/// Parses a gains document (not validated); `path` names it in errors.
fn parse(text: &str, path: &Path) -> Result<Gains> {
    let parse_error = |key: String, message: String| StudyError::Parse {
        what: label(path),
        path: key,
        message,
    };
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| parse_error(".".into(), e.to_string()))?;
    // The version first: a newer file's other keys mean something else.
    match value.get("version") {
        None => {}
        Some(v) if v.as_u64() == Some(u64::from(VERSION)) => {}
        Some(v) => {
            return Err(parse_error(
                "version".into(),
                format!("unknown version {v} (this build reads version {VERSION})"),
            ));
        }
    }
    serde_path_to_error::deserialize(&value).map_err(|e| {
        let key = e.path().to_string();
        let message = e.inner().to_string();
        // `plant_source` and `plant` are read as one (flattened) enum, whose errors carry no
        // key path: name the key the message is about.
        let key = match key.as_str() {
            "." if message.contains("variant") => "plant_source".into(),
            "." if value.get("plant").is_some() => "plant".into(),
            _ => key,
        };
        parse_error(key, message)
    })
}

impl Gains {
    /// Checks that the study can use these gains: `kp` and `ki` finite and ≥ 0, the version
    /// known, `models` (when present) in the order of the identified plant, and the PI
    /// stabilising −G·K on every recorded model. `path` names the file in errors.
    pub fn validate(&self, path: &Path) -> Result<()> {
        if self.version != VERSION {
            return Err(StudyError::Parse {
                what: label(path),
                path: "version".into(),
                message: format!(
                    "unknown version {} (this build reads version {VERSION})",
                    self.version
                ),
            });
        }
        for (field, value) in [("kp", self.kp), ("ki", self.ki)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(StudyError::InvalidGain {
                    path: path.to_path_buf(),
                    field,
                    value,
                    expected: "finite and >= 0",
                });
            }
        }
        let model_error = |key: &str, message: String| StudyError::Parse {
            what: label(path),
            path: key.into(),
            message,
        };
        let plants: Vec<(String, Tf)> = match &self.plant {
            RecordedPlant::Seed(r) => vec![(
                "seed plant".into(),
                Tf::new(&r.num, &r.den, r.delay_s)
                    .map_err(|e| model_error("plant", e.to_string()))?,
            )],
            RecordedPlant::Identified(models) => {
                if models.is_empty() {
                    return Err(model_error("plant", "no identified model".into()));
                }
                if !self.models.is_empty()
                    && (self.models.len() != models.len()
                        || self
                            .models
                            .iter()
                            .zip(models)
                            .any(|(a, b)| a.turbines != b.turbines))
                {
                    return Err(model_error(
                        "models",
                        "not one entry per model of `plant`, in its order".into(),
                    ));
                }
                models
                    .iter()
                    .enumerate()
                    .map(|(i, m)| {
                        StepFit::from(&m.fit)
                            .tf()
                            .map(|tf| (m.label(), tf))
                            .map_err(|e| model_error(&format!("plant[{i}].fit"), e.to_string()))
                    })
                    .collect::<Result<_>>()?
            }
        };
        // K = Kp + Ki/s; a P-only K has no integrator for the Nyquist count to pass around.
        let controller = if self.ki > 0.0 {
            Tf::rational(&[self.kp, self.ki], &[1.0, 0.0])
        } else {
            Tf::gain(self.kp)
        }?;
        for (model, plant) in plants {
            if !hinf_tune::stable_by_nyquist_tf(&plant.neg().series(&controller))? {
                return Err(StudyError::UnstableGains {
                    path: path.to_path_buf(),
                    kp: self.kp,
                    ki: self.ki,
                    model,
                });
            }
        }
        Ok(())
    }

    /// The file's text (pretty JSON).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(gain: f64, tau_s: f64, delay_s: f64) -> Fit {
        Fit {
            gain,
            time_constants_s: vec![tau_s],
            delay_s,
            vaf_percent: 90.0,
            rms_residual: f64::NAN,
        }
    }

    fn margins() -> RecordedMargins {
        RecordedMargins {
            gain_margin: f64::INFINITY,
            phase_crossover_rad_s: f64::NAN,
            phase_margin_deg: 60.0,
            gain_crossover_rad_s: 0.01,
            delay_margin_s: 100.0,
            peak_sensitivity: 1.3,
            bandwidth_rad_s: 0.005,
        }
    }

    /// An identified file: T1's and T4's models, pooled last.
    fn identified(kp: f64, ki: f64, models: Vec<IdentifiedModel>) -> Gains {
        Gains {
            version: VERSION,
            kp,
            ki,
            kappa: 2.0,
            plant: RecordedPlant::Identified(models),
            margins: margins(),
            design_plants: Some(DesignPlants::Pooled),
            models: Vec::new(),
        }
    }

    fn model(turbines: Vec<usize>, fit: Fit) -> IdentifiedModel {
        IdentifiedModel { turbines, fit }
    }

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("wakesteer-gains-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_file_round_trips_through_its_text() {
        let g = identified(
            0.005,
            0.001,
            vec![
                model(vec![0], fit(-0.75, 4.3, 34.8)),
                model(vec![0, 3], fit(-0.87, 42.2, 14.0)),
            ],
        );
        let text = g.to_json();
        let path = write("round-trip.json", &text);
        let back = read(&path).unwrap();
        assert_eq!(back.to_json(), text);
        assert_eq!(back.version, VERSION);
        assert_eq!(back.plant.source(), "identified");
        // Non-finite numbers are `null` in the file and NaN when read back.
        assert!(back.margins.gain_margin.is_nan());
        assert_eq!(back.margins.phase_margin_deg, 60.0);
    }

    #[test]
    fn a_file_without_version_is_version_1() {
        // As written before the version was recorded (the seed design's keys, sorted).
        let text = r#"{"kp": 0.004, "ki": 0.007, "kappa": 1.9, "plant_source": "seed",
            "plant": {"dc_gain": -1.42, "delay_s": 0.0, "den": [1.0, 0.5, 0.1],
                      "max_mag_err_db": 1e-12, "max_phase_err_deg": 3e-11, "num": [-0.1]},
            "margins": {"bandwidth_rad_s": 0.009, "delay_margin_s": 139.5,
                "gain_crossover_rad_s": 0.01, "gain_margin": null, "peak_sensitivity": 1.1,
                "phase_crossover_rad_s": null, "phase_margin_deg": 83.0},
            "design_plants": "seed", "models": []}"#;
        let g = read(&write("v1.json", text)).unwrap();
        assert_eq!(g.version, 1);
        assert_eq!(g.plant.source(), "seed");
        assert_eq!(g.design_plants, Some(DesignPlants::Seed));
    }

    #[test]
    fn an_identified_per_turbine_file_written_before_the_version_reads() {
        // `wakesteer design`'s output before the schema was typed (keys sorted, `null` margins).
        let text = r#"{"kp":0.08716293403199706,"ki":0.006365840749548052,"kappa":3.5453174684348054,"plant_source":"identified","plant":[{"fit":{"delay_s":68.4907059480171,"gain":-1.0611420015012705,"rms_residual":1.7807691054903274,"time_constants_s":[24.234339767219687],"vaf_percent":87.0298008491007},"turbines":[0,3]},{"fit":{"delay_s":0.0,"gain":-1.3798447072547249,"rms_residual":2.5988807542773436,"time_constants_s":[109.5],"vaf_percent":75.05422811752757},"turbines":[0]},{"fit":{"delay_s":100.5725759955964,"gain":-0.9801305068388592,"rms_residual":2.737197656799523,"time_constants_s":[9.753776250662414],"vaf_percent":75.83216719213043},"turbines":[3]}],"margins":{"bandwidth_rad_s":0.004235576914147106,"delay_margin_s":144.55235983317303,"gain_crossover_rad_s":0.006250558087596389,"gain_margin":2.571185119884322,"peak_sensitivity":1.7890897027884813,"phase_crossover_rad_s":0.016231802090233248,"phase_margin_deg":55.38478337085721},"design_plants":"per_turbine","models":[{"designed_on":false,"kappa":3.5266115902797024,"margins":{"bandwidth_rad_s":0.004711513498064568,"delay_margin_s":155.7324043793924,"gain_crossover_rad_s":0.006695809919858584,"gain_margin":3.2134132245292086,"peak_sensitivity":1.6049286112852554,"phase_crossover_rad_s":0.020225000961728308,"phase_margin_deg":59.745436392327875},"turbines":[0,3]},{"designed_on":true,"kappa":3.5221872906627256,"margins":{"bandwidth_rad_s":0.005089052717156547,"delay_margin_s":144.55235983317303,"gain_crossover_rad_s":0.007002531613392031,"gain_margin":null,"peak_sensitivity":1.3139681093342666,"phase_crossover_rad_s":null,"phase_margin_deg":57.996648389727625},"turbines":[0]},{"designed_on":true,"kappa":3.5453174684348054,"margins":{"bandwidth_rad_s":0.004235576914147106,"delay_margin_s":154.64968276088442,"gain_crossover_rad_s":0.006250558087596389,"gain_margin":2.571185119884322,"peak_sensitivity":1.7890897027884813,"phase_crossover_rad_s":0.016231802090233248,"phase_margin_deg":55.38478337085721},"turbines":[3]}]}"#;
        let g = read(&write("v1-identified.json", text)).unwrap();
        assert_eq!(g.design_plants, Some(DesignPlants::PerTurbine));
        let RecordedPlant::Identified(models) = &g.plant else {
            panic!("identified");
        };
        assert_eq!(models.len(), 3);
        assert_eq!(models[2].turbines, vec![3]);
        assert!(g.models[1].margins.gain_margin.is_nan());
    }

    #[test]
    fn an_unknown_version_is_an_error_naming_it() {
        let mut v: serde_json::Value = serde_json::from_str(
            &identified(0.005, 0.001, vec![model(vec![0], fit(-1.0, 30.0, 10.0))]).to_json(),
        )
        .unwrap();
        v["version"] = serde_json::json!(7);
        let e = read(&write("v7.json", &v.to_string()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("v7.json") && e.contains("version") && e.contains('7'),
            "{e}"
        );
    }

    #[test]
    fn gains_must_stabilise_every_recorded_model_not_only_the_last() {
        // A slow, short-delay design model (last) and a long-delay T1 model: a PI that
        // stabilises the first can destabilise the second.
        let slow = model(vec![0, 3], fit(-1.0, 100.0, 1.0));
        let delayed = model(vec![0], fit(-1.0, 5.0, 60.0));
        let (kp, ki) = (1.5, 0.01);
        let last_only = identified(kp, ki, vec![slow.clone()]);
        last_only.validate(Path::new("last.json")).unwrap();
        let both = identified(kp, ki, vec![delayed, slow]);
        let e = both.validate(Path::new("both.json")).unwrap_err();
        assert!(matches!(e, StudyError::UnstableGains { .. }), "{e}");
        let text = e.to_string();
        assert!(
            text.contains("both.json") && text.contains("T1 model"),
            "{text}"
        );
        assert!(!text.contains("pooled"), "{text}");
    }

    #[test]
    fn models_out_of_the_order_of_plant_are_refused() {
        let mut g = identified(0.005, 0.001, vec![model(vec![0], fit(-1.0, 30.0, 10.0))]);
        g.models = vec![ModelRecord {
            turbines: vec![3],
            designed_on: true,
            kappa: 2.0,
            margins: margins(),
        }];
        let e = g.validate(Path::new("g.json")).unwrap_err().to_string();
        assert!(e.contains("models"), "{e}");
    }
}
