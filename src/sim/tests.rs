use super::*;
use crate::geometry::Cuboid;
use crate::spatial::{Pose, Vec3};

#[test]
fn integrate_adds_qdot_dt_and_rejects_bad_input() {
    let mut q = vec![1.0, -2.0, 0.5];
    integrate(&mut q, &[0.5, 1.0, -2.0], 0.1).unwrap();
    assert_eq!(q, vec![1.05, -1.9, 0.3]);
    assert!(integrate(&mut q, &[1.0], 0.1).is_err());
    assert!(integrate(&mut q, &[f64::NAN, 0.0, 0.0], 0.1).is_err());
    assert_eq!(q, vec![1.05, -1.9, 0.3]);
}

#[test]
fn world_names_objects_and_people() {
    let mut w = World::new();
    let b = Cuboid::new(Pose::IDENTITY, Vec3::new(0.1, 0.1, 0.1)).unwrap();
    let table = w.add_box("table", b);
    let object = w.add_object("object", b);
    let person = w.add_person("walker", Person::new(Walk::standing([1.0, 2.0]).unwrap()));
    assert_eq!(w.find("table"), Some(Obstacle::Box(table)));
    assert_eq!(w.find("walker"), Some(Obstacle::Person(person)));
    assert_eq!(w.find("nobody"), None);
    assert_eq!(w.name(Obstacle::Object(object)), "object");
    w.set_object_pose(object, Pose::from_translation(Vec3::new(0.0, 0.0, 1.0)));
    assert_eq!(w.object(object).centre(), Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(w.obstacles().count(), 3);
    w.set_object_present(object, false);
    let kinds: Vec<Obstacle> = w.obstacles().map(|(o, _)| o).collect();
    assert_eq!(kinds, vec![Obstacle::Box(table), Obstacle::Person(person)]);
    assert_eq!(w.person(person).position(), Vec3::new(1.0, 2.0, 0.0));
}
