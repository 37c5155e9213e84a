//! The robot's collision bodies: shapes fixed on frames of the whole-body
//! model, for self-collision, for filtering self-measurements and for
//! ground truth.

use crate::error::{Error, Result};
use crate::geometry::{Capsule, Cuboid, Distance, Shape, distance};
use crate::kinematics::{Configuration, FrameId, Model, Primitive};
use crate::spatial::{Pose, Vec3};

/// One collision body: a shape given in the coordinates of `frame`.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name (`"yumi_link_4_r"`, `"gripper_l"`, `"held_object"`).
    pub name: String,
    /// The frame the shape is fixed on.
    pub frame: FrameId,
    /// The shape in that frame's coordinates.
    pub shape: Shape,
    /// An inactive body (e.g. a held object not yet grasped) takes part in
    /// no query.
    pub active: bool,
}

/// Identifies a body of a [`RobotShapes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// The robot's collision bodies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotShapes {
    bodies: Vec<Body>,
}

impl RobotShapes {
    /// No bodies.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an active body.
    pub fn add(&mut self, name: impl Into<String>, frame: FrameId, shape: Shape) -> BodyId {
        self.bodies.push(Body {
            name: name.into(),
            frame,
            shape,
            active: true,
        });
        BodyId(self.bodies.len() - 1)
    }

    /// The bodies, by [`BodyId`] order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// True if there are no bodies.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The body named `name`.
    ///
    /// # Errors
    /// [`Error::UnknownFrame`] listing the bodies.
    pub fn find(&self, name: &str) -> Result<BodyId> {
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .map(BodyId)
            .ok_or_else(|| Error::UnknownFrame {
                kind: "body",
                name: name.to_string(),
                available: crate::error::suggest(name, self.bodies.iter().map(|b| b.name.as_str())),
            })
    }

    /// The body `id`.
    pub fn body(&self, id: BodyId) -> &Body {
        &self.bodies[id.0]
    }

    /// Switches a body on or off.
    pub fn set_active(&mut self, id: BodyId, active: bool) {
        self.bodies[id.0].active = active;
    }

    /// Replaces a body's shape and frame (e.g. the held object once grasped).
    pub fn set_shape(&mut self, id: BodyId, frame: FrameId, shape: Shape) {
        let b = &mut self.bodies[id.0];
        b.frame = frame;
        b.shape = shape;
    }

    /// Every body's shape in `{m}` coordinates, into `out` (one per body,
    /// inactive ones included).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a body on a frame of another model.
    pub fn in_base(&self, config: &Configuration, out: &mut Vec<Shape>) -> Result<()> {
        self.check_frames(config)?;
        out.clear();
        out.extend(
            self.bodies
                .iter()
                .map(|b| b.shape.transformed(&config.base_pose(b.frame))),
        );
        Ok(())
    }

    /// Every body's shape in `{w}` coordinates, into `out`.
    ///
    /// # Errors
    /// As [`RobotShapes::in_base`].
    pub fn in_world(&self, config: &Configuration, out: &mut Vec<Shape>) -> Result<()> {
        self.check_frames(config)?;
        out.clear();
        out.extend(
            self.bodies
                .iter()
                .map(|b| b.shape.transformed(&config.world_pose(b.frame))),
        );
        Ok(())
    }

    fn check_frames(&self, config: &Configuration) -> Result<()> {
        self.bodies.iter().try_for_each(|b| config.check_frame(b.frame))
    }

    /// The bodies of `model`'s URDF collision geometry, one per primitive
    /// (named after its link, with `#k` for a link's k-th one past the
    /// first): boxes as boxes, spheres and capsules as capsules, a cylinder
    /// as the capsule of its axis and radius (which holds it). Meshes are
    /// not read.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a degenerate shape.
    pub fn from_model(model: &Model) -> Result<RobotShapes> {
        let mut shapes = RobotShapes::new();
        for frame in model.frames() {
            for (k, (pose, primitive)) in model.collision(frame)?.iter().enumerate() {
                let name = match k {
                    0 => model.frame_name(frame)?.to_owned(),
                    k => format!("{}#{k}", model.frame_name(frame)?),
                };
                let half_axis = |length: f64| Vec3::new(0.0, 0.0, 0.5 * length);
                let capsule = |half: Vec3, radius: f64| -> Result<Shape> {
                    let (p0, p1) = (pose.transform_point(-half), pose.transform_point(half));
                    Ok(Shape::Capsule(Capsule::new(p0, p1, radius)?))
                };
                let shape = match *primitive {
                    Primitive::Box { half_extents } => Shape::Cuboid(Cuboid::new(*pose, half_extents)?),
                    Primitive::Sphere { radius } => capsule(Vec3::ZERO, radius)?,
                    Primitive::Cylinder { radius, length } | Primitive::Capsule { radius, length } => {
                        capsule(half_axis(length), radius)?
                    }
                };
                shapes.add(name, frame, shape);
            }
        }
        Ok(shapes)
    }

    /// The smallest signed distance between `shape` (in the frame of
    /// `shapes`) and any active body, with the body's id.
    pub fn nearest(&self, placed: &[Shape], shape: &Shape) -> Option<(BodyId, Distance)> {
        self.bodies
            .iter()
            .zip(placed)
            .enumerate()
            .filter(|(_, (b, _))| b.active)
            .map(|(i, (_, s))| (BodyId(i), distance(s, shape)))
            .min_by(|a, b| a.1.distance.total_cmp(&b.1.distance))
    }
}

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
fn nearest_on_box(p: Vec3, b: &crate::geometry::Cuboid) -> (Vec3, f64) {
    nearest_on_box_from(p, b, &b.frame_from_box.inverse())
}

/// [`nearest_point`] on a box whose inverse pose `box_from_frame` is known
/// (one inverse for many points).
#[inline]
pub(crate) fn nearest_on_box_from(
    p: Vec3,
    b: &crate::geometry::Cuboid,
    box_from_frame: &Pose,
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
    // Inside: the face with the smallest depth.
    let depth = [h.x - local.x.abs(), h.y - local.y.abs(), h.z - local.z.abs()];
    let axis = (0..3).min_by(|&i, &j| depth[i].total_cmp(&depth[j])).unwrap_or(0);
    let mut on_face = local.to_array();
    let half = h.to_array();
    on_face[axis] = half[axis].copysign(on_face[axis]);
    (
        b.frame_from_box.transform_point(Vec3::from_array(on_face)),
        -depth[axis],
    )
}

/// Signed distance from a point to a shape (negative inside) `[m]`.
pub fn point_distance(p: Vec3, shape: &Shape) -> f64 {
    nearest_point(p, shape).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Cuboid, point_cuboid};
    use crate::spatial::{Mat3, Pose};

    #[test]
    fn closed_form_box_distance_agrees_with_parry() {
        let b = Cuboid::new(
            Pose::new(Mat3::from_rpy(0.3, -0.2, 0.9), Vec3::new(0.1, -0.4, 0.7)),
            Vec3::new(0.3, 0.2, 0.5),
        )
        .unwrap();
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let p = Vec3::new(next(), next() - 0.4, next() + 0.7);
            let (q, d) = nearest_on_box(p, &b);
            let reference = point_cuboid(p, &b);
            assert!(
                (d - reference.distance).abs() < 1e-9,
                "{d} vs {}",
                reference.distance
            );
            assert!((q - reference.point_b).norm() < 1e-9);
        }
    }
}
