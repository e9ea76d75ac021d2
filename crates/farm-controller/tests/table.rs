//! The feedforward table: reading, validation, exactness at the nodes, continuity across
//! 360°/0°, held edges.

use farm_controller::{Conditions, TableError, TiInterpolation, YawTable, YawTableFile};
use proptest::prelude::*;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/two_turbines.json");
/// The same table as version 2 writes it: robust (σ 2°), branch-consistent, methods per node.
const FIXTURE_V2: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/two_turbines_v2.json"
);

/// A table whose values are a known function of the node indices and the turbine.
fn table_file(
    directions: Vec<f64>,
    speeds: Vec<f64>,
    tis: Vec<f64>,
    n_turbines: usize,
) -> YawTableFile {
    let value = |i: usize, j: usize, l: usize, k: usize, salt: f64| {
        ((i * 7 + j * 3 + l * 5 + k) as f64 * 1.37 + salt).sin() * 30.0
    };
    let grid4 = |salt: f64| {
        (0..directions.len())
            .map(|i| {
                (0..speeds.len())
                    .map(|j| {
                        (0..tis.len())
                            .map(|l| (0..n_turbines).map(|k| value(i, j, l, k, salt)).collect())
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let grid3 = |c: f64| vec![vec![vec![c; tis.len()]; speeds.len()]; directions.len()];
    YawTableFile {
        format: "wakesteer-yaw-table".into(),
        version: 1,
        turbine_names: (0..n_turbines).map(|k| format!("T{}", k + 1)).collect(),
        yaw_deg: grid4(0.0),
        wake_centre_m: grid4(1.0),
        farm_power_w: grid3(1e6),
        baseline_farm_power_w: grid3(9e5),
        wind_directions_deg: directions,
        wind_speeds_mps: speeds,
        turbulence_intensities: tis,
        wake_centre_distance_m: 534.9,
        direction_std_deg: 0.0,
        continuity_tolerance_pct: None,
        node_method: None,
        provenance: serde_json::Value::Null,
    }
}

fn full_circle(step: f64) -> Vec<f64> {
    (0..(360.0 / step).round() as usize)
        .map(|i| i as f64 * step)
        .collect()
}

fn lookup(
    table: &YawTable,
    wd: f64,
    ws: f64,
    ti: f64,
    mode: TiInterpolation,
) -> (Vec<f64>, Vec<f64>) {
    let n = table.n_turbines();
    let (mut yaw, mut wake) = (vec![0.0; n], vec![0.0; n]);
    let c = Conditions {
        wind_direction_deg: wd,
        wind_speed_mps: ws,
        turbulence_intensity: ti,
    };
    table.interpolate_into(&c, mode, &mut yaw, &mut wake);
    (yaw, wake)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn increasing(lo: f64, hi: f64, max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::btree_set((lo * 100.0) as i64..(hi * 100.0) as i64, 1..max_len)
        .prop_map(|s| s.into_iter().map(|v| v as f64 / 100.0).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn exact_at_every_node(
        directions in increasing(0.0, 360.0, 8),
        speeds in increasing(3.0, 25.0, 5),
        tis in increasing(0.01, 0.3, 4),
        n in 1usize..5,
    ) {
        let table = table_file(directions, speeds, tis, n).validate().unwrap();
        for (i, &wd) in table.wind_directions_deg().iter().enumerate() {
            for (j, &ws) in table.wind_speeds_mps().iter().enumerate() {
                for (l, &ti) in table.turbulence_intensities().iter().enumerate() {
                    let (yaw_node, wake_node) = table.node(i, j, l).unwrap();
                    for mode in [TiInterpolation::Linear, TiInterpolation::Nearest] {
                        let (yaw, wake) = lookup(&table, wd, ws, ti, mode);
                        // Bit-exact: one weight is 1, the others 0.
                        prop_assert_eq!(&yaw[..], yaw_node);
                        prop_assert_eq!(&wake[..], wake_node);
                    }
                }
            }
        }
    }

    #[test]
    fn continuous_across_north(step in prop::sample::select(vec![1.0, 2.5, 5.0, 10.0, 30.0]), offset in 0.0f64..0.999) {
        // A full circle, possibly not starting at 0° (offset·step).
        let dirs: Vec<f64> = full_circle(step).into_iter().map(|d| d + offset * step).collect();
        let table = table_file(dirs, vec![8.0], vec![0.06], 3).validate().unwrap();
        prop_assert!(table.directions_periodic());
        let (below, _) = lookup(&table, 360.0 - 1e-9, 8.0, 0.06, TiInterpolation::Linear);
        let (above, _) = lookup(&table, 1e-9, 8.0, 0.06, TiInterpolation::Linear);
        let (at, _) = lookup(&table, 0.0, 8.0, 0.06, TiInterpolation::Linear);
        let (at360, _) = lookup(&table, 360.0, 8.0, 0.06, TiInterpolation::Linear);
        // The slope is at most 60°/step of yaw per degree, so 1e-9° moves it by < 1e-6.
        prop_assert!(max_diff(&below, &at) < 1e-6 && max_diff(&above, &at) < 1e-6);
        prop_assert_eq!(at, at360);
    }

    #[test]
    fn linear_between_nodes(
        w in 0.0f64..1.0,
        i in 0usize..72,
    ) {
        let table = table_file(full_circle(5.0), vec![6.0, 10.0], vec![0.06, 0.1], 2).validate().unwrap();
        let j = (i + 1) % 72;
        let wd = table.wind_directions_deg()[i] + 5.0 * w;
        let (yaw, _) = lookup(&table, wd, 8.0, 0.06, TiInterpolation::Linear);
        // i = 71 is the wrap interval 355° → 360°.
        for (k, y) in yaw.iter().enumerate() {
            let at = |a: usize, b: usize| table.node(a, b, 0).unwrap().0[k];
            let expected = (1.0 - w) * 0.5 * (at(i, 0) + at(i, 1)) + w * 0.5 * (at(j, 0) + at(j, 1));
            prop_assert!((y - expected).abs() < 1e-9);
        }
    }
}

#[test]
fn reads_the_documented_format() {
    let table = YawTable::from_path(FIXTURE).unwrap();
    assert_eq!(table.turbine_names(), ["T1", "T2"]);
    assert!(!table.directions_periodic(), "260…280° is a sector");
    assert_eq!(table.wake_centre_distance_m(), 534.9);
    let (yaw, wake) = lookup(&table, 270.0, 6.0, 0.06, TiInterpolation::Linear);
    assert_eq!((yaw[0], wake[0]), (30.0, -43.2));
    // Half way in speed and a quarter way in direction.
    let (yaw, _) = lookup(&table, 272.5, 8.0, 0.2, TiInterpolation::Linear);
    let expected = 0.75 * 0.5 * (30.0 + 20.0) + 0.25 * 0.5 * (-10.0 - 6.0);
    assert!(
        (yaw[0] - expected).abs() < 1e-12,
        "{} vs {expected}",
        yaw[0]
    );
    assert_eq!(table.node_power_w(1, 1, 0), Some((2.0e6, 1.9e6)));
}

#[test]
fn reads_version_2_and_version_1_alike() {
    let v1 = YawTable::from_path(FIXTURE).unwrap();
    let v2 = YawTable::from_path(FIXTURE_V2).unwrap();
    // Version 1 has none of what version 2 adds; the tables are otherwise the same.
    assert_eq!(
        (v1.direction_std_deg(), v1.continuity_tolerance_pct()),
        (0.0, None)
    );
    assert_eq!(v1.node_method(0, 0, 0), None);
    assert_eq!(
        (v2.direction_std_deg(), v2.continuity_tolerance_pct()),
        (2.0, Some(0.1))
    );
    assert_eq!(v2.node_method(1, 1, 0), Some("brute-force/nearest"));
    assert_eq!(v2.node_method(2, 0, 0), Some("serial-refine/continued"));
    assert_eq!(v2.node_method(3, 0, 0), None, "past the axis");
    for d in [260.0, 265.0, 272.5, 280.0] {
        for ws in [6.0, 8.0, 10.0] {
            assert_eq!(
                lookup(&v1, d, ws, 0.06, TiInterpolation::Linear),
                lookup(&v2, d, ws, 0.06, TiInterpolation::Linear)
            );
        }
    }
}

#[test]
fn holds_edges_outside_the_axes() {
    let table = YawTable::from_path(FIXTURE).unwrap();
    let node = |i, j| table.node(i, j, 0).unwrap().0.to_vec();
    // Speed below and above; TI far outside its single node.
    assert_eq!(
        lookup(&table, 270.0, 0.0, 0.0, TiInterpolation::Linear).0,
        node(1, 0)
    );
    assert_eq!(
        lookup(&table, 270.0, 30.0, 0.5, TiInterpolation::Nearest).0,
        node(1, 1)
    );
    // Outside the 260…280° sector, the angularly nearer edge: 250° → 260°, 300° → 280°; the
    // two meet opposite the sector's middle, at 90°: 100° is 160° from 260° (and 180° from 280°),
    // 80° is 160° from 280°, whatever multiple of 360° it is given as.
    assert_eq!(
        lookup(&table, 250.0, 6.0, 0.06, TiInterpolation::Linear).0,
        node(0, 0)
    );
    assert_eq!(
        lookup(&table, 300.0, 6.0, 0.06, TiInterpolation::Linear).0,
        node(2, 0)
    );
    assert_eq!(
        lookup(&table, 100.0, 6.0, 0.06, TiInterpolation::Linear).0,
        node(0, 0)
    );
    assert_eq!(
        lookup(&table, 80.0 + 360.0, 6.0, 0.06, TiInterpolation::Linear).0,
        node(2, 0)
    );
}

#[test]
fn ti_nearest_and_linear() {
    let table = table_file(vec![270.0], vec![8.0], vec![0.06, 0.10], 2)
        .validate()
        .unwrap();
    let lo = table.node(0, 0, 0).unwrap().0.to_vec();
    let hi = table.node(0, 0, 1).unwrap().0.to_vec();
    assert_eq!(
        lookup(&table, 0.0, 8.0, 0.079, TiInterpolation::Nearest).0,
        lo
    );
    assert_eq!(
        lookup(&table, 0.0, 8.0, 0.081, TiInterpolation::Nearest).0,
        hi
    );
    let (mid, _) = lookup(&table, 0.0, 8.0, 0.08, TiInterpolation::Linear);
    for ((m, l), h) in mid.iter().zip(&lo).zip(&hi) {
        assert!((m - 0.5 * (l + h)).abs() < 1e-12);
    }
}

#[test]
fn selects_turbines_by_name() {
    let table = YawTable::from_path(FIXTURE).unwrap();
    let swapped = table.select_turbines(&["T2", "T1"]).unwrap();
    let (a, _) = lookup(&table, 271.0, 7.0, 0.06, TiInterpolation::Linear);
    let (b, _) = lookup(&swapped, 271.0, 7.0, 0.06, TiInterpolation::Linear);
    assert_eq!((a[0], a[1]), (b[1], b[0]));
    match table.select_turbines(&["T1", "T9"]) {
        Err(TableError::MissingTurbine { name, .. }) => assert_eq!(name, "T9"),
        other => panic!("expected MissingTurbine, got {other:?}"),
    }
}

fn rejects(file: YawTableFile, check: impl Fn(&TableError) -> bool) {
    let err = file.validate().unwrap_err();
    assert!(check(&err), "unexpected error: {err}");
}

#[test]
fn rejects_bad_tables() {
    let good = || table_file(vec![260.0, 270.0], vec![6.0, 8.0], vec![0.06], 2);
    let mut f = good();
    f.wind_speeds_mps = vec![8.0, 6.0];
    rejects(f, |e| {
        matches!(
            e,
            TableError::NonMonotoneAxis {
                axis: "wind_speeds_mps",
                index: 1,
                ..
            }
        )
    });
    let mut f = good();
    f.wind_directions_deg = vec![270.0, 270.0];
    rejects(f, |e| {
        matches!(
            e,
            TableError::NonMonotoneAxis {
                axis: "wind_directions_deg",
                ..
            }
        )
    });
    let mut f = good();
    f.wind_directions_deg = vec![260.0, 360.0];
    rejects(
        f,
        |e| matches!(e, TableError::OutOfRange { field, .. } if field == "wind_directions_deg[1]"),
    );
    let mut f = good();
    f.turbulence_intensities = vec![];
    rejects(f, |e| {
        matches!(
            e,
            TableError::EmptyAxis {
                axis: "turbulence_intensities"
            }
        )
    });
    let mut f = good();
    f.yaw_deg[1][0][0].pop();
    rejects(
        f,
        |e| matches!(e, TableError::ShapeMismatch { field, expected: 2, found: 1 } if field == "yaw_deg[1][0][0]"),
    );
    let mut f = good();
    f.wake_centre_m.pop();
    rejects(
        f,
        |e| matches!(e, TableError::ShapeMismatch { field, .. } if field == "wake_centre_m"),
    );
    let mut f = good();
    f.turbine_names.pop();
    rejects(f, |e| matches!(e, TableError::ShapeMismatch { .. }));
    let mut f = good();
    f.yaw_deg[0][1][0][1] = f64::NAN;
    rejects(
        f,
        |e| matches!(e, TableError::NonFinite { field, .. } if field == "yaw_deg[0][1][0][1]"),
    );
    let mut f = good();
    f.farm_power_w[0][0][0] = f64::INFINITY;
    rejects(f, |e| matches!(e, TableError::NonFinite { .. }));
    let mut f = good();
    f.turbine_names = vec!["A".into(), "A".into()];
    rejects(
        f,
        |e| matches!(e, TableError::DuplicateTurbine { name } if name == "A"),
    );
    let mut f = good();
    f.format = "floris".into();
    rejects(f, |e| matches!(e, TableError::WrongFormat { .. }));
    let mut f = good();
    f.version = 3;
    rejects(f, |e| matches!(e, TableError::WrongVersion { found: 3 }));
    let mut f = good();
    f.version = 2;
    f.direction_std_deg = -1.0;
    rejects(
        f,
        |e| matches!(e, TableError::OutOfRange { field, .. } if field == "direction_std_deg"),
    );
    let mut f = good();
    f.continuity_tolerance_pct = Some(f64::NAN);
    rejects(
        f,
        |e| matches!(e, TableError::NonFinite { field, .. } if field == "continuity_tolerance_pct"),
    );
    let mut f = good();
    f.node_method = Some(vec![vec![vec!["serial-refine".into()]; 2]; 1]);
    rejects(
        f,
        |e| matches!(e, TableError::ShapeMismatch { field, expected: 2, found: 1 } if field == "node_method"),
    );
    let mut f = good();
    f.wake_centre_distance_m = 0.0;
    rejects(f, |e| matches!(e, TableError::OutOfRange { .. }));
}

#[test]
fn rejects_malformed_json() {
    let text = std::fs::read_to_string(FIXTURE).unwrap();
    let missing = text.replace("\"wake_centre_distance_m\": 534.9,", "");
    assert!(matches!(
        YawTable::from_json_str(&missing),
        Err(TableError::Json(_))
    ));
    let wrong_type = text.replace("534.9", "\"far\"");
    assert!(matches!(
        YawTable::from_json_str(&wrong_type),
        Err(TableError::Json(_))
    ));
    assert!(matches!(
        YawTable::from_path("/nonexistent/table.json"),
        Err(TableError::Io { .. })
    ));
}

#[test]
fn sector_and_circle_detection() {
    let periodic = |d: Vec<f64>| {
        table_file(d, vec![8.0], vec![0.06], 1)
            .validate()
            .unwrap()
            .directions_periodic()
    };
    assert!(periodic(full_circle(5.0)));
    assert!(periodic(vec![10.0, 130.0, 250.0]));
    assert!(!periodic(vec![255.0, 260.0, 285.0]));
    assert!(!periodic(vec![270.0]));
}

proptest! {
    /// The file is the contract with floris-core (docs/yaw-table-format.md): a float written in
    /// shortest round-trip form reads back with its bits, whatever other crates of a build ask
    /// of serde_json (farm-controller asks for exact float parsing itself). Tried on values of
    /// every magnitude, where a parser's fast path rounds wrong.
    #[test]
    fn every_float_of_a_table_file_reads_back_bit_for_bit(
        values in prop::collection::vec(
            any::<f64>().prop_filter("finite", |v| v.is_finite()),
            8,
        ),
    ) {
        let mut file = table_file(vec![270.0], vec![8.0], vec![0.06], 4);
        file.yaw_deg[0][0][0] = values[..4].to_vec();
        file.wake_centre_m[0][0][0] = values[4..].to_vec();
        let text = serde_json::to_string(&file).unwrap();
        let table = YawTable::from_json_str(&text).unwrap();
        let (yaw, centre) = table.node(0, 0, 0).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(yaw), bits(&values[..4]));
        prop_assert_eq!(bits(centre), bits(&values[4..]));
    }
}
