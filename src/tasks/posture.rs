//! The posture task: joint variables toward target values.

use crate::error::{Error, Result};
use crate::kinematics::{Base, Configuration, JointId, Model, ModelId};
use crate::stack::{Task, TaskRows};

use super::base::wrap_angle;

/// Drives chosen variables of q toward targets: one row per variable,
/// `q̇ᵢ = K (q_target,i − qᵢ)`, the error wrapped to `(−π, π]` for a
/// continuous joint or a planar base's yaw. Units: `[rad/s]` or `[m/s]`.
///
/// Placed at the lowest level, it settles the redundancy the tasks above
/// leave (a "home" posture). A floating base's variables are not posture
/// variables: drive the root with a [`PoseTask`](super::PoseTask) instead.
#[derive(Clone, Debug)]
pub struct PostureTask {
    model: ModelId,
    columns: Vec<usize>,
    targets: Vec<f64>,
    wraps: Vec<bool>,
}

impl PostureTask {
    /// Every joint variable of `model` (and a planar base's `x, y, yaw`)
    /// toward `target` (length [`Model::nq`], in q order; a floating base's
    /// entries are not used).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a wrong length,
    /// [`Error::NonFinite`] for a non-finite target.
    pub fn new(model: &Model, target: &[f64]) -> Result<Self> {
        if target.len() != model.nq() {
            return Err(Error::DimensionMismatch {
                what: "posture target".into(),
                expected: model.nq(),
                got: target.len(),
            });
        }
        let count = match model.base() {
            Base::Floating => model.joint_count(),
            _ => model.nq(),
        };
        Self::build(model, (0..count).collect(), &target[..count])
    }

    /// The variables `joints` toward `targets` (one each).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a variable of another model, a
    /// floating base's variable or one listed twice; as [`PostureTask::new`]
    /// otherwise.
    pub fn joints(model: &Model, joints: &[JointId], targets: &[f64]) -> Result<Self> {
        let mut columns = Vec::with_capacity(joints.len());
        for &j in joints {
            let i = model.joint_index(j)?;
            if model.base() == Base::Floating && i >= model.joint_count() {
                return Err(Error::InvalidParameter {
                    name: model.joint_names()[i].clone(),
                    reason: "a floating base's variable is not a posture variable".into(),
                });
            }
            if columns.contains(&i) {
                return Err(Error::InvalidParameter {
                    name: model.joint_names()[i].clone(),
                    reason: "listed twice".into(),
                });
            }
            columns.push(i);
        }
        if targets.len() != columns.len() {
            return Err(Error::DimensionMismatch {
                what: "posture targets".into(),
                expected: columns.len(),
                got: targets.len(),
            });
        }
        Self::build(model, columns, targets)
    }

    fn build(model: &Model, columns: Vec<usize>, targets: &[f64]) -> Result<Self> {
        let wraps = columns.iter().map(|&i| model.wraps(i)).collect();
        let mut task = PostureTask {
            model: model.id(),
            targets: vec![0.0; columns.len()],
            columns,
            wraps,
        };
        task.set_target(targets)?;
        Ok(task)
    }

    /// Sets the targets (one per variable of the task, in its order).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`].
    pub fn set_target(&mut self, targets: &[f64]) -> Result<()> {
        if targets.len() != self.columns.len() {
            return Err(Error::DimensionMismatch {
                what: "posture targets".into(),
                expected: self.columns.len(),
                got: targets.len(),
            });
        }
        crate::error::ensure_finite(targets, || "posture targets".into())?;
        self.targets.copy_from_slice(targets);
        Ok(())
    }

    /// The variables (indices of q and q̇) the task drives.
    pub fn columns(&self) -> &[usize] {
        &self.columns
    }

    /// The targets, in [`PostureTask::columns`] order.
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The errors `q_target − q` (wrapped where the variable is an angle).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a configuration of another model.
    pub fn error(&self, config: &Configuration) -> Result<Vec<f64>> {
        self.check(config)?;
        Ok((0..self.columns.len())
            .map(|k| self.error_at(config, k))
            .collect())
    }

    fn error_at(&self, config: &Configuration, k: usize) -> f64 {
        let e = self.targets[k] - config.q()[self.columns[k]];
        if self.wraps[k] { wrap_angle(e) } else { e }
    }

    fn check(&self, config: &Configuration) -> Result<()> {
        if config.model().id() != self.model {
            return Err(Error::InvalidParameter {
                name: "posture task".into(),
                reason: "built for another model".into(),
            });
        }
        Ok(())
    }
}

impl Task<Configuration> for PostureTask {
    fn dim(&self, _: &Configuration) -> usize {
        self.columns.len()
    }

    fn evaluate(&mut self, config: &Configuration, out: &mut TaskRows<'_>) -> Result<()> {
        super::check_columns(config, out.n(), "posture task")?;
        self.check(config)?;
        for k in 0..self.columns.len() {
            out.jacobian_row(k)[self.columns[k]] = 1.0;
            out.error[k] = self.error_at(config, k);
        }
        Ok(())
    }
}
