//! Which readings the proximity constraint takes for the robot itself
//! (`docs/DESIGN.md#reading-filters`), at the edges of the rule:
//! - a single-ray beam (a lidar beam, or a distance sensor without a cone)
//!   reads the robot when its hit point lies within the sensor's
//!   self-margin of a body: just outside the margin is an obstacle (a row),
//!   just inside is the robot (no row, a self hit);
//! - a cone sensor whose origin lies inside one of the robot's bodies looks
//!   out through that body: its readings are not self-measurements of it,
//!   while another body in its cone still is.
//!
//! The robot is the YuMi's model with bodies of the test's own making, so
//! that every distance is known in closed form: a vertical capsule on the
//! torso's frame ahead of sensors fixed on the base's frame.

use taskstack::constraints::{JointLimits, ProximityConstraint, ProximityStats, RobotShapes, VelocityBox};
use taskstack::geometry::{Capsule, Shape};
use taskstack::kinematics::{Configuration, FrameId, Model};
use taskstack::robots::yumi_ridgeback::{self, BASE_LINK, BASE_VELOCITY_LIMITS, BODY, home_q, soft_limits};
use taskstack::sensors::{Readings, SensorKind, SensorSuite};
use taskstack::spatial::{Mat3, Pose, Vec3};
use taskstack::stack::{Constraint, Rows};

/// Where the sensors sit, in the base's frame.
const ORIGIN: Vec3 = Vec3::new(0.0, 0.0, 0.9);
/// The capsule ahead of them: its axis (vertical, through this point of
/// the base's frame), half its length and its radius.
const AXIS: Vec3 = Vec3::new(0.5, 0.0, 0.9);
const HALF_LENGTH: f64 = 0.3;
const RADIUS: f64 = 0.1;
/// Beam directions: angles about the vertical, all meeting the capsule,
/// head-on and obliquely.
const ANGLES: [f64; 5] = [-0.15, -0.075, 0.0, 0.075, 0.15];

struct Robot {
    model: Model,
    config: Configuration,
    base: FrameId,
    torso: FrameId,
    speeds: VelocityBox,
}

fn robot() -> Robot {
    let model = yumi_ridgeback::model().unwrap();
    let config = model.configure(&home_q(&model, [0.3, -0.2, 0.4])).unwrap();
    let base = model.frame(BASE_LINK).unwrap();
    let torso = model.frame(BODY).unwrap();
    let speeds = JointLimits::new(soft_limits(&model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap()
        .velocity_box();
    Robot {
        model,
        config,
        base,
        torso,
        speeds,
    }
}

impl Robot {
    /// A capsule given in the base's frame, fixed on the torso's frame.
    fn on_torso(&self, p0: Vec3, p1: Vec3, radius: f64) -> Shape {
        let torso_from_base = self.config.world_from(self.torso).unwrap().inverse()
            * self.config.world_from(self.base).unwrap();
        Shape::Capsule(
            Capsule::new(p0, p1, radius)
                .unwrap()
                .transformed(&torso_from_base),
        )
    }

    /// The capsule ahead of the sensors, and nothing else.
    fn capsule_ahead(&self) -> RobotShapes {
        let mut shapes = RobotShapes::new();
        let up = Vec3::new(0.0, 0.0, HALF_LENGTH);
        shapes.add("ahead", self.torso, self.on_torso(AXIS - up, AXIS + up, RADIUS));
        shapes
    }

    fn stats(&self, suite: &SensorSuite, shapes: RobotShapes, readings: &Readings) -> (ProximityStats, Rows) {
        let mut p = ProximityConstraint::new(suite.clone(), shapes, 2.0, self.speeds.clone()).unwrap();
        p.set_readings(readings).unwrap();
        let mut rows = Rows::new(self.model.dof());
        p.fill(&self.config, &mut rows).unwrap();
        (p.stats(), rows)
    }
}

/// The horizontal unit vector at `angle` about the vertical.
fn direction(angle: f64) -> Vec3 {
    Vec3::new(angle.cos(), angle.sin(), 0.0)
}

/// A rotation whose z axis (a time-of-flight sensor's axis) is `z`.
fn looking_along(z: Vec3) -> Mat3 {
    let x = Vec3::Z.cross(z).try_normalize().unwrap();
    Mat3::from_cols(x, z.cross(x), z)
}

/// The reading along `dir` from [`ORIGIN`] whose hit point is `gap` from the
/// capsule's surface (inside it for a negative `gap`): the beam's nearer
/// point at `RADIUS + gap` from the axis, in the plane where the nearest
/// axis point is level with the hit.
fn reading_at_gap(dir: Vec3, gap: f64) -> f64 {
    let to_axis = AXIS - ORIGIN;
    let along = dir.dot(to_axis);
    let across2 = to_axis.norm_squared() - along * along;
    let d = along - ((RADIUS + gap).powi(2) - across2).sqrt();
    assert!(
        d.is_finite() && d > 0.0,
        "the beam along {dir:?} meets the capsule {gap} inflated"
    );
    d
}

/// Five time-of-flight sensors along [`ANGLES`], made single-ray (no
/// cone), and a five-beam lidar along the same angles; each is the only
/// sensor of its suite.
fn single_ray_suites(r: &Robot) -> Vec<SensorSuite> {
    let mut tof = SensorSuite::new();
    for (k, a) in ANGLES.iter().enumerate() {
        let pose = Pose::new(looking_along(direction(*a)), ORIGIN);
        let s = tof
            .add_time_of_flight(format!("ray{k}"), r.base, pose, 2.0, 0.1, 0.04)
            .unwrap();
        tof.sensors[s].cone_half_angle = 0.0;
    }
    let mut lidar = SensorSuite::new();
    lidar
        .add_lidar(
            "lidar",
            r.base,
            Pose::from_translation(ORIGIN),
            ANGLES[0],
            ANGLES[1] - ANGLES[0],
            ANGLES.len(),
            5.0,
            0.025,
            |_, _| 0.0,
            0.2,
        )
        .unwrap();
    vec![tof, lidar]
}

#[test]
fn a_single_ray_hit_just_outside_the_self_margin_is_an_obstacle() {
    let r = robot();
    for suite in single_ray_suites(&r) {
        let margin = suite.sensors[0].self_margin;
        // The margins docs/DESIGN.md#reading-filters states.
        let stated = match suite.sensors[0].kind {
            SensorKind::TimeOfFlight => 0.01,
            SensorKind::Lidar => 0.06,
        };
        assert_eq!(margin, stated, "{:?}", suite.sensors[0].kind);
        let kind = format!("{:?} (margin {margin} m)", suite.sensors[0].kind);
        // Multiples of the margin: outside it an obstacle, inside it (and
        // inside the body itself) the robot.
        for (times, obstacle) in [
            (1.05, true),
            (1.3, true),
            (2.5, true),
            (3.5, true),
            (0.95, false),
            (0.6, false),
            (0.0, false),
            (-0.2, false),
        ] {
            let mut readings = Readings::empty(suite.beam_count());
            for (b, beam) in suite.beams.iter().enumerate() {
                // The beams' directions are given in the base's frame.
                readings.distances[b] = reading_at_gap(beam.direction, times * margin);
            }
            let (stats, rows) = r.stats(&suite, r.capsule_ahead(), &readings);
            let n = suite.beam_count();
            if obstacle {
                assert_eq!(
                    (stats.rows, stats.self_hits, rows.len()),
                    (n, 0, n),
                    "{kind}: hits {times} margins off the body are obstacles: {stats:?}"
                );
            } else {
                assert_eq!(
                    (stats.rows, stats.self_hits, rows.len()),
                    (0, n, 0),
                    "{kind}: hits {times} margins off the body are the robot: {stats:?}"
                );
            }
        }
    }
}

/// One time-of-flight sensor at [`ORIGIN`] looking along +x of the base, with
/// its cone.
fn cone_suite(r: &Robot) -> SensorSuite {
    let mut suite = SensorSuite::new();
    let pose = Pose::new(looking_along(Vec3::X), ORIGIN);
    suite
        .add_time_of_flight("cone", r.base, pose, 2.0, 0.1, 0.04)
        .unwrap();
    suite
}

/// A body around [`ORIGIN`], reaching `ahead` in front of it along +x and
/// 0.03 m behind it, 0.03 m in radius.
fn housing(r: &Robot, ahead: f64) -> (String, Shape) {
    let shape = r.on_torso(
        ORIGIN - Vec3::new(0.03, 0.0, 0.0),
        ORIGIN + Vec3::new(ahead - 0.03, 0.0, 0.0),
        0.03,
    );
    ("housing".to_string(), shape)
}

fn one_reading(d: f64) -> Readings {
    let mut readings = Readings::empty(1);
    readings.distances[0] = d;
    readings
}

/// A cone sensor inside a body (a housing reaching 5 or 10 cm ahead of it,
/// in its cone from the first millimetre) does not take its readings for
/// that body, whether far beyond it or just outside its surface; another
/// body in its cone it still sees; and the same body a millimetre in front
/// of the sensor, no longer around it, is the robot.
#[test]
fn a_cone_sensor_inside_a_body_looks_out_through_it() {
    let r = robot();
    let suite = cone_suite(&r);
    assert!(suite.sensors[0].cone_half_angle > 0.0);
    for ahead in [0.05, 0.10] {
        let around = || {
            let mut shapes = RobotShapes::new();
            let (name, shape) = housing(&r, ahead);
            shapes.add(name, r.torso, shape);
            shapes
        };
        for d in [0.3, ahead + 0.005, ahead + 0.02] {
            let (stats, rows) = r.stats(&suite, around(), &one_reading(d));
            assert_eq!(
                (stats.rows, stats.self_hits, rows.len()),
                (1, 0, 1),
                "housing {ahead} m ahead, reading {d}: {stats:?}"
            );
        }
        // With the capsule ahead as well: a reading of it is the robot, one
        // short of it an obstacle.
        let mut both = around();
        let up = Vec3::new(0.0, 0.0, HALF_LENGTH);
        both.add("ahead", r.torso, r.on_torso(AXIS - up, AXIS + up, RADIUS));
        let on_capsule = reading_at_gap(Vec3::X, 0.0);
        let (stats, _) = r.stats(&suite, both.clone(), &one_reading(on_capsule));
        assert_eq!((stats.rows, stats.self_hits), (0, 1), "{stats:?}");
        let (stats, _) = r.stats(&suite, both, &one_reading(on_capsule - 0.1));
        assert_eq!((stats.rows, stats.self_hits), (1, 0), "{stats:?}");
        // The housing's shape moved to start a millimetre in front of the
        // sensor: every reading is of it.
        let mut in_front = RobotShapes::new();
        in_front.add(
            "in front",
            r.torso,
            r.on_torso(
                ORIGIN + Vec3::new(0.031, 0.0, 0.0),
                ORIGIN + Vec3::new(0.031 + ahead, 0.0, 0.0),
                0.03,
            ),
        );
        for d in [0.3, ahead + 0.02] {
            let (stats, _) = r.stats(&suite, in_front.clone(), &one_reading(d));
            assert_eq!((stats.rows, stats.self_hits), (0, 1), "reading {d}: {stats:?}");
        }
    }
}

/// The rule as `docs/DESIGN.md#reading-filters` states it for every
/// sensor: "a body the sensor sits inside [is] not seen". A single-ray
/// sensor (here a distance sensor without a cone, inside a housing reaching
/// 5 cm ahead) takes a hit just outside that housing, within its
/// self-margin, for an obstacle: a lidar housed in a body that is not
/// declared transparent to lidars keeps its nearest readings.
#[test]
fn a_single_ray_sensor_inside_a_body_looks_out_through_it() {
    let r = robot();
    let mut suite = cone_suite(&r);
    suite.sensors[0].cone_half_angle = 0.0;
    let mut shapes = RobotShapes::new();
    let (name, shape) = housing(&r, 0.05);
    shapes.add(name, r.torso, shape);
    let (stats, _) = r.stats(&suite, shapes, &one_reading(0.055));
    assert_eq!((stats.rows, stats.self_hits), (1, 0), "{stats:?}");
}

/// On the YuMi itself: the forearm sensors `f1_l` and `f1_r` sit inside the
/// capsule of their arm's link 6, which overlaps the forearm's (their own
/// link 5's) there, and which fills their cone from its first millimetre.
/// Their readings of obstacles at any range are obstacles.
#[test]
fn the_yumis_forearm_sensors_inside_link_6_see_obstacles() {
    let model = yumi_ridgeback::model().unwrap();
    let suite = yumi_ridgeback::sensor_suite(&model).unwrap();
    let (shapes, _) = yumi_ridgeback::robot_shapes(&model).unwrap();
    let config = model.configure(&home_q(&model, [0.0; 3])).unwrap();
    let speeds = robot().speeds;
    let mut placed = Vec::new();
    shapes.in_world(&config, &mut placed).unwrap();
    for side in ["l", "r"] {
        let sensor = suite.sensor(&format!("f1_{side}")).unwrap();
        let beam = suite.sensors[sensor].beams.start;
        let b = &suite.beams[beam];
        let pose = config.world_from(b.frame).unwrap();
        let origin = pose.transform_point(b.origin);
        let link6 = shapes.find(&format!("yumi_link_6_{side}")).unwrap();
        let depth = taskstack::constraints::point_distance(origin, &placed[link6.0]);
        assert!(depth < -0.02, "f1_{side} is {depth} m from link 6");
        for d in [0.05, 0.1, 0.2, 0.3, 0.45] {
            let mut p = ProximityConstraint::new(suite.clone(), shapes.clone(), 2.0, speeds.clone()).unwrap();
            let mut readings = Readings::empty(suite.beam_count());
            readings.distances[beam] = d;
            p.set_readings(&readings).unwrap();
            let mut rows = Rows::new(model.dof());
            p.fill(&config, &mut rows).unwrap();
            let stats = p.stats();
            assert_eq!(
                (stats.rows, stats.self_hits, rows.len()),
                (1, 0, 1),
                "f1_{side} reading {d}: {stats:?}"
            );
        }
    }
}
