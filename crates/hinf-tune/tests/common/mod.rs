//! Helpers shared by the tests: the seed plant from the paper's Bode data, and a
//! derivative-free optimum check for syntheses.

#![allow(dead_code)] // each test binary uses a subset

use hinf_tune::{BodeData, Problem, Tf, fit_rational};

const MAG: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_mag.csv"
);
const PHASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/plant_bode_phase.csv"
);

/// The paper's published plant Bode data (fig:plant-model; magnitude and phase on their own grids).
pub fn seed_bode() -> BodeData {
    BodeData::from_csv_pair(MAG, PHASE).unwrap()
}

/// The seed plant: a 2-zero, 5-pole rational fit of [`seed_bode`].
pub fn seed_plant() -> Tf {
    fit_rational(&seed_bode(), 2, 5).unwrap().tf
}

/// Nelder–Mead on the grid κ of `p` (∞ when unstable), `iterations` steps per start, restarted
/// from its best vertex until it stalls: a derivative-free optimiser sharing nothing with the
/// SOCP iterations, used to check that a synthesis result is a minimum.
pub fn nelder_mead(p: &Problem, x0: [f64; 2], iterations: usize) -> ([f64; 2], f64) {
    let f = |x: &[f64; 2]| {
        if p.is_stable(x).unwrap() {
            p.kappa_grid(x)
        } else {
            f64::INFINITY
        }
    };
    let mut best = (x0, f(&x0));
    for _ in 0..6 {
        let x = best.0;
        let mut s: Vec<([f64; 2], f64)> = vec![x, [x[0] * 1.5, x[1]], [x[0], x[1] * 1.5]]
            .into_iter()
            .map(|v| (v, f(&v)))
            .collect();
        for _ in 0..iterations {
            s.sort_by(|a, b| a.1.total_cmp(&b.1));
            let c = [(s[0].0[0] + s[1].0[0]) / 2.0, (s[0].0[1] + s[1].0[1]) / 2.0];
            let at = |t: f64| [c[0] + t * (s[2].0[0] - c[0]), c[1] + t * (s[2].0[1] - c[1])];
            let r = at(-1.0);
            let fr = f(&r);
            if fr < s[0].1 {
                let e = at(-2.0);
                let fe = f(&e);
                s[2] = if fe < fr { (e, fe) } else { (r, fr) };
            } else if fr < s[1].1 {
                s[2] = (r, fr);
            } else {
                let k = at(0.5);
                let fk = f(&k);
                if fk < s[2].1 {
                    s[2] = (k, fk);
                } else {
                    for i in 1..3 {
                        let v = [(s[0].0[0] + s[i].0[0]) / 2.0, (s[0].0[1] + s[i].0[1]) / 2.0];
                        s[i] = (v, f(&v));
                    }
                }
            }
        }
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if s[0].1 >= best.1 * (1.0 - 1e-9) {
            break;
        }
        best = s[0];
    }
    best
}
