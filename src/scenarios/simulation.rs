//! The simulation loop shared by the scenarios: the controller, the
//! simulated world and sensors, a reference generator (eq. (11)) per task,
//! and the per-cycle log and statistics.

use crate::error::{Error, Result};
use crate::geometry::{Cuboid, Shape};
use crate::kinematics::Configuration;
use crate::reference::{PlanarReferenceGenerator, ReferenceGenerator, ReferenceParams};
use crate::robots::yumi_ridgeback::{BASE, Controller, ControllerParams};
use crate::sensors::SensorKind;
use crate::sim::{Exclusions, ObjectId, SensorNoise, SensorSim, World, ground_truth};
use crate::spatial::Pose;

use super::log::{CycleRecord, RunStats, ToolPoses};
use super::replay::{Replay, Snapshot};

/// Which arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The left arm `{l}`.
    Left,
    /// The right arm `{r}`.
    Right,
}

/// One arm task's reference generator and whether the task is on.
struct ArmTask {
    on: bool,
    generator: ReferenceGenerator,
}

/// A running simulation: the controller in closed loop with a simulated
/// world and its sensors (not a hardware driver).
pub struct Simulation {
    controller: Controller,
    world: World,
    sensing: SensorSim,
    q: Vec<f64>,
    t: f64,
    dt: f64,
    global: [ArmTask; 2],
    local: [ArmTask; 2],
    relative: ArmTask,
    base: (bool, PlanarReferenceGenerator),
    held: Option<(ObjectId, Pose)>,
    /// Obstacles ground truth leaves out (the object being grasped), and
    /// those it measures against every body but the held object (its
    /// support while grasping or placing).
    excluded: Vec<String>,
    supports: Vec<String>,
    stats: RunStats,
    log: Option<Vec<CycleRecord>>,
    replay: Option<Replay>,
}

fn idx(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

impl Simulation {
    /// A loop over `world` with the robot at `q0`, control period `dt`.
    ///
    /// # Errors
    /// Bad parameters, a non-finite `q0`.
    pub fn new(
        params: ControllerParams,
        world: World,
        q0: Vec<f64>,
        noise: SensorNoise,
        log: bool,
    ) -> Result<Self> {
        let dt = params.period;
        let mut controller = Controller::new(params)?;
        let config = controller.configure(&q0)?.clone();
        let chassis = controller.bodies().chassis;
        let sensing = SensorSim::new(controller.sensors(), vec![chassis], noise)?;
        let f = *controller.frames();
        let rp = ReferenceParams::default();
        let arm = |pose: Pose| -> Result<ArmTask> {
            Ok(ArmTask {
                on: false,
                generator: ReferenceGenerator::new(pose, rp)?,
            })
        };
        let global = [
            arm(config.world_from(f.tcp_l)?)?,
            arm(config.world_from(f.tcp_r)?)?,
        ];
        let local = [arm(config.base_from(f.tcp_l)?)?, arm(config.base_from(f.tcp_r)?)?];
        let relative = arm(config.base_from(f.tcp_r)?.inverse() * config.base_from(f.tcp_l)?)?;
        let bq = &q0[BASE];
        let base = (false, PlanarReferenceGenerator::new([bq[0], bq[1], bq[2]], rp)?);
        Ok(Simulation {
            controller,
            world,
            sensing,
            q: q0,
            t: 0.0,
            dt,
            global,
            local,
            relative,
            base,
            held: None,
            excluded: Vec::new(),
            supports: Vec::new(),
            stats: RunStats::default(),
            log: log.then(Vec::new),
            replay: None,
        })
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The controller, to change its parameters or step it by hand.
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// The simulated world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The simulated world, to move or add obstacles and people.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Joint positions.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Simulated time `[s]`.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Control period `[s]`.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Statistics over the run (since the last [`Simulation::reset_stats`]).
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Starts the statistics afresh.
    pub fn reset_stats(&mut self) {
        self.stats = RunStats::default();
    }

    /// Sets the obstacles ground truth leaves out (by name: the object being
    /// grasped).
    pub fn set_excluded(&mut self, names: Vec<String>) {
        self.excluded = names;
    }

    /// Sets the obstacles ground truth measures against every robot body
    /// but the held object (by name: the support of the object while it is
    /// grasped, lifted off or set down; see
    /// [`Exclusions`](crate::sim::Exclusions)).
    pub fn set_supports(&mut self, names: Vec<String>) {
        self.supports = names;
    }

    /// Records a replay of the run from now on (`None`: stops recording).
    pub fn set_replay(&mut self, replay: Option<Replay>) {
        self.replay = replay;
    }

    /// The replay recorded so far, taken out of the simulation.
    pub fn take_replay(&mut self) -> Option<Replay> {
        self.replay.take()
    }

    /// The per-cycle records so far, if logging is on (the log is then
    /// empty).
    pub fn take_log(&mut self) -> Option<Vec<CycleRecord>> {
        self.log.take()
    }

    /// The configuration at the current `q`.
    pub fn config(&self) -> &Configuration {
        self.controller.configuration()
    }

    /// The sensor simulator (for fault injection).
    pub fn sensing_mut(&mut self) -> &mut SensorSim {
        &mut self.sensing
    }

    fn frame(&self, side: Side) -> crate::kinematics::FrameId {
        let f = self.controller.frames();
        match side {
            Side::Left => f.tcp_l,
            Side::Right => f.tcp_r,
        }
    }

    /// The tool's pose in `{w}`.
    pub fn tool_world(&self, side: Side) -> Pose {
        self.config().world_pose(self.frame(side))
    }

    /// The tool's pose in `{m}`.
    pub fn tool_base(&self, side: Side) -> Pose {
        self.config().base_pose(self.frame(side))
    }

    /// The left tool's pose in the right tool's frame.
    pub fn relative_pose(&self) -> Pose {
        self.tool_base(Side::Right).inverse() * self.tool_base(Side::Left)
    }

    /// The base's `(x, y, yaw)`.
    pub fn base_pose(&self) -> [f64; 3] {
        let b = &self.q[BASE];
        [b[0], b[1], b[2]]
    }

    /// Switches the global task of `side` on toward `target` (in `{w}`); a
    /// task that was off starts its reference at the tool's pose, at rest.
    ///
    /// # Errors
    /// A non-finite target.
    pub fn global(&mut self, side: Side, target: Pose) -> Result<()> {
        let current = self.tool_world(side);
        start(&mut self.global[idx(side)], current, target)
    }

    /// Switches the local task of `side` on toward `target` (in `{m}`).
    ///
    /// # Errors
    /// A non-finite target.
    pub fn local(&mut self, side: Side, target: Pose) -> Result<()> {
        let current = self.tool_base(side);
        start(&mut self.local[idx(side)], current, target)
    }

    /// Switches the relative task on toward `target` (`r_from_l`).
    ///
    /// # Errors
    /// A non-finite target.
    pub fn relative(&mut self, target: Pose) -> Result<()> {
        let current = self.relative_pose();
        start(&mut self.relative, current, target)
    }

    /// Switches the mobile task on toward `target` (`x, y, yaw`).
    ///
    /// # Errors
    /// A non-finite target.
    pub fn base(&mut self, target: [f64; 3]) -> Result<()> {
        if !self.base.0 {
            let now = self.base_pose();
            self.base.1.reset(now)?;
            self.base.0 = true;
        }
        self.base.1.set_target(target)
    }

    /// Where the base reference will be `seconds` from now `[m, m, rad]`
    /// (the mobile task's generator run ahead on a copy).
    ///
    /// # Errors
    /// A bad time step.
    pub fn predict_base(&self, seconds: f64) -> Result<[f64; 3]> {
        let mut g = self.base.1.clone();
        let mut t = 0.0;
        while t < seconds {
            g.step(self.dt)?;
            t += self.dt;
        }
        Ok(g.current().pose)
    }

    /// The final target of the global task of `side` in `{w}`, if it is on.
    pub fn global_target(&self, side: Side) -> Option<Pose> {
        let t = &self.global[idx(side)];
        t.on.then(|| t.generator.target())
    }

    /// The final target of the local task of `side` in the base frame, if
    /// it is on.
    pub fn local_target(&self, side: Side) -> Option<Pose> {
        let t = &self.local[idx(side)];
        t.on.then(|| t.generator.target())
    }

    /// The final target of the base task `[m, m, rad]`, if it is on.
    pub fn base_target(&self) -> Option<[f64; 3]> {
        self.base.0.then(|| self.base.1.target())
    }

    /// The sensors' current readings.
    pub fn readings(&self) -> &crate::sensors::Readings {
        self.sensing.readings()
    }

    /// Switches every task off.
    pub fn all_off(&mut self) {
        for t in self.global.iter_mut().chain(self.local.iter_mut()) {
            t.on = false;
        }
        self.relative.on = false;
        self.base.0 = false;
    }

    /// Switches the global task of `side` off.
    pub fn global_off(&mut self, side: Side) {
        self.global[idx(side)].on = false;
    }

    /// Switches the local task of `side` off.
    pub fn local_off(&mut self, side: Side) {
        self.local[idx(side)].on = false;
    }

    /// Switches the relative task off.
    pub fn relative_off(&mut self) {
        self.relative.on = false;
    }

    /// Attaches the world object `id` to the right tool, where it is now: it
    /// leaves the world and becomes the robot's held body.
    pub fn grasp(&mut self, id: ObjectId) {
        let object = *self.world.object(id);
        let tcp_from_object = self.tool_world(Side::Right).inverse() * object.frame_from_box;
        let in_tcp = Cuboid {
            frame_from_box: tcp_from_object,
            half_extents: object.half_extents,
        };
        self.controller.set_held_object(Some(Shape::Cuboid(in_tcp)));
        self.world.set_object_present(id, false);
        self.held = Some((id, tcp_from_object));
    }

    /// Releases the held object where it is.
    pub fn release(&mut self) {
        if let Some((id, tcp_from_object)) = self.held.take() {
            let pose = self.tool_world(Side::Right) * tcp_from_object;
            self.world.set_object_pose(id, pose);
            self.world.set_object_present(id, true);
            self.controller.set_held_object(None);
        }
    }

    /// The held object's pose in `{w}`, if one is held.
    pub fn held_pose(&self) -> Option<Pose> {
        self.held.map(|(_, p)| self.tool_world(Side::Right) * p)
    }

    /// The right tool's target position in `{w}`, if a global or local task
    /// holds it.
    pub fn right_target(&self) -> Option<crate::spatial::Vec3> {
        let i = idx(Side::Right);
        if self.global[i].on {
            Some(self.global[i].generator.target().translation)
        } else if self.local[i].on {
            let world_from_base = self.config().world_from_base();
            Some(world_from_base.transform_point(self.local[i].generator.target().translation))
        } else {
            None
        }
    }

    /// The remaining error of each active arm task (and, with `base`, of the
    /// base task) to its final target: the largest position `[m]` and angle
    /// `[rad]` errors.
    pub fn target_errors(&self, base: bool) -> (f64, f64) {
        let mut pos: f64 = 0.0;
        let mut ang: f64 = 0.0;
        let mut fold = |current: Pose, target: Pose| {
            pos = pos.max((target.translation - current.translation).norm());
            ang = ang.max((target.quat() * current.quat().conjugate()).angle());
        };
        for side in [Side::Left, Side::Right] {
            let i = idx(side);
            if self.global[i].on {
                fold(self.tool_world(side), self.global[i].generator.target());
            }
            if self.local[i].on {
                fold(self.tool_base(side), self.local[i].generator.target());
            }
        }
        if self.relative.on {
            fold(self.relative_pose(), self.relative.generator.target());
        }
        if base && self.base.0 {
            let b = self.base_pose();
            let t = self.base.1.target();
            pos = pos.max((t[0] - b[0]).hypot(t[1] - b[1]));
            ang = ang.max(crate::reference::wrap_angle(t[2] - b[2]).abs());
        }
        (pos, ang)
    }

    /// One control cycle: the world moves, the sensors read, the references
    /// step, the controller solves, the robot integrates q̇ (and a held
    /// object follows), ground truth is measured and logged.
    ///
    /// # Errors
    /// A controller error (bad input), or a non-finite command (never
    /// expected: the stack always returns a finite q̇).
    pub fn step(&mut self, phase: usize) -> Result<()> {
        self.t += self.dt;
        self.world.step(self.dt);
        let readings = {
            let config = self.controller.configure(&self.q)?.clone();
            self.sensing
                .sense(self.t, &config, self.controller.shapes(), &self.world)
                .clone()
        };
        self.push_references()?;
        let report = self.controller.step(&self.q, &readings)?;
        let qdot = &report.solution.qdot;
        if qdot.iter().any(|v| !v.is_finite()) {
            self.stats.nonfinite_commands += 1;
            return Err(Error::NonFinite {
                what: "commanded joint velocity".into(),
            });
        }
        for (q, v) in self.q.iter_mut().zip(qdot) {
            *q += v * self.dt;
        }
        self.controller.configure(&self.q)?;
        let truth = {
            let obstacles: Vec<&str> = self.excluded.iter().map(String::as_str).collect();
            let supports: Vec<&str> = self.supports.iter().map(String::as_str).collect();
            let exclude = Exclusions {
                obstacles: &obstacles,
                supports: &supports,
                carried: &[self.controller.bodies().held_object],
            };
            ground_truth(self.config(), self.controller.shapes(), &self.world, &exclude)
        };
        let hard = crate::robots::yumi_ridgeback::hard_limit_violations(self.controller.model(), &self.q);
        self.stats.record(
            &report,
            &readings,
            self.controller.sensors(),
            &truth,
            hard,
            self.dt,
        );
        if self.log.is_some() {
            let nearest = truth.nearest.map_or_else(Default::default, |c| {
                let body = self.controller.shapes().body(c.body).name.clone();
                (body, self.world.name(c.obstacle).to_string())
            });
            let tools = ToolPoses {
                right_tool: self.tool_world(Side::Right),
                right_target: self.right_target(),
                relative: self.relative_pose(),
            };
            let record = CycleRecord::new(
                self.t,
                phase,
                &self.q,
                &readings,
                &report,
                &truth,
                nearest,
                self.controller.sensors(),
                &tools,
            );
            if let Some(log) = self.log.as_mut() {
                log.push(record);
            }
        }
        if let Some(mut replay) = self.replay.take() {
            let snapshot = Snapshot {
                time: self.t,
                config: self.config(),
                shapes: self.controller.shapes(),
                sensors: self.controller.sensors(),
                world: &self.world,
                tools: [self.tool_world(Side::Left), self.tool_world(Side::Right)],
                right_target: self.right_target(),
                readings: &readings,
                phase,
            };
            let recorded = replay.record(&snapshot);
            self.replay = Some(replay);
            recorded?;
        }
        Ok(())
    }

    fn push_references(&mut self) -> Result<()> {
        let dt = self.dt;
        let h = self.controller.handles();
        let stack = self.controller.stack_mut();
        let handles = [h.global_l, h.global_r, h.local_l, h.local_r];
        let tasks = self.global.iter_mut().chain(self.local.iter_mut());
        for (handle, task) in handles.into_iter().zip(tasks) {
            stack.set_enabled(handle, task.on);
            if task.on {
                let r = task.generator.step(dt)?;
                stack
                    .get_mut(handle)
                    .set_reference(r.pose(), r.linear_velocity, r.angular_velocity)?;
            }
        }
        stack.set_enabled(h.relative, self.relative.on);
        if self.relative.on {
            let r = self.relative.generator.step(dt)?;
            stack
                .get_mut(h.relative)
                .set_reference(r.pose(), r.linear_velocity, r.angular_velocity)?;
        }
        stack.set_enabled(h.base, self.base.0);
        if self.base.0 {
            let r = self.base.1.step(dt)?;
            stack.get_mut(h.base).set_reference(r.pose, r.velocity)?;
        }
        Ok(())
    }

    /// The minimum over the arm sensors' current readings and the minimum
    /// lidar reading `[m]`.
    pub fn sensor_minima(&self) -> (f64, f64) {
        let suite = self.controller.sensors();
        let r = self.sensing.readings();
        let mut tof = f64::INFINITY;
        let mut lidar = f64::INFINITY;
        for s in &suite.sensors {
            let m = r.distances[s.beams.clone()]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            match s.kind {
                SensorKind::TimeOfFlight => tof = tof.min(m),
                SensorKind::Lidar => lidar = lidar.min(m),
            }
        }
        (tof, lidar)
    }
}

fn start(task: &mut ArmTask, current: Pose, target: Pose) -> Result<()> {
    if !task.on {
        task.generator.reset(current)?;
        task.on = true;
    }
    task.generator.set_target(target)
}
