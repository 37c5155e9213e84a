//! The robot model: a kinematic tree read from any URDF, on a base chosen in
//! code. Immutable once built; [`Configuration`](super::Configuration) holds
//! the per-cycle state.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result, suggest};
use crate::kinematics::{JointKind, JointLimit};
use crate::spatial::{Mat3, Pose, Quat, Vec3};

pub use super::urdf_tree::Primitive;

static NEXT_MODEL: AtomicU64 = AtomicU64::new(1);

/// The identity of one built [`Model`] (clones share it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModelId(u64);

/// A frame of a [`Model`] (any URDF link, or a frame added in code),
/// resolved once from its name with [`Model::frame`]. It carries its model's
/// identity: any other model refuses it with an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId {
    pub(crate) model: ModelId,
    pub(crate) index: u32,
}

impl FrameId {
    /// The frame's index in [`Model::frame_names`].
    pub fn index(self) -> usize {
        self.index as usize
    }

    /// The model that issued the id.
    pub fn model(self) -> ModelId {
        self.model
    }
}

/// A variable of a [`Model`] (a joint of q, or a base variable), resolved
/// once from its name with [`Model::joint`]; it carries its model's identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId {
    pub(crate) model: ModelId,
    pub(crate) index: u32,
}

impl JointId {
    /// The variable's index in q (and, but for a floating base's, in q̇).
    pub fn index(self) -> usize {
        self.index as usize
    }
}

/// How the URDF root moves in the world `{w}` (floor at z = 0, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Base {
    /// The root is fixed in the world at `world_from_root`.
    Fixed(Pose),
    /// An omnidirectional base moving in the floor plane: variables
    /// `base_x [m], base_y [m], base_yaw [rad]`; the root is at
    /// `Pose::planar(x, y, yaw, height)`.
    Planar {
        /// Height of the root above the floor `[m]`.
        height: f64,
    },
    /// A differential drive: the variables of [`Base::Planar`], and no
    /// sideways slip (`−sin ψ ẋ + cos ψ ẏ = 0`, a row that
    /// [`JointLimits::from_model`](crate::constraints::JointLimits::from_model)
    /// adds at the limits' level). The model itself does not hold it: a
    /// stack without those limits may command a sideways speed, and
    /// [`Model::integrate`] moves the base as commanded.
    DifferentialDrive {
        /// Height of the root above the floor `[m]`.
        height: f64,
    },
    /// A free-floating root: q ends with `base_x, base_y, base_z, base_qx,
    /// base_qy, base_qz, base_qw` (position `[m]`, unit quaternion), q̇ with
    /// `[v; ω]` of the root's origin in world axes `[m/s, rad/s]`.
    Floating,
}

impl Base {
    /// The root fixed at the world's origin.
    pub const FIXED: Base = Base::Fixed(Pose::IDENTITY);

    /// Reads `fixed`, `planar`, `diff` (or `differential`) or `floating`;
    /// mobile bases at height 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the accepted words.
    pub fn parse(word: &str) -> Result<Base> {
        match word {
            "fixed" => Ok(Base::FIXED),
            "planar" | "omni" => Ok(Base::Planar { height: 0.0 }),
            "diff" | "differential" => Ok(Base::DifferentialDrive { height: 0.0 }),
            "floating" => Ok(Base::Floating),
            other => Err(Error::InvalidParameter {
                name: "base".into(),
                reason: format!("`{other}` is not one of fixed, planar, diff, floating"),
            }),
        }
    }

    /// Number of base entries in q.
    pub fn nq(&self) -> usize {
        match self {
            Base::Fixed(_) => 0,
            Base::Planar { .. } | Base::DifferentialDrive { .. } => 3,
            Base::Floating => 7,
        }
    }

    /// Number of base entries in q̇.
    pub fn nv(&self) -> usize {
        match self {
            Base::Fixed(_) => 0,
            Base::Planar { .. } | Base::DifferentialDrive { .. } => 3,
            Base::Floating => 6,
        }
    }

    /// True for the planar bases (omnidirectional and differential drive).
    pub fn is_planar(&self) -> bool {
        matches!(self, Base::Planar { .. } | Base::DifferentialDrive { .. })
    }
}

/// How a moving joint's value follows q.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Coupling {
    /// The variable (q index) it follows.
    pub variable: usize,
    /// `value = multiplier · q[variable] + offset` (1 and 0 for the
    /// variable's own joint).
    pub multiplier: f64,
    pub offset: f64,
}

/// How a link moves relative to its parent.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Motion {
    Fixed,
    Joint {
        kind: JointKind,
        axis: Vec3,
        coupling: Coupling,
        /// Index into [`Inner::joints`].
        joint: usize,
    },
}

/// One link (frame) of the tree.
#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub name: String,
    pub parent: Option<usize>,
    /// The joint's `<origin>` (with a locked joint's motion folded in).
    pub parent_from_joint: Pose,
    pub motion: Motion,
    /// Moved relative to the root by some joint.
    pub moved: bool,
    /// The nearest ancestor-or-self not moved by any joint (fixed on the
    /// base): poses of moving links are computed relative to it.
    pub anchor: usize,
    /// `root_from_link` of a link fixed on the base.
    pub fixed_pose: Pose,
    /// The moving joints from the root to this link (indices into
    /// [`Inner::path_joints`]).
    pub path: Range<usize>,
    /// Mass `[kg]` and centre of mass in the link's frame `[m]`.
    pub mass: f64,
    pub com: Vec3,
    /// The link's primitive collision shapes: `link_from_shape`, shape.
    pub collision: Vec<(Pose, Primitive)>,
    /// The link's mesh collision geometries, which are not read.
    pub collision_meshes: usize,
}

impl Node {
    /// `parent_from_link` at `q`.
    #[inline]
    pub(crate) fn local_pose(&self, q: &[f64]) -> Pose {
        match self.motion {
            Motion::Fixed => self.parent_from_joint,
            Motion::Joint {
                kind, axis, coupling, ..
            } => {
                let value = if coupling.multiplier == 1.0 && coupling.offset == 0.0 {
                    q[coupling.variable]
                } else {
                    coupling.multiplier * q[coupling.variable] + coupling.offset
                };
                self.parent_from_joint * joint_motion(kind, axis, value)
            }
        }
    }
}

/// The motion of a joint at `value`.
pub(crate) fn joint_motion(kind: JointKind, axis: Vec3, value: f64) -> Pose {
    match kind {
        JointKind::Revolute => Pose::new(Mat3::from_axis_angle(axis, value), Vec3::ZERO),
        JointKind::Prismatic => Pose::from_translation(axis * value),
    }
}

/// A joint that moves links: a variable's own joint or a mimic.
#[derive(Clone, Debug)]
pub(crate) struct MovingJoint {
    pub name: String,
    /// The link it carries.
    pub node: usize,
    pub kind: JointKind,
    /// The q̇ column it moves, and by how much per unit of that column.
    pub column: usize,
    pub scale: f64,
    pub coupling: Coupling,
    /// A mimic joint (not a variable of its own).
    pub mimic: bool,
}

/// One variable of q.
#[derive(Clone, Debug)]
pub(crate) struct Variable {
    pub name: String,
    pub limit: JointLimit,
    /// A continuous joint (errors wrap) or the planar base's yaw.
    pub wraps: bool,
}

#[derive(Debug)]
pub(crate) struct Inner {
    pub id: ModelId,
    pub name: String,
    pub base: Base,
    pub nodes: Vec<Node>,
    pub joints: Vec<MovingJoint>,
    pub path_joints: Vec<usize>,
    /// Joint variables, then the base's (q order).
    pub variables: Vec<Variable>,
    /// Names of q's entries.
    pub variable_names: Vec<String>,
    /// Names of q̇'s entries.
    pub velocity_names: Vec<String>,
    /// Joints held at a value: name and value.
    pub locked: Vec<(String, f64)>,
    pub total_mass: f64,
}

/// An immutable robot model: a kinematic tree read from a URDF on a chosen
/// [`Base`], like Pinocchio's `Model`. Cheap to clone (shared).
///
/// - **Links and frames**: every URDF link is a frame, addressed by name
///   ([`Model::frame`]); [`ModelBuilder::frame`] adds more.
/// - **Joints**: revolute, continuous (one unwrapped angle) and prismatic
///   joints are variables; mimic joints follow their leader
///   (`q = multiplier · q_leader + offset`, not variables; their own URDF
///   limits also bound the leader); locked joints ([`ModelBuilder::lock`])
///   are fixed at a value; fixed joints join their links rigidly. Wheel and
///   caster joints are ordinary variables: nothing couples them to the
///   base's motion.
/// - **Variables**: the movable joints depth-first in document order (or in
///   the order given to [`ModelBuilder::order`]), then the base's (see
///   [`Base`]). For every base but the floating one `nq == nv`.
/// - **Inertials**: mass and centre of mass of each link where the URDF has
///   them (for the centre-of-mass task).
#[derive(Clone)]
pub struct Model {
    pub(crate) inner: Arc<Inner>,
}

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model")
            .field("name", &self.inner.name)
            .field("base", &self.inner.base)
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("frames", &self.inner.nodes.len())
            .finish()
    }
}

impl Model {
    /// Reads the model from URDF text on `base`; see [`ModelBuilder`] to
    /// lock joints, reorder variables or add frames.
    ///
    /// # Errors
    /// Unreadable XML or a root element other than `<robot>`
    /// ([`Error::Urdf`]); several root links, a loop, a `floating`,
    /// `planar` or `spherical` joint, a mimic of an unknown joint or one
    /// whose limits leave its leader a single value or none
    /// ([`ModelBuilder::mimic_limits`]), a zero axis, `lower > upper` or a non-finite number
    /// ([`Error::InvalidUrdf`], [`Error::NonFinite`]).
    pub fn from_urdf_str(urdf: &str, base: Base) -> Result<Model> {
        ModelBuilder::from_urdf_str(urdf)?.base(base).build()
    }

    /// [`Model::from_urdf_str`] reading a file ([`Error::Io`] if it cannot
    /// be read).
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>, base: Base) -> Result<Model> {
        ModelBuilder::from_urdf_file(path)?.base(base).build()
    }

    /// The model's identity.
    pub fn id(&self) -> ModelId {
        self.inner.id
    }

    /// The robot's name (the URDF's).
    pub fn name(&self) -> &str {
        &self.inner.name
    }

    /// The base.
    pub fn base(&self) -> Base {
        self.inner.base
    }

    /// Length of q.
    pub fn nq(&self) -> usize {
        self.inner.variables.len()
    }

    /// Length of q̇ (the number of columns of every row and Jacobian).
    pub fn nv(&self) -> usize {
        self.inner.velocity_names.len()
    }

    /// Number of joint variables (q's entries before the base's).
    pub fn joint_count(&self) -> usize {
        self.nq() - self.inner.base.nq()
    }

    /// Same as [`Model::nv`].
    pub fn dof(&self) -> usize {
        self.nv()
    }

    /// The base's entries of q̇ (empty for a fixed base).
    pub fn base_columns(&self) -> Range<usize> {
        let s = self.joint_count();
        s..s + self.inner.base.nv()
    }

    /// Names of q's entries (`base_*` included).
    pub fn joint_names(&self) -> &[String] {
        &self.inner.variable_names
    }

    /// Names of q̇'s entries (those of q, but for a floating base's
    /// `base_vx, base_vy, base_vz, base_wx, base_wy, base_wz`).
    pub fn velocity_names(&self) -> &[String] {
        &self.inner.velocity_names
    }

    /// Limits of q's entries: the URDF's (a velocity of 0 or none is
    /// unlimited; a revolute or prismatic joint whose `<limit>` is missing
    /// or all zeros, as CAD exporters write limits not set, has no position
    /// limits either), narrowed by those of the mimic joints that follow
    /// them ([`ModelBuilder::mimic_limits`]); the base's are unbounded.
    /// `<safety_controller>` soft limits are not read.
    pub fn joint_limits(&self) -> Vec<JointLimit> {
        self.inner.variables.iter().map(|v| v.limit).collect()
    }

    /// Whether q's entry `i` is an angle whose errors wrap to `(−π, π]` (a
    /// continuous joint or a planar base's yaw).
    pub fn wraps(&self, i: usize) -> bool {
        self.inner.variables.get(i).is_some_and(|v| v.wraps)
    }

    /// Resolves a variable by name (a joint of q or `base_*`).
    ///
    /// # Errors
    /// [`Error::UnknownFrame`] listing similar names (a mimic or locked
    /// joint is named as such).
    pub fn joint(&self, name: &str) -> Result<JointId> {
        if let Some(i) = self.inner.variables.iter().position(|v| v.name == name) {
            return Ok(JointId {
                model: self.inner.id,
                index: i as u32,
            });
        }
        let not_a_variable = |what: &str| Error::InvalidParameter {
            name: name.to_owned(),
            reason: format!("joint `{name}` is {what}, not a variable"),
        };
        if self.inner.joints.iter().any(|j| j.mimic && j.name == name) {
            return Err(not_a_variable("a mimic joint"));
        }
        if self.inner.locked.iter().any(|(n, _)| n == name) {
            return Err(not_a_variable("locked"));
        }
        Err(Error::UnknownFrame {
            kind: "joint",
            name: name.to_owned(),
            available: suggest(name, self.inner.variables.iter().map(|v| v.name.as_str())),
        })
    }

    /// Checks that `joint` belongs to this model; its q index.
    pub fn joint_index(&self, joint: JointId) -> Result<usize> {
        if joint.model != self.inner.id || joint.index() >= self.nq() {
            return Err(foreign("joint", joint.model, self.inner.id));
        }
        Ok(joint.index())
    }

    /// Resolves a frame by name.
    ///
    /// # Errors
    /// [`Error::UnknownFrame`] listing similar names.
    pub fn frame(&self, name: &str) -> Result<FrameId> {
        match self.inner.nodes.iter().position(|n| n.name == name) {
            Some(i) => Ok(FrameId {
                model: self.inner.id,
                index: i as u32,
            }),
            None => Err(Error::UnknownFrame {
                kind: "frame",
                name: name.to_owned(),
                available: suggest(name, self.inner.nodes.iter().map(|n| n.name.as_str())),
            }),
        }
    }

    /// The base frame `{m}`: the URDF's root link.
    pub fn base_frame(&self) -> FrameId {
        FrameId {
            model: self.inner.id,
            index: 0,
        }
    }

    /// Every frame, in [`FrameId::index`] order (the root first).
    pub fn frames(&self) -> impl ExactSizeIterator<Item = FrameId> + '_ {
        let model = self.inner.id;
        (0..self.inner.nodes.len() as u32).map(move |index| FrameId { model, index })
    }

    /// Names of all frames, in [`FrameId::index`] order.
    pub fn frame_names(&self) -> Vec<&str> {
        self.inner.nodes.iter().map(|n| n.name.as_str()).collect()
    }

    /// Checks that `frame` belongs to this model.
    pub fn check_frame(&self, frame: FrameId) -> Result<()> {
        check_frame(&self.inner, frame)
    }

    /// The name of `frame`.
    pub fn frame_name(&self, frame: FrameId) -> Result<&str> {
        self.check_frame(frame)?;
        Ok(&self.inner.nodes[frame.index()].name)
    }

    /// The parent of `frame` (`None` for the root).
    pub fn parent(&self, frame: FrameId) -> Result<Option<FrameId>> {
        self.check_frame(frame)?;
        Ok(self.inner.nodes[frame.index()].parent.map(|p| FrameId {
            model: self.inner.id,
            index: p as u32,
        }))
    }

    /// The q̇ columns that move `frame` relative to the base, root first
    /// (empty for a frame fixed on the base; a column appears once per joint
    /// that it drives, so twice where a mimic joint follows a joint of the
    /// same path).
    pub fn moving_columns(&self, frame: FrameId) -> Result<Vec<usize>> {
        self.check_frame(frame)?;
        let node = &self.inner.nodes[frame.index()];
        Ok(self.inner.path_joints[node.path.clone()]
            .iter()
            .map(|&j| self.inner.joints[j].column)
            .collect())
    }

    /// `base_from_frame` of a frame fixed on the base, `None` for one that
    /// joints move.
    pub fn fixed_in_base(&self, frame: FrameId) -> Result<Option<Pose>> {
        self.check_frame(frame)?;
        let node = &self.inner.nodes[frame.index()];
        Ok((!node.moved).then_some(node.fixed_pose))
    }

    /// Mass `[kg]` and centre of mass in the frame's coordinates `[m]` of a
    /// link (0 where the URDF gives none).
    pub fn inertial(&self, frame: FrameId) -> Result<(f64, Vec3)> {
        self.check_frame(frame)?;
        let node = &self.inner.nodes[frame.index()];
        Ok((node.mass, node.com))
    }

    /// The robot's total mass `[kg]`: every link's, the root link's
    /// included, also on a fixed base where it does not move (there
    /// Pinocchio's `centerOfMass` leaves the root link out: on UR3 and PR2
    /// the two centres of mass differ by its share).
    pub fn total_mass(&self) -> f64 {
        self.inner.total_mass
    }

    /// The primitive collision shapes of a link, as the URDF gives them:
    /// `frame_from_shape` and the shape (meshes are not read: see
    /// [`Model::collision_meshes`]).
    pub fn collision(&self, frame: FrameId) -> Result<&[(Pose, Primitive)]> {
        self.check_frame(frame)?;
        Ok(&self.inner.nodes[frame.index()].collision)
    }

    /// How many of a link's URDF collision geometries are meshes, which
    /// are not read: a link with meshes and no primitive has no body in
    /// [`RobotShapes::from_model`](crate::constraints::RobotShapes::from_model).
    pub fn collision_meshes(&self, frame: FrameId) -> Result<usize> {
        self.check_frame(frame)?;
        Ok(self.inner.nodes[frame.index()].collision_meshes)
    }

    /// The mimic joints: name, the variable they follow, multiplier and
    /// offset.
    pub fn mimic_joints(&self) -> impl Iterator<Item = (&str, usize, f64, f64)> + '_ {
        self.inner.joints.iter().filter(|j| j.mimic).map(|j| {
            let c = j.coupling;
            (j.name.as_str(), c.variable, c.multiplier, c.offset)
        })
    }

    /// The locked joints and their values.
    pub fn locked_joints(&self) -> &[(String, f64)] {
        &self.inner.locked
    }

    /// The neutral configuration: the middle of each bounded joint range, 0
    /// elsewhere (the identity orientation for a floating base).
    pub fn neutral(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self
            .inner
            .variables
            .iter()
            .map(|v| {
                let l = v.limit;
                if l.lower.is_finite() && l.upper.is_finite() {
                    0.5 * (l.lower + l.upper)
                } else {
                    0.0
                }
            })
            .collect();
        if self.inner.base == Base::Floating {
            let n = q.len();
            q[n - 1] = 1.0;
        }
        q
    }

    /// Checks a configuration: length [`Model::nq`], finite, and for a
    /// floating base a non-zero quaternion.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        super::chain::check_q(q, self.nq())?;
        if self.inner.base == Base::Floating {
            let n = q.len();
            let norm2: f64 = q[n - 4..].iter().map(|v| v * v).sum();
            if norm2 < 1e-12 {
                return Err(Error::InvalidParameter {
                    name: "q".into(),
                    reason: "the floating base's quaternion (base_qx..base_qw) is zero".into(),
                });
            }
        }
        Ok(())
    }

    /// `q ⊕ q̇·dt`: joints and planar base variables add `q̇·dt` (an angle
    /// stays unwrapped); a floating base's position adds `v·dt` and its
    /// orientation turns by the world-axes rotation vector `ω·dt`
    /// (renormalised).
    ///
    /// # Errors
    /// Wrong lengths, non-finite values or a non-finite / negative `dt`.
    pub fn integrate(&self, q: &[f64], qdot: &[f64], dt: f64) -> Result<Vec<f64>> {
        let mut out = q.to_vec();
        self.integrate_in_place(&mut out, qdot, dt)?;
        Ok(out)
    }

    /// [`Model::integrate`] in place.
    pub fn integrate_in_place(&self, q: &mut [f64], qdot: &[f64], dt: f64) -> Result<()> {
        self.check_q(q)?;
        super::chain::check_len(qdot, self.nv(), "joint velocities q̇")?;
        crate::error::ensure_finite(qdot, || "joint velocities q̇".into())?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "dt".into(),
                reason: format!("must be finite and ≥ 0, got {dt}"),
            });
        }
        let nj = self.joint_count();
        for (x, v) in q[..nj].iter_mut().zip(&qdot[..nj]) {
            *x += v * dt;
        }
        match self.inner.base {
            Base::Fixed(_) => {}
            Base::Planar { .. } | Base::DifferentialDrive { .. } => {
                for k in 0..3 {
                    q[nj + k] += qdot[nj + k] * dt;
                }
            }
            Base::Floating => {
                for k in 0..3 {
                    q[nj + k] += qdot[nj + k] * dt;
                }
                let w = Vec3::new(qdot[nj + 3], qdot[nj + 4], qdot[nj + 5]);
                let qb = floating_quat(&q[nj + 3..nj + 7]);
                let turned = (Quat::from_rotation_vector(w * dt) * qb).normalized();
                q[nj + 3] = turned.x;
                q[nj + 4] = turned.y;
                q[nj + 5] = turned.z;
                q[nj + 6] = turned.w;
            }
        }
        Ok(())
    }

    /// The values of the mimic joints at `q`, in [`Model::mimic_joints`]
    /// order.
    pub fn mimic_values(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_q(q)?;
        Ok(self.mimic_joints().map(|(_, v, m, o)| m * q[v] + o).collect())
    }

    /// `world_from_base` at `q` (checked).
    pub fn world_from_base(&self, q: &[f64]) -> Result<Pose> {
        self.check_q(q)?;
        Ok(world_from_base(self.inner.base, &q[self.joint_count()..]))
    }

    /// Computes the forward kinematics of every frame at `q`.
    pub fn configure(&self, q: &[f64]) -> Result<super::Configuration> {
        super::Configuration::new(self, q)
    }
}

/// The base's pose from its entries of q (unchecked).
pub(crate) fn world_from_base(base: Base, qb: &[f64]) -> Pose {
    match base {
        Base::Fixed(p) => p,
        Base::Planar { height } | Base::DifferentialDrive { height } => {
            Pose::planar(qb[0], qb[1], qb[2], height)
        }
        Base::Floating => Pose::from_parts(Vec3::new(qb[0], qb[1], qb[2]), floating_quat(&qb[3..7])),
    }
}

/// The unit quaternion of `[qx, qy, qz, qw]`.
fn floating_quat(q: &[f64]) -> Quat {
    Quat::new(q[3], q[0], q[1], q[2]).normalized()
}

pub(crate) fn check_frame(inner: &Inner, frame: FrameId) -> Result<()> {
    if frame.model != inner.id || frame.index() >= inner.nodes.len() {
        return Err(foreign("frame", frame.model, inner.id));
    }
    Ok(())
}

fn foreign(kind: &str, got: ModelId, this: ModelId) -> Error {
    Error::InvalidParameter {
        name: kind.into(),
        reason: format!(
            "this {kind} id belongs to model #{}, not to this model (#{})",
            got.0, this.0
        ),
    }
}

/// Builds a [`Model`]: the URDF, then the base, locked joints, variable
/// order and extra frames.
///
/// ```
/// use taskstack::kinematics::{Base, ModelBuilder};
/// # let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
/// #   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
/// #   <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="2" effort="1"/></joint></robot>"#;
/// let model = ModelBuilder::from_urdf_str(urdf)?
///     .base(Base::Planar { height: 0.1 })
///     .build()?;
/// assert_eq!(model.joint_names(), ["j", "base_x", "base_y", "base_yaw"]);
/// # Ok::<(), taskstack::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    robot: urdf_rs::Robot,
    base: Base,
    locked: Vec<(String, f64)>,
    order: Option<Vec<String>>,
    frames: Vec<(String, String, Pose)>,
    mimic_limits: bool,
}

impl ModelBuilder {
    /// Starts from URDF text ([`Error::Urdf`] if it is not readable XML).
    pub fn from_urdf_str(urdf: &str) -> Result<Self> {
        let robot = super::urdf::read_robot(urdf)?;
        Ok(ModelBuilder {
            robot,
            base: Base::FIXED,
            locked: Vec::new(),
            order: None,
            frames: Vec::new(),
            mimic_limits: true,
        })
    }

    /// Starts from a URDF file.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_urdf_str(&text).map_err(|e| match e {
            Error::Urdf(message) => Error::Urdf(format!("{}: {message}", path.display())),
            e => e,
        })
    }

    /// The base (default: fixed at the world's origin).
    pub fn base(mut self, base: Base) -> Self {
        self.base = base;
        self
    }

    /// Holds `joint` at `value` (`[rad]` or `[m]`): it is no variable.
    pub fn lock(mut self, joint: impl Into<String>, value: f64) -> Self {
        self.locked.push((joint.into(), value));
        self
    }

    /// Orders the joint variables: `names` lists every one of them once
    /// (the base's stay last).
    pub fn order<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.order = Some(names.iter().map(|s| s.as_ref().to_owned()).collect());
        self
    }

    /// Adds a frame `name` fixed on the frame `parent` at `parent_from_frame`.
    pub fn frame(
        mut self,
        name: impl Into<String>,
        parent: impl Into<String>,
        parent_from_frame: Pose,
    ) -> Self {
        self.frames.push((name.into(), parent.into(), parent_from_frame));
        self
    }

    /// Whether a mimic joint's own URDF limits also bound its leader
    /// (`true`, the default): `lo_m ≤ m·q + o ≤ hi_m` narrows the leader's
    /// range and `|m|·q̇ ≤ V_m` its speed. With `false` the leader keeps
    /// its own limits and the mimics' are not read — for a URDF whose
    /// mimic limits contradict their leader's (building with `true` then
    /// fails rather than leave the leader a single value).
    pub fn mimic_limits(mut self, apply: bool) -> Self {
        self.mimic_limits = apply;
        self
    }

    /// Builds the model.
    ///
    /// # Errors
    /// As [`Model::from_urdf_str`]; also an unknown or duplicate locked
    /// joint or one locked outside its limits, an order that is not a permutation of the joint variables, an
    /// added frame with a taken name or an unknown parent, a non-finite
    /// base pose or height.
    pub fn build(self) -> Result<Model> {
        let id = ModelId(NEXT_MODEL.fetch_add(1, Ordering::Relaxed));
        let inner = super::urdf_tree::build(
            id,
            &self.robot,
            self.base,
            &self.locked,
            self.order.as_deref(),
            &self.frames,
            self.mimic_limits,
        )?;
        Ok(Model {
            inner: Arc::new(inner),
        })
    }
}
