//! The active-set solver's iteration limit, reached on purpose: a level
//! that needs more than `100 + 5(n + m)` iterations
//! (`docs/DESIGN.md#active-set`) is handed, with the whole solve, to the
//! Clarabel cascade, every level reports [`Method::Clarabel`], and the
//! answer is the cascade's and the exact one.
//!
//! The stack: a regular polygon of `K` facets `cos θₖ x + sin θₖ y ≤ 1` as
//! the top level, then two equality rows pulling q̇ far out to the left and
//! up, the leftward one weakly. Their least-squares step from q̇ = 0 points
//! almost straight left and meets the polygon at about 180°; the optimum
//! lies near 90°. A primal active-set method walks the boundary between
//! the two, one facet at a time: each facet costs a ratio-test stop at its
//! far vertex and a multiplier drop there, two iterations, so the walk takes
//! about `2 · K / 4` of them while the limit for n = 2 variables and m = 2
//! rows is 120.

use taskstack::stack::{LevelStatus, Method, Problem, ProblemLevel, ProblemRow, Solution, SolveOptions};

/// Weight of the leftward pull (as a row scale) and how far left it pulls.
const EPS: f64 = 0.01;
const FAR_LEFT: f64 = 1e4;
/// How far up the other row pulls.
const UP: f64 = 100.0;

fn facet_angle(k: usize, facets: usize) -> f64 {
    2.0 * std::f64::consts::PI * k as f64 / facets as f64
}

fn polygon_problem(facets: usize) -> Problem {
    let rows = (0..facets)
        .map(|k| {
            let (s, c) = facet_angle(k, facets).sin_cos();
            ProblemRow::new(vec![c, s], f64::NEG_INFINITY, 1.0)
        })
        .collect();
    Problem {
        n: 2,
        weights: None,
        levels: vec![
            ProblemLevel {
                name: "polygon".into(),
                rows,
            },
            ProblemLevel {
                name: "pull".into(),
                rows: vec![
                    ProblemRow::new(vec![0.0, 1.0], UP, UP),
                    ProblemRow::new(vec![EPS, 0.0], -EPS * FAR_LEFT, -EPS * FAR_LEFT),
                ],
            },
        ],
    }
}

/// `½[(y − UP)² + EPS²(x + FAR_LEFT)²]`, the pull level's objective.
fn objective([x, y]: [f64; 2]) -> f64 {
    0.5 * ((y - UP).powi(2) + (EPS * (x + FAR_LEFT)).powi(2))
}

/// The exact optimum over the polygon, independently of both solvers: the
/// pull's unconstrained optimum is outside, so the optimum is on the
/// boundary; the objective's minimum over each edge (a convex quadratic in
/// the edge's parameter, clamped to the edge), best over all edges.
fn exact_optimum(facets: usize) -> [f64; 2] {
    // Vertex k is where facets k and k + 1 meet, at radius 1 / cos(π/K).
    let r = 1.0 / (std::f64::consts::PI / facets as f64).cos();
    let vertex = |k: usize| {
        let a = facet_angle(k, facets) + std::f64::consts::PI / facets as f64;
        [r * a.cos(), r * a.sin()]
    };
    let (w2x, w2y) = (EPS * EPS, 1.0);
    let mut best = ([f64::NAN; 2], f64::INFINITY);
    for k in 0..facets {
        let (p, q) = (vertex(k), vertex((k + 1) % facets));
        let d = [q[0] - p[0], q[1] - p[1]];
        // f(p + t d): gradient of ½ Σ wᵢ (xᵢ − cᵢ)² with c = (−FAR_LEFT, UP).
        let num = -(w2x * (p[0] + FAR_LEFT) * d[0] + w2y * (p[1] - UP) * d[1]);
        let den = w2x * d[0] * d[0] + w2y * d[1] * d[1];
        let t = (num / den).clamp(0.0, 1.0);
        let x = [p[0] + t * d[0], p[1] + t * d[1]];
        let f = objective(x);
        if f < best.1 {
            best = (x, f);
        }
    }
    best.0
}

fn methods(s: &Solution) -> Vec<Method> {
    s.levels.iter().map(|l| l.method).collect()
}

fn gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A polygon of 720 facets: the walk from about 180° to about 90° takes
/// some 350 iterations, past the limit of 120, and the solve falls back.
#[test]
fn a_level_past_its_iteration_limit_is_solved_by_the_cascade() {
    let facets = 720;
    let p = polygon_problem(facets);
    let s = p.solve(&SolveOptions::default()).unwrap();
    assert_eq!(
        methods(&s),
        [Method::Clarabel; 2],
        "the active set should have given up: {:?}",
        s.levels
    );
    assert!(s.complete, "{:?}", s.levels);
    assert!(
        s.levels
            .iter()
            .all(|l| l.status == LevelStatus::Solved || l.status == LevelStatus::AlmostSolved)
    );
    assert!(
        s.levels[1].iterations > 0,
        "an interior-point solve: {:?}",
        s.levels[1]
    );
    // The cascade asked for directly gives the same answer: the fallback is
    // the cascade, run on the whole stack.
    let cascade = p
        .solve(&SolveOptions::default().with_method(Method::Clarabel))
        .unwrap();
    assert_eq!(methods(&cascade), [Method::Clarabel; 2]);
    assert!(
        gap(&s.qdot, &cascade.qdot) <= 1e-12,
        "fallback {:?} vs cascade {:?}",
        s.qdot,
        cascade.qdot
    );
    // And it is the exact optimum, within the cascade's widening.
    let exact = exact_optimum(facets);
    assert!(
        gap(&s.qdot, &exact) <= 1e-5,
        "fallback {:?} vs exact {exact:?}",
        s.qdot
    );
    // Near 90°, on the boundary: far from where the walk started.
    let angle = s.qdot[1].atan2(s.qdot[0]).to_degrees();
    assert!((90.0..92.0).contains(&angle), "optimum at {angle}°");
    // The polygon holds, within the cascade's widening δ' = 2·10⁻⁷ on each
    // of the two facets at the optimum.
    assert!(s.levels[0].slack_norm <= 1e-6, "{:?}", s.levels[0]);
}

/// The same stack with few facets: a walk well inside the limit, which the
/// active set finishes itself, exactly, counting about two iterations per
/// facet walked.
#[test]
fn a_short_walk_stays_with_the_active_set() {
    // 216 facets: about 109 iterations, past 100 and inside the limit of
    // 120 that n + m sets.
    for facets in [12, 24, 48, 96, 216] {
        let p = polygon_problem(facets);
        let s = p.solve(&SolveOptions::default()).unwrap();
        assert_eq!(
            methods(&s),
            [Method::ActiveSet; 2],
            "{facets} facets: {:?}",
            s.levels
        );
        assert!(s.complete, "{facets} facets: {:?}", s.levels);
        let exact = exact_optimum(facets);
        assert!(
            gap(&s.qdot, &exact) <= 1e-9,
            "{facets} facets: {:?} vs exact {exact:?}",
            s.qdot
        );
        // A quarter turn of facets, two iterations each (give or take the
        // first and last).
        let walked = facets / 4;
        let iterations = s.levels[1].iterations as usize;
        println!("{facets} facets: {iterations} iterations");
        assert!(
            iterations + 4 >= 2 * walked && iterations <= 2 * walked + 8,
            "{facets} facets: {iterations} iterations"
        );
    }
}
