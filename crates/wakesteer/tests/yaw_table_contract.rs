//! The yaw-table file is the contract between floris-core (writer) and farm-controller (reader),
//! which share no Rust type (docs/yaw-table-format.md). A table floris-core builds and writes must
//! read back in farm-controller with every node's yaw and wake centre exactly as written, and an
//! interpolated reading between two directions must lie between its two nodes; what version 2
//! adds (σ, tolerance, method per node) reads back as written. In memory the study hands the
//! table over through one typed function (`wakesteer::feedforward::controller_table`), which must
//! give the table the file gives, bit for bit.

use farm_controller::table::{Conditions, TiInterpolation, YawTable as ControllerTable};
use floris_core::optimize::{Method, SerialRefine};
use floris_core::table::{TableAxes, TableOptions, build_table, build_table_with};

#[test]
fn a_table_floris_core_writes_reads_back_exactly_in_farm_controller() {
    let axes = TableAxes {
        wind_directions_deg: vec![260.0, 270.0, 280.0],
        wind_speeds_mps: vec![8.0, 10.0],
        turbulence_intensities: vec![0.06],
    };
    // The paper's 3×3 case, as the repository ships it.
    let case = wakesteer::config::load_case(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/3x3.toml"
    ))
    .unwrap();
    let written = build_table(
        &case.farm,
        &case.model,
        &case.conditions[0],
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &|_, _| {},
    )
    .unwrap();
    let path = std::env::temp_dir().join(format!("wakesteer-contract-{}.json", std::process::id()));
    written.write(&path).unwrap();
    let read = ControllerTable::from_path(&path).unwrap();
    std::fs::remove_file(&path).ok();

    assert_eq!(read.turbine_names(), written.turbine_names.as_slice());
    assert_eq!(
        read.wind_directions_deg(),
        axes.wind_directions_deg.as_slice()
    );
    assert_eq!(
        read.wake_centre_distance_m(),
        written.wake_centre_distance_m
    );
    let n = read.n_turbines();
    let (mut yaw, mut centre) = (vec![0.0; n], vec![0.0; n]);
    for (i_wd, &wd) in axes.wind_directions_deg.iter().enumerate() {
        for (i_ws, &ws) in axes.wind_speeds_mps.iter().enumerate() {
            let (node_yaw, node_centre) = read.node(i_wd, i_ws, 0).unwrap();
            assert_eq!(node_yaw, written.yaw_deg[i_wd][i_ws][0].as_slice());
            assert_eq!(node_centre, written.wake_centre_m[i_wd][i_ws][0].as_slice());
            let at = Conditions {
                wind_direction_deg: wd,
                wind_speed_mps: ws,
                turbulence_intensity: 0.06,
            };
            read.interpolate_into(&at, TiInterpolation::Linear, &mut yaw, &mut centre);
            assert_eq!(yaw.as_slice(), node_yaw, "node {wd}° {ws} m/s");
        }
    }
    // Halfway between 260° and 270° at 8 m/s every yaw lies between its two nodes.
    let mid = Conditions {
        wind_direction_deg: 265.0,
        wind_speed_mps: 8.0,
        turbulence_intensity: 0.06,
    };
    read.interpolate_into(&mid, TiInterpolation::Linear, &mut yaw, &mut centre);
    for (k, &y) in yaw.iter().enumerate() {
        let (a, b) = (written.yaw_deg[0][0][0][k], written.yaw_deg[1][0][0][k]);
        assert!(
            (y - 0.5 * (a + b)).abs() < 1e-12,
            "turbine {k}: {y} not the mean of {a} and {b}"
        );
    }
    // The optimised table actually steers at the aligned direction (not an all-zero table).
    assert!(written.yaw_deg[1][0][0].iter().any(|y| y.abs() > 10.0));
}

#[test]
fn a_robust_branch_consistent_table_carries_its_settings_to_farm_controller() {
    let axes = TableAxes {
        wind_directions_deg: vec![268.0, 270.0, 272.0],
        wind_speeds_mps: vec![8.0],
        turbulence_intensities: vec![0.06],
    };
    let case = wakesteer::config::load_case(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/3x3.toml"
    ))
    .unwrap();
    let options = TableOptions {
        direction_std_deg: 1.5,
        continuity_tolerance_pct: Some(0.2),
        ..TableOptions::default()
    };
    let written = build_table_with(
        &case.farm,
        &case.model,
        &case.conditions[0],
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &options,
        &|_, _| {},
    )
    .unwrap()
    .table;
    let read = ControllerTable::from_json_str(&written.to_json_string().unwrap()).unwrap();
    assert_eq!(read.direction_std_deg(), 1.5);
    assert_eq!(read.continuity_tolerance_pct(), Some(0.2));
    let methods = written.node_method.as_ref().unwrap();
    for (i_wd, m) in methods.iter().enumerate() {
        assert_eq!(read.node_method(i_wd, 0, 0), Some(m[0][0].name()));
        let (p, p0) = read.node_power_w(i_wd, 0, 0).unwrap();
        assert_eq!(
            (p, p0),
            (
                written.farm_power_w[i_wd][0][0],
                written.baseline_farm_power_w[i_wd][0][0]
            )
        );
    }
}

/// The typed bridge and the file agree on every field, bit for bit (the file's floats are
/// written in shortest round-trip form and read exactly by farm-controller itself).
#[test]
fn the_typed_bridge_gives_the_table_the_file_gives() {
    let axes = TableAxes {
        wind_directions_deg: vec![264.0, 267.0, 270.0, 273.0],
        wind_speeds_mps: vec![7.0, 8.0],
        turbulence_intensities: vec![0.06, 0.1],
    };
    let case = wakesteer::config::load_case(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/3x3.toml"
    ))
    .unwrap();
    let options = TableOptions {
        direction_std_deg: 1.0,
        continuity_tolerance_pct: Some(0.1),
        ..TableOptions::default()
    };
    let written = build_table_with(
        &case.farm,
        &case.model,
        &case.conditions[0],
        &axes,
        &Method::SerialRefine(SerialRefine::default()),
        &options,
        &|_, _| {},
    )
    .unwrap()
    .table;
    let bridged = wakesteer::feedforward::controller_table(&written).unwrap();
    let path = std::env::temp_dir().join(format!("wakesteer-bridge-{}.json", std::process::id()));
    written.write(&path).unwrap();
    let file = ControllerTable::from_path(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bridged.turbine_names(), file.turbine_names());
    for (a, b) in [
        (bridged.wind_directions_deg(), file.wind_directions_deg()),
        (bridged.wind_speeds_mps(), file.wind_speeds_mps()),
        (
            bridged.turbulence_intensities(),
            file.turbulence_intensities(),
        ),
    ] {
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(
        bridged.wake_centre_distance_m().to_bits(),
        file.wake_centre_distance_m().to_bits()
    );
    assert_eq!(bridged.direction_std_deg(), file.direction_std_deg());
    assert_eq!(
        bridged.continuity_tolerance_pct(),
        file.continuity_tolerance_pct()
    );
    let mut methods = 0;
    for i_wd in 0..4 {
        for i_ws in 0..2 {
            for i_ti in 0..2 {
                let ((by, bc), (fy, fc)) = (
                    bridged.node(i_wd, i_ws, i_ti).unwrap(),
                    file.node(i_wd, i_ws, i_ti).unwrap(),
                );
                assert_eq!((bits(by), bits(bc)), (bits(fy), bits(fc)));
                let (bp, fp) = (
                    bridged.node_power_w(i_wd, i_ws, i_ti).unwrap(),
                    file.node_power_w(i_wd, i_ws, i_ti).unwrap(),
                );
                assert_eq!(
                    (bp.0.to_bits(), bp.1.to_bits()),
                    (fp.0.to_bits(), fp.1.to_bits())
                );
                let m = bridged.node_method(i_wd, i_ws, i_ti);
                assert_eq!(m, file.node_method(i_wd, i_ws, i_ti));
                methods += usize::from(m.is_some());
            }
        }
    }
    assert_eq!(methods, 16, "every node carries its method");
}
