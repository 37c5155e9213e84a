//! Simulated distance sensors: [`SensorSim`].

use crate::constraints::{BodyId, RobotShapes};
use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::kinematics::{Configuration, FrameId};
use crate::sensors::{Readings, SensorKind, SensorSuite};
use crate::spatial::Vec3;

use super::beams::{Fan, cone, in_cone};
use super::world::World;
use crate::geometry::Target;
use crate::rng::Rng;

/// Half angle of a time-of-flight cone `[rad]` (12.5°, a 25° cone).
pub const TOF_HALF_ANGLE: f64 = crate::sensors::TOF_CONE_HALF_ANGLE;
/// Rays on the ring of a time-of-flight cone, besides its axis ray.
pub const TOF_RING_RAYS: usize = 6;

/// Measurement noise of the simulated sensors. `Default`: none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation of the Gaussian noise on a lidar hit `[m]`
    /// (default 0; a campaign uses 0.04).
    pub lidar_sigma: f64,
    /// Standard deviation of the Gaussian noise on a time-of-flight hit
    /// `[m]` (default 0; a campaign uses 0.001).
    pub tof_sigma: f64,
    /// Probability that a beam's update is lost and reads `+∞` (default 0;
    /// a campaign uses 0.01).
    pub dropout: f64,
    /// Seed of the noise generator (default 0).
    pub seed: u64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        SensorNoise {
            lidar_sigma: 0.0,
            tof_sigma: 0.0,
            dropout: 0.0,
            seed: 0,
        }
    }
}

#[derive(Clone, Debug)]
struct SimSensor {
    kind: SensorKind,
    period: f64,
    beams: std::ops::Range<usize>,
    /// Frame and origin shared by all beams, if they share one.
    common: Option<(FrameId, Vec3)>,
    /// The rays as a sorted planar fan, for a lidar.
    fan: Option<Fan>,
    /// Half angle of each beam's cone of rays `[rad]` (0 for one ray).
    half_angle: f64,
    max_range: f64,
    next_due: Option<f64>,
    last_update: Option<f64>,
    frozen: bool,
}

#[derive(Clone, Debug)]
struct SimBeam {
    frame: FrameId,
    origin: Vec3,
    range: f64,
    /// Ray directions in the frame (the beam's own direction first).
    rays: Vec<Vec3>,
}

/// Simulates a [`SensorSuite`]: fills [`Readings`] by casting rays into
/// the [`World`] and at the robot's own bodies.
///
/// - Every sensor updates on its own period ([`Sensor::period`](crate::sensors::Sensor::period): 40 ms for
///   the time-of-flight sensors, 25 ms for the lidars) on a fixed schedule
///   (due times `t₀ + k·period`, taken at the first call after each); its
///   readings are held in between and `age` counts the time since its last
///   update.
/// - A time-of-flight beam is a narrow cone: the axis ray and a ring of
///   [`TOF_RING_RAYS`] rays at [`TOF_HALF_ANGLE`] (25° full angle); it
///   reports the nearest hit, measured along the ray that hit.
/// - A lidar beam is one ray.
/// - Rays see the world (static boxes, objects present, people) and the
///   robot's active bodies in `{w}`, except the bodies ignored for the
///   sensor's kind (the lidars look out through a clear slot in the
///   chassis). A ray starting inside a shape ignores it (see
///   [`ray`](crate::geometry::ray)).
/// - Readings at or beyond a beam's range are `+∞` (nothing seen).
///
/// Speed: the shapes are placed in `{w}` once per call and only if some
/// sensor is due. Each sensor first keeps the shapes whose bounding sphere
/// is within its range of its origin, cuts a lidar's scan plane, or meets a
/// time-of-flight beam's cone. A lidar's rays form a sorted planar fan, so
/// each shape is tested only against the rays inside its angular window
/// (found by binary search); every test has a bounding-sphere early out
/// and the nearest hit so far as its range.
#[derive(Clone, Debug)]
pub struct SensorSim {
    sensors: Vec<SimSensor>,
    beams: Vec<SimBeam>,
    ignored: Vec<(SensorKind, BodyId)>,
    noise: SensorNoise,
    rng: Rng,
    held: Vec<f64>,
    forced: Vec<Option<f64>>,
    readings: Readings,
    placed: Vec<Shape>,
    targets: Vec<(Option<BodyId>, Target)>,
    candidates: Vec<usize>,
    dirs: Vec<Vec3>,
}

impl SensorSim {
    /// A simulator of `suite` whose lidar rays ignore the bodies
    /// `ignore_for_lidar` (the chassis), with `noise`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a noise level that is negative or not
    /// finite, or a dropout outside `[0, 1]`.
    pub fn new(suite: &SensorSuite, ignore_for_lidar: Vec<BodyId>, noise: SensorNoise) -> Result<Self> {
        for (name, v) in [("lidar_sigma", noise.lidar_sigma), ("tof_sigma", noise.tof_sigma)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: name.into(),
                    reason: format!("must be finite and ≥ 0, got {v}"),
                });
            }
        }
        if !(0.0..=1.0).contains(&noise.dropout) {
            return Err(Error::InvalidParameter {
                name: "dropout".into(),
                reason: format!("must be in [0, 1], got {}", noise.dropout),
            });
        }
        let mut sim = SensorSim {
            sensors: Vec::with_capacity(suite.sensors.len()),
            beams: Vec::with_capacity(suite.beams.len()),
            ignored: ignore_for_lidar
                .into_iter()
                .map(|b| (SensorKind::Lidar, b))
                .collect(),
            noise,
            rng: Rng::new(noise.seed),
            held: vec![f64::INFINITY; suite.beams.len()],
            forced: vec![None; suite.beams.len()],
            readings: Readings::empty(suite.beams.len()),
            placed: Vec::new(),
            targets: Vec::new(),
            candidates: Vec::new(),
            dirs: Vec::new(),
        };
        for s in &suite.sensors {
            let beams = &suite.beams[s.beams.clone()];
            let first = beams.first();
            let common = first
                .filter(|f| beams.iter().all(|b| b.frame == f.frame && b.origin == f.origin))
                .map(|f| (f.frame, f.origin));
            let dirs: Vec<Vec3> = beams.iter().map(|b| b.direction).collect();
            let (fan, half_angle) = match s.kind {
                SensorKind::Lidar => (common.and_then(|_| Fan::new(&dirs)), 0.0),
                SensorKind::TimeOfFlight => (None, TOF_HALF_ANGLE),
            };
            sim.sensors.push(SimSensor {
                kind: s.kind,
                period: s.period,
                beams: s.beams.clone(),
                common,
                fan,
                half_angle,
                max_range: beams.iter().map(|b| b.range).fold(0.0, f64::max),
                next_due: None,
                last_update: None,
                frozen: false,
            });
        }
        for (i, b) in suite.beams.iter().enumerate() {
            let kind = suite.sensors.get(b.sensor).map(|s| s.kind);
            let rays = match kind {
                Some(SensorKind::TimeOfFlight) => cone(b.direction, TOF_HALF_ANGLE, TOF_RING_RAYS),
                _ => vec![b.direction],
            };
            debug_assert!(suite.sensors[b.sensor].beams.contains(&i));
            sim.beams.push(SimBeam {
                frame: b.frame,
                origin: b.origin,
                range: b.range,
                rays,
            });
        }
        Ok(sim)
    }

    /// Replaces the bodies ignored by the rays of every sensor of `kind`.
    pub fn set_ignored(&mut self, kind: SensorKind, bodies: Vec<BodyId>) {
        self.ignored.retain(|(k, _)| *k != kind);
        self.ignored.extend(bodies.into_iter().map(|b| (kind, b)));
    }

    /// Replaces each time-of-flight cone by its axis and a ring of `ring`
    /// rays at `half_angle` `[rad]` (defaults [`TOF_RING_RAYS`],
    /// [`TOF_HALF_ANGLE`]; `ring = 0` makes a single ray).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `0 ≤ half_angle < π/2`.
    pub fn set_tof_cone(&mut self, half_angle: f64, ring: usize) -> Result<()> {
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&half_angle) {
            return Err(Error::InvalidParameter {
                name: "half_angle".into(),
                reason: format!("must be in [0, π/2), got {half_angle}"),
            });
        }
        for s in self
            .sensors
            .iter_mut()
            .filter(|s| s.kind == SensorKind::TimeOfFlight)
        {
            s.half_angle = half_angle;
            for b in &mut self.beams[s.beams.clone()] {
                b.rays = cone(b.rays[0], half_angle, ring);
            }
        }
        Ok(())
    }

    /// Fault injection: beam `beam` reads `value` (NaN, negative, …) from
    /// now on whatever it sees, or again what it sees for `None`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a beam index out of range.
    pub fn force_beam(&mut self, beam: usize, value: Option<f64>) -> Result<()> {
        let n = self.forced.len();
        let slot = self.forced.get_mut(beam).ok_or_else(|| Error::InvalidParameter {
            name: "beam".into(),
            reason: format!("index {beam} out of range ({n} beams)"),
        })?;
        *slot = value;
        Ok(())
    }

    /// Fault injection: a frozen sensor stops updating (its readings are
    /// held and their age grows) until unfrozen.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a sensor index out of range.
    pub fn freeze(&mut self, sensor: usize, frozen: bool) -> Result<()> {
        let n = self.sensors.len();
        let s = self
            .sensors
            .get_mut(sensor)
            .ok_or_else(|| Error::InvalidParameter {
                name: "sensor".into(),
                reason: format!("index {sensor} out of range ({n} sensors)"),
            })?;
        s.frozen = frozen;
        Ok(())
    }

    /// The readings of the last [`sense`](SensorSim::sense).
    pub fn readings(&self) -> &Readings {
        &self.readings
    }

    /// Time of a sensor's last update `[s]` (`None` before the first call).
    ///
    /// # Panics
    /// If `sensor` is out of range.
    pub fn last_update(&self, sensor: usize) -> Option<f64> {
        self.sensors[sensor].last_update
    }

    /// The readings at time `t` `[s]` with the robot at `config`: the
    /// sensors that are due (all of them at the first call, or when `t`
    /// went back in time) cast their rays; the others hold their readings.
    ///
    /// # Panics
    /// If `config`, `robot` or the suite come from different models (a
    /// frame id out of range).
    pub fn sense(&mut self, t: f64, config: &Configuration, robot: &RobotShapes, world: &World) -> &Readings {
        for beam in &self.beams {
            if let Err(e) = config.check_frame(beam.frame) {
                panic!("SensorSim::sense: a sensor of another model: {e}");
            }
        }
        let mut placed = false;
        for k in 0..self.sensors.len() {
            let s = &mut self.sensors[k];
            if s.last_update.is_some_and(|last| t < last) {
                s.next_due = None;
            }
            if s.last_update.is_none() {
                s.last_update = Some(t);
            }
            let due = s.next_due.is_none_or(|d| t >= d - 1e-9);
            if !due || s.frozen {
                continue;
            }
            s.next_due = Some(match s.next_due {
                Some(d) if d + s.period > t => d + s.period,
                _ => t + s.period,
            });
            s.last_update = Some(t);
            if !placed {
                self.place(config, robot, world);
                placed = true;
            }
            self.update_sensor(k, config);
        }
        for s in &self.sensors {
            let age = s.last_update.map_or(0.0, |last| (t - last).max(0.0));
            for i in s.beams.clone() {
                self.readings.age[i] = age;
                self.readings.distances[i] = self.forced[i].unwrap_or(self.held[i]);
            }
        }
        &self.readings
    }

    fn place(&mut self, config: &Configuration, robot: &RobotShapes, world: &World) {
        if let Err(e) = robot.in_world(config, &mut self.placed) {
            panic!("SensorSim::sense: robot shapes of another model: {e}");
        }
        self.targets.clear();
        for (i, (body, shape)) in robot.bodies().iter().zip(&self.placed).enumerate() {
            if body.active {
                self.targets.push((Some(BodyId(i)), Target::new(shape)));
            }
        }
        self.targets
            .extend(world.obstacles().map(|(_, shape)| (None, Target::new(&shape))));
    }

    fn update_sensor(&mut self, k: usize, config: &Configuration) {
        let s = &self.sensors[k];
        let kind = s.kind;
        // Keep the targets this sensor can see at all: within range of its
        // origin, crossing a lidar's plane, inside a single beam's cone.
        self.candidates.clear();
        let placed = s.common.map(|(frame, origin)| (config.world_pose(frame), origin));
        let origin = placed.map(|(pose, origin)| pose.transform_point(origin));
        let normal = placed.and_then(|(pose, _)| s.fan.as_ref().map(|f| pose.rotation * f.normal()));
        let axis = match (placed, s.beams.len()) {
            (Some((pose, _)), 1) => Some(pose.rotation * self.beams[s.beams.start].rays[0]),
            _ => None,
        };
        for (j, (owner, target)) in self.targets.iter().enumerate() {
            if owner.is_some_and(|b| self.ignored.contains(&(kind, b))) {
                continue;
            }
            if let Some(o) = origin {
                let (c, r) = target.bounding_sphere();
                let w = c - o;
                if w.norm() - r > s.max_range
                    || normal.is_some_and(|n| n.dot(w).abs() > r)
                    || axis.is_some_and(|a| !in_cone(o, a, s.half_angle, c, r))
                {
                    continue;
                }
            }
            self.candidates.push(j);
        }
        let beams = s.beams.clone();
        for i in beams.clone() {
            self.held[i] = self.beams[i].range;
        }
        if let (Some(fan), Some((pose, _)), Some(o)) = (&s.fan, placed, origin) {
            self.dirs.clear();
            self.dirs.extend(
                self.beams[beams.clone()]
                    .iter()
                    .map(|b| pose.rotation * b.rays[0]),
            );
            let best = &mut self.held[beams.clone()];
            fan.cast(
                o,
                &pose.rotation,
                &self.dirs,
                &self.targets,
                &self.candidates,
                best,
            );
        } else {
            for i in beams.clone() {
                let beam = &self.beams[i];
                let pose = config.world_pose(beam.frame);
                let o = pose.transform_point(beam.origin);
                let mut best = beam.range;
                for &ray in &beam.rays {
                    let d = pose.rotation * ray;
                    for &j in &self.candidates {
                        if let Some(t) = self.targets[j].1.cast(o, d, best) {
                            best = t;
                        }
                    }
                }
                self.held[i] = best;
            }
        }
        let sigma = match kind {
            SensorKind::Lidar => self.noise.lidar_sigma,
            SensorKind::TimeOfFlight => self.noise.tof_sigma,
        };
        for i in beams {
            let range = self.beams[i].range;
            let mut value = self.held[i];
            if value >= range {
                value = f64::INFINITY;
            } else if sigma > 0.0 {
                value = (value + sigma * self.rng.gaussian()).max(0.0);
                if value >= range {
                    value = f64::INFINITY;
                }
            }
            if self.noise.dropout > 0.0 && self.rng.uniform() < self.noise.dropout {
                value = f64::INFINITY;
            }
            self.held[i] = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robots::yumi_ridgeback::{model as yumi_model, robot_shapes, sensor_suite};

    #[test]
    fn the_yumi_lidars_are_cast_as_fans_and_its_cones_one_by_one() {
        let model = yumi_model().unwrap();
        let (_, bodies) = robot_shapes(&model).unwrap();
        let suite = sensor_suite(&model).unwrap();
        let sim = SensorSim::new(&suite, vec![bodies.chassis], SensorNoise::default()).unwrap();
        for (s, ours) in suite.sensors.iter().zip(&sim.sensors) {
            assert_eq!(ours.fan.is_some(), s.kind == SensorKind::Lidar, "{}", s.name);
        }
        let rays: Vec<usize> = sim.beams.iter().map(|b| b.rays.len()).collect();
        assert_eq!(rays.iter().filter(|&&n| n == 1 + TOF_RING_RAYS).count(), 16);
        assert_eq!(rays.iter().sum::<usize>(), 2 * 1081 + 16 * 7);
    }

    #[test]
    fn fans_and_culling_read_what_casting_every_ray_at_everything_reads() {
        use crate::geometry::Cuboid;
        use crate::sim::{Person, Walk};
        use crate::spatial::Pose;
        let model = yumi_model().unwrap();
        let (robot, bodies) = robot_shapes(&model).unwrap();
        let suite = sensor_suite(&model).unwrap();
        let aabb = |min: [f64; 3], max: [f64; 3]| {
            Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(min), Vec3::from_array(max)).unwrap()
        };
        let mut world = World::new();
        world.add_box("table", aabb([1.2, -0.5, 0.0], [1.8, 0.5, 0.72]));
        world.add_box("shelf", aabb([-0.3, 0.6, 0.0], [0.3, 1.0, 1.8]));
        world.add_box("low", aabb([-1.5, -1.5, 0.0], [1.5, -1.2, 0.2]));
        world.add_person("p", Person::new(Walk::standing([-1.0, -0.5]).unwrap()));
        let mut q = vec![0.3; model.dof()];
        q[model.base_columns()][2] = 0.7;
        let config = model.configure(&q).unwrap();
        let mut fast = SensorSim::new(&suite, vec![bodies.chassis], SensorNoise::default()).unwrap();
        let mut slow = fast.clone();
        for s in &mut slow.sensors {
            s.fan = None;
            s.common = None;
        }
        let a = fast.sense(0.0, &config, &robot, &world).clone();
        let b = slow.sense(0.0, &config, &robot, &world);
        assert_eq!(&a, b);
        let seen = a.distances.iter().filter(|d| d.is_finite()).count();
        assert!(seen > 500, "only {seen} beams see something");
    }
}
