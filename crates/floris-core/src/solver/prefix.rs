//! Prefix reuse for the sequential solve: checkpoints of the solver state between turbines.
//!
//! FLORIS's sequential solver visits turbines in downstream (sorted) order, and a turbine only
//! changes the rows of the turbines after it. So the state *before* sorted turbine `m` — the
//! combined wake deficit and the TI at every rotor point of turbines `m..` — depends only on
//! the yaws of turbines `0..m`, and so do the operating points of turbines `0..m`. When a
//! new set of yaws differs from the previous one first at sorted turbine `c`, the solve can
//! restart from a checkpoint taken at any level `m ≤ c` in the previous solve and gives the
//! same bits as a fresh solve (the same operations on the same numbers).
//!
//! Which levels to checkpoint is learned: a level is saved once some call has wanted to
//! restart there. An enumeration in lexicographic order restarts at a few levels only (the
//! first turbine of each group); after one full solve per new level it costs only the
//! re-solved tail plus a copy of the tail's rows. Storage for a level (`(n − m)·row_floats`
//! floats) is allocated the first time it is wanted and reused afterwards, so steady-state
//! calls allocate nothing.
//!
//! A solve saves only the first [`MAX_SAVES_PER_SOLVE`] wanted levels after the one it
//! restarted from: an enumeration's next restarts are near its last one (Serial-Refine's at
//! the next turbine), and saving every wanted level would copy `O(n²)` floats per solve once
//! every level has been wanted (75 MB at 1024 turbines). A restart wanted deeper than the
//! levels saved starts from the deepest valid level below it, the same bits.

/// How many wanted levels one solve saves at most (the first after its restart level).
pub(super) const MAX_SAVES_PER_SOLVE: usize = 4;

/// Checkpoints of the solver state, per level (sorted turbine index).
#[derive(Debug, Clone)]
pub(super) struct Checkpoints {
    /// Floats saved per turbine row: the deficit and TI at each rotor point, and for the GCH
    /// solve the rotor sums of the transverse velocities.
    row_floats: usize,
    /// The yaw (degrees, as bits: -0.0 and 0.0 differ) of each sorted turbine in the last
    /// prefix-reusing solve.
    last_yaw_bits: Vec<u64>,
    /// The solver's arrays hold the result of the last prefix-reusing solve. Any other solve
    /// and `set_conditions` clear it.
    current: bool,
    /// Per level: some call has wanted to restart here, so solves save the state here.
    wanted: Vec<bool>,
    /// Per level: `saved` holds the state of the last prefix-reusing solve here.
    valid: Vec<bool>,
    /// Per level m: rows m.. of the combined wake deficit, then rows m.. of the point TI.
    saved: Vec<Vec<f64>>,
    /// The levels the current solve has saved, and the deepest of them.
    saves: usize,
    last_saved: usize,
}

impl Checkpoints {
    pub(super) fn new(n_turbines: usize, row_floats: usize) -> Self {
        Self {
            row_floats,
            last_yaw_bits: vec![0; n_turbines],
            current: false,
            wanted: vec![false; n_turbines],
            valid: vec![false; n_turbines],
            saved: vec![Vec::new(); n_turbines],
            saves: 0,
            last_saved: 0,
        }
    }

    /// The solver's state no longer matches the last prefix-reusing solve.
    pub(super) fn forget(&mut self) {
        self.current = false;
    }

    /// New conditions: forget the state and the learned levels (the sort order may differ).
    pub(super) fn reset(&mut self) {
        self.current = false;
        self.wanted.fill(false);
    }

    /// Records the new yaws (`yaw_deg[order[i]]` for sorted turbine i) and returns the level
    /// to restart from: the deepest level at or before the first changed turbine whose state
    /// is saved (0, the initial state, if none), or `n` when nothing changed.
    pub(super) fn restart_level(&mut self, order: &[usize], yaw_deg: &[f64]) -> usize {
        let n = order.len();
        self.saves = 0;
        self.last_saved = 0;
        let mut first_changed = if self.current { n } else { 0 };
        for (i, &k) in order.iter().enumerate() {
            let bits = yaw_deg[k].to_bits();
            if bits != self.last_yaw_bits[i] {
                first_changed = first_changed.min(i);
                self.last_yaw_bits[i] = bits;
            }
        }
        if first_changed == n {
            return n;
        }
        if first_changed > 0 && !self.wanted[first_changed] {
            self.wanted[first_changed] = true;
            // First time this level is wanted: size its storage once.
            let rows = (n - first_changed) * self.row_floats;
            if self.saved[first_changed].len() != rows {
                self.saved[first_changed] = vec![0.0; rows];
            }
        }
        (1..=first_changed)
            .rev()
            .find(|&m| self.valid[m])
            .unwrap_or(0)
    }

    /// Whether a solve should save its state before sorted turbine `m` (a wanted level, and
    /// fewer than [`MAX_SAVES_PER_SOLVE`] saved yet in this solve).
    #[inline]
    pub(super) fn wants(&self, m: usize) -> bool {
        self.wanted[m] && self.saves < MAX_SAVES_PER_SOLVE
    }

    /// Saves the tails (rows m.., each already sliced from row m) of the solver's per-point
    /// arrays; empty slices (arrays a model does not use) take no room.
    pub(super) fn save(&mut self, m: usize, tails: &[&[f64]]) {
        self.saves += 1;
        self.last_saved = m;
        let mut at = 0;
        for t in tails {
            self.saved[m][at..at + t.len()].copy_from_slice(t);
            at += t.len();
        }
    }

    /// Restores the tails saved by [`Self::save`], in the same order.
    pub(super) fn restore(&self, m: usize, tails: &mut [&mut [f64]]) {
        let mut at = 0;
        for t in tails.iter_mut() {
            let len = t.len();
            t.copy_from_slice(&self.saved[m][at..at + len]);
            at += len;
        }
    }

    /// A solve restarted at `start` has finished: levels after it hold this solve's state
    /// exactly where they were wanted and saved (up to the deepest saved); the later ones hold
    /// nothing valid; levels up to `start` are unchanged.
    pub(super) fn finished(&mut self, start: usize) {
        for m in start + 1..self.valid.len() {
            self.valid[m] = self.wanted[m] && m <= self.last_saved;
        }
        self.current = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The restart level follows the first changed turbine once that level has been saved,
    /// and falls back to a fresh solve (level 0) before, after `forget` and after `reset`.
    #[test]
    fn restart_levels_are_learned() {
        let order = [2, 0, 3, 1]; // sorted position i holds input turbine order[i]
        let mut c = Checkpoints::new(4, 2);
        let solve = |c: &mut Checkpoints, yaw: [f64; 4]| {
            let start = c.restart_level(&order, &yaw);
            // What the solver does: save before each wanted level after `start`.
            for m in start + 1..4 {
                if c.wants(m) {
                    c.save(m, &[&vec![m as f64; 4 - m], &vec![0.0; 4 - m]]);
                }
            }
            c.finished(start);
            start
        };
        assert_eq!(solve(&mut c, [0.0; 4]), 0, "nothing saved yet");
        assert_eq!(solve(&mut c, [0.0; 4]), 4, "nothing changed");
        // Input turbine 1 is sorted last (level 3): first time wanted, so a fresh solve.
        assert_eq!(solve(&mut c, [0.0, 1.0, 0.0, 0.0]), 0);
        assert_eq!(solve(&mut c, [0.0, 2.0, 0.0, 0.0]), 3);
        // Input turbine 3 is level 2: not saved yet, so the deepest saved level below it (none).
        assert_eq!(solve(&mut c, [0.0, 2.0, 0.0, 1.0]), 0);
        assert_eq!(solve(&mut c, [0.0, 3.0, 0.0, 2.0]), 2);
        assert_eq!(solve(&mut c, [0.0, 4.0, 0.0, 2.0]), 3);
        // -0.0 is a change (the solve would see other bits).
        assert_eq!(solve(&mut c, [0.0, 4.0, 0.0, 2.0]), 4);
        assert_eq!(solve(&mut c, [0.0, 4.0, -0.0, 2.0]), 0);
        // Level 1 (input turbine 0) is new; level 0 is the fresh solve.
        assert_eq!(solve(&mut c, [1.0, 4.0, -0.0, 2.0]), 0);
        assert_eq!(solve(&mut c, [2.0, 5.0, -0.0, 2.0]), 1);
        let mut wake = [0.0; 3];
        c.restore(1, &mut [&mut wake, &mut [0.0; 3]]);
        assert_eq!(wake, [1.0; 3]);
        c.forget();
        assert_eq!(solve(&mut c, [2.0, 6.0, -0.0, 2.0]), 0);
        assert_eq!(solve(&mut c, [2.0, 7.0, -0.0, 2.0]), 3);
        c.reset();
        assert_eq!(solve(&mut c, [2.0, 8.0, -0.0, 2.0]), 0);
        assert_eq!(
            solve(&mut c, [2.0, 9.0, -0.0, 2.0]),
            0,
            "levels forgotten by reset"
        );
        assert_eq!(solve(&mut c, [2.0, 10.0, -0.0, 2.0]), 3);
    }

    /// A solve saves only the first `MAX_SAVES_PER_SOLVE` wanted levels after its restart: a
    /// restart wanted deeper starts from the deepest saved one.
    #[test]
    fn a_solve_saves_the_first_wanted_levels_only() {
        let n = MAX_SAVES_PER_SOLVE + 3;
        let order: Vec<usize> = (0..n).collect();
        let mut c = Checkpoints::new(n, 1);
        let solve = |c: &mut Checkpoints, yaw: &[f64]| {
            let start = c.restart_level(&order, yaw);
            for m in start + 1..n {
                if c.wants(m) {
                    c.save(m, &[&vec![0.0; n - m]]);
                }
            }
            c.finished(start);
            start
        };
        let mut yaw = vec![0.0; n];
        solve(&mut c, &yaw);
        // Every level wanted once (each a fresh solve: nothing saved before).
        for m in 1..n {
            yaw[m] += 1.0;
            solve(&mut c, &yaw);
        }
        // A solve from 0 saves levels 1..=MAX_SAVES_PER_SOLVE only.
        yaw[0] += 1.0;
        assert_eq!(solve(&mut c, &yaw), 0);
        yaw[n - 1] += 1.0;
        assert_eq!(solve(&mut c, &yaw), MAX_SAVES_PER_SOLVE);
        // That solve saved the levels after it: the last level is valid now.
        yaw[n - 1] += 1.0;
        assert_eq!(solve(&mut c, &yaw), n - 1);
    }
}
