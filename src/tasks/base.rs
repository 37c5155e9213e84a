//! The mobile platform task, eq. (5): the base's planar pose in `{w}`.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::kinematics::Configuration;
use crate::stack::{Task, TaskRows};

/// Drives the base's `(x, y, yaw)` in `{w}` to a desired value: three rows
/// `[0 0 J_m] q̇ = ẋ_d + K (x_d − x)` with `J_m = I₃` (the base joints are
/// `x`, `y`, `yaw` themselves); the yaw error is wrapped to `(−π, π]`.
/// Units: `[m/s]`, `[m/s]`, `[rad/s]`.
#[derive(Clone, Debug)]
pub struct BaseTask {
    columns: Range<usize>,
    desired: [f64; 3],
    velocity: [f64; 3],
}

impl BaseTask {
    /// A task on the base joints `columns` (three: x, y, yaw — the whole-body
    /// model's `base()` range) toward `desired = [x, y, yaw]` `[m, m, rad]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `columns` spans three joints;
    /// [`Error::NonFinite`] for a non-finite target.
    pub fn new(columns: Range<usize>, desired: [f64; 3]) -> Result<Self> {
        if columns.len() != 3 {
            return Err(Error::InvalidParameter {
                name: "columns".into(),
                reason: format!("the base has 3 joints (x, y, yaw), got {}", columns.len()),
            });
        }
        let mut task = BaseTask {
            columns,
            desired: [0.0; 3],
            velocity: [0.0; 3],
        };
        task.set_reference(desired, [0.0; 3])?;
        Ok(task)
    }

    /// A task on `model`'s planar base (omnidirectional or differential
    /// drive) toward `desired = [x, y, yaw]` `[m, m, rad]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a model without a planar base;
    /// [`Error::NonFinite`] for a non-finite target.
    pub fn for_model(model: &crate::kinematics::Model, desired: [f64; 3]) -> Result<Self> {
        if !model.base().is_planar() {
            return Err(Error::InvalidParameter {
                name: "model".into(),
                reason: format!(
                    "the base task needs a planar base, `{}` has {:?}",
                    model.name(),
                    model.base()
                ),
            });
        }
        Self::new(model.base_columns(), desired)
    }

    /// Sets the desired `[x, y, yaw]` and its rate `[m/s, m/s, rad/s]`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if any value is not finite.
    pub fn set_reference(&mut self, desired: [f64; 3], velocity: [f64; 3]) -> Result<()> {
        if !desired.iter().chain(&velocity).all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "base task reference".into(),
            });
        }
        self.desired = desired;
        self.velocity = velocity;
        Ok(())
    }

    /// Sets a fixed desired `[x, y, yaw]`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if any value is not finite.
    pub fn set_target(&mut self, desired: [f64; 3]) -> Result<()> {
        self.set_reference(desired, [0.0; 3])
    }

    /// The desired `[x, y, yaw]`.
    pub fn desired(&self) -> [f64; 3] {
        self.desired
    }

    /// The error `[x_d − x, y_d − y, wrap(yaw_d − yaw)]`.
    pub fn error(&self, config: &Configuration) -> [f64; 3] {
        let q = &config.q()[self.columns.clone()];
        [
            self.desired[0] - q[0],
            self.desired[1] - q[1],
            wrap_angle(self.desired[2] - q[2]),
        ]
    }
}

pub(crate) use crate::spatial::wrap_angle;

impl Task<Configuration> for BaseTask {
    fn dim(&self, _: &Configuration) -> usize {
        3
    }

    fn evaluate(&mut self, config: &Configuration, out: &mut TaskRows<'_>) -> Result<()> {
        super::check_columns(config, out.n(), "base task")?;
        if self.columns.end > out.n() {
            return Err(Error::DimensionMismatch {
                what: "base task columns".into(),
                expected: self.columns.end,
                got: out.n(),
            });
        }
        let error = self.error(config);
        for (k, j) in self.columns.clone().enumerate() {
            out.jacobian_row(k)[j] = 1.0;
            out.error[k] = error[k];
            out.feedforward[k] = self.velocity[k];
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::wrap_angle;

    #[test]
    fn angles_wrap_to_the_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_angle(-2.0 * PI + 0.1) - 0.1).abs() < 1e-12);
    }
}
