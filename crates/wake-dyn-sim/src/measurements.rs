//! What the sensors report after a step: per turbine ([`TurbineMeasurement`]) and per lidar
//! ([`LidarScan`]), together in [`Measurements`].

/// What one turbine reports after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TurbineMeasurement {
    /// Electrical power (W).
    pub power_w: f64,
    /// Yaw misalignment against the local flow at the rotor, FLORIS sign (deg).
    pub yaw_deg: f64,
    /// Meteorological direction the nacelle faces (deg).
    pub nacelle_direction_deg: f64,
    /// Meteorological direction of the rotor-averaged local flow (deg).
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
