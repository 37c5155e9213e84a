//! Shapes and distances, for the self-collision constraint (eq. 6) and for
//! ground truth in the simulator.
//!
//! Two shapes cover the robot and its world: [`Capsule`] (a segment swept by
//! a ball: links, grippers, the held object, a walking person) and
//! [`Cuboid`] (an oriented box: the YuMi body, the base, tables, shelves).
//! Every query returns a [`Distance`]: the signed distance, the witness
//! points on both surfaces and the unit normal from the second shape to the
//! first, so that `n = (p_i − p_j)/d` is the eq. (6) normal for the pair
//! `(i, j)`.
//!
//! Capsule–capsule uses the closed-form segment–segment distance
//! ([`segment_closest_points`], [`capsule_capsule`]), which is many times
//! cheaper than a generic query. Queries involving a box go through
//! `parry3d-f64` ([`capsule_cuboid`], [`cuboid_cuboid`], [`point_cuboid`]).
//! All shapes and results are in one common frame chosen by the caller.
//! Closed-form ray casts against both shapes are in [`ray`]. A point's
//! nearest point on a shape, a cone sensor's view of a shape and cheap
//! bounds (an axis-aligned box, a bounding sphere) are closed-form too, for
//! the constraints.

mod bounds;
mod boxes;
mod cone;
mod convert;
pub(crate) mod points;
pub mod ray;
mod segment;

pub use boxes::{capsule_cuboid, cuboid_cuboid, point_cuboid};
pub use ray::{Target, ray_capsule, ray_cuboid, ray_shape};
pub use segment::{SegmentClosest, capsule_capsule, segment_closest_points};

pub(crate) use bounds::{Aabb, bounding_sphere};
pub(crate) use cone::{cone_reaches, cone_reading};
pub(crate) use points::{
    aligned_box_back, aligned_box_finish, aligned_box_row, nearest_on_box_from, nearest_on_box_sides_from,
    nearest_point, point_distance, unit,
};

use crate::error::{Error, Result};
use crate::spatial::{Pose, Vec3};

/// The result of a distance query between shapes a and b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distance {
    /// Signed distance `[m]`: positive when apart, negative when
    /// penetrating (minus the penetration depth), zero when touching.
    pub distance: f64,
    /// Witness point on a's surface `[m]`.
    pub point_a: Vec3,
    /// Witness point on b's surface `[m]`.
    pub point_b: Vec3,
    /// Unit normal from b to a: `point_a − point_b = distance · normal`.
    /// When penetrating, it is the direction in which a would move to
    /// separate.
    pub normal: Vec3,
}

impl Distance {
    /// The same result seen from the other shape (a and b swapped).
    pub fn swapped(self) -> Distance {
        Distance {
            distance: self.distance,
            point_a: self.point_b,
            point_b: self.point_a,
            normal: -self.normal,
        }
    }
}

/// A capsule: the points within `radius` of the segment `p0 p1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// First end of the axis `[m]`.
    pub p0: Vec3,
    /// Second end of the axis `[m]` (may equal `p0`: a ball).
    pub p1: Vec3,
    /// Radius `[m]`, ≥ 0.
    pub radius: f64,
}

impl Capsule {
    /// A capsule from its axis ends and radius.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite entry,
    /// [`Error::InvalidParameter`] for a negative radius.
    pub fn new(p0: Vec3, p1: Vec3, radius: f64) -> Result<Self> {
        if !(p0.is_finite() && p1.is_finite() && radius.is_finite()) {
            return Err(Error::NonFinite {
                what: "capsule".into(),
            });
        }
        if radius < 0.0 {
            return Err(Error::InvalidParameter {
                name: "radius".into(),
                reason: format!("must be ≥ 0, got {radius}"),
            });
        }
        Ok(Capsule { p0, p1, radius })
    }

    /// The capsule with its axis mapped by `a_from_b` (self given in b).
    pub fn transformed(&self, a_from_b: &Pose) -> Capsule {
        Capsule {
            p0: a_from_b.transform_point(self.p0),
            p1: a_from_b.transform_point(self.p1),
            radius: self.radius,
        }
    }

    /// Length of the axis `[m]`.
    pub fn length(&self) -> f64 {
        (self.p1 - self.p0).norm()
    }
}

/// An oriented box: half extents along the axes of its own frame, placed by
/// `frame_from_box`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Pose of the box's centre frame in the common frame.
    pub frame_from_box: Pose,
    /// Half extents along the box's x, y, z axes `[m]`, each ≥ 0.
    pub half_extents: Vec3,
}

impl Cuboid {
    /// A box centred at `frame_from_box`'s origin.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite entry,
    /// [`Error::InvalidParameter`] for a negative half extent.
    pub fn new(frame_from_box: Pose, half_extents: Vec3) -> Result<Self> {
        if !(frame_from_box.is_finite() && half_extents.is_finite()) {
            return Err(Error::NonFinite { what: "box".into() });
        }
        if half_extents.x < 0.0 || half_extents.y < 0.0 || half_extents.z < 0.0 {
            return Err(Error::InvalidParameter {
                name: "half_extents".into(),
                reason: format!("must be ≥ 0, got {half_extents:?}"),
            });
        }
        Ok(Cuboid {
            frame_from_box,
            half_extents,
        })
    }

    /// The box spanning the corners `min` and `max` `[m]` (axis-aligned in
    /// frame b), then placed by `a_from_b`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite entry,
    /// [`Error::InvalidParameter`] if `min > max` on some axis.
    pub fn from_corners(a_from_b: Pose, min: Vec3, max: Vec3) -> Result<Self> {
        let half = (max - min) * 0.5;
        if half.is_finite() && (half.x < 0.0 || half.y < 0.0 || half.z < 0.0) {
            return Err(Error::InvalidParameter {
                name: "min, max".into(),
                reason: format!("min {min:?} exceeds max {max:?}"),
            });
        }
        let centre = (min + max) * 0.5;
        Cuboid::new(a_from_b * Pose::from_translation(centre), half)
    }

    /// The box placed by `a_from_b` (self given in frame b).
    pub fn transformed(&self, a_from_b: &Pose) -> Cuboid {
        Cuboid {
            frame_from_box: *a_from_b * self.frame_from_box,
            half_extents: self.half_extents,
        }
    }

    /// The centre `[m]`.
    pub fn centre(&self) -> Vec3 {
        self.frame_from_box.translation
    }
}

/// Either shape, for code that handles a mixed list (the robot's bodies,
/// the world's obstacles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A capsule.
    Capsule(Capsule),
    /// An oriented box.
    Cuboid(Cuboid),
}

impl Shape {
    /// The shape placed by `a_from_b` (self given in frame b).
    pub fn transformed(&self, a_from_b: &Pose) -> Shape {
        match self {
            Shape::Capsule(c) => Shape::Capsule(c.transformed(a_from_b)),
            Shape::Cuboid(c) => Shape::Cuboid(c.transformed(a_from_b)),
        }
    }

    /// True if every number of the shape is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Shape::Capsule(c) => c.p0.is_finite() && c.p1.is_finite() && c.radius.is_finite(),
            Shape::Cuboid(c) => c.frame_from_box.is_finite() && c.half_extents.is_finite(),
        }
    }
}

/// The distance between any two shapes: closed form for two capsules,
/// `parry3d-f64` otherwise.
pub fn distance(a: &Shape, b: &Shape) -> Distance {
    match (a, b) {
        (Shape::Capsule(a), Shape::Capsule(b)) => capsule_capsule(a, b),
        (Shape::Capsule(a), Shape::Cuboid(b)) => capsule_cuboid(a, b),
        (Shape::Cuboid(a), Shape::Capsule(b)) => capsule_cuboid(b, a).swapped(),
        (Shape::Cuboid(a), Shape::Cuboid(b)) => cuboid_cuboid(a, b),
    }
}

#[cfg(test)]
mod tests;
