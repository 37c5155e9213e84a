//! Kinematics: chains, the mobile base and the whole-body model.
//!
//! - [`KinematicChain`]: joint positions → link poses and geometric point
//!   Jacobians, implemented by [`UrdfChain`] (a serial chain read from any
//!   URDF) and [`PlanarBase`] (an omnidirectional base: x, y, yaw).
//! - [`WholeBody`]: the immutable model of a dual-arm robot on a planar base,
//!   with the joint layout `[q_l, q_r, q_m]` defined in one place, and
//!   [`Configuration`], the per-cycle state computed from q once.
//!
//! Jacobians are 6×n, rows `[vx vy vz wx wy wz]` ([`Jacobian`]): for a
//! revolute joint with unit axis `a` through the point `o`, the column of a
//! point `p` is `[a × (p − o); a]`; for a prismatic joint it is `[a; 0]`.

mod base;
mod chain;
pub mod inspect;
mod jacobian;
mod urdf;
mod whole_body;

pub use base::PlanarBase;
pub use chain::{JointLimit, KinematicChain, LinkId};
pub use jacobian::Jacobian;
pub use urdf::{JointKind, UrdfChain};
pub use whole_body::{Configuration, FrameId, WholeBody};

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
