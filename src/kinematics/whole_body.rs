//! The whole-body model of a dual-arm robot on a planar base, and its
//! per-cycle state.

use std::ops::Range;

use crate::error::{Error, Result, suggest};
use crate::kinematics::chain::{JointLimit, KinematicChain, check_out, check_point, check_q};
use crate::kinematics::urdf::one_line;
use crate::kinematics::{Jacobian, JointKind, PlanarBase, UrdfChain, joint_column};
use crate::spatial::{Pose, Vec3};

/// A frame of a [`WholeBody`], resolved once from its name with
/// [`WholeBody::frame`]. Valid only for the model that issued it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(usize);

impl FrameId {
    /// The frame's index in [`WholeBody::frame_names`].
    pub fn index(self) -> usize {
        self.0
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

#[derive(Clone, Debug)]
enum FrameKind {
    /// Rigidly fixed on the base: `base_from_frame`.
    Static(Pose),
    /// A link of one arm chain (index into that chain's links).
    Arm(Side, usize),
}

#[derive(Clone, Debug)]
struct Frame {
    name: String,
    kind: FrameKind,
    /// The arm joints that move the frame: columns `start..start + len`.
    columns: (usize, usize),
}

/// The immutable model of a dual-arm robot on an omnidirectional base.
///
/// Its joint vector is `q = [q_l, q_r, q_m]`: the left arm chain's joints,
/// the right arm chain's joints, then the base `(x [m], y [m], yaw [rad])`.
/// This layout is defined here only: ask [`WholeBody::left_arm`],
/// [`WholeBody::right_arm`] and [`WholeBody::base`] for the index ranges.
///
/// Frames: the base frame `{m}` (the [`PlanarBase`]'s link), the body frame
/// the two arms are rooted at (fixed on the base at `base_from_body`), every
/// link of the two arm chains (with their fixed attachments such as tool
/// frames), and any further frames fixed on the base.
#[derive(Clone, Debug)]
pub struct WholeBody {
    base_chain: PlanarBase,
    base_from_body: Pose,
    left: UrdfChain,
    right: UrdfChain,
    frames: Vec<Frame>,
    joint_names: Vec<String>,
    joint_limits: Vec<JointLimit>,
}

impl WholeBody {
    /// Composes a base, the mount pose `base_from_body` of the body frame on
    /// the base, and two arm chains that are both rooted at the body frame.
    ///
    /// Errors if the arms have different roots, or if two moving frames would
    /// share a name (links fixed to the body, which both arm chains may
    /// list, are kept once).
    pub fn new(base: PlanarBase, base_from_body: Pose, left: UrdfChain, right: UrdfChain) -> Result<Self> {
        if !base_from_body.is_finite() {
            return Err(Error::NonFinite {
                what: "base_from_body".into(),
            });
        }
        if left.root_name() != right.root_name() {
            return Err(Error::InvalidParameter {
                name: "right".into(),
                reason: format!(
                    "the arms must share their root: left is rooted at `{}`, right at `{}`",
                    left.root_name(),
                    right.root_name()
                ),
            });
        }
        let mut joint_names = left.joint_names().to_vec();
        joint_names.extend_from_slice(right.joint_names());
        joint_names.extend_from_slice(base.joint_names());
        let mut joint_limits = left.joint_limits().to_vec();
        joint_limits.extend_from_slice(right.joint_limits());
        joint_limits.extend_from_slice(base.joint_limits());
        let mut model = WholeBody {
            frames: Vec::new(),
            base_from_body,
            joint_names,
            joint_limits,
            base_chain: base,
            left,
            right,
        };
        let base_name = model.base_chain.base_name().to_owned();
        model.add_static(base_name, Pose::IDENTITY)?;
        model.add_static(model.left.root_name().to_owned(), base_from_body)?;
        for side in [Side::Left, Side::Right] {
            let (chain, start) = match side {
                Side::Left => (&model.left, 0),
                Side::Right => (&model.right, model.left.dof()),
            };
            let q0 = vec![0.0; chain.dof()];
            let mut arm_frames = Vec::new();
            for (i, name) in chain.link_names().into_iter().enumerate().skip(1) {
                let link = crate::kinematics::LinkId(i);
                let moved_by = chain.moving_joint_count(link)?;
                if moved_by == 0 {
                    arm_frames.push((
                        name.to_owned(),
                        FrameKind::Static(base_from_body * chain.link_pose(&q0, link)?),
                        (0, 0),
                    ));
                } else {
                    arm_frames.push((name.to_owned(), FrameKind::Arm(side, i), (start, moved_by)));
                }
            }
            for (name, kind, columns) in arm_frames {
                // Links fixed to the body appear in both arm chains: keep one.
                let shared =
                    matches!(kind, FrameKind::Static(_)) && model.frames.iter().any(|f| f.name == name);
                if !shared {
                    model.add_frame(name, kind, columns)?;
                }
            }
        }
        Ok(model)
    }

    /// Builds the model from one URDF tree: the mount from the base's link
    /// to `body` must be fixed (its links, and links fixed to them such as
    /// sensor mounts, become frames fixed on the base); the arms are the
    /// chains from `body` to `left_tip` and to `right_tip`.
    pub fn from_urdf(
        urdf: &str,
        base: PlanarBase,
        body: &str,
        left_tip: &str,
        right_tip: &str,
    ) -> Result<Self> {
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| Error::Urdf(one_line(&e.to_string())))?;
        let mount = UrdfChain::from_robot(&robot, Some(base.base_name()), body)?;
        if mount.dof() != 0 {
            return Err(Error::InvalidUrdf {
                reason: format!(
                    "the mount from `{}` to `{body}` must be fixed, it has joints {:?}",
                    base.base_name(),
                    mount.joint_names()
                ),
            });
        }
        let left = UrdfChain::from_robot(&robot, Some(body), left_tip)?;
        let right = UrdfChain::from_robot(&robot, Some(body), right_tip)?;
        let base_from_body = mount.link_pose(&[], mount.tip())?;
        let mut model = WholeBody::new(base, base_from_body, left, right)?;
        for (i, name) in mount.link_names().into_iter().enumerate() {
            if model.frames.iter().all(|f| f.name != name) {
                let pose = mount.link_pose(&[], crate::kinematics::LinkId(i))?;
                model.add_static(name.to_owned(), pose)?;
            }
        }
        Ok(model)
    }

    /// Adds a frame fixed on the base at `base_from_frame`.
    pub fn with_base_frame(mut self, name: impl Into<String>, base_from_frame: Pose) -> Result<Self> {
        if !base_from_frame.is_finite() {
            return Err(Error::NonFinite {
                what: "base_from_frame".into(),
            });
        }
        self.add_static(name.into(), base_from_frame)?;
        Ok(self)
    }

    fn add_static(&mut self, name: String, base_from_frame: Pose) -> Result<()> {
        self.add_frame(name, FrameKind::Static(base_from_frame), (0, 0))
    }

    fn add_frame(&mut self, name: String, kind: FrameKind, columns: (usize, usize)) -> Result<()> {
        if self.frames.iter().any(|f| f.name == name) {
            return Err(Error::InvalidParameter {
                name: "frames".into(),
                reason: format!("two frames are named `{name}`"),
            });
        }
        self.frames.push(Frame { name, kind, columns });
        Ok(())
    }

    /// Total number of joints (17 for a 7 + 7-joint robot on the base).
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Indices of the left arm's joints in `q`.
    pub fn left_arm(&self) -> Range<usize> {
        0..self.left.dof()
    }

    /// Indices of the right arm's joints in `q`.
    pub fn right_arm(&self) -> Range<usize> {
        let s = self.left.dof();
        s..s + self.right.dof()
    }

    /// Indices of the base's joints `(x, y, yaw)` in `q`.
    pub fn base(&self) -> Range<usize> {
        let s = self.left.dof() + self.right.dof();
        s..s + 3
    }

    /// Joint names in `q` order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Joint limits in `q` order (the base's: infinite positions, its
    /// controller's speed limits).
    pub fn joint_limits(&self) -> &[JointLimit] {
        &self.joint_limits
    }

    /// The planar base.
    pub fn base_chain(&self) -> &PlanarBase {
        &self.base_chain
    }

    /// The left arm chain (rooted at the body frame).
    pub fn left_chain(&self) -> &UrdfChain {
        &self.left
    }

    /// The right arm chain (rooted at the body frame).
    pub fn right_chain(&self) -> &UrdfChain {
        &self.right
    }

    /// The mount pose of the body frame on the base.
    pub fn base_from_body(&self) -> Pose {
        self.base_from_body
    }

    /// Resolves a frame name; unknown names give [`Error::UnknownFrame`]
    /// listing similar names.
    pub fn frame(&self, name: &str) -> Result<FrameId> {
        match self.frames.iter().position(|f| f.name == name) {
            Some(i) => Ok(FrameId(i)),
            None => Err(Error::UnknownFrame {
                kind: "frame",
                name: name.to_owned(),
                available: suggest(name, self.frames.iter().map(|f| f.name.as_str())),
            }),
        }
    }

    /// Name of a frame.
    ///
    /// # Panics
    /// If `frame` was issued by another model with more frames.
    pub fn frame_name(&self, frame: FrameId) -> &str {
        &self.frames[frame.0].name
    }

    /// Names of all frames, in [`FrameId::index`] order.
    pub fn frame_names(&self) -> Vec<&str> {
        self.frames.iter().map(|f| f.name.as_str()).collect()
    }

    /// The base frame `{m}`.
    pub fn base_frame(&self) -> FrameId {
        FrameId(0)
    }

    /// The body frame the arms are rooted at.
    pub fn body_frame(&self) -> FrameId {
        FrameId(1)
    }

    /// The joints that move `frame`, as a range of `q` indices (empty for a
    /// frame fixed on the base; the base joints move every frame in {w} and
    /// are not included).
    pub fn moving_joints(&self, frame: FrameId) -> Result<Range<usize>> {
        let (s, n) = self.frame_info(frame)?.columns;
        Ok(s..s + n)
    }

    fn frame_info(&self, frame: FrameId) -> Result<&Frame> {
        self.frames.get(frame.0).ok_or_else(|| Error::InvalidParameter {
            name: "frame".into(),
            reason: format!("frame id {} out of range ({} frames)", frame.0, self.frames.len()),
        })
    }

    /// Computes the forward kinematics of every frame at `q` (length
    /// [`dof`](WholeBody::dof), finite).
    pub fn configure(&self, q: &[f64]) -> Result<Configuration> {
        let mut c = Configuration::default();
        c.update(self, q)?;
        Ok(c)
    }
}

/// One arm joint's axis in {m}: kind, unit axis, a point on the axis `[m]`,
/// and the axis's moment `axis × origin` (for rates along a direction
/// without a cross product per joint).
#[derive(Clone, Copy, Debug)]
struct AxisInBase {
    kind: JointKind,
    axis: Vec3,
    origin: Vec3,
    moment: Vec3,
}

/// The state of a [`WholeBody`] at one joint vector q: the pose of every
/// frame in {w} and {m} and the joint axes, computed once by
/// [`WholeBody::configure`] or [`Configuration::update`]; Jacobians are then
/// assembled from them without further forward kinematics.
#[derive(Clone, Debug, Default)]
pub struct Configuration {
    q: Vec<f64>,
    base_cols: Range<usize>,
    world_from_base: Pose,
    left_poses: Vec<Pose>,
    right_poses: Vec<Pose>,
    axes: Vec<AxisInBase>,
    base_from: Vec<Pose>,
    world_from: Vec<Pose>,
    columns: Vec<(usize, usize)>,
}

impl Configuration {
    /// Recomputes the state for `model` at `q`, reusing the buffers (no
    /// allocation once they have the model's sizes).
    pub fn update(&mut self, model: &WholeBody, q: &[f64]) -> Result<()> {
        check_q(q, model.dof())?;
        self.q.clear();
        self.q.extend_from_slice(q);
        self.base_cols = model.base();
        self.world_from_base = model.base_chain.world_from_base_unchecked(&q[model.base()]);
        let b = model.base_from_body;
        self.left_poses.resize(model.left.link_count(), Pose::IDENTITY);
        self.right_poses.resize(model.right.link_count(), Pose::IDENTITY);
        model
            .left
            .forward_unchecked(&q[model.left_arm()], &mut self.left_poses);
        model
            .right
            .forward_unchecked(&q[model.right_arm()], &mut self.right_poses);
        self.axes.clear();
        for (chain, poses) in [(&model.left, &self.left_poses), (&model.right, &self.right_poses)] {
            for (j, &kind) in chain.joint_kinds().iter().enumerate() {
                let (axis, origin) = chain.joint_axis(poses, j);
                let (axis, origin) = (b.transform_vector(axis), b.transform_point(origin));
                self.axes.push(AxisInBase {
                    kind,
                    axis,
                    origin,
                    moment: axis.cross(origin),
                });
            }
        }
        self.base_from.clear();
        self.world_from.clear();
        self.columns.clear();
        for f in &model.frames {
            let base_from_frame = match f.kind {
                FrameKind::Static(p) => p,
                FrameKind::Arm(Side::Left, i) => b * self.left_poses[i],
                FrameKind::Arm(Side::Right, i) => b * self.right_poses[i],
            };
            self.base_from.push(base_from_frame);
            self.world_from.push(self.world_from_base * base_from_frame);
            self.columns.push(f.columns);
        }
        Ok(())
    }

    /// The joint vector this state was computed at.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The pose of the base in the world, `world_from_base`.
    pub fn world_from_base(&self) -> Pose {
        self.world_from_base
    }

    /// The pose `world_from_frame`.
    ///
    /// # Panics
    /// If `frame` was issued by a model with more frames.
    pub fn world_from(&self, frame: FrameId) -> Pose {
        self.world_from[frame.0]
    }

    /// The arm joints (columns of q) that move `frame` relative to the base;
    /// empty for a frame fixed on the base.
    ///
    /// # Panics
    /// If `frame` was issued by a model with more frames.
    pub fn arm_columns(&self, frame: FrameId) -> Range<usize> {
        let (start, n) = self.columns[frame.0];
        start..start + n
    }

    /// The base's joints (x, y, yaw) among the columns of q.
    pub fn base_columns(&self) -> Range<usize> {
        self.base_cols.clone()
    }

    /// The pose `base_from_frame`.
    ///
    /// # Panics
    /// If `frame` was issued by a model with more frames.
    pub fn base_from(&self, frame: FrameId) -> Pose {
        self.base_from[frame.0]
    }

    fn check(&self, frame: FrameId, point: Vec3, out: &Jacobian) -> Result<()> {
        check_out(out, self.q.len())?;
        check_point(point)?;
        self.check_frame(frame)
    }

    fn check_frame(&self, frame: FrameId) -> Result<()> {
        if frame.0 >= self.base_from.len() {
            return Err(Error::InvalidParameter {
                name: "frame".into(),
                reason: format!(
                    "frame id {} out of range ({} frames)",
                    frame.0,
                    self.base_from.len()
                ),
            });
        }
        Ok(())
    }

    /// Fills `out` (6 × dof) with the Jacobian of the point `point_in_frame`
    /// `[m]` fixed on `frame`'s link, relative to the base and in {m} axes:
    /// `[v; ω]` of the point's motion seen from the base (`ᵐJ` of eq. (3)).
    /// The base columns are zero, as are the columns of joints that do not
    /// move the frame.
    pub fn jacobian_base(&self, frame: FrameId, point_in_frame: Vec3, out: &mut Jacobian) -> Result<()> {
        self.check(frame, point_in_frame, out)?;
        out.fill_zero();
        let p = self.base_from[frame.0].transform_point(point_in_frame);
        let (start, n) = self.columns[frame.0];
        for j in start..start + n {
            let a = &self.axes[j];
            let (v, w) = joint_column(a.kind, a.axis, a.origin, p);
            out.set_column(j, v, w);
        }
        Ok(())
    }

    /// Adds `scale · nᵀ J(p)` to `row` (length dof), with `J(p)` the linear
    /// part of [`Configuration::jacobian_base`] at the point `p_base` `[m]`
    /// fixed on `frame`'s link, given in {m}, and `normal` in {m} axes: the
    /// rate at which the point moves along `normal`, as a row over q̇,
    /// without building the Jacobian. Only the arm columns of `frame` change.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless `row` has one entry per joint;
    /// [`Error::InvalidParameter`] for an unknown frame.
    pub fn add_rate_base(
        &self,
        frame: FrameId,
        p_base: Vec3,
        normal: Vec3,
        scale: f64,
        row: &mut [f64],
    ) -> Result<()> {
        self.check_row(frame, row)?;
        self.add_rate_base_checked(frame, p_base, normal, scale, row);
        Ok(())
    }

    /// [`Configuration::add_rate_base`] once `frame` and `row` are checked.
    fn add_rate_base_checked(&self, frame: FrameId, p_base: Vec3, normal: Vec3, scale: f64, row: &mut [f64]) {
        let (start, n) = self.columns[frame.0];
        // n·(z × (p − o)) = z·(p × n) − n·(z × o): two products per joint.
        let lever = p_base.cross(normal);
        for (r, a) in row[start..start + n].iter_mut().zip(&self.axes[start..start + n]) {
            let rate = match a.kind {
                JointKind::Revolute => a.axis.dot(lever) - normal.dot(a.moment),
                JointKind::Prismatic => normal.dot(a.axis),
            };
            *r += scale * rate;
        }
    }

    /// Sets `row` (length dof) to `nᵀ J(p)`, with `J(p)` the linear part of
    /// [`Configuration::jacobian_world`] at the point `p_world` `[m]` fixed on
    /// `frame`'s link, given in {w}, and `normal` in {w} axes: the rate at
    /// which the point moves along `normal` in the world, as a row over q̇.
    ///
    /// # Errors
    /// As [`Configuration::add_rate_base`].
    pub fn rate_world(&self, frame: FrameId, p_world: Vec3, normal: Vec3, row: &mut [f64]) -> Result<()> {
        self.check_row(frame, row)?;
        row.fill(0.0);
        let base_from_world = self.world_from_base.inverse();
        let (p, n_base) = (
            base_from_world.transform_point(p_world),
            base_from_world.transform_vector(normal),
        );
        self.add_rate_base_checked(frame, p, n_base, 1.0, row);
        let cols = PlanarBase::columns(self.world_from_base.translation, p_world);
        for (j, (v, _)) in self.base_cols.clone().zip(cols) {
            row[j] = normal.dot(v);
        }
        Ok(())
    }

    fn check_row(&self, frame: FrameId, row: &[f64]) -> Result<()> {
        if row.len() != self.q.len() {
            return Err(Error::DimensionMismatch {
                what: "rate row".into(),
                expected: self.q.len(),
                got: row.len(),
            });
        }
        self.check_frame(frame)
    }

    /// Fills `out` (6 × dof) with the geometric Jacobian of the point
    /// `point_in_frame` `[m]` fixed on `frame`'s link, in {w} axes (eq. (2)):
    /// the arm columns are those of [`Configuration::jacobian_base`] turned
    /// into {w}; the base's x and y columns are pure translations along the
    /// world axes, its yaw column is `[ẑ × (p − p_base); ẑ]`.
    pub fn jacobian_world(&self, frame: FrameId, point_in_frame: Vec3, out: &mut Jacobian) -> Result<()> {
        self.check(frame, point_in_frame, out)?;
        out.fill_zero();
        let r = self.world_from_base.rotation;
        let p = self.base_from[frame.0].transform_point(point_in_frame);
        let (start, n) = self.columns[frame.0];
        for j in start..start + n {
            let a = &self.axes[j];
            let (v, w) = joint_column(a.kind, a.axis, a.origin, p);
            out.set_column(j, r * v, r * w);
        }
        let p_world = self.world_from_base.transform_point(p);
        let cols = PlanarBase::columns(self.world_from_base.translation, p_world);
        for (j, (v, w)) in self.base_cols.clone().zip(cols) {
            out.set_column(j, v, w);
        }
        Ok(())
    }
}
