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
    /// `‖a‖`.
    pub(super) norm: f64,
    pub(super) in_work: bool,
    /// The row blocked a step but lay, to the working set's rank
    /// tolerance, in the span of the working rows (in the free
    /// directions): it is passed over until the working set loses a row
    /// ([`Workspace::admit_to_working_set`](super::Workspace)).
    pub(super) set_aside: bool,
    /// The row was violated (within the pinning tolerance) at its level's
    /// optimum, so `lo`, `hi` were widened to include that value.
    pub(super) widened: bool,
}

impl HardRow {
    /// The coefficients.
    #[inline]
    pub(super) fn a<'a>(&self, levels: &[LevelInput<'a>]) -> &'a [f64] {
        let rows = levels[self.level as usize].rows;
        self.a_in(rows.coefficients(), rows.n())
    }
    /// The coefficients, out of its level's coefficient matrix
    /// ([`Rows::coefficients`](super::super::rows::Rows::coefficients),
    /// `n` columns).
    #[inline]
    pub(super) fn a_in<'a>(&self, coefficients: &'a [f64], n: usize) -> &'a [f64] {
        let start = self.row as usize * n;
        &coefficients[start..start + n]
    }
    /// The columns outside which its coefficients are zero.
    pub(super) fn cols(&self) -> std::ops::Range<usize> {
        self.cols.0 as usize..self.cols.1 as usize
    }
}

/// Hard rows are screened in consecutive chunks of this many: a chunk whose
/// nearest row is farther than a step reaches is passed over whole.
pub(super) const CHUNK: usize = 32;

/// A chunk of consecutive hard rows of one level, up to `end`, whose
/// coefficients are zero outside the columns of `spans[span]` (so only the
/// path's part in those columns moves them), and the smallest of its rows'
/// [`HardSet::clear`](super::HardSet) (a working row counts as on its bound
/// when last seen).
#[derive(Clone, Copy, Debug)]
pub(super) struct HardChunk {
    pub(super) end: usize,
    pub(super) span: usize,
    pub(super) clear: f64,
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
