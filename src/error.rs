//! The crate's one error type.
//!
//! Bad input from outside (a URDF, a JSON problem, a sensor reading, a wrong
//! dimension passed to a public function) is reported as an [`Error`], never
//! as a panic. Panics are kept for broken internal invariants.

use std::path::PathBuf;

/// Everything that can go wrong in `taskstack`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A row of a level is malformed (wrong length, `lo > hi`, non-finite
    /// coefficient or bound).
    #[error("level `{level}`, row {row}: {reason}")]
    InvalidRow {
        /// Name of the level holding the row.
        level: String,
        /// Index of the row inside its level (0-based).
        row: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A vector or matrix passed in has the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// What was passed.
        what: String,
        /// The length that was expected.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// A parameter is out of its valid range (raised at construction).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Name of the parameter.
        name: String,
        /// Why it is invalid.
        reason: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where the value was found.
        what: String,
    },
    /// A link, joint or frame name that the model does not have.
    #[error("unknown {kind} `{name}`; available: {available}")]
    UnknownFrame {
        /// "link", "joint" or "frame".
        kind: &'static str,
        /// The name that was asked for.
        name: String,
        /// Similar names first, then the others (possibly shortened).
        available: String,
    },
    /// The URDF text could not be parsed.
    #[error("URDF could not be read: {0}")]
    Urdf(String),
    /// The URDF parsed but describes something this crate cannot model.
    #[error("invalid URDF: {reason}")]
    InvalidUrdf {
        /// What is wrong.
        reason: String,
    },
    /// A serialised problem could not be parsed.
    #[error("malformed problem: {0}")]
    Json(#[from] serde_json::Error),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A worker thread panicked, so its result is missing (a bug, reported
    /// rather than propagated as a panic).
    #[error("a worker thread panicked: {what}")]
    WorkerPanicked {
        /// What was lost.
        what: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Returns `Err(NonFinite)` naming `what` if any value is NaN or infinite.
pub(crate) fn ensure_finite(values: &[f64], what: impl FnOnce() -> String) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: what() })
    }
}

/// Lists `available` with the names most similar to `name` first, for
/// [`Error::UnknownFrame`] messages.
pub(crate) fn suggest<'a>(name: &str, available: impl IntoIterator<Item = &'a str>) -> String {
    let lower: Vec<char> = name.to_ascii_lowercase().chars().collect();
    let mut scored: Vec<(usize, &str)> = available
        .into_iter()
        .map(|a| {
            let other: Vec<char> = a.to_ascii_lowercase().chars().collect();
            (edit_distance(&lower, &other), a)
        })
        .collect();
    scored.sort();
    let shown: Vec<&str> = scored.iter().take(12).map(|(_, a)| *a).collect();
    let mut out = shown.join(", ");
    if scored.len() > shown.len() {
        out.push_str(&format!(", … ({} in all)", scored.len()));
    }
    if out.is_empty() {
        out.push_str("(none)");
    }
    out
}

/// The edit distance between `a` and `b`, counting a swap of two
/// neighbouring letters as one edit (optimal string alignment).
pub(crate) fn edit_distance<T: PartialEq>(a: &[T], b: &[T]) -> usize {
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=m {
        d[0][j] = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[n][m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_put_the_closest_name_first() {
        let s = suggest("yumi_link_7", ["base_link", "yumi_link_7_r", "yumi_body"]);
        assert!(s.starts_with("yumi_link_7_r"), "{s}");
    }

    #[test]
    fn non_finite_values_are_reported() {
        assert!(ensure_finite(&[1.0, 2.0], || "x".into()).is_ok());
        let e = ensure_finite(&[1.0, f64::NAN], || "x".into()).unwrap_err();
        assert_eq!(e.to_string(), "non-finite value in x");
    }
}
