//! Plant faults a test or a fault soak switches on and off between steps: a stuck yaw drive,
//! a shut-down turbine (no power, no thrust, so no wake) and a misaligned lidar. Each is a
//! per-turbine flag or offset the step reads; all off by default.

use crate::error::SimError;
use crate::sim::Simulation;

impl Simulation {
    fn fault_turbine(&self, field: &str, k: usize) -> Result<usize, SimError> {
        let n = self.farm().len();
        if k < n {
            Ok(k)
        } else {
            Err(SimError::OutOfRange {
                field: format!("{field} turbine index"),
                value: k as f64,
                expected: "an index of the farm's turbines",
            })
        }
    }

    /// Sticks (or frees) turbine `k`'s yaw drive: while stuck, the nacelle does not move
    /// whatever the command.
    pub fn set_yaw_stuck(&mut self, k: usize, stuck: bool) -> Result<(), SimError> {
        let k = self.fault_turbine("set_yaw_stuck", k)?;
        self.actuators[k].set_stuck(stuck);
        Ok(())
    }

    /// Shuts turbine `k` down (or restarts it): from the next step it produces no power and
    /// sheds no thrust (its observation points carry Ct = 0, so no deficit and no deflection).
    pub fn set_shut_down(&mut self, k: usize, shut_down: bool) -> Result<(), SimError> {
        let k = self.fault_turbine("set_shut_down", k)?;
        self.faults.shut_down[k] = shut_down;
        Ok(())
    }

    /// Turbine `k`'s lidar mounting error (deg, counter-clockwise seen from above, |·| < 45):
    /// the beams point `offset_deg` off the direction the lidar believes (the nacelle's).
    pub fn set_lidar_offset_deg(&mut self, k: usize, offset_deg: f64) -> Result<(), SimError> {
        let k = self.fault_turbine("set_lidar_offset_deg", k)?;
        if !(offset_deg.is_finite() && offset_deg.abs() < 45.0) {
            return Err(SimError::OutOfRange {
                field: "lidar offset (deg)".into(),
                value: offset_deg,
                expected: "finite, |offset| < 45",
            });
        }
        self.faults.lidar_offset_deg[k] = offset_deg;
        Ok(())
    }

    /// Whether turbine `k` is shut down ([`Simulation::set_shut_down`]).
    pub fn is_shut_down(&self, k: usize) -> bool {
        self.faults.shut_down.get(k).copied().unwrap_or(false)
    }

    /// Whether turbine `k`'s yaw drive is stuck ([`Simulation::set_yaw_stuck`]).
    pub fn is_yaw_stuck(&self, k: usize) -> bool {
        self.actuators.get(k).is_some_and(|a| a.is_stuck())
    }
}
