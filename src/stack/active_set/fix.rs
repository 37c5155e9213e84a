//! Fixing a solved level for the levels below (`docs/DESIGN.md#pins`): its
//! rows pinned or kept as hard rows, the free directions the pins leave,
//! and the working set projected onto them.

use std::ops::Range;

use super::super::dense::{Qr, append_to_qr, householder, norm};
use super::super::levels::{LevelInput, PINNED_TOL};
use super::super::rows::{Rows, violation};
use super::hard::{CHUNK, FixedLevel, HardChunk, HardRow};
use super::{RANK_TOL, Workspace, independent_of_working};

impl Workspace {
    /// True if a row of the level not marked redundant is violated at q̇
    /// by more than the pinning tolerance (so the rows marked redundant
    /// must be taken in). `unmoved` as in [`Workspace::fix_level`].
    pub(super) fn unmet(&self, rows: &Rows, unmoved: bool) -> bool {
        rows.iter().enumerate().take(rows.kept()).any(|(i, row)| {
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
    pub(super) fn fix_level(
        &mut self,
        levels: &[LevelInput<'_>],
        level: usize,
        unmoved: bool,
        with_redundant: bool,
    ) {
        let n = self.n;
        let rows = levels[level].rows;
        let pinned_before = self.pins.count;
        let (lower, upper) = (rows.lower(), rows.upper());
        let (first_chunk, first_unheld) = (self.hard.chunks.len(), self.hard.unheld.len());
        // Rows become hard in chunks; `cols` gathers the columns the rows
        // of the chunk being filled span.
        let mut chunk_start = self.hard.rows.len();
        let mut cols = n..0;
        // Damping rows are the level's alone: not kept below.
        for i in 0..rows.kept() {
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
                // `norm` holds ‖a‖² and `clear` the margin to the nearer
                // bound until `close_chunk` takes the chunk's square roots
                // and quotients together.
                self.hard.rows.push(HardRow {
                    level: level as u32,
                    row: i as u32,
                    cols: (span.start as u32, span.end as u32),
                    lo,
                    hi,
                    norm: a_norm2,
                    in_work: false,
                    set_aside: false,
                    widened,
                });
                self.hard.clear.push((r - lo).min(hi - r).max(0.0));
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
        // Re-project the working set. A row is kept unless it depends on
        // the rows kept before it: the part of its projection outside
        // theirs — what the kept rows' Householder reflectors leave below
        // their count — is exactly its distance to their span. The kept
        // rows' reflectors are the working set's QR, factored as it goes.
        let p = self.pins.p;
        self.restore_set_aside();
        std::mem::swap(&mut self.work.rows, &mut self.work.old);
        self.work.rows.clear();
        self.work.proj.clear();
        self.work.qr.clear(p);
        self.work.epoch += 1;
        for i in 0..self.work.old.len() {
            let b = self.work.old[i];
            self.hard.rows[b.row].in_work = false;
            let kept = self.work.rows.len();
            if p == 0 || kept == p {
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
                self.hard.rows[b.row].cols(),
                &mut self.work.proj[start..start + p],
            );
            let full = norm(&self.work.proj[start..start + p]);
            let outside = self.work.qr.append(&self.work.proj[start..start + p]);
            if independent_of_working(outside, full, self.hard.rows[b.row].norm) {
                self.hard.rows[b.row].in_work = true;
                self.work.rows.push(b);
            } else {
                self.work.proj.truncate(start);
                self.work.qr.pop();
            }
        }
        self.work.factored = self.work.rows.len();
    }

    /// Makes the hard rows from `start` on a chunk; outside `cols` their
    /// coefficients are zero. They come with `norm` holding `‖a‖²` and
    /// `clear` their margin to the nearer bound; they leave with `‖a‖` and
    /// the path length up to which they stay inside.
    pub(super) fn close_chunk(&mut self, start: usize, cols: Range<usize>) {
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
        // Each row's norm, and its distance to the nearer of its planes
        // made a path length.
        let clear = &mut self.hard.clear[start..];
        for (h, c) in self.hard.rows[start..].iter_mut().zip(clear.iter_mut()) {
            h.norm = h.norm.sqrt();
            *c = *c / h.norm + moved;
        }
        self.hard.chunks.push(HardChunk {
            end,
            span,
            clear: clear.iter().copied().fold(f64::INFINITY, f64::min),
            widened: self.hard.rows[start..].iter().any(|h| h.widened),
        });
    }

    /// Adds the direction of `a` to the pinned ones if it is independent of
    /// them: one more Householder reflector in their QR.
    pub(super) fn add_pin(&mut self, a: &[f64], a_norm: f64) {
        let (n, k) = (self.n, self.pins.count);
        if k >= n {
            return;
        }
        self.step.tmp.clear();
        self.step.tmp.extend(a.iter().map(|v| v / a_norm));
        let col = append_to_qr(&mut self.pins.qr, &self.pins.tau, n, k, &self.step.tmp);
        // The part of the unit vector outside the pinned directions.
        if norm(&col[k..]) > RANK_TOL {
            self.pins.tau.push(householder(&mut col[k..]));
            self.pins.count += 1;
        } else {
            self.pins.qr.truncate(k * n);
        }
    }
}
