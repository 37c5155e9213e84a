//! The working set's factorisation `Qᵀ W = [R; 0]` (`W`: the working rows'
//! projections onto the free directions as the columns of a `p × h`
//! matrix), kept up to date as rows join and leave instead of factored
//! anew: a joining row appends one Householder reflector; a leaving row's
//! column is deleted from `R`, and Givens rotations of neighbouring rows
//! make `R` triangular again. `Qᵀ` is the product of these
//! transformations in the order they were made, so a product `Qᵀ u`
//! cached after the first `k` of them is brought up to date by applying
//! the rest.

use super::super::dense::{apply_reflector, householder, norm};

/// One orthogonal transformation of `Qᵀ`.
#[derive(Clone, Copy, Debug)]
enum Op {
    /// `I − τ v vᵀ` on the entries from `first` on, `v = (1, tail)` with
    /// the tail at `at` in [`WorkingQr::tails`].
    Reflector { first: usize, at: usize, tau: f64 },
    /// `[c s; −s c]` on the entries `i`, `i + 1`.
    Rotation { i: usize, c: f64, s: f64 },
}

/// `Qᵀ W = [R; 0]`, updated by appending and deleting columns of `W`.
#[derive(Clone, Debug, Default)]
pub(super) struct WorkingQr {
    p: usize,
    /// `R`, `h` columns of length `p` (column `j` holds `R[..=j, j]`, zeros
    /// below).
    r: Vec<f64>,
    /// Each column's norm `‖R[..=j, j]‖`, the norm of the working row's
    /// projection (the rotations that keep `R` triangular keep it).
    norms: Vec<f64>,
    h: usize,
    ops: Vec<Op>,
    reflectors: usize,
    tails: Vec<f64>,
    scratch: Vec<f64>,
}

impl WorkingQr {
    /// Empties it for columns of length `p`.
    pub(super) fn clear(&mut self, p: usize) {
        self.p = p;
        self.r.clear();
        self.norms.clear();
        self.h = 0;
        self.ops.clear();
        self.reflectors = 0;
        self.tails.clear();
    }

    /// Number of columns, `h`.
    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.h
    }

    /// Number of transformations made so far: a product that has seen
    /// them all is current.
    pub(super) fn ops(&self) -> usize {
        self.ops.len()
    }

    /// True if factoring the columns anew would make fewer
    /// transformations (rows have left, or reflectors of rows that left
    /// remain).
    pub(super) fn has_history(&self) -> bool {
        self.ops.len() > self.h
    }

    /// True if more than `factor` reflectors per column (per 4 columns, if
    /// fewer) have been made: those of rows that left are still applied
    /// with `Q`.
    pub(super) fn history_exceeds(&self, factor: usize) -> bool {
        self.reflectors > factor * self.h.max(4)
    }

    /// The largest ratio of a column's norm to its diagonal entry,
    /// `maxⱼ ‖R[..=j, j]‖ / |R[j, j]|` (1 without columns; at least 1): how
    /// nearly each working row lies in the span of the rows before it,
    /// whatever the rows' scales — an estimate of the condition of the
    /// working rows scaled to unit length. A row of the span keeps a part
    /// of about ε times it of its norm in the computed free directions.
    pub(super) fn dependence(&self) -> f64 {
        super::worst_dependence((0..self.h).map(|j| self.column_norm(j) / self.r(j, j).abs()))
    }

    /// `‖R[..=j, j]‖`: the norm of working row `j`'s projection, kept as
    /// columns join and leave.
    pub(super) fn column_norm(&self, j: usize) -> f64 {
        self.norms[j]
    }

    /// `R[i, j]`.
    pub(super) fn r(&self, i: usize, j: usize) -> f64 {
        self.r[j * self.p + i]
    }

    /// Appends the column `w` (length `p`) and returns the norm of its
    /// part outside the span of the columns before it (`|R[h, h]|`).
    pub(super) fn append(&mut self, w: &[f64]) -> f64 {
        let (p, h) = (self.p, self.h);
        let mut v = std::mem::take(&mut self.scratch);
        v.clear();
        v.extend_from_slice(&w[..p]);
        self.apply_qt_from(&mut v, 0);
        let outside = norm(&v[h..]);
        let tau = householder(&mut v[h..]);
        let at = self.tails.len();
        self.tails.extend_from_slice(&v[(h + 1).min(p)..]);
        self.ops.push(Op::Reflector { first: h, at, tau });
        self.reflectors += 1;
        v[(h + 1).min(p)..].iter_mut().for_each(|x| *x = 0.0);
        self.r.extend_from_slice(&v);
        self.norms.push(norm(&w[..p]));
        self.h += 1;
        self.scratch = v;
        outside
    }

    /// Undoes the last [`WorkingQr::append`], which must be the last
    /// transformation made.
    pub(super) fn pop(&mut self) {
        if let Some(Op::Reflector { at, .. }) = self.ops.last().copied() {
            self.ops.pop();
            self.reflectors -= 1;
            self.tails.truncate(at);
            self.h -= 1;
            self.r.truncate(self.h * self.p);
            self.norms.truncate(self.h);
        }
    }

    /// Deletes column `i`; rotations of rows `i..h` make `R` triangular
    /// again.
    pub(super) fn remove(&mut self, i: usize) {
        let (p, h) = (self.p, self.h);
        self.r.copy_within((i + 1) * p..h * p, i * p);
        self.norms.remove(i);
        self.r.truncate((h - 1) * p);
        self.h = h - 1;
        for j in i..h - 1 {
            let (a, b) = (self.r[j * p + j], self.r[j * p + j + 1]);
            if b == 0.0 {
                continue;
            }
            let d = (a * a + b * b).sqrt();
            let (c, s) = (a / d, b / d);
            for k in j..h - 1 {
                let (x, y) = (self.r[k * p + j], self.r[k * p + j + 1]);
                self.r[k * p + j] = c * x + s * y;
                self.r[k * p + j + 1] = c * y - s * x;
            }
            self.r[j * p + j + 1] = 0.0;
            self.ops.push(Op::Rotation { i: j, c, s });
        }
    }

    /// `y ← Qᵀ y` by the transformations from the `from`-th on (length
    /// `p`): brings a product that has seen the first `from` up to date.
    pub(super) fn apply_qt_from(&self, y: &mut [f64], from: usize) {
        let p = self.p;
        for op in &self.ops[from..] {
            match *op {
                Op::Reflector { first, at, tau } => {
                    apply_reflector(&self.tails[at..at + p - first - 1], tau, &mut y[first..p]);
                }
                Op::Rotation { i, c, s } => {
                    let (x, z) = (y[i], y[i + 1]);
                    y[i] = c * x + s * z;
                    y[i + 1] = c * z - s * x;
                }
            }
        }
    }

    /// `y ← Q y` (length `p`).
    pub(super) fn apply_q(&self, y: &mut [f64]) {
        let p = self.p;
        for op in self.ops.iter().rev() {
            match *op {
                Op::Reflector { first, at, tau } => {
                    apply_reflector(&self.tails[at..at + p - first - 1], tau, &mut y[first..p]);
                }
                Op::Rotation { i, c, s } => {
                    let (x, z) = (y[i], y[i + 1]);
                    y[i] = c * x - s * z;
                    y[i + 1] = s * x + c * z;
                }
            }
        }
    }

    /// Solves `R x = b` in place (length `h`).
    pub(super) fn solve_r(&self, b: &mut [f64]) {
        for i in (0..self.h).rev() {
            let mut s = b[i];
            for j in i + 1..self.h {
                s -= self.r(i, j) * b[j];
            }
            b[i] = s / self.r(i, i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::WorkingQr;

    fn column(seed: usize, p: usize) -> Vec<f64> {
        (0..p)
            .map(|j| ((seed * 31 + j * 7) as f64 * 0.37).sin() + if j == seed % p { 1.5 } else { 0.0 })
            .collect()
    }

    /// `Qᵀ w_j` equals column `j` of `R` with zeros below, for every
    /// column `w_j` kept; `Q Qᵀ y = y`.
    fn assert_factors(qr: &WorkingQr, cols: &[Vec<f64>]) {
        let p = qr.p;
        assert_eq!(qr.len(), cols.len());
        for (j, w) in cols.iter().enumerate() {
            let mut v = w.clone();
            qr.apply_qt_from(&mut v, 0);
            for i in 0..p {
                let want = if i <= j { qr.r(i, j) } else { 0.0 };
                assert!(
                    (v[i] - want).abs() < 1e-12,
                    "column {j}, row {i}: {} vs {want}",
                    v[i]
                );
            }
            // The kept column norm is the column's, and R's.
            let r_norm = (0..=j).map(|i| qr.r(i, j).powi(2)).sum::<f64>().sqrt();
            let w_norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((qr.column_norm(j) - w_norm).abs() < 1e-12 && (r_norm - w_norm).abs() < 1e-12);
        }
        let y = column(99, p);
        let mut z = y.clone();
        qr.apply_qt_from(&mut z, 0);
        qr.apply_q(&mut z);
        assert!(y.iter().zip(&z).all(|(a, b)| (a - b).abs() < 1e-13));
    }

    #[test]
    fn appending_and_deleting_columns_keeps_the_factorisation() {
        let p = 7;
        for removed in [vec![0], vec![2], vec![4], vec![1, 0], vec![3, 1, 1]] {
            let mut qr = WorkingQr::default();
            qr.clear(p);
            let mut cols: Vec<Vec<f64>> = (0..5).map(|s| column(s, p)).collect();
            for w in &cols {
                qr.append(w);
            }
            assert_factors(&qr, &cols);
            for &i in &removed {
                qr.remove(i);
                cols.remove(i);
                assert_factors(&qr, &cols);
            }
            // Columns appended after deletions, and one undone.
            for s in 10..12 {
                cols.push(column(s, p));
                qr.append(cols.last().unwrap());
            }
            assert_factors(&qr, &cols);
            qr.append(&column(20, p));
            qr.pop();
            assert_factors(&qr, &cols);
            // The diagonal is that of a factorisation anew, up to signs.
            let mut fresh = WorkingQr::default();
            fresh.clear(p);
            cols.iter().for_each(|w| {
                fresh.append(w);
            });
            for i in 0..cols.len() {
                assert!((qr.r(i, i).abs() - fresh.r(i, i).abs()).abs() < 1e-12);
            }
            assert!(qr.has_history() || removed.is_empty());
        }
    }

    #[test]
    fn a_product_brought_up_to_date_equals_one_made_anew() {
        let p = 6;
        let mut qr = WorkingQr::default();
        qr.clear(p);
        for s in 0..4 {
            qr.append(&column(s, p));
        }
        let u = column(50, p);
        let mut cached = u.clone();
        qr.apply_qt_from(&mut cached, 0);
        let seen = qr.ops();
        qr.remove(1);
        qr.append(&column(7, p));
        qr.apply_qt_from(&mut cached, seen);
        let mut anew = u.clone();
        qr.apply_qt_from(&mut anew, 0);
        assert!(cached.iter().zip(&anew).all(|(a, b)| (a - b).abs() < 1e-14));
    }

    #[test]
    fn solve_r_inverts_r() {
        let p = 5;
        let mut qr = WorkingQr::default();
        qr.clear(p);
        for s in 0..3 {
            qr.append(&column(s, p));
        }
        qr.remove(0);
        let x = [0.3, -1.2];
        let mut b: Vec<f64> = (0..2).map(|i| (i..2).map(|j| qr.r(i, j) * x[j]).sum()).collect();
        qr.solve_r(&mut b);
        assert!((b[0] - x[0]).abs() < 1e-13 && (b[1] - x[1]).abs() < 1e-13);
    }
}
