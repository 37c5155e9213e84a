//! Self-collision avoidance, eq. (6): velocity dampers between pairs of
//! bodies.

use crate::error::{Error, Result};
use crate::geometry::{Distance, Shape, distance};
use crate::kinematics::{Configuration, FrameId, Model};
use crate::rng::XorShift64;
use crate::spatial::Vec3;
use crate::stack::{Constraint, Rows};

use super::shapes::{BodyId, RobotShapes};
use super::velocity_box::VelocityBox;
use super::witnesses::{ENDS_WINDOW, NO_RATE, for_each_end};

/// Default self-collision damping `ε_c` `[1/s]` (the paper's value).
pub const DEFAULT_COLLISION_GAIN: f64 = 0.5;
/// Default self-collision safety distance `d_s` `[m]`.
pub const DEFAULT_SELF_SAFETY_DISTANCE: f64 = 0.03;
/// A row's coefficient no larger than this is rounding `[m]` (the rate at
/// which a unit joint speed moves two witness points apart): two bodies
/// fixed to each other get coefficients of order 1e-17.
const NO_COEFFICIENT: f64 = 1e-12;

/// For each pair `(i, j)` of bodies, with closest points `p_i`, `p_j`,
/// distance `d` and unit normal `n = (p_i − p_j)/d` (all in `{m}`):
///
/// ```text
/// nᵀ (J_i(p_i) − J_j(p_j)) q̇ ≥ −ε_c (d − d_s)          (eq. 6)
/// ```
///
/// with `J` the point Jacobians relative to the base (the base's own motion
/// moves both points alike and cancels), and, for a pair within 5 cm of
/// its safety distance, the same damper on each capsule end (its sphere)
/// and box corner of either body within 5 cm of `d` from the other body:
/// where the closest points are not unique (a box face along another),
/// the one witness's rate does not bound the others'. Units `[m/s]`. A row
/// that cannot bind inside the velocity limits (`max a·q̇ < ε_c (d − d_s)`)
/// is dropped: the screening is exact; so is a row without coefficients
/// but rounding (nothing moves the two points apart).
#[derive(Clone, Debug)]
pub struct SelfCollision {
    shapes: RobotShapes,
    pairs: Vec<(BodyId, BodyId)>,
    gain: f64,
    safety_distance: f64,
    speeds: Option<VelocityBox>,
    placed: Vec<Shape>,
    distances: Vec<f64>,
    row: Vec<f64>,
}

impl SelfCollision {
    /// Dampers for `pairs` of `shapes`, gain ε_c `[1/s]` and safety distance
    /// d_s `[m]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive gain, a negative safety
    /// distance or a pair naming an unknown or the same body twice.
    pub fn new(
        shapes: RobotShapes,
        pairs: Vec<(BodyId, BodyId)>,
        gain: f64,
        safety_distance: f64,
    ) -> Result<Self> {
        check_damper(gain, safety_distance)?;
        if let Some((a, b)) = pairs
            .iter()
            .find(|(a, b)| a == b || a.0 >= shapes.len() || b.0 >= shapes.len())
        {
            return Err(Error::InvalidParameter {
                name: "pairs".into(),
                reason: format!(
                    "pair ({}, {}) is not two distinct bodies of {}",
                    a.0,
                    b.0,
                    shapes.len()
                ),
            });
        }
        let distances = vec![f64::INFINITY; pairs.len()];
        Ok(SelfCollision {
            shapes,
            pairs,
            gain,
            safety_distance,
            speeds: None,
            placed: Vec::new(),
            distances,
            row: Vec::new(),
        })
    }

    /// Drops rows that cannot bind inside `speeds` (exact screening).
    pub fn with_screening(mut self, speeds: VelocityBox) -> Self {
        self.speeds = Some(speeds);
        self
    }

    /// The bodies (to switch the held object on and off).
    pub fn shapes_mut(&mut self) -> &mut RobotShapes {
        &mut self.shapes
    }

    /// The bodies.
    pub fn shapes(&self) -> &RobotShapes {
        &self.shapes
    }

    /// The pairs that get rows.
    pub fn pairs(&self) -> &[(BodyId, BodyId)] {
        &self.pairs
    }

    /// Each pair's distance `[m]` at the last fill (`+∞` for pairs with an
    /// inactive body).
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }

    /// The closest pair at the last fill and its distance `[m]`.
    pub fn closest(&self) -> Option<((BodyId, BodyId), f64)> {
        self.pairs
            .iter()
            .copied()
            .zip(self.distances.iter().copied())
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The distance of every pair at `config`, without rows.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a body on a frame of another model.
    pub fn pair_distances(&mut self, config: &Configuration) -> Result<Vec<Distance>> {
        self.shapes.in_base(config, &mut self.placed)?;
        Ok(self
            .pairs
            .iter()
            .map(|(a, b)| distance(&self.placed[a.0], &self.placed[b.0]))
            .collect())
    }
}

impl Constraint<Configuration> for SelfCollision {
    fn fill(&mut self, config: &Configuration, out: &mut Rows) -> Result<()> {
        let n = out.n();
        if config.nv() != n {
            return Err(Error::DimensionMismatch {
                what: "self-collision rows".into(),
                expected: config.nv(),
                got: n,
            });
        }
        self.shapes.in_base(config, &mut self.placed)?;
        for k in 0..self.pairs.len() {
            let (a, b) = self.pairs[k];
            let (ba, bb) = (self.shapes.body(a), self.shapes.body(b));
            if !(ba.active && bb.active) {
                self.distances[k] = f64::INFINITY;
                continue;
            }
            let (fa, fb) = (ba.frame, bb.frame);
            let (pa, pb) = (self.placed[a.0], self.placed[b.0]);
            let d = distance(&pa, &pb);
            self.distances[k] = d.distance;
            self.push_row(
                config,
                (fa, d.point_a),
                (fb, d.point_b),
                d.normal,
                d.distance,
                out,
            )?;
            // The ends of a capsule and the corners of a box, of either
            // body, near the closest distance: where the closest points are
            // not unique (a box face parallel to another), the one
            // witness's rate does not bound the others'. Only for a pair
            // within `ENDS_WINDOW` of its safety distance: farther out, the
            // closest points move to the end that comes in long before it
            // could matter (and most pairs are far apart).
            if d.distance > self.safety_distance + ENDS_WINDOW {
                continue;
            }
            for_each_end(&pa, &pb, d.distance, d.point_a, |w| {
                self.push_row(config, (fa, w.on_body), (fb, w.on_other), w.normal, w.gap, out)
            })?;
            for_each_end(&pb, &pa, d.distance, d.point_b, |w| {
                self.push_row(config, (fb, w.on_body), (fa, w.on_other), w.normal, w.gap, out)
            })?;
        }
        Ok(())
    }
}

impl SelfCollision {
    /// The damper on the points `a` and `b` (each on its frame, in `{m}`)
    /// at `gap` along `normal` (from `b` toward `a`), unless it cannot
    /// bind.
    fn push_row(
        &mut self,
        config: &Configuration,
        (frame_a, point_a): (FrameId, Vec3),
        (frame_b, point_b): (FrameId, Vec3),
        normal: Vec3,
        gap: f64,
        out: &mut Rows,
    ) -> Result<()> {
        let bound = -self.gain * (gap - self.safety_distance);
        self.row.clear();
        self.row.resize(out.n(), 0.0);
        config.add_rate(frame_a, point_a, normal, 1.0, &mut self.row);
        config.add_rate(frame_b, point_b, normal, -1.0, &mut self.row);
        // (sin, cos) of a zero yaw: rows are relative to the base, its
        // columns are zero. Without limits to screen by, a row without
        // coefficients but rounding is one whose entries are all below
        // `NO_COEFFICIENT`.
        let (cannot_bind, moves) = match &self.speeds {
            Some(s) => {
                let rate = s.max_rate_at(&self.row, (0.0, 1.0));
                (rate < -bound, rate > NO_RATE)
            }
            None => (false, self.row.iter().any(|v| v.abs() > NO_COEFFICIENT)),
        };
        if moves && !cannot_bind {
            out.push(&self.row, bound, f64::INFINITY)?;
        }
        Ok(())
    }
}

/// The checks of a damper's gain and safety distance (self-collision,
/// world collision).
///
/// # Errors
/// [`Error::InvalidParameter`] for a gain that is not finite and positive
/// or a safety distance that is not finite and ≥ 0.
pub(super) fn check_damper(gain: f64, safety_distance: f64) -> Result<()> {
    if !(gain.is_finite() && gain > 0.0) {
        return Err(Error::InvalidParameter {
            name: "gain".into(),
            reason: format!("must be positive, got {gain}"),
        });
    }
    if !(safety_distance.is_finite() && safety_distance >= 0.0) {
        return Err(Error::InvalidParameter {
            name: "safety_distance".into(),
            reason: format!("must be ≥ 0, got {safety_distance}"),
        });
    }
    Ok(())
}

/// Two bodies.
pub type BodyPair = (BodyId, BodyId);

/// A structural pair and the share of samples in which it was closer than
/// the threshold.
pub type ExcludedPair = (BodyId, BodyId, f64);

/// The `threshold` of [`classify_pairs`] for dampers of `safety_distance`:
/// that distance, and at least 2 cm (closer than that in most
/// configurations, a pair is held close by the kinematics).
pub fn structural_threshold(safety_distance: f64) -> f64 {
    safety_distance.max(0.02)
}

/// A pair whose distance changes by no more than this over the samples
/// `[m]` is held at it by the kinematics (rounding moves a distance by
/// about 1e-15 m).
const RIGID_SPAN: f64 = 1e-9;

/// The pairs of `shapes` that a damper can keep apart, by the rule of
/// `docs/DESIGN.md#structural-pairs`: a pair closer than `threshold` in
/// more than `fraction` (half) of `samples` configurations drawn uniformly
/// inside the joint limits of `model` (seeded; a continuous joint over a
/// turn, an unbounded prismatic one over ±1 m) is structural and excluded;
/// so is a pair whose distance is the same in every sample (no joint moves
/// the two bodies apart: a damper's row on it would have no coefficients),
/// and a pair of bodies on the same frame. Choose `threshold` at least the
/// safety distance of the [`SelfCollision`] the pairs are for
/// ([`structural_threshold`]): a pair kept although it lies inside that
/// distance in most configurations is pushed apart in most of them.
/// Returns `(kept, excluded)`.
pub fn classify_pairs(
    model: &Model,
    shapes: &RobotShapes,
    samples: usize,
    threshold: f64,
    fraction: f64,
    seed: u64,
) -> Result<(Vec<BodyPair>, Vec<ExcludedPair>)> {
    let n = shapes.len();
    let mut candidates = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if shapes.body(BodyId(i)).frame != shapes.body(BodyId(j)).frame {
                candidates.push((BodyId(i), BodyId(j)));
            }
        }
    }
    let mut close = vec![0usize; candidates.len()];
    // Each pair's smallest and largest distance over the samples.
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); candidates.len()];
    let limits = model.joint_limits();
    // A continuous joint turns over a whole turn, an unbounded prismatic
    // one over ±1 m; the base's variables stay where the neutral pose has
    // them (they move every body alike).
    let (neutral, nj) = (model.neutral(), model.joint_count());
    let mut rng = XorShift64::new(seed);
    let mut placed = Vec::new();
    for _ in 0..samples {
        let q: Vec<f64> = limits
            .iter()
            .zip(&neutral)
            .enumerate()
            .map(|(i, (l, &mid))| {
                let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
                    (l.lower, l.upper)
                } else if i >= nj {
                    (mid, mid)
                } else if model.wraps(i) {
                    (mid - std::f64::consts::PI, mid + std::f64::consts::PI)
                } else {
                    (mid - 1.0, mid + 1.0)
                };
                lo + (hi - lo) * rng.uniform()
            })
            .collect();
        let config = model.configure(&q)?;
        shapes.in_base(&config, &mut placed)?;
        for ((c, r), &(a, b)) in close.iter_mut().zip(&mut range).zip(&candidates) {
            let d = distance(&placed[a.0], &placed[b.0]).distance;
            if d < threshold {
                *c += 1;
            }
            *r = (r.0.min(d), r.1.max(d));
        }
    }
    let mut kept = Vec::new();
    let mut excluded = Vec::new();
    for ((&(a, b), &c), &(lo, hi)) in candidates.iter().zip(&close).zip(&range) {
        let share = c as f64 / samples.max(1) as f64;
        let rigid = samples > 1 && hi - lo <= RIGID_SPAN;
        if share > fraction || rigid {
            excluded.push((a, b, share))
        } else {
            kept.push((a, b))
        }
    }
    Ok((kept, excluded))
}
