//! The study file and the design file (`wakesteer::config`): both parsers on every input.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wakesteer::config::{DesignConfig, StudyConfig};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(study) = StudyConfig::from_toml_str(text, wakesteer_fuzz::scratch_dir()) {
        wakesteer_fuzz::evaluate_case(&study.case);
    }
    let _ = DesignConfig::from_toml_str(text);
});
