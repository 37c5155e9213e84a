//! The paper-shaped synthetic stack, shared by the bench, the tests and the
//! `solve_stack` example: n joints; joint-limit box rows; m obstacle-like
//! inequality rows that q̇ = 0 satisfies for the most part; then 6, 12 and
//! 3 equality rows.

#![allow(dead_code)]

use taskstack::rng::Rng;
use taskstack::stack::{Problem, ProblemLevel, ProblemRow};

/// A vector of `n` draws in `[-scale, scale)`.
fn vector(rng: &mut Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.range(-scale, scale)).collect()
}

/// The paper-shaped stack with n = 17, `m` inequality rows and joint
/// limits of 1–3 rad/s, seeded.
pub fn paper_shaped(m: usize, seed: u64) -> Problem {
    shaped(17, m, seed, 1.0)
}

/// The paper-shaped stack over `n` variables with `m` inequality rows,
/// seeded; each joint's limit is drawn in `[limit, 3·limit)`. The task rows
/// ask for speeds of about 0.1 rad/s, so a `limit` well below that makes
/// many of the box's bounds bind.
pub fn shaped(n: usize, m: usize, seed: u64, limit: f64) -> Problem {
    let mut rng = Rng::new(seed);
    let unit = |j: usize| {
        (0..n)
            .map(|k| if k == j { 1.0 } else { 0.0 })
            .collect::<Vec<f64>>()
    };
    let limits = (0..n)
        .map(|j| {
            let v = rng.range(limit, 3.0 * limit);
            ProblemRow::new(unit(j), -v, v)
        })
        .collect();
    // Obstacle-like dampers n·J·q̇ ≥ −ε(d − d_s): mostly far (slack at 0),
    // a few inside their safety distance (violated at q̇ = 0).
    let dampers = (0..m)
        .map(|_| {
            let a = vector(&mut rng, n, 1.0);
            let margin = if rng.uniform() < 0.03 {
                rng.range(-0.05, 0.0)
            } else {
                rng.range(0.05, 2.0)
            };
            ProblemRow::new(a, -margin, f64::INFINITY)
        })
        .collect();
    let mut equalities = |rows: usize| -> Vec<ProblemRow> {
        (0..rows)
            .map(|_| {
                let b = rng.range(-0.5, 0.5);
                ProblemRow::new(vector(&mut rng, n, 1.0), b, b)
            })
            .collect()
    };
    let (relative, global, mobile) = (equalities(6), equalities(12), equalities(3));
    let level = |name: &str, rows| ProblemLevel {
        name: name.into(),
        rows,
    };
    Problem {
        n,
        weights: None,
        levels: vec![
            level("joint limits", limits),
            level("collision", dampers),
            level("relative", relative),
            level("global", global),
            level("mobile", mobile),
        ],
    }
}
