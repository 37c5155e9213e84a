//! The per-cycle state of a [`Model`]: forward kinematics of every frame at
//! one q, computed once; poses and Jacobians are read from it.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::kinematics::chain::{check_out, check_point};
use crate::kinematics::model::{Base, Inner, Motion, check_frame};
use crate::kinematics::{FrameId, Jacobian, JointKind, Model, joint_column};
use crate::spatial::{Pose, Vec3};

/// One moving joint's axis in the base frame `{m}`: kind, unit axis, a point
/// on the axis `[m]`, the axis's moment `axis × origin` (for rates along a
/// direction without a cross product per joint), and the q̇ column it moves
/// with its scale (1, or a mimic's multiplier).
#[derive(Clone, Copy, Debug)]
struct AxisInBase {
    kind: JointKind,
    axis: Vec3,
    origin: Vec3,
    moment: Vec3,
    column: usize,
    scale: f64,
}

/// The state of a [`Model`] at one configuration q: the pose of every frame
/// in the world `{w}` and in the base frame `{m}` (the URDF root) and every
/// joint axis, computed once by [`Configuration::new`] or
/// [`Configuration::update`]; Jacobians are then assembled from them
/// without further forward kinematics.
///
/// Jacobians are 6 × [`Model::nv`], rows `[vx vy vz wx wy wz]`: the motion
/// of a point fixed on a frame. Relative to the base ([`jacobian_base`]),
/// the base's columns are zero; in the world ([`jacobian_world`]) a planar
/// base's x and y columns translate along the world's axes and its yaw
/// column turns about the base's vertical axis, a floating base's columns
/// are `[I; 0]` for v and `[−S(p − o); I]` for ω (`o` the root's origin).
///
/// [`jacobian_base`]: Configuration::jacobian_base
/// [`jacobian_world`]: Configuration::jacobian_world
#[derive(Clone, Debug)]
pub struct Configuration {
    model: Model,
    q: Vec<f64>,
    world_from_base: Pose,
    anchor_from: Vec<Pose>,
    base_from: Vec<Pose>,
    world_from: Vec<Pose>,
    axes: Vec<AxisInBase>,
}

impl Configuration {
    /// The state of `model` at `q` (length [`Model::nq`], finite).
    pub fn new(model: &Model, q: &[f64]) -> Result<Configuration> {
        let n = model.inner.nodes.len();
        let mut c = Configuration {
            model: model.clone(),
            q: Vec::with_capacity(q.len()),
            world_from_base: Pose::IDENTITY,
            anchor_from: vec![Pose::IDENTITY; n],
            base_from: vec![Pose::IDENTITY; n],
            world_from: vec![Pose::IDENTITY; n],
            axes: Vec::with_capacity(model.inner.joints.len()),
        };
        c.update(model, q)?;
        Ok(c)
    }

    /// Recomputes the state for `model` at `q`, reusing the buffers (no
    /// allocation for the same model).
    pub fn update(&mut self, model: &Model, q: &[f64]) -> Result<()> {
        model.check_q(q)?;
        if model.id() != self.model.id() {
            let n = model.inner.nodes.len();
            self.model = model.clone();
            self.anchor_from.resize(n, Pose::IDENTITY);
            self.base_from.resize(n, Pose::IDENTITY);
            self.world_from.resize(n, Pose::IDENTITY);
        }
        self.q.clear();
        self.q.extend_from_slice(q);
        let inner: &Inner = &model.inner;
        self.world_from_base = super::model::world_from_base(inner.base, &q[model.joint_count()..]);
        for (i, node) in inner.nodes.iter().enumerate() {
            if !node.moved {
                self.base_from[i] = node.fixed_pose;
            } else {
                let local = node.local_pose(q);
                let parent = node.parent.unwrap_or(0);
                // Poses of moving links are taken relative to the link fixed
                // on the base that carries them.
                self.anchor_from[i] = if parent == node.anchor {
                    local
                } else {
                    self.anchor_from[parent] * local
                };
                self.base_from[i] = self.base_from[node.anchor] * self.anchor_from[i];
            }
            self.world_from[i] = self.world_from_base * self.base_from[i];
        }
        self.axes.clear();
        for j in &inner.joints {
            let node = &inner.nodes[j.node];
            let Motion::Joint { axis, .. } = node.motion else {
                unreachable!("a moving joint's link has a joint")
            };
            let pose = &self.anchor_from[j.node];
            let (axis, origin) = (pose.rotation * axis, pose.translation);
            let b = &self.base_from[node.anchor];
            let (axis, origin) = (b.transform_vector(axis), b.transform_point(origin));
            self.axes.push(AxisInBase {
                kind: j.kind,
                axis,
                origin,
                moment: axis.cross(origin),
                column: j.column,
                scale: j.scale,
            });
        }
        Ok(())
    }

    /// The model this state belongs to.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The configuration q this state was computed at.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Length of q̇.
    pub fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The base's entries of q̇ (empty for a fixed base).
    pub fn base_columns(&self) -> Range<usize> {
        self.model.base_columns()
    }

    /// The pose of the base frame `{m}` (the URDF root) in the world.
    pub fn world_from_base(&self) -> Pose {
        self.world_from_base
    }

    /// Checks that `frame` belongs to this state's model.
    pub fn check_frame(&self, frame: FrameId) -> Result<()> {
        check_frame(&self.model.inner, frame)
    }

    /// The pose `world_from_frame`.
    pub fn world_from(&self, frame: FrameId) -> Result<Pose> {
        self.check_frame(frame)?;
        Ok(self.world_from[frame.index()])
    }

    /// The pose `base_from_frame`.
    pub fn base_from(&self, frame: FrameId) -> Result<Pose> {
        self.check_frame(frame)?;
        Ok(self.base_from[frame.index()])
    }

    /// [`Configuration::world_from`] of a frame already checked.
    #[inline]
    pub(crate) fn world_pose(&self, frame: FrameId) -> Pose {
        self.world_from[frame.index()]
    }

    /// [`Configuration::base_from`] of a frame already checked.
    #[inline]
    pub(crate) fn base_pose(&self, frame: FrameId) -> Pose {
        self.base_from[frame.index()]
    }

    /// Whether joints move `frame` relative to the base.
    pub fn moves_on_base(&self, frame: FrameId) -> Result<bool> {
        self.check_frame(frame)?;
        Ok(self.moves(frame))
    }

    /// [`Configuration::moves_on_base`] of a frame already checked.
    #[inline]
    pub(crate) fn moves(&self, frame: FrameId) -> bool {
        self.model.inner.nodes[frame.index()].moved
    }

    fn path(&self, frame: FrameId) -> impl Iterator<Item = &AxisInBase> + '_ {
        let inner = &self.model.inner;
        inner.path_joints[inner.nodes[frame.index()].path.clone()]
            .iter()
            .map(|&j| &self.axes[j])
    }

    fn check(&self, frame: FrameId, point: Vec3, out: &Jacobian) -> Result<()> {
        check_out(out, self.nv())?;
        check_point(point)?;
        self.check_frame(frame)
    }

    /// Fills `out` (6 × nv) with the Jacobian of the point `point_in_frame`
    /// `[m]` fixed on `frame`, relative to the base and in `{m}` axes: the
    /// point's motion seen from the base (`ᵐJ` of eq. (3)). The base's
    /// columns are zero, as are those of joints that do not move the frame.
    pub fn jacobian_base(&self, frame: FrameId, point_in_frame: Vec3, out: &mut Jacobian) -> Result<()> {
        self.check(frame, point_in_frame, out)?;
        out.fill_zero();
        let p = self.base_from[frame.index()].transform_point(point_in_frame);
        for a in self.path(frame) {
            let (v, w) = joint_column(a.kind, a.axis, a.origin, p);
            out.add_column(a.column, v * a.scale, w * a.scale);
        }
        Ok(())
    }

    /// Fills `out` (6 × nv) with the geometric Jacobian of the point
    /// `point_in_frame` `[m]` fixed on `frame`, in `{w}` axes (eq. (2)): the
    /// joints' columns are those of [`Configuration::jacobian_base`] turned
    /// into `{w}`, followed by the base's own columns.
    pub fn jacobian_world(&self, frame: FrameId, point_in_frame: Vec3, out: &mut Jacobian) -> Result<()> {
        self.check(frame, point_in_frame, out)?;
        out.fill_zero();
        let r = self.world_from_base.rotation;
        let p = self.base_from[frame.index()].transform_point(point_in_frame);
        for a in self.path(frame) {
            let (v, w) = joint_column(a.kind, a.axis, a.origin, p);
            out.add_column(a.column, r * (v * a.scale), r * (w * a.scale));
        }
        let p_world = self.world_from_base.transform_point(p);
        self.base_columns_at(p_world, 1.0, |j, v, w| out.add_column(j, v, w));
        Ok(())
    }

    /// Fills `out` (6 × nv) with the Jacobian of [`jacobian_world`] turned
    /// into `frame`'s own axes: `diag(Rᵀ, Rᵀ) J` with `R` the rotation of
    /// `world_from_frame` (the body Jacobian of that point).
    ///
    /// [`jacobian_world`]: Configuration::jacobian_world
    pub fn jacobian_local(&self, frame: FrameId, point_in_frame: Vec3, out: &mut Jacobian) -> Result<()> {
        self.jacobian_world(frame, point_in_frame, out)?;
        let rt = self.world_from[frame.index()].rotation.transpose();
        for j in 0..out.cols() {
            let (v, w) = (out.linear(j), out.angular(j));
            out.set_column(j, rt * v, rt * w);
        }
        Ok(())
    }

    /// Calls `f(column, v, ω)` for each base column of the point `p_world`,
    /// scaled by `weight`.
    fn base_columns_at(&self, p_world: Vec3, weight: f64, mut f: impl FnMut(usize, Vec3, Vec3)) {
        let s = self.model.joint_count();
        let o = self.world_from_base.translation;
        match self.model.inner.base {
            Base::Fixed(_) => {}
            Base::Planar { .. } | Base::DifferentialDrive { .. } => {
                for (k, (v, w)) in planar_columns(o, p_world).into_iter().enumerate() {
                    f(s + k, v * weight, w * weight);
                }
            }
            Base::Floating => {
                for (k, e) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
                    f(s + k, e * weight, Vec3::ZERO);
                    f(s + 3 + k, e.cross(p_world - o) * weight, e * weight);
                }
            }
        }
    }

    /// Adds `scale · nᵀ J(p)` to `row` (length nv), with `J(p)` the linear
    /// part of [`Configuration::jacobian_base`] at the point `p_base` `[m]`
    /// fixed on `frame`, given in `{m}`, and `normal` in `{m}` axes: the
    /// rate at which the point moves along `normal` relative to the base,
    /// as a row over q̇, without building the Jacobian. Only the columns of
    /// the joints that move `frame` change.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless `row` has nv entries;
    /// [`Error::InvalidParameter`] for a frame of another model.
    pub fn add_rate_base(
        &self,
        frame: FrameId,
        p_base: Vec3,
        normal: Vec3,
        scale: f64,
        row: &mut [f64],
    ) -> Result<()> {
        self.check_row(frame, row)?;
        self.add_rate(frame, p_base, normal, scale, row);
        Ok(())
    }

    /// [`Configuration::add_rate_base`] once `frame` and `row` are checked.
    #[inline]
    pub(crate) fn add_rate(&self, frame: FrameId, p_base: Vec3, normal: Vec3, scale: f64, row: &mut [f64]) {
        // n·(z × (p − o)) = z·(p × n) − n·(z × o): two products per joint.
        let lever = p_base.cross(normal);
        for a in self.path(frame) {
            let rate = match a.kind {
                JointKind::Revolute => a.axis.dot(lever) - normal.dot(a.moment),
                JointKind::Prismatic => normal.dot(a.axis),
            };
            row[a.column] += scale * (a.scale * rate);
        }
    }

    /// Sets `row` (length nv) to `nᵀ J(p)`, with `J(p)` the linear part of
    /// [`Configuration::jacobian_world`] at the point `p_world` `[m]` fixed
    /// on `frame`, given in `{w}`, and `normal` in `{w}` axes: the rate at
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
        self.add_rate(frame, p, n_base, 1.0, row);
        self.base_columns_at(p_world, 1.0, |j, v, _| row[j] = normal.dot(v));
        Ok(())
    }

    fn check_row(&self, frame: FrameId, row: &[f64]) -> Result<()> {
        if row.len() != self.nv() {
            return Err(Error::DimensionMismatch {
                what: "rate row".into(),
                expected: self.nv(),
                got: row.len(),
            });
        }
        self.check_frame(frame)
    }

    /// The centre of mass in the world `[m]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the model has no mass.
    pub fn com(&self) -> Result<Vec3> {
        let total = self.total_mass()?;
        let mut c = Vec3::ZERO;
        for (i, node) in self.model.inner.nodes.iter().enumerate() {
            if node.mass > 0.0 {
                c += self.world_from[i].transform_point(node.com) * node.mass;
            }
        }
        Ok(c * (1.0 / total))
    }

    /// Fills `out` (6 × nv) with the Jacobian of the centre of mass in `{w}`
    /// axes: rows 0–2 are `Σ mᵢ Jᵢ(cᵢ) / M` over the links' centres of mass;
    /// rows 3–5 are zero.
    pub fn com_jacobian(&self, out: &mut Jacobian) -> Result<()> {
        check_out(out, self.nv())?;
        let total = self.total_mass()?;
        out.fill_zero();
        let r = self.world_from_base.rotation;
        for (i, node) in self.model.inner.nodes.iter().enumerate() {
            if node.mass <= 0.0 {
                continue;
            }
            let weight = node.mass / total;
            let frame = FrameId {
                model: self.model.id(),
                index: i as u32,
            };
            let p = self.base_from[i].transform_point(node.com);
            for a in self.path(frame) {
                let (v, _) = joint_column(a.kind, a.axis, a.origin, p);
                out.add_column(a.column, r * (v * (a.scale * weight)), Vec3::ZERO);
            }
            let p_world = self.world_from_base.transform_point(p);
            self.base_columns_at(p_world, weight, |j, v, _| out.add_column(j, v, Vec3::ZERO));
        }
        Ok(())
    }

    fn total_mass(&self) -> Result<f64> {
        let total = self.model.total_mass();
        if total > 0.0 {
            Ok(total)
        } else {
            Err(Error::InvalidParameter {
                name: "model".into(),
                reason: format!(
                    "`{}` has no link with a mass: no centre of mass",
                    self.model.name()
                ),
            })
        }
    }
}

/// The three planar-base columns `(v, ω)` for a point `p_world` `[m]` when
/// the base's origin is at `base_origin` `[m]` (both in `{w}`): x and y
/// translate, yaw turns about the vertical through the base's origin.
pub(crate) fn planar_columns(base_origin: Vec3, p_world: Vec3) -> [(Vec3, Vec3); 3] {
    [
        (Vec3::X, Vec3::ZERO),
        (Vec3::Y, Vec3::ZERO),
        (Vec3::Z.cross(p_world - base_origin), Vec3::Z),
    ]
}
