//! The robot's collision bodies: shapes fixed on frames of the whole-body
//! model, for self-collision, for filtering self-measurements and for
//! ground truth.

use crate::error::{Error, Result};
use crate::geometry::{Capsule, Cuboid, Distance, Shape, distance};
use crate::kinematics::{Configuration, FrameId, Model, Primitive};
use crate::spatial::Vec3;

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
    /// not read: a link with meshes only gets no body
    /// ([`RobotShapes::links_without_bodies`] names them), and no damper
    /// protects it unless it is given one, e.g. by
    /// [`RobotShapes::with_mesh_stand_ins`].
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

    /// The links of `model` whose URDF collision geometry is all meshes,
    /// which [`RobotShapes::from_model`] gives no body, in the model's
    /// frame order.
    ///
    /// # Errors
    /// None for a valid model (the frames are its own).
    pub fn links_without_bodies(model: &Model) -> Result<Vec<String>> {
        mesh_only(model)?
            .into_iter()
            .map(|frame| Ok(model.frame_name(frame)?.to_owned()))
            .collect()
    }

    /// These bodies plus a stand-in for each link of `model` whose URDF
    /// collision geometry is all meshes ([`RobotShapes::links_without_bodies`]):
    /// a capsule of `radius` `[m]` from the link's origin to the origin of
    /// each frame whose parent it is (its child links, and frames added in
    /// code), at the neutral configuration, fixed on the link and named
    /// `"<link>~<child>"`. The returned names are the links left without a
    /// body: those with no child away from their origin (a finger, a tool,
    /// a link whose next joint sits at its origin).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite radius.
    pub fn with_mesh_stand_ins(&self, model: &Model, radius: f64) -> Result<(RobotShapes, Vec<String>)> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "stand-in radius".into(),
                reason: format!("must be finite and ≥ 0, got {radius}"),
            });
        }
        let mut out = self.clone();
        let mut bare = Vec::new();
        let config = model.configure(&model.neutral())?;
        for link in mesh_only(model)? {
            let name = model.frame_name(link)?;
            let mut added = false;
            for child in model.frames() {
                if model.parent(child)? != Some(link) {
                    continue;
                }
                if let Some(capsule) = bone(&config, link, child, radius)? {
                    out.add(format!("{name}~{}", model.frame_name(child)?), link, capsule);
                    added = true;
                }
            }
            if !added {
                bare.push(name.to_owned());
            }
        }
        Ok((out, bare))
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

/// The frames of `model` whose URDF collision geometry is all meshes.
fn mesh_only(model: &Model) -> Result<Vec<FrameId>> {
    let mut out = Vec::new();
    for frame in model.frames() {
        if model.collision_meshes(frame)? > 0 && model.collision(frame)?.is_empty() {
            out.push(frame);
        }
    }
    Ok(out)
}

/// The capsule of `radius` `[m]` from `parent`'s origin to `child`'s at
/// `config`, in `parent`'s frame; `None` where the two coincide.
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite radius or a
/// frame of another model.
pub(crate) fn bone(
    config: &Configuration,
    parent: FrameId,
    child: FrameId,
    radius: f64,
) -> Result<Option<Shape>> {
    let end = (config.base_from(parent)?.inverse() * config.base_from(child)?).translation;
    if end.norm() < 1e-6 {
        return Ok(None);
    }
    Ok(Some(Shape::Capsule(Capsule::new(Vec3::ZERO, end, radius)?)))
}
