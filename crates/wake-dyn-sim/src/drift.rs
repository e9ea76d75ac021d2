//! Direction drift: the inflow direction changing slowly, entering at the inflow boundary and
//! travelling downstream with the mean wind as the events do ([`crate::InflowEvent`]). At a
//! point a distance d downstream of the boundary the mean direction is turned by δ(t − d/U):
//! an Ornstein–Uhlenbeck process (seeded) or a ramp.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{SimError, finite, non_negative, positive};
use crate::inflow::{Domain, Front, MeanWind};

/// The random stream of the drift (ChaCha8, from the simulation's seed): apart from the
/// turbulence's (stream 0) and the lidars' (1 up to the number of turbines).
const DRIFT_STREAM: u64 = u64::MAX;

/// How the inflow direction drifts at the inflow boundary (δ, positive clockwise seen from
/// above: the direction the wind comes from grows, as a vane's reading would).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DirectionDrift {
    /// δ an Ornstein–Uhlenbeck process: stationary from the start, mean 0, standard
    /// deviation `std_deg`, autocorrelation exp(−|Δt| / `time_scale_s`), drawn from the
    /// simulation's seed.
    #[serde(rename = "ou")]
    OrnsteinUhlenbeck {
        /// Standard deviation of δ (deg).
        std_deg: f64,
        /// Its autocorrelation time (s).
        time_scale_s: f64,
    },
    /// δ rises linearly from 0 at `start_time_s` to `ramp_deg` at `start_time_s + ramp_s`
    /// (at once if `ramp_s` is 0), then holds.
    Ramp {
        /// When the ramp starts at the inflow boundary (s).
        #[serde(default)]
        start_time_s: f64,
        /// The change of direction (deg).
        ramp_deg: f64,
        /// Its duration (s).
        ramp_s: f64,
    },
}

impl DirectionDrift {
    /// Checks every parameter (finite; the OU's std ≥ 0 and time scale > 0, the ramp's
    /// duration ≥ 0).
    pub(crate) fn validate(&self) -> Result<(), SimError> {
        match *self {
            Self::OrnsteinUhlenbeck {
                std_deg,
                time_scale_s,
            } => {
                non_negative("direction_drift.std_deg", std_deg)?;
                positive("direction_drift.time_scale_s", time_scale_s)?;
            }
            Self::Ramp {
                start_time_s,
                ramp_deg,
                ramp_s,
            } => {
                finite("direction_drift.start_time_s", start_time_s)?;
                finite("direction_drift.ramp_deg", ramp_deg)?;
                non_negative("direction_drift.ramp_s", ramp_s)?;
            }
        }
        Ok(())
    }
}

/// A drift made ready to evaluate: its front and its process.
#[derive(Debug, Clone)]
pub(crate) struct TravellingDrift {
    front: Front,
    process: Process,
}

#[derive(Debug, Clone)]
enum Process {
    Ramp {
        start_time_s: f64,
        ramp_deg: f64,
        ramp_s: f64,
    },
    Ou(Box<OuSamples>),
}

/// An Ornstein–Uhlenbeck process sampled exactly on a grid of times k·`period_s`, kept over
/// the window the points of the domain read (the travel time across it), linear between
/// samples.
#[derive(Debug, Clone)]
struct OuSamples {
    period_s: f64,
    /// Grid index of `values_deg[0]`.
    first_index: i64,
    values_deg: VecDeque<f64>,
    /// exp(−period / time scale): one sample's share of the next.
    decay: f64,
    /// std · √(1 − decay²): the innovation's standard deviation (deg).
    innovation_std_deg: f64,
    /// The longest travel time from the boundary to a point of the domain, plus a sample (s).
    window_s: f64,
    rng: ChaCha8Rng,
}

impl OuSamples {
    fn new(std_deg: f64, time_scale_s: f64, window_s: f64, seed: u64) -> Self {
        // Fine against the time scale, so that the linear interpolation between samples
        // takes next to nothing from the variance (≈ period / (3 · time scale)).
        let period_s = (time_scale_s / 100.0).min(1.0);
        let decay = (-period_s / time_scale_s).exp();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(DRIFT_STREAM);
        // From the oldest time a point of the domain reads at t = 0, up to t = 0.
        let first_index = -((window_s / period_s).ceil() as i64) - 1;
        let capacity = (window_s / period_s).ceil() as usize + 4;
        let mut values_deg = VecDeque::with_capacity(capacity);
        let start: f64 = StandardNormal.sample(&mut rng);
        values_deg.push_back(std_deg * start);
        let mut samples = Self {
            period_s,
            first_index,
            values_deg,
            decay,
            innovation_std_deg: std_deg * (1.0 - decay * decay).sqrt(),
            window_s,
            rng,
        };
        samples.advance_to(0.0);
        samples
    }

    fn last_time_s(&self) -> f64 {
        (self.first_index + self.values_deg.len() as i64 - 1) as f64 * self.period_s
    }

    /// Samples up to `time_s` at least; the ones no point reads any more dropped.
    fn advance_to(&mut self, time_s: f64) {
        while self.last_time_s() < time_s {
            let last = self.values_deg.back().copied().unwrap_or(0.0);
            let xi: f64 = StandardNormal.sample(&mut self.rng);
            self.values_deg
                .push_back(self.decay * last + self.innovation_std_deg * xi);
        }
        // Keep the newest sample at or before the window's start.
        let oldest_read_s = time_s - self.window_s;
        while self.values_deg.len() > 2
            && ((self.first_index + 1) as f64) * self.period_s <= oldest_read_s
        {
            self.values_deg.pop_front();
            self.first_index += 1;
        }
    }

    /// δ at `time_s` (deg): linear between the samples; before the oldest kept (a point
    /// outside the domain) the oldest, after the newest the newest.
    fn at_deg(&self, time_s: f64) -> f64 {
        let f = time_s / self.period_s - self.first_index as f64;
        let last = self.values_deg.len() - 1;
        if f <= 0.0 {
            return self.values_deg[0];
        }
        if f >= last as f64 {
            return self.values_deg[last];
        }
        let i = f.floor() as usize;
        let w = f - i as f64;
        let (a, b) = (self.values_deg[i], self.values_deg[i + 1]);
        a + w * (b - a)
    }
}

impl TravellingDrift {
    /// Places `drift` on the boundary of `domain` that the mean wind at t = 0, `mean0`,
    /// enters through; it travels at that wind's speed. The OU process is drawn from `seed`.
    pub(crate) fn new(drift: DirectionDrift, mean0: MeanWind, domain: &Domain, seed: u64) -> Self {
        let front = Front::new(mean0, domain);
        let process = match drift {
            DirectionDrift::Ramp {
                start_time_s,
                ramp_deg,
                ramp_s,
            } => Process::Ramp {
                start_time_s,
                ramp_deg,
                ramp_s,
            },
            DirectionDrift::OrnsteinUhlenbeck {
                std_deg,
                time_scale_s,
            } => {
                let window_s = domain
                    .corners()
                    .into_iter()
                    .map(|c| front.delay_s(c))
                    .fold(0.0, f64::max);
                Process::Ou(Box::new(OuSamples::new(
                    std_deg,
                    time_scale_s,
                    window_s,
                    seed,
                )))
            }
        };
        Self { front, process }
    }

    /// δ at the inflow boundary at `time_s` (deg).
    pub(crate) fn boundary_deg(&self, time_s: f64) -> f64 {
        match &self.process {
            Process::Ramp {
                start_time_s,
                ramp_deg,
                ramp_s,
            } => {
                let since = time_s - start_time_s;
                if since < 0.0 {
                    0.0
                } else if *ramp_s > 0.0 {
                    ramp_deg * (since / ramp_s).min(1.0)
                } else {
                    *ramp_deg
                }
            }
            Process::Ou(samples) => samples.at_deg(time_s),
        }
    }

    /// δ at `p` at `time_s` (deg): what left the boundary one travel time earlier.
    #[inline]
    pub(crate) fn at_deg(&self, p: [f64; 2], time_s: f64) -> f64 {
        self.boundary_deg(time_s - self.front.delay_s(p))
    }

    /// Ready to be read up to `time_s` (the OU samples drawn that far).
    pub(crate) fn advance_to(&mut self, time_s: f64) {
        if let Process::Ou(samples) = &mut self.process {
            samples.advance_to(time_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain() -> Domain {
        Domain {
            x_min_m: -1000.0,
            x_max_m: 4000.0,
            y_min_m: -1000.0,
            y_max_m: 2000.0,
        }
    }

    const WEST_8: MeanWind = MeanWind {
        speed_mps: 8.0,
        direction_deg: 270.0,
    };

    /// The OU process as the simulation reads it at the inflow boundary, every second over
    /// 1000 of its time scales, two seeds: its sample standard deviation and its time scale
    /// (from the autocorrelation at a lag of one time scale, e⁻¹ for the process) lie within
    /// three standard errors of their parameters, the errors those of an AR(1) sampled at
    /// 1 s (2τ/T for the relative variance of s²; Bartlett's formula for the autocorrelation,
    /// carried to the time scale by its derivative).
    #[test]
    fn ou_std_and_time_scale_match_their_parameters() {
        let (std_deg, tau_s) = (4.0, 600.0);
        let drift = DirectionDrift::OrnsteinUhlenbeck {
            std_deg,
            time_scale_s: tau_s,
        };
        for seed in [7, 8] {
            let mut d = TravellingDrift::new(drift, WEST_8, &domain(), seed);
            let n = 600_000usize;
            let mut x = Vec::with_capacity(n);
            for k in 0..n {
                let t = k as f64;
                d.advance_to(t);
                x.push(d.boundary_deg(t));
            }
            let mean = x.iter().sum::<f64>() / n as f64;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
            let std_se = 0.5 * (2.0 * tau_s / n as f64).sqrt() * std_deg;
            assert!(
                (var.sqrt() - std_deg).abs() < 3.0 * std_se,
                "seed {seed}: std {} deg vs {std_deg} (se {std_se})",
                var.sqrt()
            );
            let lag = tau_s as usize;
            let acf = (0..n - lag)
                .map(|i| (x[i] - mean) * (x[i + lag] - mean))
                .sum::<f64>()
                / (n as f64 * var);
            let phi = (-1.0 / tau_s).exp();
            let phi2k = phi.powi(2 * lag as i32);
            let acf_se = (((1.0 + phi * phi) * (1.0 - phi2k) / (1.0 - phi * phi)
                - 2.0 * lag as f64 * phi2k)
                / n as f64)
                .sqrt();
            // τ̂ = −lag / ln ρ̂: dτ/τ = dρ / (ρ |ln ρ|), and ln ρ = −1 at lag = τ.
            let tau_hat = -(lag as f64) / acf.ln();
            let tau_se = tau_s * acf_se / (-1.0f64).exp();
            eprintln!(
                "seed {seed}: std {:.3} deg (se {std_se:.3}), time scale {tau_hat:.1} s (se {tau_se:.1})",
                var.sqrt()
            );
            assert!(
                (tau_hat - tau_s).abs() < 3.0 * tau_se,
                "seed {seed}: time scale {tau_hat} s vs {tau_s} (se {tau_se}; autocorrelation {acf})"
            );
        }
    }

    /// The drift travels with the mean wind: at a point d downstream of the west boundary it
    /// is what the boundary had d / U earlier, for the ramp and the OU process (read as the
    /// simulation reads it, at the time it has been advanced to), and the same seed gives
    /// the same process.
    #[test]
    fn drift_travels_from_the_inflow_boundary() {
        for drift in [
            DirectionDrift::Ramp {
                start_time_s: 100.0,
                ramp_deg: 10.0,
                ramp_s: 1800.0,
            },
            DirectionDrift::OrnsteinUhlenbeck {
                std_deg: 4.0,
                time_scale_s: 600.0,
            },
        ] {
            let mut d = TravellingDrift::new(drift, WEST_8, &domain(), 3);
            let mut twin = TravellingDrift::new(drift, WEST_8, &domain(), 3);
            let mut boundary = Vec::new();
            // Points 0, 125, 281 and 613 s from the boundary (x_min = -1000 m, 8 m/s).
            let points = [(-1000.0, 0), (0.0, 125), (1248.0, 281), (3904.0, 613)];
            for t in 0..2000usize {
                d.advance_to(t as f64);
                twin.advance_to(t as f64);
                boundary.push(d.boundary_deg(t as f64));
                if t < 613 {
                    continue;
                }
                // (Within rounding: 270° turned to radians leaves the flow 1.8e-16 off +x.)
                for (x, delay) in points {
                    let got = d.at_deg([x, 500.0], t as f64);
                    assert!(
                        (got - boundary[t - delay]).abs() < 1e-9,
                        "x {x}, t {t}: {got}"
                    );
                }
                // Upstream of the boundary nothing is delayed; the twin is the same process.
                assert!((d.at_deg([-1500.0, 0.0], t as f64) - boundary[t]).abs() < 1e-9);
                assert_eq!(
                    twin.at_deg([3904.0, 0.0], t as f64),
                    d.at_deg([3904.0, 0.0], t as f64)
                );
            }
            assert!(boundary.iter().any(|&v| v != boundary[0]));
        }
    }

    #[test]
    fn the_ramp_rises_and_holds() {
        let ramp = |ramp_s| {
            TravellingDrift::new(
                DirectionDrift::Ramp {
                    start_time_s: 100.0,
                    ramp_deg: -6.0,
                    ramp_s,
                },
                WEST_8,
                &domain(),
                0,
            )
        };
        let d = ramp(600.0);
        assert_eq!(d.boundary_deg(99.0), 0.0);
        assert!((d.boundary_deg(400.0) + 3.0).abs() < 1e-12);
        assert_eq!(d.boundary_deg(5000.0), -6.0);
        let step = ramp(0.0);
        assert_eq!(step.boundary_deg(99.9), 0.0);
        assert_eq!(step.boundary_deg(100.0), -6.0);
    }

    #[test]
    fn bad_drifts_name_the_key() {
        for (drift, key) in [
            (
                DirectionDrift::OrnsteinUhlenbeck {
                    std_deg: f64::NAN,
                    time_scale_s: 600.0,
                },
                "direction_drift.std_deg",
            ),
            (
                DirectionDrift::OrnsteinUhlenbeck {
                    std_deg: 4.0,
                    time_scale_s: 0.0,
                },
                "direction_drift.time_scale_s",
            ),
            (
                DirectionDrift::Ramp {
                    start_time_s: 0.0,
                    ramp_deg: f64::INFINITY,
                    ramp_s: 10.0,
                },
                "direction_drift.ramp_deg",
            ),
            (
                DirectionDrift::Ramp {
                    start_time_s: 0.0,
                    ramp_deg: 10.0,
                    ramp_s: -1.0,
                },
                "direction_drift.ramp_s",
            ),
        ] {
            let e = drift.validate().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
    }
}
