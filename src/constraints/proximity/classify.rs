//! Sorting the readings: faulty, nothing seen, a self-measurement (a hit on
//! the robot's own bodies, except those transparent to the sensor), a hit
//! on a known object, or an obstacle.

use crate::geometry::{Aabb, cone_reaches, cone_reading, point_distance};
use crate::kinematics::Configuration;
use crate::spatial::{Pose, Vec3};

use super::super::shapes::BodyId;
use super::sensor::{Seen, SensorFill};
use super::{ProximityConstraint, ProximityStats};

/// How far off a ray's axis a held hit may lie and still count as in its
/// view `[m]` ([`ProximityConstraint::set_dropout_hold`]).
pub(super) const HOLD_LATERAL: f64 = 0.01;

/// A body a sensor's readings may be self-measurements of.
#[derive(Clone, Copy, Debug)]
pub(super) struct Candidate {
    /// Index into the robot's bodies.
    pub(super) body: usize,
    pub(super) frame: crate::kinematics::FrameId,
    /// Its bounding sphere's centre in `{w}` (in the base's frame for
    /// [`base_scan`](super::base_scan)), and the square of that sphere's
    /// radius plus the sensor's self-margin.
    pub(super) centre: Vec3,
    pub(super) reach_squared: f64,
}

/// What a reading that saw something is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reading {
    /// A hit on the robot's own (inflated) bodies.
    Own,
    /// A hit on a known object this sensor ignores.
    Known,
    /// An obstacle: it gets rows.
    Obstacle,
}

impl ProximityConstraint {
    /// Selects into `known_here` the known objects sensor `s` ignores.
    pub(super) fn select_known(&mut self, s: usize) {
        self.known_here.clear();
        self.known_here.extend(
            self.known
                .iter()
                .enumerate()
                .filter(|(_, k)| k.sensors.contains(&s))
                .map(|(j, _)| j),
        );
    }

    /// Collects into `seen` the sensor's beams that saw something, with
    /// where they are, counting the faulty readings (NaN, negative or −∞)
    /// and those that saw nothing; returns the box holding every point a
    /// reading can come from (the cones out to their readings).
    pub(super) fn find_seen(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        stats: &mut ProximityStats,
    ) -> Aabb {
        let mut reach = Aabb::EMPTY;
        self.seen.clear();
        for i in view.beams.clone() {
            let mut d = self.readings.distances[i];
            if d.is_nan() || d < 0.0 {
                stats.invalid += 1;
                continue;
            }
            let stamp = self.now - self.readings.age[i];
            let (origin, dir) = if d >= self.ranges[i] {
                // A lost update, if the beam's last hit is recent and
                // still in its view: that hit.
                let Some((held, origin, dir)) = self.held_hit(config, i, stamp, view.cone) else {
                    stats.nothing_seen += 1;
                    continue;
                };
                d = held;
                self.readings.distances[i] = held;
                self.held[i] = true;
                (origin, dir)
            } else {
                let beam = &self.suite.beams[i];
                let pose = config.world_pose(beam.frame);
                let (origin, dir) = (
                    pose.transform_point(beam.origin),
                    pose.transform_vector(beam.direction),
                );
                // (A hit held from an earlier fill of these readings is
                // not a new hit.)
                if !self.held[i] {
                    self.hit_point[i] = origin + dir * d;
                    self.hit_at[i] = stamp;
                }
                (origin, dir)
            };
            if self.held[i] {
                stats.held += 1;
            }
            let spread = d * view.cone;
            reach.add(origin, spread);
            reach.add(origin + dir * d, spread);
            self.seen.push((i, origin, dir));
        }
        reach
    }

    /// The reading beam `i` would give of its last hit, with the beam's
    /// origin and direction at `config`, if the hit is no older than the
    /// dropout hold at `stamp` and still in the beam's view: ahead of it,
    /// within range, and no farther off its axis than its cone's spread
    /// (at least [`HOLD_LATERAL`]). The reading is the hit's depth along the
    /// beam. (Inlined: most beams that read nothing have no recent hit, and
    /// a scan asks for each of them.)
    #[inline]
    pub(super) fn held_hit(
        &self,
        config: &Configuration,
        i: usize,
        stamp: f64,
        cone: f64,
    ) -> Option<(f64, Vec3, Vec3)> {
        if !(self.holds_hits() && recent(stamp, self.hit_at[i], self.dropout_hold)) {
            return None;
        }
        self.hit_in_view(config, i, self.hit_point[i], cone)
    }

    /// True if readings of nothing seen may hold a hit: a positive hold and
    /// a running clock.
    pub(super) fn holds_hits(&self) -> bool {
        self.dropout_hold > 0.0 && self.clock_set
    }

    /// [`ProximityConstraint::held_hit`]'s reading of a recent hit at
    /// `point`, if it is still in the beam's view.
    #[inline(never)]
    fn hit_in_view(
        &self,
        config: &Configuration,
        i: usize,
        point: Vec3,
        cone: f64,
    ) -> Option<(f64, Vec3, Vec3)> {
        let beam = &self.suite.beams[i];
        let pose = config.world_pose(beam.frame);
        let (origin, dir) = (
            pose.transform_point(beam.origin),
            pose.transform_vector(beam.direction),
        );
        let v = point - origin;
        let depth = v.dot(dir);
        if !(depth > 0.0 && depth < self.ranges[i]) {
            return None;
        }
        let off_axis = (v - dir * depth).norm();
        (off_axis <= (depth * cone).max(HOLD_LATERAL)).then_some((depth, origin, dir))
    }

    /// Collects into `candidates` the bodies a reading of the sensor can be
    /// a self-measurement of: active, visible to it (not transparent to its
    /// kind), and near enough to `reach`, the box holding what it reads.
    /// `reach` is in `{w}`, or in the frame `frame_from_world` places the
    /// spheres' centres in (the base's for [`base_scan`](super::base_scan)).
    pub(super) fn find_candidates(
        &mut self,
        view: &SensorFill,
        reach: &Aabb,
        frame_from_world: Option<&Pose>,
    ) {
        let (kind, margin) = (view.kind, view.self_margin);
        let transparent = &self.transparent;
        self.candidates.clear();
        self.candidates.extend(
            self.shapes
                .bodies()
                .iter()
                .zip(&self.spheres)
                .enumerate()
                .filter(|(k, (b, _))| b.active && !transparent.contains(&(kind, BodyId(*k))))
                .map(|(k, (b, &(centre, radius)))| Candidate {
                    body: k,
                    frame: b.frame,
                    centre: frame_from_world.map_or(centre, |p| p.transform_point(centre)),
                    reach_squared: (radius + margin).powi(2),
                })
                .filter(|c| reach.distance_squared(c.centre) <= c.reach_squared),
        );
    }

    /// What the reading `seen` is.
    pub(super) fn classify(&self, view: &SensorFill, seen: &Seen) -> Reading {
        if self.is_own(view, seen) {
            Reading::Own
        } else if self.on_known(view, seen) {
            Reading::Known
        } else {
            Reading::Obstacle
        }
    }

    /// True if the reading is a self-measurement of one of the candidates
    /// (never of a body on the beam's own frame).
    fn is_own(&self, view: &SensorFill, seen: &Seen) -> bool {
        let frame = self.suite.beams[seen.beam].frame;
        self.candidates
            .iter()
            .any(|c| c.frame != frame && self.measures(view, seen, c))
    }

    /// True if the reading can be of the candidate's body: for a ray, the
    /// hit is within the sensor's self-margin of the body; for a cone, the
    /// body enters the cone no farther than the reading (the sensor reports
    /// the nearest hit in its cone). A body the sensor sits in (a
    /// neighbour link's capsule overlapping its own, a housing) it looks
    /// out through.
    fn measures(&self, view: &SensorFill, seen: &Seen, c: &Candidate) -> bool {
        let shape = &self.placed[c.body];
        if view.cone == 0.0 {
            (seen.hit - c.centre).norm_squared() <= c.reach_squared
                && point_distance(seen.hit, shape) <= view.self_margin
                && point_distance(seen.origin, shape) > 1e-9
        } else {
            let sphere = self.spheres[c.body];
            point_distance(seen.origin, shape) > 1e-9
                && cone_reaches(
                    seen.origin,
                    seen.dir,
                    seen.d,
                    view.cone,
                    view.self_margin,
                    sphere,
                    shape,
                )
        }
    }

    /// True if the reading is on a known object the sensor ignores: the
    /// object alone is what the sensor would read at that range (see
    /// [`KnownObject::whole_cone`](super::KnownObject::whole_cone)); a hit
    /// near the object but in front of it is not on it.
    fn on_known(&self, view: &SensorFill, seen: &Seen) -> bool {
        self.known_here.iter().any(|&j| {
            let k = &self.known[j];
            let spread = if k.whole_cone { view.cone } else { 0.0 };
            cone_reading(seen.origin, seen.dir, spread, &k.shape, seen.d + k.margin)
                .is_some_and(|t| t >= seen.d - k.margin)
        })
    }
}

/// True if a hit stamped `at` is no older than `hold` at `stamp` (and not
/// from after it); false without a hit, whose stamp is NaN.
#[inline]
pub(super) fn recent(stamp: f64, at: f64, hold: f64) -> bool {
    stamp >= at && stamp - at <= hold
}
