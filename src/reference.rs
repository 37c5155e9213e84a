//! The reference generator, the paper's eq. (11).
//!
//! A second-order system drives a desired pose `(p_d, Q_d)` with velocities
//! `(v_d, ω_d)` towards a target `(p_T, Q_T)`:
//!
//! ```text
//! v̇_d = α (−v_d − β (p_d − p_T))
//! ω̇_d = α (−ω_d − β · 2 η_e ε_e),    Q_e = Q_d ⊗ Q_T⁻¹ = [η_e, ε_e], η_e ≥ 0
//! ```
//!
//! with `α = 5 s⁻¹` and `β = 0.8 s⁻¹` by default. Per axis the translational
//! error obeys `ë + α ė + αβ e = 0`, whose poles are the roots of
//! `s² + α s + αβ`: −1 and −4 s⁻¹ for the defaults, so the motion is
//! overdamped and, starting from rest, reaches the target without overshoot.
//! The rotational error is taken the short way round (`η_e ≥ 0`); from rest
//! it stays on its initial axis and behaves like the translation with the
//! stiffness reduced by `sin θ / θ ≤ 1`, so it does not overshoot either.
//!
//! Everything is expressed in the task's frame, the frame the target is
//! given in (`{w}` for global tasks, `{m}` for local ones): `ω_d` is a
//! left (task-frame) angular velocity, `Q̇_d = ½ (0, ω_d) ⊗ Q_d`.
//!
//! Integration over a step `dt`, in sub-steps `h ≤ 10 ms`: the velocities by
//! a semi-implicit Euler step (implicit in the damping term),
//! `v ← (v − h αβ e) / (1 + h α)`, then the pose with the new velocity,
//! `p_d ← p_d + h v_d` and `Q_d ← exp(ω_d h) ⊗ Q_d` (renormalised). The
//! discrete poles are real and in (0, 1) for the defaults at these step
//! sizes, so the discrete motion is overdamped as well.
//!
//! [`PlanarReferenceGenerator`] is the same system on the mobile base's
//! `(x, y, yaw)`, with the yaw error wrapped to (−π, π].

use crate::error::{Error, Result};
use crate::spatial::{Pose, Quat, Vec3};
use crate::tasks::check_pose;

/// Longest internal integration sub-step `[s]`; longer steps are split.
const MAX_SUBSTEP: f64 = 0.01;
/// Longest step accepted by `step` `[s]`.
const MAX_STEP: f64 = 1.0;

/// Gains of the reference generator, eq. (11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceParams {
    /// Damping gain α `[1/s]`, > 0. Default: 5.
    pub alpha: f64,
    /// Stiffness gain β `[1/s]`, > 0. Default: 0.8. With the default α the
    /// poles are −1 and −4 s⁻¹; the motion is overdamped (no overshoot from
    /// rest) while `β ≤ α / 4`.
    pub beta: f64,
}

impl Default for ReferenceParams {
    fn default() -> Self {
        ReferenceParams {
            alpha: 5.0,
            beta: 0.8,
        }
    }
}

impl ReferenceParams {
    /// Checks that α and β are finite and positive.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending gain.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    name: name.into(),
                    reason: format!("must be finite and > 0, got {value}"),
                });
            }
        }
        Ok(())
    }

    /// The poles `[1/s]` of the linearised error dynamics, the roots of
    /// `s² + α s + αβ`, as `(slow, fast)` real parts. They are real (and
    /// the motion overdamped) when `β ≤ α / 4`.
    pub fn poles(&self) -> (f64, f64) {
        let (a, b) = (self.alpha, self.beta);
        let disc = a * a - 4.0 * a * b;
        if disc >= 0.0 {
            let r = disc.sqrt();
            (0.5 * (-a + r), 0.5 * (-a - r))
        } else {
            (-0.5 * a, -0.5 * a)
        }
    }
}

/// One sample of the reference: the desired pose and twist, in the task's
/// frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Desired position `p_d` `[m]`.
    pub position: Vec3,
    /// Desired orientation `Q_d` (unit quaternion, scalar first).
    pub orientation: Quat,
    /// Desired linear velocity `v_d` `[m/s]`.
    pub linear_velocity: Vec3,
    /// Desired angular velocity `ω_d` `[rad/s]`, task-frame (left) rate.
    pub angular_velocity: Vec3,
}

impl Reference {
    /// At rest at `pose`.
    fn at_rest(pose: &Pose) -> Self {
        Reference {
            position: pose.translation,
            orientation: pose.quat(),
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
        }
    }

    /// The desired pose as a transform `task_from_desired`.
    pub fn pose(&self) -> Pose {
        Pose::from_parts(self.position, self.orientation)
    }
}

/// The reference generator of eq. (11) on a full pose.
#[derive(Clone, Debug)]
pub struct ReferenceGenerator {
    params: ReferenceParams,
    state: Reference,
    target_position: Vec3,
    target_orientation: Quat,
}

impl ReferenceGenerator {
    /// A generator at rest at `start`, with the target also at `start`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive or non-finite gain or
    /// a start pose whose rotation is not a rotation, [`Error::NonFinite`]
    /// for a non-finite start pose.
    pub fn new(start: Pose, params: ReferenceParams) -> Result<Self> {
        params.validate()?;
        check_pose(&start, "reference start pose")?;
        let state = Reference::at_rest(&start);
        Ok(ReferenceGenerator {
            params,
            state,
            target_position: state.position,
            target_orientation: state.orientation,
        })
    }

    /// The gains.
    pub fn params(&self) -> ReferenceParams {
        self.params
    }

    /// Sets the target `(p_T, Q_T)`, a pose in the task's frame. The state
    /// (pose and velocities) is kept, so the reference moves on smoothly.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if the pose has a non-finite entry,
    /// [`Error::InvalidParameter`] if its rotation is not a rotation
    /// (orthonormal to 1e-3, determinant +1); the previous target is then
    /// kept.
    pub fn set_target(&mut self, target: Pose) -> Result<()> {
        check_pose(&target, "reference target")?;
        self.target_position = target.translation;
        self.target_orientation = target.quat();
        Ok(())
    }

    /// The current target as a transform `task_from_target`.
    pub fn target(&self) -> Pose {
        Pose::from_parts(self.target_position, self.target_orientation)
    }

    /// Puts the reference at rest at `pose` (e.g. the measured pose when a
    /// task is switched on). The target is not changed.
    ///
    /// # Errors
    /// As [`ReferenceGenerator::set_target`].
    pub fn reset(&mut self, pose: Pose) -> Result<()> {
        check_pose(&pose, "reference reset pose")?;
        self.state = Reference::at_rest(&pose);
        Ok(())
    }

    /// The current sample, without advancing.
    pub fn current(&self) -> Reference {
        self.state
    }

    /// The position error `p_d − p_T` `[m]`.
    pub fn position_error(&self) -> Vec3 {
        self.state.position - self.target_position
    }

    /// The orientation error `2 η_e ε_e` of `Q_e = Q_d ⊗ Q_T⁻¹`, short way
    /// round `[rad]` (for small errors, the rotation vector).
    pub fn orientation_error(&self) -> Vec3 {
        self.error_quat().error_vector()
    }

    /// The rotation angle of `Q_e` `[rad]`, in `[0, π]`.
    pub fn orientation_error_angle(&self) -> f64 {
        self.error_quat().angle()
    }

    fn error_quat(&self) -> Quat {
        self.state.orientation * self.target_orientation.conjugate()
    }

    /// True when the desired pose is within `pos_tol` `[m]` and `ang_tol`
    /// `[rad]` of the target. Velocities are not checked; from rest they
    /// decay together with the error.
    pub fn reached(&self, pos_tol: f64, ang_tol: f64) -> bool {
        self.position_error().norm() <= pos_tol && self.orientation_error_angle() <= ang_tol
    }

    /// Advances the reference by `dt` `[s]` (the control period, typically
    /// 0.008 s) and returns the new sample.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `dt` is not finite or not in
    /// `(0, 1] s`; the state is then unchanged.
    pub fn step(&mut self, dt: f64) -> Result<Reference> {
        let (n, h) = substeps(dt)?;
        let ReferenceParams { alpha, beta } = self.params;
        let damp = 1.0 / (1.0 + h * alpha);
        for _ in 0..n {
            let e_p = self.position_error();
            let e_o = self.orientation_error();
            let s = &mut self.state;
            s.linear_velocity = (s.linear_velocity - e_p * (h * alpha * beta)) * damp;
            s.angular_velocity = (s.angular_velocity - e_o * (h * alpha * beta)) * damp;
            s.position += s.linear_velocity * h;
            s.orientation = s.orientation.integrate_world(s.angular_velocity, h);
        }
        Ok(self.state)
    }
}

/// One sample of the planar reference for the mobile base, in `{w}`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanarReference {
    /// Desired `(x [m], y [m], yaw [rad])`. The yaw is continuous (not
    /// wrapped), so it can be compared directly with the base's yaw joint.
    pub pose: [f64; 3],
    /// Desired `(ẋ [m/s], ẏ [m/s], ψ̇ [rad/s])`, world frame.
    pub velocity: [f64; 3],
}

/// The reference generator of eq. (11) on the base's `(x, y, yaw)`: the
/// same second-order system per coordinate, with the yaw error
/// `ψ_d − ψ_T` wrapped to (−π, π] (the short way round).
#[derive(Clone, Debug)]
pub struct PlanarReferenceGenerator {
    params: ReferenceParams,
    state: PlanarReference,
    target: [f64; 3],
}

impl PlanarReferenceGenerator {
    /// A generator at rest at `start = (x [m], y [m], yaw [rad])`, with the
    /// target also at `start`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad gain, [`Error::NonFinite`] for
    /// a non-finite start.
    pub fn new(start: [f64; 3], params: ReferenceParams) -> Result<Self> {
        params.validate()?;
        crate::error::ensure_finite(&start, || "planar reference start".into())?;
        Ok(PlanarReferenceGenerator {
            params,
            state: PlanarReference {
                pose: start,
                velocity: [0.0; 3],
            },
            target: start,
        })
    }

    /// Sets the target `(x [m], y [m], yaw [rad])`; any yaw is accepted.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite entry (the target is kept).
    pub fn set_target(&mut self, target: [f64; 3]) -> Result<()> {
        crate::error::ensure_finite(&target, || "planar reference target".into())?;
        self.target = target;
        Ok(())
    }

    /// The current target.
    pub fn target(&self) -> [f64; 3] {
        self.target
    }

    /// Puts the reference at rest at `pose`; the target is not changed.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite entry.
    pub fn reset(&mut self, pose: [f64; 3]) -> Result<()> {
        crate::error::ensure_finite(&pose, || "planar reference reset pose".into())?;
        self.state = PlanarReference {
            pose,
            velocity: [0.0; 3],
        };
        Ok(())
    }

    /// The current sample, without advancing.
    pub fn current(&self) -> PlanarReference {
        self.state
    }

    /// The error `(x_d − x_T, y_d − y_T, wrap(ψ_d − ψ_T))` `[m, m, rad]`.
    pub fn error(&self) -> [f64; 3] {
        let (p, t) = (self.state.pose, self.target);
        [p[0] - t[0], p[1] - t[1], wrap_angle(p[2] - t[2])]
    }

    /// True when the position is within `pos_tol` `[m]` (Euclidean, in the
    /// plane) and the wrapped yaw within `ang_tol` `[rad]` of the target.
    pub fn reached(&self, pos_tol: f64, ang_tol: f64) -> bool {
        let e = self.error();
        e[0].hypot(e[1]) <= pos_tol && e[2].abs() <= ang_tol
    }

    /// Advances the reference by `dt` `[s]` and returns the new sample.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `dt` is not finite or not in
    /// `(0, 1] s`; the state is then unchanged.
    pub fn step(&mut self, dt: f64) -> Result<PlanarReference> {
        let (n, h) = substeps(dt)?;
        let ReferenceParams { alpha, beta } = self.params;
        let damp = 1.0 / (1.0 + h * alpha);
        for _ in 0..n {
            let e = self.error();
            let s = &mut self.state;
            for i in 0..3 {
                s.velocity[i] = (s.velocity[i] - h * alpha * beta * e[i]) * damp;
                s.pose[i] += h * s.velocity[i];
            }
        }
        Ok(self.state)
    }
}

pub use crate::spatial::wrap_angle;

/// Number and length of the sub-steps for a step `dt`.
fn substeps(dt: f64) -> Result<(usize, f64)> {
    if !(dt.is_finite() && dt > 0.0 && dt <= MAX_STEP) {
        return Err(Error::InvalidParameter {
            name: "dt".into(),
            reason: format!("must be finite and in (0, {MAX_STEP}] s, got {dt}"),
        });
    }
    let n = (dt / MAX_SUBSTEP).ceil().max(1.0) as usize;
    Ok((n, dt / n as f64))
}

#[cfg(test)]
mod tests;
