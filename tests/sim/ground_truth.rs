//! Ground truth: hand-worked clearances and exclusions.

use taskstack::constraints::RobotShapes;
use taskstack::geometry::{Capsule, Shape};
use taskstack::robots::yumi_ridgeback::robot_shapes;
use taskstack::sim::{Exclusions, Obstacle, Person, Walk, World, ground_truth};
use taskstack::spatial::Vec3;

use super::{aabb, aabb_shape, yumi_at_rest};

#[test]
fn a_person_at_a_known_distance_from_a_box_and_exclusions() {
    let (model, config) = yumi_at_rest();
    let mut robot = RobotShapes::new();
    // In base_link, which is 0.026 m above the floor at q = 0.
    let block = robot.add(
        "block",
        model.base_frame(),
        aabb_shape([-0.5, -0.3, 0.0], [0.5, 0.3, 1.0]),
    );
    let mut world = World::new();
    let person = world.add_person("walker", Person::new(Walk::standing([2.0, 0.0]).unwrap()));
    let shelf = world.add_box("shelf", aabb([1.0, 1.0, 0.0], [1.2, 2.0, 1.0]));
    let truth = ground_truth(&config, &robot, &world, &Exclusions::default());
    let near = truth.nearest.unwrap();
    // Corner (0.5, 0.3) to corner (1.0, 1.0) in the plane.
    assert!(
        (near.distance - (0.5f64.powi(2) + 0.7f64.powi(2)).sqrt()).abs() < 1e-9,
        "{near:?}"
    );
    assert_eq!((near.body, near.obstacle), (block, Obstacle::Box(shelf)));
    let p = truth.people[person.0].unwrap();
    assert!((p.distance - (2.0 - 0.25 - 0.5)).abs() < 1e-9, "{p:?}");
    assert!((p.obstacle_point.x - 1.75).abs() < 1e-9 && (p.robot_point.x - 0.5).abs() < 1e-9);

    let truth = ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["shelf"]));
    assert_eq!(truth.nearest.unwrap().obstacle, Obstacle::Person(person));
    let truth = ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["walker"]));
    assert_eq!(truth.people, vec![None]);
    assert_eq!(truth.nearest.unwrap().obstacle, Obstacle::Box(shelf));
    assert!(
        ground_truth(
            &config,
            &robot,
            &world,
            &Exclusions::obstacles(&["walker", "shelf"])
        )
        .nearest
        .is_none()
    );

    // An inactive body takes no part; an active one that penetrates the
    // person gives a negative distance.
    let arm = Capsule::new(Vec3::new(1.5, 0.0, 1.0), Vec3::new(1.9, 0.0, 1.0), 0.05).unwrap();
    let arm = robot.add("arm", model.base_frame(), Shape::Capsule(arm));
    robot.set_active(arm, false);
    let truth = ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["shelf"]));
    assert_eq!(truth.nearest.unwrap().body, block);
    robot.set_active(arm, true);
    let near = ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["shelf"]))
        .nearest
        .unwrap();
    assert_eq!(near.body, arm);
    assert!((near.distance - (1.75 - 1.9 - 0.05)).abs() < 1e-9, "{near:?}");
}

#[test]
fn an_object_taken_out_of_the_world_is_not_measured() {
    let (model, config) = yumi_at_rest();
    let mut robot = RobotShapes::new();
    robot.add(
        "block",
        model.base_frame(),
        aabb_shape([-0.5, -0.3, 0.0], [0.5, 0.3, 1.0]),
    );
    let mut world = World::new();
    let object = world.add_object("object", aabb([0.0; 3], [0.2, 0.2, 0.2]));
    world.set_object_pose(
        object,
        taskstack::spatial::Pose::from_translation(Vec3::new(0.8, 0.0, 0.5)),
    );
    let d = ground_truth(&config, &robot, &world, &Exclusions::default())
        .nearest
        .unwrap();
    assert!((d.distance - 0.2).abs() < 1e-9, "{d:?}");
    assert_eq!(world.find("object"), Some(Obstacle::Object(object)));
    world.set_object_present(object, false);
    assert!(
        ground_truth(&config, &robot, &world, &Exclusions::default())
            .nearest
            .is_none()
    );
}

#[test]
fn the_yumi_chassis_is_nearest_to_a_person_behind() {
    let (model, config) = yumi_at_rest();
    let (robot, bodies) = robot_shapes(&model).unwrap();
    let mut world = World::new();
    world.add_person("p", Person::new(Walk::standing([-1.0, 0.0]).unwrap()));
    let near = ground_truth(&config, &robot, &world, &Exclusions::default())
        .nearest
        .unwrap();
    // Chassis rear face at x = −0.48; the capsule's surface at −0.75 (the
    // arms reach forward at q = 0).
    assert_eq!(near.body, bodies.chassis, "{near:?}");
    assert!((near.distance - 0.27).abs() < 1e-9, "{near:?}");
}

#[test]
fn a_support_is_measured_against_every_body_but_the_carried_one() {
    let (model, config) = yumi_at_rest();
    let mut robot = RobotShapes::new();
    // A box resting on the table (a carried body) and an arm 0.05 m above
    // it, both in base_link (0.026 m above the floor at q = 0).
    let carried = robot.add(
        "held",
        model.base_frame(),
        aabb_shape([1.0, -0.1, 0.674], [1.2, 0.1, 0.874]),
    );
    let arm = robot.add(
        "arm",
        model.base_frame(),
        aabb_shape([0.9, -0.1, 0.724], [1.0, 0.1, 1.0]),
    );
    let mut world = World::new();
    let table = world.add_box("table", aabb([0.8, -0.5, 0.0], [1.6, 0.5, 0.7]));
    world.add_box("far", aabb([5.0, 5.0, 0.0], [6.0, 6.0, 1.0]));

    // Measured in full, the carried box touches the table.
    let near = ground_truth(&config, &robot, &world, &Exclusions::default())
        .nearest
        .unwrap();
    assert_eq!((near.body, near.obstacle), (carried, Obstacle::Box(table)));
    assert!(near.distance <= 0.0, "{near:?}");
    // As a support, the table is measured against the arm only.
    let support = Exclusions {
        supports: &["table"],
        carried: &[carried],
        ..Exclusions::default()
    };
    let near = ground_truth(&config, &robot, &world, &support).nearest.unwrap();
    assert_eq!((near.body, near.obstacle), (arm, Obstacle::Box(table)));
    assert!((near.distance - 0.05).abs() < 1e-9, "{near:?}");
    // The arm pushed into the table is a contact, support or not.
    robot.set_shape(
        arm,
        model.base_frame(),
        aabb_shape([0.9, -0.1, 0.654], [1.0, 0.1, 1.0]),
    );
    let near = ground_truth(&config, &robot, &world, &support).nearest.unwrap();
    assert_eq!(near.body, arm);
    assert!((near.distance + 0.02).abs() < 1e-9, "{near:?}");
    // Left out as an obstacle, the table is not measured at all.
    let near = ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["table"]))
        .nearest
        .unwrap();
    assert_eq!(near.obstacle, world.find("far").unwrap());
}
