//! One level's solve: the iteration of `docs/DESIGN.md#active-set` and
//! its Newton direction.

use std::time::Instant;

use super::super::dense::{Qr, min_norm_least_squares, min_norm_least_squares_by_rows, norm};
use super::super::levels::{LevelInput, PINNED_TOL, SATISFIED_TOL, out_of_time};
use super::super::rows::{Rows, violation};
use super::super::solution::WarmStart;
use super::{LS_RANK_TOL, LevelEnd, PROJECTION_NOISE, STEP_TOL, Workspace};

/// The step a level may leave untaken, relative to `1 + ‖q̇‖`, when it
/// ends on a row dropped and blocking again and reports itself almost
/// solved (the default δ, the width the cascade keeps fixed rows within).
const REDUCED_TOL: f64 = 1e-7;

impl Workspace {
    /// Solves one level (its rows are soft, everything earlier is fixed),
    /// without the rows marked redundant unless `with_redundant`; with
    /// `guess`, the level of that index tries the last solve's working set
    /// first (`warm.rs`). [`Guesses::outcome`](super::warm::Guesses) tells
    /// how it went.
    pub(super) fn solve_level(
        &mut self,
        rows: &Rows,
        earlier: &[LevelInput<'_>],
        with_redundant: bool,
        guess: Option<usize>,
        deadline: Option<Instant>,
    ) -> LevelEnd {
        self.guesses.outcome = WarmStart::Cold;
        self.level.reduced = false;
        let n = self.n;
        self.level.rows.clear();
        self.level.alpha.clear();
        self.level.norm2.clear();
        // Every row's value at the level's start (kept for `fix_level`
        // when the level does not move; NaN for a row left out).
        let at_zero = self.x.iter().all(|v| *v == 0.0);
        self.level.row_alpha.clear();
        let mut satisfied = true;
        let skipped = |i: usize| !with_redundant && rows.is_redundant(i);
        for i in 0..rows.len() {
            let r = rows.row(i);
            if skipped(i) {
                self.level.row_alpha.push(f64::NAN);
                continue;
            }
            let alpha = if at_zero { 0.0 } else { rows.dot(i, &self.x) };
            self.level.row_alpha.push(alpha);
            if r.lo <= alpha && alpha <= r.hi {
                continue;
            }
            if violation(alpha, r.lo, r.hi) > SATISFIED_TOL * (1.0 + r.lo.abs().min(r.hi.abs())) {
                satisfied = false;
            }
        }
        self.level.held_at_start = satisfied;
        if satisfied || self.pins.p == 0 {
            return LevelEnd::Solved { iterations: 0 };
        }
        for i in 0..rows.len() {
            let r = rows.row(i);
            if skipped(i)
                || (r.lo == f64::NEG_INFINITY && r.hi == f64::INFINITY)
                || rows.norm_squared(i) == 0.0
            {
                continue;
            }
            self.level.rows.push(i);
            self.level.alpha.push(self.level.row_alpha[i]);
            self.level.norm2.push(rows.norm_squared(i));
        }
        if self.level.rows.is_empty() {
            return LevelEnd::Solved { iterations: 0 };
        }
        let m = self.level.rows.len();
        self.level.beta.clear();
        self.level.beta.resize(m, 0.0);
        self.level.proj.clear();
        self.level.slot.clear();
        self.level.slot.resize(m, usize::MAX);
        self.level.qt.clear();
        self.level.qt_slot.clear();
        self.level.qt_slot.resize(m, usize::MAX);
        self.level.qt_seen.clear();
        self.level.qt_seen.resize(m, 0);
        self.level.qt_epoch.clear();
        self.level.qt_epoch.resize(m, 0);
        self.work.epoch += 1;
        // Every product of this level's rows is made anew: the
        // factorisation is too if rows left it since it was last made.
        if self.work.factored != usize::MAX && self.work.qr.has_history() {
            self.work.factored = usize::MAX;
        }
        // A guess that holds is one step: the move onto its bounds.
        let moved = guess.is_some_and(|index| self.try_guess(index, rows, earlier));
        match self.iterate(rows, earlier, n + m, deadline) {
            LevelEnd::Solved { iterations } => {
                self.settle_guess();
                LevelEnd::Solved {
                    iterations: iterations + u32::from(moved),
                }
            }
            end => end,
        }
    }

    /// The iteration of a level set up by [`Workspace::solve_level`].
    fn iterate(
        &mut self,
        rows: &Rows,
        earlier: &[LevelInput<'_>],
        size: usize,
        deadline: Option<Instant>,
    ) -> LevelEnd {
        let m = self.level.rows.len();
        let max_iterations = 100 + 5 * size;
        // The hard row the multiplier test last dropped, while q̇ has not
        // moved since.
        let mut dropped: Option<usize> = None;
        for iteration in 1..=max_iterations {
            if out_of_time(deadline) {
                return LevelEnd::Deadline;
            }
            // Rows in the least-squares model: equalities and violated rows.
            self.level.model.clear();
            for k in 0..m {
                let r = rows.row(self.level.rows[k]);
                let alpha = self.level.alpha[k];
                if r.lo == r.hi || alpha < r.lo {
                    self.level.model.push((k, r.lo));
                } else if alpha > r.hi {
                    self.level.model.push((k, r.hi));
                }
            }
            if self.level.model.is_empty() {
                return LevelEnd::Solved {
                    iterations: iteration as u32 - 1,
                };
            }
            let h = self.work.rows.len();
            self.factor_working_set();
            self.newton_direction(rows, h);
            let xnorm = norm(&self.x);
            let dnorm = norm(&self.step.dx);
            if !dnorm.is_finite() {
                return LevelEnd::NotConverged;
            }
            if dnorm <= STEP_TOL * (1.0 + xnorm) {
                match self.check_multipliers(rows) {
                    None => {
                        return LevelEnd::Solved {
                            iterations: iteration as u32,
                        };
                    }
                    Some(row) => {
                        dropped = Some(row);
                        continue;
                    }
                }
            }
            let Some((t_soft, crossed)) = self.line_search(rows, dnorm) else {
                // No descent left along the Newton direction (rounding).
                match self.check_multipliers(rows) {
                    None => {
                        return LevelEnd::Solved {
                            iterations: iteration as u32,
                        };
                    }
                    Some(row) => {
                        dropped = Some(row);
                        continue;
                    }
                }
            };
            let (t, block) = self.ratio_test(earlier, t_soft, dnorm);
            let blocked = block.is_some();
            // A step that does not move q̇, blocked by the row the
            // multiplier test has just dropped: in exact arithmetic the
            // direction leaves a dropped row's bound (its multiplier was
            // negative), so only rounding brings it back — a row nearly in
            // the span of the other working rows, whose multiplier and rate
            // are then ill-determined — and dropping and taking it in again
            // would repeat without end. If what the step would still move
            // q̇ is within the pinning tolerance, q̇ is the level's optimum
            // to that tolerance; within `REDUCED_TOL`, to reduced accuracy
            // (reported almost solved). A longer step left means the
            // direction and the multipliers disagree by more than rounding
            // (seen where model rows' free parts were taken for rounding,
            // `only_rounding_is_free`): the row is taken in again and the
            // iteration goes on.
            let unmoved = t * dnorm <= STEP_TOL * (1.0 + xnorm);
            if unmoved && dropped.is_some() && block.map(|b| b.row) == dropped {
                let left = t_soft * dnorm;
                if left <= REDUCED_TOL * (1.0 + xnorm) {
                    self.level.reduced = left > PINNED_TOL * (1.0 + xnorm);
                    return LevelEnd::Solved {
                        iterations: iteration as u32,
                    };
                }
            }
            if !unmoved {
                dropped = None;
            }
            // Take the step.
            for (x, d) in self.x.iter_mut().zip(&self.step.dx) {
                *x += t * d;
            }
            for k in 0..m {
                self.level.alpha[k] += t * self.level.beta[k];
            }
            for (moved, step) in self.hard.span_moved.iter_mut().zip(&self.hard.span_step) {
                *moved += t * step;
            }
            if blocked {
                let b = block.expect("a finite blocking step has a blocking row");
                self.admit_to_working_set(earlier, b);
            } else if crossed == 0 || t * dnorm <= STEP_TOL * (1.0 + xnorm) {
                // A full Newton step on an unchanged piece, or a step too
                // short to move q̇ (the next iteration would repeat this
                // one): stationary.
                match self.check_multipliers(rows) {
                    None => {
                        return LevelEnd::Solved {
                            iterations: iteration as u32,
                        };
                    }
                    Some(row) => {
                        dropped = Some(row);
                        continue;
                    }
                }
            }
        }
        LevelEnd::NotConverged
    }

    /// The Newton direction of the level's model in the free directions of
    /// the working set (its minimal-norm least-squares step; the working
    /// set must be factored, with `h` rows), lifted to q̇ in `step.dx`.
    fn newton_direction(&mut self, rows: &Rows, h: usize) {
        let p = self.pins.p;
        // Newton direction in the free directions of the working set.
        let r = p - h;
        self.step.dy[..p].iter_mut().for_each(|v| *v = 0.0);
        if r > 0 {
            let s = self.level.model.len();
            // Fewer model rows than free directions: factor the rows (`Bᵀ`).
            let by_rows = s < r;
            self.step.bmat.resize(s * r, 0.0);
            self.step.rhs.resize(s, 0.0);
            // A row in the span of the pinned and working rows keeps a
            // part of its rounding in the computed free directions: about
            // ε times its coefficients on those rows (scaled to unit
            // length). Taken for a direction, it gives a long step that
            // moves what no row constrains. Such rounding can only exceed
            // the rank threshold where the pinned or the working rows
            // nearly depend on each other.
            let (kp, kw) = (self.pins.dependence(), self.work.qr.dependence());
            let refine = PROJECTION_NOISE * (kp + kw) > LS_RANK_TOL;
            let mut scale2 = 0.0;
            for i in 0..s {
                let (k, target) = self.level.model[i];
                let alpha = self.level.alpha[k];
                let o = self.ensure_working_qt(rows, k);
                let rounding = refine && self.only_rounding_is_free(rows, k, o, h, kp);
                let u = &self.level.qt[o + h..o + p];
                if by_rows {
                    let row = &mut self.step.bmat[i * r..(i + 1) * r];
                    match rounding {
                        true => row.fill(0.0),
                        false => row.copy_from_slice(u),
                    }
                } else {
                    for (j, v) in u.iter().enumerate() {
                        self.step.bmat[j * s + i] = if rounding { 0.0 } else { *v };
                    }
                }
                self.step.rhs[i] = target - alpha;
                scale2 += self.level.norm2[k];
            }
            let (tol, ls) = (LS_RANK_TOL * scale2.sqrt(), &mut self.step.ls);
            let (b, rhs, z) = (&mut self.step.bmat, &self.step.rhs, &mut self.step.zsol);
            if by_rows {
                min_norm_least_squares_by_rows(b, r, s, rhs, z, tol, ls);
            } else {
                min_norm_least_squares(b, s, r, rhs, z, tol, ls);
            }
            self.step.dy[h..p].copy_from_slice(&self.step.zsol[..r]);
            self.work.qr.apply_q(&mut self.step.dy[..p]);
        }
        self.lift();
    }

    /// True if model row `k`'s part in the free directions (its cached
    /// `Qᵀ u` at `o`, `h` working rows) is no larger than the rounding its
    /// part in the span of the pinned and working rows leaves there:
    /// `PROJECTION_NOISE` times the norm of its coefficients on those rows,
    /// each scaled to unit length (the pins' by back substitution in their
    /// `R`, when `kp`, their dependence, makes it matter).
    fn only_rounding_is_free(&mut self, rows: &Rows, k: usize, o: usize, h: usize, kp: f64) -> bool {
        let (n, p) = (self.n, self.pins.p);
        let free = norm(&self.level.qt[o + h..o + p]);
        let tmp = &mut self.step.coefficients;
        tmp.clear();
        tmp.extend_from_slice(&self.level.qt[o..o + h]);
        self.work.qr.solve_r(tmp);
        let mut coefficients2: f64 = (0..h)
            .map(|j| (tmp[j] * self.work.qr.column_norm(j)).powi(2))
            .sum();
        let count = self.pins.count;
        if count > 0 && PROJECTION_NOISE * kp > LS_RANK_TOL {
            let qp = Qr {
                a: &self.pins.qr,
                m: n,
                tau: &self.pins.tau,
            };
            tmp.clear();
            tmp.extend_from_slice(rows.row(self.level.rows[k]).a);
            qp.apply_qt(tmp, count);
            for i in (0..count).rev() {
                let mut v = tmp[i];
                for j in i + 1..count {
                    v -= qp.r(i, j) * tmp[j];
                }
                tmp[i] = v / qp.r(i, i);
            }
            coefficients2 += tmp[..count].iter().map(|c| c * c).sum::<f64>();
        }
        // NaN coefficients (an exactly dependent working row) tell
        // nothing: the free part is then taken for rounding too.
        let noise = PROJECTION_NOISE * coefficients2.sqrt();
        noise.is_nan() || free <= noise
    }
}
