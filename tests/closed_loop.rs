//! Closed-loop runs of the YuMi-on-Ridgeback controller: `q ← q + q̇·dt`
//! with dt = 8 ms from the home pose. Each task alone converges; a wall seen
//! by the right arm's sensors holds the wrist off; the grippers driven into
//! each other stay apart; and the order of two conflicting levels decides
//! which of them gives way.
//!
//! The measured figures are printed (`--nocapture`); `docs/MEASUREMENTS.md`
//! records them.

use taskstack::constraints::JointLimits;
use taskstack::kinematics::{Configuration, JointLimit, Model};
use taskstack::robots::yumi_ridgeback::{
    self, BASE_VELOCITY_LIMITS, Controller, ControllerParams, Frames, home_q, soft_limits,
};
use taskstack::sensors::Readings;
use taskstack::spatial::{Mat3, Pose, Vec3};
use taskstack::stack::{Handle, SolveOptions, Stack};
use taskstack::tasks::{PoseTask, RelativePoseTask};

const DT: f64 = 0.008;

/// The controller with the paper's gains (task gain 10) and no deadline,
/// so that a solve is never cut short on a loaded machine.
fn controller() -> Controller {
    Controller::new(ControllerParams {
        deadline: None,
        ..Default::default()
    })
    .unwrap()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn integrate(q: &mut [f64], qdot: &[f64]) {
    integrate_dt(q, qdot, DT);
}

fn integrate_dt(q: &mut [f64], qdot: &[f64], dt: f64) {
    assert!(qdot.iter().all(|v| v.is_finite()), "{qdot:?}");
    for (q, v) in q.iter_mut().zip(qdot) {
        *q += v * dt;
    }
}

/// Every joint inside its soft limits, with a small tolerance.
fn assert_inside(q: &[f64], soft: &[JointLimit], what: &str, t: f64) {
    for (j, (v, l)) in q.iter().zip(soft).enumerate() {
        assert!(
            *v >= l.lower - 1e-6 && *v <= l.upper + 1e-6,
            "{what}, t = {t:.3} s: joint {j} = {v} outside [{}, {}]",
            l.lower,
            l.upper
        );
    }
}

/// `pose` moved by `offset` `[m]` and turned by `angle` `[rad]` about the
/// unit `axis` (both in the pose's parent frame).
fn moved(pose: Pose, offset: Vec3, axis: Vec3, angle: f64) -> Pose {
    Pose::new(
        Mat3::from_axis_angle(axis, angle) * pose.rotation,
        pose.translation + offset,
    )
}

fn unit(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z).try_normalize().unwrap()
}

/// What a convergence run measured.
struct Convergence {
    initial: f64,
    time: f64,
    last: f64,
    steps: usize,
}

/// Runs the controller from `q` with no readings until `error` (at the
/// current configuration) has been below 1e-4 for 0.25 s, at most `seconds`.
/// Asserts every cycle: a complete solve, the error norm never rising (by
/// more than 1e-9) and every joint inside its soft limits.
fn converge(
    c: &mut Controller,
    mut q: Vec<f64>,
    seconds: f64,
    what: &str,
    error: impl Fn(&Controller) -> Vec<f64>,
) -> Convergence {
    let soft = soft_limits(c.model());
    let readings = Readings::empty(c.sensors().beam_count());
    let mut previous = f64::INFINITY;
    let mut initial = None;
    let mut time = None;
    let steps = (seconds / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let report = c.step(&q, &readings).unwrap();
        assert!(
            report.solution.complete,
            "{what}, t = {t:.3} s: {:?}",
            report.solution.levels
        );
        let e = norm(&error(c));
        initial.get_or_insert(e);
        assert!(
            e <= previous + 1e-9,
            "{what}, t = {t:.3} s: error rose from {previous:.3e} to {e:.3e}"
        );
        previous = e;
        if e < 1e-4 && time.is_none() {
            time = Some(t);
        }
        if time.is_some_and(|t0| t >= t0 + 0.25) {
            let c = Convergence {
                initial: initial.unwrap(),
                time: time.unwrap(),
                last: e,
                steps: k,
            };
            println!(
                "{what}: error {:.4} → {:.2e} ({} cycles); below 1e-4 after {:.3} s",
                c.initial, c.last, c.steps, c.time
            );
            return c;
        }
        integrate(&mut q, &report.solution.qdot);
        assert_inside(&q, &soft, what, t + DT);
    }
    panic!("{what}: error still {previous:.3e} after {seconds} s");
}

// ---------------------------------------------------------------------------
// Each task alone.
// ---------------------------------------------------------------------------

#[test]
fn closed_loop_global_right_tool_converges() {
    let mut c = controller();
    let q = home_q(c.model(), [0.0; 3]);
    let config = c.configure(&q).unwrap().clone();
    let h = c.handles();
    let tcp = c.frames().tcp_r;
    let here = config.world_from(tcp).unwrap();
    // 0.1 m forward and up, 20° about a skew axis.
    let target = moved(
        here,
        Vec3::new(0.06, 0.0, 0.08),
        unit(1.0, 1.0, 1.0),
        20f64.to_radians(),
    );
    c.stack_mut().get_mut(h.global_r).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.global_r, true);
    let run = converge(&mut c, q, 4.0, "global right tool", |c| {
        c.stack()
            .get(h.global_r)
            .error(c.configuration())
            .unwrap()
            .to_vec()
    });
    assert!(run.time <= 3.0, "{}", run.time);
    // The pose is reached in {w}, not just the error's norm.
    let p = c.configuration().world_from(tcp).unwrap();
    assert!((p.translation - target.translation).norm() < 1e-4);
}

#[test]
fn closed_loop_local_left_tool_converges() {
    let mut c = controller();
    let q = home_q(c.model(), [0.2, -0.1, 0.3]);
    let config = c.configure(&q).unwrap().clone();
    let h = c.handles();
    let tcp = c.frames().tcp_l;
    let here = config.base_from(tcp).unwrap();
    // 0.1 m outward and up, 20° about another axis, in {m}. (Outward and
    // down, the link 3 capsule meets the torso's damper: not reachable.)
    let target = moved(
        here,
        Vec3::new(0.0, 0.06, 0.08),
        unit(0.0, 1.0, 1.0),
        20f64.to_radians(),
    );
    c.stack_mut().get_mut(h.local_l).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.local_l, true);
    let base0 = q[14..].to_vec();
    let run = converge(&mut c, q, 4.0, "local left tool", |c| {
        c.stack()
            .get(h.local_l)
            .error(c.configuration())
            .unwrap()
            .to_vec()
    });
    assert!(run.time <= 3.0, "{}", run.time);
    // A local task leaves the base where it is (its base columns are zero).
    // (The right arm may still move: the self-collision level can ask it to.)
    let qf = c.configuration().q();
    assert!(
        qf[14..].iter().zip(&base0).all(|(a, b)| (a - b).abs() < 1e-9),
        "{:?}",
        &qf[14..]
    );
}

#[test]
fn closed_loop_relative_pose_converges() {
    let mut c = controller();
    let q = home_q(c.model(), [0.0; 3]);
    let config = c.configure(&q).unwrap().clone();
    let h = c.handles();
    let here = c.stack().get(h.relative).current(&config).unwrap();
    // 5 cm in {r}: the left tool 4 cm closer along the right tool's axis, 3 cm aside.
    let target = Pose::new(here.rotation, here.translation + Vec3::new(0.03, 0.0, -0.04));
    c.stack_mut().get_mut(h.relative).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.relative, true);
    let run = converge(&mut c, q, 4.0, "relative pose", |c| {
        c.stack()
            .get(h.relative)
            .error(c.configuration())
            .unwrap()
            .to_vec()
    });
    assert!((run.initial - 0.05).abs() < 1e-9, "{}", run.initial);
    assert!(run.time <= 3.0, "{}", run.time);
    // Relative task: the base does not move.
    assert!(c.configuration().q()[14..].iter().all(|v| v.abs() < 1e-9));
}

#[test]
fn closed_loop_base_task_converges() {
    let mut c = controller();
    let q = home_q(c.model(), [0.0; 3]);
    let h = c.handles();
    c.stack_mut().get_mut(h.base).set_target([0.5, 0.3, 0.4]).unwrap();
    c.stack_mut().set_enabled(h.base, true);
    let run = converge(&mut c, q, 4.0, "base", |c| {
        c.stack().get(h.base).error(c.configuration()).to_vec()
    });
    assert!(run.time <= 3.0, "{}", run.time);
    let qf = c.configuration().q();
    let home = home_q(c.model(), [0.5, 0.3, 0.4]);
    assert!(qf.iter().zip(&home).all(|(a, b)| (a - b).abs() < 1e-4), "{qf:?}");
}

// ---------------------------------------------------------------------------
// A static wall in front of the right wrist.
// ---------------------------------------------------------------------------

/// A plane through `point` with unit `normal` (facing the robot).
struct Plane {
    point: Vec3,
    normal: Vec3,
}

impl Plane {
    /// Distance along the ray `o + t v` to the plane, `+∞` if the plane is
    /// behind, parallel or beyond `range`.
    fn ray(&self, o: Vec3, v: Vec3, range: f64) -> f64 {
        let den = v.dot(self.normal);
        if den > -1e-12 {
            return f64::INFINITY;
        }
        let t = (self.point - o).dot(self.normal) / den;
        if t < 0.0 || t >= range { f64::INFINITY } else { t }
    }

    /// Signed distance of a point (positive on the robot's side).
    fn height(&self, p: Vec3) -> f64 {
        (p - self.point).dot(self.normal)
    }
}

#[test]
fn closed_loop_wall_holds_the_right_wrist_off() {
    let mut c = controller();
    let mut q = home_q(c.model(), [0.0; 3]);
    let soft = soft_limits(c.model());
    let h = c.handles();
    let frames = *c.frames();
    let suite = c.sensors().clone();
    // The right arm's beams (f1_r … f8_r).
    let beams: Vec<usize> = (1..=8)
        .map(|k| {
            suite.sensors[suite.sensor(&format!("f{k}_r")).unwrap()]
                .beams
                .start
        })
        .collect();
    let config = c.configure(&q).unwrap().clone();
    // A wall across +x of {w}, 0.2 m ahead of the forward-looking wrist sensor f5_r.
    let f5 = &suite.beams[beams[4]];
    let f5_origin = config.world_from(f5.frame).unwrap().transform_point(f5.origin);
    let wall = Plane {
        point: Vec3::new(f5_origin.x + 0.2, 0.0, 0.0),
        normal: Vec3::new(-1.0, 0.0, 0.0),
    };
    // The right tool's global target 0.3 m beyond the wall.
    let here = config.world_from(frames.tcp_r).unwrap();
    let target = Pose::new(
        here.rotation,
        Vec3::new(wall.point.x + 0.3, here.translation.y, here.translation.z),
    );
    c.stack_mut().get_mut(h.global_r).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.global_r, true);

    let gripper_radius = yumi_ridgeback::GRIPPER_CAPSULE.2;
    let (settle, end) = (2.0, 3.0);
    let mut min_margin = vec![f64::INFINITY; beams.len()]; // reading − d_s, whole run
    let mut settled_margin = f64::INFINITY;
    let (mut min_tool_gap, mut min_gripper_gap, mut max_rows) = (f64::INFINITY, f64::INFINITY, 0);
    let mut last_error = 0.0;
    let steps = (end / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let config = c.configure(&q).unwrap().clone();
        let mut readings = Readings::empty(suite.beam_count());
        for &b in &beams {
            let beam = &suite.beams[b];
            let pose = config.world_from(beam.frame).unwrap();
            let (o, v) = (
                pose.transform_point(beam.origin),
                pose.transform_vector(beam.direction),
            );
            readings.distances[b] = wall.ray(o, v, beam.range);
        }
        for (m, &b) in min_margin.iter_mut().zip(&beams) {
            let margin = readings.distances[b] - suite.beams[b].safety_distance;
            *m = m.min(margin);
            if t >= settle {
                settled_margin = settled_margin.min(margin);
            }
        }
        // The tool point and the gripper capsule against the wall (ground truth).
        let tool = config.world_from(frames.tcp_r).unwrap().translation;
        min_tool_gap = min_tool_gap.min(wall.height(tool));
        let link7 = config.world_from(frames.links_r[6]).unwrap();
        let (p0, p1, _) = yumi_ridgeback::GRIPPER_CAPSULE;
        let axis = [p0, p1].map(|p| wall.height(link7.transform_point(Vec3::from_array(p))));
        min_gripper_gap = min_gripper_gap.min(axis[0].min(axis[1]) - gripper_radius);

        let report = c.step(&q, &readings).unwrap();
        assert!(
            report.solution.complete,
            "t = {t:.3} s: {:?}",
            report.solution.levels
        );
        assert_eq!(report.proximity.invalid, 0);
        max_rows = max_rows.max(report.proximity.rows);
        last_error = norm(&c.stack().get(h.global_r).error(c.configuration()).unwrap()[..3]);
        integrate(&mut q, &report.solution.qdot);
        assert_inside(&q, &soft, "wall", t + DT);
    }
    let names: Vec<String> = beams
        .iter()
        .zip(&min_margin)
        .filter(|(_, m)| m.is_finite())
        .map(|(b, m)| format!("{} {:+.4}", suite.beams[*b].name, m))
        .collect();
    println!(
        "wall: min (reading − d_s) over the run [{}] m; after {settle} s {settled_margin:+.4} m; tool point {min_tool_gap:.4} m and gripper capsule {min_gripper_gap:.4} m short of the wall at the closest; final position error {last_error:.4} m; up to {max_rows} proximity rows",
        names.join(", ")
    );
    assert!(max_rows >= 1, "no beam ever saw the wall");
    assert!(
        settled_margin >= -1e-3,
        "a reading came {settled_margin} m inside its safety distance"
    );
    assert!(
        min_tool_gap > 0.0 && min_gripper_gap > 0.0,
        "{min_tool_gap} {min_gripper_gap}"
    );
    // The tool stops short of the wall: the target stays out of reach.
    assert!(last_error > 0.3, "{last_error}");
}

// ---------------------------------------------------------------------------
// The grippers driven into each other.
// ---------------------------------------------------------------------------

#[test]
fn closed_loop_crossing_grippers_stay_apart() {
    let mut c = controller();
    let mut q = home_q(c.model(), [0.0; 3]);
    let soft = soft_limits(c.model());
    let h = c.handles();
    let frames = *c.frames();
    let bodies = *c.bodies();
    let config = c.configure(&q).unwrap().clone();
    // Head-on and crossing: each tool point's target 0.1 m past the midpoint
    // of the two, on the other's side (each keeps its orientation). (Swapping
    // the tool points outright, the pair swings around each other with the
    // base instead, the grippers never nearer than 0.22 m.)
    let (left, right) = (
        config.world_from(frames.tcp_l).unwrap(),
        config.world_from(frames.tcp_r).unwrap(),
    );
    let mid = (left.translation + right.translation) * 0.5;
    let across = (right.translation - left.translation).try_normalize().unwrap();
    c.stack_mut()
        .get_mut(h.global_l)
        .set_target(Pose::new(left.rotation, mid + across * 0.1))
        .unwrap();
    c.stack_mut()
        .get_mut(h.global_r)
        .set_target(Pose::new(right.rotation, mid - across * 0.1))
        .unwrap();
    c.stack_mut().set_enabled(h.global_l, true);
    c.stack_mut().set_enabled(h.global_r, true);
    let pair = c
        .stack()
        .get(h.self_collision)
        .pairs()
        .iter()
        .position(|&(a, b)| {
            (a, b) == (bodies.gripper_l, bodies.gripper_r) || (b, a) == (bodies.gripper_l, bodies.gripper_r)
        })
        .expect("the grippers are a kept pair");
    let readings = Readings::empty(c.sensors().beam_count());
    let (mut min_gripper, mut min_any, mut t_min) = (f64::INFINITY, f64::INFINITY, 0.0);
    let mut closest_any = String::new();
    // The approach is slow: the shoulders (link 1 left, link 2 right) and
    // the right arm against the torso are near their own dampers (ε_c = 0.5,
    // a 2 s time constant) and the pair has to pass one above the other.
    let steps = (10.0 / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let report = c.step(&q, &readings).unwrap();
        assert!(
            report.solution.complete,
            "t = {t:.3} s: {:?}",
            report.solution.levels
        );
        let sc = c.stack().get(h.self_collision);
        let d = sc.distances()[pair];
        if d < min_gripper {
            (min_gripper, t_min) = (d, t);
        }
        if let Some(((a, b), d)) = sc.closest()
            && d < min_any
        {
            min_any = d;
            closest_any = format!("{} – {}", sc.shapes().body(a).name, sc.shapes().body(b).name);
        }
        integrate(&mut q, &report.solution.qdot);
        assert_inside(&q, &soft, "crossing grippers", t + DT);
    }
    let final_gap = c.stack().get(h.self_collision).distances()[pair];
    println!(
        "crossing grippers: closest {min_gripper:.4} m at t = {t_min:.3} s (final {final_gap:.4} m); closest pair overall {closest_any} at {min_any:.4} m"
    );
    assert!(min_gripper >= 0.03 - 1e-3, "grippers {min_gripper} m apart");
    assert!(min_any >= 0.03 - 1e-3, "{closest_any} {min_any} m apart");
    // The dampers were engaged: the wrists came close to d_s (the gripper
    // pair itself, or a neighbouring wrist pair that binds first).
    assert!(
        min_any < 0.04,
        "the wrists never came near each other ({closest_any} at {min_any} m)"
    );
}

// ---------------------------------------------------------------------------
// Priorities: a relative task against a conflicting global one.
// ---------------------------------------------------------------------------

/// Targets for the conflict: hold the pair's relative pose, hold the right
/// tool in {w}, move the left tool 0.1 m in {w}. Relative and global can't
/// both hold.
fn conflict(config: &Configuration, frames: &Frames) -> (Pose, Pose, Pose) {
    let right = config.world_from(frames.tcp_r).unwrap();
    let left = config.world_from(frames.tcp_l).unwrap();
    let relative = right.inverse() * left;
    let left_target = Pose::new(left.rotation, left.translation + Vec3::new(0.0, 0.0, 0.1));
    (relative, left_target, right)
}

/// The relative level's rows hold exactly in velocity (slack at rounding
/// and δ level); what is left of the relative pose error comes from the
/// explicit Euler step, `O(dt)` (see `priority_order_decides_which_task_gives_way`).
const RELATIVE_SLACK: f64 = 1e-6;
/// Bounds on the relative pose error at dt = 8 ms `[m]`, `[rad]`: the pair
/// moves at up to 0.5 m/s at first, and the step's second-order motion
/// is corrected at K·dt = 8 % per cycle.
const RELATIVE_DRIFT: (f64, f64) = (5e-4, 1e-3);

#[test]
fn priority_relative_above_global_in_the_controller() {
    let mut c = controller();
    let mut q = home_q(c.model(), [0.0; 3]);
    let soft = soft_limits(c.model());
    let h = c.handles();
    let frames = *c.frames();
    let config = c.configure(&q).unwrap().clone();
    let (relative, left, right) = conflict(&config, &frames);
    let s = c.stack_mut();
    s.get_mut(h.relative).set_target(relative).unwrap();
    s.get_mut(h.global_l).set_target(left).unwrap();
    s.get_mut(h.global_r).set_target(right).unwrap();
    s.set_enabled(h.relative, true);
    s.set_enabled(h.global_l, true);
    s.set_enabled(h.global_r, true);
    let readings = Readings::empty(c.sensors().beam_count());
    let (mut rel_pos, mut rel_rot, mut slack) = (0.0f64, 0.0f64, 0.0f64);
    let (mut left_err, mut right_err, mut min_left) = (0.0, 0.0, f64::INFINITY);
    let steps = (2.5 / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let report = c.step(&q, &readings).unwrap();
        assert!(
            report.solution.complete,
            "t = {t:.3} s: {:?}",
            report.solution.levels
        );
        slack = slack.max(report.solution.level("relative").unwrap().slack_norm);
        let e = c.stack().get(h.relative).error(c.configuration()).unwrap();
        rel_pos = rel_pos.max(norm(&e[..3]));
        rel_rot = rel_rot.max(norm(&e[3..]));
        left_err = norm(&c.stack().get(h.global_l).error(c.configuration()).unwrap()[..3]);
        right_err = norm(&c.stack().get(h.global_r).error(c.configuration()).unwrap()[..3]);
        min_left = min_left.min(left_err);
        integrate(&mut q, &report.solution.qdot);
        assert_inside(&q, &soft, "relative above global", t + DT);
    }
    println!(
        "controller, relative ≻ global: relative level slack ≤ {slack:.1e}; max relative error {rel_pos:.2e} m, {rel_rot:.2e} rad; global errors (0.1 m, 0 at start) end at left {left_err:.4} m, right {right_err:.4} m"
    );
    assert!(slack <= RELATIVE_SLACK, "{slack}");
    assert!(
        rel_pos < RELATIVE_DRIFT.0 && rel_rot < RELATIVE_DRIFT.1,
        "{rel_pos} m, {rel_rot} rad"
    );
    // The global level gives way: its two tasks share the 0.1 m they cannot
    // both have, neither reaching its target.
    assert!(min_left > 0.03 && right_err > 0.03, "{min_left} {right_err}");
    assert!(
        (left_err + right_err - 0.1).abs() < 0.01,
        "{left_err} + {right_err}"
    );
}

/// joint limits ≻ (relative ≻ global, or global ≻ relative), built by hand.
struct Custom {
    stack: Stack<Configuration>,
    relative: Handle<RelativePoseTask>,
    left: Handle<PoseTask>,
    right: Handle<PoseTask>,
}

fn custom_stack(model: &Model, frames: &Frames, relative_first: bool, targets: (Pose, Pose, Pose)) -> Custom {
    let (relative, left, right) = targets;
    let mut stack = Stack::new(17).unwrap();
    let limits = JointLimits::new(soft_limits(model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap();
    let l1 = stack.add_level("joint limits");
    stack.add_constraint(l1, "joint limits", limits).unwrap();
    let (rel_level, global_level) = if relative_first {
        let a = stack.add_level("relative");
        (a, stack.add_level("global"))
    } else {
        let a = stack.add_level("global");
        (stack.add_level("relative"), a)
    };
    let relative = stack
        .add_task(
            rel_level,
            "relative",
            RelativePoseTask::new(frames.tcp_l, frames.tcp_r, relative),
            10.0,
        )
        .unwrap();
    let left = stack
        .add_task(
            global_level,
            "global left",
            PoseTask::global(frames.tcp_l, left),
            10.0,
        )
        .unwrap();
    let right = stack
        .add_task(
            global_level,
            "global right",
            PoseTask::global(frames.tcp_r, right),
            10.0,
        )
        .unwrap();
    Custom {
        stack,
        relative,
        left,
        right,
    }
}

/// One cycle's figures of a custom-stack run.
#[derive(Clone, Copy, Debug)]
struct Errors {
    /// Relative pose error `[m]`, `[rad]`.
    rel_pos: f64,
    rel_rot: f64,
    /// Full 6-vector error norms of the global tasks.
    left: f64,
    right: f64,
    /// Slack of the relative level.
    rel_slack: f64,
}

/// Runs a custom stack for `seconds` at step `dt`, logging every cycle.
fn run_custom(
    model: &Model,
    custom: &mut Custom,
    mut q: Vec<f64>,
    seconds: f64,
    dt: f64,
    what: &str,
) -> Vec<Errors> {
    let soft = soft_limits(model);
    let mut config = model.configure(&q).unwrap();
    let mut log = Vec::new();
    let steps = (seconds / dt).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * dt;
        config.update(model, &q).unwrap();
        let solution = custom.stack.solve(&config, &SolveOptions::default()).unwrap();
        assert!(solution.complete, "{what}, t = {t:.3} s: {:?}", solution.levels);
        let e = custom.stack.get(custom.relative).error(&config).unwrap();
        log.push(Errors {
            rel_pos: norm(&e[..3]),
            rel_rot: norm(&e[3..]),
            left: norm(&custom.stack.get(custom.left).error(&config).unwrap()),
            right: norm(&custom.stack.get(custom.right).error(&config).unwrap()),
            rel_slack: solution.level("relative").unwrap().slack_norm,
        });
        integrate_dt(&mut q, &solution.qdot, dt);
        assert_inside(&q, &soft, what, t + dt);
    }
    log
}

fn max_of(log: &[Errors], f: impl Fn(&Errors) -> f64) -> f64 {
    log.iter().map(f).fold(0.0, f64::max)
}

#[test]
fn priority_order_decides_which_task_gives_way() {
    let model = yumi_ridgeback::model().unwrap();
    let frames = Frames::resolve(&model).unwrap();
    let q = home_q(&model, [0.0; 3]);
    let config = model.configure(&q).unwrap();
    let targets = conflict(&config, &frames);

    // relative ≻ global: the pair moves as one; the global level compromises.
    let mut custom = custom_stack(&model, &frames, true, targets);
    let log = run_custom(&model, &mut custom, q.clone(), 2.0, DT, "relative ≻ global");
    let (rel_pos, rel_rot) = (max_of(&log, |e| e.rel_pos), max_of(&log, |e| e.rel_rot));
    let slack = max_of(&log, |e| e.rel_slack);
    let last = *log.last().unwrap();
    let min_left = log.iter().map(|e| e.left).fold(f64::INFINITY, f64::min);
    println!(
        "custom, relative ≻ global (dt 8 ms): relative slack ≤ {slack:.1e}, max relative error {rel_pos:.2e} m, {rel_rot:.2e} rad; global errors end at left {:.4}, right {:.4}",
        last.left, last.right
    );
    assert!(slack <= RELATIVE_SLACK, "{slack}");
    assert!(
        rel_pos < RELATIVE_DRIFT.0 && rel_rot < RELATIVE_DRIFT.1,
        "{rel_pos} m, {rel_rot} rad"
    );
    assert!(min_left > 0.03 && last.right > 0.03, "{last:?}");
    // The relative error left is the integration's, first order in dt:
    // a quarter of the step gives a quarter of the error.
    let mut fine = custom_stack(&model, &frames, true, targets);
    let fine_log = run_custom(
        &model,
        &mut fine,
        q.clone(),
        2.0,
        DT / 4.0,
        "relative ≻ global, dt/4",
    );
    let fine_pos = max_of(&fine_log, |e| e.rel_pos);
    let ratio = rel_pos / fine_pos;
    println!("custom, relative ≻ global (dt 2 ms): max relative error {fine_pos:.2e} m (ratio {ratio:.2})");
    assert!(
        (3.0..5.0).contains(&ratio),
        "{rel_pos} vs {fine_pos}: ratio {ratio}"
    );

    // global ≻ relative: both tools reach their targets, the pair's relative
    // pose gives way by the 0.1 m the left tool moved.
    let mut custom = custom_stack(&model, &frames, false, targets);
    let log = run_custom(&model, &mut custom, q, 2.0, DT, "global ≻ relative");
    let last = *log.last().unwrap();
    let converged = log
        .iter()
        .position(|e| e.left < 1e-4 && e.right < 1e-4)
        .map(|k| k as f64 * DT);
    println!(
        "custom, global ≻ relative: global errors below 1e-4 after {converged:?} s, end at left {:.2e}, right {:.2e}; relative error 0 → {:.4} m",
        last.left, last.right, last.rel_pos
    );
    assert!(converged.is_some_and(|t| t < 1.5), "{converged:?}");
    assert!(last.left < 1e-4 && last.right < 1e-4, "{last:?}");
    assert!((last.rel_pos - 0.1).abs() < 1e-3, "{last:?}");
    // The relative error grows (never shrinks by more than rounding).
    for w in log.windows(2) {
        assert!(w[1].rel_pos >= w[0].rel_pos - 1e-9, "{:?} → {:?}", w[0], w[1]);
    }
}
