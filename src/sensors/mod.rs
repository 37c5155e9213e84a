//! Distance sensors as the controller sees them: where each beam starts,
//! where it looks, how far it reaches and its safety distance — and the
//! readings they deliver. Nothing here knows the world; a simulator or a
//! driver fills [`Readings`].
//!
//! Every sensor is flattened into [`Beam`]s: a time-of-flight sensor is one
//! beam (its nearest hit inside the cone is reported along its axis), a
//! lidar is one beam per angle step. The controller's rows are per beam.

use crate::error::{Error, Result};
use crate::kinematics::FrameId;
use crate::spatial::{Pose, Vec3};

/// Half-angle of a time-of-flight sensor's cone `[rad]` (25° full angle; the
/// VL6180X's emitter cone, not confirmed by its datasheet).
pub const TOF_CONE_HALF_ANGLE: f64 = 12.5 * std::f64::consts::PI / 180.0;

/// What kind of sensor a beam belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SensorKind {
    /// A time-of-flight distance sensor: one beam reporting the nearest hit
    /// in its cone. It may sit on any frame.
    TimeOfFlight,
    /// One beam of a scanning lidar. It may sit on any frame; a lidar fixed
    /// on a planar base gets the base's fast row path (see the proximity
    /// constraint).
    Lidar,
}

/// One measuring direction of a sensor, fixed on a frame of the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Beam {
    /// Name for logs (`"f3_l"`, `"lidar_front[540]"`).
    pub name: String,
    /// Which sensor this beam belongs to (index into [`SensorSuite::sensors`]).
    pub sensor: usize,
    /// The frame the sensor is mounted on.
    pub frame: FrameId,
    /// Start of the beam in that frame `[m]`.
    pub origin: Vec3,
    /// Unit direction of the beam in that frame.
    pub direction: Vec3,
    /// Readings at or beyond this are "nothing seen" `[m]`.
    pub range: f64,
    /// The damper's safety distance `d_s` for this beam `[m]`.
    pub safety_distance: f64,
    /// Distance from the origin to the robot's own outline along the beam
    /// `[m]`: 0 for a sensor on a link's surface; for a lidar inside the
    /// chassis, where its beam leaves the chassis. The damper moves the
    /// robot point there (see the proximity constraint).
    pub outline: f64,
}

/// A physical sensor: a name, its kind, update period and noise margin, and
/// the beams it delivers.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Name (`"f1_l"`, `"lidar_front"`).
    pub name: String,
    /// Kind of sensor.
    pub kind: SensorKind,
    /// Time between two updates `[s]` (readings are held in between).
    pub period: f64,
    /// A hit point inside the robot's own shapes inflated by this margin is
    /// a self-measurement `[m]`; larger than the sensor's noise.
    pub self_margin: f64,
    /// Half-angle of the sensor's field of view about each beam `[rad]`: it
    /// reports the nearest hit inside that cone (12.5° for a time-of-flight
    /// sensor, 0 for a lidar beam).
    pub cone_half_angle: f64,
    /// Standard deviation of a reading's noise `[m]`, for the proximity
    /// constraint's tracking (0.001 for a time-of-flight sensor, its
    /// resolution; 0.04 for a lidar, the Hokuyo UST-10LX's stated accuracy).
    pub noise_sigma: f64,
    /// Indices of this sensor's beams in [`SensorSuite::beams`].
    pub beams: std::ops::Range<usize>,
}

/// All distance sensors of a robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorSuite {
    /// The sensors.
    pub sensors: Vec<Sensor>,
    /// Every beam of every sensor, sensor by sensor.
    pub beams: Vec<Beam>,
}

impl SensorSuite {
    /// An empty suite.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a time-of-flight sensor at `frame_from_sensor` on `frame`,
    /// looking along the sensor frame's +z axis.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive range, period or a
    /// negative safety distance or margin.
    pub fn add_time_of_flight(
        &mut self,
        name: impl Into<String>,
        frame: FrameId,
        frame_from_sensor: Pose,
        range: f64,
        safety_distance: f64,
        period: f64,
    ) -> Result<usize> {
        let name = name.into();
        check_positive("range", range)?;
        check_positive("period", period)?;
        check_non_negative("safety_distance", safety_distance)?;
        let beam = Beam {
            name: name.clone(),
            sensor: self.sensors.len(),
            frame,
            origin: frame_from_sensor.translation,
            direction: frame_from_sensor.rotation.col(2),
            range,
            safety_distance,
            outline: 0.0,
        };
        self.push(
            Sensor {
                name,
                kind: SensorKind::TimeOfFlight,
                period,
                self_margin: 0.01,
                cone_half_angle: TOF_CONE_HALF_ANGLE,
                noise_sigma: 0.001,
                beams: 0..0,
            },
            vec![beam],
        )
    }

    /// Adds a planar lidar at `frame_from_lidar` on `frame`, scanning about
    /// the lidar frame's z axis: `count` beams from `angle_min` in steps of
    /// `angle_increment` `[rad]` (0 = the lidar's +x axis). `outline(origin,
    /// dir)` gives the distance from the lidar to the robot's outline along
    /// each beam (origin and direction in `frame`); the beam's safety
    /// distance is that plus `margin` `[m]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad numbers.
    #[allow(clippy::too_many_arguments)]
    pub fn add_lidar(
        &mut self,
        name: impl Into<String>,
        frame: FrameId,
        frame_from_lidar: Pose,
        angle_min: f64,
        angle_increment: f64,
        count: usize,
        range: f64,
        period: f64,
        outline: impl Fn(Vec3, Vec3) -> f64,
        margin: f64,
    ) -> Result<usize> {
        let name = name.into();
        check_positive("range", range)?;
        check_positive("period", period)?;
        if count == 0 || !angle_min.is_finite() || !angle_increment.is_finite() {
            return Err(Error::InvalidParameter {
                name: "lidar beams".into(),
                reason: "need at least one beam and finite angles".into(),
            });
        }
        let origin = frame_from_lidar.translation;
        let mut beams = Vec::with_capacity(count);
        for i in 0..count {
            let angle = angle_min + angle_increment * i as f64;
            let direction = frame_from_lidar.rotation * Vec3::new(angle.cos(), angle.sin(), 0.0);
            let to_outline = outline(origin, direction);
            check_non_negative("lidar outline distance", to_outline)?;
            check_non_negative("lidar margin", margin)?;
            let safety_distance = to_outline + margin;
            beams.push(Beam {
                name: format!("{name}[{i}]"),
                sensor: self.sensors.len(),
                frame,
                origin,
                direction,
                range,
                safety_distance,
                outline: to_outline,
            });
        }
        self.push(
            Sensor {
                name,
                kind: SensorKind::Lidar,
                period,
                self_margin: 0.06,
                cone_half_angle: 0.0,
                noise_sigma: 0.04,
                beams: 0..0,
            },
            beams,
        )
    }

    fn push(&mut self, mut sensor: Sensor, beams: Vec<Beam>) -> Result<usize> {
        let start = self.beams.len();
        sensor.beams = start..start + beams.len();
        self.beams.extend(beams);
        self.sensors.push(sensor);
        Ok(self.sensors.len() - 1)
    }

    /// The sensor named `name`.
    ///
    /// # Errors
    /// [`Error::UnknownFrame`] listing the sensors.
    pub fn sensor(&self, name: &str) -> Result<usize> {
        self.sensors
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| Error::UnknownFrame {
                kind: "sensor",
                name: name.to_string(),
                available: crate::error::suggest(name, self.sensors.iter().map(|s| s.name.as_str())),
            })
    }

    /// Number of beams.
    pub fn beam_count(&self) -> usize {
        self.beams.len()
    }
}

/// One cycle's readings, one distance per beam of a [`SensorSuite`] `[m]`.
///
/// `+∞` (or any value ≥ the beam's range) means nothing was seen; `NaN`, a
/// negative value or `−∞` is a faulty reading, rejected and counted by the
/// proximity constraint, as is a reading whose age is NaN, infinite or
/// negative.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Readings {
    /// Distance per beam `[m]`.
    pub distances: Vec<f64>,
    /// Time since each beam's sensor last updated `[s]`.
    pub age: Vec<f64>,
}

impl Readings {
    /// Readings of `beams` beams, all "nothing seen" and fresh.
    pub fn empty(beams: usize) -> Self {
        Readings {
            distances: vec![f64::INFINITY; beams],
            age: vec![0.0; beams],
        }
    }
}

fn check_positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name.into(),
            reason: format!("must be finite and positive, got {v}"),
        })
    }
}

fn check_non_negative(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name.into(),
            reason: format!("must be finite and ≥ 0, got {v}"),
        })
    }
}
