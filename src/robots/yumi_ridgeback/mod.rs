//! ABB YuMi (IRB 14000) on a Clearpath Ridgeback: the committed URDF, the
//! whole-body model and its conventions.
//!
//! - `q = [q_l (7), q_r (7), q_m (3)]`; each arm in its serial order
//!   `joint_1, joint_2, joint_7, joint_3, joint_4, joint_5, joint_6` (ABB's
//!   axis 7 is physically the third joint).
//! - Base frame `{m}` = `base_link`, 0.026 m above the floor
//!   ([`BASE_HEIGHT`]), so `world_from_base = Pose::planar(x, y, yaw, 0.026)`.
//! - The YuMi's `yumi_body` is mounted at xyz (0.26, 0, 0.53) on `base_link`;
//!   the tool frames `yumi_tcp_l`, `yumi_tcp_r` are `yumi_link_7_*` · Tz(0.1212).
//! - Frames fixed on the base: `lidar_front` (0.3932, 0, 0.233) facing +x and
//!   `lidar_rear` (−0.3932, 0, 0.233) facing −x.
//! - Whole-body frames: `base_link`, `yumi_body`, `yumi_link_1_*` …
//!   `yumi_link_7_*`, `gripper_*_base`, `yumi_tcp_*`, `lidar_front`,
//!   `lidar_rear`. The gripper fingers (prismatic, off the tool chain) are in
//!   the URDF but not in the model: the grippers are not part of q.

mod controller;
mod sensors;
mod shapes;

pub use controller::{Controller, ControllerParams, CycleReport, Handles, POSTURE_GAIN};
pub use sensors::{
    FOREARM_SAFETY, LIDAR_BEAMS, LIDAR_MARGIN, LIDAR_PERIOD, LIDAR_RANGE, LIDAR_STEP, TOF_PERIOD, TOF_RANGE,
    WRIST_SAFETY, outline_distance, sensor_suite,
};
pub use shapes::{
    Bodies, CHASSIS_BOX, GRIPPER_CAPSULE, LINK_CAPSULES, PEDESTAL_BOX, TORSO_BOX, robot_shapes,
};

use std::ops::Range;

use crate::error::Result;
use crate::kinematics::{Base, FrameId, JointLimit, Model, ModelBuilder};
use crate::spatial::Pose;

/// The robot's URDF (no meshes; collision boxes for the chassis, pedestal
/// and torso).
pub const URDF: &str = include_str!("../yumi_ridgeback.urdf");

/// Name of the base frame `{m}`.
pub const BASE_LINK: &str = "base_link";
/// Name of the YuMi body frame (the arms' root).
pub const BODY: &str = "yumi_body";
/// Name of the left tool frame `{l}`.
pub const TCP_L: &str = "yumi_tcp_l";
/// Name of the right tool frame `{r}`.
pub const TCP_R: &str = "yumi_tcp_r";

/// Height of `base_link` above the floor `[m]`.
pub const BASE_HEIGHT: f64 = 0.026;

/// The base controller's speed limits in the base frame: forward `[m/s]`,
/// sideways `[m/s]`, yaw `[rad/s]`.
pub const BASE_VELOCITY_LIMITS: [f64; 3] = [1.1, 1.1, 2.0];

/// Conservative (soft) position limits `(lower, upper)` `[rad]` of one arm,
/// in chain order (joints 1, 2, 7, 3, 4, 5, 6), from a common
/// motion-planning setup; the URDF holds the hard limits.
pub const ARM_SOFT_LIMITS: [(f64, f64); 7] = [
    (-2.84, 2.84),
    (-2.4, 0.65),
    (-2.84, 2.84),
    (-2.0, 1.29),
    (-4.9, 4.9),
    (-1.43, 2.3),
    (-3.89, 3.89),
];

/// The left arm's entries of q (chain order).
pub const LEFT_ARM: Range<usize> = 0..7;
/// The right arm's entries of q (chain order).
pub const RIGHT_ARM: Range<usize> = 7..14;
/// The base's entries of q: `base_x, base_y, base_yaw`.
pub const BASE: Range<usize> = 14..17;

/// The joints of one arm in chain order, for `side` `"l"` or `"r"`.
fn arm_joints(side: &str) -> [String; 7] {
    [1, 2, 7, 3, 4, 5, 6].map(|k| format!("yumi_joint_{k}_{side}"))
}

/// The model: [`URDF`] on an omnidirectional base [`BASE_HEIGHT`] above
/// the floor, the grippers' fingers locked closed, q ordered
/// `[q_l (7), q_r (7), q_m (3)]`.
pub fn model() -> Result<Model> {
    let order: Vec<String> = arm_joints("l").into_iter().chain(arm_joints("r")).collect();
    ModelBuilder::from_urdf_str(URDF)?
        .base(Base::Planar { height: BASE_HEIGHT })
        .lock("gripper_l_joint", 0.0)
        .lock("gripper_r_joint", 0.0)
        .order(&order)
        .build()
}

/// The soft limits of every joint of `model` (built by [`model`]), in
/// `q` order: [`ARM_SOFT_LIMITS`] for each arm with the URDF's speed limits,
/// and the base's speeds [`BASE_VELOCITY_LIMITS`] (its positions unbounded).
pub fn soft_limits(model: &Model) -> Vec<JointLimit> {
    let mut limits = model.joint_limits();
    for (i, v) in BASE.zip(BASE_VELOCITY_LIMITS) {
        limits[i] = JointLimit::unbounded(v);
    }
    for range in [LEFT_ARM, RIGHT_ARM] {
        for (i, &(lower, upper)) in range.zip(ARM_SOFT_LIMITS.iter()) {
            limits[i].lower = lower;
            limits[i].upper = upper;
        }
    }
    limits
}

/// The frames the controller uses, resolved once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    /// `base_link` `{m}`.
    pub base: FrameId,
    /// `yumi_body`.
    pub body: FrameId,
    /// `yumi_tcp_l` `{l}`.
    pub tcp_l: FrameId,
    /// `yumi_tcp_r` `{r}`.
    pub tcp_r: FrameId,
    /// `yumi_link_1_l` … `yumi_link_7_l`.
    pub links_l: [FrameId; 7],
    /// `yumi_link_1_r` … `yumi_link_7_r`.
    pub links_r: [FrameId; 7],
    /// `gripper_l_base`.
    pub gripper_l: FrameId,
    /// `gripper_r_base`.
    pub gripper_r: FrameId,
    /// `lidar_front`.
    pub lidar_front: FrameId,
    /// `lidar_rear`.
    pub lidar_rear: FrameId,
}

impl Frames {
    /// Resolves the frames in `model` (built by [`model`]).
    pub fn resolve(model: &Model) -> Result<Frames> {
        let links = |side: &str| -> Result<[FrameId; 7]> {
            let mut ids = [model.base_frame(); 7];
            for (k, id) in ids.iter_mut().enumerate() {
                *id = model.frame(&format!("yumi_link_{}_{side}", k + 1))?;
            }
            Ok(ids)
        };
        Ok(Frames {
            base: model.frame(BASE_LINK)?,
            body: model.frame(BODY)?,
            tcp_l: model.frame(TCP_L)?,
            tcp_r: model.frame(TCP_R)?,
            links_l: links("l")?,
            links_r: links("r")?,
            gripper_l: model.frame("gripper_l_base")?,
            gripper_r: model.frame("gripper_r_base")?,
            lidar_front: model.frame("lidar_front")?,
            lidar_rear: model.frame("lidar_rear")?,
        })
    }
}

/// The tool poses of the home pose in `{w}` for a robot at configuration
/// `config`: both tool points 0.30 m in front of `yumi_body`, 0.25 m either
/// side of its centre plane and 0.20 m above its origin (clear of a 0.72 m
/// table top when the base stops 0.75 m from its edge), tool z axes
/// horizontal and facing each other (left along −y, right along +y of the
/// body), tool x axes pointing down.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] if `frames` are of another model.
pub fn home_tool_poses(config: &crate::kinematics::Configuration, frames: &Frames) -> Result<(Pose, Pose)> {
    let world_from_body = config.world_from(frames.body)?;
    let (left, right) = home_tool_poses_in_body();
    Ok((world_from_body * left, world_from_body * right))
}

/// The mount pose of `yumi_body` on `base_link`, `base_from_body`, in
/// `model` (built by [`model`]).
///
/// # Errors
/// [`crate::Error::UnknownFrame`] for a model without `yumi_body`,
/// [`crate::Error::InvalidParameter`] if joints move it.
pub fn base_from_body(model: &Model) -> Result<Pose> {
    model
        .fixed_in_base(model.frame(BODY)?)?
        .ok_or_else(|| crate::Error::InvalidParameter {
            name: BODY.into(),
            reason: "is not fixed on the base".into(),
        })
}

/// [`home_tool_poses`] in `yumi_body` coordinates: `(body_from_l, body_from_r)`.
pub fn home_tool_poses_in_body() -> (Pose, Pose) {
    use crate::spatial::{Mat3, Vec3};
    let down = Vec3::new(0.0, 0.0, -1.0);
    let left = Mat3::from_cols(down, Vec3::X, -Vec3::Y);
    let right = Mat3::from_cols(down, -Vec3::X, Vec3::Y);
    (
        Pose::new(left, Vec3::new(0.30, 0.25, 0.20)),
        Pose::new(right, Vec3::new(0.30, -0.25, 0.20)),
    )
}

/// The documented collision-free start ("home") pose of the arms `[rad]`,
/// left arm then right arm, each in chain order (joints 1, 2, 7, 3, 4, 5, 6).
///
/// Found by `examples/find_home_pose.rs`: the controller itself (joint
/// limits ≻ self-collision with a 0.06 m safety distance ≻ both tools' local
/// poses)
/// run from a bent-arm seed until it settled on [`home_tool_poses`]. At
/// this pose every self-collision pair that gets a row is at least 0.05 m
/// apart and every joint is inside its soft limits (checked by tests).
pub const HOME_Q: [[f64; 7]; 2] = [
    [-0.7852, -0.9521, 1.7916, 0.0713, -0.2472, 1.6236, -0.2678],
    [0.7690, -1.0155, -1.7329, 0.0775, 0.1893, 1.6033, 0.3213],
];

/// Number of joints of `q` outside the model's hard (URDF) position limits.
pub fn hard_limit_violations(model: &Model, q: &[f64]) -> usize {
    model
        .joint_limits()
        .iter()
        .zip(q)
        .filter(|(l, q)| **q < l.lower || **q > l.upper)
        .count()
}

/// The whole-body joint vector with the arms at [`HOME_Q`] and the base at
/// `(x, y, yaw)` `[m, m, rad]`.
pub fn home_q(model: &Model, base: [f64; 3]) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for (range, arm) in [(LEFT_ARM, HOME_Q[0]), (RIGHT_ARM, HOME_Q[1])] {
        for (j, v) in range.zip(arm) {
            q[j] = v;
        }
    }
    for (j, v) in BASE.zip(base) {
        q[j] = v;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{KinematicChain, UrdfChain};

    #[test]
    fn zero_configuration_wrists_match_the_facts_sheet() {
        for (tip, expect) in [
            ("yumi_link_7_r", [0.5645, 0.0015, 0.4184]),
            ("yumi_link_7_l", [0.5646, -0.0006, 0.4174]),
        ] {
            let chain = UrdfChain::from_str(URDF, Some(BODY), tip).unwrap();
            assert_eq!(chain.dof(), 7);
            let p = chain.link_pose(&[0.0; 7], chain.tip()).unwrap().translation;
            for (a, b) in p.to_array().iter().zip(expect) {
                assert!((a - b).abs() < 1e-4, "{tip}: {p:?} vs {expect:?}");
            }
        }
    }

    #[test]
    fn the_model_has_seventeen_joints_and_the_named_frames() {
        let model = model().unwrap();
        assert_eq!((model.nq(), model.nv()), (17, 17));
        assert_eq!(model.base_columns(), BASE);
        assert_eq!(model.joint_names()[2], "yumi_joint_7_l");
        assert_eq!(model.joint_names()[9], "yumi_joint_7_r");
        assert_eq!(&model.joint_names()[14..], ["base_x", "base_y", "base_yaw"]);
        let frames = Frames::resolve(&model).unwrap();
        assert_eq!(
            model.moving_columns(frames.tcp_r).unwrap(),
            RIGHT_ARM.collect::<Vec<_>>()
        );
        assert_eq!(model.moving_columns(frames.links_l[3]).unwrap(), [0, 1, 2, 3]);
        assert!(model.moving_columns(frames.lidar_rear).unwrap().is_empty());
        assert_eq!(
            model.fixed_in_base(frames.body).unwrap(),
            Some(base_from_body(&model).unwrap())
        );
        let soft = soft_limits(&model);
        let v: Vec<f64> = soft[14..].iter().map(|l| l.velocity).collect();
        assert_eq!(v, BASE_VELOCITY_LIMITS);
        assert_eq!((soft[8].lower, soft[8].upper), (-2.4, 0.65));
        assert!(soft[14].lower.is_infinite());
    }
}
