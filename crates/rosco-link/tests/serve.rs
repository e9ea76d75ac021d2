//! The server over real sockets: ROSCO-format clients on the REP socket, wake-centre estimates
//! on the PULL socket driving the feedback, raw garbage answered with the defaults, hostile
//! clients on every socket (requests, estimates, raw scans) that never stop it, and the stops on
//! silence and on the flag.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use farm_controller::ControllerConfig;
use rosco_link::serve::MAX_FRAME_BYTES;
use rosco_link::{
    CLIENT_BUFFER_BYTES, Event, HeadingConvention, Link, LinkConfig, LinkError, Reply, Request,
    ScanMessage, ServeOptions, Server, StopReason, client,
};

fn link() -> Link {
    let config = ControllerConfig::from_toml_str(
        r#"
        ts_s = 1.0
        mode = "feedforward_feedback"
        turbine_names = ["T1", "T2"]
        [feedforward]
        source = "fixed"
        yaw_deg = [20.0, 0.0]
        wake_centre_m = [-30.0, 0.0]
        [feedback]
        kp_deg_per_m = 0.1
        ki_deg_per_m_s = 0.01
        dropout_timeout_s = 3.0
        [actuator]
        yaw_min_deg = -30.0
        yaw_max_deg = 30.0
        rate_deg_s = 0.3
        "#,
    )
    .unwrap();
    Link::new(
        config,
        None,
        LinkConfig {
            convention: HeadingConvention::Compass,
            turbulence_intensity: 0.06,
        },
    )
    .unwrap()
}

fn request(id: usize, i_status: f64, time_s: f64) -> Request {
    let mut v = [0.0; 17];
    v[0] = id as f64;
    v[1] = i_status;
    v[2] = time_s;
    v[8] = -90.0;
    v[10] = 8.0;
    Request::from_values(v)
}

#[test]
fn estimates_over_pull_steer_the_reply_and_garbage_gets_defaults() {
    let server = Server::bind(ServeOptions {
        zmq: "tcp://127.0.0.1:0".into(),
        estimates: Some("tcp://127.0.0.1:0".into()),
        scans: None,
        timeout_s: 20.0,
        stop: None,
    })
    .unwrap();
    let rep = server.endpoint().unwrap();
    let pull = server.estimates_endpoint().unwrap();
    let handle = std::thread::spawn(move || {
        let mut link = link();
        let mut estimates = 0;
        let stop = server
            .serve(&mut link, |e| {
                if let Event::Estimate(Ok(_)) = e {
                    estimates += 1;
                }
            })
            .unwrap();
        (stop, estimates)
    });
    let context = zmq::Context::new();
    let push = context.socket(zmq::PUSH).unwrap();
    push.connect(&pull).unwrap();

    let offsets = |t: f64| -> Vec<f64> {
        (1..=2)
            .map(|id| {
                let (reply, _) = client::exchange(&rep, &request(id, 1.0, t), 5000).unwrap();
                reply.yaw_offset_deg()
            })
            .collect()
    };
    offsets(0.0);
    assert_eq!(offsets(1.0), vec![-20.0, 0.0]);
    // T1's wake 10 m beyond its set-point toward −y': the feedback lowers its yaw, so the
    // (negated) offset rises above −20° (bumpless start: by Ki·Ts·e = 0.1° a step).
    push.send("1,1.5,-40.0", 0).unwrap();
    std::thread::sleep(Duration::from_millis(200));
    offsets(2.0);
    let tracking = offsets(3.0);
    assert!(tracking[0] > -20.0 + 0.05, "{tracking:?}");
    assert_eq!(tracking[1], 0.0);

    // Raw garbage and an oversized message on the REP socket: the default reply, exactly.
    for bytes in [vec![0xffu8; 10], vec![b'1'; 10_000], b"1,2,3".to_vec()] {
        let req = context.socket(zmq::REQ).unwrap();
        req.connect(&rep).unwrap();
        req.send(bytes, 0).unwrap();
        let mut buf = [0u8; CLIENT_BUFFER_BYTES];
        let n = req.recv_into(&mut buf, 0).unwrap();
        assert_eq!(&buf[..n], Reply::default().to_bytes().as_bytes());
    }
    // Bad estimates are refused, not fatal.
    push.send("9,1,1", 0).unwrap();
    push.send("garbage", 0).unwrap();

    for id in 1..=2 {
        client::exchange(&rep, &request(id, -1.0, 4.0), 5000).unwrap();
    }
    let (stop, estimates) = handle.join().unwrap();
    assert_eq!(stop, StopReason::AllFinished);
    assert_eq!(estimates, 1);
}

#[test]
fn stops_after_the_timeout_of_silence() {
    let server = Server::bind(ServeOptions {
        zmq: "tcp://127.0.0.1:0".into(),
        estimates: None,
        scans: None,
        timeout_s: 0.3,
        stop: None,
    })
    .unwrap();
    let started = Instant::now();
    let stop = server.serve(&mut link(), |_| {}).unwrap();
    assert_eq!(stop, StopReason::Timeout);
    let waited = started.elapsed().as_secs_f64();
    assert!((0.3..2.0).contains(&waited), "{waited} s");
}

#[test]
fn a_taken_endpoint_is_an_error_naming_it() {
    let first = Server::bind(ServeOptions {
        zmq: "tcp://127.0.0.1:0".into(),
        estimates: None,
        scans: None,
        timeout_s: 1.0,
        stop: None,
    })
    .unwrap();
    let endpoint = first.endpoint().unwrap();
    let err = Server::bind(ServeOptions {
        zmq: endpoint.clone(),
        estimates: None,
        scans: None,
        timeout_s: 1.0,
        stop: None,
    })
    .unwrap_err();
    assert!(err.to_string().contains(&endpoint), "{err}");
}

/// What the server thread saw, sent to the test thread as it happens.
#[derive(Debug)]
enum Seen {
    /// A request's time (if it could be read), its error (if it was refused), and the time
    /// of the step its reply comes from (NaN: none).
    Exchange(Option<f64>, Option<LinkError>, f64),
    /// An estimate, taken or refused.
    Estimate(Result<(), LinkError>),
    /// A scan, estimated or refused.
    Scan(Result<(), LinkError>),
}

/// The link of [`link`] taking raw scans (lidar-fit's estimator for a 178.3 m rotor).
fn scan_link() -> Link {
    let estimator = lidar_fit::EstimatorConfig {
        fit: lidar_fit::FitConfig::for_rotor(178.3),
        rule: lidar_fit::CentreRule::Tracking,
        frame: lidar_fit::Frame::Flow,
        scan_period_s: 1.0,
        flow_time_constant_s: 120.0,
        min_deficit_fraction: 0.25,
        averaging_scans: 30,
    };
    link().with_scans(&[estimator; 2]).unwrap()
}

/// A scan of T1 at `time_s`: 49 points across a Gaussian wake 3 D downstream.
fn scan(time_s: f64) -> ScanMessage {
    let d = 178.3;
    let points_m: Vec<[f64; 3]> = (-24..=24)
        .map(|i| [3.0 * d, i as f64 * d / 12.0, 0.0])
        .collect();
    let vlos_mps = points_m
        .iter()
        .map(|p| {
            let u = 8.0 - 4.0 * (-0.5 * ((p[1] + 30.0) / 60.0f64).powi(2)).exp();
            u * p[0] / (p[0] * p[0] + p[1] * p[1]).sqrt()
        })
        .collect();
    ScanMessage {
        zmq_id: 1.0,
        time_s,
        nac_heading_deg: 270.0,
        wind_dir_deg: 270.0,
        points_m,
        vlos_mps,
    }
}

/// Scans a farm network can carry that the estimator must refuse (after the first step), at
/// `time_s` where not named otherwise.
fn hostile_scans(time_s: f64) -> Vec<(&'static str, Vec<u8>)> {
    let bytes = |f: &dyn Fn(&mut ScanMessage)| {
        let mut s = scan(time_s);
        f(&mut s);
        s.to_bytes()
    };
    let mut count = scan(time_s).to_bytes();
    count[40..48].copy_from_slice(&u64::MAX.to_le_bytes());
    let mut short = scan(time_s).to_bytes();
    short.truncate(short.len() - 5);
    vec![
        ("a scan cut short", short),
        ("a scan of u64::MAX points", count),
        ("a scan of ID 3", bytes(&|s| s.zmq_id = 3.0)),
        ("a scan of ID NaN", bytes(&|s| s.zmq_id = f64::NAN)),
        ("a scan at NaN", bytes(&|s| s.time_s = f64::NAN)),
        ("a scan at inf", bytes(&|s| s.time_s = f64::INFINITY)),
        ("a scan at 1e300 s", bytes(&|s| s.time_s = 1e300)),
        ("a scan before the last", bytes(&|s| s.time_s = 1.0)),
        (
            "a scan with an infinite point",
            bytes(&|s| s.points_m[3][0] = f64::INFINITY),
        ),
        (
            "a scan with a point at the lidar",
            bytes(&|s| s.points_m[3] = [0.0; 3]),
        ),
    ]
}

/// One hostile message: what it is, its frames, and whether the server reads it (a frame over
/// `MAX_FRAME_BYTES` makes libzmq drop the peer before the server sees anything).
struct Hostile {
    what: &'static str,
    frames: Vec<Vec<u8>>,
    read: bool,
}

/// Everything a farm network can carry that is not a good request or estimate. The requests
/// are T1's at `time_s` (where its clock is), wrong only in what is named.
fn hostile_messages(time_s: f64) -> Vec<Hostile> {
    let good = || request(1, 1.0, time_s).to_client_bytes();
    let with = |field: usize, value: f64| {
        let mut v = request(1, 1.0, time_s).values();
        v[field] = value;
        Request::from_values(v).to_client_bytes()
    };
    let values = |n: usize| vec!["1.0"; n].join(",").into_bytes();
    let big = MAX_FRAME_BYTES as usize + 1;
    let one = |what, frame: Vec<u8>| Hostile {
        what,
        frames: vec![frame],
        read: true,
    };
    vec![
        one("empty frame", Vec::new()),
        one("non-UTF-8", vec![0xff, 0xfe, b'1', b',', 0x80]),
        one("16 values", values(16)),
        one("18 values", values(18)),
        one("2 values", values(2)),
        one("4 values", values(4)),
        one("NaN heading", with(8, f64::NAN)),
        one("infinite wind speed", with(10, f64::INFINITY)),
        one("-inf time", with(2, f64::NEG_INFINITY)),
        one("NaN time", with(2, f64::NAN)),
        one("time 1e300 s", with(2, 1e300)),
        one("time -1e300 s", with(2, -1e300)),
        one("a time 30 s back", with(2, time_s - 30.0)),
        one("a time 30 s ahead", with(2, time_s + 30.0)),
        one("NaN status", with(1, f64::NAN)),
        one("text nan", b"nan,nan,nan".to_vec()),
        one("unknown ID 3", with(0, 3.0)),
        one("ID 0", with(0, 0.0)),
        one("ID -1", with(0, -1.0)),
        one("ID 1.5", with(0, 1.5)),
        one("ID 1e300", with(0, 1e300)),
        one("ID NaN", with(0, f64::NAN)),
        one("ID inf", with(0, f64::INFINITY)),
        one("estimate of ID 9", b"9,1,1".to_vec()),
        one("estimate at NaN", b"1,nan,5".to_vec()),
        one("NUL only", vec![0; CLIENT_BUFFER_BYTES]),
        one("60 KiB of digits", vec![b'1'; 60 * 1024]),
        Hostile {
            what: "two good frames",
            frames: vec![good(), good()],
            read: true,
        },
        Hostile {
            what: "two empty frames",
            frames: vec![Vec::new(), Vec::new()],
            read: true,
        },
        Hostile {
            what: "three frames",
            frames: vec![good(), Vec::new(), vec![0xff; 7]],
            read: true,
        },
        Hostile {
            what: "a frame over the bound",
            frames: vec![vec![b'1'; big]],
            read: false,
        },
        Hostile {
            what: "a good frame, then one over the bound",
            frames: vec![good(), vec![0; big]],
            read: false,
        },
    ]
}

/// A fresh ROSCO-format exchange (turbine `id` at `time_s`) is answered within 1 s with 8
/// finite values.
fn fresh_request_is_served(rep: &str, id: usize, time_s: f64, after: &str) {
    let started = Instant::now();
    let (reply, raw) = client::exchange(rep, &request(id, 1.0, time_s), 1000)
        .unwrap_or_else(|e| panic!("after {after}: no reply within 1 s ({e})"));
    let waited = started.elapsed();
    assert!(waited < Duration::from_secs(1), "after {after}: {waited:?}");
    assert!(raw.len() <= CLIENT_BUFFER_BYTES && raw.last() == Some(&0));
    assert!(reply.values.iter().all(|v| v.is_finite()), "{reply:?}");
}

/// A fresh round, T1 then T2 at `time_s`: each served (above) and taken, its reply from the
/// farm's step at `step_s` (the last fresh round's; NaN: none), so that nothing sent since
/// moved the farm's clock or stopped its steps.
fn fresh_round_is_served(
    rep: &str,
    seen: &mpsc::Receiver<Seen>,
    time_s: f64,
    step_s: f64,
    after: &str,
) {
    for id in 1..=2 {
        fresh_request_is_served(rep, id, time_s, after);
        match seen.recv_timeout(Duration::from_millis(1000)) {
            Ok(Seen::Exchange(Some(t), None, command_s))
                if t == time_s
                    && (command_s == step_s || command_s.is_nan() && step_s.is_nan()) => {}
            other => panic!("after {after}: T{id} at {time_s} s (step at {step_s} s): {other:?}"),
        }
    }
}

#[test]
fn hostile_clients_on_every_socket_never_stop_the_server() {
    let server = Server::bind(ServeOptions {
        zmq: "tcp://127.0.0.1:0".into(),
        estimates: Some("tcp://127.0.0.1:0".into()),
        scans: Some("tcp://127.0.0.1:0".into()),
        timeout_s: 20.0,
        stop: None,
    })
    .unwrap();
    let rep = server.endpoint().unwrap();
    let pull = server.estimates_endpoint().unwrap();
    let scans = server.scans_endpoint().unwrap();
    let (seen_tx, seen) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        let mut link = scan_link();
        server.serve(&mut link, |e| {
            let seen = match e {
                Event::Exchange { exchange, .. } => {
                    if exchange.request.map(|r| r.gen_power_w) == Some(BUSY_W) {
                        // Busy long enough for a client to send its request and vanish.
                        std::thread::sleep(Duration::from_millis(300));
                    }
                    Seen::Exchange(
                        exchange.request.map(|r| r.time_s),
                        exchange.error.clone(),
                        exchange.command_time_s,
                    )
                }
                Event::Estimate(taken) => {
                    Seen::Estimate(taken.as_ref().map(|_| ()).map_err(Clone::clone))
                }
                Event::Scan(taken) => Seen::Scan(taken.as_ref().map(|_| ()).map_err(Clone::clone)),
            };
            seen_tx.send(seen).unwrap();
        })
    });
    let next_seen = |wait_ms| seen.recv_timeout(Duration::from_millis(wait_ms));
    let context = zmq::Context::new();

    // A good scan before the controller's first step is refused: no turbine has reported.
    let push = context.socket(zmq::PUSH).unwrap();
    push.set_linger(500).unwrap();
    push.connect(&scans).unwrap();
    push.send(scan(0.0).to_bytes(), 0).unwrap();
    match next_seen(1000) {
        Ok(Seen::Scan(Err(LinkError::ScanBeforeFirstStep { id: 1 }))) => {}
        other => panic!("an early scan: the server saw {other:?}"),
    }

    // After each hostile message, a fresh round of both turbines is served and steps the farm
    // at its time (the next round's replies come from it).
    let mut time_s = 0.0;
    let round = |time_s: &mut f64, after: &str| {
        let step_s = if *time_s > 0.0 { *time_s } else { f64::NAN };
        *time_s += 1.0;
        fresh_round_is_served(&rep, &seen, *time_s, step_s, after);
    };
    round(&mut time_s, "nothing");
    for i in 0..hostile_messages(0.0).len() {
        let h = hostile_messages(time_s).swap_remove(i);
        // On the REP socket: the default reply, exactly, to what the server reads; nothing
        // (a dropped peer) to a frame over the bound.
        let req = context.socket(zmq::REQ).unwrap();
        req.set_linger(0).unwrap();
        req.set_rcvtimeo(if h.read { 1000 } else { 300 }).unwrap();
        req.connect(&rep).unwrap();
        req.send_multipart(&h.frames, 0).unwrap();
        let mut buf = [0u8; CLIENT_BUFFER_BYTES];
        let got = req.recv_into(&mut buf, 0);
        if h.read {
            let n = got.unwrap_or_else(|e| panic!("{}: no reply ({e})", h.what));
            assert_eq!(
                &buf[..n],
                Reply::default().to_bytes().as_bytes(),
                "{}",
                h.what
            );
            match next_seen(1000) {
                Ok(Seen::Exchange(_, Some(error), _)) => {
                    if h.frames.len() > 1 {
                        let frames = h.frames.len();
                        assert_eq!(error, LinkError::Frames { frames }, "{}", h.what);
                    }
                }
                other => panic!("{}: the server saw {other:?}", h.what),
            }
        } else {
            assert_eq!(got, Err(zmq::Error::EAGAIN), "{}", h.what);
        }
        drop(req);
        round(&mut time_s, h.what);

        // On either PULL socket: refused, and the server goes on.
        for (socket, what) in [(&pull, "an estimate"), (&scans, "a scan")] {
            let push = context.socket(zmq::PUSH).unwrap();
            push.set_linger(500).unwrap();
            push.connect(socket).unwrap();
            push.send_multipart(&h.frames, 0).unwrap();
            if h.read {
                match next_seen(1000) {
                    Ok(Seen::Estimate(Err(_)) | Seen::Scan(Err(_))) => {}
                    other => panic!("{} as {what}: the server saw {other:?}", h.what),
                }
            } else {
                assert!(next_seen(300).is_err(), "{}", h.what);
            }
            drop(push);
            round(&mut time_s, h.what);
        }
    }

    // A good scan is estimated, and every hostile one after it refused with the server going
    // on.
    push.send(scan(time_s).to_bytes(), 0).unwrap();
    assert!(
        matches!(next_seen(1000), Ok(Seen::Scan(Ok(())))),
        "a good scan"
    );
    for (what, bytes) in hostile_scans(time_s + 0.5) {
        push.send(bytes, 0).unwrap();
        match next_seen(1000) {
            Ok(Seen::Scan(Err(_))) => {}
            other => panic!("{what}: the server saw {other:?}"),
        }
        round(&mut time_s, what);
    }
    // None of them (1e300 s among them) put T1's later scans out of order.
    push.send(scan(time_s).to_bytes(), 0).unwrap();
    assert!(
        matches!(next_seen(1000), Ok(Seen::Scan(Ok(())))),
        "a good scan after the hostile ones"
    );
    drop(push);

    // A client that sends its request and vanishes while the server is busy: the server reads
    // the request, its reply goes nowhere, and the next client is served.
    let (busy_s, gone_s, next_s) = (time_s + 1.0, time_s + 1.5, time_s + 2.0);
    let busy = {
        let rep = rep.clone();
        let mut v = request(2, 1.0, busy_s).values();
        v[4] = BUSY_W;
        std::thread::spawn(move || client::exchange(&rep, &Request::from_values(v), 1000))
    };
    std::thread::sleep(Duration::from_millis(100));
    {
        let gone = zmq::Context::new();
        let req = gone.socket(zmq::REQ).unwrap();
        req.set_linger(500).unwrap();
        req.connect(&rep).unwrap();
        req.send(request(1, 1.0, gone_s).to_client_bytes(), 0)
            .unwrap();
        // Dropping the context waits (up to the linger) until the request is on the wire.
    }
    busy.join().unwrap().expect("the busy exchange");
    assert!(matches!(
        next_seen(1000),
        Ok(Seen::Exchange(Some(t), None, _)) if t == busy_s
    ));
    fresh_request_is_served(&rep, 2, next_s, "a vanished client");
    let mut times = Vec::new();
    while let Ok(Seen::Exchange(Some(t), None, _)) = next_seen(300) {
        times.push(t);
    }
    assert!(
        times.contains(&gone_s),
        "the vanished request was never read: {times:?}"
    );
    assert!(times.contains(&next_s), "{times:?}");

    // A good estimate is still taken, and the last calls still end the run.
    let push = context.socket(zmq::PUSH).unwrap();
    push.connect(&pull).unwrap();
    push.send(format!("1,{next_s},-30").as_str(), 0).unwrap();
    assert!(matches!(next_seen(1000), Ok(Seen::Estimate(Ok(())))));
    for id in 1..=2 {
        client::exchange(&rep, &request(id, -1.0, next_s + 1.0), 1000).unwrap();
    }
    assert_eq!(handle.join().unwrap().unwrap(), StopReason::AllFinished);
}

/// `VS_GenPwr` (W) of the request the server thread is busy with.
const BUSY_W: f64 = 777.0;

#[test]
fn stops_when_the_flag_is_set() {
    let stop = Arc::new(AtomicBool::new(false));
    let server = Server::bind(ServeOptions {
        zmq: "tcp://127.0.0.1:0".into(),
        estimates: Some("tcp://127.0.0.1:0".into()),
        scans: None,
        timeout_s: 20.0,
        stop: Some(Arc::clone(&stop)),
    })
    .unwrap();
    let setter = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        stop.store(true, Ordering::Relaxed);
    });
    let started = Instant::now();
    assert_eq!(
        server.serve(&mut link(), |_| {}).unwrap(),
        StopReason::Stopped
    );
    let waited = started.elapsed().as_secs_f64();
    assert!((0.2..1.0).contains(&waited), "{waited} s");
    setter.join().unwrap();
}
