//! A cone sensor's field of view against one shape: the reading it would
//! give, and whether the shape enters the cone.

use super::bounds::bounding_sphere;
use super::ray::SURFACE_TOLERANCE;
use super::{Capsule, Shape, distance, ray_shape, segment_closest_points};
use crate::spatial::Vec3;

/// The nearest hit of `shape` inside the cone of half-angle
/// `atan(tan_half)` about `dir` from `origin` (the axis and two rings of 8
/// rays, at the full and half angle), up to `range` `[m]`; the axis ray
/// alone for `tan_half = 0`.
pub(crate) fn cone_reading(origin: Vec3, dir: Vec3, tan_half: f64, shape: &Shape, range: f64) -> Option<f64> {
    if tan_half == 0.0 {
        return ray_shape(origin, dir, shape, range);
    }
    // Cheap reject: every ray's points up to `range` lie within
    // `range · tan_half` of the axis segment (for a unit `dir`), so none
    // can hit a shape whose bounding sphere is farther from it.
    if range.is_finite() && (dir.norm_squared() - 1.0).abs() <= 1e-12 {
        let (centre, radius) = bounding_sphere(shape);
        let rough = segment_closest_points(origin, origin + dir * range, centre, centre);
        if rough.distance > radius + range * tan_half + 10.0 * SURFACE_TOLERANCE {
            return None;
        }
    }
    let axis = ray_shape(origin, dir, shape, range);
    // Two unit vectors normal to the axis.
    let helper = if dir.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let u = dir.cross(helper).try_normalize().unwrap_or(Vec3::Z);
    let w = dir.cross(u);
    let mut best = axis;
    for k in 0..8 {
        let (s, c) = (k as f64 * std::f64::consts::FRAC_PI_4).sin_cos();
        for scale in [0.5, 1.0] {
            let off = (u * c + w * s) * (tan_half * scale);
            let Some(ray) = (dir + off).try_normalize() else {
                continue;
            };
            if let Some(t) = ray_shape(origin, ray, shape, range) {
                best = Some(best.map_or(t, |b| b.min(t)));
            }
        }
    }
    best
}

/// True if `shape` comes inside the cone of half-angle `atan(tan_half)`
/// about the axis from `origin` along `dir`, within `length` of the origin
/// (widened by `margin`). The test uses the point of the axis segment
/// nearest to the shape: the shape is in the cone if its gap to the axis is
/// at most the cone's radius there. `sphere` is a sphere holding the shape
/// (centre, radius), for a cheap reject.
pub(crate) fn cone_reaches(
    origin: Vec3,
    dir: Vec3,
    length: f64,
    tan_half: f64,
    margin: f64,
    sphere: (Vec3, f64),
    shape: &Shape,
) -> bool {
    let end = origin + dir * length;
    // Cheap reject: the bounding sphere against the cone's enclosing capsule.
    let rough = segment_closest_points(origin, end, sphere.0, sphere.0);
    if rough.distance > sphere.1 + length * tan_half + margin {
        return false;
    }
    let axis = Capsule {
        p0: origin,
        p1: end,
        radius: 0.0,
    };
    let d = distance(&Shape::Capsule(axis), shape);
    let along = (d.point_a - origin).dot(dir).clamp(0.0, length);
    d.distance <= along * tan_half + margin
}
