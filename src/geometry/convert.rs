//! Conversions between this crate's spatial types and `parry3d-f64`'s
//! (glam-based) ones. The only place that knows parry's math types.

use parry3d_f64::math::{Pose as PPose, Rotation, Vector};
use parry3d_f64::shape::{Cuboid as PCuboid, Segment};

use super::{Capsule, Cuboid};
use crate::spatial::{Pose, Vec3};

/// Our vector as parry's.
pub(crate) fn to_parry_vec(v: Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// Parry's vector as ours.
pub(crate) fn from_parry_vec(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// Our pose as parry's (its quaternion is stored scalar last).
pub(crate) fn to_parry_pose(p: &Pose) -> PPose {
    let q = p.quat();
    PPose::from_parts(
        to_parry_vec(p.translation),
        Rotation::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

/// A capsule's axis as a parry segment at the identity pose (its ends are
/// already in the common frame).
pub(crate) fn to_parry_axis(c: &Capsule) -> Segment {
    Segment::new(to_parry_vec(c.p0), to_parry_vec(c.p1))
}

/// A capsule as a parry shape at the identity pose.
#[cfg(test)]
pub(crate) fn to_parry_capsule(c: &Capsule) -> parry3d_f64::shape::Capsule {
    parry3d_f64::shape::Capsule::new(to_parry_vec(c.p0), to_parry_vec(c.p1), c.radius)
}

/// A box as a parry shape and its pose.
pub(crate) fn to_parry_cuboid(b: &Cuboid) -> (PPose, PCuboid) {
    (
        to_parry_pose(&b.frame_from_box),
        PCuboid::new(to_parry_vec(b.half_extents)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Quat;

    #[test]
    fn poses_map_points_alike() {
        let q = Quat::from_axis_angle(Vec3::new(0.0, 0.6, -0.8), 2.1);
        let ours = Pose::from_parts(Vec3::new(0.3, -1.0, 2.0), q);
        let theirs = to_parry_pose(&ours);
        let p = Vec3::new(-0.7, 0.2, 0.9);
        let d = from_parry_vec(theirs.transform_point(to_parry_vec(p))) - ours.transform_point(p);
        assert!(d.norm() < 1e-14, "{d:?}");
    }
}
