//! Heterogeneous wind direction (beyond FLORIS 4.7): wakes carried along the direction field
//! (`solver::curved`), checked against analytic centreline paths and against the rotated
//! uniform solve; a field of zero offsets leaves today's results bit for bit.

use std::f64::consts::PI;
use std::sync::Arc;

use floris_core::flow::{HeterogeneousDirection, InterpMethod};
use floris_core::{
    Farm, FarmEvaluator, FarmModel, FarmResult, FlorisError, FlowConditions, library,
};

const D: f64 = 126.0;

fn conditions(wd: f64) -> FlowConditions {
    FlowConditions {
        wind_direction_deg: wd,
        wind_speed_mps: 8.0,
        turbulence_intensity: 0.06,
        ..Default::default()
    }
}

/// A field over the square ±`half` m about the origin (ground frame): the offset
/// `a + bx·x + by·y` (deg) at its four corners, so linear everywhere inside.
fn linear_field(a: f64, bx: f64, by: f64, half: f64) -> Arc<HeterogeneousDirection> {
    let (xs, ys) = (
        vec![-half, half, -half, half],
        vec![-half, -half, half, half],
    );
    let offsets = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| a + bx * x + by * y)
        .collect();
    Arc::new(HeterogeneousDirection::new(xs, ys, vec![offsets], InterpMethod::Linear).unwrap())
}

fn farm(x: Vec<f64>, y: Vec<f64>) -> Farm {
    Farm::new(x, y, library::turbine("nrel_5MW").unwrap()).unwrap()
}

fn solve(
    farm: &Farm,
    model: &FarmModel,
    field: Option<Arc<HeterogeneousDirection>>,
    wd: f64,
    yaw: &[f64],
) -> (FarmResult, FarmEvaluator) {
    let mut ev = FarmEvaluator::new(farm, model).unwrap();
    ev.set_heterogeneous_direction(field.map(|f| (f, 0)))
        .unwrap();
    ev.set_conditions(&conditions(wd)).unwrap();
    let mut out = FarmResult::default();
    ev.evaluate(yaw, &mut out).unwrap();
    (out, ev)
}

fn max_rel_power(a: &FarmResult, b: &FarmResult) -> f64 {
    a.turbines
        .iter()
        .zip(&b.turbines)
        .map(|(p, q)| (p.power_w - q.power_w).abs() / q.power_w.abs().max(1.0))
        .fold(0.0, f64::max)
}

fn grid_3x3() -> Farm {
    let k = 0..9;
    farm(
        k.clone().map(|k| (k % 3) as f64 * 7.0 * D).collect(),
        k.map(|k| (k / 3) as f64 * 3.0 * D).collect(),
    )
}

fn jensen() -> FarmModel {
    use floris_core::wake::deflection::{DeflectionModel, jimenez::JimenezDeflection};
    use floris_core::wake::velocity::{VelocityModel, jensen::JensenVelocityDeficit};
    let mut m = FarmModel::default();
    m.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
    m.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
    m
}

#[test]
fn a_field_of_zero_offsets_is_todays_solve_bit_for_bit() {
    let farm = grid_3x3();
    let yaw: Vec<f64> = (0..9).map(|k| (k % 3) as f64 * 10.0 - 5.0).collect();
    for model in [FarmModel::default(), jensen()] {
        for wd in [270.0, 263.0, 0.0, 181.0] {
            let (plain, _) = solve(&farm, &model, None, wd, &yaw);
            let (zero, _) = solve(
                &farm,
                &model,
                Some(linear_field(0.0, 0.0, 0.0, 5000.0)),
                wd,
                &yaw,
            );
            for (a, b) in plain.turbines.iter().zip(&zero.turbines) {
                assert_eq!(a.power_w.to_bits(), b.power_w.to_bits());
                assert_eq!(
                    a.turbulence_intensity.to_bits(),
                    b.turbulence_intensity.to_bits()
                );
            }
        }
    }
}

#[test]
fn a_uniform_turn_is_the_solve_at_the_turned_direction() {
    // Every rotor sees the condition's direction + beta: the same farm as the uniform solve at
    // wd + beta, with wakes, deflections and added TI in the turned frame.
    let farm = grid_3x3();
    let yaw: Vec<f64> = (0..9).map(|k| if k % 3 < 2 { 20.0 } else { 0.0 }).collect();
    let mut worst = 0.0f64;
    for model in [FarmModel::default(), jensen()] {
        for (wd, beta) in [(270.0, 8.0), (270.0, -12.0), (265.0, 5.0), (280.0, -3.0)] {
            let field = linear_field(beta, 0.0, 0.0, 10_000.0);
            let (curved, ev) = solve(&farm, &model, Some(field), wd, &yaw);
            let (turned, _) = solve(&farm, &model, None, wd + beta, &yaw);
            let e = max_rel_power(&curved, &turned);
            worst = worst.max(e);
            assert!(e < 1e-9, "{} wd {wd} beta {beta}: {e:e}", model.wake.name());
            // The wakes differ from the unturned solve (the test can fail).
            let (straight, _) = solve(&farm, &model, None, wd, &yaw);
            assert!(max_rel_power(&curved, &straight) > 1e-3);
            // Its centreline: a straight line at -beta in the condition's frame.
            let (x0, y0) = ev.to_wind_frame(0.0, 0.0);
            for dx in [0.5 * D, 3.0 * D, 10.0 * D, 14.0 * D] {
                let yc = ev.wake_centreline_y_m(0, x0 + dx).unwrap();
                let exact = y0 - dx * (beta * PI / 180.0).tan();
                assert!((yc - exact).abs() < 1e-9, "{yc} vs {exact}");
            }
        }
    }
    println!("uniform turn: worst power deviation from the turned solve {worst:.2e}");
}

/// Turbine 0 at the origin, wd 270 (wind frame = ground frame), under the offset
/// `a + bx·x + by·y` (deg): its centreline against `exact(x)` at every metre to 20 D, within
/// 1 cm (linear interpolation between samples D/8 apart errs by h²/8·|y''|, ~6 mm here).
fn assert_centreline(what: &str, (a, bx, by): (f64, f64, f64), exact: impl Fn(f64) -> f64) {
    let farm = farm(vec![0.0, 20.0 * D], vec![0.0, 0.0]);
    let field = linear_field(a, bx, by, 3000.0);
    let (_, ev) = solve(
        &farm,
        &FarmModel::default(),
        Some(field),
        270.0,
        &[0.0, 0.0],
    );
    let e = (0..=(20.0 * D) as usize)
        .map(|x| {
            let x = x as f64;
            (ev.wake_centreline_y_m(0, x).unwrap() - exact(x)).abs()
        })
        .fold(0.0, f64::max);
    println!("{what}: worst centreline deviation {e:.2e} m");
    assert!(e < 1e-2, "{what}: {e}");
}

const RAD: f64 = PI / 180.0;
/// The direction turning downstream: 2 deg + 10 deg/km along x.
const TURNING: (f64, f64, f64) = (2.0, 10.0 / 1000.0, 0.0);

/// The analytic centreline under [`TURNING`]: heading -(A + B x) rad, so
/// y(x) = ln(cos(A + B x) / cos A) / B.
fn turning_centreline_m(x: f64) -> f64 {
    let (aa, bb) = (TURNING.0 * RAD, TURNING.1 * RAD);
    ((aa + bb * x).cos() / aa.cos()).ln() / bb
}

#[test]
fn a_direction_turning_downstream_bends_the_wake_as_the_streamline_does() {
    assert_centreline("turning downstream", TURNING, turning_centreline_m);
}

#[test]
fn a_direction_gradient_across_the_farm_draws_the_wakes_together() {
    // Offset a + b y (deg): phi = A + B y obeys sin(phi) = sin(phi0) exp(-B x), so
    // y(x) = (asin(sin(A) exp(-B x)) - A) / B from y(0) = 0.
    let (a, b) = (10.0, 8.0 / 1000.0);
    let (aa, bb) = (a * RAD, b * RAD);
    assert_centreline("gradient across", (a, 0.0, b), |x| {
        ((aa.sin() * (-bb * x).exp()).asin() - aa) / bb
    });
}

#[test]
fn a_rotor_on_the_bent_centreline_sits_in_the_middle_of_the_wake() {
    // Turning downstream: a rotor 10 D down the bend, on the analytic centreline, has less
    // power than 0.3 D to either side of it (across the local flow), and those two the same.
    let x = 10.0 * D;
    let yc = turning_centreline_m(x);
    let psi = -(TURNING.0 + TURNING.1 * x) * RAD;
    let (a, bx, by) = TURNING;
    let power_at = |x1: f64, y1: f64| {
        let f = farm(vec![0.0, x1], vec![0.0, y1]);
        let field = linear_field(a, bx, by, 3000.0);
        solve(&f, &FarmModel::default(), Some(field), 270.0, &[0.0; 2])
            .0
            .turbines[1]
            .power_w
    };
    let across = |r: f64| power_at(x - r * psi.sin(), yc + r * psi.cos());
    let (centre, left, right) = (across(0.0), across(0.3 * D), across(-0.3 * D));
    let asymmetry = (left - right).abs() / left;
    println!(
        "bent wake at 10 D: centre {centre:.1} W, +-0.3 D {left:.1} / {right:.1} W (asymmetry {asymmetry:.1e})"
    );
    assert!(centre < left && centre < right);
    assert!(asymmetry < 1e-3, "{left} {right}");
    // Straight downstream of the turbine, the bent wake has moved off: more power there.
    let straight = power_at(x, 0.0);
    assert!(straight > centre * 1.05, "{straight} {centre}");
}

#[test]
fn the_curved_path_refuses_what_it_does_not_support() {
    let farm = grid_3x3();
    let field = linear_field(5.0, 0.0, 0.0, 5000.0);
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::gch()).unwrap();
    let e = ev
        .set_heterogeneous_direction(Some((field.clone(), 0)))
        .unwrap_err();
    assert!(matches!(e, FlorisError::Unsupported { .. }), "{e}");
    let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
    let e = ev
        .set_heterogeneous_direction(Some((field.clone(), 1)))
        .unwrap_err();
    assert!(
        e.to_string().contains("wind_direction_offsets (row)"),
        "{e}"
    );
    ev.set_heterogeneous_direction(Some((field, 0))).unwrap();
    ev.set_conditions(&conditions(270.0)).unwrap();
    let mut out = [0.0];
    let e = ev
        .sample_points(&[0.0; 9], &[[500.0, 0.0, 90.0]], &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("wind_direction_offsets"), "{e}");
}
