//! Closes the loop on a toy plant to show the API: three turbines whose wake centre follows the
//! yaw through a first-order lag and a dead time (y = −g·yaw, g = 1.4 m/deg as the paper's
//! identified plant), with lidar noise, dropouts, and a lateral drift of the wakes from t = 1000 s
//! (the paper's cross-wind, as a disturbance). Feedforward alone is compared with feedforward +
//! feedback, using the paper's PI gains.
//!
//! Run: `cargo run -p farm-controller --release --example toy_plant`

use std::collections::VecDeque;

use farm_controller::{
    ControllerConfig, FarmController, Measurements, Mode, TurbineMeasurement, YawCommands,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const CONFIG: &str = r#"
ts_s = 1.0
mode = "feedforward_feedback"
turbine_names = ["T1", "T2", "T3"]

[feedforward]
source = "fixed"
yaw_deg = [30.0, 25.0, 0.0]          # the paper's optimum, FLORIS sign
wake_centre_m = [-43.2, -44.4, -11.7] # the paper's predicted wake centres 3 D downstream
wind_direction_deg = 270.0            # nacelles held in the ground frame, as the paper's FF

[feedback]
kp_deg_per_m = 3.94e-4                # the paper's PI
ki_deg_per_m_s = 0.0014
dropout_timeout_s = 30.0
decay_time_s = 120.0

[actuator]
yaw_min_deg = -40.0
yaw_max_deg = 40.0
rate_deg_s = 0.3
"#;

/// Yaw → wake centre: y = −g·yaw(t − delay) through a first-order lag, plus a disturbance.
struct ToyWake {
    gain_m_per_deg: f64,
    a: f64,
    lag_state_m: f64,
    delay: VecDeque<f64>,
}

impl ToyWake {
    fn new(tau_s: f64, delay_s: f64, ts_s: f64) -> Self {
        Self {
            gain_m_per_deg: 1.4,
            a: (-ts_s / tau_s).exp(),
            lag_state_m: 0.0,
            delay: std::iter::repeat_n(0.0, (delay_s / ts_s).round() as usize).collect(),
        }
    }

    fn step(&mut self, yaw_deg: f64, disturbance_m: f64) -> f64 {
        self.delay.push_back(yaw_deg);
        let delayed = self.delay.pop_front().unwrap_or(yaw_deg);
        self.lag_state_m =
            self.a * self.lag_state_m + (1.0 - self.a) * (-self.gain_m_per_deg * delayed);
        self.lag_state_m + disturbance_m
    }
}

/// Runs 4000 s in `mode`; returns the RMS wake-centre error per turbine over the last 1000 s
/// and the final yaw commands.
fn run(mode: Mode, seed: u64) -> Result<(Vec<f64>, YawCommands), Box<dyn std::error::Error>> {
    let config = ControllerConfig::from_toml_str(CONFIG)?;
    let mut controller = FarmController::new(&config)?;
    controller.set_mode(mode)?;
    let ts = controller.ts_s();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 3.0)?;
    // Wake travel to 3 D at 8 m/s ≈ 67 s; the wake settles with a 60 s lag.
    let mut plants: Vec<ToyWake> = (0..3).map(|_| ToyWake::new(60.0, 67.0, ts)).collect();
    let mut wake_m = [0.0; 3];
    let mut squares = [0.0; 3];
    let mut count = 0usize;
    let mut last = YawCommands::default();
    for i in 0..4000 {
        let t = i as f64 * ts;
        let measurements = Measurements {
            turbines: (0..3)
                .map(|k| TurbineMeasurement {
                    wind_direction_deg: 270.0,
                    wind_speed_mps: 8.0,
                    turbulence_intensity: 0.06,
                    nacelle_direction_deg: last
                        .turbines
                        .get(k)
                        .map_or(270.0, |c| c.nacelle_direction_deg),
                    // 5 % of lidar scans find no wake.
                    wake_centre_m: (!rng.random_bool(0.05))
                        .then(|| wake_m[k] + noise.sample(&mut rng)),
                })
                .collect(),
        };
        last = controller.step(t, &measurements)?.clone();
        // From t = 1000 s the wakes drift 10 m toward +y' (the cross-wind).
        let drift_m = if t >= 1000.0 { 10.0 } else { 0.0 };
        for (k, plant) in plants.iter_mut().enumerate() {
            wake_m[k] = plant.step(last.turbines[k].yaw_deg, drift_m);
            if t >= 3000.0 {
                let setpoint = last.turbines[k].wake_centre_setpoint_m.unwrap_or(0.0);
                squares[k] += (wake_m[k] - setpoint).powi(2);
            }
        }
        if t >= 3000.0 {
            count += 1;
        }
    }
    let rms = squares.iter().map(|s| (s / count as f64).sqrt()).collect();
    Ok((rms, last))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = 7;
    let (ff, _) = run(Mode::Feedforward, seed)?;
    let (ff_fb, last) = run(Mode::FeedforwardFeedback, seed)?;
    println!("RMS wake-centre error over 3000–4000 s (m), seed {seed}; FF+FB yaw at 4000 s:");
    println!("turbine   FF      FF+FB   yaw (deg) = FF + FB");
    for k in 0..3 {
        let c = &last.turbines[k];
        println!(
            "T{}      {:6.2}  {:6.2}   {:6.2} = {:.1} + {:.2}",
            k + 1,
            ff[k],
            ff_fb[k],
            c.yaw_deg,
            c.feedforward_yaw_deg,
            c.feedback_yaw_deg
        );
    }
    Ok(())
}
