//! The serialisable problem: a stack of plain rows, as dumped from a control
//! cycle and replayed by the `solve_stack` example.
//!
//! JSON form (`lo`/`hi` may be `null` for an open side, `weights` may be
//! omitted; a row may carry `"weight"`, `"redundant": true` and
//! `"damping": true`, the last rows of a level only):
//!
//! ```text
//! {"n": 3,
//!  "weights": [1.0, 1.0, 2.0],
//!  "levels": [
//!    {"name": "limits", "rows": [{"a": [1, 0, 0], "lo": -1.0, "hi": 1.0}]},
//!    {"name": "task",   "rows": [{"a": [1, 1, 0], "lo": 2.0, "hi": 2.0}]}]}
//! ```

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::active_set::Workspace;
use super::dispatch::solve_levels;
use super::levels::LevelInput;
use super::rows::Rows;
use super::solution::{Solution, SolveOptions};
use crate::error::{Error, Result};

/// A whole stack of plain rows, highest priority first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// Number of variables (joint velocities).
    pub n: usize,
    /// Positive weight per variable for the final minimal-norm step
    /// `min Σ wᵢ q̇ᵢ²`; `None` means all ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    /// The levels, highest priority first.
    pub levels: Vec<ProblemLevel>,
}

/// One level of a [`Problem`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemLevel {
    /// Name used in reports and errors.
    pub name: String,
    /// The rows `lo ≤ a·q̇ ≤ hi`.
    pub rows: Vec<ProblemRow>,
}

/// One row `lo ≤ a·q̇ ≤ hi`; an open side is `None` (`null` in JSON). A
/// row may carry a `weight` > 0 (default 1): its level minimises
/// `Σ weight·v²` over its rows (the row is scaled by `√weight`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemRow {
    /// Coefficients, length `n`.
    pub a: Vec<f64>,
    /// Lower bound; `None` for `−∞`.
    pub lo: Option<f64>,
    /// Upper bound; `None` for `+∞`.
    pub hi: Option<f64>,
    /// Weight of the row's squared violation in its level (`None`: 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Marked redundant by its writer ([`Rows::mark_redundant`]): implied
    /// by the level's unmarked rows inside the joint speed limits. A dump
    /// of a stack keeps the marks, so that it replays the same solve; an
    /// equality is never redundant and its mark is ignored. The mark is
    /// trusted: on a row the others do not imply it can change the answer.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub redundant: bool,
    /// A damping row of its level ([`Stack::set_damping`](super::Stack::set_damping)):
    /// minimised with the level's other rows, not kept for the levels
    /// below, not counted in the level's slack. Only a level's last rows
    /// may be damping rows, and they are equalities.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub damping: bool,
}

impl ProblemRow {
    /// A row from bounds that use `±∞` for open sides.
    pub fn new(a: Vec<f64>, lo: f64, hi: f64) -> Self {
        ProblemRow {
            a,
            lo: (lo != f64::NEG_INFINITY).then_some(lo),
            hi: (hi != f64::INFINITY).then_some(hi),
            weight: None,
            redundant: false,
            damping: false,
        }
    }

    /// The same row with weight `weight` in its level.
    pub fn with_weight(mut self, weight: f64) -> Self {
        self.weight = Some(weight);
        self
    }

    /// The same row, marked redundant if `redundant` (see
    /// [`ProblemRow::redundant`]).
    pub fn with_redundant(mut self, redundant: bool) -> Self {
        self.redundant = redundant;
        self
    }

    /// The same row, a damping row if `damping` (see
    /// [`ProblemRow::damping`]).
    pub fn with_damping(mut self, damping: bool) -> Self {
        self.damping = damping;
        self
    }
    fn bounds(&self) -> (f64, f64) {
        (
            self.lo.unwrap_or(f64::NEG_INFINITY),
            self.hi.unwrap_or(f64::INFINITY),
        )
    }
}

impl Problem {
    /// Parses a problem from JSON text and validates it.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed JSON or a missing field; the errors of
    /// [`Problem::validate`].
    pub fn from_json(text: &str) -> Result<Problem> {
        let p: Problem = serde_json::from_str(text)?;
        p.validate()?;
        Ok(p)
    }

    /// Reads and validates a problem from a JSON file.
    ///
    /// # Errors
    /// [`Error::Io`] if the file cannot be read; otherwise as
    /// [`Problem::from_json`].
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Problem> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Problem::from_json(&text)
    }

    /// The problem as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a problem of plain numbers always serialises")
    }

    /// Checks dimensions, weights and every row.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `n == 0` or a bad weight,
    /// [`Error::DimensionMismatch`] for a weight vector of the wrong length,
    /// [`Error::InvalidRow`] naming the level and row of a bad row.
    pub fn validate(&self) -> Result<()> {
        self.validated_rows().map(|_| ())
    }

    /// Validates the problem and returns each level's rows.
    fn validated_rows(&self) -> Result<Vec<Rows>> {
        if self.n == 0 {
            return Err(Error::InvalidParameter {
                name: "n".into(),
                reason: "must be at least 1".into(),
            });
        }
        if let Some(w) = &self.weights {
            validate_weights(w, self.n)?;
        }
        let mut all = Vec::with_capacity(self.levels.len());
        for level in &self.levels {
            for (i, row) in level.rows.iter().enumerate() {
                if row.a.len() != self.n {
                    return Err(Error::InvalidRow {
                        level: level.name.clone(),
                        row: i,
                        reason: format!("has {} coefficients, expected n = {}", row.a.len(), self.n),
                    });
                }
                let after_damping = i > 0 && level.rows[i - 1].damping;
                let equality = row.lo.is_some() && row.lo == row.hi;
                if (after_damping && !row.damping) || (row.damping && !equality) {
                    return Err(Error::InvalidRow {
                        level: level.name.clone(),
                        row: i,
                        reason: "damping rows must be equalities, and the last rows of their level".into(),
                    });
                }
                if let Some(w) = row.weight
                    && !(w.is_finite() && w > 0.0)
                {
                    return Err(Error::InvalidRow {
                        level: level.name.clone(),
                        row: i,
                        reason: format!("weight must be finite and positive, got {w}"),
                    });
                }
            }
            let rows = self.level_rows(level);
            rows.validate(&level.name)?;
            all.push(rows);
        }
        Ok(all)
    }

    pub(crate) fn level_rows(&self, level: &ProblemLevel) -> Rows {
        let mut rows = Rows::with_capacity(self.n, level.rows.len());
        for row in &level.rows {
            let (lo, hi) = row.bounds();
            let copy = |a: &mut [f64]| {
                let k = a.len().min(row.a.len());
                a[..k].copy_from_slice(&row.a[..k]);
            };
            match row.damping {
                true => rows.push_damping_row(lo, copy),
                false => rows.push_with(lo, hi, copy),
            }
            let last = rows.len() - 1;
            if let Some(w) = row.weight.filter(|w| *w != 1.0 && w.is_finite() && *w > 0.0) {
                rows.scale(last..last + 1, w.sqrt());
            }
            if row.redundant {
                rows.mark_redundant(last);
            }
        }
        rows
    }

    /// Solves the problem: the answer of `docs/DESIGN.md#lexicographic`.
    /// Every solve starts cold: [`SolveOptions::warm_start`] is not used.
    ///
    /// # Errors
    /// As [`SolveOptions::validate`] and [`Problem::validate`].
    pub fn solve(&self, options: &SolveOptions) -> Result<Solution> {
        options.validate()?;
        let rows = self.validated_rows()?;
        let names: Vec<Arc<str>> = self.levels.iter().map(|l| Arc::from(l.name.as_str())).collect();
        let inputs: Vec<LevelInput<'_>> = names
            .iter()
            .zip(&rows)
            .map(|(name, rows)| LevelInput { name, rows })
            .collect();
        let ones;
        let weights = match &self.weights {
            Some(w) => w.as_slice(),
            None => {
                ones = vec![1.0; self.n];
                &ones
            }
        };
        // The solver's buffers are kept per thread from solve to solve; what
        // they held never changes an answer: every solve starts cold.
        let options = &SolveOptions {
            warm_start: false,
            ..options.clone()
        };
        thread_local! {
            static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::new(Workspace::new());
        }
        Ok(WORKSPACE.with(|ws| match ws.try_borrow_mut() {
            Ok(mut ws) => solve_levels(self.n, weights, &inputs, options, &mut ws),
            Err(_) => solve_levels(self.n, weights, &inputs, options, &mut Workspace::new()),
        }))
    }
}

/// Checks that `w` has length `n` and only finite positive entries.
pub(crate) fn validate_weights(w: &[f64], n: usize) -> Result<()> {
    if w.len() != n {
        return Err(Error::DimensionMismatch {
            what: "weights".into(),
            expected: n,
            got: w.len(),
        });
    }
    if let Some(i) = w.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::InvalidParameter {
            name: format!("weights[{i}]"),
            reason: format!("must be finite and positive, got {}", w[i]),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"{"n": 3,
     "weights": [1.0, 1.0, 2.0],
     "levels": [
       {"name": "limits", "rows": [{"a": [1, 0, 0], "lo": -1.0, "hi": 1.0}]},
       {"name": "task",   "rows": [{"a": [1, 1, 0], "lo": 2.0, "hi": 2.0}]}]}"#;

    #[test]
    fn the_documented_example_parses_and_round_trips() {
        let p = Problem::from_json(EXAMPLE).unwrap();
        assert_eq!(p.n, 3);
        assert_eq!(p.levels[1].rows[0].lo, Some(2.0));
        let again = Problem::from_json(&p.to_json()).unwrap();
        assert_eq!(p, again);
    }

    #[test]
    fn null_bounds_are_open_sides() {
        let p = Problem::from_json(r#"{"n":1,"levels":[{"name":"l","rows":[{"a":[1],"lo":null,"hi":2}]}]}"#)
            .unwrap();
        assert_eq!(p.levels[0].rows[0].bounds(), (f64::NEG_INFINITY, 2.0));
    }

    #[test]
    fn bad_problems_are_errors_naming_level_and_row() {
        let wrong_len = r#"{"n":2,"levels":[{"name":"task","rows":[{"a":[1,0],"lo":0,"hi":0},{"a":[1],"lo":0,"hi":0}]}]}"#;
        let e = Problem::from_json(wrong_len).unwrap_err().to_string();
        assert!(e.contains("level `task`, row 1"), "{e}");
        let lo_gt_hi = r#"{"n":1,"levels":[{"name":"t","rows":[{"a":[1],"lo":3,"hi":2}]}]}"#;
        assert!(
            Problem::from_json(lo_gt_hi)
                .unwrap_err()
                .to_string()
                .contains("exceeds")
        );
        let neg_weight = r#"{"n":1,"weights":[-1],"levels":[]}"#;
        assert!(
            Problem::from_json(neg_weight)
                .unwrap_err()
                .to_string()
                .contains("weights[0]")
        );
        let huge = r#"{"n":1,"levels":[{"name":"t","rows":[{"a":[1e999],"lo":0,"hi":0}]}]}"#;
        assert!(Problem::from_json(huge).is_err());
        assert!(Problem::from_json("{").is_err());
        assert!(Problem::from_json(r#"{"n":0,"levels":[]}"#).is_err());
    }
}
