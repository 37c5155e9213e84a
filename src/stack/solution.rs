//! What a solve is asked for ([`SolveOptions`]) and what it reports
//! ([`Solution`], [`LevelReport`], [`LevelStatus`]).

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

/// Options of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// Levels are solved in order until this instant; the rest are reported
    /// [`LevelStatus::NotReached`]. Default: `None` (no deadline).
    pub deadline: Option<Instant>,
    /// Relative tolerance δ of the fixed earlier levels: a row whose value
    /// was `r*` at its level's optimum is kept within
    /// `[min(lo, r*) − δ(1 + |r*|), max(hi, r*) + δ(1 + |r*|)]` by every later
    /// level. It keeps the fixed problem numerically feasible for the
    /// interior-point solver. Default: `1e-7`.
    pub delta: f64,
    /// Interior-point iteration limit per level of the Clarabel cascade.
    /// Default: `200`.
    pub max_iterations: u32,
    /// Which solver solves the levels. Default: [`Method::ActiveSet`].
    pub method: Method,
    /// The active-set solver of a [`Stack`](crate::stack::Stack) starts
    /// each level from the working set that level ended with in the last
    /// solve, once that guess is checked ([`WarmStart`]); the answer is the
    /// same either way, up to rounding. [`Problem::solve`](crate::stack::Problem::solve)
    /// always starts cold. Default: `true`.
    pub warm_start: bool,
}

/// How a level of the active-set solver used the warm start
/// ([`SolveOptions::warm_start`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStart {
    /// Solved without a guess: none was kept (the first solve, a level not
    /// solved last time, a change in an earlier level's row count, warm
    /// start off), or the level needed no iteration.
    #[default]
    Cold,
    /// The guess held: its rows were independent, the point on their bounds
    /// satisfied every earlier row, and the level's optimum lies on exactly
    /// those rows.
    Held,
    /// The guess was a valid start, but the level ended on another working
    /// set.
    Adjusted,
    /// The guess named rows this solve does not have, or they were
    /// dependent, or the point on their bounds broke an earlier row: the
    /// level was solved cold.
    Rejected,
}

impl WarmStart {
    /// True if a guess was tried.
    pub fn tried(self) -> bool {
        self != WarmStart::Cold
    }
}

/// The solver behind a solve, or behind one level of it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The dense hierarchical active-set solver: exact (no widening δ), for
    /// stacks of up to 128 variables. A solve that it cannot finish (a level
    /// that does not converge within its iteration limit, a number turning
    /// non-finite, or more variables) is redone whole by the Clarabel
    /// cascade, and its levels then report [`Method::Clarabel`].
    #[default]
    ActiveSet,
    /// The reference cascade: one Clarabel interior-point QP per level, the
    /// earlier rows widened by δ (see [`SolveOptions::delta`]).
    Clarabel,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            deadline: None,
            delta: 1e-7,
            max_iterations: 200,
            method: Method::ActiveSet,
            warm_start: true,
        }
    }
}

impl SolveOptions {
    /// Default options with a deadline `budget` from now (e.g. the 8 ms
    /// control period).
    pub fn within(budget: Duration) -> Self {
        SolveOptions {
            deadline: Some(Instant::now() + budget),
            ..Default::default()
        }
    }
    /// These options with the solver `method`.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// These options with the deadline `at`.
    pub fn with_deadline(mut self, at: Instant) -> Self {
        self.deadline = Some(at);
        self
    }

    /// Checks the options, as every solve does first.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a
    /// `delta` that is negative or not finite, or a `max_iterations` of 0.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.delta.is_finite() && self.delta >= 0.0) {
            return Err(crate::Error::InvalidParameter {
                name: "SolveOptions::delta".into(),
                reason: format!("must be finite and non-negative, got {}", self.delta),
            });
        }
        if self.max_iterations == 0 {
            return Err(crate::Error::InvalidParameter {
                name: "SolveOptions::max_iterations".into(),
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

/// How a level ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelStatus {
    /// Solved to full accuracy (or needed no solve: already satisfied, or
    /// every direction fixed by earlier levels).
    Solved,
    /// Solved to reduced accuracy; its answer was kept.
    AlmostSolved,
    /// Not solved because the deadline had passed (or a level above it
    /// failed); the returned q̇ does not take it into account.
    NotReached,
    /// The solver failed on this level; the returned q̇ is the answer of the
    /// levels above it.
    Failed,
}

impl LevelStatus {
    /// True for [`Solved`](LevelStatus::Solved) and
    /// [`AlmostSolved`](LevelStatus::AlmostSolved).
    pub fn is_solved(self) -> bool {
        matches!(self, LevelStatus::Solved | LevelStatus::AlmostSolved)
    }
}

/// The report of one level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelReport {
    /// The level's name.
    pub name: LevelName,
    /// Number of rows the level held in this solve (its damping rows,
    /// [`Stack::set_damping`](super::Stack::set_damping), left out).
    pub rows: usize,
    /// `‖v(q̇)‖₂`: the norm of this level's row violations at the returned
    /// q̇ (raw residuals, in the rows' own units).
    pub slack_norm: f64,
    /// How the level ended.
    pub status: LevelStatus,
    /// Solver iterations spent on this level (0 if no QP was needed):
    /// interior-point iterations, or active-set iterations.
    pub iterations: u32,
    /// Wall time spent on this level `[µs]`.
    pub time_us: f64,
    /// The solver that handled this level.
    #[serde(default)]
    pub method: Method,
    /// How the level used the last solve's working set.
    #[serde(default)]
    pub warm_start: WarmStart,
}

/// A level's name in a report: shared with the stack, so that reporting it
/// every control cycle allocates nothing. Reads as a `str`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct LevelName(Arc<str>);

impl LevelName {
    /// The name.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::ops::Deref for LevelName {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for LevelName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl PartialEq<str> for LevelName {
    fn eq(&self, other: &str) -> bool {
        *self.0 == *other
    }
}

impl PartialEq<&str> for LevelName {
    fn eq(&self, other: &&str) -> bool {
        *self.0 == **other
    }
}

impl PartialEq<String> for LevelName {
    fn eq(&self, other: &String) -> bool {
        *self.0 == **other
    }
}

impl From<&str> for LevelName {
    fn from(name: &str) -> Self {
        LevelName(Arc::from(name))
    }
}

impl LevelReport {
    /// The report of a level not (yet) solved: no slack, no iterations.
    pub(crate) fn not_reached(name: &Arc<str>, rows: usize, method: Method) -> Self {
        LevelReport {
            name: LevelName(Arc::clone(name)),
            rows,
            slack_norm: 0.0,
            status: LevelStatus::NotReached,
            iterations: 0,
            time_us: 0.0,
            method,
            warm_start: WarmStart::Cold,
        }
    }
}

/// The answer of a solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The joint velocities q̇ (finite in every case).
    pub qdot: Vec<f64>,
    /// One report per level, highest priority first.
    pub levels: Vec<LevelReport>,
    /// Wall time of the whole solve `[µs]`.
    pub time_us: f64,
    /// True if every level was solved and q̇ is the minimal-norm
    /// lexicographic optimum (the unique answer of `docs/DESIGN.md#lexicographic`).
    pub complete: bool,
}

impl Solution {
    /// True if every level was solved or almost solved.
    pub fn all_solved(&self) -> bool {
        self.levels.iter().all(|l| l.status.is_solved())
    }
    /// The report of the level named `name`, if any.
    pub fn level(&self, name: &str) -> Option<&LevelReport> {
        self.levels.iter().find(|l| l.name == name)
    }
}
