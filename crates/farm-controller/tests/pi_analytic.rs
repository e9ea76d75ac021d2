//! The discrete PI against the continuous PI's analytic step and ramp responses:
//! step e = 1 → u(t) = Kp + Ki·t; ramp e = t → u(t) = Kp·t + Ki·t²/2.

use farm_controller::{AntiWindup, DiscretePi, Discretisation, PiGains};

const GAINS: PiGains = PiGains {
    kp_deg_per_m: 0.8,
    ki_deg_per_m_s: 0.05,
};

/// Largest |discrete − continuous| over 0..=200 s for input `e(t)` and response `u(t)`.
fn max_error(
    method: Discretisation,
    ts: f64,
    e: impl Fn(f64) -> f64,
    u: impl Fn(f64) -> f64,
) -> f64 {
    let mut pi = DiscretePi::new(GAINS, ts, method, AntiWindup::None).unwrap();
    let n = (200.0 / ts).round() as usize;
    (0..=n)
        .map(|k| {
            let t = k as f64 * ts;
            (pi.step(e(t), |v| v) - u(t)).abs()
        })
        .fold(0.0, f64::max)
}

fn step_response(t: f64) -> f64 {
    GAINS.kp_deg_per_m + GAINS.ki_deg_per_m_s * t
}

fn ramp_response(t: f64) -> f64 {
    GAINS.kp_deg_per_m * t + 0.5 * GAINS.ki_deg_per_m_s * t * t
}

#[test]
fn tustin_step_runs_half_a_sample_of_integral_ahead() {
    for ts in [1.0, 0.5, 0.1] {
        let err = max_error(Discretisation::Tustin, ts, |_| 1.0, step_response);
        // The trapezoid's first interval sees e jump from 0 to 1: Ki·Ts/2, and nothing else.
        let expected = 0.5 * GAINS.ki_deg_per_m_s * ts;
        assert!(
            (err - expected).abs() < 1e-9,
            "Ts {ts}: {err} vs {expected}"
        );
    }
}

#[test]
fn backward_euler_step_runs_one_sample_of_integral_ahead() {
    for ts in [1.0, 0.5, 0.1] {
        let err = max_error(Discretisation::BackwardEuler, ts, |_| 1.0, step_response);
        let expected = GAINS.ki_deg_per_m_s * ts;
        assert!(
            (err - expected).abs() < 1e-9,
            "Ts {ts}: {err} vs {expected}"
        );
    }
}

#[test]
fn tustin_integrates_a_ramp_exactly() {
    for ts in [1.0, 0.25] {
        let err = max_error(Discretisation::Tustin, ts, |t| t, ramp_response);
        assert!(err < 1e-9 * ramp_response(200.0), "Ts {ts}: {err}");
    }
}

#[test]
fn backward_euler_ramp_error_is_first_order_in_ts() {
    // BE's rectangle rule: u_k − u(t_k) = Ki·Ts·t_k/2, so halving Ts halves the error.
    let e1 = max_error(Discretisation::BackwardEuler, 1.0, |t| t, ramp_response);
    let e2 = max_error(Discretisation::BackwardEuler, 0.5, |t| t, ramp_response);
    let expected = 0.5 * GAINS.ki_deg_per_m_s * 1.0 * 200.0;
    assert!(
        (e1 - expected).abs() < 1e-9 * expected,
        "{e1} vs {expected}"
    );
    let order = (e1 / e2).log2();
    assert!((order - 1.0).abs() < 0.01, "order {order}");
}

#[test]
fn sine_response_converges_at_first_order_or_better() {
    // e = sin(ωt): u = Kp sin ωt + Ki (1 − cos ωt)/ω. Both methods converge; Tustin at 2nd order.
    let w = 0.05;
    let u = |t: f64| {
        GAINS.kp_deg_per_m * (w * t).sin() + GAINS.ki_deg_per_m_s * (1.0 - (w * t).cos()) / w
    };
    for (method, min_order) in [
        (Discretisation::Tustin, 1.9),
        (Discretisation::BackwardEuler, 0.9),
    ] {
        let e1 = max_error(method, 2.0, |t| (w * t).sin(), u);
        let e2 = max_error(method, 1.0, |t| (w * t).sin(), u);
        let order = (e1 / e2).log2();
        assert!(order > min_order, "{method:?}: order {order} ({e1} → {e2})");
    }
}

#[test]
fn non_positive_sample_time_is_a_typed_error() {
    for ts in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err =
            DiscretePi::new(GAINS, ts, Discretisation::Tustin, AntiWindup::default()).unwrap_err();
        assert!(err.to_string().contains("ts_s"), "{err}");
    }
}

#[test]
fn tracking_time_shorter_than_ts_is_refused() {
    let aw = AntiWindup::BackCalculation {
        tracking_time_s: Some(0.5),
    };
    let err = DiscretePi::new(GAINS, 1.0, Discretisation::Tustin, aw).unwrap_err();
    assert!(err.to_string().contains("tracking_time_s"), "{err}");
}
