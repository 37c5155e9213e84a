//! Random closed loops that drive a held box into the YuMi's torso: each
//! trial starts from a random arm configuration inside the soft limits
//! (the box at least 3.5 cm from every body), sends the right tool to the
//! torso's centre turned by a random rotation, and runs 4 s of 8 ms
//! cycles under joint limits and self-collision dampers. Prints the
//! number of trials, those that ended in contact, and the smallest
//! distance between any pair of bodies (worst, 5th percentile, median).
//!
//! ```sh
//! cargo run --release --example self_collision_probe -- --trials 3000 --seed 2
//! ```

use taskstack::constraints::{
    DEFAULT_COLLISION_GAIN, DEFAULT_SELF_SAFETY_DISTANCE, JointLimits, SelfCollision, classify_pairs,
};
use taskstack::geometry::{Cuboid, Shape};
use taskstack::kinematics::Configuration;
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{self, BASE, BASE_VELOCITY_LIMITS, robot_shapes, soft_limits};
use taskstack::spatial::{Mat3, Pose, Vec3};
use taskstack::stack::{SolveOptions, Stack};
use taskstack::tasks::PoseTask;

/// The smallest distance between the pairs of `probe` at `config` `[m]`.
fn closest(probe: &mut SelfCollision, config: &Configuration) -> taskstack::Result<f64> {
    Ok(probe
        .pair_distances(config)?
        .iter()
        .map(|d| d.distance)
        .fold(f64::INFINITY, f64::min))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut trials, mut seed) = (1000usize, 1u64);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a number"));
        match arg.as_str() {
            "--trials" => trials = value("--trials")?.parse()?,
            "--seed" => seed = value("--seed")?.parse()?,
            other => return Err(format!("unknown argument `{other}` (--trials N, --seed S)").into()),
        }
    }
    let model = yumi_ridgeback::model()?;
    let (mut shapes, bodies) = robot_shapes(&model)?;
    let tcp_r = model.frame(yumi_ridgeback::TCP_R)?;
    let held = Cuboid::from_corners(
        Pose::IDENTITY,
        Vec3::new(-0.12, -0.05, -0.02),
        Vec3::new(0.12, 0.05, 0.12),
    )?;
    shapes.set_shape(bodies.held_object, tcp_r, Shape::Cuboid(held));
    shapes.set_active(bodies.held_object, true);
    let (pairs, _) = classify_pairs(&model, &shapes, 600, 0.02, 0.5, 1)?;
    let dampers = SelfCollision::new(
        shapes,
        pairs,
        DEFAULT_COLLISION_GAIN,
        DEFAULT_SELF_SAFETY_DISTANCE,
    )?;
    let limits = soft_limits(&model);
    let mut rng = Rng::new(seed);
    let (mut run, mut contacts, mut nearest) = (0usize, 0usize, Vec::new());
    for _ in 0..trials {
        let mut q: Vec<f64> = limits.iter().map(|l| rng.range(l.lower, l.upper)).collect();
        q[BASE].iter_mut().for_each(|v| *v = 0.0);
        let config = model.configure(&q)?;
        let mut probe = dampers.clone();
        if closest(&mut probe, &config)? < 0.035 {
            continue;
        }
        run += 1;
        let joint_limits = JointLimits::new(soft_limits(&model), 0.5)?
            .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)?;
        let speeds = joint_limits.velocity_box();
        let mut stack = Stack::new(model.nv())?;
        let (l0, l1, l2) = (
            stack.add_level("limits"),
            stack.add_level("self"),
            stack.add_level("tool"),
        );
        stack.add_constraint(l0, "limits", joint_limits)?;
        stack.add_constraint(l1, "self", dampers.clone().with_screening(speeds))?;
        let now = config.world_from(tcp_r)?;
        let torso = config.world_from_base().transform_point(Vec3::new(0.0, 0.0, 0.6));
        let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let axis = axis.try_normalize().unwrap_or(Vec3::new(0.0, 0.0, 1.0));
        let turn = Mat3::from_axis_angle(axis, rng.range(-1.5, 1.5));
        stack.add_task(
            l2,
            "tool",
            PoseTask::global(tcp_r, Pose::new(turn * now.rotation, torso)),
            1.0,
        )?;
        let mut smallest = f64::INFINITY;
        for _ in 0..500 {
            let config = model.configure(&q)?;
            smallest = smallest.min(closest(&mut probe, &config)?);
            let solution = stack.solve(&config, &SolveOptions::default())?;
            model.integrate_in_place(&mut q, &solution.qdot, 0.008)?;
        }
        contacts += usize::from(smallest < 0.0);
        nearest.push(smallest);
    }
    if nearest.is_empty() {
        return Err("no trial started clear of contact".into());
    }
    nearest.sort_by(f64::total_cmp);
    println!(
        "trials {run}, contacts {contacts}, nearest pair: worst {:.4} m, p5 {:.4} m, median {:.4} m",
        nearest[0],
        nearest[nearest.len() / 20],
        nearest[nearest.len() / 2]
    );
    Ok(())
}
