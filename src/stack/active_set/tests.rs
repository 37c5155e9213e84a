//! Unit tests of the active-set solver.

use crate::stack::{Method, Problem, ProblemLevel, ProblemRow, Solution, SolveOptions};

fn problem(n: usize, levels: Vec<Vec<ProblemRow>>) -> Problem {
    Problem {
        n,
        weights: None,
        levels: levels
            .into_iter()
            .enumerate()
            .map(|(i, rows)| ProblemLevel {
                name: format!("l{i}"),
                rows,
            })
            .collect(),
    }
}

fn solve(p: &Problem) -> Solution {
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert!(s.complete, "{:?}", s.levels);
    assert!(
        s.levels.iter().all(|l| l.method == Method::ActiveSet),
        "{:?}",
        s.levels
    );
    s
}

/// The solver's view of `levels`, named `l0`, `l1`, … (`names` keeps the
/// names alive).
fn level_inputs<'a>(
    names: &'a [std::sync::Arc<str>],
    levels: &[&'a crate::stack::Rows],
) -> Vec<super::LevelInput<'a>> {
    names
        .iter()
        .zip(levels)
        .map(|(name, rows)| super::LevelInput { name, rows })
        .collect()
}

fn level_names(count: usize) -> Vec<std::sync::Arc<str>> {
    (0..count).map(|i| format!("l{i}").into()).collect()
}

fn assert_close(x: &[f64], want: &[f64]) {
    for (a, b) in x.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{x:?} vs {want:?}");
    }
}

#[test]
fn a_box_above_a_task_wins_exactly() {
    let p = problem(
        2,
        vec![
            vec![ProblemRow::new(vec![1.0, 0.0], -1.0, 1.0)],
            vec![ProblemRow::new(vec![1.0, 1.0], 3.0, 3.0)],
        ],
    );
    let s = solve(&p);
    assert_close(&s.qdot, &[1.0, 2.0]);
    assert_eq!(s.levels[0].iterations, 0, "q̇ = 0 satisfies the box");
}

#[test]
fn infeasible_equalities_in_one_level_meet_halfway_and_are_pinned() {
    // x0 = 1 and x0 = 2 in one level → 1.5; below, x0 = 0 cannot move it,
    // x1 = 1 is reached; the duplicate and the zero row change nothing.
    let p = problem(
        2,
        vec![
            vec![
                ProblemRow::new(vec![1.0, 0.0], 1.0, 1.0),
                ProblemRow::new(vec![1.0, 0.0], 2.0, 2.0),
                ProblemRow::new(vec![1.0, 0.0], 2.0, 2.0),
                ProblemRow::new(vec![0.0, 0.0], -1.0, 1.0),
            ],
            vec![
                ProblemRow::new(vec![1.0, 0.0], 0.0, 0.0),
                ProblemRow::new(vec![0.0, 1.0], 1.0, 1.0),
            ],
        ],
    );
    let s = solve(&p);
    // Duplicates weigh twice: (1 + 2·2) / 3.
    assert_close(&s.qdot, &[5.0 / 3.0, 1.0]);
    assert!((s.levels[1].slack_norm - 5.0 / 3.0).abs() < 1e-12);
}

#[test]
fn a_violated_inequality_is_pinned_at_its_optimal_residual() {
    // Level 0: x0 ≥ 2 and x0 ≤ 1 conflict → x0 = 1.5 (both violated by
    // 0.5). Level 1 wants x0 = 0: it may not move x0.
    let p = problem(
        2,
        vec![
            vec![
                ProblemRow::new(vec![1.0, 0.0], 2.0, f64::INFINITY),
                ProblemRow::new(vec![1.0, 0.0], f64::NEG_INFINITY, 1.0),
            ],
            vec![ProblemRow::new(vec![1.0, 1.0], 0.0, 0.0)],
        ],
    );
    let s = solve(&p);
    assert_close(&s.qdot, &[1.5, -1.5]);
    assert!((s.levels[0].slack_norm - 0.5f64.sqrt()).abs() < 1e-12);
}

#[test]
fn a_satisfied_inequality_binds_later_levels() {
    // x0 + x1 ≤ 1 above x0 = 2, x1 = 2 (one level): the least-squares
    // point on the half-plane is (0.5, 0.5) + ... = projection of (2, 2).
    let p = problem(
        2,
        vec![
            vec![ProblemRow::new(vec![1.0, 1.0], f64::NEG_INFINITY, 1.0)],
            vec![
                ProblemRow::new(vec![1.0, 0.0], 2.0, 2.0),
                ProblemRow::new(vec![0.0, 1.0], 2.0, 2.0),
            ],
        ],
    );
    let s = solve(&p);
    assert_close(&s.qdot, &[0.5, 0.5]);
}

#[test]
fn the_final_step_takes_the_weighted_minimal_norm_point() {
    // x0 + x1 = 2 with weights (1, 3): minimise x0² + 3 x1² → (1.5, 0.5).
    let mut p = problem(2, vec![vec![ProblemRow::new(vec![1.0, 1.0], 2.0, 2.0)]]);
    p.weights = Some(vec![1.0, 3.0]);
    let s = solve(&p);
    assert_close(&s.qdot, &[1.5, 0.5]);
}

#[test]
fn once_every_direction_is_pinned_later_levels_are_only_evaluated() {
    let p = problem(
        2,
        vec![
            vec![
                ProblemRow::new(vec![1.0, 0.0], 1.0, 1.0),
                ProblemRow::new(vec![0.0, 1.0], -1.0, -1.0),
            ],
            vec![ProblemRow::new(vec![1.0, 1.0], 5.0, 5.0)],
        ],
    );
    let s = solve(&p);
    assert_close(&s.qdot, &[1.0, -1.0]);
    assert_eq!(s.levels[1].iterations, 0);
    assert!((s.levels[1].slack_norm - 5.0).abs() < 1e-12);
}

#[test]
fn a_passed_deadline_reaches_no_level() {
    let p = problem(1, vec![vec![ProblemRow::new(vec![1.0], 1.0, 1.0)]]);
    let opts = SolveOptions::default().with_deadline(std::time::Instant::now());
    let s = p.solve(&opts).unwrap();
    assert!(!s.complete);
    assert_eq!(s.levels[0].status, crate::stack::LevelStatus::NotReached);
    assert_eq!(s.qdot, vec![0.0]);
}

/// A deadline that passes at any check of a solve — before a level,
/// inside it after some of its steps, or inside the final step — leaves
/// the answer of the levels completed before it, bit for bit: a level
/// cut short is undone, never returned half-converged. The slacks are
/// still those at the returned q̇, and the workspace solves the next
/// problem as a fresh one.
#[test]
fn a_deadline_inside_a_level_returns_the_levels_completed_before_it() {
    use super::super::levels::test_clock;
    use crate::stack::LevelStatus;
    let inf = f64::INFINITY;
    let row = |a: [f64; 6], lo: f64, hi: f64| ProblemRow::new(a.to_vec(), lo, hi);
    let unit = |i: usize| {
        let mut a = [0.0; 6];
        a[i] = 1.0;
        a
    };
    // l0 holds at q̇ = 0 (no step). l1 walks into the box one face at a
    // time, a step per face. l2 asks the impossible of what is left.
    // l3 and l4 put q̇₄ + q̇₅ ≥ 2 on its bound at (1, 1), then move q̇₅ to
    // 1.8; the final step then shortens q̇₄ until that row blocks it at
    // 0.2, a step and a stop.
    let p = problem(
        6,
        vec![
            (0..4).map(|i| row(unit(i), -1.0, 1.0)).collect(),
            vec![row([1.0, 2.0, 3.0, 4.0, 0.0, 0.0], 9.0, 9.0)],
            vec![
                row([1.0, -1.0, 0.0, 0.0, 0.0, 0.0], 1.0, 1.0),
                row([0.0, 0.0, 1.0, 1.0, 0.0, 0.0], -inf, 0.5),
            ],
            vec![row([0.0, 0.0, 0.0, 0.0, 1.0, 1.0], 2.0, inf)],
            vec![row(unit(5), 1.8, 1.8)],
        ],
    );
    let rows: Vec<_> = p.levels.iter().map(|l| p.level_rows(l)).collect();
    let names: Vec<std::sync::Arc<str>> = p.levels.iter().map(|l| l.name.as_str().into()).collect();
    let inputs: Vec<_> = names
        .iter()
        .zip(&rows)
        .map(|(name, rows)| super::LevelInput { name, rows })
        .collect();
    let w = [1.0; 6];
    let mut ws = super::Workspace::new();
    let far = std::time::Instant::now() + std::time::Duration::from_secs(3600);
    // Cold solves: each repeats the last from nothing, so the cuts can be
    // compared bit for bit.
    let opts = SolveOptions {
        warm_start: false,
        ..SolveOptions::default().with_deadline(far)
    };
    let solve = |ws: &mut super::Workspace, at: Option<usize>| {
        test_clock::expire_at(at);
        let s = super::solve_levels(6, &w, &inputs, &opts, ws).expect("converges");
        (s, test_clock::checks())
    };
    let (full, checks) = solve(&mut ws, None);
    assert!(full.complete, "{:?}", full.levels);
    assert!(
        full.levels[1].iterations >= 3 && full.levels[2].iterations >= 2,
        "the levels must take steps to be cut inside: {:?}",
        full.levels
    );
    // By the number of levels solved: the answer when the deadline
    // passed just before the next level (or the final step), at its
    // first check; every later check up to the next level must give it.
    let mut before: Vec<Option<Vec<f64>>> = vec![None; 6];
    let mut inside = vec![0; 6];
    for at in 0..checks {
        let (s, _) = solve(&mut ws, Some(at));
        assert!(!s.complete, "deadline at check {at}: {:?}", s.levels);
        let solved = s
            .levels
            .iter()
            .take_while(|l| l.status == LevelStatus::Solved)
            .count();
        assert!(
            s.levels[solved..]
                .iter()
                .all(|l| l.status == LevelStatus::NotReached),
            "deadline at check {at}: {:?}",
            s.levels
        );
        for (l, r) in s.levels.iter().zip(&rows) {
            assert!(
                (l.slack_norm - r.violation_norm(&s.qdot)).abs() <= 1e-12,
                "deadline at check {at}: {l:?} at {:?}",
                s.qdot
            );
        }
        match &before[solved] {
            None => before[solved] = Some(s.qdot.clone()),
            Some(x) => {
                inside[solved] += 1;
                assert_eq!(
                    &s.qdot,
                    x,
                    "deadline at check {at}, inside {}: not the answer of the levels before it",
                    names.get(solved).map_or("the final step", |n| n)
                );
            }
        }
    }
    // Checks after a step: two or more inside l1, l2 and the final
    // step.
    assert!(
        inside[1] >= 2 && inside[2] >= 2 && inside[5] >= 2,
        "checks inside each level: {inside:?}"
    );
    // The answers before each cut, as known: l0 does not move q̇; l1
    // ends on the faces q̇₂ = q̇₃ = 1 with q̇₀ + 2 q̇₁ = 2 at least norm;
    // l4 leaves q̇₄ = 1, the final step 0.2.
    let got = |k: usize| before[k].clone().unwrap();
    assert_eq!(got(0), vec![0.0; 6]);
    assert_eq!(got(1), vec![0.0; 6]);
    assert_close(&got(2), &[0.4, 0.8, 1.0, 1.0, 0.0, 0.0]);
    assert_close(&got(5)[4..], &[1.0, 1.8]);
    assert_close(&full.qdot[4..], &[0.2, 1.8]);
    // Cut short or not, the workspace solves the next problem cold.
    let (again, _) = solve(&mut ws, None);
    assert_eq!(again.qdot, full.qdot);
}

#[test]
fn the_reference_path_reports_clarabel() {
    let p = problem(1, vec![vec![ProblemRow::new(vec![1.0], 1.0, 1.0)]]);
    let s = p
        .solve(&SolveOptions::default().with_method(Method::Clarabel))
        .unwrap();
    assert_eq!(s.levels[0].method, Method::Clarabel);
    // Solved at the first try: full accuracy, not the reduced one.
    assert_eq!(s.levels[0].status, crate::stack::LevelStatus::Solved);
    assert!((s.qdot[0] - 1.0).abs() < 1e-6);
}

#[test]
fn a_reused_workspace_gives_the_same_cold_answer() {
    let p = problem(
        3,
        vec![
            vec![ProblemRow::new(vec![1.0, 0.0, 0.0], -0.5, 0.5)],
            vec![ProblemRow::new(vec![1.0, 1.0, 1.0], 2.0, f64::INFINITY)],
            vec![ProblemRow::new(vec![1.0, -1.0, 0.0], 0.0, 0.0)],
        ],
    );
    let rows: Vec<_> = p.levels.iter().map(|l| p.level_rows(l)).collect();
    let names: Vec<std::sync::Arc<str>> = p.levels.iter().map(|l| l.name.as_str().into()).collect();
    let inputs: Vec<_> = names
        .iter()
        .zip(&rows)
        .map(|(name, rows)| super::super::levels::LevelInput { name, rows })
        .collect();
    let mut ws = super::Workspace::new();
    let cold = SolveOptions {
        warm_start: false,
        ..SolveOptions::default()
    };
    let w = [1.0; 3];
    let first = super::solve_levels(3, &w, &inputs, &cold, &mut ws).unwrap();
    let second = super::solve_levels(3, &w, &inputs, &cold, &mut ws).unwrap();
    assert_eq!(first.qdot, second.qdot);
    assert_close(&first.qdot, &[0.5, 0.5, 1.0]);
    // Warm, the same answer up to rounding.
    let warm = super::solve_levels(3, &w, &inputs, &SolveOptions::default(), &mut ws).unwrap();
    assert_close(&warm.qdot, &[0.5, 0.5, 1.0]);
}

/// After a new pin the working set keeps a row only if its projection onto
/// the new free directions lies outside the kept rows' span — exactly. The
/// three rows below are independent in q̇, but pinning q̇₃ leaves their
/// projections `(1, 0, 0)`, `(1, ε, 0)` and `(0, 1, 0)`: the third is
/// `((1, ε, 0) − (1, 0, 0)) / ε`. Subtracting the kept rows' projections
/// one at a time (they are far from orthogonal) leaves it almost whole.
#[test]
fn a_working_row_that_a_pin_makes_dependent_leaves_the_working_set() {
    // The test is relative to each row's norm: the same at any scale.
    for scale in [1.0, 1e-4, 1e4] {
        working_row_check_at_scale(scale);
    }
}

fn working_row_check_at_scale(scale: f64) {
    use super::hard::Active;
    let eps = 1e-3;
    let mut hard = crate::stack::Rows::new(4);
    for a in [[1.0, 0.0, 0.0, 0.0], [1.0, eps, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0]] {
        hard.push(&a.map(|v| v * scale), f64::NEG_INFINITY, 0.0).unwrap();
    }
    let mut pin = crate::stack::Rows::new(4);
    pin.push_equality(&[0.0, 0.0, 0.0, 1.0], 0.0).unwrap();
    let names = level_names(2);
    let inputs = level_inputs(&names, &[&hard, &pin]);
    let mut ws = super::Workspace::new();
    ws.reset(4, &[1.0; 4]);
    ws.fix_level(&inputs, 0, false, false);
    assert_eq!(ws.hard.rows.len(), 3);
    // All three on their bound at q̇ = 0, held.
    for row in 0..3 {
        ws.add_to_working_set(&inputs, Active { row, upper: true });
    }
    ws.fix_level(&inputs, 1, false, false);
    assert_eq!(ws.pins.p, 3);
    let kept: Vec<usize> = ws.work.rows.iter().map(|b| b.row).collect();
    assert_eq!(
        kept,
        vec![0, 1],
        "scale {scale}: the dependent third row must leave"
    );
    assert_eq!(ws.work.factored, 2);
    // The factorisation kept with them is theirs: R's diagonal is the
    // distance of each to the ones before it.
    let qr = &ws.work.qr;
    assert!((qr.r(0, 0).abs() - scale).abs() < 1e-12 * scale);
    assert!((qr.r(1, 1).abs() - eps * scale).abs() < 1e-12 * scale);
    assert!(
        ws.hard
            .rows
            .iter()
            .zip([true, true, false])
            .all(|(h, w)| h.in_work == w)
    );
}

#[test]
fn a_blocking_row_in_the_working_rows_span_is_set_aside_until_one_leaves() {
    use super::hard::Active;
    // Two working rows, a third within 10⁻¹¹ of their span (set aside) and
    // a fourth 10⁻⁶ off it (taken in), at every scale.
    for scale in [1.0, 1e-4, 1e4] {
        let mut hard = crate::stack::Rows::new(4);
        for a in [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 1.0, 1e-11, 0.0],
            [1.0, 1.0, 1e-6, 0.0],
        ] {
            hard.push(&a.map(|v| v * scale), f64::NEG_INFINITY, 0.0).unwrap();
        }
        let names = level_names(1);
        let inputs = level_inputs(&names, &[&hard]);
        let mut ws = super::Workspace::new();
        ws.reset(4, &[1.0; 4]);
        ws.fix_level(&inputs, 0, false, false);
        for row in 0..2 {
            ws.add_to_working_set(&inputs, Active { row, upper: true });
        }
        ws.factor_working_set();
        let ops = ws.work.qr.ops();
        ws.admit_to_working_set(&inputs, Active { row: 2, upper: true });
        let working: Vec<usize> = ws.work.rows.iter().map(|b| b.row).collect();
        assert_eq!(working, vec![0, 1], "scale {scale}");
        assert!(ws.hard.rows[2].set_aside && !ws.hard.rows[2].in_work);
        assert_eq!(ws.work.proj.len(), 2 * 4);
        assert_eq!(
            (ws.work.qr.len(), ws.work.qr.ops()),
            (2, ops),
            "the factorisation as it was"
        );
        ws.admit_to_working_set(&inputs, Active { row: 3, upper: true });
        let working: Vec<usize> = ws.work.rows.iter().map(|b| b.row).collect();
        assert_eq!(working, vec![0, 1, 3], "scale {scale}");
        assert!(ws.hard.rows[3].in_work && !ws.hard.rows[3].set_aside);
        // A row leaves: the span changed, the row set aside may block again.
        ws.factor_working_set();
        ws.remove_from_working_set(0);
        assert!(!ws.hard.rows[2].set_aside && ws.work.set_aside.is_empty());
        // Unfactored (after new pins, say), a row is taken in unchecked.
        ws.work.factored = usize::MAX;
        ws.admit_to_working_set(&inputs, Active { row: 2, upper: true });
        assert!(ws.hard.rows[2].in_work && !ws.hard.rows[2].set_aside);
    }
}

#[test]
fn removing_a_working_row_updates_the_factorisation_in_place() {
    use super::hard::Active;
    let n = 6;
    let mut hard = crate::stack::Rows::new(n);
    for i in 0..5 {
        let a: Vec<f64> = (0..n)
            .map(|j| ((i * n + j) as f64 * 0.71).sin() + if i == j { 2.0 } else { 0.0 })
            .collect();
        hard.push(&a, f64::NEG_INFINITY, 0.0).unwrap();
    }
    let names = level_names(1);
    let inputs = level_inputs(&names, &[&hard]);
    let fresh = |removed: usize| {
        let mut ws = super::Workspace::new();
        ws.reset(n, &[1.0; 6]);
        ws.fix_level(&inputs, 0, false, false);
        for row in (0..5).filter(|&r| r != removed) {
            ws.add_to_working_set(&inputs, Active { row, upper: true });
        }
        ws.work.factored = usize::MAX;
        ws.factor_working_set();
        (0..4).map(|i| ws.work.qr.r(i, i).abs()).collect::<Vec<f64>>()
    };
    for removed in 0..5 {
        let mut ws = super::Workspace::new();
        ws.reset(n, &[1.0; 6]);
        ws.fix_level(&inputs, 0, false, false);
        for row in 0..5 {
            ws.add_to_working_set(&inputs, Active { row, upper: true });
            ws.factor_working_set();
        }
        let epoch = ws.work.epoch;
        ws.remove_from_working_set(removed);
        assert_eq!(ws.work.factored, 4, "the factorisation stays current");
        ws.factor_working_set();
        assert_eq!(ws.work.epoch, epoch, "no factorisation anew");
        // Qᵀ takes each remaining row's projection to its column of R, and
        // R's diagonal is that of a factorisation anew, up to signs.
        for i in 0..4 {
            let mut v = ws.work.proj[i * n..(i + 1) * n].to_vec();
            ws.work.qr.apply_qt_from(&mut v, 0);
            for (k, v) in v.iter().enumerate() {
                let want = if k <= i { ws.work.qr.r(k, i) } else { 0.0 };
                assert!((v - want).abs() < 1e-12, "removed {removed}: row {i}, entry {k}");
            }
        }
        let diagonal: Vec<f64> = (0..4).map(|i| ws.work.qr.r(i, i).abs()).collect();
        for (a, b) in diagonal.iter().zip(fresh(removed)) {
            assert!((a - b).abs() < 1e-12, "removed {removed}: {diagonal:?}");
        }
    }
}

#[test]
fn a_removal_keeps_every_cached_product_and_brings_it_up_to_date() {
    // Two soft rows cache Qᵀu, one before the third working row joined,
    // one after. Removing working row 1 keeps both: each is brought up to
    // date by the transformations it has not seen, and equals Qᵀu made
    // anew under the updated factorisation.
    use super::hard::Active;
    let n = 5;
    let mut hard = crate::stack::Rows::new(n);
    for i in 0..3 {
        let a: Vec<f64> = (0..n)
            .map(|j| ((i * 7 + j) as f64).cos() + if i == j { 1.5 } else { 0.0 })
            .collect();
        hard.push(&a, f64::NEG_INFINITY, 0.0).unwrap();
    }
    let mut soft = crate::stack::Rows::new(n);
    soft.push_equality(&[1.0, 2.0, 0.0, -1.0, 0.5], 1.0).unwrap();
    soft.push_equality(&[0.0, 1.0, 1.0, 3.0, -2.0], 1.0).unwrap();
    let names = level_names(2);
    let inputs = level_inputs(&names, &[&hard, &soft]);
    let mut ws = super::Workspace::new();
    ws.reset(n, &[1.0; 5]);
    ws.fix_level(&inputs, 0, false, false);
    // Set the level up as solve_level does, without iterating.
    ws.level.rows = vec![0, 1];
    ws.level.qt_slot = vec![usize::MAX; 2];
    ws.level.qt_seen = vec![0; 2];
    ws.level.qt_epoch = vec![0; 2];
    ws.level.slot = vec![usize::MAX; 2];
    ws.work.epoch += 1;
    for row in 0..2 {
        ws.add_to_working_set(&inputs, Active { row, upper: true });
    }
    ws.factor_working_set();
    let o0 = ws.ensure_working_qt(&soft, 0);
    ws.add_to_working_set(&inputs, Active { row: 2, upper: true });
    ws.factor_working_set();
    let o1 = ws.ensure_working_qt(&soft, 1);
    assert_eq!((ws.level.qt_seen[0], ws.level.qt_seen[1]), (2, 3));
    let epoch = ws.work.epoch;
    ws.remove_from_working_set(1);
    ws.factor_working_set();
    assert_eq!(ws.work.epoch, epoch, "no factorisation anew");
    for (k, o) in [(0, o0), (1, o1)] {
        assert_eq!(ws.ensure_working_qt(&soft, k), o);
        assert_eq!(ws.level.qt_seen[k], ws.work.qr.ops());
        let mut want = soft.row(k).a.to_vec();
        ws.work.qr.apply_qt_from(&mut want, 0);
        let got = &ws.level.qt[o..o + n];
        assert!(
            got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-14),
            "row {k}: {got:?} vs {want:?}"
        );
    }
}

#[test]
fn a_step_too_short_to_move_the_point_ends_the_level() {
    // x1 = 1 is pinned. Below, x0 = 1e-6 pulls x0 up while
    // 1e12 x0 + x1 ≤ 1 sits exactly at its bound: the line search stops
    // about 1e-24 along, a move that rounds away in the row's value (1 +
    // 1e-18 = 1), so every iteration would see the same point again.
    let p = problem(
        2,
        vec![
            vec![ProblemRow::new(vec![0.0, 1.0], 1.0, 1.0)],
            vec![
                ProblemRow::new(vec![1.0, 0.0], 1e-6, 1e-6),
                ProblemRow::new(vec![1e12, 1.0], f64::NEG_INFINITY, 1.0),
            ],
        ],
    );
    let s = solve(&p);
    assert!(s.levels[1].iterations <= 3, "{:?}", s.levels[1]);
    // The optimum: x0 = 1e-6 / (1 + 1e24).
    assert!(s.qdot[0].abs() < 1e-28, "{:?}", s.qdot);
    assert_eq!(s.qdot[1], 1.0);
}

/// The screening numbers are bounds: after a solve, every hard row's
/// `clear` less the path moved since in its chunk's columns, and every
/// chunk's, is at most the point's distance to the row's nearer plane (a
/// row, or a chunk, it claims cannot be reached must be that far away).
#[test]
fn every_screening_number_bounds_the_distance_to_its_rows_planes() {
    let n = 8;
    let mut checked = 0;
    for seed in 0..20 {
        let mut rng = crate::rng::Rng::new(900 + seed);
        let random_row = |rng: &mut crate::rng::Rng| (0..n).map(|_| rng.range(-1.0, 1.0)).collect::<Vec<_>>();
        let limits = (0..n)
            .map(|i| {
                let mut a = vec![0.0; n];
                a[i] = 1.0;
                ProblemRow::new(a, -0.3, 0.3)
            })
            .collect();
        // Rows of every scale: a bound taken in the wrong units shows.
        let obstacles = (0..40)
            .map(|_| {
                let scale = 10f64.powf(rng.range(-1.0, 1.0));
                let a = random_row(&mut rng).iter().map(|v| v * scale).collect();
                ProblemRow::new(a, scale * rng.range(-0.4, 0.05), f64::INFINITY)
            })
            .collect();
        let task = (0..5)
            .map(|_| {
                let b = rng.range(-1.0, 1.0);
                ProblemRow::new(random_row(&mut rng), b, b)
            })
            .collect();
        let p = problem(n, vec![limits, obstacles, task]);
        let rows: Vec<_> = p.levels.iter().map(|l| p.level_rows(l)).collect();
        let names = level_names(rows.len());
        let inputs = level_inputs(&names, &rows.iter().collect::<Vec<_>>());
        let mut ws = super::Workspace::new();
        let cold = SolveOptions {
            warm_start: false,
            ..SolveOptions::default()
        };
        let s = super::solve_levels(n, &[1.0; 8], &inputs, &cold, &mut ws).unwrap();
        assert!(s.complete, "seed {seed}: {:?}", s.levels);
        let mut start = 0;
        for chunk in &ws.hard.chunks {
            let moved = ws.hard.span_moved[chunk.span];
            let mut nearest = f64::INFINITY;
            for j in start..chunk.end {
                let h = &ws.hard.rows[j];
                let alpha = crate::stack::dense::dot(h.a(&inputs), &ws.x);
                let distance = (alpha - h.lo).min(h.hi - alpha).max(0.0) / h.norm;
                assert!(
                    ws.hard.clear[j] - moved <= distance + 1e-12,
                    "seed {seed}, row {j}: bound {} > distance {distance}",
                    ws.hard.clear[j] - moved
                );
                nearest = nearest.min(distance);
                checked += 1;
            }
            assert!(
                chunk.clear - moved <= nearest + 1e-12,
                "seed {seed}: a chunk's bound"
            );
            start = chunk.end;
        }
        assert!(
            ws.hard.span_moved.iter().any(|m| *m > 0.0),
            "seed {seed}: q̇ moved"
        );
    }
    assert!(checked > 20 * 40, "{checked} hard rows checked");
}

/// Working rows of very different scales (1e4 and 1e-4), orthogonal: they
/// do not depend on each other, and a model row with a genuine free part
/// of 1e-3 keeps it. A rounding threshold from the raw diagonal of the
/// working set's `R` (ratio 1e8) once took that part for rounding and left
/// q̇₂ at 0.
#[test]
fn working_rows_of_very_different_scales_leave_a_small_free_part() {
    let p = problem(
        3,
        vec![
            (0..3)
                .map(|j| {
                    let mut a = vec![0.0; 3];
                    a[j] = 1.0;
                    ProblemRow::new(a, -10.0, 10.0)
                })
                .collect(),
            vec![
                ProblemRow::new(vec![1e4, 0.0, 0.0], f64::NEG_INFINITY, 0.0),
                ProblemRow::new(vec![0.0, 1e-4, 0.0], f64::NEG_INFINITY, 0.0),
            ],
            vec![
                ProblemRow::new(vec![1e4, 0.0, 0.0], 1e4, 1e4),
                ProblemRow::new(vec![0.0, 1.0, 1e-3], 1e-3, 1e-3),
            ],
        ],
    );
    let s = solve(&p);
    assert_close(&s.qdot, &[0.0, 0.0, 1.0]);
}

/// Two pins that nearly depend on each other (x₀ = 0 and x₀ + 2·10⁻⁹ x₁ =
/// 0), then a row `x₀ + 10⁻⁶ x₂ = 10⁻⁶`: its part in the pins' span lies
/// along the well-determined x₀, so its rounding there is about ε, and its
/// free part of 10⁻⁶ is a direction. A threshold from the pins' worst
/// dependence alone (ε·5·10⁸) once dropped it and left q̇₂ at 0.
#[test]
fn a_row_along_a_well_determined_pin_keeps_its_small_free_part() {
    let p = problem(
        3,
        vec![
            vec![
                ProblemRow::new(vec![1.0, 0.0, 0.0], 0.0, 0.0),
                ProblemRow::new(vec![1.0, 2e-9, 0.0], 0.0, 0.0),
            ],
            vec![ProblemRow::new(vec![1.0, 0.0, 1e-6], 1e-6, 1e-6)],
        ],
    );
    let s = solve(&p);
    assert!((s.qdot[2] - 1.0).abs() < 1e-9, "{:?}", s.qdot);
    assert!(s.levels[1].slack_norm < 1e-15, "{:?}", s.levels);
}
