//! `wakesteer serve` on the 9-turbine study (configs/3x3.toml), driven by clients that behave
//! as ROSCO's `zmq_client.c` (a new REQ socket per exchange, 357-byte NUL-padded requests):
//! every turbine gets the study's feedforward as ROSCO's yaw offset one update late, bad
//! messages get the defaults, the server ends on every turbine's last call, and the log holds
//! what was sent. Prints the exchange latency (client round trip and server handling).

mod common;
mod serve_support;

use std::time::Instant;

use rosco_link::{Reply, Request, client};
use wakesteer::config::StudyConfig;

/// A request of turbine `id` facing west (compass heading −90°) with the wind on its nose.
fn request(id: usize, i_status: f64, time_s: f64) -> Request {
    let mut v = [0.0; 17];
    v[0] = id as f64;
    v[1] = i_status;
    v[2] = time_s;
    v[4] = 2.0e6 + 1e5 * id as f64;
    v[8] = -90.0;
    v[10] = 8.0;
    Request::from_values(v)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[test]
fn serves_the_3x3_feedforward_to_rosco_format_clients() {
    let dir = common::empty_dir("serve-3x3");
    let log = dir.join("exchanges.csv");
    let serve_support::Serve {
        child: server,
        endpoint,
        stderr: stderr_rest,
    } = serve_support::spawn(common::BIN, common::STUDY, "ff", &log);

    let study = StudyConfig::from_path(common::STUDY).unwrap();
    let optimum = wakesteer::feedforward::optimum(&study).unwrap();
    let c = &study.controller;
    let n = study.case.farm.len();
    assert_eq!(n, 9);
    // ROSCO's sign: NacHeadingTarget = WindDir + offset, so offset = −yaw (compass headings).
    let expected: Vec<f64> = optimum
        .yaw_deg
        .iter()
        .map(|y| -y.clamp(c.yaw_min_deg, c.yaw_max_deg))
        .collect();
    assert!(expected.iter().any(|&o| o.abs() > 5.0), "{expected:?}");

    let steps = 40;
    let mut round_trip_us = Vec::new();
    let mut received = Vec::new();
    for step in 0..steps {
        let time_s = step as f64;
        for id in 1..=n {
            let started = Instant::now();
            let (reply, raw) =
                client::exchange(&endpoint, &request(id, 1.0, time_s), 5000).expect("exchange");
            round_trip_us.push(started.elapsed().as_secs_f64() * 1e6);
            assert!(raw.len() <= 357 && raw.last() == Some(&0), "{raw:?}");
            let want = if step == 0 { 0.0 } else { expected[id - 1] };
            assert!(
                (reply.yaw_offset_deg() - want).abs() < 1e-5,
                "T{id} at {time_s} s: offset {} vs {want}",
                reply.yaw_offset_deg()
            );
            assert_eq!(&reply.values[5..], &[1.0, 1.0, 1.0]);
            received.push(reply.yaw_offset_deg());
        }
        if step == 10 {
            // Garbage, an unknown ID and a NaN heading: the defaults, and the farm goes on.
            let mut nan = request(4, 1.0, time_s);
            nan.nac_heading_deg = f64::NAN;
            for bad in [request(10, 1.0, time_s), request(0, 1.0, time_s), nan] {
                let (reply, _) = client::exchange(&endpoint, &bad, 5000).expect("exchange");
                assert_eq!(reply, Reply::default());
            }
        }
    }
    for id in 1..=n {
        client::exchange(&endpoint, &request(id, -1.0, steps as f64), 5000).expect("last call");
    }
    let out = server.wait_with_output().expect("server exit");
    let err = stderr_rest.join().unwrap();
    assert!(out.status.success(), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.matches("replied with the defaults").count(), 3, "{err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    assert_eq!(summary["stop"], "all turbines sent iStatus -1");
    assert_eq!(summary["rejected"], 2);
    assert_eq!(summary["exchanges"], (steps * n + 3 + n) as u64);
    let handling_p99 = summary["handling_p99_us"].as_f64().unwrap();
    let handling_median = summary["handling_median_us"].as_f64().unwrap();
    for (k, t) in summary["turbines"].as_array().unwrap().iter().enumerate() {
        let power = t["mean_gen_power_w"].as_f64().unwrap();
        assert!((power - (2.0e6 + 1e5 * (k + 1) as f64)).abs() < 1.0, "{t}");
        assert!((t["last_yaw_offset_deg"].as_f64().unwrap() - expected[k]).abs() < 1e-5);
    }

    // The log: one row per exchange, the offsets the clients received, in order.
    let mut reader = csv::Reader::from_path(&log).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name| headers.iter().position(|h| h == name).unwrap();
    let (id_col, offset_col, err_col) = (col("zmq_id"), col("yaw_offset_deg"), col("error"));
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), steps * n + 3 + n);
    let logged: Vec<f64> = rows
        .iter()
        .filter(|r| r[err_col].is_empty() && r[id_col].parse::<f64>().is_ok_and(|i| i >= 1.0))
        .map(|r| r[offset_col].parse().unwrap())
        .take(steps * n)
        .collect();
    assert_eq!(logged.len(), received.len());
    for (l, r) in logged.iter().zip(&received) {
        assert!((l - r).abs() < 1e-5, "log {l} vs received {r}");
    }

    round_trip_us.sort_by(f64::total_cmp);
    eprintln!(
        "9-turbine exchange latency over {} requests: client round trip (new REQ socket each, as \
         ROSCO) median {:.0} us, p99 {:.0} us; server handling median {:.1} us, p99 {:.1} us",
        round_trip_us.len(),
        quantile(&round_trip_us, 0.5),
        quantile(&round_trip_us, 0.99),
        handling_median,
        handling_p99
    );
    // The bound is on the reply (handling); the median must meet it on any machine.
    assert!(
        handling_median < 1000.0,
        "handling median {handling_median} us"
    );
}

/// The CLI does not exit on traffic — a two-frame request (libzmq's REP cannot reply before the
/// whole request is read, which once ended `serve` with exit 1) gets the default reply and a
/// line on stderr, and the next client is served — and SIGTERM ends it cleanly: exit 0, the
/// summary printed, the log flushed.
#[cfg(unix)]
#[test]
fn multi_frame_requests_are_answered_and_sigterm_ends_cleanly() {
    let dir = common::empty_dir("serve-sigterm");
    let log = dir.join("exchanges.csv");
    let serve_support::Serve {
        child: server,
        endpoint,
        stderr: stderr_rest,
    } = serve_support::spawn(common::BIN, common::STUDY, "bl", &log);

    let context = zmq::Context::new();
    let req = context.socket(zmq::REQ).unwrap();
    req.set_rcvtimeo(5000).unwrap();
    req.connect(&endpoint).unwrap();
    let good = request(1, 1.0, 0.0).to_client_bytes();
    req.send_multipart([&good, &good], 0).unwrap();
    let mut buf = [0u8; rosco_link::CLIENT_BUFFER_BYTES];
    let n = req
        .recv_into(&mut buf, 0)
        .expect("a reply to the two-frame request");
    assert_eq!(&buf[..n], Reply::default().to_bytes().as_bytes());
    let (reply, _) = client::exchange(&endpoint, &request(1, 1.0, 0.0), 5000).expect("served");
    assert_eq!(reply, Reply::default());

    let status = std::process::Command::new("kill")
        .args(["-TERM", &server.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = server.wait_with_output().expect("server exit");
    let err = stderr_rest.join().unwrap();
    assert!(out.status.success(), "{:?}, stderr: {err}", out.status);
    assert!(err.contains("message has 2 frames, expected 1"), "{err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    assert_eq!(summary["stop"], "signal");
    assert_eq!(summary["exchanges"], 2);
    let rows = csv::Reader::from_path(&log).unwrap().records().count();
    assert_eq!(rows, 2);
}

/// `--mode ffa` runs the model-adaptive feedforward on floris-core behind the link: without
/// estimates it keeps the model's values (offset 0, gain 1) and re-optimises at the front row's
/// measured direction, so the turbines get FF's optimum (the brute force with tied rows at
/// 270°) as ROSCO's offsets after its first update; `--scans` is refused for it (and for
/// `ffa_fb`) by name.
#[test]
fn serves_the_adaptive_feedforward_on_the_models_values_without_estimates() {
    let dir = common::empty_dir("serve-ffa");
    let log = dir.join("exchanges.csv");
    let serve_support::Serve {
        child: server,
        endpoint,
        stderr: stderr_rest,
    } = serve_support::spawn(common::BIN, common::STUDY, "ffa", &log);
    let study = StudyConfig::from_path(common::STUDY).unwrap();
    let optimum = wakesteer::feedforward::optimum(&study).unwrap();
    let n = study.case.farm.len();
    let steps = 4;
    let mut last = vec![f64::NAN; n];
    for step in 0..steps {
        for id in 1..=n {
            let (reply, _) = client::exchange(&endpoint, &request(id, 1.0, step as f64), 30_000)
                .expect("exchange");
            last[id - 1] = reply.yaw_offset_deg();
        }
    }
    for id in 1..=n {
        client::exchange(&endpoint, &request(id, -1.0, steps as f64), 30_000).expect("last call");
    }
    let out = server.wait_with_output().expect("server exit");
    let err = stderr_rest.join().unwrap();
    assert!(out.status.success(), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for (k, (offset, yaw)) in last.iter().zip(&optimum.yaw_deg).enumerate() {
        assert!(
            (offset + yaw).abs() < 1e-5,
            "T{}: offset {offset} vs yaw {yaw}",
            k + 1
        );
    }

    // FFA+FB (`ffa_fb`) likewise: the PI takes the same flow-frame estimates.
    for mode in ["ffa", "ffa_fb"] {
        let refused = std::process::Command::new(common::BIN)
            .args([
                "serve",
                common::STUDY,
                "--zmq",
                "tcp://127.0.0.1:0",
                "--mode",
                mode,
            ])
            .args(["--scans", "tcp://127.0.0.1:0"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{text}");
        assert!(
            text.contains(&format!("--mode {mode} ")) && text.contains("--scans"),
            "{text}"
        );
    }
}
