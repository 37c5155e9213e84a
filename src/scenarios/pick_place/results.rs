//! What a pick-and-place run measured: its phases, the object's placing,
//! the relative pose while held, and the summary written as JSON.

use serde::Serialize;

use super::super::log::{Clearance, CycleRecord, RunStats, SolverSummary};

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
    /// [`HELD_OFF_TOL`](super::HELD_OFF_TOL) of its target and no nearer by
    /// 1 mm for [`HELD_OFF_TIME`](super::HELD_OFF_TIME) — the obstacle
    /// dampers keep it there (noisy lidars read the furniture nearer than
    /// it is), and the arms, whose tasks rank above the mobile one, make up
    /// the difference.
    pub held_off: bool,
    /// Time the phase waited for a person in the way `[s]`: its timeout
    /// does not run while someone is.
    pub waited_s: f64,
    /// Times the phase backed off and tried again after its timeout.
    pub retries: usize,
}

/// Largest position and orientation errors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PoseError {
    /// `[m]`
    pub position_m: f64,
    /// `[rad]`
    pub orientation_rad: f64,
}

/// The names of a run's logged channels (for the CSV header).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelNames {
    /// Joint names, in the order of q.
    pub joints: Vec<String>,
    /// Time-of-flight sensor names.
    pub sensors: Vec<String>,
    /// Level names, by priority.
    pub levels: Vec<String>,
}

/// Why a run ended before its job was done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// A phase missed its tolerance after its timeout and every retry.
    Stalled,
    /// The run's time ran out.
    OutOfTime,
}

/// The outcome of a run, as measured.
#[derive(Clone, Debug)]
pub struct PickPlaceResult {
    /// Every phase reached, the object placed within 0.01 m of its target,
    /// nothing touched (people or furniture), within the run's time.
    pub success: bool,
    /// Simulated time `[s]`.
    pub sim_time_s: f64,
    /// The phases in order, as far as the run got.
    pub phases: Vec<PhaseResult>,
    /// Why the run stopped short (`None` when every phase was reached).
    pub stopped: Option<Stop>,
    /// Encounter people who ended standing still (their walk done)
    /// within [`PERSON_NEAR`](super::super::PERSON_NEAR) of the base's
    /// remaining route.
    pub people_left_on_route: usize,
    /// Horizontal distance of the released object's centre from the place
    /// target `[m]` (NaN if never released).
    pub object_place_error_m: f64,
    /// Largest relative pose error while the object was held.
    pub relative_error_while_held: PoseError,
    /// Statistics of the run.
    pub stats: RunStats,
    /// Per-cycle records, if asked for.
    pub log: Option<Vec<CycleRecord>>,
    /// The replay, if asked for ([`PickPlaceOptions::replay`](super::PickPlaceOptions::replay)).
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
    /// Joint, sensor and level names (for the CSV header).
    pub names: ChannelNames,
}

impl PickPlaceResult {
    /// Time every phase waited for people `[s]`.
    pub fn waited_s(&self) -> f64 {
        self.phases.iter().map(|p| p.waited_s).sum()
    }

    /// Retries over every phase.
    pub fn retries(&self) -> usize {
        self.phases.iter().map(|p| p.retries).sum()
    }

    /// The summary of the run.
    pub fn summary(&self) -> PickPlaceSummary {
        PickPlaceSummary {
            success: self.success,
            sim_time_s: self.sim_time_s,
            phases: self.phases.clone(),
            stopped: self.stopped,
            waited_s: self.waited_s(),
            retries: self.retries(),
            object_place_error_m: self.object_place_error_m,
            relative_pose_max_error_while_held: self.relative_error_while_held,
            clearance: self.stats.clearance(),
            joint_limit_violations: self.stats.joint_limit_violations,
            solver: self.stats.solver(),
        }
    }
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
    /// See [`PickPlaceResult::stopped`].
    pub stopped: Option<Stop>,
    /// Time the phases waited for people `[s]`.
    pub waited_s: f64,
    /// Retries over every phase.
    pub retries: usize,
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
