//! A scenario's run as a [`Recorder`]: with [`Simulation::set_replay`] given one, each
//! control cycle at least [`REPLAY_PERIOD`] after the last recorded one
//! records the robot, the world (people once they have started walking),
//! both tools, the right tool's target, the phase and the readings.

use crate::constraints::RobotShapes;
use crate::error::Result;
use crate::kinematics::Configuration;
use crate::replay::{PointKind, Recorder, TrackKind};
use crate::sensors::{Readings, SensorSuite};
use crate::sim::{Obstacle, World};
use crate::spatial::{Pose, Vec3};

/// What one cycle shows, as the simulation hands it to the recording.
pub(super) struct Snapshot<'a> {
    /// Simulated time `[s]`.
    pub time: f64,
    /// The robot's configuration.
    pub config: &'a Configuration,
    /// The robot's bodies.
    pub shapes: &'a RobotShapes,
    /// The robot's sensors.
    pub sensors: &'a SensorSuite,
    /// The world.
    pub world: &'a World,
    /// The left and right tools in `{w}`.
    pub tools: [Pose; 2],
    /// The right tool's target, if it has one.
    pub right_target: Option<Vec3>,
    /// The cycle's readings.
    pub readings: &'a Readings,
    /// The phase's index.
    pub phase: usize,
}

/// Time between two recorded frames `[s]` (25 frames per second).
pub const REPLAY_PERIOD: f64 = 0.04;

/// A recording in progress and the names of the run's phases (by the index
/// [`Simulation::step`](super::Simulation::step) is given).
#[derive(Clone, Debug)]
pub struct Replay {
    recorder: Recorder,
    phases: Vec<String>,
}

impl Replay {
    /// An empty recording titled `title`; the YuMi's `held_object` body is
    /// drawn as the held object.
    pub fn new(title: &str, phases: &[&str]) -> Replay {
        let mut recorder = Recorder::new(title);
        recorder.set_kind("held_object", TrackKind::Held);
        Replay {
            recorder,
            phases: phases.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// The recording so far.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// The recording.
    pub fn into_recorder(self) -> Recorder {
        self.recorder
    }

    /// Records a cycle's snapshot, if a frame is due.
    pub(super) fn record(&mut self, s: &Snapshot<'_>) -> Result<()> {
        let rec = &mut self.recorder;
        if !rec.due(s.time, REPLAY_PERIOD) {
            return Ok(());
        }
        rec.start_frame(s.time)?;
        rec.robot(s.config, s.shapes)?;
        for (obstacle, shape) in s.world.obstacles() {
            let kind = match obstacle {
                Obstacle::Box(_) => TrackKind::Furniture,
                Obstacle::Object(_) => TrackKind::Object,
                Obstacle::Person(p) if s.world.person(p).started() => TrackKind::Person,
                Obstacle::Person(_) => continue,
            };
            rec.shape(s.world.name(obstacle), kind, &shape)?;
        }
        rec.point("tcp_l", PointKind::Tool, s.tools[0].translation)?;
        rec.point("tcp_r", PointKind::Tool, s.tools[1].translation)?;
        if let Some(target) = s.right_target {
            rec.point("tcp_r target", PointKind::Target, target)?;
        }
        if let Some(name) = self.phases.get(s.phase) {
            rec.label(name);
        }
        rec.readings(s.config, s.sensors, s.shapes, s.readings)
    }
}
