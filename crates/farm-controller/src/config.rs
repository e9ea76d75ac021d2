//! The controller's configuration (TOML), with defaults and validation.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::conditions::ConditionFilterConfig;
use crate::error::ConfigError;
use crate::limits::ActuatorLimits;
use crate::pi::{
    AntiWindup, Discretisation, PiGains, check_finite, check_non_negative, check_positive,
};
use crate::table::TiInterpolation;

/// What the controller does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// No wake steering: each turbine follows the `baseline` behaviour.
    Baseline,
    /// Feedforward yaw only.
    Feedforward,
    /// Feedforward yaw plus the PI wake-position feedback.
    FeedforwardFeedback,
}

impl Mode {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Mode::Baseline => "baseline",
            Mode::Feedforward => "feedforward",
            Mode::FeedforwardFeedback => "feedforward_feedback",
        }
    }
}

/// What a turbine does without wake steering (the `baseline` mode, and disabled turbines).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    /// Aligned with the turbine's (filtered) measured wind direction: yaw 0.
    #[default]
    Greedy,
    /// The nacelle direction held fixed in the ground frame where it was when the turbine
    /// entered the baseline (the paper's "no yaw actuation").
    Held,
}

/// Where the feedforward yaw and desired wake centres come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum FeedforwardConfig {
    /// Scheduled from a yaw table (docs/yaw-table-format.md) on the farm's measured conditions;
    /// each turbine's yaw is relative to its own filtered measured wind direction.
    Table {
        /// Where the table comes from: `table_path` in a config file (a relative path is
        /// relative to the config file), or a table the caller holds.
        #[serde(rename = "table_path")]
        table: TableSource,
        /// Interpolation in turbulence intensity.
        #[serde(default)]
        ti_interpolation: TiInterpolation,
    },
    /// Fixed set-points, one per turbine.
    Fixed {
        /// Feedforward yaw per turbine (deg, FLORIS sign).
        yaw_deg: Vec<f64>,
        /// Desired wake centre per turbine (m, turbine frame y'); needed by the feedback.
        wake_centre_m: Vec<f64>,
        /// If set, the yaw is relative to this fixed direction (deg), so the nacelles hold
        /// `wind_direction_deg − yaw_deg` in the ground frame (the paper's FF case); if not, it is
        /// relative to each turbine's filtered measured direction.
        #[serde(default)]
        wind_direction_deg: Option<f64>,
    },
}

/// Where a feedforward yaw table comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TableSource {
    /// A table file (docs/yaw-table-format.md), read by [`crate::FarmController::new`].
    File(PathBuf),
    /// A table already in memory, handed to [`crate::FarmController::with_table`] (a program
    /// that built it, e.g. the wakesteer study); such a config has no file to write.
    InMemory,
}

impl Serialize for TableSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::File(path) => path.serialize(s),
            Self::InMemory => Err(serde::ser::Error::custom(
                "an in-memory yaw table has no `table_path` to write",
            )),
        }
    }
}

impl<'de> Deserialize<'de> for TableSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        PathBuf::deserialize(d).map(Self::File)
    }
}

/// The feedback's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackConfig {
    /// Proportional gain Kp (deg/m), e.g. from `hinf-tune`.
    pub kp_deg_per_m: f64,
    /// Integral gain Ki (deg/(m·s)).
    pub ki_deg_per_m_s: f64,
    /// Discretisation of the integrator.
    #[serde(default)]
    pub discretisation: Discretisation,
    /// Anti-windup scheme.
    #[serde(default)]
    pub anti_windup: AntiWindup,
    /// How long (s) an invalid wake estimate holds the last correction before it decays.
    #[serde(default = "default_dropout_timeout_s")]
    pub dropout_timeout_s: f64,
    /// Time constant (s) of the correction's decay after the timeout, and of its fade-out when
    /// the feedback is switched off or the turbine disabled; 0 drops it at once.
    #[serde(default = "default_decay_s")]
    pub decay_time_s: f64,
}

fn default_dropout_timeout_s() -> f64 {
    60.0
}

fn default_decay_s() -> f64 {
    120.0
}

impl FeedbackConfig {
    /// The continuous gains.
    pub fn gains(&self) -> PiGains {
        PiGains {
            kp_deg_per_m: self.kp_deg_per_m,
            ki_deg_per_m_s: self.ki_deg_per_m_s,
        }
    }
}

/// The whole controller configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Controller sample time (s).
    pub ts_s: f64,
    /// The mode at start.
    pub mode: Mode,
    /// Turbines, in the order of `Measurements` and `YawCommands`.
    pub turbine_names: Vec<String>,
    /// What turbines do without wake steering.
    #[serde(default)]
    pub baseline: Baseline,
    /// Turbines excluded from wake steering at start (they follow `baseline`).
    #[serde(default)]
    pub disabled_turbines: Vec<String>,
    /// Feedforward source; needed by the feedforward modes.
    #[serde(default)]
    pub feedforward: Option<FeedforwardConfig>,
    /// Feedback settings; needed by `feedforward_feedback` (and by a later switch to it).
    #[serde(default)]
    pub feedback: Option<FeedbackConfig>,
    /// Yaw bounds and rate.
    #[serde(default)]
    pub actuator: ActuatorLimits,
    /// Low-pass and hysteresis on the measured conditions.
    #[serde(default)]
    pub conditions: ConditionFilterConfig,
    /// Directory that relative paths are resolved against (set by [`ControllerConfig::from_path`]).
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

impl ControllerConfig {
    /// Parses a TOML config; relative paths resolve against the current directory.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        Ok(toml::from_str(text)?)
    }

    /// Reads a TOML config file; relative paths resolve against its directory.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        let mut config = Self::from_toml_str(&text)?;
        config.base_dir = path.parent().map(Path::to_path_buf);
        Ok(config)
    }

    /// The table path with `base_dir` applied, if the feedforward reads a table file.
    pub fn resolved_table_path(&self) -> Option<PathBuf> {
        match &self.feedforward {
            Some(FeedforwardConfig::Table {
                table: TableSource::File(path),
                ..
            }) => Some(match &self.base_dir {
                Some(dir) if path.is_relative() => dir.join(path),
                _ => path.clone(),
            }),
            _ => None,
        }
    }

    /// Index of a named turbine.
    pub(crate) fn index_of(&self, field: &str, name: &str) -> Result<usize, ConfigError> {
        self.turbine_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ConfigError::BadTurbineName {
                field: field.into(),
                name: name.into(),
                reason: "unknown turbine",
            })
    }

    /// Checks everything that does not need the table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("ts_s", self.ts_s)?;
        if self.turbine_names.is_empty() {
            return Err(ConfigError::WrongLength {
                field: "turbine_names".into(),
                expected: 1,
                found: 0,
            });
        }
        for (i, name) in self.turbine_names.iter().enumerate() {
            if self.turbine_names[..i].contains(name) {
                return Err(ConfigError::BadTurbineName {
                    field: "turbine_names".into(),
                    name: name.clone(),
                    reason: "repeated turbine",
                });
            }
        }
        for name in &self.disabled_turbines {
            self.index_of("disabled_turbines", name)?;
        }
        if let Some(names) = &self.conditions.reference_turbines {
            if names.is_empty() {
                return Err(ConfigError::WrongLength {
                    field: "conditions.reference_turbines".into(),
                    expected: 1,
                    found: 0,
                });
            }
            for name in names {
                self.index_of("conditions.reference_turbines", name)?;
            }
        }
        self.actuator.validate()?;
        self.conditions.validate()?;
        let n = self.turbine_names.len();
        if let Some(FeedforwardConfig::Fixed {
            yaw_deg,
            wake_centre_m,
            wind_direction_deg,
        }) = &self.feedforward
        {
            for (field, values) in [
                ("feedforward.yaw_deg", yaw_deg),
                ("feedforward.wake_centre_m", wake_centre_m),
            ] {
                if values.len() != n {
                    return Err(ConfigError::WrongLength {
                        field: field.into(),
                        expected: n,
                        found: values.len(),
                    });
                }
                for (k, &v) in values.iter().enumerate() {
                    check_finite(&format!("{field}[{k}]"), v)?;
                }
            }
            if let Some(d) = wind_direction_deg {
                check_finite("feedforward.wind_direction_deg", *d)?;
            }
        }
        if let Some(fb) = &self.feedback {
            check_finite("feedback.kp_deg_per_m", fb.kp_deg_per_m)?;
            check_finite("feedback.ki_deg_per_m_s", fb.ki_deg_per_m_s)?;
            for (field, v) in [
                ("feedback.dropout_timeout_s", fb.dropout_timeout_s),
                ("feedback.decay_time_s", fb.decay_time_s),
            ] {
                check_non_negative(field, v)?;
            }
        }
        self.check_mode(self.mode)
    }

    /// Checks the sections a mode needs are present.
    pub(crate) fn check_mode(&self, mode: Mode) -> Result<(), ConfigError> {
        let needs_ff = matches!(mode, Mode::Feedforward | Mode::FeedforwardFeedback);
        if needs_ff && self.feedforward.is_none() {
            return Err(ConfigError::MissingSection {
                mode: mode.name(),
                section: "feedforward",
            });
        }
        if mode == Mode::FeedforwardFeedback && self.feedback.is_none() {
            return Err(ConfigError::MissingSection {
                mode: mode.name(),
                section: "feedback",
            });
        }
        Ok(())
    }
}
