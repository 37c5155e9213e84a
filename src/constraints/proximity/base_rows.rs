//! Rows on points fixed on a planar base (a lidar's chassis points): kept
//! in the base's own frame over its three columns, pushed at the base's
//! present yaw, and marked redundant where their neighbours imply them.

use crate::stack::Rows;

use super::super::velocity_box::VelocityBox;

/// A row `a·q̇_base ≥ bound` on a point fixed on the base: its base columns
/// only, in the base's own frame — `a = (n_u, n_w, n·(ẑ × p))` with `n` and
/// `p` in base axes, for base velocities `(u, w, ψ̇)` along the base's axes.
/// None of it moves with the base; [`BaseRow::world`] turns it to the
/// columns (x, y, yaw) at base yaw `ψ`.
#[derive(Clone, Copy, Debug)]
pub(super) struct BaseRow {
    pub(super) a: [f64; 3],
    pub(super) bound: f64,
}

/// The x, y, yaw columns of base-axes entries `(u, w, ψ)` at base yaw
/// `(sin ψ, cos ψ)`.
pub(super) fn base_to_world([u, w, yaw]: [f64; 3], (s, c): (f64, f64)) -> [f64; 3] {
    [c * u - s * w, s * u + c * w, yaw]
}

impl BaseRow {
    /// The row's x, y, yaw columns at base yaw `(sin ψ, cos ψ)`.
    fn world(&self, sc: (f64, f64)) -> [f64; 3] {
        base_to_world(self.a, sc)
    }

    /// The base-axes entries of the world columns `a` at base yaw `(sin ψ,
    /// cos ψ)`.
    pub(super) fn from_world(a: [f64; 3], (s, c): (f64, f64), bound: f64) -> Self {
        BaseRow {
            a: [c * a[0] + s * a[1], -s * a[0] + c * a[1], a[2]],
            bound,
        }
    }
}

/// Pushes one sensor's rows on a point fixed on the base, in beam order,
/// with the base's columns starting at `base`, and marks redundant each row
/// implied by the last unmarked row before it and the row after it (see
/// [`implied`]); returns how many it marked. Every marked row rests on an
/// unmarked one before it and on a later one, so the implications end in
/// unmarked rows.
pub(super) fn push_base_rows(
    rows: &[BaseRow],
    marks: &mut Vec<bool>,
    speeds: &VelocityBox,
    base: usize,
    sc: (f64, f64),
    out: &mut Rows,
) -> usize {
    let mut kept: Option<usize> = None;
    let mut marked = 0;
    marks.clear();
    for (i, row) in rows.iter().enumerate() {
        let redundant = match (kept, rows.get(i + 1)) {
            (Some(j), Some(next)) => implied(row, &rows[j], next, speeds),
            _ => false,
        };
        marks.push(redundant);
        if redundant {
            marked += 1;
        } else {
            kept = Some(i);
        }
    }
    push_marked(rows, marks, base, sc, out);
    marked
}

/// Pushes `rows` at base yaw `sc` in one block, marking those `marks` says
/// are redundant. Without rows it pushes nothing (and needs no base
/// columns: a robot on a fixed base has none).
pub(super) fn push_marked(rows: &[BaseRow], marks: &[bool], base: usize, sc: (f64, f64), out: &mut Rows) {
    if rows.is_empty() {
        return;
    }
    let first = out.len();
    out.push_many_with(rows.len(), base..base + 3, |k, a| {
        a.copy_from_slice(&rows[k].world(sc));
        (rows[k].bound, f64::INFINITY)
    });
    for (k, _) in marks.iter().enumerate().filter(|(_, m)| **m) {
        out.mark_redundant(first + k);
    }
}

/// True if `row` holds wherever `p` and `q` hold inside the velocity limits:
/// with `λ, μ ≥ 0` and `r = a − λ a_p − μ a_q`,
///
/// ```text
/// a·q̇ = λ a_p·q̇ + μ a_q·q̇ + r·q̇ ≥ λ b_p + μ b_q − max r·q̇ ≥ b
/// ```
///
/// The multipliers are the least-squares fit of `a` by `a_p` and `a_q`, when
/// both are non-negative (rows of a surface seen by neighbouring beams are
/// nearly such combinations; along a straight edge facing a face of the
/// base exactly).
/// Rounding is allowed 1e-12 relative to the bound, below the solvers'
/// tolerances.
fn implied(row: &BaseRow, p: &BaseRow, q: &BaseRow, speeds: &VelocityBox) -> bool {
    let dot = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    // In the basis {a_p, u = a_q − a_p}, which stays well conditioned when
    // the two rows are nearly alike: a ≈ α a_p + β u, so λ = α − β, μ = β.
    let u = [0, 1, 2].map(|k| q.a[k] - p.a[k]);
    let (pp, pu, uu) = (dot(&p.a, &p.a), dot(&p.a, &u), dot(&u, &u));
    let (ap, au) = (dot(&row.a, &p.a), dot(&row.a, &u));
    let det = pp * uu - pu * pu;
    if det.is_nan() || det <= 1e-9 * pp * uu {
        return false;
    }
    let inv = 1.0 / det;
    let (alpha, beta) = ((ap * uu - au * pu) * inv, (au * pp - ap * pu) * inv);
    if alpha < beta || beta < 0.0 {
        return false;
    }
    let r = [0, 1, 2].map(|k| row.a[k] - alpha * p.a[k] - beta * u[k]);
    let bound = alpha * p.bound + beta * (q.bound - p.bound);
    speeds
        .max_rate_of_base(r, (0.0, 1.0))
        .is_some_and(|rate| bound - rate >= row.bound - 1e-12 * (1.0 + row.bound.abs()))
}
