//! Kinematics: the robot model and its per-cycle state.
//!
//! - [`Model`]: an immutable kinematic tree read from any URDF on a
//!   [`Base`] chosen in code (fixed, planar, differential drive, floating),
//!   built with [`Model::from_urdf_str`] or [`ModelBuilder`] (locked joints,
//!   variable order, extra frames). Frames and variables are addressed by
//!   ids resolved once ([`FrameId`], [`JointId`]) that carry their model's
//!   identity.
//! - [`Configuration`]: forward kinematics of every frame at one q,
//!   computed once; poses in `{w}` and `{m}`, point Jacobians in world,
//!   base and frame axes, the centre of mass.
//! - [`KinematicChain`] / [`UrdfChain`]: a single serial chain between two
//!   links of a URDF (used by `inspect_urdf`).
//!
//! Jacobians are 6×nv, rows `[vx vy vz wx wy wz]` ([`Jacobian`]): for a
//! revolute joint with unit axis `a` through the point `o`, the column of a
//! point `p` is `[a × (p − o); a]`; for a prismatic joint it is `[a; 0]`; a
//! mimic joint adds its multiplier times its own column to its leader's.

mod chain;
mod configuration;
pub mod inspect;
mod jacobian;
mod model;
mod urdf;
mod urdf_names;
mod urdf_tree;

pub use chain::{JointLimit, KinematicChain, LinkId};
pub use configuration::Configuration;
pub use jacobian::Jacobian;
pub use model::{Base, FrameId, JointId, Model, ModelBuilder, ModelId, Primitive};
pub use urdf::{JointKind, UrdfChain};

use crate::spatial::Vec3;

/// The Jacobian column `(v, ω)` that a joint of `kind` with unit `axis`
/// through `origin` gives the point `p` (all in one frame).
pub(crate) fn joint_column(kind: JointKind, axis: Vec3, origin: Vec3, p: Vec3) -> (Vec3, Vec3) {
    match kind {
        JointKind::Revolute => (axis.cross(p - origin), axis),
        JointKind::Prismatic => (axis, Vec3::ZERO),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_columns_follow_the_lever_arm_rule() {
        let (v, w) = joint_column(
            JointKind::Revolute,
            Vec3::Z,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 2.0, 5.0),
        );
        assert_eq!((v, w), (Vec3::new(-2.0, 0.0, 0.0), Vec3::Z));
        let (v, w) = joint_column(JointKind::Prismatic, Vec3::Y, Vec3::X, Vec3::new(3.0, 1.0, 0.0));
        assert_eq!((v, w), (Vec3::Y, Vec3::ZERO));
    }
}
