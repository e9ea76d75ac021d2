//! What the model-adaptive feedforward (`ffa`, issue 24 item 4) does in the study's turbulent
//! inflow without a disturbance: every re-optimisation (the estimated true direction, the
//! offset and gain used, whether the new yaws were applied or refused by the branch hold, their
//! predicted gain over the held ones) and the estimate at the end, for a branch hold `h` (deg;
//! `[feedforward.adaptive] branch_hysteresis_deg`, 0 = none), an end time and a seed, with the front turbine's nacelle yaw at each update
//! (docs/validation.md, "Controllers of issue 24").
//!
//! ```text
//! cargo run -p wakesteer --release --example ffa_estimates [-- h [end_s [seed]]]
//! ```
use wakesteer::closed_loop::{RunSpec, Setup, run};
use wakesteer::config::StudyConfig;
use wakesteer::controller::Case;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/3x3.toml");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let hold: f64 = args.next().map_or(Ok(2.5), |a| a.parse())?;
    let end: f64 = args.next().map_or(Ok(1500.0), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(1), |a| a.parse())?;
    let mut study = StudyConfig::from_path(STUDY)?;
    study.seed = seed;
    study.simulation.end_time_s = end;
    study.feedforward.adaptive.branch_hysteresis_deg = hold;
    let setup = Setup::without_feedforward(study.clone());
    let spec = RunSpec {
        case: Case::Ffa,
        cross_wind_mps: 0.0,
        snapshots: false,
        estimate_all: false,
        estimates_from_s: 0.0,
    };
    let rec = run(&setup, spec, &|_| {})?;
    for u in &rec.adaptive_updates {
        println!(
            "t {:6.0} dir {:7.2} b {:+.2} k {:.3} applied {} held {} gain {:+.4} T1 yaw {:+.1}",
            u.time_s,
            u.direction_deg,
            u.offset_deg,
            u.deflection_gain,
            u.applied,
            u.branch_held,
            u.predicted_gain(),
            rec.time_s
                .iter()
                .position(|&t| t >= u.time_s)
                .map_or(f64::NAN, |i| rec.yaw_deg[0][i])
        );
    }
    println!("final estimate {:?}", rec.adaptive_estimate);
    Ok(())
}
