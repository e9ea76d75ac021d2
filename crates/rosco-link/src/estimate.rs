//! Wake-centre estimates on the second socket: `ID,time_s,wake_centre_m` (text, NUL optional),
//! with ID the turbine's `ZMQ_ID`, `time_s` on the simulation's clock and the wake centre in
//! farm-controller's frame (docs/conventions.md: y' in the turbine frame at the table's
//! distance, metres).

use crate::wire::{WireError, parse_values};

/// One wake-centre estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The turbine's `ZMQ_ID` (as sent).
    pub zmq_id: f64,
    /// When it was measured (s, simulation time).
    pub time_s: f64,
    /// Wake centre (m).
    pub wake_centre_m: f64,
}

const FIELDS: [&str; 3] = ["ID", "time_s", "wake_centre_m"];

impl Estimate {
    /// Parses one estimate message; never panics.
    pub fn parse(bytes: &[u8]) -> Result<Self, WireError> {
        let [zmq_id, time_s, wake_centre_m] = parse_values(bytes, &FIELDS)?;
        Ok(Self {
            zmq_id,
            time_s,
            wake_centre_m,
        })
    }

    /// The message form.
    pub fn to_bytes(&self) -> Vec<u8> {
        format!("{},{},{}", self.zmq_id, self.time_s, self.wake_centre_m).into_bytes()
    }
}
