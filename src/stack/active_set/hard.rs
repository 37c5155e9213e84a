//! Hard rows: an earlier level's rows kept as inequalities, their chunks
//! for screening (`docs/DESIGN.md#screening`), and the working set's
//! entries.

use std::ops::Range;

use super::super::levels::LevelInput;

/// A row of the working set: hard row `row` held at its upper (or lower)
/// bound.
#[derive(Clone, Copy, Debug)]
pub(super) struct Active {
    pub(super) row: usize,
    pub(super) upper: bool,
}

/// An earlier level's row kept as a hard inequality `lo ≤ a·q̇ ≤ hi`. Its
/// coefficients stay in the level's own storage: it is named by its level
/// and its index there.
#[derive(Clone, Copy, Debug)]
pub(super) struct HardRow {
    pub(super) level: u32,
    pub(super) row: u32,
    /// The columns outside which its coefficients are zero
    /// ([`Rows::span`](super::super::rows::Rows::span)).
    pub(super) cols: (u32, u32),
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// `‖a‖²`.
    pub(super) norm2: f64,
    /// The row's value's distance to its nearer bound when last evaluated
    /// (`‖a‖` times the point's distance to the row's plane, 0 outside the
    /// bounds), and the path length in its chunk's columns
    /// ([`Workspace::span_moved`]) at that time.
    pub(super) margin: f64,
    pub(super) moved_at: f64,
    pub(super) in_work: bool,
    /// The row was violated (within the pinning tolerance) at its level's
    /// optimum, so `lo`, `hi` were widened to include that value.
    pub(super) widened: bool,
}

impl HardRow {
    /// True if the row's value provably stays strictly inside its bounds
    /// over a path of length `reach` (in its columns) from where it was
    /// last evaluated: `margin > reach ‖a‖`, compared squared.
    pub(super) fn holds_over(&self, reach: f64) -> bool {
        self.margin > 0.0 && self.margin * self.margin > reach * reach * self.norm2
    }
    /// The coefficients.
    pub(super) fn a<'a>(&self, levels: &[LevelInput<'a>]) -> &'a [f64] {
        levels[self.level as usize].rows.row(self.row as usize).a
    }
    /// The columns outside which its coefficients are zero.
    pub(super) fn cols(&self) -> std::ops::Range<usize> {
        self.cols.0 as usize..self.cols.1 as usize
    }
}

/// Hard rows are screened in consecutive chunks of this many: a chunk whose
/// nearest row is farther than a step reaches is passed over whole.
pub(super) const CHUNK: usize = 32;

/// A chunk of consecutive hard rows, up to `end`, whose coefficients are
/// zero outside the columns of `spans[span]` (so only the path's part in
/// those columns moves them): a lower bound on the point's distance to
/// any of its rows' planes (0 while one of them is in the working set),
/// and the path length in those columns when it was taken. Less the path
/// since, it stays a bound whatever happens later.
#[derive(Clone, Copy, Debug)]
pub(super) struct HardChunk {
    pub(super) end: usize,
    pub(super) span: usize,
    /// `1 / max ‖a‖` over its rows: `margin · inv_norm` bounds a row's
    /// distance from below.
    pub(super) inv_norm: f64,
    pub(super) distance: f64,
    pub(super) moved_at: f64,
    /// A row of the chunk has widened bounds.
    pub(super) widened: bool,
}

/// What fixing a level left: its hard rows' chunks, and the rows that are
/// neither hard nor free nor left out as redundant (pinned rows, zero
/// rows), by index into [`Workspace::unheld`].
#[derive(Clone, Debug)]
pub(super) struct FixedLevel {
    pub(super) level: usize,
    pub(super) chunks: Range<usize>,
    pub(super) unheld: Range<usize>,
    pub(super) with_redundant: bool,
}
