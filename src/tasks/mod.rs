//! Tasks: equality rows `J·q̇ = ẋ_d + K·e` (the paper's section III.A).
//!
//! Each task knows its Jacobian `J`, its error `e` and its feed-forward
//! rate `ẋ_d` (from the reference generator, eq. (11)); the gain `K` is set
//! where the task is placed in the [`Stack`](crate::stack::Stack)
//! ([`DEFAULT_GAIN`] is a good start for an 8 ms cycle).
//!
//! | task | rows | frame | Jacobian |
//! |---|---|---|---|
//! | [`PoseTask::global`] | 6 | `{w}` | `[J_l 0 J_ml]` (eq. 2) |
//! | [`PoseTask::local`] | 6 | `{m}` | `[ᵐJ_l 0 0]` (eq. 3) |
//! | [`RelativePoseTask`] | 6 | `{r}` | `diag(ᵐR_rᵀ, ᵐR_rᵀ)[ᵐJ_l −Γ_rl ᵐJ_r 0]` (eq. 4) |
//! | [`BaseTask`] | 3 | `{w}` | `[0 0 J_m]` (eq. 5) |
//! | [`PostureTask`] | 1 per variable | q | `eᵢᵀ` |
//! | [`ComTask`] | 1–3 | `{w}` | `Σ mᵢ Jᵢ(cᵢ) / M` |
//!
//! Frames may be any of a [`Model`](crate::kinematics::Model)'s, a pose
//! task may drive a point offset from its frame's origin
//! ([`PoseTask::with_point`]) and keep only some axes ([`Axes`]).

mod base;
mod com;
mod pose;
mod posture;
mod relative;

pub use base::BaseTask;
pub use com::ComTask;
pub use pose::{Axes, PoseTask, TaskFrame};
pub use posture::PostureTask;
pub use relative::RelativePoseTask;

/// Default feedback gain `K` `[1/s]` on the pose error: with an 8 ms cycle
/// it closes 8 % of the remaining error per cycle, well inside the
/// discrete-time stability bound `K·dt < 2`.
pub const DEFAULT_GAIN: f64 = 10.0;

use crate::spatial::{Quat, Vec3};

/// The 6-vector error `[p_d − p; e_o]` `[m, rad]` of `actual` toward
/// `desired` (shared by the pose and relative pose tasks).
pub(crate) fn pose_error(desired: &crate::spatial::Pose, actual: &crate::spatial::Pose) -> [f64; 6] {
    let ep = desired.translation - actual.translation;
    let eo = orientation_error(desired.quat(), actual.quat());
    [ep.x, ep.y, ep.z, eo.x, eo.y, eo.z]
}

/// Orientation error `e_o = 2η ε` of `Q_d ⊗ Q⁻¹`, the short way round
/// `[rad]` (for small errors, the rotation vector from `Q` to `Q_d`).
pub(crate) fn orientation_error(desired: Quat, actual: Quat) -> Vec3 {
    (desired * actual.conjugate()).error_vector()
}

/// Checks that a task's rows have a column per velocity of `config`'s
/// model (a stack built over another count of variables).
///
/// # Errors
/// [`Error::DimensionMismatch`](crate::Error::DimensionMismatch) naming
/// `what`.
pub(crate) fn check_columns(
    config: &crate::kinematics::Configuration,
    n: usize,
    what: &str,
) -> crate::Result<()> {
    if config.nv() != n {
        return Err(crate::Error::DimensionMismatch {
            what: format!("{what}: the stack's variables against the model's velocities"),
            expected: config.nv(),
            got: n,
        });
    }
    Ok(())
}

/// Largest `|RᵀR − I|` entry a desired pose's rotation may have: a
/// rotation built in `f64` or `f32`, or written out to four decimals (or
/// from a quaternion written so), is inside; a matrix that is not a
/// rotation (zero, scaled, sheared) is not.
const ROTATION_TOL: f64 = 1e-3;

/// Checks a desired pose: finite, and its rotation a rotation (orthonormal
/// to [`ROTATION_TOL`], determinant +1).
///
/// # Errors
/// [`Error::NonFinite`](crate::Error::NonFinite) or
/// [`Error::InvalidParameter`](crate::Error::InvalidParameter) naming
/// `what`.
pub(crate) fn check_pose(desired: &crate::spatial::Pose, what: &str) -> crate::Result<()> {
    if !desired.is_finite() {
        return Err(crate::Error::NonFinite { what: what.into() });
    }
    let deviation = desired.rotation.rotation_deviation();
    if deviation > ROTATION_TOL {
        return Err(crate::Error::InvalidParameter {
            name: what.into(),
            reason: if deviation.is_finite() {
                format!("the rotation is not orthonormal (|RᵀR − I| reaches {deviation:.2e})")
            } else {
                "the rotation's determinant is not positive (not a rotation)".into()
            },
        });
    }
    Ok(())
}

/// A pose reference: the desired pose and its feed-forward velocity
/// `[m/s]`, `[rad/s]`, as [`PoseTask`] and [`RelativePoseTask`] hold it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseReference {
    pub desired: crate::spatial::Pose,
    pub linear_velocity: Vec3,
    pub angular_velocity: Vec3,
    /// `desired` passed [`check_pose`] (set by [`PoseReference::set`]; a
    /// pose given to a task's constructor is checked by its first solve).
    checked: bool,
}

impl PoseReference {
    /// A reference at `desired`, at rest, not yet checked.
    pub fn at(desired: crate::spatial::Pose) -> Self {
        PoseReference {
            desired,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            checked: false,
        }
    }

    /// Checks the desired pose once ([`check_pose`]; `what` names it).
    ///
    /// # Errors
    /// As [`check_pose`].
    pub fn check(&mut self, what: &str) -> crate::Result<()> {
        if !self.checked {
            check_pose(&self.desired, what)?;
            self.checked = true;
        }
        Ok(())
    }

    /// Sets the pose and its velocity; `what` names the task in the error.
    ///
    /// # Errors
    /// [`Error::NonFinite`](crate::Error::NonFinite) if any value is not
    /// finite, or as [`check_pose`] (the reference is then unchanged).
    pub fn set(
        &mut self,
        desired: crate::spatial::Pose,
        linear: Vec3,
        angular: Vec3,
        what: &str,
    ) -> crate::Result<()> {
        if !(linear.is_finite() && angular.is_finite()) {
            return Err(crate::Error::NonFinite { what: what.into() });
        }
        check_pose(&desired, what)?;
        *self = PoseReference {
            desired,
            linear_velocity: linear,
            angular_velocity: angular,
            checked: true,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::orientation_error;
    use crate::spatial::{Quat, Vec3};

    /// `desired = R(u, θ) · actual` gives `e_o = sin θ · u` (world axes),
    /// whatever `actual` is: the error is the rotation from the actual
    /// orientation to the desired one, not a difference of quaternions.
    #[test]
    fn the_orientation_error_is_the_rotation_from_actual_to_desired() {
        let actual = Quat::from_axis_angle(Vec3::new(0.3, -0.8, 0.5).try_normalize().unwrap(), 1.1);
        for (axis, angle) in [(Vec3::new(0.0, 0.0, 1.0), 0.4), (Vec3::new(1.0, 2.0, -2.0), -0.7)] {
            let u = axis.try_normalize().unwrap();
            let desired = Quat::from_axis_angle(u, angle) * actual;
            let e = orientation_error(desired, actual);
            let want = u * angle.sin();
            assert!((e - want).norm() < 1e-12, "{e:?} vs {want:?}");
        }
        assert!(orientation_error(actual, actual).norm() < 1e-15);
    }
}
