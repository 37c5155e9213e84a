//! Fixtures and finite-difference helpers shared by the integration tests.
#![allow(dead_code)]

use taskstack::kinematics::Jacobian;
use taskstack::spatial::{Mat3, Pose, Quat, Vec3};

/// A serial chain with prismatic, continuous and revolute joints, skewed
/// non-unit axes, rotated origins, a fixed joint inside the chain and a
/// tool frame fixed on the last link.
pub const SKEWED: &str = r#"<?xml version="1.0"?>
<robot name="skewed">
  <link name="root"/>
  <link name="slider"/>
  <link name="spinner"/>
  <link name="bracket"/>
  <link name="elbow"/>
  <link name="hand"/>
  <link name="tool"/>
  <joint name="slide" type="prismatic">
    <origin xyz="0.1 -0.2 0.05" rpy="0.3 -0.2 0.7"/>
    <parent link="root"/><child link="slider"/>
    <axis xyz="1 2 -0.5"/>
    <limit lower="-0.3" upper="0.4" effort="10" velocity="0.5"/>
  </joint>
  <joint name="spin" type="continuous">
    <origin xyz="0.0 0.15 0.2" rpy="-0.4 0.9 0.1"/>
    <parent link="slider"/><child link="spinner"/>
    <axis xyz="0 0 3"/>
  </joint>
  <joint name="mount" type="fixed">
    <origin xyz="0.07 0.02 -0.03" rpy="1.1 0.2 -0.6"/>
    <parent link="spinner"/><child link="bracket"/>
  </joint>
  <joint name="bend" type="revolute">
    <origin xyz="0.3 0.01 0.02" rpy="0 1.5707963 0.2"/>
    <parent link="bracket"/><child link="elbow"/>
    <axis xyz="0.3 -1 0.2"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="wrist" type="revolute">
    <origin xyz="0.25 -0.04 0.11" rpy="0.5 0.5 0.5"/>
    <parent link="elbow"/><child link="hand"/>
    <axis xyz="-1 1 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0.3 0"/>
    <parent link="hand"/><child link="tool"/>
  </joint>
</robot>
"#;

/// A branching tree with `package://` meshes: a torso with two arms, a
/// camera fixed on the torso, a sensor fixed on the left forearm and a
/// mimic finger off the chain.
pub const BRANCHING: &str = r#"<?xml version="1.0"?>
<robot name="branching">
  <link name="torso">
    <visual><geometry><mesh filename="package://nowhere/meshes/torso.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://nowhere/meshes/torso.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <link name="camera"/>
  <link name="l_upper"><visual><geometry><mesh filename="package://nowhere/meshes/upper.dae"/></geometry></visual></link>
  <link name="l_fore"/>
  <link name="l_sensor"/>
  <link name="l_hand"/>
  <link name="l_finger_a"/>
  <link name="l_finger_b"/>
  <link name="r_upper"/>
  <link name="r_fore"/>
  <joint name="camera_joint" type="fixed">
    <origin xyz="0.1 0 0.5" rpy="0 0.4 0"/>
    <parent link="torso"/><child link="camera"/>
  </joint>
  <joint name="l_shoulder" type="revolute">
    <origin xyz="0 0.2 0.4" rpy="-0.5 0 0"/>
    <parent link="torso"/><child link="l_upper"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="l_elbow" type="revolute">
    <origin xyz="0.3 0 0" rpy="0 0 0.3"/>
    <parent link="l_upper"/><child link="l_fore"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="l_sensor_joint" type="fixed">
    <origin xyz="0.1 0.03 0" rpy="1.5707963 0 0"/>
    <parent link="l_fore"/><child link="l_sensor"/>
  </joint>
  <joint name="l_wrist" type="prismatic">
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <parent link="l_fore"/><child link="l_hand"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="0.2"/>
  </joint>
  <joint name="l_finger_a_joint" type="prismatic">
    <origin xyz="0.05 0.01 0"/>
    <parent link="l_hand"/><child link="l_finger_a"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.02" effort="1" velocity="0.1"/>
  </joint>
  <joint name="l_finger_b_joint" type="prismatic">
    <origin xyz="0.05 -0.01 0"/>
    <parent link="l_hand"/><child link="l_finger_b"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.02" effort="1" velocity="0.1"/>
    <mimic joint="l_finger_a_joint"/>
  </joint>
  <joint name="r_shoulder" type="revolute">
    <origin xyz="0 -0.2 0.4" rpy="0.5 0 0"/>
    <parent link="torso"/><child link="r_upper"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="r_elbow" type="continuous">
    <origin xyz="0.3 0 0"/>
    <parent link="r_upper"/><child link="r_fore"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
"#;

/// Seeded draws for the tests, on the crate's generator
/// ([`taskstack::rng::Rng`], SplitMix64).
pub struct Rng(taskstack::rng::Rng);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(taskstack::rng::Rng::new(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.range(lo, hi)
    }
    pub fn vec3(&mut self, r: f64) -> Vec3 {
        Vec3::new(self.uniform(-r, r), self.uniform(-r, r), self.uniform(-r, r))
    }
    pub fn vector(&mut self, n: usize, r: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-r, r)).collect()
    }
}

/// The rotation vector `[rad]` of a rotation matrix (its logarithm).
pub fn rotation_vector(r: &Mat3) -> Vec3 {
    let q: Quat = r.to_quat();
    let s = q.vector().norm();
    if s < 1e-300 {
        return Vec3::ZERO;
    }
    q.vector() * (2.0 * s.atan2(q.w) / s)
}

/// Central differences of `pose(q)` at a point `point` fixed in the moving
/// frame: a 6×n Jacobian with the point's velocity and the frame's angular
/// velocity (from `log(R(q + h e_j) R(q − h e_j)ᵀ) / 2h`), in the axes poses
/// are given in.
pub fn finite_difference(q: &[f64], point: Vec3, mut pose: impl FnMut(&[f64]) -> Pose) -> Jacobian {
    let h = 1e-6;
    let mut out = Jacobian::zeros(q.len());
    let mut qp = q.to_vec();
    for j in 0..q.len() {
        qp[j] = q[j] + h;
        let plus = pose(&qp);
        qp[j] = q[j] - h;
        let minus = pose(&qp);
        qp[j] = q[j];
        let v = (plus.transform_point(point) - minus.transform_point(point)) * (0.5 / h);
        let w = rotation_vector(&(plus.rotation * minus.rotation.transpose())) * (0.5 / h);
        out.set_column(j, v, w);
    }
    out
}

/// Asserts that two Jacobians agree to `1e-6` relative (to the larger
/// entry of the matrix, at least 1).
pub fn assert_jacobians_close(analytic: &Jacobian, numeric: &Jacobian, context: &str) {
    assert_eq!(analytic.cols(), numeric.cols(), "{context}: widths differ");
    let scale = analytic.as_slice().iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for i in 0..6 {
        for j in 0..analytic.cols() {
            let (a, n) = (analytic.get(i, j), numeric.get(i, j));
            assert!(
                (a - n).abs() <= 1e-6 * scale,
                "{context}: entry ({i}, {j}) analytic {a} vs finite difference {n}"
            );
        }
    }
}

/// The YuMi on its base: a configuration at rest, and proximity dampers over
/// its sensors (the lidars see through the chassis; the previous command
/// zero).
pub struct YumiDampers(pub taskstack::kinematics::Model);

impl YumiDampers {
    pub fn new() -> Self {
        YumiDampers(taskstack::robots::yumi_ridgeback::model().expect("the YuMi model builds"))
    }
    pub fn at_home(&self) -> taskstack::kinematics::Configuration {
        let q = taskstack::robots::yumi_ridgeback::home_q(&self.0, [0.0; 3]);
        self.0.configure(&q).expect("the home configuration")
    }
    pub fn dampers(&self, gain: f64) -> taskstack::constraints::ProximityConstraint {
        use taskstack::robots::yumi_ridgeback as yumi;
        let suite = yumi::sensor_suite(&self.0).unwrap();
        let (shapes, bodies) = yumi::robot_shapes(&self.0).unwrap();
        let limits = taskstack::constraints::JointLimits::new(yumi::soft_limits(&self.0), 0.5)
            .unwrap()
            .with_planar_base(self.0.base_columns(), yumi::BASE_VELOCITY_LIMITS)
            .unwrap();
        let mut d =
            taskstack::constraints::ProximityConstraint::new(suite, shapes, gain, limits.velocity_box())
                .unwrap();
        d.set_transparent(taskstack::sensors::SensorKind::Lidar, &[bodies.chassis]);
        d.set_velocity(&vec![0.0; self.0.dof()]).unwrap();
        d
    }
}
