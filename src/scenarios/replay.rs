//! A scenario's run as a [`Recorder`]: with [`Simulation::set_replay`] given one, each
//! control cycle at least [`REPLAY_PERIOD`] after the last recorded one
//! records the robot, the world (people once they have started walking),
//! both tools, the right tool's target, the phase and the readings.

use crate::error::Result;
use crate::replay::{PointKind, Recorder, TrackKind};
use crate::sensors::Readings;
use crate::sim::Obstacle;

use super::simulation::{Side, Simulation};

/// Time between two recorded frames `[s]` (25 frames per second).
pub const REPLAY_PERIOD: f64 = 0.04;

/// A recording in progress and the names of the run's phases (by the index
/// [`Simulation::step`] is given).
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

    /// Records `d` after a cycle in `phase` with that cycle's `readings`,
    /// if a frame is due.
    pub(super) fn record(&mut self, d: &Simulation, readings: &Readings, phase: usize) -> Result<()> {
        let rec = &mut self.recorder;
        if !rec.due(d.time(), REPLAY_PERIOD) {
            return Ok(());
        }
        let (config, c) = (d.config(), d.controller());
        rec.start_frame(d.time())?;
        rec.robot(config, c.shapes())?;
        for (obstacle, shape) in d.world().obstacles() {
            let kind = match obstacle {
                Obstacle::Box(_) => TrackKind::Furniture,
                Obstacle::Object(_) => TrackKind::Object,
                Obstacle::Person(p) if d.world().person(p).started() => TrackKind::Person,
                Obstacle::Person(_) => continue,
            };
            rec.shape(d.world().name(obstacle), kind, &shape)?;
        }
        rec.point("tcp_l", PointKind::Tool, d.tool_world(Side::Left).translation)?;
        rec.point("tcp_r", PointKind::Tool, d.tool_world(Side::Right).translation)?;
        if let Some(target) = d.right_target() {
            rec.point("tcp_r target", PointKind::Target, target)?;
        }
        if let Some(name) = self.phases.get(phase) {
            rec.label(name);
        }
        rec.readings(config, c.sensors(), c.shapes(), readings)
    }
}
