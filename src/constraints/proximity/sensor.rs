//! One sensor's share of a fill: what its rows depend on, its readings
//! that saw something, and the order of the parts — reuse the scan's rows
//! or sort the readings, build the obstacles' rows, push the base's rows,
//! keep them for the next fill.

use crate::error::Result;
use crate::kinematics::Configuration;
use crate::sensors::SensorKind;
use crate::spatial::{Pose, Vec3};
use crate::stack::Rows;

use super::base_rows::{push_base_rows, push_marked};
use super::classify::Reading;
use super::rows::Housing;
use super::{ProximityConstraint, ProximityStats};

/// What the rows of one sensor's readings depend on in one fill, apart from
/// the readings themselves.
#[derive(Clone, Debug)]
pub(super) struct SensorFill {
    /// The sensor (index into [`SensorSuite::sensors`](crate::sensors::SensorSuite::sensors)).
    pub(super) index: usize,
    pub(super) kind: SensorKind,
    pub(super) beams: std::ops::Range<usize>,
    pub(super) self_margin: f64,
    pub(super) noise_sigma: f64,
    /// The tangent of the cone's half-angle (0 for a lidar beam).
    pub(super) cone: f64,
    /// The body the sensor looks out from inside, if any.
    pub(super) housing: Option<Housing>,
    /// The world's pose in the base's frame.
    pub(super) base_from_world: Pose,
    /// Whether the base is planar.
    pub(super) planar: bool,
    /// The base yaw `(sin ψ, cos ψ)`.
    pub(super) yaw_sc: (f64, f64),
    /// The first of the base's columns, and the number of columns.
    pub(super) base: usize,
    pub(super) n: usize,
}

/// A reading that saw something: its beam, the beam's origin and direction
/// in `{w}`, the distance read and the sensed point.
#[derive(Clone, Copy, Debug)]
pub(super) struct Seen {
    pub(super) beam: usize,
    pub(super) origin: Vec3,
    pub(super) dir: Vec3,
    pub(super) d: f64,
    pub(super) hit: Vec3,
}

impl Seen {
    pub(super) fn new((beam, origin, dir): (usize, Vec3, Vec3), d: f64) -> Seen {
        Seen {
            beam,
            origin,
            dir,
            d,
            hit: origin + dir * d,
        }
    }
}

impl ProximityConstraint {
    /// What sensor `s`'s rows depend on at `config`, its known objects
    /// selected into `known_here`.
    fn start_sensor(&mut self, config: &Configuration, s: usize, yaw_sc: (f64, f64), n: usize) -> SensorFill {
        self.select_known(s);
        let sensor = &self.suite.sensors[s];
        SensorFill {
            index: s,
            kind: sensor.kind,
            beams: sensor.beams.clone(),
            self_margin: sensor.self_margin,
            noise_sigma: sensor.noise_sigma,
            cone: sensor.cone_half_angle.tan(),
            housing: self.housing(config, sensor.kind),
            base_from_world: config.world_from_base().inverse(),
            planar: config.model().base().is_planar(),
            yaw_sc,
            base: config.base_columns().start,
            n,
        }
    }

    /// Sensor `s`'s rows into `out` (reused from the fill before where they
    /// can be, see [`SensorCache`](super::cache::SensorCache)), and its
    /// share of the statistics.
    pub(super) fn fill_sensor(
        &mut self,
        config: &Configuration,
        s: usize,
        yaw_sc: (f64, f64),
        out: &mut Rows,
    ) -> Result<ProximityStats> {
        let view = self.start_sensor(config, s, yaw_sc, out.n());
        let cacheable = self.cacheable(config, &view);
        let in_base = cacheable && self.scans_in_base(&view);
        let mut stats = if cacheable && self.can_reuse(config, &view) {
            let cache = &self.caches[s];
            push_marked(&cache.rows, &cache.marks, view.base, yaw_sc, out);
            ProximityStats {
                reused_sensors: 1,
                ..cache.stats
            }
        } else {
            self.fresh_rows(config, &view, in_base, cacheable, out)?
        };
        if in_base {
            // The hits held through lost updates, anew (unmarked: the
            // marks rest on this fill's hits alone).
            let mut held = ProximityStats::none();
            self.held_rows.clear();
            self.scan_held(config, &view, &mut held, out)?;
            push_marked(&self.held_rows, &[], view.base, yaw_sc, out);
            stats = stats.merged(&held);
        }
        Ok(stats)
    }

    /// The sensor's rows made anew, kept for reuse if `cacheable`; for a
    /// sensor read in the base's frame (`in_base`), those of this fill's
    /// hits only.
    fn fresh_rows(
        &mut self,
        config: &Configuration,
        view: &SensorFill,
        in_base: bool,
        cacheable: bool,
        out: &mut Rows,
    ) -> Result<ProximityStats> {
        let mut stats = ProximityStats::none();
        self.base_rows.clear();
        self.base_marks.clear();
        let reach = if in_base {
            self.scan_hits(config, view, &mut stats, out)?
        } else {
            let reach = self.find_seen(config, view, &mut stats);
            if !self.seen.is_empty() {
                self.find_candidates(view, &reach, None);
                for k in 0..self.seen.len() {
                    let seen = Seen::new(self.seen[k], self.readings.distances[self.seen[k].0]);
                    match self.classify(view, &seen) {
                        Reading::Own => stats.self_hits += 1,
                        Reading::Known => stats.known_object += 1,
                        Reading::Obstacle => self.obstacle_rows(config, view, &seen, &mut stats, out)?,
                    }
                }
            }
            reach.in_frame(&view.base_from_world)
        };
        if !self.base_rows.is_empty() {
            stats.redundant += push_base_rows(
                &self.base_rows,
                &mut self.base_marks,
                &self.speeds,
                view.base,
                view.yaw_sc,
                out,
            );
        }
        if cacheable {
            self.store_cache(view, &reach, &stats);
        }
        Ok(stats)
    }
}
