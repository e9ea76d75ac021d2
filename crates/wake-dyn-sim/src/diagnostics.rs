//! Measurements of the turbulent plant against its own steady model (issue 11), in one place
//! for the tests and the long-run example (`examples/meander_time_mean.rs`):
//!
//! - [`ProfileProbe`]: the time-mean deficit profile across the mean wind behind a turbine,
//!   its depth and width;
//! - [`ChainMeander`]: the realised meander of a chain — the standard deviation of the lateral
//!   position where its centreline crosses lines across the mean wind — to hold against the
//!   σ_m(x) the meandering frame subtracts ([`crate::MeanderProfile::sigma_m`]);
//! - [`FarmMeans`]: per turbine, the time-mean power and the power of the time-mean field
//!   (FLORIS's rotor average and operation model applied to the time-mean wind at each rotor
//!   point); their ratio is the cubic allowance: the power of a fluctuating wind is above the
//!   power of its mean.
//!
//! Each is a running sum that [`record`](ProfileProbe::record)s the simulation's state after
//! a step and allocates nothing there.

use crate::inflow::{dot, flow_unit, sub};
use crate::sim::Simulation;

/// The frame of the mean wind at the probe's construction: origin at a hub, x′ downstream.
#[derive(Debug, Clone, Copy)]
struct WindFrame {
    origin_m: [f64; 2],
    unit: [f64; 2],
    normal: [f64; 2],
}

impl WindFrame {
    fn at_turbine(sim: &Simulation, k: usize) -> Self {
        let farm = sim.farm();
        let unit = flow_unit(sim.mean_wind_now().direction_deg.to_radians());
        Self {
            origin_m: [farm.layout_x_m()[k], farm.layout_y_m()[k]],
            unit,
            normal: [-unit[1], unit[0]],
        }
    }

    fn ground(&self, along_m: f64, across_m: f64) -> [f64; 2] {
        [
            self.origin_m[0] + along_m * self.unit[0] + across_m * self.normal[0],
            self.origin_m[1] + along_m * self.unit[1] + across_m * self.normal[1],
        ]
    }
}

/// Time-mean deficit fraction, 1 − |wind| / |ambient wind|, on a line across the mean wind
/// (as it blew when the probe was made) at a distance downstream of a turbine's hub.
#[derive(Debug, Clone)]
pub struct ProfileProbe {
    offsets_m: Vec<f64>,
    points_m: Vec<[f64; 2]>,
    z_m: f64,
    sum: Vec<f64>,
    samples: usize,
}

impl ProfileProbe {
    /// `points` points evenly over ±`half_width_m` across the mean wind, `distance_m`
    /// downstream of turbine `k`'s hub, at its hub height.
    pub fn behind(
        sim: &Simulation,
        k: usize,
        distance_m: f64,
        half_width_m: f64,
        points: usize,
    ) -> Self {
        let frame = WindFrame::at_turbine(sim, k);
        let offsets_m: Vec<f64> = (0..points)
            .map(|i| -half_width_m + 2.0 * half_width_m * i as f64 / (points.max(2) - 1) as f64)
            .collect();
        Self {
            points_m: offsets_m
                .iter()
                .map(|&y| frame.ground(distance_m, y))
                .collect(),
            offsets_m,
            z_m: sim.farm().turbine(k).hub_height_m,
            sum: vec![0.0; points],
            samples: 0,
        }
    }

    /// Adds the deficit profile now.
    pub fn record(&mut self, sim: &Simulation) {
        for (s, p) in self.sum.iter_mut().zip(&self.points_m) {
            let w = sim.wind_at_mps(p[0], p[1], self.z_m);
            let a = sim.ambient_wind_at_mps(p[0], p[1], self.z_m);
            *s += 1.0 - w[0].hypot(w[1]) / a[0].hypot(a[1]);
        }
        self.samples += 1;
    }

    /// The time-mean profile: (offset across the wind (m), deficit fraction).
    pub fn mean_profile(&self) -> Vec<(f64, f64)> {
        let n = self.samples.max(1) as f64;
        self.offsets_m
            .iter()
            .zip(&self.sum)
            .map(|(&y, &s)| (y, s / n))
            .collect()
    }

    /// (depth, width (m)): the time-mean profile's peak, and its second-moment width about
    /// its centroid (for a Gaussian, σ).
    pub fn depth_width(&self) -> (f64, f64) {
        depth_width(&self.mean_profile())
    }
}

/// (depth, width) of a profile of (offset (m), deficit): the peak and the second-moment
/// width about the centroid.
pub fn depth_width(profile: &[(f64, f64)]) -> (f64, f64) {
    let depth = profile.iter().map(|&(_, d)| d).fold(0.0, f64::max);
    let m0: f64 = profile.iter().map(|&(_, d)| d).sum();
    let c = profile.iter().map(|&(y, d)| y * d).sum::<f64>() / m0;
    let m2 = profile
        .iter()
        .map(|&(y, d)| (y - c).powi(2) * d)
        .sum::<f64>()
        / m0;
    (depth, m2.sqrt())
}

/// The realised meander of turbine `k`'s chain: where its centreline (the polyline through
/// its OPs, newest first) first crosses each line across the mean wind at the given
/// distances downstream of the hub, the lateral position's mean and standard deviation over
/// the recorded instants.
#[derive(Debug, Clone)]
pub struct ChainMeander {
    k: usize,
    frame: WindFrame,
    distances_m: Vec<f64>,
    sum_m: Vec<f64>,
    sum2_m2: Vec<f64>,
    samples: Vec<usize>,
}

impl ChainMeander {
    /// Probes turbine `k`'s chain at `distances_m` downstream (m, along the mean wind now).
    pub fn new(sim: &Simulation, k: usize, distances_m: &[f64]) -> Self {
        let n = distances_m.len();
        Self {
            k,
            frame: WindFrame::at_turbine(sim, k),
            distances_m: distances_m.to_vec(),
            sum_m: vec![0.0; n],
            sum2_m2: vec![0.0; n],
            samples: vec![0; n],
        }
    }

    /// Adds the chain's crossings now (a distance the chain does not reach yet is skipped).
    pub fn record(&mut self, sim: &Simulation) {
        let Some(chain) = sim.chain(self.k) else {
            return;
        };
        let f = &self.frame;
        let local = |p: [f64; 2]| {
            let r = sub(p, f.origin_m);
            (dot(r, f.unit), dot(r, f.normal))
        };
        for (i, &x) in self.distances_m.iter().enumerate() {
            let mut prev: Option<(f64, f64)> = None;
            for op in chain.ops() {
                let (a, l) = local(op.position_m);
                if let Some((a0, l0)) = prev
                    && a0 < x
                    && a >= x
                {
                    let y = l0 + (x - a0) / (a - a0) * (l - l0);
                    self.sum_m[i] += y;
                    self.sum2_m2[i] += y * y;
                    self.samples[i] += 1;
                    break;
                }
                prev = Some((a, l));
            }
        }
    }

    /// The distances probed (m).
    pub fn distances_m(&self) -> &[f64] {
        &self.distances_m
    }

    /// The mean lateral position at each distance (m; NaN where never recorded).
    pub fn mean_m(&self) -> Vec<f64> {
        (0..self.distances_m.len())
            .map(|i| self.sum_m[i] / self.samples[i] as f64)
            .collect()
    }

    /// The standard deviation of the lateral position at each distance (m; NaN where never
    /// recorded): the realised σ_m.
    pub fn std_m(&self) -> Vec<f64> {
        (0..self.distances_m.len())
            .map(|i| {
                let n = self.samples[i] as f64;
                let m = self.sum_m[i] / n;
                (self.sum2_m2[i] / n - m * m).max(0.0).sqrt()
            })
            .collect()
    }

    /// Instants recorded at each distance.
    pub fn samples(&self) -> &[usize] {
        &self.samples
    }
}

/// Per turbine: the time-mean power, and the time-mean wind at each rotor point (waked, and
/// ambient for the direction), to give the power of the time-mean field.
#[derive(Debug, Clone)]
pub struct FarmMeans {
    power_sum_w: Vec<f64>,
    /// Per turbine × rotor point: summed waked wind vector (m/s).
    wind_sum_mps: Vec<[f64; 2]>,
    /// Per turbine: summed ambient wind vector over its rotor points and summed nacelle
    /// unit vector.
    ambient_sum_mps: Vec<[f64; 2]>,
    nacelle_sum: Vec<[f64; 2]>,
    points_per_rotor: usize,
    samples: usize,
}

impl FarmMeans {
    /// Empty sums for `sim`'s farm.
    pub fn new(sim: &Simulation) -> Self {
        let n = sim.farm().len();
        let np = sim.rotor_points_m(0).count();
        Self {
            power_sum_w: vec![0.0; n],
            wind_sum_mps: vec![[0.0; 2]; n * np],
            ambient_sum_mps: vec![[0.0; 2]; n],
            nacelle_sum: vec![[0.0; 2]; n],
            points_per_rotor: np,
            samples: 0,
        }
    }

    /// Adds the turbines' state now.
    pub fn record(&mut self, sim: &Simulation) {
        let np = self.points_per_rotor;
        for (k, t) in sim.measurements().turbines.iter().enumerate() {
            self.power_sum_w[k] += t.power_w;
            let nac = flow_unit(t.nacelle_direction_deg.to_radians());
            self.nacelle_sum[k] = [
                self.nacelle_sum[k][0] + nac[0],
                self.nacelle_sum[k][1] + nac[1],
            ];
            for (p, point) in sim.rotor_points_m(k).enumerate() {
                let (w, a) = sim.rotor_point_wind_mps(k, point);
                let s = &mut self.wind_sum_mps[k * np + p];
                *s = [s[0] + w[0], s[1] + w[1]];
                let s = &mut self.ambient_sum_mps[k];
                *s = [s[0] + a[0], s[1] + a[1]];
            }
        }
        self.samples += 1;
    }

    /// Instants recorded.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Time-mean power per turbine (W).
    pub fn power_w(&self) -> Vec<f64> {
        let n = self.samples.max(1) as f64;
        self.power_sum_w.iter().map(|p| p / n).collect()
    }

    /// Per turbine, the power of the time-mean field (W): the time-mean wind vector at each
    /// rotor point, FLORIS's cubic rotor average of their speeds, the yaw misalignment of the
    /// time-mean ambient flow against the time-mean nacelle direction, and the turbine's
    /// operation model — what a steady model whose wind field is the plant's time mean gives.
    pub fn power_of_mean_field_w(&self, sim: &Simulation) -> Vec<f64> {
        let np = self.points_per_rotor;
        let n = self.samples.max(1) as f64;
        (0..self.power_sum_w.len())
            .map(|k| {
                let cube = self.wind_sum_mps[k * np..(k + 1) * np]
                    .iter()
                    .map(|s| (s[0].hypot(s[1]) / n).powi(3))
                    .sum::<f64>()
                    / np as f64;
                // Meteorological directions: where the wind comes from, i.e. −(flow vector).
                let [ax, ay] = self.ambient_sum_mps[k];
                let flow_dir = (-ax).atan2(-ay);
                let [nx, ny] = self.nacelle_sum[k];
                let nacelle = (-nx).atan2(-ny);
                let yaw = crate::actuator::wrap_pi(flow_dir - nacelle);
                sim.farm()
                    .turbine(k)
                    .operating_point(cube.cbrt(), yaw, sim.air_density_kg_m3())
                    .power_w
            })
            .collect()
    }
}
