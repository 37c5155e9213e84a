//! Uses the core of taskstack without the `sim` feature: a two-joint arm
//! from a URDF string, a pose task on its tip inside joint limits, solved by
//! the stack; and the YuMi model, which is core too.

use taskstack::constraints::JointLimits;
use taskstack::kinematics::{Base, Configuration, Model};
use taskstack::reference::ReferenceGenerator;
use taskstack::robots::yumi_ridgeback;
use taskstack::spatial::{Pose, Vec3};
use taskstack::stack::{SolveOptions, Stack};
use taskstack::tasks::PoseTask;

const ARM: &str = r#"<robot name="arm">
  <link name="base"/><link name="upper"/><link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0.3 0 0"/>
    <parent link="upper"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/>
  </joint>
</robot>"#;

fn main() -> taskstack::Result<()> {
    let model = Model::from_urdf_str(ARM, Base::Fixed(Pose::IDENTITY))?;
    let tip = model.frame("tip")?;
    let config = model.configure(&[0.3, 0.4])?;
    let mut stack: Stack<Configuration> = Stack::new(model.nv())?;
    let limits = stack.add_level("joint limits");
    stack.add_constraint(limits, "limits", JointLimits::from_model(&model, 0.01)?)?;
    let task = stack.add_level("task");
    let target = Pose::from_translation(Vec3::new(0.2, 0.2, 0.0));
    stack.add_task(task, "tip", PoseTask::global(tip, target), 1.0)?;
    let solution = stack.solve(&config, &SolveOptions::default())?;
    assert!(solution.qdot.iter().all(|v| v.is_finite()));
    let _ = ReferenceGenerator::new(target, Default::default())?;
    let yumi = yumi_ridgeback::model()?;
    println!("core only: q̇ = {:?}; the YuMi has {} velocities", solution.qdot, yumi.nv());
    Ok(())
}
