//! rosco-link's I/O-free request handler (`Link::on_message`, `Link::on_estimate_message`) on
//! any sequence of multi-frame messages: the input is split into messages at 0x1E and each
//! message into frames at 0x1F; a message whose first byte is 0x1D goes to the estimates
//! socket. Every request gets a reply ROSCO can read (8 finite values and a NUL within its
//! 357-byte buffer, the yaw offset within the actuator's bounds); a message of other than one
//! frame gets the default; nothing panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use rosco_link::Reply;

fuzz_target!(|data: &[u8]| {
    let mut link = wakesteer_fuzz::rosco_link();
    for message in data.split(|&b| b == 0x1e) {
        let (estimate, message) = match message.split_first() {
            Some((0x1d, rest)) => (true, rest),
            _ => (false, message),
        };
        let frames: Vec<&[u8]> = message.split(|&b| b == 0x1f).collect();
        if estimate {
            let _ = link.on_estimate_message(&frames);
            continue;
        }
        let exchange = link.on_message(&frames);
        let values = wakesteer_fuzz::assert_rosco_reads(exchange.reply_bytes.as_bytes());
        assert!(
            values[1].abs() <= wakesteer_fuzz::ROSCO_YAW_BOUND_DEG,
            "{values:?}"
        );
        if frames.len() != 1 {
            assert_eq!(exchange.reply, Reply::default());
        }
    }
});
