//! The dense hierarchical active-set solver (`docs/DESIGN.md#active-set`): the exact answer, δ = 0.
//!
//! Level k minimises the convex, continuously differentiable, piecewise
//! quadratic `f(q̇) = ½ Σᵢ dist(aᵢ·q̇, [loᵢ, hiᵢ])²` of its own rows over the
//! set that keeps every earlier level at its optimum. That set is described
//! exactly, without the widening δ of the interior-point cascade:
//! - rows *pinned* by earlier levels — equalities, and inequalities violated
//!   at their level's optimum — hold their optimal value `r*` (their optimal
//!   residual is unique). They are eliminated: `q̇ = q̇₀ + Z y` with `Z` an
//!   orthonormal basis of the directions they leave free. A level with no
//!   free direction left needs no solve;
//! - every other earlier row is a hard inequality
//!   `min(lo, r*) ≤ a·q̇ ≤ max(hi, r*)` (its bounds, or a band that includes
//!   a value violated by no more than the pinning tolerance).
//!
//! Each level is solved by a primal active-set method on the hard
//! inequalities (a working set of rows held at a bound, with Lagrange
//! multiplier tests for dropping one), combined with a Newton step on the
//! level's own piecewise quadratic: the rows currently violated form a
//! least-squares problem in the free directions, solved to minimal norm
//! by a rank-revealing QR, and an exact line search over the breakpoints of
//! the piecewise quadratic (rows entering or leaving violation) goes as far
//! along it as is optimal, up to the first hard row that blocks. The final
//! step, `min Σ wᵢ q̇ᵢ²`, is one more such level with rows `√wᵢ q̇ᵢ = 0`.
//!
//! The solver works in a [`Workspace`] whose buffers are reused from solve
//! to solve. It gives up — and the caller falls back to the Clarabel
//! cascade — when a level does not converge within its iteration limit or a
//! number turns non-finite.

//!
//! The files, one idea each: `level.rs` solves one level (the Newton
//! direction and the iteration), `step.rs` its line search and ratio test,
//! `working_set.rs` the working set, `working_qr.rs` its factorisation
//! updated as rows join and leave, `fix.rs` fixing a solved level for the
//! levels below, `hard.rs` the hard rows and their screening records,
//! `report.rs` the slack report; the workspace's parts and the loop over
//! the levels are here.

use std::ops::Range;
use std::time::Instant;

use super::dense::{LsScratch, dot};
use super::levels::{LevelFlow, LevelInput, out_of_time, solve_in_order};
use super::rows::Rows;
use super::solution::{LevelStatus, Method, Solution, SolveOptions};

mod fix;
mod hard;
mod level;
mod report;
mod step;
#[cfg(test)]
mod tests;
mod warm;
mod working_qr;
mod working_set;

use hard::{Active, FixedLevel, HardChunk, HardRow};
use working_qr::WorkingQr;

/// Largest `n` handled by the dense active-set solver; larger stacks go to
/// the Clarabel cascade.
pub(crate) const MAX_DENSE_N: usize = 128;
/// A pinned row adds a direction when the part of its unit vector outside
/// the directions already pinned is longer than this (the cascade's rank
/// tracker uses the same threshold).
const RANK_TOL: f64 = 1e-9;
/// Rank threshold of the least-squares problems, relative to the norm of
/// their rows before projection onto the free directions.
const LS_RANK_TOL: f64 = 1e-11;
/// The rounding a row of the span of the pinned and working rows leaves in
/// the computed free directions, per unit of the norm of its coefficients
/// on those rows (each scaled to unit length): a model row whose free part
/// is no larger is taken to have none (the Newton direction).
const PROJECTION_NOISE: f64 = 64.0 * f64::EPSILON;
/// A working-set row is kept after new pins only if its projection onto the
/// free directions keeps this much of its norm (after removing the other
/// working rows' directions).
const WORK_RANK_TOL: f64 = 1e-9;

/// The working set's rank rule ([`WORK_RANK_TOL`]): true if a row of norm
/// `a_norm`, whose projection has norm `full` and a part `outside` the
/// span of the working rows before it, is independent of them.
fn independent_of_working(outside: f64, full: f64, a_norm: f64) -> bool {
    full > 0.0 && outside > WORK_RANK_TOL * a_norm.max(full)
}
/// A step shorter than this (relative to `1 + ‖q̇‖`) counts as no step.
const STEP_TOL: f64 = 1e-14;
/// A row blocks a step only if it changes faster than this relative to
/// `‖a‖ ‖d‖`.
const BLOCK_TOL: f64 = 1e-12;
/// Along a line search, a slope (curvature) smaller than this fraction of
/// the initial (largest) one is rounding noise.
const SLOPE_TOL: f64 = 1e-12;
/// A multiplier counts as negative below `−MULT_TOL · ‖g‖` (normalised by
/// the row's norm).
const MULT_TOL: f64 = 1e-10;

/// How a level's solve ended.
enum LevelEnd {
    Solved { iterations: u32 },
    Deadline,
    NotConverged,
}

/// Reusable buffers of the active-set solver, in parts by what they hold.
/// Once grown to a stack's size, a solve allocates nothing in it.
#[derive(Default)]
pub struct Workspace {
    n: usize,
    x: Vec<f64>,
    /// q̇ at the start of the level being solved, to go back to.
    x_saved: Vec<f64>,
    pins: Pins,
    hard: HardSet,
    work: WorkingSet,
    level: LevelRows,
    step: Step,
    /// The final step's rows `√wᵢ q̇ᵢ = 0`.
    final_rows: Rows,
    /// The last solve's working sets, as guesses for the next.
    guesses: warm::Guesses,
}

/// The pinned directions and the free directions they leave.
#[derive(Default)]
struct Pins {
    /// Householder QR of the pinned directions (unit rows, as the columns
    /// of an `n × count` matrix, column-major), grown one reflector per
    /// pin; its trailing `n − count` columns of `Q` span the free
    /// directions.
    qr: Vec<f64>,
    tau: Vec<f64>,
    count: usize,
    /// Basis of the free directions, column-major `n × p`.
    z: Vec<f64>,
    p: usize,
    /// True while nothing is pinned (`Z = I`, projections are copies).
    identity: bool,
}

impl Pins {
    /// `1 / minⱼ |R[j, j]|` of the pinned directions' QR (1 with none
    /// pinned; their rows are unit vectors, so each column of `R` has norm
    /// 1): as [`WorkingQr::dependence`] for the pins.
    fn dependence(&self) -> f64 {
        // `qr` holds `count` columns of length n.
        let n = self.qr.len().checked_div(self.count).unwrap_or(0);
        worst_dependence((0..self.count).map(|j| 1.0 / self.qr[j * n + j].abs()))
    }
}

/// The largest of `ratios` and 1; infinite if one is NaN (an exactly
/// dependent row: no direction can be told from rounding).
fn worst_dependence(ratios: impl Iterator<Item = f64>) -> f64 {
    ratios.fold(1.0f64, |worst, ratio| {
        if ratio.is_nan() {
            f64::INFINITY
        } else {
            worst.max(ratio)
        }
    })
}

/// The earlier levels' rows kept as hard inequalities, and what screens
/// them.
#[derive(Default)]
struct HardSet {
    rows: Vec<HardRow>,
    /// For each row, the path length in its chunk's columns
    /// ([`HardSet::span_moved`]) up to which its value provably stays
    /// strictly inside its bounds: the path length when it was last
    /// evaluated plus the point's distance then to the nearer of its
    /// planes (`margin / ‖a‖`, 0 on or outside a bound). The row needs no
    /// evaluation over a step that ends before it.
    clear: Vec<f64>,
    chunks: Vec<HardChunk>,
    /// The column ranges of the chunks (a few distinct ones), the path
    /// length of q̇'s part in each (an upper bound), and the current step
    /// direction's norm in each.
    spans: Vec<Range<usize>>,
    span_moved: Vec<f64>,
    span_step: Vec<f64>,
    /// The chunks a step may reach, with the step length at which it may,
    /// sorted, for one ratio test.
    order: Vec<(f64, usize)>,
    fixed: Vec<FixedLevel>,
    unheld: Vec<usize>,
}

/// The working set: hard rows held at a bound, their projections onto the
/// free directions, and the QR factorisation of those.
#[derive(Default)]
struct WorkingSet {
    rows: Vec<Active>,
    /// The rows before new pins, while they are projected again.
    old: Vec<Active>,
    /// Working rows projected onto `Z`, row-major `h × p`.
    proj: Vec<f64>,
    /// The QR factorisation of the projections (as the columns of a
    /// `p × h` matrix), updated as rows join and leave, and the number of
    /// leading rows in it (`usize::MAX`: none, factor anew).
    qr: WorkingQr,
    factored: usize,
    /// Counts the factorisations made anew: a cached `Qᵀ u` of another
    /// count saw transformations that are gone.
    epoch: u64,
    /// The hard rows set aside ([`HardRow::set_aside`](hard::HardRow)).
    set_aside: Vec<usize>,
}

/// The rows of the level being solved (its soft rows) and what is cached
/// about them.
#[derive(Default)]
struct LevelRows {
    /// Index of each soft row in the level, its value `a·q̇`, `‖a‖²` and
    /// rate `a·d` along the current step.
    rows: Vec<usize>,
    alpha: Vec<f64>,
    norm2: Vec<f64>,
    beta: Vec<f64>,
    /// Cached projections of soft rows (`p` each) and each row's offset in
    /// it (`usize::MAX` until needed).
    proj: Vec<f64>,
    slot: Vec<usize>,
    /// Soft rows' projections with the working set's transformations
    /// applied (`Qᵀ u`, `p` each): each row's offset (`usize::MAX` until
    /// needed), how many transformations it has seen, and the
    /// factorisation they came from ([`WorkingSet::epoch`]).
    qt: Vec<f64>,
    qt_slot: Vec<usize>,
    qt_seen: Vec<usize>,
    qt_epoch: Vec<u64>,
    /// `a·q̇` of every row of the level at its start.
    row_alpha: Vec<f64>,
    /// Rows of the current least-squares model: index into `rows` and
    /// target bound.
    model: Vec<(usize, f64)>,
    /// The last level solved already held at its start (every row it
    /// considered within [`SATISFIED_TOL`](super::levels::SATISFIED_TOL)).
    held_at_start: bool,
    /// The level ended on a row dropped and blocking again with a step
    /// left of more than the pinning tolerance (`level.rs`): solved to
    /// reduced accuracy.
    reduced: bool,
}

/// Vectors and scratch of one iteration.
#[derive(Default)]
struct Step {
    /// The least-squares matrix (column-major), its right-hand side and
    /// solution.
    bmat: Vec<f64>,
    rhs: Vec<f64>,
    zsol: Vec<f64>,
    /// The step in the free directions and in q̇.
    dy: Vec<f64>,
    dx: Vec<f64>,
    /// The gradient's part not yet under `Qᵀ` (`check_multipliers`).
    g: Vec<f64>,
    tmp: Vec<f64>,
    /// A model row's coefficients on the pinned and working rows
    /// (`only_rounding_is_free`).
    coefficients: Vec<f64>,
    ls: LsScratch,
    /// Breakpoints of the line search: step length and change of
    /// curvature.
    events: Vec<(f64, f64)>,
}

impl Workspace {
    /// An empty workspace; it grows on first use.
    pub fn new() -> Self {
        Workspace::default()
    }

    fn reset(&mut self, n: usize, weights: &[f64]) {
        self.n = n;
        self.x.clear();
        self.x.resize(n, 0.0);
        self.pins.qr.clear();
        self.pins.tau.clear();
        self.pins.count = 0;
        self.pins.z.clear();
        self.pins.p = n;
        self.pins.identity = true;
        self.hard.rows.clear();
        self.hard.clear.clear();
        self.hard.chunks.clear();
        self.hard.fixed.clear();
        self.hard.unheld.clear();
        self.work.rows.clear();
        self.work.proj.clear();
        self.work.set_aside.clear();
        self.work.qr.clear(n);
        self.work.factored = 0;
        self.hard.spans.clear();
        self.hard.span_moved.clear();
        self.step.tmp.resize(n, 0.0);
        self.step.dx.resize(n, 0.0);
        self.step.dy.resize(n, 0.0);
        self.step.g.resize(n, 0.0);
        self.step.zsol.resize(n, 0.0);
        if self.final_rows.n() != n {
            self.final_rows = Rows::new(n);
        }
        self.final_rows.clear();
        for (i, w) in weights.iter().enumerate() {
            let s = w.sqrt();
            self.final_rows.push_with(0.0, 0.0, |a| a[i] = s);
        }
    }

    /// Goes back to the point saved at the start of the level.
    fn restore(&mut self) {
        let jump = |r: Range<usize>| -> f64 {
            self.x[r.clone()]
                .iter()
                .zip(&self.x_saved[r])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        };
        for k in 0..self.hard.spans.len() {
            self.hard.span_moved[k] += jump(self.hard.spans[k].clone());
        }
        self.x.clone_from(&self.x_saved);
    }

    /// `u ← a Z` (length `p`), for `a` zero outside `cols`.
    fn project(z: &[f64], n: usize, p: usize, identity: bool, a: &[f64], cols: Range<usize>, u: &mut [f64]) {
        if identity {
            u[..n].copy_from_slice(a);
        } else {
            let a = &a[cols.clone()];
            for j in 0..p {
                u[j] = dot(a, &z[j * n + cols.start..j * n + cols.end]);
            }
        }
    }

    /// `dx ← Z dy`.
    fn lift(&mut self) {
        let (n, p) = (self.n, self.pins.p);
        if self.pins.identity {
            self.step.dx[..n].copy_from_slice(&self.step.dy[..n]);
            return;
        }
        self.step.dx.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..p {
            let c = self.step.dy[j];
            if c != 0.0 {
                let col = &self.pins.z[j * n..(j + 1) * n];
                self.step.dx.iter_mut().zip(col).for_each(|(d, z)| *d += c * z);
            }
        }
    }

    /// Makes sure the projection of soft row `k` is cached (for this level)
    /// and returns its offset in `soft_proj`; `None` while `Z = I` (the row
    /// is its own projection).
    fn ensure_projection(&mut self, rows: &Rows, k: usize) -> Option<usize> {
        if self.pins.identity {
            return None;
        }
        let p = self.pins.p;
        if self.level.slot[k] == usize::MAX {
            let start = self.level.proj.len();
            self.level.proj.resize(start + p, 0.0);
            let u = &mut self.level.proj[start..start + p];
            let i = self.level.rows[k];
            Self::project(&self.pins.z, self.n, p, false, rows.row(i).a, rows.span(i), u);
            self.level.slot[k] = start;
        }
        Some(self.level.slot[k])
    }
}

/// Solves the stack with the active-set method, or returns `None` if a
/// level did not converge (the caller then falls back to the cascade).
pub(crate) fn solve_levels(
    n: usize,
    weights: &[f64],
    levels: &[LevelInput<'_>],
    opts: &SolveOptions,
    ws: &mut Workspace,
) -> Option<Solution> {
    let start = Instant::now();
    ws.reset(n, weights);
    ws.guesses.begin(levels);
    let mut any_solve = false;
    let (mut reports, mut complete) = solve_in_order(
        levels,
        Method::ActiveSet,
        opts.deadline,
        |index, level, report| {
            ws.x_saved.clone_from(&ws.x);
            let earlier = &levels[..index];
            let guess = opts.warm_start.then_some(index);
            let mut end = ws.solve_level(level.rows, earlier, false, guess, opts.deadline);
            report.warm_start = ws.guesses.outcome;
            let mut with_redundant = false;
            let mut before = 0;
            if let LevelEnd::Solved { iterations } = end
                && level.rows.redundant_count() > 0
                && !ws.level.held_at_start
                && ws.unmet(level.rows, iterations == 0)
            {
                // The level cannot be met: its redundant rows count too. The
                // solve goes on from where it stopped.
                with_redundant = true;
                before = iterations;
                end = ws.solve_level(level.rows, earlier, true, None, opts.deadline);
            }
            match end {
                LevelEnd::Solved { iterations } => {
                    report.status = if ws.level.reduced {
                        LevelStatus::AlmostSolved
                    } else {
                        LevelStatus::Solved
                    };
                    report.iterations = before + iterations;
                    any_solve |= before + iterations > 0;
                    ws.record_guess(index, before + iterations);
                    if ws.pins.p > 0 {
                        ws.fix_level(levels, index, before + iterations == 0, with_redundant);
                    }
                    LevelFlow::Continue
                }
                LevelEnd::Deadline => {
                    ws.restore();
                    LevelFlow::Stop
                }
                LevelEnd::NotConverged => LevelFlow::Abort,
            }
        },
    )?;
    if any_solve && ws.pins.p > 0 {
        if out_of_time(opts.deadline) {
            complete = false;
        } else {
            ws.x_saved.clone_from(&ws.x);
            let final_rows = std::mem::take(&mut ws.final_rows);
            let guess = opts.warm_start.then_some(levels.len());
            let end = ws.solve_level(&final_rows, levels, true, guess, opts.deadline);
            ws.final_rows = final_rows;
            match end {
                LevelEnd::Solved { iterations } => ws.record_guess(levels.len(), iterations),
                LevelEnd::Deadline => {
                    ws.restore();
                    complete = false;
                }
                LevelEnd::NotConverged => return None,
            }
        }
    }
    if ws.x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    ws.slack_norms(levels, &mut reports);
    Some(Solution {
        qdot: ws.x.clone(),
        levels: reports,
        time_us: start.elapsed().as_secs_f64() * 1e6,
        complete,
    })
}
