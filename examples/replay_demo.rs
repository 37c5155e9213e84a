//! A replay of a robot that is not the YuMi: a rover with a two-joint arm
//! and a front lidar drives past a table while a person crosses its path;
//! its joints follow a scripted motion (no controller), the lidar and a
//! tool sensor read the simulated world.
//!
//! ```text
//! cargo run --release --example replay_demo -- [--out DIR]
//! ```
//!
//! Writes `replay.html` and `map.svg` into `DIR` (default
//! `target/replay_demo/`).

use std::path::PathBuf;
use std::process::ExitCode;

use taskstack::constraints::RobotShapes;
use taskstack::geometry::Cuboid;
use taskstack::kinematics::{Base, Model};
use taskstack::replay::{PointKind, Recorder, TrackKind, link_capsules};
use taskstack::sensors::SensorSuite;
use taskstack::sim::{Obstacle, Person, SensorNoise, SensorSim, Walk, World};
use taskstack::spatial::{Pose, Vec3};

/// The rover: a chassis box, an upper arm with a cylinder, a bare forearm
/// (drawn as a capsule between its joint origins), a tool and a lidar.
const ROVER: &str = r#"<?xml version="1.0"?>
<robot name="rover">
  <link name="chassis">
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.7 0.5 0.3"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.045" length="0.4"/></geometry></collision>
  </link>
  <link name="forearm"/>
  <link name="tool"/>
  <link name="lidar"/>
  <joint name="turret" type="continuous">
    <parent link="chassis"/><child link="upper"/><origin xyz="0.1 0 0.3"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="forearm"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="forearm"/><child link="tool"/><origin xyz="0.4 0 0"/>
  </joint>
  <joint name="lidar_mount" type="fixed">
    <parent link="chassis"/><child link="lidar"/><origin xyz="0.36 0 0.2"/>
  </joint>
</robot>"#;

const DURATION: f64 = 20.0;
const DT: f64 = 0.01;
const FRAME: f64 = 0.04;

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("target/replay_demo");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            other => return Err(format!("unknown argument `{other}` (try --out DIR)").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let model = Model::from_urdf_str(ROVER, Base::Planar { height: 0.0 })?;
    let shapes = link_capsules(&model, &RobotShapes::from_model(&model)?, 0.035)?;
    let mut suite = SensorSuite::new();
    let lidar = model.frame("lidar")?;
    let tool = model.frame("tool")?;
    suite.add_lidar(
        "lidar",
        lidar,
        Pose::IDENTITY,
        -2.0,
        0.01,
        401,
        6.0,
        0.025,
        |_, _| 0.0,
        0.4,
    )?;
    suite.add_time_of_flight(
        "tool_tof",
        tool,
        Pose::from_xyz_rpy([0.0; 3], [0.0, std::f64::consts::FRAC_PI_2, 0.0]),
        0.5,
        0.1,
        0.01,
    )?;

    let mut world = World::new();
    let table = Cuboid::new(
        Pose::from_translation(Vec3::new(2.5, 0.9, 0.36)),
        Vec3::new(0.5, 0.35, 0.36),
    )?;
    world.add_box("table", table);
    let shelf = Cuboid::new(
        Pose::from_translation(Vec3::new(4.2, -1.0, 0.9)),
        Vec3::new(0.2, 0.6, 0.9),
    )?;
    world.add_box("shelf", shelf);
    let person = world.add_person(
        "person",
        Person::new(Walk::new(vec![[3.2, 3.0], [3.2, -3.0]], vec![0.9])?),
    );
    // The lidar does not see the chassis it sits on.
    let mut sensing = SensorSim::new(&suite, vec![shapes.find("chassis")?], SensorNoise::default())?;

    let (turret, elbow) = (
        model.joint_index(model.joint("turret")?)?,
        model.joint_index(model.joint("elbow")?)?,
    );
    let n = model.joint_count();
    let mut recorder = Recorder::new("rover (replay demo)");
    let mut t = 0.0;
    while t <= DURATION + 1e-9 {
        if t >= 4.0 && !world.person(person).started() {
            world.person_mut(person).start();
        }
        let s = t / DURATION;
        let mut q = model.neutral();
        q[turret] = 1.2 * (0.6 * t).sin();
        q[elbow] = -0.3 + 0.6 * (1.1 * t).sin();
        q[n] = 4.0 * s;
        q[n + 1] = 0.6 * (std::f64::consts::TAU * s).sin();
        q[n + 2] = 0.5 * (std::f64::consts::TAU * s).cos() - 0.5;
        let config = model.configure(&q)?;
        let readings = sensing.sense(t, &config, &shapes, &world).clone();
        if recorder.due(t, FRAME) {
            recorder.start_frame(t)?;
            recorder.robot(&config, &shapes)?;
            for (obstacle, shape) in world.obstacles() {
                let kind = match obstacle {
                    Obstacle::Person(_) => TrackKind::Person,
                    Obstacle::Object(_) => TrackKind::Object,
                    Obstacle::Box(_) => TrackKind::Furniture,
                };
                recorder.shape(world.name(obstacle), kind, &shape)?;
            }
            recorder.point("tool", PointKind::Tool, config.world_from(tool)?.translation)?;
            recorder.label(if t < 4.0 { "drive" } else { "person crossing" });
            recorder.readings(&config, &suite, &shapes, &readings)?;
        }
        world.step(DT);
        t += DT;
    }
    recorder.write(&out)?;
    println!(
        "{} frames, {} readings inside a safety distance; wrote {}/replay.html and map.svg",
        recorder.frames(),
        recorder.breaches().len(),
        out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("replay_demo: {e}");
            ExitCode::FAILURE
        }
    }
}
