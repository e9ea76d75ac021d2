//! `wakesteer tune`'s transfer-function TOML (`--plant x.toml`) and weights TOML (`--weights`):
//! the input is given to both readers.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wakesteer::cli::tune::{read_plant, read_weights};

fuzz_target!(|data: &[u8]| {
    let path = wakesteer_fuzz::scratch_file("tf.toml", data);
    let _ = read_plant(&path, None);
    let _ = read_weights(&path);
});
