//! People who appear during a run and walk past the robot where it is then
//! ([`Encounter`]), and the robot's outline seen from above that their
//! walks are laid against.

use serde::Serialize;

use crate::error::Result;
use crate::geometry::Shape;
use crate::sim::{Person, Walk};
use crate::spatial::Vec3;

use super::super::simulation::Simulation;

/// Which side of a walker's path the robot is on, looking along the walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotSide {
    /// The robot is on the walker's right.
    Right,
    /// The robot is on the walker's left.
    Left,
}

impl RobotSide {
    /// The other side.
    pub fn other(self) -> RobotSide {
        match self {
            RobotSide::Right => RobotSide::Left,
            RobotSide::Left => RobotSide::Right,
        }
    }

    /// +1 on the right, −1 on the left: the path lies along the heading
    /// turned by `+90° · sign` from the robot.
    fn sign(self) -> f64 {
        match self {
            RobotSide::Right => 1.0,
            RobotSide::Left => -1.0,
        }
    }
}

/// A person who, at `at_s`, starts walking past the robot as it stands
/// then: along a path crossing the base's heading at `heading_rad`
/// (relative to it), whose closest point to the robot's outline seen from
/// above (every body: chassis, arms, held object; had the robot stood
/// still) is `clearance_m` from it, with the robot on the walker's
/// `robot_side`, reached `lead_s` after the start; each leg bent by
/// `bends_rad` away from the robot. The walk goes 6 m past the closest
/// point, lingers there `linger_s` and then walks on ([`walk_on`]), away
/// from the robot as it is then (`linger_s: None`: stays there).
///
/// People do not walk through furniture: a walk that would enter a static
/// box (inflated by the person's radius) starts or stops short of it; one
/// whose closest point lies in a box is mirrored to the robot's other side,
/// and a person blocked on both sides does not appear (counted in the
/// result).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Encounter {
    /// Time the person starts walking `[s]`.
    pub at_s: f64,
    /// Walking speed `[m/s]`.
    pub speed_m_s: f64,
    /// Time from the start to the closest point `[s]`.
    pub lead_s: f64,
    /// Path heading relative to the base's heading `[rad]`.
    pub heading_rad: f64,
    /// Which side of the path the robot is on.
    pub robot_side: RobotSide,
    /// Surface distance from the outline at the closest point `[m]`.
    pub clearance_m: f64,
    /// Bends of the legs into and out of the closest point `[rad]`.
    pub bends_rad: [f64; 2],
    /// How long a person stands where the walk ends (or furniture stopped
    /// it) before walking on `[s]` (`None`: stays).
    pub linger_s: Option<f64>,
}

/// How far a person walks on after lingering `[m]`.
const WALK_ON: f64 = 6.0;

impl Encounter {
    /// The walk's waypoints with the base's yaw `yaw` and the robot's
    /// outline from above given as discs `(centre, radius)` (whose convex
    /// hull it is), or `None` if both sides are blocked by one of `boxes`
    /// (xy corners min, max).
    pub fn waypoints(
        &self,
        yaw: f64,
        outline: &[([f64; 2], f64)],
        boxes: &[([f64; 2], [f64; 2])],
    ) -> Option<Vec<[f64; 2]>> {
        self.plan(yaw, outline, boxes).map(|(points, _)| points)
    }

    /// The walk itself (see [`waypoints`](Self::waypoints)), with its
    /// pause at the end (`linger_s`).
    ///
    /// # Errors
    /// A non-finite or non-positive speed.
    pub fn walk(
        &self,
        yaw: f64,
        outline: &[([f64; 2], f64)],
        boxes: &[([f64; 2], [f64; 2])],
    ) -> Result<Option<Walk>> {
        let Some((points, pauses)) = self.plan(yaw, outline, boxes) else {
            return Ok(None);
        };
        let speeds = vec![self.speed_m_s; points.len() - 1];
        Ok(Some(Walk::new(points, speeds)?.with_pauses(pauses)?))
    }

    /// Waypoints and the pause at each.
    fn plan(
        &self,
        yaw: f64,
        outline: &[([f64; 2], f64)],
        boxes: &[([f64; 2], [f64; 2])],
    ) -> Option<(Vec<[f64; 2]>, Vec<f64>)> {
        let r = Person::DEFAULT_RADIUS;
        let (s, c) = (yaw + self.heading_rad).sin_cos();
        let h = [c, s];
        let inside = |p: [f64; 2]| {
            boxes
                .iter()
                .any(|(lo, hi)| p[0] > lo[0] - r && p[0] < hi[0] + r && p[1] > lo[1] - r && p[1] < hi[1] + r)
        };
        // The free part of the leg from `f` toward `to`, sampled every 5 cm:
        // the person stops short of furniture.
        let free_until = |f: [f64; 2], to: [f64; 2]| {
            let steps = ((to[0] - f[0]).hypot(to[1] - f[1]) / 0.05).ceil().max(1.0) as usize;
            let at = |k: usize| {
                let t = k as f64 / steps as f64;
                [f[0] + t * (to[0] - f[0]), f[1] + t * (to[1] - f[1])]
            };
            let last = (1..=steps).take_while(|k| !inside(at(*k))).last().unwrap_or(0);
            (at(last), last == steps)
        };
        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        for side in [self.robot_side, self.robot_side.other()] {
            let sign = side.sign();
            // m: unit normal of the path, from the robot to the path.
            let m = [-h[1] * sign, h[0] * sign];
            // The outline's extreme point toward the path.
            let reach = |(p, rad): &([f64; 2], f64)| p[0] * m[0] + p[1] * m[1] + rad;
            let (centre, radius) = *outline.iter().max_by(|a, b| reach(a).total_cmp(&reach(b)))?;
            let k = radius + self.clearance_m + r;
            let f = [centre[0] + k * m[0], centre[1] + k * m[1]];
            if inside(f) {
                continue;
            }
            let leg = |bend: f64, sign: f64| {
                let (sb, cb) = bend.sin_cos();
                [cb * h[0] + sign * sb * m[0], cb * h[1] + sign * sb * m[1]]
            };
            let (d_in, d_out) = (leg(self.bends_rad[0], -1.0), leg(self.bends_rad[1], 1.0));
            let lead = self.speed_m_s * self.lead_s;
            let (start, _) = free_until(f, [f[0] - lead * d_in[0], f[1] - lead * d_in[1]]);
            let (end, _) = free_until(f, [f[0] + 6.0 * d_out[0], f[1] + 6.0 * d_out[1]]);
            let points: Vec<[f64; 2]> = [start, f, end]
                .into_iter()
                .enumerate()
                .filter(|(i, p)| *i == 1 || dist(*p, f) > 1e-9)
                .map(|(_, p)| p)
                .collect();
            let mut pauses = vec![0.0; points.len()];
            if let (Some(linger), Some(last)) = (self.linger_s, pauses.last_mut()) {
                *last = linger;
            }
            if points.len() >= 2 {
                return Some((points, pauses));
            }
        }
        None
    }
}

/// Where a person standing at `from` walks on to: 6 m away
/// from the robot's outline (discs, as for [`Encounter::waypoints`]), or
/// turned from that by 45°, 90°, 135° or 180°, the first way that is free
/// of `boxes` (inflated by the person's radius) for at least a metre and
/// never nearer the robot than the person stands; `None` if no way is.
pub fn walk_on(
    from: [f64; 2],
    outline: &[([f64; 2], f64)],
    boxes: &[([f64; 2], [f64; 2])],
) -> Option<[f64; 2]> {
    let r = Person::DEFAULT_RADIUS;
    let inside = |p: [f64; 2]| {
        boxes
            .iter()
            .any(|(lo, hi)| p[0] > lo[0] - r && p[0] < hi[0] + r && p[1] > lo[1] - r && p[1] < hi[1] + r)
    };
    let near = outline
        .iter()
        .min_by(|a, b| {
            let d = |(c, rad): &&([f64; 2], f64)| (from[0] - c[0]).hypot(from[1] - c[1]) - rad;
            d(a).total_cmp(&d(b))
        })
        .map_or([from[0] - 1.0, from[1]], |(c, _)| *c);
    let away = (from[1] - near[1]).atan2(from[0] - near[0]);
    let standing = outline_distance(outline, from);
    let turns = [0.0_f64, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0];
    turns.iter().find_map(|turn| {
        let (s, c) = (away + turn.to_radians()).sin_cos();
        let steps = (WALK_ON / 0.05) as usize;
        let at = |k: usize| {
            let t = WALK_ON * k as f64 / steps as f64;
            [from[0] + t * c, from[1] + t * s]
        };
        let last = (1..=steps)
            .take_while(|k| !inside(at(*k)) && outline_distance(outline, at(*k)) >= standing.min(1.0))
            .last()?;
        (WALK_ON * last as f64 / steps as f64 >= 1.0).then(|| at(last))
    })
}

/// The robot's outline seen from above, as discs whose convex hull it is:
/// each active body's capsule end discs and box corners.
pub(crate) fn robot_outline(d: &Simulation) -> Vec<([f64; 2], f64)> {
    outline_of(d, false)
}

/// The outline of the bodies that move on the base (the arms and what
/// they hold), as [`robot_outline`].
pub(crate) fn arms_outline(d: &Simulation) -> Vec<([f64; 2], f64)> {
    outline_of(d, true)
}

fn outline_of(d: &Simulation, arms_only: bool) -> Vec<([f64; 2], f64)> {
    let shapes = d.controller().shapes();
    let mut placed = Vec::new();
    if shapes.in_world(d.config(), &mut placed).is_err() {
        return Vec::new();
    }
    let mut discs = Vec::new();
    for (body, shape) in shapes.bodies().iter().zip(&placed) {
        if !body.active || (arms_only && !d.config().moves_on_base(body.frame).unwrap_or(true)) {
            continue;
        }
        match shape {
            Shape::Capsule(c) => {
                discs.push(([c.p0.x, c.p0.y], c.radius));
                discs.push(([c.p1.x, c.p1.y], c.radius));
            }
            Shape::Cuboid(b) => {
                let h = b.half_extents;
                for corner in 0..8 {
                    let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
                    let local = Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z);
                    let p = b.frame_from_box.transform_point(local);
                    discs.push(([p.x, p.y], 0.0));
                }
            }
        }
    }
    discs
}

/// Distance from the point `p` to the outline's convex hull's nearest disc
/// surface (negative inside a disc) `[m]`.
pub(crate) fn outline_distance(outline: &[([f64; 2], f64)], p: [f64; 2]) -> f64 {
    outline
        .iter()
        .map(|(c, r)| (p[0] - c[0]).hypot(p[1] - c[1]) - r)
        .fold(f64::INFINITY, f64::min)
}
