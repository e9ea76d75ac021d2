//! The I/O-free link: ID mapping, signs, the one-step lag, safe replies, stale estimates.

use farm_controller::ControllerConfig;
use rosco_link::{HeadingConvention, Link, LinkConfig, LinkError, Reply, Request};

const FF_YAW_DEG: [f64; 3] = [20.0, -10.0, 0.0];

fn config(mode: &str) -> ControllerConfig {
    ControllerConfig::from_toml_str(&format!(
        r#"
        ts_s = 1.0
        mode = "{mode}"
        turbine_names = ["T1", "T2", "T3"]
        [feedforward]
        source = "fixed"
        yaw_deg = {FF_YAW_DEG:?}
        wake_centre_m = [-30.0, 15.0, 0.0]
        [feedback]
        kp_deg_per_m = 0.1
        ki_deg_per_m_s = 0.01
        dropout_timeout_s = 5.0
        [actuator]
        yaw_min_deg = -25.0
        yaw_max_deg = 25.0
        rate_deg_s = 0.3
        [conditions]
        time_constant_s = 0.0
        "#
    ))
    .unwrap()
}

fn link(mode: &str) -> Link {
    Link::new(
        config(mode),
        None,
        LinkConfig {
            convention: HeadingConvention::Compass,
            turbulence_intensity: 0.06,
        },
    )
    .unwrap()
}

/// A ROSCO request of turbine `id` at `time_s`: heading −90° (facing west), vane `vane_deg`.
fn request(id: usize, time_s: f64, vane_deg: f64) -> Vec<u8> {
    let mut v = [0.0; 17];
    v[0] = id as f64;
    v[1] = 1.0;
    v[2] = time_s;
    v[4] = 1.5e6;
    v[8] = -90.0;
    v[9] = vane_deg;
    v[10] = 8.0;
    Request::from_values(v).to_client_bytes()
}

fn offset(reply: &[u8]) -> f64 {
    Reply::parse(reply).unwrap().yaw_offset_deg()
}

#[test]
fn every_turbine_gets_its_feedforward_with_rosco_sign_one_step_late() {
    let mut l = link("feedforward");
    for id in 1..=3 {
        let ex = l.on_request(&request(id, 0.0, 2.0));
        assert!(ex.error.is_none());
        // Before the first step: the default reply.
        assert_eq!(offset(ex.reply_bytes.as_bytes()), 0.0);
        assert_eq!(ex.turbine, Some(id - 1));
        assert_eq!(ex.wind_direction_deg, 272.0);
        assert_eq!(ex.stepped, id == 3);
    }
    assert_eq!(l.steps(), 1);
    // In any order, each turbine now gets −yaw (bounded to ±25°).
    for id in [2, 3, 1] {
        let ex = l.on_request(&request(id, 1.0, 2.0));
        let expected = -FF_YAW_DEG[id - 1].clamp(-25.0, 25.0);
        assert!((offset(ex.reply_bytes.as_bytes()) - expected).abs() < 1e-6);
        assert_eq!(ex.command_time_s, 0.0);
    }
}

#[test]
fn baseline_replies_no_offset() {
    let mut l = link("baseline");
    for t in 0..3 {
        for id in 1..=3 {
            let ex = l.on_request(&request(id, t as f64, 5.0));
            assert_eq!(offset(ex.reply_bytes.as_bytes()), 0.0);
        }
    }
    assert_eq!(l.steps(), 3);
}

#[test]
fn bad_requests_get_the_default_and_do_not_stall_the_farm() {
    let mut l = link("feedforward");
    for id in 1..=3 {
        l.on_request(&request(id, 0.0, 0.0));
    }
    let default = Reply::default().to_bytes();
    // Unknown IDs, a fractional ID, garbage, a NaN vane.
    for bytes in [
        request(0, 1.0, 0.0),
        request(4, 1.0, 0.0),
        b"hello\0".to_vec(),
    ] {
        let ex = l.on_request(&bytes);
        assert!(ex.error.is_some());
        assert_eq!(ex.reply_bytes.as_bytes(), default.as_bytes());
    }
    let mut v = Request::parse(&request(1, 1.0, 0.0)).unwrap().values();
    v[0] = 1.5;
    let ex = l.on_request(&Request::from_values(v).to_client_bytes());
    assert!(matches!(ex.error, Some(LinkError::UnknownId { .. })));
    v[0] = 2.0;
    v[9] = f64::NAN;
    let ex = l.on_request(&Request::from_values(v).to_client_bytes());
    assert!(matches!(
        ex.error,
        Some(LinkError::BadValue {
            field: "NacVane",
            ..
        })
    ));
    assert_eq!(ex.reply_bytes.as_bytes(), default.as_bytes());
    assert_eq!(l.steps(), 1);
    // T2 counted as reported (missing): T1 and T3 complete the step.
    l.on_request(&request(1, 1.0, 0.0));
    let ex = l.on_request(&request(3, 1.0, 0.0));
    assert!(ex.stepped && ex.step_error.is_none());
    assert_eq!(l.steps(), 2);
    let ex = l.on_request(&request(1, 2.0, 0.0));
    assert!((offset(ex.reply_bytes.as_bytes()) + 20.0).abs() < 1e-6);
}

#[test]
fn estimates_drive_the_feedback_until_stale() {
    let mut l = link("feedforward_feedback");
    let step = |l: &mut Link, t: f64| {
        for id in 1..=3 {
            l.on_request(&request(id, t, 0.0));
        }
    };
    step(&mut l, 0.0);
    // T1's wake 10 m on the −y' side of its set-point (−30 m): the feedback acts.
    let e = l.on_estimate(b"1,0.5,-40.0").unwrap();
    assert_eq!(e.wake_centre_m, -40.0);
    step(&mut l, 1.0);
    let (_, _, fb1) = l.command(0).unwrap();
    assert!(fb1 != 0.0, "feedback {fb1}");
    // yaw_fb = −K(desired − estimated) = −K(10 m) < 0.
    assert!(fb1 < 0.0);
    // Valid within the 5 s dropout timeout: still tracking (the integral grows).
    step(&mut l, 2.0);
    let (_, _, fb2) = l.command(0).unwrap();
    assert!(fb2 < fb1);
    // Stale after 5 s: held, then decays, never grows again.
    for t in 3..=8 {
        step(&mut l, t as f64);
    }
    let (_, _, held) = l.command(0).unwrap();
    for t in 9..40 {
        step(&mut l, t as f64);
    }
    let (_, _, late) = l.command(0).unwrap();
    assert!(late.abs() < held.abs(), "held {held}, late {late}");
    assert!(matches!(
        l.on_estimate(b"7,1,1"),
        Err(LinkError::UnknownId { .. })
    ));
    assert!(matches!(
        l.on_estimate(b"1,nan,1"),
        Err(LinkError::BadValue { .. })
    ));
    assert!(l.on_estimate(b"1,2").is_err());
}

#[test]
fn ends_when_every_turbine_sent_its_last_call() {
    let mut l = link("feedforward");
    for id in 1..=3 {
        l.on_request(&request(id, 0.0, 0.0));
    }
    let mut v = Request::parse(&request(1, 1.0, 0.0)).unwrap().values();
    for id in 1..=3 {
        assert!(!l.all_finished());
        v[0] = id as f64;
        v[1] = -1.0;
        l.on_request(&Request::from_values(v).to_client_bytes());
    }
    assert!(l.all_finished());
}

/// Every turbine at `t`, in ID order; the exchange of the last.
fn round(l: &mut Link, t: f64) -> rosco_link::Exchange {
    let mut last = None;
    for id in 1..=3 {
        let ex = l.on_request(&request(id, t, 0.0));
        assert!(ex.error.is_none(), "T{id} at {t} s: {:?}", ex.error);
        last = Some(ex);
    }
    last.unwrap()
}

#[test]
fn an_absurd_or_jumping_time_never_moves_the_farms_clock() {
    let mut l = link("feedforward");
    for t in 0..5 {
        round(&mut l, f64::from(t));
    }
    // T2 (or a client calling itself T2) sends each in turn; T1 and T3 carry on at 5 s.
    for (what, times) in [
        ("1e300 s", vec![1e300]),
        ("-1e300 s", vec![-1e300]),
        ("a jump back", vec![1.0]),
        ("a jump ahead", vec![4.0 + 10.5]),
        ("two in order far ahead", vec![5000.0, 5001.0]),
        ("NaN", vec![f64::NAN]),
    ] {
        for t in times {
            let ex = l.on_request(&request(2, t, 0.0));
            assert!(
                matches!(
                    ex.error,
                    Some(LinkError::Time { id: 2, .. } | LinkError::BadValue { field: "Time", .. })
                ),
                "{what}: {:?}",
                ex.error
            );
            assert_eq!(offset(ex.reply_bytes.as_bytes()), 0.0, "{what}");
        }
        assert_eq!(l.step_time_s(), Some(4.0), "{what}");
    }
    // T2 counts as reported (missing): T1 and T3 at 5 s step the farm at 5 s, and T2's next
    // good request continues its clock.
    l.on_request(&request(1, 5.0, 0.0));
    let ex = l.on_request(&request(3, 5.0, 0.0));
    assert!(ex.stepped && !ex.restarted && ex.step_error.is_none());
    assert_eq!(l.step_time_s(), Some(5.0));
    let ex = round(&mut l, 6.0);
    assert!(ex.stepped && !ex.restarted);
    assert_eq!(l.step_time_s(), Some(6.0));
    let ex = l.on_request(&request(1, 7.0, 0.0));
    assert!((offset(ex.reply_bytes.as_bytes()) + 20.0).abs() < 1e-6);
}

#[test]
fn a_simulation_restarted_from_its_checkpoint_restarts_the_controller() {
    let mut l = link("feedforward");
    for t in 0..=50 {
        round(&mut l, f64::from(t));
    }
    assert_eq!(l.steps(), 51);
    // Every turbine comes back at 20 s: each one's first request is refused (backwards),
    // and the farm holds its commands from 50 s.
    for id in 1..=3 {
        let ex = l.on_request(&request(id, 20.0, 0.0));
        assert!(matches!(
            ex.error,
            Some(LinkError::Time {
                refusal: rosco_link::TimeRefusal::Backwards { last_s: 50.0 },
                ..
            })
        ));
        assert!(!ex.stepped);
    }
    assert_eq!(l.step_time_s(), Some(50.0));
    // The second confirms it: the controller starts again as built, and steps at 21 s.
    let mut last = None;
    for id in 1..=3 {
        let ex = l.on_request(&request(id, 21.0, 0.0));
        assert!(ex.error.is_none(), "{:?}", ex.error);
        assert_eq!(offset(ex.reply_bytes.as_bytes()), -FF_YAW_DEG[id - 1]);
        last = Some(ex);
    }
    let ex = last.unwrap();
    assert!(ex.stepped && ex.restarted && ex.step_error.is_none());
    assert_eq!(l.step_time_s(), Some(21.0));
    let ex = round(&mut l, 22.0);
    assert!(ex.stepped && !ex.restarted);
    assert_eq!(l.step_time_s(), Some(22.0));
}

#[test]
fn a_bad_first_time_is_put_right_by_the_turbines_next_two_requests() {
    let mut l = link("feedforward");
    // T3's first message says 1e300 s: the first round steps there.
    for id in [3, 1, 2] {
        let t = if id == 3 { 1e300 } else { 0.0 };
        assert!(l.on_request(&request(id, t, 0.0)).error.is_none());
    }
    assert_eq!(l.step_time_s(), Some(1e300));
    // T3's good request at 0 s is refused (before 1e300 s); the round it completes holds.
    let ex = l.on_request(&request(3, 0.0, 0.0));
    assert!(matches!(ex.error, Some(LinkError::Time { id: 3, .. })));
    for id in 1..=2 {
        l.on_request(&request(id, 1.0, 0.0));
    }
    assert_eq!(l.step_time_s(), Some(1e300));
    // T3's next, in order, restarts its clock; the round far before 1e300 s restarts the
    // controller, stepping at 2 s.
    assert!(l.on_request(&request(3, 1.0, 0.0)).error.is_none());
    l.on_request(&request(1, 2.0, 0.0));
    let ex = l.on_request(&request(2, 2.0, 0.0));
    assert!(ex.stepped && ex.restarted && ex.step_error.is_none());
    assert_eq!(l.step_time_s(), Some(2.0));
}

#[test]
fn a_turbine_with_a_broken_clock_does_not_stall_the_farm() {
    let mut l = link("feedforward");
    round(&mut l, 0.0);
    // T3 at NaN, then stuck before its last accepted time: refused every time, and the farm
    // steps on without it.
    for t in 1..=30 {
        let t = f64::from(t);
        for id in 1..=2 {
            assert!(l.on_request(&request(id, t, 0.0)).error.is_none());
        }
        let broken = if t < 15.0 { f64::NAN } else { -1.0 };
        let ex = l.on_request(&request(3, broken, 0.0));
        assert!(ex.error.is_some(), "{t}");
        assert!(ex.stepped && ex.step_error.is_none(), "{t}");
        assert_eq!(l.step_time_s(), Some(t));
    }
}

mod random {
    use super::*;
    use proptest::prelude::*;

    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            -400.0..400.0f64,
            (0u8..6).prop_map(f64::from),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(-1.0),
            any::<f64>(),
        ]
    }

    proptest! {
        /// Whatever arrives — bytes or ROSCO-shaped requests with any values, in any order —
        /// the link answers 8 finite values that fit, and never panics.
        #[test]
        fn every_request_gets_a_safe_reply(
            messages in proptest::collection::vec(frame(), 1..60),
            mode in prop_oneof![Just("baseline"), Just("feedforward"), Just("feedforward_feedback")],
        ) {
            let mut l = link(mode);
            for m in &messages {
                let ex = l.on_request(m);
                assert_safe(ex.reply_bytes.as_bytes())?;
            }
        }

        /// Messages of any number of frames, as a ZeroMQ peer can send them: one frame is a
        /// request as above; any other number gets the default reply and `Frames`, and leaves
        /// the link exactly as it was (a link that never saw those messages answers every
        /// one-frame message alike, to the bit).
        #[test]
        fn multi_frame_messages_get_the_default_and_change_nothing(
            messages in proptest::collection::vec(
                proptest::collection::vec(frame(), 0..4),
                1..60,
            ),
            mode in prop_oneof![Just("feedforward"), Just("feedforward_feedback")],
        ) {
            let (mut all, mut single) = (link(mode), link(mode));
            for frames in &messages {
                let ex = all.on_message(frames);
                assert_safe(ex.reply_bytes.as_bytes())?;
                if let [one] = frames.as_slice() {
                    let alone = single.on_request(one);
                    prop_assert_eq!(ex.reply_bytes.as_bytes(), alone.reply_bytes.as_bytes());
                    prop_assert_eq!(ex.stepped, alone.stepped);
                } else {
                    prop_assert_eq!(ex.reply, Reply::default());
                    prop_assert_eq!(ex.error, Some(LinkError::Frames { frames: frames.len() }));
                    prop_assert_eq!(ex.turbine, None);
                    prop_assert!(!ex.stepped);
                    prop_assert!(all.on_estimate_message(frames).is_err());
                }
            }
            prop_assert_eq!(all.steps(), single.steps());
        }
    }

    /// A time no turbine of a farm stepping at 0..100 s would send next, nor restart at: no two
    /// of them are in order within `G` = 10 s of each other.
    fn hostile_time() -> impl Strategy<Value = Vec<f64>> {
        prop_oneof![
            prop::sample::select(vec![
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e300,
                -1e300,
                -1e6,
                -1e3,
                1e6,
                1e9,
            ])
            .prop_map(|t| vec![t]),
            // Two in order far ahead, as a stale client of another run sends them.
            (1e3..1e7f64).prop_map(|t| vec![t, t + 1.0]),
        ]
    }

    proptest! {
        /// A farm stepping once a second (each round's turbines in any order), with hostile
        /// times sent as any turbine after the first step: every good request is taken, the
        /// farm never restarts, it steps only at good times already sent, in order, and its
        /// last step is at the last round's time.
        #[test]
        fn hostile_times_never_move_the_farms_clock(
            rounds in proptest::collection::vec(Just([1usize, 2, 3]).prop_shuffle(), 2..30),
            hostile in proptest::collection::vec((0usize..90, 1usize..=3, hostile_time()), 0..40),
        ) {
            let mut l = link("feedforward");
            let mut legit = Vec::new();
            for (t, order) in rounds.iter().enumerate() {
                for &id in order {
                    legit.push((id, t as f64));
                }
            }
            let mut steps = Vec::new();
            for (i, &(id, t)) in legit.iter().enumerate() {
                let ex = l.on_request(&request(id, t, 0.0));
                prop_assert!(ex.error.is_none(), "T{} at {} s: {:?}", id, t, ex.error);
                prop_assert!(!ex.restarted);
                if ex.stepped {
                    steps.push((l.step_time_s(), t));
                }
                // Hostile messages after this one (none before the first step).
                for (_, hid, times) in hostile.iter().filter(|h| i >= 2 && h.0 % legit.len() == i) {
                    for &ht in times {
                        let ex = l.on_request(&request(*hid, ht, 0.0));
                        prop_assert!(ex.error.is_some(), "T{} at {} s taken", hid, ht);
                        prop_assert!(!ex.restarted);
                        if ex.stepped {
                            steps.push((l.step_time_s(), t));
                        }
                    }
                }
            }
            // Each step at a time sent by then (the latest good one, `t`, or one before).
            for &(step_s, t) in &steps {
                prop_assert!(step_s.is_some_and(|s| s >= 0.0 && s <= t && s.fract() == 0.0));
            }
            prop_assert!(steps.windows(2).all(|w| w[0].0 < w[1].0), "{:?}", steps);
            prop_assert_eq!(l.step_time_s(), Some((rounds.len() - 1) as f64));
        }
    }

    /// One frame: random bytes, a ROSCO-shaped request with any values, or a good request.
    fn frame() -> impl Strategy<Value = Vec<u8>> {
        prop_oneof![
            proptest::collection::vec(any::<u8>(), 0..400),
            proptest::array::uniform17(value())
                .prop_map(|v| Request::from_values(v).to_client_bytes()),
            (1usize..=3, 0.0..100.0f64, -10.0..10.0f64)
                .prop_map(|(id, t, vane)| request(id, t, vane)),
        ]
    }

    /// A reply ROSCO's client can read: NUL-terminated within its buffer, 8 finite values,
    /// the yaw offset within the actuator's bounds.
    fn assert_safe(bytes: &[u8]) -> Result<(), TestCaseError> {
        prop_assert!(bytes.len() <= rosco_link::CLIENT_BUFFER_BYTES);
        prop_assert_eq!(bytes.last(), Some(&0u8));
        let reply = Reply::parse(bytes).unwrap();
        prop_assert!(reply.values.iter().all(|v| v.is_finite()));
        prop_assert!(reply.yaw_offset_deg().abs() <= 25.0 + 1e-9);
        Ok(())
    }
}
