//! Capsules for links that have no collision primitives.

use crate::constraints::{RobotShapes, bone};
use crate::error::Result;
use crate::kinematics::Model;

/// `shapes` plus, for every link of `model` with no collision primitive, a
/// capsule of `radius` `[m]` from its parent's origin to its own origin
/// (its joint's origin), fixed on the parent (named `"<link>#link"`).
/// Links whose origin coincides with their parent's get none.
///
/// The joint origin is taken at the model's neutral configuration: exact
/// for revolute, continuous and fixed joints; for a prismatic joint the
/// capsule ends where the child is at zero travel.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for a negative or non-finite radius.
pub fn link_capsules(model: &Model, shapes: &RobotShapes, radius: f64) -> Result<RobotShapes> {
    let mut out = shapes.clone();
    let config = model.configure(&model.neutral())?;
    for frame in model.frames() {
        if !model.collision(frame)?.is_empty() {
            continue;
        }
        let Some(parent) = model.parent(frame)? else {
            continue;
        };
        if let Some(capsule) = bone(&config, parent, frame, radius)? {
            out.add(format!("{}#link", model.frame_name(frame)?), parent, capsule);
        }
    }
    Ok(out)
}
