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

pub use campaign::{
    CampaignOptions, CampaignSettings, CampaignSummary, Distribution, RunOutcome, SweepResult, SweepTarget,
    SweepTrial, TotalMax, WorstSeed, campaign_noise, campaign_people, run_campaign, run_one, run_sweep,
    summarise, sweep_trial,
};
pub use log::{Clearance, CycleRecord, RunStats, SolverSummary, write_csv};
pub use pick_place::{
    Encounter, HELD_OFF_TIME, HELD_OFF_TOL, PHASES, PhaseResult, PickPlaceOptions, PickPlaceResult,
    PickPlaceScene, PickPlaceSummary, PoseError, build_world, run_pick_place,
};
pub use pose_maintenance::{
    APPROACH_TIMES, Approach, PoseMaintenanceOptions, PoseMaintenanceResult, PoseMaintenanceSeries,
    PoseMaintenanceSummary, default_walk, outline_gap, run_pose_maintenance, side_walk,
};
pub use replay::{REPLAY_PERIOD, Replay};
pub use simulation::{Side, Simulation};
