//! Closed-form ray casts against the two shapes of [`crate::geometry`], for
//! the simulated sensors and the known-object test of the proximity
//! constraint.
//!
//! A ray starts at `origin` and runs along the unit `direction`; a cast
//! returns the entry distance `t ≥ 0` `[m]` of the first point of the shape
//! on the ray, if it is at most `max_range`. A ray whose origin lies inside
//! a shape or on its surface (within [`SURFACE_TOLERANCE`]) ignores that
//! shape: a sensor looks out through its own housing.
//!
//! - Box: the slab test in the box's own frame.
//! - Capsule: the first entry into the finite cylinder's side or into one
//!   of the two end balls (the cylinder's flat ends lie inside the balls).
//!
//! Quadratics are solved in the cancellation-free form `t = c / (−b + √Δ)`
//! so that far rays keep their precision. [`Target`] prepares a shape for
//! many casts (the box's inverse rotation, a bounding sphere for an early
//! out).

use crate::geometry::{Capsule, Cuboid, Shape};
use crate::spatial::{Mat3, Vec3};

/// Distance within which a ray origin counts as on a shape's surface `[m]`.
pub const SURFACE_TOLERANCE: f64 = 1e-9;

/// A shape prepared for ray casting, with its bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    prepared: Prepared,
    centre: Vec3,
    radius: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Prepared {
    Cuboid {
        box_from_frame: Mat3,
        half: Vec3,
    },
    Capsule {
        p0: Vec3,
        p1: Vec3,
        axis: Vec3,
        length: f64,
        radius: f64,
    },
}

impl Target {
    /// Prepares `shape` (in the frame the rays will be given in).
    pub fn new(shape: &Shape) -> Target {
        match shape {
            Shape::Cuboid(b) => Target {
                prepared: Prepared::Cuboid {
                    box_from_frame: b.frame_from_box.rotation.transpose(),
                    half: b.half_extents,
                },
                centre: b.centre(),
                radius: b.half_extents.norm(),
            },
            Shape::Capsule(c) => {
                let d = c.p1 - c.p0;
                let length = d.norm();
                let axis = if length > 0.0 { d * (1.0 / length) } else { Vec3::Z };
                Target {
                    prepared: Prepared::Capsule {
                        p0: c.p0,
                        p1: c.p1,
                        axis,
                        length,
                        radius: c.radius,
                    },
                    centre: (c.p0 + c.p1) * 0.5,
                    radius: 0.5 * length + c.radius,
                }
            }
        }
    }

    /// The bounding sphere: centre `[m]` and radius `[m]`.
    pub fn bounding_sphere(&self) -> (Vec3, f64) {
        (self.centre, self.radius)
    }

    /// False if the ray cannot reach the bounding sphere within
    /// `max_range` (a cheap test before [`cast`](Target::cast)).
    #[inline]
    pub fn may_hit(&self, origin: Vec3, direction: Vec3, max_range: f64) -> bool {
        let w = self.centre - origin;
        let r2 = self.radius * self.radius;
        let w2 = w.norm_squared();
        if w2 <= r2 {
            return true;
        }
        let tc = w.dot(direction);
        tc >= 0.0 && w2 - tc * tc <= r2 && tc - self.radius <= max_range
    }

    /// The entry distance `[m]` of the ray into the shape, if within
    /// `max_range`; `None` if it misses or starts inside or on the surface.
    #[inline]
    pub fn cast(&self, origin: Vec3, direction: Vec3, max_range: f64) -> Option<f64> {
        if !self.may_hit(origin, direction, max_range) {
            return None;
        }
        let t = match self.prepared {
            Prepared::Cuboid { box_from_frame, half } => cast_box(
                box_from_frame * (origin - self.centre),
                box_from_frame * direction,
                half,
            ),
            Prepared::Capsule {
                p0,
                p1,
                axis,
                length,
                radius,
            } => cast_capsule(origin, direction, p0, p1, axis, length, radius),
        }?;
        (t <= max_range).then_some(t)
    }
}

/// Ray cast against a box: the entry distance `[m]` up to `max_range`, or
/// `None` (missed, or the origin is inside or on the surface).
pub fn ray_cuboid(origin: Vec3, direction: Vec3, b: &Cuboid, max_range: f64) -> Option<f64> {
    Target::new(&Shape::Cuboid(*b)).cast(origin, direction, max_range)
}

/// Ray cast against a capsule: the entry distance `[m]` up to `max_range`,
/// or `None` (missed, or the origin is inside or on the surface).
pub fn ray_capsule(origin: Vec3, direction: Vec3, c: &Capsule, max_range: f64) -> Option<f64> {
    Target::new(&Shape::Capsule(*c)).cast(origin, direction, max_range)
}

/// Ray cast against either shape (see [`ray_cuboid`], [`ray_capsule`]).
pub fn ray_shape(origin: Vec3, direction: Vec3, shape: &Shape, max_range: f64) -> Option<f64> {
    Target::new(shape).cast(origin, direction, max_range)
}

/// Slab test with the ray in the box's frame (centre at the origin).
fn cast_box(o: Vec3, d: Vec3, half: Vec3) -> Option<f64> {
    let tol = SURFACE_TOLERANCE;
    if o.x.abs() <= half.x + tol && o.y.abs() <= half.y + tol && o.z.abs() <= half.z + tol {
        return None;
    }
    let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..3 {
        let (oi, di, hi) = (o[i], d[i], half[i]);
        if di == 0.0 {
            if oi.abs() > hi {
                return None;
            }
            continue;
        }
        let inv = 1.0 / di;
        let (mut t0, mut t1) = ((-hi - oi) * inv, (hi - oi) * inv);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        near = near.max(t0);
        far = far.min(t1);
        if near > far || far < 0.0 {
            return None;
        }
    }
    Some(near.max(0.0))
}

/// Entry into a ball of radius `r` at `c`, for an origin outside it.
#[inline]
fn cast_ball(o: Vec3, d: Vec3, c: Vec3, r: f64) -> Option<f64> {
    let w = o - c;
    let b = w.dot(d);
    let cc = w.norm_squared() - r * r;
    if b >= 0.0 || cc < 0.0 {
        return None;
    }
    let disc = b * b - cc;
    (disc >= 0.0).then(|| cc / (-b + disc.sqrt()))
}

fn cast_capsule(o: Vec3, d: Vec3, p0: Vec3, p1: Vec3, axis: Vec3, length: f64, r: f64) -> Option<f64> {
    let w = o - p0;
    let s = w.dot(axis);
    let closest = p0 + axis * s.clamp(0.0, length);
    if (o - closest).norm() <= r + SURFACE_TOLERANCE {
        return None;
    }
    let mut best = f64::INFINITY;
    if length > 0.0 {
        // The side: |w⊥ + t d⊥|² = r², with ⊥ the part normal to the axis.
        let dn = d - axis * d.dot(axis);
        let wn = w - axis * s;
        let a = dn.norm_squared();
        let b = wn.dot(dn);
        let c = wn.norm_squared() - r * r;
        if a > 1e-300 && b < 0.0 && c >= 0.0 {
            let disc = b * b - a * c;
            if disc >= 0.0 {
                let t = c / (-b + disc.sqrt());
                let y = s + t * d.dot(axis);
                if (0.0..=length).contains(&y) {
                    best = t;
                }
            }
        }
    }
    for centre in [p0, p1] {
        if let Some(t) = cast_ball(o, d, centre, r) {
            best = best.min(t);
        }
    }
    best.is_finite().then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Pose;

    #[test]
    fn hand_worked_box_and_capsule_hits() {
        let b = Cuboid::new(
            Pose::from_translation(Vec3::new(2.0, 0.0, 0.0)),
            Vec3::new(0.5, 1.0, 1.0),
        )
        .unwrap();
        assert_eq!(ray_cuboid(Vec3::ZERO, Vec3::X, &b, 10.0), Some(1.5));
        assert_eq!(ray_cuboid(Vec3::ZERO, Vec3::X, &b, 1.4), None);
        assert_eq!(ray_cuboid(Vec3::ZERO, -Vec3::X, &b, 10.0), None);
        let c = Capsule::new(Vec3::new(1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0), 0.25).unwrap();
        assert!((ray_capsule(Vec3::ZERO, Vec3::X, &c, 10.0).unwrap() - 0.75).abs() < 1e-15);
        // Straight down onto the top ball.
        let t = ray_capsule(Vec3::new(1.0, 0.0, 3.0), -Vec3::Z, &c, 10.0).unwrap();
        assert!((t - 1.75).abs() < 1e-15);
    }

    #[test]
    fn a_ray_from_inside_or_on_the_surface_ignores_the_shape() {
        let b = Cuboid::new(Pose::IDENTITY, Vec3::new(0.5, 0.5, 0.5)).unwrap();
        assert_eq!(ray_cuboid(Vec3::ZERO, Vec3::X, &b, 10.0), None);
        assert_eq!(ray_cuboid(Vec3::new(0.5, 0.0, 0.0), -Vec3::X, &b, 10.0), None);
        let c = Capsule::new(Vec3::ZERO, Vec3::Z, 0.1).unwrap();
        assert_eq!(ray_capsule(Vec3::new(0.0, 0.0, 0.5), Vec3::Y, &c, 10.0), None);
        assert_eq!(ray_capsule(Vec3::new(0.1, 0.0, 0.5), -Vec3::X, &c, 10.0), None);
        assert_eq!(ray_capsule(Vec3::new(0.0, 0.0, 1.1), Vec3::Z, &c, 10.0), None);
    }
}
