//! The adaptive feedforward's logic (`farm_controller::adapt::AdaptiveFeedforward`) in a closed
//! loop of the synthetic 3×3 (its turbines take the adapted yaws) and a stand-in re-optimiser:
//! the update cadence, adaptation to a vane bias and a gain, the power hysteresis (noise does
//! not move the nacelles, a real change does, and the held set costs at most about the
//! threshold), the refusal of an unidentifiable set, the fallback on divergence (never a NaN
//! yaw), the branch hold (direction noise across a tie of mirror-image branches does not swing
//! the nacelles, a real change of direction does), optimiser failures, and bad input.

mod common;

use common::optimizer::{CURVATURE_PER_DEG2, Failure, OPTIMUM_POWER_W, QuadraticFarm};
use common::synthetic::{SCAN_M, Scenario, SyntheticFarm, model, no_observations};
use farm_controller::ConfigError;
use farm_controller::adapt::{
    AdaptiveConfig, AdaptiveError, AdaptiveEvent, AdaptiveFeedforward, AdaptiveUpdate, Divergence,
    EstimatesUsed, EstimatorConfig, EstimatorError, Identifiability, WakeObservation,
};

/// Runs the loop every second over `[from_s, to_s)`; the farm takes the adapted yaws; the
/// plant's (offset, gain) at t is `plant(t)`; `each` sees every re-optimisation.
fn closed_loop(
    ffa: &mut AdaptiveFeedforward,
    farm: &mut SyntheticFarm,
    optimizer: &mut QuadraticFarm,
    from_s: f64,
    to_s: f64,
    plant: impl Fn(f64) -> (f64, f64),
    mut each: impl FnMut(&AdaptiveUpdate, &AdaptiveFeedforward),
) {
    let mut obs = no_observations(farm.scenario.turbines());
    let mut t = from_s;
    while t < to_s {
        let (offset_deg, gain) = plant(t);
        farm.observe(1.0, offset_deg, gain, &mut obs);
        ffa.observe(t, &obs, &mut model).unwrap();
        let direction = farm.scenario.measured_direction_deg;
        if let Some(u) = ffa.update(t, direction, optimizer).unwrap() {
            let yaw = ffa.yaw_deg().unwrap();
            assert!(yaw.iter().all(|y| y.is_finite()), "{yaw:?}");
            if u.applied {
                farm.set_yaw_deg(yaw);
            }
            each(&u, ffa);
        }
        t += 1.0;
    }
}

/// The relative power the yaws in use lose at the plant's true (offset, gain) against the
/// optimum there.
fn true_loss(ffa: &AdaptiveFeedforward, optimizer: &QuadraticFarm, offset: f64, gain: f64) -> f64 {
    let direction = 270.0 - offset;
    let true_yaw: Vec<f64> = ffa.yaw_deg().unwrap().iter().map(|y| y - offset).collect();
    1.0 - optimizer.power_w(direction, gain, &true_yaw) / OPTIMUM_POWER_W
}

#[test]
fn updates_every_period_and_starts_from_the_model() {
    let mut ffa = AdaptiveFeedforward::new(AdaptiveConfig::default(), 9).unwrap();
    let mut optimizer = QuadraticFarm::three_by_three();
    assert!(ffa.yaw_deg().is_none());
    let u = ffa.update(0.0, 272.0, &mut optimizer).unwrap().unwrap();
    // No data: the model's values, the measured direction, applied.
    assert_eq!(u.used, EstimatesUsed::default());
    assert_eq!((u.offset_deg, u.deflection_gain), (0.0, 1.0));
    assert_eq!(u.direction_deg, 272.0);
    assert!(u.applied && u.held_power_w.is_nan() && u.event.is_none());
    assert_eq!(
        ffa.yaw_deg().unwrap()[0],
        optimizer.optimum_deg(0, 272.0, 1.0)
    );
    for t in 1..60 {
        assert!(
            ffa.update(t as f64, 272.0, &mut optimizer)
                .unwrap()
                .is_none()
        );
    }
    let u = ffa.update(60.0, 272.0, &mut optimizer).unwrap().unwrap();
    // Nothing changed: held (the predicted gain is 0).
    assert!(!u.applied);
    assert_eq!(u.predicted_gain(), 0.0);
    assert_eq!(optimizer.optimisations, 2);
}

#[test]
fn adapts_to_a_bias_and_a_gain_and_holds_through_the_noise() {
    let config = AdaptiveConfig::default();
    let big_t = config.estimator.forgetting_time_s;
    let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
    let mut farm = SyntheticFarm::new(Scenario::three_by_three(), 21);
    let mut optimizer = QuadraticFarm::three_by_three();
    let (offset, gain, step_s, stepped) = (5.0, 0.7, 4.0 * big_t, 9.0);
    let plant = |t: f64| (if t < step_s { offset } else { stepped }, gain);
    let mut events = Vec::new();
    let (mut steady_applied, mut stepped_applied, mut applied_offset) = (0, 0, f64::NAN);
    closed_loop(
        &mut ffa,
        &mut farm,
        &mut optimizer,
        0.0,
        8.0 * big_t,
        plant,
        |u, _| {
            if let Some(e) = u.event {
                events.push(e);
            }
            if u.applied && (2.0 * big_t..step_s).contains(&u.time_s) {
                steady_applied += 1;
            }
            if u.applied && u.time_s >= step_s {
                stepped_applied += 1;
            }
            if (3.0 * big_t..step_s).contains(&u.time_s) {
                assert_eq!(
                    u.used,
                    EstimatesUsed {
                        offset: true,
                        gain: true
                    }
                );
                assert!((u.direction_deg - (270.0 - u.offset_deg)).abs() < 1e-9);
            }
            if u.applied {
                applied_offset = u.offset_deg;
            }
        },
    );
    // The estimates came into use (in one step or two) and nothing diverged.
    assert!(!events.is_empty() && events.len() <= 2, "{events:?}");
    assert!(
        events
            .iter()
            .all(|e| matches!(e, AdaptiveEvent::EstimatesUsedChanged { .. })),
        "{events:?}"
    );
    // Noise alone moved no nacelle over 2 T; the step moved them.
    assert_eq!(steady_applied, 0);
    assert!(stepped_applied >= 1);
    // The held yaws cost at the truth at most about the threshold: the hysteresis keeps a set
    // whose predicted loss at the estimate is below `min_power_gain`.
    let loss = true_loss(&ffa, &optimizer, stepped, gain);
    assert!(loss <= 2.0 * config.min_power_gain, "loss {loss}");
    // The unyawed row is steered back onto the true direction: its yaw against the biased
    // vane is the offset used (its true yaw 0). That offset lags the truth by at most what the
    // hysteresis lets stand: an offset error Δ on all nine turbines is predicted to cost
    // 9·c·Δ², which triggers a new set at √(min_power_gain / 9c) ≈ 2.3° (plus the scatter).
    let yaw = ffa.yaw_deg().unwrap();
    assert!((yaw[8] - applied_offset).abs() < 1e-12, "{yaw:?}");
    let bound = (config.min_power_gain / (9.0 * CURVATURE_PER_DEG2)).sqrt() + 0.3;
    assert!(
        (applied_offset - stepped).abs() < bound,
        "{applied_offset} vs {stepped}"
    );
}

#[test]
fn an_unidentifiable_set_keeps_the_model_values() {
    // Only rows 1–2 (one yaw level) have lidars: the estimator flags a trade-off and the
    // feedforward refuses to adapt.
    let config = AdaptiveConfig::default();
    let big_t = config.estimator.forgetting_time_s;
    let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
    let scenario = Scenario {
        lidar: (0..9).map(|k| k < 6).collect(),
        ..Scenario::three_by_three()
    };
    let mut farm = SyntheticFarm::new(scenario, 22);
    let mut optimizer = QuadraticFarm::three_by_three();
    closed_loop(
        &mut ffa,
        &mut farm,
        &mut optimizer,
        0.0,
        3.0 * big_t,
        |_| (3.0, 0.8),
        |u, ffa| {
            if u.time_s > big_t {
                assert_eq!(
                    ffa.estimator().estimate().identifiability,
                    Identifiability::TradeOff
                );
            }
            assert_eq!(u.used, EstimatesUsed::default());
            assert_eq!((u.offset_deg, u.deflection_gain), (0.0, 1.0));
            assert!(u.event.is_none());
        },
    );
}

#[test]
fn a_divergent_estimate_falls_back_to_the_model_values() {
    // Plants beyond the bounds: an offset of 30° (> 20°) and a gain of 4 (> 3). The estimate
    // is used while it is within them, then discarded with an event; the estimator restarts.
    let config = AdaptiveConfig::default();
    let big_t = config.estimator.forgetting_time_s;
    for ((offset, gain), expected) in [
        ((30.0, 1.0), Divergence::Offset),
        ((0.0, 4.0), Divergence::Gain),
    ] {
        let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
        let mut farm = SyntheticFarm::new(Scenario::three_by_three(), 23);
        let mut optimizer = QuadraticFarm::three_by_three();
        let mut diverged = 0;
        closed_loop(
            &mut ffa,
            &mut farm,
            &mut optimizer,
            0.0,
            big_t,
            |_| (offset, gain),
            |u, ffa| {
                if let Some(AdaptiveEvent::Diverged { reason, .. }) = u.event {
                    assert_eq!(reason, expected);
                    assert_eq!(u.used, EstimatesUsed::default());
                    assert_eq!((u.offset_deg, u.deflection_gain), (0.0, 1.0));
                    assert_eq!(ffa.estimator().estimate().offset_deg, 0.0);
                    diverged += 1;
                }
            },
        );
        assert!(diverged >= 1, "{offset} {gain}");
    }
}

#[test]
fn an_absurd_estimate_is_refused_and_never_gives_a_nan_yaw() {
    // An estimate so large that the update would overflow is a typed error; the estimate and
    // the yaws in use stay finite.
    let mut ffa = AdaptiveFeedforward::new(AdaptiveConfig::default(), 2).unwrap();
    let mut optimizer = QuadraticFarm {
        yawed: vec![true, false],
        failure: Failure::None,
        optimisations: 0,
    };
    ffa.update(0.0, 270.0, &mut optimizer).unwrap();
    let absurd = WakeObservation {
        yaw_deg: 25.0,
        wake_centre_m: Some(1e308),
        scan_distance_m: SCAN_M,
    };
    let err = ffa.observe(1.0, &[absurd, absurd], &mut model).unwrap_err();
    assert!(
        matches!(
            err,
            EstimatorError::InvalidObservation {
                turbine: 0,
                field: "wake_centre_m",
                ..
            }
        ),
        "{err}"
    );
    let e = ffa.estimator().estimate();
    assert!(e.offset_deg.is_finite() && e.deflection_gain.is_finite());
    ffa.update(60.0, 270.0, &mut optimizer).unwrap();
    assert!(ffa.yaw_deg().unwrap().iter().all(|y| y.is_finite()));
}

#[test]
fn an_optimiser_failure_keeps_the_yaws_in_use() {
    let mut ffa = AdaptiveFeedforward::new(AdaptiveConfig::default(), 9).unwrap();
    let mut optimizer = QuadraticFarm::three_by_three();
    ffa.update(0.0, 270.0, &mut optimizer).unwrap().unwrap();
    let before = ffa.yaw_deg().unwrap().to_vec();
    let period = ffa.config().update_period_s;
    for (i, (failure, check)) in [
        (Failure::Error, "optimiser"),
        (Failure::NanYaw, "yaw"),
        (Failure::NanPower, "power"),
    ]
    .into_iter()
    .enumerate()
    {
        optimizer.failure = failure;
        let t = (i + 1) as f64 * period;
        let err = ffa.update(t, 275.0, &mut optimizer).unwrap_err();
        let ok = match (&err, check) {
            (AdaptiveError::Optimiser(_), "optimiser") => true,
            (AdaptiveError::NonFiniteYaw { turbine: 1, value }, "yaw") => value.is_nan(),
            (
                AdaptiveError::InvalidPower {
                    field: "optimised_power_w",
                    ..
                },
                "power",
            ) => true,
            _ => false,
        };
        assert!(ok, "{check}: {err}");
        assert_eq!(ffa.yaw_deg().unwrap(), &before[..]);
        // The next try is one period later.
        assert!(
            ffa.update(t + 1.0, 275.0, &mut optimizer)
                .unwrap()
                .is_none()
        );
    }
    optimizer.failure = Failure::None;
    // 10° of turn move the stand-in's optimum by 5° on six turbines: 0.3 % > the threshold.
    let u = ffa
        .update(4.0 * period, 280.0, &mut optimizer)
        .unwrap()
        .unwrap();
    assert!(u.applied && u.predicted_gain() > 0.003, "{u:?}");
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    let cases = [
        (
            AdaptiveConfig {
                update_period_s: 0.0,
                ..Default::default()
            },
            "update_period_s",
        ),
        (
            AdaptiveConfig {
                update_period_s: f64::NAN,
                ..Default::default()
            },
            "update_period_s",
        ),
        (
            AdaptiveConfig {
                min_power_gain: -0.1,
                ..Default::default()
            },
            "min_power_gain",
        ),
        (
            AdaptiveConfig {
                branch_hysteresis_deg: -1.0,
                ..Default::default()
            },
            "branch_hysteresis_deg",
        ),
        (
            AdaptiveConfig {
                max_deflection_gain: 0.1,
                ..Default::default()
            },
            "max_deflection_gain",
        ),
        (
            AdaptiveConfig {
                max_offset_deg: f64::INFINITY,
                ..Default::default()
            },
            "max_offset_deg",
        ),
        (
            AdaptiveConfig {
                estimator: EstimatorConfig {
                    forgetting_time_s: 0.0,
                    ..Default::default()
                },
                ..Default::default()
            },
            "estimator.forgetting_time_s",
        ),
    ];
    for (config, field) in cases {
        match AdaptiveFeedforward::new(config, 9) {
            Err(ConfigError::InvalidValue { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut ffa = AdaptiveFeedforward::new(AdaptiveConfig::default(), 9).unwrap();
    let mut optimizer = QuadraticFarm::three_by_three();
    assert!(matches!(
        ffa.update(0.0, f64::NAN, &mut optimizer),
        Err(AdaptiveError::Direction(_))
    ));
    ffa.update(0.0, 270.0, &mut optimizer).unwrap();
    assert!(matches!(
        ffa.update(0.0, 270.0, &mut optimizer),
        Err(AdaptiveError::Time { .. })
    ));
}

/// A stand-in with the 3×3's mirror-image branches at 270° (rows abreast): the front rows yaw
/// ±25° (`BRANCH_YAW_DEG`), + is optimal below 270° and − above, each branch's best power
/// growing by `BRANCH_SLOPE_PER_DEG` per degree on its own side, and set-points off their
/// branch's best lose quadratically.
struct MirrorFarm;

const BRANCH_YAW_DEG: [f64; 3] = [25.0, 25.0, 0.0];
const BRANCH_SLOPE_PER_DEG: f64 = 0.01;

impl MirrorFarm {
    fn branch_power_w(sign: f64, direction_deg: f64) -> f64 {
        OPTIMUM_POWER_W * (1.0 + BRANCH_SLOPE_PER_DEG * sign * (270.0 - direction_deg))
    }
}

impl farm_controller::SetpointOptimizer for MirrorFarm {
    type Error = common::optimizer::StandInError;

    fn optimise(
        &mut self,
        direction_deg: f64,
        _offset_deg: f64,
        _gain: f64,
        yaw_deg: &mut [f64],
    ) -> Result<f64, Self::Error> {
        let sign = if direction_deg <= 270.0 { 1.0 } else { -1.0 };
        for (y, &b) in yaw_deg.iter_mut().zip(BRANCH_YAW_DEG.iter().cycle()) {
            *y = sign * b;
        }
        Ok(Self::branch_power_w(sign, direction_deg))
    }

    fn farm_power_w(
        &mut self,
        direction_deg: f64,
        _gain: f64,
        yaw_deg: &[f64],
    ) -> Result<f64, Self::Error> {
        let sign = yaw_deg[0].signum();
        let off: f64 = yaw_deg
            .iter()
            .zip(BRANCH_YAW_DEG.iter().cycle())
            .map(|(y, b)| (y - sign * b).powi(2))
            .sum();
        Ok(Self::branch_power_w(sign, direction_deg) * (1.0 - CURVATURE_PER_DEG2 * off))
    }
}

/// The number of branch changes (the front turbine's yaw changing sign) over updates at the
/// directions `directions_deg`, one per period, with no observations (the model's values).
fn branch_changes(config: AdaptiveConfig, directions_deg: &[f64]) -> usize {
    let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
    let mut optimizer = MirrorFarm;
    let mut changes = 0;
    let mut sign = f64::NAN;
    for (i, &d) in directions_deg.iter().enumerate() {
        let t = i as f64 * config.update_period_s;
        ffa.update(t, d, &mut optimizer).unwrap().unwrap();
        let s = ffa.yaw_deg().unwrap()[0].signum();
        if !sign.is_nan() && s != sign {
            changes += 1;
        }
        sign = s;
    }
    changes
}

#[test]
fn direction_noise_across_a_branch_tie_does_not_flip_the_branch() {
    // ±1° of noise (a little under the hysteresis' half-band) around the tie at 270°: with
    // the hold, the first branch is kept; without it (0°), the noise swings the nacelles, and
    // past the 0.1 % power hysteresis (each branch loses 1 %/deg on the wrong side).
    let config = AdaptiveConfig::default();
    let directions = common::dither::uniform_dither(0x2545_F491_4F6C_DD1D, 270.0, 1.0, 200);
    assert_eq!(branch_changes(config, &directions), 0);
    let unheld = branch_changes(
        AdaptiveConfig {
            branch_hysteresis_deg: 0.0,
            ..config
        },
        &directions,
    );
    assert!(unheld > 20, "{unheld} branch changes without the hold");
}

#[test]
fn a_real_change_of_direction_changes_the_branch_past_the_hold() {
    // From 268.5° (+ branch): held within 2.5° of it, the other branch beyond.
    let config = AdaptiveConfig::default();
    let mut ffa = AdaptiveFeedforward::new(config, 9).unwrap();
    let mut optimizer = MirrorFarm;
    let period = config.update_period_s;
    let u = ffa.update(0.0, 268.5, &mut optimizer).unwrap().unwrap();
    assert!(u.applied && ffa.yaw_deg().unwrap()[0] > 0.0, "{u:?}");
    let u = ffa.update(period, 270.5, &mut optimizer).unwrap().unwrap();
    assert!(
        u.branch_held && !u.applied && ffa.yaw_deg().unwrap()[0] > 0.0,
        "{u:?}"
    );
    // The reference stays at 268.5° while the branch in use is not the optimiser's.
    let u = ffa
        .update(2.0 * period, 270.9, &mut optimizer)
        .unwrap()
        .unwrap();
    assert!(u.branch_held, "{u:?}");
    let u = ffa
        .update(3.0 * period, 271.5, &mut optimizer)
        .unwrap()
        .unwrap();
    assert!(!u.branch_held && u.applied, "{u:?}");
    assert!(ffa.yaw_deg().unwrap()[0] < 0.0);
    // And back only 2.5° below 271.5°.
    let u = ffa
        .update(4.0 * period, 269.5, &mut optimizer)
        .unwrap()
        .unwrap();
    assert!(u.branch_held && ffa.yaw_deg().unwrap()[0] < 0.0, "{u:?}");
    let u = ffa
        .update(5.0 * period, 268.9, &mut optimizer)
        .unwrap()
        .unwrap();
    assert!(
        !u.branch_held && u.applied && ffa.yaw_deg().unwrap()[0] > 0.0,
        "{u:?}"
    );
}
