//! A replay of a run for any robot: a [`Recorder`] is given, frame by frame
//! (the caller decides when, e.g. every 40 ms of simulated time), the
//! robot's bodies, the world's shapes, the sensor beams and their readings,
//! labels and tool points; it writes
//!
//! - `replay.html` ([`Recorder::html`]): one self-contained page drawing
//!   the run in 3-D with WebGL, animated, with play/pause, a time slider,
//!   playback speed and an orbit/zoom camera; `replay.html#t=SECONDS` opens
//!   it paused at that time. Its data are embedded as base64 zlib streams
//!   (see [`Recorder::html`] for the layout) and unpacked in the page with
//!   `DecompressionStream`; it loads nothing from the network;
//! - `map.svg` ([`Recorder::map_svg`]): a top view of the furniture, the
//!   base's outline every second, the tools' paths, each person's path with
//!   time ticks, where each label (phase) began and where a reading fell
//!   inside its beam's safety distance.
//!
//! Every shape is a *track*, found by name: a robot body, a held object, a
//! piece of furniture, an object or a person. A track stores one pose per
//! frame (`world_from_local`, exactly as given: for a robot body the
//! forward kinematics of its frame) and the shape in its local coordinates;
//! a track not given in a frame is hidden in it. Links without collision
//! primitives can be drawn as capsules between joint origins with
//! [`link_capsules`].
//!
//! ```
//! use taskstack::constraints::RobotShapes;
//! use taskstack::kinematics::{Base, Model};
//! use taskstack::replay::{Recorder, link_capsules};
//!
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/><link name="upper"/><link name="tool"/>
//!   <joint name="shoulder" type="revolute">
//!     <parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
//!     <origin xyz="0 0 0.3"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
//!   </joint>
//!   <joint name="wrist" type="fixed">
//!     <parent link="upper"/><child link="tool"/><origin xyz="0 0 0.4"/>
//!   </joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, Base::FIXED)?;
//! let shapes = link_capsules(&model, &RobotShapes::from_model(&model)?, 0.03)?;
//! let mut recorder = Recorder::new("arm");
//! for k in 0..50 {
//!     let t = k as f64 * 0.04;
//!     let config = model.configure(&[t.sin()])?;
//!     recorder.start_frame(t)?;
//!     recorder.robot(&config, &shapes)?;
//!     recorder.label(if t < 1.0 { "rise" } else { "fall" });
//! }
//! let page = recorder.html();
//! assert!(page.contains("DecompressionStream"));
//! let map = recorder.map_svg();
//! assert!(map.starts_with("<svg"));
//! # Ok::<(), taskstack::Error>(())
//! ```

mod encode;
mod html;
mod map;
mod skeleton;

use std::collections::HashMap;
use std::path::Path;

use crate::constraints::{RobotShapes, point_distance};
use crate::error::{Error, Result};
use crate::geometry::{Capsule, Cuboid, Shape};
use crate::kinematics::{Configuration, FrameId};
use crate::sensors::{Readings, SensorSuite};
use crate::spatial::{Pose, Quat, Vec3};

pub use encode::{READING_FAULT, READING_NOTHING, reading_from_mm, reading_to_mm};
pub use skeleton::link_capsules;

/// What a track is, for its colour and for the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrackKind {
    /// A body of the robot.
    Robot,
    /// An object the robot holds.
    Held,
    /// Static furniture (tables, shelves, containers).
    Furniture,
    /// A movable object in the world.
    Object,
    /// A person.
    Person,
}

impl TrackKind {
    fn word(self) -> &'static str {
        match self {
            TrackKind::Robot => "robot",
            TrackKind::Held => "held",
            TrackKind::Furniture => "furniture",
            TrackKind::Object => "object",
            TrackKind::Person => "person",
        }
    }
}

/// What a point is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointKind {
    /// The robot's base origin (its path is drawn on the floor).
    Base,
    /// A tool (its path so far is drawn).
    Tool,
    /// A tool's target (drawn where it is in each frame).
    Target,
}

impl PointKind {
    fn word(self) -> &'static str {
        match self {
            PointKind::Base => "base",
            PointKind::Tool => "tool",
            PointKind::Target => "target",
        }
    }
}

/// The name of the point [`Recorder::robot`] records for the base origin.
pub const BASE_POINT: &str = "base";

/// One shape over the run: its local shapes (a new one is added when it
/// changes), and per frame which one is shown and where.
#[derive(Clone, Debug)]
struct Track {
    name: String,
    kind: TrackKind,
    /// Fixed on the robot's base (drawn as the base's outline on the map).
    on_base: bool,
    shapes: Vec<Shape>,
    /// Per frame: index into `shapes`, or [`HIDDEN`].
    shown: Vec<u16>,
    /// Per frame: `world_from_local` as translation and quaternion
    /// `[x y z qw qx qy qz]`.
    poses: Vec<[f64; 7]>,
}

/// A frame's shape index for a hidden track.
const HIDDEN: u16 = u16::MAX;

#[derive(Clone, Debug)]
struct Point {
    name: String,
    kind: PointKind,
    /// Per frame, NaN where absent `[m]`.
    at: Vec<[f64; 3]>,
}

/// The beams' fixed data and per-frame readings.
#[derive(Clone, Debug)]
struct Beams {
    /// Distinct frames the beams are mounted on.
    mounts: Vec<FrameId>,
    /// Per beam: index into `mounts`.
    mount: Vec<u16>,
    origin: Vec<Vec3>,
    direction: Vec<Vec3>,
    range: Vec<f64>,
    safety: Vec<f64>,
    self_margin: Vec<f64>,
    /// Sensor names and their beam ranges.
    sensors: Vec<(String, std::ops::Range<usize>)>,
    /// Per frame per mount: `world_from_mount`.
    mount_poses: Vec<[f64; 7]>,
    /// Per frame per beam: millimetres ([`reading_to_mm`]).
    readings: Vec<u16>,
    /// Frames that have readings, in order.
    recorded: Vec<bool>,
}

/// A reading inside its beam's safety distance that is not a
/// self-measurement: where the beam hit, in `{w}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Breach {
    /// Time `[s]`.
    pub time: f64,
    /// The beam (index into the suite).
    pub beam: usize,
    /// Hit point `[m]`.
    pub point: Vec3,
    /// The reading minus the beam's safety distance (negative) `[m]`.
    pub margin: f64,
}

/// Records a run frame by frame and writes it as `replay.html` and
/// `map.svg` (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct Recorder {
    title: String,
    times: Vec<f64>,
    tracks: Vec<Track>,
    by_name: HashMap<String, usize>,
    kinds: HashMap<String, TrackKind>,
    points: Vec<Point>,
    point_by_name: HashMap<String, usize>,
    beams: Option<Beams>,
    labels: Vec<String>,
    /// Per frame: index into `labels`, or [`HIDDEN`] before the first.
    frame_label: Vec<u16>,
    breaches: Vec<Breach>,
}

impl Recorder {
    /// An empty recording titled `title` (shown in the page and the map).
    pub fn new(title: impl Into<String>) -> Self {
        Recorder {
            title: title.into(),
            times: Vec::new(),
            tracks: Vec::new(),
            by_name: HashMap::new(),
            kinds: HashMap::new(),
            points: Vec::new(),
            point_by_name: HashMap::new(),
            beams: None,
            labels: Vec::new(),
            frame_label: Vec::new(),
            breaches: Vec::new(),
        }
    }

    /// Number of frames recorded.
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    /// The time of each frame `[s]`.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The tracks' names, in the order the page stores them.
    pub fn track_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.tracks.iter().map(|t| t.name.as_str())
    }

    /// Readings inside their beam's safety distance, as recorded.
    pub fn breaches(&self) -> &[Breach] {
        &self.breaches
    }

    /// True when the next frame is due: no frame yet, or `t` at least
    /// `period` `[s]` after the last one (with a 1e-9 s tolerance).
    pub fn due(&self, t: f64, period: f64) -> bool {
        self.times.last().is_none_or(|&last| t >= last + period - 1e-9)
    }

    /// Draws the track named `name` as `kind` (from now on and in the
    /// frames already recorded; e.g. the robot body that models a held
    /// object as [`TrackKind::Held`]).
    pub fn set_kind(&mut self, name: &str, kind: TrackKind) {
        self.kinds.insert(name.to_string(), kind);
        if let Some(&i) = self.by_name.get(name) {
            self.tracks[i].kind = kind;
        }
    }

    /// Starts a frame at time `t` `[s]`; the calls that follow fill it.
    /// Tracks and points not given in a frame are hidden in it; the label
    /// carries over from the previous frame.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite `t`,
    /// [`Error::InvalidParameter`] for a time before the last frame's.
    pub fn start_frame(&mut self, t: f64) -> Result<()> {
        if !t.is_finite() {
            return Err(Error::NonFinite {
                what: "replay frame time".into(),
            });
        }
        if let Some(&last) = self.times.last()
            && t < last
        {
            return Err(Error::InvalidParameter {
                name: "replay frame time".into(),
                reason: format!("{t} s is before the last frame's {last} s"),
            });
        }
        self.times.push(t);
        let n = self.times.len();
        for track in &mut self.tracks {
            track.shown.resize(n, HIDDEN);
            track.poses.resize(n, [f64::NAN; 7]);
        }
        for point in &mut self.points {
            point.at.resize(n, [f64::NAN; 3]);
        }
        let label = self.frame_label.last().copied().unwrap_or(HIDDEN);
        self.frame_label.push(label);
        if let Some(b) = &mut self.beams {
            b.mount_poses.resize(n * b.mounts.len(), [f64::NAN; 7]);
            b.readings.resize(n * b.mount.len(), READING_NOTHING);
            b.recorded.push(false);
        }
        Ok(())
    }

    fn current(&self) -> Result<usize> {
        self.times
            .len()
            .checked_sub(1)
            .ok_or_else(|| Error::InvalidParameter {
                name: "replay frame".into(),
                reason: "call start_frame first".into(),
            })
    }

    /// Places the track `name` (of `kind` when it is new) in this frame:
    /// `shape` given in local coordinates, placed by `world_from_local`.
    ///
    /// # Errors
    /// No frame started; a non-finite pose; more than 65,535 distinct
    /// shapes on one track.
    pub fn body(
        &mut self,
        name: &str,
        kind: TrackKind,
        world_from_local: &Pose,
        shape: &Shape,
    ) -> Result<()> {
        self.place(name, kind, false, world_from_local, shape)
    }

    fn place(
        &mut self,
        name: &str,
        kind: TrackKind,
        on_base: bool,
        pose: &Pose,
        shape: &Shape,
    ) -> Result<()> {
        let frame = self.current()?;
        if !pose.is_finite() {
            return Err(Error::NonFinite {
                what: format!("pose of `{name}`"),
            });
        }
        let i = match self.by_name.get(name) {
            Some(&i) => i,
            None => {
                let kind = self.kinds.get(name).copied().unwrap_or(kind);
                self.tracks.push(Track {
                    name: name.to_string(),
                    kind,
                    on_base,
                    shapes: Vec::new(),
                    shown: vec![HIDDEN; frame + 1],
                    poses: vec![[f64::NAN; 7]; frame + 1],
                });
                self.by_name.insert(name.to_string(), self.tracks.len() - 1);
                self.tracks.len() - 1
            }
        };
        let track = &mut self.tracks[i];
        let k = match track.shapes.iter().rposition(|s| s == shape) {
            Some(k) => k,
            None => {
                if track.shapes.len() >= usize::from(HIDDEN) {
                    return Err(Error::InvalidParameter {
                        name: format!("shapes of `{name}`"),
                        reason: "more than 65,535 distinct shapes".into(),
                    });
                }
                track.shapes.push(*shape);
                track.shapes.len() - 1
            }
        };
        track.shown[frame] = k as u16;
        track.poses[frame] = pose_array(pose);
        Ok(())
    }

    /// Places a world shape given in `{w}` (furniture, an object, a person)
    /// in this frame: a box is stored by its pose, a capsule by its first
    /// end point.
    ///
    /// # Errors
    /// As [`Recorder::body`].
    pub fn shape(&mut self, name: &str, kind: TrackKind, shape_in_world: &Shape) -> Result<()> {
        let (pose, local) = split(shape_in_world);
        self.place(name, kind, false, &pose, &local)
    }

    /// Places every active body of `shapes` at `config` (pose: the forward
    /// kinematics of its frame, [`Configuration::world_from`]) and the
    /// point [`BASE_POINT`] at the base's origin. Inactive bodies are
    /// hidden.
    ///
    /// # Errors
    /// No frame started; a body on a frame of another model.
    pub fn robot(&mut self, config: &Configuration, shapes: &RobotShapes) -> Result<()> {
        for body in shapes.bodies().iter().filter(|b| b.active) {
            let pose = config.world_from(body.frame)?;
            let on_base = !config.moves_on_base(body.frame)?;
            self.place(&body.name, TrackKind::Robot, on_base, &pose, &body.shape)?;
        }
        self.point(BASE_POINT, PointKind::Base, config.world_from_base().translation)
    }

    /// Places the point `name` in this frame (`[m]`, in `{w}`).
    ///
    /// # Errors
    /// No frame started; a non-finite point.
    pub fn point(&mut self, name: &str, kind: PointKind, at: Vec3) -> Result<()> {
        let frame = self.current()?;
        if !at.is_finite() {
            return Err(Error::NonFinite {
                what: format!("point `{name}`"),
            });
        }
        let i = match self.point_by_name.get(name) {
            Some(&i) => i,
            None => {
                self.points.push(Point {
                    name: name.to_string(),
                    kind,
                    at: vec![[f64::NAN; 3]; frame + 1],
                });
                self.point_by_name.insert(name.to_string(), self.points.len() - 1);
                self.points.len() - 1
            }
        };
        self.points[i].at[frame] = at.to_array();
        Ok(())
    }

    /// Sets this frame's label (e.g. the phase's name); it carries over to
    /// the following frames until changed.
    pub fn label(&mut self, text: &str) {
        let Some(frame) = self.frame_label.last_mut() else {
            return;
        };
        let k = match self.labels.iter().position(|l| l == text) {
            Some(k) => k,
            None => {
                self.labels.push(text.to_string());
                self.labels.len() - 1
            }
        };
        *frame = k.min(usize::from(HIDDEN) - 1) as u16;
    }

    /// Records this frame's sensor beams at `config` and their readings
    /// (stored to the millimetre, [`reading_to_mm`]). The suite's layout
    /// is taken from the first call; a reading inside its beam's safety
    /// distance whose hit point lies outside every active body of `shapes`
    /// (inflated by the sensor's self margin) is kept as a [`Breach`].
    ///
    /// # Errors
    /// No frame started; [`Error::DimensionMismatch`] for readings or a
    /// suite that differ in length from the first; a beam on a frame of
    /// another model.
    pub fn readings(
        &mut self,
        config: &Configuration,
        suite: &SensorSuite,
        shapes: &RobotShapes,
        readings: &Readings,
    ) -> Result<()> {
        let frame = self.current()?;
        if readings.distances.len() != suite.beams.len() {
            return Err(Error::DimensionMismatch {
                what: "replay readings".into(),
                expected: suite.beams.len(),
                got: readings.distances.len(),
            });
        }
        let beams = match &mut self.beams {
            Some(b) => b,
            None => self.beams.insert(Beams::new(suite, self.times.len())?),
        };
        if beams.mount.len() != suite.beams.len() {
            return Err(Error::DimensionMismatch {
                what: "replay sensor beams".into(),
                expected: beams.mount.len(),
                got: suite.beams.len(),
            });
        }
        let m = beams.mounts.len();
        let mut world_from_mount = Vec::with_capacity(m);
        for (k, &f) in beams.mounts.iter().enumerate() {
            let pose = config.world_from(f)?;
            beams.mount_poses[frame * m + k] = pose_array(&pose);
            world_from_mount.push(pose);
        }
        let n = beams.mount.len();
        let mut placed = Vec::new();
        shapes.in_world(config, &mut placed)?;
        let active: Vec<&Shape> = shapes
            .bodies()
            .iter()
            .zip(&placed)
            .filter(|(b, _)| b.active)
            .map(|(_, s)| s)
            .collect();
        for (i, &d) in readings.distances.iter().enumerate() {
            beams.readings[frame * n + i] = reading_to_mm(d, beams.range[i]);
            if d.is_finite() && d >= 0.0 && d < beams.safety[i] {
                let pose = &world_from_mount[usize::from(beams.mount[i])];
                let hit = pose.transform_point(beams.origin[i] + beams.direction[i] * d);
                let own = active
                    .iter()
                    .any(|s| point_distance(hit, s) < beams.self_margin[i]);
                if !own {
                    self.breaches.push(Breach {
                        time: self.times[frame],
                        beam: i,
                        point: hit,
                        margin: d - beams.safety[i],
                    });
                }
            }
        }
        beams.recorded[frame] = true;
        Ok(())
    }

    /// The self-contained page `replay.html`.
    ///
    /// Its data sit in `<script type="application/octet-stream">` elements
    /// (`id="blob-NAME"`), each the base64 of a zlib stream of one
    /// little-endian typed array. Per-frame arrays are column-major (the
    /// frame index varies fastest): `time` (f64 per frame), `pose` (f64 per
    /// frame for each track and each of `x y z qw qx qy qz` of
    /// `world_from_local`), `shown` (u16: the track's local shape, 65535
    /// hidden), `points` (f64 ×3 per point, NaN absent), `label` (u16 per
    /// frame, 65535 none), `mount` (f64 ×7 per beam mount: its frame's
    /// `world_from_frame`) and `reading` (u16 per beam: millimetres,
    /// [`READING_NOTHING`] or [`READING_FAULT`]); `beam` (f32 ×8 per beam:
    /// origin and direction in its mount's frame, range, safety distance)
    /// and `beam_mount` (u16 per beam) are fixed. Before compression, f64
    /// arrays are split into byte planes (`planes`) and u16 arrays are
    /// differenced element to element, wrapping, then split
    /// (`delta-planes`). The names, shapes and this layout sit in the JSON
    /// element `meta`.
    pub fn html(&self) -> String {
        html::page(self)
    }

    /// The top view as an SVG document.
    pub fn map_svg(&self) -> String {
        map::svg(self)
    }

    /// Writes `replay.html` and `map.svg` into `dir` (which must exist).
    ///
    /// # Errors
    /// [`Error::Io`] if a file cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        for (name, text) in [("replay.html", self.html()), ("map.svg", self.map_svg())] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|source| Error::Io { path, source })?;
        }
        Ok(())
    }
}

impl Beams {
    fn new(suite: &SensorSuite, frames: usize) -> Result<Beams> {
        let mut mounts: Vec<FrameId> = Vec::new();
        let mut mount = Vec::with_capacity(suite.beams.len());
        for b in &suite.beams {
            let k = match mounts.iter().position(|&f| f == b.frame) {
                Some(k) => k,
                None => {
                    mounts.push(b.frame);
                    mounts.len() - 1
                }
            };
            mount.push(u16::try_from(k).map_err(|_| Error::InvalidParameter {
                name: "sensor frames".into(),
                reason: "more than 65,535 frames carry beams".into(),
            })?);
        }
        let n = suite.beams.len();
        let self_margin = suite
            .beams
            .iter()
            .map(|b| suite.sensors.get(b.sensor).map_or(0.0, |s| s.self_margin))
            .collect();
        Ok(Beams {
            mount_poses: vec![[f64::NAN; 7]; frames * mounts.len()],
            readings: vec![READING_NOTHING; frames * n],
            recorded: vec![false; frames],
            mounts,
            mount,
            origin: suite.beams.iter().map(|b| b.origin).collect(),
            direction: suite.beams.iter().map(|b| b.direction).collect(),
            range: suite.beams.iter().map(|b| b.range).collect(),
            safety: suite.beams.iter().map(|b| b.safety_distance).collect(),
            self_margin,
            sensors: suite
                .sensors
                .iter()
                .map(|s| (s.name.clone(), s.beams.clone()))
                .collect(),
        })
    }
}

/// `[x y z qw qx qy qz]` of a pose.
fn pose_array(p: &Pose) -> [f64; 7] {
    let q = p.quat();
    let t = p.translation;
    [t.x, t.y, t.z, q.w, q.x, q.y, q.z]
}

/// The pose of `[x y z qw qx qy qz]`.
pub fn pose_from_array(a: &[f64; 7]) -> Pose {
    Pose::from_parts(
        Vec3::new(a[0], a[1], a[2]),
        Quat {
            w: a[3],
            x: a[4],
            y: a[5],
            z: a[6],
        },
    )
}

/// A world shape as a pose and a local shape: a box's own frame; a
/// capsule's first end point, axis unchanged.
fn split(shape: &Shape) -> (Pose, Shape) {
    match shape {
        Shape::Cuboid(c) => (
            c.frame_from_box,
            Shape::Cuboid(Cuboid {
                frame_from_box: Pose::IDENTITY,
                half_extents: c.half_extents,
            }),
        ),
        Shape::Capsule(c) => (
            Pose::new(crate::spatial::Mat3::IDENTITY, c.p0),
            Shape::Capsule(Capsule {
                p0: Vec3::ZERO,
                p1: c.p1 - c.p0,
                radius: c.radius,
            }),
        ),
    }
}
