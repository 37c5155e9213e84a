//! The phases of the job and how one is run: cycles until its targets are
//! reached; its timeout stopped while a person is in the way; a back-off
//! and a new try when it times out; the run's time limit over all.

use crate::error::Result;
use crate::robots::yumi_ridgeback::{LEFT_ARM, RIGHT_ARM};
use crate::sensors::SensorKind;
use crate::spatial::Pose;

use super::super::simulation::{Side, Simulation};
use super::Run;
use super::encounters::{arms_outline, outline_distance, robot_outline};
use super::results::{PhaseResult, Stop};

/// The phases of the job, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// The base drives to the pick table.
    ApproachPick,
    /// Both tools 0.08 m outside the object's faces.
    Pregrasp,
    /// The relative task closes the tools onto the faces.
    Grasp,
    /// Up 0.10 m and 0.10 m toward the body.
    Lift,
    /// The base drives to the container.
    Carry,
    /// The object 0.10 m above its place pose.
    Prerelease,
    /// The object on the container.
    Place,
    /// The tools open 0.08 m outside the faces.
    Open,
    /// The arms back to the home pose.
    Withdraw,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 9] = [
        Phase::ApproachPick,
        Phase::Pregrasp,
        Phase::Grasp,
        Phase::Lift,
        Phase::Carry,
        Phase::Prerelease,
        Phase::Place,
        Phase::Open,
        Phase::Withdraw,
    ];

    /// Its name (as in the summaries).
    pub fn name(self) -> &'static str {
        match self {
            Phase::ApproachPick => "approach_pick",
            Phase::Pregrasp => "pregrasp",
            Phase::Grasp => "grasp",
            Phase::Lift => "lift",
            Phase::Carry => "carry",
            Phase::Prerelease => "prerelease",
            Phase::Place => "place",
            Phase::Open => "open",
            Phase::Withdraw => "withdraw",
        }
    }

    /// Its place in [`Phase::ALL`] (as logged in
    /// [`CycleRecord::phase`](super::super::CycleRecord::phase)).
    pub fn index(self) -> usize {
        self as usize
    }

    /// True for a phase that moves the base to a goal: it is judged on the
    /// base, and may end held off short of it.
    pub fn moves_base(self) -> bool {
        matches!(self, Phase::ApproachPick | Phase::Carry)
    }

    /// Position `[m]` and angle `[rad]` tolerances of its targets.
    pub fn tolerance(self) -> (f64, f64) {
        match self {
            Phase::ApproachPick | Phase::Carry => BASE_TOL,
            Phase::Grasp => GRASP_TOL,
            Phase::Prerelease | Phase::Place => PLACE_TOL,
            Phase::Pregrasp | Phase::Lift | Phase::Open | Phase::Withdraw => ARM_TOL,
        }
    }
}

/// The phases' names, in order.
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

/// How near its target a base held off by obstacles must be for its phase
/// to end `[m]` (and `[rad]` in yaw).
pub const HELD_OFF_TOL: f64 = 0.05;
/// How long a base short of its target must have made no progress for its
/// phase to end `[s]`.
pub const HELD_OFF_TIME: f64 = 1.0;

const ARM_TOL: (f64, f64) = (1e-3, 1e-2);
/// Placing stretches the arms to the edge of their reach with the base held
/// off the container by its front lidar: 5 mm is well inside the 0.01 m that
/// "placed" allows.
const PLACE_TOL: (f64, f64) = (5e-3, 2e-2);
const BASE_TOL: (f64, f64) = (1e-2, 2e-2);
/// The grasp closes to 0.1 mm: the relative pose it ends at is held, and
/// judged, until release.
const GRASP_TOL: (f64, f64) = (1e-4, 1e-3);

/// A phase's timeout: time without a person in the way `[s]`.
pub const PHASE_TIMEOUT: f64 = 30.0;
/// Tries after a phase's first timeout.
pub const MAX_RETRIES: usize = 2;
/// A run's simulated time `[s]`.
pub const RUN_TIME: f64 = 240.0;
/// A lidar point this near the robot's outline (seen from above), and not
/// on the furniture, is a person in the way `[m]`.
pub const IN_THE_WAY: f64 = 0.5;
/// A lidar point this near a piece of furniture's footprint is taken for
/// it (four of the campaign lidar's σ) `[m]`.
const ON_FURNITURE: f64 = 0.16;
/// How long someone must be within [`IN_THE_WAY`] of the arms (and what
/// they hold), seen from above, before an arm phase holds its tools still
/// `[s]`: a person passing by does not stop the arms.
pub const HOLD_AFTER: f64 = 0.5;
/// Cycles between two looks for people in the way.
const LOOK_EVERY: usize = 4;
/// How far a base phase backs off before it tries again `[m]`.
const BACK_OFF: f64 = 0.3;
/// The longest a back-off may take `[s]`.
const BACK_OFF_TIME: f64 = 10.0;
/// An arm backing off has settled when no arm joint moves faster than
/// this `[rad/s]`.
const SETTLED_SPEED: f64 = 0.02;

/// The arm tasks' targets, set aside while the tools hold still.
struct ArmTargets {
    global: [Option<Pose>; 2],
    local: [Option<Pose>; 2],
}

/// How one try of a phase ended.
enum TryEnd {
    Reached { held_off: bool },
    TimedOut,
    OutOfTime,
}

impl Run<'_> {
    /// Runs `phase` to its end: tries until its targets are reached
    /// (within [`Phase::tolerance`]), backing off and trying again after a
    /// timeout up to [`MAX_RETRIES`] times, within the run's time. `during`
    /// is called every cycle. Returns whether the phase was reached.
    pub(super) fn run_phase(
        &mut self,
        phase: Phase,
        mut during: impl FnMut(&mut Simulation) -> Result<()>,
    ) -> Result<bool> {
        self.phase = phase;
        let start = self.d.time();
        let (start_world, start_base) = (self.tools_world(), self.tools_base());
        let (mut waited, mut retries) = (0.0, 0);
        let end = loop {
            let end = self.try_phase(phase, &mut during, &mut waited)?;
            match end {
                TryEnd::Reached { held_off } => break Ok(held_off),
                TryEnd::OutOfTime => break Err(Stop::OutOfTime),
                TryEnd::TimedOut if retries < MAX_RETRIES => {
                    retries += 1;
                    if !self.back_off(phase, start_world, start_base, &mut during, &mut waited)? {
                        break Err(Stop::OutOfTime);
                    }
                }
                TryEnd::TimedOut => break Err(Stop::Stalled),
            }
        };
        self.phases.push(PhaseResult {
            name: phase.name().into(),
            start_s: start,
            end_s: self.d.time(),
            reached: end.is_ok(),
            held_off: end == Ok(true),
            waited_s: waited,
            retries,
        });
        if let Err(stop) = end {
            self.stopped = Some(stop);
        }
        Ok(end.is_ok())
    }

    /// One try: cycles until the targets are reached, the timeout passes
    /// (not counting time with someone in the way) or the run's time ends.
    fn try_phase(
        &mut self,
        phase: Phase,
        during: &mut impl FnMut(&mut Simulation) -> Result<()>,
        waited: &mut f64,
    ) -> Result<TryEnd> {
        let tol = phase.tolerance();
        let base_phase = phase.moves_base();
        let (mut best, mut improved_at) = (f64::INFINITY, self.d.time());
        let mut clear_time = 0.0;
        let mut in_the_way = false;
        let mut cycle = 0;
        // An arm phase holds its tools where they are once someone has been
        // near the arms for `HOLD_AFTER` (the targets it set aside come back
        // when they leave); a base phase drives on, held off by its
        // dampers.
        let mut held: Option<ArmTargets> = None;
        let mut in_the_way_since = None;
        while clear_time < PHASE_TIMEOUT {
            if self.d.time() >= RUN_TIME - 1e-9 {
                self.resume(held.take())?;
                return Ok(TryEnd::OutOfTime);
            }
            self.cycle(phase, during)?;
            if cycle % LOOK_EVERY == 0 {
                let (way, arms) = self.person_in_the_way()?;
                in_the_way = way;
                let now = self.d.time();
                let since = match arms {
                    true => *in_the_way_since.get_or_insert(now),
                    false => {
                        in_the_way_since = None;
                        now
                    }
                };
                if !base_phase {
                    match (now - since >= HOLD_AFTER, held.is_some()) {
                        (true, false) => held = Some(self.hold_tools()?),
                        (false, true) => self.resume(held.take())?,
                        _ => {}
                    }
                }
            }
            cycle += 1;
            if in_the_way {
                *waited += self.d.dt();
            } else {
                clear_time += self.d.dt();
            }
            // A phase that moves the base is judged on the base; one that
            // moves the arms on the arms (the base then only helps).
            if held.is_some() {
                continue;
            }
            let (p, a) = self.d.target_errors(base_phase);
            if p < tol.0 && a < tol.1 {
                return Ok(TryEnd::Reached { held_off: false });
            }
            if p < best - 1e-3 {
                (best, improved_at) = (p, self.d.time());
            }
            if base_phase
                && !in_the_way
                && p < HELD_OFF_TOL
                && a < HELD_OFF_TOL
                && self.d.time() - improved_at > HELD_OFF_TIME
            {
                return Ok(TryEnd::Reached { held_off: true });
            }
        }
        self.resume(held.take())?;
        Ok(TryEnd::TimedOut)
    }

    /// Sets every active arm task's target to where its tool is now, and
    /// returns the targets it replaced.
    fn hold_tools(&mut self) -> Result<ArmTargets> {
        let saved = self.arm_targets();
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            if saved.global[i].is_some() {
                self.d.global(side, self.d.tool_world(side))?;
            }
            if saved.local[i].is_some() {
                self.d.local(side, self.d.tool_base(side))?;
            }
        }
        Ok(saved)
    }

    /// The active arm tasks' targets.
    fn arm_targets(&self) -> ArmTargets {
        let sides = [Side::Left, Side::Right];
        ArmTargets {
            global: sides.map(|s| self.d.global_target(s)),
            local: sides.map(|s| self.d.local_target(s)),
        }
    }

    /// Sets the arm targets set aside by [`hold_tools`](Self::hold_tools)
    /// again.
    fn resume(&mut self, saved: Option<ArmTargets>) -> Result<()> {
        let Some(saved) = saved else {
            return Ok(());
        };
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            if let Some(t) = saved.global[i] {
                self.d.global(side, t)?;
            }
            if let Some(t) = saved.local[i] {
                self.d.local(side, t)?;
            }
        }
        Ok(())
    }

    /// One control cycle of `phase`, with the encounters that are due and
    /// the relative pose's error while the object is held.
    fn cycle(&mut self, phase: Phase, during: &mut impl FnMut(&mut Simulation) -> Result<()>) -> Result<()> {
        self.start_encounters()?;
        self.walk_on()?;
        during(&mut self.d)?;
        self.d.step(phase.index())?;
        if let Some(target) = self.grasp_relative.filter(|_| self.d.held_pose().is_some()) {
            let rel = self.d.relative_pose();
            let e = &mut self.relative_held;
            e.position_m = e.position_m.max((rel.translation - target.translation).norm());
            e.orientation_rad = e
                .orientation_rad
                .max((target.quat() * rel.quat().conjugate()).angle());
        }
        Ok(())
    }

    /// Backs off before another try: a base phase drives the base
    /// [`BACK_OFF`] back from its goal; an arm phase takes the tools back to
    /// where they were when the phase began and waits for the arms to
    /// settle (the posture level brings the elbows toward home meanwhile).
    /// Then the phase's targets are set again. Returns false if the run's
    /// time ran out.
    fn back_off(
        &mut self,
        phase: Phase,
        start_world: [Pose; 2],
        start_base: [Pose; 2],
        during: &mut impl FnMut(&mut Simulation) -> Result<()>,
        waited: &mut f64,
    ) -> Result<bool> {
        let sides = [Side::Left, Side::Right];
        let saved = self.arm_targets();
        let base = self.d.base_target();
        if phase.moves_base() {
            if let Some(goal) = base {
                let b = self.d.base_pose();
                let (dx, dy) = (goal[0] - b[0], goal[1] - b[1]);
                let norm = dx.hypot(dy);
                let (ux, uy) = if norm > 1e-2 {
                    (dx / norm, dy / norm)
                } else {
                    (b[2].cos(), b[2].sin())
                };
                self.d.base([b[0] - BACK_OFF * ux, b[1] - BACK_OFF * uy, b[2]])?;
            }
        } else if !matches!(phase, Phase::Grasp | Phase::Open) {
            for (i, side) in sides.into_iter().enumerate() {
                if saved.global[i].is_some() {
                    self.d.global(side, start_world[i])?;
                }
                if saved.local[i].is_some() {
                    self.d.local(side, start_base[i])?;
                }
            }
        }
        let start = self.d.time();
        let tol = phase.tolerance();
        let mut cycle = 0;
        let mut in_the_way = false;
        // Both arms' joints (the left arm's, then the right arm's).
        let arms = LEFT_ARM.start..RIGHT_ARM.end;
        while self.d.time() - start < BACK_OFF_TIME {
            if self.d.time() >= RUN_TIME - 1e-9 {
                return Ok(false);
            }
            let before: Vec<f64> = self.d.q()[arms.clone()].to_vec();
            self.cycle(phase, during)?;
            let speed = before
                .iter()
                .zip(&self.d.q()[arms.clone()])
                .map(|(a, b)| (b - a).abs() / self.d.dt())
                .fold(0.0, f64::max);
            if cycle % LOOK_EVERY == 0 {
                in_the_way = self.person_in_the_way()?.0;
            }
            cycle += 1;
            if in_the_way {
                *waited += self.d.dt();
            }
            let (p, a) = self.d.target_errors(phase.moves_base());
            let settled = phase.moves_base() || speed < SETTLED_SPEED;
            if p < tol.0.max(ARM_TOL.0) * 10.0 && a < tol.1.max(ARM_TOL.1) * 10.0 && settled {
                break;
            }
        }
        self.resume(Some(saved))?;
        if let Some(goal) = base {
            self.d.base(goal)?;
        }
        Ok(true)
    }

    fn tools_world(&self) -> [Pose; 2] {
        [Side::Left, Side::Right].map(|s| self.d.tool_world(s))
    }

    fn tools_base(&self) -> [Pose; 2] {
        [Side::Left, Side::Right].map(|s| self.d.tool_base(s))
    }

    /// Whether the lidars see something that is not furniture within
    /// [`IN_THE_WAY`] of the robot's outline from above (a person in the
    /// way, as the robot senses it), and within that of the arms' outline.
    pub(super) fn person_in_the_way(&self) -> Result<(bool, bool)> {
        let outline = robot_outline(&self.d);
        let arms = arms_outline(&self.d);
        let mut way = false;
        let furniture = self.scene.furniture_footprints();
        let on_furniture = |p: [f64; 2]| {
            furniture.iter().any(|(lo, hi)| {
                let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
                let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
                dx.hypot(dy) < ON_FURNITURE
            })
        };
        let suite = self.d.controller().sensors();
        let readings = self.d.readings();
        for sensor in suite.sensors.iter().filter(|s| s.kind == SensorKind::Lidar) {
            let Some(first) = suite.beams.get(sensor.beams.start) else {
                continue;
            };
            let pose = self.d.config().world_from(first.frame)?;
            for i in sensor.beams.clone() {
                let (beam, range) = (&suite.beams[i], readings.distances[i]);
                if !(range.is_finite() && range >= 0.0 && range < beam.range) {
                    continue;
                }
                let pose = match beam.frame == first.frame {
                    true => pose,
                    false => self.d.config().world_from(beam.frame)?,
                };
                let hit = pose.transform_point(beam.origin + beam.direction * range);
                let p = [hit.x, hit.y];
                if !on_furniture(p) && outline_distance(&outline, p) < IN_THE_WAY {
                    way = true;
                    if outline_distance(&arms, p) < IN_THE_WAY {
                        return Ok((true, true));
                    }
                }
            }
        }
        Ok((way, false))
    }
}
