//! The paper-shaped synthetic stack, shared by the bench and the tests:
//! n = 17; joint-limit box rows; m obstacle-like inequality rows that q̇ = 0
//! satisfies for the most part; then 6, 12 and 3 equality rows.

use taskstack::stack::{Problem, ProblemLevel, Row};

/// SplitMix64: a tiny seeded generator, so the bench needs no extra crate.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    fn vector(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(-scale, scale)).collect()
    }
}

/// The paper-shaped stack with `m` inequality rows, seeded.
pub fn paper_shaped(m: usize, seed: u64) -> Problem {
    let n = 17;
    let mut rng = Rng(seed);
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
            let a = rng.vector(n, 1.0);
            let margin = if rng.next_f64() < 0.03 {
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
                Row::new(rng.vector(n, 1.0), b, b)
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
