//! The slack report of a solve (`docs/DESIGN.md#report`).

use super::super::levels::LevelInput;
use super::super::rows::{Rows, violation};
use super::super::solution::LevelReport;
use super::Workspace;

impl Workspace {
    /// Each level's [`LevelReport::slack_norm`] at the answer: the norm of
    /// its rows' violations. A hard row whose distance to its bounds, less
    /// the path q̇ has moved since it was last evaluated, is still positive
    /// holds without a product. Rows marked redundant hold by their
    /// contract (see [`Rows`]) when the top level and the level's other
    /// rows all hold; otherwise they are evaluated too.
    pub(super) fn slack_norms(&self, levels: &[LevelInput<'_>], reports: &mut [LevelReport]) {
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
                if !chunk.widened && chunk.clear > moved {
                    continue;
                }
                for (h, clear) in self.hard.rows[range.clone()].iter().zip(&self.hard.clear[range]) {
                    if !(h.widened || h.in_work) && *clear > moved {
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
