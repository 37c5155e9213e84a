//! One finite-difference harness over every task and constraint: at random
//! configurations of the YuMi-on-Ridgeback, each row's `a·δq` predicts the
//! first-order change of the quantity it constrains.

use taskstack::kinematics::{Configuration, Model};
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{self, Frames};
use taskstack::spatial::{Mat3, Pose, Quat, Vec3};
use taskstack::stack::{Rows, Stack, Task};
use taskstack::tasks::{BaseTask, PoseTask, RelativePoseTask};

fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .joint_limits()
        .iter()
        .map(|l| {
            if l.lower.is_finite() {
                rng.range(l.lower, l.upper)
            } else {
                rng.range(-2.0, 2.0)
            }
        })
        .collect()
}

fn unit_direction(n: usize, rng: &mut Rng) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.into_iter().map(|x| x / norm).collect()
}

fn step(q: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(q, d)| q + h * d).collect()
}

/// The rows a task fills at `config`, through a one-level stack.
fn task_rows<T: Task<Configuration>>(task: T, config: &Configuration) -> Rows {
    let mut stack = Stack::new(config.q().len()).unwrap();
    let level = stack.add_level("task");
    stack.add_task(level, "task", task, 0.0).unwrap();
    stack.assemble(config).unwrap();
    stack.assembled().next().unwrap().1.clone()
}

/// `[Δp; rotation vector of R₊R₋ᵀ] / 2h`: the central-difference twist of a
/// pose (ω in the pose's parent frame).
fn pose_rate(minus: Pose, plus: Pose, h: f64) -> [f64; 6] {
    let dp = (plus.translation - minus.translation) * (0.5 / h);
    let dr = Quat::from_rotation(&(plus.rotation * minus.rotation.transpose()));
    let w = rotation_vector(dr) * (0.5 / h);
    [dp.x, dp.y, dp.z, w.x, w.y, w.z]
}

fn rotation_vector(q: Quat) -> Vec3 {
    let q = q.positive();
    let s = q.vector().norm();
    if s < 1e-15 {
        q.vector() * 2.0
    } else {
        q.vector() * (2.0 * s.atan2(q.w) / s)
    }
}

fn assert_predicts(rows: &Rows, dir: &[f64], observed: &[f64], what: &str) {
    assert_eq!(rows.len(), observed.len(), "{what}");
    for (i, (row, obs)) in rows.iter().zip(observed).enumerate() {
        let predicted = row.dot(dir);
        let scale = 1.0 + predicted.abs().max(obs.abs());
        assert!(
            (predicted - obs).abs() <= 1e-6 * scale,
            "{what} row {i}: a·δq = {predicted}, finite difference {obs}"
        );
    }
}

fn setup() -> (Model, Frames) {
    let model = yumi_ridgeback::model().unwrap();
    let frames = Frames::resolve(&model).unwrap();
    (model, frames)
}

const H: f64 = 1e-6;

#[test]
fn finite_difference_global_and_local_pose_tasks() {
    let (model, frames) = setup();
    let mut rng = Rng::new(11);
    for _ in 0..20 {
        let q = random_q(&model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = model.configure(&q).unwrap();
        let minus = model.configure(&step(&q, &dir, -H)).unwrap();
        let plus = model.configure(&step(&q, &dir, H)).unwrap();
        for frame in [frames.tcp_l, frames.tcp_r] {
            let rows = task_rows(PoseTask::global(frame, Pose::IDENTITY), &config);
            let rate = pose_rate(
                minus.world_from(frame).unwrap(),
                plus.world_from(frame).unwrap(),
                H,
            );
            assert_predicts(&rows, &dir, &rate, "global pose task");
            let rows = task_rows(PoseTask::local(frame, Pose::IDENTITY), &config);
            let rate = pose_rate(minus.base_from(frame).unwrap(), plus.base_from(frame).unwrap(), H);
            assert_predicts(&rows, &dir, &rate, "local pose task");
        }
    }
}

#[test]
fn finite_difference_relative_pose_task() {
    let (model, frames) = setup();
    let mut rng = Rng::new(12);
    for _ in 0..20 {
        let q = random_q(&model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = model.configure(&q).unwrap();
        let task = RelativePoseTask::new(frames.tcp_l, frames.tcp_r, Pose::IDENTITY);
        let current = |c: &Configuration| task.current(c).unwrap();
        let minus = current(&model.configure(&step(&q, &dir, -H)).unwrap());
        let plus = current(&model.configure(&step(&q, &dir, H)).unwrap());
        // ω of r_from_l in {r}: R₊R₋ᵀ with both relative rotations.
        let rate = pose_rate(minus, plus, H);
        let rows = task_rows(task, &config);
        assert_predicts(&rows, &dir, &rate, "relative pose task");
    }
}

#[test]
fn finite_difference_base_task() {
    let (model, _) = setup();
    let mut rng = Rng::new(13);
    let q = random_q(&model, &mut rng);
    let dir = unit_direction(q.len(), &mut rng);
    let config = model.configure(&q).unwrap();
    let rows = task_rows(BaseTask::new(model.base_columns(), [0.0; 3]).unwrap(), &config);
    let observed: Vec<f64> = model.base_columns().map(|j| dir[j]).collect();
    assert_predicts(&rows, &dir, &observed, "base task");
}

#[test]
fn pose_errors_vanish_at_the_target_and_point_toward_it() {
    let (model, frames) = setup();
    let q = random_q(&model, &mut Rng::new(14));
    let config = model.configure(&q).unwrap();
    let here = config.world_from(frames.tcp_r).unwrap();
    let task = PoseTask::global(frames.tcp_r, here);
    assert!(task.error(&config).unwrap().iter().all(|e| e.abs() < 1e-12));
    let turned = Pose::new(
        Mat3::rot_z(0.1) * here.rotation,
        here.translation + Vec3::new(0.01, 0.0, 0.0),
    );
    let e = PoseTask::global(frames.tcp_r, turned).error(&config).unwrap();
    assert!((e[0] - 0.01).abs() < 1e-12 && e[1].abs() < 1e-12);
    assert!((e[5] - 0.1f64.sin()).abs() < 1e-9, "{e:?}");
}
