//! The safety campaign: the pick-and-place run many times with randomised
//! people walking past the robot's route, with sensor noise and dropouts,
//! judged on ground truth ([`run_campaign`]); and the head-on sweep that
//! finds the walking speed above which a damper can no longer keep a person
//! off the standing robot ([`run_sweep`], `docs/DESIGN.md#head-on`).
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
//!   sides does not appear (counted in [`RunOutcome::skipped_people`]).
//!
//! The robot does not stand still: it moves on during the 2–4 s, toward the
//! path or away from it, so the actual clearance is anything from a near
//! head-on encounter to nothing at all.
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
use crate::robots::yumi_ridgeback::{CHASSIS_BOX, ControllerParams, home_q, home_tool_poses_in_body};
use crate::sim::{Person, Rng, SensorNoise, Walk, World};

use super::pick_place::{Encounter, PHASES, PickPlaceOptions, PickPlaceScene, run_pick_place};
use super::simulation::{Side, Simulation};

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
    let count = 1 + (rng.next_u64() % 3) as usize;
    let mut people: Vec<Encounter> = (0..count)
        .map(|_| {
            let sign = |rng: &mut Rng| if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            let at_s = rng.range(0.0, 40.0);
            let speed_m_s = rng.range(0.3, 1.5);
            let lead_s = rng.range(2.0, 4.0);
            let heading_rad =
                sign(&mut rng) * std::f64::consts::FRAC_PI_2 + rng.range(-30.0, 30.0).to_radians();
            let side = sign(&mut rng);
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
                side,
                clearance_m,
                bends_rad,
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
    /// The first phase that failed (timed out), if any.
    pub failed_phase: Option<String>,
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
}

/// Runs the campaign's run with `seed`.
///
/// # Errors
/// Bad people or options (never expected); a run whose loop stops with an
/// error is an outcome with `error` set.
pub fn run_one(options: &CampaignOptions, seed: u64) -> Result<RunOutcome> {
    let people = campaign_people(seed);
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
        log: false,
        replay: options.replay,
        people: None,
        encounters: people.clone(),
    };
    let mut out = RunOutcome {
        seed,
        success: false,
        failed_phase: None,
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
        invalid_readings: 0,
        people,
        paths: Vec::new(),
        skipped_people: 0,
        replay: None,
    };
    match run_pick_place(&options.scene, &run) {
        Ok(mut r) => {
            out.replay = r.replay.take();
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
            out.invalid_readings = s.invalid_readings;
            out.skipped_people = r.encounter_paths.iter().filter(|p| p.is_none()).count();
            out.paths = r.encounter_paths.clone();
            out.paths.resize(out.people.len(), None);
        }
        Err(e) => {
            // The loop's statistics are lost with the error; a non-finite
            // command is the one error the loop itself raises.
            if matches!(e, Error::NonFinite { .. }) {
                out.nonfinite_commands = 1;
            }
            out.error = Some(e.to_string());
        }
    }
    Ok(out)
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
}

/// The campaign's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignSummary {
    /// Runs done.
    pub runs: usize,
    /// Runs that succeeded.
    pub successes: usize,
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
    let noise = options.noise;
    CampaignSummary {
        runs: outcomes.len(),
        successes: outcomes.iter().filter(|r| r.success).count(),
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

// ---------------------------------------------------------------------------
// The head-on sweep.
// ---------------------------------------------------------------------------

/// What a head-on walk aims at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepTarget {
    /// The base, from the front: along −x at y = 0, at the chassis's front
    /// face.
    BaseFront,
    /// The right arm, from the side: along +y from the robot's right, at the
    /// right forearm's `(x)`.
    RightArmSide,
}

/// One head-on trial.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepTrial {
    /// Walking speed `[m/s]`.
    pub speed_m_s: f64,
    /// Ground-truth contact happened.
    pub contact: bool,
    /// Time of the first contact `[s]`.
    pub contact_time_s: Option<f64>,
    /// The robot body nearest the person at the first contact.
    pub contact_body: Option<String>,
    /// Smallest ground-truth distance to the person `[m]`.
    pub min_clearance_m: f64,
    /// Deepest incursion into a safety distance `[m]`.
    pub deepest_incursion_m: f64,
    /// How far the base was pushed from its start `[m]`.
    pub base_displacement_m: f64,
    /// Simulated time `[s]`.
    pub sim_time_s: f64,
}

/// The sweep's result for one target.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepResult {
    /// The target.
    pub target: SweepTarget,
    /// With the moving-obstacle feed-forward (true) or the plain dampers.
    pub tracking: bool,
    /// The lowest speed that made contact `[m/s]` (`None`: none up to the
    /// highest speed tried).
    pub limit_speed_m_s: Option<f64>,
    /// The trials, slowest first.
    pub trials: Vec<SweepTrial>,
}

/// Gap between the person's surface and the target at the start `[m]`.
const SWEEP_START_GAP: f64 = 1.0;

/// One head-on trial, with the campaign's controller (`tracking`: the
/// moving-obstacle feed-forward and the nearest-body rows) or the paper's
/// plain dampers: the robot at the home pose at the origin, holding no
/// object, with tasks holding its arms (local tasks) and its base (the base
/// task at the origin) — the stack's lowest levels, so the dampers may push
/// it away; no noise, no deadline. The person starts
/// `SWEEP_START_GAP` (1 m) from the target and walks straight on through
/// it at `speed`, past the robot's start by `max(1, 4 s · speed)` m; the
/// trial ends at the first ground-truth contact or when the walk is done
/// (plus 0.5 s).
///
/// # Errors
/// Controller or loop errors (never expected).
pub fn sweep_trial(target: SweepTarget, speed: f64, tracking: bool) -> Result<SweepTrial> {
    let params = ControllerParams {
        deadline: None,
        tracking: tracking.then(Tracking::default),
        nearest_body_rows: tracking,
        ..Default::default()
    };
    let model = crate::robots::yumi_ridgeback::model()?;
    let q0 = home_q(&model, [0.0; 3]);
    let r = Person::DEFAULT_RADIUS;
    let mut d = Simulation::new(params, World::new(), q0, SensorNoise::default(), false)?;
    let forearm = d.controller().frames().links_r[4];
    let fp = d.config().world_from(forearm)?.translation;
    let (from, dir, through) = match target {
        SweepTarget::BaseFront => (
            [CHASSIS_BOX.1[0] + r + SWEEP_START_GAP, 0.0],
            [-1.0, 0.0],
            CHASSIS_BOX.1[0],
        ),
        SweepTarget::RightArmSide => {
            // From the nearer of the chassis side and the forearm.
            let side = CHASSIS_BOX.0[1].min(fp.y);
            ([fp.x, side - r - SWEEP_START_GAP], [0.0, 1.0], -side)
        }
    };
    let length = SWEEP_START_GAP + r + through + (4.0 * speed).max(1.0);
    let walk = Walk::new(
        vec![from, [from[0] + length * dir[0], from[1] + length * dir[1]]],
        vec![speed],
    )?;
    let id = d.world_mut().add_person("walker", Person::new(walk));
    d.world_mut().person_mut(id).start();
    let (body_l, body_r) = home_tool_poses_in_body();
    let base_from_body = d.controller().base_from_body();
    d.local(Side::Left, base_from_body * body_l)?;
    d.local(Side::Right, base_from_body * body_r)?;
    d.base([0.0; 3])?;
    let end = length / speed + 0.5;
    let mut contact_time = None;
    let mut contact_body = None;
    let mut displacement: f64 = 0.0;
    while d.time() < end {
        d.step(0)?;
        let b = d.base_pose();
        displacement = displacement.max(b[0].hypot(b[1]));
        if d.stats().person_collision_cycles > 0 {
            contact_time = Some(d.time());
            let truth = crate::sim::ground_truth(d.config(), d.controller().shapes(), d.world(), &[]);
            contact_body = truth.people[id.0].map(|c| d.controller().shapes().body(c.body).name.clone());
            break;
        }
    }
    Ok(SweepTrial {
        speed_m_s: speed,
        contact: contact_time.is_some(),
        contact_time_s: contact_time,
        contact_body,
        min_clearance_m: d.stats().min_person_distance,
        deepest_incursion_m: d.stats().max_safety_violation,
        base_displacement_m: displacement,
        sim_time_s: d.time(),
    })
}

/// The head-on sweep for `target`: speeds `step, 2·step, …` up to `max`
/// until the first contact, with or without `tracking`.
///
/// # Errors
/// As [`sweep_trial`].
pub fn run_sweep(target: SweepTarget, step: f64, max: f64, tracking: bool) -> Result<SweepResult> {
    let mut trials = Vec::new();
    let mut limit = None;
    let mut k = 1;
    loop {
        let speed = (k as f64 * step * 1000.0).round() / 1000.0;
        if speed > max + 1e-9 {
            break;
        }
        let t = sweep_trial(target, speed, tracking)?;
        let contact = t.contact;
        trials.push(t);
        if contact {
            limit = Some(speed);
            break;
        }
        k += 1;
    }
    Ok(SweepResult {
        target,
        tracking,
        limit_speed_m_s: limit,
        trials,
    })
}
