//! Helpers shared by the integration tests: reading FLORIS reference cases.
#![allow(dead_code)]

use floris_core::{Farm, FarmModel, FarmResult, FlowConditions, Turbine};
use serde_json::Value;

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

pub fn read_json(path: &str) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

/// A generated reference case's `floris_input` (the dict FLORIS 4.7 ran), read as floris-core
/// reads a FLORIS input file.
pub fn floris_input_case(c: &Value) -> floris_core::input::Case {
    let text = serde_json::to_string(&c["floris_input"]).unwrap();
    floris_core::input::from_floris_yaml(&text, std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{}: {e}", c["name"]))
}

/// The points FLORIS's `sample_flow_at_points` was given (`sampled_points_m` of a
/// reference's outputs), m.
pub fn sampled_points(outputs: &Value) -> Vec<[f64; 3]> {
    points_of(&outputs["sampled_points_m"])
}

/// A JSON list of `[x, y, z]` points, m.
pub fn points_of(points: &Value) -> Vec<[f64; 3]> {
    points
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = floats(p);
            [p[0], p[1], p[2]]
        })
        .collect()
}

/// Sets condition `k` of reference case `c` (read as `case`) on `ev`, solves it at the case's
/// yaw and asserts the turbine powers are FLORIS's (`outputs.turbine_power_W`, < 1e-9
/// relative): the sampling that follows is then of the same solve. Returns the yaw (deg) and
/// the power error.
pub fn solve_condition_checking_power(
    case: &floris_core::input::Case,
    c: &Value,
    ev: &mut floris_core::FarmEvaluator,
    r: &mut floris_core::FarmResult,
    k: usize,
) -> (Vec<f64>, f64) {
    case.set_condition(ev, k).unwrap();
    let yaw = floats(&c["yaw_deg"][k]);
    ev.evaluate(&yaw, r).unwrap();
    let power: Vec<f64> = r.turbines.iter().map(|t| t.power_w).collect();
    let p = max_rel(&power, &floats(&c["outputs"]["turbine_power_W"][k]), 1.0);
    assert!(p < 1e-9, "{} condition {k}: turbine power {p:e}", c["name"]);
    (yaw, p)
}

/// Checks one configuration (`model`) of a flow-sampling reference set written by
/// `gen_gch_flow_refs.py` or `gen_cc_flow_refs.py`: per case and condition, turbine power
/// (< 1e-9) and the sampled points (`sampled_points_m`, one list for every condition or one per
/// condition), then its planes (`horizontal_plane`, and `vertical_planes` if recorded), held
/// where `hold_plane(turbine count)` says so and only reported elsewhere. Fails after every
/// case has been checked (so the message has the worst of all) if a point or a held plane is
/// `tol` or more off. Returns the worst (power, points, held planes).
pub fn check_flow_references(
    data: &str,
    model: &str,
    tol: f64,
    hold_plane: impl Fn(usize) -> bool,
) -> [f64; 3] {
    use floris_core::{FarmEvaluator, FarmResult};
    let doc = read_json(data);
    let mut worst = [0.0f64; 3];
    let mut worst_at = [String::new(), String::new(), String::new()];
    let mut n_cases = 0;
    for c in doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["model"] == model)
    {
        assert!(
            c["stable_sort"]
                .as_array()
                .unwrap()
                .iter()
                .all(|s| s == true),
            "{}: FLORIS's turbine order is not the stable one",
            c["name"]
        );
        let case = floris_input_case(c);
        let o = &c["outputs"];
        let per_condition = o["sampled_points_m"][0][0].is_array();
        let mut ev = FarmEvaluator::new(&case.farm, &case.model).unwrap();
        let mut r = FarmResult::default();
        for k in 0..case.conditions.len() {
            let (yaw, p) = solve_condition_checking_power(&case, c, &mut ev, &mut r, k);
            let points = if per_condition {
                points_of(&o["sampled_points_m"][k])
            } else {
                sampled_points(o)
            };
            let mut u = vec![0.0; points.len()];
            ev.sample_points(&yaw, &points, &mut u).unwrap();
            let e = max_rel(&u, &floats(&o["sampled_u_mps"][k]), 1e-3);
            eprintln!("{} condition {k}: points {e:.2e}", c["name"]);
            worst[0] = worst[0].max(p);
            if e > worst[1] {
                worst[1] = e;
                worst_at[1] = format!("{} condition {k}", c["name"]);
            }
        }
        let none = Vec::new();
        let planes = o["horizontal_plane"].as_array().unwrap_or(&none);
        let vertical = o["vertical_planes"].as_array().unwrap_or(&none);
        let held = hold_plane(case.farm.len());
        for hp in planes.iter().chain(vertical) {
            let k = hp["condition"].as_u64().unwrap() as usize;
            case.set_condition(&mut ev, k).unwrap();
            let e = flow_plane_errors(&mut ev, &floats(&c["yaw_deg"][k]), hp);
            let what = hp["normal"].as_str().unwrap_or("z");
            eprintln!(
                "{} condition {k}: plane {what} (u, v, w) {:.2e} {:.2e} {:.2e}{}",
                c["name"],
                e[0],
                e[1],
                e[2],
                if held { "" } else { " (reported, not held)" }
            );
            let e = e.into_iter().fold(0.0, f64::max);
            if held && e > worst[2] {
                worst[2] = e;
                worst_at[2] = format!("{} condition {k} plane {what}", c["name"]);
            }
        }
        n_cases += 1;
    }
    assert!(n_cases >= 4, "{model}: only {n_cases} cases");
    eprintln!("{model}: worst (power, points, plane) {worst:?}");
    assert!(
        worst[1] < tol,
        "{model}: sampled points {:e} at {}",
        worst[1],
        worst_at[1]
    );
    assert!(
        worst[2] < tol,
        "{model}: plane {:e} at {}",
        worst[2],
        worst_at[2]
    );
    worst
}

/// Worst relative error of our plane's u at the height and resolution of FLORIS's
/// `calculate_horizontal_plane` result `hp` (`x_resolution`, `y_resolution`, `height_m`, and
/// its points `x1_m`, `x2_m`, `u_mps` in the ground frame, its own order: each matched to ours
/// by position).
pub fn plane_error(ev: &mut floris_core::FarmEvaluator, yaw_deg: &[f64], hp: &Value) -> f64 {
    flow_plane_errors(ev, yaw_deg, hp)[0]
}

/// Worst errors of our [`floris_core::FarmEvaluator::flow_plane`] against one of FLORIS's
/// planes `p`: a `calculate_horizontal_plane` result as [`plane_error`] reads it (ground-frame
/// `x1_m`, `x2_m`), or a `calculate_y_plane` / `calculate_cross_plane` one (`normal`,
/// `coordinate_m`, `resolution`, wind-frame `x1`, `x2`), each with `u_mps` and perhaps
/// `v_mps`, `w_mps`. Returns [u relative, v and w relative to the largest |v|, |w| of FLORIS's
/// plane (at least 1e-3 m/s); 0 where the reference has none], each FLORIS point matched to
/// ours by position.
pub fn flow_plane_errors(
    ev: &mut floris_core::FarmEvaluator,
    yaw_deg: &[f64],
    p: &Value,
) -> [f64; 3] {
    use floris_core::PlaneNormal;
    let (normal, coordinate, res, x1, x2) = match p["normal"].as_str() {
        None => (
            PlaneNormal::Z,
            p["height_m"].as_f64().unwrap(),
            (
                p["x_resolution"].as_u64().unwrap(),
                p["y_resolution"].as_u64().unwrap(),
            ),
            floats(&p["x1_m"]),
            floats(&p["x2_m"]),
        ),
        Some(n) => (
            if n == "x" {
                PlaneNormal::X
            } else {
                PlaneNormal::Y
            },
            p["coordinate_m"].as_f64().unwrap(),
            (
                p["resolution"][0].as_u64().unwrap(),
                p["resolution"][1].as_u64().unwrap(),
            ),
            floats(&p["x1"]),
            floats(&p["x2"]),
        ),
    };
    let (n1, n2) = (res.0 as usize, res.1 as usize);
    let plane = ev
        .flow_plane(yaw_deg, normal, coordinate, (n1, n2), (None, None))
        .unwrap();
    let ours: Vec<(f64, f64, usize)> = (0..n1 * n2)
        .map(|k| {
            let (a, b) = (plane.x1_m[k / n2], plane.x2_m[k % n2]);
            let (a, b) = if normal == PlaneNormal::Z {
                ev.to_ground_frame(a, b)
            } else {
                (a, b)
            };
            (a, b, k)
        })
        .collect();
    let column = |key: &str| match p.get(key) {
        Some(v) => floats(v),
        None => vec![f64::NAN; n1 * n2],
    };
    let refs = [column("u_mps"), column("v_mps"), column("w_mps")];
    let mine = [&plane.u_mps, &plane.v_mps, &plane.w_mps];
    let scale = |r: &[f64]| r.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
    let (v_scale, w_scale) = (scale(&refs[1]), scale(&refs[2]));
    assert_eq!(x1.len(), n1 * n2);
    let mut worst = [0.0f64; 3];
    for k in 0..x1.len() {
        let m = ours
            .iter()
            .min_by(|a, b| {
                let da = (a.0 - x1[k]).hypot(a.1 - x2[k]);
                let db = (b.0 - x1[k]).hypot(b.1 - x2[k]);
                da.total_cmp(&db)
            })
            .unwrap();
        assert!((m.0 - x1[k]).hypot(m.1 - x2[k]) < 1e-6, "grid point {k}");
        let i = m.2;
        worst[0] = worst[0].max((mine[0][i] - refs[0][k]).abs() / refs[0][k].abs().max(1e-3));
        for (c, scale) in [(1, v_scale), (2, w_scale)] {
            // NaN: no such column in the reference (`max` keeps the other operand).
            worst[c] = worst[c].max((mine[c][i] - refs[c][k]).abs() / scale);
        }
    }
    worst
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// One reference case: farm, conditions, yaw and FLORIS's outputs.
pub struct Case {
    pub name: String,
    pub farm: Farm,
    pub conditions: FlowConditions,
    pub yaw_deg: Vec<f64>,
    pub outputs: Value,
}

pub fn load_cases(path: &str, turbine_for: impl Fn(&Value) -> Turbine) -> Vec<Case> {
    let doc = read_json(path);
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let i = &c["inputs"];
            let turbine = turbine_for(c);
            Case {
                name: c["name"].as_str().unwrap().to_string(),
                farm: Farm::new(floats(&i["layout_x_m"]), floats(&i["layout_y_m"]), turbine)
                    .unwrap(),
                conditions: FlowConditions {
                    wind_speed_mps: i["wind_speed_mps"].as_f64().unwrap(),
                    wind_direction_deg: i["wind_direction_deg"].as_f64().unwrap(),
                    turbulence_intensity: i["turbulence_intensity"].as_f64().unwrap(),
                    air_density_kg_m3: i["air_density"].as_f64().unwrap(),
                    wind_shear: i["wind_shear"].as_f64().unwrap(),
                    wind_veer_deg: i["wind_veer_deg"].as_f64().unwrap(),
                    reference_wind_height_m: Some(i["reference_wind_height_m"].as_f64().unwrap()),
                },
                yaw_deg: floats(&i["yaw_deg"]),
                outputs: c["outputs"].clone(),
            }
        })
        .collect()
}

/// Largest relative error of `ours` against `refs` (absolute below `floor`).
pub fn max_rel(ours: &[f64], refs: &[f64], floor: f64) -> f64 {
    assert_eq!(ours.len(), refs.len());
    ours.iter()
        .zip(refs)
        .map(|(a, b)| (a - b).abs() / b.abs().max(floor))
        .fold(0.0, f64::max)
}

pub fn max_abs(ours: &[f64], refs: &[f64]) -> f64 {
    ours.iter()
        .zip(refs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// Checks one case against its FLORIS outputs; returns the worst errors
/// (power rel, velocity rel, TI abs).
pub fn check_case(case: &Case, model: &FarmModel) -> (f64, f64, f64) {
    let r: FarmResult =
        floris_core::evaluate(&case.farm, model, &case.conditions, &case.yaw_deg).unwrap();
    let o = &case.outputs;
    let get = |f: fn(&floris_core::TurbineResult) -> f64| -> Vec<f64> {
        r.turbines.iter().map(f).collect()
    };
    // Power: relative to each turbine's value, with 1 W floor for turbines below cut-in.
    let p = max_rel(&get(|t| t.power_w), &floats(&o["turbine_power_W"]), 1.0);
    let farm = (r.farm_power_w - o["farm_power_W"].as_f64().unwrap()).abs()
        / o["farm_power_W"].as_f64().unwrap();
    let v = max_rel(
        &get(|t| t.rotor_average_velocity_mps),
        &floats(&o["rotor_average_velocity_mps"]),
        1e-9,
    )
    .max(max_rel(
        &get(|t| t.rotor_effective_velocity_mps),
        &floats(&o["rotor_effective_velocity_mps"]),
        1e-9,
    ));
    let ct = max_rel(
        &get(|t| t.thrust_coefficient),
        &floats(&o["turbine_thrust_coefficient"]),
        1e-9,
    )
    .max(max_rel(
        &get(|t| t.axial_induction),
        &floats(&o["turbine_axial_induction"]),
        1e-9,
    ));
    let ti = max_abs(
        &get(|t| t.turbulence_intensity),
        &floats(&o["turbine_effective_ti"]),
    );
    (p.max(farm).max(ct), v, ti)
}

/// The repository's paper case (`configs/3x3.toml`) as floris-core sees it: the study file's
/// case keys only ([`floris_core::input::CASE_KEYS`]), the study sections dropped as the
/// orchestrator drops them before handing the case over.
pub fn paper_case_table() -> toml::Table {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.parse::<toml::Table>()
        .unwrap()
        .into_iter()
        .filter(|(k, _)| floris_core::input::CASE_KEYS.contains(&k.as_str()))
        .collect()
}

/// [`paper_case_table`] as a TOML document.
pub fn paper_case_text() -> String {
    toml::to_string(&paper_case_table()).unwrap()
}
