//! The lexicographic cascade: one Clarabel QP per level (`docs/DESIGN.md#cascade`).
//!
//! Level k, with variables `x = [q̇; w]` (one slack per row that has a finite
//! side):
//!
//! ```text
//! minimise    ½‖w‖²
//! subject to  lo ≤ a·q̇ − w ≤ hi                      (this level's rows)
//!             min(lo, r*) − δ' ≤ a·q̇ ≤ max(hi, r*) + δ'  (every earlier row)
//! ```
//!
//! with `r*` the earlier row's value at its own level's optimum and
//! `δ' = δ·(1 + |·|)` relative to each side's value. Pinned earlier rows
//! (equalities, violated inequalities) with independent coefficients are
//! held exactly at `r*` instead (zero cone), which conditions the QP far
//! better than a band of width 2δ'. Equality rows go to Clarabel's zero cone, inequality
//! sides and the earlier (widened) rows to the nonnegative cone. A last QP,
//! `min Σ wᵢ q̇ᵢ²` subject to every level's widened rows, makes the answer
//! unique.
//!
//! Shortcuts that do not change the answer:
//! - a level that the current q̇ already satisfies needs no QP (its optimal
//!   violation is zero, and its widened rows do not depend on `r*`);
//! - once the rows pinned by earlier levels (equalities and violated
//!   inequalities, whose optimal values are unique) span every direction,
//!   q̇ is fixed: later levels are only evaluated, never solved.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT, SupportedConeT::*,
};

use super::levels::{LevelFlow, LevelInput, PINNED_TOL, SATISFIED_TOL, out_of_time, solve_in_order};
use super::rows::{RowView, Rows, violation};
use super::solution::{LevelStatus, Method, Solution, SolveOptions};

/// Clarabel's tolerances (duality gap, feasibility), tried in turn until one
/// solves: the tight first tier gives residuals and q̇ to about the widening
/// δ; the looser ones rescue the rare QP that the first cannot finish, and
/// report [`LevelStatus::AlmostSolved`].
const TOLERANCE_TIERS: [(f64, f64); 3] = [(GAP_TOL, FEAS_TOL), (1e-10, 1e-9), (1e-8, 1e-8)];
/// Clarabel's duality-gap tolerance. The objectives are squared residuals,
/// so a residual is accurate to about its square root: 1e-14 gives residuals
/// and q̇ to about 1e-7, the size of the widening δ.
const GAP_TOL: f64 = 1e-14;
/// Clarabel's feasibility tolerance, well below the widening δ.
const FEAS_TOL: f64 = 1e-10;

/// Solves the stack `levels` over `n` variables. Rows must have been
/// validated; the answer is always finite.
pub(crate) fn solve_levels(
    n: usize,
    weights: &[f64],
    levels: &[LevelInput<'_>],
    opts: &SolveOptions,
) -> Solution {
    let start = Instant::now();
    let mut qdot = vec![0.0; n];
    let mut fixed = Fixed {
        equalities: Rows::new(n),
        bands: Rows::new(n),
    };
    let mut pinned = RankTracker::new(n);
    let mut any_qp = false;
    let (mut reports, mut complete) =
        solve_in_order(levels, Method::Clarabel, opts.deadline, |_, level, report| {
            let mut flow = LevelFlow::Continue;
            // Rows without effect (all-zero, or open on both sides) have a
            // constant violation: no QP can change it.
            let satisfied = level.rows.iter().filter(has_effect).all(|r| {
                let v = r.violation(&qdot);
                v <= SATISFIED_TOL * (1.0 + r.lo.abs().min(r.hi.abs()))
            });
            if pinned.is_full() || satisfied {
                report.status = LevelStatus::Solved;
            } else {
                let outcome = solve_level_qp(n, level.rows, &fixed, opts);
                report.iterations = outcome.iterations;
                report.status = outcome.status;
                match outcome.qdot {
                    Some(x) if outcome.status.is_solved() => {
                        qdot = x;
                        any_qp = true;
                    }
                    _ => flow = LevelFlow::Stop,
                }
            }
            if report.status.is_solved() {
                fix_level(level.rows, &qdot, opts.delta, &mut fixed, &mut pinned);
            }
            flow
        })
        .expect("the cascade never aborts");
    if any_qp && !pinned.is_full() {
        match (!out_of_time(opts.deadline))
            .then(|| solve_min_norm_qp(n, weights, &fixed, opts))
            .flatten()
        {
            Some(x) => qdot = x,
            None => complete = false,
        }
    }
    if qdot.iter().any(|v| !v.is_finite()) {
        qdot.iter_mut().for_each(|v| *v = 0.0);
        complete = false;
    }
    for (report, level) in reports.iter_mut().zip(levels) {
        report.slack_norm = level.rows.violation_norm(&qdot);
    }
    Solution {
        qdot,
        levels: reports,
        time_us: start.elapsed().as_secs_f64() * 1e6,
        complete,
    }
}

/// The rows of the levels solved so far, as hard rows for the next ones.
struct Fixed {
    /// Pinned rows with linearly independent coefficients, held exactly at
    /// their optimal value `a·q̇ = r*` (Clarabel's zero cone: far better
    /// conditioned than a band of width 2δ).
    equalities: Rows,
    /// Every other row, widened by δ around its optimal range.
    bands: Rows,
}

/// Adds the level's rows at their values at `qdot` to the hard rows of every
/// later level, and records the rows it pins.
///
/// A pinned row (an equality, or an inequality still violated: its optimal
/// value is unique) whose coefficients are independent of the rows pinned
/// before is held exactly; `qdot` satisfies all of these at once, so they
/// stay consistent. Every other row gets the band
/// `[min(lo, r*) − δ(1 + |·|), max(hi, r*) + δ(1 + |·|)]`, each side widened
/// relative to its own value: a satisfied row keeps its bounds (its value at
/// the optimum is not unique), a violated dependent one is held near r*.
fn fix_level(rows: &Rows, qdot: &[f64], delta: f64, fixed: &mut Fixed, pinned: &mut RankTracker) {
    // Damping rows are the level's alone: not kept below.
    for row in rows.iter().take(rows.kept()).filter(has_effect) {
        let r = row.dot(qdot);
        let is_pinned = row.is_equality() || violation(r, row.lo, row.hi) > PINNED_TOL * (1.0 + r.abs());
        if is_pinned && pinned.add(row.a) {
            fixed.equalities.push_with(r, r, |a| a.copy_from_slice(row.a));
            continue;
        }
        let (lo, hi) = (row.lo.min(r), row.hi.max(r));
        fixed.bands.push_with(
            lo - delta * (1.0 + lo.abs()),
            hi + delta * (1.0 + hi.abs()),
            |a| a.copy_from_slice(row.a),
        );
    }
}

/// A row that can change with q̇: not all-zero, and not open on both sides.
/// The violation of any other row is a constant, so it enters no QP.
fn has_effect(row: &RowView<'_>) -> bool {
    (row.lo > f64::NEG_INFINITY || row.hi < f64::INFINITY) && row.a.iter().any(|v| *v != 0.0)
}

struct QpOutcome {
    qdot: Option<Vec<f64>>,
    status: LevelStatus,
    iterations: u32,
}

/// Builds and solves the QP of one level.
fn solve_level_qp(n: usize, rows: &Rows, fixed: &Fixed, opts: &SolveOptions) -> QpOutcome {
    // Slack index per level row (rows with both sides open get none).
    let mut slack_of = vec![usize::MAX; rows.len()];
    let mut n_slack = 0;
    for (i, r) in rows.iter().enumerate() {
        if has_effect(&r) {
            slack_of[i] = n + n_slack;
            n_slack += 1;
        }
    }
    let nvar = n + n_slack;
    let mut a = Triplets::default();
    let mut b = Vec::new();
    // Zero cone: equality rows, a·q̇ − w = b.
    for (i, r) in rows.iter().enumerate() {
        if r.is_equality() && slack_of[i] != usize::MAX {
            a.push_row(b.len(), r.a, 1.0);
            a.push(b.len(), slack_of[i], -1.0);
            b.push(r.lo);
        }
    }
    push_equalities(&mut a, &mut b, &fixed.equalities);
    let n_eq = b.len();
    // Nonnegative cone: inequality sides, then the earlier levels' rows.
    for (i, r) in rows.iter().enumerate() {
        if r.is_equality() || slack_of[i] == usize::MAX {
            continue;
        }
        if r.hi < f64::INFINITY {
            a.push_row(b.len(), r.a, 1.0);
            a.push(b.len(), slack_of[i], -1.0);
            b.push(r.hi);
        }
        if r.lo > f64::NEG_INFINITY {
            a.push_row(b.len(), r.a, -1.0);
            a.push(b.len(), slack_of[i], 1.0);
            b.push(-r.lo);
        }
    }
    push_bands(&mut a, &mut b, &fixed.bands);
    let cones = [ZeroConeT(n_eq), NonnegativeConeT(b.len() - n_eq)];
    let p = diagonal_csc(nvar, |j| if j >= n { 1.0 } else { 0.0 });
    let outcome = run_clarabel(&p, &vec![0.0; nvar], a.into_csc(b.len(), nvar), &b, &cones, opts);
    QpOutcome {
        qdot: outcome.x.map(|mut x| {
            x.truncate(n);
            x
        }),
        status: outcome.status,
        iterations: outcome.iterations,
    }
}

/// `min Σ wᵢ q̇ᵢ²` over the widened rows of every solved level.
fn solve_min_norm_qp(n: usize, weights: &[f64], fixed: &Fixed, opts: &SolveOptions) -> Option<Vec<f64>> {
    let mut a = Triplets::default();
    let mut b = Vec::new();
    push_equalities(&mut a, &mut b, &fixed.equalities);
    let n_eq = b.len();
    push_bands(&mut a, &mut b, &fixed.bands);
    let cones = [ZeroConeT(n_eq), NonnegativeConeT(b.len() - n_eq)];
    let p = diagonal_csc(n, |j| 2.0 * weights[j]);
    let outcome = run_clarabel(&p, &vec![0.0; n], a.into_csc(b.len(), n), &b, &cones, opts);
    outcome.x.filter(|_| outcome.status.is_solved())
}

fn push_equalities(a: &mut Triplets, b: &mut Vec<f64>, rows: &Rows) {
    for r in rows.iter() {
        a.push_row(b.len(), r.a, 1.0);
        b.push(r.lo);
    }
}

fn push_bands(a: &mut Triplets, b: &mut Vec<f64>, bands: &Rows) {
    for r in bands.iter() {
        if r.hi < f64::INFINITY {
            a.push_row(b.len(), r.a, 1.0);
            b.push(r.hi);
        }
        if r.lo > f64::NEG_INFINITY {
            a.push_row(b.len(), r.a, -1.0);
            b.push(-r.lo);
        }
    }
}

struct ClarabelOutcome {
    x: Option<Vec<f64>>,
    status: LevelStatus,
    iterations: u32,
}

fn run_clarabel(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
    opts: &SolveOptions,
) -> ClarabelOutcome {
    let failed = ClarabelOutcome {
        x: None,
        status: LevelStatus::Failed,
        iterations: 0,
    };
    let mut last = failed;
    for (k, &(gap, feas)) in TOLERANCE_TIERS.iter().enumerate() {
        let mut settings = DefaultSettings::<f64> {
            verbose: false,
            max_iter: opts.max_iterations,
            tol_gap_abs: gap,
            tol_gap_rel: gap,
            tol_feas: feas,
            ..Default::default()
        };
        if let Some(deadline) = opts.deadline {
            let left = deadline.saturating_duration_since(Instant::now()).as_secs_f64();
            if left <= 0.0 {
                let status = if k == 0 {
                    LevelStatus::NotReached
                } else {
                    last.status
                };
                return ClarabelOutcome { status, ..last };
            }
            settings.time_limit = left;
        }
        let Ok(mut solver) = DefaultSolver::new(p, q, &a, b, cones, settings) else {
            return last;
        };
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved if k == 0 => LevelStatus::Solved,
            SolverStatus::Solved | SolverStatus::AlmostSolved => LevelStatus::AlmostSolved,
            SolverStatus::MaxTime => LevelStatus::NotReached,
            _ => LevelStatus::Failed,
        };
        let finite = sol.x.iter().all(|v| v.is_finite());
        let iterations = last.iterations + sol.iterations;
        last = ClarabelOutcome {
            x: (status.is_solved() && finite).then(|| sol.x.clone()),
            status: if finite { status } else { LevelStatus::Failed },
            iterations,
        };
        if last.x.is_some() || last.status == LevelStatus::NotReached {
            break;
        }
    }
    last
}

/// Sparse entries of a constraint matrix, collected row by row.
#[derive(Default)]
struct Triplets {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, i: usize, j: usize, v: f64) {
        self.i.push(i);
        self.j.push(j);
        self.v.push(v);
    }
    fn push_row(&mut self, i: usize, a: &[f64], scale: f64) {
        for (j, &v) in a.iter().enumerate() {
            if v != 0.0 {
                self.push(i, j, scale * v);
            }
        }
    }
    fn into_csc(self, m: usize, n: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(m, n, self.i, self.j, self.v)
    }
}

/// An upper-triangular CSC diagonal matrix (zeros left out).
fn diagonal_csc(n: usize, d: impl Fn(usize) -> f64) -> CscMatrix<f64> {
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..n {
        let v = d(j);
        if v != 0.0 {
            rowval.push(j);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// Tracks the rank of a growing set of row vectors (modified Gram–Schmidt
/// with one re-orthogonalisation pass).
pub(crate) struct RankTracker {
    n: usize,
    basis: Vec<Vec<f64>>,
}

impl RankTracker {
    pub(crate) fn new(n: usize) -> Self {
        RankTracker { n, basis: Vec::new() }
    }
    pub(crate) fn is_full(&self) -> bool {
        self.basis.len() >= self.n
    }
    /// Adds `a`; true if it was independent of the rows before.
    pub(crate) fn add(&mut self, a: &[f64]) -> bool {
        if self.is_full() {
            return false;
        }
        let norm = a.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return false;
        }
        let mut v: Vec<f64> = a.iter().map(|x| x / norm).collect();
        for _ in 0..2 {
            for e in &self.basis {
                let d: f64 = e.iter().zip(&v).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(e).for_each(|(x, y)| *x -= d * y);
            }
        }
        let rest = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if rest > 1e-9 {
            v.iter_mut().for_each(|x| *x /= rest);
            self.basis.push(v);
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_tracker_counts_independent_rows() {
        let mut t = RankTracker::new(3);
        t.add(&[1.0, 0.0, 0.0]);
        t.add(&[2.0, 0.0, 0.0]);
        t.add(&[1.0, 1.0, 0.0]);
        assert!(!t.is_full());
        t.add(&[0.0, 0.0, 0.0]);
        t.add(&[1.0, 1.0, 1e-3]);
        assert!(t.is_full());
    }

    /// A row violated at its level's optimum is pinned when the violation
    /// exceeds `PINNED_TOL (1 + |r*|)`: near `r* = 0` that is 1e-9, not a
    /// fraction of `|r*|`. Below it the row keeps a band widened by δ.
    #[test]
    fn rows_violated_beyond_the_pinning_tolerance_are_pinned_and_others_banded() {
        let mut rows = Rows::new(2);
        rows.push(&[1.0, 0.0], 0.0, f64::INFINITY).unwrap();
        rows.push(&[0.0, 1.0], 0.0, f64::INFINITY).unwrap();
        let mut fixed = Fixed {
            equalities: Rows::new(2),
            bands: Rows::new(2),
        };
        let mut pinned = RankTracker::new(2);
        let delta = 1e-7;
        // Violated by 5e-10 (kept in a band) and by 3e-9 (pinned).
        fix_level(&rows, &[-5e-10, -3e-9], delta, &mut fixed, &mut pinned);
        assert_eq!((fixed.equalities.len(), fixed.bands.len()), (1, 1));
        assert_eq!(fixed.equalities.row(0).a, &[0.0, 1.0]);
        assert_eq!(
            (fixed.equalities.lower()[0], fixed.equalities.upper()[0]),
            (-3e-9, -3e-9)
        );
        let r: f64 = -5e-10;
        assert_eq!(fixed.bands.row(0).a, &[1.0, 0.0]);
        assert_eq!(fixed.bands.lower()[0], r - delta * (1.0 + r.abs()));
        assert_eq!(fixed.bands.upper()[0], f64::INFINITY);
    }
}
