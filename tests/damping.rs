//! Damped levels (`Stack::set_damping`): damped least squares on the
//! level, its rows kept below at the values it gives them, the damping
//! rows neither kept nor counted; both solvers, the problem's JSON form,
//! and bad input.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use taskstack::Error;
use taskstack::kinematics::{Base, Model};
use taskstack::rng::Rng;
use taskstack::stack::{Method, Problem, ProblemLevel, ProblemRow, Rows, Solution, SolveOptions, Stack};

mod fixtures;

fn solve(p: &Problem, method: Method) -> Solution {
    p.solve(&SolveOptions::default().with_method(method)).unwrap()
}

/// `n` damping rows `d·q̇ᵢ = 0`, as a level's last rows.
fn damping_rows(n: usize, d: f64) -> Vec<ProblemRow> {
    (0..n)
        .map(|i| {
            let mut a = vec![0.0; n];
            a[i] = d;
            ProblemRow::new(a, 0.0, 0.0).with_damping(true)
        })
        .collect()
}

/// `x` solving `m x = b` (Gaussian elimination with partial pivoting).
fn solve_linear(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let k = b.len();
    for c in 0..k {
        let p = (c..k)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..k {
            let f = m[r][c] / m[c][c];
            for j in c..k {
                m[r][j] -= f * m[c][j];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; k];
    for r in (0..k).rev() {
        let s: f64 = (r + 1..k).map(|j| m[r][j] * x[j]).sum();
        x[r] = (b[r] - s) / m[r][r];
    }
    x
}

/// One damped level of `m` random rows over `n` variables is damped least
/// squares: `q̇ = Jᵀ (J Jᵀ + d² I)⁻¹ v`, whatever its rows' rank; its slack is
/// `‖J q̇ − v‖`, the damping left out; both solvers agree.
#[test]
fn a_damped_level_is_damped_least_squares() {
    let mut rng = Rng::new(5);
    for (n, m, d) in [(5, 3, 0.3), (4, 6, 0.1), (7, 7, 1.0), (3, 1, 0.01)] {
        let j: Vec<Vec<f64>> = (0..m)
            .map(|_| (0..n).map(|_| rng.range(-1.0, 1.0)).collect())
            .collect();
        let v: Vec<f64> = (0..m).map(|_| rng.range(-2.0, 2.0)).collect();
        let mut rows: Vec<ProblemRow> = j
            .iter()
            .zip(&v)
            .map(|(a, b)| ProblemRow::new(a.clone(), *b, *b))
            .collect();
        rows.extend(damping_rows(n, d));
        let p = Problem {
            n,
            weights: None,
            levels: vec![ProblemLevel {
                name: "task".into(),
                rows,
            }],
        };
        let jjt: Vec<Vec<f64>> = (0..m)
            .map(|r| {
                (0..m)
                    .map(|c| {
                        j[r].iter().zip(&j[c]).map(|(x, y)| x * y).sum::<f64>()
                            + if r == c { d * d } else { 0.0 }
                    })
                    .collect()
            })
            .collect();
        let y = solve_linear(jjt, v.clone());
        let expected: Vec<f64> = (0..n).map(|i| (0..m).map(|r| j[r][i] * y[r]).sum()).collect();
        let residual = j
            .iter()
            .zip(&v)
            .map(|(a, b)| (a.iter().zip(&expected).map(|(x, y)| x * y).sum::<f64>() - b).powi(2))
            .sum::<f64>()
            .sqrt();
        for (method, tol) in [(Method::ActiveSet, 1e-12), (Method::Clarabel, 1e-6)] {
            let s = solve(&p, method);
            assert!(s.complete, "{method:?}: {:?}", s.levels);
            for (a, b) in s.qdot.iter().zip(&expected) {
                assert!(
                    (a - b).abs() <= tol * (1.0 + b.abs()),
                    "{method:?} n {n} m {m}: {:?} vs {expected:?}",
                    s.qdot
                );
            }
            let slack = s.levels[0].slack_norm;
            assert!(
                (slack - residual).abs() <= tol * (1.0 + residual),
                "{method:?}: slack {slack} vs {residual}"
            );
            assert_eq!(s.levels[0].rows, m, "the damping rows are not the level's");
        }
    }
}

/// The levels below keep the damped level's rows at the values it gave
/// them (not at the undamped optimum, and not held still by the damping):
/// a posture level below still moves q̇, only along directions the damped
/// rows do not see.
#[test]
fn the_levels_below_keep_the_damped_values_not_the_damping() {
    let n = 4;
    let task = vec![
        ProblemRow::new(vec![1.0, 1.0, 0.0, 0.0], 1.0, 1.0),
        ProblemRow::new(vec![0.0, 1.0, 1.0, 0.0], -0.5, -0.5),
    ];
    let posture: Vec<ProblemRow> = (0..n)
        .map(|i| {
            let mut a = vec![0.0; n];
            a[i] = 1.0;
            ProblemRow::new(a, 0.3, 0.3)
        })
        .collect();
    let mut damped = task.clone();
    damped.extend(damping_rows(n, 0.5));
    let level = |name: &str, rows: Vec<ProblemRow>| ProblemLevel {
        name: name.into(),
        rows,
    };
    let alone = Problem {
        n,
        weights: None,
        levels: vec![level("task", damped.clone())],
    };
    let below = Problem {
        n,
        weights: None,
        levels: vec![level("task", damped), level("posture", posture)],
    };
    for method in [Method::ActiveSet, Method::Clarabel] {
        let (a, b) = (solve(&alone, method), solve(&below, method));
        let value = |row: &ProblemRow, x: &[f64]| row.a.iter().zip(x).map(|(p, q)| p * q).sum::<f64>();
        for row in &task {
            let (va, vb) = (value(row, &a.qdot), value(row, &b.qdot));
            assert!((va - vb).abs() < 1e-6, "{method:?}: {va} vs {vb}");
            // Damped: the rows are not met (they could be, undamped).
            assert!((va - row.lo.unwrap()).abs() > 1e-2, "{method:?}: {va}");
        }
        assert!((a.levels[0].slack_norm - b.levels[0].slack_norm).abs() < 1e-6);
        let moved = a
            .qdot
            .iter()
            .zip(&b.qdot)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(moved > 0.1, "{method:?}: the posture moved q̇ by {moved}");
    }
}

/// Random stacks with damped levels: the fast path and the cascade agree
/// within the cascade's accuracy (1e-5 here; its δ = 10⁻⁷ widens the rows
/// kept below).
#[test]
fn damped_random_stacks_agree_between_the_solvers() {
    let config = Config {
        cases: 150,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[3; 32]));
    let worst = std::sync::Mutex::new(0.0f64);
    runner
        .run(&any::<u64>(), |seed| {
            let mut rng = Rng::new(seed);
            let n = 2 + (rng.uniform() * 7.0) as usize;
            let mut levels = vec![ProblemLevel {
                name: "limits".into(),
                rows: (0..n)
                    .map(|i| {
                        let mut a = vec![0.0; n];
                        a[i] = 1.0;
                        let v = rng.range(0.2, 2.0);
                        ProblemRow::new(a, -v, v)
                    })
                    .collect(),
            }];
            for l in 0..1 + (rng.uniform() * 3.0) as usize {
                let count = 1 + (rng.uniform() * (n + 1) as f64) as usize;
                let mut rows: Vec<ProblemRow> = (0..count)
                    .map(|_| {
                        let a: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                        let b = rng.range(-2.0, 2.0);
                        if rng.uniform() < 0.3 {
                            ProblemRow::new(a, b, f64::INFINITY)
                        } else {
                            ProblemRow::new(a, b, b)
                        }
                    })
                    .collect();
                if rng.uniform() < 0.7 {
                    rows.extend(damping_rows(n, rng.range(0.01, 1.0)));
                }
                levels.push(ProblemLevel {
                    name: format!("level {l}"),
                    rows,
                });
            }
            let p = Problem {
                n,
                weights: None,
                levels,
            };
            let (fast, reference) = (solve(&p, Method::ActiveSet), solve(&p, Method::Clarabel));
            prop_assert!(fast.complete && fast.levels.iter().all(|l| l.method == Method::ActiveSet));
            if !reference.complete {
                return Ok(());
            }
            let rel = |x: f64, y: f64| (x - y).abs() / (1.0 + x.abs().max(y.abs()));
            let diff = fast
                .qdot
                .iter()
                .zip(&reference.qdot)
                .map(|(x, y)| rel(*x, *y))
                .chain(
                    fast.levels
                        .iter()
                        .zip(&reference.levels)
                        .map(|(x, y)| rel(x.slack_norm, y.slack_norm)),
                )
                .fold(0.0, f64::max);
            let mut w = worst.lock().unwrap();
            *w = w.max(diff);
            prop_assert!(
                diff <= 1e-5,
                "the solvers differ by {diff:e}: {}",
                serde_json::to_string(&p).unwrap()
            );
            Ok(())
        })
        .unwrap();
    eprintln!("largest difference {:e}", worst.into_inner().unwrap());
}

/// A damped stack dumped with `Stack::problem` keeps its damping rows
/// (`"damping": true`) and replays to the same answer; damping rows must be
/// equalities and their level's last rows.
#[test]
fn damping_rows_survive_the_json_form_and_are_checked() {
    let model = Model::from_urdf_str(fixtures::ARM7, Base::FIXED).unwrap();
    let config = model.configure(&model.neutral()).unwrap();
    let n = model.nv();
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(n).unwrap();
    let task = stack.add_level("task");
    let mut rows = Rows::new(n);
    rows.push_equality(&vec![1.0; n], 3.0).unwrap();
    stack.add_rows(task, "sum", rows).unwrap();
    stack.set_damping(task, 0.2).unwrap();
    let solution = stack.solve(&config, &SolveOptions::default()).unwrap();
    let problem = stack.problem(&config).unwrap();
    assert_eq!(problem.levels[0].rows.iter().filter(|r| r.damping).count(), n);
    let text = serde_json::to_string(&problem).unwrap();
    assert!(text.contains("\"damping\":true"));
    let replayed = Problem::from_json(&text)
        .unwrap()
        .solve(&SolveOptions::default())
        .unwrap();
    assert_eq!(replayed.qdot, solution.qdot);
    // Undamped, the sum is met; damped it is not.
    let sum: f64 = solution.qdot.iter().sum();
    assert!(sum < 3.0 - 1e-3 && solution.levels[0].slack_norm > 1e-3, "{sum}");
    stack.set_damping(task, 0.0).unwrap();
    let undamped = stack.solve(&config, &SolveOptions::default()).unwrap();
    assert!((undamped.qdot.iter().sum::<f64>() - 3.0).abs() < 1e-12);

    let mut bad = problem.clone();
    bad.levels[0].rows.rotate_left(1); // an ordinary row after a damping row
    let e = bad.solve(&SolveOptions::default()).unwrap_err();
    assert!(
        matches!(e, Error::InvalidRow { .. }) && e.to_string().contains("damping"),
        "{e}"
    );
    for (lo, hi) in [(Some(0.0), None), (None, None)] {
        let mut bad = problem.clone();
        let last = bad.levels[0].rows.last_mut().unwrap();
        (last.lo, last.hi) = (lo, hi);
        let e = bad.solve(&SolveOptions::default()).unwrap_err();
        assert!(e.to_string().contains("damping rows must be equalities"), "{e}");
    }
    // An assembled level's rows, damping rows and all, are no entry.
    stack.set_damping(task, 0.2).unwrap();
    stack.assemble(&config).unwrap();
    let (_, assembled) = stack.assembled().next().unwrap();
    let assembled = assembled.clone();
    assert_eq!(assembled.kept(), 1);
    let mut copy: Stack<taskstack::kinematics::Configuration> = Stack::new(n).unwrap();
    let level = copy.add_level("copy");
    let e = copy.add_rows(level, "copied", assembled.clone()).unwrap_err();
    assert!(e.to_string().contains("damping rows"), "{e}");
    let mut plain = Rows::new(n);
    let e = plain.extend_from(&assembled).unwrap_err();
    assert!(e.to_string().contains("damping rows") && plain.is_empty(), "{e}");

    for d in [-0.1, f64::NAN, f64::INFINITY] {
        let e = stack.set_damping(task, d).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{d}: {e}");
    }
    let other: Stack<taskstack::kinematics::Configuration> = Stack::new(n).unwrap();
    let mut other = other;
    other.add_level("x");
    assert!(other.set_damping(task, 0.1).is_err());
}

/// An arm driven at a target far out of its reach: undamped, the task's
/// least squares asks for the fastest motion along directions the
/// stretched arm barely moves the tool in, and joints swing between their
/// speed limits from cycle to cycle; damped, the speeds settle.
#[test]
fn damping_settles_an_arm_driven_out_of_reach() {
    use taskstack::constraints::{DEFAULT_POSITION_GAIN, JointLimits};
    use taskstack::spatial::{Pose, Vec3};
    use taskstack::tasks::{Axes, DEFAULT_GAIN, PoseTask, PostureTask};
    let model = Model::from_urdf_str(fixtures::ARM7, Base::FIXED).unwrap();
    let tool = model.frame("tool").unwrap();
    let run = |d: f64| {
        let mut q = model.neutral();
        let start = model.configure(&q).unwrap().world_from(tool).unwrap().translation;
        let target = Pose::from_translation(start + Vec3::new(1.5, 0.5, 1.0));
        let mut stack = Stack::new(model.nv()).unwrap();
        let (limits, reach, posture) = (
            stack.add_level("limits"),
            stack.add_level("reach"),
            stack.add_level("posture"),
        );
        stack
            .add_constraint(
                limits,
                "limits",
                JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).unwrap(),
            )
            .unwrap();
        let task = PoseTask::global(tool, target).with_axes(Axes::POSITION).unwrap();
        stack.add_task(reach, "tool", task, DEFAULT_GAIN).unwrap();
        stack
            .add_task(posture, "posture", PostureTask::new(&model, &q).unwrap(), 1.0)
            .unwrap();
        stack.set_damping(reach, d).unwrap();
        let (mut previous, mut reversals, mut jump) = (vec![0.0; model.nv()], 0, 0.0f64);
        for k in 0..750 {
            let config = model.configure(&q).unwrap();
            let s = stack.solve(&config, &SolveOptions::default()).unwrap();
            assert!(s.complete && s.qdot.iter().all(|v| v.is_finite()));
            if k >= 250 {
                for (a, b) in s.qdot.iter().zip(&previous) {
                    reversals += usize::from(a * b < 0.0 && (a - b).abs() > 0.5);
                    jump = jump.max((a - b).abs());
                }
            }
            previous = s.qdot.clone();
            q = model.integrate(&q, &s.qdot, 0.008).unwrap();
        }
        (reversals, jump)
    };
    // (At d = 1 it still swings: 26 reversals, up to 0.9 rad/s; the target
    // is 1.9 m off, the task asks for about 1.9 m/s.)
    let (undamped, damped) = (run(0.0), run(2.0));
    println!("over the last 4 s: undamped {undamped:?}, damped {damped:?} (reversals, largest jump [rad/s])");
    assert!(undamped.0 > 100, "undamped: {undamped:?}");
    assert!(damped.0 == 0 && damped.1 < 0.05, "damped: {damped:?}");
}
