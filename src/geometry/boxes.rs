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
    let axis = match segment_cuboid_apart(a.p0, a.p1, b) {
        Some(axis) => axis,
        None => segment_cuboid_contact(a, b),
    };
    Distance {
        distance: axis.distance - a.radius,
        point_a: axis.point_a - axis.normal * a.radius,
        ..axis
    }
}

/// The signed distance between the capsule's axis and the box, through
/// parry (for an axis touching or entering the box).
fn segment_cuboid_contact(a: &Capsule, b: &Cuboid) -> Distance {
    let (pose_b, shape_b) = to_parry_cuboid(b);
    signed_contact(
        &PPose::IDENTITY,
        &to_parry_axis(a),
        &pose_b,
        &shape_b,
        (a.p0 + a.p1) * 0.5,
        b.centre(),
    )
}

/// A segment apart from a box is nearer to it than this only through
/// rounding: the segment is treated as touching it `[m]`.
const APART: f64 = 1e-9;

/// The distance between the segment `p0`–`p1` and the box, in closed form,
/// if they are apart (`None` if the segment touches or enters it).
///
/// In the box's frame the squared distance from the point `x(t) = c + t e`
/// of the segment is `Σₖ max(0, |xₖ(t)| − hₖ)²`: convex and piecewise
/// quadratic in `t`, with breaks where a coordinate crosses a face's plane.
/// On each piece it is one quadratic, minimised in closed form; the least
/// of the pieces' minima is the distance.
pub(crate) fn segment_cuboid_apart(p0: Vec3, p1: Vec3, b: &Cuboid) -> Option<Distance> {
    let box_from_frame = b.frame_from_box.inverse();
    let c = box_from_frame.transform_point(p0).to_array();
    let e = (box_from_frame.transform_point(p1) - box_from_frame.transform_point(p0)).to_array();
    let h = b.half_extents.to_array();
    // The breaks inside (0, 1), and the ends.
    let mut breaks = [0.0; 8];
    let mut count = 0;
    breaks[count] = 0.0;
    count += 1;
    for k in 0..3 {
        if e[k] != 0.0 {
            for face in [-h[k], h[k]] {
                let t = (face - c[k]) / e[k];
                if t > 0.0 && t < 1.0 {
                    breaks[count] = t;
                    count += 1;
                }
            }
        }
    }
    breaks[count] = 1.0;
    count += 1;
    let breaks = &mut breaks[..count];
    breaks.sort_by(f64::total_cmp);
    let squared = |t: f64| -> f64 {
        (0..3)
            .map(|k| {
                let x = c[k] + t * e[k];
                (x.abs() - h[k]).max(0.0).powi(2)
            })
            .sum()
    };
    let (mut best_t, mut best) = (0.0, squared(0.0));
    for piece in breaks.windows(2) {
        let (t0, t1) = (piece[0], piece[1]);
        if t1 <= t0 {
            continue;
        }
        // On this piece each coordinate stays on one side of its slab:
        // beyond a face (contributing (xₖ − faceₖ)²) or between them (0).
        let mid = 0.5 * (t0 + t1);
        let (mut curvature, mut slope) = (0.0, 0.0);
        for k in 0..3 {
            let x = c[k] + mid * e[k];
            if x.abs() > h[k] {
                let face = h[k].copysign(x);
                curvature += e[k] * e[k];
                slope += e[k] * (c[k] - face);
            }
        }
        let t = if curvature > 0.0 {
            (-slope / curvature).clamp(t0, t1)
        } else {
            t0
        };
        let value = squared(t);
        if value < best {
            (best_t, best) = (t, value);
        }
    }
    let distance = best.sqrt();
    if distance.is_nan() || distance <= APART {
        return None;
    }
    let on_segment = Vec3::new(c[0] + best_t * e[0], c[1] + best_t * e[1], c[2] + best_t * e[2]);
    let on_box = Vec3::new(
        on_segment.x.clamp(-h[0], h[0]),
        on_segment.y.clamp(-h[1], h[1]),
        on_segment.z.clamp(-h[2], h[2]),
    );
    let frame_from_box = &b.frame_from_box;
    let (point_a, point_b) = (
        frame_from_box.transform_point(on_segment),
        frame_from_box.transform_point(on_box),
    );
    Some(Distance {
        distance,
        point_a,
        point_b,
        normal: frame_from_box.transform_vector((on_segment - on_box) * (1.0 / distance)),
    })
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
