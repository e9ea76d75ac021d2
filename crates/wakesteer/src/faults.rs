//! Injected faults (`[[faults]]` in the study file) and the closed loop's sensor supervision.
//!
//! Each fault has a kind, the turbines it hits (`"T1"`…), and an interval `[start_s, end_s)` of
//! simulated time. Plant faults are switched in the simulator (wake-dyn-sim: a stuck yaw drive,
//! a shut-down turbine, a misaligned lidar); measurement faults are applied to a copy of what
//! the simulator measured, between the plant and the estimator/controller (a lidar that returns
//! nothing, NaN or ±∞ in any measured quantity, a biased vane). docs/farm-controller.md
//! ("Faults and the closed loop") says what each does and what the loop does about it.
//!
//! ```toml
//! [[faults]]
//! kind = "lidar_dropout"       # the lidar returns no data
//! turbines = ["T4"]
//! start_s = 3600.0
//! end_s = 3900.0
//!
//! [[faults]]
//! kind = "non_finite"          # a sensor delivers NaN, inf or -inf
//! quantity = "wind_direction"  # wind_direction | wind_speed | turbulence_intensity |
//! value = "inf"                #   nacelle_direction | power | lidar_los; value nan | inf | -inf
//! turbines = ["T1", "T2"]
//! start_s = 1200.0
//! end_s = 1260.0
//!
//! [[faults]]
//! kind = "vane_bias"           # also: stuck_yaw, shutdown, lidar_misalignment (offset_deg)
//! bias_deg = 5.0
//! turbines = ["T2"]
//! start_s = 2000.0
//! end_s = 5000.0
//! ```

use serde::{Deserialize, Serialize};
use wake_dyn_sim::{Measurements, Simulation};

use crate::error::{Result, StudyError};
use farm_controller::angle::wrap_180;

/// What a fault does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The lidar returns no data (every line-of-sight speed NaN).
    LidarDropout,
    /// `quantity` reads `value` (NaN, +∞ or −∞).
    NonFinite,
    /// The yaw drive does not move (plant).
    StuckYaw,
    /// The turbine is shut down: no power, no thrust, no wake (plant).
    Shutdown,
    /// The wind vane reads `bias_deg` too far clockwise (measurement).
    VaneBias,
    /// The lidar is mounted `offset_deg` off the nacelle axis (plant; undetectable from the
    /// loop's own signals).
    LidarMisalignment,
}

/// A measured quantity a `non_finite` fault corrupts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The vane's wind direction.
    WindDirection,
    /// The wind speed.
    WindSpeed,
    /// The turbulence intensity.
    TurbulenceIntensity,
    /// The nacelle direction (the yaw sensor).
    NacelleDirection,
    /// The electrical power.
    Power,
    /// Every line-of-sight speed of the lidar.
    LidarLos,
}

/// The value a `non_finite` fault delivers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum NonFiniteValue {
    /// NaN (default).
    #[default]
    #[serde(rename = "nan")]
    Nan,
    /// +∞.
    #[serde(rename = "inf")]
    Inf,
    /// −∞.
    #[serde(rename = "-inf")]
    NegInf,
}

impl NonFiniteValue {
    /// The number.
    pub fn value(self) -> f64 {
        match self {
            NonFiniteValue::Nan => f64::NAN,
            NonFiniteValue::Inf => f64::INFINITY,
            NonFiniteValue::NegInf => f64::NEG_INFINITY,
        }
    }
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// What the fault does.
    pub kind: FaultKind,
    /// The turbines it hits, by name (`"T1"` … in layout order).
    pub turbines: Vec<String>,
    /// Start (s of simulated time).
    pub start_s: f64,
    /// End (s), after `start_s`; the fault is active on `[start_s, end_s)`.
    pub end_s: f64,
    /// `non_finite` only: the quantity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<Quantity>,
    /// `non_finite` only: `"nan"` (default), `"inf"` or `"-inf"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<NonFiniteValue>,
    /// `vane_bias` only: the vane's error (deg, added to the direction it reads).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_deg: Option<f64>,
    /// `lidar_misalignment` only: the mounting error (deg, |·| < 45).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_deg: Option<f64>,
}

impl FaultSpec {
    /// Whether the fault is active at `time_s`.
    pub fn active(&self, time_s: f64) -> bool {
        self.start_s <= time_s && time_s < self.end_s
    }

    /// Checks the entry against a farm of `n` turbines; `field` names it (`faults[2]`).
    pub fn validate(&self, field: &str, n: usize) -> Result<()> {
        let bad = |key: &str, value: f64, expected: &'static str| StudyError::InvalidValue {
            field: format!("{field}.{key}"),
            value,
            expected,
        };
        if !(self.start_s.is_finite() && self.start_s >= 0.0) {
            return Err(bad("start_s", self.start_s, "finite and >= 0"));
        }
        if !(self.end_s.is_finite() && self.end_s > self.start_s) {
            return Err(bad("end_s", self.end_s, "finite and > start_s"));
        }
        if self.turbines.is_empty() {
            return Err(bad("turbines", 0.0, "at least one turbine name"));
        }
        for (i, name) in self.turbines.iter().enumerate() {
            if turbine_index(name, n).is_none() {
                return Err(StudyError::Parse {
                    what: "study".into(),
                    path: format!("{field}.turbines[{i}]"),
                    message: format!("unknown turbine `{name}` (the farm has T1 … T{n})"),
                });
            }
        }
        // Each parameter belongs to one kind; a parameter given to another is a mistake.
        let parameters = [
            ("quantity", self.quantity.is_some(), FaultKind::NonFinite),
            ("value", self.value.is_some(), FaultKind::NonFinite),
            ("bias_deg", self.bias_deg.is_some(), FaultKind::VaneBias),
            (
                "offset_deg",
                self.offset_deg.is_some(),
                FaultKind::LidarMisalignment,
            ),
        ];
        for (key, given, owner) in parameters {
            if given && self.kind != owner {
                return Err(StudyError::Parse {
                    what: "study".into(),
                    path: format!("{field}.{key}"),
                    message: format!("`{key}` belongs to kind `{}` faults only", owner.key()),
                });
            }
        }
        let missing = |key: &str| StudyError::Parse {
            what: "study".into(),
            path: format!("{field}.{key}"),
            message: format!("a `{}` fault needs `{key}`", self.kind.key()),
        };
        match self.kind {
            FaultKind::NonFinite if self.quantity.is_none() => return Err(missing("quantity")),
            FaultKind::VaneBias => {
                let b = self.bias_deg.ok_or_else(|| missing("bias_deg"))?;
                if !(b.is_finite() && b.abs() < 180.0) {
                    return Err(bad("bias_deg", b, "finite, |bias| < 180"));
                }
            }
            FaultKind::LidarMisalignment => {
                let o = self.offset_deg.ok_or_else(|| missing("offset_deg"))?;
                if !(o.is_finite() && o.abs() < 45.0) {
                    return Err(bad("offset_deg", o, "finite, |offset| < 45"));
                }
            }
            _ => {}
        }
        Ok(())
    }
}

impl FaultKind {
    /// The key used in the study file.
    pub fn key(self) -> &'static str {
        match self {
            FaultKind::LidarDropout => "lidar_dropout",
            FaultKind::NonFinite => "non_finite",
            FaultKind::StuckYaw => "stuck_yaw",
            FaultKind::Shutdown => "shutdown",
            FaultKind::VaneBias => "vane_bias",
            FaultKind::LidarMisalignment => "lidar_misalignment",
        }
    }

    /// Whether the loop takes the turbine's feedback off (back to the feedforward) while the
    /// fault lasts: the faults that leave it without a usable wake estimate. A stuck drive is
    /// seen only once its command has moved away from it ([`Supervisor`]).
    pub fn drops_feedback(self, quantity: Option<Quantity>) -> bool {
        match self {
            FaultKind::LidarDropout | FaultKind::Shutdown | FaultKind::StuckYaw => true,
            FaultKind::NonFinite => matches!(
                quantity,
                Some(Quantity::LidarLos | Quantity::NacelleDirection)
            ),
            FaultKind::VaneBias | FaultKind::LidarMisalignment => false,
        }
    }
}

/// `T<k>` (1-based) → k − 1, if inside a farm of `n`.
pub fn turbine_index(name: &str, n: usize) -> Option<usize> {
    let k: usize = name.strip_prefix('T')?.parse().ok()?;
    (1..=n).contains(&k).then(|| k - 1)
}

/// The study's faults resolved to turbine indices, applied step by step.
#[derive(Debug, Clone)]
pub struct FaultInjector {
    faults: Vec<(FaultSpec, Vec<usize>)>,
    stuck: Vec<bool>,
    shut_down: Vec<bool>,
    offset_deg: Vec<f64>,
}

impl FaultInjector {
    /// The injector of `specs` (validated by the study) for `n` turbines.
    pub fn new(specs: &[FaultSpec], n: usize) -> Self {
        let faults = specs
            .iter()
            .map(|f| {
                let ks = f
                    .turbines
                    .iter()
                    .filter_map(|name| turbine_index(name, n))
                    .collect();
                (f.clone(), ks)
            })
            .collect();
        Self {
            faults,
            stuck: vec![false; n],
            shut_down: vec![false; n],
            offset_deg: vec![0.0; n],
        }
    }

    /// Whether there is nothing to inject.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Switches the plant faults active during the step starting at `time_s`.
    pub fn apply_plant(&mut self, sim: &mut Simulation, time_s: f64) -> Result<()> {
        if self.faults.is_empty() {
            return Ok(());
        }
        let n = self.stuck.len();
        for k in 0..n {
            let (mut stuck, mut down, mut offset) = (false, false, 0.0);
            for (f, _) in self
                .faults
                .iter()
                .filter(|(f, ks)| ks.contains(&k) && f.active(time_s))
            {
                match f.kind {
                    FaultKind::StuckYaw => stuck = true,
                    FaultKind::Shutdown => down = true,
                    FaultKind::LidarMisalignment => offset += f.offset_deg.unwrap_or(0.0),
                    _ => {}
                }
            }
            if stuck != self.stuck[k] {
                sim.set_yaw_stuck(k, stuck)?;
                self.stuck[k] = stuck;
            }
            if down != self.shut_down[k] {
                sim.set_shut_down(k, down)?;
                self.shut_down[k] = down;
            }
            #[allow(
                clippy::float_cmp,
                reason = "a change detector: the schedule's offsets are set, not computed"
            )]
            let offset_changed = offset != self.offset_deg[k];
            if offset_changed {
                sim.set_lidar_offset_deg(k, offset)?;
                self.offset_deg[k] = offset;
            }
        }
        Ok(())
    }

    /// Applies the measurement faults active at `seen.time_s` to `seen` (a copy of the
    /// simulator's measurements).
    pub fn apply_measurements(&self, seen: &mut Measurements) {
        let time_s = seen.time_s;
        for (f, ks) in self.faults.iter().filter(|(f, _)| f.active(time_s)) {
            for &k in ks {
                let t = &mut seen.turbines[k];
                match (f.kind, f.quantity) {
                    (FaultKind::LidarDropout, _)
                    | (FaultKind::NonFinite, Some(Quantity::LidarLos)) => {
                        let v = match f.kind {
                            FaultKind::NonFinite => f.value.unwrap_or_default().value(),
                            _ => f64::NAN,
                        };
                        if let Some(scan) = seen.lidars.get_mut(k) {
                            scan.vlos_mps.fill(v);
                        }
                    }
                    (FaultKind::NonFinite, Some(q)) => {
                        let v = f.value.unwrap_or_default().value();
                        match q {
                            Quantity::WindDirection => t.local_wind_direction_deg = v,
                            Quantity::WindSpeed => t.rotor_average_velocity_mps = v,
                            Quantity::TurbulenceIntensity => t.turbulence_intensity = v,
                            Quantity::NacelleDirection => t.nacelle_direction_deg = v,
                            Quantity::Power => t.power_w = v,
                            Quantity::LidarLos => {}
                        }
                    }
                    (FaultKind::VaneBias, _) => {
                        let b = f.bias_deg.unwrap_or(0.0);
                        t.local_wind_direction_deg =
                            (t.local_wind_direction_deg + b).rem_euclid(360.0);
                    }
                    _ => {}
                }
            }
        }
    }
}

/// What the loop's sensor supervision did to one turbine at a control step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Supervision {
    /// The measured power is 0 (finite): the turbine is not operating, it sheds no wake to
    /// steer, and its wake estimate is withheld from the controller.
    pub not_operating: bool,
    /// The nacelle has been further than [`Supervisor::YAW_TRACKING_DEG`] from its command for
    /// [`Supervisor::YAW_TRACKING_S`]: the drive does not follow, the estimate is withheld.
    pub yaw_not_following: bool,
}

impl Supervision {
    /// Whether the turbine's wake estimate is withheld (its feedback holds, then decays to the
    /// feedforward).
    pub fn withheld(&self) -> bool {
        self.not_operating || self.yaw_not_following
    }
}

/// The closed loop's checks between the sensors and the controller: non-finite samples are
/// counted and handed on as missing (NaN), and a turbine that does not operate or whose yaw
/// drive does not follow gets no wake estimate (docs/farm-controller.md).
#[derive(Debug, Clone)]
pub struct Supervisor {
    /// Per turbine: non-finite samples received (each field of each control step counts once;
    /// a lidar scan with any non-finite LOS counts once).
    pub non_finite_samples: Vec<usize>,
    state: Vec<Supervision>,
    /// Per turbine: since when the nacelle has been off its command (NaN: it is not).
    off_command_since_s: Vec<f64>,
}

impl Supervisor {
    /// Tracking error (deg) beyond which a yaw drive is suspected: the drive normally follows
    /// its rate-limited command within one step (0.3°).
    pub const YAW_TRACKING_DEG: f64 = 2.0;
    /// How long (s) the tracking error must last before the drive is declared not following.
    pub const YAW_TRACKING_S: f64 = 10.0;

    /// Supervision of `n` turbines.
    pub fn new(n: usize) -> Self {
        Self {
            non_finite_samples: vec![0; n],
            state: vec![Supervision::default(); n],
            off_command_since_s: vec![f64::NAN; n],
        }
    }

    /// The supervision of turbine `k` at the last control step.
    pub fn state(&self, k: usize) -> Supervision {
        self.state[k]
    }

    /// Counts and replaces the non-finite samples of `seen` by NaN ("missing", which the
    /// estimator and the controller handle; ±∞ would be refused as a broken data path).
    pub fn sanitise(&mut self, seen: &mut Measurements) {
        for (k, t) in seen.turbines.iter_mut().enumerate() {
            for v in [
                &mut t.local_wind_direction_deg,
                &mut t.rotor_average_velocity_mps,
                &mut t.turbulence_intensity,
                &mut t.nacelle_direction_deg,
                &mut t.power_w,
            ] {
                if !v.is_finite() {
                    self.non_finite_samples[k] += 1;
                    *v = f64::NAN;
                }
            }
            if let Some(scan) = seen.lidars.get_mut(k).filter(|s| s.fresh) {
                // NaN is the lidar's own dropout mark; only ±∞ is a broken value.
                if scan.vlos_mps.iter().any(|v| v.is_infinite()) {
                    self.non_finite_samples[k] += 1;
                    for v in scan.vlos_mps.iter_mut().filter(|v| v.is_infinite()) {
                        *v = f64::NAN;
                    }
                }
            }
        }
    }

    /// Updates turbine `k`'s supervision at `time_s` from its (sanitised) measurement and the
    /// nacelle direction last commanded (NaN before the first command).
    pub fn update(
        &mut self,
        k: usize,
        time_s: f64,
        power_w: f64,
        nacelle_deg: f64,
        commanded_nacelle_deg: f64,
    ) -> Supervision {
        let s = &mut self.state[k];
        // A missing power reading keeps the last verdict.
        if power_w.is_finite() {
            s.not_operating = power_w <= 0.0;
        }
        if nacelle_deg.is_finite() && commanded_nacelle_deg.is_finite() {
            let off = wrap_180(commanded_nacelle_deg - nacelle_deg).abs();
            let since = &mut self.off_command_since_s[k];
            if off > Self::YAW_TRACKING_DEG {
                if since.is_nan() {
                    *since = time_s;
                }
                s.yaw_not_following = time_s - *since >= Self::YAW_TRACKING_S;
            } else {
                *since = f64::NAN;
                s.yaw_not_following = false;
            }
        }
        *s
    }
}
