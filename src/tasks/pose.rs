//! End-effector pose tasks in `{w}` (global, eq. (2)) or `{m}` (local, eq. (3)).

use crate::error::{Error, Result};
use crate::kinematics::{Configuration, FrameId, Jacobian};
use crate::spatial::{Pose, Vec3};
use crate::stack::{Task, TaskRows};

use super::{PoseReference, pose_error};

/// The frame a pose task is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskFrame {
    /// The world `{w}`: the base's columns are live, so the base helps the
    /// arm (eq. (2)).
    World,
    /// The mobile base `{m}`: the base's columns are zero, so the target
    /// moves with the base (eq. (3)).
    Base,
}

/// Which of the six rows `[x y z rx ry rz]` a task keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Axes(pub [bool; 6]);

impl Axes {
    /// All six rows.
    pub const ALL: Axes = Axes([true; 6]);
    /// Position only (3 rows).
    pub const POSITION: Axes = Axes([true, true, true, false, false, false]);
    /// Orientation only (3 rows).
    pub const ORIENTATION: Axes = Axes([false, false, false, true, true, true]);

    /// Number of rows kept.
    pub fn count(&self) -> usize {
        self.0.iter().filter(|a| **a).count()
    }
}

/// Drives a frame's pose to a desired pose: rows `J q̇ = [v_d; ω_d] + K e`
/// with `e = [p_d − p; e_o]`, `e_o = 2η ε` of `Q_d ⊗ Q⁻¹` (short way round).
///
/// Units: position rows `[m/s]`, orientation rows `[rad/s]`; ω in the task's
/// frame.
#[derive(Clone, Debug)]
pub struct PoseTask {
    frame: FrameId,
    expressed_in: TaskFrame,
    reference: PoseReference,
    axes: Axes,
    point: Vec3,
    jacobian: Jacobian,
}

impl PoseTask {
    /// A global task (eq. (2)): `frame`'s pose in `{w}` to `world_from_target`.
    /// A target that is not finite, or whose rotation is not a rotation
    /// (orthonormal to 1e-3, determinant +1), is refused by the first
    /// solve with an error naming the task's target.
    pub fn global(frame: FrameId, world_from_target: Pose) -> Self {
        Self::new(frame, TaskFrame::World, world_from_target)
    }

    /// A local task (eq. (3)): `frame`'s pose in `{m}` to `base_from_target`
    /// (checked as by [`PoseTask::global`]).
    pub fn local(frame: FrameId, base_from_target: Pose) -> Self {
        Self::new(frame, TaskFrame::Base, base_from_target)
    }

    fn new(frame: FrameId, expressed_in: TaskFrame, desired: Pose) -> Self {
        PoseTask {
            frame,
            expressed_in,
            reference: PoseReference::at(desired),
            axes: Axes::ALL,
            point: Vec3::ZERO,
            jacobian: Jacobian::zeros(0),
        }
    }

    /// Keeps only the rows in `axes`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `axes` keeps no row.
    pub fn with_axes(mut self, axes: Axes) -> Result<Self> {
        if axes.count() == 0 {
            return Err(Error::InvalidParameter {
                name: "axes".into(),
                reason: "keeps no row".into(),
            });
        }
        self.axes = axes;
        Ok(self)
    }

    /// Drives the point `point_in_frame` `[m]` fixed on the frame (a tool
    /// tip, a fingertip) instead of the frame's origin: the task's pose is
    /// the frame's pose moved to that point, `frame_pose · Trans(point)`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite point.
    pub fn with_point(mut self, point_in_frame: Vec3) -> Result<Self> {
        if !point_in_frame.is_finite() {
            return Err(Error::NonFinite {
                what: "pose task point".into(),
            });
        }
        self.point = point_in_frame;
        Ok(self)
    }

    /// The point on the frame that the task drives `[m]`.
    pub fn point(&self) -> Vec3 {
        self.point
    }

    /// The rows the task keeps.
    pub fn axes(&self) -> Axes {
        self.axes
    }

    /// The frame the task moves.
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// The frame the task is written in.
    pub fn expressed_in(&self) -> TaskFrame {
        self.expressed_in
    }

    /// Sets a fixed desired pose (zero feed-forward velocity).
    ///
    /// # Errors
    /// [`Error::NonFinite`] if `desired` is not finite,
    /// [`Error::InvalidParameter`] if its rotation is not a rotation
    /// (orthonormal to 1e-3, determinant +1); the target is then unchanged.
    pub fn set_target(&mut self, desired: Pose) -> Result<()> {
        self.set_reference(desired, Vec3::ZERO, Vec3::ZERO)
    }

    /// Sets the desired pose and its feed-forward velocity `[m/s]`,
    /// `[rad/s]` (in the task's frame), e.g. from a reference generator.
    ///
    /// # Errors
    /// As [`PoseTask::set_target`], and [`Error::NonFinite`] for a
    /// non-finite velocity.
    pub fn set_reference(&mut self, desired: Pose, linear: Vec3, angular: Vec3) -> Result<()> {
        self.reference
            .set(desired, linear, angular, "pose task reference")
    }

    /// The desired pose.
    pub fn desired(&self) -> Pose {
        self.reference.desired
    }

    /// The frame's current pose (moved to the task's point) in the task's
    /// frame.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a frame of another model.
    pub fn current(&self, config: &Configuration) -> Result<Pose> {
        let pose = match self.expressed_in {
            TaskFrame::World => config.world_from(self.frame)?,
            TaskFrame::Base => config.base_from(self.frame)?,
        };
        Ok(if self.point == Vec3::ZERO {
            pose
        } else {
            pose * Pose::from_translation(self.point)
        })
    }

    /// The full 6-vector error `[p_d − p; e_o]` `[m, rad]`.
    ///
    /// # Errors
    /// As [`PoseTask::current`].
    pub fn error(&self, config: &Configuration) -> Result<[f64; 6]> {
        Ok(pose_error(&self.reference.desired, &self.current(config)?))
    }
}

impl Task<Configuration> for PoseTask {
    fn dim(&self, _: &Configuration) -> usize {
        self.axes.count()
    }

    fn evaluate(&mut self, config: &Configuration, out: &mut TaskRows<'_>) -> Result<()> {
        self.reference.check("pose task target")?;
        self.jacobian.resize(out.n());
        match self.expressed_in {
            TaskFrame::World => config.jacobian_world(self.frame, self.point, &mut self.jacobian)?,
            TaskFrame::Base => config.jacobian_base(self.frame, self.point, &mut self.jacobian)?,
        }
        let error = self.error(config)?;
        let v = self.reference.linear_velocity.to_array();
        let w = self.reference.angular_velocity.to_array();
        let feedforward = [v[0], v[1], v[2], w[0], w[1], w[2]];
        for (k, i) in (0..6).filter(|&i| self.axes.0[i]).enumerate() {
            out.jacobian_row(k).copy_from_slice(self.jacobian.row(i));
            out.error[k] = error[i];
            out.feedforward[k] = feedforward[i];
        }
        Ok(())
    }
}
