//! Ground truth for judging a run, never fed to the controller: the true
//! minimum signed distance between the robot's active bodies in `{w}`
//! (arms, grippers, torso, pedestal, chassis, the held object) and the
//! world's obstacles.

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

/// The true clearances at `config`, leaving out the obstacles named in
/// `exclude` (the object being grasped or held, its support surface while
/// grasping or placing).
///
/// # Panics
/// If `config` and `robot` come from different models.
pub fn ground_truth(
    config: &Configuration,
    robot: &RobotShapes,
    world: &World,
    exclude: &[&str],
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
        if exclude.contains(&world.name(obstacle)) {
            continue;
        }
        let (c, r) = Target::new(&shape).bounding_sphere();
        let mut best: Option<Contact> = None;
        for (body, s, (bc, br)) in &bodies {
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
