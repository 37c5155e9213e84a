//! What both solvers share: the level they are handed ([`LevelInput`]),
//! the tolerances that must agree between them, and the loop over the
//! levels in priority order that stops at the deadline.

use std::sync::Arc;
use std::time::Instant;

use super::rows::Rows;
use super::solution::{LevelReport, Method};

/// One level handed to a solver: a name for the report and its rows.
pub(crate) struct LevelInput<'a> {
    /// Shared with the report, so that naming a level allocates nothing.
    pub name: &'a Arc<str>,
    pub rows: &'a Rows,
}

/// A violation below this (relative to the bound) counts as satisfied when
/// deciding whether a level needs a solve.
pub(crate) const SATISFIED_TOL: f64 = 1e-10;

/// An inequality row whose optimal violation exceeds this (relative) is
/// pinned at its optimal value.
pub(crate) const PINNED_TOL: f64 = 1e-9;

/// Whether `deadline` has passed. In unit tests it can also be made to
/// pass at a chosen check ([`test_clock`]), to stop a solve at any point.
pub(crate) fn out_of_time(deadline: Option<Instant>) -> bool {
    #[cfg(test)]
    if deadline.is_some() && test_clock::tick() {
        return true;
    }
    deadline.is_some_and(|d| Instant::now() >= d)
}

/// How a level's solve ended, as the level loop needs to know.
pub(crate) enum LevelFlow {
    /// Go on to the next level.
    Continue,
    /// Stop here: later levels are not reached (the deadline passed, or the
    /// level failed).
    Stop,
    /// Give up the whole solve (the caller falls back to another solver).
    Abort,
}

/// Runs `solve` on each level in priority order, timing it into its report,
/// until one stops or the deadline passes: the remaining levels are then
/// reported as not reached. Returns the reports and whether every level
/// ran, or `None` if a level aborted.
pub(crate) fn solve_in_order(
    levels: &[LevelInput<'_>],
    method: Method,
    deadline: Option<Instant>,
    mut solve: impl FnMut(usize, &LevelInput<'_>, &mut LevelReport) -> LevelFlow,
) -> Option<(Vec<LevelReport>, bool)> {
    let mut reports: Vec<LevelReport> = Vec::with_capacity(levels.len());
    let mut stopped = false;
    for (index, level) in levels.iter().enumerate() {
        let t0 = Instant::now();
        let mut report = LevelReport::not_reached(level.name, level.rows.kept(), method);
        if stopped || out_of_time(deadline) {
            stopped = true;
            reports.push(report);
            continue;
        }
        match solve(index, level, &mut report) {
            LevelFlow::Continue => {}
            LevelFlow::Stop => stopped = true,
            LevelFlow::Abort => return None,
        }
        report.time_us = t0.elapsed().as_secs_f64() * 1e6;
        reports.push(report);
    }
    Some((reports, !stopped))
}

/// A deadline that passes at a chosen deadline check of a solve, so that
/// tests can stop it inside a level without depending on the clock. Per
/// thread; only a solve given some deadline counts checks.
#[cfg(test)]
pub(crate) mod test_clock {
    use std::cell::Cell;

    thread_local! {
        static CHECKS: Cell<(usize, Option<usize>)> = const { Cell::new((0, None)) };
    }

    /// Counts checks from 0 again; from check `at` on (`None`: never), the
    /// deadline has passed.
    pub(crate) fn expire_at(at: Option<usize>) {
        CHECKS.set((0, at));
    }

    /// The number of checks made since [`expire_at`].
    pub(crate) fn checks() -> usize {
        CHECKS.get().0
    }

    pub(crate) fn tick() -> bool {
        let (made, at) = CHECKS.get();
        CHECKS.set((made + 1, at));
        at.is_some_and(|k| made >= k)
    }
}
