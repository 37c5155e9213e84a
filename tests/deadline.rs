//! A deadline that passes in the middle of a level, on the real clock: the
//! answer is that of the levels completed before it, never a half-converged
//! iterate of the level it cut short.
//!
//! The level cut is `Σ cᵢ q̇ᵢ = b` under the box `|q̇ᵢ| ≤ 1`, whose solve
//! walks onto the box one face at a time, one active-set step per face, so
//! a deadline a fraction of the way through its measured time lands after
//! many steps. Its answer is known in closed form, and the level
//! above it (the box) is met at q̇ = 0, so a solve cut inside the level
//! must return exactly zero.

use std::time::{Duration, Instant};

use taskstack::stack::{LevelStatus, Method, Problem, ProblemLevel, ProblemRow, Solution, SolveOptions};

const N: usize = 80;

/// The box over a sum: `|q̇ᵢ| ≤ 1`, then `Σ cᵢ q̇ᵢ = b` with `cᵢ = i + 1`.
/// Its least-norm point is `q̇ᵢ = min(1, λ cᵢ)`; `b` is chosen for
/// `λ = 2 / N`, which puts the upper half of the joints on the box. Returns
/// the problem and that point.
fn problem() -> (Problem, Vec<f64>) {
    let c: Vec<f64> = (1..=N).map(|i| i as f64).collect();
    let exact: Vec<f64> = c.iter().map(|ci| (2.0 * ci / N as f64).min(1.0)).collect();
    let b = c.iter().zip(&exact).map(|(c, x)| c * x).sum();
    let unit = |i: usize| {
        let mut a = vec![0.0; N];
        a[i] = 1.0;
        a
    };
    let p = Problem {
        n: N,
        weights: None,
        levels: vec![
            ProblemLevel {
                name: "box".into(),
                rows: (0..N).map(|i| ProblemRow::new(unit(i), -1.0, 1.0)).collect(),
            },
            ProblemLevel {
                name: "sum".into(),
                rows: vec![ProblemRow::new(c, b, b)],
            },
        ],
    };
    (p, exact)
}

fn solve(p: &Problem, opts: &SolveOptions) -> Solution {
    let s = p.solve(opts).expect("a valid problem");
    for l in &s.levels {
        assert_eq!(l.method, Method::ActiveSet, "{l:?}");
    }
    s
}

#[test]
fn a_deadline_inside_a_level_returns_the_levels_above_it() {
    let (p, exact) = problem();
    let b = p.levels[1].rows[0].lo.unwrap();
    let on_box = exact.iter().filter(|v| **v == 1.0).count();
    // The level's own time, measured: the median of a few solves.
    let mut times = Vec::new();
    for _ in 0..7 {
        let s = solve(&p, &SolveOptions::default());
        assert!(s.complete);
        assert_eq!(s.levels[0].iterations, 0, "q̇ = 0 meets the box");
        assert!(s.levels[1].iterations as usize >= on_box, "{:?}", s.levels[1]);
        for (got, want) in s.qdot.iter().zip(&exact) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        times.push(s.levels[1].time_us);
    }
    times.sort_by(f64::total_cmp);
    let level_us = times[times.len() / 2];
    // Deadlines swept from before the solve to past its end, until enough
    // solves were cut deep inside the level: more than a quarter of its
    // time spent, so a good part of its steps taken.
    let (mut deep, mut attempts) = (0, 0);
    while deep < 5 && attempts < 4000 {
        let fraction = (attempts % 40) as f64 / 30.0;
        attempts += 1;
        let budget = Duration::from_secs_f64(fraction * level_us * 1e-6);
        let s = solve(&p, &SolveOptions::within(budget));
        let sum = &s.levels[1];
        if sum.status == LevelStatus::Solved {
            for (got, want) in s.qdot.iter().zip(&exact) {
                assert!((got - want).abs() < 1e-9, "{got} vs {want}");
            }
            continue;
        }
        assert_eq!(sum.status, LevelStatus::NotReached, "{sum:?}");
        assert!(!s.complete);
        // Cut inside or before the level: the box's answer, q̇ = 0, exactly.
        let largest = s.qdot.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        assert!(
            largest == 0.0,
            "cut after {:.0} of the level's {level_us:.0} µs: |q̇|∞ = {largest}, not 0",
            sum.time_us
        );
        assert_eq!(sum.slack_norm, b, "the slack at q̇ = 0");
        if sum.time_us > 0.25 * level_us {
            deep += 1;
        }
    }
    println!("{deep} of {attempts} solves cut deep inside the level ({level_us:.0} µs)");
    assert!(
        deep >= 1,
        "no solve in {attempts} was cut deep inside a level of {level_us:.0} µs"
    );
    // A deadline already passed reaches nothing, too.
    let s = solve(&p, &SolveOptions::default().with_deadline(Instant::now()));
    assert!(s.levels.iter().all(|l| l.status == LevelStatus::NotReached));
    assert!(s.qdot.iter().all(|v| *v == 0.0));
}
