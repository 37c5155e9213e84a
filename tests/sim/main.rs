//! The kinematic simulator: ray casts, simulated sensors, people, ground
//! truth, and the YuMi's sensors in a scene.

mod ground_truth;
mod people;
mod rays;
mod sensing;
mod yumi;

use taskstack::geometry::{Cuboid, Shape};
use taskstack::kinematics::{Configuration, Model};
use taskstack::robots::yumi_ridgeback::model as yumi_model;
use taskstack::spatial::{Pose, Vec3};

/// The YuMi model and its configuration at q = 0 (base at the origin).
pub fn yumi_at_rest() -> (Model, Configuration) {
    let model = yumi_model().unwrap();
    let config = model.configure(&vec![0.0; model.dof()]).unwrap();
    (model, config)
}

/// An axis-aligned box in `{w}` from its corners `[m]`.
pub fn aabb(min: [f64; 3], max: [f64; 3]) -> Cuboid {
    Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(min), Vec3::from_array(max)).unwrap()
}

/// The same, as a shape.
pub fn aabb_shape(min: [f64; 3], max: [f64; 3]) -> Shape {
    Shape::Cuboid(aabb(min, max))
}
