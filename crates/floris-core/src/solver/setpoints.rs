//! Set-points beside yaw: power set-points (derating) and active wake control, per turbine per
//! evaluation, for the operation models that take them (`simple-derating`, `mixed`, `awc`).
//!
//! [`FarmEvaluator::evaluate`] and the other yaw-only methods run every turbine without
//! derating or AWC (FLORIS's defaults: set-point 1e12 W, `baseline`); they never look at the
//! arrays here, so the yaw fast path is unchanged. [`FarmEvaluator::evaluate_setpoints`] copies
//! the given set-points in (no allocation) and solves.

use super::{FarmEvaluator, FarmResult};
use crate::error::{FlorisError, Result};
use crate::turbine::OperatingPoint;
use crate::turbine::operation::{
    self, AwcMode, Controls, OperationModel, POWER_SETPOINT_DEFAULT_W, awc, mixed,
};

/// Every set-point of one evaluation, input order. `None` means FLORIS's default for all
/// turbines (no derating, `baseline` AWC, amplitude 0).
#[derive(Debug, Clone, Copy, Default)]
pub struct Setpoints<'a> {
    /// Yaw set-points (deg, FLORIS sign).
    pub yaw_deg: &'a [f64],
    /// Power set-points (W), FLORIS's `power_setpoints`.
    pub power_setpoint_w: Option<&'a [f64]>,
    /// Active-wake-control modes, FLORIS's `awc_modes`.
    pub awc_mode: Option<&'a [AwcMode]>,
    /// Active-wake-control amplitudes (deg), FLORIS's `awc_amplitudes`.
    pub awc_amplitude_deg: Option<&'a [f64]>,
}

/// The per-turbine set-points besides yaw an evaluator holds (input order).
#[derive(Debug, Clone, Default)]
pub(super) struct ExtraSetpoints {
    /// Whether the arrays hold anything but the defaults.
    pub(super) active: bool,
    pub(super) power_setpoint_w: Vec<f64>,
    pub(super) awc_mode: Vec<AwcMode>,
    pub(super) awc_amplitude_deg: Vec<f64>,
    /// Some turbine type's operating point depends on its TI (`peak-shaving`).
    pub(super) any_ti_dependent: bool,
}

impl ExtraSetpoints {
    pub(super) fn new(n: usize, any_ti_dependent: bool) -> Self {
        Self {
            active: false,
            power_setpoint_w: vec![POWER_SETPOINT_DEFAULT_W; n],
            awc_mode: vec![AwcMode::Baseline; n],
            awc_amplitude_deg: vec![0.0; n],
            any_ti_dependent,
        }
    }

    /// Back to the defaults (yaw-only evaluation); free when already there.
    #[inline]
    pub(super) fn clear(&mut self) {
        if self.active {
            self.power_setpoint_w.fill(POWER_SETPOINT_DEFAULT_W);
            self.awc_mode.fill(AwcMode::Baseline);
            self.awc_amplitude_deg.fill(0.0);
            self.active = false;
        }
    }

    #[inline]
    pub(super) fn controls(&self, k: usize, yaw_rad: f64) -> Controls {
        if self.active {
            Controls {
                yaw_rad,
                power_setpoint_w: self.power_setpoint_w[k],
                awc_mode: self.awc_mode[k],
                awc_amplitude_deg: self.awc_amplitude_deg[k],
            }
        } else {
            Controls::yaw(yaw_rad)
        }
    }
}

impl FarmEvaluator {
    /// Solves at `setpoints` (yaw plus power set-points and AWC settings) and writes the
    /// results into `out`. Errors name the set-point: wrong length, NaN, a negative power
    /// set-point or amplitude, a `mixed` turbine both yawed and derated, a helix turbine at
    /// rated power (FLORIS refuses both).
    pub fn evaluate_setpoints(
        &mut self,
        setpoints: &Setpoints<'_>,
        out: &mut FarmResult,
    ) -> Result<()> {
        self.load_setpoints(setpoints)?;
        let cond = self.current_conditions()?;
        self.solve(setpoints.yaw_deg, &cond);
        self.check_awc_rated()?;
        self.write_results(setpoints.yaw_deg, out);
        Ok(())
    }

    /// Farm power only (W) at `setpoints`; see [`Self::evaluate_setpoints`].
    pub fn farm_power_w_setpoints(&mut self, setpoints: &Setpoints<'_>) -> Result<f64> {
        self.load_setpoints(setpoints)?;
        let cond = self.current_conditions()?;
        self.solve(setpoints.yaw_deg, &cond);
        self.check_awc_rated()?;
        Ok(self.farm_power_sum_w())
    }

    /// [`Self::sample`] at `setpoints`: the flow FLORIS samples with its power set-points and
    /// AWC settings (errors as [`Self::evaluate_setpoints`], except that the flow, like
    /// FLORIS's, is computed for a helix turbine at rated too).
    pub fn sample_setpoints(
        &mut self,
        setpoints: &Setpoints<'_>,
        points_m: &[[f64; 3]],
        quantity: super::PointQuantity,
        out: &mut [f64],
    ) -> Result<()> {
        self.load_setpoints(setpoints)?;
        self.sample_loaded(setpoints.yaw_deg, points_m, quantity, out)
    }

    /// [`Self::horizontal_plane`] at `setpoints` (see [`Self::sample_setpoints`]).
    pub fn horizontal_plane_setpoints(
        &mut self,
        setpoints: &Setpoints<'_>,
        height_m: f64,
        resolution: (usize, usize),
        bounds_m: Option<((f64, f64), (f64, f64))>,
    ) -> Result<super::HorizontalPlane> {
        self.load_setpoints(setpoints)?;
        self.horizontal_plane_loaded(setpoints.yaw_deg, height_m, resolution, bounds_m)
    }

    /// [`Self::flow_plane`] at the set-points `setpoints`.
    pub fn flow_plane_setpoints(
        &mut self,
        setpoints: &Setpoints<'_>,
        normal: super::PlaneNormal,
        coordinate_m: f64,
        resolution: (usize, usize),
        bounds_m: super::PlaneBounds,
    ) -> Result<super::FlowPlane> {
        self.load_setpoints(setpoints)?;
        self.flow_plane_loaded(
            setpoints.yaw_deg,
            normal,
            coordinate_m,
            resolution,
            bounds_m,
        )
    }

    fn load_setpoints(&mut self, s: &Setpoints<'_>) -> Result<()> {
        self.check_yaw(s.yaw_deg)?;
        let n = self.farm.len();
        let len = |field: &str, got: usize| -> Result<()> {
            if got == n {
                Ok(())
            } else {
                Err(FlorisError::WrongLength {
                    field: field.into(),
                    expected: n,
                    got,
                })
            }
        };
        let extra = &mut self.extra;
        extra.clear();
        if let Some(p) = s.power_setpoint_w {
            len("power_setpoint_w", p.len())?;
            for (k, &w) in p.iter().enumerate() {
                crate::error::non_negative(&format!("power_setpoint_w[{k}]"), w)?;
            }
            extra.power_setpoint_w.copy_from_slice(p);
        }
        if let Some(m) = s.awc_mode {
            len("awc_modes", m.len())?;
            extra.awc_mode.copy_from_slice(m);
        }
        if let Some(a) = s.awc_amplitude_deg {
            len("awc_amplitudes", a.len())?;
            for (k, &x) in a.iter().enumerate() {
                crate::error::non_negative(&format!("awc_amplitudes[{k}]"), x)?;
            }
            extra.awc_amplitude_deg.copy_from_slice(a);
        }
        extra.active = true;
        for k in 0..n {
            if self.farm.turbine(k).operation_model == OperationModel::Mixed {
                mixed::check(k, &extra.controls(k, s.yaw_deg[k].to_radians()))?;
            }
        }
        Ok(())
    }

    /// FLORIS refuses a helix turbine whose baseline power is at rated (`AWCTurbine.power`).
    fn check_awc_rated(&self) -> Result<()> {
        let Some(cond) = self.inflow.conditions else {
            return Ok(());
        };
        for k in 0..self.farm.len() {
            let t = self.farm.turbine(k);
            let helix = matches!(t.operation_model, OperationModel::Awc(_))
                && self.extra.awc_mode[k] == AwcMode::Helix;
            if helix {
                let v = self.state.rotor_average_mps[self.layout.position[k]];
                let base = operation::simple::operate(t, v, cond.air_density_kg_m3).power_w;
                if awc::near_rated(t, base) {
                    return Err(FlorisError::InvalidValue {
                        field: format!("awc_modes[{k}]"),
                        value: v,
                        reason: "helix at or near rated power: FLORIS's AWC model is not \
                                 defined above rated (rotor-average speed shown)",
                    });
                }
            }
        }
        Ok(())
    }

    /// The operating point of sorted turbine `i` (input turbine `k`) as the solver needs it:
    /// at its set-points and, for a TI-dependent model, the ambient TI (FLORIS's solver reads
    /// the TI field as it was before the solve).
    #[inline]
    pub(super) fn solver_operating_point(
        &self,
        i: usize,
        k: usize,
        air_density: f64,
        ambient_ti: f64,
    ) -> OperatingPoint {
        self.farm.turbine(k).operate(
            self.state.rotor_average_mps[i],
            &self.extra.controls(k, self.state.yaw_rad[i]),
            air_density,
            ambient_ti,
        )
    }

    /// The reported operating points of TI-dependent turbines from sorted position `start`:
    /// at their final rotor-mean TI, as FLORIS's `get_turbine_powers` evaluates them after the
    /// solve. Nothing to do for other models.
    pub(super) fn report_ti_dependent_points(&mut self, start: usize, air_density: f64) {
        if !self.extra.any_ti_dependent {
            return;
        }
        for i in start..self.farm.len() {
            let k = self.layout.order[i];
            let t = self.farm.turbine(k);
            if t.operation_model.depends_on_ti() {
                self.state.op[i] = t.operate(
                    self.state.rotor_average_mps[i],
                    &self.extra.controls(k, self.state.yaw_rad[i]),
                    air_density,
                    self.state.ti_mean[i],
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::turbine::OperationModel;
    use crate::{Farm, FarmModel, FlowConditions};

    /// Two derating turbines in a row, the evaluator set to 8 m/s from 270°.
    fn evaluator() -> FarmEvaluator {
        let mut t = crate::library::turbine("nrel_5MW").unwrap();
        t.operation_model = OperationModel::SimpleDerating;
        let farm = Farm::new(vec![0.0, 630.0], vec![0.0, 0.0], t).unwrap();
        let mut ev = FarmEvaluator::new(&farm, &FarmModel::default()).unwrap();
        ev.set_conditions(&FlowConditions::default()).unwrap();
        ev
    }

    #[test]
    fn sampling_at_setpoints_sees_the_derated_wake_and_leaves_no_state_behind() {
        let yaw = [0.0, 0.0];
        let derated = Setpoints {
            yaw_deg: &yaw,
            power_setpoint_w: Some(&[5e5, POWER_SETPOINT_DEFAULT_W]),
            ..Default::default()
        };
        let points = [[400.0, 0.0, 90.0]];
        let (mut free, mut at_setpoints, mut after) = ([0.0], [0.0], [0.0]);
        let mut ev = evaluator();
        ev.sample_points(&yaw, &points, &mut free).unwrap();
        ev.sample_setpoints(
            &derated,
            &points,
            crate::PointQuantity::Speed,
            &mut at_setpoints,
        )
        .unwrap();
        ev.sample_points(&yaw, &points, &mut after).unwrap();
        // A derated rotor thrusts less: more speed in its wake.
        assert!(at_setpoints[0] > free[0] + 0.1, "{at_setpoints:?} {free:?}");
        // The yaw-only method runs at the defaults again.
        assert_eq!(after, free);
        let plane = ev
            .horizontal_plane_setpoints(&derated, 90.0, (3, 3), None)
            .unwrap();
        let plane_free = ev.horizontal_plane(&yaw, 90.0, (3, 3), None).unwrap();
        assert!(
            plane
                .u_mps
                .iter()
                .zip(&plane_free.u_mps)
                .any(|(a, b)| a > b)
        );
        let bad = Setpoints {
            power_setpoint_w: Some(&[f64::NAN, 1e12]),
            ..derated
        };
        let e = ev
            .sample_setpoints(&bad, &points, crate::PointQuantity::Speed, &mut after)
            .unwrap_err();
        assert!(e.to_string().contains("power_setpoint_w[0]"), "{e}");
    }
}
