//! A sensor's rows kept from one fill to the next while its scan and the
//! bodies near it do not change.

use crate::geometry::Aabb;
use crate::kinematics::Configuration;

use super::super::shapes::BodyId;
use super::base_rows::BaseRow;
use super::sensor::SensorFill;
use super::{ProximityConstraint, ProximityStats};

/// A sensor's rows as its last fresh fill made them, reused while they are
/// what a fresh fill would make: the same generation of settings, the same
/// readings, and no moving body near any point a reading can come from (the
/// bodies fixed on the base do not move in the base's frame, where the rows
/// are kept). A lidar scans every 25 ms and the controller runs every 8 ms,
/// so two cycles in three see the scan of the cycle before.
#[derive(Clone, Debug, Default)]
pub(super) struct SensorCache {
    valid: bool,
    generation: u64,
    distances: Vec<f64>,
    /// A box in the base's frame holding every point a reading can come
    /// from.
    reach: Aabb,
    pub(super) rows: Vec<BaseRow>,
    pub(super) marks: Vec<bool>,
    /// The sensor's share of the statistics.
    pub(super) stats: ProximityStats,
}

/// True if the two slices hold the same values bit for bit (the same
/// readings give the same rows; a NaN equals itself here), compared
/// without a branch per value.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.chunks(256).zip(b.chunks(256)).all(|(a, b)| {
            a.iter()
                .zip(b)
                .fold(true, |same, (x, y)| same & (x.to_bits() == y.to_bits()))
        })
}

impl ProximityConstraint {
    /// True if the sensor's rows can be kept: a sensor fixed on the base,
    /// looking out of an axis-aligned box fixed on the base, with no known
    /// object to match and no tracking. Its rows, in the base's frame,
    /// depend on its readings alone — and on moving bodies near what it
    /// reads, which [`ProximityConstraint::can_reuse`] checks for.
    pub(super) fn cacheable(&self, config: &Configuration, view: &SensorFill) -> bool {
        self.tracking.is_none()
            && view.housing.is_some_and(|h| h.aligned.is_some())
            && self.known_here.is_empty()
            && self.sensor_frame[view.index].is_some_and(|f| !config.moves(f))
    }

    /// True if the cached rows of a cacheable sensor are what a fresh fill
    /// would make: the same settings and readings, and no moving body
    /// visible to the sensor near any point a reading can come from.
    pub(super) fn can_reuse(&self, config: &Configuration, view: &SensorFill) -> bool {
        let cache = &self.caches[view.index];
        let margin = view.self_margin;
        cache.valid
            && cache.generation == self.generation
            && same_bits(&cache.distances, &self.readings.distances[view.beams.clone()])
            && !self.shapes.bodies().iter().zip(&self.spheres).enumerate().any(
                |(k, (body, (centre, radius)))| {
                    body.active
                        && config.moves(body.frame)
                        && !self.transparent.contains(&(view.kind, BodyId(k)))
                        && cache
                            .reach
                            .distance_squared(view.base_from_world.transform_point(*centre))
                            <= (radius + margin).powi(2)
                },
            )
    }

    /// Keeps the sensor's fresh rows (`base_rows`, `base_marks`), its
    /// readings, `reach` (in the base's frame) and its share of the
    /// statistics.
    pub(super) fn store_cache(&mut self, view: &SensorFill, reach: &Aabb, stats: &ProximityStats) {
        let cache = &mut self.caches[view.index];
        cache.valid = true;
        cache.generation = self.generation;
        cache.distances.clear();
        cache
            .distances
            .extend_from_slice(&self.readings.distances[view.beams.clone()]);
        cache.reach = *reach;
        cache.rows.clone_from(&self.base_rows);
        cache.marks.clone_from(&self.base_marks);
        cache.stats = *stats;
    }
}
