//! The nacelle lidars: one `lidar_fit::Lidar` per turbine at its hub, posed along the nacelle
//! every scan, with its own noise stream; the default scan steered across the mean wind
//! (docs/wake-dyn-sim.md, "Default scan"), whole scans lost at random when configured.

use lidar_fit::{Lidar, ScanPattern, wind_angle_in_lidar_frame_deg};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::actuator::YawActuator;
use crate::config::LidarConfig;
use crate::error::SimError;
use crate::field::WindField;
use crate::measurements::LidarScan;
use crate::rotor::Rotors;

/// The first of the lidars' scan-dropout streams (one per lidar, this plus its index): apart
/// from the turbulence's (stream 0) and the lidars' noise (1 up to the number of turbines).
const SCAN_DROPOUT_STREAM: u64 = 1 << 32;

/// Every turbine's lidar and the scan schedule.
#[derive(Debug, Clone)]
pub(crate) struct LidarBank {
    config: LidarConfig,
    units: Vec<LidarUnit>,
    next_scan_s: f64,
}

/// One turbine's lidar, its random streams and its scan state.
#[derive(Debug, Clone)]
struct LidarUnit {
    lidar: Lidar,
    /// The measurement noise and point dropouts (`LidarConfig::noise`).
    noise_rng: ChaCha8Rng,
    /// Whole scans lost (`LidarConfig::scan_dropout_probability`): one draw per scan taken.
    dropout_rng: ChaCha8Rng,
    /// The wind angle (lidar frame, deg) the steered focus points were last set for.
    steer_deg: f64,
    /// Whether it scans ([`LidarBank::set_scanning`]).
    scanning: bool,
    /// The chains that may reach its scan (indices; scratch).
    candidates: Vec<usize>,
}

/// What every scan of a step reads besides the lidars themselves.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScanInputs<'a> {
    pub field: &'a WindField,
    pub rotors: &'a Rotors,
    pub actuators: &'a [YawActuator],
    /// Per turbine: the lidar's mounting error (deg; a fault).
    pub lidar_offset_deg: &'a [f64],
    pub wake_centre_distance_m: &'a [f64],
    /// The turbines' vane bias (deg): the steered line is aimed across the mean direction
    /// as the turbine measures it.
    pub vane_bias_deg: f64,
    pub now_s: f64,
}

impl LidarBank {
    /// A lidar on every rotor, facing the mean wind; the steered pattern (`pattern: None`)
    /// is aimed at the first scan. Every random stream derives from `seed`.
    pub fn new(
        config: &LidarConfig,
        rotors: &Rotors,
        wake_centre_distance_m: &[f64],
        seed: u64,
    ) -> Result<Self, SimError> {
        let n = wake_centre_distance_m.len();
        let mut units = Vec::with_capacity(n);
        for (k, rotor) in rotors.iter().enumerate() {
            let pattern = match &config.pattern {
                Some(p) => p.clone(),
                // Steered at the first scan; the nacelle faces the wind until then.
                None => steered_pattern(config, wake_centre_distance_m[k], rotor.diameter_m, 0.0),
            };
            let position =
                Point3::new(rotor.position_m[0], rotor.position_m[1], rotor.hub_height_m);
            // Independent ChaCha8 streams per lidar; stream 0 is the turbulence's.
            let stream = |index: u64| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(index);
                rng
            };
            units.push(LidarUnit {
                lidar: Lidar::new(position, 0.0, &pattern)?,
                noise_rng: stream(k as u64 + 1),
                dropout_rng: stream(SCAN_DROPOUT_STREAM + k as u64),
                steer_deg: f64::NAN,
                scanning: true,
                candidates: Vec::with_capacity(n),
            });
        }
        Ok(Self {
            config: config.clone(),
            units,
            next_scan_s: 0.0,
        })
    }

    /// One empty scan per lidar (NaN speeds), before the first.
    pub fn empty_scans(&self) -> Vec<LidarScan> {
        self.units
            .iter()
            .map(|u| LidarScan {
                time_s: 0.0,
                fresh: false,
                vlos_mps: vec![f64::NAN; u.lidar.len()],
            })
            .collect()
    }

    /// Turbine `k`'s lidar.
    pub fn get(&self, k: usize) -> Option<&Lidar> {
        self.units.get(k).map(|u| &u.lidar)
    }

    /// Switches turbine `k`'s lidar on or off (see `Simulation::set_lidar_scanning`).
    pub fn set_scanning(&mut self, k: usize, scanning: bool) -> Result<(), SimError> {
        let Some(unit) = self.units.get_mut(k) else {
            return Err(SimError::OutOfRange {
                field: "set_lidar_scanning: turbine".into(),
                value: k as f64,
                expected: "the index of a turbine with a lidar (lidars configured)",
            });
        };
        unit.scanning = scanning;
        Ok(())
    }

    /// At `now_s`: marks each scan fresh or not, and whether the lidars that scan are due
    /// (then the next scan is set a period on). `false` when none is due or none scans.
    pub fn start_scans(&mut self, now_s: f64, scans: &mut [LidarScan]) -> bool {
        let due = now_s >= self.next_scan_s - 1e-9;
        for (scan, unit) in scans.iter_mut().zip(&self.units) {
            scan.fresh = due && unit.scanning;
        }
        if !due {
            return false;
        }
        let period = self.config.scan_period_s;
        self.next_scan_s = ((now_s / period + 1e-9).floor() + 1.0) * period;
        self.units.iter().any(|u| u.scanning)
    }

    /// Every scanning lidar's scan at `inputs.now_s`, into `scans` (after
    /// [`Self::start_scans`] said they are due).
    pub fn scan(
        &mut self,
        inputs: ScanInputs<'_>,
        scans: &mut [LidarScan],
    ) -> Result<(), SimError> {
        // The scans are independent (each lidar has its own pose, pattern, noise stream and
        // output) and read a field that does not change meanwhile: in parallel, the same bits
        // whatever the threads (a 10 × 10 farm's 100 scans are most of its step).
        let shared = ScanContext {
            inputs,
            config: &self.config,
        };
        self.units
            .par_iter_mut()
            .zip(scans.par_iter_mut())
            .enumerate()
            .filter(|(_, (unit, _))| unit.scanning)
            .try_for_each(|(k, (unit, scan))| shared.scan(k, unit, scan))
    }
}

/// What every lidar scan reads ([`LidarBank::scan`]).
struct ScanContext<'a> {
    inputs: ScanInputs<'a>,
    config: &'a LidarConfig,
}

impl ScanContext<'_> {
    /// Turbine `k`'s scan: its lidar posed on the nacelle (and, for the steered scan,
    /// re-pointed when the wind angle in its frame moved), the field sampled at its focus
    /// points, the noise added; or, lost whole (every speed NaN), only the streams advanced.
    fn scan(&self, k: usize, unit: &mut LidarUnit, scan: &mut LidarScan) -> Result<(), SimError> {
        let LidarUnit {
            lidar,
            noise_rng: rng,
            dropout_rng,
            steer_deg,
            scanning: _,
            candidates,
        } = unit;
        let (inputs, config) = (&self.inputs, self.config);
        let field = inputs.field;
        let rotor = &inputs.rotors[k];
        let position = Point3::new(rotor.position_m[0], rotor.position_m[1], rotor.hub_height_m);
        let nacelle_deg = inputs.actuators[k].nacelle_rad().to_degrees();
        // The beams point where the lidar is (mis)aligned; it steers them from the nacelle.
        let pose_deg = nacelle_deg + inputs.lidar_offset_deg[k];
        if config.pattern.is_none() {
            // Steer the beams onto the line across the mean wind as the turbine's vane gives
            // it; rebuilt only when the wind angle in the lidar frame changed (the yaw or the
            // mean direction moved).
            let mut measured_deg = field.mean.direction_rad.to_degrees();
            if inputs.vane_bias_deg != 0.0 {
                measured_deg += inputs.vane_bias_deg;
            }
            let angle = wind_angle_in_lidar_frame_deg(measured_deg, nacelle_deg);
            #[allow(
                clippy::float_cmp,
                reason = "a cache key: rebuild unless the very same angle"
            )]
            let moved = angle != *steer_deg;
            if moved {
                let pattern = steered_pattern(
                    config,
                    inputs.wake_centre_distance_m[k],
                    rotor.diameter_m,
                    angle.to_radians(),
                );
                *lidar = Lidar::new(position, pose_deg, &pattern)?;
                *steer_deg = angle;
            }
        }
        lidar.set_pose(position, pose_deg)?;
        let lost = dropout_rng.random::<f64>() < config.scan_dropout_probability;
        if lost {
            // The noise stream advances as for a scan taken (one uniform and one normal draw
            // per speed), so the scans kept are the same bits whatever the probability.
            scan.vlos_mps.fill(f64::NAN);
            config
                .noise
                .apply(lidar.focal_distances_m(), rng, &mut scan.vlos_mps)?;
            scan.time_s = inputs.now_s;
            return Ok(());
        }
        // The chains that may reach any of the scan's samples, tested once for their
        // bounding box instead of once per sample: the others would add nothing at any.
        let (mut min_m, mut max_m) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in 0..lidar.len() {
            for (q, _) in lidar.probe_samples(i) {
                for (c, v) in [q.x, q.y].into_iter().enumerate() {
                    // NaN-keeping, so that a NaN sample keeps every chain in.
                    crate::chain::lower(&mut min_m[c], v);
                    crate::chain::raise(&mut max_m[c], v);
                }
            }
        }
        candidates.clear();
        candidates.extend((0..field.chains.len()).filter(|&j| {
            !field.prune
                || field.chains[j].scan_in_reach(min_m, max_m, field.deflection_bound_distance_m)
        }));
        lidar.measure(
            |p| {
                let [u, v] = field.wind_among_mps([p.x, p.y], p.z, candidates.iter().copied());
                Vector3::new(u, v, 0.0)
            },
            &mut scan.vlos_mps,
        )?;
        config
            .noise
            .apply(lidar.focal_distances_m(), rng, &mut scan.vlos_mps)?;
        scan.time_s = inputs.now_s;
        Ok(())
    }
}

/// The steered scan in the lidar frame: `config.steered_points` points `distance_m` downstream
/// along the wind and ±`config.steered_half_width_d` D across it, for the wind at `wind_angle_rad` in the lidar
/// frame (lidar-fit's `wind_angle_in_lidar_frame_deg`, = −yaw). lidar-fit's fitter projects a
/// focus point (x, y) to y' = −x sin θ + y cos θ, so these points land at exactly the lateral
/// offsets of the line, at `distance_m` downstream.
fn steered_pattern(
    config: &LidarConfig,
    distance_m: f64,
    rotor_diameter_m: f64,
    wind_angle_rad: f64,
) -> ScanPattern {
    let half_width_m = config.steered_half_width_d * rotor_diameter_m;
    let step_m = 2.0 * half_width_m / (config.steered_points - 1) as f64;
    let (sin, cos) = wind_angle_rad.sin_cos();
    ScanPattern::FocusPoints(
        (0..config.steered_points)
            .map(|i| {
                let across_m = -half_width_m + i as f64 * step_m;
                Point3::new(
                    distance_m * cos - across_m * sin,
                    distance_m * sin + across_m * cos,
                    0.0,
                )
            })
            .collect(),
    )
}
