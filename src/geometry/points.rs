//! A point against one shape: the nearest surface point and the signed
//! distance, in closed form (no `parry3d-f64` query), for the
//! self-measurement filter and the obstacle dampers.

use super::{Cuboid, Shape};
use crate::spatial::{Pose, Vec3};

/// The point of `shape`'s surface nearest to `p` and the signed distance
/// from it (negative inside) `[m]`.
pub fn nearest_point(p: Vec3, shape: &Shape) -> (Vec3, f64) {
    match shape {
        Shape::Capsule(c) => {
            let axis = c.p1 - c.p0;
            let len2 = axis.norm_squared();
            let t = if len2 > 0.0 {
                ((p - c.p0).dot(axis) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let on_axis = c.p0 + axis * t;
            let out = (p - on_axis).try_normalize().unwrap_or(Vec3::Z);
            (on_axis + out * c.radius, (p - on_axis).norm() - c.radius)
        }
        Shape::Cuboid(b) => nearest_on_box(p, b),
    }
}

/// Closed-form nearest surface point of a box and the signed distance
/// (negative inside): clamp into the box in its own frame; inside, push out
/// through the nearest face.
pub(crate) fn nearest_on_box(p: Vec3, b: &Cuboid) -> (Vec3, f64) {
    nearest_on_box_from(p, b, &b.frame_from_box.inverse())
}

/// [`nearest_point`] on a box whose inverse pose `box_from_frame` is known
/// (one inverse for many points).
#[inline]
pub(crate) fn nearest_on_box_from(p: Vec3, b: &Cuboid, box_from_frame: &Pose) -> (Vec3, f64) {
    nearest_on_box_through(p, b, box_from_frame, |_| true)
}

/// [`nearest_on_box_from`] for a box that can only slide at right angles
/// to `up` (a box on a planar base, `up` its vertical): a point inside
/// leaves through the nearest face whose normal is not (nearly) along `up`
/// — the base cannot lift the box off it.
pub(crate) fn nearest_on_box_sides_from(p: Vec3, b: &Cuboid, box_from_frame: &Pose, up: Vec3) -> (Vec3, f64) {
    let r = b.frame_from_box.rotation;
    // At most one axis of a rotation is this near a unit vector.
    nearest_on_box_through(p, b, box_from_frame, |k| r.col(k).dot(up).abs() < 0.9)
}

/// The box's point nearest to `p` and the signed distance; inside, through
/// the nearest face among the axes `through` admits (all if it admits none).
#[inline]
fn nearest_on_box_through(
    p: Vec3,
    b: &Cuboid,
    box_from_frame: &Pose,
    through: impl Fn(usize) -> bool,
) -> (Vec3, f64) {
    let local = box_from_frame.transform_point(p);
    let h = b.half_extents;
    let clamped = Vec3::new(
        local.x.clamp(-h.x, h.x),
        local.y.clamp(-h.y, h.y),
        local.z.clamp(-h.z, h.z),
    );
    let outside = local - clamped;
    if outside.norm_squared() > 0.0 {
        return (b.frame_from_box.transform_point(clamped), outside.norm());
    }
    let (depth, on_face) = nearest_face_inside(local, h, through);
    (b.frame_from_box.transform_point(on_face), -depth)
}

/// For a point `local` inside a box of half extents `half` (in the box's
/// axes, from its centre): the depth of the nearest face among the axes
/// `through` admits (all if it admits none; the first on a tie) and the
/// point's projection onto that face.
#[inline]
fn nearest_face_inside(local: Vec3, half: Vec3, through: impl Fn(usize) -> bool) -> (f64, Vec3) {
    let depth = [
        half.x - local.x.abs(),
        half.y - local.y.abs(),
        half.z - local.z.abs(),
    ];
    let nearest = |axes: &mut dyn Iterator<Item = usize>| axes.min_by(|&i, &j| depth[i].total_cmp(&depth[j]));
    let axis = nearest(&mut (0..3).filter(|&k| through(k)))
        .or_else(|| nearest(&mut (0..3)))
        .unwrap_or(0);
    let mut on_face = local.to_array();
    on_face[axis] = half.to_array()[axis].copysign(on_face[axis]);
    (depth[axis], Vec3::from_array(on_face))
}

/// Signed distance from a point to a shape (negative inside) `[m]`.
pub fn point_distance(p: Vec3, shape: &Shape) -> f64 {
    nearest_point(p, shape).1
}

/// The unit vector along axis `k`.
pub(crate) fn unit(k: usize) -> Vec3 {
    [Vec3::X, Vec3::Y, Vec3::Z][k]
}

/// For a point at `local` from the centre `centre` of a box fixed on a
/// planar base with the base's axes and half extents `half` (all in the
/// base's frame): its signed distance to the box and the base columns
/// `(n_u, n_w, n·(ẑ × p))` of the distance's rate, all in base axes.
/// Outside the box, `p` is the box's point nearest to the point and `n`
/// the unit vector from the point to it. Inside (within the box's height),
/// the distance is minus the depth of the nearer side face — a planar base
/// cannot lift the box off the point, only slide it out sideways — `p` is
/// the point's projection onto that face and `n` the unit vector from `p`
/// to the point. `None` on the surface.
pub(crate) fn aligned_box_row(local: Vec3, centre: Vec3, half: Vec3) -> Option<(f64, [f64; 3])> {
    if !local.is_finite() {
        return None;
    }
    let (clamped, back) = aligned_box_back(local, half);
    let gap = back.norm();
    if gap > 1e-9 {
        return aligned_box_finish(centre, clamped, back, gap, 1.0 / gap);
    }
    // Through the side faces, x and y.
    let (depth, on_face) = nearest_face_inside(local, half, |k| k < 2);
    if !(depth > 1e-9 && half.z - local.z.abs() > 1e-9) {
        return None;
    }
    aligned_box_finish(centre, on_face, local - on_face, depth, 1.0 / depth).map(|(d, row)| (-d, row))
}

/// The first part of [`aligned_box_row`]: the box point nearest to `local`
/// and the way back to it from `local`, `(clamped, back)`.
pub(crate) fn aligned_box_back(local: Vec3, half: Vec3) -> (Vec3, Vec3) {
    let clamped = Vec3::new(
        local.x.clamp(-half.x, half.x),
        local.y.clamp(-half.y, half.y),
        local.z.clamp(-half.z, half.z),
    );
    (clamped, clamped - local)
}

/// The rest of [`aligned_box_row`] from [`aligned_box_back`], with
/// `gap = ‖back‖` and `inv = 1 / gap` (taken for many points at once, the
/// square roots and divisions do not wait on each other).
pub(crate) fn aligned_box_finish(
    centre: Vec3,
    clamped: Vec3,
    back: Vec3,
    gap: f64,
    inv: f64,
) -> Option<(f64, [f64; 3])> {
    if gap <= 1e-9 {
        return None;
    }
    let normal = back * inv;
    let on_box = centre + clamped;
    Some((
        gap,
        [normal.x, normal.y, on_box.x * normal.y - on_box.y * normal.x],
    ))
}
