//! The wake-centre estimator of one nacelle lidar over a sequence of scans: each scan fitted
//! ([`Fitter::fit_los`]) against the measured flow direction, the wake told from turbulence
//! ([`is_wake`]), the fitted centres carried into the frame the set-point is given in
//! ([`Frame`]), one picked by the [`CentreRule`], then averaged over the last scans.
//!
//! It takes what a real lidar and its turbine give — focus points, line-of-sight speeds, the
//! nacelle's direction and the measured flow direction at the scan ([`Scan`]) — and the
//! controller's reference direction and set-point, and knows nothing of where they come
//! from: the study's simulator and `wakesteer serve`'s socket run the same estimator.
//! Directions are meteorological degrees in one ground frame (docs/conventions.md).

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::centre::CentreRule;
use crate::error::FitError;
use crate::fit::{FitConfig, Fitter};
use crate::lidar::wind_angle_in_lidar_frame_deg;
use crate::wake_model::Gaussian;

/// The frame the wake centre and its set-point are given in: what the feedback holds. A
/// controller-objective choice, not a measurement detail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// The lateral offset in the frame of the reference direction the caller gives with each
    /// scan (the feedforward's: 270° for the fixed feedforward, the scheduled direction for
    /// the table): the feedback holds the wake at a *position*; after the flow turns it drags
    /// the wake back to where it was.
    Reference,
    /// The offset from the axis through the hub along the turbine's measured local flow
    /// direction, low-passed ([`EstimatorConfig::flow_time_constant_s`]): the feedback holds
    /// the wake's *deflection* relative to the flow that carries it, the quantity a steady
    /// model's optimum is about. The default (the study's `[lidar] frame`).
    #[default]
    Flow,
}

impl Frame {
    /// Both frames.
    pub const BOTH: [Frame; 2] = [Frame::Flow, Frame::Reference];

    /// The other frame.
    pub fn other(self) -> Frame {
        match self {
            Frame::Reference => Frame::Flow,
            Frame::Flow => Frame::Reference,
        }
    }

    /// `flow` or `reference`, as in a study file.
    pub fn key(self) -> &'static str {
        match self {
            Frame::Reference => "reference",
            Frame::Flow => "flow",
        }
    }
}

/// Settings of a [`CentreEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// The fit of each scan (its own `centre_rule` is not used: the estimator picks by
    /// [`EstimatorConfig::rule`] among the components that pass [`is_wake`]).
    pub fit: FitConfig,
    /// Which wake component is the centre.
    pub rule: CentreRule,
    /// The frame of the estimate.
    pub frame: Frame,
    /// Time between scans (s).
    pub scan_period_s: f64,
    /// Time constant of the low-pass on the measured flow direction that defines the `flow`
    /// frame's axis (s); 0 takes each scan's direction as it is.
    pub flow_time_constant_s: f64,
    /// A component counts as a wake only if it is at least this fraction of the fitted
    /// ambient speed deep ([`is_wake`]), in (0, 1).
    pub min_deficit_fraction: f64,
    /// Scans in the averaging window (≥ 1): the estimate is the mean of the last this many
    /// valid single-scan centres, and none once the newest is this many scans old.
    pub averaging_scans: usize,
}

impl EstimatorConfig {
    fn validate(&self) -> Result<(), FitError> {
        let bad = |field, value: f64, expected| {
            Err(FitError::InvalidConfig {
                field,
                value,
                expected,
            })
        };
        if !(self.scan_period_s.is_finite() && self.scan_period_s > 0.0) {
            return bad("scan_period_s", self.scan_period_s, "finite and > 0");
        }
        if !(self.flow_time_constant_s.is_finite() && self.flow_time_constant_s >= 0.0) {
            return bad(
                "flow_time_constant_s",
                self.flow_time_constant_s,
                "finite and >= 0",
            );
        }
        if !(self.min_deficit_fraction > 0.0 && self.min_deficit_fraction < 1.0) {
            return bad(
                "min_deficit_fraction",
                self.min_deficit_fraction,
                "in (0, 1)",
            );
        }
        if self.averaging_scans == 0 {
            return bad("averaging_scans", 0.0, "at least 1");
        }
        Ok(())
    }
}

/// One scan as the estimator takes it.
#[derive(Debug, Clone, Copy)]
pub struct Scan<'a> {
    /// Focus points in the lidar frame (m; lidar at the origin, x along the rotor axis).
    pub focus_points_lidar_m: &'a [Point3<f64>],
    /// Line-of-sight speed at each (m/s; NaN marks a dropout).
    pub vlos_mps: &'a [f64],
    /// The nacelle's direction at the scan (deg): the direction the rotor faces, in the frame
    /// of the wind directions. Not finite: the beams cannot be placed, a dropout.
    pub nacelle_direction_deg: f64,
    /// The measured local flow direction at the scan (deg); not finite: the reference
    /// direction stands in.
    pub flow_direction_deg: f64,
    /// A prior, as data: per focus point, the deficit the *other* turbines' wakes are expected
    /// to cause there, as a fraction of the free stream (e.g. a wake model's time-mean
    /// prediction for the upstream turbines' yaws). The fit then separates the own wake from
    /// the upstream one ([`Fitter::fit_los_with_background`]) and the own wake is the estimate,
    /// whatever the rule. `None`: no prior, the rule picks among the components.
    pub background_deficit: Option<&'a [f64]>,
}

/// What the controller gives with each scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// The direction whose frame the estimate is given in ([`Frame::Reference`]), and the
    /// flow direction when the scan has none (deg).
    pub direction_deg: f64,
    /// The set-point (m): the nearest-set-point rule's target, and the tracking rule's before
    /// the first estimate.
    pub expected_m: f64,
}

/// A boxcar mean over the last `capacity` valid samples, allocated once.
#[derive(Debug, Clone)]
struct MovingMean {
    samples: Vec<f64>,
    next: usize,
    filled: usize,
}

impl MovingMean {
    fn new(capacity: usize) -> Self {
        Self {
            samples: vec![0.0; capacity.max(1)],
            next: 0,
            filled: 0,
        }
    }

    fn push(&mut self, x: f64) {
        self.samples[self.next] = x;
        self.next = (self.next + 1) % self.samples.len();
        self.filled = (self.filled + 1).min(self.samples.len());
    }

    fn mean(&self) -> Option<f64> {
        (self.filled > 0).then(|| {
            let sum: f64 = if self.filled == self.samples.len() {
                self.samples.iter().sum()
            } else {
                // Not yet wrapped: the valid samples are the first `filled`.
                self.samples[..self.filled].iter().sum()
            };
            sum / self.filled as f64
        })
    }
}

/// The wake-centre estimator of one lidar: its fitter (warm-started scan to scan), the
/// low-passed flow axis, the moving means and the counts.
///
/// The estimate is given in its configured [`Frame`] (what the feedback holds), and the same
/// picked component, at the same point of the scan, is carried into the other frame too
/// ([`CentreEstimator::estimate_in_m`]): one fit, both frames, so the tracking of a run can be
/// read in either.
#[derive(Debug, Clone)]
pub struct CentreEstimator {
    fitter: Fitter,
    mean: MovingMean,
    /// The moving mean of the same centres in the other frame.
    other_mean: MovingMean,
    rule: CentreRule,
    frame: Frame,
    min_deficit_fraction: f64,
    /// The low-passed measured flow direction (deg) whose axis through the hub the `flow`
    /// frame measures from; NaN before the first scan.
    flow_axis_deg: f64,
    /// The low-pass's gain per scan, 1 − exp(−scan period / time constant).
    flow_axis_gain: f64,
    /// Latest single-scan estimate (m); NaN when the scan gave none.
    raw_m: f64,
    /// The same in the other frame.
    other_raw_m: f64,
    /// Scans seen, and those that gave no estimate.
    scans: usize,
    dropouts: usize,
    /// Dropouts since the last valid scan.
    since_valid: usize,
    /// The averaging window in scans: an average whose newest sample is older than the window
    /// is stale, and no estimate.
    window_scans: usize,
}

impl CentreEstimator {
    /// An estimator with validated settings.
    pub fn new(config: EstimatorConfig) -> Result<Self, FitError> {
        config.validate()?;
        Ok(Self {
            fitter: Fitter::new(config.fit)?,
            mean: MovingMean::new(config.averaging_scans),
            other_mean: MovingMean::new(config.averaging_scans),
            rule: config.rule,
            frame: config.frame,
            min_deficit_fraction: config.min_deficit_fraction,
            flow_axis_deg: f64::NAN,
            flow_axis_gain: if config.flow_time_constant_s > 0.0 {
                1.0 - (-config.scan_period_s / config.flow_time_constant_s).exp()
            } else {
                1.0
            },
            raw_m: f64::NAN,
            other_raw_m: f64::NAN,
            scans: 0,
            dropouts: 0,
            since_valid: 0,
            window_scans: config.averaging_scans,
        })
    }

    /// Fits one fresh scan. Returns the single-scan estimate, `None` for a dropout (counted:
    /// no wake detected, no convergence, no wake component, a non-finite nacelle direction);
    /// a caller error of the fitter (a malformed scan: lengths, non-finite focus points, a
    /// non-finite direction with no finite stand-in) is an error, not a dropout (it is a fault
    /// of the wiring, not a measurement outcome), though the scan is counted as seen.
    ///
    /// The line-of-sight speeds are turned into along-wind speeds against the turbine's
    /// *measured* flow direction, not the reference: under a cross-wind the flow turns away from
    /// the reference (7° for 1 m/s at 8 m/s), and reconstructing against the reference adds
    /// `v·tan(beam angle)` to every point, a ramp of metres per second across a ±3 D line that
    /// drags the fitted centres (docs/validation.md, issue 5). The fitted centres, lateral
    /// offsets in the measured-flow frame, are then carried into the estimate's frame at the
    /// point of the scan they lie on: the reference frame, or that of the hub's flow axis (the
    /// measured direction low-passed over `flow_time_constant_s`, a wind-direction estimate
    /// rather than the direction of one second, which turbulence swings by degrees: 1° is 9 m
    /// at 3 D).
    pub fn update(
        &mut self,
        scan: &Scan<'_>,
        reference: Reference,
    ) -> Result<Option<f64>, FitError> {
        self.scans += 1;
        let nacelle_deg = scan.nacelle_direction_deg;
        if !nacelle_deg.is_finite() {
            // A failed nacelle-direction sensor: the beams cannot be placed in the wind frame.
            return Ok(self.dropout());
        }
        let flow_deg = if scan.flow_direction_deg.is_finite() {
            scan.flow_direction_deg
        } else {
            reference.direction_deg
        };
        let flow_angle_deg = wind_angle_in_lidar_frame_deg(flow_deg, nacelle_deg);
        let axis = &mut self.flow_axis_deg;
        *axis = if axis.is_nan() {
            flow_deg
        } else {
            *axis + self.flow_axis_gain * wrap_180(flow_deg - *axis)
        };
        let direction_of = |frame| match frame {
            Frame::Reference => reference.direction_deg,
            Frame::Flow => *axis,
        };
        let output_angle_deg = wind_angle_in_lidar_frame_deg(direction_of(self.frame), nacelle_deg);
        let other_angle_deg =
            wind_angle_in_lidar_frame_deg(direction_of(self.frame.other()), nacelle_deg);
        let points = scan.focus_points_lidar_m;
        // The fitted centres are offsets in the instantaneous measured-flow frame; carry them
        // into the output frame at the scan point they lie on.
        let to_frame =
            |centre_m: f64| in_frame_m(points, flow_angle_deg, output_angle_deg, centre_m);
        let span_m = lateral_span_m(points, flow_angle_deg);
        let min_deficit_fraction = self.min_deficit_fraction;
        let expected_m = reference.expected_m;
        let previous_m = self.mean.mean().unwrap_or(expected_m);
        let fit = self.fitter.fit_los_with_background(
            points,
            scan.vlos_mps,
            flow_angle_deg,
            scan.background_deficit,
        );
        // The picked centre in the output frame, and the flow-frame offset it was carried from.
        let picked = match fit {
            Ok(fit) => {
                let weighted = fit.weighted_centre_m;
                let u_inf_mps = fit.profile.u_inf_mps;
                // The components that are wakes, as (centre in the output frame, amplitude,
                // centre in the measured-flow frame).
                let components = fit
                    .profile
                    .components()
                    .iter()
                    .filter(|g| is_wake(g, u_inf_mps, min_deficit_fraction, span_m))
                    .filter_map(|g| Some((to_frame(g.centre_m)?, g.amplitude_mps, g.centre_m)));
                let centre = self.rule.pick(
                    components.clone().map(|c| (c.0, c.1)),
                    to_frame(weighted),
                    expected_m,
                    previous_m,
                );
                centre.map(|c| {
                    // The rule returns one of the output-frame centres it was given, or the
                    // weighted one: the same f64, so its flow-frame offset is found exactly.
                    #[allow(clippy::float_cmp, reason = "the pick is one of these very values")]
                    let flow_m = components
                        .clone()
                        .find(|g| g.0 == c)
                        .map_or(weighted, |g| g.2);
                    (c, flow_m)
                })
            }
            Err(e) if e.is_caller_error() => return Err(e),
            // No wake detected or no convergence: a dropout, counted, which the controller
            // handles.
            Err(_) => None,
        };
        let Some((c, flow_m)) = picked.filter(|(c, _)| c.is_finite()) else {
            return Ok(self.dropout());
        };
        let other = in_frame_m(points, flow_angle_deg, other_angle_deg, flow_m).unwrap_or(f64::NAN);
        self.raw_m = c;
        self.mean.push(c);
        self.other_raw_m = other;
        self.other_mean.push(other);
        self.since_valid = 0;
        Ok(Some(c))
    }

    /// Records a scan that gave no estimate.
    fn dropout(&mut self) -> Option<f64> {
        self.dropouts += 1;
        self.since_valid += 1;
        self.raw_m = f64::NAN;
        self.other_raw_m = f64::NAN;
        None
    }

    /// Scans seen.
    pub fn scans(&self) -> usize {
        self.scans
    }

    /// Scans that gave no estimate.
    pub fn dropouts(&self) -> usize {
        self.dropouts
    }

    /// The averaged estimate (m): the mean of the last valid scans filling the window; `None`
    /// before the first valid scan and once the newest valid one is a window old (a lidar that
    /// lost its data, a turbine with no wake), so the controller sees the dropout and holds.
    pub fn estimate_m(&self) -> Option<f64> {
        if self.since_valid >= self.window_scans {
            return None;
        }
        self.mean.mean()
    }

    /// The latest single-scan estimate (m; NaN if it failed).
    pub fn raw_m(&self) -> f64 {
        self.raw_m
    }

    /// The frame of [`CentreEstimator::estimate_m`] (the configured one).
    pub fn frame(&self) -> Frame {
        self.frame
    }

    /// The averaged estimate in `frame` (m): [`CentreEstimator::estimate_m`] in the configured
    /// frame; in the other, the mean of the same scans' picked centres carried into it at the
    /// same scan points (NaN samples where a centre fell off the scan), with the same
    /// staleness rule.
    pub fn estimate_in_m(&self, frame: Frame) -> Option<f64> {
        if frame == self.frame {
            return self.estimate_m();
        }
        if self.since_valid >= self.window_scans {
            return None;
        }
        self.other_mean.mean().filter(|m| m.is_finite())
    }

    /// The low-passed measured flow direction (deg) whose axis through the hub the `flow`
    /// frame measures from; NaN before the first scan with a nacelle direction.
    pub fn flow_axis_deg(&self) -> f64 {
        self.flow_axis_deg
    }
}

/// Wraps an angle difference to [−180, 180). The arithmetic of farm-controller's
/// `angle::wrap_180`, written out here because lidar-fit depends on no project crate: the
/// flow axis must low-pass to the same bits whichever program runs the estimator (wakesteer's
/// test `the_estimators_angle_wrap_is_farm_controllers` holds the two together).
pub fn wrap_180(deg: f64) -> f64 {
    let d = deg + 180.0;
    let w = if (0.0..360.0).contains(&d) {
        d
    } else if (-360.0..0.0).contains(&d) {
        let w = d + 360.0;
        if w >= 360.0 { 0.0 } else { w }
    } else if (360.0..720.0).contains(&d) {
        d - 360.0
    } else {
        // rem_euclid can return 360.0 for tiny negative inputs through rounding.
        let w = d.rem_euclid(360.0);
        if w >= 360.0 { 0.0 } else { w }
    };
    w - 180.0
}

/// Whether a fitted component is a wake rather than turbulence the fit shaped into a Gaussian:
/// a deficit of at least `min_deficit_fraction` × the fitted ambient speed whose centre and
/// both ±1σ flanks lie within the scan's lateral `span_m` (min, max; flow frame), so the scan
/// sees the deficit recover on both sides and the centre is measured, not set by where the
/// scan ends. The study's default 0.25 is ≈ 4 σ_u of its 6 % turbulence: before a wake
/// reaches the scan, the fits return turbulence shaped into components of 0.09–0.40 U∞ (median
/// 0.15), the deeper ones 100–360 m wide trends across the scan, none of which passes both
/// tests; a real wake 3 D downstream is 0.22–0.93 U∞ deep (5th percentile 0.37) and 99.8 % of
/// the scans pass (docs/validation.md has the counts).
pub fn is_wake(
    g: &Gaussian,
    u_inf_mps: f64,
    min_deficit_fraction: f64,
    span_m: (f64, f64),
) -> bool {
    let (lo, hi) = span_m;
    g.amplitude_mps >= min_deficit_fraction * u_inf_mps
        && g.centre_m - g.sigma_m >= lo
        && g.centre_m + g.sigma_m <= hi
}

/// The lateral offset (m) of the lidar-frame point `p` across a wind at the angle whose sine and
/// cosine are `sin`, `cos` (lidar frame): the y' of the wind frame.
fn lateral_m(p: &Point3<f64>, sin: f64, cos: f64) -> f64 {
    -p.x * sin + p.y * cos
}

/// The lateral extent (min, max; m) of the scan `points` in the frame of the wind at
/// `flow_angle_deg` (lidar frame); (NaN, NaN) for an empty scan.
pub fn lateral_span_m(points: &[Point3<f64>], flow_angle_deg: f64) -> (f64, f64) {
    let (s, c) = flow_angle_deg.to_radians().sin_cos();
    points
        .iter()
        .map(|p| lateral_m(p, s, c))
        .fold((f64::NAN, f64::NAN), |(lo, hi), y| (lo.min(y), hi.max(y)))
}

/// Carries a lateral offset `centre_m` in the frame of the wind at `flow_angle_deg` (in the
/// lidar frame) into the frame of `output_angle_deg`, at the point of the scan where the
/// flow-frame offset is `centre_m` (interpolated between the two focus points that bracket
/// it, or the nearest focus point when none do). `None` for an empty scan or a NaN centre.
fn in_frame_m(
    points: &[Point3<f64>],
    flow_angle_deg: f64,
    output_angle_deg: f64,
    centre_m: f64,
) -> Option<f64> {
    if !centre_m.is_finite() {
        return None;
    }
    let (sf, cf) = flow_angle_deg.to_radians().sin_cos();
    let (sr, cr) = output_angle_deg.to_radians().sin_cos();
    let bracket = points.windows(2).find_map(|w| {
        let (y0, y1) = (lateral_m(&w[0], sf, cf), lateral_m(&w[1], sf, cf));
        #[allow(
            clippy::float_cmp,
            reason = "only a zero-length bracket is degenerate (t divides by y1 - y0)"
        )]
        let inside = (y0 - centre_m) * (y1 - centre_m) <= 0.0 && y0 != y1;
        inside.then(|| {
            let t = (centre_m - y0) / (y1 - y0);
            (
                w[0].x + t * (w[1].x - w[0].x),
                w[0].y + t * (w[1].y - w[0].y),
            )
        })
    });
    let (x, y) = bracket.or_else(|| {
        points
            .iter()
            .min_by(|a, b| {
                (lateral_m(a, sf, cf) - centre_m)
                    .abs()
                    .total_cmp(&(lateral_m(b, sf, cf) - centre_m).abs())
            })
            .map(|p| (p.x, p.y))
    })?;
    // The point, found by its flow-frame offset; its output-frame offset is the answer.
    let shift = centre_m - (-x * sf + y * cf);
    Some(-x * sr + y * cr + shift)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wake_is_a_deep_narrow_deficit_inside_the_scan() {
        let g = |amplitude_mps, centre_m, sigma_m| Gaussian {
            amplitude_mps,
            centre_m,
            sigma_m,
        };
        let span = (-252.0, 252.0);
        // A real wake at 3 D (0.55 U∞, 60 m wide) and the edge cases of each condition.
        assert!(is_wake(&g(4.4, -20.0, 60.0), 8.0, 0.25, span));
        assert!(is_wake(&g(2.0, 192.0, 60.0), 8.0, 0.25, span));
        assert!(is_wake(&g(2.0, -192.0, 60.0), 8.0, 0.25, span));
        assert!(
            !is_wake(&g(1.99, -20.0, 60.0), 8.0, 0.25, span),
            "too shallow"
        );
        assert!(
            !is_wake(&g(4.4, -193.0, 60.0), 8.0, 0.25, span),
            "a flank outside"
        );
        assert!(
            !is_wake(&g(4.4, 300.0, 20.0), 8.0, 0.25, span),
            "outside the scan"
        );
        assert!(
            !is_wake(&g(2.6, -219.0, 357.0), 8.0, 0.25, span),
            "a trend, not a wake"
        );
        assert!(!is_wake(&g(f64::NAN, 0.0, 60.0), 8.0, 0.25, span));
        assert!(!is_wake(
            &g(4.4, 0.0, 60.0),
            8.0,
            0.25,
            (f64::NAN, f64::NAN)
        ));
    }

    #[test]
    fn the_span_is_the_scan_across_the_flow() {
        let points: Vec<_> = (-10..=10)
            .map(|i| Point3::new(300.0, 20.0 * i as f64, 0.0))
            .collect();
        assert_eq!(lateral_span_m(&points, 0.0), (-200.0, 200.0));
        // Turned by 10°, the line's lateral extent shifts by −300 sin 10° and shrinks by cos 10°.
        let (lo, hi) = lateral_span_m(&points, 10.0);
        let (s, c) = 10f64.to_radians().sin_cos();
        assert!((lo - (-300.0 * s - 200.0 * c)).abs() < 1e-9, "{lo}");
        assert!((hi - (-300.0 * s + 200.0 * c)).abs() < 1e-9, "{hi}");
        assert!(lateral_span_m(&[], 0.0).0.is_nan());
    }

    #[test]
    fn same_frame_is_the_identity_and_a_turn_moves_the_centre_by_x_sin() {
        // A line across the rotor axis at 300 m, wind along the axis.
        let points: Vec<_> = (-10..=10)
            .map(|i| Point3::new(300.0, 20.0 * i as f64, 0.0))
            .collect();
        assert_eq!(in_frame_m(&points, 0.0, 0.0, 37.0), Some(37.0));
        // Flow turned by +10° in the lidar frame: the point at flow offset 0 is the one on
        // the flow axis, (300, 300·tan 10°); in the axis frame its offset is 300·tan 10°.
        let y = in_frame_m(&points, 10.0, 0.0, 0.0).unwrap();
        assert!((y - 300.0 * 10f64.to_radians().tan()).abs() < 1e-9, "{y}");
        assert_eq!(in_frame_m(&points, 10.0, 0.0, f64::NAN), None);
    }

    #[test]
    fn moving_mean_forgets_old_samples() {
        let mut m = MovingMean::new(3);
        assert_eq!(m.mean(), None);
        m.push(1.0);
        assert_eq!(m.mean(), Some(1.0));
        for x in [2.0, 3.0, 4.0] {
            m.push(x);
        }
        assert_eq!(m.mean(), Some(3.0));
    }

    #[test]
    fn wrap_180_lands_in_range() {
        for (x, w) in [
            (0.0, 0.0),
            (180.0, -180.0),
            (-180.0, -180.0),
            (190.0, -170.0),
            (-190.0, 170.0),
            (540.0, -180.0),
            (725.0, 5.0),
            (-1e-18, -1e-18),
        ] {
            assert!((wrap_180(x) - w).abs() < 1e-12, "{x}: {}", wrap_180(x));
        }
    }

    fn config() -> EstimatorConfig {
        EstimatorConfig {
            fit: FitConfig::for_rotor(178.3),
            rule: CentreRule::Tracking,
            frame: Frame::Flow,
            scan_period_s: 1.0,
            flow_time_constant_s: 120.0,
            min_deficit_fraction: 0.25,
            averaging_scans: 30,
        }
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        for (c, field) in [
            (
                EstimatorConfig {
                    scan_period_s: 0.0,
                    ..config()
                },
                "scan_period_s",
            ),
            (
                EstimatorConfig {
                    flow_time_constant_s: f64::NAN,
                    ..config()
                },
                "flow_time_constant_s",
            ),
            (
                EstimatorConfig {
                    min_deficit_fraction: 1.0,
                    ..config()
                },
                "min_deficit_fraction",
            ),
            (
                EstimatorConfig {
                    averaging_scans: 0,
                    ..config()
                },
                "averaging_scans",
            ),
        ] {
            let e = CentreEstimator::new(c).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    /// A synthetic scan of one Gaussian wake: a line of 49 points 3 D downstream, the wind
    /// along the rotor axis, the wake at `centre_m`.
    fn scan_of(centre_m: f64) -> (Vec<Point3<f64>>, Vec<f64>) {
        let d = 178.3;
        let points: Vec<_> = (-24..=24)
            .map(|i| Point3::new(3.0 * d, i as f64 * d / 12.0, 0.0))
            .collect();
        let vlos = points
            .iter()
            .map(|p| {
                let u = 8.0 - 4.0 * (-0.5 * ((p.y - centre_m) / 60.0f64).powi(2)).exp();
                u * p.x / p.coords.norm()
            })
            .collect();
        (points, vlos)
    }

    /// One fit, both frames: the other frame's estimate is the picked centre's scan point seen
    /// from the other direction, and an estimator configured in that frame gives the same pair.
    #[test]
    fn the_estimate_is_given_in_both_frames_from_one_fit() {
        let reference = Reference {
            direction_deg: 262.0,
            expected_m: 0.0,
        };
        let mut flow = CentreEstimator::new(config()).unwrap();
        let mut in_reference = CentreEstimator::new(EstimatorConfig {
            frame: Frame::Reference,
            ..config()
        })
        .unwrap();
        assert_eq!(flow.frame(), Frame::Flow);
        assert!(flow.flow_axis_deg().is_nan());
        let (points, vlos) = scan_of(-30.0);
        let scan = Scan {
            focus_points_lidar_m: &points,
            vlos_mps: &vlos,
            nacelle_direction_deg: 270.0,
            flow_direction_deg: 270.0,
            background_deficit: None,
        };
        flow.update(&scan, reference).unwrap().unwrap();
        in_reference.update(&scan, reference).unwrap().unwrap();
        assert_eq!(flow.flow_axis_deg(), 270.0);
        let y_flow = flow.estimate_in_m(Frame::Flow).unwrap();
        let y_reference = flow.estimate_in_m(Frame::Reference).unwrap();
        assert!((y_flow + 30.0).abs() < 1e-3, "{y_flow}");
        // The point (3 D, −30 m) of the lidar frame across a wind 8° off the axis.
        let a = wind_angle_in_lidar_frame_deg(262.0, 270.0).to_radians();
        let expected = -3.0 * 178.3 * a.sin() + y_flow * a.cos();
        assert!(
            (y_reference - expected).abs() < 1e-6,
            "{y_reference} vs {expected}"
        );
        assert!((y_reference - y_flow).abs() > 50.0, "8 deg at 3 D is ~75 m");
        for frame in Frame::BOTH {
            let (a, b) = (
                flow.estimate_in_m(frame).unwrap(),
                in_reference.estimate_in_m(frame).unwrap(),
            );
            assert!((a - b).abs() < 1e-9, "{frame:?}: {a} vs {b}");
        }
        assert_eq!(
            in_reference.estimate_m(),
            in_reference.estimate_in_m(Frame::Reference)
        );
        assert_eq!(Frame::Flow.other(), Frame::Reference);
        assert_eq!(Frame::Reference.key(), "reference");
    }

    #[test]
    fn the_estimate_is_the_mean_of_the_scans_and_a_bad_nacelle_is_a_dropout() {
        let mut e = CentreEstimator::new(EstimatorConfig {
            averaging_scans: 2,
            ..config()
        })
        .unwrap();
        let reference = Reference {
            direction_deg: 270.0,
            expected_m: 0.0,
        };
        for (k, c) in [-20.0, -10.0, 0.0].into_iter().enumerate() {
            let (points, vlos) = scan_of(c);
            let scan = Scan {
                focus_points_lidar_m: &points,
                vlos_mps: &vlos,
                nacelle_direction_deg: 270.0,
                flow_direction_deg: 270.0,
                background_deficit: None,
            };
            let raw = e.update(&scan, reference).unwrap().unwrap();
            assert!((raw - c).abs() < 1e-3, "{raw} vs {c}");
            assert_eq!(e.scans(), k + 1);
        }
        // The window holds the last two.
        assert!((e.estimate_m().unwrap() - -5.0).abs() < 1e-3);
        let (points, vlos) = scan_of(0.0);
        let blind = Scan {
            focus_points_lidar_m: &points,
            vlos_mps: &vlos,
            nacelle_direction_deg: f64::NAN,
            flow_direction_deg: 270.0,
            background_deficit: None,
        };
        assert_eq!(e.update(&blind, reference).unwrap(), None);
        assert!(e.estimate_m().is_some(), "one dropout in a window of two");
        assert_eq!(e.update(&blind, reference).unwrap(), None);
        assert_eq!(e.estimate_m(), None, "a window of dropouts: stale");
        assert_eq!(
            e.estimate_in_m(Frame::Reference),
            None,
            "stale in both frames"
        );
        assert_eq!((e.scans(), e.dropouts()), (5, 2));
        assert!(e.raw_m().is_nan());
        // A malformed scan is an error, counted as a dropout.
        let short = Scan {
            vlos_mps: &vlos[..3],
            ..blind
        };
        let short = Scan {
            nacelle_direction_deg: 270.0,
            ..short
        };
        assert!(e.update(&short, reference).is_err());
        assert_eq!((e.scans(), e.dropouts()), (6, 2));
    }
}
