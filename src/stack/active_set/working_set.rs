//! The working set: hard rows held at a bound, the QR factorisation of
//! their projections, the model rows' `Qᵀ u` under it, and the multiplier
//! test that drops a row.

use super::super::dense::{append_to_qr, householder, norm};
use super::super::levels::LevelInput;
use super::super::rows::Rows;
use super::hard::Active;
use super::{MULT_TOL, Workspace, working_qr};

impl Workspace {
    /// Makes sure the cache of soft row `k`'s `Qᵀ u` has seen the working
    /// set's first `h` reflectors, applying only those it has not seen, and
    /// returns its offset in `soft_qt`. The working set must be factored.
    pub(super) fn ensure_working_qt(&mut self, rows: &Rows, k: usize, h: usize) -> usize {
        let p = self.pins.p;
        if self.level.qt_slot[k] == usize::MAX {
            let start = self.level.qt.len();
            self.level.qt.resize(start + p, 0.0);
            self.level.qt_slot[k] = start;
            self.level.cached.push(k);
            self.level.qt_epoch[k] = self.work.epoch.wrapping_sub(1);
        }
        let o = self.level.qt_slot[k];
        if self.level.qt_epoch[k] != self.work.epoch || self.level.qt_seen[k] > h {
            match self.ensure_projection(rows, k) {
                Some(src) => self.level.qt[o..o + p].copy_from_slice(&self.level.proj[src..src + p]),
                None => self.level.qt[o..o + p].copy_from_slice(rows.row(self.level.rows[k]).a),
            }
            self.level.qt_seen[k] = 0;
            self.level.qt_epoch[k] = self.work.epoch;
        }
        let seen = self.level.qt_seen[k];
        if seen < h {
            working_qr(&self.work.qr, &self.work.tau, p)
                .apply_qt_range(&mut self.level.qt[o..o + p], seen..h);
            self.level.qt_seen[k] = h;
        }
        o
    }

    /// Factors the working rows' projections. The reflectors of the rows
    /// before the first one removed or appended since the last call are
    /// kept (they are those a full factorisation would compute again), and
    /// so are the cached `Qᵀ u` that have seen only those; after new pins
    /// or a new working set everything is factored anew.
    pub(super) fn factor_working_set(&mut self) {
        let (p, h) = (self.pins.p, self.work.rows.len());
        let keep = if self.work.factored == usize::MAX {
            self.work.epoch += 1;
            0
        } else {
            self.work.factored
        };
        if keep < h {
            for &k in &self.level.cached {
                if self.level.qt_epoch[k] == self.work.epoch && self.level.qt_seen[k] > keep {
                    self.level.qt_epoch[k] = self.work.epoch.wrapping_sub(1);
                }
            }
        }
        // (A `Qᵀ u` that saw more than `h` reflectors is computed again
        // when next used.)
        self.work.tau.truncate(keep);
        self.work.qr.truncate(keep * p);
        for j in keep..h {
            let col = append_to_qr(
                &mut self.work.qr,
                &self.work.tau,
                p,
                j,
                &self.work.proj[j * p..(j + 1) * p],
            );
            let tau = householder(&mut col[j..]);
            self.work.tau.push(tau);
        }
        self.work.factored = h;
    }

    pub(super) fn add_to_working_set(&mut self, earlier: &[LevelInput<'_>], b: Active) {
        let p = self.pins.p;
        let start = self.work.proj.len();
        self.work.proj.resize(start + p, 0.0);
        let a = self.hard.rows[b.row].a(earlier);
        Self::project(
            &self.pins.z,
            self.n,
            p,
            self.pins.identity,
            a,
            self.hard.rows[b.row].cols(),
            &mut self.work.proj[start..start + p],
        );
        self.hard.rows[b.row].in_work = true;
        self.work.rows.push(b);
    }

    pub(super) fn remove_from_working_set(&mut self, i: usize) {
        let p = self.pins.p;
        let b = self.work.rows.remove(i);
        self.hard.rows[b.row].in_work = false;
        // The reflectors of the rows before it stay valid.
        if self.work.factored != usize::MAX {
            self.work.factored = self.work.factored.min(i);
        }
        self.work.proj.drain(i * p..(i + 1) * p);
    }

    /// At a stationary point of the working subspace: drops the working row
    /// with the most negative multiplier and returns its index, or returns
    /// `None` if every multiplier is nonnegative (the level is optimal).
    /// The working set must have been factored at this working set.
    pub(super) fn check_multipliers(&mut self, rows: &Rows) -> Option<usize> {
        let h = self.work.rows.len();
        if h == 0 {
            return None;
        }
        let p = self.pins.p;
        // Gradient in the free directions: Σ uᵢ ρᵢ over the model rows.
        self.step.g[..p].iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.level.model.len() {
            let (k, target) = self.level.model[i];
            let rho = self.level.alpha[k] - target;
            let u = match self.ensure_projection(rows, k) {
                Some(o) => &self.level.proj[o..o + p],
                None => rows.row(self.level.rows[k]).a,
            };
            self.step.g[..p]
                .iter_mut()
                .zip(u)
                .for_each(|(g, u)| *g += rho * u);
        }
        let gnorm = norm(&self.step.g[..p]);
        if gnorm == 0.0 {
            return None;
        }
        self.step.tmp[..p].copy_from_slice(&self.step.g[..p]);
        let qc = working_qr(&self.work.qr, &self.work.tau, p);
        qc.apply_qt(&mut self.step.tmp[..p], h);
        qc.solve_r(&mut self.step.tmp[..h], h);
        let mut worst = None;
        let mut worst_value = -MULT_TOL * gnorm;
        for (i, b) in self.work.rows.iter().enumerate() {
            let nu = self.step.tmp[i];
            let lambda = if b.upper { -nu } else { nu };
            let scaled = lambda * norm(&self.work.proj[i * p..(i + 1) * p]);
            if scaled < worst_value {
                worst_value = scaled;
                worst = Some(i);
            }
        }
        let worst = worst?;
        self.remove_from_working_set(worst);
        Some(worst)
    }
}
