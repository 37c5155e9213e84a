//! Dispatch of a solve to the solver chosen in [`SolveOptions::method`].

use super::active_set::{self, MAX_DENSE_N, Workspace};
use super::cascade;
use super::levels::LevelInput;
use super::solution::{Method, Solution, SolveOptions};

/// Solves the stack `levels` over `n` variables with `opts.method`; an
/// active-set solve that cannot finish is redone by the Clarabel cascade.
pub(crate) fn solve_levels(
    n: usize,
    weights: &[f64],
    levels: &[LevelInput<'_>],
    opts: &SolveOptions,
    ws: &mut Workspace,
) -> Solution {
    if opts.method == Method::ActiveSet
        && n <= MAX_DENSE_N
        && let Some(solution) = active_set::solve_levels(n, weights, levels, opts, ws)
    {
        return solution;
    }
    cascade::solve_levels(n, weights, levels, opts)
}
