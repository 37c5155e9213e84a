//! The head-on sweep: the walking speed above which a damper can no longer
//! keep a person off the standing robot (`docs/DESIGN.md#head-on`).

use serde::Serialize;

use crate::constraints::Tracking;
use crate::error::Result;
use crate::robots::yumi_ridgeback::{CHASSIS_BOX, ControllerParams, home_q, home_tool_poses_in_body};
use crate::sim::{Person, SensorNoise, Walk, World};

use super::simulation::{Side, Simulation};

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
            let truth = crate::sim::ground_truth(
                d.config(),
                d.controller().shapes(),
                d.world(),
                &Default::default(),
            );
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
