//! The priority stack and its lexicographic solver (`docs/DESIGN.md#lexicographic`).
//!
//! Every row, of a task or of a constraint, has one form, `lo ≤ a·q̇ ≤ hi`
//! (an equality when `lo == hi`, an open side as `±∞`). Its violation at q̇
//! is the raw residual `v = max(lo − a·q̇, 0, a·q̇ − hi)`. A [`Stack`] solves
//! its levels in priority order: level k minimises `‖v_k‖²` while every
//! earlier row stays within its optimal residual (widened by a small
//! tolerance δ, see [`SolveOptions::delta`]); then, among all these
//! lexicographic optima, it returns the q̇ minimising `Σ wᵢ q̇ᵢ²`. The
//! answer is unique, so two correct implementations agree number for
//! number.
//!
//! Two solvers are available ([`SolveOptions::method`]): the default dense
//! active-set solver, exact and fast for small `n` (up to 128 variables;
//! timings in `docs/MEASUREMENTS.md#stack`), and the reference cascade of
//! one Clarabel interior-point QP per level. They agree to within the
//! cascade's widening δ times the conditioning of the stack
//! (`docs/DESIGN.md#agreement`).

mod active_set;
mod cascade;
mod dense;
mod dispatch;
mod levels;
mod problem;
mod rows;
mod solution;
#[allow(clippy::module_inception)]
mod stack;

pub use problem::{Problem, ProblemLevel, ProblemRow};
pub use rows::{RowView, Rows};
pub use solution::{LevelName, LevelReport, LevelStatus, Method, Solution, SolveOptions, WarmStart};
pub use stack::{Constraint, Handle, LevelId, Stack, Task, TaskRows};
