//! hinf-tune's FRD CSV reader (`Frd::from_csv`, `wakesteer tune --plant x.csv`) and the
//! two-file Bode reader (`BodeData::from_csv_pair`, the input is both files), then `to_frd`.
#![no_main]
use hinf_tune::{BodeData, Frd};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = wakesteer_fuzz::scratch_file("frd.csv", data);
    let _ = Frd::from_csv(&path);
    if let Ok(bode) = BodeData::from_csv_pair(&path, &path) {
        let _ = bode.to_frd();
    }
});
