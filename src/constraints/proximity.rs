//! Obstacle avoidance from distance readings, eqs. (7)–(8).

use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::kinematics::{Configuration, Jacobian};
use crate::sensors::{Readings, SensorSuite};
use crate::spatial::Vec3;
use crate::stack::{Constraint, Rows};

use super::shapes::{RobotShapes, point_distance};
use super::velocity_box::VelocityBox;

/// Default obstacle damping `ε_r` `[1/s]` (the paper's value).
pub const DEFAULT_PROXIMITY_GAIN: f64 = 2.0;

/// An object whose readings add no row for some sensors: the object being
/// grasped, or its support surface while grasping or placing on it.
#[derive(Clone, Debug, PartialEq)]
pub struct KnownObject {
    /// Its shape in `{w}`.
    pub shape: Shape,
    /// A hit within this distance of the shape counts as on it `[m]`.
    pub margin: f64,
    /// The sensors (indices into [`SensorSuite::sensors`]) that ignore it.
    pub sensors: Vec<usize>,
}

/// What the last fill did with the readings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProximityStats {
    /// Readings looked at (one per beam).
    pub readings: usize,
    /// Rows added.
    pub rows: usize,
    /// Faulty readings rejected: NaN, negative or −∞.
    pub invalid: usize,
    /// Nothing seen within range.
    pub nothing_seen: usize,
    /// Hits on the robot's own (inflated) shapes.
    pub self_hits: usize,
    /// Hits on a known object the task means to touch.
    pub known_object: usize,
    /// Rows that cannot bind inside the velocity limits.
    pub cannot_bind: usize,
    /// The smallest `d_i − d_si` over the readings that made rows `[m]`
    /// (`+∞` without rows): negative inside a safety distance.
    pub min_margin: f64,
}

/// For each beam i at `p_i(q)` looking along the unit `v_i(q)` and reading
/// `d_i`, the damper
///
/// ```text
/// n_iᵀ J_i(p_i) q̇ ≥ −ε_r (d_i − d_si),   n_i = −v_i           (eqs. 7–8)
/// ```
///
/// with `J_i` the sensor origin's world Jacobian (arm sensors: arm and base
/// columns; base lidars: base columns only) and `n_i` the unit vector from
/// the sensed point back to the sensor. Moving the sensor with velocity
/// `J_i q̇` shortens the reading (of an obstacle at rest) at the rate
/// `v_iᵀ J_i q̇`, so the row keeps `ḋ_i ≥ −ε_r (d_i − d_si)`. Units `[m/s]`.
///
/// A reading adds no row if it is faulty, sees nothing, hits the robot
/// itself (the hit point inside a body inflated by the sensor's
/// self-margin), hits a [`KnownObject`] for this sensor, or cannot bind
/// inside the velocity limits (`max n_iᵀ J_i q̇ < ε_r (d_i − d_si)`, exact).
/// [`ProximityConstraint::stats`] counts each reason.
#[derive(Clone, Debug)]
pub struct ProximityConstraint {
    suite: SensorSuite,
    shapes: RobotShapes,
    gain: f64,
    speeds: VelocityBox,
    readings: Readings,
    known: Vec<KnownObject>,
    stats: ProximityStats,
    placed: Vec<Shape>,
    jacobian: Jacobian,
    row: Vec<f64>,
}

impl ProximityConstraint {
    /// Dampers for the beams of `suite`, with the robot's bodies `shapes`
    /// (for the self-measurement filter), gain ε_r `[1/s]` and the velocity
    /// limits `speeds` (for the exact screening).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a gain that is not finite and positive.
    pub fn new(suite: SensorSuite, shapes: RobotShapes, gain: f64, speeds: VelocityBox) -> Result<Self> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(Error::InvalidParameter {
                name: "gain".into(),
                reason: format!("must be positive, got {gain}"),
            });
        }
        let readings = Readings::empty(suite.beam_count());
        Ok(ProximityConstraint {
            suite,
            shapes,
            gain,
            speeds,
            readings,
            known: Vec::new(),
            stats: ProximityStats::default(),
            placed: Vec::new(),
            jacobian: Jacobian::zeros(0),
            row: Vec::new(),
        })
    }

    /// Sets this cycle's readings.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless there is one distance per beam.
    pub fn set_readings(&mut self, readings: &Readings) -> Result<()> {
        if readings.distances.len() != self.suite.beam_count() {
            return Err(Error::DimensionMismatch {
                what: "readings".into(),
                expected: self.suite.beam_count(),
                got: readings.distances.len(),
            });
        }
        self.readings.distances.clone_from(&readings.distances);
        self.readings.age.clone_from(&readings.age);
        Ok(())
    }

    /// Sets the known objects whose readings add no row.
    pub fn set_known_objects(&mut self, known: Vec<KnownObject>) {
        self.known = known;
    }

    /// The sensors.
    pub fn suite(&self) -> &SensorSuite {
        &self.suite
    }

    /// The robot's bodies (to switch the held object on and off).
    pub fn shapes_mut(&mut self) -> &mut RobotShapes {
        &mut self.shapes
    }

    /// What the last fill did.
    pub fn stats(&self) -> ProximityStats {
        self.stats
    }

    /// The beam's origin and unit direction in `{w}` at `config`.
    pub fn beam_in_world(&self, config: &Configuration, beam: usize) -> (Vec3, Vec3) {
        let b = &self.suite.beams[beam];
        let pose = config.world_from(b.frame);
        (pose.transform_point(b.origin), pose.transform_vector(b.direction))
    }
}

impl Constraint<Configuration> for ProximityConstraint {
    fn fill(&mut self, config: &Configuration, out: &mut Rows) -> Result<()> {
        let n = out.n();
        self.jacobian.resize(n);
        self.shapes.in_world(config, &mut self.placed);
        let yaw = self
            .speeds
            .base
            .as_ref()
            .map_or(0.0, |(c, _)| config.q()[c.start + 2]);
        let mut stats = ProximityStats {
            readings: self.suite.beam_count(),
            ..Default::default()
        };
        for (i, beam) in self.suite.beams.iter().enumerate() {
            let d = self.readings.distances[i];
            if d.is_nan() || d < 0.0 {
                stats.invalid += 1;
                continue;
            }
            if d >= beam.range {
                stats.nothing_seen += 1;
                continue;
            }
            let bound = -self.gain * (d - beam.safety_distance);
            let pose = config.world_from(beam.frame);
            let (origin, dir) = (
                pose.transform_point(beam.origin),
                pose.transform_vector(beam.direction),
            );
            let hit = origin + dir * d;
            let sensor = &self.suite.sensors[beam.sensor];
            let margin = sensor.self_margin;
            let own = self
                .shapes
                .bodies()
                .iter()
                .zip(&self.placed)
                .any(|(b, s)| b.active && point_distance(hit, s) <= margin);
            if own {
                stats.self_hits += 1;
                continue;
            }
            let known = self
                .known
                .iter()
                .any(|k| k.sensors.contains(&beam.sensor) && point_distance(hit, &k.shape) <= k.margin);
            if known {
                stats.known_object += 1;
                continue;
            }
            config.jacobian_world(beam.frame, beam.origin, &mut self.jacobian)?;
            let normal = -dir;
            self.row.clear();
            self.row
                .extend((0..n).map(|j| normal.dot(self.jacobian.linear(j))));
            if self.speeds.max_rate(&self.row, yaw) < -bound {
                stats.cannot_bind += 1;
                continue;
            }
            out.push(&self.row, bound, f64::INFINITY)?;
            stats.rows += 1;
            stats.min_margin = stats.min_margin.min(d - beam.safety_distance);
        }
        self.stats = stats;
        Ok(())
    }
}
