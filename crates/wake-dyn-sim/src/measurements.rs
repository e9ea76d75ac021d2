//! What the sensors report after a step: per turbine ([`TurbineMeasurement`]) and per lidar
//! ([`LidarScan`]), together in [`Measurements`].

/// What one turbine reports after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TurbineMeasurement {
    /// Electrical power (W).
    pub power_w: f64,
    /// Yaw misalignment against the local flow at the rotor, FLORIS sign, as the nacelle's
    /// vane measures it (the relative wind; with `SimConfig::vane_bias_deg` added) (deg).
    pub yaw_deg: f64,
    /// Meteorological direction the nacelle faces (deg).
    pub nacelle_direction_deg: f64,
    /// Meteorological direction of the rotor-averaged local flow as the vane measures it
    /// (with `SimConfig::vane_bias_deg` added) (deg).
    pub local_wind_direction_deg: f64,
    /// Cubic mean of the rotor-point speeds (m/s).
    pub rotor_average_velocity_mps: f64,
    /// The speed fed to the power table (m/s).
    pub rotor_effective_velocity_mps: f64,
    /// Ct·cos γ.
    pub thrust_coefficient: f64,
    /// Axial induction.
    pub axial_induction: f64,
    /// Turbulence intensity at the rotor (ambient with wake-added, with GCH's yaw-added
    /// mixing: FLORIS's `get_turbine_TIs`).
    pub turbulence_intensity: f64,
    /// Truth: the wake centre's lateral offset y' (turbine frame of the current mean wind)
    /// at the configured distance downstream (m); NaN until the wake has reached it.
    pub wake_centre_m: f64,
    /// Truth: the meteorological direction of the inflow at the hub without turbulence and
    /// wakes — the mean turned by the direction drift, with the travelling events; no vane
    /// bias (deg).
    pub inflow_direction_deg: f64,
}

impl TurbineMeasurement {
    /// The measurement with the vane's bias `vane_bias_deg` (> 0: clockwise of the true)
    /// on what the vane measures: the local wind direction and the relative wind (the yaw
    /// misalignment, kept in [−180, 180)). A bias of 0 leaves every bit.
    pub(crate) fn read_by_vane(mut self, vane_bias_deg: f64) -> Self {
        if vane_bias_deg != 0.0 {
            self.local_wind_direction_deg =
                (self.local_wind_direction_deg + vane_bias_deg).rem_euclid(360.0);
            self.yaw_deg = (self.yaw_deg + vane_bias_deg + 180.0).rem_euclid(360.0) - 180.0;
        }
        self
    }
}

/// One lidar's latest scan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LidarScan {
    /// When it was taken (s).
    pub time_s: f64,
    /// Whether it was taken in the step just done.
    pub fresh: bool,
    /// Line-of-sight speeds, one per focus point; NaN for a dropout (m/s).
    pub vlos_mps: Vec<f64>,
}

/// Everything a controller sees after a step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurements {
    /// Simulation time (s).
    pub time_s: f64,
    /// One per turbine, layout order.
    pub turbines: Vec<TurbineMeasurement>,
    /// Sum of the turbine powers (W).
    pub farm_power_w: f64,
    /// One per turbine when lidars are configured, else empty.
    pub lidars: Vec<LidarScan>,
}
