//! Small dense linear algebra for the active-set solver: Householder QR
//! (with optional column pivoting), minimal-norm least squares through a
//! complete orthogonal decomposition, and dot products.
//!
//! Matrices are column-major with the leading dimension equal to the number
//! of rows. Every routine works in caller-provided buffers and allocates
//! nothing.

/// `a·b` with four independent accumulators (the sum is not reordered
/// inside one accumulator, so this is as accurate as the naive loop).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (a[..n].chunks_exact(4), b[..n].chunks_exact(4));
    let tail = a
        .remainder()
        .iter()
        .zip(b.remainder())
        .fold(0.0, |t, (a, b)| t + a * b);
    let mut s = [0.0f64; 4];
    for (a, b) in a.zip(b) {
        s[0] += a[0] * b[0];
        s[1] += a[1] * b[1];
        s[2] += a[2] * b[2];
        s[3] += a[3] * b[3];
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// `(a·x, a·y)` in one pass, each summed exactly as [`dot`] sums it.
#[inline]
pub(crate) fn dot2(a: &[f64], x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = a.len().min(x.len()).min(y.len());
    let (a, x, y) = (&a[..n], &x[..n], &y[..n]);
    let split = n - n % 4;
    let (mut s, mut t) = ([0.0f64; 4], [0.0f64; 4]);
    for ((a, x), y) in a[..split]
        .chunks_exact(4)
        .zip(x[..split].chunks_exact(4))
        .zip(y[..split].chunks_exact(4))
    {
        for k in 0..4 {
            s[k] += a[k] * x[k];
            t[k] += a[k] * y[k];
        }
    }
    let (mut ts, mut tt) = (0.0, 0.0);
    for i in split..n {
        ts += a[i] * x[i];
        tt += a[i] * y[i];
    }
    (
        (s[0] + s[1]) + (s[2] + s[3]) + ts,
        (t[0] + t[1]) + (t[2] + t[3]) + tt,
    )
}

/// `‖a‖₂`.
#[inline]
pub(crate) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Builds the Householder reflector `I − τ v vᵀ` (with `v[0] = 1`) that maps
/// `x` to `(β, 0, …, 0)`. Overwrites `x[1..]` with `v[1..]` and `x[0]` with
/// `β`; returns `τ` (0 when `x` is already of that form).
pub(crate) fn householder(x: &mut [f64]) -> f64 {
    let alpha = x[0];
    let tail = dot(&x[1..], &x[1..]);
    if tail == 0.0 {
        return 0.0;
    }
    let norm = (alpha * alpha + tail).sqrt();
    let beta = if alpha >= 0.0 { -norm } else { norm };
    let scale = 1.0 / (alpha - beta);
    x[1..].iter_mut().for_each(|v| *v *= scale);
    x[0] = beta;
    (beta - alpha) / beta
}

/// Applies the reflector stored in column `j` of the QR factor `a`
/// (`m` rows, `v` below the diagonal) to the vector `y[j..m]`.
#[inline(always)]
pub(crate) fn apply_reflector(v_tail: &[f64], tau: f64, y: &mut [f64]) {
    if tau == 0.0 {
        return;
    }
    let Some((y0, rest)) = y.split_first_mut() else {
        return;
    };
    // Equal lengths from here on, so the loops need no bounds checks.
    let n = v_tail.len().min(rest.len());
    let (v, rest) = (&v_tail[..n], &mut rest[..n]);
    let s = (*y0 + dot(v, rest)) * tau;
    *y0 -= s;
    rest.iter_mut().zip(v).for_each(|(y, v)| *y -= s * v);
}

/// A Householder QR factorisation `A Π = Q R` held in place.
pub(crate) struct Qr<'a> {
    /// The factor: `R` on and above the diagonal, reflectors below.
    pub a: &'a [f64],
    /// Rows.
    pub m: usize,
    /// Reflector scalars (one per factored column).
    pub tau: &'a [f64],
}

/// A downdated squared column norm below this fraction of its last exact
/// value is computed again from the column (its relative error is then at
/// most about `ε / NORM_RECOMPUTE`).
const NORM_RECOMPUTE: f64 = 1e-6;

/// Factorises the `m × c` column-major matrix `a` in place. With `perm`,
/// columns are pivoted by largest remaining norm and the factorisation stops
/// once every remaining column has norm `≤ tol` (absolute): the returned rank
/// is then the number of kept columns and `perm[j]` the original index of
/// column `j`; `col_norms` (length `2c`) is scratch for the norms. Without
/// pivoting `col_norms` is not used, and the rank is `min(m, c)`, reduced
/// to the first `j` whose diagonal falls to `≤ tol`.
pub(crate) fn qr_in_place(
    a: &mut [f64],
    m: usize,
    c: usize,
    tau: &mut [f64],
    mut perm: Option<&mut [usize]>,
    col_norms: &mut [f64],
    tol: f64,
) -> usize {
    let steps = m.min(c);
    if let Some(p) = perm.as_deref_mut() {
        for (j, v) in p.iter_mut().enumerate().take(c) {
            *v = j;
        }
        // Squared norms below the current row, and each one's value when
        // it was last computed from the column itself.
        let (now, exact) = col_norms[..2 * c].split_at_mut(c);
        for j in 0..c {
            now[j] = dot(&a[j * m..(j + 1) * m], &a[j * m..(j + 1) * m]);
            exact[j] = now[j];
        }
    }
    let mut rank = steps;
    for j in 0..steps {
        if let Some(p) = perm.as_deref_mut() {
            // Column of largest remaining norm. The norms are downdated by
            // the row just factored, and computed again from the column once
            // they have fallen far below their last computed value (where
            // the difference would have lost its accuracy).
            let (now, exact) = col_norms[..2 * c].split_at_mut(c);
            let mut best = j;
            let mut best_norm = -1.0;
            for k in j..c {
                let mut s = now[k];
                if j > 0 {
                    let r = a[k * m + j - 1];
                    s -= r * r;
                    if s <= NORM_RECOMPUTE * exact[k] {
                        let col = &a[k * m + j..(k + 1) * m];
                        s = dot(col, col);
                        exact[k] = s;
                    }
                    now[k] = s;
                }
                if s > best_norm {
                    best_norm = s;
                    best = k;
                }
            }
            if best_norm.sqrt() <= tol {
                rank = j;
                break;
            }
            if best != j {
                for i in 0..m {
                    a.swap(j * m + i, best * m + i);
                }
                p.swap(j, best);
                now.swap(j, best);
                exact.swap(j, best);
            }
        }
        let (left, right) = a.split_at_mut((j + 1) * m);
        let col = &mut left[j * m + j..(j + 1) * m];
        tau[j] = householder(col);
        if perm.is_none() && col[0].abs() <= tol {
            rank = j;
            // Finish nothing more: callers only use the leading `rank`.
            break;
        }
        let (v_tail, t) = (&col[1..], tau[j]);
        for later in right[..(c - j - 1) * m].chunks_exact_mut(m) {
            apply_reflector(v_tail, t, &mut later[j..]);
        }
    }
    rank
}

impl Qr<'_> {
    /// `y ← Qᵀ y` (length `m`), using the first `k` reflectors.
    pub fn apply_qt(&self, y: &mut [f64], k: usize) {
        self.apply_qt_range(y, 0..k);
    }
    /// `y ← H_{to−1} ⋯ H_from y` (length `m`): the reflectors `from..to` of
    /// `Qᵀ`, so that reflectors appended to a factorisation can be applied
    /// to a vector that has seen the earlier ones.
    pub fn apply_qt_range(&self, y: &mut [f64], reflectors: std::ops::Range<usize>) {
        let m = self.m;
        let y = &mut y[..m];
        for j in reflectors {
            let col = &self.a[j * m..(j + 1) * m];
            apply_reflector(&col[j + 1..], self.tau[j], &mut y[j..]);
        }
    }
    /// `y ← Q y` (length `m`), using the first `k` reflectors.
    pub fn apply_q(&self, y: &mut [f64], k: usize) {
        let m = self.m;
        let y = &mut y[..m];
        for j in (0..k).rev() {
            let col = &self.a[j * m..(j + 1) * m];
            apply_reflector(&col[j + 1..], self.tau[j], &mut y[j..]);
        }
    }
    /// `R[i, j]`.
    #[inline]
    pub fn r(&self, i: usize, j: usize) -> f64 {
        self.a[j * self.m + i]
    }
    /// Solves `R[..k, ..k]ᵀ x = b[..k]` into `x` (forward substitution).
    pub fn solve_rt(&self, b: &[f64], x: &mut [f64], k: usize) {
        for i in 0..k {
            let mut v = b[i];
            for j in 0..i {
                v -= self.r(j, i) * x[j];
            }
            x[i] = v / self.r(i, i);
        }
    }
    /// Writes `R`'s first `k` rows over its first `cols` columns, transposed,
    /// into `w` (`cols × k`, column-major: column `i` is row `i`, zero above
    /// the diagonal) and factors it in place (unpivoted QR, scalars in
    /// `tau`).
    fn factor_transposed(
        &self,
        k: usize,
        cols: usize,
        w: &mut Vec<f64>,
        tau: &mut Vec<f64>,
        norms: &mut Vec<f64>,
    ) {
        w.clear();
        w.resize(cols * k, 0.0);
        for i in 0..k {
            for j in i..cols {
                w[i * cols + j] = self.r(i, j);
            }
        }
        tau.resize(k, 0.0);
        norms.resize(k, 0.0);
        qr_in_place(w, cols, k, tau, None, norms, 0.0);
    }
    /// Solves `R[..k, ..k] x = b[..k]` in place (back substitution).
    pub fn solve_r(&self, b: &mut [f64], k: usize) {
        for i in (0..k).rev() {
            let mut s = b[i];
            for j in i + 1..k {
                s -= self.r(i, j) * b[j];
            }
            b[i] = s / self.r(i, i);
        }
    }
}

/// Appends the column `values` (length `m`) to the Householder QR held in
/// `qr` with its first `k` reflectors (`tau`), applying those reflectors to
/// it, and returns it: its part from row `k` on is what lies outside the
/// span of the columns before it (the caller adds its reflector, or
/// truncates `qr` back to `k · m` to drop it).
pub(crate) fn append_to_qr<'a>(
    qr: &'a mut Vec<f64>,
    tau: &[f64],
    m: usize,
    k: usize,
    values: &[f64],
) -> &'a mut [f64] {
    qr.truncate(k * m);
    qr.extend_from_slice(values);
    let (done, col) = qr.split_at_mut(k * m);
    Qr { a: done, m, tau }.apply_qt(col, k);
    col
}

/// Scratch buffers for [`min_norm_least_squares`].
#[derive(Default)]
pub(crate) struct LsScratch {
    tau: Vec<f64>,
    perm: Vec<usize>,
    norms: Vec<f64>,
    rhs: Vec<f64>,
    w: Vec<f64>,
    tau2: Vec<f64>,
    norms2: Vec<f64>,
    sol: Vec<f64>,
}

/// The minimal-norm minimiser `z` of `‖B z − b‖₂` for the `s × r`
/// column-major `b_mat` (overwritten), written to `z` (length `r`). Columns
/// of the pivoted QR whose remaining norm is `≤ tol` (absolute: the caller
/// knows the scale of the rows before any projection) are treated as
/// dependent. Returns the numerical rank.
pub(crate) fn min_norm_least_squares(
    b_mat: &mut [f64],
    s: usize,
    r: usize,
    b: &[f64],
    z: &mut [f64],
    tol: f64,
    ws: &mut LsScratch,
) -> usize {
    z[..r].iter_mut().for_each(|v| *v = 0.0);
    if s == 0 || r == 0 {
        return 0;
    }
    let steps = s.min(r);
    ws.tau.resize(steps.max(1), 0.0);
    ws.perm.resize(r, 0);
    ws.norms.resize(2 * r, 0.0);
    let rank = qr_in_place(b_mat, s, r, &mut ws.tau, Some(&mut ws.perm), &mut ws.norms, tol);
    if rank == 0 {
        return 0;
    }
    let qr = Qr {
        a: b_mat,
        m: s,
        tau: &ws.tau,
    };
    ws.rhs.clear();
    ws.rhs.extend_from_slice(&b[..s]);
    qr.apply_qt(&mut ws.rhs, rank);
    ws.sol.clear();
    ws.sol.resize(r, 0.0);
    if rank == r {
        ws.sol[..r].copy_from_slice(&ws.rhs[..r]);
        qr.solve_r(&mut ws.sol, r);
    } else {
        // Complete orthogonal decomposition: [R11 R12]ᵀ = Q₂ T, so the
        // minimal-norm w with [R11 R12] w = c is Q₂ [T⁻ᵀ c; 0].
        let k = rank;
        qr.factor_transposed(k, r, &mut ws.w, &mut ws.tau2, &mut ws.norms2);
        let t = Qr {
            a: &ws.w,
            m: r,
            tau: &ws.tau2,
        };
        t.solve_rt(&ws.rhs, &mut ws.sol, k);
        t.apply_q(&mut ws.sol, k);
    }
    for j in 0..r {
        z[ws.perm[j]] = ws.sol[j];
    }
    rank
}

/// The same minimiser as [`min_norm_least_squares`], given `Bᵀ` instead:
/// `bt` is `r × s` column-major (column `i` is row `i` of `B`, overwritten),
/// which is the cheaper form when `B` has fewer rows than columns. The
/// pivoted QR `Bᵀ Π = Q₁ R` (rank `k`, rows whose remaining norm is `≤ tol`
/// dropped) gives `B = Π Rᵀ Q₁ᵀ`, so `z = Q₁ w` with `w` the least-squares
/// solution of `Rᵀ w = Πᵀ b` (`s × k`, full column rank): a forward
/// substitution when `k = s`, one more QR otherwise. Returns `k`.
pub(crate) fn min_norm_least_squares_by_rows(
    bt: &mut [f64],
    r: usize,
    s: usize,
    b: &[f64],
    z: &mut [f64],
    tol: f64,
    ws: &mut LsScratch,
) -> usize {
    z[..r].iter_mut().for_each(|v| *v = 0.0);
    if s == 0 || r == 0 {
        return 0;
    }
    ws.tau.resize(s.min(r).max(1), 0.0);
    ws.perm.resize(s, 0);
    ws.norms.resize(2 * s, 0.0);
    let k = qr_in_place(bt, r, s, &mut ws.tau, Some(&mut ws.perm), &mut ws.norms, tol);
    if k == 0 {
        return 0;
    }
    let qr = Qr {
        a: bt,
        m: r,
        tau: &ws.tau,
    };
    ws.rhs.clear();
    ws.rhs.extend(ws.perm[..s].iter().map(|&i| b[i]));
    ws.sol.clear();
    ws.sol.resize(r, 0.0);
    if k == s {
        // Rᵀ is lower triangular: forward substitution.
        qr.solve_rt(&ws.rhs, &mut ws.sol, k);
    } else {
        // Rᵀ (s × k), full column rank: its least-squares solution.
        qr.factor_transposed(k, s, &mut ws.w, &mut ws.tau2, &mut ws.norms2);
        let l = Qr {
            a: &ws.w,
            m: s,
            tau: &ws.tau2,
        };
        l.apply_qt(&mut ws.rhs, k);
        l.solve_r(&mut ws.rhs, k);
        ws.sol[..k].copy_from_slice(&ws.rhs[..k]);
    }
    qr.apply_q(&mut ws.sol, k);
    z[..r].copy_from_slice(&ws.sol[..r]);
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matvec(a: &[f64], m: usize, c: usize, x: &[f64]) -> Vec<f64> {
        (0..m)
            .map(|i| (0..c).map(|j| a[j * m + i] * x[j]).sum())
            .collect()
    }

    #[test]
    fn full_rank_least_squares_matches_the_normal_equations() {
        // 4×2: columns (1,1,1,1) and (0,1,2,3); fit b = (1,2,2,4).
        let a = vec![1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 2.0, 3.0];
        let b = [1.0, 2.0, 2.0, 4.0];
        let mut m = a.clone();
        let mut z = [0.0; 2];
        let rank = min_norm_least_squares(&mut m, 4, 2, &b, &mut z, 1e-12, &mut LsScratch::default());
        assert_eq!(rank, 2);
        // Normal equations: [4 6; 6 14] z = [9; 18].
        let det = 4.0 * 14.0 - 36.0;
        let z0 = (14.0 * 9.0 - 6.0 * 18.0) / det;
        let z1 = (4.0 * 18.0 - 6.0 * 9.0) / det;
        assert!((z[0] - z0).abs() < 1e-14 && (z[1] - z1).abs() < 1e-14, "{z:?}");
    }

    #[test]
    fn rank_deficient_least_squares_gives_the_minimal_norm_solution() {
        // Two equal columns: x + y = 2 (twice) → minimal norm (1, 1); a zero
        // third column gets 0.
        let a = vec![1.0, 1.0, 1.0, 1.0, 0.0, 0.0];
        let b = [2.0, 2.0];
        let mut m = a.clone();
        let mut z = [9.0; 3];
        let rank = min_norm_least_squares(&mut m, 2, 3, &b, &mut z, 1e-12, &mut LsScratch::default());
        assert_eq!(rank, 1);
        assert!(
            (z[0] - 1.0).abs() < 1e-14 && (z[1] - 1.0).abs() < 1e-14 && z[2] == 0.0,
            "{z:?}"
        );
        let r = matvec(&a, 2, 3, &z);
        assert!((r[0] - 2.0).abs() < 1e-14);
    }

    /// `B` (`s × r`, column-major) with entries from a fixed sequence, its
    /// rows from `base` rows combined (so of rank `base`).
    fn low_rank(s: usize, r: usize, base: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let basis: Vec<f64> = (0..base * r).map(|_| next()).collect();
        let mix: Vec<f64> = (0..s * base).map(|_| next()).collect();
        let mut b = vec![0.0; s * r];
        for i in 0..s {
            for j in 0..r {
                b[j * s + i] = (0..base).map(|t| mix[i * base + t] * basis[t * r + j]).sum();
            }
        }
        b
    }

    #[test]
    fn least_squares_by_rows_is_the_minimal_norm_solution_of_the_column_form() {
        // Underdetermined shapes, full row rank and rank deficient: both
        // forms give the same z, which solves the normal equations BᵀB z =
        // Bᵀb and lies in the row space of B (the minimal-norm one).
        for (s, r, base, seed) in [
            (3, 7, 3, 1),
            (5, 12, 5, 2),
            (6, 17, 4, 3),
            (4, 9, 1, 4),
            (1, 5, 1, 5),
        ] {
            let b = low_rank(s, r, base, seed);
            let rhs: Vec<f64> = (0..s).map(|i| (i as f64 * 0.7 - 1.1).sin()).collect();
            let mut by_cols = b.clone();
            let mut z_cols = vec![0.0; r];
            let k_cols = min_norm_least_squares(
                &mut by_cols,
                s,
                r,
                &rhs,
                &mut z_cols,
                1e-10,
                &mut LsScratch::default(),
            );
            let mut bt = vec![0.0; r * s];
            for i in 0..s {
                for j in 0..r {
                    bt[i * r + j] = b[j * s + i];
                }
            }
            let mut z = vec![9.0; r];
            let k =
                min_norm_least_squares_by_rows(&mut bt, r, s, &rhs, &mut z, 1e-10, &mut LsScratch::default());
            assert_eq!((k, k_cols), (base, base), "rank, shape {s}×{r}");
            for j in 0..r {
                assert!(
                    (z[j] - z_cols[j]).abs() < 1e-10,
                    "shape {s}×{r}: {z:?} vs {z_cols:?}"
                );
            }
            // Normal equations: Bᵀ(Bz − b) = 0.
            let res: Vec<f64> = matvec(&b, s, r, &z)
                .iter()
                .zip(&rhs)
                .map(|(a, b)| a - b)
                .collect();
            for j in 0..r {
                let g: f64 = (0..s).map(|i| b[j * s + i] * res[i]).sum();
                assert!(g.abs() < 1e-10, "gradient {g} in column {j}, shape {s}×{r}");
            }
            if base == s {
                assert!(
                    res.iter().all(|v| v.abs() < 1e-10),
                    "full row rank is solved exactly: {res:?}"
                );
            }
        }
    }

    #[test]
    fn qr_reflectors_reproduce_the_matrix() {
        let a = vec![2.0, -1.0, 0.5, 3.0, 1.0, 4.0, -2.0, 0.0, 1.0];
        let mut f = a.clone();
        let mut tau = [0.0; 3];
        let mut norms = [0.0; 3];
        let rank = qr_in_place(&mut f, 3, 3, &mut tau, None, &mut norms, 0.0);
        assert_eq!(rank, 3);
        let qr = Qr {
            a: &f,
            m: 3,
            tau: &tau,
        };
        for j in 0..3 {
            let mut col: Vec<f64> = (0..3).map(|i| if i <= j { qr.r(i, j) } else { 0.0 }).collect();
            qr.apply_q(&mut col, 3);
            for i in 0..3 {
                assert!((col[i] - a[j * 3 + i]).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn dot2_sums_each_product_as_dot_does() {
        for n in 0..13 {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos() / 7.0).collect();
            let y: Vec<f64> = (0..n).map(|i| 1.0 / (i as f64 + 0.3)).collect();
            assert_eq!(dot2(&a, &x, &y), (dot(&a, &x), dot(&a, &y)), "n = {n}");
        }
    }

    #[test]
    fn dot_handles_every_length() {
        for n in 0..11 {
            let a: Vec<f64> = (0..n).map(|i| i as f64 + 1.0).collect();
            let expect: f64 = a.iter().map(|v| v * v).sum();
            assert_eq!(dot(&a, &a), expect);
        }
    }
}
