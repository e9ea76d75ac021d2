//! `wakesteer serve --scans`: the simulator's raw lidar scans, sent over the scan socket as a
//! farm's lidars would send them (docs/rosco.md, "Raw lidar scans"), give the same wake-centre
//! estimates, bit for bit, as the study's estimator on the same scans — so a real farm's lidars
//! drive the feedback through the code the study tests.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use rosco_link::{Request, ScanMessage, client};
use wake_dyn_sim::Simulation;
use wakesteer::closed_loop::sim_config;
use wakesteer::config::StudyConfig;
use wakesteer::estimator::WakeEstimator;

const ROW: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/rosco-1x3.toml");

/// What the study's estimator gave for one scan.
#[derive(Debug, Clone, Copy)]
struct Estimated {
    turbine: usize,
    time_s: f64,
    single_m: Option<f64>,
    estimate_m: Option<f64>,
}

/// A request of turbine `id` at `time_s` facing west with the wind on its nose.
fn request(id: usize, i_status: f64, time_s: f64) -> Request {
    let mut v = [0.0; 17];
    v[0] = id as f64;
    v[1] = i_status;
    v[2] = time_s;
    v[8] = -90.0;
    v[10] = 8.0;
    Request::from_values(v)
}

/// The scan log's cell as a number (`None` for an empty cell), parsed as written.
fn cell(text: &str) -> Option<f64> {
    (!text.is_empty()).then(|| text.parse().unwrap())
}

fn same_bits(a: Option<f64>, b: Option<f64>) -> bool {
    a.map(f64::to_bits) == b.map(f64::to_bits)
}

#[test]
fn scans_over_the_socket_give_the_studys_estimates_bit_for_bit() {
    let dir = common::empty_dir("serve-scans");
    let study = StudyConfig::from_path(ROW).unwrap();
    // A gains file for the feedback mode (the paper's plant, fast).
    let design = Command::new(common::BIN)
        .args(["design", ROW, "--plant", "seed"])
        .args(["--seed-data", common::SEED_DATA, "--design", common::DESIGN])
        .arg("--out")
        .arg(&dir)
        .arg("--json")
        .output()
        .unwrap();
    assert!(design.status.success(), "{}", common::stderr(&design));

    // The study's plant open loop at the feedforward optimum, turbulent, and its estimator fed
    // as `wakesteer sim` feeds it: the set-point is the model's wake centre (what `serve
    // --mode ff_fb` holds), the reference the mean direction (the flow frame's fallback only).
    let optimum = wakesteer::feedforward::optimum(&study).unwrap();
    let mut config = sim_config(&study).unwrap();
    config.initial_yaw_deg = Some(optimum.yaw_deg.clone());
    let mut sim = Simulation::new(config, study.seed).unwrap();
    // serve has no wake model, so no upstream background (docs/lidar-fit.md).
    let mut estimator = WakeEstimator::new(&sim, &study)
        .unwrap()
        .without_background();
    let n = sim.farm().len();
    let mean_deg = study.flow().wind_direction_deg;
    let (mut messages, mut expected) = (Vec::new(), Vec::new());
    for _ in 0..400 {
        sim.step(1.0, &optimum.yaw_deg).unwrap();
        for k in 0..n {
            let m = sim.measurements();
            let (Some(lidar), Some(scan)) = (sim.lidar(k), m.lidars.get(k)) else {
                continue;
            };
            if !scan.fresh {
                continue;
            }
            let t = &m.turbines[k];
            // Compass headings: the simulator's meteorological directions as they are.
            messages.push(
                ScanMessage {
                    zmq_id: (k + 1) as f64,
                    time_s: m.time_s,
                    nac_heading_deg: t.nacelle_direction_deg,
                    wind_dir_deg: t.local_wind_direction_deg,
                    points_m: lidar
                        .focus_points_lidar_m()
                        .iter()
                        .map(|p| [p.x, p.y, p.z])
                        .collect(),
                    vlos_mps: scan.vlos_mps.clone(),
                }
                .to_bytes(),
            );
            let time_s = m.time_s;
            let single_m = estimator
                .update(&sim, k, mean_deg, optimum.wake_centre_m[k])
                .unwrap();
            expected.push(Estimated {
                turbine: k,
                time_s,
                single_m,
                estimate_m: estimator.estimate_m(k),
            });
        }
    }
    let valid = expected.iter().filter(|e| e.single_m.is_some()).count();
    assert!(
        valid * 2 > expected.len(),
        "{valid} of {} scans gave an estimate",
        expected.len()
    );

    let log = dir.join("scans.csv");
    let mut server = Command::new(common::BIN)
        .args([
            "serve",
            ROW,
            "--mode",
            "ff_fb",
            "--timeout-s",
            "3",
            "--json",
        ])
        .args(["--zmq", "tcp://127.0.0.1:0", "--scans", "tcp://127.0.0.1:0"])
        .arg("--gains")
        .arg(dir.join("gains.json"))
        .arg("--scan-log")
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(server.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let endpoints = line.split("listening on ").nth(1).expect(&line).trim();
    let (rep, scans) = endpoints.split_once(", scans on ").expect(&line);
    // One round of requests, so the controller has stepped (and holds its set-points) before
    // the first scan; the server then takes the scans in order and stops on the silence.
    for id in 1..=n {
        client::exchange(rep, &request(id, 0.0, 0.0), 5000).unwrap();
    }
    let context = zmq::Context::new();
    let push = context.socket(zmq::PUSH).unwrap();
    push.set_linger(5000).unwrap();
    push.connect(scans).unwrap();
    for m in &messages {
        push.send(m, 0).unwrap();
    }
    drop(push);
    let out = server.wait_with_output().unwrap();
    assert!(out.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["scans"], expected.len(), "{summary}");
    assert_eq!(summary["scans_refused"], 0, "{summary}");

    let mut reader = csv::Reader::from_path(&log).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), expected.len());
    for (row, e) in rows.iter().zip(&expected) {
        assert_eq!(row[1].parse::<usize>().unwrap(), e.turbine + 1);
        assert_eq!(cell(&row[2]).unwrap().to_bits(), e.time_s.to_bits());
        assert!(
            same_bits(cell(&row[3]), e.single_m) && same_bits(cell(&row[4]), e.estimate_m),
            "T{} at {} s: serve {:?} / {:?}, study {:?} / {:?}",
            e.turbine + 1,
            e.time_s,
            cell(&row[3]),
            cell(&row[4]),
            e.single_m,
            e.estimate_m
        );
        // The set-point the serve estimator was fed is the controller's: the model's.
        assert_eq!(
            cell(&row[6]).unwrap().to_bits(),
            optimum.wake_centre_m[e.turbine].to_bits()
        );
    }
}
