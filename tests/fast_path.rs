//! The active-set fast path against the reference Clarabel cascade: both
//! must give the same answer (`docs/DESIGN.md#lexicographic`) on random stacks, binding
//! inequalities, duplicate and zero rows and infeasible levels included, and
//! on the paper-shaped stacks of the bench.
//!
//! The active-set path is exact; the cascade keeps every earlier row within
//! `δ' = δ(1 + |r*|)` of its optimum, so its answer moves away from the exact
//! one by about `δ'` times the conditioning of the stack — linearly in δ
//! (halving δ halves the gap). On well-conditioned stacks that is far
//! below 1e-6; on some random stacks (nearly parallel rows from different
//! levels, large multipliers) it reaches 1e-5. The random-stack test
//! therefore allows, on top of 1e-6, the cascade's own measured sensitivity
//! to δ (the change of its answer when δ is divided by 10), and checks that
//! most cases agree within 1e-6 outright. Every case is checked on its own:
//! one whose cascade error cannot be estimated must agree within 1e-4, and
//! one the cascade cannot finish must agree on the levels it did solve.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use taskstack::rng::Rng;
use taskstack::stack::{LevelStatus, Method, Problem, ProblemLevel, ProblemRow, Solution, SolveOptions};

/// The draws these cases need, on the crate's seeded generator.
trait Draw {
    fn below(&mut self, k: usize) -> usize;
    fn chance(&mut self, p: f64) -> bool;
    fn vector(&mut self, n: usize) -> Vec<f64>;
}

impl Draw for Rng {
    fn below(&mut self, k: usize) -> usize {
        ((self.uniform() * k as f64) as usize).min(k - 1)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
    fn vector(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.range(-1.0, 1.0)).collect()
    }
}

/// A random stack: n ≤ 8 or n = 17, up to 5 levels mixing equalities,
/// one- and two-sided inequalities (some binding, some violated at q̇ = 0),
/// box rows, duplicate rows, zero rows and mutually infeasible equalities.
fn random_problem(seed: u64) -> Problem {
    let mut rng = Rng::new(seed);
    let n = if rng.chance(0.3) { 17 } else { 1 + rng.below(8) };
    let n_levels = 1 + rng.below(5);
    let mut levels = Vec::new();
    // Joint limits first, as in every robot stack (this also keeps the
    // reference's interior-point iterates bounded, see the module docs).
    let limits = (0..n)
        .map(|j| {
            let v = rng.range(0.3, 3.0);
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            ProblemRow::new(e, -v, v)
        })
        .collect();
    levels.push(ProblemLevel {
        name: "limits".into(),
        rows: limits,
    });
    for l in 1..n_levels {
        let mut rows: Vec<ProblemRow> = Vec::new();
        let count = 1 + rng.below(if n == 17 { 8 } else { n + 2 });
        for _ in 0..count {
            let kind = rng.below(10);
            let sparse = rng.chance(0.3);
            let mut a = rng.vector(n);
            if sparse {
                let keep = rng.below(n);
                a.iter_mut().enumerate().for_each(|(j, v)| {
                    if j != keep {
                        *v = 0.0
                    }
                });
            }
            let row = match kind {
                // Equality.
                0..=2 => {
                    let b = rng.range(-1.0, 1.0);
                    ProblemRow::new(a, b, b)
                }
                // One-sided inequality, often violated at 0 (binding).
                3 | 4 => {
                    let b = rng.range(-0.5, 1.0);
                    if rng.chance(0.5) {
                        ProblemRow::new(a, b, f64::INFINITY)
                    } else {
                        ProblemRow::new(a, f64::NEG_INFINITY, -b)
                    }
                }
                // Two-sided inequality (sometimes narrow, sometimes off 0).
                5 | 6 => {
                    let c = rng.range(-1.0, 1.0);
                    let w = if rng.chance(0.3) {
                        rng.range(0.0, 0.05)
                    } else {
                        rng.range(0.1, 1.5)
                    };
                    ProblemRow::new(a, c - w, c + w)
                }
                // A box row on one joint.
                7 => {
                    let j = rng.below(n);
                    let v = rng.range(0.05, 1.0);
                    let mut e = vec![0.0; n];
                    e[j] = 1.0;
                    ProblemRow::new(e, -v, v)
                }
                // A duplicate of an earlier row of this level (or a zero row).
                8 => {
                    if let Some(r) = rows.last().cloned() {
                        r
                    } else {
                        ProblemRow::new(vec![0.0; n], -1.0, 1.0)
                    }
                }
                // A zero row, satisfiable or not; or an equality contradicting
                // the previous row of the level.
                _ => {
                    if rng.chance(0.5) {
                        let lo = rng.range(-0.5, 0.5);
                        ProblemRow::new(vec![0.0; n], lo, lo.max(0.0) + 0.1)
                    } else if let Some(r) = rows.last().cloned() {
                        let b = rng.range(-1.0, 1.0);
                        ProblemRow::new(r.a, b, b)
                    } else {
                        ProblemRow::new(a, 0.3, 0.3)
                    }
                }
            };
            rows.push(row);
        }
        levels.push(ProblemLevel {
            name: format!("level {l}"),
            rows,
        });
    }
    let weights = rng
        .chance(0.3)
        .then(|| (0..n).map(|_| rng.range(0.2, 3.0)).collect());
    Problem { n, weights, levels }
}

/// The problem as one line of JSON, also written to the temp folder for
/// replaying with `solve_stack`.
fn dump(p: &Problem) -> String {
    let text = serde_json::to_string(p).unwrap();
    let path = std::env::temp_dir().join("taskstack-fast-path-failure.json");
    let _ = std::fs::write(&path, &text);
    format!("(written to {})", path.display())
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Every level's slack norm and every q̇ entry agree to `tol` (relative,
/// with a floor of 1).
fn assert_agree(p: &Problem, fast: &Solution, reference: &Solution, tol: f64) -> Result<(), String> {
    if !reference.complete {
        return Ok(());
    }
    if !fast.complete {
        return Err(format!("fast path incomplete: {:?}", fast.levels));
    }
    for (f, r) in fast.levels.iter().zip(&reference.levels) {
        if !close(f.slack_norm, r.slack_norm, tol) {
            return Err(format!(
                "level `{}`: slack {} (active set) vs {} (cascade)\n{}",
                f.name,
                f.slack_norm,
                r.slack_norm,
                dump(p)
            ));
        }
    }
    for (i, (a, b)) in fast.qdot.iter().zip(&reference.qdot).enumerate() {
        if !close(*a, *b, tol) {
            return Err(format!(
                "q̇[{i}]: {a} (active set) vs {b} (cascade)\nfast {:?}\nref  {:?}\n{}",
                fast.qdot,
                reference.qdot,
                dump(p)
            ));
        }
    }
    Ok(())
}

fn solve_both(p: &Problem) -> (Solution, Solution) {
    let fast = p.solve(&SolveOptions::default()).unwrap();
    let reference = p
        .solve(&SolveOptions::default().with_method(Method::Clarabel))
        .unwrap();
    (fast, reference)
}

#[path = "../benches/common/paper_shaped.rs"]
mod paper_shaped;

/// Largest difference over q̇ and the slack norms, relative with a floor of 1.
fn difference(a: &Solution, b: &Solution) -> f64 {
    let rel = |x: f64, y: f64| (x - y).abs() / (1.0 + x.abs().max(y.abs()));
    let q = a.qdot.iter().zip(&b.qdot).map(|(x, y)| rel(*x, *y));
    let s = a
        .levels
        .iter()
        .zip(&b.levels)
        .map(|(x, y)| rel(x.slack_norm, y.slack_norm));
    q.chain(s).fold(0.0, f64::max)
}

/// The cascade's own error, estimated from the change of its answer when δ
/// is divided by 10 and by 100 (the error is about linear in δ, and the
/// sharper solves are themselves less reliable: the larger change counts).
/// `None` if neither sharper solve completes (Clarabel struggles at tiny δ).
fn cascade_sensitivity(p: &Problem, reference: &Solution) -> Option<f64> {
    let mut change = None;
    for divisor in [10.0, 100.0] {
        let mut sharper = SolveOptions::default().with_method(Method::Clarabel);
        sharper.delta /= divisor;
        let sharper = p.solve(&sharper).unwrap();
        if sharper.complete {
            let d = difference(reference, &sharper);
            change = Some(change.map_or(d, |c: f64| c.max(d)));
        }
    }
    change
}

#[test]
fn the_fast_path_agrees_with_the_cascade_on_random_stacks() {
    let config = Config {
        cases: 200,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let outright = std::sync::atomic::AtomicUsize::new(0);
    let compared = std::sync::atomic::AtomicUsize::new(0);
    let inconclusive = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&any::<u64>(), |seed| {
            let p = random_problem(seed);
            let (fast, reference) = solve_both(&p);
            prop_assert!(
                fast.levels.iter().all(|l| l.method == Method::ActiveSet),
                "fell back to the cascade: {:?} {}",
                fast.levels,
                dump(&p)
            );
            if !reference.complete {
                // The cascade stopped at some level; the levels above it are
                // still the lexicographic optimum's, and so must the fast
                // path's be (which finishes every random stack).
                prop_assert!(
                    fast.complete,
                    "fast path incomplete: {:?} {}",
                    fast.levels,
                    dump(&p)
                );
                for (f, r) in fast.levels.iter().zip(&reference.levels) {
                    if r.status != LevelStatus::Solved {
                        break;
                    }
                    prop_assert!(
                        close(f.slack_norm, r.slack_norm, 1e-5),
                        "level `{}`: slack {} (active set) vs {} (cascade) {}",
                        f.name,
                        f.slack_norm,
                        r.slack_norm,
                        dump(&p)
                    );
                }
                return Ok(());
            }
            compared.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let diff = difference(&fast, &reference);
            if diff <= 1e-6 {
                outright.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                return Ok(());
            }
            let Some(own_error) = cascade_sensitivity(&p, &reference) else {
                inconclusive.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                // Without an estimate of the cascade's own error, the
                // largest it is known to reach on these stacks (1e-5) with
                // room to spare.
                assert_agree(&p, &fast, &reference, 1e-4).map_err(TestCaseError::fail)?;
                return Ok(());
            };
            assert_agree(&p, &fast, &reference, 1e-6 + 2.0 * own_error).map_err(TestCaseError::fail)?;
            Ok(())
        })
        .unwrap();
    let (outright, compared) = (outright.into_inner(), compared.into_inner());
    let inconclusive = inconclusive.into_inner();
    eprintln!(
        "{outright} of {compared} random stacks agree within 1e-6 outright; \
         {inconclusive} differ more but the cascade could not estimate its own error"
    );
    assert!(
        inconclusive * 100 <= compared * 2,
        "{inconclusive} of {compared} cases inconclusive"
    );
    assert!(
        compared >= 190,
        "only {compared} of 200 reference solves completed"
    );
    assert!(
        outright * 100 >= compared * 80,
        "only {outright} of {compared} cases agree within 1e-6 outright"
    );
}

#[test]
fn the_fast_path_agrees_with_the_cascade_on_paper_shaped_stacks() {
    for m in [20, 100, 500, 2178] {
        for seed in [7, 8, 9] {
            let p = paper_shaped::paper_shaped(m, seed);
            let (fast, reference) = solve_both(&p);
            assert!(fast.complete && reference.complete, "m = {m}, seed {seed}");
            assert!(
                fast.levels.iter().all(|l| l.method == Method::ActiveSet),
                "m = {m}, seed {seed}: fell back: {:?}",
                fast.levels
            );
            let diff = difference(&fast, &reference);
            let own_error = cascade_sensitivity(&p, &reference).expect("a sharper cascade solve completes");
            assert!(
                diff <= 1e-6 + 2.0 * own_error,
                "m = {m}, seed {seed}: the paths differ by {diff:e} (the cascade's own error ≈ {own_error:e})"
            );
        }
    }
}

/// The problem of `tests/fixtures/NAME.json`, solved by both solvers; the
/// fast path must not have gone to the cascade.
fn solve_fixture(name: &str) -> (Problem, Solution, Solution) {
    let path = format!("{}/tests/fixtures/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let p = Problem::from_file(&path).unwrap();
    let (fast, reference) = solve_both(&p);
    assert!(
        fast.levels.iter().all(|l| l.method == Method::ActiveSet),
        "{name}: {:?}",
        fast.levels
    );
    (p, fast, reference)
}

/// A base driven into a scan whose rows are nearly dependent: three of them
/// (two neighbouring beams on one surface and a third nearly in their
/// plane) make a working set with `R` conditioned about 4·10⁵. The drive's
/// rows then keep a rounding part of about 10⁻¹⁰ in the computed free
/// directions; taken for a direction, it sent q̇'s two untouched columns
/// to 10⁹ and back and left the answer 4·10⁻⁶ off. The answer is checked
/// against the minimiser of the drive on each single row's face (or none),
/// the one that is feasible with a non-negative multiplier: the optimum of
/// this strictly convex problem.
#[test]
fn a_vertex_of_nearly_dependent_rows_gives_the_exact_answer() {
    let (p, fast, reference) = solve_fixture("degenerate_scan");
    // Columns 2..5 are the base's; the lidar and drive rows touch only them.
    let base = |a: &[f64]| [a[2], a[3], a[4]];
    let drive: Vec<f64> = p.levels[2].rows.iter().map(|r| r.lo.unwrap()).collect();
    let hard: Vec<([f64; 3], f64, f64)> = p.levels[..2]
        .iter()
        .flat_map(|l| &l.rows)
        .map(|r| {
            (
                base(&r.a),
                r.lo.unwrap_or(f64::NEG_INFINITY),
                r.hi.unwrap_or(f64::INFINITY),
            )
        })
        .collect();
    let feasible = |v: &[f64; 3]| {
        hard.iter().all(|(a, lo, hi)| {
            let r = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
            r >= lo - 1e-12 && r <= hi + 1e-12
        })
    };
    let mut optimum = None;
    let free = [drive[0], drive[1], drive[2]];
    if feasible(&free) {
        optimum = Some(free);
    }
    for (a, lo, hi) in &hard {
        let (ad, aa) = (
            a[0] * drive[0] + a[1] * drive[1] + a[2] * drive[2],
            a[0] * a[0] + a[1] * a[1] + a[2] * a[2],
        );
        // Onto the bound the drive violates; its multiplier is then positive.
        let target = if ad < *lo {
            *lo
        } else if ad > *hi {
            *hi
        } else {
            continue;
        };
        let v = [0, 1, 2].map(|k| drive[k] + (target - ad) / aa * a[k]);
        if feasible(&v) {
            assert!(optimum.is_none(), "two single-row optima: {optimum:?} and {v:?}");
            optimum = Some(v);
        }
    }
    let optimum = optimum.expect("the optimum rests on one row");
    for k in 0..3 {
        assert!(
            (fast.qdot[2 + k] - optimum[k]).abs() < 1e-12,
            "q̇ {:?}, optimum {optimum:?}",
            fast.qdot
        );
    }
    assert!(
        fast.qdot[0].abs() < 1e-12 && fast.qdot[1].abs() < 1e-12,
        "q̇ {:?}",
        fast.qdot
    );
    assert_agree(&p, &fast, &reference, 1e-6).unwrap();
}

/// A random stack (found by the brute-force property on another seed)
/// whose second level's Newton direction takes every violated row out of
/// violation, the last one 1.9·10⁴ along it. Past that breakpoint the
/// curvature is rounding-zero while the slope rounds slightly negative:
/// the line search took an infinite step, q̇ turned non-finite and the
/// solve went to the cascade. It now stops at the last breakpoint.
#[test]
fn a_step_past_every_breakpoint_stops_at_the_last_one() {
    let (p, fast, reference) = solve_fixture("past_every_breakpoint");
    assert!(fast.complete && fast.qdot.iter().all(|v| v.is_finite()));
    // Both levels can be met.
    assert!(
        fast.levels.iter().all(|l| l.slack_norm < 1e-9),
        "{:?}",
        fast.levels
    );
    assert_agree(&p, &fast, &reference, 1e-5).unwrap();
}

/// Two TIAGo-sized stacks (51 variables: box, a 6-row pose task whose
/// target lies out of reach, a posture) at a stretched arm. After the pose
/// level's pins, a box row at its bound lies all but 3·10⁻¹⁰ (in the
/// second, 1.2·10⁻⁹) of it in the span of the working rows: taken in, its
/// multiplier was rounding and dropped it, and the next step, which moved
/// it by rounding too, blocked on it again — 600 iterations, then the
/// cascade, which did not converge on the posture either. The first row is
/// now set aside when it blocks (within the working set's rank tolerance
/// of its span); the second, just outside it, is taken in, and the step
/// that does not move, blocked by the row just dropped, ends the level.
/// The cascade's posture slack is that of its last iterate (or its answer,
/// to its accuracy), so the active set is held to meet it and to be within
/// 1e-6 of it.
#[test]
fn a_row_dropped_and_blocking_again_ends_the_level() {
    for name in ["stretched_arm_posture", "stretched_arm_posture_2"] {
        let (p, fast, reference) = solve_fixture(name);
        assert!(fast.complete && fast.all_solved(), "{name}: {:?}", fast.levels);
        assert!(fast.qdot.iter().all(|v| v.is_finite()));
        let posture = p.levels.len() - 1;
        let slacks = slacks_at(&p, &fast.qdot);
        for (k, (f, r)) in fast.levels.iter().zip(&reference.levels).enumerate() {
            let at_qdot = slacks[k];
            assert!(
                close(f.slack_norm, at_qdot, 1e-9),
                "{name} level {k}: {} reported, {at_qdot} at q̇",
                f.slack_norm
            );
            if k < posture {
                // The cascade meets the box only to its own tolerance (3e-7).
                assert!(
                    close(f.slack_norm, r.slack_norm, 1e-6),
                    "{name} level {k}: {} vs {}",
                    f.slack_norm,
                    r.slack_norm
                );
            } else {
                // Met, and within the cascade's accuracy of its answer.
                assert!(
                    close(f.slack_norm, r.slack_norm, 1e-6),
                    "{name} posture: {} vs {}",
                    f.slack_norm,
                    r.slack_norm
                );
                assert!(
                    f.slack_norm <= r.slack_norm + 1e-9,
                    "{name} posture: {} vs {}",
                    f.slack_norm,
                    r.slack_norm
                );
            }
        }
    }
}

/// A third such cycle where the step the stop leaves is 1.5·10⁻⁹ of
/// `1 + ‖q̇‖`, beyond the pinning tolerance (10⁻⁹) and within 10⁻⁷: the
/// posture is reported almost solved, and its slack is the cascade's to
/// its accuracy.
#[test]
fn a_stop_with_a_step_left_beyond_the_pinning_tolerance_is_almost_solved() {
    let (_, fast, reference) = solve_fixture("stretched_arm_posture_3");
    let posture = fast.levels.len() - 1;
    assert_eq!(
        fast.levels[posture].status,
        LevelStatus::AlmostSolved,
        "{:?}",
        fast.levels
    );
    assert!(
        fast.levels[..posture]
            .iter()
            .all(|l| l.status == LevelStatus::Solved)
    );
    assert!(fast.complete && fast.qdot.iter().all(|v| v.is_finite()));
    let (f, r) = (
        fast.levels[posture].slack_norm,
        reference.levels[posture].slack_norm,
    );
    assert!(close(f, r, 1e-6) && f <= r + 1e-9, "posture: {f} vs {r}");
}

/// A cycle of the campaign's YuMi (reduced to the rows that matter: six
/// joint limits, eight collision rows, both tools, the base). After the
/// collision level, the right arm's joint 13, at its lower limit, lay all
/// but 1.3·10⁻¹¹ of its projection in the span of four joint limits of
/// that arm already in the working set. It blocked the end-effector
/// level's first step and was taken in; the working rows were then so
/// nearly dependent that the left arm's task rows were taken for rounding,
/// and the level ended at once, its slack 8.953 with the left arm still:
/// 0.7 % above the optimum, reported solved. Set aside, the row leaves the
/// left arm free. The reference is the cascade at δ = 10⁻⁹ (at the default
/// 10⁻⁷ it gains 5·10⁻⁵ on the tools by violating joint limits by
/// 4·10⁻⁷).
#[test]
fn a_blocking_row_in_the_span_of_the_working_rows_is_set_aside() {
    let path = format!(
        "{}/tests/fixtures/nearly_dependent_joint_limit.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let p = Problem::from_file(&path).unwrap();
    let fast = p.solve(&SolveOptions::default()).unwrap();
    let mut sharp = SolveOptions::default().with_method(Method::Clarabel);
    sharp.delta = 1e-9;
    let reference = p.solve(&sharp).unwrap();
    assert!(fast.complete && fast.all_solved(), "{:?}", fast.levels);
    assert!(
        fast.levels.iter().all(|l| l.method == Method::ActiveSet),
        "{:?}",
        fast.levels
    );
    assert!(reference.all_solved(), "{:?}", reference.levels);
    // The joint limits hold to the pinning tolerance (10⁻⁹ of 1 + |q̇ᵢ|:
    // the row set aside moves by rounding of that size), the cascade's to
    // its δ.
    assert!(fast.levels[0].slack_norm <= 1e-9, "{:?}", fast.levels);
    assert!(reference.levels[0].slack_norm <= 1e-8);
    for (k, (f, r)) in fast.levels.iter().zip(&reference.levels).enumerate().skip(1) {
        assert!(
            close(f.slack_norm, r.slack_norm, 1e-6),
            "level {k}: {} vs {}",
            f.slack_norm,
            r.slack_norm
        );
    }
    // The left arm (columns 0..7) moves toward its tool's target.
    assert!(fast.qdot[..7].iter().any(|v| v.abs() > 0.1), "{:?}", fast.qdot);
}

/// The dependences of [`nearly_dependent_problem`]: none beyond rounding,
/// below the solvers' tolerances, and above them.
const ETAS: [f64; 9] = [0.0, 1e-13, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-4, 1e-3];

/// A stack whose joint limits turn nearly dependent once an earlier
/// level's equalities are pinned, as a stretched arm's do: the pinned rows
/// are dense mixtures `M [v; W] + η N` of a combination `v = Σ_{j∈S} c_j e_j`
/// of one to five joints' axes (drawn with repetition) and random rows `W`,
/// so the projections of those joints' limit rows onto the directions left
/// free depend on each other up to η ([`ETAS`]: none beyond rounding, 10⁻¹³
/// to 10⁻⁷, and 10⁻⁴, 10⁻³), while no coefficient is small;
/// the next level asks for motions beyond the limits (equalities, most
/// with large targets), so many limits bind; a last level, if any, of
/// random inequalities.
fn nearly_dependent_problem(seed: u64) -> (Problem, f64) {
    let mut rng = Rng::new(seed);
    let n = 4 + rng.below(14);
    let axis = |j: usize| {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        e
    };
    let limits = (0..n)
        .map(|j| {
            let v = rng.range(0.1, 1.0);
            ProblemRow::new(axis(j), -v, v)
        })
        .collect();
    let mut levels = vec![ProblemLevel {
        name: "limits".into(),
        rows: limits,
    }];
    let mut v = vec![0.0; n];
    for _ in 0..2 + rng.below(4.min(n - 1)) {
        let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
        v[rng.below(n)] = sign * rng.range(0.3, 1.0);
    }
    let k = 1 + rng.below(3.min(n - 2));
    let basis: Vec<Vec<f64>> = std::iter::once(v).chain((1..k).map(|_| rng.vector(n))).collect();
    let eta = ETAS[rng.below(ETAS.len())];
    let pins = (0..k)
        .map(|_| {
            let mix = rng.vector(k);
            let mut a: Vec<f64> = (0..n)
                .map(|c| (0..k).map(|r| mix[r] * basis[r][c]).sum())
                .collect();
            for x in a.iter_mut() {
                *x += eta * rng.range(-1.0, 1.0);
            }
            let b = rng.range(-0.2, 0.2);
            ProblemRow::new(a, b, b)
        })
        .collect();
    levels.push(ProblemLevel {
        name: "pins".into(),
        rows: pins,
    });
    let reach = (0..2 + rng.below(n))
        .map(|_| {
            let a = if rng.chance(0.4) {
                axis(rng.below(n))
            } else {
                rng.vector(n)
            };
            let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let b = if rng.chance(0.2) {
                rng.range(-0.3, 0.3)
            } else {
                sign * rng.range(1.0, 4.0)
            };
            ProblemRow::new(a, b, b)
        })
        .collect();
    levels.push(ProblemLevel {
        name: "reach".into(),
        rows: reach,
    });
    if rng.chance(0.5) {
        let rows = (0..1 + rng.below(n))
            .map(|_| {
                let c = rng.range(-1.0, 1.0);
                ProblemRow::new(rng.vector(n), c - 0.1, f64::INFINITY)
            })
            .collect();
        levels.push(ProblemLevel {
            name: "posture".into(),
            rows,
        });
    }
    let weights = rng
        .chance(0.3)
        .then(|| (0..n).map(|_| rng.range(0.2, 3.0)).collect());
    (Problem { n, weights, levels }, eta)
}

/// Each level's slack norm `‖dist(A q̇, [lo, hi])‖` at `qdot`.
fn slacks_at(p: &Problem, qdot: &[f64]) -> Vec<f64> {
    p.levels
        .iter()
        .map(|l| {
            l.rows
                .iter()
                .map(|r| {
                    let v: f64 = r.a.iter().zip(qdot).map(|(a, x)| a * x).sum();
                    let (lo, hi) = (r.lo.unwrap_or(f64::NEG_INFINITY), r.hi.unwrap_or(f64::INFINITY));
                    (lo - v).max(v - hi).max(0.0).powi(2)
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// The least-squares coefficients of `y` on the columns `cols` (modified
/// Gram–Schmidt, each column orthogonalised twice; a column left with less
/// than 10⁻¹² of its norm adds nothing and gets 0) and the residual.
fn least_squares(cols: &[&[f64]], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let (mut q, mut r): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    let mut kept = Vec::new();
    for (j, c) in cols.iter().enumerate() {
        let (mut v, mut coef) = (c.to_vec(), vec![0.0; q.len()]);
        for _ in 0..2 {
            for (k, qk) in q.iter().enumerate() {
                let t = dot(qk, &v);
                coef[k] += t;
                v.iter_mut().zip(qk).for_each(|(x, y)| *x -= t * y);
            }
        }
        let norm = dot(&v, &v).sqrt();
        if norm > 1e-12 * dot(c, c).sqrt() {
            v.iter_mut().for_each(|x| *x /= norm);
            coef.push(norm);
            q.push(v);
            r.push(coef);
            kept.push(j);
        }
    }
    let qty: Vec<f64> = q.iter().map(|qk| dot(qk, y)).collect();
    let mut z = vec![0.0; q.len()];
    for k in (0..q.len()).rev() {
        let tail: f64 = (k + 1..q.len()).map(|l| r[l][k] * z[l]).sum();
        z[k] = (qty[k] - tail) / r[k][k];
    }
    let mut x = vec![0.0; cols.len()];
    for (k, &j) in kept.iter().enumerate() {
        x[j] = z[k];
    }
    let mut res = y.to_vec();
    for (c, xj) in cols.iter().zip(&x) {
        res.iter_mut().zip(*c).for_each(|(r, a)| *r -= xj * a);
    }
    (x, res)
}

/// `min ‖Σ νⱼ fⱼ + Σ μᵢ cᵢ − y‖` over free `ν` and `μ ≥ 0` (Lawson and
/// Hanson's active-set method; a column enters while it makes an angle of
/// less than 90° − 10⁻¹²  with the residual, which at a nearly dependent
/// vertex stays small for long): the residual's norm and the largest
/// coefficient.
fn nonnegative_fit(free: &[Vec<f64>], nonneg: &[Vec<f64>], y: &[f64]) -> (f64, f64) {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let norm = |a: &[f64]| dot(a, a).sqrt();
    let (nf, nn) = (free.len(), nonneg.len());
    let mut passive = vec![false; nn];
    let mut mu = vec![0.0; nn];
    let solve = |passive: &[bool]| {
        let idx: Vec<usize> = (0..nn).filter(|&i| passive[i]).collect();
        let cols: Vec<&[f64]> = free
            .iter()
            .map(|c| c.as_slice())
            .chain(idx.iter().map(|&i| nonneg[i].as_slice()))
            .collect();
        let (x, res) = least_squares(&cols, y);
        let mut z = vec![0.0; nn];
        for (k, &i) in idx.iter().enumerate() {
            z[i] = x[nf + k];
        }
        (x[..nf].to_vec(), z, res)
    };
    let (mut nu, _, mut res) = solve(&passive);
    for _ in 0..3 * (nn + 1) {
        if norm(&res) <= 1e-12 * norm(y) {
            break;
        }
        let entering = (0..nn)
            .filter(|&i| !passive[i])
            .map(|i| (i, dot(&nonneg[i], &res) / norm(&nonneg[i])))
            .filter(|&(_, w)| w > 1e-12 * norm(&res))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((entering, _)) = entering else { break };
        passive[entering] = true;
        for _ in 0..=nn {
            let (n2, z, r2) = solve(&passive);
            if (0..nn).all(|i| !passive[i] || z[i] > 0.0) {
                (nu, mu, res) = (n2, z, r2);
                break;
            }
            // Back along the segment to the first coefficient that
            // reaches 0, and that column out.
            let alpha = (0..nn)
                .filter(|&i| passive[i] && z[i] <= 0.0 && mu[i] > z[i])
                .map(|i| mu[i] / (mu[i] - z[i]))
                .fold(1.0, f64::min);
            for i in 0..nn {
                if passive[i] {
                    mu[i] += alpha * (z[i] - mu[i]);
                    if mu[i] <= 0.0 || z[i] <= 0.0 && mu[i] <= 1e-15 {
                        (passive[i], mu[i]) = (false, 0.0);
                    }
                }
            }
        }
    }
    let largest = nu.iter().chain(&mu).fold(0.0f64, |m, v| m.max(v.abs()));
    (norm(&res), largest)
}

/// True if the answer `x` of a [`nearly_dependent_problem`] is optimal on
/// its level `k` (k ≥ 1) by the first-order conditions, in exact terms: the
/// negative gradient of `½ Σ dist(a·x, [lo, hi])²` over the level's rows is
/// a combination of the earlier levels' rows (all equalities, so all
/// pinned: their residuals are unique) with free coefficients, and of the
/// joint limits `x` sits on (within `on`) with non-negative ones. The
/// residual left is allowed 10⁻⁹ of the gradient; what the rows' values,
/// known to the limits' drift allowance (10⁻⁸ of `1 + |aᵢ·x|`), move it
/// by; and the rounding of the combination,
/// 10⁻¹² of its largest coefficient (multipliers reach 10¹⁰ at nearly
/// dependent vertices, where a sum of such terms is exact only to about
/// 10⁻¹⁶ of them).
fn certified_optimal(p: &Problem, x: &[f64], k: usize, on: f64) -> Result<(), String> {
    let n = p.n;
    let mut y = vec![0.0; n];
    for r in &p.levels[k].rows {
        let v: f64 = r.a.iter().zip(x).map(|(a, x)| a * x).sum();
        let (lo, hi) = (r.lo.unwrap_or(f64::NEG_INFINITY), r.hi.unwrap_or(f64::INFINITY));
        let rho = if v < lo {
            v - lo
        } else if v > hi {
            v - hi
        } else {
            0.0
        };
        y.iter_mut().zip(&r.a).for_each(|(y, a)| *y -= rho * a);
    }
    let free: Vec<Vec<f64>> = p.levels[1..k]
        .iter()
        .flat_map(|l| l.rows.iter().map(|r| r.a.clone()))
        .collect();
    let mut nonneg = Vec::new();
    for (j, r) in p.levels[0].rows.iter().enumerate() {
        let mut e = vec![0.0; n];
        if x[j] >= r.hi.unwrap() - on {
            e[j] = 1.0;
            nonneg.push(e);
        } else if x[j] <= r.lo.unwrap() + on {
            e[j] = -1.0;
            nonneg.push(e);
        }
    }
    let gnorm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    // Each row's value is known to 10⁻⁸ of 1 + |a·x| (the limits' drift
    // allowance), so each residual in the gradient is.
    let uncertain: f64 = p.levels[k]
        .rows
        .iter()
        .map(|r| {
            let a2: f64 = r.a.iter().map(|v| v * v).sum();
            let v: f64 = r.a.iter().zip(x).map(|(a, x)| a * x).sum();
            (1.0 + v.abs()) * a2.sqrt()
        })
        .sum();
    let (residual, largest) = nonnegative_fit(&free, &nonneg, &y);
    if residual <= 1e-9 * gnorm + 1e-8 * uncertain + 1e-12 * (1.0 + largest) {
        Ok(())
    } else {
        Err(format!(
            "level {k} ({}) not optimal: residual {residual:e} of gradient {gnorm:e} (coefficients up to {largest:e})",
            p.levels[k].name
        ))
    }
}

/// The fast path where the working rows nearly depend on each other (the
/// case of the set-aside rule and of the stop on a row dropped and
/// blocking again). Every answer must be complete, finite, found without
/// the cascade, with its slacks reported as they are at its q̇ and the
/// joint limits met, and every level optimal by its first-order conditions
/// ([`certified_optimal`]): checked in exact terms, not against the
/// cascade. The cascade is no reference here case by case: at a nearly
/// dependent vertex the multipliers reach 10⁵ and more, and violating the
/// limits within its δ lowers a later level by as much as 10⁻⁴ (seen; its
/// answer then does not change with δ, so its own error cannot be
/// estimated). It is solved on one case in 20, most of which must still
/// agree within 1e-6.
///
/// Where the dependence η is 10⁻¹¹ to 10⁻⁹ (above rounding, at most the
/// working set's rank tolerance of 10⁻⁹) the data fix the answer only to
/// the solvers' tolerances: a limit met 10⁻⁹ less exactly lets q̇ move by
/// 10⁻¹ along the near dependence. The certificate is not asked for there
/// (`docs/README.md`, known limits).
#[test]
fn the_fast_path_is_optimal_on_nearly_dependent_stacks() {
    const CASES: usize = 6000;
    let config = Config {
        cases: CASES as u32,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let [seen, outright, compared, rejected] = [(); 4].map(|_| std::sync::atomic::AtomicUsize::new(0));
    runner
        .run(&any::<u64>(), |seed| {
            let (p, eta) = nearly_dependent_problem(seed);
            let fast = p.solve(&SolveOptions::default()).unwrap();
            prop_assert!(
                fast.complete && fast.qdot.iter().all(|v| v.is_finite()),
                "fast path incomplete: {:?} {}",
                fast.levels,
                dump(&p)
            );
            prop_assert!(
                fast.levels.iter().all(|l| l.method == Method::ActiveSet),
                "fell back to the cascade: {:?} {}",
                fast.levels,
                dump(&p)
            );
            for (k, (l, at)) in fast.levels.iter().zip(slacks_at(&p, &fast.qdot)).enumerate() {
                prop_assert!(
                    close(l.slack_norm, at, 1e-9),
                    "level {k}: {} reported, {at} at q̇ {}",
                    l.slack_norm,
                    dump(&p)
                );
            }
            // A row set aside moves by at most its rank tolerance (10⁻⁹ of
            // its norm) per unit of q̇'s travel, over a level's steps.
            let drift = 1e-8 * (1.0 + fast.qdot.iter().map(|v| v * v).sum::<f64>().sqrt());
            for (r, x) in p.levels[0].rows.iter().zip(&fast.qdot) {
                let (lo, hi) = (r.lo.unwrap(), r.hi.unwrap());
                prop_assert!(
                    *x >= lo - drift && *x <= hi + drift,
                    "q̇ {x} outside [{lo}, {hi}] {}",
                    dump(&p)
                );
            }
            let determined = !(1e-11..=1e-9).contains(&eta);
            for k in (1..p.levels.len()).filter(|_| determined) {
                certified_optimal(&p, &fast.qdot, k, drift)
                    .map_err(|e| TestCaseError::fail(format!("η = {eta:e}: {e} {}", dump(&p))))?;
            }
            // The certificate can fail: at q̇ = 0, where the reach level's
            // rows pull (no limit binds, and the pins leave most directions
            // free), it must.
            if certified_optimal(&p, &vec![0.0; p.n], 2, 0.0).is_err() {
                rejected.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            // The cascade on one case in 20 (it takes most of the time).
            if seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed) % 20 == 0 {
                let reference = p
                    .solve(&SolveOptions::default().with_method(Method::Clarabel))
                    .unwrap();
                if reference.complete {
                    compared.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if difference(&fast, &reference) <= 1e-6 {
                        outright.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    let [outright, compared, rejected] = [outright, compared, rejected].map(|c| c.into_inner());
    eprintln!(
        "{outright} of {compared} nearly dependent stacks agree with the cascade within 1e-6; \
         q̇ = 0 not certified on {rejected} of {CASES}"
    );
    assert!(
        rejected * 100 >= CASES * 95,
        "the certificate passed q̇ = 0 on {} of {CASES}",
        CASES - rejected
    );
    assert!(
        compared * 20 >= CASES * 9 / 10,
        "only {compared} of {} reference solves completed",
        CASES / 20
    );
    assert!(
        outright * 100 >= compared * 80,
        "only {outright} of {compared} cases agree within 1e-6 outright"
    );
}
