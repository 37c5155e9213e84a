//! The safety campaign: the pick-and-place run many times with randomised
//! people walking past the robot's route, with sensor noise and dropouts,
//! judged on ground truth ([`run_campaign`]).
//!
//! # The people of one run ([`campaign_people`])
//!
//! Drawn from the run's seed alone (the same seed gives the same people),
//! as [`Encounter`]s: each appears during the run and walks past the robot
//! where it is when they appear, as people walking by do:
//! - 1–3 people, each appearing at a time drawn from 0–40 s and walking at
//!   one speed drawn from 0.3–1.5 m/s;
//! - crossing the base's heading at ±90° (the side drawn at random) turned
//!   by up to ±30° more;
//! - tangentially: the path's closest point to the robot's outline seen
//!   from above (chassis, arms and held object), had the robot stood still
//!   as it was when they appeared, is at a surface distance drawn from
//!   0.1–1.0 m, reached 2–4 s after they appear (drawn);
//! - half of the walks straight, half gently curved: each leg bent 5–20°
//!   away from the robot, so no point of the path comes nearer the
//!   still-standing robot than the closest point;
//! - never through furniture: a walk that would enter the table, the
//!   container or the shelf (inflated by the person's radius) starts or
//!   stops short of it; one whose closest point lies inside one is
//!   mirrored to the robot's other side, and a person blocked on both
//!   sides does not appear (counted in [`RunOutcome::skipped_people`]);
//! - a person whom furniture stops lingers there 2–10 s (drawn from a
//!   stream of its own, so the other draws do not depend on it) and then
//!   walks on, away from the robot ([`Encounter`]);
//!   [`CampaignOptions::walkers_stay`] keeps them standing where they
//!   stopped instead.
//!
//! The robot does not stand still: it moves on during the 2–4 s, toward the
//! path or away from it, so the actual clearance is anything from a near
//! head-on encounter to nothing at all.
//!
//! # Success and failure
//!
//! A run succeeds when every phase is reached within its tolerance, the
//! object ends within 0.01 m of its target and nothing was touched
//! (people or furniture, ground truth), within the run's 240 s. A failed run
//! has one cause ([`RunOutcome::failure_cause`]): `person_in_the_way` if in
//! its last 10 s a person was within [`PERSON_NEAR`](super::PERSON_NEAR) (0.5 m) of the robot
//! (ground truth); otherwise `contact`, `error`, `non_finite_command`,
//! `unreachable` (a phase missed its tolerance after every retry),
//! `timeout` (the run's time ran out) or `placed_off_target`.
//!
//! # Sensors and solver
//!
//! Lidar noise σ 0.04 m, time-of-flight σ 0.001 m, 1 % dropouts
//! ([`campaign_noise`], the default of [`CampaignOptions::noise`]), the
//! noise seeded with the run's seed. The solver runs without its wall-clock
//! deadline by default (`deadline: false`), so a run replays exactly on any
//! machine; with `deadline: true` it has the 8 ms of the control period.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::Serialize;

use crate::constraints::Tracking;
use crate::error::{Error, Result};
use crate::robots::yumi_ridgeback::ControllerParams;
use crate::sim::{Rng, SensorNoise};

use super::log::WarmStartStats;
use super::pick_place::{
    Encounter, PHASES, PickPlaceOptions, PickPlaceResult, PickPlaceScene, RobotSide, Stop, run_pick_place,
};

/// How a campaign is run.
#[derive(Clone, Debug)]
pub struct CampaignOptions {
    /// Number of runs (default 200).
    pub runs: usize,
    /// Seed of the first run; run `i` uses `seed + i` (default 1).
    pub seed: u64,
    /// Worker threads, one run per thread at a time (default 2; at least 1).
    pub threads: usize,
    /// Give each solve the 8 ms control period as its deadline (default
    /// false: no deadline, reproducible).
    pub deadline: bool,
    /// The scene (default [`PickPlaceScene::default`]).
    pub scene: PickPlaceScene,
    /// Sensor noise (default [`campaign_noise`]); its seed is replaced by
    /// each run's seed.
    pub noise: SensorNoise,
    /// The controller tracks obstacles (filtered distances and the
    /// moving-obstacle feed-forward, the default) or uses the paper's plain
    /// dampers (false).
    pub tracking: bool,
    /// Rows on the robot body nearest each sensed point too (the default;
    /// [`ControllerParams::nearest_body_rows`]).
    pub nearest_body_rows: bool,
    /// Record each run's replay ([`RunOutcome::replay`]; default false).
    pub replay: bool,
    /// Record each run's per-cycle log ([`RunOutcome::log`]; default
    /// false).
    pub log: bool,
    /// People whom furniture stops stay standing there (default false:
    /// they linger 2–10 s and walk on).
    pub walkers_stay: bool,
}

impl Default for CampaignOptions {
    fn default() -> Self {
        CampaignOptions {
            runs: 200,
            seed: 1,
            threads: 2,
            deadline: false,
            scene: PickPlaceScene::default(),
            noise: campaign_noise(0),
            tracking: true,
            nearest_body_rows: true,
            replay: false,
            log: false,
            walkers_stay: false,
        }
    }
}

/// The sensor noise of a campaign run with `seed`: lidar σ 0.04 m,
/// time-of-flight σ 0.001 m, 1 % dropouts.
pub fn campaign_noise(seed: u64) -> SensorNoise {
    SensorNoise {
        lidar_sigma: 0.04,
        tof_sigma: 0.001,
        dropout: 0.01,
        seed,
    }
}

/// The people of the campaign run with `seed` (see the module docs), in
/// the order they appear.
pub fn campaign_people(seed: u64) -> Vec<Encounter> {
    // Mixed so that the people and the sensor noise (seeded with `seed`)
    // do not share a stream.
    let mut rng = Rng::new(seed ^ 0x5EED_CA3B_A16E_0001);
    let mut linger = Rng::new(seed ^ 0x5EED_CA3B_A16E_0002);
    let count = 1 + (rng.next_u64() % 3) as usize;
    let mut people: Vec<Encounter> = (0..count)
        .map(|_| {
            let sign = |rng: &mut Rng| if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            let at_s = rng.range(0.0, 40.0);
            let speed_m_s = rng.range(0.3, 1.5);
            let lead_s = rng.range(2.0, 4.0);
            let heading_rad =
                sign(&mut rng) * std::f64::consts::FRAC_PI_2 + rng.range(-30.0, 30.0).to_radians();
            let robot_side = if rng.uniform() < 0.5 {
                RobotSide::Right
            } else {
                RobotSide::Left
            };
            let clearance_m = rng.range(0.1, 1.0);
            let bends_rad = if rng.uniform() < 0.5 {
                [
                    rng.range(5.0, 20.0).to_radians(),
                    rng.range(5.0, 20.0).to_radians(),
                ]
            } else {
                [0.0, 0.0]
            };
            Encounter {
                at_s,
                speed_m_s,
                lead_s,
                heading_rad,
                robot_side,
                clearance_m,
                bends_rad,
                linger_s: Some(linger.range(2.0, 10.0)),
            }
        })
        .collect();
    people.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    people
}

/// What one campaign run measured.
#[derive(Clone, Debug, Serialize)]
pub struct RunOutcome {
    /// The run's seed.
    pub seed: u64,
    /// The pick-and-place succeeded (every phase, placed, no contact).
    pub success: bool,
    /// The first phase that failed (missed its tolerance after every retry,
    /// or ran out of the run's time), if any.
    pub failed_phase: Option<String>,
    /// Why the run failed (see the module docs; `None` on success).
    pub failure_cause: Option<String>,
    /// Time the phases waited for people in the way `[s]`.
    pub waited_s: f64,
    /// Retries over every phase.
    pub retries: usize,
    /// The last time a person was within 0.5 m of the robot (ground
    /// truth) `[s]`.
    pub last_person_near_s: Option<f64>,
    /// People who ended standing still (their walk done) within 0.5 m of
    /// the base's remaining route at the time
    /// ([`PickPlaceResult::people_left_on_route`]).
    pub people_left_on_route: usize,
    /// Base phases that ended with the base held off short of its target
    /// ([`PhaseResult::held_off`](super::PhaseResult::held_off)).
    pub held_off_phases: usize,
    /// The loop stopped with an error (e.g. a non-finite command).
    pub error: Option<String>,
    /// Simulated time `[s]`.
    pub sim_time_s: f64,
    /// Control cycles.
    pub cycles: usize,
    /// Smallest ground-truth distance to a person `[m]`.
    pub min_person_clearance_m: f64,
    /// Smallest ground-truth distance to any obstacle, people and static
    /// boxes `[m]`.
    pub min_clearance_m: f64,
    /// Cycles in ground-truth contact with anything.
    pub collision_cycles: usize,
    /// Cycles in ground-truth contact with a person.
    pub person_collision_cycles: usize,
    /// The first contact with a person: its time `[s]` and the robot body
    /// touching.
    pub first_person_contact: Option<(f64, String)>,
    /// Non-finite commands.
    pub nonfinite_commands: usize,
    /// Time with a row-making reading inside its safety distance `[s]`.
    pub time_inside_safety_s: f64,
    /// Deepest incursion into a safety distance `[m]`.
    pub deepest_incursion_m: f64,
    /// Cycles with a joint beyond its hard limit.
    pub joint_limit_violations: usize,
    /// Cycles with a level failed or not reached.
    pub solver_failures: usize,
    /// Cycles over the control period.
    pub over_budget_cycles: usize,
    /// The controller's median cycle time `[µs]`.
    pub cycle_median_us: f64,
    /// Its 99th percentile `[µs]`.
    pub cycle_p99_us: f64,
    /// How the active set's levels used the warm start.
    pub warm_start: WarmStartStats,
    /// Readings rejected as faulty.
    pub invalid_readings: usize,
    /// The people, in the order they appear.
    pub people: Vec<Encounter>,
    /// Each person's path as walked (`None`: not started before the run
    /// ended, or skipped).
    pub paths: Vec<Option<Vec<[f64; 2]>>>,
    /// People who did not appear because furniture blocked both their
    /// paths.
    pub skipped_people: usize,
    /// The run's replay, if [`CampaignOptions::replay`] (not serialised).
    #[serde(skip)]
    pub replay: Option<crate::replay::Recorder>,
    /// The run's per-cycle log and its channels' names, if
    /// [`CampaignOptions::log`] (not serialised; for
    /// [`write_csv`](super::write_csv)).
    #[serde(skip)]
    pub log: Option<(Vec<super::CycleRecord>, super::ChannelNames)>,
}

/// Runs the campaign's run with `seed`.
///
/// # Errors
/// Bad people or options (never expected); a run whose loop stops with an
/// error is an outcome with `error` set.
pub fn run_one(options: &CampaignOptions, seed: u64) -> Result<RunOutcome> {
    let mut people = campaign_people(seed);
    if options.walkers_stay {
        for p in &mut people {
            p.linger_s = None;
        }
    }
    let params = ControllerParams {
        deadline: options.deadline.then_some(0.008),
        tracking: options.tracking.then(Tracking::default),
        nearest_body_rows: options.nearest_body_rows,
        ..Default::default()
    };
    let run = PickPlaceOptions {
        params,
        noise: SensorNoise {
            seed,
            ..options.noise
        },
        log: options.log,
        replay: options.replay,
        people: None,
        encounters: people.clone(),
    };
    let mut out = RunOutcome {
        seed,
        success: false,
        failed_phase: None,
        failure_cause: None,
        waited_s: 0.0,
        retries: 0,
        last_person_near_s: None,
        people_left_on_route: 0,
        held_off_phases: 0,
        error: None,
        sim_time_s: 0.0,
        cycles: 0,
        min_person_clearance_m: f64::NAN,
        min_clearance_m: f64::NAN,
        collision_cycles: 0,
        person_collision_cycles: 0,
        first_person_contact: None,
        nonfinite_commands: 0,
        time_inside_safety_s: 0.0,
        deepest_incursion_m: 0.0,
        joint_limit_violations: 0,
        solver_failures: 0,
        over_budget_cycles: 0,
        cycle_median_us: f64::NAN,
        cycle_p99_us: f64::NAN,
        warm_start: WarmStartStats::default(),
        invalid_readings: 0,
        people,
        paths: Vec::new(),
        skipped_people: 0,
        replay: None,
        log: None,
    };
    match run_pick_place(&options.scene, &run) {
        Ok(mut r) => {
            out.replay = r.replay.take();
            out.log = r.log.take().map(|log| (log, r.names.clone()));
            let s = &r.stats;
            out.success = r.success;
            out.failed_phase = r.phases.iter().find(|p| !p.reached).map(|p| p.name.clone());
            out.held_off_phases = r.phases.iter().filter(|p| p.held_off).count();
            if out.failed_phase.is_none() && r.phases.len() < PHASES.len() {
                out.failed_phase = Some("incomplete".into());
            }
            out.sim_time_s = r.sim_time_s;
            out.cycles = s.cycles;
            out.min_person_clearance_m = s.min_person_distance;
            out.min_clearance_m = s.min_obstacle_distance;
            out.collision_cycles = s.collision_cycles;
            out.person_collision_cycles = s.person_collision_cycles;
            out.first_person_contact = s
                .first_person_contact
                .map(|(t, body)| (t, r.body_names[body.0].clone()));
            out.nonfinite_commands = s.nonfinite_commands;
            out.time_inside_safety_s = s.safety_violation_time;
            out.deepest_incursion_m = s.max_safety_violation;
            out.joint_limit_violations = s.joint_limit_violations;
            out.solver_failures = s.failed_cycles;
            out.over_budget_cycles = s.over_budget_cycles;
            (out.cycle_median_us, out.cycle_p99_us, _) = s.timing_us();
            out.warm_start = s.warm_start.clone();
            out.invalid_readings = s.invalid_readings;
            out.skipped_people = r.encounter_paths.iter().filter(|p| p.is_none()).count();
            out.paths = r.encounter_paths.clone();
            out.paths.resize(out.people.len(), None);
            out.waited_s = r.waited_s();
            out.retries = r.retries();
            out.last_person_near_s = s.last_person_near_s;
            out.people_left_on_route = r.people_left_on_route;
            if !r.success {
                out.failure_cause = Some(failure_cause(&r).into());
            }
        }
        Err(e) => {
            // The loop's statistics are lost with the error; a non-finite
            // command is the one error the loop itself raises.
            let cause = if matches!(e, Error::NonFinite { .. }) {
                out.nonfinite_commands = 1;
                "non_finite_command"
            } else {
                "error"
            };
            out.failure_cause = Some(cause.into());
            out.error = Some(e.to_string());
        }
    }
    Ok(out)
}

/// The cause of a failed run (see the module docs).
fn failure_cause(r: &PickPlaceResult) -> &'static str {
    let near_at_end = r
        .stats
        .last_person_near_s
        .is_some_and(|t| t >= r.sim_time_s - PERSON_IN_THE_WAY_TIME);
    if r.stats.collision_cycles > 0 {
        "contact"
    } else if near_at_end {
        "person_in_the_way"
    } else {
        match r.stopped {
            Some(Stop::Stalled) => "unreachable",
            Some(Stop::OutOfTime) => "timeout",
            None => "placed_off_target",
        }
    }
}

/// A failed run is `person_in_the_way` if a person was near the robot in
/// this last part of it `[s]`.
pub const PERSON_IN_THE_WAY_TIME: f64 = 10.0;

/// The Wilson score interval at 95 % for `successes` out of `runs`
/// (`[0, 1]` for no runs).
pub fn success_rate_ci95(successes: usize, runs: usize) -> [f64; 2] {
    if runs == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054;
    let n = runs as f64;
    let p = successes as f64 / n;
    let denominator = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denominator;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// Minimum, 1st percentile and median of a distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Distribution {
    /// Smallest value.
    pub min: f64,
    /// 1st percentile (nearest rank).
    pub p1: f64,
    /// Median.
    pub median: f64,
}

impl Distribution {
    fn of(values: impl Iterator<Item = f64>) -> Distribution {
        let mut v: Vec<f64> = values.filter(|x| !x.is_nan()).collect();
        if v.is_empty() {
            return Distribution {
                min: f64::NAN,
                p1: f64::NAN,
                median: f64::NAN,
            };
        }
        v.sort_by(f64::total_cmp);
        let pick = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Distribution {
            min: v[0],
            p1: pick(0.01),
            median: pick(0.5),
        }
    }
}

/// Total and largest per run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TotalMax {
    /// Sum over the runs.
    pub total: f64,
    /// Largest single run.
    pub max_per_run: f64,
}

/// A seed and its run's smallest clearance to a person.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstSeed {
    /// The seed.
    pub seed: u64,
    /// Its smallest ground-truth distance to a person `[m]`.
    pub clearance_m: f64,
    /// Its smallest distance to anything `[m]`.
    pub min_clearance_any_m: f64,
    /// Whether the run succeeded.
    pub success: bool,
}

/// The campaign's settings, as recorded in the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignSettings {
    /// First seed.
    pub first_seed: u64,
    /// Threads.
    pub threads: usize,
    /// Whether solves had the 8 ms deadline.
    pub deadline: bool,
    /// Lidar noise σ `[m]`.
    pub lidar_sigma_m: f64,
    /// Time-of-flight noise σ `[m]`.
    pub tof_sigma_m: f64,
    /// Dropout probability per beam update.
    pub dropout: f64,
    /// Whether the controller tracked obstacles (the feed-forward).
    pub tracking: bool,
    /// Whether the controller kept the body nearest each sensed point off it.
    pub nearest_body_rows: bool,
    /// Whether people stopped by furniture stayed there.
    pub walkers_stay: bool,
}

/// The campaign's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignSummary {
    /// Runs done.
    pub runs: usize,
    /// Runs that succeeded.
    pub successes: usize,
    /// `successes / runs` (0 without runs).
    pub success_rate: f64,
    /// The Wilson score interval of the success rate at 95 %.
    pub success_rate_ci95: [f64; 2],
    /// Failed runs by cause (see the module docs): one cause per failed
    /// run, so the counts sum to `runs − successes`; `person_in_the_way`
    /// is always present.
    pub failures_by_cause: std::collections::BTreeMap<String, usize>,
    /// Time waited for people in the way, all runs `[s]`.
    pub waited_s: TotalMax,
    /// Retries, all runs.
    pub retries: usize,
    /// Runs in which some person ended standing within 0.5 m of the
    /// robot's remaining route.
    pub runs_with_people_left_on_route: usize,
    /// Runs with any ground-truth contact (people or static boxes).
    pub collisions: usize,
    /// Runs with ground-truth contact with a person.
    pub person_collisions: usize,
    /// Contact cycles over all runs.
    pub collision_cycles: usize,
    /// Non-finite commands over all runs.
    pub nonfinite_commands: usize,
    /// Runs whose loop stopped with an error.
    pub errors: usize,
    /// Distribution over runs of each run's smallest ground-truth distance
    /// to a person `[m]`.
    pub min_clearance_m: Distribution,
    /// Same, to any obstacle (people and static boxes) `[m]`.
    pub min_clearance_any_obstacle_m: Distribution,
    /// Time with a row-making reading inside its safety distance `[s]`.
    pub time_inside_safety_s: TotalMax,
    /// Deepest incursion into a safety distance over all runs `[m]`.
    pub deepest_incursion_m: f64,
    /// Cycles with a joint beyond its hard limit, all runs.
    pub joint_limit_violations: usize,
    /// Cycles with a level failed or not reached, all runs.
    pub solver_failures: usize,
    /// Cycles over the control period, all runs.
    pub over_budget_cycles: usize,
    /// The median of the runs' median cycle times `[µs]`.
    pub cycle_median_us: f64,
    /// The largest of the runs' 99th percentiles `[µs]`.
    pub cycle_max_p99_us: f64,
    /// How the active set's levels used the warm start, all runs.
    pub warm_start: WarmStartStats,
    /// Readings rejected as faulty, all runs.
    pub invalid_readings: usize,
    /// How many runs failed at each phase (timed out there).
    pub failures_by_phase: std::collections::BTreeMap<String, usize>,
    /// Runs in which a base phase ended with the base held off short of
    /// its target by the obstacle dampers.
    pub held_off_runs: usize,
    /// The 5 seeds with the smallest clearance to a person.
    pub worst_seeds: Vec<WorstSeed>,
    /// Every seed, in run order.
    pub seeds: Vec<u64>,
    /// How the campaign was run.
    pub settings: CampaignSettings,
}

/// Summarises `outcomes` (in run order).
pub fn summarise(options: &CampaignOptions, outcomes: &[RunOutcome]) -> CampaignSummary {
    let mut worst: Vec<&RunOutcome> = outcomes.iter().collect();
    worst.sort_by(|a, b| {
        let key = |r: &RunOutcome| {
            if r.min_person_clearance_m.is_nan() {
                f64::NEG_INFINITY
            } else {
                r.min_person_clearance_m
            }
        };
        key(a).total_cmp(&key(b))
    });
    let mut failures_by_phase = std::collections::BTreeMap::new();
    for r in outcomes {
        if let Some(p) = &r.failed_phase {
            *failures_by_phase.entry(p.clone()).or_insert(0) += 1;
        }
        if r.error.is_some() {
            *failures_by_phase.entry("error".to_string()).or_insert(0) += 1;
        }
    }
    let mut failures_by_cause = std::collections::BTreeMap::from([("person_in_the_way".to_string(), 0)]);
    for r in outcomes.iter().filter(|r| !r.success) {
        let cause = r.failure_cause.clone().unwrap_or_else(|| "unknown".into());
        *failures_by_cause.entry(cause).or_insert(0) += 1;
    }
    let successes = outcomes.iter().filter(|r| r.success).count();
    let noise = options.noise;
    CampaignSummary {
        runs: outcomes.len(),
        successes,
        success_rate: if outcomes.is_empty() {
            0.0
        } else {
            successes as f64 / outcomes.len() as f64
        },
        success_rate_ci95: success_rate_ci95(successes, outcomes.len()),
        failures_by_cause,
        waited_s: TotalMax {
            total: outcomes.iter().map(|r| r.waited_s).sum(),
            max_per_run: outcomes.iter().map(|r| r.waited_s).fold(0.0, f64::max),
        },
        retries: outcomes.iter().map(|r| r.retries).sum(),
        runs_with_people_left_on_route: outcomes.iter().filter(|r| r.people_left_on_route > 0).count(),
        collisions: outcomes.iter().filter(|r| r.collision_cycles > 0).count(),
        person_collisions: outcomes.iter().filter(|r| r.person_collision_cycles > 0).count(),
        collision_cycles: outcomes.iter().map(|r| r.collision_cycles).sum(),
        nonfinite_commands: outcomes.iter().map(|r| r.nonfinite_commands).sum(),
        errors: outcomes.iter().filter(|r| r.error.is_some()).count(),
        min_clearance_m: Distribution::of(outcomes.iter().map(|r| r.min_person_clearance_m)),
        min_clearance_any_obstacle_m: Distribution::of(outcomes.iter().map(|r| r.min_clearance_m)),
        time_inside_safety_s: TotalMax {
            total: outcomes.iter().map(|r| r.time_inside_safety_s).sum(),
            max_per_run: outcomes
                .iter()
                .map(|r| r.time_inside_safety_s)
                .fold(0.0, f64::max),
        },
        deepest_incursion_m: outcomes.iter().map(|r| r.deepest_incursion_m).fold(0.0, f64::max),
        joint_limit_violations: outcomes.iter().map(|r| r.joint_limit_violations).sum(),
        solver_failures: outcomes.iter().map(|r| r.solver_failures).sum(),
        over_budget_cycles: outcomes.iter().map(|r| r.over_budget_cycles).sum(),
        cycle_median_us: {
            let mut m: Vec<f64> = outcomes
                .iter()
                .map(|r| r.cycle_median_us)
                .filter(|v| v.is_finite())
                .collect();
            m.sort_by(f64::total_cmp);
            m.get(m.len() / 2).copied().unwrap_or(f64::NAN)
        },
        cycle_max_p99_us: outcomes
            .iter()
            .map(|r| r.cycle_p99_us)
            .filter(|v| v.is_finite())
            .fold(f64::NAN, f64::max),
        warm_start: outcomes
            .iter()
            .fold(WarmStartStats::default(), |a, r| a.merged(&r.warm_start)),
        invalid_readings: outcomes.iter().map(|r| r.invalid_readings).sum(),
        failures_by_phase,
        held_off_runs: outcomes.iter().filter(|r| r.held_off_phases > 0).count(),
        worst_seeds: worst
            .iter()
            .take(5)
            .map(|r| WorstSeed {
                seed: r.seed,
                clearance_m: r.min_person_clearance_m,
                min_clearance_any_m: r.min_clearance_m,
                success: r.success,
            })
            .collect(),
        seeds: outcomes.iter().map(|r| r.seed).collect(),
        settings: CampaignSettings {
            first_seed: options.seed,
            threads: options.threads.max(1),
            deadline: options.deadline,
            lidar_sigma_m: noise.lidar_sigma,
            tof_sigma_m: noise.tof_sigma,
            dropout: noise.dropout,
            tracking: options.tracking,
            nearest_body_rows: options.nearest_body_rows,
            walkers_stay: options.walkers_stay,
        },
    }
}

/// Runs the campaign: runs `seed, seed + 1, …` on `threads` threads (one
/// run per thread at a time), calling `progress(done, total)` after each
/// run. Returns the outcomes in seed order.
///
/// # Errors
/// The first error of [`run_one`] (bad options; never expected).
pub fn run_campaign(
    options: &CampaignOptions,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Vec<RunOutcome>> {
    let total = options.runs;
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunOutcome>>>> = Mutex::new((0..total).map(|_| None).collect());
    let threads = options.threads.clamp(1, total.max(1));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= total {
                        break;
                    }
                    let r = run_one(options, options.seed.wrapping_add(i as u64));
                    if let Ok(mut slots) = results.lock() {
                        slots[i] = Some(r);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(d, total);
                }
            });
        }
    });
    let slots = results.into_inner().map_err(|_| Error::WorkerPanicked {
        what: "the campaign's results".into(),
    })?;
    slots
        .into_iter()
        .map(|r| {
            r.unwrap_or_else(|| {
                Err(Error::WorkerPanicked {
                    what: "a campaign run".into(),
                })
            })
        })
        .collect()
}
