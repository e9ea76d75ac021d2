//! One closed-loop run: the simulator, the lidar wake estimator and the farm controller,
//! stepped together. Data flow of one step (docs/architecture.md): the simulator's
//! measurements → lidar fits → farm controller → nacelle commands → the simulator.

use farm_controller::angle::wrap_180;
use farm_controller::{PiGains, YawTable};
use lidar_fit::{Frame, NoiseModel};
use serde::Serialize;
use wake_dyn_sim::{
    FlowSnapshot, InflowEvent, LidarConfig, SimConfig, Simulation, YawActuatorConfig,
};

use crate::adaptive::{AdaptiveLoop, TurbineView};
use crate::config::{FeedbackTurbines, ScanChoice, StudyConfig};
use crate::controller::{Case, FixedFeedforward, Host, Inputs};
use crate::error::Result;
use crate::estimator::WakeEstimator;

/// Everything a run needs besides its case and disturbance.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The study.
    pub study: StudyConfig,
    /// The fixed feedforward: yaw per turbine (deg, FLORIS sign) and the desired wake centre
    /// per turbine (m, y' at 3 D).
    pub fixed: FixedFeedforward,
    /// The table of the scheduled feedforward (its wake centres already shifted by the same
    /// per-turbine offset as `fixed.wake_centre_m` from FLORIS's prediction).
    pub table: Option<YawTable>,
    /// PI gains (deg/m, deg/(m s)).
    pub gains: PiGains,
    /// The oracle's table on the plant's true model ([`crate::oracle::table`]); needed by
    /// [`Case::Oracle`] only.
    pub oracle_table: Option<YawTable>,
}

impl Setup {
    /// A setup for the cases that bring their own set-points or none (BL, FFA): a zero fixed
    /// feedforward, no tables, zero gains.
    pub fn without_feedforward(study: StudyConfig) -> Self {
        let n = study.case.farm.len();
        Self {
            study,
            fixed: FixedFeedforward {
                yaw_deg: vec![0.0; n],
                wake_centre_m: vec![0.0; n],
            },
            table: None,
            gains: PiGains {
                kp_deg_per_m: 0.0,
                ki_deg_per_m_s: 0.0,
            },
            oracle_table: None,
        }
    }
}

/// What one run recorded, one entry per simulator step.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Record {
    /// Time at the end of the step (s).
    pub time_s: Vec<f64>,
    /// Farm power (W).
    pub farm_power_w: Vec<f64>,
    /// Per turbine: yaw against the fixed mean wind direction (deg, FLORIS sign).
    pub yaw_deg: Vec<Vec<f64>>,
    /// The frame of `wake_estimate_m` (`[lidar] frame`: what a feedback holds).
    pub frame: Frame,
    /// Per turbine: averaged lidar wake-centre estimate (m; NaN before the first), in `frame`.
    pub wake_estimate_m: Vec<Vec<f64>>,
    /// Per turbine: the same scans' estimate in the other frame (m; NaN where none): one fit,
    /// both frames ([`lidar_fit::CentreEstimator::estimate_in_m`]).
    pub wake_estimate_other_frame_m: Vec<Vec<f64>>,
    /// Per turbine: the controller's wake-centre set-point (m; NaN for a case without one,
    /// [`Case::has_setpoints`]). A set-point is a wake position across the direction it was
    /// made for, so it is compared with the estimate in either frame.
    pub wake_setpoint_m: Vec<Vec<f64>>,
    /// Per turbine: the commanded yaw against the turbine's reference direction (deg, FLORIS
    /// sign; what the yaw bounds limit), held between control steps.
    pub yaw_command_deg: Vec<Vec<f64>>,
    /// Per turbine: the feedback's part of that command (deg; 0 without the feedback), held
    /// between control steps.
    pub feedback_yaw_deg: Vec<Vec<f64>>,
    /// The direction the controller schedules on (deg; its filtered front-row measured
    /// direction after the hysteresis), held between control steps.
    pub scheduled_direction_deg: Vec<f64>,
    /// Truth: the inflow direction at the first turbine (deg; wake-dyn-sim's
    /// `inflow_direction_deg`: the mean turned by drift and events, no turbulence, no bias).
    pub inflow_direction_deg: Vec<f64>,
    /// Per turbine: the simulator's true wake centre (m).
    pub wake_truth_m: Vec<Vec<f64>>,
    /// Flow snapshots at hub height (taken at the requested times).
    #[serde(skip)]
    pub snapshots: Vec<FlowSnapshot>,
    /// Per turbine: fresh lidar scans the estimator saw.
    pub lidar_scans: Vec<usize>,
    /// Per turbine: fresh scans that gave no estimate (counted dropouts).
    pub lidar_dropouts: Vec<usize>,
    /// Per turbine: non-finite sensor samples the loop received and handed on as missing
    /// ([`crate::faults::Supervisor::sanitise`]).
    pub non_finite_samples: Vec<usize>,
    /// The model-adaptive feedforward's log ([`Case::adapts`]; empty otherwise): its events
    /// (estimates coming into use, a divergence and the fallback) and kept-going errors.
    pub adaptive_log: Vec<crate::adaptive::LogEntry>,
    /// Its re-optimisations ([`Case::adapts`]), applied or held.
    #[serde(skip)]
    pub adaptive_updates: Vec<farm_controller::adapt::AdaptiveUpdate>,
    /// Its estimate at the end of the run ([`Case::adapts`]).
    #[serde(skip)]
    pub adaptive_estimate: Option<farm_controller::adapt::Estimate>,
}

/// What a run shows an observer after each simulator step ([`run_observed`]).
#[derive(Debug)]
pub struct StepView<'a> {
    /// The step's index (0 = the step from t = 0).
    pub step: usize,
    /// The commands computed at the start of this step, if it began with a control step.
    pub commands: Option<&'a farm_controller::YawCommands>,
    /// The supervision of every turbine at the last control step.
    pub supervision: &'a [crate::faults::Supervision],
    /// What the plant did over the step (the truth: powers, nacelle directions).
    pub plant: &'a wake_dyn_sim::Measurements,
    /// What the sensors reported after the step (faults applied, non-finite values as NaN).
    pub seen: &'a wake_dyn_sim::Measurements,
    /// The nacelle headings the plant was commanded for the step (deg, meteorological).
    pub nacelle_command_deg: &'a [f64],
}

/// One run's request.
#[derive(Debug, Clone, Copy)]
pub struct RunSpec {
    /// The control case.
    pub case: Case,
    /// Signed cross-wind (m/s); 0 for none.
    pub cross_wind_mps: f64,
    /// Whether to take the two flow snapshots (before and after the disturbance).
    pub snapshots: bool,
    /// Whether to fit the lidar scans of turbines without feedback too (`[controller]
    /// feedback_turbines`): their estimates are only recorded (time series, dropout counts),
    /// never fed back nor in the wake-error RMS, so the sweep leaves them out (a third of its
    /// fits on the 3×3 farm).
    pub estimate_all: bool,
    /// From when (s) the lidars scan and their scans are fitted for a case whose control
    /// uses no estimate (FF, FFS: the estimates only make their tracking figures, whose window
    /// is the run's last `error_window_s`); 0 = from the start. A case that feeds its
    /// estimates back (the feedback, `ffa`) scans from the start whatever this says. The plant
    /// is the same bits either way; the estimates before it are NaN.
    pub estimates_from_s: f64,
}

/// The simulator configuration of the study (no disturbance).
pub fn sim_config(study: &StudyConfig) -> Result<SimConfig> {
    let mut c = SimConfig::new(study.case.farm.clone(), study.flow())?;
    c.wake = study.case.model.wake;
    c.gch = study.case.model.gch;
    // The simulator runs the Gaussian deficit only, classic or with the GCH terms; the other
    // velocity models are refused here by name (before any feedforward is computed for them)
    // rather than run with physics FLORIS does not have.
    c.check_wake_model()?;
    c.rotor_grid_points = study.simulation.rotor_grid_points;
    let t = &study.turbulence;
    c.turbulence = t.enabled.then(|| t.sim_config());
    c.antithetic_turbulence = t.antithetic;
    c.direction_drift = study.disturbance.direction_drift;
    c.deflection_scale = study.plant.deflection_scale;
    c.expansion_scale = study.plant.expansion_scale;
    c.vane_bias_deg = study.plant.vane_bias_deg;
    c.actuator = YawActuatorConfig {
        rate_limit_deg_s: study.controller.rate_deg_s,
        min_yaw_deg: study.controller.yaw_min_deg,
        max_yaw_deg: study.controller.yaw_max_deg,
    };
    let d = study.case.farm.turbine(0).rotor_diameter_m;
    let l = &study.lidar;
    let pattern = match l.scan {
        // wake-dyn-sim steers the beams itself, onto the line where its truth is defined.
        ScanChoice::Steered => None,
        ScanChoice::Nacelle => Some(
            lidar_fit::ScanPattern::horizontal_line(
                floris_core::optimize::WAKE_CENTRE_DISTANCE_D * d,
                l.half_width_d * d,
                l.points,
            )
            .map_err(|e| crate::error::StudyError::InvalidValue {
                field: format!("lidar ({e})"),
                value: l.half_width_d,
                expected: "a valid scan line",
            })?,
        ),
    };
    c.lidar = Some(LidarConfig {
        pattern,
        steered_half_width_d: l.half_width_d,
        steered_points: l.points,
        scan_period_s: study.lidar.scan_period_s,
        noise: NoiseModel {
            sigma_mps: study.lidar.noise_sigma_mps,
            dropout_probability: study.lidar.dropout_probability,
            cnr: None,
        },
        scan_dropout_probability: l.scan_dropout_probability,
    });
    c.wake_centre_distance_d = floris_core::optimize::WAKE_CENTRE_DISTANCE_D;
    Ok(c)
}

/// The study's disturbance with a cross-wind of `cross_mps` (m/s, +y' to the left looking
/// downwind): `[disturbance] start_time_s` and `rise_time_s`.
pub fn cross_wind_event(study: &StudyConfig, cross_mps: f64) -> InflowEvent {
    let d = &study.disturbance;
    InflowEvent {
        start_time_s: d.start_time_s,
        rise_time_s: d.rise_time_s,
        along_mps: 0.0,
        cross_mps,
    }
}

/// Per turbine: whether it gets the feedback (`[controller] feedback_turbines`).
pub fn feedback_mask(study: &StudyConfig) -> Result<Vec<bool>> {
    match study.controller.feedback_turbines {
        FeedbackTurbines::All => Ok(vec![true; study.case.farm.len()]),
        FeedbackTurbines::Waking => crate::feedforward::waking_turbines(study),
    }
}

/// Runs one case from t = 0 to the study's end time, reporting progress every step.
pub fn run(setup: &Setup, spec: RunSpec, progress: &(dyn Fn(u64) + Sync)) -> Result<Record> {
    run_observed(setup, spec, progress, &mut |_| {})
}

/// [`run`], showing `observe` every step (the fault soak checks each, `crate::soak`).
///
/// The study's `[[faults]]` are injected (`crate::faults`): plant faults switched in the
/// simulator before each step, measurement faults applied to a copy of what it measured. The
/// loop then hands every non-finite sample on as missing (counted), and withholds the wake
/// estimate of a turbine that does not operate or whose yaw drive does not follow its command
/// ([`crate::faults::Supervisor`]); the estimator fits a turbine whose vane the controller
/// rejected against the reference direction instead.
pub fn run_observed(
    setup: &Setup,
    spec: RunSpec,
    progress: &(dyn Fn(u64) + Sync),
    observe: &mut dyn FnMut(&StepView<'_>),
) -> Result<Record> {
    let study = &setup.study;
    let mut config = sim_config(study)?;
    let d = &study.disturbance;
    if spec.cross_wind_mps != 0.0 {
        config.events = vec![cross_wind_event(study, spec.cross_wind_mps)];
    }
    let mean_direction_deg = study.flow().wind_direction_deg;
    let mut sim = Simulation::new(config, study.seed)?;
    let mut estimator = WakeEstimator::new(&sim, study)?;
    let mut ctrl = crate::controller::farm_controller(
        study,
        spec.case,
        Host::Simulator,
        Inputs {
            fixed: Some(&setup.fixed),
            table: setup.table.as_ref(),
            gains: Some(setup.gains),
            oracle_table: setup.oracle_table.as_ref(),
        },
    )?;
    // Turbines left out of the feedback get no wake estimate, so their correction stays 0.
    let fed_back = feedback_mask(study)?;
    let n = sim.farm().len();
    // The scans fitted: BL and the oracle use no estimate, and their nine fits a second would
    // only cost time.
    let uses_lidar = !matches!(spec.case, Case::Bl | Case::Oracle);
    // The adaptive feedforward takes every wake: an unyawed turbine's gives the offset alone.
    let adapts = spec.case.adapts();
    let fitted: Vec<bool> = (0..n)
        .map(|k| uses_lidar && (spec.estimate_all || adapts || fed_back[k]))
        .collect();
    // The oracle is handed the true inflow direction as the measured one (module `oracle`).
    let true_direction = spec.case == Case::Oracle;
    // A case whose control uses its estimates needs them from the start.
    let estimates_from_s = if spec.case.feedback() || adapts {
        0.0
    } else {
        spec.estimates_from_s
    };
    let mut scanning = estimates_from_s <= 0.0;
    // The other lidars need not scan (half of a 3×3 step's cost); the plant and the fitted
    // scans are the same bits either way.
    for (k, &on) in fitted.iter().enumerate() {
        if sim.lidar(k).is_some() {
            sim.set_lidar_scanning(k, on && scanning)?;
        }
    }
    let dt = study.simulation.dt_s;
    let steps = study.steps()?;
    // The controller runs every `ts_s`, a whole number of simulator steps (checked).
    let every = study.controller_every()?;
    let snapshot_times = [d.start_time_s, study.simulation.end_time_s];

    let mut rec = Record {
        frame: study.lidar.frame,
        yaw_deg: vec![Vec::with_capacity(steps); n],
        wake_estimate_m: vec![Vec::with_capacity(steps); n],
        wake_estimate_other_frame_m: vec![Vec::with_capacity(steps); n],
        wake_setpoint_m: vec![Vec::with_capacity(steps); n],
        yaw_command_deg: vec![Vec::with_capacity(steps); n],
        feedback_yaw_deg: vec![Vec::with_capacity(steps); n],
        wake_truth_m: vec![Vec::with_capacity(steps); n],
        ..Record::default()
    };
    let other_frame = study.lidar.frame.other();
    let mut meas = farm_controller::Measurements {
        turbines: vec![
            farm_controller::TurbineMeasurement {
                wind_direction_deg: mean_direction_deg,
                wind_speed_mps: 0.0,
                turbulence_intensity: 0.0,
                nacelle_direction_deg: mean_direction_deg,
                wake_centre_m: None,
            };
            n
        ],
    };
    // The model-adaptive feedforward: re-optimised on floris-core after the controller's
    // step, its yaws the controller's fixed feedforward from the next step on.
    let mut adaptive = if adapts {
        Some(AdaptiveLoop::new(study)?)
    } else {
        None
    };
    let mut views = vec![
        TurbineView {
            flow_axis_deg: f64::NAN,
            nacelle_direction_deg: f64::NAN,
            wake_centre_m: None,
        };
        n
    ];
    let mut adaptive_setpoint_m = vec![0.0; n];
    // The feedback around the adaptive feedforward holds its set-points.
    let holds = adapts && spec.case.feedback();
    let mut injector = crate::faults::FaultInjector::new(&study.faults, n);
    let mut supervisor = crate::faults::Supervisor::new(n);
    let mut supervision = vec![crate::faults::Supervision::default(); n];
    // What the sensors report: the simulator's measurements with the faults applied.
    let mut seen = sim.measurements().clone();
    supervisor.sanitise(&mut seen);
    let mut rejected_vane = vec![false; n];
    let mut commanded_nacelle_deg = vec![f64::NAN; n];
    let mut yaw_cmd_reference_deg = vec![0.0; n];
    let mut feedback_yaw_deg = vec![0.0; n];
    let mut scheduled_direction_deg = f64::NAN;
    let mut reference_deg = vec![mean_direction_deg; n];
    let mut setpoint_m: Vec<f64> = if spec.case.scheduled() {
        vec![f64::NAN; n]
    } else {
        setup.fixed.wake_centre_m.clone()
    };
    for step in 0..steps {
        let control = step % every == 0;
        if control {
            let time_s = sim.time_s();
            for k in 0..n {
                let t = &seen.turbines[k];
                supervision[k] = supervisor.update(
                    k,
                    time_s,
                    t.power_w,
                    t.nacelle_direction_deg,
                    commanded_nacelle_deg[k],
                );
                // The estimate in the frame of the direction the set-point is given against.
                if fitted[k] {
                    // A vane the controller rejected is no flow direction for the fit either.
                    let vane_deg = t.local_wind_direction_deg;
                    if rejected_vane[k] {
                        seen.turbines[k].local_wind_direction_deg = f64::NAN;
                    }
                    estimator.update_from(
                        &seen,
                        sim.lidar(k),
                        k,
                        reference_deg[k],
                        setpoint_m[k],
                    )?;
                    seen.turbines[k].local_wind_direction_deg = vane_deg;
                }
                let t = &seen.turbines[k];
                let m = &mut meas.turbines[k];
                m.wind_direction_deg = if true_direction {
                    sim.measurements().turbines[k].inflow_direction_deg
                } else {
                    t.local_wind_direction_deg
                };
                m.wind_speed_mps = t.rotor_average_velocity_mps;
                // The table is indexed by the case's ambient TI, so that is what the loop
                // reports; only a lost TI sensor (NaN) reaches the controller from the
                // measurement.
                m.turbulence_intensity = if t.turbulence_intensity.is_nan() {
                    f64::NAN
                } else {
                    study.flow().turbulence_intensity
                };
                m.nacelle_direction_deg = t.nacelle_direction_deg;
                m.wake_centre_m = estimator
                    .estimate_m(k)
                    .filter(|_| fed_back[k] && !supervision[k].withheld());
            }
            let commands = ctrl.step(time_s, &meas)?;
            for (k, c) in commands.turbines.iter().enumerate() {
                commanded_nacelle_deg[k] = c.nacelle_direction_deg;
                rejected_vane[k] =
                    c.measurement.direction == farm_controller::DirectionSource::Rejected;
                yaw_cmd_reference_deg[k] = c.yaw_deg;
                feedback_yaw_deg[k] = c.feedback_yaw_deg;
                reference_deg[k] = c.reference_direction_deg;
                if let Some(s) = c.wake_centre_setpoint_m {
                    setpoint_m[k] = s;
                }
            }
            scheduled_direction_deg = ctrl.scheduled_conditions().wind_direction_deg;
            if let Some(a) = adaptive.as_mut() {
                // The nacelle's own heading: the yaw it really has, feedforward + the
                // feedback's correction (`ffa_fb`), so the PI's moves read as yaw.
                for (k, v) in views.iter_mut().enumerate() {
                    *v = TurbineView {
                        flow_axis_deg: estimator.flow_axis_deg(k),
                        nacelle_direction_deg: seen.turbines[k].nacelle_direction_deg,
                        wake_centre_m: estimator
                            .estimate_in_m(k, Frame::Flow)
                            .filter(|_| !supervision[k].withheld()),
                    };
                }
                let flow = study.flow();
                let direction_deg = scheduled_direction_deg;
                let updated = a.step(
                    time_s,
                    &views,
                    direction_deg,
                    flow.wind_speed_mps,
                    flow.turbulence_intensity,
                );
                rec.adaptive_updates.extend(updated);
                // The model's background at the direction the wakes travel, the offset in use.
                estimator
                    .set_direction_offset_deg(a.last_update().map_or(0.0, |u| u.offset_deg))?;
                // With the feedback (`ffa_fb`) the set-points are handed in every step: in
                // the reference frame their conversion follows the flow axis and the
                // reference direction, which move between re-optimisations.
                if let (true, Some(yaw)) = (updated.is_some() || holds, a.yaw_deg()) {
                    // Without a feedback the set-points are not used; a turbine whose
                    // prediction failed keeps the controller's check (finite) with 0.
                    for (k, s) in adaptive_setpoint_m.iter_mut().enumerate() {
                        let p = a.setpoint_in_m(
                            k,
                            study.lidar.frame,
                            estimator.flow_axis_deg(k),
                            reference_deg[k],
                        );
                        *s = if p.is_finite() { p } else { 0.0 };
                    }
                    ctrl.set_fixed_feedforward(yaw, &adaptive_setpoint_m)?;
                }
            }
        }
        if !scanning && sim.time_s() >= estimates_from_s {
            for (k, &on) in fitted.iter().enumerate() {
                if on && sim.lidar(k).is_some() {
                    sim.set_lidar_scanning(k, true)?;
                }
            }
            scanning = true;
        }
        let start_s = sim.time_s();
        injector.apply_plant(&mut sim, start_s)?;
        // The controller's headings as it commands them: its yaw bounds are the only ones.
        let m = sim.step_to_headings(dt, &commanded_nacelle_deg)?;
        seen.clone_from(m);
        injector.apply_measurements(&mut seen);
        supervisor.sanitise(&mut seen);
        rec.time_s.push(m.time_s);
        rec.farm_power_w.push(m.farm_power_w);
        rec.scheduled_direction_deg.push(scheduled_direction_deg);
        rec.inflow_direction_deg.push(
            m.turbines
                .first()
                .map_or(f64::NAN, |t| t.inflow_direction_deg),
        );
        for (k, (t, &setpoint)) in m.turbines.iter().zip(&setpoint_m).enumerate() {
            rec.yaw_deg[k].push(wrap_180(mean_direction_deg - t.nacelle_direction_deg));
            rec.wake_truth_m[k].push(t.wake_centre_m);
            rec.wake_estimate_m[k].push(estimator.estimate_m(k).unwrap_or(f64::NAN));
            rec.wake_estimate_other_frame_m[k]
                .push(estimator.estimate_in_m(k, other_frame).unwrap_or(f64::NAN));
            rec.wake_setpoint_m[k].push(if spec.case.has_setpoints() {
                setpoint
            } else {
                f64::NAN
            });
            rec.yaw_command_deg[k].push(yaw_cmd_reference_deg[k]);
            rec.feedback_yaw_deg[k].push(feedback_yaw_deg[k]);
        }
        if spec.snapshots
            && snapshot_times
                .iter()
                .any(|&ts| (sim.time_s() - ts).abs() < 0.5 * dt)
        {
            rec.snapshots.push(snapshot(&sim)?);
        }
        observe(&StepView {
            step,
            commands: control.then(|| ctrl.commands()),
            supervision: &supervision,
            plant: sim.measurements(),
            seen: &seen,
            nacelle_command_deg: &commanded_nacelle_deg,
        });
        progress(1);
    }
    rec.lidar_scans = (0..n).map(|k| estimator.scans(k)).collect();
    rec.lidar_dropouts = (0..n).map(|k| estimator.dropouts(k)).collect();
    rec.non_finite_samples = supervisor.non_finite_samples.clone();
    if let Some(a) = adaptive {
        rec.adaptive_estimate = Some(*a.estimate());
        rec.adaptive_log = a.log().to_vec();
    }
    Ok(rec)
}

/// The hub-height flow over the farm and its surroundings.
fn snapshot(sim: &Simulation) -> Result<FlowSnapshot> {
    let farm = sim.farm();
    let d = farm.turbine(0).rotor_diameter_m;
    let (xs, ys) = (farm.layout_x_m(), farm.layout_y_m());
    let lo_hi = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    };
    let (x0, x1) = lo_hi(xs);
    let (y0, y1) = lo_hi(ys);
    Ok(sim.snapshot(
        (x0 - 2.0 * d, x1 + 6.0 * d),
        (y0 - 2.0 * d, y1 + 2.0 * d),
        240,
        120,
        farm.mean_hub_height_m(),
    )?)
}

#[cfg(test)]
mod tests {
    use super::sim_config;
    use crate::config::StudyConfig;

    /// Every velocity model without an observation-point form is refused by name for the
    /// simulator; the Gaussian one runs, classic and with the GCH terms (which reach the
    /// simulator's configuration).
    #[test]
    fn the_simulator_runs_gauss_and_gch_and_refuses_other_velocity_models_by_name() {
        let grid =
            "[farm]\ngrid = { rows = 2, columns = 1, spacing_x_d = 7.0, spacing_y_d = 5.0 }\n";
        let gch = format!(
            "{grid}[model]\nenable_secondary_steering = true\nenable_yaw_added_recovery = true\n\
             enable_transverse_velocities = true"
        );
        let study = StudyConfig::from_toml_str(&gch, std::path::Path::new(".")).unwrap();
        let config = sim_config(&study).unwrap();
        assert_eq!(config.gch, floris_core::wake::gch::GchTerms::ALL);
        for (model, deflection, turbulence, refused) in [
            ("gauss", "gauss", "crespo_hernandez", false),
            ("jensen", "gauss", "crespo_hernandez", true),
            ("turboparkgauss", "gauss", "crespo_hernandez", true),
            ("cc", "gauss", "crespo_hernandez", true),
            ("turbopark", "gauss", "crespo_hernandez", true),
            ("none", "gauss", "crespo_hernandez", true),
            // The empirical Gauss family (its own solver) reads as a case, and is refused here.
            (
                "empirical_gauss",
                "empirical_gauss",
                "wake_induced_mixing",
                true,
            ),
        ] {
            let text = format!(
                "{grid}[model]\nvelocity_model = \"{model}\"\ndeflection_model = \"{deflection}\"\n\
                 turbulence_model = \"{turbulence}\""
            );
            let study = StudyConfig::from_toml_str(&text, std::path::Path::new(".")).unwrap();
            match sim_config(&study) {
                Ok(_) => assert!(!refused, "{model} ran"),
                Err(e) => {
                    let msg = e.to_string();
                    assert!(refused, "{model}: {msg}");
                    assert!(msg.contains(model) && msg.contains("wake-dyn-sim"), "{msg}");
                }
            }
        }
    }
}
