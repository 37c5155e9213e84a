//! A kinematic simulator for tests and examples: the world the robot moves
//! in, simulated distance sensors and ground truth.
//!
//! - [`World`]: static boxes (tables, a container, a shelf), movable objects
//!   (the object to pick, moved by the scenario with
//!   [`World::set_object_pose`]) and [`Person`]s, vertical capsules walking
//!   a [`Walk`] once started.
//! - ray casts: the closed-form casts of [`crate::geometry::ray`], re-exported.
//! - [`SensorSim`]: fills [`Readings`](crate::sensors::Readings) for a
//!   [`SensorSuite`](crate::sensors::SensorSuite) at each sensor's own
//!   period, seeing the world and the robot's own bodies, with optional
//!   noise, dropouts and injected faults.
//! - [`ground_truth`]: the true minimum distance between the robot and the
//!   obstacles, for judging a run — never fed to the controller; a support
//!   is measured against every body but the one it carries
//!   ([`Exclusions`]).
//! - [`integrate`]: the robot's kinematic step `q ← q + q̇ dt`.
//!
//! The simulator sits above the robot model and the constraints; nothing
//! below imports it (the constraints take readings, never the world).

mod beams;
mod ground_truth;
mod people;
mod sensing;
mod world;

pub use crate::geometry::{Target, ray_capsule, ray_cuboid, ray_shape};
pub use crate::rng::Rng;
pub use ground_truth::{Contact, Exclusions, GroundTruth, ground_truth};
pub use people::{Person, SLOW_STRETCH, Walk};
pub use sensing::{SensorNoise, SensorSim, TOF_HALF_ANGLE, TOF_RING_RAYS};
pub use world::{BoxId, ObjectId, Obstacle, PersonId, World};

use crate::error::{Error, Result};

/// One kinematic step: `q ← q + q̇ dt` (`dt` `[s]`). The base joints are
/// world-frame x, y and yaw, so this is exact for a constant q̇.
///
/// # Errors
/// [`Error::DimensionMismatch`] if `q` and `qdot` differ in length,
/// [`Error::NonFinite`] for a non-finite `q̇` or `dt` (q is then unchanged).
pub fn integrate(q: &mut [f64], qdot: &[f64], dt: f64) -> Result<()> {
    if q.len() != qdot.len() {
        return Err(Error::DimensionMismatch {
            what: "qdot".into(),
            expected: q.len(),
            got: qdot.len(),
        });
    }
    if !dt.is_finite() || qdot.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: "qdot or dt".into(),
        });
    }
    for (qi, vi) in q.iter_mut().zip(qdot) {
        *qi += vi * dt;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
