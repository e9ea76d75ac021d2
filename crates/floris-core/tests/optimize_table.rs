//! Yaw lookup tables: built in parallel with progress, written in the documented format, read
//! back identical, and rejected with a typed error when malformed.

use std::sync::Mutex;

use floris_core::optimize::{Method, SerialRefine};
use floris_core::table::{TableAxes, YawTable, build_table};
use floris_core::{Farm, FarmModel, FlorisError, FlowConditions, library};

fn paper_farm() -> Farm {
    let d = 178.3;
    let (mut xs, mut ys) = (vec![], vec![]);
    for row in 0..3 {
        for col in 0..3 {
            xs.push(row as f64 * 7.0 * d);
            ys.push(col as f64 * 5.0 * d);
        }
    }
    Farm::new(xs, ys, library::turbine("dtu_10MW").unwrap()).unwrap()
}

fn small_table() -> (YawTable, Vec<(usize, usize)>) {
    let axes = TableAxes {
        wind_directions_deg: vec![265.0, 270.0, 275.0],
        wind_speeds_mps: vec![8.0, 10.0],
        turbulence_intensities: vec![0.06],
    };
    let calls = Mutex::new(Vec::new());
    let table = build_table(
        &paper_farm(),
        &FarmModel::default(),
        &FlowConditions::default(),
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &|done, total| calls.lock().unwrap().push((done, total)),
    )
    .unwrap();
    (table, calls.into_inner().unwrap())
}

#[test]
fn table_round_trips_and_reports_progress() {
    let (table, calls) = small_table();
    assert_eq!(
        calls.len(),
        7,
        "one call at the start and one per condition"
    );
    assert!(calls.iter().all(|&(_, total)| total == 6));
    let mut done: Vec<usize> = calls.iter().map(|c| c.0).collect();
    done.sort_unstable();
    assert_eq!(done, vec![0, 1, 2, 3, 4, 5, 6]);

    assert_eq!(table.turbine_names.len(), 9);
    assert_eq!(table.yaw_deg.len(), 3);
    assert_eq!(table.yaw_deg[0].len(), 2);
    assert_eq!(table.yaw_deg[0][0][0].len(), 9);
    // 270°, 8 m/s: the front row steers (either sign: the aligned farm is mirror-symmetric),
    // the back row does not, the farm gains, and the wake moves against the yaw sign.
    let (y, p, p0) = (
        &table.yaw_deg[1][0][0],
        table.farm_power_w[1][0][0],
        table.baseline_farm_power_w[1][0][0],
    );
    assert!(y[0].abs() > 10.0 && y[8].abs() < 1e-12, "{y:?}");
    assert!(p > p0);
    assert!(table.wake_centre_m[1][0][0][0] * y[0].signum() < -10.0);

    let path = std::env::temp_dir().join(format!("wakesteer-table-{}.json", std::process::id()));
    table.write(&path).unwrap();
    let back = YawTable::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back, table);

    let doc: serde_json::Value = serde_json::from_str(&table.to_json_string().unwrap()).unwrap();
    assert_eq!(doc["format"], "wakesteer-yaw-table");
    assert_eq!(doc["version"], 2);
    assert_eq!(doc["provenance"]["method"], "serial-refine");
    // What version 2 adds: the table's sigma and tolerance (a per-node table: none), and each
    // node's method.
    assert_eq!(doc["direction_std_deg"], 0.0);
    assert!(doc["continuity_tolerance_pct"].is_null());
    assert_eq!(doc["node_method"][1][0][0], "serial-refine");
}

#[test]
fn version_1_files_still_read() {
    let (table, _) = small_table();
    let mut doc: serde_json::Value =
        serde_json::from_str(&table.to_json_string().unwrap()).unwrap();
    let map = doc.as_object_mut().unwrap();
    map.insert("version".into(), 1.into());
    for key in [
        "direction_std_deg",
        "continuity_tolerance_pct",
        "node_method",
    ] {
        map.remove(key).unwrap();
    }
    let old = YawTable::from_json_str(&doc.to_string()).unwrap();
    assert_eq!(old.version, 1);
    assert_eq!(old.direction_std_deg, 0.0);
    assert_eq!(old.continuity_tolerance_pct, None);
    assert_eq!(old.node_method, None);
    assert_eq!(old.yaw_deg, table.yaw_deg);
}

#[test]
fn malformed_tables_are_rejected() {
    let (table, _) = small_table();
    let text = table.to_json_string().unwrap();
    let field_of = |t: &YawTable| match t.validate() {
        Err(FlorisError::InvalidValue { field, .. }) => field,
        Err(FlorisError::WrongLength { field, .. }) => field,
        Err(FlorisError::Unsupported { option, .. }) => option,
        other => panic!("expected an error, got {other:?}"),
    };
    let mut t = table.clone();
    t.format = "other".into();
    assert_eq!(field_of(&t), "format");
    let mut t = table.clone();
    t.version = 3;
    assert_eq!(field_of(&t), "version");
    let mut t = table.clone();
    t.direction_std_deg = -1.0;
    assert_eq!(field_of(&t), "direction_std_deg");
    let mut t = table.clone();
    t.continuity_tolerance_pct = Some(f64::NAN);
    assert_eq!(field_of(&t), "continuity_tolerance_pct");
    let mut t = table.clone();
    t.node_method.as_mut().unwrap()[2][1].pop();
    assert_eq!(field_of(&t), "node_method[2][1]");
    let mut t = table.clone();
    t.wind_directions_deg[2] = 260.0;
    assert_eq!(field_of(&t), "wind_directions_deg[2]");
    let mut t = table.clone();
    t.wind_directions_deg[0] = -5.0;
    assert_eq!(field_of(&t), "wind_directions_deg[0]");
    let mut t = table.clone();
    t.yaw_deg[1][0][0].pop();
    assert_eq!(field_of(&t), "yaw_deg[1][0][0]");
    let mut t = table.clone();
    t.farm_power_w[2].pop();
    assert_eq!(field_of(&t), "farm_power_w[2]");
    let mut t = table.clone();
    t.wake_centre_m[0][1][0][4] = f64::NAN;
    assert_eq!(field_of(&t), "wake_centre_m[0][1][0][4]");

    // From text: a missing key and a non-number are parse errors naming the path.
    let broken = text.replacen("\"wake_centre_distance_m\"", "\"wake_centre_distance\"", 1);
    assert!(matches!(
        YawTable::from_json_str(&broken),
        Err(FlorisError::Parse { .. })
    ));
    let null = text.replacen(
        "\"wind_speeds_mps\": [\n    8.0",
        "\"wind_speeds_mps\": [\n    null",
        1,
    );
    assert_ne!(null, text);
    match YawTable::from_json_str(&null) {
        Err(FlorisError::Parse { message, .. }) => {
            assert!(message.contains("wind_speeds_mps"), "{message}")
        }
        other => panic!("{other:?}"),
    }
    let bad_axis = text.replacen(
        "\"turbulence_intensities\": [\n    0.06",
        "\"turbulence_intensities\": [\n    -0.06",
        1,
    );
    assert_ne!(bad_axis, text);
    assert!(matches!(
        YawTable::from_json_str(&bad_axis),
        Err(FlorisError::InvalidValue { .. })
    ));
    // An unknown node method is a parse error naming where.
    let bad_method = text.replacen("\"serial-refine\"", "\"simplex\"", 1);
    assert_ne!(bad_method, text);
    match YawTable::from_json_str(&bad_method) {
        Err(FlorisError::Parse { message, .. }) => {
            assert!(message.contains("node_method"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_axes_are_rejected_before_any_work() {
    let axes = TableAxes {
        wind_directions_deg: vec![270.0],
        wind_speeds_mps: vec![8.0, f64::NAN],
        turbulence_intensities: vec![0.06],
    };
    let r = build_table(
        &paper_farm(),
        &FarmModel::default(),
        &FlowConditions::default(),
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &|_, _| panic!("no progress before validation"),
    );
    assert!(
        matches!(&r, Err(FlorisError::InvalidValue { field, .. }) if field == "wind_speeds_mps[1]"),
        "{r:?}"
    );
}

#[test]
fn a_per_node_table_holds_serial_refine_at_every_node() {
    // What the Python package's `yaw_table` promises: node for node, the optimiser's result.
    let (table, _) = small_table();
    let mut ev = floris_core::FarmEvaluator::new(&paper_farm(), &FarmModel::default()).unwrap();
    for (d, &wd) in table.wind_directions_deg.iter().enumerate() {
        for (s, &ws) in table.wind_speeds_mps.iter().enumerate() {
            ev.set_conditions(&FlowConditions {
                wind_direction_deg: wd,
                wind_speed_mps: ws,
                ..FlowConditions::default()
            })
            .unwrap();
            let opt =
                floris_core::optimize::serial_refine(&mut ev, &SerialRefine::default()).unwrap();
            assert_eq!(table.yaw_deg[d][s][0], opt.yaw_deg);
            assert_eq!(table.farm_power_w[d][s][0], opt.farm_power_w);
            assert_eq!(
                table.baseline_farm_power_w[d][s][0],
                opt.baseline_farm_power_w
            );
            assert_eq!(table.wake_centre_m[d][s][0], opt.wake_centre_m);
        }
    }
}
