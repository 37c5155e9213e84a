//! What a run records: one [`CycleRecord`] per control cycle (written as
//! `log.csv`) and [`RunStats`] over the whole run (the summary's figures).

use std::io::Write;

use serde::Serialize;

use crate::robots::yumi_ridgeback::CycleReport;
use crate::sensors::{Readings, SensorKind, SensorSuite};
use crate::sim::GroundTruth;
use crate::spatial::{Pose, Vec3};
use crate::stack::{LevelStatus, WarmStart};

/// The tool poses a [`CycleRecord`] logs, as the simulation hands them
/// over after a cycle.
pub(crate) struct ToolPoses {
    /// The right tool's pose in `{w}`.
    pub right_tool: Pose,
    /// The right tool's target position in `{w}`, if a task holds it.
    pub right_target: Option<Vec3>,
    /// The left tool in the right tool's frame.
    pub relative: Pose,
}

/// One control cycle, as logged.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleRecord {
    /// Time `[s]`.
    pub t: f64,
    /// Index of the phase running.
    pub phase: usize,
    /// Joint positions after the cycle.
    pub q: Vec<f64>,
    /// Right tool position in `{w}` `[m]` and quaternion `[w, x, y, z]`.
    pub right_tool: [f64; 7],
    /// The right tool's target in `{w}` (position), NaN when no task holds it.
    pub right_target: [f64; 3],
    /// Left tool in the right tool's frame: position `[m]` and quaternion.
    pub relative: [f64; 7],
    /// Each time-of-flight sensor's reading `[m]` (+∞: nothing within range).
    pub tof: Vec<f64>,
    /// The smallest lidar reading `[m]`.
    pub lidar_min: f64,
    /// Rows per level.
    pub rows: Vec<usize>,
    /// Obstacle rows marked redundant (among the collision level's).
    pub redundant_rows: usize,
    /// The controller's cycle time `[µs]`.
    pub cycle_us: f64,
    /// The part of it spent solving the stack `[µs]` (the rest builds the
    /// rows).
    pub solve_us: f64,
    /// Active-set iterations over every level.
    pub iterations: u32,
    /// Sensors whose rows were reused from the cycle before.
    pub reused_sensors: usize,
    /// Ground truth: the smallest robot–obstacle distance `[m]`.
    pub clearance: f64,
    /// The robot body and the obstacle of that distance, by name (empty
    /// without obstacles).
    pub nearest: (String, String),
    /// The smallest `d − d_s` over the obstacle rows `[m]` (+∞ without).
    pub min_margin: f64,
    /// The fastest obstacle approach fed forward into a row `[m/s]`.
    pub max_approach: f64,
    /// Levels that tried the last cycle's working set ([`WarmStart`]).
    pub warm_tried: usize,
    /// Levels whose guess held.
    pub warm_held: usize,
}

fn pose7(p: Pose) -> [f64; 7] {
    let q = p.quat();
    let t = p.translation;
    [t.x, t.y, t.z, q.w, q.x, q.y, q.z]
}

impl CycleRecord {
    pub(crate) fn new(
        t: f64,
        phase: usize,
        q: &[f64],
        readings: &Readings,
        report: &CycleReport,
        truth: &GroundTruth,
        nearest: (String, String),
        suite: &SensorSuite,
        tools: &ToolPoses,
    ) -> Self {
        let tof = suite
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::TimeOfFlight)
            .map(|s| readings.distances[s.beams.start])
            .collect();
        let lidar_min = suite
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::Lidar)
            .flat_map(|s| readings.distances[s.beams.clone()].iter().copied())
            .fold(f64::INFINITY, f64::min);
        CycleRecord {
            t,
            phase,
            q: q.to_vec(),
            right_tool: pose7(tools.right_tool),
            right_target: tools.right_target.map_or([f64::NAN; 3], |p| p.to_array()),
            relative: pose7(tools.relative),
            tof,
            lidar_min,
            rows: report.solution.levels.iter().map(|l| l.rows).collect(),
            redundant_rows: report.proximity.redundant,
            cycle_us: report.cycle_time * 1e6,
            solve_us: report.solution.time_us,
            iterations: report.solution.levels.iter().map(|l| l.iterations).sum(),
            reused_sensors: report.proximity.reused_sensors,
            clearance: truth.nearest.map_or(f64::INFINITY, |c| c.distance),
            nearest,
            min_margin: report.proximity.min_margin,
            max_approach: report.proximity.max_approach,
            warm_tried: report
                .solution
                .levels
                .iter()
                .filter(|l| l.warm_start.tried())
                .count(),
            warm_held: report
                .solution
                .levels
                .iter()
                .filter(|l| l.warm_start == WarmStart::Held)
                .count(),
        }
    }
}

/// Writes `records` as CSV with a header row: time, phase, q by joint name,
/// the right tool pose, its target, the relative pose, every arm sensor,
/// the minimum lidar reading, rows per level, the obstacle rows marked
/// redundant, cycle time and its solve part, iterations, sensors reused,
/// clearance, the
/// smallest obstacle-row margin, the fastest approach fed forward, the
/// levels that tried a warm start and those whose guess held, and the
/// body and obstacle of the clearance.
///
/// # Errors
/// I/O errors.
pub fn write_csv(
    out: &mut impl Write,
    records: &[CycleRecord],
    joint_names: &[String],
    sensor_names: &[String],
    level_names: &[String],
) -> std::io::Result<()> {
    let mut header = vec!["t".to_string(), "phase".to_string()];
    header.extend(joint_names.iter().map(|j| format!("q_{j}")));
    for prefix in ["right", "relative"] {
        for c in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
            header.push(format!("{prefix}_{c}"));
        }
        if prefix == "right" {
            header.extend(["right_target_x", "right_target_y", "right_target_z"].map(String::from));
        }
    }
    header.extend(sensor_names.iter().map(|s| format!("tof_{s}")));
    header.push("lidar_min".into());
    header.extend(
        level_names
            .iter()
            .map(|l| format!("rows_{}", l.replace(' ', "_"))),
    );
    header.extend(
        [
            "rows_redundant",
            "cycle_us",
            "solve_us",
            "iterations",
            "reused_sensors",
            "clearance",
            "min_margin",
            "max_approach",
            "warm_tried",
            "warm_held",
            "nearest_body",
            "nearest_obstacle",
        ]
        .map(String::from),
    );
    writeln!(out, "{}", header.join(","))?;
    for r in records {
        let mut cols: Vec<String> = vec![format!("{:.3}", r.t), r.phase.to_string()];
        cols.extend(r.q.iter().map(|v| format!("{v:.6}")));
        cols.extend(r.right_tool.iter().map(|v| format!("{v:.6}")));
        cols.extend(r.right_target.iter().map(|v| format!("{v:.6}")));
        cols.extend(r.relative.iter().map(|v| format!("{v:.7}")));
        cols.extend(r.tof.iter().map(|v| format!("{v:.4}")));
        cols.push(format!("{:.4}", r.lidar_min));
        cols.extend(r.rows.iter().map(|v| v.to_string()));
        cols.push(r.redundant_rows.to_string());
        cols.push(format!("{:.1}", r.cycle_us));
        cols.push(format!("{:.1}", r.solve_us));
        cols.push(r.iterations.to_string());
        cols.push(r.reused_sensors.to_string());
        cols.push(format!("{:.4}", r.clearance));
        cols.push(format!("{:.4}", r.min_margin));
        cols.push(format!("{:.3}", r.max_approach));
        cols.push(r.warm_tried.to_string());
        cols.push(r.warm_held.to_string());
        cols.push(r.nearest.0.clone());
        cols.push(r.nearest.1.clone());
        writeln!(out, "{}", cols.join(","))?;
    }
    Ok(())
}

/// Statistics over a run.
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    /// Control cycles run.
    pub cycles: usize,
    /// Each cycle's controller time `[s]`.
    pub cycle_times: Vec<f64>,
    /// Cycles over the control period.
    pub over_budget_cycles: usize,
    /// Cycles in which a level failed or was not reached.
    pub failed_cycles: usize,
    /// Commands that were not finite (must stay 0).
    pub nonfinite_commands: usize,
    /// Smallest ground-truth robot–obstacle distance `[m]`.
    pub min_obstacle_distance: f64,
    /// Cycles with ground-truth contact (distance ≤ 0).
    pub collision_cycles: usize,
    /// Time with some reading that made a row inside its safety distance `[s]`.
    pub safety_violation_time: f64,
    /// Deepest incursion into a safety distance `[m]`.
    pub max_safety_violation: f64,
    /// Cycles with some joint beyond its hard limit.
    pub joint_limit_violations: usize,
    /// Readings rejected as faulty (NaN, negative).
    pub invalid_readings: usize,
    /// Cycles with a stale sensor (the robot slowed).
    pub stale_cycles: usize,
    /// Smallest ground-truth robot–person distance `[m]` (`+∞` without
    /// people).
    pub min_person_distance: f64,
    /// Cycles with ground-truth contact with a person.
    pub person_collision_cycles: usize,
    /// The first contact with a person: its time `[s]` and the robot body
    /// touching.
    pub first_person_contact: Option<(f64, crate::constraints::BodyId)>,
    /// The last time a person was within [`PERSON_NEAR`] of the robot
    /// (ground truth) `[s]`.
    pub last_person_near_s: Option<f64>,
    /// How the active set's levels used the warm start, over the run.
    pub warm_start: WarmStartStats,
}

/// A person whose surface is within this distance of the robot's surface
/// (ground truth) is near it `[m]`.
pub const PERSON_NEAR: f64 = 0.5;

impl RunStats {
    pub(crate) fn record(
        &mut self,
        report: &CycleReport,
        _readings: &Readings,
        _suite: &SensorSuite,
        truth: &GroundTruth,
        hard_violations: usize,
        period: f64,
    ) {
        if self.cycles == 0 {
            self.min_obstacle_distance = f64::INFINITY;
            self.min_person_distance = f64::INFINITY;
        }
        self.cycles += 1;
        self.cycle_times.push(report.cycle_time);
        if report.cycle_time > period {
            self.over_budget_cycles += 1;
        }
        if report
            .solution
            .levels
            .iter()
            .any(|l| matches!(l.status, LevelStatus::Failed | LevelStatus::NotReached))
        {
            self.failed_cycles += 1;
        }
        if let Some(c) = truth.nearest {
            self.min_obstacle_distance = self.min_obstacle_distance.min(c.distance);
            if c.distance <= 0.0 {
                self.collision_cycles += 1;
            }
        }
        let person = truth
            .people
            .iter()
            .flatten()
            .min_by(|a, b| a.distance.total_cmp(&b.distance));
        if let Some(c) = person {
            self.min_person_distance = self.min_person_distance.min(c.distance);
            if c.distance < PERSON_NEAR {
                self.last_person_near_s = Some(self.cycles as f64 * period);
            }
            if c.distance <= 0.0 {
                self.person_collision_cycles += 1;
                if self.first_person_contact.is_none() {
                    self.first_person_contact = Some((self.cycles as f64 * period, c.body));
                }
            }
        }
        let margin = report.proximity.min_margin;
        if margin < 0.0 {
            self.safety_violation_time += period;
            self.max_safety_violation = self.max_safety_violation.max(-margin);
        }
        if hard_violations > 0 {
            self.joint_limit_violations += 1;
        }
        self.invalid_readings += report.proximity.invalid;
        for level in &report.solution.levels {
            self.warm_start.count(level.warm_start);
        }
        if report.stale_sensors > 0 {
            self.stale_cycles += 1;
        }
    }

    /// Median, 99th percentile and maximum cycle time `[µs]`.
    pub fn timing_us(&self) -> (f64, f64, f64) {
        let mut t: Vec<f64> = self.cycle_times.iter().map(|s| s * 1e6).collect();
        if t.is_empty() {
            return (0.0, 0.0, 0.0);
        }
        t.sort_by(f64::total_cmp);
        let pick = |q: f64| t[((t.len() - 1) as f64 * q).round() as usize];
        (pick(0.5), pick(0.99), pick(1.0))
    }

    /// The summary's `clearance` block.
    pub fn clearance(&self) -> Clearance {
        Clearance {
            min_obstacle_distance_m: self.min_obstacle_distance,
            collisions: self.collision_cycles,
            safety_violation_time_s: self.safety_violation_time,
            max_safety_violation_m: self.max_safety_violation,
        }
    }

    /// The summary's `solver` block.
    pub fn solver(&self) -> SolverSummary {
        let (median_us, p99_us, max_us) = self.timing_us();
        SolverSummary {
            cycles: self.cycles,
            median_us,
            p99_us,
            max_us,
            over_budget_cycles: self.over_budget_cycles,
            failed_cycles: self.failed_cycles,
            warm_start: self.warm_start.clone(),
        }
    }
}

/// How often the active set's levels started from the last cycle's working
/// set ([`WarmStart`]), counted over level solves.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WarmStartStats {
    /// Level solves that tried a guess.
    pub tried: usize,
    /// Those whose guess held: the level ended on the guessed working set.
    pub held: usize,
    /// Those whose guess was a valid start but the level ended elsewhere.
    pub adjusted: usize,
    /// Those whose guess was rejected (solved cold).
    pub rejected: usize,
    /// `held / tried` (0 when nothing was tried).
    pub hit_rate: f64,
}

impl WarmStartStats {
    /// These counts and `other`'s together.
    pub fn merged(&self, other: &WarmStartStats) -> WarmStartStats {
        let tried = self.tried + other.tried;
        WarmStartStats {
            tried,
            held: self.held + other.held,
            adjusted: self.adjusted + other.adjusted,
            rejected: self.rejected + other.rejected,
            hit_rate: if tried == 0 {
                0.0
            } else {
                (self.held + other.held) as f64 / tried as f64
            },
        }
    }

    fn count(&mut self, outcome: WarmStart) {
        match outcome {
            WarmStart::Cold => return,
            WarmStart::Held => self.held += 1,
            WarmStart::Adjusted => self.adjusted += 1,
            WarmStart::Rejected => self.rejected += 1,
        }
        self.tried += 1;
        self.hit_rate = self.held as f64 / self.tried as f64;
    }
}

/// Ground-truth clearance over a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Clearance {
    /// Smallest robot–obstacle distance `[m]` (the object left out, and
    /// the held object against its support while grasping or placing).
    pub min_obstacle_distance_m: f64,
    /// Cycles in which it was ≤ 0.
    pub collisions: usize,
    /// Time with a row-making reading inside its safety distance `[s]`.
    pub safety_violation_time_s: f64,
    /// Deepest such incursion `[m]`.
    pub max_safety_violation_m: f64,
}

/// The controller's cycle statistics (kinematics, rows, solve; not the
/// simulator).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverSummary {
    /// Cycles run.
    pub cycles: usize,
    /// Median cycle time `[µs]`.
    pub median_us: f64,
    /// 99th percentile `[µs]`.
    pub p99_us: f64,
    /// Maximum `[µs]`.
    pub max_us: f64,
    /// Cycles over the control period.
    pub over_budget_cycles: usize,
    /// Cycles with a level failed or not reached.
    pub failed_cycles: usize,
    /// How the active set's levels used the warm start.
    pub warm_start: WarmStartStats,
}
