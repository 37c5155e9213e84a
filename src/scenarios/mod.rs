//! The experiments of the paper, in the library so that the examples, the
//! integration tests and the safety campaign all run the same code:
//! [`run_pick_place`] (section IV.B) and, built on the same [`Simulation`],
//! the pose-maintenance scene (section IV.C).

mod campaign;
mod log;
mod pick_place;
mod pose_maintenance;
mod replay;
mod simulation;
mod sweep;

pub use campaign::{
    CampaignOptions, CampaignSettings, CampaignSummary, Distribution, PERSON_IN_THE_WAY_TIME, RunOutcome,
    TotalMax, WorstSeed, campaign_noise, campaign_people, run_campaign, run_one, success_rate_ci95,
    summarise,
};
pub use log::{Clearance, CycleRecord, PERSON_NEAR, RunStats, SolverSummary, WarmStartStats, write_csv};
pub use pick_place::{
    ChannelNames, Encounter, HELD_OFF_TIME, HELD_OFF_TOL, IN_THE_WAY, MAX_RETRIES, PHASE_TIMEOUT, PHASES,
    Phase, PhaseResult, PickPlaceOptions, PickPlaceResult, PickPlaceScene, PickPlaceSummary, PoseError,
    RUN_TIME, RobotSide, Stop, build_world, run_pick_place, walk_on,
};
pub use pose_maintenance::{
    APPROACH_TIMES, Approach, PoseMaintenanceOptions, PoseMaintenanceResult, PoseMaintenanceSeries,
    PoseMaintenanceSummary, default_walk, outline_gap, run_pose_maintenance, side_walk,
};
pub use replay::{REPLAY_PERIOD, Replay};
pub use simulation::{Side, Simulation};
pub use sweep::{SweepResult, SweepTarget, SweepTrial, run_sweep, sweep_trial};
