//! `wakesteer serve <study.toml> --zmq tcp://*:5555 [--mode ffs] [--estimates tcp://*:5556 |
//! --scans tcp://*:5557 [--scan-log scans.csv]] [--gains FILE] [--heading compass]
//! [--timeout-s 600] [--log exchanges.csv] [--json]`:
//! the study's farm controller behind ROSCO's ZeroMQ wind-farm-control interface
//! (`crates/rosco-link`, docs/rosco.md). ZMQ_ID k is the study's turbine Tk.
//!
//! Modes: `bl` (no offset: ROSCO aligns each rotor with its wind), `ff` (the study's fixed
//! feedforward optimum, brute force with tied rows), `ffs` (the yaw table over
//! `[feedforward] table_directions_deg`, scheduled on the front row's measured direction),
//! and `ff_fb` / `ffs_fb` (plus the wake-position PI on estimates from `--estimates`, or on
//! raw lidar scans from `--scans` estimated by the study's `[lidar]` estimator, with the
//! FLORIS optimum's wake centres as set-points), and `ffa` (the model-adaptive feedforward:
//! the farm's wake-centre estimates from `--estimates`, in each turbine's measured-flow frame,
//! calibrate the model's direction offset and deflection gain online and the set-points are
//! re-optimised on floris-core every `[feedforward.adaptive] update_period_s`; its events —
//! the estimates coming into use, a divergent estimate falling back to the model's values —
//! and kept-going errors are logged on stderr as `wakesteer serve: ffa: …`), and `ffa_fb` (`ffa`
//! plus the wake-position PI on the same estimates, holding the adapted model's wake centres of
//! the adapted yaws in that flow frame). No message stops the server (bad input gets
//! the default reply and a line on stderr); it stops when every turbine has sent iStatus −1,
//! after `--timeout-s` without a message, or on SIGINT/SIGTERM, and then prints per turbine
//! the exchanges, errors, mean generator power and last yaw offset, and the handling latency.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use farm_controller::{ControllerConfig, PiGains, YawTable};
use rosco_link::{
    Event, Exchange, HeadingConvention, Link, LinkConfig, ScanOutcome, ServeOptions, Server,
    StopReason,
};
use serde::Serialize;

use wakesteer::config::StudyConfig;
use wakesteer::controller::{Case, FeedforwardSource, FixedFeedforward, Host, Inputs};
use wakesteer::estimator::estimator_config;
use wakesteer::feedforward;

/// How NacHeading and NacVane are measured (docs/conventions.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Heading {
    /// Clockwise from north (ROSCO's registry: "heading w.r.t. north").
    Compass,
    /// Counter-clockwise from the ground frame's +x (east) axis.
    CcwFromX,
}

/// Arguments of `wakesteer serve`.
#[derive(Debug, Clone, ClapArgs)]
pub struct Args {
    /// The study file (e.g. `configs/3x3.toml`).
    pub study: PathBuf,
    /// The REP endpoint to bind; ROSCO's `ZMQ_CommAddress` connects to it.
    #[arg(long)]
    pub zmq: String,
    /// A PULL endpoint to bind for wake-centre estimates `ID,time_s,wake_centre_m`.
    #[arg(long, conflicts_with = "scans")]
    pub estimates: Option<String>,
    /// A PULL endpoint to bind for raw lidar scans (docs/rosco.md, "Raw lidar scans"),
    /// estimated by the study's `[lidar]` estimator.
    #[arg(long)]
    pub scans: Option<String>,
    /// Write every scan's estimate here (CSV; floats as they round-trip).
    #[arg(long, requires = "scans")]
    pub scan_log: Option<PathBuf>,
    /// The controller: `bl`, `ff`, `ff_fb`, `ffs`, `ffs_fb`, `ffa` or `ffa_fb` (`ff-fb`,
    /// `ffs-fb`, `ffa-fb` read the same).
    #[arg(long, default_value = "ffs", value_parser = parse_case)]
    pub mode: Case,
    /// A gains file for the feedback modes [default: the study's `[controller] gains_file`].
    #[arg(long)]
    pub gains: Option<PathBuf>,
    /// How NacHeading and NacVane are measured.
    #[arg(long, value_enum, default_value_t = Heading::Compass)]
    pub heading: Heading,
    /// Stop after this long without a message (s).
    #[arg(long, default_value_t = 600.0)]
    pub timeout_s: f64,
    /// Write every exchange here (CSV).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One turbine's figures over the run.
#[derive(Debug, Default, Serialize)]
struct TurbineSummary {
    name: String,
    exchanges: u64,
    errors: u64,
    mean_gen_power_w: f64,
    last_yaw_offset_deg: f64,
    last_wind_direction_deg: f64,
    #[serde(skip)]
    power_sum_w: f64,
    #[serde(skip)]
    powers: u64,
}

#[derive(Debug, Serialize)]
struct Summary {
    mode: String,
    stop: &'static str,
    exchanges: u64,
    rejected: u64,
    controller_steps: u64,
    estimates: u64,
    scans: u64,
    scans_refused: u64,
    handling_median_us: f64,
    handling_p99_us: f64,
    turbines: Vec<TurbineSummary>,
}

/// A controller case's key (`--mode`).
fn parse_case(key: &str) -> std::result::Result<Case, String> {
    Case::from_key(key).map_err(|e| e.to_string())
}

/// The controller configuration of `case` on ROSCO turbines
/// ([`wakesteer::controller::controller_config`] with [`Host::Rosco`]), and its table if it has
/// one: the feedforward the case needs from the study's model (the brute-force optimum, or the
/// Serial-Refine table), the PI of `gains` (default: the study's gains file) if it has the
/// feedback.
pub fn controller_config(
    study: &StudyConfig,
    case: Case,
    gains: Option<&Path>,
) -> Result<(ControllerConfig, Option<YawTable>)> {
    let spec = case.spec();
    let fixed = match spec.feedforward {
        FeedforwardSource::Fixed => {
            Some(FixedFeedforward::of_optimum(&feedforward::optimum(study)?))
        }
        _ => None,
    };
    let table = match spec.feedforward {
        FeedforwardSource::Table => {
            let floris_table = feedforward::table(study, &|_, _| {})?;
            Some(feedforward::controller_table(&floris_table)?)
        }
        _ => None,
    };
    let gains = if spec.feedback {
        let g = wakesteer::gains::read(gains.unwrap_or(wakesteer::tasks::gains_path(study)))?;
        Some(PiGains {
            kp_deg_per_m: g.kp,
            ki_deg_per_m_s: g.ki,
        })
    } else {
        None
    };
    let inputs = Inputs {
        fixed: fixed.as_ref(),
        table: table.as_ref(),
        gains,
        oracle_table: None,
    };
    let config = wakesteer::controller::controller_config(study, case, Host::Rosco, inputs)?;
    Ok((config, table))
}

const LOG_HEADER: [&str; 17] = [
    "seq",
    "zmq_id",
    "i_status",
    "time_s",
    "nac_heading_deg",
    "nac_vane_deg",
    "wind_direction_deg",
    "hor_wind_mps",
    "gen_power_w",
    "yaw_offset_deg",
    "feedforward_yaw_deg",
    "feedback_yaw_deg",
    "scheduled_direction_deg",
    "command_time_s",
    "stepped",
    "handling_us",
    "error",
];

fn log_row(seq: u64, ex: &Exchange, handling_us: f64) -> Vec<String> {
    let r = ex.request;
    let f = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let error = ex
        .error
        .as_ref()
        .or(ex.step_error.as_ref())
        .map_or(String::new(), |e| e.to_string());
    vec![
        seq.to_string(),
        f(r.map(|r| r.zmq_id)),
        f(r.map(|r| r.i_status)),
        f(r.map(|r| r.time_s)),
        f(r.map(|r| r.nac_heading_deg)),
        f(r.map(|r| r.nac_vane_deg)),
        ex.wind_direction_deg.to_string(),
        f(r.map(|r| r.hor_wind_mps)),
        f(r.map(|r| r.gen_power_w)),
        ex.reply.yaw_offset_deg().to_string(),
        ex.feedforward_yaw_deg.to_string(),
        ex.feedback_yaw_deg.to_string(),
        ex.scheduled_direction_deg.to_string(),
        ex.command_time_s.to_string(),
        u8::from(ex.stepped).to_string(),
        format!("{handling_us:.1}"),
        error,
    ]
}

const SCAN_LOG_HEADER: [&str; 8] = [
    "seq",
    "turbine",
    "time_s",
    "single_m",
    "estimate_m",
    "reference_direction_deg",
    "expected_m",
    "error",
];

/// One row of the scan log: numbers in Rust's shortest round-trip form (`{}`), so a reader
/// gets the bits the estimator gave; an empty cell for none.
fn scan_row(seq: u64, result: &Result<ScanOutcome, rosco_link::LinkError>) -> Vec<String> {
    let f = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    match result {
        Ok(o) => vec![
            seq.to_string(),
            (o.turbine + 1).to_string(),
            o.time_s.to_string(),
            f(o.single_m),
            f(o.estimate_m),
            o.reference_direction_deg.to_string(),
            o.expected_m.to_string(),
            String::new(),
        ],
        Err(e) => {
            let mut row = vec![String::new(); SCAN_LOG_HEADER.len()];
            row[0] = seq.to_string();
            row[7] = e.to_string();
            row
        }
    }
}

/// The q-quantile of sorted values (nearest rank).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// Sets `stop` on SIGINT or SIGTERM (the server then ends as on its timeout: log flushed,
/// summary printed, exit 0); a second signal while the first is pending ends the process at
/// once, as a signal would without the handler.
fn stop_on_signals(stop: &Arc<AtomicBool>) -> Result<()> {
    #[cfg(unix)]
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // Registered first, so it sees the flag as the earlier signal left it.
        signal_hook::flag::register_conditional_shutdown(signal, 130, Arc::clone(stop))
            .context("installing the signal handlers")?;
        signal_hook::flag::register(signal, Arc::clone(stop))
            .context("installing the signal handlers")?;
    }
    #[cfg(not(unix))]
    let _ = stop;
    Ok(())
}

/// Runs `wakesteer serve`.
pub fn run(args: Args) -> Result<()> {
    if !(args.timeout_s.is_finite() && args.timeout_s > 0.0) {
        bail!("--timeout-s must be finite and > 0, got {}", args.timeout_s);
    }
    let study = StudyConfig::from_path(&args.study)?;
    // Refused before the feedforward is solved or a gains file read.
    let adapts = args.mode.adapts();
    if adapts && args.scans.is_some() {
        bail!(
            "--mode {} takes flow-frame wake estimates from --estimates, not --scans",
            args.mode.key()
        );
    }
    let (config, table) = controller_config(&study, args.mode, args.gains.as_deref())?;
    for (flag, given) in [
        ("--estimates", args.estimates.is_some() && !adapts),
        ("--scans", args.scans.is_some()),
    ] {
        if given && config.feedback.is_none() {
            bail!(
                "{flag} needs a feedback mode (--mode ff_fb or ffs_fb), got {}",
                args.mode.key()
            );
        }
    }
    let link_config = LinkConfig {
        convention: match args.heading {
            Heading::Compass => HeadingConvention::Compass,
            Heading::CcwFromX => HeadingConvention::CounterClockwiseFromX,
        },
        turbulence_intensity: study.flow().turbulence_intensity,
    };
    let mut link = Link::new(config, table, link_config)?;
    if args.scans.is_some() {
        // The study's estimator, one per turbine for its rotor (what `wakesteer study` runs).
        let farm = &study.case.farm;
        let estimators = (0..farm.len())
            .map(|k| estimator_config(&study.lidar, farm.turbine(k).rotor_diameter_m))
            .collect::<wakesteer::Result<Vec<_>>>()?;
        link = link.with_scans(&estimators)?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    stop_on_signals(&stop)?;
    let server = Server::bind(ServeOptions {
        zmq: args.zmq.clone(),
        estimates: args.estimates.clone(),
        scans: args.scans.clone(),
        timeout_s: args.timeout_s,
        stop: Some(stop),
    })?;
    eprintln!(
        "wakesteer serve: {} turbines (ZMQ_ID 1..={}), mode {}, listening on {}{}{}",
        link.n_turbines(),
        link.n_turbines(),
        args.mode.key(),
        server.endpoint().unwrap_or_else(|| args.zmq.clone()),
        server
            .estimates_endpoint()
            .map_or(String::new(), |e| format!(", estimates on {e}")),
        server
            .scans_endpoint()
            .map_or(String::new(), |e| format!(", scans on {e}"))
    );
    let mut log = match &args.log {
        Some(path) => {
            let mut w = csv::Writer::from_path(path)
                .with_context(|| format!("writing {}", path.display()))?;
            w.write_record(LOG_HEADER)?;
            Some(w)
        }
        None => None,
    };
    let names = link.controller().turbine_names().to_vec();
    let mut turbines: Vec<TurbineSummary> = names
        .iter()
        .map(|name| TurbineSummary {
            name: name.clone(),
            last_yaw_offset_deg: f64::NAN,
            last_wind_direction_deg: f64::NAN,
            ..Default::default()
        })
        .collect();
    let mut scan_log = match &args.scan_log {
        Some(path) => {
            let mut w = csv::Writer::from_path(path)
                .with_context(|| format!("writing {}", path.display()))?;
            w.write_record(SCAN_LOG_HEADER)?;
            Some(w)
        }
        None => None,
    };
    let (mut seq, mut rejected, mut estimates) = (0u64, 0u64, 0u64);
    let (mut scans, mut scans_refused) = (0u64, 0u64);
    let mut handling_us = Vec::new();
    let (mut log_error, mut scan_log_error) = (None, None);
    let mut adaptive = if adapts {
        Some(AdaptiveServe::new(&study)?)
    } else {
        None
    };
    let stop = server.serve_with(&mut link, |event, link| {
        if let Some(a) = adaptive.as_mut() {
            a.on_event(&event, link);
        }
        match event {
            Event::Exchange { exchange, handling } => {
                let us = handling.as_secs_f64() * 1e6;
                handling_us.push(us);
                if let Some(e) = exchange.error.as_ref().or(exchange.step_error.as_ref()) {
                    eprintln!("wakesteer serve: exchange {seq}: {e} (replied with the defaults)");
                }
                match exchange.turbine {
                    Some(k) => {
                        let t = &mut turbines[k];
                        t.exchanges += 1;
                        if exchange.error.is_some() {
                            t.errors += 1;
                        } else if let Some(r) = exchange.request {
                            // A non-finite power is the client's garbage, not a mean's term.
                            if r.gen_power_w.is_finite() {
                                t.power_sum_w += r.gen_power_w;
                                t.powers += 1;
                            }
                            t.last_yaw_offset_deg = exchange.reply.yaw_offset_deg();
                            t.last_wind_direction_deg = exchange.wind_direction_deg;
                        }
                    }
                    None => rejected += 1,
                }
                if let Some(w) = log.as_mut()
                    && log_error.is_none()
                    && let Err(e) = w.write_record(log_row(seq, exchange, us))
                {
                    log_error = Some(e);
                }
                seq += 1;
            }
            Event::Estimate(result) => match result {
                Ok(_) => estimates += 1,
                Err(e) => eprintln!("wakesteer serve: estimate refused: {e}"),
            },
            Event::Scan(result) => {
                match result {
                    Ok(_) => scans += 1,
                    Err(e) => {
                        scans_refused += 1;
                        eprintln!("wakesteer serve: scan refused: {e}");
                    }
                }
                if let Some(w) = scan_log.as_mut()
                    && scan_log_error.is_none()
                    && let Err(e) = w.write_record(scan_row(scans + scans_refused, result))
                {
                    scan_log_error = Some(e);
                }
            }
        }
    })?;
    if let Some(e) = log_error {
        return Err(e).context("writing the exchange log");
    }
    if let Some(e) = scan_log_error {
        return Err(e).context("writing the scan log");
    }
    if let Some(mut w) = log {
        w.flush()?;
    }
    if let Some(mut w) = scan_log {
        w.flush()?;
    }
    for t in &mut turbines {
        t.mean_gen_power_w = if t.powers > 0 {
            t.power_sum_w / t.powers as f64
        } else {
            f64::NAN
        };
    }
    handling_us.sort_by(f64::total_cmp);
    let summary = Summary {
        mode: args.mode.key().to_string(),
        stop: match stop {
            StopReason::AllFinished => "all turbines sent iStatus -1",
            StopReason::Timeout => "timeout",
            StopReason::Stopped => "signal",
        },
        exchanges: seq,
        rejected,
        controller_steps: link.steps(),
        estimates,
        scans,
        scans_refused,
        handling_median_us: quantile(&handling_us, 0.5),
        handling_p99_us: quantile(&handling_us, 0.99),
        turbines,
    };
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&summary)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{} exchanges ({} rejected), {} controller steps, {} estimates, {} scans ({} refused); \
         stopped: {}",
        summary.exchanges,
        summary.rejected,
        summary.controller_steps,
        summary.estimates,
        summary.scans,
        summary.scans_refused,
        summary.stop
    )?;
    writeln!(
        out,
        "handling latency: median {:.1} us, p99 {:.1} us",
        summary.handling_median_us, summary.handling_p99_us
    )?;
    writeln!(
        out,
        " turbine  exchanges  errors  mean_power_MW  last_wind_deg  last_yaw_offset_deg"
    )?;
    for t in &summary.turbines {
        writeln!(
            out,
            " {:7}  {:9}  {:6}  {:13.4}  {:13.2}  {:19.3}",
            t.name,
            t.exchanges,
            t.errors,
            t.mean_gen_power_w / 1e6,
            t.last_wind_direction_deg,
            t.last_yaw_offset_deg
        )?;
    }
    Ok(())
}

/// The model-adaptive feedforward behind the link (`--mode ffa`, `ffa_fb`): the latest
/// estimate per turbine from `--estimates`, and after every controller step the adaptive
/// loop's step on the link's measurements (the nacelle directions the turbines report: with
/// the feedback, the yaw it really has, feedforward + correction); a new set of yaws becomes
/// the controller's fixed feedforward, its predicted wake centres (in the estimates' flow
/// frame) the set-points the feedback holds.
struct AdaptiveServe {
    ffa: wakesteer::adaptive::AdaptiveLoop,
    /// (time, wake centre) of each turbine's latest estimate.
    latest: Vec<Option<(f64, f64)>>,
    views: Vec<wakesteer::adaptive::TurbineView>,
    setpoint_m: Vec<f64>,
    turbulence_intensity: f64,
    logged: usize,
}

impl AdaptiveServe {
    fn new(study: &StudyConfig) -> Result<Self> {
        let n = study.case.farm.len();
        Ok(Self {
            ffa: wakesteer::adaptive::AdaptiveLoop::new(study)?,
            latest: vec![None; n],
            views: vec![
                wakesteer::adaptive::TurbineView {
                    flow_axis_deg: f64::NAN,
                    nacelle_direction_deg: f64::NAN,
                    wake_centre_m: None,
                };
                n
            ],
            setpoint_m: vec![0.0; n],
            turbulence_intensity: study.flow().turbulence_intensity,
            logged: 0,
        })
    }

    fn on_event(&mut self, event: &Event<'_>, link: &mut Link) {
        match event {
            Event::Estimate(Ok(e)) => {
                // The link took it, so its ID names a turbine.
                let k = (e.zmq_id as usize).wrapping_sub(1);
                if let Some(slot) = self.latest.get_mut(k) {
                    *slot = Some((e.time_s, e.wake_centre_m));
                }
            }
            Event::Exchange { exchange, .. } if exchange.stepped => {
                self.after_step(exchange.command_time_s, link);
            }
            _ => {}
        }
    }

    /// The adaptive loop after a controller step at `time_s`: each turbine's estimate (if
    /// fresher than the feedback's dropout timeout) in the frame of its measured wind
    /// direction, its yaw against that direction.
    fn after_step(&mut self, time_s: f64, link: &mut Link) {
        let timeout_s = wakesteer::controller::DROPOUT_TIMEOUT_S;
        for ((v, m), latest) in self
            .views
            .iter_mut()
            .zip(&link.measurements().turbines)
            .zip(&self.latest)
        {
            *v = wakesteer::adaptive::TurbineView {
                flow_axis_deg: m.wind_direction_deg,
                nacelle_direction_deg: m.nacelle_direction_deg,
                wake_centre_m: latest
                    .filter(|(t, _)| time_s - t <= timeout_s)
                    .map(|(_, c)| c),
            };
        }
        let scheduled = link.controller().scheduled_conditions();
        let updated = self.ffa.step(
            time_s,
            &self.views,
            scheduled.wind_direction_deg,
            scheduled.wind_speed_mps,
            self.turbulence_intensity,
        );
        if let (Some(_), Some(yaw)) = (updated, self.ffa.yaw_deg()) {
            // `ffa_fb`'s set-points, in the estimates' frame; unused by `ffa`. Kept finite.
            for (s, &p) in self.setpoint_m.iter_mut().zip(self.ffa.setpoint_m()) {
                *s = if p.is_finite() { p } else { 0.0 };
            }
            if let Err(e) = link.set_fixed_feedforward(yaw, &self.setpoint_m) {
                eprintln!("wakesteer serve: ffa: yaws refused by the controller: {e}");
            }
        }
        for entry in &self.ffa.log()[self.logged..] {
            eprintln!(
                "wakesteer serve: ffa: t = {} s: {}",
                entry.time_s, entry.message
            );
        }
        self.logged = self.ffa.log().len();
    }
}
