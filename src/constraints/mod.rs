//! Constraints: inequality rows `lo ≤ a·q̇ ≤ hi` (the paper's sections
//! III.B–D): joint limits (eq. 9), self-collision (eq. 6) and obstacle
//! avoidance from distance readings (eqs. 7–8).

mod joint_limits;
mod proximity;
mod self_collision;
mod shapes;
mod tracking;
mod velocity_box;

pub use crate::geometry::points::{nearest_point, point_distance};
pub use joint_limits::{DEFAULT_POSITION_GAIN, JointLimits};
pub use proximity::{
    DEFAULT_DROPOUT_HOLD, DEFAULT_PROXIMITY_GAIN, KnownObject, ProximityConstraint, ProximityStats,
};
pub use self_collision::{
    DEFAULT_COLLISION_GAIN, DEFAULT_SELF_SAFETY_DISTANCE, SelfCollision, classify_pairs, structural_threshold,
};
pub use shapes::{Body, BodyId, RobotShapes};
pub use tracking::Tracking;
pub use velocity_box::VelocityBox;
