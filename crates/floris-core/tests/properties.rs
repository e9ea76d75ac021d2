//! Property tests of the farm solver (proptest): symmetries, invariances and physical bounds.

use floris_core::{Farm, FarmModel, FarmResult, FlowConditions, Turbine, evaluate, library};
use proptest::prelude::*;

fn dtu() -> Turbine {
    library::turbine("dtu_10MW").unwrap()
}

/// A random layout of `n` turbines at least 2 D apart in a box, with yaws in ±30°.
fn layout_and_yaw() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (2usize..9).prop_flat_map(|n| {
        (
            proptest::collection::vec((0.0..3000.0f64, -800.0..800.0f64), n),
            proptest::collection::vec(-30.0..30.0f64, n),
        )
            .prop_filter_map("turbines too close", |(pts, yaw)| {
                let d = 178.3;
                for i in 0..pts.len() {
                    for j in i + 1..pts.len() {
                        if (pts[i].0 - pts[j].0).hypot(pts[i].1 - pts[j].1) < 2.0 * d {
                            return None;
                        }
                    }
                }
                Some((
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                    yaw,
                ))
            })
    })
}

fn conditions() -> impl Strategy<Value = FlowConditions> {
    (
        5.0..11.0f64,
        0.04..0.14f64,
        prop_oneof![Just(0.0), Just(0.12)],
    )
        .prop_map(|(ws, ti, shear)| FlowConditions {
            wind_speed_mps: ws,
            turbulence_intensity: ti,
            wind_shear: shear,
            ..FlowConditions::default()
        })
}

fn run(x: &[f64], y: &[f64], c: &FlowConditions, yaw: &[f64]) -> FarmResult {
    let farm = Farm::new(x.to_vec(), y.to_vec(), dtu()).unwrap();
    evaluate(&farm, &FarmModel::default(), c, yaw).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn mirror_symmetry((x, y, yaw) in layout_and_yaw(), c in conditions()) {
        let r = run(&x, &y, &c, &yaw);
        let ym: Vec<f64> = y.iter().map(|v| -v).collect();
        let yawm: Vec<f64> = yaw.iter().map(|v| -v).collect();
        let m = run(&x, &ym, &c, &yawm);
        for (a, b) in r.turbines.iter().zip(&m.turbines) {
            prop_assert!(close(a.power_w, b.power_w, 1e-9), "{} vs {}", a.power_w, b.power_w);
            prop_assert!(close(a.turbulence_intensity, b.turbulence_intensity, 1e-9));
        }
    }

    #[test]
    fn translation_invariance((x, y, yaw) in layout_and_yaw(), c in conditions(),
                              dx in -5000.0..5000.0f64, dy in -5000.0..5000.0f64) {
        let r = run(&x, &y, &c, &yaw);
        let xt: Vec<f64> = x.iter().map(|v| v + dx).collect();
        let yt: Vec<f64> = y.iter().map(|v| v + dy).collect();
        let t = run(&xt, &yt, &c, &yaw);
        for (a, b) in r.turbines.iter().zip(&t.turbines) {
            prop_assert!(close(a.power_w, b.power_w, 1e-9), "{} vs {}", a.power_w, b.power_w);
        }
    }

    #[test]
    fn rotating_layout_and_wind_together_changes_nothing(
        (x, y, yaw) in layout_and_yaw(), c in conditions(), phi_deg in 0.0..360.0f64) {
        let r = run(&x, &y, &c, &yaw);
        // Rotate the layout counter-clockwise by φ about an arbitrary point; the flow direction
        // turns with it, so the wind comes from 270° − φ.
        let (s, co) = phi_deg.to_radians().sin_cos();
        let (px, py) = (400.0, -250.0);
        let xr: Vec<f64> = x.iter().zip(&y).map(|(a, b)| (a - px) * co - (b - py) * s + px).collect();
        let yr: Vec<f64> = x.iter().zip(&y).map(|(a, b)| (a - px) * s + (b - py) * co + py).collect();
        let cr = FlowConditions { wind_direction_deg: 270.0 - phi_deg, ..c };
        let t = run(&xr, &yr, &cr, &yaw);
        for (a, b) in r.turbines.iter().zip(&t.turbines) {
            prop_assert!(close(a.power_w, b.power_w, 1e-7), "{} vs {}", a.power_w, b.power_w);
        }
    }

    #[test]
    fn no_waked_turbine_exceeds_its_free_stream_power(
        (x, y, yaw) in layout_and_yaw(), c in conditions()) {
        let r = run(&x, &y, &c, &yaw);
        for (k, t) in r.turbines.iter().enumerate() {
            let alone = run(&[x[k]], &[y[k]], &c, &[yaw[k]]);
            prop_assert!(t.power_w <= alone.turbines[0].power_w * (1.0 + 1e-12),
                "turbine {k}: {} > alone {}", t.power_w, alone.turbines[0].power_w);
            prop_assert!(t.rotor_average_velocity_mps <= alone.turbines[0].rotor_average_velocity_mps + 1e-12);
            prop_assert!(t.turbulence_intensity >= c.turbulence_intensity - 1e-15);
        }
    }

    #[test]
    fn a_lone_turbine_follows_its_power_curve(ws in 0.5..30.0f64, yaw in -30.0..30.0f64) {
        let t = dtu();
        let c = FlowConditions { wind_speed_mps: ws, wind_shear: 0.0, ..FlowConditions::default() };
        let r = run(&[0.0], &[0.0], &c, &[yaw]);
        // Uniform inflow: every rotor point sees ws, so the cubic mean is ws.
        prop_assert!(close(r.turbines[0].rotor_average_velocity_mps, ws, 1e-14));
        let v_eff = ws * yaw.to_radians().cos().powf(t.cosine_loss_exponent_yaw / 3.0);
        prop_assert!(close(r.turbines[0].power_w, t.power_at_w(v_eff), 1e-12));
        prop_assert!(close(r.turbines[0].turbulence_intensity, c.turbulence_intensity, 1e-15));
    }
}

/// FLORIS's empirical Gauss family (defaults) with yaw-added mixing on, so the mixing
/// bookkeeping is exercised too.
fn empirical_gauss() -> FarmModel {
    use floris_core::wake::deflection::{
        DeflectionModel, empirical_gauss::EmpiricalGaussDeflection,
    };
    use floris_core::wake::turbulence::{TurbulenceModel, wake_induced_mixing::WakeInducedMixing};
    use floris_core::wake::velocity::{
        VelocityModel, empirical_gauss::EmpiricalGaussVelocityDeficit,
    };
    let mut m = FarmModel::default();
    m.wake.velocity = VelocityModel::EmpiricalGauss(EmpiricalGaussVelocityDeficit::default());
    m.wake.deflection = DeflectionModel::EmpiricalGauss(EmpiricalGaussDeflection {
        yaw_added_mixing_gain: 0.5,
        ..Default::default()
    });
    m.wake.turbulence = TurbulenceModel::WakeInducedMixing(WakeInducedMixing::default());
    m.gch.yaw_added_recovery = true;
    m
}

/// Under the empirical Gauss models, on a turbine with a 6° reference tilt (its wakes deflect
/// vertically).
fn run_emgauss(x: &[f64], y: &[f64], c: &FlowConditions, yaw: &[f64]) -> FarmResult {
    let farm = Farm::new(
        x.to_vec(),
        y.to_vec(),
        library::turbine("iea_10MW").unwrap(),
    )
    .unwrap();
    evaluate(&farm, &empirical_gauss(), c, yaw).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Mirroring the layout and the yaws in y mirrors the farm (tilt moves wakes vertically
    /// only), so every turbine's power is unchanged.
    #[test]
    fn empirical_gauss_mirror_symmetry((x, y, yaw) in layout_and_yaw(), c in conditions()) {
        let r = run_emgauss(&x, &y, &c, &yaw);
        let ym: Vec<f64> = y.iter().map(|v| -v).collect();
        let yawm: Vec<f64> = yaw.iter().map(|v| -v).collect();
        let m = run_emgauss(&x, &ym, &c, &yawm);
        for (a, b) in r.turbines.iter().zip(&m.turbines) {
            prop_assert!(close(a.power_w, b.power_w, 1e-9), "{} vs {}", a.power_w, b.power_w);
        }
    }

    /// Wakes only take power, and the TI stays the ambient TI (the mixing is booked apart).
    #[test]
    fn empirical_gauss_wakes_only_take_power((x, y, yaw) in layout_and_yaw(), c in conditions()) {
        let r = run_emgauss(&x, &y, &c, &yaw);
        for (k, t) in r.turbines.iter().enumerate() {
            let alone = run_emgauss(&[x[k]], &[y[k]], &c, &[yaw[k]]);
            prop_assert!(t.power_w <= alone.turbines[0].power_w * (1.0 + 1e-12),
                "turbine {k}: {} > alone {}", t.power_w, alone.turbines[0].power_w);
            prop_assert!(close(t.turbulence_intensity, c.turbulence_intensity, 1e-14));
        }
    }

    /// A turbine straight downstream recovers power as the spacing grows (the deficit decays).
    #[test]
    fn empirical_gauss_deficit_decays_downstream(c in conditions(), s in 3.0..20.0f64) {
        let d = 198.0;
        let near = run_emgauss(&[0.0, s * d], &[0.0, 0.0], &c, &[0.0, 0.0]);
        let far = run_emgauss(&[0.0, (s + 1.0) * d], &[0.0, 0.0], &c, &[0.0, 0.0]);
        prop_assert!(far.turbines[1].rotor_average_velocity_mps > near.turbines[1].rotor_average_velocity_mps);
    }
}
