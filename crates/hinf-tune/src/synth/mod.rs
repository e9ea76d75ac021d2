//! Fixed-structure mixed-sensitivity synthesis: minimise κ = ‖[W_S S; W_T T; W_U U]‖∞ over the
//! parameters ρ of a controller linear in them, K(s) = Σ ρ_i φ_i(s), subject to closed-loop
//! stability, on a rational plant (with delay) or on frequency-response data.
//!
//! Method (convex–concave, after Karimi & Kammer's frequency-domain data-driven design): on a
//! frequency grid, κ ≤ γ ⇔ ‖v_k(ρ)‖ ≤ γ |1 + L_k(ρ)| for every ω_k, where v_k stacks the weighted
//! numerators (W_S, W_T L, W_U K). |1 + L| is convex in ρ, so it is replaced by its linearisation
//! at the current stabilising controller ρ_c, ℓ_k(ρ) = Re{conj(1 + L_c)(1 + L(ρ))}/|1 + L_c| ≤ |1 + L|,
//! an inner approximation: each step solves one second-order-cone programme (clarabel)
//!   min t  s.t.  ‖v_k(ρ)‖ ≤ γ_c ℓ_k(ρ) + t·|1 + L_c,k|   (γ_c = κ(ρ_c)),
//! a Dinkelbach step of the fractional problem, which can only lower κ and keeps Re{(1 + L)/(1 + L_c)} > 0
//! on the grid, hence the Nyquist winding (stability). Iterate to a fixed point; the final κ is
//! re-computed by the exact Hamiltonian norm for rational delay-free plants.
//!
//! A set of plants (multi-model, [`Problem::new_multi`]) imposes every plant's constraint at
//! every grid frequency in the same SOCP, each linearised at its own 1 + L_c; κ is the largest
//! over the plants and a step is accepted only if every loop stays stable.

use crate::error::{ModelError, SynthError};
use crate::frd::Frd;
use crate::margins::{Margins, margins, stable_by_nyquist, stable_by_poles};
use crate::norm::{grid_peak, hinf_norm_column, log_grid};
use crate::poly;
use crate::tf::{FrequencyResponse, Tf};
use faer::c64;
use serde::Serialize;

mod ccp;
mod socp;
mod start;

/// How the controller output enters the plant. This crate always closes a **negative** feedback
/// loop 1 + L; the law fixes the sign of L.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ControlLaw {
    /// u = K e, loop L = G K (for plants with positive DC gain).
    Direct,
    /// u = −K e, loop L = (−G) K: K is designed for −G. Use it for plants with negative DC gain
    /// (the wake-position plant, docs/conventions.md: `yaw_fb = −K e`).
    Reversed,
}

impl ControlLaw {
    /// The sign applied to the plant in the loop.
    pub fn sign(self) -> f64 {
        match self {
            ControlLaw::Direct => 1.0,
            ControlLaw::Reversed => -1.0,
        }
    }
}

/// The plant: a transfer function (delay allowed) or frequency-response data.
#[derive(Debug, Clone)]
pub enum Plant {
    /// A rational model with optional input delay.
    Tf(Tf),
    /// Frequency-response data; `unstable_poles` open-loop RHP poles for the Nyquist test.
    Frd {
        /// The data.
        frd: Frd,
        /// Number of open-loop poles with Re > 0 (usually 0).
        unstable_poles: usize,
    },
}

impl FrequencyResponse for Plant {
    fn response(&self, omega_rad_s: f64) -> c64 {
        match self {
            Plant::Tf(g) => g.response(omega_rad_s),
            Plant::Frd { frd, .. } => frd.response(omega_rad_s),
        }
    }
}

/// A controller structure linear in its parameters: K(s) = Σ ρ_i φ_i(s).
#[derive(Debug, Clone)]
pub struct Structure {
    name: String,
    param_names: Vec<String>,
    basis: Vec<Tf>,
}

impl Structure {
    /// PI: K = Kp + Ki/s. Parameters `kp`, `ki`.
    pub fn pi() -> Self {
        Self {
            name: "pi".into(),
            param_names: vec!["kp".into(), "ki".into()],
            basis: vec![
                Tf::gain(1.0).expect("valid"),
                Tf::rational(&[1.0], &[1.0, 0.0]).expect("valid"),
            ],
        }
    }

    /// PID with a first-order derivative filter: K = Kp + Ki/s + Kd s/(τ_f s + 1). Parameters `kp`, `ki`, `kd`.
    pub fn pid(filter_time_constant_s: f64) -> Result<Self, ModelError> {
        Ok(Self {
            name: "pid".into(),
            param_names: vec!["kp".into(), "ki".into(), "kd".into()],
            basis: vec![
                Tf::gain(1.0)?,
                Tf::rational(&[1.0], &[1.0, 0.0])?,
                Tf::rational(&[1.0, 0.0], &[filter_time_constant_s, 1.0])?,
            ],
        })
    }

    /// Any structure linear in its parameters, given by its basis functions.
    pub fn linear(name: &str, param_names: Vec<String>, basis: Vec<Tf>) -> Self {
        Self {
            name: name.into(),
            param_names,
            basis,
        }
    }

    /// Structure name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Parameter names, in order.
    pub fn param_names(&self) -> &[String] {
        &self.param_names
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.basis.len()
    }

    /// True when the structure has no parameter.
    pub fn is_empty(&self) -> bool {
        self.basis.is_empty()
    }

    /// Number of integrators (basis functions with a pole at the origin; at most one counts).
    fn integrators(&self) -> usize {
        usize::from(self.basis.iter().any(|b| b.den().last() == Some(&0.0)))
    }

    /// The controller for parameters ρ as one transfer function.
    pub fn controller(&self, params: &[f64]) -> Result<Tf, SynthError> {
        self.check_len(params)?;
        let mut k = Tf::gain(0.0)?;
        for (b, &p) in self.basis.iter().zip(params) {
            k = k.parallel(&b.scaled(p))?;
        }
        Ok(cancel_origin(&k))
    }

    fn check_len(&self, params: &[f64]) -> Result<(), SynthError> {
        if params.len() != self.len() {
            return Err(SynthError::ParamCount {
                structure: self.name.clone(),
                expected: self.len(),
                got: params.len(),
            });
        }
        Ok(())
    }
}

/// Cancels common factors of s between numerator and denominator (exact, from trailing zeros),
/// and near-common roots that sums of basis functions produce.
fn cancel_origin(g: &Tf) -> Tf {
    let tz = |p: &[f64]| p.iter().rev().take_while(|&&c| c == 0.0).count();
    let k = tz(g.num()).min(tz(g.den()));
    if k == 0 || g.num().iter().all(|&c| c == 0.0) {
        return g.clone();
    }
    let n = &g.num()[..g.num().len() - k];
    let d = &g.den()[..g.den().len() - k];
    Tf::new(n, d, g.delay_s()).unwrap_or_else(|_| g.clone())
}

/// The weights; any may be absent.
#[derive(Debug, Clone, Default)]
pub struct Weights {
    /// Weight on S.
    pub ws: Option<Tf>,
    /// Weight on T.
    pub wt: Option<Tf>,
    /// Weight on U = K S.
    pub wu: Option<Tf>,
}

impl Weights {
    /// The paper's weights (seed, rad/s): W_S = (s/M + ω_B)/(s + ω_B A),
    /// W_U = R²(s² + ½√2 ω_d s + ω_d²)/(10(s² + 25√2 ω_d s + (R ω_d)²)); no W_T.
    pub fn paper(omega_b: f64, a: f64, m: f64, omega_d: f64, r: f64) -> Result<Self, ModelError> {
        let sq2 = std::f64::consts::SQRT_2;
        let ws = Tf::rational(&[1.0 / m, omega_b], &[1.0, omega_b * a])?;
        let wu = Tf::rational(
            &[
                r * r,
                r * r * 0.5 * sq2 * omega_d,
                r * r * omega_d * omega_d,
            ],
            &[
                10.0,
                10.0 * 25.0 * sq2 * omega_d,
                10.0 * (r * omega_d).powi(2),
            ],
        )?;
        Ok(Self {
            ws: Some(ws),
            wt: None,
            wu: Some(wu),
        })
    }

    fn validate(&self) -> Result<(), SynthError> {
        if self.ws.is_none() && self.wt.is_none() && self.wu.is_none() {
            return Err(SynthError::NoWeights);
        }
        for (name, w) in [("ws", &self.ws), ("wt", &self.wt), ("wu", &self.wu)] {
            if let Some(w) = w {
                if w.delay_s() != 0.0 {
                    return Err(SynthError::BadWeight {
                        name,
                        reason: format!("delay_s = {} (weights are delay-free)", w.delay_s()),
                    });
                }
                if let Some(p) = w.poles()?.iter().find(|p| p.re > 0.0) {
                    return Err(SynthError::BadWeight {
                        name,
                        reason: format!("unstable pole {} + {}j", p.re, p.im),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Which norm of the weighted channels is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Criterion {
    /// ‖[W_S S; W_T T; W_U U]‖∞ = sup_ω (Σ|channel|²)^½ (the paper's Eq. 14, MATLAB's default).
    Stacked,
    /// max over channels of each channel's H∞ norm.
    MaxOfChannels,
}

/// A mixed-sensitivity problem on one plant or on a set of plants (one controller for all:
/// κ is the largest over the plants, and the controller must stabilise every one), prepared on
/// a frequency grid.
#[derive(Debug, Clone)]
pub struct Problem {
    plants: Vec<Plant>,
    law: ControlLaw,
    weights: Weights,
    structure: Structure,
    criterion: Criterion,
    omega_rad_s: Vec<f64>,
    // Per plant and grid point (index p·n + k): signed plant; per grid point: basis values and
    // weights; prepared once.
    g: Vec<c64>,
    phi: Vec<c64>,
    w: [Vec<c64>; 3],
    active: [bool; 3],
    // Weight poles on the imaginary axis (frequency, channel): there the closed-loop channel must
    // vanish, or κ is unbounded whatever the grid says.
    axis_poles: Vec<(f64, usize)>,
}

/// Synthesis settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// Start parameters (must stabilise); `None` searches a log-spaced set of candidates.
    pub start: Option<Vec<f64>>,
    /// Maximum convex–concave iterations.
    pub max_iter: usize,
    /// Stop when κ falls by less than this fraction in an iteration.
    pub rel_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            start: None,
            max_iter: 100,
            rel_tol: 1e-7,
        }
    }
}

/// The designed controller.
#[derive(Debug, Clone, Serialize)]
pub struct Design {
    /// Structure name.
    pub structure: String,
    /// Parameter names.
    pub param_names: Vec<String>,
    /// Optimal parameters.
    pub params: Vec<f64>,
    /// κ on the design grid.
    pub kappa_grid: f64,
    /// κ verified: exact Hamiltonian norm (rational delay-free plant) or refined dense-grid peak;
    /// for a plant set the largest over the plants.
    pub kappa: f64,
    /// Convex–concave iterations used.
    pub iterations: usize,
    /// Grid size after refinement.
    pub grid_points: usize,
    /// Margins of the loop L = ±G K; for a plant set the worst over the plants, field by field
    /// ([`Margins::worst`]).
    pub margins: Margins,
    /// Verified κ on each plant, in the order given.
    pub plant_kappa: Vec<f64>,
    /// Margins on each plant, in the order given.
    pub plant_margins: Vec<Margins>,
}

impl Problem {
    /// Prepares the problem on `omega_rad_s` (strictly increasing, positive).
    pub fn new(
        plant: Plant,
        law: ControlLaw,
        weights: Weights,
        structure: Structure,
        criterion: Criterion,
        omega_rad_s: Vec<f64>,
    ) -> Result<Self, SynthError> {
        Self::new_multi(vec![plant], law, weights, structure, criterion, omega_rad_s)
    }

    /// Prepares a multi-model problem: one controller for every plant of `plants` (e.g. models
    /// identified at several operating points or turbines). Each plant gets its own constraints
    /// at each grid frequency, κ is the largest over the plants and stability is required of
    /// every loop. A set of one plant is exactly [`Problem::new`].
    pub fn new_multi(
        plants: Vec<Plant>,
        law: ControlLaw,
        weights: Weights,
        structure: Structure,
        criterion: Criterion,
        omega_rad_s: Vec<f64>,
    ) -> Result<Self, SynthError> {
        if plants.is_empty() {
            return Err(SynthError::NoPlants);
        }
        weights.validate()?;
        if omega_rad_s.len() < 2 {
            return Err(SynthError::BadGrid(format!(
                "{} frequencies, need at least 2",
                omega_rad_s.len()
            )));
        }
        if let Some(i) = (0..omega_rad_s.len()).find(|&i| {
            !(omega_rad_s[i] > 0.0 && omega_rad_s[i].is_finite())
                || (i > 0 && omega_rad_s[i] <= omega_rad_s[i - 1])
        }) {
            return Err(SynthError::BadGrid(format!(
                "omega_rad_s[{i}] = {} is not positive, finite and increasing",
                omega_rad_s[i]
            )));
        }
        if structure.is_empty() {
            return Err(SynthError::ParamCount {
                structure: structure.name.clone(),
                expected: 1,
                got: 0,
            });
        }
        let sign = law.sign();
        let g: Vec<c64> = plants
            .iter()
            .flat_map(|plant| omega_rad_s.iter().map(move |&w| plant.response(w) * sign))
            .collect();
        // A model whose response overflows (or is NaN) somewhere on the grid would make every
        // κ it touches NaN, and NaN compares false: refuse it here, by plant and frequency.
        let n = omega_rad_s.len();
        if let Some(i) = g
            .iter()
            .position(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            return Err(SynthError::NonFinitePlant {
                plant: i / n,
                omega_rad_s: omega_rad_s[i % n],
                value: format!("{} + {}j", g[i].re, g[i].im),
            });
        }
        let phi: Vec<c64> = omega_rad_s
            .iter()
            .flat_map(|&w| structure.basis.iter().map(move |b| b.response(w)))
            .collect();
        let one = |w: &Option<Tf>| -> Vec<c64> {
            omega_rad_s
                .iter()
                .map(|&om| w.as_ref().map_or(c64::new(0.0, 0.0), |t| t.response(om)))
                .collect()
        };
        let w = [one(&weights.ws), one(&weights.wt), one(&weights.wu)];
        let active = [
            weights.ws.is_some(),
            weights.wt.is_some(),
            weights.wu.is_some(),
        ];
        let mut axis_poles = Vec::new();
        for (ch, w) in [&weights.ws, &weights.wt, &weights.wu]
            .into_iter()
            .enumerate()
        {
            if let Some(w) = w {
                for p in w.poles()? {
                    if p.re.abs() <= 1e-12 * p.norm().max(1.0) && p.im >= 0.0 {
                        axis_poles.push((p.im, ch));
                    }
                }
            }
        }
        Ok(Self {
            axis_poles,
            plants,
            law,
            weights,
            structure,
            criterion,
            omega_rad_s,
            g,
            phi,
            w,
            active,
        })
    }

    /// A log-spaced design grid of `n` points from `lo_rad_s` to `hi_rad_s`; it should span the
    /// weights' and the plant's corner frequencies by a decade or more on each side.
    pub fn grid(lo_rad_s: f64, hi_rad_s: f64, n: usize) -> Vec<f64> {
        log_grid(lo_rad_s, hi_rad_s, n)
    }

    /// A design grid of `n` points spanning two decades beyond the corner frequencies (poles and
    /// zeros of the plant and the weights, ignoring corners below 1e−6 of the highest, such as
    /// W_S's quasi-integrator), or the FRD's own range.
    pub fn default_grid(
        plant: &Plant,
        weights: &Weights,
        n: usize,
    ) -> Result<Vec<f64>, SynthError> {
        if let Plant::Frd { frd, .. } = plant {
            let w = frd.omega_rad_s();
            return Ok(log_grid(w[0], w[w.len() - 1], n));
        }
        let mut corners = Vec::new();
        let mut tfs: Vec<&Tf> = [&weights.ws, &weights.wt, &weights.wu]
            .into_iter()
            .flatten()
            .collect();
        if let Plant::Tf(g) = plant {
            tfs.push(g);
        }
        for t in tfs {
            corners.extend(t.poles()?.iter().chain(&t.zeros()?).map(|p| p.norm()));
        }
        let hi = corners.iter().copied().fold(0.0, f64::max);
        if hi <= 0.0 {
            return Ok(log_grid(1e-3, 1e3, n));
        }
        let lo = corners
            .iter()
            .copied()
            .filter(|&c| c >= 1e-6 * hi)
            .fold(hi, f64::min);
        Ok(log_grid(lo / 100.0, hi * 100.0, n))
    }

    /// The structure.
    pub fn structure(&self) -> &Structure {
        &self.structure
    }

    /// The criterion.
    pub fn criterion(&self) -> Criterion {
        self.criterion
    }

    /// The plants, in the order given (one for [`Problem::new`]).
    pub fn plants(&self) -> &[Plant] {
        &self.plants
    }

    fn np(&self) -> usize {
        self.structure.len()
    }

    /// K(jω_k) for parameters ρ (no allocation).
    fn k_at(&self, k: usize, params: &[f64]) -> c64 {
        let np = self.np();
        self.phi[k * np..(k + 1) * np]
            .iter()
            .zip(params)
            .map(|(p, &r)| p * r)
            .sum()
    }

    /// The signed response of plant `p` at grid point k.
    fn g_at(&self, p: usize, k: usize) -> c64 {
        self.g[p * self.omega_rad_s.len() + k]
    }

    /// The weighted channel magnitudes of plant `p` at grid point k: |W_S S|, |W_T T|, |W_U U|.
    fn channels(&self, p: usize, k: usize, params: &[f64]) -> [f64; 3] {
        let kk = self.k_at(k, params);
        let l = self.g_at(p, k) * kk;
        let inv = 1.0 / (1.0 + l).norm();
        [
            self.w[0][k].norm() * inv,
            (self.w[1][k] * l).norm() * inv,
            (self.w[2][k] * kk).norm() * inv,
        ]
    }

    fn combine(&self, c: [f64; 3]) -> f64 {
        match self.criterion {
            Criterion::Stacked => (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt(),
            Criterion::MaxOfChannels => c[0].max(c[1]).max(c[2]),
        }
    }

    /// κ on the design grid, the largest over the plants (ignores stability).
    pub fn kappa_grid(&self, params: &[f64]) -> f64 {
        if !self.axis_poles_cancelled(params) {
            return f64::INFINITY;
        }
        let n = self.omega_rad_s.len();
        (0..self.plants.len() * n)
            .map(|i| self.combine(self.channels(i / n, i % n, params)))
            .fold(0.0, f64::max)
    }

    /// True when every weight pole on the imaginary axis is a zero of its closed-loop channel
    /// on every plant (e.g. W_S with an integrator needs S(0) = 0, i.e. integral action). Checked
    /// on the channel numerators (S: den G·den K, T: num G·num K, U: num K·den G); for FRD only
    /// the controller's factors are known, so the plant is assumed to contribute none.
    fn axis_poles_cancelled(&self, params: &[f64]) -> bool {
        if self.axis_poles.is_empty() {
            return true;
        }
        let Ok(k) = self.structure.controller(params) else {
            return false;
        };
        let one = [1.0];
        self.plants.iter().all(|plant| {
            let (gn, gd): (&[f64], &[f64]) = match plant {
                Plant::Tf(g) => (g.num(), g.den()),
                Plant::Frd { .. } => (&one, &one),
            };
            self.axis_poles.iter().all(|&(w, ch)| {
                let num = match ch {
                    0 => poly::mul(gd, k.den()),
                    1 => poly::mul(gn, k.num()),
                    _ => poly::mul(k.num(), gd),
                };
                let s = c64::new(0.0, w);
                let scale: f64 =
                    num.iter().map(|c| c.abs()).sum::<f64>() * w.max(1.0).powi(num.len() as i32);
                poly::eval(&num, s).norm() <= 1e-10 * scale
            })
        })
    }

    /// The loop L = ±G K on `plant` as a frequency response.
    fn loop_response<'a>(
        &self,
        plant: &'a Plant,
        params: &[f64],
    ) -> Result<LoopFr<'a>, SynthError> {
        Ok(LoopFr {
            plant,
            sign: self.law.sign(),
            k: self.structure.controller(params)?,
        })
    }

    /// Closed-loop stability on every plant: poles for a rational delay-free plant, Nyquist
    /// otherwise.
    pub fn is_stable(&self, params: &[f64]) -> Result<bool, SynthError> {
        for plant in &self.plants {
            if !self.is_stable_on(plant, params)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Closed-loop stability of each plant's loop, in the order given.
    pub fn plant_stability(&self, params: &[f64]) -> Result<Vec<bool>, SynthError> {
        self.plants
            .iter()
            .map(|plant| self.is_stable_on(plant, params))
            .collect()
    }

    fn is_stable_on(&self, plant: &Plant, params: &[f64]) -> Result<bool, SynthError> {
        let k = self.structure.controller(params)?;
        match plant {
            Plant::Tf(g) if g.delay_s() == 0.0 => {
                let l = cancel_origin(&g.scaled(self.law.sign()).series(&k));
                Ok(stable_by_poles(&l)?)
            }
            Plant::Tf(g) => {
                let l = cancel_origin(&g.scaled(self.law.sign()).series(&k));
                Ok(crate::margins::stable_by_nyquist_tf(&l)?)
            }
            Plant::Frd {
                frd,
                unstable_poles,
            } => {
                let lf = self.loop_response(plant, params)?;
                let w = frd.omega_rad_s();
                Ok(stable_by_nyquist(
                    &lf,
                    *unstable_poles,
                    self.structure.integrators(),
                    w[0],
                    w[w.len() - 1],
                ))
            }
        }
    }

    /// Verified κ: ∞ if unstable; exact Hamiltonian norm for a rational delay-free plant; else the
    /// refined peak over a grid 8× denser than the design grid. For a plant set, the largest
    /// over the plants ([`Problem::plant_kappa`] gives each).
    pub fn kappa(&self, params: &[f64]) -> Result<f64, SynthError> {
        Ok(self.kappa_and_peak(params)?.0)
    }

    /// Verified κ and the frequency (rad/s) where it peaks (NaN when unstable); for a plant set
    /// the largest over the plants and its frequency.
    pub fn kappa_and_peak(&self, params: &[f64]) -> Result<(f64, f64), SynthError> {
        let mut worst = (0.0, f64::NAN);
        for plant in &self.plants {
            let (k, w) = self.kappa_and_peak_on(plant, params)?;
            if k > worst.0 || k.is_nan() {
                worst = (k, w);
            }
        }
        Ok(worst)
    }

    /// Verified κ on each plant, in the order given (∞ where that loop is unstable).
    pub fn plant_kappa(&self, params: &[f64]) -> Result<Vec<f64>, SynthError> {
        self.plants
            .iter()
            .map(|plant| Ok(self.kappa_and_peak_on(plant, params)?.0))
            .collect()
    }

    fn kappa_and_peak_on(&self, plant: &Plant, params: &[f64]) -> Result<(f64, f64), SynthError> {
        if !self.is_stable_on(plant, params)? {
            return Ok((f64::INFINITY, f64::NAN));
        }
        if let Plant::Tf(g) = plant
            && g.delay_s() == 0.0
        {
            let channels = self.closed_loop_channels(g, params)?;
            let norms = match self.criterion {
                Criterion::Stacked => hinf_norm_column(&channels).map(|n| vec![n]),
                Criterion::MaxOfChannels => {
                    channels.iter().map(crate::norm::hinf_norm_tf).collect()
                }
            };
            return match norms {
                Ok(ns) => Ok(ns.iter().fold((0.0, f64::NAN), |acc, n| {
                    if n.value > acc.0 {
                        (n.value, n.peak_omega_rad_s)
                    } else {
                        acc
                    }
                })),
                Err(crate::error::NormError::Unstable { .. }) => Ok((f64::INFINITY, f64::NAN)),
                Err(e) => Err(e.into()),
            };
        }
        let dense = self.dense_grid();
        let lf = self.loop_response(plant, params)?;
        let ws = &self.weights;
        let f = |w: f64| {
            let kk = lf.k.response(w);
            let l = lf.response(w);
            let inv = 1.0 / (1.0 + l).norm();
            let ev = |t: &Option<Tf>, x: c64| {
                t.as_ref().map_or(0.0, |t| (t.response(w) * x).norm() * inv)
            };
            self.combine([
                ev(&ws.ws, c64::new(1.0, 0.0)),
                ev(&ws.wt, l),
                ev(&ws.wu, kk),
            ])
        };
        let (k, w) = grid_peak(f, &dense);
        Ok((k, w))
    }

    /// The design grid's range, 8× denser: where κ is verified and margins are found.
    fn dense_grid(&self) -> Vec<f64> {
        let (lo, hi) = (
            self.omega_rad_s[0],
            self.omega_rad_s[self.omega_rad_s.len() - 1],
        );
        log_grid(lo, hi, 8 * self.omega_rad_s.len())
    }

    /// The weighted closed-loop channels W_S S, W_T T, W_U U (present weights only) as transfer functions.
    fn closed_loop_channels(&self, g: &Tf, params: &[f64]) -> Result<Vec<Tf>, SynthError> {
        let k = self.structure.controller(params)?;
        let gs = g.scaled(self.law.sign());
        let nl = poly::mul(gs.num(), k.num());
        let dl = poly::mul(gs.den(), k.den());
        let ch = poly::add(&dl, &nl);
        let s = Tf::rational(&dl, &ch)?;
        let t = Tf::rational(&nl, &ch)?;
        let u = Tf::rational(&poly::mul(k.num(), gs.den()), &ch)?;
        let mut out = Vec::new();
        for (w, c) in [
            (&self.weights.ws, s),
            (&self.weights.wt, t),
            (&self.weights.wu, u),
        ] {
            if let Some(w) = w {
                out.push(cancel_origin(&w.series(&c)));
            }
        }
        Ok(out)
    }

    /// Margins of the loop for parameters ρ, on a grid 8× denser than the design grid; for a
    /// plant set the worst over the plants, field by field ([`Margins::worst`]).
    pub fn margins(&self, params: &[f64]) -> Result<Margins, SynthError> {
        Ok(Margins::worst(&self.plant_margins(params)?))
    }

    /// Margins on each plant, in the order given.
    pub fn plant_margins(&self, params: &[f64]) -> Result<Vec<Margins>, SynthError> {
        let dense = self.dense_grid();
        self.plants
            .iter()
            .map(|plant| Ok(margins(&self.loop_response(plant, params)?, &dense)))
            .collect()
    }
}

/// L(jω) = ±G(jω) K(jω) for a plant and a controller transfer function.
struct LoopFr<'a> {
    plant: &'a Plant,
    sign: f64,
    k: Tf,
}

impl FrequencyResponse for LoopFr<'_> {
    fn response(&self, omega_rad_s: f64) -> c64 {
        self.plant.response(omega_rad_s) * self.k.response(omega_rad_s) * self.sign
    }
}
