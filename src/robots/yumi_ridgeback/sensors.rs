//! The YuMi-on-Ridgeback's distance sensors.
//!
//! The paper does not publish its sensor poses; this layout covers the
//! forearm and the wrist all round:
//! - `f1…f4` on each arm's forearm (`yumi_link_5_*`), on its capsule's
//!   surface at 60 % of its axis from the elbow end ([`FOREARM_RING`]),
//!   looking outward at 90° steps around the axis; safety distance 0.15 m;
//! - `f5…f8` on each wrist (`yumi_link_7_*`), around the gripper capsule's
//!   axis at its middle, looking outward likewise; safety distance 0.10 m;
//! - all time-of-flight, 0.5 m range (the paper's figures saturate there),
//!   40 ms period;
//! - two lidars on the base's centre line, `lidar_front` facing +x and
//!   `lidar_rear` facing −x: 270° at 0.25° (1,081 beams each), 10 m, 25 ms;
//!   each beam's safety distance is the distance from the lidar to the
//!   chassis outline along the beam plus [`LIDAR_MARGIN`].
//!
//! The two rings bracket the wrist link (`yumi_link_6_*`, which carries no
//! sensor and is the widest body of the wrist: radius 0.059 m against the
//! forearm's 0.053 m and the gripper's 0.0445 m). A 12.5° cone widens by
//! only 2.2 cm per 10 cm of range, so a ring sees beside a link only in a
//! thin slice around its own plane. The gripper ring's plane lies 5–17 cm
//! in front of the wrist link's capsule along the tool axis (for every
//! joint angle). With the forearm ring near the elbow end (0.05, as
//! before), the wrist link's capsule lay −1…+15 cm ahead of its plane over
//! joint 5's range, and a person standing beside the wrist link touched it
//! while every sensor read more than its safety distance (the safety
//! campaign's seed 19: the contact point 12.8 cm ahead of the forearm
//! ring's plane and 13.8 cm behind the gripper ring's). At 0.6 the ring is
//! 4.5 cm nearer the wrist and the wrist link's capsule lies −5…+11 cm
//! ahead of its plane. With horizontal approaches of a person (a 0.25 m
//! capsule) to 2 cm of a body, at 30 arm poses of a campaign run, some
//! sensor reads the person inside its safety distance for 165 of 169
//! approaches to the wrist link (151 with the ring near the elbow), 28 of 61
//! to the elbow (`yumi_link_4_*`; 42 before), and all of those to the
//! forearm and gripper. Nearer the wrist still (0.95) covers the wrist link
//! no better (167 of 169), and in the head-on sweep a person walking at the
//! right arm at 1.4 m/s then reaches the chassis, and one walking at the
//! base with the plain dampers reaches the left gripper at 0.4 m/s.
//!
//! Over joint 4's and joint 5's soft ranges (13 × 13 angles, the other
//! joints at home) a forearm sensor is inside a neighbour link's capsule,
//! or has one in its cone within 0.15 m, in 299 of the 676 sensor poses at
//! 0.6 against 494 at 0.05, where `f3` and `f4` were so at every angle. At
//! 0.6 `f1` faces the wrist link and sits inside its capsule at every angle
//! (the simulation and the self-measurement filter let a sensor look out
//! through a body it sits in).

use crate::error::Result;
use crate::kinematics::{FrameId, Model};
use crate::sensors::SensorSuite;
use crate::spatial::{Mat3, Pose, Vec3};

use super::Frames;
use super::shapes::{CHASSIS_BOX, GRIPPER_CAPSULE, LINK_CAPSULES};

/// Where the forearm ring sits along the forearm capsule's axis, from its
/// elbow end (0) to its wrist end (1): nearer the wrist, so that the wrist
/// link (which carries no sensor) is not blind (see the module docs).
pub const FOREARM_RING: f64 = 0.6;
/// Time-of-flight range `[m]`.
pub const TOF_RANGE: f64 = 0.5;
/// Time-of-flight update period `[s]`.
pub const TOF_PERIOD: f64 = 0.040;
/// Forearm sensors' safety distance `[m]`.
pub const FOREARM_SAFETY: f64 = 0.15;
/// Wrist sensors' safety distance `[m]`.
pub const WRIST_SAFETY: f64 = 0.10;
/// Lidar beams per scan.
pub const LIDAR_BEAMS: usize = 1081;
/// Lidar angular step `[rad]` (0.25°).
pub const LIDAR_STEP: f64 = 0.25 * std::f64::consts::PI / 180.0;
/// Lidar range `[m]`.
pub const LIDAR_RANGE: f64 = 10.0;
/// Lidar update period `[s]`.
pub const LIDAR_PERIOD: f64 = 0.025;
/// Margin added to the chassis outline distance for each lidar beam `[m]`.
pub const LIDAR_MARGIN: f64 = 0.20;

/// A rotation whose z axis is `z` (unit).
fn looking_along(z: Vec3) -> Mat3 {
    let helper = if z.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let x = helper.cross(z).try_normalize().expect("z is a unit vector");
    Mat3::from_cols(x, z.cross(x), z)
}

/// Four outward poses on a capsule's surface at the point `p1 + t (p0 − p1)`
/// of its axis.
fn ring((p0, p1, r): ([f64; 3], [f64; 3], f64), t: f64) -> [Pose; 4] {
    let (p0, p1) = (Vec3::from_array(p0), Vec3::from_array(p1));
    let axis = (p1 - p0).try_normalize().unwrap_or(Vec3::Z);
    let basis = looking_along(axis);
    let (u, w) = (basis.col(0), basis.col(1));
    let mid = p1 + (p0 - p1) * t;
    [u, w, -u, -w].map(|d| Pose::new(looking_along(d), mid + d * r))
}

/// Distance from `origin` (inside the chassis footprint) to the footprint's
/// edge along the horizontal unit `direction`, both in `base_link` `[m]`.
pub fn outline_distance(origin: Vec3, direction: Vec3) -> f64 {
    let (min, max) = CHASSIS_BOX;
    let mut t = f64::INFINITY;
    for (o, d, lo, hi) in [
        (origin.x, direction.x, min[0], max[0]),
        (origin.y, direction.y, min[1], max[1]),
    ] {
        if d > 1e-12 {
            t = t.min((hi - o) / d);
        } else if d < -1e-12 {
            t = t.min((lo - o) / d);
        }
    }
    t.max(0.0)
}

/// The sensor suite: 8 time-of-flight sensors per arm (left arm first,
/// `f1_l…f8_l`, then `f1_r…f8_r`) and the two lidars.
pub fn sensor_suite(model: &Model) -> Result<SensorSuite> {
    let frames = Frames::resolve(model)?;
    let mut suite = SensorSuite::new();
    for (side, links) in [("l", frames.links_l), ("r", frames.links_r)] {
        let mounts: [(FrameId, [Pose; 4], f64); 2] = [
            (links[4], ring(LINK_CAPSULES[4], FOREARM_RING), FOREARM_SAFETY),
            (links[6], ring(GRIPPER_CAPSULE, 0.5), WRIST_SAFETY),
        ];
        let mut k = 1;
        for (frame, poses, safety) in mounts {
            for pose in poses {
                suite.add_time_of_flight(
                    format!("f{k}_{side}"),
                    frame,
                    pose,
                    TOF_RANGE,
                    safety,
                    TOF_PERIOD,
                )?;
                k += 1;
            }
        }
    }
    let half_fov = 135f64.to_radians();
    let rest = model.configure(&vec![0.0; model.nq()])?;
    for (name, frame) in [
        ("lidar_front", frames.lidar_front),
        ("lidar_rear", frames.lidar_rear),
    ] {
        let base_from_lidar = rest.base_from(frame)?;
        let lidar_in_base = |origin: Vec3, dir: Vec3| {
            let o = base_from_lidar.transform_point(origin);
            let d = base_from_lidar.transform_vector(dir);
            outline_distance(o, d)
        };
        suite.add_lidar(
            name,
            frame,
            Pose::IDENTITY,
            -half_fov,
            LIDAR_STEP,
            LIDAR_BEAMS,
            LIDAR_RANGE,
            LIDAR_PERIOD,
            lidar_in_base,
            LIDAR_MARGIN,
        )?;
    }
    Ok(suite)
}
