//! The pick-and-place scene: the furniture, the object, where the base
//! stands to pick and to place, and the grasp poses on the object.

use crate::error::Result;
use crate::geometry::Cuboid;
use crate::sim::{ObjectId, Person, PersonId, Walk, World};
use crate::spatial::{Mat3, Pose, Vec3};

/// The pick-and-place scene's numbers `[m]`.
#[derive(Clone, Debug, PartialEq)]
pub struct PickPlaceScene {
    /// Pick table corners (min, max).
    pub table: ([f64; 3], [f64; 3]),
    /// Object size (x, y, z).
    pub object_size: [f64; 3],
    /// Object centre at the start.
    pub object_centre: [f64; 3],
    /// Container corners (min, max).
    pub container: ([f64; 3], [f64; 3]),
    /// Shelf corners (min, max).
    pub shelf: ([f64; 3], [f64; 3]),
    /// Base pose `(x, y, yaw)` for picking.
    pub pick_base: [f64; 3],
    /// Base pose `(x, y, yaw)` for placing.
    pub place_base: [f64; 3],
    /// Distance of the tools outside the object's faces before grasping
    /// and after releasing.
    pub pregrasp_offset: f64,
}

impl Default for PickPlaceScene {
    fn default() -> Self {
        PickPlaceScene {
            table: ([2.0, -0.5, 0.0], [2.6, 0.5, 0.72]),
            object_size: [0.20, 0.30, 0.20],
            object_centre: [2.10, 0.0, 0.82],
            container: ([0.8, 1.95, 0.0], [1.2, 2.35, 0.7]),
            shelf: ([0.0, 0.9, 0.0], [0.35, 1.9, 1.8]),
            pick_base: [1.25, 0.0, 0.0],
            place_base: [1.0, 1.2, std::f64::consts::FRAC_PI_2],
            pregrasp_offset: 0.08,
        }
    }
}

pub(super) const TABLE: &str = "table";
pub(super) const CONTAINER: &str = "container";
pub(super) const OBJECT: &str = "object";

pub(super) fn corners(c: ([f64; 3], [f64; 3])) -> Result<Cuboid> {
    Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(c.0), Vec3::from_array(c.1))
}

/// The world of the scene, with two idle people far away (the scripted
/// disturbances get their walks when triggered) or the given people.
pub fn build_world(
    scene: &PickPlaceScene,
    people: Option<Vec<Person>>,
) -> Result<(World, ObjectId, Vec<PersonId>)> {
    let mut world = World::new();
    world.add_box(TABLE, corners(scene.table)?);
    world.add_box(CONTAINER, corners(scene.container)?);
    world.add_box("shelf", corners(scene.shelf)?);
    let half = Vec3::from_array(scene.object_size) * 0.5;
    let object = world.add_object(
        OBJECT,
        Cuboid::new(
            Pose::from_translation(Vec3::from_array(scene.object_centre)),
            half,
        )?,
    );
    let people = match people {
        Some(list) => list
            .into_iter()
            .enumerate()
            .map(|(i, p)| world.add_person(format!("person_{i}"), p))
            .collect(),
        None => {
            let idle = |x: f64| -> Result<Person> { Ok(Person::new(Walk::standing([x, -20.0])?)) };
            vec![
                world.add_person("person_1", idle(-20.0)?),
                world.add_person("person_2", idle(-30.0)?),
            ]
        }
    };
    Ok((world, object, people))
}

/// Targets of the grasp: each tool's pose in `{w}` with its tool point
/// `offset` outside the object's face, tool z axes horizontal (along the
/// object's y axis, levelled if the object tilts) and facing each other, x
/// axes down.
pub(super) fn grasp_poses(object: &Cuboid, offset: f64) -> (Pose, Pose) {
    let c = object.frame_from_box.translation;
    let r = object.frame_from_box.rotation;
    let (y, down) = (r.col(1), Vec3::new(0.0, 0.0, -1.0));
    let w = object.half_extents.y + offset;
    // The face centres lie along the object's own y axis; the tools' z axes
    // along its horizontal part, so that each target is a rotation.
    let level = Vec3::new(y.x, y.y, 0.0);
    let level = level * (1.0 / level.norm());
    let (zl, zr) = (-level, level);
    let left = Pose::new(Mat3::from_cols(down, zl.cross(down), zl), c + y * w);
    let right = Pose::new(Mat3::from_cols(down, zr.cross(down), zr), c - y * w);
    (left, right)
}

impl PickPlaceScene {
    /// The furniture's footprints: xy corners (min, max) of the table, the
    /// container and the shelf.
    pub fn furniture_footprints(&self) -> [([f64; 2], [f64; 2]); 3] {
        [self.table, self.container, self.shelf].map(|(lo, hi)| ([lo[0], lo[1]], [hi[0], hi[1]]))
    }

    /// The object's place target: the container's top centre `[m]` (the
    /// object's centre is placed above it).
    pub fn place_target(&self) -> Vec3 {
        let (a, b) = (
            Vec3::from_array(self.container.0),
            Vec3::from_array(self.container.1),
        );
        Vec3::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), b.z)
    }
}
