//! Property tests of the wire format: no bytes make the parsers panic, and every reply is
//! exactly 8 finite values in a NUL-terminated string that fits ROSCO's 357-byte buffer.

use proptest::prelude::*;
use rosco_link::{CLIENT_BUFFER_BYTES, Estimate, Reply, Request};

/// What ROSCO's `zmq_client.c` does with a reply: copy at most 357 bytes, cut at the first
/// NUL (the reply must carry one: the buffer is not terminated), split on commas.
fn client_reads(reply: &[u8]) -> Vec<f64> {
    assert!(
        reply.len() <= CLIENT_BUFFER_BYTES,
        "reply of {} bytes overflows",
        reply.len()
    );
    let nul = reply
        .iter()
        .position(|&b| b == 0)
        .expect("reply has no NUL");
    std::str::from_utf8(&reply[..nul])
        .unwrap()
        .split(',')
        .map(|s| s.parse::<f64>().unwrap())
        .collect()
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        -1e6..1e6f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(-f64::MIN_POSITIVE),
    ]
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = Request::parse(&bytes);
        let _ = Reply::parse(&bytes);
        let _ = Estimate::parse(&bytes);
    }

    #[test]
    fn mangled_requests_never_panic(
        values in proptest::array::uniform17(any_f64()),
        cut in 0usize..400,
        flip in 0usize..400,
        byte in any::<u8>(),
    ) {
        let mut bytes = Request::from_values(values).to_client_bytes();
        if flip < bytes.len() {
            bytes[flip] = byte;
        }
        bytes.truncate(cut);
        let _ = Request::parse(&bytes);
    }

    #[test]
    fn requests_round_trip_at_client_precision(values in proptest::array::uniform17(-1e9..1e9f64)) {
        let bytes = Request::from_values(values).to_client_bytes();
        prop_assert_eq!(bytes.len(), CLIENT_BUFFER_BYTES);
        let back = Request::parse(&bytes).unwrap().values();
        for (a, b) in values.iter().zip(back) {
            // %.6e keeps 7 significant digits.
            prop_assert!((a - b).abs() <= 1e-6 * a.abs().max(1e-300), "{} vs {}", a, b);
        }
    }

    #[test]
    fn every_reply_is_eight_finite_values_that_fit(values in proptest::array::uniform8(any_f64())) {
        let bytes = Reply { values }.to_bytes();
        let read = client_reads(bytes.as_bytes());
        prop_assert_eq!(read.len(), 8);
        let defaults = Reply::default().values;
        for ((got, sent), default) in read.iter().zip(values).zip(defaults) {
            prop_assert!(got.is_finite());
            let expected = if sent.is_finite() { sent } else { default };
            prop_assert!((got - expected).abs() <= 1e-6 * expected.abs(), "{} vs {}", got, expected);
        }
    }
}
