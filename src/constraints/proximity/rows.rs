//! An obstacle reading's rows: the damper of eq. (8) on the robot point the
//! beam leaves the robot at (the sensor itself, or the nearest point of the
//! body a lidar looks out from), with tracking's approach speed fed
//! forward, and optionally a second row on the robot body nearest to the
//! sensed point.

use crate::error::Result;
use crate::geometry::{
    Cuboid, Shape, aligned_box_row, nearest_on_box_from, nearest_on_box_sides_from, nearest_point, unit,
};
use crate::kinematics::{Configuration, FrameId};
use crate::spatial::{Pose, Vec3};
use crate::stack::Rows;

use super::super::shapes::BodyId;
use super::base_rows::{BaseRow, base_to_world};
use super::sensor::{Seen, SensorFill};
use super::{ProximityConstraint, ProximityStats};

/// A robot body nearer than this to a sensed point than the sensor itself
/// gets its own row `[m]`.
const NEARER: f64 = 0.01;

/// The body a sensor looks out from inside (a lidar in the chassis): its
/// rows move the body's point nearest to the sensed point.
#[derive(Clone, Copy, Debug)]
pub(super) struct Housing {
    body: BodyId,
    /// The body in `{w}` and its inverse pose, if it is a box.
    as_box: Option<(Cuboid, Pose)>,
    /// If it is a box fixed on a planar base with the base's axes (the
    /// chassis): its centre and half extents in the base's frame, where
    /// neither it nor a sensor fixed on the base moves.
    pub(super) aligned: Option<(Vec3, Vec3)>,
    /// Only a planar base moves it, in its plane: a point inside it leaves
    /// through a side.
    sideways: bool,
}

impl ProximityConstraint {
    /// The body sensors of `kind` look out from: the first active body
    /// declared transparent to them.
    pub(super) fn housing(
        &self,
        config: &Configuration,
        kind: crate::sensors::SensorKind,
    ) -> Option<Housing> {
        let body = self
            .transparent
            .iter()
            .find(|(k, b)| *k == kind && self.shapes.body(*b).active)
            .map(|(_, b)| *b)?;
        let as_box = match &self.placed[body.0] {
            Shape::Cuboid(b) => Some((*b, b.frame_from_box.inverse())),
            Shape::Capsule(_) => None,
        };
        let fixed = self.shapes.body(body);
        let sideways = config.model().base().is_planar() && !config.moves(fixed.frame);
        let aligned = match &fixed.shape {
            Shape::Cuboid(b) if sideways => {
                let base_from_box = config.base_pose(fixed.frame) * b.frame_from_box;
                let axes_along =
                    (0..3).all(|k| (base_from_box.rotation.col(k) - unit(k)).norm_squared() < 1e-24);
                axes_along.then_some((base_from_box.translation, b.half_extents))
            }
            _ => None,
        };
        Some(Housing {
            body,
            as_box,
            aligned,
            sideways,
        })
    }

    /// The rows of an obstacle reading: the damper, pushed into `out` (or
    /// kept in `base_rows` if on a point fixed on the base) unless it
    /// cannot bind inside the velocity limits, and the nearest body's row
    /// if set.
    pub(super) fn obstacle_rows(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        seen: &Seen,
        stats: &mut ProximityStats,
        out: &mut Rows,
    ) -> Result<()> {
        let (gap, base_row) = self.damper_row(config, view, seen)?;
        let (gap, approach) = self.tracked(view, seen.beam, gap, base_row);
        let safety = self.suite.beams[seen.beam].safety_distance;
        let bound = -self.gain * (gap - safety) + approach;
        let body_row = if self.body_rows && view.housing.is_none() {
            self.nearest_body_row(config, view, seen, gap, approach, stats, out)?
        } else {
            false
        };
        if self.max_rate(view, base_row) < -bound {
            if body_row {
                stats.rows += 1;
            } else {
                stats.cannot_bind += 1;
            }
            return Ok(());
        }
        match base_row {
            Some(a) => self.base_rows.push(BaseRow { a, bound }),
            None => out.push(&self.row, bound, f64::INFINITY)?,
        }
        stats.rows += 1;
        stats.max_approach = stats.max_approach.max(approach);
        if gap - safety < stats.min_margin {
            stats.min_margin = gap - safety;
            stats.min_margin_beam = seen.beam;
        }
        Ok(())
    }

    /// The damper's gap and row: on a point fixed on the base, its base
    /// columns in the base's axes (see [`BaseRow`]); on any other, `None`,
    /// the row in `self.row`.
    fn damper_row(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        seen: &Seen,
    ) -> Result<(f64, Option<[f64; 3]>)> {
        let outline = self.suite.beams[seen.beam].outline;
        let aligned = view.housing.and_then(|h| h.aligned).and_then(|(centre, half)| {
            let local = view.base_from_world.transform_point(seen.hit) - centre;
            let (gap, row) = aligned_box_row(local, centre, half)?;
            Some((gap + outline, row))
        });
        if let Some((gap, row)) = aligned {
            return Ok((gap, Some(row)));
        }
        self.row.clear();
        self.row.resize(view.n, 0.0);
        let (frame, point, normal, gap) = self.moved_point(view, seen);
        if view.planar && !config.moves(frame) {
            // A point fixed on the base (a lidar's chassis point): only the
            // base columns, in closed form — x, y translate it, yaw turns it
            // about the base's vertical axis.
            let lever = point - config.world_from_base().translation;
            let world = [normal.x, normal.y, normal.dot(Vec3::Z.cross(lever))];
            Ok((gap, Some(BaseRow::from_world(world, view.yaw_sc, 0.0).a)))
        } else {
            config.rate_world(frame, point, normal, &mut self.row)?;
            Ok((gap, None))
        }
    }

    /// The robot point the damper moves: its frame, the point and the unit
    /// normal along which it keeps the gap, in `{w}`, and the gap.
    fn moved_point(&self, view: &SensorFill, seen: &Seen) -> (FrameId, Vec3, Vec3, f64) {
        let beam = &self.suite.beams[seen.beam];
        let (hit, dir) = (seen.hit, seen.dir);
        match view.housing {
            // A sensor looking out from inside a body (a lidar in the
            // chassis): the body's point nearest to the sensed point, which
            // keeps a turning chassis's corners off an obstacle seen at a
            // grazing angle; the gap is measured from the body.
            Some(h) => {
                let (on_body, gap) = match &h.as_box {
                    // On a planar base a point inside leaves the box through
                    // a side: the base cannot lift the box off it.
                    Some((b, box_from_world)) if h.sideways => {
                        nearest_on_box_sides_from(hit, b, box_from_world, Vec3::Z)
                    }
                    Some((b, box_from_world)) => nearest_on_box_from(hit, b, box_from_world),
                    None => nearest_point(hit, &self.placed[h.body.0]),
                };
                // The way the body's point must move to open the gap: away
                // from the sensed point outside the body (the gap is the
                // length of the way back), toward it inside (the point
                // leaves through the nearest face), back along the beam on
                // the surface.
                let normal = if gap > 1e-9 {
                    (on_body - hit) * (1.0 / gap)
                } else {
                    let way = if gap < 0.0 { hit - on_body } else { on_body - hit };
                    way.try_normalize().unwrap_or(-dir)
                };
                (
                    self.shapes.body(h.body).frame,
                    on_body,
                    normal,
                    gap + beam.outline,
                )
            }
            // A sensor on a link's surface: the sensor itself, along its
            // beam (eq. 8).
            None => (beam.frame, seen.origin + dir * beam.outline, -dir, seen.d),
        }
    }

    /// With tracking, the beam's gap smoothed and the approach speed of its
    /// sector, the reading offered to the sector's track; without, the gap
    /// and 0.
    fn tracked(&mut self, view: &SensorFill, i: usize, gap: f64, base_row: Option<[f64; 3]>) -> (f64, f64) {
        let Some(p) = &self.tracking else {
            return (gap, 0.0);
        };
        let b = view.base;
        let velocity = (self.velocity.len() == view.n).then_some(&self.velocity);
        let own = velocity.map_or(0.0, |v| match &base_row {
            Some(a) => {
                let a = base_to_world(*a, view.yaw_sc);
                a[0] * v[b] + a[1] * v[b + 1] + a[2] * v[b + 2]
            }
            None => self.row.iter().zip(v).map(|(a, b)| a * b).sum(),
        });
        let stamp = self.now - self.readings.age[i];
        let sector = self.sector_of[i];
        let (first, len) = self.sector_span[sector];
        self.tracks[sector].offer(gap, own, stamp, i - first, len);
        let approach = self.tracks[sector].approach(p);
        let smoothed = self.smoothed[i].filter(p, gap, own - approach, view.noise_sigma, stamp);
        (smoothed, approach)
    }

    /// The sensed point is an obstacle point: keeps the robot's body
    /// nearest to it off it too, when that is not the sensor (a person
    /// beside a wrist seen by a forearm sensor touches the wrist long before
    /// the sensor). True if it pushed a row.
    fn nearest_body_row(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        seen: &Seen,
        gap: f64,
        approach: f64,
        stats: &mut ProximityStats,
        out: &mut Rows,
    ) -> Result<bool> {
        let nearest = self
            .shapes
            .bodies()
            .iter()
            .zip(&self.placed)
            .enumerate()
            .filter(|(k, (b, _))| b.active && !self.transparent.contains(&(view.kind, BodyId(*k))))
            .map(|(_, (b, s))| (b.frame, nearest_point(seen.hit, s)))
            .min_by(|a, b| a.1.1.total_cmp(&b.1.1));
        let Some((body_frame, (on_body, body_gap))) = nearest.filter(|(_, (_, g))| *g < gap - NEARER) else {
            return Ok(false);
        };
        let safety = self.suite.beams[seen.beam].safety_distance;
        // The direction in which the body's point must move to open the
        // gap: away from the sensed point outside the body, toward it when
        // the point lies inside (a sensor looking out through the body it
        // sits in reads a point in it), so that it leaves through the
        // nearest face.
        let normal = match body_gap < 0.0 {
            true => (seen.hit - on_body).try_normalize(),
            false => (on_body - seen.hit).try_normalize(),
        }
        .unwrap_or(-seen.dir);
        self.body_row.resize(view.n, 0.0);
        config.rate_world(body_frame, on_body, normal, &mut self.body_row)?;
        let body_bound = -self.gain * (body_gap - safety) + approach;
        let mut pushed = false;
        if self.speeds.max_rate_at(&self.body_row, view.yaw_sc) >= -body_bound {
            out.push(&self.body_row, body_bound, f64::INFINITY)?;
            pushed = true;
            stats.body_rows += 1;
            if body_gap - safety < stats.min_margin {
                stats.min_margin = body_gap - safety;
                stats.min_margin_beam = seen.beam;
            }
        }
        Ok(pushed)
    }

    /// The largest rate of the damper's row inside the velocity limits.
    pub(super) fn max_rate(&self, view: &SensorFill, base_row: Option<[f64; 3]>) -> f64 {
        let b = view.base;
        match base_row {
            Some(a) => self.speeds.max_rate_of_base(a, (0.0, 1.0)).unwrap_or_else(|| {
                // Base joints limited one by one, along the world's axes.
                let a = base_to_world(a, view.yaw_sc);
                a.iter()
                    .zip(&self.speeds.speeds[b..b + 3])
                    .map(|(a, v)| a.abs() * v)
                    .sum()
            }),
            None => self.speeds.max_rate_at(&self.row, view.yaw_sc),
        }
    }
}
