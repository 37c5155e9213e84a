//! The working set: hard rows held at a bound, the QR factorisation of
//! their projections (`working_qr.rs`), the model rows' `Qᵀ u` under it,
//! and the multiplier test that drops a row.

use super::super::dense::norm;
use super::super::levels::LevelInput;
use super::super::rows::Rows;
use super::hard::Active;
use super::{MULT_TOL, Workspace, independent_of_working};

/// The working set is factored anew once its factorisation holds more
/// than this many reflectors per row (`WorkingQr::history_exceeds`): a
/// bound on the cost of applying `Q` in a long level.
const HISTORY: usize = 4;

impl Workspace {
    /// Makes sure the cache of soft row `k`'s `Qᵀ u` has seen every
    /// transformation of the working set's factorisation, applying only
    /// those it has not seen, and returns its offset in `level.qt`. The
    /// working set must be factored.
    pub(super) fn ensure_working_qt(&mut self, rows: &Rows, k: usize) -> usize {
        if let Some(o) = self.current_qt(k) {
            return o;
        }
        let p = self.pins.p;
        if self.level.qt_slot[k] == usize::MAX {
            let start = self.level.qt.len();
            self.level.qt.resize(start + p, 0.0);
            self.level.qt_slot[k] = start;
            self.level.qt_epoch[k] = self.work.epoch.wrapping_sub(1);
        }
        let o = self.level.qt_slot[k];
        if self.level.qt_epoch[k] != self.work.epoch {
            match self.ensure_projection(rows, k) {
                Some(src) => self.level.qt[o..o + p].copy_from_slice(&self.level.proj[src..src + p]),
                None => self.level.qt[o..o + p].copy_from_slice(rows.row(self.level.rows[k]).a),
            }
            self.level.qt_seen[k] = 0;
            self.level.qt_epoch[k] = self.work.epoch;
        }
        let (seen, ops) = (self.level.qt_seen[k], self.work.qr.ops());
        if seen < ops {
            self.work.qr.apply_qt_from(&mut self.level.qt[o..o + p], seen);
            self.level.qt_seen[k] = ops;
        }
        o
    }

    /// The offset of soft row `k`'s cached `Qᵀ u` in `level.qt` if it has
    /// seen every transformation of the current factorisation.
    fn current_qt(&self, k: usize) -> Option<usize> {
        let o = self.level.qt_slot[k];
        (o != usize::MAX
            && self.level.qt_epoch[k] == self.work.epoch
            && self.level.qt_seen[k] == self.work.qr.ops())
        .then_some(o)
    }

    /// Factors the working rows that joined since the last call (one
    /// reflector each); after new pins or a new working set
    /// (`factored == usize::MAX`) it factors them all anew.
    pub(super) fn factor_working_set(&mut self) {
        let (p, h) = (self.pins.p, self.work.rows.len());
        if self.work.factored != usize::MAX && self.work.qr.history_exceeds(HISTORY) {
            self.work.factored = usize::MAX;
        }
        if self.work.factored == usize::MAX {
            self.work.epoch += 1;
            self.work.qr.clear(p);
            self.work.factored = 0;
        }
        for j in self.work.factored..h {
            self.work.qr.append(&self.work.proj[j * p..(j + 1) * p]);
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

    /// Adds the row `b` that blocked a step to the working set, unless its
    /// projection lies in the span of the working rows' by the rank rule
    /// `fix_level` keeps working rows by (`independent_of_working`). Such
    /// a row barely moves along any direction the working set
    /// leaves (at most that tolerance times the step), yet taken in it
    /// would make the working rows nearly dependent, and their multipliers
    /// and the Newton direction ill-determined; it is set aside instead:
    /// the ratio test passes over it until a row leaves the working set.
    /// The check needs the working set factored up to the new row (as it
    /// is after a step of the iteration); otherwise the row is added.
    pub(super) fn admit_to_working_set(&mut self, earlier: &[LevelInput<'_>], b: Active) {
        self.add_to_working_set(earlier, b);
        let (p, h) = (self.pins.p, self.work.rows.len());
        if self.work.factored != h - 1 {
            return;
        }
        let w = &mut self.work;
        let proj = &w.proj[(h - 1) * p..h * p];
        let full = norm(proj);
        let outside = w.qr.append(proj);
        w.qr.pop();
        let row = &mut self.hard.rows[b.row];
        if independent_of_working(outside, full, row.norm) {
            return;
        }
        row.in_work = false;
        row.set_aside = true;
        w.rows.pop();
        w.proj.truncate((h - 1) * p);
        w.set_aside.push(b.row);
    }

    /// Lets the rows set aside block steps again (the working set they lay
    /// in the span of has changed).
    pub(super) fn restore_set_aside(&mut self) {
        for &r in &self.work.set_aside {
            self.hard.rows[r].set_aside = false;
        }
        self.work.set_aside.clear();
    }

    pub(super) fn remove_from_working_set(&mut self, i: usize) {
        self.restore_set_aside();
        let p = self.pins.p;
        let b = self.work.rows.remove(i);
        self.hard.rows[b.row].in_work = false;
        // Its column leaves the factorisation, which stays current.
        if self.work.factored != usize::MAX && i < self.work.factored {
            self.work.qr.remove(i);
            self.work.factored -= 1;
        }
        self.work.proj.drain(i * p..(i + 1) * p);
    }

    /// At a stationary point of the working subspace: drops the working row
    /// with the most negative multiplier and returns its hard row, or returns
    /// `None` if every multiplier is nonnegative (the level is optimal).
    /// The working set must have been factored at this working set.
    pub(super) fn check_multipliers(&mut self, rows: &Rows) -> Option<usize> {
        let h = self.work.rows.len();
        if h == 0 {
            return None;
        }
        let p = self.pins.p;
        // The gradient in the free directions, Σ uᵢ ρᵢ over the model rows,
        // under `Qᵀ` (`Q` is orthogonal, so its norm is the gradient's):
        // Σ (Qᵀ uᵢ) ρᵢ over the rows whose cached product is current (all
        // of them after a Newton direction with a free direction left),
        // plus `Qᵀ` applied once to the sum over the others.
        self.step.tmp[..p].iter_mut().for_each(|v| *v = 0.0);
        self.step.g[..p].iter_mut().for_each(|v| *v = 0.0);
        let mut uncached = false;
        for i in 0..self.level.model.len() {
            let (k, target) = self.level.model[i];
            let rho = self.level.alpha[k] - target;
            if let Some(o) = self.current_qt(k) {
                let u = &self.level.qt[o..o + p];
                self.step.tmp[..p]
                    .iter_mut()
                    .zip(u)
                    .for_each(|(g, u)| *g += rho * u);
                continue;
            }
            uncached = true;
            let u = match self.ensure_projection(rows, k) {
                Some(o) => &self.level.proj[o..o + p],
                None => rows.row(self.level.rows[k]).a,
            };
            self.step.g[..p]
                .iter_mut()
                .zip(u)
                .for_each(|(g, u)| *g += rho * u);
        }
        if uncached {
            self.work.qr.apply_qt_from(&mut self.step.g[..p], 0);
            self.step.tmp[..p]
                .iter_mut()
                .zip(&self.step.g[..p])
                .for_each(|(t, g)| *t += g);
        }
        let gnorm = norm(&self.step.tmp[..p]);
        if gnorm == 0.0 {
            return None;
        }
        self.work.qr.solve_r(&mut self.step.tmp[..h]);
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
        let row = self.work.rows[worst].row;
        self.remove_from_working_set(worst);
        Some(row)
    }
}
