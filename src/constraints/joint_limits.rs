//! Joint position and velocity limits, eq. (9), with the base's speed limits
//! as rows rotated into the base frame.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::kinematics::{Base, Configuration, JointLimit, Model, ModelId};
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
/// one row per variable (`[rad/s]` or `[m/s]`); a variable with neither a
/// position nor a speed limit gets none, and a speed limit of 0 pins its
/// variable. Outside a limit the bound turns positive and drives the joint
/// back at rate `ε_l`·overshoot, never faster than `V_q`. A planar base
/// ([`JointLimits::with_planar_base`]) has no position limits, and its
/// speed limits hold in its own frame:
/// `|cos ψ ẋ + sin ψ ẏ| ≤ V_x`, `|−sin ψ ẋ + cos ψ ẏ| ≤ V_y`, `|ψ̇| ≤ V_ψ`;
/// with `V_y = 0` (a differential drive) the sideways row is the
/// no-slip equality `−sin ψ ẋ + cos ψ ẏ = 0`.
#[derive(Clone, Debug)]
pub struct JointLimits {
    limits: Vec<JointLimit>,
    gain: f64,
    base: Option<(Range<usize>, [f64; 3])>,
    /// A differential drive: the sideways speed stays 0.
    no_slip: bool,
    /// Entries of q̇ past the joints read no position (a floating base).
    positions: usize,
    speed_scale: f64,
    /// A model's planar or differential-drive base whose speeds were not
    /// set ([`JointLimits::from_model`]): the fill refuses to run.
    base_speeds_unset: bool,
    /// The model the limits were read from ([`JointLimits::from_model`]):
    /// a configuration of another is refused.
    model: Option<ModelId>,
}

impl JointLimits {
    /// Limits for every variable (`limits[i]` for `q̇[i]`), with position
    /// gain `gain` = ε_l `[1/s]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a gain that is not finite and
    /// positive, a lower limit above an upper one, a NaN limit, or a
    /// negative speed limit.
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
            if l.velocity.is_nan() || l.velocity < 0.0 {
                return Err(Error::InvalidParameter {
                    name: format!("limits[{i}].velocity"),
                    reason: format!("must be ≥ 0, got {}", l.velocity),
                });
            }
        }
        let positions = limits.len();
        Ok(JointLimits {
            limits,
            gain,
            base: None,
            no_slip: false,
            positions,
            speed_scale: 1.0,
            base_speeds_unset: false,
            model: None,
        })
    }

    /// The limits of every variable of `model`: its joints' (from the URDF,
    /// see [`Model::joint_limits`]) and a planar or differential-drive
    /// base's, which a URDF does not give: they must be set with
    /// [`JointLimits::with_base_speeds`] (`f64::INFINITY` for none) before
    /// the first fill, which otherwise fails naming them — an unlimited
    /// base follows a task's error times its gain (30 m/s for a target 3 m
    /// away at a gain of 10). A differential drive's sideways speed is 0
    /// either way (the no-slip row). A floating base has no limits.
    ///
    /// # Errors
    /// As [`JointLimits::new`].
    pub fn from_model(model: &Model, gain: f64) -> Result<Self> {
        let nj = model.joint_count();
        let mut limits = model.joint_limits();
        limits.truncate(nj);
        limits.resize(model.nv(), JointLimit::unbounded(f64::INFINITY));
        let mut jl = Self::new(limits, gain)?;
        jl.positions = nj;
        jl.model = Some(model.id());
        match model.base() {
            Base::Planar { .. } => jl.base = Some((model.base_columns(), [f64::INFINITY; 3])),
            Base::DifferentialDrive { .. } => {
                jl.base = Some((model.base_columns(), [f64::INFINITY, 0.0, f64::INFINITY]));
                jl.no_slip = true;
            }
            Base::Fixed(_) | Base::Floating => {}
        }
        if jl.base.is_some() {
            jl.positions = model.nv();
            jl.base_speeds_unset = true;
        }
        Ok(jl)
    }

    /// Sets the speed limits of every joint of q̇ whose limit is given:
    /// `speeds[i]` for `q̇[i]` (`None` keeps the limit).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a wrong length,
    /// [`Error::InvalidParameter`] for a negative or NaN speed.
    pub fn with_speeds(mut self, speeds: &[Option<f64>]) -> Result<Self> {
        if speeds.len() != self.limits.len() {
            return Err(Error::DimensionMismatch {
                what: "speed limits".into(),
                expected: self.limits.len(),
                got: speeds.len(),
            });
        }
        for (i, s) in speeds.iter().enumerate() {
            if let Some(v) = *s {
                if v.is_nan() || v < 0.0 {
                    return Err(Error::InvalidParameter {
                        name: format!("speeds[{i}]"),
                        reason: format!("must be ≥ 0, got {v}"),
                    });
                }
                self.limits[i].velocity = v;
            }
        }
        Ok(self)
    }

    /// The planar base's speed limits `[V_x, V_y, V_ψ]` in its own frame
    /// (forward `[m/s]`, sideways `[m/s]`, yaw `[rad/s]`; `+∞` unlimited, 0
    /// pins); a differential drive's sideways limit must be 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] without a planar base, for a negative or
    /// NaN speed, or a sideways speed for a differential drive.
    pub fn with_base_speeds(self, speeds: [f64; 3]) -> Result<Self> {
        let Some((columns, _)) = self.base.clone() else {
            return Err(Error::InvalidParameter {
                name: "base speeds".into(),
                reason: "the model has no planar base".into(),
            });
        };
        self.with_planar_base(columns, speeds)
    }

    /// Treats joints `columns` (x, y, yaw) as a planar base whose speed
    /// limits `[V_x, V_y, V_ψ]` hold in its own frame. The limits of a
    /// differential drive's model ([`JointLimits::from_model`]) keep their
    /// base and its no-slip row: only its own columns, with a sideways
    /// speed of 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `columns` spans three joints inside
    /// the limits and the speeds are ≥ 0 (`+∞` allowed), for columns other
    /// than the base's of limits read from a model with a planar or
    /// differential-drive base, and for a sideways speed on a differential
    /// drive.
    pub fn with_planar_base(mut self, columns: Range<usize>, speeds: [f64; 3]) -> Result<Self> {
        if columns.len() != 3 || columns.end > self.limits.len() {
            return Err(Error::InvalidParameter {
                name: "columns".into(),
                reason: format!("need 3 base joints inside 0..{}", self.limits.len()),
            });
        }
        if !speeds.iter().all(|v| *v >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "speeds".into(),
                reason: format!("must be ≥ 0, got {speeds:?}"),
            });
        }
        // Limits read from a model with a planar base: that base is its
        // columns (others would leave it unlimited and take three joints'
        // position limits away).
        if self.model.is_some()
            && let Some((own, _)) = &self.base
            && *own != columns
        {
            return Err(Error::InvalidParameter {
                name: "columns".into(),
                reason: format!("the model's base is its columns {own:?}, got {columns:?}"),
            });
        }
        if self.no_slip && speeds[1] != 0.0 {
            return Err(Error::InvalidParameter {
                name: "base speeds".into(),
                reason: format!("a differential drive cannot move sideways, got {}", speeds[1]),
            });
        }
        self.base = Some((columns, speeds));
        self.base_speeds_unset = false;
        Ok(self)
    }

    /// The speed limits as a [`VelocityBox`], for exact row screening.
    pub fn velocity_box(&self) -> VelocityBox {
        // An unlimited speed is the largest finite one, so that a zero
        // coefficient contributes 0 rather than 0·∞.
        let finite = |v: f64| v.min(f64::MAX);
        VelocityBox {
            speeds: self.limits.iter().map(|l| finite(l.velocity)).collect(),
            base: self.base.clone().map(|(c, s)| (c, s.map(finite))),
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

    /// The bounds `(lo, hi)` of eq. (9) for column `i` at position `q`.
    ///
    /// # Panics
    /// If `i` is not one of the limits' columns (`i ≥ nv`), as a slice
    /// index out of range does.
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
        let n = self.limits.len();
        if out.n() != n {
            return Err(Error::DimensionMismatch {
                what: "joint limits' rows".into(),
                expected: n,
                got: out.n(),
            });
        }
        if q.len() < self.positions || (self.positions == n && q.len() != n) {
            return Err(Error::DimensionMismatch {
                what: "joint limits' positions q (a configuration of another model?)".into(),
                expected: self.positions,
                got: q.len(),
            });
        }
        if self.model.is_some_and(|m| m != config.model().id()) {
            return Err(Error::InvalidParameter {
                name: "joint limits".into(),
                reason: "read from another model than the configuration's".into(),
            });
        }
        if self.base_speeds_unset {
            return Err(Error::InvalidParameter {
                name: "joint limits' base speeds".into(),
                reason: "a URDF gives no speed limits for a planar or differential-drive base: \
                         set them with `with_base_speeds([V_x, V_y, V_ψ])` (`f64::INFINITY` for \
                         none, V_y = 0 for a differential drive)"
                    .into(),
            });
        }
        let base = self.base.as_ref().map(|(c, _)| c.clone()).unwrap_or(0..0);
        for i in (0..n).filter(|i| !base.contains(i)) {
            let (lo, hi) = self.bounds(i, if i < self.positions { q[i] } else { 0.0 });
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                continue;
            }
            out.push_with(lo, hi, |a| a[i] = 1.0);
        }
        if let Some((cols, speeds)) = &self.base {
            let [vx, vy, vw] = speeds.map(|v| v * self.speed_scale);
            let (vx, vy, vw) = (&vx, &vy, &vw);
            let (x, y, yaw) = (cols.start, cols.start + 1, cols.start + 2);
            let (s, c) = q[yaw].sin_cos();
            if vx.is_finite() {
                out.push_with(-vx, *vx, |a| {
                    a[x] = c;
                    a[y] = s;
                });
            }
            if vy.is_finite() {
                out.push_with(-vy, *vy, |a| {
                    a[x] = -s;
                    a[y] = c;
                });
            }
            if vw.is_finite() {
                out.push_with(-vw, *vw, |a| a[yaw] = 1.0);
            }
        }
        Ok(())
    }
}
