//! Obstacle avoidance from distance readings, eqs. (7)–(8).

use crate::error::{Error, Result};
use crate::geometry::{
    Aabb, Shape, aligned_box_row, bounding_sphere, cone_reaches, cone_reading, nearest_on_box_from,
    nearest_point, point_distance, unit,
};
use crate::kinematics::Configuration;
use crate::sensors::{Readings, SensorKind, SensorSuite};
use crate::spatial::Vec3;
use crate::stack::{Constraint, Rows};

use super::shapes::{BodyId, RobotShapes};
use super::tracking::{BeamFilter, SectorTrack, Tracking};
use super::velocity_box::VelocityBox;

/// A robot body nearer than this to a sensed point than the sensor itself
/// gets its own row `[m]`.
const NEARER: f64 = 0.01;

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
    /// How a cone sensor's reading is matched to it: `true`, anywhere in the
    /// cone (the nearest of the object in the cone is at the reading's
    /// range, within `margin`: for the object being grasped, which the
    /// wrists face at a few centimetres); `false`, on the cone's axis only
    /// (the axis would meet the object at that range: for a support
    /// surface, so that a person standing against it is not taken for it).
    pub whole_cone: bool,
}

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
    velocity: Vec<f64>,
    /// This sensor's beams that saw something: beam, origin and direction
    /// in `{w}`.
    seen: Vec<(usize, Vec3, Vec3)>,
    /// The bodies this sensor's readings may be self-measurements of.
    candidates: Vec<Candidate>,
    /// This sensor's rows on a point fixed on the base, in beam order.
    base_rows: Vec<BaseRow>,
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
            velocity: Vec::new(),
            seen: Vec::new(),
            candidates: Vec::new(),
            base_rows: Vec::new(),
            known_here: Vec::new(),
            base_marks: Vec::new(),
            sensor_frame,
            caches: vec![SensorCache::default(); sensor_count],
            generation: 0,
            ranges,
            beams_checked_for: None,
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
    /// [`Error::NonFinite`] for a non-finite velocity.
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
        let n = out.n();
        // Every frame is checked here (the beams' once per model: they do
        // not change); the loops below read poses without checks.
        if self.beams_checked_for != Some(config.model().id()) {
            for beam in &self.suite.beams {
                config.check_frame(beam.frame)?;
            }
            self.beams_checked_for = Some(config.model().id());
        }
        self.shapes.in_world(config, &mut self.placed)?;
        let planar = config.model().base().is_planar();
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
            min_margin: f64::INFINITY,
            ..Default::default()
        };
        let tracking = self.tracking;
        let tracks = &mut self.tracks;
        let velocity = (self.velocity.len() == n).then_some(&self.velocity);
        let transparent = &self.transparent;
        for (s, sensor) in self.suite.sensors.iter().enumerate() {
            let margin = sensor.self_margin;
            let cone = sensor.cone_half_angle.tan();
            // This sensor's share of the statistics, merged below.
            let outer = std::mem::replace(
                &mut stats,
                ProximityStats {
                    min_margin: f64::INFINITY,
                    ..Default::default()
                },
            );
            // The known objects this sensor ignores.
            self.known_here.clear();
            self.known_here.extend(
                self.known
                    .iter()
                    .enumerate()
                    .filter(|(_, k)| k.sensors.contains(&s))
                    .map(|(j, _)| j),
            );
            // The body a sensor looking out from inside it (a lidar in the
            // chassis) measures from, and its inverse pose if it is a box.
            let housing = transparent
                .iter()
                .find(|(k, b)| *k == sensor.kind && self.shapes.body(*b).active)
                .map(|(_, b)| *b);
            let housing_box = housing.and_then(|h| match &self.placed[h.0] {
                Shape::Cuboid(b) => Some((b, b.frame_from_box.inverse())),
                Shape::Capsule(_) => None,
            });
            // A housing box fixed on the base with the base's axes (the
            // chassis): its nearest points are found in the base's frame,
            // where neither it nor a sensor fixed on the base moves.
            let base_from_world = config.world_from_base().inverse();
            let aligned_housing = housing.and_then(|h| {
                let body = self.shapes.body(h);
                match &body.shape {
                    Shape::Cuboid(b) if planar && !config.moves(body.frame) => {
                        let base_from_box = config.base_pose(body.frame) * b.frame_from_box;
                        let axes_along =
                            (0..3).all(|k| (base_from_box.rotation.col(k) - unit(k)).norm_squared() < 1e-24);
                        axes_along.then_some((base_from_box.translation, b.half_extents))
                    }
                    _ => None,
                }
            });
            // A sensor fixed on the base, looking out of an axis-aligned box
            // fixed on the base, with no known object to match and no
            // tracking: its rows, in the base's frame, depend on its readings
            // alone — and on moving bodies near what it reads, which the
            // reuse checks for.
            let cacheable = tracking.is_none()
                && aligned_housing.is_some()
                && self.known_here.is_empty()
                && self.sensor_frame[s].is_some_and(|f| !config.moves(f));
            let b = config.base_columns().start;
            let cache = &self.caches[s];
            let reuse = cacheable
                && cache.valid
                && cache.generation == self.generation
                && same_bits(&cache.distances, &self.readings.distances[sensor.beams.clone()])
                && !self.shapes.bodies().iter().zip(&self.spheres).enumerate().any(
                    |(k, (body, (centre, radius)))| {
                        body.active
                            && config.moves(body.frame)
                            && !transparent.contains(&(sensor.kind, BodyId(k)))
                            && cache
                                .reach
                                .distance_squared(base_from_world.transform_point(*centre))
                                <= (radius + margin).powi(2)
                    },
                );
            if reuse {
                push_marked(&cache.rows, &cache.marks, b, yaw_sc, out);
                stats = outer.merged(&ProximityStats {
                    reused_sensors: 1,
                    ..cache.stats
                });
                continue;
            }
            let mut reach = Aabb::EMPTY;
            self.base_rows.clear();
            self.base_marks.clear();
            'sensor: {
                // The beams that saw something, where they are, and the box
                // holding every point a reading can come from (the cones out to
                // their readings).
                self.seen.clear();
                for i in sensor.beams.clone() {
                    let d = self.readings.distances[i];
                    if d.is_nan() || d < 0.0 {
                        stats.invalid += 1;
                        continue;
                    }
                    if d >= self.ranges[i] {
                        stats.nothing_seen += 1;
                        continue;
                    }
                    let beam = &self.suite.beams[i];
                    let pose = config.world_pose(beam.frame);
                    let (origin, dir) = (
                        pose.transform_point(beam.origin),
                        pose.transform_vector(beam.direction),
                    );
                    let spread = d * cone;
                    reach.add(origin, spread);
                    reach.add(origin + dir * d, spread);
                    self.seen.push((i, origin, dir));
                }
                if self.seen.is_empty() {
                    break 'sensor;
                }
                // The bodies a reading of this sensor can be a self-measurement
                // of: active, visible to it, and near enough to what it reads.
                self.candidates.clear();
                self.candidates.extend(
                    self.shapes
                        .bodies()
                        .iter()
                        .zip(&self.spheres)
                        .enumerate()
                        .filter(|(k, (b, (centre, radius)))| {
                            b.active
                                && !transparent.contains(&(sensor.kind, BodyId(*k)))
                                && reach.distance_squared(*centre) <= (radius + margin).powi(2)
                        })
                        .map(|(k, (b, &(centre, radius)))| Candidate {
                            body: k,
                            frame: b.frame,
                            centre,
                            reach_squared: (radius + margin).powi(2),
                        }),
                );
                for &(i, origin, dir) in &self.seen {
                    let beam = &self.suite.beams[i];
                    let d = self.readings.distances[i];
                    let hit = origin + dir * d;
                    let own = self.candidates.iter().any(|c| {
                        if c.frame == beam.frame {
                            return false;
                        }
                        let shape = &self.placed[c.body];
                        if cone == 0.0 {
                            (hit - c.centre).norm_squared() <= c.reach_squared
                                && point_distance(hit, shape) <= margin
                        } else {
                            let sphere = self.spheres[c.body];
                            // The sensor reports the nearest hit in its cone: the
                            // reading is its own body if the body enters the cone
                            // no farther than the reading. A body the sensor sits
                            // in (a neighbour link's capsule overlapping its own)
                            // it looks out through, as its rays do.
                            point_distance(origin, shape) > 1e-9
                                && cone_reaches(origin, dir, d, cone, margin, sphere, shape)
                        }
                    });
                    if own {
                        stats.self_hits += 1;
                        continue;
                    }
                    // A reading is on a known object when the object alone is what
                    // the sensor would read at that range (see `whole_cone`): a hit
                    // near the object but in front of it is not on it.
                    let known = self.known_here.iter().any(|&j| {
                        let k = &self.known[j];
                        let spread = if k.whole_cone { cone } else { 0.0 };
                        cone_reading(origin, dir, spread, &k.shape, d + k.margin)
                            .is_some_and(|t| t >= d - k.margin)
                    });
                    if known {
                        stats.known_object += 1;
                        continue;
                    }
                    // The row of the robot point the damper moves, and the
                    // distance it keeps.
                    // A row on a point fixed on the base is its base columns
                    // alone (`base_row`); any other is the whole `self.row`.
                    let aligned = aligned_housing.and_then(|(centre, half)| {
                        let (gap, row) =
                            aligned_box_row(base_from_world.transform_point(hit) - centre, centre, half)?;
                        Some((gap + beam.outline, row))
                    });
                    let (gap, base_row) = match aligned {
                        Some((gap, row)) => (gap, Some(row)),
                        None => {
                            self.row.clear();
                            self.row.resize(n, 0.0);
                            let (frame, point, normal, gap) = match housing {
                                // A sensor looking out from inside a body (a lidar in the
                                // chassis): the body's point nearest to the sensed point,
                                // which keeps a turning chassis's corners off an obstacle
                                // seen at a grazing angle; the gap is measured from the body.
                                Some(h) => {
                                    let (on_body, gap) = match &housing_box {
                                        Some((b, box_from_world)) => {
                                            nearest_on_box_from(hit, b, box_from_world)
                                        }
                                        None => nearest_point(hit, &self.placed[h.0]),
                                    };
                                    // Outside the body the gap is the length of the way back.
                                    let normal = if gap > 1e-9 {
                                        (on_body - hit) * (1.0 / gap)
                                    } else {
                                        (on_body - hit).try_normalize().unwrap_or(-dir)
                                    };
                                    (self.shapes.body(h).frame, on_body, normal, gap + beam.outline)
                                }
                                // A sensor on a link's surface: the sensor itself, along its
                                // beam (eq. 8).
                                None => (beam.frame, origin + dir * beam.outline, -dir, d),
                            };
                            if planar && !config.moves(frame) {
                                // A point fixed on the base (a lidar's chassis point): only
                                // the base columns, in closed form — x, y translate it, yaw
                                // turns it about the base's vertical axis.
                                let lever = point - config.world_from_base().translation;
                                let world = [normal.x, normal.y, normal.dot(Vec3::Z.cross(lever))];
                                (gap, Some(BaseRow::from_world(world, yaw_sc, 0.0).a))
                            } else {
                                config.rate_world(frame, point, normal, &mut self.row)?;
                                (gap, None)
                            }
                        }
                    };
                    let (gap, approach) = match &tracking {
                        Some(p) => {
                            let own = velocity.map_or(0.0, |v| match &base_row {
                                Some(a) => {
                                    let a = base_to_world(*a, yaw_sc);
                                    a[0] * v[b] + a[1] * v[b + 1] + a[2] * v[b + 2]
                                }
                                None => self.row.iter().zip(v).map(|(a, b)| a * b).sum(),
                            });
                            let stamp = self.now - self.readings.age[i];
                            let sector = self.sector_of[i];
                            let (first, len) = self.sector_span[sector];
                            tracks[sector].offer(gap, own, stamp, i - first, len);
                            let approach = tracks[sector].approach(p);
                            let smoothed =
                                self.smoothed[i].filter(p, gap, own - approach, sensor.noise_sigma, stamp);
                            (smoothed, approach)
                        }
                        None => (gap, 0.0),
                    };
                    let bound = -self.gain * (gap - beam.safety_distance) + approach;
                    let mut body_row = false;
                    if self.body_rows && housing.is_none() {
                        // The sensed point is an obstacle point: keep the robot's
                        // body nearest to it off it too, when that is not the
                        // sensor (a person beside a wrist seen by a forearm sensor
                        // touches the wrist long before the sensor).
                        let nearest = self
                            .shapes
                            .bodies()
                            .iter()
                            .zip(&self.placed)
                            .enumerate()
                            .filter(|(k, (b, _))| {
                                b.active && !transparent.contains(&(sensor.kind, BodyId(*k)))
                            })
                            .map(|(_, (b, s))| (b.frame, nearest_point(hit, s)))
                            .min_by(|a, b| a.1.1.total_cmp(&b.1.1));
                        if let Some((body_frame, (on_body, body_gap))) =
                            nearest.filter(|(_, (_, g))| *g < gap - NEARER)
                        {
                            let normal = (on_body - hit).try_normalize().unwrap_or(-dir);
                            self.body_row.resize(n, 0.0);
                            config.rate_world(body_frame, on_body, normal, &mut self.body_row)?;
                            let body_bound = -self.gain * (body_gap - beam.safety_distance) + approach;
                            if self.speeds.max_rate_at(&self.body_row, yaw_sc) >= -body_bound {
                                out.push(&self.body_row, body_bound, f64::INFINITY)?;
                                body_row = true;
                                stats.body_rows += 1;
                                if body_gap - beam.safety_distance < stats.min_margin {
                                    stats.min_margin = body_gap - beam.safety_distance;
                                    stats.min_margin_beam = i;
                                }
                            }
                        }
                    }
                    let max_rate = match &base_row {
                        Some(a) => self.speeds.max_rate_of_base(*a, (0.0, 1.0)).unwrap_or_else(|| {
                            // Base joints limited one by one, along the world's axes.
                            let a = base_to_world(*a, yaw_sc);
                            a.iter()
                                .zip(&self.speeds.speeds[b..b + 3])
                                .map(|(a, v)| a.abs() * v)
                                .sum()
                        }),
                        None => self.speeds.max_rate_at(&self.row, yaw_sc),
                    };
                    if max_rate < -bound {
                        if body_row {
                            stats.rows += 1;
                        } else {
                            stats.cannot_bind += 1;
                        }
                        continue;
                    }
                    match base_row {
                        Some(a) => self.base_rows.push(BaseRow { a, bound }),
                        None => out.push(&self.row, bound, f64::INFINITY)?,
                    }
                    stats.rows += 1;
                    stats.max_approach = stats.max_approach.max(approach);
                    if gap - beam.safety_distance < stats.min_margin {
                        stats.min_margin = gap - beam.safety_distance;
                        stats.min_margin_beam = i;
                    }
                }
                stats.redundant += push_base_rows(
                    &self.base_rows,
                    &mut self.base_marks,
                    &self.speeds,
                    config.base_columns().start,
                    yaw_sc,
                    out,
                );
            }
            if cacheable {
                let cache = &mut self.caches[s];
                cache.valid = true;
                cache.generation = self.generation;
                cache.distances.clear();
                cache
                    .distances
                    .extend_from_slice(&self.readings.distances[sensor.beams.clone()]);
                cache.reach = reach.in_frame(&base_from_world);
                cache.rows.clone_from(&self.base_rows);
                cache.marks.clone_from(&self.base_marks);
                cache.stats = stats;
            }
            stats = outer.merged(&stats);
        }
        if let Some(p) = &tracking {
            for (track, (first, _)) in tracks.iter_mut().zip(&self.sector_span) {
                let sensor = &self.suite.sensors[self.suite.beams[*first].sensor];
                track.update(p, sensor.noise_sigma);
            }
        }
        self.stats = stats;
        Ok(())
    }
}

/// A row `a·q̇_base ≥ bound` on a point fixed on the base: its base columns
/// only, in the base's own frame — `a = (n_u, n_w, n·(ẑ × p))` with `n` and
/// `p` in base axes, for base velocities `(u, w, ψ̇)` along the base's axes.
/// None of it moves with the base; [`BaseRow::world`] turns it to the
/// columns (x, y, yaw) at base yaw `ψ`.
#[derive(Clone, Copy, Debug)]
struct BaseRow {
    a: [f64; 3],
    bound: f64,
}

/// The x, y, yaw columns of base-axes entries `(u, w, ψ)` at base yaw
/// `(sin ψ, cos ψ)`.
fn base_to_world([u, w, yaw]: [f64; 3], (s, c): (f64, f64)) -> [f64; 3] {
    [c * u - s * w, s * u + c * w, yaw]
}

impl BaseRow {
    /// The row's x, y, yaw columns at base yaw `(sin ψ, cos ψ)`.
    fn world(&self, sc: (f64, f64)) -> [f64; 3] {
        base_to_world(self.a, sc)
    }

    /// The base-axes entries of the world columns `a` at base yaw `(sin ψ,
    /// cos ψ)`.
    fn from_world(a: [f64; 3], (s, c): (f64, f64), bound: f64) -> Self {
        BaseRow {
            a: [c * a[0] + s * a[1], -s * a[0] + c * a[1], a[2]],
            bound,
        }
    }
}

/// Pushes one sensor's rows on a point fixed on the base, in beam order,
/// with the base's columns starting at `base`, and marks redundant each row
/// implied by the last unmarked row before it and the row after it (see
/// [`implied`]); returns how many it marked. Every marked row rests on an
/// unmarked one before it and on a later one, so the implications end in
/// unmarked rows.
fn push_base_rows(
    rows: &[BaseRow],
    marks: &mut Vec<bool>,
    speeds: &VelocityBox,
    base: usize,
    sc: (f64, f64),
    out: &mut Rows,
) -> usize {
    let mut kept: Option<usize> = None;
    let mut marked = 0;
    marks.clear();
    for (i, row) in rows.iter().enumerate() {
        let redundant = match (kept, rows.get(i + 1)) {
            (Some(j), Some(next)) => implied(row, &rows[j], next, speeds),
            _ => false,
        };
        marks.push(redundant);
        if redundant {
            marked += 1;
        } else {
            kept = Some(i);
        }
    }
    push_marked(rows, marks, base, sc, out);
    marked
}

/// Pushes `rows` at base yaw `sc` in one block, marking those `marks` says
/// are redundant.
fn push_marked(rows: &[BaseRow], marks: &[bool], base: usize, sc: (f64, f64), out: &mut Rows) {
    let first = out.len();
    out.push_many_with(rows.len(), base..base + 3, |k, a| {
        a.copy_from_slice(&rows[k].world(sc));
        (rows[k].bound, f64::INFINITY)
    });
    for (k, _) in marks.iter().enumerate().filter(|(_, m)| **m) {
        out.mark_redundant(first + k);
    }
}

/// True if `row` holds wherever `p` and `q` hold inside the velocity limits:
/// with `λ, μ ≥ 0` and `r = a − λ a_p − μ a_q`,
///
/// ```text
/// a·q̇ = λ a_p·q̇ + μ a_q·q̇ + r·q̇ ≥ λ b_p + μ b_q − max r·q̇ ≥ b
/// ```
///
/// The multipliers are the least-squares fit of `a` by `a_p` and `a_q`, when
/// both are non-negative (rows of a surface seen by neighbouring beams are
/// nearly such combinations; along a straight edge facing a face of the
/// base exactly).
/// Rounding is allowed 1e-12 relative to the bound, below the solvers'
/// tolerances.
fn implied(row: &BaseRow, p: &BaseRow, q: &BaseRow, speeds: &VelocityBox) -> bool {
    let dot = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    // In the basis {a_p, u = a_q − a_p}, which stays well conditioned when
    // the two rows are nearly alike: a ≈ α a_p + β u, so λ = α − β, μ = β.
    let u = [0, 1, 2].map(|k| q.a[k] - p.a[k]);
    let (pp, pu, uu) = (dot(&p.a, &p.a), dot(&p.a, &u), dot(&u, &u));
    let (ap, au) = (dot(&row.a, &p.a), dot(&row.a, &u));
    let det = pp * uu - pu * pu;
    if det.is_nan() || det <= 1e-9 * pp * uu {
        return false;
    }
    let inv = 1.0 / det;
    let (alpha, beta) = ((ap * uu - au * pu) * inv, (au * pp - ap * pu) * inv);
    if alpha < beta || beta < 0.0 {
        return false;
    }
    let r = [0, 1, 2].map(|k| row.a[k] - alpha * p.a[k] - beta * u[k]);
    let bound = alpha * p.bound + beta * (q.bound - p.bound);
    speeds
        .max_rate_of_base(r, (0.0, 1.0))
        .is_some_and(|rate| bound - rate >= row.bound - 1e-12 * (1.0 + row.bound.abs()))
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

/// A body a sensor's readings may be self-measurements of.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    /// Index into the robot's bodies.
    body: usize,
    frame: crate::kinematics::FrameId,
    /// Its bounding sphere's centre in `{w}`, and the square of that
    /// sphere's radius plus the sensor's self-margin.
    centre: Vec3,
    reach_squared: f64,
}

/// A sensor's rows as its last fresh fill made them, reused while they are
/// what a fresh fill would make: the same generation of settings, the same
/// readings, and no moving body near any point a reading can come from (the
/// bodies fixed on the base do not move in the base's frame, where the rows
/// are kept). A lidar scans every 25 ms and the controller runs every 8 ms,
/// so two cycles in three see the scan of the cycle before.
#[derive(Clone, Debug, Default)]
struct SensorCache {
    valid: bool,
    generation: u64,
    distances: Vec<f64>,
    /// A box in the base's frame holding every point a reading can come
    /// from.
    reach: Aabb,
    rows: Vec<BaseRow>,
    marks: Vec<bool>,
    /// The sensor's share of the statistics.
    stats: ProximityStats,
}

impl ProximityStats {
    /// These statistics and a sensor's share `more` (made with
    /// `min_margin = +∞`) together.
    fn merged(&self, more: &ProximityStats) -> ProximityStats {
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
