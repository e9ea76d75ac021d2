//! The server over real sockets: ROSCO-format clients on the REP socket, wake-centre estimates
//! on the PULL socket driving the feedback, raw garbage answered with the defaults, and the
//! stop on silence.

use std::time::{Duration, Instant};

use farm_controller::ControllerConfig;
use rosco_link::{
    CLIENT_BUFFER_BYTES, Event, HeadingConvention, Link, LinkConfig, Reply, Request, ServeOptions,
    Server, StopReason, client,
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
        timeout_s: 20.0,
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
        timeout_s: 0.3,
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
        timeout_s: 1.0,
    })
    .unwrap();
    let endpoint = first.endpoint().unwrap();
    let err = Server::bind(ServeOptions {
        zmq: endpoint.clone(),
        estimates: None,
        timeout_s: 1.0,
    })
    .unwrap_err();
    assert!(err.to_string().contains(&endpoint), "{err}");
}
