//! Anti-windup: after a long saturation the PI leaves the bound without windup delay, and a
//! closed loop on a toy wake plant does not overshoot; the same PI without anti-windup does.

use farm_controller::{ActuatorLimits, AntiWindup, DiscretePi, Discretisation, PiGains};
use proptest::prelude::*;

const TS: f64 = 1.0;

fn pi(gains: PiGains, anti_windup: AntiWindup) -> DiscretePi {
    DiscretePi::new(gains, TS, Discretisation::Tustin, anti_windup).unwrap()
}

/// Drives the PI alone with `error` for `n_sat` steps, then `-error`; returns the number of
/// steps after the reversal during which the output is still at the bound it had saturated at.
fn steps_stuck_after_reversal(
    gains: PiGains,
    anti_windup: AntiWindup,
    limits: ActuatorLimits,
    error: f64,
    n_sat: usize,
) -> usize {
    let mut pi = pi(gains, anti_windup);
    let mut u = 0.0;
    for _ in 0..n_sat {
        u = pi.step(error, |d| limits.apply(u, d, TS));
    }
    let bound = u;
    assert!(
        (bound.abs() - limits.yaw_max_deg).abs() < 1e-9,
        "the PI never saturated: u = {bound}"
    );
    let mut stuck = 0;
    for _ in 0..10 * n_sat {
        u = pi.step(-error, |d| limits.apply(u, d, TS));
        if u != bound {
            break;
        }
        stuck += 1;
    }
    stuck
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// With back-calculation (Tt = Ts) the output leaves the bound within one sample after the
    /// error reverses, however long it was saturated (one, not zero: with Kp = 0, Tustin's
    /// trapezoid averages the last +e and the first −e, so the first step after the reversal is
    /// flat); without anti-windup it stays stuck for about as long as it was saturated.
    #[test]
    fn leaves_saturation_at_once(
        kp in 0.0f64..2.0,
        ki in 0.01f64..0.5,
        error in 5.0f64..100.0,
        extra in 200usize..2000,
    ) {
        // Saturate long enough that the wound-up integral, unwinding at Ki·e per sample, outlasts
        // the proportional kick by at least half the saturation time: n_sat ≥ 2(40 + Kp·e)/(Ki·e).
        // Shorter saturations are not windup cases (the P part alone undoes them at once).
        let n_min = (2.0 * (40.0 + kp * error) / (ki * error * TS)).ceil() as usize;
        let n_sat = n_min.max(extra);
        let gains = PiGains { kp_deg_per_m: kp, ki_deg_per_m_s: ki };
        let limits = ActuatorLimits { yaw_min_deg: -40.0, yaw_max_deg: 40.0, rate_deg_s: 1e3 };
        let with = steps_stuck_after_reversal(gains, AntiWindup::default(), limits, error, n_sat);
        prop_assert!(with <= 1, "stuck {} samples with anti-windup", with);
        let without = steps_stuck_after_reversal(gains, AntiWindup::None, limits, error, n_sat);
        // Without anti-windup the integral I ≈ Ki·e·n_sat must unwind at Ki·e per step.
        prop_assert!(without as f64 > 0.4 * n_sat as f64, "stuck {} of {}", without, n_sat);
    }
}

/// A toy wake plant: wake centre y (m) follows −g·yaw (g m/deg) through a first-order lag τ and a
/// dead time, plus a disturbance; exact zero-order-hold discretisation.
struct ToyPlant {
    gain_m_per_deg: f64,
    a: f64,
    state: f64,
    delay: std::collections::VecDeque<f64>,
}

impl ToyPlant {
    fn new(gain_m_per_deg: f64, tau_s: f64, delay_steps: usize) -> Self {
        Self {
            gain_m_per_deg,
            a: (-TS / tau_s).exp(),
            state: 0.0,
            delay: std::iter::repeat_n(0.0, delay_steps).collect(),
        }
    }

    fn step(&mut self, yaw_deg: f64) -> f64 {
        self.delay.push_back(yaw_deg);
        let delayed = self.delay.pop_front().unwrap();
        self.state = self.a * self.state + (1.0 - self.a) * (-self.gain_m_per_deg * delayed);
        self.state
    }
}

/// Closed loop: wake set-point jumps from 0 to `setpoint_m` at t = 0 with the yaw at 0; the
/// feedback alone steers (no feedforward). Returns the largest overshoot of y past the
/// set-point, as a fraction of the step.
fn overshoot(
    anti_windup: AntiWindup,
    setpoint_m: f64,
    tau_s: f64,
    closed_loop_s: f64,
    limits: ActuatorLimits,
) -> f64 {
    let g = 1.4;
    // The PI's zero cancels the lag (Kp = Ki·τ): the unsaturated loop is first order with time
    // constant 1/(g·Ki) plus the dead time, so it does not overshoot by itself.
    let ki = 1.0 / (g * closed_loop_s);
    let gains = PiGains {
        kp_deg_per_m: ki * tau_s,
        ki_deg_per_m_s: ki,
    };
    let mut pi = pi(gains, anti_windup);
    let mut plant = ToyPlant::new(g, tau_s, 5);
    let (mut y, mut u, mut worst) = (0.0, 0.0, 0.0f64);
    for _ in 0..20_000 {
        // yaw_fb = −K·(desired − estimated): the PI acts on estimated − desired.
        u = pi.step(y - setpoint_m, |d| limits.apply(u, d, TS));
        y = plant.step(u);
        worst = worst.max((y - setpoint_m) / setpoint_m);
    }
    assert!(
        (y - setpoint_m).abs() < 1e-6 * setpoint_m.abs(),
        "settles: {y} vs {setpoint_m}"
    );
    worst
}

/// The stated bound: with back-calculation, a set-point step that drives the yaw against its
/// rate limit for a long slew overshoots by less than 1 % of the step.
const OVERSHOOT_BOUND: f64 = 0.01;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn no_overshoot_after_rate_saturation(
        setpoint in -54.0f64..-20.0,
        tau in 10.0f64..60.0,
        closed_loop in 10.0f64..40.0,
    ) {
        // The target yaw −setpoint/1.4 (14…39°) takes 47…129 s at 0.3°/s: a long saturation.
        let limits = ActuatorLimits { yaw_min_deg: -40.0, yaw_max_deg: 40.0, rate_deg_s: 0.3 };
        let with = overshoot(AntiWindup::default(), setpoint, tau, closed_loop, limits);
        prop_assert!(with < OVERSHOOT_BOUND, "with anti-windup: {}", with);
    }
}

#[test]
fn without_anti_windup_the_same_loop_overshoots() {
    let limits = ActuatorLimits {
        yaw_min_deg: -40.0,
        yaw_max_deg: 40.0,
        rate_deg_s: 0.3,
    };
    for tau in [10.0, 30.0, 60.0] {
        let with = overshoot(AntiWindup::default(), -30.0, tau, 20.0, limits);
        let without = overshoot(AntiWindup::None, -30.0, tau, 20.0, limits);
        eprintln!("tau {tau}: overshoot with {with:.4}, without {without:.4}");
        assert!(with < OVERSHOOT_BOUND, "tau {tau}: with {with}");
        assert!(without > 0.1, "tau {tau}: without {without}");
    }
}
