//! Wake-centre estimation from the simulated nacelle lidars: one lidar-fit [`Fitter`] per
//! turbine, the centre picked by the configured rule, then a moving average.

use farm_controller::angle::wrap_180;
use lidar_fit::nalgebra::Point3;
use lidar_fit::{FitConfig, Fitter, Lidar, wind_angle_in_lidar_frame_deg};
use wake_dyn_sim::{Measurements, Simulation};

use crate::config::{CentreRuleChoice, FrameChoice, LidarSection};
use crate::error::Result;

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

/// The wake-centre estimator of every turbine.
#[derive(Debug, Clone)]
pub struct WakeEstimator {
    fitters: Vec<Fitter>,
    means: Vec<MovingMean>,
    rule: CentreRuleChoice,
    frame: FrameChoice,
    /// Per turbine: the low-passed measured flow direction (deg) whose axis through the hub
    /// the `flow` frame measures from; NaN before the first scan.
    flow_axis_deg: Vec<f64>,
    /// The low-pass's gain per scan, 1 − exp(−scan period / time constant).
    flow_axis_gain: f64,
    /// Latest single-scan estimate per turbine (m); NaN when the scan gave none.
    raw_m: Vec<f64>,
    /// `[lidar] min_deficit_fraction`: see [`is_wake`].
    min_deficit_fraction: f64,
    /// Per turbine: fresh scans that gave no estimate (a fit outcome such as no wake
    /// detected or no convergence, no wake component, or an invalid nacelle measurement).
    dropouts: Vec<usize>,
    /// Per turbine: fresh scans seen.
    scans: Vec<usize>,
    /// Per turbine: dropouts since the last valid scan.
    since_valid: Vec<usize>,
    /// The averaging window in scans: an average whose newest sample is older than the
    /// window is stale, and no estimate.
    window_scans: usize,
}

impl WakeEstimator {
    /// One fitter per turbine of `sim`, with lidar-fit's defaults for its rotor.
    pub fn new(sim: &Simulation, lidar: &LidarSection) -> Result<Self> {
        let n = sim.farm().len();
        let capacity = crate::limits::averaging_scans(lidar)?;
        let mut fitters = Vec::with_capacity(n);
        for k in 0..n {
            let mut config = FitConfig::for_rotor(sim.farm().turbine(k).rotor_diameter_m);
            config.gaussians = lidar.gaussians;
            fitters.push(Fitter::new(config)?);
        }
        Ok(Self {
            fitters,
            means: vec![MovingMean::new(capacity); n],
            rule: lidar.centre_rule,
            frame: lidar.frame,
            flow_axis_deg: vec![f64::NAN; n],
            flow_axis_gain: if lidar.flow_time_constant_s > 0.0 {
                1.0 - (-lidar.scan_period_s / lidar.flow_time_constant_s).exp()
            } else {
                1.0
            },
            raw_m: vec![f64::NAN; n],
            min_deficit_fraction: lidar.min_deficit_fraction,
            dropouts: vec![0; n],
            scans: vec![0; n],
            since_valid: vec![0; n],
            window_scans: capacity,
        })
    }

    /// Fits turbine `k`'s scan if it is fresh. `reference_direction_deg` is the direction
    /// whose frame the centre is given in (the one the set-point is given in); `expected_m` the
    /// set-point, used by the nearest-set-point rule (and by tracking until the first
    /// estimate). Returns the single-scan estimate, `None` for a dropout (counted, see
    /// [`WakeEstimator::dropouts`]); a caller error of the fitter (a malformed scan: a bug in
    /// the wiring, not a measurement outcome) is an error.
    ///
    /// The line-of-sight speeds are turned into along-wind speeds against the turbine's
    /// *measured* flow direction, not the reference: under a cross-wind the flow turns away from
    /// the reference (7° for 1 m/s at 8 m/s), and reconstructing against the reference adds
    /// `v·tan(beam angle)` to every point, a ramp of metres per second across a ±3 D line that
    /// drags the fitted centres (issue 5, docs/validation.md). The fitted centres, lateral
    /// offsets in the measured-flow frame, are then carried into the reference frame at the
    /// point of the scan they lie on (`[lidar] frame = "reference"`), or into the frame of the
    /// hub's flow-aligned axis (`"flow"`): the measured local direction low-passed over
    /// `flow_time_constant_s`, a wind-direction estimate rather than the direction of one
    /// second, which turbulence swings by degrees (1° is 9 m at 3 D).
    pub fn update(
        &mut self,
        sim: &Simulation,
        k: usize,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Result<Option<f64>> {
        self.update_from(
            sim.measurements(),
            sim.lidar(k),
            k,
            reference_direction_deg,
            expected_m,
        )
    }

    /// [`WakeEstimator::update`] on measurements other than the simulator's own (the closed
    /// loop hands on a copy with the injected faults, `crate::faults`); `lidar` is turbine
    /// `k`'s lidar, whose focus points the scan was taken at.
    pub fn update_from(
        &mut self,
        measurements: &Measurements,
        lidar: Option<&Lidar>,
        k: usize,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Result<Option<f64>> {
        let Some(scan) = measurements.lidars.get(k) else {
            return Ok(None);
        };
        let Some(lidar) = lidar.filter(|_| scan.fresh) else {
            return Ok(None);
        };
        self.scans[k] += 1;
        let turbine = &measurements.turbines[k];
        let nacelle_deg = turbine.nacelle_direction_deg;
        if !nacelle_deg.is_finite() {
            // A failed nacelle-direction sensor: the beams cannot be placed in the wind frame.
            return Ok(self.dropout(k));
        }
        let flow_deg = if turbine.local_wind_direction_deg.is_finite() {
            turbine.local_wind_direction_deg
        } else {
            reference_direction_deg
        };
        let flow_angle_deg = wind_angle_in_lidar_frame_deg(flow_deg, nacelle_deg);
        let axis = &mut self.flow_axis_deg[k];
        *axis = if axis.is_nan() {
            flow_deg
        } else {
            *axis + self.flow_axis_gain * wrap_180(flow_deg - *axis)
        };
        let output_direction_deg = match self.frame {
            FrameChoice::Reference => reference_direction_deg,
            FrameChoice::Flow => *axis,
        };
        let output_angle_deg = wind_angle_in_lidar_frame_deg(output_direction_deg, nacelle_deg);
        let points = lidar.focus_points_lidar_m();
        // The fitted centres are offsets in the instantaneous measured-flow frame; carry them
        // into the output frame at the scan point they lie on.
        let to_frame = |centre_m: f64| {
            in_reference_frame_m(points, flow_angle_deg, output_angle_deg, centre_m)
        };
        let span_m = lateral_span_m(points, flow_angle_deg);
        let min_deficit_fraction = self.min_deficit_fraction;
        let previous_m = self.means[k].mean().unwrap_or(expected_m);
        let centre = match self.fitters[k].fit_los(points, &scan.vlos_mps, flow_angle_deg) {
            Ok(fit) => {
                let weighted = to_frame(fit.weighted_centre_m);
                let u_inf_mps = fit.profile.u_inf_mps;
                // The components that are wakes, as (centre in the output frame, amplitude).
                let components = fit
                    .profile
                    .components()
                    .iter()
                    .filter(|g| is_wake(g, u_inf_mps, min_deficit_fraction, span_m))
                    .filter_map(|g| Some((to_frame(g.centre_m)?, g.amplitude_mps)));
                pick_centre(self.rule, components, weighted, expected_m, previous_m)
            }
            Err(e) if e.is_caller_error() => return Err(e.into()),
            // No wake detected or no convergence: a dropout, counted, which the controller
            // handles.
            Err(_) => None,
        };
        let Some(c) = centre.filter(|c| c.is_finite()) else {
            return Ok(self.dropout(k));
        };
        self.raw_m[k] = c;
        self.means[k].push(c);
        self.since_valid[k] = 0;
        Ok(Some(c))
    }

    /// Records a fresh scan of turbine `k` that gave no estimate.
    fn dropout(&mut self, k: usize) -> Option<f64> {
        self.dropouts[k] += 1;
        self.since_valid[k] += 1;
        self.raw_m[k] = f64::NAN;
        None
    }

    /// Per turbine: fresh scans that gave no estimate.
    pub fn dropouts(&self) -> &[usize] {
        &self.dropouts
    }

    /// Per turbine: fresh scans seen.
    pub fn scans(&self) -> &[usize] {
        &self.scans
    }

    /// The averaged estimate of turbine `k` (m): the mean of the last valid scans filling
    /// `averaging_s`; `None` before the first valid scan and once the newest valid one is older
    /// than the window (`averaging_s / scan_period_s` dropouts in a row: a lidar that lost
    /// its data, a turbine with no wake), so the controller sees the dropout and holds.
    pub fn estimate_m(&self, k: usize) -> Option<f64> {
        if self.since_valid[k] >= self.window_scans {
            return None;
        }
        self.means[k].mean()
    }

    /// The latest single-scan estimate of turbine `k` (m; NaN if it failed).
    pub fn raw_m(&self, k: usize) -> f64 {
        self.raw_m[k]
    }
}

/// Whether a fitted component is a wake rather than turbulence the fit shaped into a Gaussian:
/// a deficit of at least `min_deficit_fraction` × the fitted ambient speed whose centre and
/// both ±1σ flanks lie within the scan's lateral `span_m` (min, max; flow frame), so the scan
/// sees the deficit recover on both sides and the centre is measured, not set by where the
/// scan ends. The default 0.25 is ≈ 4 σ_u of the study's 6 % turbulence: before a wake reaches
/// the scan, the fits return turbulence shaped into components of 0.09–0.40 U∞ (median 0.15),
/// the deeper ones 100–360 m wide trends across the scan, none of which passes both tests; a
/// real wake 3 D downstream is 0.22–0.93 U∞ deep (5th percentile 0.37) and 99.8 % of the
/// scans pass (docs/validation.md has the counts).
pub fn is_wake(
    g: &lidar_fit::Gaussian,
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

/// The wake centre by `rule` among the wake `components` (centre m, amplitude m/s); `None`
/// when there is none (the scan saw no wake: a dropout, not a position). `weighted` is the
/// fit's amplitude-weighted mean, `expected_m` the set-point, `previous_m` the previous
/// averaged estimate (the set-point before the first).
fn pick_centre(
    rule: CentreRuleChoice,
    components: impl Iterator<Item = (f64, f64)> + Clone,
    weighted: Option<f64>,
    expected_m: f64,
    previous_m: f64,
) -> Option<f64> {
    let nearest_to = |target_m: f64| {
        components
            .clone()
            .min_by(|a, b| (a.0 - target_m).abs().total_cmp(&(b.0 - target_m).abs()))
            .map(|c| c.0)
    };
    components.clone().next()?;
    match rule {
        CentreRuleChoice::WeightedMean => weighted,
        CentreRuleChoice::NearestSetpoint => nearest_to(expected_m),
        CentreRuleChoice::Tracking => nearest_to(previous_m),
        CentreRuleChoice::LargestAmplitude => components
            .clone()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|c| c.0),
    }
}

/// Carries a lateral offset `centre_m` in the frame of the wind at `flow_angle_deg` (in the
/// lidar frame) into the frame of `reference_angle_deg`, at the point of the scan where the
/// flow-frame offset is `centre_m` (interpolated between the two focus points that bracket
/// it, or the nearest focus point when none do). `None` for an empty scan or a NaN centre.
fn in_reference_frame_m(
    points: &[Point3<f64>],
    flow_angle_deg: f64,
    reference_angle_deg: f64,
    centre_m: f64,
) -> Option<f64> {
    if !centre_m.is_finite() {
        return None;
    }
    let (sf, cf) = flow_angle_deg.to_radians().sin_cos();
    let (sr, cr) = reference_angle_deg.to_radians().sin_cos();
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
    // The point, found by its flow-frame offset; its reference-frame offset is the answer.
    let shift = centre_m - (-x * sf + y * cf);
    Some(-x * sr + y * cr + shift)
}

#[cfg(test)]
mod tests {
    use super::{MovingMean, in_reference_frame_m, is_wake, lateral_span_m, pick_centre};
    use crate::config::CentreRuleChoice;
    use lidar_fit::Gaussian;
    use lidar_fit::nalgebra::Point3;

    #[test]
    fn each_rule_picks_its_component() {
        // The own wake moved to +30 m (amplitude 2), a weaker structure at −40 m; the
        // set-point is the old position −35 m, the previous estimate +25 m.
        let components = [(30.0, 2.0), (-40.0, 1.0)];
        let weighted = Some((30.0 * 2.0 - 40.0) / 3.0);
        let pick = |rule| pick_centre(rule, components.iter().copied(), weighted, -35.0, 25.0);
        assert_eq!(pick(CentreRuleChoice::Tracking), Some(30.0));
        assert_eq!(pick(CentreRuleChoice::NearestSetpoint), Some(-40.0));
        assert_eq!(pick(CentreRuleChoice::LargestAmplitude), Some(30.0));
        assert_eq!(pick(CentreRuleChoice::WeightedMean), weighted);
        // No wake among the components: no estimate for any rule, not the weighted mean.
        for rule in [
            CentreRuleChoice::Tracking,
            CentreRuleChoice::NearestSetpoint,
            CentreRuleChoice::LargestAmplitude,
            CentreRuleChoice::WeightedMean,
        ] {
            assert_eq!(
                pick_centre(rule, std::iter::empty(), Some(1.0), 0.0, 0.0),
                None
            );
        }
    }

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
        assert_eq!(in_reference_frame_m(&points, 0.0, 0.0, 37.0), Some(37.0));
        // Flow turned by +10° in the lidar frame: the point at flow offset 0 is the one on
        // the flow axis, (300, 300·tan 10°); in the axis frame its offset is 300·tan 10°.
        let y = in_reference_frame_m(&points, 10.0, 0.0, 0.0).unwrap();
        assert!((y - 300.0 * 10f64.to_radians().tan()).abs() < 1e-9, "{y}");
        assert_eq!(in_reference_frame_m(&points, 10.0, 0.0, f64::NAN), None);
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
}
