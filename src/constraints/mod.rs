//! Constraints: inequality rows `lo ≤ a·q̇ ≤ hi` (the paper's sections
//! III.B–D): joint limits (eq. 9), self-collision (eq. 6), obstacle
//! avoidance from distance readings (eqs. 7–8), and the damper of eq. (6)
//! against shapes known in the world.

mod joint_limits;
mod proximity;
mod self_collision;
mod shapes;
mod tracking;
mod velocity_box;
mod witnesses;
mod world_collision;

pub use crate::geometry::points::{nearest_point, point_distance};
pub use joint_limits::{DEFAULT_POSITION_GAIN, JointLimits};
pub use proximity::{
    DEFAULT_DROPOUT_HOLD, DEFAULT_PROXIMITY_GAIN, KnownObject, ProximityConstraint, ProximityStats,
};
pub use self_collision::{
    DEFAULT_COLLISION_GAIN, DEFAULT_SELF_SAFETY_DISTANCE, SelfCollision, classify_pairs, structural_threshold,
};
pub(crate) use shapes::bone;
pub use shapes::{Body, BodyId, RobotShapes};
pub use tracking::Tracking;
pub use velocity_box::VelocityBox;
pub use world_collision::WorldCollision;
