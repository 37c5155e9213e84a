//! A level whose unmarked rows cannot all be met is solved again with its
//! rows marked redundant taken in, from where it stopped; the answer is
//! still the lexicographic optimum of all its rows with the least norm —
//! the cascade's, which ignores the marks. Small random stacks: a box, then
//! a level with a row the box cannot meet (`q̇₀ ≥ 1.5`) and random rows,
//! about half of them marked.

use taskstack::rng::Rng;
use taskstack::stack::{Constraint, Method, Rows, SolveOptions, Stack};

struct Fixed(Rows);

impl Constraint<()> for Fixed {
    fn fill(&mut self, _: &(), out: &mut Rows) -> taskstack::Result<()> {
        out.extend_from(&self.0)
    }
}

#[test]
fn levels_solved_again_with_their_marked_rows_agree_with_the_cascade() {
    let mut rng = Rng::new(5);
    let mut with_marks = 0;
    for trial in 0..3000 {
        let n = 2 + (rng.uniform() * 3.0) as usize;
        let unit = |i: usize| {
            (0..n)
                .map(|j| if i == j { 1.0 } else { 0.0 })
                .collect::<Vec<f64>>()
        };
        let mut stack: Stack<()> = Stack::new(n).unwrap();
        let mut b = Rows::new(n);
        for i in 0..n {
            b.push(&unit(i), -1.0, 1.0).unwrap();
        }
        let top = stack.add_level("box");
        stack.add_constraint(top, "box", Fixed(b)).unwrap();
        let mut r = Rows::new(n);
        r.push(&unit(0), 1.5, f64::INFINITY).unwrap();
        let k = 1 + (rng.uniform() * 3.0) as usize;
        for j in 1..=k {
            let a: Vec<f64> = (0..n).map(|_| (rng.uniform() * 4.0).round() - 2.0).collect();
            let lo = (rng.uniform() * 6.0).round() - 2.0;
            r.push(&a, lo, f64::INFINITY).unwrap();
            if rng.uniform() < 0.6 {
                r.mark_redundant(j);
            }
        }
        with_marks += usize::from(r.redundant_count() > 0);
        let level = stack.add_level("marked");
        stack.add_constraint(level, "rows", Fixed(r)).unwrap();
        let s = stack.solve(&(), &SolveOptions::default()).unwrap();
        let c = stack
            .solve(&(), &SolveOptions::default().with_method(Method::Clarabel))
            .unwrap();
        assert!(s.complete && s.levels.iter().all(|l| l.method == Method::ActiveSet));
        for (i, (a, b)) in s.qdot.iter().zip(&c.qdot).enumerate() {
            assert!(
                (a - b).abs() < 1e-5,
                "trial {trial}: q̇[{i}] {a} active set, {b} cascade; {:?}",
                s.levels
            );
        }
    }
    assert!(with_marks > 1500, "{with_marks}");
}

/// A row marked redundant that its writer marked wrongly — the top level's
/// other rows do not imply it — is left out of the solve while those rows
/// hold, but the top level's report still counts its violation: the slack
/// is measured at the returned q̇ over every row of the level.
#[test]
fn a_wrongly_marked_top_row_still_counts_in_its_slack() {
    let mut top = Rows::new(2);
    top.push(&[1.0, 0.0], -1.0, f64::INFINITY).unwrap();
    top.push(&[0.0, 1.0], 0.5, f64::INFINITY).unwrap();
    top.mark_redundant(1);
    let mut stack: Stack<()> = Stack::new(2).unwrap();
    let level = stack.add_level("top");
    stack.add_constraint(level, "rows", Fixed(top)).unwrap();
    let s = stack.solve(&(), &SolveOptions::default()).unwrap();
    assert_eq!(s.qdot, vec![0.0, 0.0], "the marked row is left out");
    assert!((s.levels[0].slack_norm - 0.5).abs() < 1e-15, "{:?}", s.levels[0]);
}
