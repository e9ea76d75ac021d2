//! wakesteer's two model options beyond FLORIS (docs/models.md, "Model extensions"): the
//! deflection gain (a multiplier on every wake's lateral deflection δ) and the expansion scale
//! (a multiplier on the `gauss` velocity and deflection models' `ka`, `kb`).

use floris_core::optimize::{BruteForce, SerialRefine, YawBounds, brute_force, serial_refine};
use floris_core::wake::deflection::DeflectionModel;
use floris_core::wake::deflection::jimenez::JimenezDeflection;
use floris_core::wake::velocity::VelocityModel;
use floris_core::wake::velocity::jensen::JensenVelocityDeficit;
use floris_core::{
    Farm, FarmEvaluator, FarmModel, FarmResult, FlowConditions, PlaneNormal, PointQuantity,
    WakeSource, library,
};

/// The paper's 3×3 farm of DTU 10 MW turbines (7 D × 5 D), front row yawed.
fn farm_3x3() -> Farm {
    Farm::grid(3, 3, 7.0, 5.0, library::turbine("dtu_10MW").unwrap()).unwrap()
}

const YAW_3X3: [f64; 9] = [25.0, 25.0, 25.0, -12.0, 10.0, 18.0, 0.0, 0.0, 0.0];

fn evaluator(farm: &Farm, model: &FarmModel, conditions: &FlowConditions) -> FarmEvaluator {
    let mut ev = FarmEvaluator::new(farm, model).unwrap();
    ev.set_conditions(conditions).unwrap();
    ev
}

/// Gain k moves a yawed wake's centre 3 D downstream k times as far, exactly from the
/// deflection model and within 1e-12 relative from the sampled flow, classic and GCH; at k = 1
/// the centre is FLORIS's deflection function of the turbine's reported state, bit for bit.
#[test]
fn deflection_gain_scales_the_wake_centre_displacement() {
    let farm = farm_3x3();
    let d = farm.turbine(0).rotor_diameter_m;
    let conditions = FlowConditions::default();
    let mut worst = [0.0f64; 2];
    for base in [FarmModel::default(), FarmModel::gch()] {
        let mut ev = evaluator(&farm, &base, &conditions);
        let mut r = FarmResult::default();
        ev.evaluate(&YAW_3X3, &mut r).unwrap();
        // The front row is free stream: its state does not depend on any deflection.
        let unit_model = ev.wake_centre_from_model_m(1, 3.0 * d).unwrap();
        let unit_flow = ev.wake_centre_from_flow_m(&YAW_3X3, 1, 3.0 * d).unwrap();
        assert!(
            unit_model < -20.0,
            "a 25° wake moves toward −y′: {unit_model}"
        );
        if !base.gch.any() {
            // The set-point is the deflection's yaw without GCH.
            let t = &r.turbines[1];
            let source = WakeSource {
                rotor_diameter_m: d,
                thrust_coefficient: t.thrust_coefficient,
                axial_induction: t.axial_induction,
                yaw_rad: t.yaw_deg.to_radians(),
                turbulence_intensity: t.turbulence_intensity,
                ambient_turbulence_intensity: conditions.turbulence_intensity,
                hub_height_m: farm.turbine(1).hub_height_m,
                tilt_rad: 0.0,
                wake_induced_mixing: 0.0,
            };
            let floris = base.wake.deflection_m(&source, 3.0 * d);
            assert_eq!(
                unit_model.to_bits(),
                floris.to_bits(),
                "gain 1 is FLORIS's δ"
            );
        }
        for k in [0.5, 0.7, 1.3, 2.0] {
            let model = FarmModel {
                deflection_gain: k,
                ..base
            };
            let mut ev = evaluator(&farm, &model, &conditions);
            ev.evaluate(&YAW_3X3, &mut r).unwrap();
            let from_model = ev.wake_centre_from_model_m(1, 3.0 * d).unwrap();
            let from_flow = ev.wake_centre_from_flow_m(&YAW_3X3, 1, 3.0 * d).unwrap();
            for (w, (what, got, unit)) in [
                ("model", from_model, unit_model),
                ("flow", from_flow, unit_flow),
            ]
            .into_iter()
            .enumerate()
            {
                let want = k * unit;
                worst[w] = worst[w].max((got - want).abs() / want.abs());
                // Exactly k·δ from the model; the flow's centroid to its rounding.
                let tolerance = [0.0, 1e-12][w];
                assert!(
                    (got - want).abs() <= tolerance * want.abs(),
                    "gch {} gain {k}, {what}: {got} m, want {want} m",
                    base.gch.any()
                );
            }
        }
    }
    eprintln!(
        "worst relative error of k × centre: from the model {:.1e}, from the flow {:.1e}",
        worst[0], worst[1]
    );
}

/// The gain acts wherever δ does: the waked rows' power changes with it, under each solver.
#[test]
fn deflection_gain_reaches_every_solver() {
    let farm = farm_3x3();
    let conditions = FlowConditions {
        wind_direction_deg: 272.0,
        ..FlowConditions::default()
    };
    let mut models = vec![("classic", FarmModel::default()), ("gch", FarmModel::gch())];
    for (name, velocity) in [
        ("cc", "cc"),
        ("turbopark", "turbopark"),
        ("empirical_gauss", "empirical_gauss"),
    ] {
        let text = format!(
            "[farm]\ngrid = {{ rows = 3, columns = 3, spacing_x_d = 7.0, spacing_y_d = 5.0 }}\n\
             [model]\nvelocity_model = \"{velocity}\"\n{}",
            if velocity == "empirical_gauss" {
                "deflection_model = \"empirical_gauss\"\nturbulence_model = \"wake_induced_mixing\"\n"
            } else {
                ""
            }
        );
        let case = floris_core::input::from_toml(&text, std::path::Path::new(".")).unwrap();
        models.push((name, case.model));
    }
    for (name, base) in models {
        let mut powers = Vec::new();
        for k in [1.0, 1.5] {
            let model = FarmModel {
                deflection_gain: k,
                ..base
            };
            let mut ev = evaluator(&farm, &model, &conditions);
            let mut r = FarmResult::default();
            ev.evaluate(&YAW_3X3, &mut r).unwrap();
            powers.push(r.turbines.iter().map(|t| t.power_w).collect::<Vec<_>>());
        }
        // The front row's power does not depend on any wake; the second row's does.
        assert_eq!(powers[0][..3], powers[1][..3], "{name}");
        for (j, (p_1, p_k)) in powers[0].iter().zip(&powers[1]).enumerate().take(6).skip(3) {
            assert!(
                (p_1 - p_k).abs() > 1.0,
                "{name}: turbine {j} unchanged by the gain ({p_1} W)"
            );
        }
    }
}

/// The yaw optimisation sees the gain: under gain 1.5 brute force and Serial-Refine find
/// set-points other than gain 1's, which give more power in the gain-1.5 model than gain 1's
/// optimum does there; the reported wake centres are the gain's.
#[test]
fn yaw_optimisation_sees_the_deflection_gain() {
    let farm = farm_3x3();
    let d = farm.turbine(0).rotor_diameter_m;
    let conditions = FlowConditions::default();
    let brute = BruteForce {
        bounds_deg: YawBounds::Uniform([0.0, 40.0]),
        step_deg: 1.0,
        tie_rows: true,
        ..BruteForce::default()
    };
    let sr = SerialRefine {
        bounds_deg: YawBounds::Uniform([-30.0, 30.0]),
        ..SerialRefine::default()
    };
    let gained = FarmModel {
        deflection_gain: 1.5,
        ..FarmModel::default()
    };
    let mut ev_1 = evaluator(&farm, &FarmModel::default(), &conditions);
    let mut ev_k = evaluator(&farm, &gained, &conditions);
    for method in ["brute force", "serial-refine"] {
        let optimum = |ev: &mut FarmEvaluator| match method {
            "brute force" => brute_force(ev, &brute).unwrap(),
            _ => serial_refine(ev, &sr).unwrap(),
        };
        let (opt_1, opt_k) = (optimum(&mut ev_1), optimum(&mut ev_k));
        assert_ne!(opt_1.yaw_deg, opt_k.yaw_deg, "{method}");
        let p_k_at_1 = ev_k.farm_power_w(&opt_1.yaw_deg).unwrap();
        assert!(
            opt_k.farm_power_w > p_k_at_1,
            "{method}: {} W at its optimum, {p_k_at_1} W at gain 1's",
            opt_k.farm_power_w
        );
        ev_k.farm_power_w(&opt_k.yaw_deg).unwrap();
        let centre = ev_k.wake_centre_from_model_m(0, 3.0 * d).unwrap();
        assert_eq!(
            opt_k.wake_centre_m[0].to_bits(),
            centre.to_bits(),
            "{method}"
        );
    }
}

/// Every output under expansion scale s equals, bit for bit, the model with `ka`, `kb` of the
/// gauss velocity and deflection multiplied by s by hand: turbine results, points, TI, planes,
/// wake centres and both optimisers, on the solver's own grid and on a second one (the flow
/// solver re-solves on the 3×3 grid); a Jimenez deflection keeps its parameters.
#[test]
fn expansion_scale_is_ka_kb_scaled_by_hand() {
    let farm = farm_3x3();
    let d = farm.turbine(0).rotor_diameter_m;
    let conditions = FlowConditions {
        wind_direction_deg: 268.0,
        ..FlowConditions::default()
    };
    let mut jimenez = FarmModel::default();
    jimenez.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
    let mut grid_4 = FarmModel::gch();
    grid_4.turbine_grid_points = 4;
    for base in [FarmModel::default(), FarmModel::gch(), grid_4, jimenez] {
        for s in [0.8, 1.2] {
            let scaled = FarmModel {
                expansion_scale: s,
                ..base
            };
            let mut by_hand = base;
            if let VelocityModel::Gauss(m) = &mut by_hand.wake.velocity {
                m.ka *= s;
                m.kb *= s;
            }
            if let DeflectionModel::Gauss(m) = &mut by_hand.wake.deflection {
                m.ka *= s;
                m.kb *= s;
            }
            let outputs = |model: &FarmModel| -> Vec<f64> {
                let mut ev = evaluator(&farm, model, &conditions);
                let mut r = FarmResult::default();
                ev.evaluate(&YAW_3X3, &mut r).unwrap();
                let mut v: Vec<f64> = r
                    .turbines
                    .iter()
                    .flat_map(|t| {
                        [
                            t.power_w,
                            t.rotor_average_velocity_mps,
                            t.turbulence_intensity,
                        ]
                    })
                    .collect();
                v.push(ev.wake_centre_from_model_m(0, 3.0 * d).unwrap());
                v.push(ev.wake_centre_from_flow_m(&YAW_3X3, 3, 4.0 * d).unwrap());
                let points: Vec<[f64; 3]> = (0..40)
                    .map(|p| [300.0 + 60.0 * p as f64, -200.0 + 25.0 * p as f64, 119.0])
                    .collect();
                for quantity in [PointQuantity::Speed, PointQuantity::TurbulenceIntensity] {
                    let mut out = vec![0.0; points.len()];
                    ev.sample(&YAW_3X3, &points, quantity, &mut out).unwrap();
                    v.extend(out);
                }
                let plane = ev
                    .flow_plane(&YAW_3X3, PlaneNormal::Z, 119.0, (12, 8), (None, None))
                    .unwrap();
                v.extend(plane.u_mps.iter().chain(&plane.v_mps));
                let sr = SerialRefine {
                    bounds_deg: YawBounds::Uniform([-25.0, 25.0]),
                    ..SerialRefine::default()
                };
                let opt = serial_refine(&mut ev, &sr).unwrap();
                v.push(opt.farm_power_w);
                v.extend(&opt.yaw_deg);
                v
            };
            let (a, b) = (outputs(&scaled), outputs(&by_hand));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "scale {s}, {}", base.wake.name());
            // And the scale does act.
            assert_ne!(bits(&a), bits(&outputs(&base)), "scale {s} changes nothing");
        }
    }
}

/// The default options are 1, and scale 1 leaves the expansion rates' bits as they are.
#[test]
fn unit_options_are_the_default_and_change_no_parameter() {
    let model = FarmModel::default();
    assert_eq!(model.deflection_gain.to_bits(), 1.0f64.to_bits());
    assert_eq!(model.expansion_scale.to_bits(), 1.0f64.to_bits());
    let wake = model.wake.with_expansion_scale(1.0);
    let (VelocityModel::Gauss(v), VelocityModel::Gauss(v1)) = (model.wake.velocity, wake.velocity)
    else {
        unreachable!("the default velocity model is gauss")
    };
    let (DeflectionModel::Gauss(g), DeflectionModel::Gauss(g1)) =
        (model.wake.deflection, wake.deflection)
    else {
        unreachable!("the default deflection model is gauss")
    };
    for (a, b) in [(v.ka, v1.ka), (v.kb, v1.kb), (g.ka, g1.ka), (g.kb, g1.kb)] {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

/// A TOML case sets both under `[model]`; bad values and a scale with no model to act on are
/// errors naming the key and the value.
#[test]
fn case_keys_and_bad_values() {
    let case_with = |model: &str| {
        floris_core::input::from_toml(
            &format!(
                "[farm]\ngrid = {{ rows = 1, columns = 2, spacing_x_d = 7.0, spacing_y_d = 5.0 }}\n\
                 [model]\n{model}\n"
            ),
            std::path::Path::new("."),
        )
    };
    let case = case_with("deflection_gain = 0.7\nexpansion_scale = 1.2").unwrap();
    assert_eq!(
        (case.model.deflection_gain, case.model.expansion_scale),
        (0.7, 1.2)
    );
    let case = case_with("").unwrap();
    assert_eq!(
        (case.model.deflection_gain, case.model.expansion_scale),
        (1.0, 1.0)
    );
    for (line, key, value) in [
        ("deflection_gain = 0.0", "model.deflection_gain", "0"),
        ("deflection_gain = -0.5", "model.deflection_gain", "-0.5"),
        ("deflection_gain = nan", "model.deflection_gain", "NaN"),
        ("deflection_gain = inf", "model.deflection_gain", "inf"),
        ("expansion_scale = 0.0", "model.expansion_scale", "0"),
        ("expansion_scale = -1.5", "model.expansion_scale", "-1.5"),
        ("expansion_scale = nan", "model.expansion_scale", "NaN"),
        (
            "velocity_model = \"jensen\"\ndeflection_model = \"jimenez\"\nexpansion_scale = 1.1",
            "model.expansion_scale",
            "1.1",
        ),
    ] {
        let e = case_with(line).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(value), "{line}: {e}");
    }
    // The Rust API checks the same at construction.
    let farm = farm_3x3();
    let mut model = FarmModel {
        deflection_gain: f64::NAN,
        ..FarmModel::default()
    };
    let e = FarmEvaluator::new(&farm, &model).unwrap_err().to_string();
    assert!(
        e.contains("model.deflection_gain") && e.contains("NaN"),
        "{e}"
    );
    model.deflection_gain = 1.0;
    model.wake.velocity = VelocityModel::Jensen(JensenVelocityDeficit::default());
    model.wake.deflection = DeflectionModel::Jimenez(JimenezDeflection::default());
    model.expansion_scale = 0.9;
    let e = FarmEvaluator::new(&farm, &model).unwrap_err().to_string();
    assert!(
        e.contains("model.expansion_scale") && e.contains("0.9"),
        "{e}"
    );
}

/// A yaw table records either option in its provenance where it is not 1.
#[test]
fn yaw_table_provenance_records_the_options() {
    use floris_core::optimize::Method;
    use floris_core::table::{TableAxes, build_table};
    let farm = Farm::grid(1, 2, 7.0, 5.0, library::turbine("dtu_10MW").unwrap()).unwrap();
    let axes = TableAxes {
        wind_directions_deg: vec![270.0],
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
    };
    let method = Method::SerialRefine(SerialRefine::default());
    let table = |model: &FarmModel| {
        build_table(
            &farm,
            model,
            &FlowConditions::default(),
            &axes,
            &method,
            &|_, _| {},
        )
        .unwrap()
        .provenance
    };
    let plain = table(&FarmModel::default());
    assert!(!plain.contains_key("deflection_gain") && !plain.contains_key("expansion_scale"));
    let scaled = table(&FarmModel {
        deflection_gain: 0.7,
        expansion_scale: 1.2,
        ..FarmModel::default()
    });
    assert_eq!(scaled["deflection_gain"], 0.7);
    assert_eq!(scaled["expansion_scale"], 1.2);
}
