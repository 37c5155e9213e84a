//! Closed-form segment–segment closest points, and capsule–capsule distance
//! on top of it.

use super::{Capsule, Distance};
use crate::spatial::Vec3;

/// Squared length `[m²]` below which a segment is treated as a point.
const DEGENERATE_SQ: f64 = 1e-24;
/// `sin²` of the angle between two segments below which the line–line
/// solution is checked against the ends of segment a (about 0.06°).
const NEAR_PARALLEL_SIN_SQ: f64 = 1e-6;
/// Axis distance `[m]` below which two capsule axes are taken to intersect
/// and the normal comes from the fallback rule of [`capsule_capsule`].
const TOUCHING: f64 = 1e-12;

/// Closest points of two segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentClosest {
    /// Closest point on segment a, `a0 + s (a1 − a0)` `[m]`.
    pub point_a: Vec3,
    /// Closest point on segment b, `b0 + t (b1 − b0)` `[m]`.
    pub point_b: Vec3,
    /// Parameter of `point_a` along a, in `[0, 1]`.
    pub s: f64,
    /// Parameter of `point_b` along b, in `[0, 1]`.
    pub t: f64,
    /// `‖point_a − point_b‖` `[m]`.
    pub distance: f64,
}

/// Closest points between the segments `a0 a1` and `b0 b1`.
///
/// Minimises `‖a0 + s d_a − b0 − t d_b‖²` over the unit square in closed
/// form: the unconstrained line–line solution for `s`, clamped, then the
/// best `t` for it, and if that is clamped, the best `s` for the clamped
/// `t`. Zero-length segments are treated as points. For parallel and
/// nearly parallel segments, where the line–line solution is
/// ill-conditioned, the pairs found from `s = 0` and `s = 1` are candidates
/// too and the closest candidate wins. When the closest pair is not unique
/// (overlapping parallel segments), any one of them is returned.
///
/// Accuracy: the distance is exact up to rounding except for segments that
/// are both nearly parallel and nearly touching, where the error is bounded
/// by about `‖a1 − a0‖ · 1e-8` (the limit of the normal equations in f64).
pub fn segment_closest_points(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> SegmentClosest {
    let da = a1 - a0;
    let db = b1 - b0;
    let r = a0 - b0;
    let aa = da.dot(da);
    let bb = db.dot(db);
    let rb = db.dot(r);

    let (s, t) = if aa <= DEGENERATE_SQ && bb <= DEGENERATE_SQ {
        (0.0, 0.0)
    } else if aa <= DEGENERATE_SQ {
        (0.0, clamp01(rb / bb))
    } else {
        let ra = da.dot(r);
        if bb <= DEGENERATE_SQ {
            (clamp01(-ra / aa), 0.0)
        } else {
            let ab = da.dot(db);
            let denom = aa * bb - ab * ab;
            // The best t for a given s; if it is clamped, the best s for it.
            let refine = |s: f64| {
                let t = (ab * s + rb) / bb;
                if t < 0.0 {
                    (clamp01(-ra / aa), 0.0)
                } else if t > 1.0 {
                    (clamp01((ab - ra) / aa), 1.0)
                } else {
                    (s, t)
                }
            };
            let mut best = refine(if denom > 0.0 {
                clamp01((ab * rb - ra * bb) / denom)
            } else {
                0.0
            });
            if denom <= NEAR_PARALLEL_SIN_SQ * aa * bb {
                // (Nearly) parallel: the line–line solution is ill-conditioned;
                // the optimum is also found from an end of segment a.
                let sq = |(s, t): (f64, f64)| (r + da * s - db * t).norm_squared();
                for c in [refine(0.0), refine(1.0)] {
                    if sq(c) < sq(best) {
                        best = c;
                    }
                }
            }
            best
        }
    };
    let point_a = a0 + da * s;
    let point_b = b0 + db * t;
    SegmentClosest {
        point_a,
        point_b,
        s,
        t,
        distance: (point_a - point_b).norm(),
    }
}

/// Signed distance between two capsules, in closed form.
///
/// `distance = d − r_a − r_b` with `d` the distance between the axes; this
/// is the exact signed distance, penetration included. The normal is
/// `n = (p_a − p_b)/d` for the closest axis points `p_a, p_b`, and the
/// witness points lie on the surfaces, `point_a = p_a − r_a n`,
/// `point_b = p_b + r_b n`.
///
/// Fallback when the axes intersect (`d < 1e-12 m`): `n` is the unit
/// normal of both axes, `d_a × d_b` (the direction of least penetration),
/// or, for parallel or zero-length axes, a unit vector perpendicular to
/// the axes; its sign is chosen so that it points from b's axis midpoint
/// towards a's (`+` if they coincide).
pub fn capsule_capsule(a: &Capsule, b: &Capsule) -> Distance {
    let c = segment_closest_points(a.p0, a.p1, b.p0, b.p1);
    let normal = if c.distance >= TOUCHING {
        (c.point_a - c.point_b) * (1.0 / c.distance)
    } else {
        intersecting_normal(a, b)
    };
    Distance {
        distance: c.distance - a.radius - b.radius,
        point_a: c.point_a - normal * a.radius,
        point_b: c.point_b + normal * b.radius,
        normal,
    }
}

/// Normal for capsules whose axes meet (see [`capsule_capsule`]).
fn intersecting_normal(a: &Capsule, b: &Capsule) -> Vec3 {
    let da = a.p1 - a.p0;
    let db = b.p1 - b.p0;
    let n = (da.cross(db))
        .try_normalize()
        .or_else(|| perpendicular(da).or_else(|| perpendicular(db)))
        .unwrap_or(Vec3::Z);
    let between = (a.p0 + a.p1) * 0.5 - (b.p0 + b.p1) * 0.5;
    if between.dot(n) < 0.0 { -n } else { n }
}

/// A unit vector perpendicular to `v`, or `None` if `v` is (near) zero.
fn perpendicular(v: Vec3) -> Option<Vec3> {
    let v = v.try_normalize()?;
    // Cross with the axis least aligned with v.
    let a = v.abs();
    let other = if a.x <= a.y && a.x <= a.z {
        Vec3::X
    } else if a.y <= a.z {
        Vec3::Y
    } else {
        Vec3::Z
    };
    v.cross(other).try_normalize()
}

fn clamp01(x: f64) -> f64 {
    x.clamp(0.0, 1.0)
}
