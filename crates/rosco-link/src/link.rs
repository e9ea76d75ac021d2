//! The I/O-free half of the server: ROSCO requests in, replies and log records out, the farm
//! controller stepped in between.
//!
//! - **IDs.** `ZMQ_ID` k (1..=N) is the controller's k-th turbine.
//! - **Measurements.** Wind direction from `NacHeading + NacVane` and the nacelle direction
//!   from `NacHeading` ([`HeadingConvention`]), speed from `HorWindV`; turbulence intensity is
//!   not measured by ROSCO, so the configured one is used.
//! - **Stepping.** The controller steps once every turbine has reported since its last step,
//!   at the latest time reported. A REP socket answers each request before the next is read,
//!   so each turbine is answered at once with the command of the last *completed* step: the
//!   command a turbine receives at time t comes from every turbine's measurements at the
//!   previous update (a one-step lag, the same for every turbine whatever the order of
//!   arrival). Before the first step the reply is the default (no offset).
//! - **Yaw.** ROSCO filters, deadbands and rate-limits its own yaw; farm-controller's rate
//!   limit is set non-binding here (one step may cover the whole circle), so its yaw is the
//!   bounded demand `feedforward + feedback`, sent as `ZMQ_YawOffset` with ROSCO's sign.
//!   Each step is fed the measured heading, never the controller's own integration.
//! - **Estimates.** A wake-centre estimate is used at every step until it is older than the
//!   feedback's dropout timeout; after that the turbine has none (the controller holds, then
//!   decays, its correction).
//! - **Scans.** With scan estimators ([`Link::with_scans`]) a raw lidar scan
//!   ([`crate::scan`]) is estimated on arrival by lidar-fit's estimator against the
//!   controller's reference direction and set-point for its turbine at the last step (the
//!   study's estimator, fed as the study feeds it); the averaged estimate, stamped with the
//!   scan's time, is then used as an estimate from the second socket is. Scans before the
//!   first step, out of order, or with a non-finite time are refused.
//! - **Time.** A request's `Time` may not lead the farm's time (the last step's) by more
//!   than `G` = [`MAX_STEP_PERIODS`](crate::MAX_STEP_PERIODS) periods, and must continue its
//!   turbine's clock ([`crate::clock`]: not before its last accepted time, at most `G` after
//!   it; two requests in order restart it). A round steps only when its time is after the
//!   last step's; one far before it means the farm's clock restarted, and the controller
//!   (with the estimates and scan estimators) starts again as built. An estimate's or scan's
//!   time may not lead the latest accepted request or scan time by more than `G`.
//! - **Bad input.** A malformed message, an unknown ID, a non-integer ID or status, a
//!   non-finite heading, vane or wind speed, or a refused `Time` (non-finite too) gets the
//!   default reply and an error in the record, never a panic. The turbine then counts as
//!   reported with missing (NaN) measurements, so the others are not held up (farm-controller
//!   degrades it; a turbine whose clock is stuck or broken does not stall the farm). A message
//!   of more (or fewer) than one frame is not ROSCO's: the default reply and an error, and the
//!   link is left as it was (no turbine is named by it).

use std::ops::Deref;

use farm_controller::{
    ConfigError, ControllerConfig, FarmController, MeasurementError, Measurements,
    TurbineMeasurement, YawTable,
};

use crate::clock::{Clocks, Round, TimeRefusal};
use crate::convention::HeadingConvention;
use crate::estimate::Estimate;
use crate::scan::{ScanError, ScanEstimators, ScanMessage, ScanOutcome, ScanRefused};
use crate::wire::{Reply, ReplyBytes, Request, WireError};

/// How requests map onto the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkConfig {
    /// How `NacHeading` and `NacVane` are measured.
    pub convention: HeadingConvention,
    /// The turbulence intensity given to the controller (fraction; ROSCO does not send one).
    pub turbulence_intensity: f64,
}

/// Why a request got the default reply, or an estimate was dropped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// The message is not one frame (ROSCO's client and an estimate sender send one).
    #[error("message has {frames} frames, expected 1")]
    Frames {
        /// Frames in the message.
        frames: usize,
    },
    /// The message could not be read.
    #[error("malformed message: {0}")]
    Wire(WireError),
    /// The ID is not 1..=N (or not an integer).
    #[error("unknown ZMQ_ID {id} (this farm has IDs 1..={n})")]
    UnknownId {
        /// The ID as sent.
        id: f64,
        /// Number of turbines.
        n: usize,
    },
    /// A value the controller needs is not finite, or the status is not an integer.
    #[error("turbine {id}: {field} = {value} is not usable")]
    BadValue {
        /// The turbine's ID.
        id: usize,
        /// The field (ROSCO's name).
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A request's, estimate's or scan's time is not believed ([`crate::clock`]).
    #[error("turbine {id}: time {time_s} s {refusal}")]
    Time {
        /// The turbine's ID.
        id: usize,
        /// The time sent (s).
        time_s: f64,
        /// Why it was refused.
        refusal: TimeRefusal,
    },
    /// A scan message could not be read.
    #[error("malformed scan: {0}")]
    ScanWire(ScanError),
    /// A scan was read but not estimated.
    #[error("turbine {id}: {error}")]
    Scan {
        /// The turbine's ID.
        id: usize,
        /// Why (in the message, so not a `source()`).
        error: ScanRefused,
    },
    /// A scan came before the controller's first step: there is no reference direction or
    /// set-point to estimate it against yet.
    #[error("turbine {id}: scan before the controller's first step (no reference yet)")]
    ScanBeforeFirstStep {
        /// The turbine's ID.
        id: usize,
    },
    /// A scan came to a link without scan estimators ([`Link::with_scans`]).
    #[error("this link estimates no scans")]
    NoScans,
    /// The scan estimators' settings are refused, or not one per turbine.
    #[error("scan estimators: {0}")]
    ScanSetup(String),
    /// The controller refused a step (its state is untouched; the previous commands stay).
    #[error("controller step at {time_s} s refused: {error}")]
    Step {
        /// The step's time (s).
        time_s: f64,
        /// Why (in the message, so not a `source()`).
        error: MeasurementError,
    },
}

// The wire error is in the message above, so it is not also the `source()`.
impl From<WireError> for LinkError {
    fn from(e: WireError) -> Self {
        Self::Wire(e)
    }
}

impl From<ScanError> for LinkError {
    fn from(e: ScanError) -> Self {
        Self::ScanWire(e)
    }
}

/// What the link did with one request.
#[derive(Debug, Clone)]
pub struct Exchange {
    /// The bytes to send back.
    pub reply_bytes: ReplyBytes,
    /// The reply.
    pub reply: Reply,
    /// The request, if it could be read.
    pub request: Option<Request>,
    /// The turbine (0-based), if the ID was known.
    pub turbine: Option<usize>,
    /// The wind direction derived from the request (deg, meteorological; NaN if none).
    pub wind_direction_deg: f64,
    /// Time of the controller step the reply's command comes from (NaN: none yet, default).
    pub command_time_s: f64,
    /// The feedforward part of the reply's command (deg, farm-controller's FLORIS sign).
    pub feedforward_yaw_deg: f64,
    /// The feedback part of the reply's command (deg, FLORIS sign).
    pub feedback_yaw_deg: f64,
    /// The farm direction the reply's feedforward was scheduled on (deg; NaN before a step).
    pub scheduled_direction_deg: f64,
    /// Why the reply is the default, if it is.
    pub error: Option<LinkError>,
    /// Whether this request completed a round and the controller stepped (a round whose time is
    /// not after the last step's completes without a step).
    pub stepped: bool,
    /// Whether that round found the farm's clock restarted, so that the controller (with the
    /// estimates and scan estimators) started again as built before it stepped.
    pub restarted: bool,
    /// Why that step was refused, if it was.
    pub step_error: Option<LinkError>,
}

impl Exchange {
    /// The default reply, nothing known of the request yet.
    fn default_reply() -> Self {
        Self {
            reply_bytes: Reply::default().to_bytes(),
            reply: Reply::default(),
            request: None,
            turbine: None,
            wind_direction_deg: f64::NAN,
            command_time_s: f64::NAN,
            feedforward_yaw_deg: 0.0,
            feedback_yaw_deg: 0.0,
            scheduled_direction_deg: f64::NAN,
            error: None,
            stepped: false,
            restarted: false,
            step_error: None,
        }
    }
}

/// The one frame of a message, or why there is not exactly one.
fn single_frame<F: Deref<Target = [u8]>>(frames: &[F]) -> Result<&[u8], LinkError> {
    match frames {
        [one] => Ok(one),
        _ => Err(LinkError::Frames {
            frames: frames.len(),
        }),
    }
}

/// What the link restarts from when the farm's clock restarts.
#[derive(Debug, Clone)]
struct Initial {
    controller: FarmController,
    scans: Option<ScanEstimators>,
}

/// The link: a farm controller and the state of every turbine's exchange.
#[derive(Debug, Clone)]
pub struct Link {
    controller: FarmController,
    config: LinkConfig,
    measurements: Measurements,
    reported: Vec<bool>,
    finished: Vec<bool>,
    clocks: Clocks,
    estimates: Vec<Option<Estimate>>,
    estimate_timeout_s: f64,
    /// The wake-centre estimators of raw scans, if the link takes them.
    scans: Option<ScanEstimators>,
    /// The controller and scan estimators as built.
    initial: Box<Initial>,
    /// The command of the last completed step, per turbine (ZMQ_YawOffset, deg).
    yaw_offset_deg: Vec<f64>,
    feedforward_yaw_deg: Vec<f64>,
    feedback_yaw_deg: Vec<f64>,
    command_time_s: f64,
    scheduled_direction_deg: f64,
    steps: u64,
}

impl Link {
    /// Builds the controller from `config` (with `table` if its feedforward is a table) for
    /// ROSCO: its rate limit made non-binding (ROSCO rate-limits the yaw itself).
    pub fn new(
        mut config: ControllerConfig,
        table: Option<YawTable>,
        link: LinkConfig,
    ) -> Result<Self, ConfigError> {
        if config.ts_s.is_finite() && config.ts_s > 0.0 {
            config.actuator.rate_deg_s = 360.0 / config.ts_s;
        }
        let estimate_timeout_s = config
            .feedback
            .as_ref()
            .map_or(0.0, |f| f.dropout_timeout_s);
        let controller = match table {
            Some(t) => FarmController::with_table(&config, t)?,
            None => FarmController::new(&config)?,
        };
        let n = controller.turbine_names().len();
        let clocks = Clocks::new(n, controller.ts_s());
        let missing = TurbineMeasurement {
            wind_direction_deg: f64::NAN,
            wind_speed_mps: f64::NAN,
            turbulence_intensity: f64::NAN,
            nacelle_direction_deg: f64::NAN,
            wake_centre_m: None,
        };
        Ok(Self {
            config: link,
            measurements: Measurements {
                turbines: vec![missing; n],
            },
            reported: vec![false; n],
            finished: vec![false; n],
            clocks,
            estimates: vec![None; n],
            estimate_timeout_s,
            scans: None,
            initial: Box::new(Initial {
                controller: controller.clone(),
                scans: None,
            }),
            controller,
            yaw_offset_deg: vec![0.0; n],
            feedforward_yaw_deg: vec![0.0; n],
            feedback_yaw_deg: vec![0.0; n],
            command_time_s: f64::NAN,
            scheduled_direction_deg: f64::NAN,
            steps: 0,
        })
    }

    /// The link with a wake-centre estimator per turbine (in ID order), so that it takes raw
    /// lidar scans ([`Link::on_scan`]) and feeds their averaged estimates to the controller.
    pub fn with_scans(
        mut self,
        estimators: &[lidar_fit::EstimatorConfig],
    ) -> Result<Self, LinkError> {
        let n = self.n_turbines();
        if estimators.len() != n {
            return Err(LinkError::ScanSetup(format!(
                "{} estimator settings for {n} turbines",
                estimators.len()
            )));
        }
        let scans =
            ScanEstimators::new(estimators).map_err(|e| LinkError::ScanSetup(e.to_string()))?;
        self.initial.scans = Some(scans.clone());
        self.scans = Some(scans);
        Ok(self)
    }

    /// Number of turbines (IDs 1..=N).
    pub fn n_turbines(&self) -> usize {
        self.reported.len()
    }

    /// The controller.
    pub fn controller(&self) -> &FarmController {
        &self.controller
    }

    /// Every turbine's latest measurement, as the controller was (or will be) stepped on it,
    /// with the wake estimates the last step took.
    pub fn measurements(&self) -> &Measurements {
        &self.measurements
    }

    /// Replaces the controller's fixed feedforward from its next step on
    /// ([`FarmController::set_fixed_feedforward`]: the hook of a feedforward the caller
    /// computes, such as the model-adaptive one).
    pub fn set_fixed_feedforward(
        &mut self,
        yaw_deg: &[f64],
        wake_centre_m: &[f64],
    ) -> Result<(), ConfigError> {
        self.controller
            .set_fixed_feedforward(yaw_deg, wake_centre_m)
    }

    /// Controller steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The time of the last step, which the current commands come from (s; `None` before the
    /// first step, and after a restart of the farm's clock until the next).
    pub fn step_time_s(&self) -> Option<f64> {
        Some(self.command_time_s).filter(|t| !t.is_nan())
    }

    /// Whether every turbine has sent its last call (iStatus −1).
    pub fn all_finished(&self) -> bool {
        self.finished.iter().all(|&f| f)
    }

    /// The current command of turbine `k`: (ZMQ_YawOffset, feedforward yaw, feedback yaw), deg.
    pub fn command(&self, k: usize) -> Option<(f64, f64, f64)> {
        Some((
            *self.yaw_offset_deg.get(k)?,
            self.feedforward_yaw_deg[k],
            self.feedback_yaw_deg[k],
        ))
    }

    /// Takes one wake-centre estimate message, every frame of it (one is expected).
    pub fn on_estimate_message<F: Deref<Target = [u8]>>(
        &mut self,
        frames: &[F],
    ) -> Result<Estimate, LinkError> {
        self.on_estimate(single_frame(frames)?)
    }

    /// Takes one wake-centre estimate (one frame's bytes). Its time may not lead the latest
    /// accepted request time by more than [`MAX_STEP_PERIODS`](crate::MAX_STEP_PERIODS) periods.
    pub fn on_estimate(&mut self, bytes: &[u8]) -> Result<Estimate, LinkError> {
        let e = Estimate::parse(bytes)?;
        let k = self.turbine_of(e.zmq_id)?;
        for (field, value) in [("time_s", e.time_s), ("wake_centre_m", e.wake_centre_m)] {
            if !value.is_finite() {
                return Err(LinkError::BadValue {
                    id: k + 1,
                    field,
                    value,
                });
            }
        }
        self.clocks.check_side_channel(k, e.time_s)?;
        self.estimates[k] = Some(e);
        Ok(e)
    }

    /// Takes one raw lidar scan message, every frame of it (one is expected).
    pub fn on_scan_message<F: Deref<Target = [u8]>>(
        &mut self,
        frames: &[F],
    ) -> Result<ScanOutcome, LinkError> {
        self.on_scan(single_frame(frames)?)
    }

    /// Takes one raw lidar scan (one frame's bytes, [`crate::scan`]): its turbine's estimator
    /// fits it against the controller's reference direction and set-point of the last step,
    /// and the averaged estimate (stamped with the scan's time) is what the following steps
    /// use until it is older than the feedback's dropout timeout. Its time may not lead the
    /// latest accepted request or scan time by more than
    /// [`MAX_STEP_PERIODS`](crate::MAX_STEP_PERIODS) periods (so one scan cannot put a
    /// turbine's scans out of order for the rest of the run). A refused scan changes nothing.
    /// Never panics.
    pub fn on_scan(&mut self, bytes: &[u8]) -> Result<ScanOutcome, LinkError> {
        let scan = ScanMessage::parse(bytes)?;
        let k = self.turbine_of(scan.zmq_id)?;
        let Some(scans) = self.scans.as_mut() else {
            return Err(LinkError::NoScans);
        };
        if self.command_time_s.is_nan() {
            return Err(LinkError::ScanBeforeFirstStep { id: k + 1 });
        }
        self.clocks.check_side_channel(k, scan.time_s)?;
        let command = &self.controller.commands().turbines[k];
        let outcome = scans
            .update(
                k,
                &scan,
                self.config.convention,
                command.reference_direction_deg,
                command.wake_centre_setpoint_m.unwrap_or(f64::NAN),
            )
            .map_err(|error| LinkError::Scan { id: k + 1, error })?;
        self.clocks.scan_taken(scan.time_s);
        self.estimates[k] = outcome.estimate_m.map(|wake_centre_m| Estimate {
            zmq_id: scan.zmq_id,
            time_s: scan.time_s,
            wake_centre_m,
        });
        Ok(outcome)
    }

    fn turbine_of(&self, id: f64) -> Result<usize, LinkError> {
        let n = self.n_turbines();
        if id.fract() == 0.0 && id >= 1.0 && id <= n as f64 {
            Ok(id as usize - 1)
        } else {
            Err(LinkError::UnknownId { id, n })
        }
    }

    /// The reason a request's values cannot be used, if there is one (its time is the
    /// clocks' to judge).
    fn check(k: usize, r: &Request) -> Result<(), LinkError> {
        let bad = |field, value| LinkError::BadValue {
            id: k + 1,
            field,
            value,
        };
        if r.i_status.fract() != 0.0 || !r.i_status.is_finite() {
            return Err(bad("iStatus", r.i_status));
        }
        for (field, value) in [
            ("NacHeading", r.nac_heading_deg),
            ("NacVane", r.nac_vane_deg),
            ("HorWindV", r.hor_wind_mps),
        ] {
            if !value.is_finite() {
                return Err(bad(field, value));
            }
        }
        if r.hor_wind_mps < 0.0 {
            return Err(bad("HorWindV", r.hor_wind_mps));
        }
        Ok(())
    }

    /// Handles one request message, every frame of it: the reply to send at once, and what
    /// happened. A message of other than one frame gets the default reply and
    /// [`LinkError::Frames`], and changes nothing. Never panics.
    pub fn on_message<F: Deref<Target = [u8]>>(&mut self, frames: &[F]) -> Exchange {
        match single_frame(frames) {
            Ok(bytes) => self.on_request(bytes),
            Err(e) => Exchange {
                error: Some(e),
                ..Exchange::default_reply()
            },
        }
    }

    /// Handles one request (one frame's bytes): the reply to send at once, and what happened.
    /// Never panics.
    pub fn on_request(&mut self, bytes: &[u8]) -> Exchange {
        let mut ex = Exchange::default_reply();
        let request = match Request::parse(bytes) {
            Ok(r) => r,
            Err(e) => {
                ex.error = Some(e.into());
                return ex;
            }
        };
        ex.request = Some(request);
        let k = match self.turbine_of(request.zmq_id) {
            Ok(k) => k,
            Err(e) => {
                ex.error = Some(e);
                return ex;
            }
        };
        ex.turbine = Some(k);
        let c = self.config.convention;
        let believed = self
            .clocks
            .accept(k, request.time_s, self.command_time_s)
            .and_then(|()| Self::check(k, &request));
        let m = &mut self.measurements.turbines[k];
        match believed {
            Ok(()) => {
                ex.wind_direction_deg =
                    c.wind_direction_deg(request.nac_heading_deg, request.nac_vane_deg);
                *m = TurbineMeasurement {
                    wind_direction_deg: ex.wind_direction_deg,
                    wind_speed_mps: request.hor_wind_mps,
                    turbulence_intensity: self.config.turbulence_intensity,
                    nacelle_direction_deg: c.nacelle_direction_deg(request.nac_heading_deg),
                    wake_centre_m: None,
                };
                ex.reply = Reply::with_yaw_offset(self.yaw_offset_deg[k]);
                ex.command_time_s = self.command_time_s;
                ex.feedforward_yaw_deg = self.feedforward_yaw_deg[k];
                ex.feedback_yaw_deg = self.feedback_yaw_deg[k];
                ex.scheduled_direction_deg = self.scheduled_direction_deg;
                #[allow(
                    clippy::float_cmp,
                    reason = "ROSCO sends its integer status -1 (last call) as a float"
                )]
                let last_call = request.i_status == -1.0;
                if last_call {
                    self.finished[k] = true;
                }
            }
            Err(e) => {
                // Missing, not wrong, for the controller: it degrades this turbine.
                m.wind_direction_deg = f64::NAN;
                m.wind_speed_mps = f64::NAN;
                m.nacelle_direction_deg = f64::NAN;
                ex.error = Some(e);
            }
        }
        ex.reply_bytes = ex.reply.to_bytes();
        self.reported[k] = true;
        if self.reported.iter().all(|&r| r) {
            self.complete_round(&mut ex);
        }
        ex
    }

    /// Every turbine has reported since the last round: step at the latest accepted time if it
    /// is after the last step's, hold if it is not far before it, restart the controller (and
    /// the estimates and scan estimators) if it is ([`crate::clock`]).
    fn complete_round(&mut self, ex: &mut Exchange) {
        // Finished turbines stay reported (their last measurement holds).
        for (r, &f) in self.reported.iter_mut().zip(&self.finished) {
            *r = f;
        }
        let time_s = self.clocks.latest_s();
        match self.clocks.round(time_s, self.command_time_s) {
            Round::Hold => return,
            Round::Restart => {
                self.restart();
                ex.restarted = true;
            }
            Round::Step => {}
        }
        ex.stepped = true;
        ex.step_error = self.step(time_s).err();
    }

    /// The farm's clock went back: the controller and scan estimators as built, no estimates,
    /// the default commands until the next step.
    fn restart(&mut self) {
        self.controller = self.initial.controller.clone();
        self.scans.clone_from(&self.initial.scans);
        self.clocks.forget_scans();
        self.estimates.fill(None);
        for v in [
            &mut self.yaw_offset_deg,
            &mut self.feedforward_yaw_deg,
            &mut self.feedback_yaw_deg,
        ] {
            v.fill(0.0);
        }
        self.command_time_s = f64::NAN;
        self.scheduled_direction_deg = f64::NAN;
    }

    /// One controller step at `time_s`, on every turbine's latest measurement.
    fn step(&mut self, time_s: f64) -> Result<(), LinkError> {
        for (m, e) in self.measurements.turbines.iter_mut().zip(&self.estimates) {
            m.wake_centre_m = e
                .filter(|e| time_s - e.time_s <= self.estimate_timeout_s)
                .map(|e| e.wake_centre_m);
        }
        let commands = self
            .controller
            .step(time_s, &self.measurements)
            .map_err(|error| LinkError::Step { time_s, error })?;
        for (k, cmd) in commands.turbines.iter().enumerate() {
            self.yaw_offset_deg[k] = self.config.convention.yaw_offset_deg(cmd.yaw_deg);
            self.feedforward_yaw_deg[k] = cmd.feedforward_yaw_deg;
            self.feedback_yaw_deg[k] = cmd.feedback_yaw_deg;
        }
        self.command_time_s = time_s;
        self.scheduled_direction_deg = self.controller.scheduled_conditions().wind_direction_deg;
        self.steps += 1;
        Ok(())
    }
}
