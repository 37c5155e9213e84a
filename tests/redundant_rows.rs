//! Rows marked redundant ([`Rows::mark_redundant`]): the solver's answer
//! does not depend on the marks, whether the marked rows' level can be met
//! or not, and every row the proximity constraint marks is implied by its
//! level's unmarked rows inside the velocity limits — checked with Clarabel
//! as an independent linear-programming solver.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use common::Rng;
use taskstack::constraints::{JointLimits, ProximityConstraint, RobotShapes, VelocityBox};
use taskstack::kinematics::Model;
use taskstack::robots::yumi_ridgeback::{
    self, BASE_VELOCITY_LIMITS, home_q, robot_shapes, sensor_suite, soft_limits,
};
use taskstack::sensors::{Readings, SensorSuite};
use taskstack::stack::{Constraint, Method, Problem, Rows, SolveOptions, Stack};

/// A stack over `n` variables: a speed box `|q̇ⱼ| ≤ Vⱼ`; an inequality level
/// of random rows `a·q̇ ≥ b` and of rows implied by two of them inside the
/// box, marked redundant when `mark`; then equality tasks pulling q̇ out of
/// the inequalities. `infeasible` makes two of the unmarked rows conflict.
fn stack(seed: u64, mark: bool, infeasible: bool) -> Stack<()> {
    let mut rng = Rng::new(seed);
    let n = if seed.is_multiple_of(3) {
        17
    } else {
        3 + (seed % 5) as usize
    };
    let speeds: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 2.0)).collect();
    let mut stack = Stack::new(n).unwrap();
    let mut limits = Rows::new(n);
    for (j, v) in speeds.iter().enumerate() {
        limits.push_with(-v, *v, |a| a[j] = 1.0);
    }
    let top = stack.add_level("box");
    stack.add_rows(top, "limits", limits).unwrap();

    let mut rows = Rows::new(n);
    let kept = 3 + (seed % 4) as usize;
    let mut base: Vec<(Vec<f64>, f64)> = Vec::new();
    for _ in 0..kept {
        let a = rng.vector(n, 1.0);
        let b = rng.uniform(-0.6, 0.3);
        rows.push(&a, b, f64::INFINITY).unwrap();
        base.push((a, b));
    }
    if infeasible {
        // a·q̇ ≥ 0.5 and −a·q̇ ≥ 0.5 cannot both hold.
        let a = rng.vector(n, 1.0);
        let minus: Vec<f64> = a.iter().map(|v| -v).collect();
        rows.push(&a, 0.5, f64::INFINITY).unwrap();
        rows.push(&minus, 0.5, f64::INFINITY).unwrap();
        base.push((a, 0.5));
        base.push((minus, 0.5));
    }
    for _ in 0..2 * kept {
        let mut pick = || ((rng.uniform(0.0, 1.0) * base.len() as f64) as usize).min(base.len() - 1);
        let (p, q) = (pick(), pick());
        let (l, m) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
        let e: Vec<f64> = rng.vector(n, 1.0).into_iter().map(|v| 0.05 * v).collect();
        let a: Vec<f64> = (0..n)
            .map(|j| l * base[p].0[j] + m * base[q].0[j] + e[j])
            .collect();
        let rate: f64 = e.iter().zip(&speeds).map(|(e, v)| e.abs() * v).sum();
        let b = l * base[p].1 + m * base[q].1 - rate - rng.uniform(0.0, 0.1);
        rows.push(&a, b, f64::INFINITY).unwrap();
        if mark {
            rows.mark_redundant(rows.len() - 1);
        }
    }
    let level = stack.add_level("inequalities");
    stack.add_rows(level, "rows", rows).unwrap();

    let mut tasks = Rows::new(n);
    for _ in 0..(n / 2).max(1) {
        let a = rng.vector(n, 1.0);
        tasks.push_equality(&a, rng.uniform(-3.0, 3.0)).unwrap();
    }
    let level = stack.add_level("tasks");
    stack.add_rows(level, "tasks", tasks).unwrap();
    stack
}

#[test]
fn marks_change_nothing_whether_or_not_the_level_can_be_met() {
    let mut met = 0;
    let mut unmet = 0;
    for seed in 0..400u64 {
        let infeasible = seed.is_multiple_of(4);
        let marked = stack(seed, true, infeasible)
            .solve(&(), &SolveOptions::default())
            .unwrap();
        let plain = stack(seed, false, infeasible)
            .solve(&(), &SolveOptions::default())
            .unwrap();
        for s in [&marked, &plain] {
            assert!(s.complete, "seed {seed}: {:?}", s.levels);
            assert!(
                s.levels.iter().all(|l| l.method == Method::ActiveSet),
                "seed {seed}"
            );
        }
        let gap = marked
            .qdot
            .iter()
            .zip(&plain.qdot)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-9, "seed {seed}: marked and plain differ by {gap}");
        // The slack of the inequality level, with every row counted.
        assert!((marked.levels[1].slack_norm - plain.levels[1].slack_norm).abs() < 1e-9);
        if plain.levels[1].slack_norm > 1e-6 {
            unmet += 1;
        } else {
            met += 1;
        }
    }
    println!("levels met {met}, not met {unmet}");
    assert!(met > 150 && unmet > 50, "met {met}, not met {unmet}");
}

/// A stack dumped as JSON ([`Stack::problem`]) keeps its marks: the
/// replay from the text solves the same rows the same way, bit for bit and
/// iteration for iteration. Without the marks the solves go other ways.
#[test]
fn a_dumped_stack_keeps_its_marks_and_replays_the_same_solve() {
    let mut other_path = 0;
    for seed in 0..100u64 {
        let mut s = stack(seed, true, seed.is_multiple_of(4));
        let solution = s.solve(&(), &SolveOptions::default()).unwrap();
        let marked: usize = s.assembled().map(|(_, rows)| rows.redundant_count()).sum();
        let text = s.problem(&()).unwrap().to_json();
        let mut problem = Problem::from_json(&text).unwrap();
        let rows = || problem.levels.iter().flat_map(|l| &l.rows);
        assert_eq!(rows().filter(|r| r.redundant).count(), marked, "seed {seed}");
        let replay = problem.solve(&SolveOptions::default()).unwrap();
        assert_eq!(replay.qdot, solution.qdot, "seed {seed}");
        let iterations =
            |s: &taskstack::stack::Solution| s.levels.iter().map(|l| l.iterations).collect::<Vec<_>>();
        assert_eq!(iterations(&replay), iterations(&solution), "seed {seed}");
        problem
            .levels
            .iter_mut()
            .flat_map(|l| &mut l.rows)
            .for_each(|r| r.redundant = false);
        let plain = problem.solve(&SolveOptions::default()).unwrap();
        other_path += usize::from(iterations(&plain) != iterations(&solution));
    }
    assert!(
        other_path > 10,
        "only {other_path} of 100 solves change without the marks"
    );
}

/// The slack the active set reports for each level (it skips the products
/// of rows it can prove hold) is each level's violation norm evaluated
/// directly at the answer, every row counted.
#[test]
fn reported_slack_is_the_violation_of_every_row_at_the_answer() {
    let mut nonzero = 0;
    for seed in 0..400u64 {
        let infeasible = seed.is_multiple_of(4);
        let mut s = stack(seed, true, infeasible);
        let solution = s.solve(&(), &SolveOptions::default()).unwrap();
        for ((name, rows), level) in s.assembled().zip(&solution.levels) {
            let want = rows.violation_norm(&solution.qdot);
            let tol = 1e-12 * (1.0 + want);
            assert!(
                (level.slack_norm - want).abs() <= tol,
                "seed {seed}, level `{name}`: reported {} vs {want}",
                level.slack_norm
            );
            if want > 1e-6 {
                nonzero += 1;
            }
        }
    }
    assert!(nonzero > 100, "{nonzero} levels with slack");
}

/// `min a·v` over the base velocities `v = (ẋ, ẏ, ψ̇)` that keep every
/// `kept` row `a_k·v ≥ b_k` inside the base's limits at yaw `yaw` (in the
/// base's own axes), by Clarabel; `None` if that set is empty.
fn lp_min(a: [f64; 3], kept: &[([f64; 3], f64)], limits: [f64; 3], yaw: f64) -> Option<f64> {
    let (s, c) = yaw.sin_cos();
    // Rows of `A v ≤ b` (Clarabel: A v + s = b, s ≥ 0).
    let mut rows: Vec<([f64; 3], f64)> = kept.iter().map(|(a, b)| (a.map(|v| -v), -b)).collect();
    for (dir, limit) in [
        ([c, s, 0.0], limits[0]),
        ([-s, c, 0.0], limits[1]),
        ([0.0, 0.0, 1.0], limits[2]),
    ] {
        rows.push((dir, limit));
        rows.push((dir.map(|v| -v), limit));
    }
    let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for (r, (row, _)) in rows.iter().enumerate() {
        for (k, &x) in row.iter().enumerate() {
            if x != 0.0 {
                i.push(r);
                j.push(k);
                v.push(x);
            }
        }
    }
    let a_mat = CscMatrix::new_from_triplets(rows.len(), 3, i, j, v);
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    let p = CscMatrix::new(3, 3, vec![0; 4], vec![], vec![]);
    let settings = DefaultSettings::<f64> {
        verbose: false,
        ..Default::default()
    };
    let cones = [SupportedConeT::NonnegativeConeT(rows.len())];
    let mut solver = DefaultSolver::new(&p, &a, &a_mat, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.obj_val),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => None,
        other => panic!("the LP ended {other:?}"),
    }
}

/// The front lidar's readings of a wall `wall` ahead of it and a person (a
/// circle of radius 0.2 m at `person`, in the lidar's frame).
fn front_scan(suite: &SensorSuite, wall: f64, person: [f64; 2]) -> Readings {
    let mut readings = Readings::empty(suite.beam_count());
    let lidar = &suite.sensors[suite.sensor("lidar_front").unwrap()];
    for i in lidar.beams.clone() {
        let beam = &suite.beams[i];
        let (dx, dy) = (beam.direction.x, beam.direction.y);
        let mut t = if dx > 1e-9 { wall / dx } else { f64::INFINITY };
        // |t d − c|² = R²: t² − 2 t (d·c) + |c|² − R² = 0.
        let along = dx * person[0] + dy * person[1];
        let disc = along * along - (person[0].powi(2) + person[1].powi(2) - 0.04);
        if disc >= 0.0 && along - disc.sqrt() > 0.0 {
            t = t.min(along - disc.sqrt());
        }
        readings.distances[i] = t.min(beam.range);
    }
    readings
}

/// The YuMi's model, bodies, sensors and speed limits.
fn yumi() -> (Model, RobotShapes, SensorSuite, VelocityBox) {
    let model = yumi_ridgeback::model().unwrap();
    let (shapes, _) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    let limits = JointLimits::new(soft_limits(&model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap();
    (model, shapes, suite, limits.velocity_box())
}

#[test]
fn every_lidar_row_marked_redundant_is_implied_by_the_unmarked_ones() {
    let (model, shapes, suite, speeds) = yumi();
    let mut rng = Rng::new(11);
    let (mut marked, mut checked) = (0, 0);
    for case in 0..12 {
        let yaw = rng.uniform(-3.0, 3.0);
        let config = model.configure(&home_q(&model, [0.3, -0.2, yaw])).unwrap();
        let mut proximity =
            ProximityConstraint::new(suite.clone(), shapes.clone(), 2.0, speeds.clone()).unwrap();
        let wall = rng.uniform(0.5, 1.2);
        let person = [rng.uniform(0.3, 0.8), rng.uniform(-0.8, 0.8)];
        proximity.set_readings(&front_scan(&suite, wall, person)).unwrap();
        let mut rows = Rows::new(model.dof());
        proximity.fill(&config, &mut rows).unwrap();
        let stats = proximity.stats();
        assert_eq!(stats.redundant, rows.redundant_count(), "case {case}");
        let base = model.base_columns();
        let row3 = |i: usize| {
            let a = rows.row(i).a;
            assert!(
                a.iter().enumerate().all(|(j, v)| base.contains(&j) || *v == 0.0),
                "a lidar row moves only the base"
            );
            (
                [a[base.start], a[base.start + 1], a[base.start + 2]],
                rows.row(i).lo,
            )
        };

        let kept: Vec<([f64; 3], f64)> = (0..rows.len())
            .filter(|&i| !rows.is_redundant(i))
            .map(row3)
            .collect();
        for i in (0..rows.len()).filter(|&i| rows.is_redundant(i)) {
            let (a, b) = row3(i);
            if let Some(min) = lp_min(a, &kept, BASE_VELOCITY_LIMITS, yaw) {
                assert!(
                    min >= b - 1e-7 * (1.0 + b.abs()),
                    "case {case}, row {i}: min {min} < {b}"
                );
                checked += 1;
            }
        }
        marked += rows.redundant_count();
        println!(
            "case {case}: {} rows, {} marked redundant, {} kept",
            rows.len(),
            rows.redundant_count(),
            kept.len()
        );
    }
    // The rows of the wall facing the chassis's front face rest on their
    // neighbours; those the chassis's corners see turn, and are needed.
    assert!(marked > 150 && checked == marked, "checked {checked} of {marked}");
}

#[test]
fn rows_reused_while_a_scan_repeats_are_those_a_fresh_fill_makes() {
    let (model, shapes, suite, speeds) = yumi();
    let new_constraint = || {
        let mut p = ProximityConstraint::new(suite.clone(), shapes.clone(), 2.0, speeds.clone()).unwrap();
        // As in the controller: the lidars look out through the chassis.
        let chassis = p.shapes_mut().find("chassis").unwrap();
        p.set_transparent(taskstack::sensors::SensorKind::Lidar, &[chassis]);
        p
    };
    let mut kept = new_constraint();
    let mut rng = Rng::new(12);
    let readings = front_scan(&suite, 0.8, [0.5, 0.4]);
    let (mut reused, mut fills) = (0, 0);
    let home = home_q(&model, [0.0; 3]);
    for step in 0..60 {
        // The base drives and turns; every tenth cycle the arms move too,
        // sometimes low, near the lidar's plane.
        let mut q = home.clone();
        let base = model.base_columns();
        q[base.start] = 0.01 * step as f64;
        q[base.start + 1] = -0.005 * step as f64;
        q[base.start + 2] = 0.03 * step as f64;
        if step % 10 == 9 {
            for j in taskstack::robots::yumi_ridgeback::RIGHT_ARM {
                q[j] += rng.uniform(-1.5, 1.5);
            }
        }
        let config = model.configure(&q).unwrap();
        kept.set_readings(&readings).unwrap();
        let mut rows = Rows::new(model.dof());
        kept.fill(&config, &mut rows).unwrap();
        let mut fresh = new_constraint();
        fresh.set_readings(&readings).unwrap();
        let mut want = Rows::new(model.dof());
        fresh.fill(&config, &mut want).unwrap();
        let (got_stats, want_stats) = (kept.stats(), fresh.stats());
        reused += got_stats.reused_sensors;
        fills += 1;
        assert_eq!(counts(&got_stats), counts(&want_stats), "step {step}");
        // The same up to rounding: the reused rows were made at another
        // pose of the base.
        assert!(
            (got_stats.min_margin - want_stats.min_margin).abs() < 1e-12,
            "step {step}"
        );
        assert_same_rows(&rows, &want, step);
    }
    println!("{reused} sensor fills reused in {fills} cycles");
    assert!(
        reused >= fills,
        "the lidars' rows are reused: {reused} in {fills} cycles"
    );
}

/// A repeated scan with lost updates: the hits held through them are points
/// in the world, so their rows change as the base moves, while the rows of
/// the scan's own hits do not. The hits' rows are reused and the held ones
/// made anew: the rows equal, to rounding, those of a constraint that saw
/// the first scan at the same pose and this one fresh now, and most cycles
/// reuse.
#[test]
fn a_repeated_scan_with_held_hits_reuses_its_own_hits_rows() {
    let (model, shapes, suite, speeds) = yumi();
    let new_constraint = || {
        let mut p = ProximityConstraint::new(suite.clone(), shapes.clone(), 2.0, speeds.clone()).unwrap();
        let chassis = p.shapes_mut().find("chassis").unwrap();
        p.set_transparent(taskstack::sensors::SensorKind::Lidar, &[chassis]);
        p
    };
    let first = front_scan(&suite, 0.8, [0.5, 0.4]);
    // The next scan loses every seventh beam that saw something.
    let mut lost = first.clone();
    let lidar = suite.sensors[suite.sensor("lidar_front").unwrap()].beams.clone();
    let mut dropped = 0;
    for i in lidar.clone().step_by(7) {
        if first.distances[i] < suite.beams[i].range {
            lost.distances[i] = f64::INFINITY;
            dropped += 1;
        }
    }
    assert!(dropped > 20, "{dropped} beams lost");
    let home = home_q(&model, [0.0; 3]);
    let at = |step: usize| {
        let mut q = home.clone();
        let base = model.base_columns();
        q[base.start] = 0.004 * step as f64;
        q[base.start + 2] = 0.002 * step as f64;
        model.configure(&q).unwrap()
    };
    let period = 0.008;
    let mut kept = new_constraint();
    kept.set_time(0.0).unwrap();
    kept.set_readings(&first).unwrap();
    kept.fill(&at(0), &mut Rows::new(model.dof())).unwrap();
    let (mut reused, mut held) = (0, 0);
    for step in 1..10 {
        let (now, config) = (period * step as f64, at(step));
        kept.set_time(now).unwrap();
        kept.set_readings(&lost).unwrap();
        let mut rows = Rows::new(model.dof());
        kept.fill(&config, &mut rows).unwrap();
        let mut fresh = new_constraint();
        fresh.set_time(0.0).unwrap();
        fresh.set_readings(&first).unwrap();
        fresh.fill(&at(0), &mut Rows::new(model.dof())).unwrap();
        fresh.set_time(now).unwrap();
        fresh.set_readings(&lost).unwrap();
        let mut want = Rows::new(model.dof());
        fresh.fill(&config, &mut want).unwrap();
        let (got_stats, want_stats) = (kept.stats(), fresh.stats());
        reused += got_stats.reused_sensors;
        held += got_stats.held;
        assert_eq!(counts(&got_stats), counts(&want_stats), "step {step}");
        assert_eq!(got_stats.held, want_stats.held, "step {step}");
        assert_same_rows(&rows, &want, step);
    }
    // The first cycle of the lost scan is fresh; the rest reuse its hits
    // (the rear lidar's empty scan too).
    assert!(held >= 9 * 20, "{held} held hits");
    assert!(reused >= 2 * 8, "{reused} sensor fills reused");
}

/// Asserts the same rows, marks included, to 1e-12 (the reused rows were
/// made at another pose of the base).
fn assert_same_rows(rows: &Rows, want: &Rows, step: usize) {
    assert_eq!(rows.len(), want.len(), "step {step}");
    for i in 0..rows.len() {
        let (a, b) = (rows.row(i), want.row(i));
        assert_eq!(rows.is_redundant(i), want.is_redundant(i), "step {step}, row {i}");
        assert!(
            (a.lo - b.lo).abs() < 1e-12,
            "step {step}, row {i}: {} vs {}",
            a.lo,
            b.lo
        );
        for (x, y) in a.a.iter().zip(b.a) {
            assert!(
                (x - y).abs() < 1e-12,
                "step {step}, row {i}: {:?} vs {:?}",
                a.a,
                b.a
            );
        }
    }
}

/// The counts of [`taskstack::constraints::ProximityStats`] a reuse must
/// repeat exactly (all but whether it was a reuse).
fn counts(s: &taskstack::constraints::ProximityStats) -> [usize; 8] {
    [
        s.readings,
        s.rows,
        s.invalid,
        s.nothing_seen,
        s.self_hits,
        s.known_object,
        s.cannot_bind,
        s.redundant,
    ]
}
