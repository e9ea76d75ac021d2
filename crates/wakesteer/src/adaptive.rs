//! The model-adaptive feedforward (`ffa`, issue 24 item 4) on floris-core: farm-controller's
//! physics-free [`AdaptiveFeedforward`] (the online estimate of the direction offset b and the
//! deflection gain k from the lidars' wake centres, the re-optimisation with its power
//! hysteresis and fallback) given floris-core's wake model through its two traits —
//! [`FlorisDeflection`] (δ and dδ/dγ of each wake at the scan distance) and
//! [`FlorisOptimiser`] (FF's optimiser, [`crate::feedforward::optimise`], with the estimated
//! gain as the model's `deflection_gain`, at the estimated true direction, its bounds shifted
//! by −b so that the commanded yaw stays within the actuator's) — and [`AdaptiveLoop`], what
//! the closed loop and `wakesteer serve` call every control step (docs/farm-controller.md,
//! "Wiring it").

use farm_controller::angle::wrap_180;
use farm_controller::{
    AdaptiveFeedforward, DeflectionModel, SetpointOptimizer, WakeObservation,
    adapt::{AdaptiveEvent, AdaptiveUpdate, Deflection, Estimate, observed_wake_centre_m},
};
use floris_core::solver::FarmResult;
use floris_core::{FarmEvaluator, FlowConditions};
use lidar_fit::Frame;

use crate::config::StudyConfig;
use crate::error::{Result, StudyError};
use crate::feedforward;

/// The yaw step (deg) of the central difference for dδ/dγ.
const SLOPE_STEP_DEG: f64 = 0.5;

/// floris-core's deflection of every turbine's wake at the scan distance, at the FF model's
/// own gain, at each turbine's operating point in the farm (its Ct, and the TI its upstream
/// wakes add): [`FlorisDeflection::prepare`] solves the farm at the true yaws the estimator
/// will ask for, and at ±0.5° (`SLOPE_STEP_DEG`) for dδ/dγ (three solves a step); a yaw asked for
/// that was not prepared is solved on its own.
#[derive(Debug, Clone)]
pub struct FlorisDeflection {
    ev: FarmEvaluator,
    out: FarmResult,
    distance_m: f64,
    scratch_deg: Vec<f64>,
    minus_m: Vec<f64>,
    prepared_deg: Vec<f64>,
    deflection_m: Vec<f64>,
    slope_m_per_deg: Vec<f64>,
}

impl FlorisDeflection {
    /// For the study's farm and model at its inflow.
    pub fn new(study: &StudyConfig) -> Result<Self> {
        let mut ev = FarmEvaluator::new(&study.case.farm, &study.case.model)?;
        ev.set_conditions(study.flow())?;
        let n = study.case.farm.len();
        Ok(Self {
            ev,
            out: FarmResult::default(),
            distance_m: feedforward::wake_centre_distance_m(study),
            scratch_deg: vec![0.0; n],
            minus_m: vec![0.0; n],
            prepared_deg: vec![f64::NAN; n],
            deflection_m: vec![f64::NAN; n],
            slope_m_per_deg: vec![f64::NAN; n],
        })
    }

    /// The scan distance the deflections are given at (m, 3 D).
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// The inflow the operating points are solved at.
    pub fn set_conditions(&mut self, conditions: &FlowConditions) -> Result<()> {
        self.ev.set_conditions(conditions)?;
        self.prepared_deg.fill(f64::NAN);
        Ok(())
    }

    /// Solves the farm at the true yaws `true_yaw_deg` (deg, NaN read as 0) and at ±the slope
    /// step: every turbine's δ and dδ/dγ there. Allocates nothing.
    pub fn prepare(&mut self, true_yaw_deg: &[f64]) -> Result<()> {
        for (p, &t) in self.prepared_deg.iter_mut().zip(true_yaw_deg) {
            *p = if t.is_nan() { 0.0 } else { t };
        }
        let result = self.solve_prepared();
        if result.is_err() {
            self.prepared_deg.fill(f64::NAN);
        }
        result
    }

    fn solve_prepared(&mut self) -> Result<()> {
        let (ev, out, x) = (&mut self.ev, &mut self.out, self.distance_m);
        for (y, &p) in self.scratch_deg.iter_mut().zip(&self.prepared_deg) {
            *y = p + SLOPE_STEP_DEG;
        }
        solve(ev, out, x, &self.scratch_deg, &mut self.slope_m_per_deg)?;
        for (y, &p) in self.scratch_deg.iter_mut().zip(&self.prepared_deg) {
            *y = p - SLOPE_STEP_DEG;
        }
        solve(ev, out, x, &self.scratch_deg, &mut self.minus_m)?;
        for (s, m) in self.slope_m_per_deg.iter_mut().zip(&self.minus_m) {
            *s = (*s - m) / (2.0 * SLOPE_STEP_DEG);
        }
        solve(ev, out, x, &self.prepared_deg, &mut self.deflection_m)
    }

    /// δ and dδ/dγ of turbine `k` at the true yaw `yaw_deg` with the other turbines at their
    /// prepared yaws, solved on their own.
    fn single(&mut self, k: usize, yaw_deg: f64) -> Result<Deflection> {
        let at = |y: f64, this: &mut Self| -> Result<f64> {
            let mut yaw = this.prepared_deg.clone();
            for v in yaw.iter_mut() {
                if v.is_nan() {
                    *v = 0.0;
                }
            }
            yaw[k] = y;
            this.ev.evaluate(&yaw, &mut this.out)?;
            Ok(this.ev.wake_centre_from_model_m(k, this.distance_m)?)
        };
        let d = at(yaw_deg, self)?;
        let plus = at(yaw_deg + SLOPE_STEP_DEG, self)?;
        let minus = at(yaw_deg - SLOPE_STEP_DEG, self)?;
        Ok(Deflection {
            deflection_m: d,
            slope_m_per_deg: (plus - minus) / (2.0 * SLOPE_STEP_DEG),
        })
    }

    /// The prepared δ (m) of turbine `k`.
    pub fn prepared_deflection_m(&self, k: usize) -> f64 {
        self.deflection_m[k]
    }
}

/// δ (m) of every turbine `distance_m` downstream at the true yaws `yaw_deg`, into `into`.
fn solve(
    ev: &mut FarmEvaluator,
    out: &mut FarmResult,
    distance_m: f64,
    yaw_deg: &[f64],
    into: &mut [f64],
) -> Result<()> {
    ev.evaluate(yaw_deg, out)?;
    for (k, d) in into.iter_mut().enumerate() {
        *d = ev.wake_centre_from_model_m(k, distance_m)?;
    }
    Ok(())
}

impl DeflectionModel for FlorisDeflection {
    /// The prepared values when `true_yaw_deg` is the prepared yaw (the loop's case), else a
    /// solve of its own; NaN if floris-core refuses (the estimator then reports the turbine's
    /// model value as not finite).
    fn deflection(&mut self, turbine: usize, true_yaw_deg: f64) -> Deflection {
        if (self.prepared_deg[turbine] - true_yaw_deg).abs() < 1e-9 {
            return Deflection {
                deflection_m: self.deflection_m[turbine],
                slope_m_per_deg: self.slope_m_per_deg[turbine],
            };
        }
        self.single(turbine, true_yaw_deg).unwrap_or(Deflection {
            deflection_m: f64::NAN,
            slope_m_per_deg: f64::NAN,
        })
    }
}

/// FF's optimiser on floris-core with the deflection gain as a model option
/// ([`crate::feedforward::optimise`]: the brute force with tied rows where rows are abreast,
/// else Serial-Refine to FF's step), at the wind speed and TI of [`FlorisOptimiser::set_inflow`].
#[derive(Debug, Clone)]
pub struct FlorisOptimiser {
    study: StudyConfig,
    base: FlowConditions,
    bounds_deg: [f64; 2],
    /// The evaluator and the gain it was built for.
    evaluator: Option<(f64, FarmEvaluator)>,
    /// Whether the last optimisation was the brute force (rows abreast).
    pub last_was_brute_force: bool,
}

impl FlorisOptimiser {
    /// For the study's farm and model at its inflow, over FF's bounds.
    pub fn new(study: &StudyConfig) -> Self {
        Self {
            study: study.clone(),
            base: *study.flow(),
            bounds_deg: feedforward::feedforward_bounds(study),
            evaluator: None,
            last_was_brute_force: false,
        }
    }

    /// The wind speed and TI the set-points are optimised for (`wakesteer serve`: the
    /// scheduled ones).
    pub fn set_inflow(&mut self, wind_speed_mps: f64, turbulence_intensity: f64) {
        self.base.wind_speed_mps = wind_speed_mps;
        self.base.turbulence_intensity = turbulence_intensity;
    }

    /// The evaluator of the model with `deflection_gain`, at `direction_deg`.
    fn evaluator(
        &mut self,
        direction_deg: f64,
        deflection_gain: f64,
    ) -> Result<&mut FarmEvaluator> {
        #[allow(
            clippy::float_cmp,
            reason = "a cache key: the very gain it was built for"
        )]
        let stale = !matches!(&self.evaluator, Some((g, _)) if *g == deflection_gain);
        if stale {
            let model = floris_core::solver::FarmModel {
                deflection_gain: self.study.case.model.deflection_gain * deflection_gain,
                ..self.study.case.model
            };
            let ev = FarmEvaluator::new(&self.study.case.farm, &model)?;
            self.evaluator = Some((deflection_gain, ev));
        }
        let Some((_, ev)) = self.evaluator.as_mut() else {
            unreachable!("set above")
        };
        ev.set_conditions(&FlowConditions {
            wind_direction_deg: direction_deg,
            ..self.base
        })?;
        Ok(ev)
    }
}

impl SetpointOptimizer for FlorisOptimiser {
    type Error = StudyError;

    fn optimise(
        &mut self,
        direction_deg: f64,
        offset_deg: f64,
        deflection_gain: f64,
        yaw_deg: &mut [f64],
    ) -> Result<f64> {
        let [lo, hi] = self.bounds_deg;
        let bounds = [lo - offset_deg, hi - offset_deg];
        let study = self.study.clone();
        let ev = self.evaluator(direction_deg, deflection_gain)?;
        let (optimum, brute) = feedforward::optimise(ev, &study, bounds)?;
        yaw_deg.copy_from_slice(&optimum.yaw_deg);
        self.last_was_brute_force = brute;
        Ok(optimum.farm_power_w)
    }

    fn farm_power_w(
        &mut self,
        direction_deg: f64,
        deflection_gain: f64,
        yaw_deg: &[f64],
    ) -> Result<f64> {
        Ok(self
            .evaluator(direction_deg, deflection_gain)?
            .farm_power_w(yaw_deg)?)
    }
}

/// What one turbine gives the adaptive feedforward at a control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbineView {
    /// The axis of its lidar estimate's flow frame (deg): the low-passed measured flow
    /// direction ([`lidar_fit::CentreEstimator::flow_axis_deg`]); NaN if none yet.
    pub flow_axis_deg: f64,
    /// Its nacelle direction (deg).
    pub nacelle_direction_deg: f64,
    /// Its wake-centre estimate in that flow frame (m), if any.
    pub wake_centre_m: Option<f64>,
}

/// A line of the adaptive feedforward's log.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogEntry {
    /// When (s).
    pub time_s: f64,
    /// What happened: an [`AdaptiveEvent`], an error of the estimator or the optimiser (the
    /// yaws in use kept), as text.
    pub message: String,
}

/// The adaptive feedforward as the loop runs it: [`AdaptiveFeedforward`] with the floris-core
/// models, the observations of each step, the predicted set-points and a log.
#[derive(Debug, Clone)]
pub struct AdaptiveLoop {
    ffa: AdaptiveFeedforward,
    deflection: FlorisDeflection,
    optimiser: FlorisOptimiser,
    observations: Vec<WakeObservation>,
    true_yaw_deg: Vec<f64>,
    setpoint_m: Vec<f64>,
    last_update: Option<AdaptiveUpdate>,
    log: Vec<LogEntry>,
}

impl AdaptiveLoop {
    /// The adaptive feedforward of the study (`[feedforward.adaptive]`).
    pub fn new(study: &StudyConfig) -> Result<Self> {
        let n = study.case.farm.len();
        let deflection = FlorisDeflection::new(study)?;
        let scan_distance_m = deflection.distance_m();
        Ok(Self {
            ffa: AdaptiveFeedforward::new(study.feedforward.adaptive, n)?,
            deflection,
            optimiser: FlorisOptimiser::new(study),
            observations: vec![
                WakeObservation {
                    yaw_deg: f64::NAN,
                    wake_centre_m: None,
                    scan_distance_m,
                };
                n
            ],
            true_yaw_deg: vec![0.0; n],
            setpoint_m: vec![f64::NAN; n],
            last_update: None,
            log: Vec::new(),
        })
    }

    /// One control step at `time_s`: every turbine's observation into the estimator, then the
    /// re-optimisation if one is due, at the scheduled (filtered, measured) direction
    /// `measured_direction_deg` and the wind speed and TI given. Returns the update if one was
    /// made; the yaws to hand to the controller are [`AdaptiveLoop::yaw_deg`]. An error of the
    /// estimator or the optimiser is logged and the yaws in use are kept (the farm keeps
    /// running on them, never on a NaN).
    pub fn step(
        &mut self,
        time_s: f64,
        turbines: &[TurbineView],
        measured_direction_deg: f64,
        wind_speed_mps: f64,
        turbulence_intensity: f64,
    ) -> Option<AdaptiveUpdate> {
        let offset_deg = self.ffa.estimator().estimate().offset_deg;
        for ((o, t), true_yaw) in self
            .observations
            .iter_mut()
            .zip(turbines)
            .zip(&mut self.true_yaw_deg)
        {
            o.yaw_deg = wrap_180(t.flow_axis_deg - t.nacelle_direction_deg);
            o.wake_centre_m = t.wake_centre_m;
            *true_yaw = wrap_180(o.yaw_deg - offset_deg);
        }
        let conditions = FlowConditions {
            wind_direction_deg: wrap_360(measured_direction_deg - offset_deg),
            wind_speed_mps,
            turbulence_intensity,
            ..self.optimiser.base
        };
        let observed = self
            .deflection
            .set_conditions(&conditions)
            .and_then(|()| self.deflection.prepare(&self.true_yaw_deg));
        if let Err(e) = observed {
            self.note(time_s, format!("deflection model: {e}"));
        } else if let Err(e) = self
            .ffa
            .observe(time_s, &self.observations, &mut self.deflection)
        {
            self.note(time_s, format!("estimator: {e}"));
        }
        self.optimiser
            .set_inflow(wind_speed_mps, turbulence_intensity);
        match self
            .ffa
            .update(time_s, measured_direction_deg, &mut self.optimiser)
        {
            Ok(Some(update)) => {
                if let Some(event) = update.event {
                    self.note(time_s, describe(&event));
                }
                self.predict_setpoints(time_s, &update);
                self.last_update = Some(update);
                Some(update)
            }
            Ok(None) => None,
            Err(e) => {
                self.note(time_s, format!("re-optimisation: {e}"));
                None
            }
        }
    }

    /// The model's wake centres (flow frame of the measured direction, at the scan distance)
    /// of the yaws in use under the update's offset and gain: the set-points a feedback around
    /// the adapted feedforward would hold, and what tracking figures compare against.
    fn predict_setpoints(&mut self, time_s: f64, update: &AdaptiveUpdate) {
        let Some(yaw) = self.ffa.yaw_deg() else {
            return;
        };
        for (t, &y) in self.true_yaw_deg.iter_mut().zip(yaw) {
            *t = wrap_180(y - update.offset_deg);
        }
        let conditions = FlowConditions {
            wind_direction_deg: update.direction_deg,
            ..self.optimiser.base
        };
        let prepared = self
            .deflection
            .set_conditions(&conditions)
            .and_then(|()| self.deflection.prepare(&self.true_yaw_deg));
        match prepared {
            Ok(()) => {
                let x = self.deflection.distance_m();
                for (k, s) in self.setpoint_m.iter_mut().enumerate() {
                    *s = observed_wake_centre_m(
                        x,
                        update.offset_deg,
                        update.deflection_gain,
                        self.deflection.prepared_deflection_m(k),
                    );
                }
            }
            Err(e) => self.note(time_s, format!("set-point prediction: {e}")),
        }
    }

    fn note(&mut self, time_s: f64, message: String) {
        self.log.push(LogEntry { time_s, message });
    }

    /// The yaws in use (deg), each against its turbine's measured direction; `None` before
    /// the first re-optimisation.
    pub fn yaw_deg(&self) -> Option<&[f64]> {
        self.ffa.yaw_deg()
    }

    /// The predicted wake centres of the yaws in use (m; flow frame; NaN before the first).
    pub fn setpoint_m(&self) -> &[f64] {
        &self.setpoint_m
    }

    /// Turbine `k`'s predicted wake centre in `frame` (m; NaN before the first), what a
    /// feedback holding it compares with the lidar estimate in that frame (`ffa_fb`).
    /// [`Frame::Flow`]: as predicted, in the flow frame whose axis is the low-passed measured
    /// direction `flow_axis_deg` (the estimator's, the frame the offset is estimated in).
    /// [`Frame::Reference`]: the same point, the scan distance x downstream along that axis
    /// and y_f across it, seen from the axis of `reference_deg` (the controller's reference
    /// direction): y_r = −x·sin Δ + y_f·cos Δ with Δ = `flow_axis_deg` − `reference_deg`, as
    /// lidar-fit carries an estimate between the frames at a scan point 3 D down the axis. A
    /// NaN axis (no scan yet) reads as Δ = 0.
    pub fn setpoint_in_m(
        &self,
        k: usize,
        frame: Frame,
        flow_axis_deg: f64,
        reference_deg: f64,
    ) -> f64 {
        let flow_m = self.setpoint_m[k];
        match frame {
            Frame::Flow => flow_m,
            Frame::Reference => {
                let delta_deg = wrap_180(flow_axis_deg - reference_deg);
                if !delta_deg.is_finite() {
                    return flow_m;
                }
                let (sin, cos) = delta_deg.to_radians().sin_cos();
                -self.deflection.distance_m() * sin + flow_m * cos
            }
        }
    }

    /// The estimator's current estimate.
    pub fn estimate(&self) -> &Estimate {
        self.ffa.estimator().estimate()
    }

    /// The last re-optimisation.
    pub fn last_update(&self) -> Option<&AdaptiveUpdate> {
        self.last_update.as_ref()
    }

    /// Everything logged so far: events and kept-going errors.
    pub fn log(&self) -> &[LogEntry] {
        &self.log
    }

    /// Whether the last re-optimisation was the brute force (rows abreast).
    pub fn last_was_brute_force(&self) -> bool {
        self.optimiser.last_was_brute_force
    }
}

fn wrap_360(deg: f64) -> f64 {
    farm_controller::angle::wrap_360(deg)
}

/// An event as a log line.
fn describe(event: &AdaptiveEvent) -> String {
    match event {
        AdaptiveEvent::Diverged {
            reason,
            offset_deg,
            deflection_gain,
        } => format!(
            "estimate diverged ({reason:?}: offset {offset_deg:.3} deg, gain {deflection_gain:.3}): \
             the model's values used, the estimator restarted"
        ),
        AdaptiveEvent::EstimatesUsedChanged { from, to } => format!(
            "estimates in use: offset {} -> {}, gain {} -> {}",
            from.offset, to.offset, from.gain, to.gain
        ),
    }
}
