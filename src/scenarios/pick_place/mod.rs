//! The bimanual pick-and-place of the paper's section IV.B, with two people
//! walking by (why the scene is as it is: `docs/README.md#scene`).
//!
//! The scene (world `{w}`, floor at z = 0, metres):
//! - robot start: base at (0, 0), yaw 0, arms at the home pose;
//! - pick table: x 2.0–2.6, y −0.5–0.5, 0.72 m high;
//! - object: 0.20 (x) × 0.30 (y) × 0.20 m box standing on the table, its
//!   centre 0.10 m beyond the near edge, held from its ±y faces;
//! - container: 0.4 × 0.4 × 0.7 m centred at (1.0, 2.15), its near face at
//!   y = 1.95; the object is placed on its top, centred. (A 0.5 × 0.5 ×
//!   0.6 m box would put the place target 0.67 m ahead of `yumi_body` with
//!   the base held 0.2 m off the face by its front lidar, beyond the arms'
//!   reach with the tools horizontal; a smaller, taller container keeps the
//!   place reachable.)
//! - shelf: a box x 0.0–0.35, y 0.9–1.9, 1.8 m high, on the base's left as
//!   it arrives at the container, about 0.25 m from its outline there
//!   (0.5 m from the outline at the start).
//!
//! Phases: `approach_pick` (base to 0.75 m from the table; disturbance 1 at
//! half way: a person crosses ahead at 1 m/s, 0.15 m from the outline had the
//! robot stood still), `pregrasp` (both tools 0.08 m outside the object's
//! faces), `grasp` (relative task closes onto the faces; the object becomes
//! part of the robot), `lift` (local task: up 0.10 m, 0.10 m toward the body),
//! `carry` (base to 0.75 m from the container; disturbance 2 at half way: a
//! person walks at the right forearm, slowing to 0.3 m/s over the last half
//! metre, stops 0.10 m from it, lingers 1 s and leaves), `prerelease` (0.10 m
//! above the place pose), `place`, `open` (tools back 0.08 m outside the
//! faces; the object is released), `withdraw` (arms back to the home pose).
//! A phase ends when its targets are reached within tolerance, or fails

mod encounters;
mod phases;
mod results;
mod scene;

use crate::constraints::KnownObject;
use crate::error::Result;
use crate::geometry::Shape;
use crate::robots::yumi_ridgeback::{CHASSIS_BOX, ControllerParams, home_q, home_tool_poses_in_body};
use crate::sensors::SensorKind;
use crate::sim::{ObjectId, Person, PersonId, SensorNoise, Walk};
use crate::spatial::{Mat3, Pose, Vec3};

use super::log::PERSON_NEAR;
use super::replay::Replay;
use super::simulation::{Side, Simulation};

pub use encounters::{Encounter, RobotSide, walk_on};
pub use phases::{
    HELD_OFF_TIME, HELD_OFF_TOL, IN_THE_WAY, MAX_RETRIES, PHASE_TIMEOUT, PHASES, Phase, RUN_TIME,
};
pub use results::{ChannelNames, PhaseResult, PickPlaceResult, PickPlaceSummary, PoseError, Stop};
pub use scene::{PickPlaceScene, build_world};

use encounters::robot_outline;
use scene::{CONTAINER, OBJECT, TABLE, corners, grasp_poses};

/// How a pick-and-place run is set up.
#[derive(Clone, Debug, Default)]
pub struct PickPlaceOptions {
    /// Controller gains and distances.
    pub params: ControllerParams,
    /// Sensor noise and dropouts (default none).
    pub noise: SensorNoise,
    /// Keep one record per cycle (for `log.csv` and the figures).
    pub log: bool,
    /// Record the run's replay ([`PickPlaceResult::replay`]).
    pub replay: bool,
    /// People to add instead of the two scripted disturbances: each walks
    /// from the start (campaigns). `None` (with no `encounters`): the
    /// scripted disturbances.
    pub people: Option<Vec<Person>>,
    /// People who appear during the run and walk past the robot where it is
    /// then ([`Encounter`]); with any, the scripted disturbances are off.
    pub encounters: Vec<Encounter>,
}

struct Run<'a> {
    scene: &'a PickPlaceScene,
    d: Simulation,
    object: ObjectId,
    phases: Vec<PhaseResult>,
    disturbances: Vec<f64>,
    relative_held: PoseError,
    grasp_relative: Option<Pose>,
    /// Encounters not yet started, with the person each moves.
    pending: Vec<(Encounter, PersonId)>,
    /// Each started encounter's waypoints (`None`: blocked, skipped).
    encounter_paths: Vec<Option<Vec<[f64; 2]>>>,
    /// Why the run stopped short, once it has.
    stopped: Option<Stop>,
    /// The phase running.
    phase: Phase,
    /// The people of the encounters that started, until they stand still
    /// for good.
    walkers: Vec<Walker>,
    /// People who ended standing near the robot's remaining route.
    people_left_on_route: usize,
}

/// A started encounter's person.
struct Walker {
    id: PersonId,
    speed: f64,
    /// Index into `encounter_paths`.
    path: usize,
    /// Lingers, then walks on (once).
    walks_on: bool,
    done: bool,
}

impl Run<'_> {
    /// Starts the encounters that are due, each past the robot as it is now.
    fn start_encounters(&mut self) -> Result<()> {
        let t = self.d.time();
        if self.pending.iter().all(|(e, _)| e.at_s > t) {
            return Ok(());
        }
        let yaw = self.d.base_pose()[2];
        let outline = robot_outline(&self.d);
        let boxes = self.scene.furniture_footprints();
        let mut k = 0;
        while k < self.pending.len() {
            if self.pending[k].0.at_s > t {
                k += 1;
                continue;
            }
            let (e, id) = self.pending.remove(k);
            let walk = e.walk(yaw, &outline, &boxes)?;
            let path = walk.as_ref().map(|w| w.waypoints().to_vec());
            if let Some(walk) = walk {
                *self.d.world_mut().person_mut(id) = Person::new(walk);
                self.d.world_mut().person_mut(id).start();
                self.disturbances.push(t);
                self.walkers.push(Walker {
                    id,
                    speed: e.speed_m_s,
                    path: self.encounter_paths.len(),
                    walks_on: e.linger_s.is_some(),
                    done: false,
                });
            }
            self.encounter_paths.push(path);
        }
        Ok(())
    }

    /// People whose walk is done: one who lingers walks on, away from the
    /// robot as it is now; one who stands still for good is counted if
    /// near the robot's remaining route.
    fn walk_on(&mut self) -> Result<()> {
        for k in 0..self.walkers.len() {
            let w = &self.walkers[k];
            if w.done || !self.d.world().person(w.id).finished() {
                continue;
            }
            let (id, speed, path) = (w.id, w.speed, w.path);
            let p = self.d.world().person(id).position();
            let at = [p.x, p.y];
            if w.walks_on {
                self.walkers[k].walks_on = false;
                let outline = robot_outline(&self.d);
                if let Some(on) = encounters::walk_on(at, &outline, &self.scene.furniture_footprints()) {
                    *self.d.world_mut().person_mut(id) = Person::new(Walk::new(vec![at, on], vec![speed])?);
                    self.d.world_mut().person_mut(id).start();
                    if let Some(Some(points)) = self.encounter_paths.get_mut(path) {
                        points.push(on);
                    }
                    continue;
                }
            }
            self.walkers[k].done = true;
            if self.near_remaining_route(at) {
                self.people_left_on_route += 1;
            }
        }
        Ok(())
    }

    /// True if a person standing at `at` is within [`PERSON_NEAR`] of the
    /// base's remaining route: straight legs from where it is through the
    /// goals of the base phases not yet done, widened by the chassis's
    /// half-width.
    fn near_remaining_route(&self, at: [f64; 2]) -> bool {
        let b = self.d.base_pose();
        let mut route = vec![[b[0], b[1]]];
        if self.phase.index() <= Phase::ApproachPick.index() {
            route.push([self.scene.pick_base[0], self.scene.pick_base[1]]);
        }
        if self.phase.index() <= Phase::Carry.index() {
            route.push([self.scene.place_base[0], self.scene.place_base[1]]);
        }
        let half_width = 0.5 * (CHASSIS_BOX.1[1] - CHASSIS_BOX.0[1]);
        let distance = route
            .windows(2)
            .map(|l| segment_distance(at, l[0], l[1]))
            .fold(segment_distance(at, route[0], route[0]), f64::min);
        distance - half_width - Person::DEFAULT_RADIUS < PERSON_NEAR
    }

    /// Makes the supports `names` (the table, the container) known: the
    /// time-of-flight sensors ignore them, the controller's support
    /// dampers keep the robot off them, ground truth measures them against
    /// every body but the held object; with `object`, the object is known
    /// to the sensors too.
    fn known(&mut self, names: &[&str], object: bool) -> Result<()> {
        let tof: Vec<usize> = self
            .d
            .controller()
            .sensors()
            .sensors
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == SensorKind::TimeOfFlight)
            .map(|(i, _)| i)
            .collect();
        let supports = names
            .iter()
            .map(|name| {
                let c = if *name == TABLE {
                    self.scene.table
                } else {
                    self.scene.container
                };
                Ok(Shape::Cuboid(corners(c)?))
            })
            .collect::<Result<Vec<_>>>()?;
        let mut known: Vec<KnownObject> = supports
            .iter()
            .map(|shape| KnownObject {
                shape: *shape,
                margin: 0.01,
                sensors: tof.clone(),
                // The wrists come within centimetres of the support while
                // grasping or placing, and see its edges off-axis.
                whole_cone: true,
            })
            .collect();
        if object {
            known.push(KnownObject {
                shape: Shape::Cuboid(*self.d.world().object(self.object)),
                margin: 0.01,
                sensors: tof,
                whole_cone: true,
            });
        }
        self.d.controller_mut().set_known_objects(known);
        self.d.controller_mut().set_supports(supports)?;
        self.d.set_excluded(vec![OBJECT.to_string()]);
        self.d.set_supports(names.iter().map(|s| s.to_string()).collect());
        Ok(())
    }
}

/// Runs the pick-and-place.
///
/// # Errors
/// Only for bad options or an internal failure of the loop; a run that
/// fails to reach a phase is a result with `success == false`.
pub fn run_pick_place(scene: &PickPlaceScene, options: &PickPlaceOptions) -> Result<PickPlaceResult> {
    let scripted = options.people.is_none() && options.encounters.is_empty();
    let (mut world, object, people) = build_world(scene, options.people.clone())?;
    if options.people.is_some() {
        for &p in &people {
            world.person_mut(p).start();
        }
    }
    let mut pending = Vec::new();
    for (i, e) in options.encounters.iter().enumerate() {
        let far = Person::new(Walk::standing([-20.0 - 2.0 * i as f64, 20.0])?);
        pending.push((e.clone(), world.add_person(format!("encounter_{i}"), far)));
    }
    let model = crate::robots::yumi_ridgeback::model()?;
    let q0 = home_q(&model, [0.0; 3]);
    let mut d = Simulation::new(options.params.clone(), world, q0, options.noise, options.log)?;
    d.set_replay(options.replay.then(|| Replay::new("pick and place", &PHASES)));
    let mut run = Run {
        scene,
        d,
        object,
        phases: Vec::new(),
        disturbances: Vec::new(),
        relative_held: PoseError::default(),
        grasp_relative: None,
        pending,
        encounter_paths: Vec::new(),
        stopped: None,
        phase: Phase::ApproachPick,
        walkers: Vec::new(),
        people_left_on_route: 0,
    };
    let ok = sequence(&mut run, scripted, &people)?;
    let place_error = match run.phases.iter().any(|p| p.name == "open" && p.reached) {
        true => {
            let o = run.d.world().object(object).frame_from_box.translation;
            let c = (Vec3::from_array(scene.container.0) + Vec3::from_array(scene.container.1)) * 0.5;
            (o.x - c.x).hypot(o.y - c.y)
        }
        false => f64::NAN,
    };
    let contact = run.d.stats().collision_cycles > 0;
    let success = ok && !contact && place_error <= 0.01;
    let log = run.d.take_log();
    let replay = run.d.take_replay().map(Replay::into_recorder);
    let c = run.d.controller();
    let names = ChannelNames {
        joints: c.model().joint_names().to_vec(),
        sensors: c
            .sensors()
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::TimeOfFlight)
            .map(|s| s.name.clone())
            .collect(),
        levels: c.stack().level_names().map(String::from).collect(),
    };
    Ok(PickPlaceResult {
        success,
        sim_time_s: run.d.time(),
        phases: run.phases,
        stopped: run.stopped,
        people_left_on_route: run.people_left_on_route,
        object_place_error_m: place_error,
        relative_error_while_held: run.relative_held,
        stats: run.d.stats().clone(),
        log,
        replay,
        disturbances: run.disturbances,
        encounter_paths: run.encounter_paths,
        body_names: c.shapes().bodies().iter().map(|b| b.name.clone()).collect(),
        phase_names: PHASES.iter().map(|s| s.to_string()).collect(),
        names,
    })
}

fn sequence(run: &mut Run<'_>, scripted: bool, people: &[PersonId]) -> Result<bool> {
    let scene = run.scene.clone();
    let (body_l, body_r) = home_tool_poses_in_body();
    let base_from_body = run.d.controller().base_from_body();
    let (home_l, home_r) = (base_from_body * body_l, base_from_body * body_r);

    // The arms' redundancy is brought toward home all along: an arm the
    // base's evasion carries into another posture would otherwise stay in
    // it, and stall where its joint limits or its reach end.
    run.d.controller_mut().set_posture(true);

    // 1. Approach: base to the table; arms held in the base frame.
    run.known(&[], false)?;
    run.d.local(Side::Left, home_l)?;
    run.d.local(Side::Right, home_r)?;
    run.d.base(scene.pick_base)?;
    let half = scene.pick_base[0] * 0.5;
    let mut triggered = !scripted;
    let mut starts = Vec::new();
    let ok = run.run_phase(Phase::ApproachPick, |d| {
        if !triggered && d.base_pose()[0] >= half {
            triggered = true;
            // Crossing ahead at 1 m/s, left to right as seen from the robot,
            // its surface 0.15 m from the outline of the base where the base
            // reference will be when the person crosses (1.5 s from now).
            let lead = 1.5;
            let b = d.predict_base(lead)?;
            let front = [b[0] + 0.48 * b[2].cos(), b[1] + 0.48 * b[2].sin()];
            let walk = Walk::passing(front, [0.0, -1.0], 0.15 + Person::DEFAULT_RADIUS, 1.0, lead)?;
            *d.world_mut().person_mut(people[0]) = Person::new(walk);
            d.world_mut().person_mut(people[0]).start();
            starts.push(d.time());
        }
        Ok(())
    })?;
    run.disturbances.extend(starts);
    if !ok {
        return Ok(false);
    }

    // 2. Pre-grasp: both tools 0.08 m outside the faces (global tasks).
    run.known(&[TABLE], true)?;
    let object = *run.d.world().object(run.object);
    let (pre_l, pre_r) = grasp_poses(&object, scene.pregrasp_offset);
    run.d.all_off();
    run.d.base(scene.pick_base)?;
    run.d.global(Side::Left, pre_l)?;
    run.d.global(Side::Right, pre_r)?;
    if !run.run_phase(Phase::Pregrasp, |_| Ok(()))? {
        return Ok(false);
    }

    // 3. Grasp: the relative task closes onto the faces and is kept until
    // release; the right tool moves onto its face.
    let (grasp_l, grasp_r) = grasp_poses(&object, 0.0);
    let relative_grasp = grasp_r.inverse() * grasp_l;
    run.d.global_off(Side::Left);
    run.d.relative(relative_grasp)?;
    run.d.global(Side::Right, grasp_r)?;
    if !run.run_phase(Phase::Grasp, |_| Ok(()))? {
        return Ok(false);
    }
    run.d.grasp(run.object);
    run.grasp_relative = Some(relative_grasp);

    // 4. Lift 0.10 m and draw 0.10 m toward the body (local task).
    let now = run.d.tool_base(Side::Right);
    let lifted = Pose::new(now.rotation, now.translation + Vec3::new(-0.10, 0.0, 0.10));
    run.d.global_off(Side::Right);
    run.d.local(Side::Right, lifted)?;
    if !run.run_phase(Phase::Lift, |_| Ok(()))? {
        return Ok(false);
    }

    // 5. Carry to the container; disturbance 2 at half way.
    run.known(&[], false)?;
    run.d.base(scene.place_base)?;
    let start = run.d.base_pose();
    let total = (scene.place_base[0] - start[0]).hypot(scene.place_base[1] - start[1]);
    let mut triggered = !scripted;
    let mut starts = Vec::new();
    let forearm = run.d.controller().frames().links_r[4];
    let ok = run.run_phase(Phase::Carry, |d| {
        let b = d.base_pose();
        let covered = (b[0] - start[0]).hypot(b[1] - start[1]);
        if !triggered && covered >= 0.5 * total {
            triggered = true;
            let p = d.config().world_from(forearm)?.translation;
            // From the robot's right side (its −y axis), 2.5 m out.
            let right = [b[2].sin(), -b[2].cos()];
            let from = [p.x + 2.5 * right[0], p.y + 2.5 * right[1]];
            let stop = Person::DEFAULT_RADIUS + 0.053 + 0.10;
            let walk = Walk::approach(from, [p.x, p.y], stop, 1.0, 0.3, 1.0)?;
            *d.world_mut().person_mut(people[1]) = Person::new(walk);
            d.world_mut().person_mut(people[1]).start();
            starts.push(d.time());
        }
        Ok(())
    })?;
    run.disturbances.extend(starts);
    if !ok {
        return Ok(false);
    }

    // 6.–7. Pre-release 0.10 m above the place pose, then the place pose.
    run.known(&[CONTAINER], false)?;
    let held = run.d.held_pose().unwrap_or(Pose::IDENTITY);
    let tcp_from_object = run.d.tool_world(Side::Right).inverse() * held;
    let top = scene.container.1[2] + 0.5 * scene.object_size[2];
    let centre = |z: f64| {
        let (a, b) = (
            Vec3::from_array(scene.container.0),
            Vec3::from_array(scene.container.1),
        );
        Vec3::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), z)
    };
    // Level the object, keep its yaw.
    let yaw = held.rotation.col(0).y.atan2(held.rotation.col(0).x);
    let object_at = |z: f64| Pose::new(Mat3::rot_z(yaw), centre(z));
    run.d.local_off(Side::Right);
    run.d
        .global(Side::Right, object_at(top + 0.10) * tcp_from_object.inverse())?;
    if !run.run_phase(Phase::Prerelease, |_| Ok(()))? {
        return Ok(false);
    }
    run.d
        .global(Side::Right, object_at(top) * tcp_from_object.inverse())?;
    if !run.run_phase(Phase::Place, |_| Ok(()))? {
        return Ok(false);
    }

    // 8. Open: release, tools back 0.08 m outside the faces.
    run.d.release();
    run.grasp_relative = None;
    run.known(&[CONTAINER], true)?;
    let placed = *run.d.world().object(run.object);
    let (open_l, open_r) = grasp_poses(&placed, scene.pregrasp_offset);
    // The arms are at the edge of their reach over the container: opening
    // sideways alone runs into the wrist limits, so the tools also draw
    // 0.06 m back toward the base and rise 0.03 m as they open (the released
    // object is a known object: its readings add no rows).
    let yaw = run.d.base_pose()[2];
    let back = Vec3::new(-0.06 * yaw.cos(), -0.06 * yaw.sin(), 0.03);
    run.d.relative(open_r.inverse() * open_l)?;
    run.d
        .global(Side::Right, Pose::new(open_r.rotation, open_r.translation + back))?;
    if !run.run_phase(Phase::Open, |_| Ok(()))? {
        return Ok(false);
    }

    // 9. Withdraw: arms back to the home pose in the base frame.
    run.d.all_off();
    run.d.base(run.d.base_pose())?;
    run.d.local(Side::Left, home_l)?;
    run.d.local(Side::Right, home_r)?;
    run.run_phase(Phase::Withdraw, |_| Ok(()))
}

/// Distance from `p` to the segment `a`–`b` `[m]`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}
