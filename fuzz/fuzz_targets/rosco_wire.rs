//! rosco-link's wire parsers on any bytes: the 17-value request, the 8-value reply and the
//! estimate never panic; a request that parses is written back as ROSCO's client writes it
//! and reads again to the same values at `%.6e` precision; every reply fits ROSCO's buffer as
//! 8 finite values and a NUL.
#![no_main]
use libfuzzer_sys::fuzz_target;
use rosco_link::{Estimate, Reply, Request};

fuzz_target!(|data: &[u8]| {
    let _ = Estimate::parse(data);
    if let Ok(request) = Request::parse(data) {
        let again = Request::parse(&request.to_client_bytes()).expect("a written request reads");
        for (a, b) in request.values().iter().zip(again.values()) {
            let same = a.to_bits() == b.to_bits()
                || (a.is_nan() && b.is_nan())
                || (a - b).abs() <= 1e-6 * a.abs().max(f64::MIN_POSITIVE);
            assert!(same, "{a} written and read back as {b}");
        }
    }
    if let Ok(reply) = Reply::parse(data) {
        wakesteer_fuzz::assert_rosco_reads(reply.to_bytes().as_bytes());
    }
});
