//! The tasks' feed-forward rate ẋ_d (`docs/DESIGN.md#rows`): every task row
//! is `J q̇ = ẋ_d + K e`, and a moving reference is tracked without lag
//! because of it.
//!
//! - The rows a stack assembles from a pose task (global and local, all
//!   axes or some), the relative pose task and the base task with a moving
//!   reference have `lo = hi = ẋ_d + K e` exactly, with `e` the task's own
//!   error and `J` its Jacobian.
//! - A closed loop tracking a ramp `p_d(t) = p₀ + v t` with the
//!   feed-forward settles on no error; without it, on `v / K` (the error at
//!   which `K e` alone moves the tool at `v`).

mod fixtures;

use taskstack::kinematics::{Configuration, Jacobian, Model};
use taskstack::spatial::{Mat3, Pose, Vec3};
use taskstack::stack::{SolveOptions, Stack};
use taskstack::tasks::{Axes, BaseTask, PoseTask, RelativePoseTask};

const GAIN: f64 = 10.0;

/// The torso with two arms on a planar base, at a configuration away from
/// its neutral pose.
fn torso() -> (Model, Configuration) {
    let model = fixtures::ALL
        .iter()
        .find(|f| f.name == "torso_two_arms_head")
        .unwrap()
        .model();
    let q: Vec<f64> = model
        .neutral()
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.1 + 0.07 * i as f64)
        .collect();
    let config = model.configure(&q).unwrap();
    (model, config)
}

/// A pose near `pose`, so that the task has an error.
fn nudged(pose: Pose) -> Pose {
    Pose::new(
        Mat3::from_axis_angle(Vec3::new(0.3, -0.5, 0.8).try_normalize().unwrap(), 0.2) * pose.rotation,
        pose.translation + Vec3::new(0.03, -0.02, 0.05),
    )
}

/// The rows of the one level of `stack` at `config`.
fn assembled(
    stack: &mut Stack<Configuration>,
    config: &Configuration,
) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    stack.assemble(config).unwrap();
    let (_, rows) = stack.assembled().next().unwrap();
    (
        rows.iter().map(|r| r.a.to_vec()).collect(),
        rows.lower().to_vec(),
        rows.upper().to_vec(),
    )
}

fn assert_rows(what: &str, got: &(Vec<Vec<f64>>, Vec<f64>, Vec<f64>), jacobian: &[Vec<f64>], rhs: &[f64]) {
    let (a, lo, hi) = got;
    assert_eq!(a.len(), rhs.len(), "{what}: rows");
    for i in 0..rhs.len() {
        assert_eq!(a[i], jacobian[i], "{what}, row {i}: coefficients");
        assert_eq!(lo[i], hi[i], "{what}, row {i}: an equality");
        assert_eq!(lo[i], rhs[i], "{what}, row {i}: ẋ_d + K e");
    }
}

fn jacobian_rows(j: &Jacobian, rows: &[usize]) -> Vec<Vec<f64>> {
    rows.iter().map(|&i| j.row(i).to_vec()).collect()
}

#[test]
fn pose_task_rows_are_the_feed_forward_plus_the_gain_times_the_error() {
    let (model, config) = torso();
    let tool = model.frame("l_tool").unwrap();
    let here = config.world_from(tool).unwrap();
    let here_in_base = config.world_from_base().inverse() * here;
    let (v, w) = (Vec3::new(0.12, -0.05, 0.07), Vec3::new(-0.3, 0.2, 0.45));
    let ff = [v.x, v.y, v.z, w.x, w.y, w.z];
    let mut jw = Jacobian::zeros(model.dof());
    config.jacobian_world(tool, Vec3::ZERO, &mut jw).unwrap();
    let mut jb = Jacobian::zeros(model.dof());
    config.jacobian_base(tool, Vec3::ZERO, &mut jb).unwrap();
    let selections: [(&str, Axes, Vec<usize>); 4] = [
        ("all axes", Axes::ALL, (0..6).collect()),
        ("position", Axes::POSITION, vec![0, 1, 2]),
        ("orientation", Axes::ORIENTATION, vec![3, 4, 5]),
        (
            "x, z, ω_y",
            Axes([true, false, true, false, true, false]),
            vec![0, 2, 4],
        ),
    ];
    for (local, j) in [(false, &jw), (true, &jb)] {
        for (name, axes, picked) in &selections {
            let what = format!("{} pose task, {name}", if local { "local" } else { "global" });
            let task = if local {
                PoseTask::local(tool, nudged(here_in_base))
            } else {
                PoseTask::global(tool, nudged(here))
            }
            .with_axes(*axes)
            .unwrap();
            let mut stack = Stack::new(model.dof()).unwrap();
            let level = stack.add_level("task");
            let h = stack.add_task(level, "pose", task, GAIN).unwrap();
            let desired = stack.get(h).desired();
            stack.get_mut(h).set_reference(desired, v, w).unwrap();
            let e = stack.get(h).error(&config).unwrap();
            assert!(e.iter().any(|x| x.abs() > 0.01), "{what}: an error to correct");
            let rhs: Vec<f64> = picked.iter().map(|&i| ff[i] + GAIN * e[i]).collect();
            let got = assembled(&mut stack, &config);
            assert_rows(&what, &got, &jacobian_rows(j, picked), &rhs);
            // A fixed target again: no feed-forward.
            stack.get_mut(h).set_target(desired).unwrap();
            let rhs: Vec<f64> = picked.iter().map(|&i| GAIN * e[i]).collect();
            let got = assembled(&mut stack, &config);
            assert_rows(&what, &got, &jacobian_rows(j, picked), &rhs);
        }
    }
}

#[test]
fn relative_and_base_task_rows_carry_their_feed_forward() {
    let (model, config) = torso();
    let (l, r) = (model.frame("l_tool").unwrap(), model.frame("r_tool").unwrap());
    let r_from_l = config.world_from(r).unwrap().inverse() * config.world_from(l).unwrap();
    let mut stack = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("task");
    let h = stack
        .add_task(
            level,
            "relative",
            RelativePoseTask::new(l, r, nudged(r_from_l)),
            GAIN,
        )
        .unwrap();
    // The rows with no feed-forward give the Jacobian and K e.
    let still = assembled(&mut stack, &config);
    let e = stack.get(h).error(&config).unwrap();
    let (v, w) = (Vec3::new(-0.04, 0.09, 0.02), Vec3::new(0.5, -0.1, 0.25));
    let ff = [v.x, v.y, v.z, w.x, w.y, w.z];
    let desired = stack.get(h).desired();
    stack.get_mut(h).set_reference(desired, v, w).unwrap();
    let moving = assembled(&mut stack, &config);
    let rhs: Vec<f64> = (0..6).map(|i| ff[i] + GAIN * e[i]).collect();
    assert_rows("relative pose task", &moving, &still.0, &rhs);
    assert_eq!(still.1, (0..6).map(|i| GAIN * e[i]).collect::<Vec<_>>());

    let mut stack = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("task");
    let h = stack
        .add_task(
            level,
            "base",
            BaseTask::for_model(&model, [0.3, -0.2, 0.5]).unwrap(),
            GAIN,
        )
        .unwrap();
    let velocity = [0.2, -0.15, 0.4];
    stack
        .get_mut(h)
        .set_reference([0.3, -0.2, 0.5], velocity)
        .unwrap();
    let e = stack.get(h).error(&config);
    let b = model.base_columns();
    let unit = |k: usize| {
        let mut a = vec![0.0; model.dof()];
        a[b.start + k] = 1.0;
        a
    };
    let rhs: Vec<f64> = (0..3).map(|k| velocity[k] + GAIN * e[k]).collect();
    assert_rows(
        "base task",
        &assembled(&mut stack, &config),
        &[unit(0), unit(1), unit(2)],
        &rhs,
    );
}

/// The 7-dof arm's tool tracks `p₀ + v t` (position only) from where it
/// starts, at 250 Hz for 2 s; returns the error `p_d − p` of every cycle.
/// Each cycle's rows are checked against `ẋ_d + K e`.
fn track_ramp(feed_forward: bool) -> Vec<Vec3> {
    let model = fixtures::ALL[0].model();
    assert_eq!(fixtures::ALL[0].name, "arm7");
    let tool = model.frame("tool").unwrap();
    let mut q: Vec<f64> = model.neutral().iter().map(|v| v + 0.3).collect();
    let start = model.configure(&q).unwrap().world_from(tool).unwrap();
    let mut stack = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("tool");
    let h = stack
        .add_task(
            level,
            "tool",
            PoseTask::global(tool, start).with_axes(Axes::POSITION).unwrap(),
            GAIN,
        )
        .unwrap();
    let (dt, v) = (0.004, Vec3::new(0.05, -0.03, 0.02));
    let mut errors = Vec::new();
    for k in 0..500 {
        let t = k as f64 * dt;
        let desired = Pose::new(start.rotation, start.translation + v * t);
        let rate = if feed_forward { v } else { Vec3::ZERO };
        stack.get_mut(h).set_reference(desired, rate, Vec3::ZERO).unwrap();
        let config = model.configure(&q).unwrap();
        let e = stack.get(h).error(&config).unwrap();
        errors.push(Vec3::new(e[0], e[1], e[2]));
        let solution = stack.solve(&config, &SolveOptions::default()).unwrap();
        assert!(solution.complete && solution.levels[0].slack_norm < 1e-9);
        if k % 100 == 0 {
            let (_, rows) = stack.assembled().next().unwrap();
            for i in 0..3 {
                assert_eq!(
                    rows.lower()[i],
                    rate.to_array()[i] + GAIN * e[i],
                    "cycle {k}, row {i}"
                );
            }
        }
        q = model.integrate(&q, &solution.qdot, dt).unwrap();
    }
    errors
}

#[test]
fn a_ramp_is_tracked_without_lag_with_the_feed_forward_and_v_over_k_behind_without() {
    let v = Vec3::new(0.05, -0.03, 0.02);
    let lag = v * (1.0 / GAIN);
    let with = track_ramp(true);
    let without = track_ramp(false);
    // After 1 s (ten time constants) the error has settled.
    let settled = |errors: &[Vec3]| errors[250..].iter().map(|e| e.norm()).fold(0.0, f64::max);
    let worst_with = settled(&with);
    let worst_without_off_lag = without[250..]
        .iter()
        .map(|e| (*e - lag).norm())
        .fold(0.0, f64::max);
    println!(
        "steady-state error: {worst_with:e} m with the feed-forward; \
         {worst_without_off_lag:e} m off v/K = {} m without",
        lag.norm()
    );
    assert!(
        worst_with < 1e-3 * lag.norm(),
        "with the feed-forward the tool lags by {worst_with} m"
    );
    assert!(
        worst_without_off_lag < 0.02 * lag.norm(),
        "without it the tool should lag by v/K = {lag:?}, off by {worst_without_off_lag} m"
    );
}
