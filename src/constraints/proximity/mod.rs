//! Obstacle avoidance from distance readings, eqs. (7)–(8).
//!
//! A fill goes sensor by sensor ([`sensor`]); the parts: [`classify`] sorts
//! each reading (faulty, nothing seen, a self-measurement, a known object,
//! an obstacle); [`rows`] builds an obstacle's rows; [`base_scan`] does
//! both in the base's frame for a lidar in the chassis; [`base_rows`] keeps
//! the rows on points fixed on the base and marks the redundant ones;
//! [`cache`] reuses a sensor's rows while its scan does not change;
//! [`stats`] counts what happened.

mod base_rows;
mod base_scan;
mod cache;
mod classify;
mod rows;
mod sensor;
mod stats;

pub use stats::ProximityStats;

use crate::error::{Error, Result};
use crate::geometry::{Shape, bounding_sphere};
use crate::kinematics::Configuration;
use crate::sensors::{Readings, SensorKind, SensorSuite};
use crate::spatial::Vec3;
use crate::stack::{Constraint, Rows};

use super::shapes::{BodyId, RobotShapes};
use super::tracking::{BeamFilter, SectorTrack, Tracking};
use super::velocity_box::VelocityBox;
use base_rows::BaseRow;
use cache::SensorCache;
use classify::Candidate;

/// Default obstacle damping `ε_r` `[1/s]` (the paper's value).
pub const DEFAULT_PROXIMITY_GAIN: f64 = 2.0;
/// Default dropout hold `[s]` ([`ProximityConstraint::set_dropout_hold`]):
/// two and a half updates of a 40 ms sensor.
pub const DEFAULT_DROPOUT_HOLD: f64 = 0.1;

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
    /// How a cone sensor's reading is matched to it: `true`, anywhere in the
    /// cone (the nearest of the object in the cone is at the reading's
    /// range, within `margin`: for the object being grasped, which the
    /// wrists face at a few centimetres); `false`, on the cone's axis only
    /// (the axis would meet the object at that range: for a support
    /// surface, so that a person standing against it is not taken for it).
    pub whole_cone: bool,
}

/// For each beam i at `p_i(q)` looking along the unit `v_i(q)` and reading
/// `d_i`, the damper
///
/// ```text
/// n_iᵀ J_i(p_i) q̇ ≥ −ε_r (d_i − d_si),   n_i = −v_i           (eqs. 7–8)
/// ```
///
/// with `J_i` the world Jacobian of the robot point where the beam leaves
/// the robot's outline (arm sensors sit on their link's surface, so it is
/// the sensor itself: arm and base columns; a base lidar looks out from
/// inside the chassis, so it is the chassis edge along the beam: base
/// columns only) and `n_i` the unit vector from the sensed point back to
/// the sensor. For a translating robot every point of the beam moves alike
/// and this is eq. (8) as written; when the base turns, the chassis edge
/// sweeps faster than the lidar at its centre, and the edge's Jacobian is
/// what keeps the corners off an obstacle. Moving the sensor with velocity
/// `J_i q̇` shortens the reading (of an obstacle at rest) at the rate
/// `v_iᵀ J_i q̇`, so the row keeps `ḋ_i ≥ −ε_r (d_i − d_si)`. Units `[m/s]`.
///
/// A reading adds no row if it is faulty, sees nothing, hits the robot
/// itself (the hit point inside a body inflated by the sensor's
/// self-margin, among the bodies the sensor can see: not those on its own
/// frame nor those declared transparent to it), hits a [`KnownObject`] for this sensor, or cannot bind
/// inside the velocity limits (`max n_iᵀ J_i q̇ < ε_r (d_i − d_si)`, exact).
/// [`ProximityConstraint::stats`] counts each reason.
///
/// Sensors may sit on any frame of the model, on any base. On a planar
/// base, the rows of a sensor fixed on the base (a lidar) are built in the
/// base's frame, over its three columns. A row implied by its neighbours inside the velocity limits is
/// marked redundant ([`Rows::mark_redundant`]). While such a sensor's
/// readings do not change (a lidar scans every 25 ms, the controller runs
/// every 8 ms), no moving body comes near what it reads and no setting
/// changes, its rows are reused from the fill before, turned to the base's
/// present yaw (`ProximityStats::reused_sensors`); not with tracking, whose
/// bounds change every cycle.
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
    row: Vec<f64>,
    body_row: Vec<f64>,
    body_rows: bool,
    transparent: Vec<(SensorKind, BodyId)>,
    spheres: Vec<(Vec3, f64)>,
    tracking: Option<Tracking>,
    /// One track per sector and the sector of each beam.
    tracks: Vec<SectorTrack>,
    sector_of: Vec<usize>,
    /// Each sector's first beam and beam count.
    sector_span: Vec<(usize, usize)>,
    /// Each beam's smoothed gap.
    smoothed: Vec<BeamFilter>,
    now: f64,
    /// [`ProximityConstraint::set_time`] was called: the clock runs.
    clock_set: bool,
    /// How long a beam's last hit stands in for readings of nothing seen
    /// `[s]` ([`ProximityConstraint::set_dropout_hold`]).
    dropout_hold: f64,
    /// Each beam's last hit: the point in `{w}` and its time stamp (NaN
    /// for none), apart so that a scan tests the stamps alone; and whether
    /// this cycle's reading is that hit held.
    hit_point: Vec<Vec3>,
    hit_at: Vec<f64>,
    held: Vec<bool>,
    /// The beams of the sensor being filled that may hold their last hit
    /// ([`base_scan`](base_scan)).
    hold_beams: Vec<usize>,
    velocity: Vec<f64>,
    /// This sensor's beams that saw something: beam, origin and direction
    /// in `{w}`.
    seen: Vec<(usize, Vec3, Vec3)>,
    /// The same for a sensor read in the base's frame
    /// ([`base_scan`](base_scan)): beam, reading and the hit in
    /// the base's frame.
    scan: Vec<(usize, f64, Vec3)>,
    /// Its obstacle readings (index into `scan`), each with the chassis
    /// point nearest to the hit and the way back to it, the lengths of
    /// those and their inverses.
    back: Vec<(usize, Vec3, Vec3)>,
    gaps: Vec<f64>,
    inverses: Vec<f64>,
    /// Each beam's origin and direction in the base's frame, for the beams
    /// on frames fixed on the base (set with `beams_checked_for`).
    base_beams: Vec<(Vec3, Vec3)>,
    /// The bodies this sensor's readings may be self-measurements of.
    candidates: Vec<Candidate>,
    /// This sensor's rows on a point fixed on the base, in beam order.
    base_rows: Vec<BaseRow>,
    /// The rows of its hits held through lost updates (a sensor read in
    /// the base's frame).
    held_rows: Vec<BaseRow>,
    /// The known objects (indices into `known`) this sensor ignores.
    known_here: Vec<usize>,
    /// Whether each of `base_rows` was marked redundant.
    base_marks: Vec<bool>,
    /// Each sensor's frame, if all its beams share one.
    sensor_frame: Vec<Option<crate::kinematics::FrameId>>,
    /// Each sensor's rows from its last fresh fill, where they can be
    /// reused (see [`SensorCache`]).
    caches: Vec<SensorCache>,
    /// Bumped by every setter that can change a row: a cache from an older
    /// generation is stale.
    generation: u64,
    /// Each beam's range (apart from the rest of the beam, which most
    /// readings, seeing nothing, do not need).
    ranges: Vec<f64>,
    /// The model whose configurations the beams' frames were checked
    /// against.
    beams_checked_for: Option<crate::kinematics::ModelId>,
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
        let ranges = suite.beams.iter().map(|b| b.range).collect();
        let sensor_frame = suite
            .sensors
            .iter()
            .map(|sensor| {
                let frame = suite.beams.get(sensor.beams.start)?.frame;
                sensor
                    .beams
                    .clone()
                    .all(|i| suite.beams[i].frame == frame)
                    .then_some(frame)
            })
            .collect();
        let sensor_count = suite.sensors.len();
        let suite_beams = suite.beam_count();
        Ok(ProximityConstraint {
            suite,
            shapes,
            gain,
            speeds,
            readings,
            known: Vec::new(),
            stats: ProximityStats::default(),
            placed: Vec::new(),
            row: Vec::new(),
            body_row: Vec::new(),
            body_rows: false,
            transparent: Vec::new(),
            spheres: Vec::new(),
            tracking: None,
            tracks: Vec::new(),
            sector_of: Vec::new(),
            sector_span: Vec::new(),
            smoothed: Vec::new(),
            now: 0.0,
            clock_set: false,
            dropout_hold: DEFAULT_DROPOUT_HOLD,
            hit_point: vec![Vec3::ZERO; suite_beams],
            hit_at: vec![f64::NAN; suite_beams],
            held: vec![false; suite_beams],
            hold_beams: Vec::new(),
            velocity: Vec::new(),
            seen: Vec::new(),
            scan: Vec::new(),
            back: Vec::new(),
            gaps: Vec::new(),
            inverses: Vec::new(),
            base_beams: vec![(Vec3::ZERO, Vec3::ZERO); suite_beams],
            candidates: Vec::new(),
            base_rows: Vec::new(),
            held_rows: Vec::new(),
            known_here: Vec::new(),
            base_marks: Vec::new(),
            sensor_frame,
            caches: vec![SensorCache::default(); sensor_count],
            generation: 0,
            ranges,
            beams_checked_for: None,
        })
    }

    /// Sets this cycle's readings. A beam whose age is not finite and
    /// non-negative has no time stamp to go by: its reading is faulty,
    /// rejected and counted like a faulty distance.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless there is one distance and one
    /// age per beam.
    pub fn set_readings(&mut self, readings: &Readings) -> Result<()> {
        let beams = self.suite.beam_count();
        for (what, got) in [
            ("readings.distances", readings.distances.len()),
            ("readings.age", readings.age.len()),
        ] {
            if got != beams {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: beams,
                    got,
                });
            }
        }
        self.readings.distances.clone_from(&readings.distances);
        self.readings.age.clone_from(&readings.age);
        if !all_valid_ages(&readings.age) {
            for (d, &age) in self.readings.distances.iter_mut().zip(&readings.age) {
                if !valid_age(age) {
                    *d = f64::NAN;
                }
            }
        }
        self.held.fill(false);
        Ok(())
    }

    /// Sets how long a beam that saw something keeps that hit through
    /// readings of nothing seen `[s]` (default [`DEFAULT_DROPOUT_HOLD`]; 0:
    /// never). A sensor's update can be lost (it then reads nothing seen),
    /// and a person 5 cm away does not vanish between two updates: without
    /// the hold, one lost update lets the robot move toward them for a
    /// whole sensor period. The hit is kept as a point in the world, and
    /// held only while it is still in the beam's view (ahead of it, within
    /// range, within the cone's spread or 1 cm of a ray's axis): a beam
    /// that has swept off it believes its reading. The hold counts in the
    /// readings' time stamps (the clock of
    /// [`ProximityConstraint::set_time`] less their age), so it needs the
    /// clock: without `set_time` nothing is held. Choose it longer than the
    /// sensors' update periods (the YuMi's: 40 ms and 25 ms).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite time.
    pub fn set_dropout_hold(&mut self, seconds: f64) -> Result<()> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "dropout_hold".into(),
                reason: format!("must be finite and ≥ 0, got {seconds}"),
            });
        }
        self.dropout_hold = seconds;
        self.generation += 1;
        Ok(())
    }

    /// The dropout hold `[s]` ([`ProximityConstraint::set_dropout_hold`]).
    pub fn dropout_hold(&self) -> f64 {
        self.dropout_hold
    }

    /// Switches obstacle tracking on (`Some`) or off (`None`, the default):
    /// the approach speed of the nearest obstacle in each sector of each
    /// sensor is estimated over its readings (see [`Tracking`]) and added to
    /// the bound of every row of that sector, so the robot retreats as fast
    /// as it is approached, up to its limits (`docs/DESIGN.md#tracking`):
    ///
    /// ```text
    /// n_iᵀ J_i q̇ ≥ −ε_r (d_i − d_si) + u_s,   u_s = min(max(0, û_s − k σ_û), u_max)
    /// ```
    ///
    /// with `û_s` the sector's estimated approach speed, `k`
    /// [`Tracking::feed_forward_sigmas`] and `u_max` [`Tracking::max_speed`].
    /// The robot's own motion is taken out with the command of the previous
    /// cycle ([`ProximityConstraint::set_velocity`]); readings are
    /// time-stamped with the clock of [`ProximityConstraint::set_time`] less
    /// their age. The estimate used in a cycle is the one made from the
    /// readings up to the previous cycle. Switching tracking on or off
    /// forgets every track.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad [`Tracking`] field.
    pub fn set_tracking(&mut self, tracking: Option<Tracking>) -> Result<()> {
        if let Some(t) = &tracking {
            t.validate()?;
        }
        self.tracking = tracking;
        self.generation += 1;
        self.tracks.clear();
        self.sector_of.clear();
        self.sector_span.clear();
        self.smoothed.clear();
        if let Some(t) = &tracking {
            for sensor in &self.suite.sensors {
                let first = self.sector_span.len();
                for (j, beam) in sensor.beams.clone().enumerate() {
                    let sector = first + j / t.sector_beams;
                    if sector == self.sector_span.len() {
                        self.sector_span.push((beam, 0));
                    }
                    self.sector_span[sector].1 += 1;
                    self.sector_of.push(sector);
                }
            }
            self.tracks.resize(self.sector_span.len(), SectorTrack::default());
            self.smoothed
                .resize(self.suite.beam_count(), BeamFilter::default());
        }
        Ok(())
    }

    /// The tracking settings, if tracking is on.
    pub fn tracking(&self) -> Option<&Tracking> {
        self.tracking.as_ref()
    }

    /// Sets the clock `[s]` the readings' ages count back from (the
    /// controller's time; used by tracking only).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite time.
    pub fn set_time(&mut self, now: f64) -> Result<()> {
        if !now.is_finite() {
            return Err(Error::NonFinite {
                what: "proximity clock".into(),
            });
        }
        self.now = now;
        self.clock_set = true;
        Ok(())
    }

    /// With `on`, a sensor on a link's surface (not a lidar inside the
    /// chassis) also keeps the robot body nearest to each sensed point off
    /// it, when that body is nearer to it than the sensor by more than 1 cm:
    /// a second row `nᵀ J(p_body) q̇ ≥ −ε_r (‖p_body − p_hit‖ − d_si)` (plus
    /// the sector's approach with tracking), `n` from the sensed point to
    /// the body. Eq. (8) keeps only the sensor off the sensed point; a
    /// person beside a wrist seen by a forearm sensor touches the wrist
    /// first. Off by default (the paper's rows).
    pub fn set_nearest_body_rows(&mut self, on: bool) {
        self.body_rows = on;
        self.generation += 1;
    }

    /// Sets the joint velocities commanded in the previous cycle, with which
    /// tracking takes the robot's own motion out of the readings (zero until
    /// set).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite velocity; a fill after a
    /// velocity of another length than the model's velocities fails with
    /// [`Error::DimensionMismatch`].
    pub fn set_velocity(&mut self, qdot: &[f64]) -> Result<()> {
        crate::error::ensure_finite(qdot, || "proximity velocity".into())?;
        self.velocity.clear();
        self.velocity.extend_from_slice(qdot);
        Ok(())
    }

    /// Declares `bodies` transparent to sensors of `kind`: they cannot see
    /// them (a lidar looks out through a slot in the chassis), so a hit near
    /// them is a real obstacle, never a self-measurement. Bodies on a beam's
    /// own frame (the link a sensor sits on) are always transparent to it.
    pub fn set_transparent(&mut self, kind: SensorKind, bodies: &[BodyId]) {
        self.generation += 1;
        self.transparent.retain(|(k, _)| *k != kind);
        self.transparent.extend(bodies.iter().map(|b| (kind, *b)));
    }

    /// Sets the known objects whose readings add no row.
    pub fn set_known_objects(&mut self, known: Vec<KnownObject>) {
        self.known = known;
        self.generation += 1;
    }

    /// The sensors.
    pub fn suite(&self) -> &SensorSuite {
        &self.suite
    }

    /// The robot's bodies.
    pub fn shapes(&self) -> &RobotShapes {
        &self.shapes
    }

    /// The robot's bodies (to switch the held object on and off).
    pub fn shapes_mut(&mut self) -> &mut RobotShapes {
        self.generation += 1;
        &mut self.shapes
    }

    /// What the last fill did.
    pub fn stats(&self) -> ProximityStats {
        self.stats
    }

    /// The beam's origin and unit direction in `{w}` at `config`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown beam or a beam on a frame
    /// of another model.
    pub fn beam_in_world(&self, config: &Configuration, beam: usize) -> Result<(Vec3, Vec3)> {
        let b = self
            .suite
            .beams
            .get(beam)
            .ok_or_else(|| Error::InvalidParameter {
                name: "beam".into(),
                reason: format!("no beam {beam} ({} beams)", self.suite.beams.len()),
            })?;
        let pose = config.world_from(b.frame)?;
        Ok((pose.transform_point(b.origin), pose.transform_vector(b.direction)))
    }
}

impl Constraint<Configuration> for ProximityConstraint {
    fn fill(&mut self, config: &Configuration, out: &mut Rows) -> Result<()> {
        self.check_beams(config)?;
        if !self.velocity.is_empty() && self.velocity.len() != out.n() {
            return Err(Error::DimensionMismatch {
                what: "proximity velocity (set_velocity)".into(),
                expected: out.n(),
                got: self.velocity.len(),
            });
        }
        self.shapes.in_world(config, &mut self.placed)?;
        // Bounding spheres, so the self-measurement test rarely needs an
        // exact point-to-shape distance.
        self.spheres.clear();
        self.spheres.extend(self.placed.iter().map(bounding_sphere));
        let yaw = self
            .speeds
            .base
            .as_ref()
            .map_or(0.0, |(c, _)| config.q()[c.start + 2]);
        let yaw_sc = yaw.sin_cos();
        let mut stats = ProximityStats {
            readings: self.suite.beam_count(),
            ..ProximityStats::none()
        };
        for s in 0..self.suite.sensors.len() {
            let share = self.fill_sensor(config, s, yaw_sc, out)?;
            stats = stats.merged(&share);
        }
        self.update_tracks();
        self.stats = stats;
        Ok(())
    }
}

impl ProximityConstraint {
    /// Checks the beams' frames against `config`'s model, once per model
    /// (they do not change), so that the fill reads poses without checks,
    /// and places the beams on frames fixed on the base in its frame.
    fn check_beams(&mut self, config: &Configuration) -> Result<()> {
        if self.beams_checked_for != Some(config.model().id()) {
            for (beam, in_base) in self.suite.beams.iter().zip(&mut self.base_beams) {
                config.check_frame(beam.frame)?;
                *in_base = if config.moves(beam.frame) {
                    (Vec3::ZERO, Vec3::ZERO)
                } else {
                    let pose = config.base_pose(beam.frame);
                    (
                        pose.transform_point(beam.origin),
                        pose.transform_vector(beam.direction),
                    )
                };
            }
            self.beams_checked_for = Some(config.model().id());
        }
        Ok(())
    }

    /// With tracking, every sector's track takes in the readings it was
    /// offered this fill.
    fn update_tracks(&mut self) {
        if let Some(p) = &self.tracking {
            for (track, (first, _)) in self.tracks.iter_mut().zip(&self.sector_span) {
                let sensor = &self.suite.sensors[self.suite.beams[*first].sensor];
                track.update(p, sensor.noise_sigma);
            }
        }
    }
}

/// True if a reading's age gives it a time stamp: finite and ≥ 0.
fn valid_age(age: f64) -> bool {
    age.is_finite() && age >= 0.0
}

/// True if every age is [`valid_age`], in a loop without branches: the
/// smallest age (a NaN never compares smaller) and a sum of `age · 0`
/// (NaN for a NaN or an infinite one), in four lanes each.
fn all_valid_ages(ages: &[f64]) -> bool {
    let (mut low, mut poison) = ([f64::INFINITY; 4], [0.0f64; 4]);
    let chunks = ages.chunks_exact(4);
    for &age in chunks.remainder() {
        low[0] = if age < low[0] { age } else { low[0] };
        poison[0] += age * 0.0;
    }
    for c in chunks {
        for k in 0..4 {
            low[k] = if c[k] < low[k] { c[k] } else { low[k] };
            poison[k] += c[k] * 0.0;
        }
    }
    low.iter().all(|&l| l >= 0.0) && poison.iter().sum::<f64>() == 0.0
}
