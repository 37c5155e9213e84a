//! Warm start across solves (`docs/DESIGN.md#warm-start`): the working set
//! each level ended with in the last solve is the next solve's guess for
//! that level. A guess is checked before it is used: its rows are
//! factored (they must be independent in the free directions), the point
//! is moved onto their bounds by the shortest step in the free directions,
//! and that point must satisfy every hard row. Only then does the level's
//! iteration start from it, with the guessed working set; otherwise it
//! starts cold, from where the level began. Either way the iteration runs
//! to its own optimality test, so a guess changes how fast a level is
//! solved, never what counts as its optimum.

use super::super::dense::{dot, norm};
use super::super::levels::LevelInput;
use super::super::rows::Rows;
use super::super::solution::WarmStart;
use super::hard::Active;
use super::{WORK_RANK_TOL, Workspace};

/// At most this many rows that block the move onto a guess join its
/// working set before the guess is given up.
const MAX_JOINED: usize = 8;

/// The guesses: one working set per level of the last solve, and one for
/// its final step.
#[derive(Default)]
pub(super) struct Guesses {
    /// Per level: the working set it ended with, each row named by its
    /// level, its index there and the bound it was held at, and the
    /// iterations it took, from the last solve that solved it; `None` if
    /// none has.
    levels: Vec<Option<Guess>>,
    /// The row count of each level in the solve that recorded them.
    shape: Vec<usize>,
    /// The number of leading levels whose row count is the same in this
    /// solve as in the last: a guess for level `k` names rows of levels
    /// before `k`, so it is used only if `k ≤ same_shape`.
    same_shape: usize,
    /// The guess being tried, as hard rows of this solve.
    mapped: Vec<Active>,
    /// The working set the level began with, to go back to.
    saved_rows: Vec<Active>,
    saved_proj: Vec<f64>,
    /// How the last level solved used its guess.
    pub(super) outcome: WarmStart,
}

/// One level's guess.
#[derive(Clone, Default)]
struct Guess {
    rows: Vec<(u32, u32, bool)>,
    iterations: u32,
}

/// A guess is tried only for a level that took at least this many
/// iterations in the last solve: one that took fewer cannot be solved in
/// fewer steps than the move onto the guess and the step from there.
const MIN_ITERATIONS: u32 = 2;

impl Guesses {
    /// Compares the levels' row counts with the last solve's, and records
    /// this solve's (the final step counts as one more level).
    pub(super) fn begin(&mut self, levels: &[LevelInput<'_>]) {
        let now = levels.iter().map(|l| l.rows.len());
        self.same_shape = self
            .shape
            .iter()
            .zip(now.clone())
            .take_while(|(a, b)| **a == *b)
            .count();
        if self.same_shape == levels.len() && self.shape.len() == levels.len() {
            // Every level the same: the final step's guess applies too.
            self.same_shape += 1;
        }
        if self.shape.len() != levels.len() {
            // Another number of levels: the final step's guess would land on
            // a level's index.
            self.levels.clear();
        }
        self.shape.clear();
        self.shape.extend(now);
        self.levels.resize(levels.len() + 1, None);
    }
}

impl Workspace {
    /// Records the working set level `index` ended with, after
    /// `iterations`, as the next solve's guess for it.
    pub(super) fn record_guess(&mut self, index: usize, iterations: u32) {
        let Some(slot) = self.guesses.levels.get_mut(index) else {
            return;
        };
        let guess = slot.get_or_insert_with(Guess::default);
        guess.iterations = iterations;
        guess.rows.clear();
        guess.rows.extend(self.work.rows.iter().map(|b| {
            let h = &self.hard.rows[b.row];
            (h.level, h.row, b.upper)
        }));
    }

    /// The hard row that is row `row` of level `level`, if it is one.
    fn hard_row_of(&self, level: u32, row: u32) -> Option<usize> {
        let fixed = self.hard.fixed.iter().find(|f| f.level == level as usize)?;
        if fixed.chunks.is_empty() {
            return None;
        }
        let first = fixed.chunks.start;
        let start = if first == 0 {
            0
        } else {
            self.hard.chunks[first - 1].end
        };
        let end = self.hard.chunks[fixed.chunks.end - 1].end;
        let rows = &self.hard.rows[start..end];
        rows.binary_search_by_key(&row, |h| h.row).ok().map(|i| start + i)
    }

    /// Tries the guess for level `index` of the solve (`rows` its soft
    /// rows, already set up): on success the point is on the guessed
    /// working set's bounds and satisfies every hard row, the working set
    /// is the guess, factored, and `true` is returned; otherwise nothing
    /// has changed. Sets [`Guesses::outcome`].
    pub(super) fn try_guess(&mut self, index: usize, rows: &Rows, earlier: &[LevelInput<'_>]) -> bool {
        self.guesses.outcome = WarmStart::Cold;
        if index > self.guesses.same_shape {
            return false;
        }
        let Some(Some(guess)) = self.guesses.levels.get(index) else {
            return false;
        };
        if guess.iterations < MIN_ITERATIONS {
            return false;
        }
        let guess = &guess.rows;
        let mut mapped = std::mem::take(&mut self.guesses.mapped);
        mapped.clear();
        let mut valid = guess.len() <= self.pins.p;
        for &(level, row, upper) in guess.iter() {
            let Some(j) = self.hard_row_of(level, row).filter(|_| valid) else {
                valid = false;
                break;
            };
            let h = &self.hard.rows[j];
            let bound = if upper { h.hi } else { h.lo };
            valid &= bound.is_finite();
            mapped.push(Active { row: j, upper });
        }
        self.guesses.mapped = mapped;
        self.guesses.outcome = WarmStart::Rejected;
        if !valid {
            return false;
        }
        if self.same_as_working_set() {
            // Nothing to move: the level starts on its guess already.
            self.guesses.outcome = WarmStart::Held;
            return false;
        }
        self.swap_in_guess(earlier);
        if self.move_onto_guess(earlier) {
            for k in 0..self.level.rows.len() {
                self.level.alpha[k] = rows.dot(self.level.rows[k], &self.x);
            }
            self.guesses.outcome = WarmStart::Held;
            true
        } else {
            self.swap_out_guess();
            false
        }
    }

    /// True if the guess is the working set (as a set of rows and bounds).
    fn same_as_working_set(&self) -> bool {
        let (guess, work) = (&self.guesses.mapped, &self.work.rows);
        guess.len() == work.len()
            && guess
                .iter()
                .all(|g| work.iter().any(|w| w.row == g.row && w.upper == g.upper))
    }

    /// After a level's iteration: whether it ended on the working set it
    /// was guessed to end on ([`WarmStart::Held`]) or changed it.
    pub(super) fn settle_guess(&mut self) {
        if self.guesses.outcome == WarmStart::Held && !self.same_as_working_set() {
            self.guesses.outcome = WarmStart::Adjusted;
        }
    }

    /// Makes the guess the working set, keeping the one the level began
    /// with.
    fn swap_in_guess(&mut self, earlier: &[LevelInput<'_>]) {
        self.restore_set_aside();
        self.guesses.saved_rows.clone_from(&self.work.rows);
        self.guesses.saved_proj.clone_from(&self.work.proj);
        for b in &self.work.rows {
            self.hard.rows[b.row].in_work = false;
        }
        self.work.rows.clear();
        self.work.proj.clear();
        for i in 0..self.guesses.mapped.len() {
            let b = self.guesses.mapped[i];
            self.add_to_working_set(earlier, b);
        }
        self.work.factored = usize::MAX;
    }

    /// Goes back to the working set the level began with.
    fn swap_out_guess(&mut self) {
        self.restore_set_aside();
        for b in &self.work.rows {
            self.hard.rows[b.row].in_work = false;
        }
        std::mem::swap(&mut self.work.rows, &mut self.guesses.saved_rows);
        std::mem::swap(&mut self.work.proj, &mut self.guesses.saved_proj);
        for b in &self.work.rows {
            self.hard.rows[b.row].in_work = true;
        }
        self.work.factored = usize::MAX;
    }

    /// Factors the guessed working set and moves q̇ onto its bounds by the
    /// shortest step in the free directions, if its rows are independent
    /// there and the point reached satisfies every hard row (the ratio
    /// test along the step, which sees every row the step could cross:
    /// the hard rows are convex, and the start satisfies them all). A row
    /// that blocks the step joins the working set and the step is taken
    /// again, up to [`MAX_JOINED`] rows.
    fn move_onto_guess(&mut self, earlier: &[LevelInput<'_>]) -> bool {
        let p = self.pins.p;
        for _ in 0..=MAX_JOINED {
            let h = self.work.rows.len();
            self.factor_working_set();
            let qr = &self.work.qr;
            for i in 0..h {
                let u = &self.work.proj[i * p..(i + 1) * p];
                let d = qr.r(i, i).abs();
                if d.is_nan() || d <= WORK_RANK_TOL * norm(u) {
                    return false;
                }
            }
            // The rows' distances to their bounds, c; the step
            // y = Q [R⁻ᵀ c; 0] is the shortest with Uᵀ y = c.
            self.step.dy[..p].iter_mut().for_each(|v| *v = 0.0);
            for i in 0..h {
                let b = self.work.rows[i];
                let row = &self.hard.rows[b.row];
                let bound = if b.upper { row.hi } else { row.lo };
                let mut v = bound - dot(row.a(earlier), &self.x);
                for j in 0..i {
                    v -= qr.r(j, i) * self.step.dy[j];
                }
                self.step.dy[i] = v / qr.r(i, i);
            }
            qr.apply_q(&mut self.step.dy[..p]);
            self.lift();
            let dnorm = norm(&self.step.dx);
            if !dnorm.is_finite() {
                return false;
            }
            if dnorm == 0.0 {
                return true;
            }
            match self.ratio_test(earlier, 1.0, dnorm) {
                (_, None) => break,
                (_, Some(b)) if h < p => self.add_to_working_set(earlier, b),
                _ => return false,
            }
        }
        if self.work.rows.len() > self.work.factored {
            // The last row to join blocked a step not taken.
            return false;
        }
        for (x, d) in self.x.iter_mut().zip(&self.step.dx) {
            *x += d;
        }
        for (moved, step) in self.hard.span_moved.iter_mut().zip(&self.hard.span_step) {
            *moved += step;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::Workspace;
    use super::super::hard::Active;
    use crate::stack::WarmStart;

    fn rows(set: &[(usize, bool)]) -> Vec<Active> {
        set.iter().map(|&(row, upper)| Active { row, upper }).collect()
    }

    fn workspace(guess: &[(usize, bool)], work: &[(usize, bool)]) -> Workspace {
        let mut ws = Workspace::new();
        ws.guesses.mapped = rows(guess);
        ws.work.rows = rows(work);
        ws
    }

    /// A guess is the working set when both hold the same rows at the same
    /// bounds, in any order; a level that tried it keeps `Held` only if it
    /// ended on exactly those.
    #[test]
    fn a_guess_matches_a_working_set_of_the_same_rows_at_the_same_bounds() {
        let guess = [(1, true), (4, false)];
        let cases = [
            (vec![(4, false), (1, true)], true),
            (vec![(4, false), (1, false)], false),
            (vec![(4, false), (2, true)], false),
            (vec![(1, true)], false),
            (vec![(1, true), (4, false), (2, true)], false),
        ];
        for (work, same) in cases {
            let mut ws = workspace(&guess, &work);
            assert_eq!(ws.same_as_working_set(), same, "{work:?}");
            ws.guesses.outcome = WarmStart::Held;
            ws.settle_guess();
            let want = if same {
                WarmStart::Held
            } else {
                WarmStart::Adjusted
            };
            assert_eq!(ws.guesses.outcome, want, "{work:?}");
        }
        // Only a guess that held can become adjusted.
        let mut ws = workspace(&guess, &[(2, true)]);
        ws.guesses.outcome = WarmStart::Rejected;
        ws.settle_guess();
        assert_eq!(ws.guesses.outcome, WarmStart::Rejected);
    }
}
