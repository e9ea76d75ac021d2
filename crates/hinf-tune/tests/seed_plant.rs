//! The seed plant: the paper's published Bode data (fig:plant-model), axis in Hz.

mod common;

use hinf_tune::fit_rational;

#[test]
fn rational_fit_reproduces_published_points() {
    let data = common::seed_bode();
    assert_eq!((data.mag_db.len(), data.phase_deg.len()), (71, 152));
    let fit = fit_rational(&data, 2, 5).unwrap();
    println!(
        "{:?} dB {} deg {} vaf {}",
        fit.tf, fit.max_mag_err_db, fit.max_phase_err_deg, fit.vaf_percent
    );
    assert!(
        fit.max_mag_err_db <= 0.01,
        "mag error {} dB",
        fit.max_mag_err_db
    );
    assert!(
        fit.max_phase_err_deg <= 0.1,
        "phase error {} deg",
        fit.max_phase_err_deg
    );
    // The README's reading: DC gain −1.422, two right-half-plane zeros, five stable poles.
    assert!(
        (fit.tf.dc_gain() + 1.422).abs() < 1e-3,
        "dc gain {}",
        fit.tf.dc_gain()
    );
    let zeros = fit.tf.zeros().unwrap();
    assert_eq!(zeros.iter().filter(|z| z.re > 0.0).count(), 2);
    assert!(fit.tf.is_stable().unwrap());
}
