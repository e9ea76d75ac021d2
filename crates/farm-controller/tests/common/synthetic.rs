//! A synthetic farm for the adaptive-feedforward tests and the forgetting-time example: the
//! lidar wake-centre estimates a plant with a known (offset, deflection gain) gives, made by
//! geometry in the ground frame (docs/conventions.md) — independent of the estimator's
//! observation formula — plus AR(1) meander and random dropouts. Deterministic given the seed.
//!
//! The stand-in wake: a smooth deflection δ(γ, x) = −S·sin γ·cos²γ·ln(1 + x/L) / ln(1 + X/L),
//! S = 100 m, L = 2 D, X = 3 D (D = 178.3 m, the study's DTU 10 MW): −35 m at 25° at the scan,
//! −1.7 m/deg at 0°, close to the study's wake centres (−34.5 m at 3 D). It grows with x, so the
//! estimator's model (δ at the scan distance along the measured flow) is off by the wake's
//! growth over the few metres between the two frames' scan points, as a real model would be.
#![allow(dead_code)]

use farm_controller::adapt::{
    Deflection, Estimate, EstimatorError, OffsetGainEstimator, WakeObservation,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Rotor diameter (m).
pub const D_M: f64 = 178.3;
/// The scan distance, 3 D (m).
pub const SCAN_M: f64 = 3.0 * D_M;
const AMPLITUDE_M: f64 = 100.0;
const GROWTH_M: f64 = 2.0 * D_M;

/// The stand-in deflection (m, y' left of the true downwind axis) at distance `x_m` for the
/// true yaw `yaw_deg`, at unit gain.
pub fn deflection_m(yaw_deg: f64, x_m: f64) -> f64 {
    let g = yaw_deg.to_radians();
    let growth = (1.0 + x_m / GROWTH_M).ln() / (1.0 + SCAN_M / GROWTH_M).ln();
    -AMPLITUDE_M * g.sin() * g.cos().powi(2) * growth
}

/// What the estimator's caller supplies: δ and dδ/dγ at the scan distance (analytic).
pub fn model(_turbine: usize, true_yaw_deg: f64) -> Deflection {
    let g = true_yaw_deg.to_radians();
    let slope_per_rad = -AMPLITUDE_M * g.cos() * (g.cos().powi(2) - 2.0 * g.sin().powi(2));
    Deflection {
        deflection_m: deflection_m(true_yaw_deg, SCAN_M),
        slope_m_per_deg: slope_per_rad.to_radians(),
    }
}

/// Downwind unit vector (east, north) of the wind from the meteorological `direction_rad`.
fn downwind(direction_rad: f64) -> [f64; 2] {
    [-direction_rad.sin(), -direction_rad.cos()]
}

/// The unit vector to the left looking downwind (the wind frame's y').
fn left(direction_rad: f64) -> [f64; 2] {
    [direction_rad.cos(), -direction_rad.sin()]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Where the wake of a turbine yawed `yaw_deg` against the measured direction
/// `measured_direction_deg` crosses the scan line `scan_m` downstream along the measured flow,
/// as a lateral position in the measured-flow frame (m), for a plant whose true direction is
/// the measured one minus `offset_deg` and whose deflection is `gain` × the stand-in's: the
/// wake's centreline x·e_t + k·δ(γ − b, x)·n_t (ground frame, from the hub) intersected with the
/// line {p : p·e_m = scan_m}, projected on n_m.
pub fn wake_in_measured_frame_m(
    offset_deg: f64,
    gain: f64,
    measured_direction_deg: f64,
    yaw_deg: f64,
    scan_m: f64,
) -> f64 {
    let measured = measured_direction_deg.to_radians();
    let truth = (measured_direction_deg - offset_deg).to_radians();
    let (e_t, n_t, e_m, n_m) = (
        downwind(truth),
        left(truth),
        downwind(measured),
        left(measured),
    );
    let true_yaw_deg = yaw_deg - offset_deg;
    let point = |x: f64| {
        let y = gain * deflection_m(true_yaw_deg, x);
        [x * e_t[0] + y * n_t[0], x * e_t[1] + y * n_t[1]]
    };
    // Secant iteration on p(x)·e_m = scan_m from x = scan_m (the frames differ by degrees).
    let f = |x: f64| dot(point(x), e_m) - scan_m;
    let (mut x0, mut x1) = (scan_m, scan_m * 1.01);
    let (mut f0, mut f1) = (f(x0), f(x1));
    for _ in 0..50 {
        if f1.abs() < 1e-10 {
            break;
        }
        let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        (x0, f0, x1) = (x1, f1, x2);
        f1 = f(x1);
    }
    assert!(f1.abs() < 1e-8, "the scan line was not reached: {f1}");
    dot(point(x1), n_m)
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// The farm: yaws against the measured direction, which turbines have a lidar, the noise.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Per turbine, its yaw (deg) against the measured direction.
    pub yaw_deg: Vec<f64>,
    /// Per turbine, whether it has a lidar.
    pub lidar: Vec<bool>,
    /// The measured (farm) direction (deg).
    pub measured_direction_deg: f64,
    /// Meander standard deviation (m).
    pub meander_std_m: f64,
    /// Meander correlation time (s).
    pub meander_time_s: f64,
    /// Probability that a turbine's estimate is missing at a step.
    pub dropout_probability: f64,
}

impl Scenario {
    /// The study's 3×3 at 270°: rows 1–2 (turbines 0–5) yawed 25°, row 3 unyawed, every
    /// turbine with a lidar, meander 12 m over 30 s, 30 % dropouts.
    pub fn three_by_three() -> Self {
        Self {
            yaw_deg: vec![25.0, 25.0, 25.0, 25.0, 25.0, 25.0, 0.0, 0.0, 0.0],
            lidar: vec![true; 9],
            measured_direction_deg: 270.0,
            meander_std_m: 12.0,
            meander_time_s: 30.0,
            dropout_probability: 0.3,
        }
    }

    /// The number of turbines.
    pub fn turbines(&self) -> usize {
        self.yaw_deg.len()
    }
}

/// The synthetic estimates, one step (1 s) at a time.
#[derive(Debug, Clone)]
pub struct SyntheticFarm {
    pub scenario: Scenario,
    rng: ChaCha8Rng,
    meander_m: Vec<f64>,
    /// Per turbine, the noise-free estimate at the current (offset, gain).
    clean_m: Vec<f64>,
    clean_for: (f64, f64),
}

impl SyntheticFarm {
    /// The farm with its meander drawn from the stationary distribution.
    pub fn new(scenario: Scenario, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let meander_m = (0..scenario.turbines())
            .map(|_| scenario.meander_std_m * normal(&mut rng))
            .collect();
        let n = scenario.turbines();
        Self {
            scenario,
            rng,
            meander_m,
            clean_m: vec![0.0; n],
            clean_for: (f64::NAN, f64::NAN),
        }
    }

    /// Sets the turbines' yaws (deg, against the measured direction), as a controller would.
    pub fn set_yaw_deg(&mut self, yaw_deg: &[f64]) {
        self.scenario.yaw_deg.copy_from_slice(yaw_deg);
        self.clean_for = (f64::NAN, f64::NAN);
    }

    /// Advances the meander by `dt_s` and writes every turbine's observation for a plant with
    /// (`offset_deg`, `gain`) into `out`.
    pub fn observe(&mut self, dt_s: f64, offset_deg: f64, gain: f64, out: &mut [WakeObservation]) {
        let s = &self.scenario;
        #[allow(clippy::float_cmp, reason = "a cache key")]
        if self.clean_for != (offset_deg, gain) {
            for (c, &yaw) in self.clean_m.iter_mut().zip(&s.yaw_deg) {
                *c = wake_in_measured_frame_m(
                    offset_deg,
                    gain,
                    s.measured_direction_deg,
                    yaw,
                    SCAN_M,
                );
            }
            self.clean_for = (offset_deg, gain);
        }
        let rho = if s.meander_time_s > 0.0 {
            (-dt_s / s.meander_time_s).exp()
        } else {
            0.0
        };
        let innovation = s.meander_std_m * (1.0 - rho * rho).sqrt();
        for (k, o) in out.iter_mut().enumerate().take(s.turbines()) {
            let m = &mut self.meander_m[k];
            *m = rho * *m + innovation * normal(&mut self.rng);
            let dropped = self.rng.random_bool(s.dropout_probability);
            *o = WakeObservation {
                yaw_deg: s.yaw_deg[k],
                wake_centre_m: (s.lidar[k] && !dropped).then_some(self.clean_m[k] + *m),
                scan_distance_m: SCAN_M,
            };
        }
    }
}

/// A buffer of `n` observations without estimates (for `SyntheticFarm::observe` to fill).
pub fn no_observations(n: usize) -> Vec<WakeObservation> {
    vec![
        WakeObservation {
            yaw_deg: 0.0,
            wake_centre_m: None,
            scan_distance_m: SCAN_M,
        };
        n
    ]
}

/// Runs the estimator on the farm every second over `[from_s, to_s)`, the plant's (offset,
/// gain) at time t given by `plant(t)`; `each(t, estimate)` sees every update.
pub fn run(
    estimator: &mut OffsetGainEstimator,
    farm: &mut SyntheticFarm,
    from_s: f64,
    to_s: f64,
    plant: impl Fn(f64) -> (f64, f64),
    mut each: impl FnMut(f64, &Estimate),
) -> Result<(), EstimatorError> {
    let mut obs = no_observations(farm.scenario.turbines());
    let mut t = from_s;
    while t < to_s {
        let (offset_deg, gain) = plant(t);
        farm.observe(1.0, offset_deg, gain, &mut obs);
        let e = estimator.update(t, &obs, &mut model)?;
        each(t, e);
        t += 1.0;
    }
    Ok(())
}
