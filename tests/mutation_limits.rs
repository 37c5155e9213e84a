//! `JointLimits::set_speed_scale` (the stale-sensor slow-down): the scale
//! applies to every arm joint's speed and to the planar base's three speed
//! rows, while the robot moves under a task that asks for more than the
//! scaled limits; out-of-range scales are refused and change nothing.
//!
//! The limits are made here by hand; the robot model only turns `q` into a
//! `Configuration` (all the limits read of it is `q`), and is built in one
//! place, [`Robot`].

use std::ops::Range;

use taskstack::constraints::JointLimits;
use taskstack::kinematics::{Configuration, JointLimit, Model};
use taskstack::robots::yumi_ridgeback;
use taskstack::stack::{Constraint, Handle, LevelStatus, Method, Rows, SolveOptions, Stack};

/// The only use of a robot model in this file: its joint count, its base
/// columns (x, y, yaw) and a configuration at `q`.
struct Robot(Model);

impl Robot {
    fn new() -> Self {
        Robot(yumi_ridgeback::model().expect("the YuMi model builds"))
    }
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn base(&self) -> Range<usize> {
        self.0.base_columns()
    }
    fn configure(&self, q: &[f64]) -> Configuration {
        self.0.configure(q).expect("a finite q of the right length")
    }
}

/// Base speed limits `[V_x, V_y, V_ψ]` `[m/s, m/s, rad/s]`, in the base's
/// frame.
const BASE_SPEEDS: [f64; 3] = [0.6, 0.4, 0.9];
/// The base velocity the task asks for, world frame: `(ẋ, ẏ, ψ̇)`.
const BASE_ASK: [f64; 3] = [2.0, -1.5, 2.0];
const DT: f64 = 0.05;

/// A different speed per joint, position limits far away (±10 with gain
/// 0.5: bounds of ±5 at the start, never reached by the speeds here).
fn limits(robot: &Robot) -> Vec<JointLimit> {
    (0..robot.dof())
        .map(|i| JointLimit {
            lower: -10.0,
            upper: 10.0,
            velocity: 0.3 + 0.1 * i as f64,
        })
        .collect()
}

fn joint_limits(robot: &Robot) -> JointLimits {
    JointLimits::new(limits(robot), 0.5)
        .unwrap()
        .with_planar_base(robot.base(), BASE_SPEEDS)
        .unwrap()
}

/// The limits above a task asking every arm joint for twice its speed limit
/// and the base for [`BASE_ASK`]: every speed limit binds.
fn stack(robot: &Robot) -> (Stack<Configuration>, Handle<JointLimits>) {
    let n = robot.dof();
    let mut stack = Stack::new(n).unwrap();
    let top = stack.add_level("limits");
    let limits = stack
        .add_constraint(top, "joint limits", joint_limits(robot))
        .unwrap();
    let task = stack.add_level("task");
    let mut rows = Rows::new(n);
    let base = robot.base();
    let speeds = self::limits(robot);
    for i in 0..n {
        let mut a = vec![0.0; n];
        a[i] = 1.0;
        let ask = match base.clone().position(|j| j == i) {
            Some(k) => BASE_ASK[k],
            None => 2.0 * speeds[i].velocity,
        };
        rows.push_equality(&a, ask).unwrap();
    }
    stack.add_rows(task, "ask", rows).unwrap();
    (stack, limits)
}

/// What the limits scaled by `scale` allow of the task at yaw `yaw`: each
/// arm joint at its scaled limit; the base's asked velocity turned into its
/// frame, clamped to its scaled box there (the box is aligned with that
/// frame and the task's error is rotation-invariant), and turned back.
fn expected(robot: &Robot, yaw: f64, scale: f64) -> Vec<f64> {
    let limits = limits(robot);
    let base = robot.base();
    let mut qdot: Vec<f64> = limits.iter().map(|l| scale * l.velocity).collect();
    let (s, c) = yaw.sin_cos();
    let [ax, ay, aw] = BASE_ASK;
    let [vx, vy, vw] = BASE_SPEEDS.map(|v| scale * v);
    let (u, w) = (
        (c * ax + s * ay).clamp(-vx, vx),
        (-s * ax + c * ay).clamp(-vy, vy),
    );
    qdot[base.start] = c * u - s * w;
    qdot[base.start + 1] = s * u + c * w;
    qdot[base.start + 2] = aw.clamp(-vw, vw);
    qdot
}

/// Runs `cycles` control cycles from `q`, integrating each solve's q̇, and
/// checks every cycle's q̇ against [`expected`] at that cycle's yaw.
fn run(robot: &Robot, stack: &mut Stack<Configuration>, q: &mut [f64], scale: f64, cycles: usize) {
    let yaw = robot.base().start + 2;
    for k in 0..cycles {
        let s = stack
            .solve(&robot.configure(q), &SolveOptions::default())
            .unwrap();
        assert!(s.complete, "cycle {k}: {:?}", s.levels);
        assert!(s.levels.iter().all(|l| l.method == Method::ActiveSet));
        assert_eq!(s.levels[0].status, LevelStatus::Solved);
        let want = expected(robot, q[yaw], scale);
        for (j, (got, want)) in s.qdot.iter().zip(&want).enumerate() {
            assert!(
                (got - want).abs() < 1e-9,
                "scale {scale}, cycle {k}, joint {j} (base {:?}): q̇ {got}, expected {want}",
                robot.base()
            );
        }
        for (q, v) in q.iter_mut().zip(&s.qdot) {
            *q += DT * v;
        }
    }
}

#[test]
fn speed_scale_slows_arm_joints_and_base_rows_while_moving() {
    let robot = Robot::new();
    let base = robot.base();
    let (mut stack, limits) = stack(&robot);
    let mut q = vec![0.0; robot.dof()];
    q[base.start + 2] = 0.7;
    // Full speed, then slowed to a quarter, then full speed again: the
    // base turns all along, so its rows are filled at a new yaw each cycle.
    run(&robot, &mut stack, &mut q, 1.0, 10);
    let turned = q[base.start + 2];
    assert!(
        (turned - (0.7 + 10.0 * DT * BASE_SPEEDS[2])).abs() < 1e-9,
        "{turned}"
    );
    stack.get_mut(limits).set_speed_scale(0.25).unwrap();
    run(&robot, &mut stack, &mut q, 0.25, 10);
    assert!(
        (q[base.start + 2] - (turned + 2.5 * DT * BASE_SPEEDS[2])).abs() < 1e-9,
        "yaw {} after the slow cycles",
        q[base.start + 2]
    );
    stack.get_mut(limits).set_speed_scale(1.0).unwrap();
    run(&robot, &mut stack, &mut q, 1.0, 3);
}

/// The scaled bounds as filled: arm rows `±s V_i`, base rows `±s V` on
/// the rows `(cos ψ, sin ψ, 0)`, `(−sin ψ, cos ψ, 0)`, `(0, 0, 1)`.
#[test]
fn speed_scale_scales_every_filled_bound() {
    let robot = Robot::new();
    let (n, base) = (robot.dof(), robot.base());
    let speeds = limits(&robot);
    let mut q = vec![0.0; n];
    q[base.start + 2] = -2.2;
    let config = robot.configure(&q);
    let mut jl = joint_limits(&robot);
    for scale in [1.0, 0.5, 0.1] {
        jl.set_speed_scale(scale).unwrap();
        let mut rows = Rows::new(n);
        jl.fill(&config, &mut rows).unwrap();
        assert_eq!(rows.len(), n);
        let arm: Vec<usize> = (0..n).filter(|i| !base.contains(i)).collect();
        for (r, &j) in arm.iter().enumerate() {
            let v = scale * speeds[j].velocity;
            assert_eq!((rows.lower()[r], rows.upper()[r]), (-v, v), "joint {j}");
        }
        let (s, c) = q[base.start + 2].sin_cos();
        let directions = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]];
        for k in 0..3 {
            let r = arm.len() + k;
            let v = scale * BASE_SPEEDS[k];
            assert_eq!((rows.lower()[r], rows.upper()[r]), (-v, v), "base row {k}");
            assert_eq!(&rows.row(r).a[base.clone()], &directions[k][..], "base row {k}");
        }
    }
}

#[test]
fn speed_scale_outside_zero_to_one_is_refused_and_changes_nothing() {
    let robot = Robot::new();
    let n = robot.dof();
    let config = robot.configure(&vec![0.0; n]);
    let mut jl = joint_limits(&robot);
    jl.set_speed_scale(0.5).unwrap();
    let mut before = Rows::new(n);
    jl.fill(&config, &mut before).unwrap();
    for bad in [
        0.0,
        -0.0,
        -0.25,
        1.0 + 1e-12,
        2.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let Err(err) = jl.set_speed_scale(bad) else {
            panic!("speed scale {bad} accepted");
        };
        assert!(
            matches!(&err, taskstack::Error::InvalidParameter { name, .. } if name == "speed_scale"),
            "{bad}: {err}"
        );
        let mut after = Rows::new(n);
        jl.fill(&config, &mut after).unwrap();
        assert_eq!(after.lower(), before.lower(), "{bad} changed the bounds");
        assert_eq!(after.upper(), before.upper(), "{bad} changed the bounds");
    }
    // The ends of (0, 1]: the smallest positive scale and 1 itself.
    jl.set_speed_scale(f64::MIN_POSITIVE).unwrap();
    jl.set_speed_scale(1.0).unwrap();
    let speeds = limits(&robot);
    assert_eq!(jl.bounds(0, 0.0), (-speeds[0].velocity, speeds[0].velocity));
}
