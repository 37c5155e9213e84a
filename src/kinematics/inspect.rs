//! What the `inspect_urdf` example reports: a chain read from a URDF, the
//! tip's pose and Jacobian ([`inspect`]), serialisable as JSON
//! ([`Inspection`]). The example's command line is its own.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::{Jacobian, KinematicChain, UrdfChain};

/// What `inspect_urdf` prints (as one JSON object, fields in this order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Inspection {
    /// Root link of the chain.
    pub root: String,
    /// Tip link of the chain.
    pub tip: String,
    /// The movable joints, root to tip.
    pub joints: Vec<String>,
    /// Origin of the tip in the root frame `[m]`.
    pub position: [f64; 3],
    /// Orientation of the tip in the root frame, `[x, y, z, w]` (scalar
    /// last, `w ≥ 0`).
    pub quaternion_xyzw: [f64; 4],
    /// Six rows `[vx vy vz wx wy wz]` of the tip origin's Jacobian in the
    /// root's axes, one column per joint.
    pub jacobian: Vec<Vec<f64>>,
}

/// The chain from `root` to `tip` of `urdf` at joint positions `q`
/// (default zeros): the pose `root_from_tip` and the Jacobian of the tip
/// origin.
pub fn inspect(urdf: &str, root: Option<&str>, tip: &str, q: Option<&[f64]>) -> Result<Inspection> {
    let chain = UrdfChain::from_str(urdf, root, tip)?;
    let zeros = vec![0.0; chain.dof()];
    let q = q.unwrap_or(&zeros);
    if q.len() != chain.dof() {
        return Err(Error::DimensionMismatch {
            what: format!("--q (joints {})", chain.joint_names().join(", ")),
            expected: chain.dof(),
            got: q.len(),
        });
    }
    let pose = chain.link_pose(q, chain.tip())?;
    let mut jac = Jacobian::zeros(chain.dof());
    chain.point_jacobian(q, chain.tip(), crate::spatial::Vec3::ZERO, &mut jac)?;
    let quat = pose.quat();
    let rows: Vec<Vec<f64>> = (0..6).map(|i| jac.row(i).to_vec()).collect();
    Ok(Inspection {
        root: chain.root_name().to_owned(),
        tip: chain.tip_name().to_owned(),
        joints: chain.joint_names().to_vec(),
        position: pose.translation.to_array(),
        quaternion_xyzw: [quat.x, quat.y, quat.z, quat.w],
        jacobian: rows,
    })
}
