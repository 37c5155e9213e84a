//! The centre-of-mass task.

use crate::error::{Error, Result};
use crate::kinematics::{Configuration, Jacobian};
use crate::spatial::Vec3;
use crate::stack::{Task, TaskRows};

/// Drives the robot's centre of mass `c` (in `{w}`) toward a target: rows
/// `J_c q̇ = ċ_d + K (c_d − c)` for the chosen axes, with
/// `J_c = Σ mᵢ Jᵢ(cᵢ) / M` over the links' centres of mass (their masses
/// from the URDF's inertials, the root link's included:
/// [`Model::total_mass`](crate::kinematics::Model::total_mass)). Units `[m/s]`. Keep only x and y
/// ([`ComTask::with_axes`]) to hold a humanoid's balance over its feet.
#[derive(Clone, Debug)]
pub struct ComTask {
    target: Vec3,
    velocity: Vec3,
    axes: [bool; 3],
    jacobian: Jacobian,
}

impl ComTask {
    /// A task toward `target` `[m]` in `{w}`, all three axes.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite target.
    pub fn new(target: Vec3) -> Result<Self> {
        let mut task = ComTask {
            target: Vec3::ZERO,
            velocity: Vec3::ZERO,
            axes: [true; 3],
            jacobian: Jacobian::zeros(0),
        };
        task.set_reference(target, Vec3::ZERO)?;
        Ok(task)
    }

    /// Keeps only the rows of the axes set in `axes` (x, y, z of `{w}`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if no axis is kept.
    pub fn with_axes(mut self, axes: [bool; 3]) -> Result<Self> {
        if !axes.iter().any(|a| *a) {
            return Err(Error::InvalidParameter {
                name: "axes".into(),
                reason: "keeps no row".into(),
            });
        }
        self.axes = axes;
        Ok(self)
    }

    /// Sets the target `[m]` and its feed-forward velocity `[m/s]`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for non-finite values.
    pub fn set_reference(&mut self, target: Vec3, velocity: Vec3) -> Result<()> {
        if !(target.is_finite() && velocity.is_finite()) {
            return Err(Error::NonFinite {
                what: "centre-of-mass target".into(),
            });
        }
        self.target = target;
        self.velocity = velocity;
        Ok(())
    }

    /// The target `[m]`.
    pub fn target(&self) -> Vec3 {
        self.target
    }

    /// The error `c_d − c` `[m]` on all three axes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a model without mass.
    pub fn error(&self, config: &Configuration) -> Result<Vec3> {
        Ok(self.target - config.com()?)
    }
}

impl Task<Configuration> for ComTask {
    fn dim(&self, _: &Configuration) -> usize {
        self.axes.iter().filter(|a| **a).count()
    }

    fn evaluate(&mut self, config: &Configuration, out: &mut TaskRows<'_>) -> Result<()> {
        super::check_columns(config, out.n(), "centre-of-mass task")?;
        self.jacobian.resize(out.n());
        config.com_jacobian(&mut self.jacobian)?;
        let error = self.error(config)?;
        for (k, i) in (0..3).filter(|&i| self.axes[i]).enumerate() {
            out.jacobian_row(k).copy_from_slice(self.jacobian.row(i));
            out.error[k] = error[i];
            out.feedforward[k] = self.velocity[i];
        }
        Ok(())
    }
}
