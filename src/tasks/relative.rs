//! The relative pose task, eq. (4): the left tool frame relative to the
//! right one, in `{r}`.

use crate::error::Result;
use crate::kinematics::{Configuration, FrameId, Jacobian};
use crate::spatial::{Pose, Vec3};
use crate::stack::{Task, TaskRows};

use super::{PoseReference, pose_error};

/// Keeps the pose `r_from_l` of frame `{l}` relative to frame `{r}`: rows
///
/// ```text
/// diag(ᵐR_rᵀ, ᵐR_rᵀ) [ᵐJ_l − Γ_rl ᵐJ_r] q̇ = [v_d; ω_d] + K [p_d − ʳp_l; e_o]
/// Γ_rl = [[I, −S(p_rl)], [0, I]],  p_rl = ᵐp_l − ᵐp_r
/// ```
///
/// (eq. (4)): `Γ_rl ᵐJ_r` is the velocity of the point of `{r}`'s body at
/// `{l}`'s origin, so the rows are the motion of `{l}` seen from `{r}`,
/// in `{r}` axes. The base does not enter (its columns are zero). Units:
/// `[m/s]`, `[rad/s]`.
#[derive(Clone, Debug)]
pub struct RelativePoseTask {
    left: FrameId,
    right: FrameId,
    reference: PoseReference,
    jl: Jacobian,
    jr: Jacobian,
}

impl RelativePoseTask {
    /// Keeps `left` at `r_from_l` relative to `right`. A pose that is not
    /// finite, or whose rotation is not a rotation, is refused by the
    /// first solve.
    pub fn new(left: FrameId, right: FrameId, r_from_l: Pose) -> Self {
        RelativePoseTask {
            left,
            right,
            reference: PoseReference::at(r_from_l),
            jl: Jacobian::zeros(0),
            jr: Jacobian::zeros(0),
        }
    }

    /// Sets a fixed desired relative pose `r_from_l`.
    ///
    /// # Errors
    /// [`Error::NonFinite`](crate::Error::NonFinite) if it is not finite,
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) if its
    /// rotation is not a rotation (orthonormal to 1e-3, determinant +1).
    pub fn set_target(&mut self, r_from_l: Pose) -> Result<()> {
        self.set_reference(r_from_l, Vec3::ZERO, Vec3::ZERO)
    }

    /// Sets the desired relative pose and its rate `[m/s]`, `[rad/s]` in `{r}`.
    ///
    /// # Errors
    /// As [`RelativePoseTask::set_target`], and
    /// [`Error::NonFinite`](crate::Error::NonFinite) for a non-finite
    /// velocity.
    pub fn set_reference(&mut self, r_from_l: Pose, linear: Vec3, angular: Vec3) -> Result<()> {
        self.reference
            .set(r_from_l, linear, angular, "relative task reference")
    }

    /// The desired `r_from_l`.
    pub fn desired(&self) -> Pose {
        self.reference.desired
    }

    /// The current `r_from_l`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a frame of another model.
    pub fn current(&self, config: &Configuration) -> Result<Pose> {
        Ok(config.base_from(self.right)?.inverse() * config.base_from(self.left)?)
    }

    /// The error `[p_d − ʳp_l; e_o]` `[m, rad]` in `{r}`.
    ///
    /// # Errors
    /// As [`RelativePoseTask::current`].
    pub fn error(&self, config: &Configuration) -> Result<[f64; 6]> {
        Ok(pose_error(&self.reference.desired, &self.current(config)?))
    }
}

impl Task<Configuration> for RelativePoseTask {
    fn dim(&self, _: &Configuration) -> usize {
        6
    }

    fn evaluate(&mut self, config: &Configuration, out: &mut TaskRows<'_>) -> Result<()> {
        self.reference.check("relative pose target")?;
        let n = out.n();
        self.jl.resize(n);
        self.jr.resize(n);
        config.jacobian_base(self.left, Vec3::ZERO, &mut self.jl)?;
        config.jacobian_base(self.right, Vec3::ZERO, &mut self.jr)?;
        let base_from_r = config.base_from(self.right)?;
        let rt = base_from_r.rotation.transpose();
        let p_rl = config.base_from(self.left)?.translation - base_from_r.translation;
        for j in 0..n {
            let (vl, wl) = (self.jl.linear(j), self.jl.angular(j));
            let (vr, wr) = (self.jr.linear(j), self.jr.angular(j));
            // ᵐJ_l − Γ_rl ᵐJ_r, column j: [v_l − v_r + p_rl × ω_r; ω_l − ω_r].
            let v = rt * (vl - vr + p_rl.cross(wr));
            let w = rt * (wl - wr);
            for (i, value) in [v.x, v.y, v.z, w.x, w.y, w.z].into_iter().enumerate() {
                out.jacobian_row(i)[j] = value;
            }
        }
        let error = self.error(config)?;
        out.error.copy_from_slice(&error);
        let (v, w) = (self.reference.linear_velocity, self.reference.angular_velocity);
        out.feedforward.copy_from_slice(&[v.x, v.y, v.z, w.x, w.y, w.z]);
        Ok(())
    }
}
