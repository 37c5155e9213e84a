//! The readings of a ray sensor fixed on a planar base and looking out of
//! an axis-aligned box fixed on it (a lidar in the chassis), sorted and
//! turned into rows in the base's frame, where its beams do not move: a
//! hit is `o + d u` with the beam's origin `o` and direction `u` in base
//! axes, taken once per model, and its row follows from the box without
//! passing through `{w}`. This fill's hits and the hits held through lost
//! updates are taken apart: the first depend on the scan alone and are
//! reused while it repeats, the second on where the base is now. What it
//! computes is what
//! [`find_seen`](ProximityConstraint::find_seen),
//! [`classify`](ProximityConstraint::classify) and
//! [`obstacle_rows`](ProximityConstraint::obstacle_rows) compute for such a
//! sensor, up to rounding.

use crate::error::Result;
use crate::geometry::{Aabb, aligned_box_back, aligned_box_finish, point_distance};
use crate::kinematics::Configuration;
use crate::spatial::Vec3;
use crate::stack::Rows;

use super::base_rows::BaseRow;
use super::classify::recent;
use super::sensor::{Seen, SensorFill};
use super::{ProximityConstraint, ProximityStats};

impl ProximityConstraint {
    /// True if sensor `view` is read in the base's frame (this file):
    /// a cacheable sensor (fixed on a planar base, looking out of an
    /// aligned box, no known object, no tracking) with ray beams.
    pub(super) fn scans_in_base(&self, view: &SensorFill) -> bool {
        view.cone == 0.0 && view.planar && view.housing.is_some_and(|h| h.aligned.is_some())
    }

    /// The readings that saw something (this fill's hits): sorts them and
    /// keeps the rows of the obstacle readings in `base_rows` (`out` gets
    /// none: every row of such a sensor is on the base), counting into
    /// `stats`; returns the box, in the base's frame, that holds every
    /// point they came from. These rows depend on the readings alone (and
    /// on moving bodies near that box), so they can be reused while the
    /// scan repeats. Only for a sensor [`ProximityConstraint::cacheable`]
    /// and [`ProximityConstraint::scans_in_base`].
    pub(super) fn scan_hits(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        stats: &mut ProximityStats,
        out: &mut Rows,
    ) -> Result<Aabb> {
        let world_from_base = config.world_from_base();
        let mut reach = Aabb::EMPTY;
        self.scan.clear();
        for i in view.beams.clone() {
            let d = self.readings.distances[i];
            if d.is_nan() || d < 0.0 {
                stats.invalid += 1;
                continue;
            }
            // Readings of nothing seen, and hits held from an earlier fill
            // of these readings, are the hold's (`scan_held`).
            if d >= self.ranges[i] || self.held[i] {
                continue;
            }
            let (origin, dir) = self.base_beams[i];
            let hit = origin + dir * d;
            self.hit_point[i] = world_from_base.transform_point(hit);
            self.hit_at[i] = self.now - self.readings.age[i];
            reach.add(origin, 0.0);
            reach.add(hit, 0.0);
            self.scan.push((i, d, hit));
        }
        self.scan_rows(config, view, &reach, stats, out, false)?;
        Ok(reach)
    }

    /// The readings of nothing seen that hold their beam's last hit (see
    /// [`ProximityConstraint::set_dropout_hold`]): sorts those hits and
    /// keeps the obstacles' rows in `held_rows`, counting into `stats`.
    /// They depend on where the base is (a held hit is a point in `{w}`),
    /// so they are made anew at every fill.
    pub(super) fn scan_held(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        stats: &mut ProximityStats,
        out: &mut Rows,
    ) -> Result<()> {
        let mut reach = Aabb::EMPTY;
        self.scan.clear();
        // (Counted here, added once: most of the beams read nothing.)
        let mut nothing_seen = self.find_hold_beams(view.beams.clone());
        for c in 0..self.hold_beams.len() {
            let i = self.hold_beams[c];
            let mut d = self.readings.distances[i];
            if !self.held[i] {
                // A lost update, if the beam's last hit is recent and still
                // in its view: that hit.
                let stamp = self.now - self.readings.age[i];
                let Some((held, _, _)) = self.held_hit(config, i, stamp, 0.0) else {
                    nothing_seen += 1;
                    continue;
                };
                d = held;
                self.readings.distances[i] = held;
                self.held[i] = true;
            }
            stats.held += 1;
            let (origin, dir) = self.base_beams[i];
            let hit = origin + dir * d;
            reach.add(origin, 0.0);
            reach.add(hit, 0.0);
            self.scan.push((i, d, hit));
        }
        stats.nothing_seen += nothing_seen;
        self.scan_rows(config, view, &reach, stats, out, true)
    }

    /// Collects into `hold_beams`, in order, the beams among `beams` whose
    /// reading may be a held hit: valid readings held already, and those of
    /// nothing seen whose last hit is no older than the hold (whether it is
    /// still in view is [`ProximityConstraint::held_hit`]'s to tell);
    /// returns how many readings of nothing seen it left out. One pass over
    /// the readings without calls: most of a scan's beams read nothing and
    /// have no recent hit.
    fn find_hold_beams(&mut self, beams: std::ops::Range<usize>) -> usize {
        self.hold_beams.clear();
        let holds = self.holds_hits();
        let (now, hold, first) = (self.now, self.dropout_hold, beams.start);
        let mut nothing_seen = 0;
        let readings = self.readings.distances[beams.clone()]
            .iter()
            .zip(&self.readings.age[beams.clone()])
            .zip(&self.ranges[beams.clone()])
            .zip(&self.held[beams.clone()])
            .zip(&self.hit_at[beams]);
        for (k, ((((&d, &age), &range), &held), &at)) in readings.enumerate() {
            if d.is_nan() || d < 0.0 || (!held && d < range) {
                continue;
            }
            if held || (holds && recent(now - age, at, hold)) {
                self.hold_beams.push(first + k);
            } else {
                nothing_seen += 1;
            }
        }
        nothing_seen
    }

    /// The rows of the readings in `scan` (within `reach`) that are not
    /// self-measurements, into `held_rows` if `held`, else `base_rows`.
    fn scan_rows(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        reach: &Aabb,
        stats: &mut ProximityStats,
        out: &mut Rows,
        held: bool,
    ) -> Result<()> {
        let Some((centre, half)) = view.housing.and_then(|h| h.aligned) else {
            return Ok(());
        };
        if self.scan.is_empty() {
            return Ok(());
        }
        let world_from_base = config.world_from_base();
        self.find_candidates(view, reach, Some(&view.base_from_world));
        // The obstacle readings, and for each the way from its hit back to
        // the chassis: their lengths and inverses are taken together.
        self.back.clear();
        for k in 0..self.scan.len() {
            let (i, d, hit) = self.scan[k];
            if self.measured_in_base(config, view, i, d, hit) {
                stats.self_hits += 1;
                continue;
            }
            let (clamped, back) = aligned_box_back(hit - centre, half);
            self.back.push((k, clamped, back));
        }
        self.gaps.clear();
        self.gaps
            .extend(self.back.iter().map(|(_, _, b)| b.norm_squared().sqrt()));
        self.inverses.clear();
        self.inverses.extend(self.gaps.iter().map(|g| 1.0 / g));
        for j in 0..self.back.len() {
            let (k, clamped, back) = self.back[j];
            let (i, d, _) = self.scan[k];
            // The chassis point nearest to the sensed point (eq. 8 on it).
            let Some((gap, a)) = aligned_box_finish(centre, clamped, back, self.gaps[j], self.inverses[j])
            else {
                // A hit inside the box: as any other sensor's (its row, if
                // any, is on the base).
                let (origin, dir) = self.base_beams[i];
                let (origin, dir) = (
                    world_from_base.transform_point(origin),
                    world_from_base.transform_vector(dir),
                );
                let before = self.base_rows.len();
                self.obstacle_rows(config, view, &Seen::new((i, origin, dir), d), stats, out)?;
                if held && self.base_rows.len() > before {
                    let row = self.base_rows.pop().expect("a row was pushed");
                    self.held_rows.push(row);
                }
                continue;
            };
            let beam = &self.suite.beams[i];
            let gap = gap + beam.outline;
            let safety = beam.safety_distance;
            let bound = -self.gain * (gap - safety);
            if self.max_rate(view, Some(a)) < -bound {
                stats.cannot_bind += 1;
                continue;
            }
            let row = BaseRow { a, bound };
            if held {
                self.held_rows.push(row);
            } else {
                self.base_rows.push(row);
            }
            stats.rows += 1;
            if gap - safety < stats.min_margin {
                stats.min_margin = gap - safety;
                stats.min_margin_beam = i;
            }
        }
        Ok(())
    }

    /// True if the reading `d` of beam `i`, at `hit` in the base's frame,
    /// is a self-measurement of a candidate ([`ProximityConstraint::measures`]
    /// for a ray): the sphere test in the base's frame, the exact ones in
    /// `{w}`.
    fn measured_in_base(
        &self,
        config: &Configuration,
        view: &SensorFill,
        i: usize,
        d: f64,
        hit: Vec3,
    ) -> bool {
        let frame = self.suite.beams[i].frame;
        let mut world = None;
        self.candidates.iter().any(|c| {
            if c.frame == frame || (hit - c.centre).norm_squared() > c.reach_squared {
                return false;
            }
            let (origin, hit) = *world.get_or_insert_with(|| {
                let w = config.world_from_base();
                let (origin, dir) = self.base_beams[i];
                let origin = w.transform_point(origin);
                (origin, origin + w.transform_vector(dir) * d)
            });
            let shape = &self.placed[c.body];
            point_distance(hit, shape) <= view.self_margin && point_distance(origin, shape) > 1e-9
        })
    }
}
