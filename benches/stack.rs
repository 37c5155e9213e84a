//! One full solve of a stack shaped like the paper's pick-and-place stack:
//! n = 17; joint-limit box rows; m obstacle-like inequality rows that q̇ = 0
//! satisfies for the most part; then 6, 12 and 3 equality rows.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskstack::stack::{Method, SolveOptions};

#[path = "common/paper_shaped.rs"]
mod paper_shaped;
use paper_shaped::paper_shaped;

/// Largest difference between two answers, relative with a floor of 1, over
/// q̇ and every level's slack norm.
fn difference(a: &taskstack::stack::Solution, b: &taskstack::stack::Solution) -> f64 {
    let rel = |x: f64, y: f64| (x - y).abs() / (1.0 + x.abs().max(y.abs()));
    let q = a.qdot.iter().zip(&b.qdot).map(|(x, y)| rel(*x, *y));
    let s = a
        .levels
        .iter()
        .zip(&b.levels)
        .map(|(x, y)| rel(x.slack_norm, y.slack_norm));
    q.chain(s).fold(0.0, f64::max)
}

fn full_solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("stack_solve");
    group.sample_size(20);
    let fast = SolveOptions::default().with_method(Method::ActiveSet);
    let reference = SolveOptions::default().with_method(Method::Clarabel);
    for m in [20, 100, 500, 2178] {
        let problem = paper_shaped(m, 7);
        let a = problem.solve(&fast).expect("the synthetic problem is valid");
        let r = problem.solve(&reference).expect("the synthetic problem is valid");
        assert!(
            a.complete && r.complete,
            "m = {m}: {:?} / {:?}",
            a.levels,
            r.levels
        );
        assert!(
            a.levels.iter().all(|l| l.method == Method::ActiveSet),
            "m = {m}: the active-set path fell back: {:?}",
            a.levels
        );
        // The cascade's widening δ moves its answer by about δ·(conditioning):
        // tests/fast_path.rs compares the two paths properly.
        let diff = difference(&a, &r);
        assert!(diff < 1e-5, "m = {m}: the two paths differ by {diff:e}");
        group.bench_with_input(BenchmarkId::new("active_set", m), &problem, |b, p| {
            b.iter(|| black_box(p.solve(&fast).unwrap()))
        });
        if m == 2178 {
            group.sample_size(10);
        }
        group.bench_with_input(BenchmarkId::new("clarabel_cascade", m), &problem, |b, p| {
            b.iter(|| black_box(p.solve(&reference).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, full_solve);
criterion_main!(benches);
