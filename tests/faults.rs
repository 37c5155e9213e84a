//! Faults: bad sensor readings, a sensor that stops updating, noise and
//! dropouts, a bad joint state, a start inside a safety distance, a solve
//! out of time, and bad input to the parsers and builders. Each fault has a
//! test named `fault_…`; the measured figures are printed (`--nocapture`).

use proptest::prelude::*;

use taskstack::Error;
use taskstack::constraints::{DEFAULT_DROPOUT_HOLD, RobotShapes, SelfCollision};
use taskstack::geometry::Cuboid;
use taskstack::kinematics::UrdfChain;
use taskstack::robots::yumi_ridgeback::{
    self, Controller, ControllerParams, FOREARM_SAFETY, TOF_PERIOD, URDF, home_q, home_tool_poses_in_body,
    model as yumi_model, soft_limits,
};
use taskstack::scenarios::{
    PickPlaceOptions, PickPlaceScene, Side, Simulation, campaign_noise, run_pick_place,
};
use taskstack::sensors::{Readings, SensorKind, SensorSuite};
use taskstack::sim::{SensorNoise, World};
use taskstack::spatial::{Mat3, Pose, Quat, Vec3};
use taskstack::stack::{LevelStatus, Method, Problem, Rows, SolveOptions, Stack};
use taskstack::tasks::PoseTask;

const DT: f64 = 0.008;

fn params() -> ControllerParams {
    ControllerParams {
        deadline: None,
        ..Default::default()
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A rotation whose z axis is the unit `z`.
fn looking_along(z: Vec3) -> Mat3 {
    let helper = if z.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let x = helper.cross(z).try_normalize().unwrap();
    Mat3::from_cols(x, z.cross(x), z)
}

/// A simulation at the home pose in `world`, holding the arms (local tasks) and
/// the base (base task) where they are, no noise.
fn holding_simulation(world: World) -> Simulation {
    let model = yumi_model().unwrap();
    let q0 = home_q(&model, [0.0; 3]);
    let mut d = Simulation::new(params(), world, q0, SensorNoise::default(), false).unwrap();
    let (body_l, body_r) = home_tool_poses_in_body();
    let base_from_body = d.controller().base_from_body();
    d.local(Side::Left, base_from_body * body_l).unwrap();
    d.local(Side::Right, base_from_body * body_r).unwrap();
    d.base([0.0; 3]).unwrap();
    d
}

/// The right forearm's sensor looking most nearly along −y (outward, away
/// from the torso): its index in the suite, its beam, the beam's origin and
/// direction in `{w}` at the home pose.
fn right_forearm_sensor(d: &Simulation) -> (usize, usize, Vec3, Vec3) {
    let suite = d.controller().sensors();
    (1..=4)
        .map(|k| {
            let s = suite.sensor(&format!("f{k}_r")).unwrap();
            let b = suite.sensors[s].beams.start;
            let beam = &suite.beams[b];
            let pose = d.config().world_from(beam.frame).unwrap();
            (
                s,
                b,
                pose.transform_point(beam.origin),
                pose.transform_vector(beam.direction),
            )
        })
        .min_by(|a, b| a.3.y.total_cmp(&b.3.y))
        .unwrap()
}

/// Rows the proximity constraint makes at the home pose in an empty world.
///
/// Not zero: some arm sensors' cones see the robot's own bodies (the torso,
/// the chassis, the other links of their arm) with an off-axis ray, and the
/// self-measurement filter, which places the hit on the beam's axis, finds
/// it a few centimetres off the body and keeps it (7 rows at the home pose;
/// with single-ray beams they are all recognised as self hits). The fault
/// tests count rows on top of these.
fn empty_world_rows() -> usize {
    let mut d = holding_simulation(World::new());
    d.step(0).unwrap();
    d.controller()
        .stack()
        .get(d.controller().handles().proximity)
        .stats()
        .rows
}

/// A 0.16 × 0.16 × 0.10 m box whose near face is `gap` from `origin` across
/// the beam direction `dir`.
fn box_ahead(origin: Vec3, dir: Vec3, gap: f64) -> Cuboid {
    let half = Vec3::new(0.08, 0.08, 0.05);
    Cuboid::new(Pose::new(looking_along(dir), origin + dir * (gap + half.z)), half).unwrap()
}

// ---------------------------------------------------------------------------
// Faulty readings.
// ---------------------------------------------------------------------------

/// NaN, −∞ and negative readings are rejected and counted as invalid; +∞
/// and readings at or beyond the beam's range count as nothing seen; none
/// of them makes a row, and the cycle goes on with a finite command.
#[test]
fn fault_invalid_readings_are_rejected_and_counted() {
    let mut c = Controller::new(params()).unwrap();
    let q = home_q(c.model(), [0.0; 3]);
    let suite = c.sensors().clone();
    let beams = suite.beam_count();
    let tof = |name: &str| suite.sensors[suite.sensor(name).unwrap()].beams.start;
    let lidar = suite.sensors[suite.sensor("lidar_front").unwrap()].beams.start + 540;
    let mut readings = Readings::empty(beams);
    let bad = [
        (tof("f1_r"), f64::NAN),
        (tof("f2_r"), f64::NEG_INFINITY),
        (tof("f5_r"), -0.05),
        (tof("f1_l"), f64::INFINITY),
        (tof("f2_l"), suite.beams[tof("f2_l")].range + 0.5),
        (lidar, f64::NAN),
        (lidar + 1, -1.0),
        (lidar + 2, 1e9),
    ];
    for (b, v) in bad {
        readings.distances[b] = v;
    }
    // A task that moves the arm, so that the command is not trivially zero.
    let h = c.handles();
    let tcp = c.frames().tcp_r;
    let here = c.configure(&q).unwrap().world_from(tcp).unwrap();
    let target = Pose::new(here.rotation, here.translation + Vec3::new(0.05, 0.0, 0.05));
    c.stack_mut().get_mut(h.global_r).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.global_r, true);
    let report = c.step(&q, &readings).unwrap();
    let p = report.proximity;
    println!("faulty readings: {p:?}");
    assert_eq!(p.invalid, 5, "NaN ×2, −∞, two negatives");
    assert_eq!(p.nothing_seen, beams - 5);
    assert_eq!(p.rows, 0);
    assert!(finite(&report.solution.qdot));
    assert!(report.solution.qdot.iter().any(|v| v.abs() > 1e-6));
    assert!(report.solution.complete);

    // The same faults injected into the simulated sensors of a running loop:
    // every cycle counts them, adds no row, and the loop goes on.
    let baseline = empty_world_rows();
    let mut d = holding_simulation(World::new());
    for (b, v) in bad {
        d.sensing_mut().force_beam(b, Some(v)).unwrap();
    }
    let cycles = 50;
    for _ in 0..cycles {
        d.step(0).unwrap();
    }
    let stats = d
        .controller()
        .stack()
        .get(d.controller().handles().proximity)
        .stats();
    assert_eq!(stats.invalid, 5);
    assert_eq!(stats.rows, baseline, "{stats:?}");
    assert_eq!(d.stats().invalid_readings, 5 * cycles);
    assert_eq!(d.stats().nonfinite_commands, 0);
    assert_eq!(d.stats().collision_cycles, 0);
}

/// A sensor that stops updating (`SensorSim::freeze`): its readings are
/// held and their age grows past three periods while the other sensors
/// keep updating.
///
/// The controller's reaction (documented in `ControllerParams`): a sensor
/// older than three of its periods is stale; its last reading is used as
/// current (a held near reading keeps its damper row; a held "nothing seen"
/// stays blind), and while any sensor is stale every speed limit is scaled
/// by `stale_speed_scale` (0.25): the cycle report counts the stale sensors
/// and the robot slows.
#[test]
fn fault_frozen_sensor_keeps_its_held_reading() {
    let mut world = World::new();
    let probe = holding_simulation(World::new());
    let (sensor, beam, origin, dir) = right_forearm_sensor(&probe);
    drop(probe);
    let baseline = empty_world_rows();
    let near = world.add_object("near", box_ahead(origin, dir, 0.30));
    let mut d = holding_simulation(world);
    let px = d.controller().handles().proximity;
    d.step(0).unwrap();
    let seen = d.sensing_mut().readings().distances[beam];
    assert!((seen - 0.30).abs() < 0.02, "{seen}");
    d.sensing_mut().freeze(sensor, true).unwrap();
    // The object leaves; the frozen sensor still reads it.
    d.world_mut().set_object_present(near, false);
    // Once the other sensors have updated (one period), only the frozen
    // one still sees the object: one row on top of the empty world's.
    let mut rows_from_frozen = 0;
    let steps = (4.0 * TOF_PERIOD / DT).ceil() as usize + 1;
    let settle = (TOF_PERIOD / DT).ceil() as usize + 1;
    for k in 0..steps {
        d.step(0).unwrap();
        let s = d.controller().stack().get(px).stats();
        if k >= settle {
            assert_eq!(s.rows, baseline + 1, "cycle {k}: {s:?}");
            rows_from_frozen += 1;
        }
    }
    let r = d.sensing_mut().readings().clone();
    let other = d.controller().sensors().sensor("f5_r").unwrap();
    let other_beam = d.controller().sensors().sensors[other].beams.start;
    println!(
        "frozen: reading {:.4} m held, age {:.3} s (others {:.3} s); a row from it in {rows_from_frozen}/{steps} cycles",
        r.distances[beam], r.age[beam], r.age[other_beam]
    );
    assert_eq!(r.distances[beam], seen, "held");
    assert!(r.age[beam] > 3.0 * TOF_PERIOD, "{}", r.age[beam]);
    assert!(r.age[other_beam] < TOF_PERIOD + 1e-9);
    assert_eq!(
        rows_from_frozen,
        steps - settle,
        "the stale reading is used every cycle"
    );
    // It was reported stale, and the speed limits were slowed meanwhile.
    assert!(d.stats().stale_cycles > 0, "no stale cycle reported");
    let q = d.q().to_vec();
    let mut readings = d.sensing_mut().readings().clone();
    let report = d.controller_mut().step(&q, &readings).unwrap();
    assert!(report.stale_sensors >= 1);
    let limits = d.controller().model().joint_limits().to_vec();
    let scale = d.controller().params().stale_speed_scale;
    for (j, v) in report.solution.qdot.iter().enumerate().take(14) {
        assert!(v.abs() <= scale * limits[j].velocity + 1e-6, "joint {j}: {v}");
    }
    readings.age.iter_mut().for_each(|a| *a = 0.0);
    assert_eq!(d.controller_mut().step(&q, &readings).unwrap().stale_sensors, 0);

    // Frozen on "nothing seen", the sensor is blind to an object that comes
    // inside its safety distance: no row. (It reads nothing seen for longer
    // than the dropout hold first: the step above took its held hit as
    // fresh, and nothing seen just after a hit is held.)
    d.sensing_mut().freeze(sensor, false).unwrap();
    for _ in 0..((DEFAULT_DROPOUT_HOLD + 2.0 * TOF_PERIOD) / DT).ceil() as usize {
        d.step(0).unwrap();
    }
    assert!(d.sensing_mut().readings().distances[beam].is_infinite());
    d.sensing_mut().freeze(sensor, true).unwrap();
    let origin = d
        .config()
        .world_from(d.controller().sensors().beams[beam].frame)
        .unwrap()
        .transform_point(d.controller().sensors().beams[beam].origin);
    d.world_mut()
        .set_object_pose(near, box_ahead(origin, dir, 0.10).frame_from_box);
    d.world_mut().set_object_present(near, true);
    let mut rows = 0;
    for k in 0..steps {
        d.step(0).unwrap();
        let s = d.controller().stack().get(px).stats();
        // Only what the empty world gives: the object adds no row.
        assert_eq!(s.rows, baseline, "cycle {k}: {s:?}");
        rows = rows.max(s.rows);
    }
    let r = d.sensing_mut().readings();
    println!(
        "frozen on nothing seen: reads {} with the object 0.10 m ahead, age {:.3} s; at most {rows} rows ({baseline} in the empty world)",
        r.distances[beam], r.age[beam]
    );
    assert!(r.distances[beam].is_infinite());
    // Thawed, the sensor reads the object within a period, and its row is
    // there: the object was in its view all along.
    d.sensing_mut().freeze(sensor, false).unwrap();
    for _ in 0..settle {
        d.step(0).unwrap();
    }
    let seen = d.sensing_mut().readings().distances[beam];
    assert!((seen - 0.10).abs() < 0.02, "thawed, it reads {seen}");
    let s = d.controller().stack().get(px).stats();
    assert_eq!(s.rows, baseline + 1, "thawed: {s:?}");
}

/// Sensor noise (lidar σ 0.04 m, ToF σ 1 mm) and 1 % dropouts on the whole
/// pick-and-place with its two scripted people: no contact, every command
/// finite, no reading rejected as faulty (a dropout reads +∞: nothing seen).
///
/// Found on the way: with the lidar noise the approach phase does not reach
/// its 1 cm tolerance — the front lidar's several hundred noisy readings of
/// the pick table each make a damper, the lowest of them (about 3 σ short)
/// holds the base back several centimetres, and the phase times out after 30 s (with
/// dropouts alone, or without noise, the run succeeds). The test asserts
/// safety only, and prints the phases.
#[test]
fn fault_noise_and_dropouts_keep_the_run_safe() {
    let options = PickPlaceOptions {
        params: params(),
        noise: campaign_noise(7),
        ..Default::default()
    };
    let r = run_pick_place(&PickPlaceScene::default(), &options).unwrap();
    let s = r.summary();
    println!(
        "noisy run: success {}, phases {:?}, clearance {:?}",
        r.success,
        r.phases
            .iter()
            .map(|p| format!("{} {} {:.2}s", p.name, p.reached, p.end_s))
            .collect::<Vec<_>>(),
        s.clearance
    );
    assert!(r.stats.cycles > 0);
    assert_eq!(r.stats.collision_cycles, 0);
    assert!(r.stats.min_obstacle_distance > 0.0);
    assert_eq!(r.stats.nonfinite_commands, 0);
    assert_eq!(r.stats.invalid_readings, 0);
}

// ---------------------------------------------------------------------------
// Bad joint states.
// ---------------------------------------------------------------------------

/// A NaN (or infinite) joint position is an error of `Controller::step`,
/// not a command.
#[test]
fn fault_nan_joint_state_is_an_error() {
    let mut c = Controller::new(params()).unwrap();
    let readings = Readings::empty(c.sensors().beam_count());
    for bad in [f64::NAN, f64::INFINITY] {
        let mut q = home_q(c.model(), [0.0; 3]);
        q[9] = bad;
        let e = c.step(&q, &readings).unwrap_err();
        println!("q[9] = {bad}: {e}");
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
    }
    // A wrong length too.
    let q = vec![0.0; 5];
    assert!(c.step(&q, &readings).is_err());
    // The controller is still usable afterwards.
    let q = home_q(c.model(), [0.0; 3]);
    assert!(finite(&c.step(&q, &readings).unwrap().solution.qdot));
}

/// A joint that starts beyond its (hard) limit is driven back inside by the
/// joint-limit rows, without a jump: every cycle its speed stays within its
/// speed limit and within the damper's `ε_l (q_max − q)`, and it comes back
/// monotonically.
#[test]
fn fault_joint_outside_its_limits_returns_smoothly() {
    let mut c = Controller::new(params()).unwrap();
    let model = yumi_model().unwrap();
    let soft = soft_limits(&model);
    let hard = model.joint_limits().to_vec();
    let gain = c.params().limit_gain;
    let readings = Readings::empty(c.sensors().beam_count());
    // The right wrist's last joint (chain index 6, q index 13), 0.1 rad
    // beyond its hard upper limit.
    let j = 13;
    let mut q = home_q(c.model(), [0.0; 3]);
    q[j] = hard[j].upper + 0.1;
    let mut previous = q[j];
    let mut back_inside = None;
    let mut max_speed: f64 = 0.0;
    let steps = (4.0 / DT) as usize;
    for k in 0..steps {
        let r = c.step(&q, &readings).unwrap();
        let v = &r.solution.qdot;
        assert!(finite(v));
        assert!(r.solution.complete, "{:?}", r.solution.levels);
        for (i, (vi, l)) in v.iter().zip(&soft).enumerate() {
            assert!(vi.abs() <= l.velocity + 1e-9, "joint {i} at {vi} rad/s");
        }
        assert!(v[j] < 0.0, "cycle {k}: {}", v[j]);
        assert!(v[j] <= gain * (soft[j].upper - q[j]) + 1e-7);
        max_speed = max_speed.max(v[j].abs());
        for (qi, vi) in q.iter_mut().zip(v) {
            *qi += vi * DT;
        }
        assert!(q[j] < previous, "not monotone at cycle {k}");
        previous = q[j];
        if back_inside.is_none() && q[j] <= hard[j].upper {
            back_inside = Some((k + 1) as f64 * DT);
        }
    }
    println!(
        "joint {j}: from {:.4} (hard limit {:.4}, soft {:.4}) to {:.4} in 4 s, inside the hard limit after {:?} s, at most {max_speed:.4} rad/s",
        hard[j].upper + 0.1,
        hard[j].upper,
        soft[j].upper,
        q[j],
        back_inside
    );
    assert!(back_inside.is_some());
    assert_eq!(yumi_ridgeback::hard_limit_violations(&model, &q), 0);
    // No jump: the first command is the damper's, far below the speed limit.
    assert!(max_speed <= gain * (hard[j].upper + 0.1 - soft[j].upper) + 1e-9);
}

// ---------------------------------------------------------------------------
// Starting inside a safety distance.
// ---------------------------------------------------------------------------

/// A box 0.05 m from a forearm sensor (safety distance 0.15 m) at the
/// start: the damper's bound is positive (the arm must move away), the
/// robot does, and the reading grows back to about the safety distance;
/// nothing freezes or fails.
#[test]
fn fault_start_inside_safety_distance_moves_away() {
    let probe = holding_simulation(World::new());
    let (_, beam, origin, dir) = right_forearm_sensor(&probe);
    drop(probe);
    let mut world = World::new();
    world.add_box("close", box_ahead(origin, dir, 0.05));
    let mut d = holding_simulation(world);
    let px = d.controller().handles().proximity;
    let gain = d.controller().params().proximity_gain;
    d.step(0).unwrap();
    let first = d.sensing_mut().readings().distances[beam];
    let s = d.controller().stack().get(px).stats();
    let bound = -gain * s.min_margin;
    println!(
        "start: reading {first:.4} m, margin {:.4} m, bound {bound:.4} m/s",
        s.min_margin
    );
    assert!((first - 0.05).abs() < 0.01, "{first}");
    assert!(s.rows >= 1);
    assert!(bound > 0.0, "{s:?}");
    let mut last = first;
    let steps = (3.0 / DT) as usize;
    for _ in 0..steps {
        d.step(0).unwrap();
        last = d.sensing_mut().readings().distances[beam];
    }
    let (min_truth, collisions) = (d.stats().min_obstacle_distance, d.stats().collision_cycles);
    println!(
        "after 3 s: reading {last:.4} m (safety distance {FOREARM_SAFETY}), ground-truth clearance at least {min_truth:.4} m, failed cycles {}",
        d.stats().failed_cycles
    );
    assert!(last.is_finite() && last > first + 0.05, "{last}");
    assert!(last >= FOREARM_SAFETY - 0.02, "{last}");
    assert_eq!(collisions, 0);
    assert_eq!(d.stats().nonfinite_commands, 0);
    assert_eq!(d.stats().failed_cycles, 0);
}

// ---------------------------------------------------------------------------
// Out of time.
// ---------------------------------------------------------------------------

/// A solve with a zero deadline reaches no level: every level is reported
/// `NotReached`, the command is finite (zero: the robot stops); a Clarabel
/// solve whose first level fails (one iteration allowed) also returns zero.
#[test]
fn fault_stack_out_of_time_stops_the_robot() {
    let mut c = Controller::new(ControllerParams {
        deadline: Some(0.0),
        ..Default::default()
    })
    .unwrap();
    let q = home_q(c.model(), [0.0; 3]);
    let h = c.handles();
    let tcp = c.frames().tcp_r;
    let here = c.configure(&q).unwrap().world_from(tcp).unwrap();
    let target = Pose::new(here.rotation, here.translation + Vec3::new(0.05, 0.0, 0.05));
    c.stack_mut().get_mut(h.global_r).set_target(target).unwrap();
    c.stack_mut().set_enabled(h.global_r, true);
    let readings = Readings::empty(c.sensors().beam_count());
    let r = c.step(&q, &readings).unwrap();
    println!(
        "zero deadline: {:?}",
        r.solution
            .levels
            .iter()
            .map(|l| (l.name.as_str(), l.status))
            .collect::<Vec<_>>()
    );
    assert!(!r.solution.complete);
    assert!(
        r.solution
            .levels
            .iter()
            .all(|l| l.status == LevelStatus::NotReached)
    );
    assert!(r.solution.qdot.iter().all(|v| *v == 0.0));

    // The first level fails.
    let p = Problem::from_json(
        r#"{"n": 3, "levels": [
            {"name": "first", "rows": [{"a": [1, 2, 0], "lo": 1.0, "hi": 1.0},
                                       {"a": [0, 1, 1], "lo": 3.0, "hi": null},
                                       {"a": [1, 0, -1], "lo": null, "hi": -2.0}]},
            {"name": "second", "rows": [{"a": [1, 1, 1], "lo": 0.5, "hi": 0.5}]}]}"#,
    )
    .unwrap();
    let options = SolveOptions {
        max_iterations: 1,
        ..SolveOptions::default().with_method(Method::Clarabel)
    };
    let s = p.solve(&options).unwrap();
    println!(
        "first level cut at one iteration: {:?}, q̇ {:?}",
        s.levels.iter().map(|l| l.status).collect::<Vec<_>>(),
        s.qdot
    );
    assert_eq!(s.levels[0].status, LevelStatus::Failed);
    assert_eq!(s.levels[1].status, LevelStatus::NotReached);
    assert!(!s.complete);
    assert!(s.qdot.iter().all(|v| *v == 0.0));
}

// ---------------------------------------------------------------------------
// Bad input.
// ---------------------------------------------------------------------------

/// Ways to damage a text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Cut it at a fraction of its length.
    Truncate(f64),
    /// Remove `len` bytes at a fraction.
    Delete(f64, usize),
    /// Insert a string at a fraction.
    Insert(f64, String),
    /// Replace the next number after a fraction by a string.
    Number(f64, String),
    /// Copy up to `len` bytes from one fraction to another.
    Duplicate(f64, f64, usize),
}

fn nasty_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e400".to_string()),
        Just("-1e308".to_string()),
        Just("".to_string()),
        Just("0 0 0 0".to_string()),
        Just("-0".to_string()),
        Just("1e-320".to_string()),
        Just("x".to_string()),
        Just("\"1\"".to_string()),
        Just("null".to_string()),
        Just("18446744073709551616".to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = 0.0..1.0f64;
    prop_oneof![
        at.clone().prop_map(Mutation::Truncate),
        (at.clone(), 1..200usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (
            at.clone(),
            prop_oneof![
                Just("<".to_string()),
                Just("/>".to_string()),
                Just("<joint name=\"x\" type=\"revolute\">".to_string()),
                Just("<link name=\"yumi_body\"/>".to_string()),
                Just("\"".to_string()),
                Just("]}".to_string()),
                Just("{\"a\": [".to_string()),
                "\\PC{0,20}",
            ]
        )
            .prop_map(|(a, s)| Mutation::Insert(a, s)),
        (at.clone(), nasty_number()).prop_map(|(a, s)| Mutation::Number(a, s)),
        (at.clone(), at, 1..100usize).prop_map(|(a, b, n)| Mutation::Duplicate(a, b, n)),
    ]
}

/// The byte index at fraction `f` of `s`, moved back to a char boundary.
fn index(s: &str, f: f64) -> usize {
    let mut i = ((s.len() as f64) * f) as usize;
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i.min(s.len())
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut s = text.to_string();
    for m in mutations {
        match m {
            Mutation::Truncate(f) => {
                let i = index(&s, *f);
                s.truncate(i);
            }
            Mutation::Delete(f, n) => {
                let i = index(&s, *f);
                let mut j = (i + n).min(s.len());
                while !s.is_char_boundary(j) {
                    j -= 1;
                }
                s.replace_range(i..j, "");
            }
            Mutation::Insert(f, t) => {
                let i = index(&s, *f);
                s.insert_str(i, t);
            }
            Mutation::Number(f, t) => {
                let i = index(&s, *f);
                if let Some(start) = s[i..].find(|c: char| c.is_ascii_digit()).map(|k| k + i) {
                    let end = s[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(s.len(), |k| k + start);
                    s.replace_range(start..end, t);
                }
            }
            Mutation::Duplicate(a, b, n) => {
                let i = index(&s, *a);
                let mut k = (i + n).min(s.len());
                while !s.is_char_boundary(k) {
                    k -= 1;
                }
                let piece = s[i..k].to_string();
                let j = index(&s, *b);
                s.insert_str(j, &piece);
            }
        }
    }
    s
}

fn urdf_chains(text: &str) {
    for (root, tip) in [
        (Some(yumi_ridgeback::BODY), yumi_ridgeback::TCP_R),
        (None, yumi_ridgeback::TCP_L),
        (Some("nope"), "yumi_link_7_r"),
    ] {
        if let Ok(chain) = UrdfChain::from_str(text, root, tip) {
            let _ = chain.link_count();
        }
    }
}

const PROBLEM: &str = r#"{"n": 3,
 "weights": [1.0, 1.0, 2.0],
 "levels": [
   {"name": "limits", "rows": [{"a": [1, 0, 0], "lo": -1.0, "hi": 1.0},
                               {"a": [0, 1, 0], "lo": -1.0, "hi": 1.0}]},
   {"name": "task",   "rows": [{"a": [1, 1, 0], "lo": 2.0, "hi": 2.0},
                               {"a": [0, 1, -1], "lo": null, "hi": 0.5}]}]}"#;

proptest! {
    // A fixed seed, so that a run is repeatable; other seeds are tried
    // by raising the cases or changing the seed.
    #![proptest_config(ProptestConfig {
        cases: 96,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xfa17_5eed),
        ..ProptestConfig::default()
    })]

    /// Mutated and truncated YuMi URDF text never panics the parser.
    #[test]
    fn fault_urdf_mutations_never_panic(mutations in prop::collection::vec(mutation(), 1..6)) {
        urdf_chains(&apply(URDF, &mutations));
    }

    /// Random strings, and random strings that start like a URDF.
    #[test]
    fn fault_urdf_random_text_never_panics(s in "\\PC{0,200}", tail in "[<>/=\" a-z_0-9.-]{0,300}") {
        urdf_chains(&s);
        urdf_chains(&format!("<?xml version=\"1.0\"?><robot name=\"r\">{tail}"));
    }

    /// Mutated problem JSON never panics the parser; what parses also
    /// solves to a finite q̇.
    #[test]
    fn fault_problem_json_mutations_never_panic(mutations in prop::collection::vec(mutation(), 1..5)) {
        let text = apply(PROBLEM, &mutations);
        if let Ok(p) = Problem::from_json(&text) {
            let s = p.solve(&SolveOptions::default()).unwrap();
            prop_assert!(finite(&s.qdot), "{text}: {:?}", s.qdot);
        }
    }
}

/// Builder misuse is an error, not a panic, and says what is wrong.
#[test]
fn fault_builder_misuse_is_an_error() {
    let model = taskstack::robots::yumi_ridgeback::model().unwrap();
    // A task on a frame that does not exist: the error lists the names.
    let e = model.frame("nope").unwrap_err();
    let text = e.to_string();
    println!("{text}");
    assert!(matches!(e, Error::UnknownFrame { .. }));
    assert!(text.contains("nope") && text.contains("yumi_"), "{text}");

    // A negative (or non-finite) gain.
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("tasks");
    let tcp = model.frame(yumi_ridgeback::TCP_R).unwrap();
    for gain in [-1.0, f64::NAN] {
        let e = stack
            .add_task(level, "bad gain", PoseTask::global(tcp, Pose::IDENTITY), gain)
            .expect_err("a bad gain is refused");
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    }
    assert!(
        stack
            .add_task(level, "fine", PoseTask::global(tcp, Pose::IDENTITY), 1.0)
            .is_ok()
    );

    // A negative safety distance.
    let (shapes, _) = yumi_ridgeback::robot_shapes(&model).unwrap();
    assert!(matches!(
        SelfCollision::new(shapes.clone(), vec![], 0.5, -0.01).err(),
        Some(Error::InvalidParameter { .. })
    ));
    assert!(SelfCollision::new(RobotShapes::new(), vec![], 0.5, 0.03).is_ok());
    let mut suite = SensorSuite::new();
    let e = suite
        .add_time_of_flight("bad", tcp, Pose::IDENTITY, 0.5, -0.1, 0.04)
        .unwrap_err();
    println!("{e}");
    assert!(matches!(e, Error::InvalidParameter { .. }));
    assert!(suite.sensors.is_empty());
    assert!(
        suite
            .add_time_of_flight("good", tcp, Pose::IDENTITY, 0.5, 0.1, 0.04)
            .is_ok()
    );
    assert_eq!(suite.sensors[0].kind, SensorKind::TimeOfFlight);

    // A row of the wrong length.
    let mut rows = Rows::new(3);
    let e = rows.push(&[1.0, 2.0], 0.0, 1.0).unwrap_err();
    assert!(
        matches!(
            e,
            Error::DimensionMismatch {
                expected: 3,
                got: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(rows.is_empty());
    assert!(rows.push(&[1.0, 2.0, 3.0], 0.0, 1.0).is_ok());
}

/// A level or a handle used on another stack than the one that made it is
/// refused, never taken for that stack's entry in the same place (two
/// stacks built alike have one there, of the same type).
#[test]
fn fault_a_level_or_handle_of_another_stack_is_refused() {
    let build = || {
        let mut stack: Stack<()> = Stack::new(2).unwrap();
        let level = stack.add_level("goal");
        let mut rows = Rows::new(2);
        rows.push_equality(&[1.0, 0.0], 1.0).unwrap();
        let handle = stack.add_rows(level, "x", rows).unwrap();
        (stack, level, handle)
    };
    let (mut a, level_a, handle_a) = build();
    let (mut b, _, handle_b) = build();
    let e = b.add_rows(level_a, "y", Rows::new(2)).unwrap_err();
    println!("{e}");
    assert!(matches!(e, Error::InvalidParameter { .. }) && e.to_string().contains("another stack"));
    let e = b.set_weight(handle_a, 2.0).unwrap_err();
    assert!(e.to_string().contains("another stack"), "{e}");
    assert_eq!(b.weight(handle_b), 1.0, "b's entry is untouched");
    for call in [
        Box::new(|b: &mut Stack<()>| {
            b.rows_mut(handle_a);
        }) as Box<dyn Fn(&mut Stack<()>)>,
        Box::new(|b: &mut Stack<()>| b.set_enabled(handle_a, false)),
        Box::new(|b: &mut Stack<()>| {
            b.get(handle_a);
        }),
    ] {
        let panic = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| call(&mut b))).unwrap_err();
        let text = panic.downcast_ref::<String>().cloned().unwrap_or_default();
        assert!(text.contains("made by another stack"), "{text}");
    }
    assert!(b.is_enabled(handle_b));
    // Each stack's own still work.
    a.rows_mut(handle_a).clear();
    assert!(a.rows_mut(handle_a).is_empty() && b.get(handle_b).len() == 1);
}

#[test]
fn fault_bad_targets_sizes_and_options_are_errors() {
    let model = taskstack::robots::yumi_ridgeback::model().unwrap();
    let config = model.configure(&home_q(&model, [0.0; 3])).unwrap();
    let tcp = model.frame(yumi_ridgeback::TCP_R).unwrap();
    let at = Vec3::new(0.5, -0.2, 0.9);
    // A target rotation that is not a rotation: zero, scaled, a reflection.
    let reflection = Mat3::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]);
    let scaled = Mat3::from_rows([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]);
    let zero = Mat3::from_rows([[0.0; 3]; 3]);
    // Quaternions that are not of unit norm, the zero one and a scalar
    // part alone among them, are not rotations either (not the identity).
    let quats = [
        Quat::new(0.0, 0.0, 0.0, 0.0),
        Quat::new(0.5, 0.0, 0.0, 0.0),
        Quat::new(1.0, 1.0, 0.0, 0.0),
    ];
    let from_quats = quats.map(|q| Pose::from_parts(at, q).rotation);
    // A stack over fewer variables than the model has: the entry is named.
    let mut short: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof() - 3).unwrap();
    let level = short.add_level("tasks");
    short
        .add_task(
            level,
            "tool",
            PoseTask::global(tcp, Pose::from_translation(at)),
            1.0,
        )
        .unwrap();
    let e = short.solve(&config, &SolveOptions::default()).unwrap_err();
    println!("{e}");
    assert!(
        matches!(e, Error::DimensionMismatch { .. }) && e.to_string().contains("entry `tool`"),
        "{e}"
    );
    for rotation in [zero, scaled, reflection].into_iter().chain(from_quats) {
        let bad = Pose::new(rotation, at);
        let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof()).unwrap();
        let level = stack.add_level("tasks");
        let h = stack
            .add_task(level, "tcp", PoseTask::global(tcp, bad), 1.0)
            .unwrap();
        let e = stack.solve(&config, &SolveOptions::default()).unwrap_err();
        println!("{e}");
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
        assert!(e.to_string().contains("pose task target"), "{e}");
        assert!(e.to_string().contains("entry `tcp` of level `tasks`"), "{e}");
        // A proper target then solves; a bad one is refused and not kept.
        let good = Pose::new(Mat3::from_rpy(0.1, -0.2, 0.3), at);
        stack.get_mut(h).set_target(good).unwrap();
        assert!(stack.solve(&config, &SolveOptions::default()).is_ok());
        assert!(matches!(
            stack.get_mut(h).set_target(bad),
            Err(Error::InvalidParameter { .. })
        ));
        assert_eq!(stack.get_mut(h).desired(), good);
    }
    // A rotation written to three decimals (0.5 rad about z) is a target;
    // the same checks hold for a relative pose and a reference generator.
    let four = Mat3::from_rows([[0.878, -0.479, 0.0], [0.479, 0.878, 0.0], [0.0, 0.0, 1.0]]);
    assert!(four.rotation_deviation() > 1e-5 && four.rotation_deviation() < 1e-3);
    assert!(Mat3::from_rpy(0.3, -1.2, 2.0).rotation_deviation() < 1e-14);
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("tasks");
    let h = stack
        .add_task(level, "tcp", PoseTask::global(tcp, Pose::new(four, at)), 1.0)
        .unwrap();
    assert!(stack.solve(&config, &SolveOptions::default()).is_ok());
    assert!(stack.get_mut(h).set_target(Pose::new(scaled, at)).is_err());
    let tcp_l = model.frame(yumi_ridgeback::TCP_L).unwrap();
    let mut relative = taskstack::tasks::RelativePoseTask::new(tcp_l, tcp, Pose::IDENTITY);
    assert!(matches!(
        relative.set_target(Pose::new(reflection, at)),
        Err(Error::InvalidParameter { .. })
    ));
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("relative");
    let bad_relative = taskstack::tasks::RelativePoseTask::new(tcp_l, tcp, Pose::new(zero, at));
    stack.add_task(level, "relative", bad_relative, 1.0).unwrap();
    let e = stack.solve(&config, &SolveOptions::default()).unwrap_err();
    assert!(e.to_string().contains("relative pose target"), "{e}");
    let params = taskstack::reference::ReferenceParams::default();
    assert!(taskstack::reference::ReferenceGenerator::new(Pose::new(scaled, at), params).is_err());
    let mut generator = taskstack::reference::ReferenceGenerator::new(Pose::new(four, at), params).unwrap();
    assert!(matches!(
        generator.set_target(Pose::new(reflection, at)),
        Err(Error::InvalidParameter { .. })
    ));
    // A stack over one variable more than the model has.
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof() + 1).unwrap();
    let level = stack.add_level("posture");
    let posture = taskstack::tasks::PostureTask::new(&model, &home_q(&model, [0.0; 3])).unwrap();
    stack.add_task(level, "posture", posture, 1.0).unwrap();
    let e = stack.solve(&config, &SolveOptions::default()).unwrap_err();
    println!("{e}");
    assert!(
        matches!(e, Error::DimensionMismatch { expected, got, .. } if expected == model.dof() && got == model.dof() + 1),
        "{e:?}"
    );
    // Options no solve can honour.
    let p = Problem::from_json(
        r#"{"n": 1, "levels": [{"name": "a", "rows": [{"a": [1.0], "lo": 1.0, "hi": 1.0}]}]}"#,
    )
    .unwrap();
    let bad_options = [
        SolveOptions {
            delta: f64::NAN,
            ..Default::default()
        },
        SolveOptions {
            delta: -1e-7,
            ..Default::default()
        },
        SolveOptions {
            max_iterations: 0,
            ..Default::default()
        },
    ];
    let mut stack: Stack<taskstack::kinematics::Configuration> = Stack::new(model.dof()).unwrap();
    let level = stack.add_level("tasks");
    stack
        .add_task(
            level,
            "tcp",
            PoseTask::global(tcp, Pose::new(Mat3::IDENTITY, at)),
            1.0,
        )
        .unwrap();
    for options in &bad_options {
        assert!(matches!(
            stack.solve(&config, options),
            Err(Error::InvalidParameter { .. })
        ));
        let e = p.solve(options).unwrap_err();
        println!("{e}");
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
        assert!(e.to_string().contains("SolveOptions"), "{e}");
    }
    assert!(p.solve(&SolveOptions::default()).is_ok());
}
