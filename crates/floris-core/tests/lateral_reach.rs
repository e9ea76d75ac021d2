//! `VelocityDeficit::lateral_reach`: beyond the bound no deficit model's fraction reaches the
//! tolerance, and the bound of a source between two others is within theirs (what the dynamic
//! simulator relies on to skip wakes before building any cross-section).

use floris_core::WakeSource;
use floris_core::wake::velocity::empirical_gauss::{
    EmpiricalGaussVelocityDeficit, EmpiricalGaussVelocityParams,
};
use floris_core::wake::velocity::gauss::GaussVelocityDeficit;
use floris_core::wake::velocity::jensen::JensenVelocityDeficit;
use floris_core::wake::velocity::none::NoVelocityDeficit;
use floris_core::wake::velocity::turboparkgauss::TurboparkGaussVelocityDeficit;
use floris_core::wake::velocity::{LateralReach, VelocityDeficit, VelocityModel};
use proptest::prelude::*;

/// The dynamic simulator's tolerance, ln(1e17), and the steady solver's, ln(1e12).
const TOLERANCES: [f64; 2] = [39.14394658089878, 27.631021115928547];

fn models() -> Vec<VelocityModel> {
    vec![
        VelocityModel::Gauss(GaussVelocityDeficit::default()),
        VelocityModel::Gauss(GaussVelocityDeficit {
            alpha: 1.2,
            beta: 0.2,
            ka: 0.6,
            kb: 0.01,
        }),
        VelocityModel::Jensen(JensenVelocityDeficit::default()),
        VelocityModel::TurboparkGauss(TurboparkGaussVelocityDeficit::default()),
        VelocityModel::TurboparkGauss(TurboparkGaussVelocityDeficit {
            a: 0.1,
            include_mirror_wake: false,
        }),
        VelocityModel::None(NoVelocityDeficit),
        VelocityModel::EmpiricalGauss(EmpiricalGaussVelocityDeficit::default()),
        // Three rates (one rising) with two smoothed breakpoints, and wind veer.
        VelocityModel::EmpiricalGauss({
            let mut m = EmpiricalGaussVelocityDeficit::from_params(&EmpiricalGaussVelocityParams {
                wake_expansion_rates: vec![0.01, 0.03, 0.005],
                breakpoints_d: vec![4.0, 9.0],
                smoothing_length_d: 3.0,
                ..Default::default()
            })
            .unwrap();
            m.wind_veer_rad = 0.15;
            m
        }),
    ]
}

fn source(d: f64, ct: f64, ti: f64, yaw: f64, a: f64) -> WakeSource {
    WakeSource {
        rotor_diameter_m: d,
        thrust_coefficient: ct,
        axial_induction: a,
        yaw_rad: yaw,
        turbulence_intensity: ti,
        ambient_turbulence_intensity: 0.06,
        hub_height_m: 0.7 * d,
        tilt_rad: 0.09,
        wake_induced_mixing: 0.1 * ti,
    }
}

fn reach(m: &VelocityModel, s: &WakeSource, ln_inv: f64) -> LateralReach {
    m.lateral_reach(&m.prepare(s), ln_inv)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Just beyond the reach, at any height, the fraction is below the tolerance and the
    /// cross-section says so.
    #[test]
    fn nothing_beyond_the_reach(
        d in 50.0..250.0f64,
        ct in 0.01..0.99f64,
        ti in 0.005..0.4f64,
        yaw in -1.2..1.2f64,
        dx_d in prop_oneof![0.0..3.0f64, 0.0..120.0f64],
        dz_d in -2.0..2.0f64,
    ) {
        let s = source(d, ct, ti, yaw, 0.3 * ct);
        for m in models() {
            for ln_inv in TOLERANCES {
                let r = reach(&m, &s, ln_inv);
                prop_assert!(r.at_rotor_m.is_finite() && r.per_m.is_finite(), "{m:?}: {r:?}");
                let dx = dx_d * d;
                let Some(slice) = m.slice(&m.prepare(&s), dx) else { continue };
                let beyond = r.at_m(dx) * (1.0 + 1e-15) + 1e-12;
                prop_assert!(m.slice_negligible(&slice, beyond, ln_inv), "{m:?} at {dx} m: {r:?}");
                for dy in [beyond, -beyond, 1.5 * beyond] {
                    let f = m.slice_fraction(&slice, dy, dz_d * d);
                    prop_assert!(f < (-ln_inv).exp(), "{m:?} at {dx} m, dy {dy}: fraction {f:e}");
                }
            }
        }
    }

    /// The cheap test from the source alone (`negligible_at`, the steady solver's first skip)
    /// never skips a rotor the cross-section keeps: inside the lateral distance where the
    /// cross-section's own test turns (less 1e-12 relative, the two tests' roundings), it
    /// says `false`.
    #[test]
    fn cheap_test_never_skips_what_the_cross_section_keeps(
        d in 50.0..250.0f64,
        ct in 0.01..0.99f64,
        ti in 0.005..0.4f64,
        yaw in -1.2..1.2f64,
        dx_d in prop_oneof![0.0..3.0f64, 0.0..120.0f64],
        scale in prop_oneof![0.98..1.0f64, 0.3..1.0f64],
    ) {
        let s = source(d, ct, ti, yaw, 0.3 * ct);
        let dx = dx_d * d;
        for m in models() {
            let p = m.prepare(&s);
            let Some(slice) = m.slice(&p, dx) else { continue };
            for ln_inv in TOLERANCES {
                let keeps = |y: f64| !m.slice_negligible(&slice, y, ln_inv);
                // Where the cross-section's test turns (it is monotone in the distance).
                let (mut lo, mut hi) = (0.0, 1e7);
                if keeps(hi) || !keeps(lo) {
                    continue;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if keeps(mid) { lo = mid } else { hi = mid }
                }
                let nearest = lo * scale.min(1.0 - 1e-12);
                prop_assert!(
                    !m.negligible_at(&p, dx, nearest, ln_inv),
                    "{m:?} at {dx} m: skips at {nearest} m, the cross-section keeps to {lo} m"
                );
            }
        }
    }

    /// A source between two others (the simulator's interpolated states: every parameter
    /// between theirs) reaches no farther than the larger of their bounds.
    #[test]
    fn reach_between_two_sources_within_their_bounds(
        d in 50.0..250.0f64,
        a in (0.01..0.99f64, 0.005..0.4f64, -1.2..1.2f64),
        b in (0.01..0.99f64, 0.005..0.4f64, -1.2..1.2f64),
        w in 0.0..1.0f64,
        dx_d in 0.0..120.0f64,
    ) {
        let l = |x: f64, y: f64| x + w * (y - x);
        let (sa, sb) = (source(d, a.0, a.1, a.2, 0.3 * a.0), source(d, b.0, b.1, b.2, 0.3 * b.0));
        let sw = source(d, l(a.0, b.0), l(a.1, b.1), l(a.2, b.2), l(0.3 * a.0, 0.3 * b.0));
        for m in models() {
            let ln_inv = TOLERANCES[0];
            let bound = reach(&m, &sa, ln_inv).max(reach(&m, &sb, ln_inv));
            let between = reach(&m, &sw, ln_inv);
            let dx = dx_d * d;
            prop_assert!(between.at_m(dx) <= bound.at_m(dx), "{m:?}: {between:?} vs {bound:?}");
        }
    }
}

/// The bound is useful: for the `gauss` wake of a turbine at its rated thrust, 7 D
/// downstream, it is within a third of the true negligible distance σy·sqrt(2 ln(1e17)).
#[test]
fn gauss_reach_is_close_to_the_true_one() {
    let m = VelocityModel::Gauss(GaussVelocityDeficit::default());
    let s = source(178.3, 0.8, 0.06, 0.0, 0.28);
    let dx = 7.0 * 178.3;
    let Some(floris_core::wake::velocity::VelocitySlice::Gauss(slice)) =
        m.slice(&m.prepare(&s), dx)
    else {
        panic!("gauss slice at 7 D");
    };
    let truth = slice.sigma_y_m * (2.0 * TOLERANCES[0]).sqrt();
    let bound = reach(&m, &s, TOLERANCES[0]).at_m(dx);
    assert!(
        bound >= truth && bound <= 1.33 * truth,
        "bound {bound} m, truth {truth} m"
    );
}

/// Without a bound (NaN or a shut-down source's 0/0) nothing may be skipped.
#[test]
fn unknown_reach_is_unbounded() {
    let m = VelocityModel::Gauss(GaussVelocityDeficit::default());
    let r = reach(&m, &source(178.3, 0.0, 0.06, 0.0, 0.0), TOLERANCES[0]);
    assert_eq!(r.at_m(1000.0), f64::INFINITY);
    let nan = LateralReach {
        at_rotor_m: f64::NAN,
        per_m: 0.0,
    };
    assert_eq!(nan.max(r).at_rotor_m, f64::INFINITY);
    assert_eq!(
        LateralReach::UNBOUNDED
            .max(LateralReach {
                at_rotor_m: 3.0,
                per_m: 1.0
            })
            .at_m(5.0),
        f64::INFINITY
    );
}
