//! Cheap bounds for early rejects: an axis-aligned box grown by balls and a
//! shape's bounding sphere.

use super::Shape;
use crate::spatial::{Pose, Vec3};

/// An axis-aligned box in the frame of the points added to it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::EMPTY
    }
}

impl Aabb {
    /// The box holding nothing.
    pub(crate) const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// Grows the box to hold the ball of `radius` about `p`.
    pub(crate) fn add(&mut self, p: Vec3, radius: f64) {
        let (lo, hi) = (&mut self.min, &mut self.max);
        (lo[0], lo[1], lo[2]) = (
            lo[0].min(p.x - radius),
            lo[1].min(p.y - radius),
            lo[2].min(p.z - radius),
        );
        (hi[0], hi[1], hi[2]) = (
            hi[0].max(p.x + radius),
            hi[1].max(p.y + radius),
            hi[2].max(p.z + radius),
        );
    }

    /// A box in another frame holding this one: its corners through
    /// `to_from_this`.
    pub(crate) fn in_frame(&self, to_from_this: &Pose) -> Aabb {
        let mut out = Aabb::EMPTY;
        if self.min[0] > self.max[0] {
            return out;
        }
        for k in 0..8 {
            let pick = |axis: usize| {
                if k >> axis & 1 == 0 {
                    self.min[axis]
                } else {
                    self.max[axis]
                }
            };
            out.add(
                to_from_this.transform_point(Vec3::new(pick(0), pick(1), pick(2))),
                0.0,
            );
        }
        out
    }

    /// The squared distance from `p` to the box (0 inside).
    pub(crate) fn distance_squared(&self, p: Vec3) -> f64 {
        p.to_array()
            .into_iter()
            .enumerate()
            .map(|(k, c)| (self.min[k] - c).max(c - self.max[k]).max(0.0).powi(2))
            .sum()
    }
}

/// A sphere holding the shape: centre and radius `[m]`.
pub(crate) fn bounding_sphere(shape: &Shape) -> (Vec3, f64) {
    match shape {
        Shape::Capsule(c) => ((c.p0 + c.p1) * 0.5, 0.5 * (c.p1 - c.p0).norm() + c.radius),
        Shape::Cuboid(b) => (b.frame_from_box.translation, b.half_extents.norm()),
    }
}
