//! One convex–concave step as a second-order-cone programme (assembled for clarabel).

use super::{Criterion, Problem};
use crate::error::SynthError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::c64;

impl Problem {
    /// One SOCP: min t s.t. ‖v_pk(ρ)‖/c_pk ≤ γ ℓ_pk(ρ)/c_pk + t for every plant p and frequency
    /// k in `in_socp` (index p·n + k), |ρ_i − ρc_i| ≤ δ_i.
    /// Returns None when no descent (t ≥ 0 to solver accuracy).
    pub(super) fn ccp_step(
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

/// Buffers of one SOCP, reused across steps.
#[derive(Default)]
pub(super) struct SocpScratch {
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
