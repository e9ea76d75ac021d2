//! `wakesteer tune`'s transfer-function TOML (`--plant x.toml`) and weights TOML (`--weights`),
//! read by hinf-tune (`Tf::from_toml_str`, `Weights::from_toml_str`): the input is given to
//! both readers.
#![no_main]
use hinf_tune::{Tf, Weights};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("fuzz.toml");
    let _ = Tf::from_toml_str(text, path);
    let _ = Weights::from_toml_str(text, path);
});
