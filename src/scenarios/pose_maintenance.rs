//! Pose maintenance (the paper's section IV.C): the robot stands in the open
//! holding the object while a person walks at its base and around it; the
//! base and the arm joints give way, the tool poses should not move.
//!
//! The scene (world `{w}`, floor at z = 0, metres): no furniture; the robot
//! starts with its base at (0, 0), yaw 0, the arms at the home pose.
//!
//! 1. **Grasp** (from t = 0): the right tool's global task holds its home
//!    pose in `{w}`; the relative task closes the tools from the home pose's
//!    0.50 m to 0.30 m apart, keeping their home relative orientation (tool
//!    axes horizontal, facing each other). Once the relative pose is within
//!    0.1 mm and the right tool within 0.1 mm of their targets, the object
//!    — a 0.20 (x) × 0.30 (y) × 0.20 m box — is placed between the tool points
//!    (its ±y faces on them) and attached with [`Simulation::grasp`], as in the
//!    pick-and-place.
//! 2. **Hold**: the targets stay the initial right tool pose (global task,
//!    level 4) and the grasp's relative pose (relative task, level 3); the
//!    mobile task holds the base at (0, 0, 0) at the lowest level (5), below
//!    the lidar dampers (level 2), so the base gives way and the arms keep
//!    the tools where they were. The errors are measured against those two
//!    targets over every cycle from the grasp to the end of the run.
//!
//! The walk ([`default_walk`], one [`Walk`] with per-segment speeds and
//! pauses, started at the grasp: the hold's t = 0). The chassis outline is
//! the box 0.96 × 0.793 m centred on `base_link`; every stop puts the
//! person's surface (capsule radius 0.25 m) [`STOP_GAP`] = 0.05 m from the
//! outline *where the base stood at the start*, off the middle of the
//! robot's left side (centre at (0, 0.697)), where both lidars see the
//! person alike and push the base straight sideways. The base evades as
//! the person comes, so the measured gap to the moving outline is larger
//! (the result's `approaches`). Each stop is reached over at least its last
//! 0.5 m of path at [`SLOW_SPEED`] = 0.3 m/s.
//!
//! | t `[s]` | the person |
//! |---|---|
//! | 0 – 3.68 | waits at (1.5, 2.5), ahead on the left |
//! | 3.68 – 7 | walks to (0, 1.197) at 1.2 m/s, then in at 0.3 m/s: **stop at 7 s** |
//! | 7 – 10 | lingers 0.92 s, back out to (0, 1.197) at 1.2 m/s, in at 0.3 m/s: **stop at 10 s** |
//! | 10 – 12 | lingers 0.13 s, steps back 0.28 m and in again at 0.3 m/s: **stop at 12 s** |
//! | 12 – 20 | lingers 0.45 s, then once round the robot at 1.4 m/s — (0, 1.0), (1.0, 1.0), (1.3, 0.5), (1.3, −0.5), (1.0, −1.0), (−0.8, −1.0), (−1.05, −0.6), (−1.05, 0.6), (−0.8, 1.0): 0.4 m ahead of the held object, 0.35 m off the right side and 0.32 m behind the rear (outside the lidars' safety distances) — to (0, 1.197), in at 0.3 m/s: **stop at 20 s** |
//! | 20 – 22 | lingers 0.13 s, steps back 0.28 m and in again: **stop at 22 s** |
//! | 22 – 25 | lingers 0.92 s, back out 0.5 m at 1.2 m/s, in at 0.3 m/s: **stop at 25 s** |
//! | 25 – 28.8 | leaves at 1.2 m/s via (0, 2.197) to (−3, 2.5) |
//!
//! The hold lasts [`PoseMaintenanceOptions::duration`] = 30 s (3,750
//! cycles of 8 ms); closing onto the object comes before it.
//!
//! The same walk mirrored to the robot's right side is
//! [`side_walk`]`(Side::Right)`. The measured errors, clearances and cycle
//! times are in `docs/MEASUREMENTS.md#pose-maintenance`; the integration
//! test (`tests/pose_maintenance.rs`) asserts them from the run.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::geometry::Cuboid;
use crate::robots::yumi_ridgeback::{CHASSIS_BOX, ControllerParams, home_q};
use crate::sim::{Person, PersonId, SLOW_STRETCH, SensorNoise, Walk, World};
use crate::spatial::{Mat3, Pose, Vec3};

use super::log::{Clearance, CycleRecord, RunStats, SolverSummary};
use super::pick_place::PoseError;
use super::simulation::{Side, Simulation};

/// Times at which the person comes close to the base `[s]` (those of the
/// paper's section IV.C).
pub const APPROACH_TIMES: [f64; 6] = [7.0, 10.0, 12.0, 20.0, 22.0, 25.0];

/// Distance of the person's surface from the base's start outline at each
/// stop `[m]`.
pub const STOP_GAP: f64 = 0.05;

/// Walking speed over the last half metre before each stop `[m/s]`.
pub const SLOW_SPEED: f64 = 0.3;

/// Walking speed elsewhere `[m/s]`.
pub const WALK_SPEED: f64 = 1.2;

/// Walking speed once round the robot between 12 s and 20 s `[m/s]`.
pub const LOOP_SPEED: f64 = 1.4;

/// How far the person steps back between two stops 2 s apart `[m]`.
pub const STEP_BACK: f64 = 0.28;

/// Object size (x, y, z) `[m]`; its y extent is the grasp width.
pub const OBJECT_SIZE: [f64; 3] = [0.20, 0.30, 0.20];

/// How a pose-maintenance run is set up.
#[derive(Clone, Debug)]
pub struct PoseMaintenanceOptions {
    /// Controller gains and distances.
    pub params: ControllerParams,
    /// Sensor noise and dropouts (default none).
    pub noise: SensorNoise,
    /// Keep one [`CycleRecord`] per cycle.
    pub log: bool,
    /// Simulated time of the hold, from the grasp `[s]` (default 30): the
    /// experiment's clock, the walk's and the statistics', starts at the
    /// grasp.
    pub duration: f64,
    /// The person's walk instead of [`default_walk`] (started at the grasp).
    pub walk: Option<Walk>,
    /// Record the run's replay ([`PoseMaintenanceResult::replay`]; default
    /// off).
    pub replay: bool,
}

impl Default for PoseMaintenanceOptions {
    fn default() -> Self {
        PoseMaintenanceOptions {
            params: ControllerParams::default(),
            noise: SensorNoise::default(),
            log: false,
            duration: 30.0,
            walk: None,
            replay: false,
        }
    }
}

/// One close approach as measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Approach {
    /// When the person reaches the stop `[s]`.
    pub scheduled_s: f64,
    /// Smallest gap between the person's surface and the base's (moving)
    /// outline within ±1.5 s of it `[m]`.
    pub min_gap_m: f64,
    /// When that gap was smallest `[s]`.
    pub at_s: f64,
    /// The base's displacement from its start then `[m]`.
    pub base_displacement_m: f64,
}

/// Per-cycle time series, one entry per cycle of the hold (time from the
/// grasp).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PoseMaintenanceSeries {
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// Right tool position error to its target `[m]`.
    pub right_position_m: Vec<f64>,
    /// Right tool orientation error `[rad]`.
    pub right_orientation_rad: Vec<f64>,
    /// Relative pose position error `[m]`.
    pub relative_position_m: Vec<f64>,
    /// Relative pose orientation error `[rad]`.
    pub relative_orientation_rad: Vec<f64>,
    /// Base distance from its start (x, y) `[m]`.
    pub base_displacement_m: Vec<f64>,
    /// Base yaw `[rad]`.
    pub base_yaw_rad: Vec<f64>,
    /// Gap between the person's surface and the base outline `[m]`.
    pub person_gap_m: Vec<f64>,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct PoseMaintenanceResult {
    /// Largest relative pose error after the grasp.
    pub relative_pose_max_error: PoseError,
    /// Largest right tool pose error (in `{w}`) after the grasp.
    pub right_tool_max_error: PoseError,
    /// Largest distance of the base from its start `[m]`.
    pub base_max_displacement_m: f64,
    /// Largest |yaw| of the base `[rad]`.
    pub base_max_yaw_rad: f64,
    /// Simulated time the closing and grasp took before the hold `[s]`
    /// (not counted in the hold's clock or statistics).
    pub grasp_s: f64,
    /// Simulated time of the hold `[s]`.
    pub sim_time_s: f64,
    /// The close approaches.
    pub approaches: Vec<Approach>,
    /// Time series for the figures.
    pub series: PoseMaintenanceSeries,
    /// Statistics of the run.
    pub stats: RunStats,
    /// Per-cycle records, if asked for.
    pub log: Option<Vec<CycleRecord>>,
    /// The replay, if asked for ([`PoseMaintenanceOptions::replay`]).
    pub replay: Option<crate::replay::Recorder>,
}

/// The summary's JSON form.
#[derive(Clone, Debug, Serialize)]
pub struct PoseMaintenanceSummary {
    /// See [`PoseMaintenanceResult::relative_pose_max_error`].
    pub relative_pose_max_error: PoseError,
    /// See [`PoseMaintenanceResult::right_tool_max_error`].
    pub right_tool_max_error: PoseError,
    /// See [`PoseMaintenanceResult::base_max_displacement_m`].
    pub base_max_displacement_m: f64,
    /// Ground-truth clearance.
    pub clearance: Clearance,
    /// Controller cycle statistics.
    pub solver: SolverSummary,
}

impl PoseMaintenanceResult {
    /// The summary of the run.
    pub fn summary(&self) -> PoseMaintenanceSummary {
        PoseMaintenanceSummary {
            relative_pose_max_error: self.relative_pose_max_error,
            right_tool_max_error: self.right_tool_max_error,
            base_max_displacement_m: self.base_max_displacement_m,
            clearance: self.stats.clearance(),
            solver: self.stats.solver(),
        }
    }
}

/// Builds a walk segment by segment, timing the arrivals.
struct WalkBuilder {
    points: Vec<[f64; 2]>,
    speeds: Vec<f64>,
    pauses: Vec<f64>,
    clock: f64,
    /// Where the slack before the next arrival is spent (the last stop).
    linger_at: usize,
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

impl WalkBuilder {
    fn new(start: [f64; 2]) -> Self {
        WalkBuilder {
            points: vec![start],
            speeds: Vec::new(),
            pauses: vec![0.0],
            clock: 0.0,
            linger_at: 0,
        }
    }

    fn last(&self) -> [f64; 2] {
        self.points[self.points.len() - 1]
    }

    fn go(&mut self, to: [f64; 2], speed: f64) {
        self.clock += dist(self.last(), to) / speed;
        self.points.push(to);
        self.speeds.push(speed);
        self.pauses.push(0.0);
    }

    /// Walks `path` at [`SLOW_SPEED`], arriving at its last point at `t`;
    /// the slack is spent at the previous stop (or the start).
    fn arrive(&mut self, path: &[[f64; 2]], t: f64) -> Result<()> {
        let mut from = self.last();
        let mut slow = 0.0;
        for p in path {
            slow += dist(from, *p) / SLOW_SPEED;
            from = *p;
        }
        let slack = t - self.clock - slow;
        if slack < 0.0 {
            return Err(Error::InvalidParameter {
                name: "walk".into(),
                reason: format!("cannot arrive at {t} s: {:.2} s late", -slack),
            });
        }
        self.pauses[self.linger_at] += slack;
        self.clock += slack;
        for p in path {
            self.go(*p, SLOW_SPEED);
        }
        self.linger_at = self.points.len() - 1;
        Ok(())
    }

    fn build(self) -> Result<Walk> {
        Walk::new(self.points, self.speeds)?.with_pauses(self.pauses)
    }
}

/// The person's walk (see the module docs): [`side_walk`] on the robot's
/// left.
///
/// # Errors
/// None expected (the timings are checked when built).
pub fn default_walk() -> Result<Walk> {
    side_walk(Side::Left)
}

/// The walk of the module docs with its stops off the middle of the
/// robot's `side` face (the right-hand walk is the left-hand one mirrored
/// in the x axis, going round the robot the other way): stops
/// `STOP_GAP` off the start outline at [`APPROACH_TIMES`], each reached
/// over at least its last 0.5 m at `SLOW_SPEED`.
///
/// # Errors
/// None expected (the timings are checked when built).
pub fn side_walk(side: Side) -> Result<Walk> {
    let s = match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    };
    let m = |p: [f64; 2]| [p[0], s * p[1]];
    let hy = CHASSIS_BOX.1[1];
    // The stop: the person's centre off the middle of the side face (both
    // lidars then see the person alike and push the base sideways).
    let stop = m([0.0, hy + Person::DEFAULT_RADIUS + STOP_GAP]);
    let out = |r: f64| [stop[0], stop[1] + s * r];
    let t = APPROACH_TIMES;

    let mut w = WalkBuilder::new(m([1.5, 2.5]));
    // 7 s: straight in.
    w.go(out(SLOW_STRETCH), WALK_SPEED);
    w.arrive(&[stop], t[0])?;
    // 10 s: back out and in again.
    w.go(out(SLOW_STRETCH), WALK_SPEED);
    w.arrive(&[stop], t[1])?;
    // 12 s: a step back and in again.
    w.arrive(&[out(STEP_BACK), stop], t[2])?;
    // Once round the robot: its front (0.4 m ahead of the held object), its
    // other side, its rear.
    for p in LOOP {
        w.go(m(p), LOOP_SPEED);
    }
    // 20 s: in again.
    w.go(out(SLOW_STRETCH), LOOP_SPEED);
    w.arrive(&[stop], t[3])?;
    // 22 s: a step back and in again.
    w.arrive(&[out(STEP_BACK), stop], t[4])?;
    // 25 s: back out and in again.
    w.go(out(SLOW_STRETCH), WALK_SPEED);
    w.arrive(&[stop], t[5])?;
    // Away.
    w.go(out(1.5), WALK_SPEED);
    w.go(m([-3.0, 2.5]), WALK_SPEED);
    w.build()
}

/// The loop round the robot between 12 s and 20 s (left-hand walk).
const LOOP: [[f64; 2]; 9] = [
    [0.0, 1.0],
    [1.0, 1.0],
    [1.3, 0.5],
    [1.3, -0.5],
    [1.0, -1.0],
    [-0.8, -1.0],
    [-1.05, -0.6],
    [-1.05, 0.6],
    [-0.8, 1.0],
];

/// Gap between a person's surface and the chassis outline of the base at
/// `(x, y, yaw)` `[m]` (negative: overlapping).
pub fn outline_gap(base: [f64; 3], person: &Person) -> f64 {
    let p = person.position();
    let (dx, dy) = (p.x - base[0], p.y - base[1]);
    let (c, s) = (base[2].cos(), base[2].sin());
    let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
    let (hx, hy) = (CHASSIS_BOX.1[0], CHASSIS_BOX.1[1]);
    let (ex, ey) = (lx.abs() - hx, ly.abs() - hy);
    let outside = ex.max(0.0).hypot(ey.max(0.0));
    let inside = ex.max(ey).min(0.0);
    outside + inside - person.radius()
}

fn pose_error(current: Pose, target: Pose) -> (f64, f64) {
    (
        (target.translation - current.translation).norm(),
        (target.quat() * current.quat().conjugate()).angle(),
    )
}

const GRASP_TOL: f64 = 1e-4;
const GRASP_TIMEOUT: f64 = 15.0;

/// Runs the pose-maintenance scene (see the module docs for the walk).
///
/// # Errors
/// Bad options, an internal failure of the loop, or a grasp that does not
/// settle within 15 s of simulated time.
pub fn run_pose_maintenance(options: &PoseMaintenanceOptions) -> Result<PoseMaintenanceResult> {
    if !(options.duration.is_finite() && options.duration > 0.0) {
        return Err(Error::InvalidParameter {
            name: "duration".into(),
            reason: format!("must be finite and positive, got {}", options.duration),
        });
    }
    let walk = match &options.walk {
        Some(w) => w.clone(),
        None => default_walk()?,
    };
    let mut world = World::new();
    let person: PersonId = world.add_person("person", Person::new(walk));
    let model = crate::robots::yumi_ridgeback::model()?;
    let start = [0.0; 3];
    let q0 = home_q(&model, start);
    let mut d = Simulation::new(options.params.clone(), world, q0, options.noise, options.log)?;
    d.set_replay(
        options
            .replay
            .then(|| super::Replay::new("pose maintenance", &["grasp", "hold"])),
    );

    // Targets: the initial right tool pose and the home relative
    // orientation at the object's width.
    let right_target = d.tool_world(Side::Right);
    let home_relative = d.relative_pose();
    let relative_target = Pose::new(home_relative.rotation, Vec3::new(0.0, 0.0, OBJECT_SIZE[1]));
    d.global(Side::Right, right_target)?;
    d.relative(relative_target)?;
    d.base(start)?;

    // 1. Close onto the object's width.
    loop {
        d.step(0)?;
        let (rp, ra) = pose_error(d.relative_pose(), relative_target);
        let (tp, ta) = pose_error(d.tool_world(Side::Right), right_target);
        if rp.max(tp) < GRASP_TOL && ra.max(ta) < 10.0 * GRASP_TOL {
            break;
        }
        if d.time() > GRASP_TIMEOUT {
            return Err(Error::InvalidParameter {
                name: "grasp".into(),
                reason: format!(
                    "the tools did not settle within {GRASP_TIMEOUT} s (relative {rp:.2e} m, right {tp:.2e} m)"
                ),
            });
        }
    }
    // The object between the tool points: y along the right tool's z axis
    // (toward the left tool), z up (the tool's x axes point down).
    let tool = d.tool_world(Side::Right);
    let y = tool.rotation.col(2);
    let z = -tool.rotation.col(0);
    let frame = Pose::new(
        Mat3::from_cols(y.cross(z), y, z),
        tool.translation + y * (0.5 * OBJECT_SIZE[1]),
    );
    let object = d
        .world_mut()
        .add_object("object", Cuboid::new(frame, Vec3::from_array(OBJECT_SIZE) * 0.5)?);
    d.grasp(object);
    d.set_excluded(vec!["object".into()]);
    let grasp_s = d.time();
    // The experiment's clock starts here: the person sets off, and the
    // statistics cover the hold alone.
    d.world_mut().person_mut(person).start();
    d.reset_stats();
    let end = grasp_s + options.duration;

    // 2. Hold while the person walks.
    let mut series = PoseMaintenanceSeries::default();
    let mut rel_max = PoseError::default();
    let mut tool_max = PoseError::default();
    let mut base_max: f64 = 0.0;
    let mut yaw_max: f64 = 0.0;
    while d.time() < end - 0.5 * d.dt() {
        d.step(1)?;
        let (rp, ra) = pose_error(d.relative_pose(), relative_target);
        let (tp, ta) = pose_error(d.tool_world(Side::Right), right_target);
        let b = d.base_pose();
        let disp = (b[0] - start[0]).hypot(b[1] - start[1]);
        let gap = outline_gap(b, d.world().person(person));
        rel_max.position_m = rel_max.position_m.max(rp);
        rel_max.orientation_rad = rel_max.orientation_rad.max(ra);
        tool_max.position_m = tool_max.position_m.max(tp);
        tool_max.orientation_rad = tool_max.orientation_rad.max(ta);
        base_max = base_max.max(disp);
        yaw_max = yaw_max.max(crate::reference::wrap_angle(b[2] - start[2]).abs());
        series.t.push(d.time() - grasp_s);
        series.right_position_m.push(tp);
        series.right_orientation_rad.push(ta);
        series.relative_position_m.push(rp);
        series.relative_orientation_rad.push(ra);
        series.base_displacement_m.push(disp);
        series.base_yaw_rad.push(b[2]);
        series.person_gap_m.push(gap);
    }
    let approaches = if options.walk.is_some() {
        Vec::new()
    } else {
        APPROACH_TIMES
            .iter()
            .filter_map(|&at| {
                let (i, gap) = series
                    .t
                    .iter()
                    .zip(&series.person_gap_m)
                    .enumerate()
                    .filter(|(_, (t, _))| (**t - at).abs() <= 1.5)
                    .map(|(i, (_, g))| (i, *g))
                    .min_by(|a, b| a.1.total_cmp(&b.1))?;
                Some(Approach {
                    scheduled_s: at,
                    min_gap_m: gap,
                    at_s: series.t[i],
                    base_displacement_m: series.base_displacement_m[i],
                })
            })
            .collect()
    };
    Ok(PoseMaintenanceResult {
        relative_pose_max_error: rel_max,
        right_tool_max_error: tool_max,
        base_max_displacement_m: base_max,
        base_max_yaw_rad: yaw_max,
        grasp_s,
        sim_time_s: d.time() - grasp_s,
        approaches,
        series,
        stats: d.stats().clone(),
        log: d.take_log(),
        replay: d.take_replay().map(super::Replay::into_recorder),
    })
}
