//! Row weights inside a level: both solvers minimise Σ w·v² within the
//! level, strict priority between levels, and a dumped problem replays to
//! the same answer.

use taskstack::stack::{Method, Problem, ProblemLevel, ProblemRow, Rows, SolveOptions, Stack};

fn solve(p: &Problem, method: Method) -> taskstack::stack::Solution {
    p.solve(&SolveOptions::default().with_method(method)).unwrap()
}

#[test]
fn a_weighted_level_settles_at_the_weighted_mean() {
    // min (x − 1)² + 3 (x − 3)²  →  x = (1 + 9) / 4.
    let p = Problem {
        n: 1,
        weights: None,
        levels: vec![ProblemLevel {
            name: "task".into(),
            rows: vec![
                ProblemRow::new(vec![1.0], 1.0, 1.0),
                ProblemRow::new(vec![1.0], 3.0, 3.0).with_weight(3.0),
            ],
        }],
    };
    for method in [Method::ActiveSet, Method::Clarabel] {
        let s = solve(&p, method);
        assert_eq!(s.levels[0].method, method);
        assert!((s.qdot[0] - 2.5).abs() < 1e-6, "{method:?}: {:?}", s.qdot);
        // The reported slack is the weighted one: √(1.5² + 3·0.5²).
        assert!((s.levels[0].slack_norm - 3f64.sqrt()).abs() < 1e-6);
    }
    // Unweighted, the same rows meet in the middle.
    let mut plain = p.clone();
    plain.levels[0].rows[1].weight = None;
    assert!((solve(&plain, Method::ActiveSet).qdot[0] - 2.0).abs() < 1e-9);
}

#[test]
fn a_weight_does_not_cross_priorities() {
    // Level 1: x ≤ 0.5. Level 2: x = 2 weighted 100, y = x + 1 → x stays 0.5.
    let p = Problem {
        n: 2,
        weights: None,
        levels: vec![
            ProblemLevel {
                name: "limit".into(),
                rows: vec![ProblemRow::new(vec![1.0, 0.0], f64::NEG_INFINITY, 0.5)],
            },
            ProblemLevel {
                name: "task".into(),
                rows: vec![
                    ProblemRow::new(vec![1.0, 0.0], 2.0, 2.0).with_weight(100.0),
                    ProblemRow::new(vec![-1.0, 1.0], 1.0, 1.0).with_weight(0.01),
                ],
            },
        ],
    };
    for method in [Method::ActiveSet, Method::Clarabel] {
        let s = solve(&p, method);
        assert!((s.qdot[0] - 0.5).abs() < 1e-6, "{method:?}: {:?}", s.qdot);
        assert!((s.qdot[1] - 1.5).abs() < 1e-6, "{method:?}: {:?}", s.qdot);
    }
}

#[test]
fn weights_trade_rows_of_a_level_against_each_other_as_brute_force_says() {
    // Two conflicting 2-D rows with weights w: the weighted least-squares
    // answer of [a1; a2] x = [b1; b2] is (AᵀWA)⁻¹AᵀWb.
    let (a1, b1, a2, b2) = ([1.0, 2.0], 1.0, [3.0, -1.0], 2.0);
    let (a3, b3) = ([1.0, 1.0], -1.0);
    for (w1, w2, w3) in [(1.0, 1.0, 1.0), (0.2, 5.0, 1.0), (7.0, 0.5, 2.0)] {
        let p = Problem {
            n: 2,
            weights: None,
            levels: vec![ProblemLevel {
                name: "ls".into(),
                rows: vec![
                    ProblemRow::new(a1.to_vec(), b1, b1).with_weight(w1),
                    ProblemRow::new(a2.to_vec(), b2, b2).with_weight(w2),
                    ProblemRow::new(a3.to_vec(), b3, b3).with_weight(w3),
                ],
            }],
        };
        let rows = [(a1, b1, w1), (a2, b2, w2), (a3, b3, w3)];
        let mut ata = [[0.0; 2]; 2];
        let mut atb = [0.0; 2];
        for (a, b, w) in rows {
            for i in 0..2 {
                atb[i] += w * a[i] * b;
                for j in 0..2 {
                    ata[i][j] += w * a[i] * a[j];
                }
            }
        }
        let det = ata[0][0] * ata[1][1] - ata[0][1] * ata[1][0];
        let x = [
            (ata[1][1] * atb[0] - ata[0][1] * atb[1]) / det,
            (ata[0][0] * atb[1] - ata[1][0] * atb[0]) / det,
        ];
        for method in [Method::ActiveSet, Method::Clarabel] {
            let s = solve(&p, method);
            for k in 0..2 {
                assert!(
                    (s.qdot[k] - x[k]).abs() < 1e-6,
                    "{method:?} w=({w1},{w2},{w3}): {:?} vs {x:?}",
                    s.qdot
                );
            }
        }
    }
}

#[test]
fn a_stack_entry_weight_matches_the_row_weight_and_its_dump_replays() {
    let mut stack: Stack<()> = Stack::new(1).unwrap();
    let l = stack.add_level("task");
    let mut one = Rows::new(1);
    one.push_equality(&[1.0], 1.0).unwrap();
    let mut three = Rows::new(1);
    three.push_equality(&[1.0], 3.0).unwrap();
    stack.add_rows(l, "one", one).unwrap();
    let h = stack.add_rows(l, "three", three).unwrap();
    assert!(stack.set_weight(h, 0.0).is_err());
    assert!(stack.set_weight(h, f64::NAN).is_err());
    stack.set_weight(h, 3.0).unwrap();
    assert_eq!(stack.weight(h), 3.0);
    let s = stack.solve(&(), &SolveOptions::default()).unwrap();
    assert!((s.qdot[0] - 2.5).abs() < 1e-9, "{:?}", s.qdot);
    let dumped = stack.problem(&()).unwrap();
    let replayed = Problem::from_json(&dumped.to_json()).unwrap();
    let r = replayed.solve(&SolveOptions::default()).unwrap();
    assert!((r.qdot[0] - s.qdot[0]).abs() < 1e-12);
    assert!((r.levels[0].slack_norm - s.levels[0].slack_norm).abs() < 1e-12);
}

#[test]
fn a_bad_weight_in_json_names_its_level_and_row() {
    for w in ["0", "-1", "-0.0"] {
        let text = format!(
            r#"{{"n": 1, "levels": [{{"name": "t", "rows": [{{"a": [1], "lo": 0, "hi": 0, "weight": {w}}}]}}]}}"#
        );
        let err = Problem::from_json(&text).map(|_| ()).unwrap_err().to_string();
        assert!(err.contains("`t`") && err.contains("row 0"), "{w}: {err}");
    }
}
