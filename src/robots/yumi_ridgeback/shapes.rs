//! The YuMi-on-Ridgeback's collision bodies.
//!
//! Capsules fitted to the public coarse meshes of the YuMi links (every mesh
//! vertex inside), the same numbers for both arms in their own
//! link frames; the YuMi torso, the pedestal and the Ridgeback chassis as
//! boxes:
//! - torso: `yumi_body` box from (−0.3607, −0.1997, −0.1) to
//!   (0.1349, 0.1997, 0.4709);
//! - pedestal: `base_link` box x −0.10..0.40, y ±0.20, z 0.28..0.43;
//! - chassis: `base_link` box 0.96 × 0.793 m, z −0.026 (the floor) to 0.28
//!   (the top plate).

use crate::constraints::{BodyId, RobotShapes};
use crate::error::Result;
use crate::geometry::{Capsule, Cuboid, Shape};
use crate::kinematics::Model;
use crate::spatial::{Pose, Vec3};

use super::Frames;

/// Capsules of links 1–7 in their own frames: `(p0, p1, radius)` `[m]`.
pub const LINK_CAPSULES: [([f64; 3], [f64; 3], f64); 7] = [
    ([-0.0035, 0.0006, 0.0399], [0.0167, -0.0326, 0.0822], 0.0763),
    ([-0.0025, -0.0006, -0.0295], [-0.0299, 0.1316, -0.0018], 0.0639),
    ([-0.0397, -0.0454, 0.0801], [0.0001, -0.0066, 0.0304], 0.0594),
    ([0.0037, -0.0003, -0.0378], [0.0386, 0.1187, -0.0044], 0.0632),
    ([-0.0163, -0.0425, 0.0827], [0.0102, -0.003, 0.015], 0.0532),
    ([0.0227, -0.0106, -0.0087], [0.0074, -0.0137, -0.0172], 0.059),
    ([0.0001, 0.0004, 0.0017], [0.0001, 0.0, 0.0018], 0.0321),
];

/// The gripper's capsule in `yumi_link_7_*` `[m]`.
pub const GRIPPER_CAPSULE: ([f64; 3], [f64; 3], f64) = ([0.0, 0.0004, 0.0354], [0.0001, 0.0, 0.0984], 0.0445);

/// Torso box corners in `yumi_body` `[m]`.
pub const TORSO_BOX: ([f64; 3], [f64; 3]) = ([-0.3607, -0.1997, -0.1], [0.1349, 0.1997, 0.4709]);
/// Pedestal box corners in `base_link` `[m]`.
pub const PEDESTAL_BOX: ([f64; 3], [f64; 3]) = ([-0.10, -0.20, 0.28], [0.40, 0.20, 0.43]);
/// Chassis box corners in `base_link` `[m]`.
pub const CHASSIS_BOX: ([f64; 3], [f64; 3]) = ([-0.48, -0.3965, -0.026], [0.48, 0.3965, 0.28]);

/// Ids of the robot's bodies in [`robot_shapes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bodies {
    /// `yumi_link_1_l` … `yumi_link_7_l`.
    pub links_l: [BodyId; 7],
    /// `yumi_link_1_r` … `yumi_link_7_r`.
    pub links_r: [BodyId; 7],
    /// Left gripper.
    pub gripper_l: BodyId,
    /// Right gripper.
    pub gripper_r: BodyId,
    /// The YuMi torso box.
    pub torso: BodyId,
    /// The pedestal box.
    pub pedestal: BodyId,
    /// The chassis box.
    pub chassis: BodyId,
    /// The held object (inactive until grasped; a placeholder shape).
    pub held_object: BodyId,
}

fn capsule((p0, p1, r): ([f64; 3], [f64; 3], f64)) -> Result<Shape> {
    Ok(Shape::Capsule(Capsule::new(
        Vec3::from_array(p0),
        Vec3::from_array(p1),
        r,
    )?))
}

fn cuboid((min, max): ([f64; 3], [f64; 3])) -> Result<Shape> {
    Ok(Shape::Cuboid(Cuboid::from_corners(
        Pose::IDENTITY,
        Vec3::from_array(min),
        Vec3::from_array(max),
    )?))
}

/// The robot's bodies: 7 link capsules and a gripper capsule per arm, the
/// torso, pedestal and chassis boxes, and an inactive held-object slot on
/// the right tool frame.
pub fn robot_shapes(model: &Model) -> Result<(RobotShapes, Bodies)> {
    let frames = Frames::resolve(model)?;
    let mut shapes = RobotShapes::new();
    let links =
        |side: &str, ids: [crate::kinematics::FrameId; 7], s: &mut RobotShapes| -> Result<[BodyId; 7]> {
            let mut out = [BodyId(0); 7];
            for k in 0..7 {
                out[k] = s.add(
                    format!("yumi_link_{}_{side}", k + 1),
                    ids[k],
                    capsule(LINK_CAPSULES[k])?,
                );
            }
            Ok(out)
        };
    let links_l = links("l", frames.links_l, &mut shapes)?;
    let links_r = links("r", frames.links_r, &mut shapes)?;
    let gripper_l = shapes.add("gripper_l", frames.links_l[6], capsule(GRIPPER_CAPSULE)?);
    let gripper_r = shapes.add("gripper_r", frames.links_r[6], capsule(GRIPPER_CAPSULE)?);
    let torso = shapes.add("torso", frames.body, cuboid(TORSO_BOX)?);
    let pedestal = shapes.add("pedestal", frames.base, cuboid(PEDESTAL_BOX)?);
    let chassis = shapes.add("chassis", frames.base, cuboid(CHASSIS_BOX)?);
    let held_object = shapes.add("held_object", frames.tcp_r, cuboid(([-0.01; 3], [0.01; 3]))?);
    shapes.set_active(held_object, false);
    Ok((
        shapes,
        Bodies {
            links_l,
            links_r,
            gripper_l,
            gripper_r,
            torso,
            pedestal,
            chassis,
            held_object,
        },
    ))
}
