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

use std::ops::Range;
use std::time::Instant;

use super::dense::{LsScratch, Qr, dot, householder, min_norm_least_squares, norm, qr_in_place};
use super::levels::{LevelFlow, LevelInput, PINNED_TOL, SATISFIED_TOL, out_of_time, solve_in_order};
use super::rows::{Rows, violation};
use super::solution::{LevelReport, LevelStatus, Method, Solution, SolveOptions};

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
/// A working-set row is kept after new pins only if its projection onto the
/// free directions keeps this much of its norm (after removing the other
/// working rows' directions).
const WORK_RANK_TOL: f64 = 1e-9;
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

/// A row of the working set: hard row `row` held at its upper (or lower)
/// bound.
#[derive(Clone, Copy, Debug)]
struct Active {
    row: usize,
    upper: bool,
}

/// An earlier level's row kept as a hard inequality `lo ≤ a·q̇ ≤ hi`. Its
/// coefficients stay in the level's own storage: it is named by its level
/// and its index there.
#[derive(Clone, Copy, Debug)]
struct HardRow {
    level: u32,
    row: u32,
    lo: f64,
    hi: f64,
    /// `‖a‖²`.
    norm2: f64,
    /// A bound: the row's only nonzero coefficient is `a[col]` (`col` is
    /// `u32::MAX` for any other row), so its products are one multiply.
    col: u32,
    coef: f64,
    /// The row's value's distance to its nearer bound when last evaluated
    /// (`‖a‖` times the point's distance to the row's plane, 0 outside the
    /// bounds), and the path length in its chunk's columns
    /// ([`Workspace::span_moved`]) at that time.
    margin: f64,
    moved_at: f64,
    in_work: bool,
    /// The row was violated (within the pinning tolerance) at its level's
    /// optimum, so `lo`, `hi` were widened to include that value.
    widened: bool,
}

impl HardRow {
    /// True if the row's value provably stays strictly inside its bounds
    /// over a path of length `reach` (in its columns) from where it was
    /// last evaluated: `margin > reach ‖a‖`, compared squared.
    fn holds_over(&self, reach: f64) -> bool {
        self.margin > 0.0 && self.margin * self.margin > reach * reach * self.norm2
    }
    /// The coefficients.
    fn a<'a>(&self, levels: &[LevelInput<'a>]) -> &'a [f64] {
        levels[self.level as usize].rows.row(self.row as usize).a
    }
}

/// Hard rows are screened in consecutive chunks of this many: a chunk whose
/// nearest row is farther than a step reaches is passed over whole.
const CHUNK: usize = 32;

/// A chunk of consecutive hard rows, up to `end`, whose coefficients are
/// zero outside the columns of `spans[span]` (so only the path's part in
/// those columns moves them): a lower bound on the point's distance to
/// any of its rows' planes (0 while one of them is in the working set),
/// and the path length in those columns when it was taken. Less the path
/// since, it stays a bound whatever happens later.
#[derive(Clone, Copy, Debug)]
struct HardChunk {
    end: usize,
    span: usize,
    /// `1 / max ‖a‖` over its rows: `margin · inv_norm` bounds a row's
    /// distance from below.
    inv_norm: f64,
    distance: f64,
    moved_at: f64,
    /// A row of the chunk has widened bounds.
    widened: bool,
}

/// What fixing a level left: its hard rows' chunks, and the rows that are
/// neither hard nor free nor left out as redundant (pinned rows, zero
/// rows), by index into [`Workspace::unheld`].
#[derive(Clone, Debug)]
struct FixedLevel {
    level: usize,
    chunks: Range<usize>,
    unheld: Range<usize>,
    with_redundant: bool,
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

/// The earlier levels' rows kept as hard inequalities, and what screens
/// them.
#[derive(Default)]
struct HardSet {
    rows: Vec<HardRow>,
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
    /// Householder QR of the projections (as the columns of a `p × h`
    /// matrix) and the number of rows held factored in it (`usize::MAX`:
    /// none that can be kept).
    qr: Vec<f64>,
    tau: Vec<f64>,
    norms: Vec<f64>,
    factored: usize,
    /// Counts the full factorisations: reflectors of another count are not
    /// those a cached `Qᵀ u` has seen.
    epoch: u64,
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
    /// For a soft row with one nonzero coefficient (a bound, or a row of
    /// the final step), that coefficient's column and value (`u32::MAX`
    /// otherwise): its products are one multiply.
    single: Vec<(u32, f64)>,
    /// Cached projections of soft rows (`p` each) and each row's offset in
    /// it (`usize::MAX` until needed).
    proj: Vec<f64>,
    slot: Vec<usize>,
    /// Soft rows' projections with the working set's reflectors applied
    /// (`Qᵀ u`, `p` each): each row's offset (`usize::MAX` until needed),
    /// how many reflectors it has seen, and the factorisation they came
    /// from ([`WorkingSet::epoch`]).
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
    /// considered within [`SATISFIED_TOL`]).
    held_at_start: bool,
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
    g: Vec<f64>,
    tmp: Vec<f64>,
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
        self.hard.chunks.clear();
        self.hard.fixed.clear();
        self.hard.unheld.clear();
        self.work.rows.clear();
        self.work.proj.clear();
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

    /// `u ← a Z` (length `p`).
    fn project(z: &[f64], n: usize, p: usize, identity: bool, a: &[f64], u: &mut [f64]) {
        if identity {
            u[..n].copy_from_slice(a);
        } else {
            for j in 0..p {
                u[j] = dot(a, &z[j * n..(j + 1) * n]);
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
            match self.level.single[k] {
                (j, c) if j != u32::MAX => {
                    // `a Z` is `c` times row `j` of `Z`.
                    let (j, n) = (j as usize, self.n);
                    u.iter_mut()
                        .enumerate()
                        .for_each(|(col, u)| *u = c * self.pins.z[col * n + j]);
                }
                _ => Self::project(&self.pins.z, self.n, p, false, rows.row(self.level.rows[k]).a, u),
            }
            self.level.slot[k] = start;
        }
        Some(self.level.slot[k])
    }

    /// Solves one level (its rows are soft, everything earlier is fixed),
    /// without the rows marked redundant unless `with_redundant`.
    fn solve_level(
        &mut self,
        rows: &Rows,
        earlier: &[LevelInput<'_>],
        with_redundant: bool,
        deadline: Option<Instant>,
    ) -> LevelEnd {
        let n = self.n;
        self.level.rows.clear();
        self.level.alpha.clear();
        self.level.norm2.clear();
        self.level.single.clear();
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
            let span = rows.span(i);
            self.level.single.push(
                single_coefficient(&r.a[span.clone()])
                    .map_or((u32::MAX, 0.0), |(j, c)| ((span.start + j) as u32, c)),
            );
        }
        if self.level.rows.is_empty() {
            return LevelEnd::Solved { iterations: 0 };
        }
        let m = self.level.rows.len();
        let p = self.pins.p;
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
        let max_iterations = 100 + 5 * (n + m);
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
            // Newton direction in the free directions of the working set.
            let r = p - h;
            self.step.dy[..p].iter_mut().for_each(|v| *v = 0.0);
            if r > 0 {
                let s = self.level.model.len();
                self.step.bmat.resize(s * r, 0.0);
                self.step.rhs.resize(s, 0.0);
                let mut scale2 = 0.0;
                for i in 0..s {
                    let (k, target) = self.level.model[i];
                    let alpha = self.level.alpha[k];
                    let o = self.ensure_working_qt(rows, k, h);
                    for j in 0..r {
                        self.step.bmat[j * s + i] = self.level.qt[o + h + j];
                    }
                    self.step.rhs[i] = target - alpha;
                    scale2 += self.level.norm2[k];
                }
                min_norm_least_squares(
                    &mut self.step.bmat,
                    s,
                    r,
                    &self.step.rhs,
                    &mut self.step.zsol,
                    LS_RANK_TOL * scale2.sqrt(),
                    &mut self.step.ls,
                );
                self.step.dy[h..p].copy_from_slice(&self.step.zsol[..r]);
                working_qr(&self.work.qr, &self.work.tau, p).apply_q(&mut self.step.dy[..p], h);
            }
            self.lift();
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
                    Some(_) => continue,
                }
            }
            // Exact line search on the piecewise quadratic.
            let mut slope = 0.0;
            let mut curv = 0.0;
            self.step.events.clear();
            for k in 0..m {
                let r = rows.row(self.level.rows[k]);
                let mut beta = match self.level.single[k] {
                    (j, c) if j != u32::MAX => c * self.step.dx[j as usize],
                    _ => rows.dot(self.level.rows[k], &self.step.dx),
                };
                if beta.abs() <= BLOCK_TOL * self.level.norm2[k].sqrt() * dnorm {
                    // Rounding noise of a row whose direction is pinned.
                    beta = 0.0;
                }
                self.level.beta[k] = beta;
                let alpha = self.level.alpha[k];
                let b2 = beta * beta;
                if r.lo == r.hi {
                    slope += beta * (alpha - r.lo);
                    curv += b2;
                    continue;
                }
                if beta == 0.0 {
                    continue;
                }
                let mut event = |t: f64, dc: f64| self.step.events.push((t.max(0.0), dc));
                if alpha < r.lo {
                    slope += beta * (alpha - r.lo);
                    curv += b2;
                    if beta > 0.0 {
                        event((r.lo - alpha) / beta, -b2);
                        if r.hi < f64::INFINITY {
                            event((r.hi - alpha) / beta, b2);
                        }
                    }
                } else if alpha > r.hi {
                    slope += beta * (alpha - r.hi);
                    curv += b2;
                    if beta < 0.0 {
                        event((r.hi - alpha) / beta, -b2);
                        if r.lo > f64::NEG_INFINITY {
                            event((r.lo - alpha) / beta, b2);
                        }
                    }
                } else if beta > 0.0 && r.hi < f64::INFINITY {
                    event((r.hi - alpha) / beta, b2);
                } else if beta < 0.0 && r.lo > f64::NEG_INFINITY {
                    event((r.lo - alpha) / beta, b2);
                }
            }
            if slope >= 0.0 {
                // No descent left along the Newton direction (rounding).
                match self.check_multipliers(rows) {
                    None => {
                        return LevelEnd::Solved {
                            iterations: iteration as u32,
                        };
                    }
                    Some(_) => continue,
                }
            }
            // Slope and curvature below these are rounding noise.
            let flat_slope = -SLOPE_TOL * slope;
            let mut flat_curv = SLOPE_TOL * curv;
            let mut t_cur = 0.0;
            let mut step = None;
            let mut crossed = 0usize;
            // Walk the breakpoints in order; only the first few are usually
            // reached, so they are selected in growing chunks, not sorted.
            let cmp = |a: &(f64, f64), b: &(f64, f64)| a.0.total_cmp(&b.0);
            let (mut lo, mut chunk) = (0, 16);
            'walk: while lo < self.step.events.len() {
                let hi = self.step.events.len().min(lo + chunk);
                if hi < self.step.events.len() {
                    self.step.events[lo..].select_nth_unstable_by(hi - lo - 1, cmp);
                }
                self.step.events[lo..hi].sort_unstable_by(cmp);
                for &(te, dc) in &self.step.events[lo..hi] {
                    if curv > 0.0 {
                        let root = t_cur - slope / curv;
                        if root <= te {
                            step = Some(root);
                            break 'walk;
                        }
                    }
                    slope += curv * (te - t_cur);
                    t_cur = te;
                    curv += dc;
                    flat_curv = flat_curv.max(SLOPE_TOL * curv);
                    if curv <= flat_curv {
                        curv = 0.0;
                    }
                    crossed += 1;
                    if slope >= -flat_slope {
                        step = Some(t_cur);
                        break 'walk;
                    }
                }
                lo = hi;
                chunk *= 4;
            }
            let t_soft = step.unwrap_or(if curv > 0.0 {
                t_cur - slope / curv
            } else {
                f64::INFINITY
            });
            // Ratio test on the hard rows outside the working set, up to
            // t_soft. A row whose distance (a lower bound, kept from its
            // last evaluation minus the path length since) exceeds the step
            // length cannot block and is not evaluated.
            let mut t = t_soft;
            let mut rate_best = 0.0;
            let mut block: Option<Active> = None;
            self.hard.span_step.clear();
            for r in &self.hard.spans {
                self.hard.span_step.push(norm(&self.step.dx[r.clone()]));
            }
            // Chunks in the order a step along d could first reach them:
            // once one is beyond the step, so are the rest.
            let mut order = std::mem::take(&mut self.hard.order);
            order.clear();
            for (c, k) in self.hard.chunks.iter().enumerate() {
                let gap = k.distance - (self.hard.span_moved[k.span] - k.moved_at);
                let speed = self.hard.span_step[k.span];
                if speed > 0.0 && gap <= t * speed {
                    order.push((gap / speed, c));
                }
            }
            order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            for &(reached_at, c) in &order {
                if reached_at > t {
                    break;
                }
                let chunk = self.hard.chunks[c];
                let (cols, speed, moved) = (
                    self.hard.spans[chunk.span].clone(),
                    self.hard.span_step[chunk.span],
                    self.hard.span_moved[chunk.span],
                );
                let start = if c == 0 { 0 } else { self.hard.chunks[c - 1].end };
                let mut nearest = f64::INFINITY;
                for j in start..chunk.end {
                    let h = &mut self.hard.rows[j];
                    if h.in_work {
                        nearest = 0.0;
                        continue;
                    }
                    // The point's distance to the row's plane, less the path
                    // since, exceeds the step.
                    let since = moved - h.moved_at;
                    if h.holds_over(t * speed + since) {
                        nearest = nearest.min(h.margin * chunk.inv_norm - since);
                        continue;
                    }
                    let (alpha, beta) = if h.col != u32::MAX {
                        let j = h.col as usize;
                        (h.coef * self.x[j], h.coef * self.step.dx[j])
                    } else {
                        let a = &h.a(earlier)[cols.clone()];
                        (dot(a, &self.x[cols.clone()]), dot(a, &self.step.dx[cols.clone()]))
                    };
                    let (lo, hi, a_norm) = (h.lo, h.hi, h.norm2.sqrt());
                    h.margin = (alpha - lo).min(hi - alpha).max(0.0);
                    h.moved_at = moved;
                    nearest = nearest.min(h.margin * chunk.inv_norm);
                    let thr = BLOCK_TOL * a_norm * dnorm;
                    let (gap, upper) = if beta > thr && hi < f64::INFINITY {
                        (hi - alpha, true)
                    } else if beta < -thr && lo > f64::NEG_INFINITY {
                        (lo - alpha, false)
                    } else {
                        continue;
                    };
                    let tj = (gap / beta).max(0.0);
                    // Ties (degenerate vertices) go to the row crossed fastest.
                    let rate = beta.abs() / a_norm;
                    if tj < t || (block.is_some() && tj == t && rate > rate_best) {
                        t = tj;
                        rate_best = rate;
                        block = Some(Active { row: j, upper });
                    }
                }
                self.hard.chunks[c].distance = nearest;
                self.hard.chunks[c].moved_at = moved;
            }
            self.hard.order = order;
            let blocked = block.is_some();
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
                self.add_to_working_set(earlier, b);
            } else if crossed == 0 {
                // A full Newton step on an unchanged piece: stationary.
                match self.check_multipliers(rows) {
                    None => {
                        return LevelEnd::Solved {
                            iterations: iteration as u32,
                        };
                    }
                    Some(_) => continue,
                }
            }
        }
        LevelEnd::NotConverged
    }

    /// Makes sure the cache of soft row `k`'s `Qᵀ u` has seen the working
    /// set's first `h` reflectors, applying only those it has not seen, and
    /// returns its offset in `soft_qt`. The working set must be factored.
    fn ensure_working_qt(&mut self, rows: &Rows, k: usize, h: usize) -> usize {
        let p = self.pins.p;
        if self.level.qt_slot[k] == usize::MAX {
            let start = self.level.qt.len();
            self.level.qt.resize(start + p, 0.0);
            self.level.qt_slot[k] = start;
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

    /// Factors the working rows' projections; a row appended since the last
    /// call costs one reflector, anything else a full factorisation.
    fn factor_working_set(&mut self) {
        let (p, h) = (self.pins.p, self.work.rows.len());
        self.work.tau.resize(h.max(1), 0.0);
        if self.work.factored != usize::MAX && self.work.factored + 1 == h {
            let j = h - 1;
            self.work.qr.truncate(j * p);
            self.work.qr.extend_from_slice(&self.work.proj[j * p..h * p]);
            let (done, col) = self.work.qr.split_at_mut(j * p);
            let qc = working_qr(done, &self.work.tau[..j], p);
            qc.apply_qt(col, j);
            self.work.tau[j] = householder(&mut col[j..]);
        } else if self.work.factored != h {
            self.work.epoch += 1;
            self.work.qr.clear();
            self.work.qr.extend_from_slice(&self.work.proj[..h * p]);
            self.work.norms.resize(h.max(1), 0.0);
            qr_in_place(
                &mut self.work.qr,
                p,
                h,
                &mut self.work.tau,
                None,
                &mut self.work.norms,
                0.0,
            );
        }
        self.work.factored = h;
    }

    fn add_to_working_set(&mut self, earlier: &[LevelInput<'_>], b: Active) {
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
            &mut self.work.proj[start..start + p],
        );
        self.hard.rows[b.row].in_work = true;
        self.work.rows.push(b);
    }

    fn remove_from_working_set(&mut self, i: usize) {
        let p = self.pins.p;
        let b = self.work.rows.remove(i);
        self.hard.rows[b.row].in_work = false;
        self.work.factored = usize::MAX;
        self.work.proj.drain(i * p..(i + 1) * p);
    }

    /// At a stationary point of the working subspace: drops the working row
    /// with the most negative multiplier and returns its index, or returns
    /// `None` if every multiplier is nonnegative (the level is optimal).
    /// The working set must have been factored at this working set.
    fn check_multipliers(&mut self, rows: &Rows) -> Option<usize> {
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

    /// True if a row of the level not marked redundant is violated at q̇
    /// by more than the pinning tolerance (so the rows marked redundant
    /// must be taken in). `unmoved` as in [`Workspace::fix_level`].
    fn unmet(&self, rows: &Rows, unmoved: bool) -> bool {
        rows.iter().enumerate().any(|(i, row)| {
            if rows.is_redundant(i) {
                return false;
            }
            let r = if unmoved {
                self.level.row_alpha[i]
            } else {
                rows.dot(i, &self.x)
            };
            violation(r, row.lo, row.hi) > PINNED_TOL * (1.0 + r.abs())
        })
    }

    /// Fixes a solved level: pins its equalities and violated rows, keeps the
    /// others as hard rows, and updates the free directions. `unmoved`: the
    /// level left q̇ where it started, so the row values from its start hold.
    /// Without `with_redundant`, the rows marked redundant are left out: the
    /// others all hold, so they do too.
    /// `levels[level]` is the level; the earlier ones are already fixed.
    fn fix_level(&mut self, levels: &[LevelInput<'_>], level: usize, unmoved: bool, with_redundant: bool) {
        let n = self.n;
        let rows = levels[level].rows;
        let pinned_before = self.pins.count;
        let (lower, upper) = (rows.lower(), rows.upper());
        let (first_chunk, first_unheld) = (self.hard.chunks.len(), self.hard.unheld.len());
        // Rows become hard in chunks; `cols` gathers the columns the rows
        // of the chunk being filled span.
        let mut chunk_start = self.hard.rows.len();
        let mut cols = n..0;
        for i in 0..rows.len() {
            let (lo, hi) = (lower[i], upper[i]);
            if (lo == f64::NEG_INFINITY && hi == f64::INFINITY) || (!with_redundant && rows.is_redundant(i)) {
                continue;
            }
            let a_norm2 = rows.norm_squared(i);
            if a_norm2 == 0.0 {
                self.hard.unheld.push(i);
                continue;
            }
            let r = if unmoved {
                self.level.row_alpha[i]
            } else {
                rows.dot(i, &self.x)
            };
            if lo == hi || violation(r, lo, hi) > PINNED_TOL * (1.0 + r.abs()) {
                self.hard.unheld.push(i);
                self.add_pin(rows.row(i).a, a_norm2.sqrt());
            } else {
                let widened = r < lo || r > hi;
                let (lo, hi) = (lo.min(r), hi.max(r));
                let span = rows.span(i);
                let (col, coef) = single_coefficient(&rows.row(i).a[span.clone()])
                    .map_or((u32::MAX, 0.0), |(j, c)| ((span.start + j) as u32, c));
                self.hard.rows.push(HardRow {
                    level: level as u32,
                    row: i as u32,
                    lo,
                    hi,
                    norm2: a_norm2,
                    col,
                    coef,
                    margin: (r - lo).min(hi - r).max(0.0),
                    moved_at: 0.0,
                    in_work: false,
                    widened,
                });
                cols = cols.start.min(span.start)..cols.end.max(span.end);
                if self.hard.rows.len() - chunk_start == CHUNK {
                    self.close_chunk(chunk_start, cols);
                    chunk_start = self.hard.rows.len();
                    cols = n..0;
                }
            }
        }
        if self.hard.rows.len() > chunk_start {
            self.close_chunk(chunk_start, cols);
        }
        self.hard.fixed.push(FixedLevel {
            level,
            chunks: first_chunk..self.hard.chunks.len(),
            unheld: first_unheld..self.hard.unheld.len(),
            with_redundant,
        });
        if self.pins.count == pinned_before {
            return;
        }
        // New free directions: the complement of the pinned ones.
        let k = self.pins.count;
        self.pins.p = n - k;
        self.pins.identity = false;
        let qp = Qr {
            a: &self.pins.qr,
            m: n,
            tau: &self.pins.tau,
        };
        self.pins.z.clear();
        self.pins.z.resize(n * self.pins.p, 0.0);
        for j in 0..self.pins.p {
            let col = &mut self.pins.z[j * n..(j + 1) * n];
            col[k + j] = 1.0;
            qp.apply_q(col, k);
        }
        // Re-project the working set and factor it again, one row at a
        // time. A row is kept unless it depends on the rows kept before it,
        // tested by subtracting their projections one by one, twice: those
        // are not orthogonal, so the test is not exact (docs/README.md#known-limits
        // says why it stays so).
        std::mem::swap(&mut self.work.rows, &mut self.work.old);
        self.work.rows.clear();
        self.work.proj.clear();
        self.work.qr.clear();
        self.work.epoch += 1;
        let p = self.pins.p;
        self.work.tau.resize(self.work.old.len().min(p).max(1), 0.0);
        for i in 0..self.work.old.len() {
            let b = self.work.old[i];
            self.hard.rows[b.row].in_work = false;
            if p == 0 {
                continue;
            }
            let start = self.work.proj.len();
            self.work.proj.resize(start + p, 0.0);
            let a = self.hard.rows[b.row].a(levels);
            Self::project(
                &self.pins.z,
                n,
                p,
                false,
                a,
                &mut self.work.proj[start..start + p],
            );
            let gs = &mut self.step.tmp[..p];
            gs.copy_from_slice(&self.work.proj[start..start + p]);
            let full = norm(gs);
            let kept = self.work.rows.len();
            for _ in 0..2 {
                for i in 0..kept {
                    let e = &self.work.proj[i * p..(i + 1) * p];
                    let en = dot(e, e);
                    if en > 0.0 {
                        let c = dot(e, gs) / en;
                        gs.iter_mut().zip(e).for_each(|(g, e)| *g -= c * e);
                    }
                }
            }
            let indep = kept < p && norm(gs) > WORK_RANK_TOL * self.hard.rows[b.row].norm2.sqrt().max(full);
            if indep && full > 0.0 {
                // One more reflector in the kept rows' factorisation.
                self.work.qr.extend_from_slice(&self.work.proj[start..start + p]);
                let (done, col) = self.work.qr.split_at_mut(kept * p);
                working_qr(done, &self.work.tau[..kept], p).apply_qt(col, kept);
                self.work.tau[kept] = householder(&mut col[kept..]);
                self.hard.rows[b.row].in_work = true;
                self.work.rows.push(b);
            } else {
                self.work.proj.truncate(start);
            }
        }
        self.work.factored = self.work.rows.len();
    }

    /// Makes the hard rows from `start` on a chunk; outside `cols` their
    /// coefficients are zero.
    fn close_chunk(&mut self, start: usize, cols: Range<usize>) {
        let span = match self.hard.spans.iter().position(|r| *r == cols) {
            Some(k) => k,
            None => {
                self.hard.spans.push(cols);
                self.hard.span_moved.push(0.0);
                self.hard.spans.len() - 1
            }
        };
        let moved = self.hard.span_moved[span];
        let end = self.hard.rows.len();
        let rows = &mut self.hard.rows[start..];
        rows.iter_mut().for_each(|h| h.moved_at = moved);
        let inv_norm = 1.0 / rows.iter().map(|h| h.norm2).fold(0.0, f64::max).sqrt();
        self.hard.chunks.push(HardChunk {
            end,
            span,
            inv_norm,
            distance: rows.iter().map(|h| h.margin).fold(f64::INFINITY, f64::min) * inv_norm,
            moved_at: moved,
            widened: rows.iter().any(|h| h.widened),
        });
    }

    /// Adds the direction of `a` to the pinned ones if it is independent of
    /// them: one more Householder reflector in their QR.
    fn add_pin(&mut self, a: &[f64], a_norm: f64) {
        let (n, k) = (self.n, self.pins.count);
        if k >= n {
            return;
        }
        self.pins.qr.truncate(k * n);
        self.pins.qr.extend(a.iter().map(|v| v / a_norm));
        let (done, col) = self.pins.qr.split_at_mut(k * n);
        Qr {
            a: done,
            m: n,
            tau: &self.pins.tau,
        }
        .apply_qt(col, k);
        // The part of the unit vector outside the pinned directions.
        if norm(&col[k..]) > RANK_TOL {
            self.pins.tau.push(householder(&mut col[k..]));
            self.pins.count += 1;
        } else {
            self.pins.qr.truncate(k * n);
        }
    }
}

impl Workspace {
    /// Each level's [`LevelReport::slack_norm`] at the answer: the norm of
    /// its rows' violations. A hard row whose distance to its bounds, less
    /// the path q̇ has moved since it was last evaluated, is still positive
    /// holds without a product. Rows marked redundant hold by their
    /// contract (see [`Rows`]) when the top level and the level's other
    /// rows all hold; otherwise they are evaluated too.
    fn slack_norms(&self, levels: &[LevelInput<'_>], reports: &mut [LevelReport]) {
        let x = &self.x;
        let violation2 = |rows: &Rows, i: usize| {
            let v = violation(rows.dot(i, x), rows.lower()[i], rows.upper()[i]);
            v * v
        };
        let mut fixed = self.hard.fixed.iter().peekable();
        let mut top_met = true;
        for (l, (level, report)) in levels.iter().zip(reports.iter_mut()).enumerate() {
            let rows = level.rows;
            let Some(f) = fixed.next_if(|f| f.level == l) else {
                // Not fixed (no free direction was left, or the solve
                // stopped): every row is evaluated.
                report.slack_norm = rows.violation_norm(x);
                if l == 0 {
                    top_met = report.slack_norm == 0.0;
                }
                continue;
            };
            let mut sum = 0.0;
            let mut start = self.hard.chunks[..f.chunks.start].last().map_or(0, |c| c.end);
            for chunk in &self.hard.chunks[f.chunks.clone()] {
                let range = start..chunk.end;
                start = chunk.end;
                // Rows that provably hold strictly: their distance exceeds
                // the path since (in their columns).
                let moved = self.hard.span_moved[chunk.span];
                if !chunk.widened && chunk.distance > moved - chunk.moved_at {
                    continue;
                }
                for h in &self.hard.rows[range] {
                    if !(h.widened || h.in_work) && h.holds_over(moved - h.moved_at) {
                        continue;
                    }
                    sum += violation2(rows, h.row as usize);
                }
            }
            for &i in &self.hard.unheld[f.unheld.clone()] {
                sum += violation2(rows, i);
            }
            if !f.with_redundant && rows.redundant_count() > 0 && (l == 0 || sum > 0.0 || !top_met) {
                for i in (0..rows.len()).filter(|&i| rows.is_redundant(i)) {
                    sum += violation2(rows, i);
                }
            }
            if l == 0 {
                top_met = sum == 0.0;
            }
            report.slack_norm = sum.sqrt();
        }
    }
}

/// The index and value of the only nonzero entry of `a`, if it has exactly
/// one (a bound on one variable). Stops at the second nonzero.
fn single_coefficient(a: &[f64]) -> Option<(usize, f64)> {
    let mut found = None;
    for (j, &v) in a.iter().enumerate() {
        if v != 0.0 {
            if found.is_some() {
                return None;
            }
            found = Some((j, v));
        }
    }
    found
}

/// The QR factorisation of the working rows' projections (as the columns of
/// a `p × h` matrix; callers pass `h` to each use).
fn working_qr<'a>(cwt: &'a [f64], tau: &'a [f64], p: usize) -> Qr<'a> {
    Qr { a: cwt, m: p, tau }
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
    let mut any_solve = false;
    let (mut reports, mut complete) = solve_in_order(
        levels,
        Method::ActiveSet,
        opts.deadline,
        |index, level, report| {
            ws.x_saved.clone_from(&ws.x);
            let earlier = &levels[..index];
            let mut end = ws.solve_level(level.rows, earlier, false, opts.deadline);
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
                end = ws.solve_level(level.rows, earlier, true, opts.deadline);
            }
            match end {
                LevelEnd::Solved { iterations } => {
                    report.status = LevelStatus::Solved;
                    report.iterations = before + iterations;
                    any_solve |= before + iterations > 0;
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
            let end = ws.solve_level(&final_rows, levels, true, opts.deadline);
            ws.final_rows = final_rows;
            match end {
                LevelEnd::Solved { .. } => {}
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

#[cfg(test)]
mod tests {
    use crate::stack::{Method, Problem, ProblemLevel, Row, Solution, SolveOptions};

    fn problem(n: usize, levels: Vec<Vec<Row>>) -> Problem {
        Problem {
            n,
            weights: None,
            levels: levels
                .into_iter()
                .enumerate()
                .map(|(i, rows)| ProblemLevel {
                    name: format!("l{i}"),
                    rows,
                })
                .collect(),
        }
    }

    fn solve(p: &Problem) -> Solution {
        let s = p.solve(&SolveOptions::default()).unwrap();
        assert!(s.complete, "{:?}", s.levels);
        assert!(
            s.levels.iter().all(|l| l.method == Method::ActiveSet),
            "{:?}",
            s.levels
        );
        s
    }

    fn assert_close(x: &[f64], want: &[f64]) {
        for (a, b) in x.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{x:?} vs {want:?}");
        }
    }

    #[test]
    fn a_box_above_a_task_wins_exactly() {
        let p = problem(
            2,
            vec![
                vec![Row::new(vec![1.0, 0.0], -1.0, 1.0)],
                vec![Row::new(vec![1.0, 1.0], 3.0, 3.0)],
            ],
        );
        let s = solve(&p);
        assert_close(&s.qdot, &[1.0, 2.0]);
        assert_eq!(s.levels[0].iterations, 0, "q̇ = 0 satisfies the box");
    }

    #[test]
    fn infeasible_equalities_in_one_level_meet_halfway_and_are_pinned() {
        // x0 = 1 and x0 = 2 in one level → 1.5; below, x0 = 0 cannot move it,
        // x1 = 1 is reached; the duplicate and the zero row change nothing.
        let p = problem(
            2,
            vec![
                vec![
                    Row::new(vec![1.0, 0.0], 1.0, 1.0),
                    Row::new(vec![1.0, 0.0], 2.0, 2.0),
                    Row::new(vec![1.0, 0.0], 2.0, 2.0),
                    Row::new(vec![0.0, 0.0], -1.0, 1.0),
                ],
                vec![
                    Row::new(vec![1.0, 0.0], 0.0, 0.0),
                    Row::new(vec![0.0, 1.0], 1.0, 1.0),
                ],
            ],
        );
        let s = solve(&p);
        // Duplicates weigh twice: (1 + 2·2) / 3.
        assert_close(&s.qdot, &[5.0 / 3.0, 1.0]);
        assert!((s.levels[1].slack_norm - 5.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_violated_inequality_is_pinned_at_its_optimal_residual() {
        // Level 0: x0 ≥ 2 and x0 ≤ 1 conflict → x0 = 1.5 (both violated by
        // 0.5). Level 1 wants x0 = 0: it may not move x0.
        let p = problem(
            2,
            vec![
                vec![
                    Row::new(vec![1.0, 0.0], 2.0, f64::INFINITY),
                    Row::new(vec![1.0, 0.0], f64::NEG_INFINITY, 1.0),
                ],
                vec![Row::new(vec![1.0, 1.0], 0.0, 0.0)],
            ],
        );
        let s = solve(&p);
        assert_close(&s.qdot, &[1.5, -1.5]);
        assert!((s.levels[0].slack_norm - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_satisfied_inequality_binds_later_levels() {
        // x0 + x1 ≤ 1 above x0 = 2, x1 = 2 (one level): the least-squares
        // point on the half-plane is (0.5, 0.5) + ... = projection of (2, 2).
        let p = problem(
            2,
            vec![
                vec![Row::new(vec![1.0, 1.0], f64::NEG_INFINITY, 1.0)],
                vec![
                    Row::new(vec![1.0, 0.0], 2.0, 2.0),
                    Row::new(vec![0.0, 1.0], 2.0, 2.0),
                ],
            ],
        );
        let s = solve(&p);
        assert_close(&s.qdot, &[0.5, 0.5]);
    }

    #[test]
    fn the_final_step_takes_the_weighted_minimal_norm_point() {
        // x0 + x1 = 2 with weights (1, 3): minimise x0² + 3 x1² → (1.5, 0.5).
        let mut p = problem(2, vec![vec![Row::new(vec![1.0, 1.0], 2.0, 2.0)]]);
        p.weights = Some(vec![1.0, 3.0]);
        let s = solve(&p);
        assert_close(&s.qdot, &[1.5, 0.5]);
    }

    #[test]
    fn once_every_direction_is_pinned_later_levels_are_only_evaluated() {
        let p = problem(
            2,
            vec![
                vec![
                    Row::new(vec![1.0, 0.0], 1.0, 1.0),
                    Row::new(vec![0.0, 1.0], -1.0, -1.0),
                ],
                vec![Row::new(vec![1.0, 1.0], 5.0, 5.0)],
            ],
        );
        let s = solve(&p);
        assert_close(&s.qdot, &[1.0, -1.0]);
        assert_eq!(s.levels[1].iterations, 0);
        assert!((s.levels[1].slack_norm - 5.0).abs() < 1e-12);
    }

    #[test]
    fn a_passed_deadline_reaches_no_level() {
        let p = problem(1, vec![vec![Row::new(vec![1.0], 1.0, 1.0)]]);
        let opts = SolveOptions::default().with_deadline(std::time::Instant::now());
        let s = p.solve(&opts).unwrap();
        assert!(!s.complete);
        assert_eq!(s.levels[0].status, crate::stack::LevelStatus::NotReached);
        assert_eq!(s.qdot, vec![0.0]);
    }

    /// A deadline that passes at any check of a solve — before a level,
    /// inside it after some of its steps, or inside the final step — leaves
    /// the answer of the levels completed before it, bit for bit: a level
    /// cut short is undone, never returned half-converged. The slacks are
    /// still those at the returned q̇, and the workspace solves the next
    /// problem as a fresh one.
    #[test]
    fn a_deadline_inside_a_level_returns_the_levels_completed_before_it() {
        use super::super::levels::test_clock;
        use crate::stack::LevelStatus;
        let inf = f64::INFINITY;
        let row = |a: [f64; 6], lo: f64, hi: f64| Row::new(a.to_vec(), lo, hi);
        let unit = |i: usize| {
            let mut a = [0.0; 6];
            a[i] = 1.0;
            a
        };
        // l0 holds at q̇ = 0 (no step). l1 walks into the box one face at a
        // time, a step per face. l2 asks the impossible of what is left.
        // l3 and l4 put q̇₄ + q̇₅ ≥ 2 on its bound at (1, 1), then move q̇₅ to
        // 1.8; the final step then shortens q̇₄ until that row blocks it at
        // 0.2, a step and a stop.
        let p = problem(
            6,
            vec![
                (0..4).map(|i| row(unit(i), -1.0, 1.0)).collect(),
                vec![row([1.0, 2.0, 3.0, 4.0, 0.0, 0.0], 9.0, 9.0)],
                vec![
                    row([1.0, -1.0, 0.0, 0.0, 0.0, 0.0], 1.0, 1.0),
                    row([0.0, 0.0, 1.0, 1.0, 0.0, 0.0], -inf, 0.5),
                ],
                vec![row([0.0, 0.0, 0.0, 0.0, 1.0, 1.0], 2.0, inf)],
                vec![row(unit(5), 1.8, 1.8)],
            ],
        );
        let rows: Vec<_> = p.levels.iter().map(|l| p.level_rows(l)).collect();
        let names: Vec<std::sync::Arc<str>> = p.levels.iter().map(|l| l.name.as_str().into()).collect();
        let inputs: Vec<_> = names
            .iter()
            .zip(&rows)
            .map(|(name, rows)| super::LevelInput { name, rows })
            .collect();
        let w = [1.0; 6];
        let mut ws = super::Workspace::new();
        let far = std::time::Instant::now() + std::time::Duration::from_secs(3600);
        let opts = SolveOptions::default().with_deadline(far);
        let solve = |ws: &mut super::Workspace, at: Option<usize>| {
            test_clock::expire_at(at);
            let s = super::solve_levels(6, &w, &inputs, &opts, ws).expect("converges");
            (s, test_clock::checks())
        };
        let (full, checks) = solve(&mut ws, None);
        assert!(full.complete, "{:?}", full.levels);
        assert!(
            full.levels[1].iterations >= 3 && full.levels[2].iterations >= 2,
            "the levels must take steps to be cut inside: {:?}",
            full.levels
        );
        // By the number of levels solved: the answer when the deadline
        // passed just before the next level (or the final step), at its
        // first check; every later check up to the next level must give it.
        let mut before: Vec<Option<Vec<f64>>> = vec![None; 6];
        let mut inside = vec![0; 6];
        for at in 0..checks {
            let (s, _) = solve(&mut ws, Some(at));
            assert!(!s.complete, "deadline at check {at}: {:?}", s.levels);
            let solved = s
                .levels
                .iter()
                .take_while(|l| l.status == LevelStatus::Solved)
                .count();
            assert!(
                s.levels[solved..]
                    .iter()
                    .all(|l| l.status == LevelStatus::NotReached),
                "deadline at check {at}: {:?}",
                s.levels
            );
            for (l, r) in s.levels.iter().zip(&rows) {
                assert!(
                    (l.slack_norm - r.violation_norm(&s.qdot)).abs() <= 1e-12,
                    "deadline at check {at}: {l:?} at {:?}",
                    s.qdot
                );
            }
            match &before[solved] {
                None => before[solved] = Some(s.qdot.clone()),
                Some(x) => {
                    inside[solved] += 1;
                    assert_eq!(
                        &s.qdot,
                        x,
                        "deadline at check {at}, inside {}: not the answer of the levels before it",
                        names.get(solved).map_or("the final step", |n| n)
                    );
                }
            }
        }
        // Checks after a step: two or more inside l1, l2 and the final
        // step.
        assert!(
            inside[1] >= 2 && inside[2] >= 2 && inside[5] >= 2,
            "checks inside each level: {inside:?}"
        );
        // The answers before each cut, as known: l0 does not move q̇; l1
        // ends on the faces q̇₂ = q̇₃ = 1 with q̇₀ + 2 q̇₁ = 2 at least norm;
        // l4 leaves q̇₄ = 1, the final step 0.2.
        let got = |k: usize| before[k].clone().unwrap();
        assert_eq!(got(0), vec![0.0; 6]);
        assert_eq!(got(1), vec![0.0; 6]);
        assert_close(&got(2), &[0.4, 0.8, 1.0, 1.0, 0.0, 0.0]);
        assert_close(&got(5)[4..], &[1.0, 1.8]);
        assert_close(&full.qdot[4..], &[0.2, 1.8]);
        // Cut short or not, the workspace solves the next problem cold.
        let (again, _) = solve(&mut ws, None);
        assert_eq!(again.qdot, full.qdot);
    }

    #[test]
    fn the_reference_path_reports_clarabel() {
        let p = problem(1, vec![vec![Row::new(vec![1.0], 1.0, 1.0)]]);
        let s = p
            .solve(&SolveOptions::default().with_method(Method::Clarabel))
            .unwrap();
        assert_eq!(s.levels[0].method, Method::Clarabel);
        assert!((s.qdot[0] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_reused_workspace_gives_the_same_cold_answer() {
        let p = problem(
            3,
            vec![
                vec![Row::new(vec![1.0, 0.0, 0.0], -0.5, 0.5)],
                vec![Row::new(vec![1.0, 1.0, 1.0], 2.0, f64::INFINITY)],
                vec![Row::new(vec![1.0, -1.0, 0.0], 0.0, 0.0)],
            ],
        );
        let rows: Vec<_> = p.levels.iter().map(|l| p.level_rows(l)).collect();
        let names: Vec<std::sync::Arc<str>> = p.levels.iter().map(|l| l.name.as_str().into()).collect();
        let inputs: Vec<_> = names
            .iter()
            .zip(&rows)
            .map(|(name, rows)| super::super::levels::LevelInput { name, rows })
            .collect();
        let mut ws = super::Workspace::new();
        let opts = SolveOptions::default();
        let w = [1.0; 3];
        let first = super::solve_levels(3, &w, &inputs, &opts, &mut ws).unwrap();
        let second = super::solve_levels(3, &w, &inputs, &opts, &mut ws).unwrap();
        assert_eq!(first.qdot, second.qdot);
        assert_close(&first.qdot, &[0.5, 0.5, 1.0]);
    }
}
