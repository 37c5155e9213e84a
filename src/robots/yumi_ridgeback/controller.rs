//! The pick-and-place hierarchy of eq. (10) for the YuMi on the Ridgeback:
//!
//! ```text
//! joint limits ≻ collision (self + obstacles) ≻ relative ≻ global, local ≻ mobile
//! ```
//!
//! and below it an arm posture level, off unless switched on
//! ([`Controller::set_posture`]; the pick-and-place switches it on).
//!
//! [`Controller`] builds the model, the bodies, the sensors and the stack
//! once; the tasks of the current phase are switched on and off between
//! cycles, and [`Controller::step`] runs one control cycle: forward
//! kinematics once, every task's and constraint's rows, the solve.

use std::time::{Duration, Instant};

use crate::constraints::{
    DEFAULT_COLLISION_GAIN, DEFAULT_POSITION_GAIN, DEFAULT_PROXIMITY_GAIN, DEFAULT_SELF_SAFETY_DISTANCE,
    JointLimits, KnownObject, ProximityConstraint, ProximityStats, SelfCollision, Tracking, WorldCollision,
    classify_pairs, structural_threshold,
};
use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::kinematics::{Configuration, Model};
use crate::sensors::{Readings, SensorSuite};
use crate::spatial::Pose;
use crate::stack::{Handle, Method, Solution, SolveOptions, Stack};
use crate::tasks::{BaseTask, DEFAULT_GAIN, PoseTask, PostureTask, RelativePoseTask};

use super::shapes::{Bodies, robot_shapes};
use super::{
    BASE, BASE_VELOCITY_LIMITS, Frames, HOME_Q, LEFT_ARM, RIGHT_ARM, base_from_body, model, sensor_suite,
    soft_limits,
};

/// Gain of the arm posture level ([`Controller::set_posture`]) `[1/s]`:
/// slow beside the tasks' 10, a redundancy brought back over seconds.
pub const POSTURE_GAIN: f64 = 1.0;

/// Gains and distances of the controller; `Default` gives the paper's.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerParams {
    /// Feedback gain of every task `[1/s]`. Default [`DEFAULT_GAIN`] (10).
    pub task_gain: f64,
    /// Feedback gain of the relative task `[1/s]`, which holds the grasp.
    /// Default 20: twice the other tasks', which halves its tracking error
    /// under the 8 ms explicit integration step (still `K·dt = 0.16 ≪ 2`).
    pub relative_gain: f64,
    /// Joint position damping ε_l `[1/s]`. Default 0.5.
    pub limit_gain: f64,
    /// Self-collision damping ε_c `[1/s]`. Default 0.5.
    pub collision_gain: f64,
    /// Self-collision safety distance d_s `[m]`. Default 0.03.
    pub self_safety_distance: f64,
    /// Obstacle damping ε_r `[1/s]`. Default 2.
    pub proximity_gain: f64,
    /// Safety distance `[m]` of the dampers that keep the robot off the
    /// support surfaces set with [`Controller::set_supports`] (damping:
    /// [`ControllerParams::collision_gain`]). Default 0.02.
    pub support_safety_distance: f64,
    /// Configurations sampled to find the structural pairs. Default 600.
    pub pair_samples: usize,
    /// Control period `[s]`. Default 0.008.
    pub period: f64,
    /// A sensor whose reading is older than this many of its periods is
    /// stale. Default 3.
    pub stale_after_periods: f64,
    /// While any sensor is stale its last reading is used as current and
    /// every speed limit is scaled by this factor, in `(0, 1]` (1: no
    /// slowing). Default 0.25.
    pub stale_speed_scale: f64,
    /// Wall-clock budget of one solve `[s]`, `None` for no deadline (for
    /// reproducible runs on a loaded machine). Default `Some(0.008)`, the
    /// control period.
    pub deadline: Option<f64>,
    /// Obstacle tracking: smoothed gaps and the moving-obstacle
    /// feed-forward (`docs/DESIGN.md#tracking`, [`ProximityConstraint::set_tracking`]);
    /// `None` (default) gives the paper's plain dampers. The safety
    /// campaign runs with `Some(Tracking::default())`. In the pose
    /// maintenance scene it costs the right tool 6.7 cm and 20 mrad: the
    /// estimate lags a person's abrupt slow-down and the base retreats
    /// faster than the arms can follow.
    pub tracking: Option<Tracking>,
    /// Rows on the robot body nearest each sensed point as well as on the
    /// sensor ([`ProximityConstraint::set_nearest_body_rows`]). Default
    /// false (the paper's rows); the safety campaign turns it on.
    pub nearest_body_rows: bool,
    /// The stack's solver: [`Method::ActiveSet`] (default) or the reference
    /// cascade [`Method::Clarabel`] (for comparison; tens of milliseconds a
    /// cycle).
    pub method: Method,
    /// Start each level of the active set from the working set it ended
    /// the last cycle with ([`SolveOptions::warm_start`]). Default true.
    pub warm_start: bool,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            task_gain: DEFAULT_GAIN,
            relative_gain: 2.0 * DEFAULT_GAIN,
            limit_gain: DEFAULT_POSITION_GAIN,
            collision_gain: DEFAULT_COLLISION_GAIN,
            self_safety_distance: DEFAULT_SELF_SAFETY_DISTANCE,
            proximity_gain: DEFAULT_PROXIMITY_GAIN,
            support_safety_distance: 0.02,
            pair_samples: 600,
            period: 0.008,
            deadline: Some(0.008),
            stale_after_periods: 3.0,
            stale_speed_scale: 0.25,
            tracking: None,
            nearest_body_rows: false,
            method: Method::ActiveSet,
            warm_start: true,
        }
    }
}

/// Handles to the entries of the stack.
#[derive(Clone, Copy, Debug)]
pub struct Handles {
    /// Joint limits (level 1).
    pub limits: Handle<JointLimits>,
    /// Self-collision (level 2).
    pub self_collision: Handle<SelfCollision>,
    /// Obstacle avoidance from the distance sensors (level 2).
    pub proximity: Handle<ProximityConstraint>,
    /// The robot kept off the known support surfaces (level 2).
    pub supports: Handle<WorldCollision>,
    /// Relative pose of the left tool in the right tool's frame (level 3).
    pub relative: Handle<RelativePoseTask>,
    /// Global pose of the left tool (level 4).
    pub global_l: Handle<PoseTask>,
    /// Global pose of the right tool (level 4).
    pub global_r: Handle<PoseTask>,
    /// Local pose of the left tool (level 4).
    pub local_l: Handle<PoseTask>,
    /// Local pose of the right tool (level 4).
    pub local_r: Handle<PoseTask>,
    /// Base pose (level 5).
    pub base: Handle<BaseTask>,
    /// The arms' joints toward [`HOME_Q`] (level 6, off unless
    /// [`Controller::set_posture`] switches it on).
    pub posture: Handle<PostureTask>,
}

/// What one control cycle did.
#[derive(Clone, Debug)]
pub struct CycleReport {
    /// The stack's answer (q̇ is finite in every case).
    pub solution: Solution,
    /// What the proximity constraint did with the readings.
    pub proximity: ProximityStats,
    /// Wall time of the whole cycle: kinematics, rows, solve `[s]`.
    pub cycle_time: f64,
    /// Sensors whose readings were stale this cycle (older than
    /// [`ControllerParams::stale_after_periods`] periods); while any is, the
    /// speed limits were scaled by [`ControllerParams::stale_speed_scale`].
    pub stale_sensors: usize,
}

/// The pick-and-place controller: model, bodies, sensors and the eq. (10)
/// stack, built once.
pub struct Controller {
    model: Model,
    base_from_body: Pose,
    frames: Frames,
    bodies: Bodies,
    stack: Stack<Configuration>,
    handles: Handles,
    config: Configuration,
    params: ControllerParams,
    /// Time of the next cycle `[s]`: cycles so far × the period.
    clock: f64,
}

impl Controller {
    /// Builds the controller with every task switched off.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative gain or distance.
    pub fn new(params: ControllerParams) -> Result<Self> {
        if !(params.period.is_finite() && params.period > 0.0) {
            return Err(Error::InvalidParameter {
                name: "period".into(),
                reason: "must be positive".into(),
            });
        }
        if !(params.stale_speed_scale > 0.0 && params.stale_speed_scale <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "stale_speed_scale".into(),
                reason: format!("must be in (0, 1], got {}", params.stale_speed_scale),
            });
        }
        if !(params.stale_after_periods.is_finite() && params.stale_after_periods > 0.0) {
            return Err(Error::InvalidParameter {
                name: "stale_after_periods".into(),
                reason: format!("must be positive, got {}", params.stale_after_periods),
            });
        }
        let model = model()?;
        let base_from_body = base_from_body(&model)?;
        let frames = Frames::resolve(&model)?;
        let (shapes, bodies) = robot_shapes(&model)?;
        let suite: SensorSuite = sensor_suite(&model)?;
        let limits = JointLimits::new(soft_limits(&model), params.limit_gain)?
            .with_planar_base(BASE, BASE_VELOCITY_LIMITS)?;
        let speeds = limits.velocity_box();

        let threshold = structural_threshold(params.self_safety_distance);
        let (mut pairs, _) = classify_pairs(&model, &shapes, params.pair_samples, threshold, 0.5, 1)?;
        // The held object's pairs: everything but the wrists that hold it.
        let held = bodies.held_object;
        pairs.retain(|(a, b)| *a != held && *b != held);
        let holders = [
            bodies.links_l[5],
            bodies.links_l[6],
            bodies.links_r[5],
            bodies.links_r[6],
        ];
        for id in (0..shapes.len()).map(crate::constraints::BodyId) {
            let grippers = [bodies.gripper_l, bodies.gripper_r];
            if id != held && !holders.contains(&id) && !grippers.contains(&id) {
                pairs.push((id, held));
            }
        }
        let self_collision = SelfCollision::new(
            shapes.clone(),
            pairs,
            params.collision_gain,
            params.self_safety_distance,
        )?
        .with_screening(speeds.clone());
        let mut supports = WorldCollision::new(
            shapes.clone(),
            params.collision_gain,
            params.support_safety_distance,
            speeds.clone(),
        )?;
        supports.set_ignored(&[held])?;
        let mut proximity = ProximityConstraint::new(suite, shapes, params.proximity_gain, speeds)?;
        // The lidars look out through a slot in the chassis.
        proximity.set_transparent(crate::sensors::SensorKind::Lidar, &[bodies.chassis]);
        proximity.set_tracking(params.tracking)?;
        proximity.set_nearest_body_rows(params.nearest_body_rows);

        let n = model.dof();
        let mut stack = Stack::new(n)?;
        let l1 = stack.add_level("joint limits");
        let l2 = stack.add_level("collision");
        let l3 = stack.add_level("relative");
        let l4 = stack.add_level("end effectors");
        let l5 = stack.add_level("mobile");
        let l6 = stack.add_level("posture");
        let k = params.task_gain;
        let arm_joints = LEFT_ARM
            .chain(RIGHT_ARM)
            .map(|i| model.joint(&model.joint_names()[i]))
            .collect::<Result<Vec<_>>>()?;
        let posture = PostureTask::joints(&model, &arm_joints, HOME_Q.as_flattened())?;
        let handles = Handles {
            limits: stack.add_constraint(l1, "joint limits", limits)?,
            self_collision: stack.add_constraint(l2, "self collision", self_collision)?,
            proximity: stack.add_constraint(l2, "obstacles", proximity)?,
            supports: stack.add_constraint(l2, "supports", supports)?,
            relative: stack.add_task(
                l3,
                "relative",
                RelativePoseTask::new(frames.tcp_l, frames.tcp_r, Pose::IDENTITY),
                params.relative_gain,
            )?,
            global_l: stack.add_task(
                l4,
                "global left",
                PoseTask::global(frames.tcp_l, Pose::IDENTITY),
                k,
            )?,
            global_r: stack.add_task(
                l4,
                "global right",
                PoseTask::global(frames.tcp_r, Pose::IDENTITY),
                k,
            )?,
            local_l: stack.add_task(l4, "local left", PoseTask::local(frames.tcp_l, Pose::IDENTITY), k)?,
            local_r: stack.add_task(
                l4,
                "local right",
                PoseTask::local(frames.tcp_r, Pose::IDENTITY),
                k,
            )?,
            base: stack.add_task(l5, "mobile", BaseTask::new(BASE, [0.0; 3])?, k)?,
            posture: stack.add_task(l6, "posture", posture, POSTURE_GAIN)?,
        };
        for h in [
            handles.global_l,
            handles.global_r,
            handles.local_l,
            handles.local_r,
        ] {
            stack.set_enabled(h, false);
        }
        stack.set_enabled(handles.relative, false);
        stack.set_enabled(handles.base, false);
        stack.set_enabled(handles.posture, false);
        let config = model.configure(&vec![0.0; n])?;
        Ok(Controller {
            model,
            base_from_body,
            frames,
            bodies,
            stack,
            handles,
            config,
            params,
            clock: 0.0,
        })
    }

    /// The whole-body model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The mount pose of `yumi_body` on the base, `base_from_body`.
    pub fn base_from_body(&self) -> Pose {
        self.base_from_body
    }

    /// The frames the controller uses.
    pub fn frames(&self) -> &Frames {
        &self.frames
    }

    /// The robot's bodies.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Handles to the stack's entries.
    pub fn handles(&self) -> Handles {
        self.handles
    }

    /// The stack, to set targets and switch tasks on and off.
    pub fn stack_mut(&mut self) -> &mut Stack<Configuration> {
        &mut self.stack
    }

    /// The stack.
    pub fn stack(&self) -> &Stack<Configuration> {
        &self.stack
    }

    /// The configuration of the last cycle.
    pub fn configuration(&self) -> &Configuration {
        &self.config
    }

    /// The robot's bodies as the controller knows them (the held object
    /// active once attached).
    pub fn shapes(&self) -> &crate::constraints::RobotShapes {
        self.stack.get(self.handles.self_collision).shapes()
    }

    /// The sensor suite.
    pub fn sensors(&self) -> &SensorSuite {
        self.stack.get(self.handles.proximity).suite()
    }

    /// Computes the configuration at `q` without solving (e.g. to read
    /// poses before the first cycle).
    ///
    /// # Errors
    /// As [`Model::configure`].
    pub fn configure(&mut self, q: &[f64]) -> Result<&Configuration> {
        self.config.update(&self.model, q)?;
        Ok(&self.config)
    }

    /// Attaches a held object (a shape in the right tool frame's
    /// coordinates) to the robot, or detaches it with `None`.
    pub fn set_held_object(&mut self, shape_in_tcp_r: Option<Shape>) {
        let (id, frame) = (self.bodies.held_object, self.frames.tcp_r);
        let (sc, px) = (self.handles.self_collision, self.handles.proximity);
        apply_held(self.stack.get_mut(sc).shapes_mut(), id, frame, shape_in_tcp_r);
        apply_held(self.stack.get_mut(px).shapes_mut(), id, frame, shape_in_tcp_r);
        let h = self.handles.supports;
        apply_held(self.stack.get_mut(h).shapes_mut(), id, frame, shape_in_tcp_r);
    }

    /// Switches the arm posture level on or off: below every other task,
    /// it drives the arms' joints toward [`HOME_Q`] in what the tool, the
    /// relative and the base tasks leave free (an arm's elbow), at
    /// [`POSTURE_GAIN`]. Off by default (the paper's stack).
    pub fn set_posture(&mut self, on: bool) {
        let h = self.handles.posture;
        self.stack.set_enabled(h, on);
    }

    /// Sets the support surfaces (shapes in `{w}`) the robot is kept off by
    /// a model-based damper (the held object aside, which rests on them):
    /// the surface the hands work at while the distance sensors ignore it
    /// ([`Controller::set_known_objects`]).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a shape with a non-finite number.
    pub fn set_supports(&mut self, shapes: Vec<Shape>) -> Result<()> {
        let h = self.handles.supports;
        self.stack.get_mut(h).set_obstacles(shapes)
    }

    /// Sets the known objects whose readings add no row.
    pub fn set_known_objects(&mut self, known: Vec<KnownObject>) {
        let h = self.handles.proximity;
        self.stack.get_mut(h).set_known_objects(known);
    }

    /// One control cycle at joint positions `q` with this cycle's
    /// `readings`: kinematics, rows, solve within the control period. Each
    /// call is one [`ControllerParams::period`] after the previous one: the
    /// readings' ages count back from that clock (for tracking).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::DimensionMismatch`] for a bad `q` or
    /// readings; errors of the tasks (a non-finite target cannot get here:
    /// setters reject it).
    pub fn step(&mut self, q: &[f64], readings: &Readings) -> Result<CycleReport> {
        let t0 = Instant::now();
        let mut options = SolveOptions {
            method: self.params.method,
            warm_start: self.params.warm_start,
            ..SolveOptions::default()
        };
        if let Some(budget) = self.params.deadline {
            options = options.with_deadline(t0 + Duration::from_secs_f64(budget));
        }
        self.config.update(&self.model, q)?;
        let px = self.handles.proximity;
        self.stack.get_mut(px).set_readings(readings)?;
        self.stack.get_mut(px).set_time(self.clock)?;
        self.clock += self.params.period;
        let stale_sensors = {
            let after = self.params.stale_after_periods;
            let suite = self.stack.get(px).suite();
            suite
                .sensors
                .iter()
                .filter(|s| {
                    readings
                        .age
                        .get(s.beams.start)
                        .is_some_and(|a| *a > after * s.period)
                })
                .count()
        };
        let scale = if stale_sensors > 0 {
            self.params.stale_speed_scale
        } else {
            1.0
        };
        let limits = self.handles.limits;
        self.stack.get_mut(limits).set_speed_scale(scale)?;
        let solution = self.stack.solve(&self.config, &options)?;
        // The robot's own motion over the next cycle, for tracking.
        self.stack.get_mut(px).set_velocity(&solution.qdot)?;
        let proximity = self.stack.get(px).stats();
        Ok(CycleReport {
            solution,
            proximity,
            cycle_time: t0.elapsed().as_secs_f64(),
            stale_sensors,
        })
    }
}

fn apply_held(
    shapes: &mut crate::constraints::RobotShapes,
    id: crate::constraints::BodyId,
    frame: crate::kinematics::FrameId,
    shape: Option<Shape>,
) {
    match shape {
        Some(s) => {
            shapes.set_shape(id, frame, s);
            shapes.set_active(id, true);
        }
        None => shapes.set_active(id, false),
    }
}
