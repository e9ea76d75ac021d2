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
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::c64;
use serde::Serialize;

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

    /// κ on the grid over a rectangle of two parameters (others held at `base`): a landscape for
    /// checking optimality. Unstable points are ∞. Rows follow `p0`, columns `p1`.
    pub fn landscape(
        &self,
        base: &[f64],
        index: (usize, usize),
        p0: &[f64],
        p1: &[f64],
    ) -> Result<Vec<Vec<f64>>, SynthError> {
        self.structure.check_len(base)?;
        use rayon::prelude::*;
        p0.par_iter()
            .map(|&a| {
                p1.iter()
                    .map(|&b| {
                        let mut p = base.to_vec();
                        p[index.0] = a;
                        p[index.1] = b;
                        Ok(if self.is_stable(&p)? {
                            self.kappa_grid(&p)
                        } else {
                            f64::INFINITY
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// Finds a stabilising start: magnitudes 1e−12..1e6 (one per decade), both signs, along each parameter and along
    /// the diagonal; the candidate with the lowest grid κ wins.
    pub fn stabilising_start(&self) -> Result<Vec<f64>, SynthError> {
        let np = self.np();
        let mut cands: Vec<(f64, Vec<f64>)> = Vec::new();
        for e in -12..=6 {
            let mag = 10f64.powi(e);
            for sign in [1.0, -1.0] {
                for i in 0..=np {
                    // Along parameter i, or (i = np) along the diagonal.
                    let c: Vec<f64> = (0..np)
                        .map(|j| if i == j || i == np { sign * mag } else { 0.0 })
                        .collect();
                    cands.push((self.kappa_grid(&c), c));
                }
            }
        }
        // Stability is the expensive test (a Nyquist count for delay plants, where a large
        // gain winds many times), κ on the grid the cheap one: test in increasing κ and stop at
        // the first stable candidate — the one testing every candidate would pick (the sort is
        // stable, so ties keep the enumeration order).
        let mut order: Vec<usize> = (0..cands.len()).collect();
        order.sort_by(|&a, &b| cands[a].0.total_cmp(&cands[b].0));
        let (finite, unbounded): (Vec<usize>, Vec<usize>) =
            order.into_iter().partition(|&i| cands[i].0.is_finite());
        for i in finite {
            if self.is_stable(&cands[i].1)? {
                return Ok(cands.swap_remove(i).1);
            }
        }
        for i in unbounded {
            if self.is_stable(&cands[i].1)? {
                return Err(SynthError::Infeasible(format!(
                    "every stabilising {} controller tried gives an unbounded weighted channel",
                    self.structure.name
                )));
            }
        }
        Err(SynthError::NoStabilisingStart {
            structure: self.structure.name.clone(),
            tried: cands.len(),
        })
    }

    /// Designs the controller: convex–concave iterations on the grid from a stabilising start,
    /// then grid refinement — the frequency of the verified (exact) peak is added to the grid and the
    /// iterations resume — until the grid κ and the verified κ agree to `rel_tol`·10³ or 8 rounds.
    pub fn synthesize(&self, opts: &Options) -> Result<Design, SynthError> {
        let rho0 = match &opts.start {
            Some(p) => {
                self.structure.check_len(p)?;
                if !self.is_stable(p)? {
                    return Err(SynthError::StartNotStabilising { params: p.clone() });
                }
                p.clone()
            }
            None => self.stabilising_start()?,
        };
        let mut problem = self.clone();
        let (mut rho, mut kappa_grid, mut iterations) = problem.ccp(rho0, opts)?;
        let (mut verified, mut peak) = problem.kappa_and_peak(&rho)?;
        for _ in 0..8 {
            if !peak.is_finite() || verified <= kappa_grid * (1.0 + 1e3 * opts.rel_tol) {
                break;
            }
            problem = problem.with_frequency(peak)?;
            let (r, k, it) = problem.ccp(rho, opts)?;
            (rho, kappa_grid, iterations) = (r, k, iterations + it);
            (verified, peak) = problem.kappa_and_peak(&rho)?;
        }
        let plant_margins = self.plant_margins(&rho)?;
        Ok(Design {
            structure: self.structure.name.clone(),
            param_names: self.structure.param_names.clone(),
            kappa_grid,
            kappa: verified,
            iterations,
            grid_points: problem.omega_rad_s.len(),
            margins: Margins::worst(&plant_margins),
            // On the refined problem, where `verified` was found: κ is exactly their max.
            plant_kappa: problem.plant_kappa(&rho)?,
            plant_margins,
            params: rho,
        })
    }

    /// The same problem with one more grid frequency.
    fn with_frequency(&self, omega_rad_s: f64) -> Result<Problem, SynthError> {
        let mut grid = self.omega_rad_s.clone();
        let i = grid.partition_point(|&w| w < omega_rad_s);
        if grid.get(i) == Some(&omega_rad_s) {
            return Ok(self.clone());
        }
        grid.insert(i, omega_rad_s);
        Problem::new_multi(
            self.plants.clone(),
            self.law,
            self.weights.clone(),
            self.structure.clone(),
            self.criterion,
            grid,
        )
    }

    /// Convex–concave iterations on this grid from a stabilising ρ: (ρ, grid κ, iterations).
    fn ccp(&self, mut rho: Vec<f64>, opts: &Options) -> Result<(Vec<f64>, f64, usize), SynthError> {
        let mut kappa = self.kappa_grid(&rho);
        if !kappa.is_finite() {
            return Err(SynthError::Infeasible(format!(
                "κ is not finite at the start {rho:?}"
            )));
        }
        let mut iterations = 0;
        let mut radius = 1.0;
        let mut scratch = SocpScratch::default();
        // Constraint generation: the SOCP carries only (plant, frequency) pairs whose ratio is
        // within half of κ at the current or a rejected controller; the full grid judges every
        // step, and a step that a left-out pair spoils adds those pairs instead of shrinking the
        // region. Pair i is plant i / n at frequency i % n.
        let nw = self.omega_rad_s.len();
        let n = self.plants.len() * nw;
        let ratio = |p: &[f64], i: usize| self.combine(self.channels(i / nw, i % nw, p));
        let mut in_socp: Vec<bool> = (0..n).map(|k| ratio(&rho, k) >= 0.5 * kappa).collect();
        while iterations < opts.max_iter {
            iterations += 1;
            for (k, on) in in_socp.iter_mut().enumerate() {
                *on |= ratio(&rho, k) >= 0.5 * kappa;
            }
            let Some(cand) = self.ccp_step(&rho, kappa, radius, &in_socp, &mut scratch)? else {
                break;
            };
            let kc = self.kappa_grid(&cand);
            if kc < kappa && self.is_stable(&cand)? {
                let gain = (kappa - kc) / kappa;
                rho = cand;
                kappa = kc;
                radius = (radius * 2.0).min(1.0);
                if gain < opts.rel_tol {
                    break;
                }
                continue;
            }
            let missed: Vec<usize> = (0..n)
                .filter(|&k| !in_socp[k] && ratio(&cand, k) >= 0.5 * kappa)
                .collect();
            if !missed.is_empty() && kc.is_finite() {
                missed.iter().for_each(|&k| in_socp[k] = true);
                continue;
            }
            // The step left the region where the linearisation is trusted (or the grid
            // missed an instability): shrink.
            radius *= 0.25;
            if radius < 1e-6 {
                break;
            }
        }
        Ok((rho, kappa, iterations))
    }

    /// One SOCP: min t s.t. ‖v_pk(ρ)‖/c_pk ≤ γ ℓ_pk(ρ)/c_pk + t for every plant p and frequency
    /// k in `in_socp` (index p·n + k), |ρ_i − ρc_i| ≤ δ_i.
    /// Returns None when no descent (t ≥ 0 to solver accuracy).
    fn ccp_step(
        &self,
        rc: &[f64],
        gamma: f64,
        radius: f64,
        in_socp: &[bool],
        sc: &mut SocpScratch,
    ) -> Result<Option<Vec<f64>>, SynthError> {
        let np = self.np();
        let nx = np + 1; // ρ, t
        let chans: Vec<usize> = (0..3).filter(|&i| self.active[i]).collect();
        sc.clear();
        let mut row = 0usize;
        // Rows of A (dense in the nx columns) and b, cone by cone.
        let mut push_row = |sc: &mut SocpScratch, a: &[f64], b: f64| {
            sc.a_rows.extend_from_slice(a);
            sc.b.push(b);
            row += 1;
        };
        let mut arow = vec![0.0; nx];
        let nw = self.omega_rad_s.len();
        let zero = c64::new(0.0, 0.0);
        // The cones of one frequency: all channels stacked in one, or one cone per channel.
        let groups: Vec<Vec<usize>> = match self.criterion {
            Criterion::Stacked => vec![chans.clone()],
            Criterion::MaxOfChannels => chans.iter().map(|&c| vec![c]).collect(),
        };
        for (p, k) in (0..in_socp.len())
            .filter(|&i| in_socp[i])
            .map(|i| (i / nw, i % nw))
        {
            let gk = self.g_at(p, k);
            let kc = self.k_at(k, rc);
            let one_lc = 1.0 + gk * kc;
            let c = one_lc.norm();
            let u = one_lc.conj() / c; // ℓ = Re{u (1 + G φᵀρ)}
            let phi = &self.phi[k * np..(k + 1) * np];
            // s0 = γℓ/c + t  →  b = γ Re{u}/c, A = −[γ Re{u G φ_i}/c, 1]
            let head = |arow: &mut [f64]| -> f64 {
                for i in 0..np {
                    arow[i] = -gamma * (u * gk * phi[i]).re / c;
                }
                arow[np] = -1.0;
                gamma * u.re / c
            };
            // Channel ch: value = w0 + Σ ρ_j w_j (complex) with w_j = factor·φ_j (none for
            // W_S S, whose numerator does not depend on ρ), rows for Re and Im.
            let chan = |ch: usize| -> (c64, Option<c64>) {
                let w = self.w[ch][k];
                match ch {
                    0 => (w, None),
                    1 => (zero, Some(w * gk)),
                    _ => (zero, Some(w)),
                }
            };
            for grp in &groups {
                let b0 = head(&mut arow);
                push_row(sc, &arow, b0);
                for &ch in grp {
                    let (w0, factor) = chan(ch);
                    for part in 0..2 {
                        let pick = |z: c64| if part == 0 { z.re } else { z.im };
                        for i in 0..np {
                            let wj = factor.map_or(zero, |f| f * phi[i]);
                            arow[i] = -pick(wj) / c;
                        }
                        arow[np] = 0.0;
                        push_row(sc, &arow, pick(w0) / c);
                    }
                }
                sc.cones
                    .push(SupportedConeT::SecondOrderConeT(1 + 2 * grp.len()));
            }
        }
        // Trust region: ±(ρ_i − ρc_i) ≤ δ_i.
        let scale = rc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..np {
            let delta = radius * rc[i].abs().max(0.1 * scale).max(1e-12);
            for sgn in [1.0, -1.0] {
                arow.iter_mut().for_each(|v| *v = 0.0);
                arow[i] = sgn;
                push_row(sc, &arow, delta + sgn * rc[i]);
            }
        }
        sc.cones.push(SupportedConeT::NonnegativeConeT(2 * np));
        let m = row;
        // Dense column-major CSC.
        let mut colptr = Vec::with_capacity(nx + 1);
        let mut rowval = Vec::with_capacity(m * nx);
        let mut nzval = Vec::with_capacity(m * nx);
        colptr.push(0);
        for j in 0..nx {
            for r in 0..m {
                let v = sc.a_rows[r * nx + j];
                if v != 0.0 {
                    rowval.push(r);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nx, colptr, rowval, nzval);
        let p = CscMatrix::new(nx, nx, vec![0; nx + 1], vec![], vec![]);
        let mut q = vec![0.0; nx];
        q[np] = 1.0;
        let settings = DefaultSettings {
            verbose: false,
            max_threads: 1,
            tol_gap_abs: 1e-7,
            tol_gap_rel: 1e-7,
            tol_feas: 1e-7,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &sc.b, &sc.cones, settings)
            .map_err(|e| SynthError::Solver(format!("{e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            s => return Err(SynthError::Solver(format!("{s:?}"))),
        }
        let x = &solver.solution.x;
        if x[np] >= -1e-10 * gamma {
            return Ok(None);
        }
        Ok(Some(x[..np].to_vec()))
    }
}

#[derive(Default)]
struct SocpScratch {
    a_rows: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl SocpScratch {
    fn clear(&mut self) {
        self.a_rows.clear();
        self.b.clear();
        self.cones.clear();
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
