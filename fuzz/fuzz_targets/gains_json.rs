//! The gains file's one reader (`wakesteer::gains::read`: parse, then validate, Nyquist on
//! every recorded model).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = wakesteer_fuzz::scratch_file("gains.json", data);
    let _ = wakesteer::gains::read(&path);
});
