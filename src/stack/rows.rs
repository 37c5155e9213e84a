//! The one row form, `lo ≤ a·q̇ ≤ hi`, and dense storage for a level's rows.

use std::ops::Range;

use crate::error::{Error, Result};

/// Dense storage for the rows `lo ≤ a·q̇ ≤ hi` of one level.
///
/// An equality has `lo == hi`; an open side is `lo = −∞` or `hi = +∞`. The
/// coefficient vectors `a` are stored row-major, each of length `n`, so a
/// buffer can be cleared and refilled every control cycle without
/// allocating once it has grown to its working size.
///
/// An inequality row may be marked *redundant* ([`Rows::mark_redundant`]):
/// its writer vouches that it holds whenever the level's unmarked rows hold
/// and q̇ lies inside the joint speed limits (which a stack imposes at its
/// top level). A solver may then leave it out of the level as long as the
/// unmarked rows can all be met, and must take it in otherwise; the answer
/// is the same either way.
///
/// The last rows of a level may be its *damping* rows (`d·q̇ᵢ = 0`, see
/// [`Stack::set_damping`](super::Stack::set_damping)): the level minimises
/// their violations with its own rows', but they are not kept for the
/// levels below and not counted in its slack.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    n: usize,
    a: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    redundant: Vec<bool>,
    redundant_count: usize,
    /// Each row's `‖a‖²` and the columns from its first to its last
    /// nonzero coefficient, taken when it is appended, while it is at
    /// hand.
    norm2: Vec<f64>,
    span: Vec<(u32, u32)>,
    /// The last row with a non-finite coefficient.
    last_nonfinite: Option<usize>,
    /// The first damping row (the rows from it on are damping rows).
    damping_from: Option<usize>,
}

/// What a row's coefficients tell once, when it is appended.
#[derive(Clone, Copy, Debug)]
struct RowNote {
    norm2: f64,
    finite: bool,
    /// The columns from its first to its last nonzero coefficient (NaN
    /// counts as nonzero), relative to the slice noted; empty if all are
    /// zero.
    nonzero: (usize, usize),
}

impl RowNote {
    fn of(a: &[f64]) -> Self {
        let norm2 = super::dense::dot(a, a);
        let first = a.iter().position(|v| *v != 0.0).unwrap_or(0);
        let end = a.iter().rposition(|v| *v != 0.0).map_or(first, |k| k + 1);
        // A finite sum of squares has finite terms; an infinite one may
        // have overflowed.
        RowNote {
            norm2,
            finite: norm2.is_finite() || all_finite(a),
            nonzero: (first, end),
        }
    }
}

/// One row of a [`Rows`] buffer, borrowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowView<'a> {
    /// Coefficients, length `n`.
    pub a: &'a [f64],
    /// Lower bound (`−∞` for an open side).
    pub lo: f64,
    /// Upper bound (`+∞` for an open side).
    pub hi: f64,
}

impl RowView<'_> {
    /// `a·x`, summed as the solvers sum their products.
    pub fn dot(&self, x: &[f64]) -> f64 {
        super::dense::dot(self.a, x)
    }
    /// The violation `max(lo − a·x, 0, a·x − hi)` at `x`.
    pub fn violation(&self, x: &[f64]) -> f64 {
        violation(self.dot(x), self.lo, self.hi)
    }
    /// True if `lo == hi`.
    pub fn is_equality(&self) -> bool {
        self.lo == self.hi
    }
}

/// The violation `max(lo − r, 0, r − hi)` of the value `r`.
pub(crate) fn violation(r: f64, lo: f64, hi: f64) -> f64 {
    (lo - r).max(r - hi).max(0.0)
}

impl Rows {
    /// An empty buffer for rows over `n` variables.
    pub fn new(n: usize) -> Self {
        Rows {
            n,
            ..Default::default()
        }
    }

    /// An empty buffer for rows over `n` variables with room for `rows`
    /// rows.
    pub(crate) fn with_capacity(n: usize, rows: usize) -> Self {
        Rows {
            n,
            a: Vec::with_capacity(n * rows),
            lo: Vec::with_capacity(rows),
            hi: Vec::with_capacity(rows),
            redundant: Vec::with_capacity(rows),
            norm2: Vec::with_capacity(rows),
            span: Vec::with_capacity(rows),
            ..Default::default()
        }
    }

    /// Number of variables each row spans.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.lo.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.lo.is_empty()
    }

    /// Removes every row, keeping the allocation.
    pub fn clear(&mut self) {
        self.a.clear();
        self.lo.clear();
        self.hi.clear();
        self.redundant.clear();
        self.redundant_count = 0;
        self.norm2.clear();
        self.span.clear();
        self.last_nonfinite = None;
        self.damping_from = None;
    }

    /// Appends the damping rows `damping · q̇ᵢ = 0`, one per variable (see
    /// [`Rows`]); every row appended after them is a damping row too.
    pub(crate) fn push_damping(&mut self, damping: f64) {
        for i in 0..self.n {
            self.push_damping_row(0.0, |a| a[i] = damping);
        }
    }

    /// Appends the damping row `a·q̇ = b` written by `fill` (see [`Rows`]).
    pub(crate) fn push_damping_row(&mut self, b: f64, fill: impl FnOnce(&mut [f64])) {
        self.damping_from.get_or_insert(self.lo.len());
        self.push_with(b, b, fill);
    }

    /// `Ok` unless it holds damping rows: rows an entry brings must not
    /// (they would make every row after them a damping row).
    pub(crate) fn without_damping(&self) -> Result<()> {
        if self.kept() == self.len() {
            return Ok(());
        }
        Err(Error::InvalidParameter {
            name: "rows".into(),
            reason: "hold a level's damping rows (copied from an assembled level?); \
                     damp a level with Stack::set_damping"
                .into(),
        })
    }

    /// Number of rows before the damping rows: those the levels below keep.
    pub fn kept(&self) -> usize {
        self.damping_from.unwrap_or(self.lo.len())
    }

    /// True if row `i` is a damping row (see [`Rows`]).
    pub fn is_damping(&self, i: usize) -> bool {
        i >= self.kept()
    }

    /// Marks row `i` redundant (see [`Rows`]); an equality is never
    /// redundant and stays unmarked.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn mark_redundant(&mut self, i: usize) {
        if self.lo[i] < self.hi[i] && !self.redundant[i] {
            self.redundant[i] = true;
            self.redundant_count += 1;
        }
    }

    /// True if row `i` is marked redundant.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn is_redundant(&self, i: usize) -> bool {
        self.redundant[i]
    }

    /// Number of rows marked redundant.
    pub fn redundant_count(&self) -> usize {
        self.redundant_count
    }

    /// Appends `lo ≤ a·q̇ ≤ hi`. The bounds are checked when the stack is
    /// solved ([`Rows::validate`]); only the length is checked here.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `a.len() != n`.
    pub fn push(&mut self, a: &[f64], lo: f64, hi: f64) -> Result<()> {
        if a.len() != self.n {
            return Err(Error::DimensionMismatch {
                what: "row coefficients".into(),
                expected: self.n,
                got: a.len(),
            });
        }
        // Noted from the caller's slice, not from the copy just written.
        let note = RowNote::of(a);
        self.record(note, 0);
        self.a.extend_from_slice(a);
        self.lo.push(lo);
        self.hi.push(hi);
        self.redundant.push(false);
        Ok(())
    }

    /// Appends the equality `a·q̇ = b`.
    ///
    /// # Errors
    /// As [`Rows::push`].
    pub fn push_equality(&mut self, a: &[f64], b: f64) -> Result<()> {
        self.push(a, b, b)
    }

    /// Appends a row whose coefficients are written by `fill` into a zeroed
    /// slice of length `n` (handy for sparse rows, no temporary vector).
    pub fn push_with(&mut self, lo: f64, hi: f64, fill: impl FnOnce(&mut [f64])) {
        let start = self.a.len();
        self.a.resize(start + self.n, 0.0);
        fill(&mut self.a[start..]);
        self.lo.push(lo);
        self.hi.push(hi);
        self.redundant.push(false);
        let note = RowNote::of(&self.a[start..]);
        self.record(note, 0);
    }

    /// Records the next row's note, taken of its coefficients in the
    /// columns from `offset` on (zero before).
    fn record(&mut self, note: RowNote, offset: usize) {
        if !note.finite {
            self.last_nonfinite = Some(self.norm2.len());
        }
        self.norm2.push(note.norm2);
        let (first, end) = note.nonzero;
        self.span.push(((offset + first) as u32, (offset + end) as u32));
    }

    /// Appends `count` rows at once whose coefficients are zero outside
    /// `cols`: `fill(k, a)` writes row `k`'s entries in `cols` (the slice
    /// `a`, zeroed) and returns its bounds `(lo, hi)`. One zeroing for the
    /// whole block, and the solver takes the rows' products over `cols`
    /// only: for producers of many sparse rows.
    ///
    /// # Panics
    /// If `cols` reaches past `n`.
    pub fn push_many_with(
        &mut self,
        count: usize,
        cols: Range<usize>,
        mut fill: impl FnMut(usize, &mut [f64]) -> (f64, f64),
    ) {
        assert!(
            cols.start <= cols.end && cols.end <= self.n,
            "columns {cols:?} outside 0..{}",
            self.n
        );
        let (n, first) = (self.n, self.lo.len());
        self.a.reserve(count * n);
        self.lo.reserve(count);
        self.hi.reserve(count);
        self.norm2.reserve(count);
        self.span.reserve(count);
        self.redundant.resize(first + count, false);
        for k in 0..count {
            // Each row zeroed just before it is written, while it is in cache.
            let start = self.a.len();
            self.a.extend(std::iter::repeat_n(0.0, n));
            let a = &mut self.a[start + cols.start..start + cols.end];
            let (lo, hi) = fill(k, a);
            let note = RowNote::of(a);
            self.record(note, cols.start);
            self.lo.push(lo);
            self.hi.push(hi);
        }
    }

    /// Multiplies the rows `range` (coefficients and bounds) by `s > 0`: the
    /// same feasible set, violations `s` times larger. A weight `w` on a
    /// row's squared violation is the scale `√w`.
    ///
    /// # Panics
    /// If `range` reaches past [`Rows::len`].
    pub fn scale(&mut self, range: Range<usize>, s: f64) {
        assert!(
            range.end <= self.len(),
            "rows {range:?} outside 0..{}",
            self.len()
        );
        for i in range {
            let a = &mut self.a[i * self.n..(i + 1) * self.n];
            a.iter_mut().for_each(|v| *v *= s);
            self.lo[i] *= s;
            self.hi[i] *= s;
            let note = RowNote::of(a);
            self.norm2[i] = note.norm2;
            if !note.finite {
                self.last_nonfinite = Some(self.last_nonfinite.map_or(i, |j| j.max(i)));
            }
        }
    }

    /// Appends every row of `other`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if the two buffers span different `n`;
    /// [`Error::InvalidParameter`] if `other` holds damping rows (see
    /// [`Rows`]).
    pub fn extend_from(&mut self, other: &Rows) -> Result<()> {
        if other.n != self.n {
            return Err(Error::DimensionMismatch {
                what: "rows appended to a level".into(),
                expected: self.n,
                got: other.n,
            });
        }
        other.without_damping()?;
        self.a.extend_from_slice(&other.a);
        self.lo.extend_from_slice(&other.lo);
        self.hi.extend_from_slice(&other.hi);
        self.redundant.extend_from_slice(&other.redundant);
        self.redundant_count += other.redundant_count;
        if let Some(i) = other.last_nonfinite {
            self.last_nonfinite = Some(self.len() - other.len() + i);
        }
        self.norm2.extend_from_slice(&other.norm2);
        self.span.extend_from_slice(&other.span);
        Ok(())
    }

    /// Row `i`.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn row(&self, i: usize) -> RowView<'_> {
        RowView {
            a: &self.a[i * self.n..(i + 1) * self.n],
            lo: self.lo[i],
            hi: self.hi[i],
        }
    }

    /// Iterates over the rows.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = RowView<'_>> + '_ {
        (0..self.len()).map(|i| self.row(i))
    }

    /// `‖a‖²` of row `i`.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn norm_squared(&self, i: usize) -> f64 {
        self.norm2[i]
    }

    /// Columns outside which row `i`'s coefficients are zero: from its
    /// first to its last nonzero one when it was appended (a row of zeros
    /// has none). Products over rows take only these columns.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn span(&self, i: usize) -> Range<usize> {
        let (first, last) = self.span[i];
        first as usize..last as usize
    }

    /// `a·x` of row `i`, over its span; entries of `x` missing past its
    /// end count as zero.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn dot(&self, i: usize, x: &[f64]) -> f64 {
        let cols = self.span(i);
        let end = cols.end.min(x.len());
        if end <= cols.start {
            return 0.0;
        }
        let row = &self.a[i * self.n..];
        super::dense::dot(&row[cols.start..end], &x[cols.start..end])
    }

    /// The coefficient matrix, row-major (`len() × n`).
    pub fn coefficients(&self) -> &[f64] {
        &self.a
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lo
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.hi
    }

    /// `‖v(x)‖₂`, the norm of the rows' violations at `x` (damping rows
    /// left out).
    pub fn violation_norm(&self, x: &[f64]) -> f64 {
        let mut sum = 0.0;
        let kept = self.kept();
        for (i, (&lo, &hi)) in self.lo[..kept].iter().zip(&self.hi[..kept]).enumerate() {
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                continue;
            }
            let v = violation(self.dot(i, x), lo, hi);
            sum += v * v;
        }
        sum.sqrt()
    }

    /// Checks every row: finite coefficients, `lo ≤ hi`, no NaN bound, and
    /// infinities only as open sides (`lo = −∞`, `hi = +∞`).
    ///
    /// # Errors
    /// [`Error::InvalidRow`] naming `level` and the first bad row.
    pub fn validate(&self, level: &str) -> Result<()> {
        self.validate_range(0, level, None)
    }

    /// Validates rows `first..` and names `entry` (the task or constraint
    /// that wrote them) in the error.
    pub(crate) fn validate_range(&self, first: usize, level: &str, entry: Option<&str>) -> Result<()> {
        // The common case in one pass over the block: every coefficient
        // finite and every bound pair sound; otherwise row by row, to name
        // the first bad one.
        let bounds_sound = self.lo[first..]
            .iter()
            .zip(&self.hi[first..])
            .all(|(&lo, &hi)| lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY);
        if bounds_sound && self.last_nonfinite.is_none_or(|i| i < first) {
            return Ok(());
        }
        for i in first..self.len() {
            if let Some(mut reason) = row_problem(&self.row(i)) {
                if let Some(entry) = entry {
                    reason.push_str(&format!(" (from `{entry}`)"));
                }
                return Err(Error::InvalidRow {
                    level: level.to_string(),
                    row: i,
                    reason,
                });
            }
        }
        Ok(())
    }
}

/// What is wrong with a row, if anything.
fn row_problem(r: &RowView<'_>) -> Option<String> {
    if row_is_sound(r) {
        return None;
    }
    if let Some(j) = r.a.iter().position(|v| !v.is_finite()) {
        return Some(format!("coefficient {j} is {}", r.a[j]));
    }
    if r.lo.is_nan() || r.hi.is_nan() {
        return Some("a bound is NaN".into());
    }
    if r.lo == f64::INFINITY {
        return Some("lower bound is +inf".into());
    }
    if r.hi == f64::NEG_INFINITY {
        return Some("upper bound is -inf".into());
    }
    if r.lo > r.hi {
        return Some(format!("lower bound {} exceeds upper bound {}", r.lo, r.hi));
    }
    None
}

/// The common case of [`row_problem`].
fn row_is_sound(r: &RowView<'_>) -> bool {
    all_finite(r.a) && r.lo <= r.hi && r.lo < f64::INFINITY && r.hi > f64::NEG_INFINITY
}

/// True if every value is finite, without a branch per value: `v · 0` is
/// zero for a finite `v` and NaN otherwise, so the sum of those products is
/// zero exactly when every value is finite. Eight independent sums keep
/// the additions from waiting on each other.
fn all_finite(values: &[f64]) -> bool {
    let mut lanes = [0.0f64; 8];
    let mut chunks = values.chunks_exact(8);
    for c in &mut chunks {
        for (lane, v) in lanes.iter_mut().zip(c) {
            *lane += v * 0.0;
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
    lanes.iter().sum::<f64>() + tail == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_each_kind_of_bad_row_and_accepts_huge_finite_ones() {
        let inf = f64::INFINITY;
        let bad: [(&[f64], f64, f64, &str); 7] = [
            (&[1.0, f64::NAN, 0.0, 0.0, 0.0], 0.0, 1.0, "coefficient 1 is NaN"),
            (&[0.0, 0.0, 0.0, 0.0, -inf], 0.0, 1.0, "coefficient 4 is -inf"),
            (&[inf, 0.0, 0.0, 0.0, 0.0], 0.0, 1.0, "coefficient 0 is inf"),
            (&[1.0; 5], f64::NAN, 1.0, "a bound is NaN"),
            (&[1.0; 5], inf, inf, "lower bound is +inf"),
            (&[1.0; 5], -inf, -inf, "upper bound is -inf"),
            (&[1.0; 5], 2.0, 1.0, "lower bound 2 exceeds upper bound 1"),
        ];
        for (a, lo, hi, reason) in bad {
            let mut rows = Rows::new(5);
            rows.push(&[0.0; 5], -1.0, 1.0).unwrap();
            rows.push(a, lo, hi).unwrap();
            match rows.validate("level") {
                Err(Error::InvalidRow {
                    row: 1, reason: r, ..
                }) => assert_eq!(r, reason),
                other => panic!("{a:?} [{lo}, {hi}]: {other:?}"),
            }
        }
        let mut rows = Rows::new(5);
        rows.push(
            &[f64::MAX, f64::MAX, -f64::MAX, f64::MAX, f64::MIN_POSITIVE],
            -inf,
            inf,
        )
        .unwrap();
        rows.push_equality(&[1e300; 5], -1e300).unwrap();
        assert!(rows.validate("level").is_ok());
    }

    #[test]
    fn violation_is_the_raw_residual() {
        let mut rows = Rows::new(2);
        rows.push(&[1.0, 0.0], -1.0, 1.0).unwrap();
        rows.push_equality(&[0.0, 2.0], 1.0).unwrap();
        let x = [3.0, 0.0];
        assert_eq!(rows.row(0).violation(&x), 2.0);
        assert_eq!(rows.row(1).violation(&x), 1.0);
        assert!((rows.violation_norm(&x) - 5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_row() {
        let mut rows = Rows::new(1);
        rows.push(&[1.0], -1.0, 1.0).unwrap();
        rows.push(&[1.0], 2.0, 1.0).unwrap();
        let e = rows.validate("limits").unwrap_err().to_string();
        assert!(e.contains("level `limits`, row 1"), "{e}");
        let mut rows = Rows::new(1);
        rows.push(&[f64::NAN], 0.0, 0.0).unwrap();
        assert!(rows.validate("l").is_err());
        let mut rows = Rows::new(1);
        rows.push(&[1.0], f64::INFINITY, f64::INFINITY).unwrap();
        assert!(rows.validate("l").is_err());
        let mut rows = Rows::new(1);
        rows.push(&[1.0], f64::NEG_INFINITY, f64::INFINITY).unwrap();
        assert!(rows.validate("l").is_ok());
    }

    #[test]
    fn a_block_pushed_at_once_equals_its_rows_pushed_one_by_one() {
        let mut one = Rows::new(4);
        let mut block = Rows::new(4);
        one.push(&[1.0; 4], -1.0, 1.0).unwrap();
        block.push(&[1.0; 4], -1.0, 1.0).unwrap();
        for k in 0..5 {
            one.push_with(k as f64, f64::INFINITY, |a| a[k % 4] = 2.0 + k as f64);
        }
        block.push_many_with(5, 0..4, |k, a| {
            a[k % 4] = 2.0 + k as f64;
            (k as f64, f64::INFINITY)
        });
        assert_eq!(one, block);
        for i in 0..one.len() {
            assert_eq!(
                one.dot(i, &[1.0, 2.0, 3.0, 4.0]),
                block.dot(i, &[1.0, 2.0, 3.0, 4.0])
            );
            assert_eq!(one.norm_squared(i), block.norm_squared(i));
        }
        // Rows confined to columns 1..3 are zero elsewhere, and their
        // products are those of the full rows.
        let mut narrow = Rows::new(4);
        narrow.push_many_with(2, 1..3, |k, a| {
            a.copy_from_slice(&[1.0 + k as f64, -2.0]);
            (0.0, 1.0)
        });
        assert_eq!(narrow.row(1).a, &[0.0, 2.0, -2.0, 0.0]);
        assert_eq!(narrow.span(1), 1..3);
        // A span is as narrow as the nonzero coefficients, however the row
        // came in; a zero row has none, a NaN counts as nonzero.
        let mut tight = Rows::new(5);
        tight.push_with(0.0, 1.0, |a| a[3] = -1.0);
        tight.push(&[0.0, 0.5, 0.0, 2.0, 0.0], 0.0, 1.0).unwrap();
        tight.push_many_with(2, 1..5, |k, a| {
            a[k] = 1.0;
            (0.0, 1.0)
        });
        tight.push(&[0.0; 5], 0.0, 1.0).unwrap();
        tight.push(&[0.0, 0.0, f64::NAN, 0.0, 0.0], 0.0, 1.0).unwrap();
        let spans: Vec<_> = (0..tight.len()).map(|i| tight.span(i)).collect();
        assert_eq!(spans, [3..4, 1..4, 1..2, 2..3, 0..0, 2..3]);
        let x = [1e3, 2.0, 3.0, 4.0, 1e3];
        assert_eq!(
            (tight.dot(0, &x), tight.dot(1, &x), tight.dot(4, &x)),
            (-4.0, 9.0, 0.0)
        );
        assert_eq!(narrow.dot(1, &[5.0, 1.0, 1.0, 5.0]), 0.0);
        assert_eq!(narrow.norm_squared(0), 5.0);
        let mut empty = Rows::new(0);
        empty.push_many_with(2, 0..0, |k, _| (k as f64, 3.0));
        assert_eq!(
            (empty.len(), empty.lower(), empty.upper()),
            (2, &[0.0, 1.0][..], &[3.0, 3.0][..])
        );
    }

    #[test]
    fn a_bad_coefficient_is_found_however_the_row_came_in() {
        let mut block = Rows::new(3);
        block.push(&[1.0, 2.0, 3.0], 0.0, 1.0).unwrap();
        block.push_many_with(3, 1..3, |k, a| {
            a[0] = if k == 1 { f64::NAN } else { 1.0 };
            (0.0, 1.0)
        });
        let e = block.validate("l").unwrap_err().to_string();
        assert!(e.contains("row 2") && e.contains("coefficient 1 is NaN"), "{e}");
        // Validated as the block its writer appended (rows 1.. here).
        let e = block
            .validate_range(1, "l", Some("entry"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2") && e.contains("`entry`"), "{e}");
        // Appended after good rows, its index is where it lands.
        let mut joined = Rows::new(3);
        joined.push(&[0.0; 3], -1.0, 1.0).unwrap();
        joined.extend_from(&block).unwrap();
        let e = joined.validate("l").unwrap_err().to_string();
        assert!(e.contains("row 3"), "{e}");
        // Huge finite coefficients whose squares overflow are no error.
        let mut huge = Rows::new(2);
        huge.push_with(0.0, 1.0, |a| a.fill(f64::MAX));
        assert!(huge.norm_squared(0).is_infinite());
        assert!(huge.validate("l").is_ok());
        // A block validated from its first row on ignores a bad row before.
        assert!(joined.validate_range(4, "l", None).is_ok());
        // A block whose first row is bad, after others: found from the
        // block's start.
        let mut late = Rows::new(3);
        for _ in 0..3 {
            late.push(&[1.0, 0.0, 0.0], 0.0, 1.0).unwrap();
        }
        late.push_many_with(2, 0..2, |k, a| {
            a[1] = if k == 0 { f64::INFINITY } else { 1.0 };
            (0.0, 1.0)
        });
        let e = late.validate_range(3, "l", None).unwrap_err().to_string();
        assert!(e.contains("row 3") && e.contains("coefficient 1 is inf"), "{e}");
    }

    #[test]
    fn wrong_length_is_an_error() {
        let mut rows = Rows::new(3);
        assert!(rows.push(&[1.0, 2.0], 0.0, 0.0).is_err());
        assert!(rows.is_empty());
    }
}
