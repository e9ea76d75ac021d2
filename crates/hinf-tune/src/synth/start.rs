//! The start search: a stabilising controller to begin the convex–concave iterations from, and
//! the κ landscape over two parameters (for checking optimality).

use super::Problem;
use crate::error::SynthError;
#[cfg(feature = "parallel")]
use rayon::prelude::*;

impl Problem {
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
        #[cfg(feature = "parallel")]
        let rows = p0.par_iter();
        #[cfg(not(feature = "parallel"))]
        let rows = p0.iter();
        rows.map(|&a| {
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
}
