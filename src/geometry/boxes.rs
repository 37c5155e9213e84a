//! Queries involving a box, through `parry3d-f64`.

use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query::{self, PointQuery};
use parry3d_f64::shape::Shape as PShape;

use super::convert::{from_parry_vec, to_parry_axis, to_parry_cuboid, to_parry_vec};
use super::{Capsule, Cuboid, Distance};
use crate::spatial::Vec3;

/// Signed distance between a capsule (a) and a box (b).
///
/// Computed as the signed distance between the capsule's axis and the box,
/// minus the radius, which is exact for a segment swept by a ball. The
/// segment–box part is parry's `query::contact` (GJK when apart, EPA when
/// the axis enters the box); on these two polytopes it converges to about
/// 1e-9 m. The result is negative when the shapes overlap; see
/// [`Distance`] for the conventions.
///
/// # Panics
/// Only if parry stopped supporting segment–cuboid queries (a bug).
pub fn capsule_cuboid(a: &Capsule, b: &Cuboid) -> Distance {
    let (pose_b, shape_b) = to_parry_cuboid(b);
    let axis = signed_contact(
        &PPose::IDENTITY,
        &to_parry_axis(a),
        &pose_b,
        &shape_b,
        (a.p0 + a.p1) * 0.5,
        b.centre(),
    );
    Distance {
        distance: axis.distance - a.radius,
        point_a: axis.point_a - axis.normal * a.radius,
        ..axis
    }
}

/// Signed distance between two boxes, through parry's `query::contact`
/// as in [`capsule_cuboid`].
///
/// # Panics
/// Only if parry stopped supporting cuboid–cuboid queries (a bug).
pub fn cuboid_cuboid(a: &Cuboid, b: &Cuboid) -> Distance {
    let (pose_a, shape_a) = to_parry_cuboid(a);
    let (pose_b, shape_b) = to_parry_cuboid(b);
    signed_contact(&pose_a, &shape_a, &pose_b, &shape_b, a.centre(), b.centre())
}

/// Signed distance from a point (a) to a box (b): positive outside,
/// negative inside (minus the depth below the nearest face).
///
/// `point_a` is the point itself, `point_b` the nearest point of the box's
/// surface; the normal points from the surface to the point outside, and
/// out through the nearest face inside or on the surface.
pub fn point_cuboid(p: Vec3, b: &Cuboid) -> Distance {
    let (pose_b, shape_b) = to_parry_cuboid(b);
    let proj = shape_b.project_point(&pose_b, to_parry_vec(p), false);
    let on_surface = from_parry_vec(proj.point);
    let gap = p - on_surface;
    let d = gap.norm();
    let normal = match gap.try_normalize() {
        Some(n) if proj.is_inside => -n,
        Some(n) => n,
        None => nearest_face_normal(p, b),
    };
    Distance {
        distance: if proj.is_inside { -d } else { d },
        point_a: p,
        point_b: on_surface,
        normal,
    }
}

/// Outward normal of the face of `b` nearest to the point `p` (in the
/// common frame).
fn nearest_face_normal(p: Vec3, b: &Cuboid) -> Vec3 {
    let local = b.frame_from_box.inverse().transform_point(p);
    let h = b.half_extents;
    let slack = [h.x - local.x.abs(), h.y - local.y.abs(), h.z - local.z.abs()];
    let mut axis = 0;
    for i in 1..3 {
        if slack[i] < slack[axis] {
            axis = i;
        }
    }
    let mut n = [0.0; 3];
    n[axis] = if local[axis] < 0.0 { -1.0 } else { 1.0 };
    b.frame_from_box.transform_vector(Vec3::from_array(n))
}

/// Parry's contact query with an unbounded prediction distance, so that it
/// reports separated shapes too, mapped to [`Distance`] (normal from b to
/// a). `centre_a`, `centre_b` orient the fallback normal.
fn signed_contact(
    pose_a: &PPose,
    shape_a: &dyn PShape,
    pose_b: &PPose,
    shape_b: &dyn PShape,
    centre_a: Vec3,
    centre_b: Vec3,
) -> Distance {
    let contact = query::contact(pose_a, shape_a, pose_b, shape_b, f64::INFINITY)
        .expect("parry supports capsule and cuboid contacts");
    match contact {
        Some(c) => Distance {
            distance: c.dist,
            point_a: from_parry_vec(c.point1),
            point_b: from_parry_vec(c.point2),
            normal: -from_parry_vec(c.normal1),
        },
        // Parry's EPA can give up on deep or degenerate overlaps; report a
        // contact at the midpoint of the centres.
        None => {
            let mid = (centre_a + centre_b) * 0.5;
            Distance {
                distance: 0.0,
                point_a: mid,
                point_b: mid,
                normal: (centre_a - centre_b).try_normalize().unwrap_or(Vec3::Z),
            }
        }
    }
}
