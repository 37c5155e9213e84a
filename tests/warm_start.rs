//! The warm start across solves of a `Stack`: each cycle's answer equals a
//! cold solve of the same rows, the guess is used where it can be, and it
//! is rejected — the level solved cold — where the rows moved too far.

#[path = "../benches/common/paper_shaped.rs"]
mod paper_shaped;

use taskstack::Result;
use taskstack::rng::Rng;
use taskstack::stack::{
    Constraint, LevelReport, Method, Problem, Rows, Solution, SolveOptions, Stack, WarmStart,
};

/// A constraint that copies level `k` of the cycle's problem.
struct LevelOf(usize);

impl Constraint<Problem> for LevelOf {
    fn fill(&mut self, ctx: &Problem, out: &mut Rows) -> Result<()> {
        for r in &ctx.levels[self.0].rows {
            out.push(
                &r.a,
                r.lo.unwrap_or(f64::NEG_INFINITY),
                r.hi.unwrap_or(f64::INFINITY),
            )?;
        }
        Ok(())
    }
}

fn stack_for(p: &Problem) -> Stack<Problem> {
    let mut stack = Stack::new(p.n).unwrap();
    for (k, level) in p.levels.iter().enumerate() {
        let id = stack.add_level(level.name.clone());
        stack.add_constraint(id, "rows", LevelOf(k)).unwrap();
    }
    stack
}

/// One control cycle later: every coefficient and bound moved a little.
fn drift(p: &mut Problem, rng: &mut Rng, size: f64) {
    for level in p.levels.iter_mut().skip(1) {
        for r in &mut level.rows {
            r.a.iter_mut().for_each(|v| *v += rng.range(-size, size));
            let shift = rng.range(-size, size);
            let equality = r.lo == r.hi;
            r.lo = r.lo.map(|v| v + shift);
            r.hi = if equality { r.lo } else { r.hi.map(|v| v + shift) };
        }
    }
}

/// The warm answer against a cold solve of the same rows: q̇ and every
/// level's slack.
fn assert_same(warm: &Solution, cold: &Solution, what: &str) {
    assert!(
        warm.complete && cold.complete,
        "{what}: {:?} / {:?}",
        warm.levels,
        cold.levels
    );
    assert!(
        warm.levels.iter().all(|l| l.method == Method::ActiveSet),
        "{what}: the active set must have answered: {:?}",
        warm.levels
    );
    let scale = 1.0 + cold.qdot.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (a, b)) in warm.qdot.iter().zip(&cold.qdot).enumerate() {
        assert!((a - b).abs() <= 1e-8 * scale, "{what}: q̇[{i}] {a} warm, {b} cold");
    }
    for (w, c) in warm.levels.iter().zip(&cold.levels) {
        assert!(
            (w.slack_norm - c.slack_norm).abs() <= 1e-8 * (1.0 + c.slack_norm),
            "{what}: level {} slack {} warm, {} cold",
            w.name,
            w.slack_norm,
            c.slack_norm
        );
    }
}

fn outcomes(levels: &[LevelReport], outcome: WarmStart) -> usize {
    levels.iter().filter(|l| l.warm_start == outcome).count()
}

/// Runs `cycles` cycles of a drifting shaped stack with the warm start and
/// returns the outcomes' counts (held, adjusted, rejected) and the
/// iterations of the warm and the cold solves.
fn run(n: usize, m: usize, seed: u64, cycles: usize, size: f64) -> ([usize; 3], u32, u32) {
    let mut p = paper_shaped::shaped(n, m, seed, 0.05);
    let mut stack = stack_for(&p);
    let mut rng = Rng::new(seed ^ 0xD81F7);
    let mut counts = [0; 3];
    let (mut warm_iterations, mut cold_iterations) = (0, 0);
    for cycle in 0..cycles {
        let warm = stack.solve(&p, &SolveOptions::default()).unwrap();
        let cold = stack
            .problem(&p)
            .unwrap()
            .solve(&SolveOptions::default())
            .unwrap();
        assert_same(&warm, &cold, &format!("n {n}, m {m}, seed {seed}, cycle {cycle}"));
        if cycle == 0 {
            assert!(warm.levels.iter().all(|l| l.warm_start == WarmStart::Cold));
        }
        assert!(cold.levels.iter().all(|l| l.warm_start == WarmStart::Cold));
        for (k, outcome) in [WarmStart::Held, WarmStart::Adjusted, WarmStart::Rejected]
            .into_iter()
            .enumerate()
        {
            counts[k] += outcomes(&warm.levels, outcome);
        }
        warm_iterations += warm.levels.iter().map(|l| l.iterations).sum::<u32>();
        cold_iterations += cold.levels.iter().map(|l| l.iterations).sum::<u32>();
        drift(&mut p, &mut rng, size);
    }
    (counts, warm_iterations, cold_iterations)
}

#[test]
fn slowly_moving_stacks_keep_their_working_sets_and_their_answers() {
    let (mut held, mut warm, mut cold) = (0, 0, 0);
    for (n, m, seed) in [(17, 10, 3), (17, 50, 4), (35, 100, 5), (12, 30, 6)] {
        let (counts, w, c) = run(n, m, seed, 30, 1e-4);
        println!(
            "n {n}, m {m}, seed {seed}: held/adjusted/rejected {counts:?}, iterations {w} warm, {c} cold"
        );
        held += counts[0];
        warm += w;
        cold += c;
    }
    assert!(held > 100, "the guesses held only {held} times");
    assert!(warm * 2 < cold, "warm {warm} iterations, cold {cold}");
}

#[test]
fn guesses_that_no_longer_fit_are_rejected_and_the_answer_stays_exact() {
    // Large jumps between cycles: the last working set's bounds are often
    // out of reach of the rows that hold now.
    let mut rejected = 0;
    for (n, m, seed) in [(17, 50, 11), (17, 10, 12), (35, 100, 13)] {
        let (counts, _, _) = run(n, m, seed, 25, 0.05);
        println!("n {n}, m {m}, seed {seed}: held/adjusted/rejected {counts:?}");
        rejected += counts[2];
    }
    assert!(rejected > 0, "no guess was rejected");
}

#[test]
fn without_the_warm_start_every_level_is_solved_cold_and_identically() {
    let mut p = paper_shaped::shaped(17, 50, 21, 0.05);
    let mut stack = stack_for(&p);
    let mut rng = Rng::new(77);
    let options = SolveOptions {
        warm_start: false,
        ..SolveOptions::default()
    };
    for _ in 0..10 {
        let s = stack.solve(&p, &options).unwrap();
        let cold = stack.problem(&p).unwrap().solve(&options).unwrap();
        assert!(s.levels.iter().all(|l| l.warm_start == WarmStart::Cold));
        assert_eq!(s.qdot, cold.qdot);
        drift(&mut p, &mut rng, 1e-4);
    }
}

#[test]
fn a_change_in_an_earlier_level_row_count_is_not_guessed_across() {
    let mut p = paper_shaped::shaped(17, 50, 31, 0.05);
    let mut stack = stack_for(&p);
    stack.solve(&p, &SolveOptions::default()).unwrap();
    let again = stack.solve(&p, &SolveOptions::default()).unwrap();
    assert!(
        again.levels.iter().any(|l| l.warm_start.tried()),
        "the same rows again: some level tries its guess: {:?}",
        again.levels
    );
    // One more obstacle row: the guesses of the levels below the collision
    // level name rows by their index there, which now may mean another row.
    let extra = p.levels[1].rows[0].clone();
    p.levels[1].rows.insert(0, extra);
    let changed = stack.solve(&p, &SolveOptions::default()).unwrap();
    let cold = stack
        .problem(&p)
        .unwrap()
        .solve(&SolveOptions::default())
        .unwrap();
    assert_same(&changed, &cold, "one row more");
    for l in &changed.levels[2..] {
        assert_eq!(l.warm_start, WarmStart::Cold, "level {}", l.name);
    }
}

#[test]
fn problem_solve_is_cold_even_when_asked_to_warm_start() {
    let p = paper_shaped::shaped(17, 50, 41, 0.05);
    let first = p.solve(&SolveOptions::default()).unwrap();
    let second = p.solve(&SolveOptions::default()).unwrap();
    assert!(second.levels.iter().all(|l| l.warm_start == WarmStart::Cold));
    assert_eq!(first.qdot, second.qdot);
    assert_eq!(
        first.levels.iter().map(|l| l.iterations).collect::<Vec<_>>(),
        second.levels.iter().map(|l| l.iterations).collect::<Vec<_>>()
    );
}

/// The same rows again: a level that took steps last time tries its last
/// working set, and mostly finds it optimal at once (the move onto it, one
/// step, a few more where rows meet degenerately at the optimum). Where
/// more rows meet at the optimum than it has free directions, the point a
/// level starts from may sit on the bound of a row outside that set, and
/// the move onto the guess cross it by a rounding error: the row joins the
/// working set, or the guess is rejected. Which levels meet such a vertex
/// turns on rounding, so the rates are taken over 60 stacks (70 % held,
/// 22 % rejected when this was written).
#[test]
fn the_same_rows_again_are_solved_on_the_guessed_working_sets() {
    let (mut held, mut tried, mut warm, mut cold) = (0, 0, 0, 0);
    let shapes = [(17, 10), (17, 50), (35, 100), (12, 30), (17, 200)];
    for (n, m, seed) in shapes
        .into_iter()
        .flat_map(|(n, m)| (100..112).map(move |s| (n, m, s)))
    {
        let p = paper_shaped::shaped(n, m, seed, 0.05);
        let mut stack = stack_for(&p);
        let first = stack.solve(&p, &SolveOptions::default()).unwrap();
        let again = stack.solve(&p, &SolveOptions::default()).unwrap();
        assert_same(&again, &first, &format!("n {n}, m {m}, seed {seed}"));
        for (f, a) in first.levels.iter().zip(&again.levels) {
            assert_eq!(f.warm_start, WarmStart::Cold);
            let what = format!(
                "n {n}, m {m}, seed {seed}, level {}: {} iterations cold",
                f.name, f.iterations
            );
            if f.iterations < 2 {
                assert_eq!(a.warm_start, WarmStart::Cold, "{what}");
                continue;
            }
            assert!(a.warm_start.tried(), "{what}: not tried");
            tried += 1;
            if a.warm_start == WarmStart::Held {
                held += 1;
                // The move onto the guess counts as one iteration, and one
                // more at least finds it optimal.
                assert!(
                    a.iterations >= 2 && a.iterations <= f.iterations,
                    "{what}: {} warm",
                    a.iterations
                );
                warm += a.iterations;
                cold += f.iterations;
            }
        }
    }
    println!("{held} of {tried} held; {warm} iterations warm where held, {cold} cold");
    assert!(tried >= 100 && 3 * held >= 2 * tried, "{held} of {tried} held");
    assert!(3 * warm <= cold, "{warm} iterations warm, {cold} cold");
}

#[test]
fn a_level_more_starts_every_level_cold() {
    let p = paper_shaped::shaped(17, 50, 51, 0.05);
    let mut stack = stack_for(&p);
    stack.solve(&p, &SolveOptions::default()).unwrap();
    let again = stack.solve(&p, &SolveOptions::default()).unwrap();
    assert!(
        again.levels.iter().any(|l| l.warm_start.tried()),
        "{:?}",
        again.levels
    );
    // A last level of its own (the previous final step's guess would sit at
    // its index).
    let extra = stack.add_level("extra");
    let mut rows = Rows::new(17);
    rows.push_equality(&[1.0; 17], 0.3).unwrap();
    stack.add_rows(extra, "sum", rows).unwrap();
    let more = stack.solve(&p, &SolveOptions::default()).unwrap();
    assert!(
        more.levels.iter().all(|l| l.warm_start == WarmStart::Cold),
        "{:?}",
        more.levels
    );
    let cold = stack
        .problem(&p)
        .unwrap()
        .solve(&SolveOptions::default())
        .unwrap();
    assert_same(&more, &cold, "a level more");
}
