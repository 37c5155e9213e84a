//! What a fill did with the readings, counted per reason.

#[cfg(doc)]
use super::ProximityConstraint;

/// What the last fill did with the readings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProximityStats {
    /// Readings looked at (one per beam).
    pub readings: usize,
    /// Readings that added rows (one each, or two with
    /// [`ProximityConstraint::set_nearest_body_rows`]).
    pub rows: usize,
    /// Faulty readings rejected: NaN, negative or −∞.
    pub invalid: usize,
    /// Nothing seen within range.
    pub nothing_seen: usize,
    /// Readings of nothing seen replaced by their beam's last hit, within
    /// the dropout hold ([`ProximityConstraint::set_dropout_hold`]).
    pub held: usize,
    /// Hits on the robot's own (inflated) shapes.
    pub self_hits: usize,
    /// Hits on a known object the task means to touch.
    pub known_object: usize,
    /// Rows that cannot bind inside the velocity limits.
    pub cannot_bind: usize,
    /// The smallest `d_i − d_si` over the readings that made rows `[m]`
    /// (`+∞` without rows): negative inside a safety distance.
    pub min_margin: f64,
    /// The beam of `min_margin` (meaningless without rows).
    pub min_margin_beam: usize,
    /// Extra rows on the robot body nearest a sensed point
    /// ([`ProximityConstraint::set_nearest_body_rows`]).
    pub body_rows: usize,
    /// The fastest approach speed fed forward into a row `[m/s]` (0
    /// without tracking).
    pub max_approach: f64,
    /// Rows (among `rows`) marked redundant: implied by their neighbours
    /// inside the velocity limits (see [`ProximityConstraint`]).
    pub redundant: usize,
    /// Sensors whose rows were those of the fill before, their readings
    /// unchanged (see [`ProximityConstraint`]).
    pub reused_sensors: usize,
}

impl ProximityStats {
    /// Nothing counted yet (no margin seen).
    pub(super) fn none() -> ProximityStats {
        ProximityStats {
            min_margin: f64::INFINITY,
            ..Default::default()
        }
    }

    /// These statistics and a sensor's share `more` (made with
    /// `min_margin = +∞`) together.
    pub(super) fn merged(&self, more: &ProximityStats) -> ProximityStats {
        let (min_margin, min_margin_beam) = if more.min_margin < self.min_margin {
            (more.min_margin, more.min_margin_beam)
        } else {
            (self.min_margin, self.min_margin_beam)
        };
        ProximityStats {
            readings: self.readings,
            rows: self.rows + more.rows,
            invalid: self.invalid + more.invalid,
            nothing_seen: self.nothing_seen + more.nothing_seen,
            held: self.held + more.held,
            self_hits: self.self_hits + more.self_hits,
            known_object: self.known_object + more.known_object,
            cannot_bind: self.cannot_bind + more.cannot_bind,
            min_margin,
            min_margin_beam,
            body_rows: self.body_rows + more.body_rows,
            max_approach: self.max_approach.max(more.max_approach),
            redundant: self.redundant + more.redundant,
            reused_sensors: self.reused_sensors + more.reused_sensors,
        }
    }
}
