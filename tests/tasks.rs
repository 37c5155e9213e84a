//! The posture and centre-of-mass tasks on their own, on small trees that
//! are not the example robot.

mod common;

use common::{BRANCHING, SKEWED};
use taskstack::Error;
use taskstack::kinematics::{Base, Model};
use taskstack::spatial::Vec3;
use taskstack::stack::{Task, TaskRows};
use taskstack::tasks::{ComTask, PostureTask};

/// The rows a task writes at `config`: (Jacobian rows, error, feed-forward).
fn rows<T: Task<taskstack::kinematics::Configuration>>(
    task: &mut T,
    config: &taskstack::kinematics::Configuration,
) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let (n, dim) = (config.nv(), task.dim(config));
    let (mut j, mut e, mut f) = (vec![0.0; n * dim], vec![0.0; dim], vec![0.0; dim]);
    let mut out = TaskRows::new(n, &mut j, &mut e, &mut f).unwrap();
    task.evaluate(config, &mut out).unwrap();
    (j.chunks(n).map(<[f64]>::to_vec).collect(), e, f)
}

#[test]
fn posture_rows_select_each_variable_and_wrap_angles() {
    let model = Model::from_urdf_str(SKEWED, Base::Planar { height: 0.0 }).unwrap();
    // slide, spin (continuous), bend, wrist, base_x, base_y, base_yaw.
    assert_eq!(model.nq(), 7);
    let target = [0.1, 3.0, -0.5, 0.2, 1.0, -2.0, 3.0];
    let mut task = PostureTask::new(&model, &target).unwrap();
    let q = [0.3, -3.0, 0.5, 0.2, 0.0, 0.0, -3.0];
    let config = model.configure(&q).unwrap();
    let (j, e, f) = rows(&mut task, &config);
    assert_eq!(j.len(), 7);
    for (k, row) in j.iter().enumerate() {
        let expect: Vec<f64> = (0..7).map(|c| if c == k { 1.0 } else { 0.0 }).collect();
        assert_eq!(row, &expect);
    }
    let tau = std::f64::consts::TAU;
    // The continuous joint and the yaw go the short way round (6 − 2π);
    // the bounded joints and x, y do not wrap.
    let expect = [-0.2, 6.0 - tau, -1.0, 0.0, 1.0, -2.0, 6.0 - tau];
    for (a, b) in e.iter().zip(expect) {
        assert!((a - b).abs() < 1e-12, "{e:?} vs {expect:?}");
    }
    assert!(f.iter().all(|v| *v == 0.0));
}

#[test]
fn posture_of_named_joints_and_its_errors() {
    let model = Model::from_urdf_str(BRANCHING, Base::FIXED).unwrap();
    let elbow = model.joint("r_elbow").unwrap();
    let wrist = model.joint("l_wrist").unwrap();
    let mut task = PostureTask::joints(&model, &[elbow, wrist], &[0.5, 0.05]).unwrap();
    assert_eq!(task.columns(), [5, 2]);
    let config = model.configure(&model.neutral()).unwrap();
    let (j, e, _) = rows(&mut task, &config);
    assert_eq!(j[0][5], 1.0);
    assert_eq!(j[1][2], 1.0);
    assert_eq!(j[0].iter().sum::<f64>() + j[1].iter().sum::<f64>(), 2.0);
    assert!((e[0] - 0.5).abs() < 1e-12 && (e[1] - 0.0).abs() < 1e-12, "{e:?}");
    // A mimic joint is no variable; twice the same joint is refused.
    assert!(matches!(
        model.joint("l_finger_b_joint"),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(PostureTask::joints(&model, &[elbow, elbow], &[0.0, 0.0]).is_err());
    assert!(PostureTask::joints(&model, &[elbow], &[0.0, 0.0]).is_err());
    assert!(task.set_target(&[f64::NAN, 0.0]).is_err());
    assert!(PostureTask::new(&model, &[0.0; 3]).is_err());
    // Another model's ids and configurations are errors.
    let other = Model::from_urdf_str(BRANCHING, Base::FIXED).unwrap();
    let foreign = other.joint("r_elbow").unwrap();
    assert!(PostureTask::joints(&model, &[foreign], &[0.0]).is_err());
    let other_config = other.configure(&other.neutral()).unwrap();
    assert!(task.error(&other_config).is_err());
}

/// A three-link toy whose centre of mass is known in closed form.
const MASSES: &str = r#"<robot name="masses">
  <link name="base"><inertial><origin xyz="0 0 0.1"/><mass value="2"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0 0 0"/><mass value="1"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>"#;

#[test]
fn the_centre_of_mass_and_its_rows_match_the_closed_form() {
    let model = Model::from_urdf_str(MASSES, Base::Planar { height: 0.0 }).unwrap();
    assert_eq!(model.total_mass(), 4.0);
    let (t, x, y, yaw) = (0.7, 0.3, -0.2, 0.4);
    let config = model.configure(&[t, x, y, yaw]).unwrap();
    // Base 2 kg at (x, y, 0.1); the arm's 1 kg at 0.5 and the tip's 1 kg at
    // 1.0 along the arm, 0.2 m up, turned by yaw + t: 1.5/4 of the way out.
    let a = yaw + t;
    let r = 1.5 / 4.0;
    let expect = Vec3::new(x + r * a.cos(), y + r * a.sin(), (2.0 * 0.1 + 0.2 + 0.2) / 4.0);
    let c = config.com().unwrap();
    assert!((c - expect).norm() < 1e-12, "{c:?} vs {expect:?}");
    let target = Vec3::new(0.0, 0.0, 1.0);
    let mut task = ComTask::new(target)
        .unwrap()
        .with_axes([true, true, false])
        .unwrap();
    let (j, e, _) = rows(&mut task, &config);
    assert_eq!(j.len(), 2);
    // ċ = r ω ẑ × (cos a, sin a) + (ẋ, ẏ), with ω = ṫ + ψ̇.
    let expect_rows = [
        [-r * a.sin(), 1.0, 0.0, -r * a.sin()],
        [r * a.cos(), 0.0, 1.0, r * a.cos()],
    ];
    for (row, want) in j.iter().zip(expect_rows) {
        for (a, b) in row.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{row:?} vs {want:?}");
        }
    }
    assert!((e[0] - (target.x - c.x)).abs() < 1e-12 && (e[1] - (target.y - c.y)).abs() < 1e-12);
    assert!(ComTask::new(Vec3::new(f64::NAN, 0.0, 0.0)).is_err());
    assert!(ComTask::new(target).unwrap().with_axes([false; 3]).is_err());
    // A model without masses has no centre of mass: an error, not a NaN.
    let massless = Model::from_urdf_str(SKEWED, Base::FIXED).unwrap();
    let config = massless.configure(&massless.neutral()).unwrap();
    assert!(config.com().is_err());
}
