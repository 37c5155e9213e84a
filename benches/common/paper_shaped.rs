//! The paper-shaped synthetic stack, shared by the bench and the tests:
//! n = 17; joint-limit box rows; m obstacle-like inequality rows that q̇ = 0
//! satisfies for the most part; then 6, 12 and 3 equality rows.

use taskstack::rng::Rng;
use taskstack::stack::{Problem, ProblemLevel, Row};

/// A vector of `n` draws in `[-scale, scale)`.
fn vector(rng: &mut Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.range(-scale, scale)).collect()
}

/// The paper-shaped stack with `m` inequality rows, seeded.
pub fn paper_shaped(m: usize, seed: u64) -> Problem {
    let n = 17;
    let mut rng = Rng::new(seed);
    let unit = |j: usize| {
        (0..n)
            .map(|k| if k == j { 1.0 } else { 0.0 })
            .collect::<Vec<f64>>()
    };
    let limits = (0..n)
        .map(|j| {
            let v = rng.range(1.0, 3.0);
            Row::new(unit(j), -v, v)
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
            Row::new(a, -margin, f64::INFINITY)
        })
        .collect();
    let mut equalities = |rows: usize| -> Vec<Row> {
        (0..rows)
            .map(|_| {
                let b = rng.range(-0.5, 0.5);
                Row::new(vector(&mut rng, n, 1.0), b, b)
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
