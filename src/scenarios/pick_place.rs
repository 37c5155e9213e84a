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
//! after its timeout; a failed phase ends the run.

use serde::Serialize;

use crate::constraints::KnownObject;
use crate::error::Result;
use crate::geometry::{Cuboid, Shape};
use crate::robots::yumi_ridgeback::{ControllerParams, home_q, home_tool_poses_in_body};
use crate::sensors::SensorKind;
use crate::sim::{ObjectId, Person, PersonId, SensorNoise, Walk, World};
use crate::spatial::{Mat3, Pose, Vec3};

use super::log::{Clearance, CycleRecord, RunStats, SolverSummary};
use super::replay::Replay;
use super::simulation::{Side, Simulation};

/// The pick-and-place scene's numbers `[m]`.
#[derive(Clone, Debug, PartialEq)]
pub struct PickPlaceScene {
    /// Pick table corners (min, max).
    pub table: ([f64; 3], [f64; 3]),
    /// Object size (x, y, z).
    pub object_size: [f64; 3],
    /// Object centre at the start.
    pub object_centre: [f64; 3],
    /// Container corners (min, max).
    pub container: ([f64; 3], [f64; 3]),
    /// Shelf corners (min, max).
    pub shelf: ([f64; 3], [f64; 3]),
    /// Base pose `(x, y, yaw)` for picking.
    pub pick_base: [f64; 3],
    /// Base pose `(x, y, yaw)` for placing.
    pub place_base: [f64; 3],
    /// Distance of the tools outside the object's faces before grasping
    /// and after releasing.
    pub pregrasp_offset: f64,
}

impl Default for PickPlaceScene {
    fn default() -> Self {
        PickPlaceScene {
            table: ([2.0, -0.5, 0.0], [2.6, 0.5, 0.72]),
            object_size: [0.20, 0.30, 0.20],
            object_centre: [2.10, 0.0, 0.82],
            container: ([0.8, 1.95, 0.0], [1.2, 2.35, 0.7]),
            shelf: ([0.0, 0.9, 0.0], [0.35, 1.9, 1.8]),
            pick_base: [1.25, 0.0, 0.0],
            place_base: [1.0, 1.2, std::f64::consts::FRAC_PI_2],
            pregrasp_offset: 0.08,
        }
    }
}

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

/// A person who, at `at_s`, starts walking past the robot as it stands
/// then: along a path crossing the base's heading at `heading_rad`
/// (relative to it), whose closest point to the robot's outline seen from
/// above (every body: chassis, arms, held object; had the robot stood
/// still) is `clearance_m` from it, on the side `side` (±1),
/// reached `lead_s` after the start; each leg bent by `bends_rad` away from
/// the robot. The walk goes 6 m past the closest point and stops. People
/// do not walk through furniture: a walk that would enter a static box
/// (inflated by the person's radius) starts or stops short of it; one whose
/// closest point lies in a box is mirrored to the robot's other side, and a
/// person blocked on both sides does not appear (counted in the result).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Encounter {
    /// Time the person starts walking `[s]`.
    pub at_s: f64,
    /// Walking speed `[m/s]`.
    pub speed_m_s: f64,
    /// Time from the start to the closest point `[s]`.
    pub lead_s: f64,
    /// Path heading relative to the base's heading `[rad]`.
    pub heading_rad: f64,
    /// Which side of the path the robot is on (±1).
    pub side: f64,
    /// Surface distance from the outline at the closest point `[m]`.
    pub clearance_m: f64,
    /// Bends of the legs into and out of the closest point `[rad]`.
    pub bends_rad: [f64; 2],
}

impl Encounter {
    /// The walk's waypoints with the base's yaw `yaw` and the robot's
    /// outline from above given as discs `(centre, radius)` (whose convex
    /// hull it is), or `None` if both sides are blocked by one of `boxes`
    /// (xy corners min, max).
    pub fn waypoints(
        &self,
        yaw: f64,
        outline: &[([f64; 2], f64)],
        boxes: &[([f64; 2], [f64; 2])],
    ) -> Option<Vec<[f64; 2]>> {
        let r = Person::DEFAULT_RADIUS;
        let (s, c) = (yaw + self.heading_rad).sin_cos();
        let h = [c, s];
        let inside = |p: [f64; 2]| {
            boxes
                .iter()
                .any(|(lo, hi)| p[0] > lo[0] - r && p[0] < hi[0] + r && p[1] > lo[1] - r && p[1] < hi[1] + r)
        };
        // The free part of the leg from `f` toward `to`, sampled every 5 cm:
        // the person stops short of furniture.
        let free_until = |f: [f64; 2], to: [f64; 2]| {
            let steps = ((to[0] - f[0]).hypot(to[1] - f[1]) / 0.05).ceil().max(1.0) as usize;
            let at = |k: usize| {
                let t = k as f64 / steps as f64;
                [f[0] + t * (to[0] - f[0]), f[1] + t * (to[1] - f[1])]
            };
            let last = (1..=steps).take_while(|k| !inside(at(*k))).last().unwrap_or(0);
            at(last)
        };
        for side in [self.side, -self.side] {
            // m: unit normal of the path, from the robot to the path.
            let m = [-h[1] * side, h[0] * side];
            // The outline's extreme point toward the path.
            let reach = |(p, rad): &([f64; 2], f64)| p[0] * m[0] + p[1] * m[1] + rad;
            let (centre, radius) = *outline.iter().max_by(|a, b| reach(a).total_cmp(&reach(b)))?;
            let k = radius + self.clearance_m + r;
            let f = [centre[0] + k * m[0], centre[1] + k * m[1]];
            if inside(f) {
                continue;
            }
            let leg = |bend: f64, sign: f64| {
                let (sb, cb) = bend.sin_cos();
                [cb * h[0] + sign * sb * m[0], cb * h[1] + sign * sb * m[1]]
            };
            let (d_in, d_out) = (leg(self.bends_rad[0], -1.0), leg(self.bends_rad[1], 1.0));
            let lead = self.speed_m_s * self.lead_s;
            let start = free_until(f, [f[0] - lead * d_in[0], f[1] - lead * d_in[1]]);
            let end = free_until(f, [f[0] + 6.0 * d_out[0], f[1] + 6.0 * d_out[1]]);
            let points: Vec<[f64; 2]> = [start, f, end]
                .into_iter()
                .enumerate()
                .filter(|(i, p)| *i == 1 || (p[0] - f[0]).hypot(p[1] - f[1]) > 1e-9)
                .map(|(_, p)| p)
                .collect();
            if points.len() >= 2 {
                return Some(points);
            }
        }
        None
    }
}

/// The robot's outline seen from above, as discs whose convex hull it is:
/// each active body's capsule end discs and box corners.
fn robot_outline(d: &Simulation) -> Vec<([f64; 2], f64)> {
    let shapes = d.controller().shapes();
    let mut placed = Vec::new();
    if shapes.in_world(d.config(), &mut placed).is_err() {
        return Vec::new();
    }
    let mut discs = Vec::new();
    for (body, shape) in shapes.bodies().iter().zip(&placed) {
        if !body.active {
            continue;
        }
        match shape {
            Shape::Capsule(c) => {
                discs.push(([c.p0.x, c.p0.y], c.radius));
                discs.push(([c.p1.x, c.p1.y], c.radius));
            }
            Shape::Cuboid(b) => {
                let h = b.half_extents;
                for corner in 0..8 {
                    let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
                    let local = Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z);
                    let p = b.frame_from_box.transform_point(local);
                    discs.push(([p.x, p.y], 0.0));
                }
            }
        }
    }
    discs
}

/// One phase as it went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseResult {
    /// Its name.
    pub name: String,
    /// Start time `[s]`.
    pub start_s: f64,
    /// End time `[s]`.
    pub end_s: f64,
    /// True if its targets were reached within tolerance, or (a base
    /// phase) the base was held off short of its target (see `held_off`).
    pub reached: bool,
    /// A base phase that ended with the base held off: within
    /// [`HELD_OFF_TOL`] of its target and no nearer by 1 mm for
    /// [`HELD_OFF_TIME`] — the obstacle dampers keep it there (noisy
    /// lidars read the table nearer than it is), and the arms, whose tasks
    /// rank above the mobile one, make up the difference.
    pub held_off: bool,
}

/// How near its target a base held off by obstacles must be for its phase
/// to end `[m]` (and `[rad]` in yaw).
pub const HELD_OFF_TOL: f64 = 0.05;
/// How long a base short of its target must have made no progress for its
/// phase to end `[s]`.
pub const HELD_OFF_TIME: f64 = 1.0;

/// Largest position and orientation errors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PoseError {
    /// `[m]`
    pub position_m: f64,
    /// `[rad]`
    pub orientation_rad: f64,
}

/// The outcome of a run, as measured.
#[derive(Clone, Debug)]
pub struct PickPlaceResult {
    /// Every phase reached, the object placed within 0.01 m, no contact.
    pub success: bool,
    /// Simulated time `[s]`.
    pub sim_time_s: f64,
    /// The phases in order.
    pub phases: Vec<PhaseResult>,
    /// Horizontal distance of the released object's centre from the place
    /// target `[m]` (NaN if never released).
    pub object_place_error_m: f64,
    /// Largest relative pose error while the object was held.
    pub relative_error_while_held: PoseError,
    /// Statistics of the run.
    pub stats: RunStats,
    /// Per-cycle records, if asked for.
    pub log: Option<Vec<CycleRecord>>,
    /// The replay, if asked for ([`PickPlaceOptions::replay`]).
    pub replay: Option<crate::replay::Recorder>,
    /// Times `[s]` the disturbances started.
    pub disturbances: Vec<f64>,
    /// The robot's bodies' names, by [`BodyId`](crate::constraints::BodyId).
    pub body_names: Vec<String>,
    /// Each encounter that started, in start order: its waypoints, or
    /// `None` if furniture blocked both its paths and it was skipped.
    pub encounter_paths: Vec<Option<Vec<[f64; 2]>>>,
    /// Names of the phases, by index (as logged in [`CycleRecord::phase`]).
    pub phase_names: Vec<String>,
    /// Joint names, sensor names and level names (for the CSV header).
    pub names: (Vec<String>, Vec<String>, Vec<String>),
}

/// The summary's JSON form.
#[derive(Clone, Debug, Serialize)]
pub struct PickPlaceSummary {
    /// See [`PickPlaceResult::success`].
    pub success: bool,
    /// Simulated time `[s]`.
    pub sim_time_s: f64,
    /// The phases.
    pub phases: Vec<PhaseResult>,
    /// See [`PickPlaceResult::object_place_error_m`].
    pub object_place_error_m: f64,
    /// See [`PickPlaceResult::relative_error_while_held`].
    pub relative_pose_max_error_while_held: PoseError,
    /// Ground-truth clearance.
    pub clearance: Clearance,
    /// Cycles with some joint beyond its hard limit.
    pub joint_limit_violations: usize,
    /// Controller cycle statistics.
    pub solver: SolverSummary,
}

impl PickPlaceResult {
    /// The summary of the run.
    pub fn summary(&self) -> PickPlaceSummary {
        PickPlaceSummary {
            success: self.success,
            sim_time_s: self.sim_time_s,
            phases: self.phases.clone(),
            object_place_error_m: self.object_place_error_m,
            relative_pose_max_error_while_held: self.relative_error_while_held,
            clearance: self.stats.clearance(),
            joint_limit_violations: self.stats.joint_limit_violations,
            solver: self.stats.solver(),
        }
    }
}

/// The phases, in order.
pub const PHASES: [&str; 9] = [
    "approach_pick",
    "pregrasp",
    "grasp",
    "lift",
    "carry",
    "prerelease",
    "place",
    "open",
    "withdraw",
];

const TABLE: &str = "table";
const CONTAINER: &str = "container";
const OBJECT: &str = "object";

fn corners(c: ([f64; 3], [f64; 3])) -> Result<Cuboid> {
    Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(c.0), Vec3::from_array(c.1))
}

/// The world of the scene, with two idle people far away (the scripted
/// disturbances get their walks when triggered) or the given people.
pub fn build_world(
    scene: &PickPlaceScene,
    people: Option<Vec<Person>>,
) -> Result<(World, ObjectId, Vec<PersonId>)> {
    let mut world = World::new();
    world.add_box(TABLE, corners(scene.table)?);
    world.add_box(CONTAINER, corners(scene.container)?);
    world.add_box("shelf", corners(scene.shelf)?);
    let half = Vec3::from_array(scene.object_size) * 0.5;
    let object = world.add_object(
        OBJECT,
        Cuboid::new(
            Pose::from_translation(Vec3::from_array(scene.object_centre)),
            half,
        )?,
    );
    let people = match people {
        Some(list) => list
            .into_iter()
            .enumerate()
            .map(|(i, p)| world.add_person(format!("person_{i}"), p))
            .collect(),
        None => {
            let idle = |x: f64| -> Result<Person> { Ok(Person::new(Walk::standing([x, -20.0])?)) };
            vec![
                world.add_person("person_1", idle(-20.0)?),
                world.add_person("person_2", idle(-30.0)?),
            ]
        }
    };
    Ok((world, object, people))
}

/// Targets of the grasp: each tool's pose in `{w}` with its tool point
/// `offset` outside the object's face, tool z axes horizontal and facing
/// each other, x axes down.
fn grasp_poses(object: &Cuboid, offset: f64) -> (Pose, Pose) {
    let c = object.frame_from_box.translation;
    let r = object.frame_from_box.rotation;
    let (y, down) = (r.col(1), Vec3::new(0.0, 0.0, -1.0));
    let w = object.half_extents.y + offset;
    let (zl, zr) = (-y, y);
    let left = Pose::new(Mat3::from_cols(down, zl.cross(down), zl), c + y * w);
    let right = Pose::new(Mat3::from_cols(down, zr.cross(down), zr), c - y * w);
    (left, right)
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
        let boxes = [self.scene.table, self.scene.container, self.scene.shelf]
            .map(|(lo, hi)| ([lo[0], lo[1]], [hi[0], hi[1]]));
        let mut k = 0;
        while k < self.pending.len() {
            if self.pending[k].0.at_s > t {
                k += 1;
                continue;
            }
            let (e, id) = self.pending.remove(k);
            let path = e.waypoints(yaw, &outline, &boxes);
            if let Some(points) = &path {
                let walk = Walk::new(points.clone(), vec![e.speed_m_s; points.len() - 1])?;
                *self.d.world_mut().person_mut(id) = Person::new(walk);
                self.d.world_mut().person_mut(id).start();
                self.disturbances.push(t);
            }
            self.encounter_paths.push(path);
        }
        Ok(())
    }

    fn known(&mut self, names: &[&str], object: bool) {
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
        let mut known = Vec::new();
        for name in names {
            let c = if *name == TABLE {
                self.scene.table
            } else {
                self.scene.container
            };
            if let Ok(shape) = corners(c) {
                known.push(KnownObject {
                    shape: Shape::Cuboid(shape),
                    margin: 0.01,
                    sensors: tof.clone(),
                    // The wrists come within centimetres of the support
                    // while grasping or placing, and see its edges
                    // off-axis.
                    whole_cone: true,
                });
            }
        }
        if object {
            known.push(KnownObject {
                shape: Shape::Cuboid(*self.d.world().object(self.object)),
                margin: 0.01,
                sensors: tof,
                whole_cone: true,
            });
        }
        self.d.controller_mut().set_known_objects(known);
        self.d.set_excluded(
            names
                .iter()
                .map(|s| s.to_string())
                .chain([OBJECT.to_string()])
                .collect(),
        );
    }

    /// Runs cycles until the phase's targets are reached (errors below
    /// `tol`) or `timeout` passes; `during` is called every cycle.
    fn run_phase(
        &mut self,
        index: usize,
        tol: (f64, f64),
        timeout: f64,
        mut during: impl FnMut(&mut Simulation) -> Result<()>,
    ) -> Result<bool> {
        let start = self.d.time();
        let mut reached = false;
        let mut held_off = false;
        let base_phase = tol == BASE_TOL;
        let (mut best, mut improved_at) = (f64::INFINITY, start);
        while self.d.time() - start < timeout {
            self.start_encounters()?;
            during(&mut self.d)?;
            self.d.step(index)?;
            if let Some(target) = self.grasp_relative.filter(|_| self.d.held_pose().is_some()) {
                let rel = self.d.relative_pose();
                let e = &mut self.relative_held;
                e.position_m = e.position_m.max((rel.translation - target.translation).norm());
                e.orientation_rad = e
                    .orientation_rad
                    .max((target.quat() * rel.quat().conjugate()).angle());
            }
            // A phase that moves the base is judged on the base; one that
            // moves the arms on the arms (the base then only helps).
            let (p, a) = self.d.target_errors(base_phase);
            if p < tol.0 && a < tol.1 {
                reached = true;
                break;
            }
            if p < best - 1e-3 {
                (best, improved_at) = (p, self.d.time());
            }
            if base_phase
                && p < HELD_OFF_TOL
                && a < HELD_OFF_TOL
                && self.d.time() - improved_at > HELD_OFF_TIME
            {
                (reached, held_off) = (true, true);
                break;
            }
        }
        self.phases.push(PhaseResult {
            name: PHASES[index].into(),
            start_s: start,
            end_s: self.d.time(),
            reached,
            held_off,
        });
        Ok(reached)
    }
}

const ARM_TOL: (f64, f64) = (1e-3, 1e-2);
/// Placing stretches the arms to the edge of their reach with the base held
/// off the container by its front lidar: 5 mm is well inside the 0.01 m that
/// "placed" allows.
const PLACE_TOL: (f64, f64) = (5e-3, 2e-2);
const BASE_TOL: (f64, f64) = (1e-2, 2e-2);
/// The grasp closes to 0.1 mm: the relative pose it ends at is held, and
/// judged, until release.
const GRASP_TOL: (f64, f64) = (1e-4, 1e-3);
const TIMEOUT: f64 = 30.0;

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
    let names = (
        c.model().joint_names().to_vec(),
        c.sensors()
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::TimeOfFlight)
            .map(|s| s.name.clone())
            .collect(),
        c.stack().level_names().map(String::from).collect(),
    );
    Ok(PickPlaceResult {
        success,
        sim_time_s: run.d.time(),
        phases: run.phases,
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

    // 1. Approach: base to the table; arms held in the base frame.
    run.known(&[], false);
    run.d.local(Side::Left, home_l)?;
    run.d.local(Side::Right, home_r)?;
    run.d.base(scene.pick_base)?;
    let half = scene.pick_base[0] * 0.5;
    let mut triggered = !scripted;
    let mut starts = Vec::new();
    let ok = run.run_phase(0, BASE_TOL, TIMEOUT, |d| {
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
    run.known(&[TABLE], true);
    let object = *run.d.world().object(run.object);
    let (pre_l, pre_r) = grasp_poses(&object, scene.pregrasp_offset);
    run.d.all_off();
    run.d.base(scene.pick_base)?;
    run.d.global(Side::Left, pre_l)?;
    run.d.global(Side::Right, pre_r)?;
    if !run.run_phase(1, ARM_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }

    // 3. Grasp: the relative task closes onto the faces and is kept until
    // release; the right tool moves onto its face.
    let (grasp_l, grasp_r) = grasp_poses(&object, 0.0);
    let relative_grasp = grasp_r.inverse() * grasp_l;
    run.d.global_off(Side::Left);
    run.d.relative(relative_grasp)?;
    run.d.global(Side::Right, grasp_r)?;
    if !run.run_phase(2, GRASP_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }
    run.d.grasp(run.object);
    run.grasp_relative = Some(relative_grasp);

    // 4. Lift 0.10 m and draw 0.10 m toward the body (local task).
    let now = run.d.tool_base(Side::Right);
    let lifted = Pose::new(now.rotation, now.translation + Vec3::new(-0.10, 0.0, 0.10));
    run.d.global_off(Side::Right);
    run.d.local(Side::Right, lifted)?;
    if !run.run_phase(3, ARM_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }

    // 5. Carry to the container; disturbance 2 at half way.
    run.known(&[], false);
    run.d.base(scene.place_base)?;
    let start = run.d.base_pose();
    let total = (scene.place_base[0] - start[0]).hypot(scene.place_base[1] - start[1]);
    let mut triggered = !scripted;
    let mut starts = Vec::new();
    let forearm = run.d.controller().frames().links_r[4];
    let ok = run.run_phase(4, BASE_TOL, TIMEOUT, |d| {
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
    run.known(&[CONTAINER], false);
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
    if !run.run_phase(5, PLACE_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }
    run.d
        .global(Side::Right, object_at(top) * tcp_from_object.inverse())?;
    if !run.run_phase(6, PLACE_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }

    // 8. Open: release, tools back 0.08 m outside the faces.
    run.d.release();
    run.grasp_relative = None;
    run.known(&[CONTAINER], true);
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
    if !run.run_phase(7, ARM_TOL, TIMEOUT, |_| Ok(()))? {
        return Ok(false);
    }

    // 9. Withdraw: arms back to the home pose in the base frame.
    run.d.all_off();
    run.d.base(run.d.base_pose())?;
    run.d.local(Side::Left, home_l)?;
    run.d.local(Side::Right, home_r)?;
    run.run_phase(8, ARM_TOL, TIMEOUT, |_| Ok(()))
}
