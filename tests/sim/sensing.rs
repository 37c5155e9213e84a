//! Simulated sensors on small hand-built suites: cones, self-bodies,
//! update schedules, faults and noise.

use taskstack::constraints::RobotShapes;
use taskstack::geometry::{Capsule, Shape};
use taskstack::kinematics::Model;
use taskstack::sensors::{SensorKind, SensorSuite};
use taskstack::sim::{Person, SensorNoise, SensorSim, TOF_HALF_ANGLE, Walk, World, ray_capsule};
use taskstack::spatial::{Mat3, Pose, Vec3};

use super::{aabb, aabb_shape, yumi_at_rest};

/// base_link is 0.026 m above the floor at q = 0.
const Z0: f64 = 0.026;
/// The lidar's +x beam (beam 0 is the time-of-flight sensor).
const AHEAD: usize = 1 + 45;

/// One time-of-flight sensor on the base at (0, 0, 1) looking +x, and one
/// lidar on the base at (0, 0, 0.5) scanning ±45° in 1° steps.
fn small_suite(model: &Model) -> SensorSuite {
    let base = model.base_frame();
    let mut suite = SensorSuite::new();
    let looking_x = Pose::new(Mat3::rot_y(std::f64::consts::FRAC_PI_2), Vec3::new(0.0, 0.0, 1.0));
    suite
        .add_time_of_flight("tof", base, looking_x, 0.5, 0.1, 0.040)
        .unwrap();
    let deg = 1f64.to_radians();
    let lidar = Pose::from_translation(Vec3::new(0.0, 0.0, 0.5));
    suite
        .add_lidar(
            "lidar",
            base,
            lidar,
            -45.0 * deg,
            deg,
            91,
            10.0,
            0.025,
            |_, _| 0.1,
            0.2,
        )
        .unwrap();
    suite
}

fn sim(suite: &SensorSuite, noise: SensorNoise) -> SensorSim {
    SensorSim::new(suite, vec![], noise).unwrap()
}

#[test]
fn a_time_of_flight_cone_reports_the_nearest_of_its_rays() {
    let (model, config) = yumi_at_rest();
    let suite = small_suite(&model);
    let mut world = World::new();
    // A wall 0.45 m ahead of the sensor, across the axis ray.
    world.add_box("wall", aabb([0.45, -1.0, 0.0], [0.6, 1.0, 2.0]));
    // A thin bar across y that only the upper ring ray (12.5° up) meets.
    let o = Vec3::new(0.0, 0.0, 1.0 + Z0);
    let up = Vec3::new(TOF_HALF_ANGLE.cos(), 0.0, TOF_HALF_ANGLE.sin());
    let c = o + up * 0.3;
    let bar = Capsule::new(c - Vec3::Y * 0.5, c + Vec3::Y * 0.5, 0.01).unwrap();
    world.add_box("bar_holder", aabb([5.0, 5.0, 0.0], [5.1, 5.1, 0.1]));
    let mut robot = RobotShapes::new();
    robot.add(
        "bar",
        model.base_frame(),
        Shape::Capsule(bar.transformed(&config.world_from_base().inverse())),
    );
    let expected = ray_capsule(o, up, &bar, 1.0).unwrap();
    assert!((expected - 0.29).abs() < 1e-3, "{expected}");
    let mut s = sim(&suite, SensorNoise::default());
    let r = s.sense(0.0, &config, &robot, &world).distances[0];
    assert!(
        (r - expected).abs() < 1e-12,
        "cone read {r}, nearest ray {expected}"
    );
    // A single-ray sensor sees only the wall.
    s.set_tof_cone(0.0, 0).unwrap();
    let r = s.sense(1.0, &config, &robot, &world).distances[0];
    assert!((r - 0.45).abs() < 1e-12, "axis ray read {r}");
}

#[test]
fn a_sensor_inside_a_body_looks_out_through_it() {
    let (model, config) = yumi_at_rest();
    let suite = small_suite(&model);
    let mut world = World::new();
    world.add_box("wall", aabb([0.45, -1.0, 0.0], [0.6, 1.0, 2.0]));
    let mut robot = RobotShapes::new();
    // A housing around the sensor (in base coordinates).
    let housing = robot.add(
        "housing",
        model.base_frame(),
        aabb_shape([-0.05, -0.05, 0.95], [0.05, 0.05, 1.05]),
    );
    let mut s = sim(&suite, SensorNoise::default());
    assert!((s.sense(0.0, &config, &robot, &world).distances[0] - 0.45).abs() < 1e-12);
    // A body in front of the sensor is seen.
    robot.set_shape(
        housing,
        model.base_frame(),
        aabb_shape([0.2, -0.05, 0.9], [0.3, 0.05, 1.1]),
    );
    assert!((s.sense(1.0, &config, &robot, &world).distances[0] - 0.2).abs() < 1e-12);
    // ... unless switched off.
    robot.set_active(housing, false);
    assert!((s.sense(2.0, &config, &robot, &world).distances[0] - 0.45).abs() < 1e-12);
}

/// A person walking toward the base along −x at 1 m/s from x = 3.
fn approaching_person() -> World {
    let mut world = World::new();
    let id = world.add_person(
        "p",
        Person::new(Walk::new(vec![[3.0, 0.0], [0.5, 0.0]], vec![1.0]).unwrap()),
    );
    world.person_mut(id).start();
    world
}

#[test]
fn readings_are_held_between_updates_and_age_grows() {
    let (model, config) = yumi_at_rest();
    let suite = small_suite(&model);
    let mut world = approaching_person();
    let robot = RobotShapes::new();
    let mut s = sim(&suite, SensorNoise::default());
    let (dt, mut lidar_updates, mut tof_updates) = (0.008, vec![], vec![]);
    let mut previous = f64::NAN;
    for k in 0..=12 {
        let t = k as f64 * dt;
        let r = s.sense(t, &config, &robot, &world).clone();
        if r.age[AHEAD] == 0.0 {
            lidar_updates.push(k);
            assert_ne!(r.distances[AHEAD], previous, "updated at step {k}");
        } else {
            assert_eq!(r.distances[AHEAD], previous, "held at step {k}");
            assert!(r.age[AHEAD] > 0.0 && r.age[AHEAD] < 0.025 + dt);
        }
        if r.age[0] == 0.0 {
            tof_updates.push(k);
        }
        previous = r.distances[AHEAD];
        assert!(
            (previous - (3.0 - t - 0.25)).abs() < 0.025 + 1e-9,
            "stale beyond one period"
        );
        world.step(dt);
    }
    // Due every 25 ms (taken at the first 8 ms cycle after), every 40 ms.
    assert_eq!(lidar_updates, vec![0, 4, 7, 10]);
    assert_eq!(tof_updates, vec![0, 5, 10]);
}

#[test]
fn a_frozen_sensor_ages_past_three_periods_and_forced_beams_read_what_they_are_told() {
    let (model, config) = yumi_at_rest();
    let suite = small_suite(&model);
    let mut world = approaching_person();
    let robot = RobotShapes::new();
    let mut s = sim(&suite, SensorNoise::default());
    let lidar = suite.sensor("lidar").unwrap();
    let first = s.sense(0.0, &config, &robot, &world).distances[AHEAD];
    s.freeze(lidar, true).unwrap();
    for k in 1..=13 {
        world.step(0.008);
        let r = s.sense(k as f64 * 0.008, &config, &robot, &world);
        assert_eq!(r.distances[AHEAD], first);
    }
    let r = s.readings();
    assert!(r.age[AHEAD] > 3.0 * 0.025, "age {}", r.age[AHEAD]);
    assert!(r.age[0] < 0.040, "the other sensor kept updating");
    s.freeze(lidar, false).unwrap();
    let r = s.sense(0.112, &config, &robot, &world);
    assert_eq!(r.age[AHEAD], 0.0);
    assert!(r.distances[AHEAD] < first - 0.1);
    s.force_beam(AHEAD, Some(f64::NAN)).unwrap();
    s.force_beam(0, Some(-1.0)).unwrap();
    let r = s.sense(0.12, &config, &robot, &world);
    assert!(r.distances[AHEAD].is_nan() && r.distances[0] == -1.0);
    s.force_beam(AHEAD, None).unwrap();
    assert!(s.sense(0.128, &config, &robot, &world).distances[AHEAD].is_finite());
    assert!(s.force_beam(suite.beam_count(), None).is_err());
    assert!(s.freeze(suite.sensors.len(), true).is_err());
}

/// Residuals of noisy readings against noiseless ones over `updates`
/// full updates, split into (lidar, time-of-flight); and the count of
/// dropped lidar readings.
fn residuals(noise: SensorNoise, updates: usize) -> (Vec<f64>, Vec<f64>, usize) {
    let (model, config) = yumi_at_rest();
    let suite = small_suite(&model);
    let mut world = World::new();
    world.add_box("wall", aabb([0.4, -3.0, 0.0], [0.6, 3.0, 2.0]));
    let robot = RobotShapes::new();
    let truth = sim(&suite, SensorNoise::default())
        .sense(0.0, &config, &robot, &world)
        .clone();
    let mut s = sim(&suite, noise);
    let (mut lidar, mut tof, mut dropped) = (vec![], vec![], 0);
    for k in 0..updates {
        let r = s.sense(k as f64, &config, &robot, &world);
        for (i, (&d, &t)) in r.distances.iter().zip(&truth.distances).enumerate() {
            assert!(t.is_finite(), "beam {i} should see the wall");
            let kind = suite.sensors[suite.beams[i].sensor].kind;
            match (kind, d.is_finite()) {
                (SensorKind::Lidar, true) => lidar.push(d - t),
                (SensorKind::Lidar, false) => dropped += 1,
                (SensorKind::TimeOfFlight, true) => tof.push(d - t),
                (SensorKind::TimeOfFlight, false) => {}
            }
        }
    }
    (lidar, tof, dropped)
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (
        mean,
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

#[test]
fn noise_statistics_are_roughly_right() {
    let noise = SensorNoise {
        lidar_sigma: 0.04,
        tof_sigma: 0.001,
        seed: 42,
        ..SensorNoise::default()
    };
    let (lidar, tof, dropped) = residuals(noise, 100);
    assert_eq!(dropped, 0);
    let (m, sd) = mean_std(&lidar);
    assert!(
        m.abs() < 0.002 && (sd - 0.04).abs() < 0.002,
        "lidar mean {m}, sd {sd}"
    );
    let (m, sd) = mean_std(&tof);
    assert!(
        tof.len() == 100 && m.abs() < 0.0004 && (sd - 0.001).abs() < 0.0002,
        "tof mean {m}, sd {sd}"
    );
    // Same seed, same readings.
    assert_eq!(residuals(noise, 3).0, residuals(noise, 3).0);
}

#[test]
fn dropout_fraction_is_roughly_right() {
    let noise = SensorNoise {
        dropout: 0.01,
        seed: 7,
        ..SensorNoise::default()
    };
    let (lidar, _, dropped) = residuals(noise, 300);
    assert!(lidar.iter().all(|r| *r == 0.0), "no noise on the readings kept");
    let fraction = dropped as f64 / (dropped + lidar.len()) as f64;
    assert!((fraction - 0.01).abs() < 0.002, "dropped {fraction}");
}

#[test]
fn bad_noise_is_rejected() {
    let (model, _) = yumi_at_rest();
    let suite = small_suite(&model);
    for noise in [
        SensorNoise {
            lidar_sigma: -0.1,
            ..SensorNoise::default()
        },
        SensorNoise {
            tof_sigma: f64::NAN,
            ..SensorNoise::default()
        },
        SensorNoise {
            dropout: 1.5,
            ..SensorNoise::default()
        },
    ] {
        assert!(SensorSim::new(&suite, vec![], noise).is_err());
    }
}
