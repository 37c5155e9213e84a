//! The YuMi's own sensor suite in a scene.

use taskstack::geometry::Cuboid;
use taskstack::robots::yumi_ridgeback::{LIDAR_BEAMS, robot_shapes, sensor_suite};
use taskstack::sensors::SensorSuite;
use taskstack::sim::{Person, SensorNoise, SensorSim, Walk, World};
use taskstack::spatial::{Mat3, Pose, Vec3};

use super::yumi_at_rest;

/// Front lidar's x in base_link `[m]` (the URDF's `lidar_front_joint`).
const LIDAR_X: f64 = 0.3932;

fn beam_of(suite: &SensorSuite, sensor: &str) -> usize {
    suite.sensors[suite.sensor(sensor).unwrap()].beams.start
}

#[test]
fn the_front_lidar_sees_a_person_one_metre_ahead() {
    let (model, config) = yumi_at_rest();
    let (robot, bodies) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    let mut world = World::new();
    world.add_person("p", Person::new(Walk::standing([1.0, 0.0]).unwrap()));
    let mut sim = SensorSim::new(&suite, vec![bodies.chassis], SensorNoise::default()).unwrap();
    let r = sim.sense(0.0, &config, &robot, &world);
    let front = beam_of(&suite, "lidar_front");
    let centre = front + LIDAR_BEAMS / 2;
    // The capsule's axis is 1 − 0.3932 = 0.6068 m from the lidar.
    let axis = 1.0 - LIDAR_X;
    assert!(
        (r.distances[centre] - (axis - 0.25)).abs() < 1e-9,
        "{}",
        r.distances[centre]
    );
    // A beam k steps to the side meets the circle of radius 0.25 later.
    for k in [20usize, 40] {
        let th = k as f64 * 0.25f64.to_radians();
        let expected = axis * th.cos() - (0.25f64.powi(2) - (axis * th.sin()).powi(2)).sqrt();
        for i in [centre - k, centre + k] {
            assert!(
                (r.distances[i] - expected).abs() < 1e-9,
                "beam {i}: {}",
                r.distances[i]
            );
        }
    }
    // asin(0.25 / 0.6068) = 24.3°: 97 beams either side of the centre.
    let seen = r.distances[front..front + LIDAR_BEAMS]
        .iter()
        .filter(|d| d.is_finite())
        .count();
    assert_eq!(seen, 2 * 97 + 1);
    let rear = beam_of(&suite, "lidar_rear");
    assert!(
        r.distances[rear..rear + LIDAR_BEAMS]
            .iter()
            .all(|d| d.is_infinite())
    );
}

#[test]
fn a_lidar_ray_ignores_the_chassis_but_sees_a_body_in_its_plane() {
    use taskstack::constraints::RobotShapes;
    use taskstack::geometry::Shape;
    let (model, config) = yumi_at_rest();
    let suite = sensor_suite(&model).unwrap();
    // A chassis that ends behind the lidar (so the lidar is outside it), and
    // a box standing in the scan plane ahead (lidar at z = 0.233).
    let mut robot = RobotShapes::new();
    let corners = |min: [f64; 3], max: [f64; 3]| {
        Shape::Cuboid(
            Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(min), Vec3::from_array(max)).unwrap(),
        )
    };
    let chassis = robot.add(
        "chassis",
        model.base_frame(),
        corners([-0.48, -0.4, -0.026], [0.35, 0.4, 0.28]),
    );
    robot.add(
        "torso",
        model.base_frame(),
        corners([0.8, -0.1, 0.1], [1.0, 0.1, 0.4]),
    );
    let world = World::new();
    let front = beam_of(&suite, "lidar_front");
    let (ahead, back_left) = (front + LIDAR_BEAMS / 2, front + LIDAR_BEAMS - 1);
    let mut ignoring = SensorSim::new(&suite, vec![chassis], SensorNoise::default()).unwrap();
    let r = ignoring.sense(0.0, &config, &robot, &world);
    assert!(
        (r.distances[ahead] - (0.8 - LIDAR_X)).abs() < 1e-9,
        "{}",
        r.distances[ahead]
    );
    assert!(r.distances[back_left].is_infinite());
    // Not ignored, the 135° beam meets the chassis's x = 0.35 face.
    let mut seeing = SensorSim::new(&suite, vec![], SensorNoise::default()).unwrap();
    let r = seeing.sense(0.0, &config, &robot, &world);
    let expected = (LIDAR_X - 0.35) / 45f64.to_radians().cos();
    assert!(
        (r.distances[back_left] - expected).abs() < 1e-9,
        "{}",
        r.distances[back_left]
    );
}

#[test]
fn the_forearm_sensors_see_a_box_placed_next_to_the_forearm() {
    // At the home pose (at q = 0 the wrists overlap and see each other).
    let (model, _) = yumi_at_rest();
    let config = model
        .configure(&taskstack::robots::yumi_ridgeback::home_q(&model, [0.0; 3]))
        .unwrap();
    let (robot, bodies) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    for (sensor, opposite) in [("f1_l", "f3_l"), ("f2_r", "f4_r")] {
        let i = beam_of(&suite, sensor);
        let beam = &suite.beams[i];
        let pose = config.world_from(beam.frame).unwrap();
        let (o, d) = (
            pose.transform_point(beam.origin),
            pose.transform_vector(beam.direction),
        );
        // A 0.3 m square plate facing the sensor, 0.2 m out along its axis.
        let helper = if d.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = d.cross(helper).try_normalize().unwrap();
        let plate = Cuboid::new(
            Pose::new(Mat3::from_cols(u, d.cross(u), d), o + d * 0.25),
            Vec3::new(0.15, 0.15, 0.05),
        )
        .unwrap();
        let mut world = World::new();
        let empty = {
            let mut sim = SensorSim::new(&suite, vec![bodies.chassis], SensorNoise::default()).unwrap();
            sim.sense(0.0, &config, &robot, &world).clone()
        };
        world.add_box("plate", plate);
        let mut sim = SensorSim::new(&suite, vec![bodies.chassis], SensorNoise::default()).unwrap();
        let r = sim.sense(0.0, &config, &robot, &world);
        assert!(
            (r.distances[i] - 0.2).abs() < 1e-9,
            "{sensor} read {}",
            r.distances[i]
        );
        assert!(
            empty.distances[i].is_infinite(),
            "{sensor} saw {} without the plate",
            empty.distances[i]
        );
        let j = beam_of(&suite, opposite);
        assert_eq!(
            r.distances[j], empty.distances[j],
            "{opposite} looks the other way"
        );
    }
}
