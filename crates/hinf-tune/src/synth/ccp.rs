//! The convex–concave iterations: from a stabilising start, SOCP steps on the grid, then grid
//! refinement at the verified peak until the grid κ and the exact κ agree.

use super::socp::SocpScratch;
use super::{Design, Options, Problem};
use crate::error::SynthError;
use crate::margins::Margins;

impl Problem {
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
}
