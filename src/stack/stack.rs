//! [`Stack`]: levels of tasks, constraints and plain rows, in priority order.

use std::any::Any;
use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use super::active_set::Workspace;
use super::dispatch::solve_levels;
use super::levels::LevelInput;
use super::problem::{Problem, ProblemLevel, ProblemRow, validate_weights};
use super::rows::Rows;
use super::solution::{Solution, SolveOptions};
use crate::error::{Error, Result};

/// Something that fills equality rows `a·q̇ = b` from a per-cycle context
/// `C` (for a robot, its configuration).
///
/// A task knows its Jacobian `J` and its error `e` (desired minus actual,
/// in the task's own units), and optionally a feed-forward rate `ẋ_d`;
/// the gain `K` belongs to where the task is placed in the stack. Each of
/// its rows becomes `J_i·q̇ = ẋ_d,i + K·e_i`.
pub trait Task<C>: Any {
    /// Number of rows this task fills for `ctx`.
    fn dim(&self, ctx: &C) -> usize;
    /// Writes the task's rows into `out` (`dim` rows of `n` coefficients,
    /// all zero on entry). It may update caches kept in the task.
    ///
    /// # Errors
    /// Whatever the task finds wrong with `ctx` (e.g. a non-finite target).
    fn evaluate(&mut self, ctx: &C, out: &mut TaskRows<'_>) -> Result<()>;
}

/// Something that fills inequality rows `lo ≤ a·q̇ ≤ hi` from a per-cycle
/// context `C`. It may keep state across cycles (filters, counters).
pub trait Constraint<C>: Any {
    /// Appends this constraint's rows for `ctx` to `out`.
    ///
    /// # Errors
    /// Whatever the constraint finds wrong with `ctx`.
    fn fill(&mut self, ctx: &C, out: &mut Rows) -> Result<()>;
}

/// The buffers a [`Task`] writes: its Jacobian (row-major, `dim × n`), its
/// error `e` and its feed-forward rate (both of length `dim`).
pub struct TaskRows<'a> {
    n: usize,
    /// Jacobian, row-major `dim × n`.
    pub jacobian: &'a mut [f64],
    /// Error `e` (desired − actual), one per row.
    pub error: &'a mut [f64],
    /// Feed-forward rate `ẋ_d`, one per row (zero if unused).
    pub feedforward: &'a mut [f64],
}

impl<'a> TaskRows<'a> {
    /// Buffers for `error.len()` rows over `n` variables (to evaluate a task
    /// outside a stack, e.g. in a test): `jacobian` has `dim × n` entries,
    /// `feedforward` `dim`; all are zeroed.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for buffers of the wrong lengths.
    pub fn new(
        n: usize,
        jacobian: &'a mut [f64],
        error: &'a mut [f64],
        feedforward: &'a mut [f64],
    ) -> Result<Self> {
        let dim = error.len();
        for (what, got, expected) in [
            ("task Jacobian buffer", jacobian.len(), dim * n),
            ("task feed-forward buffer", feedforward.len(), dim),
        ] {
            if got != expected {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected,
                    got,
                });
            }
        }
        jacobian.fill(0.0);
        error.fill(0.0);
        feedforward.fill(0.0);
        Ok(TaskRows {
            n,
            jacobian,
            error,
            feedforward,
        })
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Number of rows.
    pub fn dim(&self) -> usize {
        self.error.len()
    }
    /// The coefficients of row `i`.
    ///
    /// # Panics
    /// If `i >= dim()`.
    pub fn jacobian_row(&mut self, i: usize) -> &mut [f64] {
        &mut self.jacobian[i * self.n..(i + 1) * self.n]
    }
}

/// Each stack's identity, so that a level or a handle used on another
/// stack than the one that made it is refused rather than naming that
/// stack's entry of the same place.
static NEXT_STACK: AtomicU64 = AtomicU64::new(1);

/// Identifies a level of a [`Stack`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LevelId {
    stack: u64,
    index: usize,
}

/// Identifies an entry (task, constraint or rows) of a [`Stack`] and
/// remembers its type, so [`Stack::get_mut`] needs no downcast by the user.
/// It names an entry of the stack that made it only.
#[derive(Debug)]
pub struct Handle<T> {
    stack: u64,
    level: usize,
    index: usize,
    _type: PhantomData<fn() -> T>,
}

impl<T> Clone for Handle<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Handle<T> {}

enum Item<C> {
    Task { task: Box<dyn Task<C>>, gain: f64 },
    Constraint(Box<dyn Constraint<C>>),
    Rows(Rows),
}

struct Entry<C> {
    name: String,
    enabled: bool,
    /// Weight of the entry's squared violations in its level.
    weight: f64,
    item: Item<C>,
}

/// A named level: its entries and the buffer their rows are assembled into.
struct Level<C> {
    name: Arc<str>,
    entries: Vec<Entry<C>>,
    rows: Rows,
    /// The damping `d` of [`Stack::set_damping`] (0: none).
    damping: f64,
}

/// An ordered list of levels, highest priority first, each holding tasks,
/// constraints and plain rows over `n` variables.
///
/// ```
/// use taskstack::stack::{Rows, SolveOptions, Stack};
///
/// let mut stack: Stack<()> = Stack::new(2)?;
/// let limits = stack.add_level("limits");
/// let mut boxed = Rows::new(2);
/// boxed.push(&[1.0, 0.0], -1.0, 1.0)?;
/// stack.add_rows(limits, "box", boxed)?;
/// let task = stack.add_level("task");
/// let mut goal = Rows::new(2);
/// goal.push_equality(&[1.0, 1.0], 3.0)?;
/// stack.add_rows(task, "sum", goal)?;
///
/// let solution = stack.solve(&(), &SolveOptions::default())?;
/// assert!((solution.qdot[0] - 1.0).abs() < 1e-5); // the box wins
/// assert!((solution.qdot[1] - 2.0).abs() < 1e-5);
/// # Ok::<(), taskstack::Error>(())
/// ```
pub struct Stack<C> {
    id: u64,
    n: usize,
    weights: Vec<f64>,
    levels: Vec<Level<C>>,
    scratch: TaskScratch,
    workspace: Workspace,
}

#[derive(Default)]
struct TaskScratch {
    jacobian: Vec<f64>,
    error: Vec<f64>,
    feedforward: Vec<f64>,
}

impl<C: 'static> Stack<C> {
    /// An empty stack over `n ≥ 1` variables, with unit weights.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `n == 0`.
    pub fn new(n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "n".into(),
                reason: "must be at least 1".into(),
            });
        }
        Ok(Stack {
            id: NEXT_STACK.fetch_add(1, Ordering::Relaxed),
            n,
            weights: vec![1.0; n],
            levels: Vec::new(),
            scratch: TaskScratch::default(),
            workspace: Workspace::new(),
        })
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Sets the weights of the final minimal-norm step `min Σ wᵢ q̇ᵢ²`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::InvalidParameter`] unless
    /// `weights` has length `n` and finite positive entries.
    pub fn set_weights(&mut self, weights: &[f64]) -> Result<()> {
        validate_weights(weights, self.n)?;
        self.weights.copy_from_slice(weights);
        Ok(())
    }

    /// Appends a level below all existing ones.
    pub fn add_level(&mut self, name: impl Into<String>) -> LevelId {
        self.levels.push(Level {
            name: Arc::from(name.into()),
            entries: Vec::new(),
            rows: Rows::new(self.n),
            damping: 0.0,
        });
        LevelId {
            stack: self.id,
            index: self.levels.len() - 1,
        }
    }

    /// Damps `level`: it minimises `‖its rows' violations‖² + d² ‖q̇‖²`
    /// (damped least squares), and the levels below keep its rows at the
    /// values this gives them, not the damping. Near a singularity, or with
    /// a target out of reach, an undamped level's least squares asks for
    /// the fastest motion along directions its rows barely move in, and its
    /// joints may switch between their speed limits from one cycle to the
    /// next; damping trades the level's accuracy for smooth, bounded
    /// speeds. `d` is in the units of the level's rows per unit of q̇ (for
    /// a position task, m/s per rad/s); `d = 0` (the default) removes it.
    /// The trade, measured on Baxter's left arm (a position task at gain 1,
    /// `docs/MEASUREMENTS.md#damping`): a target 1.4 m out of reach made
    /// 2,285 speed reversals over 4 s undamped, 259 at `d = 0.1`, 7 at 0.3
    /// and none at 1; a reachable one 0.2 m away was within 1 mm after
    /// 0.69 s undamped, 0.81 s at 0.1, 1.87 s at 0.3, and 14 mm away
    /// after 5 s at 1. The damping weighs every q̇ᵢ alike: neither
    /// [`Stack::set_weights`] nor the entries' weights scale it.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `d` or a
    /// level of another stack.
    pub fn set_damping(&mut self, level: LevelId, damping: f64) -> Result<()> {
        let index = self.level_index(level)?;
        check_non_negative("damping", damping)?;
        self.levels[index].damping = damping;
        Ok(())
    }

    /// The index of `level` if this stack made it.
    fn level_index(&self, level: LevelId) -> Result<usize> {
        if level.stack == self.id {
            Ok(level.index)
        } else {
            Err(Error::InvalidParameter {
                name: "level".into(),
                reason: format!("level {} was made by another stack", level.index),
            })
        }
    }

    /// Names of the levels, highest priority first.
    pub fn level_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.levels.iter().map(|l| &*l.name)
    }

    /// Places `task` in `level` with feedback gain `gain` `[1/s]`: its rows
    /// are `J·q̇ = ẋ_d + gain·e`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite gain or a
    /// level of another stack.
    pub fn add_task<T: Task<C>>(
        &mut self,
        level: LevelId,
        name: impl Into<String>,
        task: T,
        gain: f64,
    ) -> Result<Handle<T>> {
        check_non_negative("gain", gain)?;
        self.push(
            level,
            name.into(),
            Item::Task {
                task: Box::new(task),
                gain,
            },
        )
    }

    /// Places `constraint` in `level`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a level of another stack.
    pub fn add_constraint<T: Constraint<C>>(
        &mut self,
        level: LevelId,
        name: impl Into<String>,
        constraint: T,
    ) -> Result<Handle<T>> {
        self.push(level, name.into(), Item::Constraint(Box::new(constraint)))
    }

    /// Places fixed rows in `level` (replace them with [`Stack::rows_mut`]).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `rows` spans another `n`;
    /// [`Error::InvalidParameter`] for a level of another stack or rows
    /// holding damping rows (copied from an assembled level).
    pub fn add_rows(&mut self, level: LevelId, name: impl Into<String>, rows: Rows) -> Result<Handle<Rows>> {
        rows.without_damping()?;
        if rows.n() != self.n {
            return Err(Error::DimensionMismatch {
                what: "rows added to a stack".into(),
                expected: self.n,
                got: rows.n(),
            });
        }
        self.push(level, name.into(), Item::Rows(rows))
    }

    fn push<T>(&mut self, level: LevelId, name: String, item: Item<C>) -> Result<Handle<T>> {
        let index = self.level_index(level)?;
        let lvl = &mut self.levels[index];
        lvl.entries.push(Entry {
            name,
            enabled: true,
            weight: 1.0,
            item,
        });
        Ok(Handle {
            stack: self.id,
            level: index,
            index: lvl.entries.len() - 1,
            _type: PhantomData,
        })
    }

    /// `Ok` if `h` was made by this stack.
    fn check<T>(&self, h: Handle<T>) -> Result<()> {
        if h.stack == self.id {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                name: "handle".into(),
                reason: format!("entry {} of level {} was made by another stack", h.index, h.level),
            })
        }
    }

    /// The entry behind `h`; panics with [`Stack::check`]'s message for a
    /// handle of another stack.
    fn entry<T>(&self, h: Handle<T>) -> &Entry<C> {
        self.check(h).unwrap_or_else(|e| panic!("{e}"));
        &self.levels[h.level].entries[h.index]
    }

    fn entry_mut<T>(&mut self, h: Handle<T>) -> &mut Entry<C> {
        self.check(h).unwrap_or_else(|e| panic!("{e}"));
        &mut self.levels[h.level].entries[h.index]
    }

    /// Switches an entry on or off; an entry that is off adds no rows.
    ///
    /// # Panics
    /// If `h` was made by another stack (as do the other accessors that
    /// return no `Result`).
    pub fn set_enabled<T>(&mut self, h: Handle<T>, enabled: bool) {
        self.entry_mut(h).enabled = enabled;
    }

    /// True if the entry is on.
    pub fn is_enabled<T>(&self, h: Handle<T>) -> bool {
        self.entry(h).enabled
    }

    /// The task, constraint or rows behind `h`, to change its target or
    /// settings between cycles.
    ///
    /// # Panics
    /// If `h` was made by another stack.
    pub fn get_mut<T: 'static>(&mut self, h: Handle<T>) -> &mut T {
        let any: &mut dyn Any = match &mut self.entry_mut(h).item {
            Item::Task { task, .. } => task.as_mut(),
            Item::Constraint(c) => c.as_mut(),
            Item::Rows(r) => r,
        };
        any.downcast_mut::<T>()
            .expect("a handle of this stack names an entry of its own type")
    }

    /// The task, constraint or rows behind `h`.
    ///
    /// # Panics
    /// If `h` was made by another stack.
    pub fn get<T: 'static>(&self, h: Handle<T>) -> &T {
        let any: &dyn Any = match &self.entry(h).item {
            Item::Task { task, .. } => task.as_ref(),
            Item::Constraint(c) => c.as_ref(),
            Item::Rows(r) => r,
        };
        any.downcast_ref::<T>()
            .expect("a handle of this stack names an entry of its own type")
    }

    /// The fixed rows behind `h` (rows holding damping rows put there are
    /// refused when the stack is assembled).
    ///
    /// # Panics
    /// If `h` was made by another stack.
    pub fn rows_mut(&mut self, h: Handle<Rows>) -> &mut Rows {
        self.get_mut(h)
    }

    /// Sets the weight `w > 0` (default 1) of the entry behind `h` inside its
    /// level: the level minimises `Σ w·v²` over its rows, entry by entry
    /// (the entry's rows are scaled by `√w`, so its reported slack is
    /// weighted too). Strict priority between levels is unchanged.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a weight that is not finite and
    /// positive, or a handle of another stack.
    pub fn set_weight<T>(&mut self, h: Handle<T>, weight: f64) -> Result<()> {
        self.check(h)?;
        if !(weight.is_finite() && weight > 0.0) {
            return Err(Error::InvalidParameter {
                name: "weight".into(),
                reason: format!("must be finite and positive, got {weight}"),
            });
        }
        self.entry_mut(h).weight = weight;
        Ok(())
    }

    /// The weight of the entry behind `h` in its level.
    ///
    /// # Panics
    /// If `h` was made by another stack.
    pub fn weight<T>(&self, h: Handle<T>) -> f64 {
        self.entry(h).weight
    }

    /// Sets the gain `[1/s]` of the task behind `h`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite gain, or if
    /// `h` is not a task or was made by another stack.
    pub fn set_gain<T: Task<C>>(&mut self, h: Handle<T>, new_gain: f64) -> Result<()> {
        check_non_negative("gain", new_gain)?;
        self.check(h)?;
        match &mut self.entry_mut(h).item {
            Item::Task { gain, .. } => {
                *gain = new_gain;
                Ok(())
            }
            _ => Err(Error::InvalidParameter {
                name: "handle".into(),
                reason: "not a task".into(),
            }),
        }
    }

    /// Fills every level's rows from its enabled entries for `ctx`.
    ///
    /// # Errors
    /// An entry's own error, or [`Error::InvalidRow`] naming the level, the
    /// row and the entry that wrote it.
    pub fn assemble(&mut self, ctx: &C) -> Result<()> {
        let n = self.n;
        for level in &mut self.levels {
            level.rows.clear();
            for entry in &mut level.entries {
                if !entry.enabled {
                    continue;
                }
                let first = level.rows.len();
                match &mut entry.item {
                    Item::Task { task, gain } => {
                        fill_task(task.as_mut(), *gain, ctx, n, &mut self.scratch, &mut level.rows)
                    }
                    Item::Constraint(c) => c.fill(ctx, &mut level.rows),
                    Item::Rows(r) => level.rows.extend_from(r),
                }
                .map_err(|e| in_entry(e, &level.name, &entry.name))?;
                if level.rows.n() != n {
                    return Err(Error::DimensionMismatch {
                        what: format!("rows of `{}`", entry.name),
                        expected: n,
                        got: level.rows.n(),
                    });
                }
                if entry.weight != 1.0 {
                    let end = level.rows.len();
                    level.rows.scale(first..end, entry.weight.sqrt());
                }
                level.rows.validate_range(first, &level.name, Some(&entry.name))?;
            }
            if level.damping > 0.0 {
                level.rows.push_damping(level.damping);
            }
        }
        Ok(())
    }

    /// Assembles the rows for `ctx` and solves the stack (`docs/DESIGN.md#lexicographic`).
    ///
    /// # Errors
    /// As [`SolveOptions::validate`] and [`Stack::assemble`]. A level that
    /// cannot be solved is not an error: it is reported in the
    /// [`Solution`].
    pub fn solve(&mut self, ctx: &C, options: &SolveOptions) -> Result<Solution> {
        options.validate()?;
        self.assemble(ctx)?;
        let inputs: Vec<LevelInput<'_>> = self
            .levels
            .iter()
            .map(|l| LevelInput {
                name: &l.name,
                rows: &l.rows,
            })
            .collect();
        Ok(solve_levels(
            self.n,
            &self.weights,
            &inputs,
            options,
            &mut self.workspace,
        ))
    }

    /// Assembles the rows for `ctx` into a serialisable [`Problem`], to dump
    /// a control cycle and replay it (`solve_stack` example).
    ///
    /// # Errors
    /// As [`Stack::assemble`].
    pub fn problem(&mut self, ctx: &C) -> Result<Problem> {
        self.assemble(ctx)?;
        Ok(Problem {
            n: self.n,
            weights: self
                .weights
                .iter()
                .any(|w| *w != 1.0)
                .then(|| self.weights.clone()),
            levels: self
                .levels
                .iter()
                .map(|l| ProblemLevel {
                    name: l.name.to_string(),
                    rows: l
                        .rows
                        .iter()
                        .enumerate()
                        .map(|(i, r)| {
                            ProblemRow::new(r.a.to_vec(), r.lo, r.hi)
                                .with_redundant(l.rows.is_redundant(i))
                                .with_damping(l.rows.is_damping(i))
                        })
                        .collect(),
                })
                .collect(),
        })
    }

    /// The rows of each level as last assembled, highest priority first.
    pub fn assembled(&self) -> impl Iterator<Item = (&str, &Rows)> + '_ {
        self.levels.iter().map(|l| (&*l.name, &l.rows))
    }
}

/// `e`, raised by entry `entry` of `level` while filling its rows, saying
/// so (the errors that do not name their place already).
fn in_entry(e: Error, level: &str, entry: &str) -> Error {
    let place = format!(" (entry `{entry}` of level `{level}`)");
    match e {
        Error::DimensionMismatch { what, expected, got } => Error::DimensionMismatch {
            what: what + &place,
            expected,
            got,
        },
        Error::NonFinite { what } => Error::NonFinite { what: what + &place },
        Error::InvalidParameter { name, reason } => Error::InvalidParameter {
            name,
            reason: reason + &place,
        },
        e => e,
    }
}

/// `Ok` if the parameter `name`'s `value` is finite and ≥ 0.
fn check_non_negative(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name.into(),
            reason: format!("must be finite and ≥ 0, got {value}"),
        })
    }
}

fn fill_task<C: 'static>(
    task: &mut dyn Task<C>,
    gain: f64,
    ctx: &C,
    n: usize,
    scratch: &mut TaskScratch,
    rows: &mut Rows,
) -> Result<()> {
    let dim = task.dim(ctx);
    scratch.jacobian.clear();
    scratch.jacobian.resize(dim * n, 0.0);
    scratch.error.clear();
    scratch.error.resize(dim, 0.0);
    scratch.feedforward.clear();
    scratch.feedforward.resize(dim, 0.0);
    let mut out = TaskRows {
        n,
        jacobian: &mut scratch.jacobian,
        error: &mut scratch.error,
        feedforward: &mut scratch.feedforward,
    };
    task.evaluate(ctx, &mut out)?;
    for i in 0..dim {
        let b = scratch.feedforward[i] + gain * scratch.error[i];
        rows.push_equality(&scratch.jacobian[i * n..(i + 1) * n], b)?;
    }
    Ok(())
}
