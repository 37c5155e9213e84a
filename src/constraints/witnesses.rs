//! The other witnesses of a distance whose closest points need not be
//! unique: the ends of a capsule, the corners of a box. Where a capsule or
//! a box edge lies parallel to the other shape's surface, the rate at the
//! one closest point says nothing of the others', and a body turning about
//! it brings its far end in. The distance's rate is the smallest over the
//! closest set, found at its ends; a damper on each end and corner near
//! the closest distance bounds it.

use crate::geometry::{Cuboid, Shape, nearest_point};
use crate::spatial::Vec3;

/// An end or corner this near the closest point adds no witness of its own
/// `[m]`.
const SAME_POINT: f64 = 1e-9;
/// An end or corner farther from the other shape than the closest distance
/// by more than this adds no witness `[m]`: six control cycles at 1 m/s.
/// It gets one while still this far behind, centimetres before it could
/// matter.
pub(super) const ENDS_WINDOW: f64 = 0.05;
/// A damper's row along which the velocity limits move its points apart
/// no faster than this has no coefficient but rounding `[m/s]`.
pub(super) const NO_RATE: f64 = 1e-9;

/// One more witness of the distance from `body` to another shape: the
/// point on `body`'s surface, the nearest point on the other shape, the
/// unit normal from the other shape toward `body` (the direction in which
/// `body`'s point moving opens the gap) and the signed gap `[m]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Witness {
    pub(super) on_body: Vec3,
    pub(super) on_other: Vec3,
    pub(super) normal: Vec3,
    pub(super) gap: f64,
}

/// Calls `f` with a [`Witness`] for each end of a capsule `body` (on its
/// end sphere) or corner of a box `body` within [`ENDS_WINDOW`] of the
/// closest distance `distance` to `other`, other than the closest point
/// `closest` on `body`; stops at `f`'s first error.
pub(super) fn for_each_end<E>(
    body: &Shape,
    other: &Shape,
    distance: f64,
    closest: Vec3,
    mut f: impl FnMut(Witness) -> Result<(), E>,
) -> Result<(), E> {
    let (ends, radius) = match body {
        Shape::Capsule(c) => (&[c.p0, c.p1][..], c.radius),
        Shape::Cuboid(b) => (&box_corners(b)[..], 0.0),
    };
    for &centre in ends {
        let (on_other, gap) = nearest_point(centre, other);
        if gap - radius > distance + ENDS_WINDOW {
            continue;
        }
        // Inside the other shape the way out is from the centre to the
        // surface.
        let away = match gap < 0.0 {
            true => on_other - centre,
            false => centre - on_other,
        };
        let Some(normal) = away.try_normalize() else {
            continue;
        };
        let on_body = centre - normal * radius;
        if (on_body - closest).norm_squared() < SAME_POINT * SAME_POINT {
            continue;
        }
        f(Witness {
            on_body,
            on_other,
            normal,
            gap: gap - radius,
        })?;
    }
    Ok(())
}

/// The eight corners of a box in its parent frame.
fn box_corners(b: &Cuboid) -> [Vec3; 8] {
    let h = b.half_extents;
    std::array::from_fn(|i| {
        let sign = |bit: usize| if i & (1 << bit) == 0 { -1.0 } else { 1.0 };
        b.frame_from_box
            .transform_point(Vec3::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z))
    })
}
