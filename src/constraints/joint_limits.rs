//! Joint position and velocity limits, eq. (9), with the base's speed limits
//! as rows rotated into the base frame.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::kinematics::{Configuration, JointLimit};
use crate::stack::{Constraint, Rows};

use super::velocity_box::VelocityBox;

/// Default position damping `ε_l` `[1/s]` (the paper's value).
pub const DEFAULT_POSITION_GAIN: f64 = 0.5;

/// Keeps every joint inside its (soft) position limits and below its speed:
///
/// ```text
/// max(ε_l (q_min − q), −V_q) ≤ q̇ ≤ min(ε_l (q_max − q), V_q)      (eq. 9)
/// ```
///
/// one row per joint (`[rad/s]` or `[m/s]`). Outside a limit the bound
/// turns positive and drives the joint back at rate `ε_l`·overshoot, never
/// faster than `V_q`. A planar base ([`JointLimits::with_planar_base`]) has
/// no position limits, and its speed limits hold in its own frame:
/// `|cos ψ ẋ + sin ψ ẏ| ≤ V_x`, `|−sin ψ ẋ + cos ψ ẏ| ≤ V_y`, `|ψ̇| ≤ V_ψ`.
#[derive(Clone, Debug)]
pub struct JointLimits {
    limits: Vec<JointLimit>,
    gain: f64,
    base: Option<(Range<usize>, [f64; 3])>,
    speed_scale: f64,
}

impl JointLimits {
    /// Limits for every joint (`limits[i]` for `q[i]`), with position gain
    /// `gain` = ε_l `[1/s]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a gain that is not finite and
    /// positive, a lower limit above an upper one, a NaN limit, or a speed
    /// limit that is not positive.
    pub fn new(limits: Vec<JointLimit>, gain: f64) -> Result<Self> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(Error::InvalidParameter {
                name: "gain".into(),
                reason: format!("must be finite and positive, got {gain}"),
            });
        }
        for (i, l) in limits.iter().enumerate() {
            if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
                return Err(Error::InvalidParameter {
                    name: format!("limits[{i}]"),
                    reason: format!("lower {} must not exceed upper {}", l.lower, l.upper),
                });
            }
            if l.velocity.is_nan() || l.velocity <= 0.0 {
                return Err(Error::InvalidParameter {
                    name: format!("limits[{i}].velocity"),
                    reason: format!("must be positive, got {}", l.velocity),
                });
            }
        }
        Ok(JointLimits {
            limits,
            gain,
            base: None,
            speed_scale: 1.0,
        })
    }

    /// Treats joints `columns` (x, y, yaw) as a planar base whose speed
    /// limits `[V_x, V_y, V_ψ]` hold in its own frame.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `columns` spans three joints inside
    /// the limits and the speeds are positive.
    pub fn with_planar_base(mut self, columns: Range<usize>, speeds: [f64; 3]) -> Result<Self> {
        if columns.len() != 3 || columns.end > self.limits.len() {
            return Err(Error::InvalidParameter {
                name: "columns".into(),
                reason: format!("need 3 base joints inside 0..{}", self.limits.len()),
            });
        }
        if !speeds.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(Error::InvalidParameter {
                name: "speeds".into(),
                reason: format!("must be finite and positive, got {speeds:?}"),
            });
        }
        self.base = Some((columns, speeds));
        Ok(self)
    }

    /// The speed limits as a [`VelocityBox`], for exact row screening.
    pub fn velocity_box(&self) -> VelocityBox {
        VelocityBox {
            speeds: self.limits.iter().map(|l| l.velocity).collect(),
            base: self.base.clone(),
        }
    }

    /// The limits, in `q` order.
    pub fn limits(&self) -> &[JointLimit] {
        &self.limits
    }

    /// Scales every speed limit by `scale` in `(0, 1]` (e.g. to slow the
    /// robot while a sensor is stale); 1 restores them.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a scale outside `(0, 1]`.
    pub fn set_speed_scale(&mut self, scale: f64) -> Result<()> {
        if !(scale > 0.0 && scale <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "speed_scale".into(),
                reason: format!("must be in (0, 1], got {scale}"),
            });
        }
        self.speed_scale = scale;
        Ok(())
    }

    /// The bounds `(lo, hi)` of eq. (9) for joint `i` at position `q`.
    pub fn bounds(&self, i: usize, q: f64) -> (f64, f64) {
        let l = &self.limits[i];
        let v = l.velocity * self.speed_scale;
        // Clamping both bounds to [−V, V] keeps lo ≤ hi even far outside a
        // limit, where both point back inside.
        let hi = (self.gain * (l.upper - q)).clamp(-v, v);
        let lo = (self.gain * (l.lower - q)).clamp(-v, v);
        (lo, hi)
    }
}

impl Constraint<Configuration> for JointLimits {
    fn fill(&mut self, config: &Configuration, out: &mut Rows) -> Result<()> {
        let q = config.q();
        if q.len() != self.limits.len() || out.n() != q.len() {
            return Err(Error::DimensionMismatch {
                what: "joint limits".into(),
                expected: self.limits.len(),
                got: q.len(),
            });
        }
        let base = self.base.as_ref().map(|(c, _)| c.clone()).unwrap_or(0..0);
        for i in (0..q.len()).filter(|i| !base.contains(i)) {
            let (lo, hi) = self.bounds(i, q[i]);
            out.push_with(lo, hi, |a| a[i] = 1.0);
        }
        if let Some((cols, speeds)) = &self.base {
            let [vx, vy, vw] = speeds.map(|v| v * self.speed_scale);
            let (vx, vy, vw) = (&vx, &vy, &vw);
            let (x, y, yaw) = (cols.start, cols.start + 1, cols.start + 2);
            let (s, c) = q[yaw].sin_cos();
            out.push_with(-vx, *vx, |a| {
                a[x] = c;
                a[y] = s;
            });
            out.push_with(-vy, *vy, |a| {
                a[x] = -s;
                a[y] = c;
            });
            out.push_with(-vw, *vw, |a| a[yaw] = 1.0);
        }
        Ok(())
    }
}
