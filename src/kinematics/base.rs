//! The planar omnidirectional mobile base.

use crate::error::{Error, Result};
use crate::kinematics::Jacobian;
use crate::kinematics::chain::{JointLimit, KinematicChain, LinkId, check_out, check_point, check_q};
use crate::spatial::{Pose, Vec3};

/// An omnidirectional base moving in the floor plane, as a chain of three
/// joints: `q_m = (x [m], y [m], yaw [rad])` — prismatic along the world x
/// axis, prismatic along the world y axis, revolute about the world z axis.
///
/// Its root is the world frame `{w}` (named `"world"`, floor at z = 0) and
/// its one moving link is the base frame `{m}`, at
/// `world_from_base = Pose::planar(x, y, yaw, z_offset)`.
///
/// Position limits are infinite; the velocity limits are those of the
/// base's controller and hold in the base's own frame (forward, left, yaw):
/// they are reported per joint but a controller must rotate them.
#[derive(Clone, Debug)]
pub struct PlanarBase {
    link_names: [String; 2],
    joint_names: Vec<String>,
    joint_limits: Vec<JointLimit>,
    z_offset: f64,
}

impl PlanarBase {
    /// Name of the root frame `{w}`.
    pub const WORLD: &'static str = "world";

    /// A base whose frame is called `base_link`, `z_offset` `[m]` above the
    /// floor, with speed limits `velocity_limits` = (forward `[m/s]`,
    /// sideways `[m/s]`, yaw `[rad/s]`), each positive (`+∞` allowed).
    pub fn new(base_link: impl Into<String>, z_offset: f64, velocity_limits: [f64; 3]) -> Result<Self> {
        let base_link = base_link.into();
        if base_link == Self::WORLD || base_link.is_empty() {
            return Err(Error::InvalidParameter {
                name: "base_link".into(),
                reason: format!("`{base_link}` cannot name the base frame"),
            });
        }
        if !z_offset.is_finite() {
            return Err(Error::NonFinite {
                what: "base z offset".into(),
            });
        }
        if velocity_limits.iter().any(|v| v.is_nan() || *v <= 0.0) {
            return Err(Error::InvalidParameter {
                name: "velocity_limits".into(),
                reason: format!("must be positive, got {velocity_limits:?}"),
            });
        }
        Ok(PlanarBase {
            link_names: [Self::WORLD.to_owned(), base_link],
            joint_names: ["base_x", "base_y", "base_yaw"].map(String::from).to_vec(),
            joint_limits: velocity_limits.map(JointLimit::unbounded).to_vec(),
            z_offset,
        })
    }

    /// Height of the base frame above the floor `[m]`.
    pub fn z_offset(&self) -> f64 {
        self.z_offset
    }

    /// Name of the base frame.
    pub fn base_name(&self) -> &str {
        &self.link_names[1]
    }

    /// The base link.
    pub fn base_link(&self) -> LinkId {
        LinkId(1)
    }

    /// `world_from_base` for `q_m = (x, y, yaw)`, without checks.
    pub(crate) fn world_from_base_unchecked(&self, q: &[f64]) -> Pose {
        Pose::planar(q[0], q[1], q[2], self.z_offset)
    }

    /// `world_from_base` for `q_m = (x, y, yaw)`.
    pub fn world_from_base(&self, q: &[f64]) -> Result<Pose> {
        check_q(q, 3)?;
        Ok(self.world_from_base_unchecked(q))
    }

    /// The three base columns `(v, ω)` for a point `p_world` `[m]` when the
    /// base frame's origin is at `base_origin` `[m]` (both in {w}).
    pub(crate) fn columns(base_origin: Vec3, p_world: Vec3) -> [(Vec3, Vec3); 3] {
        [
            (Vec3::X, Vec3::ZERO),
            (Vec3::Y, Vec3::ZERO),
            (Vec3::Z.cross(p_world - base_origin), Vec3::Z),
        ]
    }
}

impl KinematicChain for PlanarBase {
    fn dof(&self) -> usize {
        3
    }

    fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.joint_limits
    }

    fn link_names(&self) -> Vec<&str> {
        self.link_names.iter().map(String::as_str).collect()
    }

    fn root_name(&self) -> &str {
        Self::WORLD
    }

    fn link_pose(&self, q: &[f64], link: LinkId) -> Result<Pose> {
        check_q(q, 3)?;
        match link.0 {
            0 => Ok(Pose::IDENTITY),
            1 => Ok(self.world_from_base_unchecked(q)),
            i => Err(out_of_range(i)),
        }
    }

    fn point_jacobian(&self, q: &[f64], link: LinkId, point_in_link: Vec3, out: &mut Jacobian) -> Result<()> {
        check_out(out, 3)?;
        check_point(point_in_link)?;
        let world_from_link = self.link_pose(q, link)?;
        out.fill_zero();
        if link.0 == 1 {
            let p = world_from_link.transform_point(point_in_link);
            for (j, (v, w)) in Self::columns(world_from_link.translation, p)
                .into_iter()
                .enumerate()
            {
                out.set_column(j, v, w);
            }
        }
        Ok(())
    }
}

fn out_of_range(i: usize) -> Error {
    Error::InvalidParameter {
        name: "link".into(),
        reason: format!("link id {i} out of range (2 links)"),
    }
}
