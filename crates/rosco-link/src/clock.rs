//! Which times the link believes (docs/rosco.md, "Time"): each turbine's clock, the farm's,
//! and what a completed round of requests does to the farm's.
//!
//! ROSCO sends its turbine's simulation `Time` every `ZMQ_UpdatePeriod`: never backwards
//! (its checkpoint and last calls may repeat a time), from 0 on a fresh run and from the
//! checkpoint's time after a restart. farm-controller refuses a step whose time does not
//! advance, so one message stamped 1e300 s, stepped on, would freeze every turbine's commands
//! for the rest of the run. The rules, with `G` = [`MAX_STEP_PERIODS`] controller periods and
//! the *farm's time* the time of the last step (the latest round the link accepted):
//!
//! - No time more than `G` after the farm's time is accepted (once there is one), whatever
//!   the turbine's own clock says: no client moves the farm's time by more than `G` at once,
//!   and the farm's time advances only when every turbine has reported.
//! - A turbine's first time is otherwise taken as it comes (nothing to judge it by).
//! - Then a request's time must *continue* the turbine's clock: finite, not before its last
//!   accepted time, at most `G` after it. A refused time changes no clock, except that it is
//!   remembered as a possible restart:
//! - a request that continues the turbine's last *refused* time (later than it, at most `G`
//!   after it) *restarts* the turbine's clock there. Two requests in order agree, so a
//!   simulation restarted from a checkpoint is followed, and so is a turbine whose clock a bad
//!   first message set; a single message never restarts a clock.
//! - A completed round at time T (the latest accepted time) steps the controller when T is
//!   after the farm's time C; holds (no step) when T is at most `G` before C (a repeated
//!   time, or C set ahead by a turbine's bad first message); and, when T is more than `G`
//!   before C, the farm's clock has restarted (every turbine's has): the controller starts
//!   again as built, at T.
//!
//! So after the first step no single message, whatever its time, moves the farm's time or
//! stops its steps; before it, a turbine's bad first time holds the steps until that turbine's
//! next two good requests put its clock right. Not followed: a farm whose clock jumps
//! *forward* by more than `G` (another simulation under the same server); every request is
//! then refused, each with its error logged, and the server must be restarted.

use crate::link::LinkError;

/// `G` in controller periods (`ts_s`): the most a turbine's time may advance between two of
/// its requests (ROSCO's advances `ZMQ_UpdatePeriod`, which docs/rosco.md asks to be `ts_s`),
/// and how far back a completed round may be before the farm's clock counts as restarted.
pub const MAX_STEP_PERIODS: f64 = 10.0;

/// Why a time was not accepted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimeRefusal {
    /// Before the turbine's last accepted time.
    #[error("is before the turbine's last accepted time, {last_s} s")]
    Backwards {
        /// The turbine's last accepted time (s).
        last_s: f64,
    },
    /// More than the bound after the turbine's last accepted time.
    #[error("is more than {max_step_s} s after the turbine's last accepted time, {last_s} s")]
    TooFarAhead {
        /// The turbine's last accepted time (s).
        last_s: f64,
        /// The bound (s).
        max_step_s: f64,
    },
    /// More than the bound after the farm's time (the last step's).
    #[error("is more than {max_step_s} s after the farm's time (the last step's), {farm_s} s")]
    AheadOfFarm {
        /// The time of the last step (s).
        farm_s: f64,
        /// The bound (s).
        max_step_s: f64,
    },
    /// An estimate or scan more than the bound after the latest accepted request or scan time.
    #[error(
        "is more than {max_step_s} s after the latest accepted request or scan time, {latest_s} s"
    )]
    AheadOfLatest {
        /// The latest accepted request or scan time of any turbine (s).
        latest_s: f64,
        /// The bound (s).
        max_step_s: f64,
    },
}

/// What a completed round does to the farm's clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Round {
    /// The round's time is after the last step's: step.
    Step,
    /// At most `G` before the last step's (or equal): no step.
    Hold,
    /// More than `G` before: the farm's clock restarted, and so does the controller.
    Restart,
}

/// Every turbine's clock.
#[derive(Debug, Clone)]
pub(crate) struct Clocks {
    /// Each turbine's last accepted time (s; NaN: none yet).
    accepted_s: Vec<f64>,
    /// Each turbine's last refused (finite) time since its last accepted one (s; NaN: none).
    refused_s: Vec<f64>,
    /// The latest accepted scan time of any turbine since the controller was built (s; NaN:
    /// none): scans carry the farm's time on when requests pause.
    scan_s: f64,
    /// `G` (s).
    max_step_s: f64,
}

impl Clocks {
    /// `n` turbines without a time yet, `G` = [`MAX_STEP_PERIODS`] × `ts_s`.
    pub(crate) fn new(n: usize, ts_s: f64) -> Self {
        Self {
            accepted_s: vec![f64::NAN; n],
            refused_s: vec![f64::NAN; n],
            scan_s: f64::NAN,
            max_step_s: MAX_STEP_PERIODS * ts_s,
        }
    }

    /// Takes turbine `k`'s request time if it is not more than `G` after the farm's time
    /// `farm_s` (the last step's; NaN: none) and it continues the turbine's clock or restarts
    /// it; else refuses it, remembering it only as a possible restart.
    pub(crate) fn accept(&mut self, k: usize, time_s: f64, farm_s: f64) -> Result<(), LinkError> {
        let g = self.max_step_s;
        if !time_s.is_finite() {
            return Err(LinkError::BadValue {
                id: k + 1,
                field: "Time",
                value: time_s,
            });
        }
        let refused = |refusal| {
            Err(LinkError::Time {
                id: k + 1,
                time_s,
                refusal,
            })
        };
        let last_s = self.accepted_s[k];
        let continues = |from_s: f64| from_s <= time_s && time_s - from_s <= g;
        let restarts = {
            let from_s = self.refused_s[k];
            from_s < time_s && time_s - from_s <= g
        };
        // False while `farm_s` is NaN (no step yet): nothing to judge by.
        let ahead_of_farm = time_s - farm_s > g;
        if !ahead_of_farm && (last_s.is_nan() || continues(last_s) || restarts) {
            self.accepted_s[k] = time_s;
            self.refused_s[k] = f64::NAN;
            return Ok(());
        }
        self.refused_s[k] = time_s;
        if ahead_of_farm {
            refused(TimeRefusal::AheadOfFarm {
                farm_s,
                max_step_s: g,
            })
        } else if time_s < last_s {
            refused(TimeRefusal::Backwards { last_s })
        } else {
            refused(TimeRefusal::TooFarAhead {
                last_s,
                max_step_s: g,
            })
        }
    }

    /// The latest accepted request time of any turbine (s; NaN: none yet).
    pub(crate) fn latest_s(&self) -> f64 {
        self.accepted_s.iter().copied().fold(f64::NAN, f64::max)
    }

    /// Refuses an estimate's or scan's time that is more than `G` after the latest accepted
    /// request or scan time (which the farm's estimates and scans follow; scans, taken only
    /// after the first step, carry it on while requests pause); any time before a request.
    /// Non-finite times are left to the caller.
    pub(crate) fn check_side_channel(&self, k: usize, time_s: f64) -> Result<(), LinkError> {
        let latest_s = self.latest_s().max(self.scan_s);
        if time_s - latest_s > self.max_step_s {
            return Err(LinkError::Time {
                id: k + 1,
                time_s,
                refusal: TimeRefusal::AheadOfLatest {
                    latest_s,
                    max_step_s: self.max_step_s,
                },
            });
        }
        Ok(())
    }

    /// A scan at `time_s` was taken.
    pub(crate) fn scan_taken(&mut self, time_s: f64) {
        self.scan_s = self.scan_s.max(time_s);
    }

    /// The controller starts again: no scan taken since.
    pub(crate) fn forget_scans(&mut self) {
        self.scan_s = f64::NAN;
    }

    /// What a round completed at `time_s` does, the last step having been at `last_step_s`
    /// (NaN: none since the controller was built).
    pub(crate) fn round(&self, time_s: f64, last_step_s: f64) -> Round {
        if last_step_s.is_nan() || time_s > last_step_s {
            Round::Step
        } else if last_step_s - time_s <= self.max_step_s {
            Round::Hold
        } else {
            Round::Restart
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No step yet: no farm's time to judge by.
    const NO_STEP: f64 = f64::NAN;

    /// One turbine, `G` = 10 s.
    fn clocks() -> Clocks {
        Clocks::new(1, 1.0)
    }

    fn refusal(r: Result<(), LinkError>) -> Option<TimeRefusal> {
        match r {
            Err(LinkError::Time { refusal, .. }) => Some(refusal),
            _ => None,
        }
    }

    #[test]
    fn the_first_time_is_taken_as_it_comes() {
        for t in [0.0, 3600.0, -5.0, 1e300] {
            let mut c = clocks();
            assert_eq!(c.accept(0, t, NO_STEP), Ok(()));
            assert_eq!(c.latest_s(), t);
        }
    }

    #[test]
    fn a_non_finite_time_is_refused_and_changes_nothing() {
        let mut c = clocks();
        c.accept(0, 5.0, NO_STEP).unwrap();
        for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(
                c.accept(0, t, NO_STEP),
                Err(LinkError::BadValue { field: "Time", .. })
            ));
        }
        assert_eq!(c.latest_s(), 5.0);
        // Nor is it a restart candidate: a later time is judged against 5 s alone.
        assert!(c.accept(0, 40.0, NO_STEP).is_err());
        assert!(c.refused_s[0] == 40.0);
        let mut fresh = clocks();
        assert!(fresh.accept(0, f64::NAN, NO_STEP).is_err());
        assert!(fresh.latest_s().is_nan());
    }

    #[test]
    fn a_clock_continues_forward_by_at_most_g_and_may_repeat() {
        let mut c = clocks();
        c.accept(0, 5.0, NO_STEP).unwrap();
        // ROSCO's checkpoint and last calls repeat a time.
        assert_eq!(c.accept(0, 5.0, NO_STEP), Ok(()));
        assert_eq!(c.accept(0, 15.0, NO_STEP), Ok(()));
        assert_eq!(
            refusal(c.accept(0, 25.0 + 1e-9, NO_STEP)),
            Some(TimeRefusal::TooFarAhead {
                last_s: 15.0,
                max_step_s: 10.0
            })
        );
        assert_eq!(c.latest_s(), 15.0);
        assert_eq!(
            refusal(c.accept(0, 1e300, NO_STEP)),
            refusal(c.accept(0, 26.0, NO_STEP))
        );
    }

    #[test]
    fn a_backwards_time_is_refused() {
        let mut c = clocks();
        c.accept(0, 5.0, NO_STEP).unwrap();
        assert_eq!(
            refusal(c.accept(0, 4.0, NO_STEP)),
            Some(TimeRefusal::Backwards { last_s: 5.0 })
        );
        assert_eq!(c.latest_s(), 5.0);
        // A good time clears the candidate: 4.5 alone does not restart at 4.0's clock.
        c.accept(0, 6.0, NO_STEP).unwrap();
        assert!(c.accept(0, 4.5, NO_STEP).is_err());
    }

    #[test]
    fn two_requests_in_order_restart_a_clock_one_never_does() {
        // A simulation restarted from its checkpoint at 100 s while the link was at 500 s.
        let mut c = clocks();
        c.accept(0, 500.0, NO_STEP).unwrap();
        assert!(c.accept(0, 100.0, NO_STEP).is_err());
        assert_eq!(c.latest_s(), 500.0);
        assert_eq!(c.accept(0, 101.0, NO_STEP), Ok(()));
        assert_eq!(c.latest_s(), 101.0);
        // A clock a bad first message set at 1e300 s is put right by the next two good ones.
        let mut c = clocks();
        c.accept(0, 1e300, NO_STEP).unwrap();
        assert!(c.accept(0, 0.0, NO_STEP).is_err());
        assert_eq!(c.accept(0, 1.0, NO_STEP), Ok(()));
        assert_eq!(c.latest_s(), 1.0);
        // The same time twice, or two more than G apart, or out of order, do not restart it.
        for (a, b) in [(100.0, 100.0), (100.0, 110.5), (100.0, 99.0)] {
            let mut c = clocks();
            c.accept(0, 500.0, NO_STEP).unwrap();
            assert!(c.accept(0, a, NO_STEP).is_err());
            assert!(c.accept(0, b, NO_STEP).is_err(), "{a} then {b}");
            assert_eq!(c.latest_s(), 500.0);
        }
    }

    #[test]
    fn each_turbine_keeps_its_own_clock() {
        // Turbines on separate simulations run at their own pace.
        let mut c = Clocks::new(2, 1.0);
        c.accept(0, 0.0, NO_STEP).unwrap();
        for t in 1..=50 {
            c.accept(0, f64::from(t), NO_STEP).unwrap();
        }
        assert_eq!(c.accept(1, 0.0, NO_STEP), Ok(()));
        assert_eq!(c.accept(1, 1.0, NO_STEP), Ok(()));
        assert_eq!(c.latest_s(), 50.0);
    }

    #[test]
    fn estimates_and_scans_may_not_lead_the_requests_or_scans_by_more_than_g() {
        let mut c = Clocks::new(2, 1.0);
        // Before any request, any time.
        assert_eq!(c.check_side_channel(0, 1e300), Ok(()));
        c.accept(1, 100.0, NO_STEP).unwrap();
        assert_eq!(c.check_side_channel(0, 110.0), Ok(()));
        assert_eq!(c.check_side_channel(0, -1e300), Ok(()));
        let ahead = |latest_s| {
            Some(TimeRefusal::AheadOfLatest {
                latest_s,
                max_step_s: 10.0,
            })
        };
        assert_eq!(refusal(c.check_side_channel(0, 110.5)), ahead(100.0));
        // Scans taken carry the bound on while the requests pause; a restart forgets them.
        for t in [105.0, 112.0, 119.0] {
            c.check_side_channel(0, t).unwrap();
            c.scan_taken(t);
        }
        assert_eq!(c.check_side_channel(1, 129.0), Ok(()));
        assert_eq!(refusal(c.check_side_channel(1, 129.5)), ahead(119.0));
        c.forget_scans();
        assert_eq!(refusal(c.check_side_channel(1, 129.0)), ahead(100.0));
    }

    #[test]
    fn no_time_more_than_g_after_the_farms_is_taken_not_even_a_restart() {
        // T2 first speaks at 1e300 s after the farm stepped at 100 s: refused.
        let mut c = Clocks::new(2, 1.0);
        c.accept(0, 100.0, NO_STEP).unwrap();
        assert_eq!(
            refusal(c.accept(1, 1e300, 100.0)),
            Some(TimeRefusal::AheadOfFarm {
                farm_s: 100.0,
                max_step_s: 10.0
            })
        );
        // Two in order far ahead (a stale client of another run) restart nothing.
        assert!(c.accept(0, 5000.0, 100.0).is_err());
        assert!(matches!(
            refusal(c.accept(0, 5001.0, 100.0)),
            Some(TimeRefusal::AheadOfFarm { .. })
        ));
        assert_eq!(c.latest_s(), 100.0);
        // Up to G ahead of the farm, continuing the turbine's clock (or its first): taken.
        assert_eq!(c.accept(0, 110.0, 100.0), Ok(()));
        assert_eq!(c.accept(1, 105.0, 100.0), Ok(()));
        // A restart back in time is not ahead of the farm: two in order are followed.
        assert!(c.accept(0, 3.0, 110.0).is_err());
        assert_eq!(c.accept(0, 4.0, 110.0), Ok(()));
    }

    #[test]
    fn a_round_steps_after_the_last_step_holds_near_it_restarts_far_before_it() {
        let c = clocks();
        assert_eq!(c.round(0.0, f64::NAN), Round::Step);
        assert_eq!(c.round(51.0, 50.0), Round::Step);
        assert_eq!(c.round(50.0, 50.0), Round::Hold);
        assert_eq!(c.round(40.0, 50.0), Round::Hold);
        assert_eq!(c.round(40.0 - 1e-9, 50.0), Round::Restart);
        assert_eq!(c.round(1.0, 1e300), Round::Restart);
    }
}
