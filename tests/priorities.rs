//! Property and known-answer tests of the lexicographic (strictly
//! prioritised) solver (`docs/DESIGN.md#lexicographic`).
//!
//! The reference is an independent brute-force solver for tiny problems
//! (module [`brute`]): every level is solved exactly by enumerating active
//! sets with dense linear algebra, then the minimal-norm step picks the
//! unique answer. It shares no code with the crate's solver.

use std::time::Instant;

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use taskstack::stack::{LevelStatus, Method, Problem, ProblemLevel, ProblemRow, Solution, SolveOptions};

const INF: f64 = f64::INFINITY;

// ---------------------------------------------------------------------------
// The brute-force reference solver.
// ---------------------------------------------------------------------------

mod brute {
    //! Exact lexicographic solve of a tiny stack by active-set enumeration.
    //!
    //! Level k minimises `f(x) = Σ v_i(x)²` over the polytope `P` left by the
    //! earlier levels: `fixed` equalities (earlier equality rows and earlier
    //! violated inequality rows, at their unique optimal values) and `bands`
    //! (earlier satisfied inequality rows, `lo ≤ a·x ≤ hi`). Among the
    //! minimisers it returns the one of least norm, x̂.
    //!
    //! Candidates: for every set `S` of linearly independent one-sided band
    //! constraints taken as equalities, and every "penalty pattern" (each
    //! level row either unpenalised, or penalised as `(a·x − lo)²`, or as
    //! `(a·x − hi)²`), the candidate is the least-norm minimiser of the
    //! penalised least squares over `{fixed, S}` as equalities.
    //!
    //! Why this is exact: take x̂, let `S` be (an independent basis of) the
    //! bands active at x̂, and penalise every row that is not strictly
    //! inside its bounds toward the side it is on or touches. Near x̂ on the
    //! affine set `V = {fixed, S}` the smooth penalised objective is ≥ the
    //! true one and equal at x̂, and every point of V near x̂ is in P; so x̂
    //! minimises the smooth objective on V, and — the minimisers near x̂
    //! being lexicographic optima too — x̂ is their least-norm point: x̂ is
    //! a candidate. Conversely every candidate that lies in P is scored
    //! with the *true* objective, so no candidate can beat the optimum.
    //! Hence: best true objective among feasible candidates, ties broken by
    //! norm, gives x̂. No multiplier signs are needed.
    //!
    //! Weights are handled by the change of variables `y = √w ∘ x`, which
    //! turns `Σ wᵢ xᵢ²` into `‖y‖²`.

    #[derive(Clone, Debug)]
    pub struct BRow {
        pub a: Vec<f64>,
        pub lo: f64,
        pub hi: f64,
    }

    pub struct Answer {
        /// The minimal-norm lexicographic optimum.
        pub x: Vec<f64>,
        /// Each level's optimal slack norm, as found when solving it.
        pub level_optimum: Vec<f64>,
    }

    pub fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    pub fn violation(r: f64, lo: f64, hi: f64) -> f64 {
        (lo - r).max(r - hi).max(0.0)
    }

    fn norm(a: &[f64]) -> f64 {
        dot(a, a).sqrt()
    }

    /// One-sided (Hestenes) Jacobi SVD of the `p × q` matrix with the given
    /// rows: returns the columns of `A·V` (mutually orthogonal, length p;
    /// their norms are the singular values) and the columns of V.
    fn jacobi_svd(rows: &[Vec<f64>], q: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let p = rows.len();
        let mut g: Vec<Vec<f64>> = (0..q).map(|j| (0..p).map(|i| rows[i][j]).collect()).collect();
        let mut v: Vec<Vec<f64>> = (0..q)
            .map(|j| (0..q).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        for _sweep in 0..80 {
            let mut rotated = false;
            for i in 0..q {
                for j in i + 1..q {
                    let alpha = dot(&g[i], &g[i]);
                    let beta = dot(&g[j], &g[j]);
                    let gamma = dot(&g[i], &g[j]);
                    if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
                        continue;
                    }
                    rotated = true;
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    for m in [&mut g, &mut v] {
                        for k in 0..m[i].len() {
                            let (xi, xj) = (m[i][k], m[j][k]);
                            m[i][k] = c * xi - s * xj;
                            m[j][k] = s * xi + c * xj;
                        }
                    }
                }
            }
            if !rotated {
                break;
            }
        }
        (g, v)
    }

    /// Singular values below this fraction of the largest (or of the scale
    /// given) count as zero.
    const RANK_RTOL: f64 = 1e-10;

    /// The least-norm least-squares solution of `A x ≈ b` and an
    /// orthonormal basis of the null space of A (`A` is `p × q`, by rows).
    /// Singular values below `RANK_RTOL` times the largest, or times
    /// `scale` (the size of the rows before a projection made them `A`: a
    /// row projected onto nothing but rounding is zero), count as zero.
    pub fn pinv_and_null(rows: &[Vec<f64>], q: usize, b: &[f64], scale: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
        let (g, v) = jacobi_svd(rows, q);
        let sigma: Vec<f64> = g.iter().map(|c| norm(c)).collect();
        let smax = sigma.iter().cloned().fold(0.0, f64::max);
        let tol = RANK_RTOL * smax.max(scale);
        let mut x = vec![0.0; q];
        let mut null = Vec::new();
        for j in 0..q {
            if smax > 0.0 && sigma[j] > tol {
                let coef = dot(&g[j], b) / (sigma[j] * sigma[j]);
                x.iter_mut().zip(&v[j]).for_each(|(xi, vi)| *xi += coef * vi);
            } else {
                null.push(v[j].clone());
            }
        }
        (x, null)
    }

    /// The component of `a` orthogonal to the orthonormal `basis`,
    /// normalised, if `a` is independent of it.
    fn new_direction(basis: &[Vec<f64>], a: &[f64]) -> Option<Vec<f64>> {
        let na = norm(a);
        if na == 0.0 {
            return None;
        }
        let mut r: Vec<f64> = a.to_vec();
        for _ in 0..2 {
            for e in basis {
                let d = dot(e, &r);
                r.iter_mut().zip(e).for_each(|(x, y)| *x -= d * y);
            }
        }
        let nr = norm(&r);
        (nr > 1e-8 * na).then(|| r.iter().map(|x| x / nr).collect())
    }

    struct Candidate {
        objective: f64,
        /// Each level row's signed residual `a·y − clamp(a·y, lo, hi)`.
        residuals: Vec<f64>,
        norm2: f64,
        y: Vec<f64>,
    }

    struct Polytope {
        /// `a·y = c`.
        fixed: Vec<(Vec<f64>, f64)>,
        /// `lo ≤ a·y ≤ hi`.
        bands: Vec<BRow>,
    }

    /// Feasibility tolerance of `a·y` against a bound `b`: relative to the
    /// bound and to the terms of the product, whose rounding is about ε
    /// times `Σ |aᵢ yᵢ|` (large where a tiny row fixes a large `y`).
    fn feas_tol(b: f64, a: &[f64], y: &[f64]) -> f64 {
        let terms: f64 = a.iter().zip(y).map(|(a, y)| (a * y).abs()).sum();
        1e-9 * (1.0 + b.abs() + terms)
    }

    impl Polytope {
        fn contains(&self, y: &[f64]) -> bool {
            self.fixed
                .iter()
                .all(|(a, c)| (dot(a, y) - c).abs() <= feas_tol(*c, a, y))
                && self.bands.iter().all(|r| {
                    let v = dot(&r.a, y);
                    v >= r.lo - feas_tol(r.lo, &r.a, y) && v <= r.hi + feas_tol(r.hi, &r.a, y)
                })
        }
    }

    /// The penalty targets a level row may take at a candidate: `None`
    /// (unpenalised, strictly inside), `Some(lo)`, `Some(hi)`.
    fn penalty_options(r: &BRow) -> Vec<Option<f64>> {
        let mut o = Vec::new();
        if r.lo != r.hi {
            o.push(None);
        }
        if r.lo.is_finite() {
            o.push(Some(r.lo));
        }
        if r.hi.is_finite() && r.hi != r.lo {
            o.push(Some(r.hi));
        }
        o
    }

    /// x̂ of one level (in scaled coordinates): the least-norm minimiser of
    /// `Σ v_i²` over the polytope. With no rows, the least-norm point of
    /// the polytope.
    fn solve_level(q: usize, poly: &Polytope, rows: &[BRow]) -> Vec<f64> {
        // One-sided band constraints that may be active: (band, a, value).
        let mut opts: Vec<(usize, &[f64], f64)> = Vec::new();
        for (i, b) in poly.bands.iter().enumerate() {
            if b.a.iter().all(|v| *v == 0.0) {
                continue;
            }
            if b.lo.is_finite() {
                opts.push((i, &b.a, b.lo));
            }
            if b.hi.is_finite() {
                opts.push((i, &b.a, b.hi));
            }
        }
        let options: Vec<Vec<Option<f64>>> = rows.iter().map(penalty_options).collect();
        let mut basis: Vec<Vec<f64>> = Vec::new();
        for (a, _) in &poly.fixed {
            if let Some(e) = new_direction(&basis, a) {
                basis.push(e);
            }
        }
        let mut found = Vec::new();
        let mut active = Vec::new();
        enumerate(
            q,
            poly,
            rows,
            &options,
            &opts,
            0,
            &mut basis,
            &mut active,
            &mut found,
        );
        let best = found
            .iter()
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
            .expect("brute force: no feasible candidate");
        // The minimisers of a level share their residuals (the objective
        // is strictly convex in them): a tie is a candidate with the best
        // one's residuals up to rounding. A nearly equal objective is not
        // enough — near the optimum it changes with the square of the
        // distance, and a candidate 1e-4 away can be within 1e-8 of it.
        let tied = |c: &Candidate| {
            c.residuals
                .iter()
                .zip(&best.residuals)
                .all(|(r, b)| (r - b).abs() <= 1e-9 * (1.0 + b.abs()))
        };
        found
            .iter()
            .filter(|c| tied(c))
            .min_by(|a, b| a.norm2.total_cmp(&b.norm2))
            .unwrap()
            .y
            .clone()
    }

    #[allow(clippy::too_many_arguments)]
    fn enumerate(
        q: usize,
        poly: &Polytope,
        rows: &[BRow],
        options: &[Vec<Option<f64>>],
        opts: &[(usize, &[f64], f64)],
        start: usize,
        basis: &mut Vec<Vec<f64>>,
        active: &mut Vec<usize>,
        found: &mut Vec<Candidate>,
    ) {
        visit(q, poly, rows, options, opts, active, found);
        if basis.len() >= q {
            return;
        }
        for i in start..opts.len() {
            if active.iter().any(|&j| opts[j].0 == opts[i].0) {
                continue; // the other side of the same band
            }
            if let Some(e) = new_direction(basis, opts[i].1) {
                basis.push(e);
                active.push(i);
                enumerate(q, poly, rows, options, opts, i + 1, basis, active, found);
                active.pop();
                basis.pop();
            }
        }
    }

    fn visit(
        q: usize,
        poly: &Polytope,
        rows: &[BRow],
        options: &[Vec<Option<f64>>],
        opts: &[(usize, &[f64], f64)],
        active: &[usize],
        found: &mut Vec<Candidate>,
    ) {
        let mut c_rows: Vec<Vec<f64>> = poly.fixed.iter().map(|(a, _)| a.clone()).collect();
        let mut d: Vec<f64> = poly.fixed.iter().map(|(_, c)| *c).collect();
        for &i in active {
            c_rows.push(opts[i].1.to_vec());
            d.push(opts[i].2);
        }
        let (y0, null) = pinv_and_null(&c_rows, q, &d, 0.0);
        let mut pattern = vec![0usize; rows.len()];
        loop {
            let mut b_rows = Vec::new();
            let mut t = Vec::new();
            for (k, r) in rows.iter().enumerate() {
                if let Some(target) = options[k][pattern[k]] {
                    b_rows.push(r.a.clone());
                    t.push(target);
                }
            }
            let y = if null.is_empty() || b_rows.is_empty() {
                y0.clone()
            } else {
                // y = y0 + N z, z the least-norm minimiser of ‖B N z − (t − B y0)‖.
                let m: Vec<Vec<f64>> = b_rows
                    .iter()
                    .map(|b| null.iter().map(|e| dot(b, e)).collect())
                    .collect();
                let r: Vec<f64> = b_rows.iter().zip(&t).map(|(b, ti)| ti - dot(b, &y0)).collect();
                let scale = b_rows.iter().map(|b| norm(b)).fold(0.0, f64::max);
                let (z, _) = pinv_and_null(&m, null.len(), &r, scale);
                let mut y = y0.clone();
                for (zj, e) in z.iter().zip(&null) {
                    y.iter_mut().zip(e).for_each(|(yi, ei)| *yi += zj * ei);
                }
                y
            };
            if poly.contains(&y) {
                let residuals: Vec<f64> = rows
                    .iter()
                    .map(|r| {
                        let v = dot(&r.a, &y);
                        v - v.clamp(r.lo, r.hi)
                    })
                    .collect();
                let objective = residuals.iter().map(|r| r * r).sum();
                found.push(Candidate {
                    objective,
                    residuals,
                    norm2: dot(&y, &y),
                    y,
                });
            }
            // Next penalty pattern (mixed-radix counter).
            let mut k = 0;
            loop {
                if k == rows.len() {
                    return;
                }
                pattern[k] += 1;
                if pattern[k] < options[k].len() {
                    break;
                }
                pattern[k] = 0;
                k += 1;
            }
        }
    }

    /// Solves the stack `levels` over `n` variables with weights `w`.
    pub fn solve(n: usize, w: &[f64], levels: &[Vec<BRow>]) -> Answer {
        let sw: Vec<f64> = w.iter().map(|v| v.sqrt()).collect();
        // a·x = (a / √w)·y.
        let scale = |r: &BRow| BRow {
            a: r.a.iter().zip(&sw).map(|(a, s)| a / s).collect(),
            lo: r.lo,
            hi: r.hi,
        };
        let mut poly = Polytope {
            fixed: Vec::new(),
            bands: Vec::new(),
        };
        let mut level_optimum = Vec::new();
        for level in levels {
            let rows: Vec<BRow> = level.iter().map(scale).collect();
            let y = solve_level(n, &poly, &rows);
            let v2: f64 = rows
                .iter()
                .map(|r| violation(dot(&r.a, &y), r.lo, r.hi).powi(2))
                .sum();
            level_optimum.push(v2.sqrt());
            for r in rows {
                if r.lo == f64::NEG_INFINITY && r.hi == f64::INFINITY {
                    continue;
                }
                let value = dot(&r.a, &y);
                if r.lo == r.hi || violation(value, r.lo, r.hi) > 1e-9 * (1.0 + value.abs()) {
                    poly.fixed.push((r.a, value));
                } else {
                    poly.bands.push(r);
                }
            }
        }
        // The final minimal-norm step over everything the levels fixed.
        let y = solve_level(n, &poly, &[]);
        Answer {
            x: y.iter().zip(&sw).map(|(y, s)| y / s).collect(),
            level_optimum,
        }
    }
}

// ---------------------------------------------------------------------------
// Helpers.
// ---------------------------------------------------------------------------

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5eed_7a5c),
        max_shrink_iters: 4000,
        ..Config::default()
    }
}

fn bounds(r: &ProblemRow) -> (f64, f64) {
    (r.lo.unwrap_or(-INF), r.hi.unwrap_or(INF))
}

fn row_violation(r: &ProblemRow, x: &[f64]) -> f64 {
    let (lo, hi) = bounds(r);
    brute::violation(brute::dot(&r.a, x), lo, hi)
}

fn violation_norm(rows: &[ProblemRow], x: &[f64]) -> f64 {
    rows.iter()
        .map(|r| row_violation(r, x).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn problem(n: usize, levels: Vec<Vec<ProblemRow>>) -> Problem {
    Problem {
        n,
        weights: None,
        levels: levels
            .into_iter()
            .enumerate()
            .map(|(i, rows)| ProblemLevel {
                name: format!("L{}", i + 1),
                rows,
            })
            .collect(),
    }
}

fn eq(a: &[f64], b: f64) -> ProblemRow {
    ProblemRow::new(a.to_vec(), b, b)
}

fn ineq(a: &[f64], lo: f64, hi: f64) -> ProblemRow {
    ProblemRow::new(a.to_vec(), lo, hi)
}

/// Solves with the default options; every level must have been solved by
/// the active-set solver, not by its Clarabel fallback (which would hide a
/// wrong active-set answer behind a right one).
fn solve(p: &Problem) -> Solution {
    let s = p.solve(&SolveOptions::default()).expect("a valid problem");
    assert!(
        s.levels.iter().all(|l| l.method == Method::ActiveSet),
        "solved by {:?}\nproblem: {}",
        s.levels.iter().map(|l| l.method).collect::<Vec<_>>(),
        json(p)
    );
    s
}

fn json(p: &Problem) -> String {
    serde_json::to_string(p).unwrap()
}

fn brute_solve(p: &Problem) -> brute::Answer {
    let w = p.weights.clone().unwrap_or_else(|| vec![1.0; p.n]);
    let levels: Vec<Vec<brute::BRow>> = p
        .levels
        .iter()
        .map(|l| {
            l.rows
                .iter()
                .map(|r| {
                    let (lo, hi) = bounds(r);
                    brute::BRow {
                        a: r.a.clone(),
                        lo,
                        hi,
                    }
                })
                .collect()
        })
        .collect();
    brute::solve(p.n, &w, &levels)
}

/// The magnitude of a problem's numbers at the points `xs`: 1 + the largest
/// finite bound and the largest row value `|a·x|`. The documented drift of
/// an earlier row is `δ·(1 + |r*|)` (δ = 1e-7), so slack tolerances are
/// `1e-6·scale`: ten times δ at the problem's own magnitude.
fn value_scale(p: &Problem, xs: &[&[f64]]) -> f64 {
    let mut m: f64 = 0.0;
    for r in p.levels.iter().flat_map(|l| &l.rows) {
        for b in [r.lo, r.hi].into_iter().flatten() {
            m = m.max(b.abs());
        }
        for x in xs {
            m = m.max(brute::dot(&r.a, x).abs());
        }
    }
    1.0 + m
}

/// `|a − b| ≤ abs + rel·|b|`.
fn close(a: f64, b: f64, abs: f64, rel: f64) -> bool {
    (a - b).abs() <= abs + rel * b.abs()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn assert_vec_close(actual: &[f64], expected: &[f64], tol: f64) {
    assert_eq!(actual.len(), expected.len());
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= tol,
            "component {i}: got {a}, expected {e} (all: {actual:?} vs {expected:?})"
        );
    }
}

fn slacks(s: &Solution) -> Vec<f64> {
    s.levels.iter().map(|l| l.slack_norm).collect()
}

// ---------------------------------------------------------------------------
// Strategies for random stacks.
// ---------------------------------------------------------------------------

/// A coefficient or bound in [-2, 2], a third of them integers (degeneracy).
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        2 => (-2i32..=2).prop_map(f64::from),
    ]
}

fn coefficients(n: usize) -> impl Strategy<Value = Vec<f64>> {
    vec(number(), n)
}

/// A row of one of the kinds: equality, `≥`, `≤`, two-sided, both open.
fn random_row(n: usize) -> impl Strategy<Value = ProblemRow> {
    (
        coefficients(n),
        0..20u8,
        number(),
        prop_oneof![2 => 0.0..2.0f64, 1 => (0..=2).prop_map(f64::from)],
    )
        .prop_map(|(a, kind, b, width)| match kind {
            0..=6 => ProblemRow::new(a, b, b),
            7..=10 => ProblemRow::new(a, b, INF),
            11..=14 => ProblemRow::new(a, -INF, b),
            15..=18 => ProblemRow::new(a, b, b + width),
            _ => ProblemRow::new(a, -INF, INF),
        })
}

/// A level of up to `max_rows` random rows, sometimes with a duplicated
/// row (same coefficients, same or other bounds) and an all-zero row.
fn random_level(n: usize, max_rows: usize) -> impl Strategy<Value = Vec<ProblemRow>> {
    (vec(random_row(n), 0..=max_rows), 0..8u8, 0..8u8, random_row(n)).prop_map(
        move |(mut rows, dup, zero, extra)| {
            if !rows.is_empty() && rows.len() < max_rows {
                match dup {
                    0 => rows.push(rows[0].clone()),
                    1 => rows.push(ProblemRow {
                        a: rows[0].a.clone(),
                        ..extra.clone()
                    }),
                    _ => {}
                }
            }
            if zero == 0 && rows.len() < max_rows {
                rows.push(ProblemRow {
                    a: vec![0.0; n],
                    ..extra
                });
            }
            rows
        },
    )
}

fn random_weights(n: usize) -> impl Strategy<Value = Option<Vec<f64>>> {
    proptest::option::weighted(0.3, vec(prop_oneof![0.5..3.0f64, Just(4.0)], n))
}

fn random_problem(max_n: usize, max_levels: usize, max_rows: usize) -> impl Strategy<Value = Problem> {
    (1..=max_n)
        .prop_flat_map(move |n| {
            (
                Just(n),
                vec(random_level(n, max_rows), 1..=max_levels),
                random_weights(n),
            )
        })
        .prop_map(|(n, levels, weights)| Problem {
            weights,
            ..problem(n, levels)
        })
}

/// A problem whose top level is satisfied by some `x0`, over random lower
/// levels.
fn feasible_top_problem() -> impl Strategy<Value = Problem> {
    (1..=8usize)
        .prop_flat_map(|n| {
            let margin = || prop_oneof![1 => Just(0.0), 2 => 0.0..1.0f64];
            let top_row = (coefficients(n), 0..4u8, margin(), margin());
            (
                Just(n),
                vec(number(), n),
                vec(top_row, 1..=6),
                vec(random_level(n, 4), 0..=3),
                random_weights(n),
            )
        })
        .prop_map(|(n, x0, top, rest, weights)| {
            let mut rows = Vec::new();
            for (a, kind, m1, m2) in top {
                let r = brute::dot(&a, &x0);
                rows.push(match kind {
                    0 => ProblemRow::new(a, r, r),
                    1 => ProblemRow::new(a, r - m1, INF),
                    2 => ProblemRow::new(a, -INF, r + m1),
                    _ => ProblemRow::new(a, r - m1, r + m2),
                });
            }
            let mut levels = vec![rows];
            levels.extend(rest);
            Problem {
                weights,
                ..problem(n, levels)
            }
        })
}

fn assert_complete(p: &Problem, s: &Solution) -> Result<(), TestCaseError> {
    prop_assert!(
        s.complete && s.all_solved(),
        "not completely solved: {:?}\nproblem: {}",
        s.levels.iter().map(|l| l.status).collect::<Vec<_>>(),
        json(p)
    );
    prop_assert!(s.qdot.iter().all(|v| v.is_finite()));
    Ok(())
}

// ---------------------------------------------------------------------------
// The brute force checked by itself.
// ---------------------------------------------------------------------------

fn brute_x(p: &Problem) -> Vec<f64> {
    brute_solve(p).x
}

#[test]
fn brute_force_solves_hand_worked_cases() {
    // x = 1 over x = 2: x = 1.
    let p = problem(1, vec![vec![eq(&[1.0], 1.0)], vec![eq(&[1.0], 2.0)]]);
    assert_vec_close(&brute_x(&p), &[1.0], 1e-12);
    // Two contradictory rows in one level: x = 1.5.
    let p = problem(1, vec![vec![eq(&[1.0], 1.0), eq(&[1.0], 2.0)]]);
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[1.5], 1e-12);
    assert!((b.level_optimum[0] - 0.5f64.sqrt()).abs() < 1e-12);
    // |x0| ≤ 2, then x0 + x1 = 3 (least norm (1.5, 1.5) is inside the box),
    // then x0 = 3, blocked by the box at x0 = 2, so x1 = 1.
    let box2 = ineq(&[1.0, 0.0], -2.0, 2.0);
    let p = problem(2, vec![vec![box2.clone()], vec![eq(&[1.0, 1.0], 3.0)]]);
    assert_vec_close(&brute_x(&p), &[1.5, 1.5], 1e-12);
    let p = problem(
        2,
        vec![vec![box2], vec![eq(&[1.0, 1.0], 3.0)], vec![eq(&[1.0, 0.0], 3.0)]],
    );
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[2.0, 1.0], 1e-12);
    assert_vec_close(&b.level_optimum, &[0.0, 0.0, 1.0], 1e-12);
    // Weights [1, 4] on x0 + x1 = 1: x = (0.8, 0.2).
    let p = Problem {
        weights: Some(vec![1.0, 4.0]),
        ..problem(2, vec![vec![eq(&[1.0, 1.0], 1.0)]])
    };
    assert_vec_close(&brute_x(&p), &[0.8, 0.2], 1e-12);
    // A one-sided row: x0 + x1 ≥ 2 has least-norm point (1, 1); then
    // x0 − x1 ≥ 4 in the half-plane: minimise dist(x0 − x1, [4, ∞))² with
    // x0 + x1 ≥ 2: x0 − x1 is unbounded there, so the level is satisfied,
    // and the least-norm point of {x0 + x1 ≥ 2, x0 − x1 ≥ 4} is (3, −1).
    let p = problem(
        2,
        vec![
            vec![ineq(&[1.0, 1.0], 2.0, INF)],
            vec![ineq(&[1.0, -1.0], 4.0, INF)],
        ],
    );
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[3.0, -1.0], 1e-12);
    assert_vec_close(&b.level_optimum, &[0.0, 0.0], 1e-12);
    // A level-1 inequality pushed against by level 2: x0 ≤ 1, then x0 = 3
    // and x1 = x0 (all in one level): minimise (x0 − 3)² + (x1 − x0)² with
    // x0 ≤ 1 → x0 = 1, x1 = 1, slack 2.
    let p = problem(
        2,
        vec![
            vec![ineq(&[1.0, 0.0], -INF, 1.0)],
            vec![eq(&[1.0, 0.0], 3.0), eq(&[-1.0, 1.0], 0.0)],
        ],
    );
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[1.0, 1.0], 1e-12);
    assert_vec_close(&b.level_optimum, &[0.0, 2.0], 1e-12);
    // Least squares in one level: x = 1, y = 1, x + y = 3 (n = 2): the
    // normal equations give x = y = 4/3, residuals (1/3, 1/3, −1/3),
    // slack √3/3.
    let p = problem(
        2,
        vec![vec![
            eq(&[1.0, 0.0], 1.0),
            eq(&[0.0, 1.0], 1.0),
            eq(&[1.0, 1.0], 3.0),
        ]],
    );
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[4.0 / 3.0, 4.0 / 3.0], 1e-12);
    assert!((b.level_optimum[0] - 3f64.sqrt() / 3.0).abs() < 1e-12);
    // Two candidates 9e-5 apart with objectives within 2e-9 of each other
    // (found by the property on another seed): the one that assumes
    // a₂x ≥ 0.2750 violated lies where it holds; the optimum is the
    // least-squares point of the other rows, x = (a₁b₁ + a₃b₃)/(a₁² + a₃²).
    let (a1, b1) = (0.8270214154978356, 0.04391231517587222);
    let (a2, b2) = (0.607377936241608, 0.2749660422581269);
    let (a3, b3) = (-0.14127228502718078, -2.0);
    let p = problem(
        1,
        vec![vec![
            eq(&[a1], b1),
            ineq(&[a2], b2, INF),
            eq(&[a3], b3),
            ineq(&[a1], 0.0, INF),
        ]],
    );
    let x = (a1 * b1 + a3 * b3) / (a1 * a1 + a3 * a3);
    assert!(a2 * x > b2);
    assert_vec_close(&brute_x(&p), &[x], 1e-12);
    // A tiny row fixing a large q̇ (found by the property on another seed):
    // `a x₀ = 0` and `a x₀ = b` (a = 2.6e-5) meet halfway, x₀ = b / 2a ≈
    // −1.3e4; `c x₀ + d x₁ = 0` fixes x₁; `2 x₁ − e x₂ ≥ 0` caps x₂ at
    // 2 x₁ / e, where level 2 (which wants x₂ ≈ −7e4) holds it. Rounding
    // in `a·y` there is ε times its terms (1e5), not ε times its bounds.
    let (a, b) = (2.5601884833113674e-5, -0.6897322659890205);
    let (c, d, e) = (0.6420138599564511, -0.1439701011520735, 0.4855406131873507);
    let top = [0.843140923227357, -1.2181603254555562, 0.8721160887021072];
    let p = problem(
        3,
        vec![
            vec![
                eq(&[a, 0.0, 0.0], 0.0),
                eq(&[c, d, 0.0], 0.0),
                ineq(&[0.0, 2.0, -e], 0.0, INF),
                eq(&[a, 0.0, 0.0], b),
            ],
            vec![eq(&top, 0.0), eq(&top, 0.0), eq(&[0.0; 3], 0.0)],
        ],
    );
    let x0 = b / (2.0 * a);
    let x1 = -c * x0 / d;
    let x2 = 2.0 * x1 / e;
    assert!(
        top[0] * x0 + top[1] * x1 + top[2] * x2 < 0.0,
        "level 2 presses on the cap"
    );
    let got = brute_x(&p);
    for (g, want) in got.iter().zip([x0, x1, x2]) {
        assert!(
            (g - want).abs() <= 1e-7 * want.abs(),
            "got {got:?}, expected {:?}",
            [x0, x1, x2]
        );
    }
    // A level whose rows only repeat a direction the level above fixed
    // (found by the property on another seed): in the free directions they
    // are rounding, and a least-squares fit to rounding sent the candidates
    // to 1e16. The answer is the least-norm point of level 1, `x = Aᵀ
    // (A Aᵀ)⁻¹ c`, and level 2 keeps its violation, √2 b.
    let (r1, r2, b) = (
        [0.0, 0.17445809829647152, -0.6716787474514323],
        [-2.0, 0.0, -2.0],
        1.8926136509802145,
    );
    let p = problem(
        3,
        vec![
            vec![eq(&r1, 0.0), eq(&r2, b), eq(&[0.0; 3], 0.0)],
            vec![eq(&r2, 0.0), eq(&r2, 0.0), eq(&[0.0; 3], 0.0)],
        ],
    );
    let d = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let (g11, g12, g22) = (d(&r1, &r1), d(&r1, &r2), d(&r2, &r2));
    let det = g11 * g22 - g12 * g12;
    let (w1, w2) = (-g12 * b / det, g11 * b / det);
    let x: Vec<f64> = (0..3).map(|k| w1 * r1[k] + w2 * r2[k]).collect();
    let answer = brute_solve(&p);
    assert_vec_close(&answer.x, &x, 1e-12);
    assert!((answer.level_optimum[1] - 2f64.sqrt() * b).abs() < 1e-12);
}

proptest! {
    #![proptest_config(config(96))]

    /// The brute force's level-1 optimum is never beaten by a random point,
    /// nor by the point the crate returns, and its level optima are the
    /// slack norms at its own final answer.
    #[test]
    fn brute_force_level_one_is_optimal(
        p in random_problem(4, 3, 4),
        probes in vec(vec(-3.0..3.0f64, 4), 64),
    ) {
        let b = brute_solve(&p);
        let best = b.level_optimum[0];
        let top = &p.levels[0].rows;
        for x in &probes {
            prop_assert!(violation_norm(top, &x[..p.n]) >= best - 1e-9, "{}", json(&p));
        }
        let s = solve(&p);
        prop_assert!(violation_norm(top, &s.qdot) >= best - 1e-9, "{}", json(&p));
        for (k, level) in p.levels.iter().enumerate() {
            let at_x = violation_norm(&level.rows, &b.x);
            prop_assert!(close(at_x, b.level_optimum[k], 1e-8, 1e-7),
                "level {k}: {at_x} vs {}: {}", b.level_optimum[k], json(&p));
        }
    }
}

// ---------------------------------------------------------------------------
// Properties of the crate's solver.
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(256))]

    /// Appending a lower level never changes the slack norms above it.
    #[test]
    fn priority_appending_a_level_keeps_the_levels_above(p in random_problem(8, 4, 4)) {
        let full = solve(&p);
        assert_complete(&p, &full)?;
        for k in 1..p.levels.len() {
            let prefix = Problem { levels: p.levels[..k].to_vec(), ..p.clone() };
            let s = solve(&prefix);
            assert_complete(&prefix, &s)?;
            let scale = value_scale(&p, &[&s.qdot, &full.qdot]);
            for j in 0..k {
                let (a, b) = (s.levels[j].slack_norm, full.levels[j].slack_norm);
                prop_assert!(
                    (a - b).abs() <= 1e-6 * scale + 1e-5 * a.max(b),
                    "level {j}: {a} with {k} levels, {b} with all {}: {}", p.levels.len(), json(&p)
                );
            }
        }
    }

    /// The top level is never worse than in the weighted-sum (one merged
    /// level) solution of the same rows.
    #[test]
    fn priority_top_level_beats_the_weighted_sum(p in random_problem(8, 4, 4)) {
        let s = solve(&p);
        assert_complete(&p, &s)?;
        let merged = Problem {
            levels: vec![ProblemLevel {
                name: "all".into(),
                rows: p.levels.iter().flat_map(|l| l.rows.clone()).collect(),
            }],
            ..p.clone()
        };
        let m = solve(&merged);
        assert_complete(&merged, &m)?;
        let top = &p.levels[0].rows;
        let ws = violation_norm(top, &m.qdot);
        let scale = value_scale(&p, &[&s.qdot, &m.qdot]);
        prop_assert!(
            s.levels[0].slack_norm <= ws + 1e-6 * scale + 1e-6 * ws,
            "prioritised {} > weighted sum {ws}: {}", s.levels[0].slack_norm, json(&p)
        );
    }

    /// A feasible top level is met to within the solver's tolerance.
    #[test]
    fn priority_feasible_top_level_is_met(p in feasible_top_problem()) {
        let s = solve(&p);
        assert_complete(&p, &s)?;
        let top = Problem { levels: p.levels[..1].to_vec(), ..p.clone() };
        let scale = value_scale(&top, &[&s.qdot]);
        prop_assert!(
            s.levels[0].slack_norm <= 1e-6 * scale,
            "top slack {} (scale {scale}): {}", s.levels[0].slack_norm, json(&p)
        );
    }

    /// The reported slack norms are the violations at the returned q̇, and
    /// the row counts are the levels' sizes.
    #[test]
    fn priority_reported_slacks_are_the_violations_at_qdot(p in random_problem(8, 4, 4)) {
        let s = solve(&p);
        prop_assert_eq!(s.qdot.len(), p.n);
        prop_assert_eq!(s.levels.len(), p.levels.len());
        for (report, level) in s.levels.iter().zip(&p.levels) {
            let v = violation_norm(&level.rows, &s.qdot);
            // Each row's value a·q̇ rounds differently in another order of
            // summation, by up to n·ε·Σ|aⱼ q̇ⱼ| each way.
            let rounding: f64 = level
                .rows
                .iter()
                .map(|r| {
                    let terms: f64 = r.a.iter().zip(&s.qdot).map(|(a, x)| (a * x).abs()).sum();
                    2.0 * p.n as f64 * f64::EPSILON * terms * r.weight.unwrap_or(1.0).sqrt()
                })
                .sum();
            prop_assert!((report.slack_norm - v).abs() <= 1e-12 * (1.0 + v) + rounding,
                "{}: reported {} recomputed {v}: {}", report.name, report.slack_norm, json(&p));
            prop_assert_eq!(report.rows, level.rows.len());
            prop_assert_eq!(&report.name, &level.name);
        }
    }

}

proptest! {
    #![proptest_config(config(256))]

    /// On tiny problems the answer is the brute force's, slack norm for
    /// slack norm (1e-5 relative, 1e-6·scale absolute) and q̇ for q̇ (1e-4
    /// relative to ‖q̇‖∞, 1e-5 absolute).
    #[test]
    fn priority_agrees_with_brute_force(p in random_problem(4, 3, 4)) {
        let s = solve(&p);
        assert_complete(&p, &s)?;
        let b = brute_solve(&p);
        let scale = value_scale(&p, &[&b.x]);
        for (k, level) in p.levels.iter().enumerate() {
            let expected = violation_norm(&level.rows, &b.x);
            let got = s.levels[k].slack_norm;
            prop_assert!(close(got, expected, 1e-6 * scale, 1e-5),
                "level {k} slack: crate {got}, brute force {expected}\ncrate q̇ {:?}\nbrute q̇ {:?}\n{}",
                s.qdot, b.x, json(&p));
        }
        let tol = 1e-5 + 1e-4 * max_abs(&b.x);
        let diff = s.qdot.iter().zip(&b.x).fold(0.0, |m: f64, (a, e)| m.max((a - e).abs()));
        prop_assert!(diff <= tol,
            "q̇: crate {:?}, brute force {:?} (max diff {diff})\nslacks crate {:?}\n{}",
            s.qdot, b.x, slacks(&s), json(&p));
    }
}

// ---------------------------------------------------------------------------
// Known answers.
// ---------------------------------------------------------------------------

#[test]
fn priority_conflicting_equalities_at_two_levels() {
    // Level 1 fixes x = 1; level 2 asks x = 2 and keeps a residual of 1.
    let p = problem(1, vec![vec![eq(&[1.0], 1.0)], vec![eq(&[1.0], 2.0)]]);
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 1.0], 1e-6);
    // And the other way round.
    let p = problem(1, vec![vec![eq(&[1.0], 2.0)], vec![eq(&[1.0], 1.0)]]);
    let s = solve(&p);
    assert_vec_close(&s.qdot, &[2.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 1.0], 1e-6);
}

#[test]
fn priority_box_blocks_an_equality_task() {
    // n = 3. Level 1: |x0| ≤ 1. Level 2: x0 + x1 = 3, whose least-norm
    // point (1.5, 1.5, 0) leaves the box; on the box edge x0 = 1, x1 = 2
    // (norm² 5, the least among x0 + x1 = 3, |x0| ≤ 1).
    let box1 = ineq(&[1.0, 0.0, 0.0], -1.0, 1.0);
    let task = eq(&[1.0, 1.0, 0.0], 3.0);
    let p = problem(3, vec![vec![box1.clone()], vec![task.clone()]]);
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, 2.0, 0.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0], 1e-6);
    // Level 3: x0 = 3, blocked at x0 = 1 by the box: slack 2, x unchanged.
    let p = problem(
        3,
        vec![vec![box1], vec![task.clone()], vec![eq(&[1.0, 0.0, 0.0], 3.0)]],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, 2.0, 0.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 2.0], 1e-6);
    // With |x0| ≤ 2 instead: level 2 alone gives (1.5, 1.5, 0); level 3
    // then pushes x0 to the edge 2, so x1 = 1 and the slack is 1.
    let box2 = ineq(&[1.0, 0.0, 0.0], -2.0, 2.0);
    let p = problem(3, vec![vec![box2.clone()], vec![task.clone()]]);
    assert_vec_close(&solve(&p).qdot, &[1.5, 1.5, 0.0], 1e-6);
    let p = problem(3, vec![vec![box2], vec![task], vec![eq(&[1.0, 0.0, 0.0], 3.0)]]);
    let s = solve(&p);
    assert_vec_close(&s.qdot, &[2.0, 1.0, 0.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 1.0], 1e-6);
}

#[test]
fn priority_contradictory_rows_inside_one_level() {
    // x = 1 and x = 2 in one level: least squares x = 1.5, residuals
    // ±0.5, slack √(0.25 + 0.25) = √0.5.
    let p = problem(1, vec![vec![eq(&[1.0], 1.0), eq(&[1.0], 2.0)]]);
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.5], 1e-6);
    assert!((s.levels[0].slack_norm - 0.5f64.sqrt()).abs() < 1e-6);
    // x ≤ 1 and x ≥ 3 (one-sided, contradictory): x = 2, slack √2; a lower
    // level x = 0 cannot move it.
    let p = problem(
        1,
        vec![
            vec![ineq(&[1.0], -INF, 1.0), ineq(&[1.0], 3.0, INF)],
            vec![eq(&[1.0], 0.0)],
        ],
    );
    let s = solve(&p);
    assert_vec_close(&s.qdot, &[2.0], 1e-6);
    assert_vec_close(&slacks(&s), &[2f64.sqrt(), 2.0], 1e-6);
}

#[test]
fn priority_duplicate_and_zero_rows() {
    // n = 2. Level 1: x0 = 1 twice and 0·x = 1 (violated by 1 whatever x
    // is): x0 = 1, slack 1. Level 2: x1 = 2 and 0·x ≤ −1 (violation 1):
    // x1 = 2, slack 1. The zero rows do not disturb the others.
    let zero = [0.0, 0.0];
    let p = problem(
        2,
        vec![
            vec![eq(&[1.0, 0.0], 1.0), eq(&[1.0, 0.0], 1.0), eq(&zero, 1.0)],
            vec![eq(&[0.0, 1.0], 2.0), ineq(&zero, -INF, -1.0)],
        ],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, 2.0], 1e-6);
    assert_vec_close(&slacks(&s), &[1.0, 1.0], 1e-6);
    // A satisfied zero row (−1 ≤ 0·x ≤ 1) costs nothing; duplicated
    // conflicting rows x0 = 1, x0 = 1, x0 = 4 in one level average to 2
    // (residuals −1, −1, 2: slack √6).
    let p = problem(
        2,
        vec![vec![
            ineq(&zero, -1.0, 1.0),
            eq(&[1.0, 0.0], 1.0),
            eq(&[1.0, 0.0], 1.0),
            eq(&[1.0, 0.0], 4.0),
        ]],
    );
    let s = solve(&p);
    assert_vec_close(&s.qdot, &[2.0, 0.0], 1e-6);
    assert!((s.levels[0].slack_norm - 6f64.sqrt()).abs() < 1e-6);
}

#[test]
fn priority_an_empty_level() {
    // x0 = 1, then nothing, then x1 = −1: (1, −1), all slacks 0; the empty
    // level reports 0 rows, Solved, 0 iterations.
    let p = problem(
        2,
        vec![vec![eq(&[1.0, 0.0], 1.0)], vec![], vec![eq(&[0.0, 1.0], -1.0)]],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, -1.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 0.0], 1e-6);
    assert_eq!(s.levels[1].rows, 0);
    assert_eq!(s.levels[1].status, LevelStatus::Solved);
    assert_eq!(s.levels[1].iterations, 0);
    // A stack of nothing but an empty level: q̇ = 0.
    let s = solve(&problem(3, vec![vec![]]));
    assert!(s.complete);
    assert_eq!(s.qdot, vec![0.0; 3]);
}

#[test]
fn priority_weights_change_the_least_norm_answer() {
    // x0 + x1 = 1 minimising x0² + 4·x1²: 2·x0 = λ, 8·x1 = λ, so x0 = 4·x1
    // and x = (0.8, 0.2). Unweighted: (0.5, 0.5).
    let p = problem(2, vec![vec![eq(&[1.0, 1.0], 1.0)]]);
    assert_vec_close(&solve(&p).qdot, &[0.5, 0.5], 1e-6);
    let p = Problem {
        weights: Some(vec![1.0, 4.0]),
        ..p
    };
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[0.8, 0.2], 1e-6);
}

#[test]
fn priority_open_sided_rows() {
    // n = 2. Level 1: x0 + x1 ≤ −1 (lo = −∞): least norm (−0.5, −0.5).
    let p = problem(2, vec![vec![ineq(&[1.0, 1.0], -INF, -1.0)]]);
    assert_vec_close(&solve(&p).qdot, &[-0.5, -0.5], 1e-6);
    // Level 2: x0 ≥ 1 (hi = +∞) and a row open on both sides (never
    // violated): both met with x1 ≤ −2; least norm (1, −2).
    // Level 3: x1 ≥ 0: the best reachable is x1 = −1 − x0 = −2 at x0 = 1,
    // slack 2.
    let levels = vec![
        vec![ineq(&[1.0, 1.0], -INF, -1.0)],
        vec![ineq(&[1.0, 0.0], 1.0, INF), ineq(&[3.0, -1.0], -INF, INF)],
        vec![ineq(&[0.0, 1.0], 0.0, INF)],
    ];
    let p = problem(2, levels[..2].to_vec());
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, -2.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0], 1e-6);
    let p = problem(2, levels);
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, -2.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 2.0], 1e-6);
}

#[test]
fn priority_zero_deadline_reaches_no_level() {
    let p = problem(
        2,
        vec![
            vec![eq(&[1.0, 0.0], 1.0)],
            vec![eq(&[0.0, 1.0], 2.0), eq(&[1.0, 1.0], 0.0)],
        ],
    );
    let opts = SolveOptions {
        deadline: Some(Instant::now()),
        ..Default::default()
    };
    let s = p.solve(&opts).unwrap();
    assert!(s.qdot.iter().all(|v| v.is_finite()), "{:?}", s.qdot);
    assert!(!s.complete);
    assert_eq!(s.levels.len(), 2);
    for l in &s.levels {
        assert_eq!(l.status, LevelStatus::NotReached, "{l:?}");
        assert_eq!(l.iterations, 0);
    }
    // The reported slacks are still those at the returned q̇.
    for (l, level) in s.levels.iter().zip(&p.levels) {
        assert!((l.slack_norm - violation_norm(&level.rows, &s.qdot)).abs() < 1e-12);
    }
}

#[test]
fn priority_level_satisfied_by_zero_costs_no_iterations() {
    // Every row holds at x = 0: no QP, q̇ = 0.
    let p = problem(
        2,
        vec![vec![
            ineq(&[1.0, 0.0], -1.0, 1.0),
            ineq(&[0.0, 1.0], -2.0, INF),
            eq(&[1.0, 1.0], 0.0),
        ]],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_eq!(s.levels[0].status, LevelStatus::Solved);
    assert_eq!(s.levels[0].iterations, 0);
    assert_vec_close(&s.qdot, &[0.0, 0.0], 1e-12);
    // Also below a level that needed a QP: x0 = 1, then x0 ≤ 2 (already
    // met at the level-1 answer; a QP would hold inequality rows and take
    // interior-point iterations) costs 0 iterations, then x1 = 1 is solved
    // normally.
    let p = problem(
        2,
        vec![
            vec![eq(&[1.0, 0.0], 1.0)],
            vec![ineq(&[1.0, 0.0], -INF, 2.0)],
            vec![eq(&[0.0, 1.0], 1.0)],
        ],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_eq!(s.levels[1].status, LevelStatus::Solved);
    assert_eq!(s.levels[1].iterations, 0);
    assert_vec_close(&s.qdot, &[1.0, 1.0], 1e-6);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 0.0], 1e-6);
}

#[test]
fn priority_fixed_directions_leave_later_levels_nothing_to_solve() {
    // n = 2: level 1 fixes x0 = 1, x1 = 2. Level 2 (x0 + x1 = 0, two
    // copies) is only evaluated: Solved, 0 iterations, residual 3 per row,
    // slack 3√2. Level 3 (x0 ≤ 0) likewise: slack 1.
    let p = problem(
        2,
        vec![
            vec![eq(&[1.0, 0.0], 1.0), eq(&[0.0, 1.0], 2.0)],
            vec![eq(&[1.0, 1.0], 0.0), eq(&[1.0, 1.0], 0.0)],
            vec![ineq(&[1.0, 0.0], -INF, 0.0)],
        ],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert_vec_close(&s.qdot, &[1.0, 2.0], 1e-6);
    for l in &s.levels[1..] {
        assert_eq!(l.status, LevelStatus::Solved, "{l:?}");
        assert_eq!(l.iterations, 0, "{l:?}");
    }
    assert_vec_close(&slacks(&s), &[0.0, 3.0 * 2f64.sqrt(), 1.0], 1e-6);
    // Directions fixed by violated rows: x = 1 and x = 2 in level 1 pin
    // x = 1.5 (n = 1); level 2 is then only evaluated.
    let p = problem(
        1,
        vec![vec![eq(&[1.0], 1.0), eq(&[1.0], 2.0)], vec![eq(&[1.0], 0.0)]],
    );
    let s = solve(&p);
    assert_vec_close(&s.qdot, &[1.5], 1e-6);
    assert_eq!(s.levels[1].status, LevelStatus::Solved);
    assert_eq!(s.levels[1].iterations, 0);
    assert!((s.levels[1].slack_norm - 1.5).abs() < 1e-6);
}

// ---------------------------------------------------------------------------
// Known answers that pin down defects found by the properties above.
// ---------------------------------------------------------------------------

#[test]
fn priority_satisfied_rows_stay_within_delta_of_their_bounds() {
    // n = 2. Level 1: x0 ≥ 0.25, x1 ≥ 0, 2·x0 − 0.05·x1 ≤ 1. It is
    // feasible, and its least-norm point is (0.25, 0) (2·0.25 = 0.5 ≤ 1), so
    // alone the answer is (0.25, 0) with slack 0. The level's optimal set
    // is unbounded (x1 → ∞ along x0 ≤ 0.5 + 0.025·x1), so where the solver
    // lands inside it is arbitrary: a satisfied row's band must not depend
    // on that point, only on its bound (δ·(1 + |bound|) ≈ 1e-7 here).
    let l1 = vec![
        ineq(&[1.0, 0.0], 0.25, INF),
        ineq(&[0.0, 1.0], 0.0, INF),
        ineq(&[2.0, -0.05], -INF, 1.0),
    ];
    let p = problem(2, vec![l1.clone()]);
    let s = solve(&p);
    assert!(s.complete);
    assert!(
        s.levels[0].slack_norm <= 1e-6,
        "feasible level 1 violated by {}",
        s.levels[0].slack_norm
    );
    assert_vec_close(&s.qdot, &[0.25, 0.0], 1e-5);
    // Level 2: x1 = −1 pulls against x1 ≥ 0, which must hold (to δ): x
    // stays (0.25, 0), level-2 slack 1.
    let p = problem(2, vec![l1, vec![eq(&[0.0, 1.0], -1.0)]]);
    let s = solve(&p);
    assert!(s.complete);
    assert!(
        s.levels[0].slack_norm <= 1e-6,
        "level 1 given up by {} for level 2",
        s.levels[0].slack_norm
    );
    assert_vec_close(&s.qdot, &[0.25, 0.0], 1e-5);
    assert!((s.levels[1].slack_norm - 1.0).abs() <= 1e-5);
}

#[test]
fn priority_zero_rows_do_not_degrade_the_solve() {
    // A zero row's violation is a constant; it must not disturb the rest.
    // Level 1: x ≥ 1 and 0·x ≥ 0 (always met): x = 1, slack 0, Solved.
    let p = problem(1, vec![vec![ineq(&[1.0], 1.0, INF), ineq(&[0.0], 0.0, INF)]]);
    let s = solve(&p);
    assert!(s.complete);
    assert_eq!(s.levels[0].status, LevelStatus::Solved);
    assert!(s.levels[0].slack_norm <= 1e-6, "slack {}", s.levels[0].slack_norm);
    assert_vec_close(&s.qdot, &[1.0], 1e-5);
    // Level 1: x ≤ −8 and 0·x ≥ 1 (violated by 1 whatever x is); level 2:
    // 0·x ≥ 0 (always met) and x = 0, which x ≤ −8 blocks at x = −8.
    // Slacks [1, 8], x = −8.
    let p = problem(
        1,
        vec![
            vec![ineq(&[1.0], -INF, -8.0), ineq(&[0.0], 1.0, INF)],
            vec![ineq(&[0.0], 0.0, INF), eq(&[1.0], 0.0)],
        ],
    );
    let s = solve(&p);
    assert!(
        s.complete,
        "{:?}",
        s.levels.iter().map(|l| l.status).collect::<Vec<_>>()
    );
    assert_vec_close(&s.qdot, &[-8.0], 1e-5);
    assert_vec_close(&slacks(&s), &[1.0, 8.0], 1e-5);
}

#[test]
fn priority_lower_level_at_a_vertex_is_solved() {
    // n = 3. Level 1: 1.8·x0 − 1.2·x1 ≥ 0, −x1 − x2 ≤ −1, 2·x0 − x1 ≥ 0
    // (met at the answer). Level 2: x0 − 2·x1 + x2 = −1. The least-norm
    // point of levels 1–2 has x0 = 2/3·x1 and x1 + x2 = 1 active: with
    // level 2, −7/3·x1 = −2, so x = (4/7, 6/7, 1/7).
    // Level 3: −0.5·x0 − 1.7·x1 − 2·x2 ≥ 2 cannot be improved from there
    // (brute force): its value is −14.2/7, slack 2 + 14.2/7 = 28.2/7.
    let p = problem(
        3,
        vec![
            vec![
                ineq(&[1.8, -1.2, 0.0], 0.0, INF),
                ineq(&[0.0, -1.0, -1.0], -INF, -1.0),
                ineq(&[2.0, -1.0, 0.0], 0.0, INF),
            ],
            vec![eq(&[1.0, -2.0, 1.0], -1.0)],
            vec![ineq(&[-0.5, -1.7, -2.0], 2.0, INF)],
        ],
    );
    let b = brute_solve(&p);
    assert_vec_close(&b.x, &[4.0 / 7.0, 6.0 / 7.0, 1.0 / 7.0], 1e-12);
    assert_vec_close(&b.level_optimum, &[0.0, 0.0, 28.2 / 7.0], 1e-12);
    let s = solve(&p);
    assert!(
        s.complete,
        "{:?}",
        s.levels.iter().map(|l| l.status).collect::<Vec<_>>()
    );
    assert_vec_close(&s.qdot, &[4.0 / 7.0, 6.0 / 7.0, 1.0 / 7.0], 1e-5);
    assert_vec_close(&slacks(&s), &[0.0, 0.0, 28.2 / 7.0], 1e-5);
}

#[test]
fn priority_redundant_rows_at_their_bound_are_met() {
    // x ≥ 1 and x = 1 in one level (n = 1): the only optimum is x = 1 with
    // slack 0; the inequality is active with a zero multiplier. Level 1
    // fixes the only direction, so no later step can polish the answer.
    for extra in [
        ineq(&[1.0], 1.0, INF),
        ineq(&[1.0], -INF, 1.0),
        ineq(&[1.0], 1.0, 2.0),
    ] {
        let p = problem(1, vec![vec![extra, eq(&[1.0], 1.0)]]);
        let s = solve(&p);
        assert!(s.complete);
        assert!(
            s.levels[0].slack_norm <= 1e-6,
            "{}: slack {}",
            json(&p),
            s.levels[0].slack_norm
        );
        assert_vec_close(&s.qdot, &[1.0], 1e-6);
    }
    // n = 2: x0 + x1 ≥ 1, x0 = 0.5, x1 = 0.5: x = (0.5, 0.5), slack 0.
    let p = problem(
        2,
        vec![vec![
            ineq(&[1.0, 1.0], 1.0, INF),
            eq(&[1.0, 0.0], 0.5),
            eq(&[0.0, 1.0], 0.5),
        ]],
    );
    let s = solve(&p);
    assert!(s.complete);
    assert!(s.levels[0].slack_norm <= 1e-6, "slack {}", s.levels[0].slack_norm);
    assert_vec_close(&s.qdot, &[0.5, 0.5], 1e-6);
}

#[test]
fn priority_least_norm_step_completes() {
    // n = 6. Level 1 (one row, met at x = 0), level 2 (a two-sided row and
    // an equality, both met): the answer is the least-norm point of the
    // three rows, which the brute force computes exactly. The final
    // least-norm QP must not fail and leave the level-2 point in place
    // (‖q̇‖ ≈ 3.9 there against 0.5 at the answer).
    let p = problem(
        6,
        vec![
            vec![ineq(&[1.9, 1.5, -1.0, -1.0, 1.0, 1.0], -11.0, INF)],
            vec![
                ineq(&[-2.0, 1.5, 1.0, 1.0, 1.0, 1.0], -1.0, -0.8827594858868257),
                eq(&[-2.0, 2.0, 0.0, 0.0, -1.0, -2.0], 1.0),
            ],
        ],
    );
    let b = brute_solve(&p);
    for level in &p.levels {
        assert!(violation_norm(&level.rows, &b.x) <= 1e-12);
    }
    let s = solve(&p);
    assert!(
        s.complete,
        "{:?}",
        s.levels.iter().map(|l| l.status).collect::<Vec<_>>()
    );
    assert_vec_close(&s.qdot, &b.x, 1e-5);
    assert_vec_close(&slacks(&s), &[0.0, 0.0], 1e-6);
}
