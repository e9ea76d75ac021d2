//! H∞ norms against analytic values and against a refined dense-grid peak; stability verdicts of
//! the pole test and the Nyquist test on random loops.

use faer::c64;
use hinf_tune::norm::{grid_peak, log_grid};
use hinf_tune::{
    NormError, StateSpace, Tf, hinf_norm, hinf_norm_column, hinf_norm_tf, stable_by_nyquist_tf,
    stable_by_poles,
};
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn first_order_lag() {
    for (k, tau) in [(1.0, 1.0), (3.5, 0.01), (0.2, 250.0)] {
        let n = hinf_norm_tf(&Tf::rational(&[k], &[tau, 1.0]).unwrap()).unwrap();
        assert!(rel(n.value, k) < 1e-8, "{k} {tau}: {}", n.value);
    }
}

#[test]
fn second_order_resonance() {
    for (zeta, wn) in [(0.05, 1.0), (0.2, 30.0), (0.5, 0.01), (0.01, 2.0)] {
        let g = Tf::rational(&[wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn]).unwrap();
        let n = hinf_norm_tf(&g).unwrap();
        let exact = 1.0 / (2.0 * zeta * (1.0f64 - zeta * zeta).sqrt());
        assert!(
            rel(n.value, exact) < 1e-8,
            "zeta {zeta}: {} vs {exact}",
            n.value
        );
        let w_peak = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
        assert!(
            rel(n.peak_omega_rad_s, w_peak) < 1e-4,
            "peak at {}",
            n.peak_omega_rad_s
        );
    }
}

#[test]
fn all_pass_has_unit_norm() {
    // (s − 1)(s − 2 + 3j)(s − 2 − 3j) / mirror: |G(jω)| = 1 everywhere.
    let num = [1.0, -5.0, 17.0, -13.0];
    let den = [1.0, 5.0, 17.0, 13.0];
    let n = hinf_norm_tf(&Tf::rational(&num, &den).unwrap()).unwrap();
    assert!(rel(n.value, 1.0) < 1e-8, "{}", n.value);
    assert!(n.upper_bound >= n.value);
}

#[test]
fn stacked_column_norm() {
    // [1/(s+1); 1/(s+1)] has norm √2 at DC.
    let g = Tf::rational(&[1.0], &[1.0, 1.0]).unwrap();
    let n = hinf_norm_column(&[g.clone(), g]).unwrap();
    assert!(rel(n.value, 2f64.sqrt()) < 1e-8);
}

#[test]
fn unstable_system_is_an_error() {
    let g = Tf::rational(&[1.0], &[1.0, -1.0]).unwrap();
    assert!(matches!(hinf_norm_tf(&g), Err(NormError::Unstable { re, .. }) if re > 0.0));
}

/// A random real polynomial from `k` roots in the given half plane.
fn poly_from(roots: &[(f64, f64)], stable: bool) -> Vec<f64> {
    let mut r = Vec::new();
    for &(re, im) in roots {
        let re = if stable { -re.abs() } else { re };
        if im.abs() > 0.3 {
            r.push(c64::new(re, im));
            r.push(c64::new(re, -im));
        } else {
            r.push(c64::new(re, 0.0));
        }
    }
    hinf_tune::poly::from_roots(&r)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn norm_brackets_dense_grid_peak(poles in prop::collection::vec((0.05f64..5.0, -5.0f64..5.0), 1..5),
                                     zeros in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 0..3),
                                     k in 0.1f64..10.0) {
        let den = poly_from(&poles, true);
        let mut num = poly_from(&zeros, false);
        prop_assume!(num.len() <= den.len());
        num.iter_mut().for_each(|c| *c *= k);
        let g = Tf::rational(&num, &den).unwrap();
        let ss = StateSpace::from_tf(&g);
        let n = hinf_norm(&ss).unwrap();
        let (peak, _) = grid_peak(|w| ss.gain_at(w), &log_grid(1e-4, 1e4, 4000));
        let peak = peak.max(ss.gain_at(0.0)).max(ss.d[0].abs());
        prop_assert!(n.value >= peak * (1.0 - 1e-9), "norm {} < grid {}", n.value, peak);
        prop_assert!(n.value <= peak * (1.0 + 1e-6), "norm {} > grid {}", n.value, peak);
    }

    #[test]
    fn pole_and_nyquist_agree(poles in prop::collection::vec((-2.0f64..2.0, -3.0f64..3.0), 1..5),
                              zeros in prop::collection::vec((-2.0f64..2.0, -2.0f64..2.0), 0..3),
                              k in -20.0f64..20.0, integrator in any::<bool>()) {
        let mut den = poly_from(&poles, false);
        if integrator {
            den.push(0.0);
        }
        let mut num = poly_from(&zeros, false);
        prop_assume!(num.len() < den.len());
        num.iter_mut().for_each(|c| *c *= k);
        let l = Tf::rational(&num, &den).unwrap();
        // Skip loops too close to the boundary for either test to be decisive.
        let cl = hinf_tune::margins::closed_loop_poles(&l).unwrap();
        prop_assume!(cl.iter().all(|p| p.re.abs() > 1e-3));
        let ol = l.poles().unwrap();
        prop_assume!(ol.iter().all(|p| p.norm() < 1e-12 || p.re.abs() > 1e-3));
        prop_assert_eq!(stable_by_poles(&l).unwrap(), stable_by_nyquist_tf(&l).unwrap());
    }
}
