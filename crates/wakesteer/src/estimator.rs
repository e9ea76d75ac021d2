//! The study's wake-centre estimation: lidar-fit's estimator ([`lidar_fit::CentreEstimator`],
//! the wake test, frames, centre rule and averaging) per turbine, set up from `[lidar]`
//! ([`estimator_config`]) and fed from the simulator's measurements, with the study's model's
//! prediction of the other turbines' wakes at each scan as the fit's background
//! ([`lidar_fit::Fitter::fit_los_with_background`]): a waked turbine's scan also shows the
//! upstream wake, which would otherwise pull the estimate (docs/lidar-fit.md). `wakesteer
//! serve` runs the same estimator on the scans a farm's lidars send (without the background).

use floris_core::wake::combination::CombinationModel;
use floris_core::{Farm, FarmEvaluator, FlowConditions};
use lidar_fit::{
    CentreEstimator, EstimatorConfig, FitConfig, Lidar, Reference, Scan, Superposition,
};
use wake_dyn_sim::{Measurements, Simulation};

use crate::config::{LidarSection, StudyConfig};
use crate::error::Result;

/// The estimator settings of `[lidar]` for a rotor of diameter `rotor_diameter_m`: lidar-fit's
/// fit defaults for the rotor with `[lidar] gaussians`, and the section's rule, frame, flow
/// time constant, wake test and averaging window.
pub fn estimator_config(lidar: &LidarSection, rotor_diameter_m: f64) -> Result<EstimatorConfig> {
    let mut fit = FitConfig::for_rotor(rotor_diameter_m);
    fit.gaussians = lidar.gaussians;
    Ok(EstimatorConfig {
        fit,
        rule: lidar.centre_rule,
        frame: lidar.frame,
        scan_period_s: lidar.scan_period_s,
        flow_time_constant_s: lidar.flow_time_constant_s,
        min_deficit_fraction: lidar.min_deficit_fraction,
        averaging_scans: lidar.averaging_scans()?,
    })
}

/// The wake-centre estimator of every turbine.
#[derive(Debug, Clone)]
pub struct WakeEstimator {
    turbines: Vec<CentreEstimator>,
    /// Per turbine; none in a farm of one.
    background: Vec<Option<Background>>,
    /// The offset of the reference direction from the direction the wakes travel (deg;
    /// [`WakeEstimator::set_direction_offset_deg`]).
    direction_offset_deg: f64,
}

/// The model's time-mean deficit of the *other* turbines' wakes at one turbine's focus points,
/// as a fraction of the free stream at each point's height: the farm without the turbine,
/// solved at the reference direction with the other turbines' yaws (their nacelles against
/// that direction), recomputed only when one of these changes.
#[derive(Debug, Clone)]
struct Background {
    evaluator: FarmEvaluator,
    /// Indices (in the full farm) of the evaluator's turbines.
    others: Vec<usize>,
    flow: FlowConditions,
    reference_height_m: f64,
    /// The inputs of the last prediction and the prediction.
    direction_deg: f64,
    yaw_deg: Vec<f64>,
    points_m: Vec<[f64; 3]>,
    speed_mps: Vec<f64>,
    deficit: Vec<f64>,
}

impl Background {
    fn new(study: &StudyConfig, k: usize) -> Result<Self> {
        let farm = &study.case.farm;
        let others: Vec<usize> = (0..farm.len()).filter(|&j| j != k).collect();
        let sub = Farm::with_types(
            others.iter().map(|&j| farm.layout_x_m()[j]).collect(),
            others.iter().map(|&j| farm.layout_y_m()[j]).collect(),
            others.iter().map(|&j| farm.turbine(j).clone()).collect(),
            (0..others.len()).collect(),
        )?;
        let flow = *study.flow();
        Ok(Self {
            evaluator: FarmEvaluator::new(&sub, &study.case.model)?,
            reference_height_m: flow
                .reference_wind_height_m
                .unwrap_or_else(|| farm.mean_hub_height_m()),
            flow,
            others,
            direction_deg: f64::NAN,
            yaw_deg: Vec::new(),
            points_m: Vec::new(),
            speed_mps: Vec::new(),
            deficit: Vec::new(),
        })
    }

    /// The deficit fractions at `lidar`'s focus points for the reference direction
    /// `direction_deg` and the turbines' nacelle directions in `measurements`; `None` when one
    /// of these is not finite (a failed sensor: the scan is fitted without the background).
    fn at(
        &mut self,
        measurements: &Measurements,
        lidar: &Lidar,
        direction_deg: f64,
    ) -> Result<Option<&[f64]>> {
        let yaw = self.others.iter().map(|&j| {
            farm_controller::angle::wrap_180(
                direction_deg - measurements.turbines[j].nacelle_direction_deg,
            )
        });
        if !yaw.clone().all(f64::is_finite) {
            return Ok(None);
        }
        let points = lidar
            .focus_points_ground_m()
            .iter()
            .map(|p| [p.x, p.y, p.z]);
        #[allow(clippy::float_cmp, reason = "recompute on any change of the inputs")]
        let same = direction_deg == self.direction_deg
            && yaw.clone().eq(self.yaw_deg.iter().copied())
            && points.clone().eq(self.points_m.iter().copied());
        if !same {
            self.direction_deg = direction_deg;
            self.yaw_deg.clear();
            self.yaw_deg.extend(yaw);
            self.points_m.clear();
            self.points_m.extend(points);
            let flow = FlowConditions {
                wind_direction_deg: direction_deg,
                ..self.flow
            };
            self.evaluator.set_conditions(&flow)?;
            self.speed_mps.resize(self.points_m.len(), 0.0);
            self.evaluator
                .sample_points(&self.yaw_deg, &self.points_m, &mut self.speed_mps)?;
            let h = self.reference_height_m;
            self.deficit.clear();
            self.deficit
                .extend(self.points_m.iter().zip(&self.speed_mps).map(|(p, u)| {
                    let free = flow.speed_at_height_mps(p[2], h);
                    // A speed-up beside a wake is no deficit; a full stop is not a fraction < 1.
                    (1.0 - u / free).clamp(0.0, MAX_DEFICIT)
                }));
        }
        Ok(Some(&self.deficit))
    }
}

/// The largest background deficit fraction handed to the fit (lidar-fit takes [0, 1)).
const MAX_DEFICIT: f64 = 0.99;

impl WakeEstimator {
    /// One estimator per turbine of `sim`, for its rotor ([`estimator_config`] from the study's
    /// `[lidar]`), each with the study's model's prediction of the other turbines' wakes at its
    /// scan when `[lidar] upstream_background` is on.
    pub fn new(sim: &Simulation, study: &StudyConfig) -> Result<Self> {
        let farm = sim.farm();
        // The own and the upstream wake combine as the model's wakes do.
        let superposition = match study.case.model.wake.combination {
            CombinationModel::Fls => Superposition::Linear,
            _ => Superposition::RootSumSquare,
        };
        let turbines = (0..farm.len())
            .map(|k| {
                let mut config = estimator_config(&study.lidar, farm.turbine(k).rotor_diameter_m)?;
                config.fit.superposition = superposition;
                Ok(CentreEstimator::new(config)?)
            })
            .collect::<Result<_>>()?;
        let background = (0..farm.len())
            .map(|k| {
                (farm.len() > 1 && study.lidar.upstream_background)
                    .then(|| Background::new(study, k))
                    .transpose()
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            turbines,
            background,
            direction_offset_deg: 0.0,
        })
    }

    /// The same estimators without the model's background: what `wakesteer serve` runs on a
    /// farm's scans (rosco-link has no wake model), for comparing the two.
    pub fn without_background(mut self) -> Self {
        self.background.iter_mut().for_each(|b| *b = None);
        self
    }

    /// The estimated offset (deg) of the reference direction the caller passes from the
    /// direction the wakes really travel, `true = reference − offset` (the adaptive
    /// feedforward's offset estimate, `crate::adaptive`; > 0 when the vanes read clockwise of
    /// the true): the model's background is predicted at the true direction, so that a vane
    /// bias does not put the upstream wakes where the biased vane says. 0 until set. The
    /// estimate's frame is still the reference direction's.
    pub fn set_direction_offset_deg(&mut self, offset_deg: f64) -> Result<()> {
        if !offset_deg.is_finite() {
            return Err(crate::error::StudyError::InvalidValue {
                field: "wake estimator direction offset (deg)".into(),
                value: offset_deg,
                expected: "finite",
            });
        }
        self.direction_offset_deg = offset_deg;
        Ok(())
    }

    /// Fits turbine `k`'s scan if it is fresh ([`lidar_fit::CentreEstimator::update`]).
    /// `reference_direction_deg` is the direction whose frame the centre is given in (the one
    /// the set-point is given in); `expected_m` the set-point, used by the nearest-set-point
    /// rule (and by tracking until the first estimate). Returns the single-scan estimate,
    /// `None` for a dropout or no fresh scan; a caller error of the fitter (a malformed scan: a
    /// bug in the wiring, not a measurement outcome) is an error.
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
        let turbine = &measurements.turbines[k];
        let background = match &mut self.background[k] {
            Some(b) => b.at(
                measurements,
                lidar,
                reference_direction_deg - self.direction_offset_deg,
            )?,
            None => None,
        };
        let scan = Scan {
            focus_points_lidar_m: lidar.focus_points_lidar_m(),
            vlos_mps: &scan.vlos_mps,
            nacelle_direction_deg: turbine.nacelle_direction_deg,
            flow_direction_deg: turbine.local_wind_direction_deg,
            background_deficit: background,
        };
        let reference = Reference {
            direction_deg: reference_direction_deg,
            expected_m,
        };
        Ok(self.turbines[k].update(&scan, reference)?)
    }

    /// Turbine `k`'s fresh scans that gave no estimate.
    pub fn dropouts(&self, k: usize) -> usize {
        self.turbines[k].dropouts()
    }

    /// Turbine `k`'s fresh scans seen.
    pub fn scans(&self, k: usize) -> usize {
        self.turbines[k].scans()
    }

    /// The averaged estimate of turbine `k` (m; [`lidar_fit::CentreEstimator::estimate_m`]).
    pub fn estimate_m(&self, k: usize) -> Option<f64> {
        self.turbines[k].estimate_m()
    }

    /// The averaged estimate of turbine `k` in `frame` (m;
    /// [`lidar_fit::CentreEstimator::estimate_in_m`]: the same scans' centres in either frame).
    pub fn estimate_in_m(&self, k: usize, frame: lidar_fit::Frame) -> Option<f64> {
        self.turbines[k].estimate_in_m(frame)
    }

    /// The low-passed measured flow direction of turbine `k` whose axis its `flow` frame
    /// measures from (deg; NaN before its first scan).
    pub fn flow_axis_deg(&self, k: usize) -> f64 {
        self.turbines[k].flow_axis_deg()
    }

    /// The latest single-scan estimate of turbine `k` (m; NaN if it failed).
    pub fn raw_m(&self, k: usize) -> f64 {
        self.turbines[k].raw_m()
    }
}

#[cfg(test)]
mod tests {
    /// lidar-fit writes out farm-controller's angle wrap (it depends on no project crate); the
    /// estimator's flow axis low-passes through it, so the two must agree bit for bit.
    #[test]
    fn the_estimators_angle_wrap_is_farm_controllers() {
        let mut x = -1000.0_f64;
        while x <= 1000.0 {
            for v in [x, x + 1e-13, x - 1e-13, -x * 1e-15] {
                assert_eq!(
                    lidar_fit::estimate::wrap_180(v).to_bits(),
                    farm_controller::angle::wrap_180(v).to_bits(),
                    "{v}"
                );
            }
            x += 0.37;
        }
        for v in [
            -1e-300, 1e-300, -0.0, 180.0, -180.0, 540.0, -540.0, 1e9, -1e9,
        ] {
            assert_eq!(
                lidar_fit::estimate::wrap_180(v).to_bits(),
                farm_controller::angle::wrap_180(v).to_bits(),
                "{v}"
            );
        }
    }
}
