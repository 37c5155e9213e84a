//! Ground truth for judging a run, never fed to the controller: the true
//! minimum signed distance between the robot's active bodies in `{w}`
//! (arms, grippers, torso, pedestal, chassis, the held object) and the
//! world's obstacles.
//!
//! What it leaves out is named in [`Exclusions`]: obstacles not measured
//! at all (the object being grasped), and supports measured against every
//! body but the carried ones (the table an object is lifted from, the
//! container it is set down on: the object touches it by design, an arm
//! must not).

use crate::constraints::{BodyId, RobotShapes};
use crate::geometry::{Shape, distance};
use crate::kinematics::Configuration;
use crate::spatial::Vec3;

use super::world::{Obstacle, World};
use crate::geometry::Target;

/// The closest pair of a robot body and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Signed distance `[m]` (negative when penetrating), between the
    /// surfaces (for a person: from the capsule's surface).
    pub distance: f64,
    /// The robot body.
    pub body: BodyId,
    /// The obstacle.
    pub obstacle: Obstacle,
    /// Witness point on the robot body, in `{w}` `[m]`.
    pub robot_point: Vec3,
    /// Witness point on the obstacle, in `{w}` `[m]`.
    pub obstacle_point: Vec3,
}

/// What [`ground_truth`] measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GroundTruth {
    /// The closest pair over every obstacle not excluded (`None` without
    /// obstacles or active bodies).
    pub nearest: Option<Contact>,
    /// The closest pair for each person, in [`World::people`] order (`None`
    /// for an excluded person or without active bodies).
    pub people: Vec<Option<Contact>>,
}

/// What [`ground_truth`] leaves out. The default measures everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct Exclusions<'a> {
    /// Obstacles not measured at all, by name (the object being grasped:
    /// the hands touch it by design).
    pub obstacles: &'a [&'a str],
    /// Obstacles measured against every active body but `carried`, by
    /// name (the surface a carried object rests on while it is lifted or
    /// set down).
    pub supports: &'a [&'a str],
    /// The bodies not measured against `supports` (the held object).
    pub carried: &'a [BodyId],
}

impl<'a> Exclusions<'a> {
    /// Leaves out the obstacles named `obstacles`, measures everything else.
    pub fn obstacles(obstacles: &'a [&'a str]) -> Self {
        Exclusions {
            obstacles,
            ..Exclusions::default()
        }
    }
}

/// The true clearances at `config`, leaving out what `exclude` names.
///
/// # Panics
/// If `config` and `robot` come from different models.
pub fn ground_truth(
    config: &Configuration,
    robot: &RobotShapes,
    world: &World,
    exclude: &Exclusions<'_>,
) -> GroundTruth {
    let mut placed = Vec::new();
    if let Err(e) = robot.in_world(config, &mut placed) {
        panic!("ground_truth: robot shapes of another model: {e}");
    }
    let bodies: Vec<(BodyId, Shape, (Vec3, f64))> = robot
        .bodies()
        .iter()
        .zip(&placed)
        .enumerate()
        .filter(|(_, (b, _))| b.active)
        .map(|(i, (_, s))| (BodyId(i), *s, Target::new(s).bounding_sphere()))
        .collect();
    let mut out = GroundTruth {
        nearest: None,
        people: vec![None; world.people().count()],
    };
    for (obstacle, shape) in world.obstacles() {
        let name = world.name(obstacle);
        if exclude.obstacles.contains(&name) {
            continue;
        }
        let support = exclude.supports.contains(&name);
        let (c, r) = Target::new(&shape).bounding_sphere();
        let mut best: Option<Contact> = None;
        for (body, s, (bc, br)) in &bodies {
            if support && exclude.carried.contains(body) {
                continue;
            }
            // The bounding spheres' signed distance is a lower bound.
            let bound = (c - *bc).norm() - r - br;
            if best.is_some_and(|b| bound >= b.distance) {
                continue;
            }
            let d = distance(s, &shape);
            if best.is_none_or(|b| d.distance < b.distance) {
                best = Some(Contact {
                    distance: d.distance,
                    body: *body,
                    obstacle,
                    robot_point: d.point_a,
                    obstacle_point: d.point_b,
                });
            }
        }
        if let (Obstacle::Person(p), Some(b)) = (obstacle, best) {
            out.people[p.0] = Some(b);
        }
        if let Some(b) = best
            && out.nearest.is_none_or(|n| b.distance < n.distance)
        {
            out.nearest = Some(b);
        }
    }
    out
}
