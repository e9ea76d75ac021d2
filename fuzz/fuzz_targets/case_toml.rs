//! floris-core's TOML case reader (`floris_core::input::from_toml`), then one evaluation.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(case) = floris_core::input::from_toml(text, wakesteer_fuzz::scratch_dir()) {
        wakesteer_fuzz::evaluate_case(&case);
    }
});
