//! Which solver answers a solve, forced on purpose: the active-set solver
//! up to 128 variables, the Clarabel cascade above that, when asked for,
//! and as the fallback of an active-set solve that cannot finish (here: a
//! number turning non-finite). Every level reports the solver that
//! produced the answer, and a stack whose solve fell back solves the next
//! cycle with the active set again.

use std::time::Instant;

use taskstack::stack::{
    LevelStatus, Method, Problem, ProblemLevel, ProblemRow, Rows, Solution, SolveOptions, Stack,
};

/// The box `|q̇ᵢ| ≤ 1` over `Σ cᵢ q̇ᵢ = b`, `cᵢ = i + 1`, with `b` chosen so
/// that the least-norm answer is `q̇ᵢ = min(1, 2 cᵢ / n)`. Returns the
/// problem and that answer.
fn box_over_sum(n: usize) -> (Problem, Vec<f64>) {
    let c: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    let exact: Vec<f64> = c.iter().map(|ci| (2.0 * ci / n as f64).min(1.0)).collect();
    let b = c.iter().zip(&exact).map(|(c, x)| c * x).sum();
    let unit = |i: usize| {
        let mut a = vec![0.0; n];
        a[i] = 1.0;
        a
    };
    let p = Problem {
        n,
        weights: None,
        levels: vec![
            ProblemLevel {
                name: "box".into(),
                rows: (0..n).map(|i| ProblemRow::new(unit(i), -1.0, 1.0)).collect(),
            },
            ProblemLevel {
                name: "sum".into(),
                rows: vec![ProblemRow::new(c, b, b)],
            },
        ],
    };
    (p, exact)
}

fn methods(s: &Solution) -> Vec<Method> {
    s.levels.iter().map(|l| l.method).collect()
}

fn assert_close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol, "component {i}: {g} against {w}");
    }
}

#[test]
fn up_to_128_variables_the_active_set_answers() {
    let (p, exact) = box_over_sum(128);
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert_eq!(methods(&s), [Method::ActiveSet; 2]);
    assert!(s.complete && s.all_solved(), "{:?}", s.levels);
    assert_close(&s.qdot, &exact, 1e-9);
}

#[test]
fn above_128_variables_the_cascade_answers() {
    let (p, exact) = box_over_sum(129);
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert_eq!(methods(&s), [Method::Clarabel; 2]);
    assert!(s.complete && s.all_solved(), "{:?}", s.levels);
    assert!(s.levels[1].iterations > 0, "{:?}", s.levels[1]);
    // The cascade's answer, within its widening δ.
    assert_close(&s.qdot, &exact, 1e-5);
}

#[test]
fn the_cascade_answers_when_asked_for() {
    let (p, exact) = box_over_sum(6);
    let opts = SolveOptions::default().with_method(Method::Clarabel);
    let s = p.solve(&opts).unwrap();
    assert_eq!(methods(&s), [Method::Clarabel; 2]);
    assert!(s.complete);
    assert!(
        s.levels[1].iterations > 0,
        "an interior-point solve: {:?}",
        s.levels[1]
    );
    assert_close(&s.qdot, &exact, 1e-5);
    // The same problem by default: the active set, exact.
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert_eq!(methods(&s), [Method::ActiveSet; 2]);
    assert_close(&s.qdot, &exact, 1e-12);
}

/// A passed deadline is the active set's own answer (nothing reached), not
/// a reason to fall back.
#[test]
fn a_passed_deadline_does_not_fall_back() {
    let (p, _) = box_over_sum(6);
    let s = p
        .solve(&SolveOptions::default().with_deadline(Instant::now()))
        .unwrap();
    assert_eq!(methods(&s), [Method::ActiveSet; 2]);
    assert!(s.levels.iter().all(|l| l.status == LevelStatus::NotReached));
    assert!(!s.complete);
}

/// `q̇ = 10²⁰⁰`: the active set's line search squares the residual, which
/// overflows, so the solve is redone whole by the cascade and every level
/// says so; its answer is finite.
#[test]
fn a_number_turning_non_finite_falls_back_to_the_cascade() {
    let p = Problem {
        n: 2,
        weights: None,
        levels: vec![
            ProblemLevel {
                name: "near".into(),
                rows: vec![ProblemRow::new(vec![0.0, 1.0], -1.0, 1.0)],
            },
            ProblemLevel {
                name: "huge".into(),
                rows: vec![ProblemRow::new(vec![1.0, 0.0], 1e200, 1e200)],
            },
        ],
    };
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert_eq!(methods(&s), [Method::Clarabel; 2], "{:?}", s.levels);
    assert!(s.qdot.iter().all(|v| v.is_finite()), "{:?}", s.qdot);
}

/// A stack keeps its active-set workspace across cycles: a cycle that fell
/// back leaves nothing behind, the next is the active set's again, and
/// equals a fresh solve of the same rows.
#[test]
fn after_a_fallback_the_next_cycle_is_the_active_sets() {
    let mut stack: Stack<()> = Stack::new(3).unwrap();
    let top = stack.add_level("box");
    let mut boxed = Rows::new(3);
    for i in 0..3 {
        let mut a = [0.0; 3];
        a[i] = 1.0;
        boxed.push(&a, -1.0, 1.0).unwrap();
    }
    stack.add_rows(top, "box", boxed).unwrap();
    let level = stack.add_level("task");
    let task = stack.add_rows(level, "task", Rows::new(3)).unwrap();
    let set_task = |stack: &mut Stack<()>, b: f64| {
        let rows = stack.rows_mut(task);
        rows.clear();
        rows.push_equality(&[1.0, 2.0, 3.0], b).unwrap();
    };
    let opts = SolveOptions::default();
    set_task(&mut stack, 4.0);
    let first = stack.solve(&(), &opts).unwrap();
    assert_eq!(methods(&first), [Method::ActiveSet; 2]);
    set_task(&mut stack, 1e200);
    let wild = stack.solve(&(), &opts).unwrap();
    assert_eq!(methods(&wild), [Method::Clarabel; 2], "{:?}", wild.levels);
    set_task(&mut stack, 4.0);
    let again = stack.solve(&(), &opts).unwrap();
    assert_eq!(methods(&again), [Method::ActiveSet; 2]);
    assert_eq!(again.qdot, first.qdot);
    // q̇ = (1, 2, 3)·4/14 puts q̇₂ = 6/7 inside the box: the plain
    // least-norm point.
    assert_close(&first.qdot, &[2.0 / 7.0, 4.0 / 7.0, 6.0 / 7.0], 1e-12);
}
