//! Every fixture robot, every frame: Jacobians in world, base and frame axes
//! and the centre-of-mass Jacobian against finite differences taken on the
//! configuration manifold; the floating base's integration; ids from other
//! models; mimic and locked joints; variable order; closed-loop reaching
//! under joint limits; strict priority on a tree.

mod common;
mod fixtures;

use common::{Rng, assert_jacobians_close, rotation_vector};
use fixtures::{ALL, ARM7, FLOATING, MIMIC, TORSO};
use taskstack::constraints::{DEFAULT_POSITION_GAIN, JointLimits, RobotShapes};
use taskstack::kinematics::{Base, Configuration, Jacobian, Model, ModelBuilder};
use taskstack::spatial::{Pose, Quat, Vec3};
use taskstack::stack::{SolveOptions, Stack};
use taskstack::tasks::{Axes, DEFAULT_GAIN, PoseTask, PostureTask};

/// A random configuration: bounded joints uniform in their range, unbounded
/// ones and the base's yaw in (−π, π), base positions in (−1, 1) m, a
/// floating base's orientation a random unit quaternion.
fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    use std::f64::consts::PI;
    let nj = model.joint_count();
    let mut q: Vec<f64> = model.joint_limits()[..nj]
        .iter()
        .map(|l| {
            if l.lower.is_finite() && l.upper.is_finite() {
                rng.uniform(l.lower, l.upper)
            } else {
                rng.uniform(-PI, PI)
            }
        })
        .collect();
    match model.base() {
        Base::Fixed(_) => {}
        Base::Planar { .. } | Base::DifferentialDrive { .. } => {
            q.extend([
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-PI, PI),
            ]);
        }
        Base::Floating => {
            q.extend([
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(0.0, 1.0),
            ]);
            let v: Vec<f64> = rng.vector(4, 1.0);
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            q.extend(v.iter().map(|x| x / n));
        }
    }
    q
}

/// `q ⊕ (±h e_j)` for every column j of q̇: the states a central difference
/// on the manifold needs.
fn perturbed(model: &Model, q: &[f64], h: f64) -> Vec<(Configuration, Configuration)> {
    (0..model.nv())
        .map(|j| {
            let mut e = vec![0.0; model.nv()];
            e[j] = 1.0;
            let plus = model.configure(&model.integrate(q, &e, h).unwrap()).unwrap();
            e[j] = -1.0;
            let minus = model.configure(&model.integrate(q, &e, h).unwrap()).unwrap();
            (plus, minus)
        })
        .collect()
}

/// The three Jacobians of every frame of `model` (at its origin and at an
/// offset point), the rate rows along a normal, and the centre-of-mass
/// Jacobian, at `configs` random configurations.
fn check_every_frame(model: &Model, seed: u64, configs: usize) {
    let h = 1e-6;
    let mut rng = Rng::new(seed);
    let nv = model.nv();
    let (mut jac, mut fd) = (Jacobian::zeros(nv), Jacobian::zeros(nv));
    for _ in 0..configs {
        let q = random_q(model, &mut rng);
        let cfg = model.configure(&q).unwrap();
        let states = perturbed(model, &q, h);
        for frame in model.frames() {
            let name = model.frame_name(frame).unwrap();
            for point in [Vec3::ZERO, rng.vec3(0.2)] {
                let ctx = format!("{} frame {name}, point {point:?}, q = {q:?}", model.name());
                // World: the point's velocity and the frame's angular
                // velocity, both in world axes.
                cfg.jacobian_world(frame, point, &mut jac).unwrap();
                for (j, (p, m)) in states.iter().enumerate() {
                    let (a, b) = (p.world_from(frame).unwrap(), m.world_from(frame).unwrap());
                    let v = (a.transform_point(point) - b.transform_point(point)) * (0.5 / h);
                    let w = rotation_vector(&(a.rotation * b.rotation.transpose())) * (0.5 / h);
                    fd.set_column(j, v, w);
                }
                assert_jacobians_close(&jac, &fd, &format!("world: {ctx}"));
                // Base: the same motion seen from the base, in its axes.
                cfg.jacobian_base(frame, point, &mut jac).unwrap();
                for (j, (p, m)) in states.iter().enumerate() {
                    let (a, b) = (p.base_from(frame).unwrap(), m.base_from(frame).unwrap());
                    let v = (a.transform_point(point) - b.transform_point(point)) * (0.5 / h);
                    let w = rotation_vector(&(a.rotation * b.rotation.transpose())) * (0.5 / h);
                    fd.set_column(j, v, w);
                }
                assert_jacobians_close(&jac, &fd, &format!("base: {ctx}"));
                for j in model.base_columns() {
                    assert_eq!((jac.linear(j), jac.angular(j)), (Vec3::ZERO, Vec3::ZERO), "{ctx}");
                }
                // Local: the world motion in the frame's own axes; the
                // angular part from the body-side logarithm log(R₋ᵀ R₊).
                cfg.jacobian_local(frame, point, &mut jac).unwrap();
                let rt = cfg.world_from(frame).unwrap().rotation.transpose();
                for (j, (p, m)) in states.iter().enumerate() {
                    let (a, b) = (p.world_from(frame).unwrap(), m.world_from(frame).unwrap());
                    let v = rt * (a.transform_point(point) - b.transform_point(point)) * (0.5 / h);
                    let w = rotation_vector(&(b.rotation.transpose() * a.rotation)) * (0.5 / h);
                    fd.set_column(j, v, w);
                }
                assert_jacobians_close(&jac, &fd, &format!("local: {ctx}"));
                // The damper-row helpers: a normal times the point's motion,
                // in the world and relative to the base.
                let normal = rng.vec3(1.0);
                let mut row = vec![0.0; nv];
                let p_world = cfg.world_from(frame).unwrap().transform_point(point);
                cfg.rate_world(frame, p_world, normal, &mut row).unwrap();
                cfg.jacobian_world(frame, point, &mut jac).unwrap();
                for j in 0..nv {
                    let expected = normal.dot(jac.linear(j));
                    assert!((row[j] - expected).abs() < 1e-12, "rate_world: {ctx}, column {j}");
                }
                let p_base = cfg.base_from(frame).unwrap().transform_point(point);
                row.fill(1.0);
                cfg.add_rate_base(frame, p_base, normal, 2.0, &mut row).unwrap();
                cfg.jacobian_base(frame, point, &mut jac).unwrap();
                for j in 0..nv {
                    let expected = 1.0 + 2.0 * normal.dot(jac.linear(j));
                    assert!(
                        (row[j] - expected).abs() < 1e-12,
                        "add_rate_base: {ctx}, column {j}"
                    );
                }
            }
        }
        cfg.com_jacobian(&mut jac).unwrap();
        for (j, (p, m)) in states.iter().enumerate() {
            let v = (p.com().unwrap() - m.com().unwrap()) * (0.5 / h);
            fd.set_column(j, v, Vec3::ZERO);
        }
        assert_jacobians_close(&jac, &fd, &format!("{} centre of mass, q = {q:?}", model.name()));
    }
}

#[test]
fn every_jacobian_of_every_frame_matches_finite_differences() {
    for (k, f) in ALL.iter().enumerate() {
        let model = f.model();
        check_every_frame(&model, 100 + k as u64, 4);
    }
}

#[test]
fn every_fixture_on_every_other_base_matches_finite_differences() {
    for (k, f) in ALL.iter().enumerate() {
        for (b, base) in [
            Base::Fixed(Pose::from_xyz_rpy([0.3, -0.2, 0.5], [0.2, -0.4, 1.1])),
            Base::Planar { height: 0.12 },
            Base::Floating,
        ]
        .into_iter()
        .enumerate()
        {
            let model = Model::from_urdf_str(f.urdf, base).unwrap();
            check_every_frame(&model, 200 + 10 * k as u64 + b as u64, 1);
        }
    }
}

#[test]
fn the_centre_of_mass_is_the_mass_weighted_mean_of_the_links() {
    let model = Model::from_urdf_str(TORSO, Base::Planar { height: 0.0 }).unwrap();
    let q = random_q(&model, &mut Rng::new(5));
    let cfg = model.configure(&q).unwrap();
    let mut sum = Vec3::ZERO;
    for f in model.frames() {
        let (m, c) = model.inertial(f).unwrap();
        sum += cfg.world_from(f).unwrap().transform_point(c) * m;
    }
    let com = cfg.com().unwrap();
    assert!((com - sum * (1.0 / 51.4)).norm() < 1e-12, "{com:?}");
    // A robot without inertials has no centre of mass: an error.
    let bare = r#"<robot name="bare"><link name="a"/><link name="b"/>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let model = Model::from_urdf_str(bare, Base::FIXED).unwrap();
    let cfg = model.configure(&[0.3]).unwrap();
    let e = cfg.com().unwrap_err().to_string();
    assert!(e.contains("no link with a mass"), "{e}");
    assert!(cfg.com_jacobian(&mut Jacobian::zeros(1)).is_err());
}

#[test]
fn the_floating_base_integrates_on_the_manifold() {
    let model = Model::from_urdf_str(FLOATING, Base::Floating).unwrap();
    let mut rng = Rng::new(11);
    let nj = model.joint_count();
    for _ in 0..20 {
        let q = random_q(&model, &mut rng);
        let qdot = rng.vector(model.nv(), 2.0);
        let dt = rng.uniform(0.0, 0.5);
        let next = model.integrate(&q, &qdot, dt).unwrap();
        let quat = |q: &[f64]| Quat::new(q[nj + 6], q[nj + 3], q[nj + 4], q[nj + 5]);
        assert!((quat(&next).norm() - 1.0).abs() < 1e-14);
        for i in 0..nj {
            assert!((next[i] - (q[i] + qdot[i] * dt)).abs() < 1e-15);
        }
        for k in 0..3 {
            assert!((next[nj + k] - (q[nj + k] + qdot[nj + k] * dt)).abs() < 1e-15);
        }
        // The root turned by exactly ω·dt about world axes.
        let before = model.world_from_base(&q).unwrap().rotation;
        let after = model.world_from_base(&next).unwrap().rotation;
        let turned = rotation_vector(&(after * before.transpose()));
        let omega = Vec3::new(qdot[nj + 3], qdot[nj + 4], qdot[nj + 5]);
        assert!(
            (turned - omega * dt).norm() < 1e-12,
            "{turned:?} vs {:?}",
            omega * dt
        );
    }
    // A long integration keeps the quaternion unit; a scaled quaternion in
    // q is the same orientation and comes back unit.
    let mut q = model.neutral();
    let n = q.len();
    q[n - 4..].copy_from_slice(&[0.0, 0.0, 0.0, 3.0]);
    assert_eq!(
        model.world_from_base(&q).unwrap(),
        model.world_from_base(&model.neutral()).unwrap()
    );
    let qdot: Vec<f64> = rng.vector(model.nv(), 3.0);
    for _ in 0..10_000 {
        model.integrate_in_place(&mut q, &qdot, 0.01).unwrap();
    }
    let norm: f64 = q[n - 4..].iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-14, "{norm}");
    // A zero quaternion, a wrong length and a negative step are errors.
    q[n - 4..].fill(0.0);
    assert!(model.integrate(&q, &qdot, 0.01).is_err());
    assert!(model.configure(&q).is_err());
    let q = model.neutral();
    assert!(model.integrate(&q, &qdot[1..], 0.01).is_err());
    assert!(model.integrate(&q, &qdot, -0.01).is_err());
    assert!(model.integrate(&q, &qdot, f64::NAN).is_err());
}

#[test]
fn neutral_is_the_middle_of_each_range_and_zero_elsewhere() {
    for f in ALL {
        let model = f.model();
        let q = model.neutral();
        assert_eq!(q.len(), model.nq());
        for (i, l) in model.joint_limits().iter().enumerate() {
            let expected = if l.lower.is_finite() && l.upper.is_finite() {
                0.5 * (l.lower + l.upper)
            } else if model.base() == Base::Floating && i == model.nq() - 1 {
                1.0
            } else {
                0.0
            };
            assert_eq!(q[i], expected, "{} {}", f.name, model.joint_names()[i]);
        }
    }
    let arm = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    assert_eq!(arm.neutral()[3], 0.5 * (-3.0718 - 0.0698));
    // The mimic gripper's leader sits in the middle of its narrowed range.
    let gripper = Model::from_urdf_str(MIMIC, Base::FIXED).unwrap();
    assert_eq!(gripper.neutral()[6], 0.0175);
    let floating = Model::from_urdf_str(FLOATING, Base::Floating).unwrap();
    assert_eq!(&floating.neutral()[8..], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(
        floating.world_from_base(&floating.neutral()).unwrap(),
        Pose::IDENTITY
    );
}

/// Every frame-taking method of a configuration of `model`, called with
/// `frame`: each must be an error.
fn assert_refused(model: &Model, frame: taskstack::kinematics::FrameId, ctx: &str) {
    let cfg = model.configure(&model.neutral()).unwrap();
    let mut jac = Jacobian::zeros(model.nv());
    let mut row = vec![0.0; model.nv()];
    let p = Vec3::new(0.1, 0.0, 0.0);
    assert!(cfg.world_from(frame).is_err(), "{ctx}");
    assert!(cfg.base_from(frame).is_err(), "{ctx}");
    assert!(cfg.moves_on_base(frame).is_err(), "{ctx}");
    assert!(cfg.check_frame(frame).is_err(), "{ctx}");
    assert!(cfg.jacobian_world(frame, p, &mut jac).is_err(), "{ctx}");
    assert!(cfg.jacobian_base(frame, p, &mut jac).is_err(), "{ctx}");
    assert!(cfg.jacobian_local(frame, p, &mut jac).is_err(), "{ctx}");
    assert!(
        cfg.add_rate_base(frame, p, Vec3::X, 1.0, &mut row).is_err(),
        "{ctx}"
    );
    assert!(cfg.rate_world(frame, p, Vec3::X, &mut row).is_err(), "{ctx}");
    assert!(model.frame_name(frame).is_err(), "{ctx}");
    assert!(model.parent(frame).is_err(), "{ctx}");
    assert!(model.moving_columns(frame).is_err(), "{ctx}");
    assert!(model.fixed_in_base(frame).is_err(), "{ctx}");
    assert!(model.inertial(frame).is_err(), "{ctx}");
    assert!(model.collision(frame).is_err(), "{ctx}");
    assert!(model.check_frame(frame).is_err(), "{ctx}");
    // A task on it fails the solve with an error, not a panic.
    let mut stack: Stack<Configuration> = Stack::new(model.nv()).unwrap();
    let level = stack.add_level("pose");
    stack
        .add_task(level, "pose", PoseTask::global(frame, Pose::IDENTITY), 1.0)
        .unwrap();
    assert!(stack.solve(&cfg, &SolveOptions::default()).is_err(), "{ctx}");
}

#[test]
fn ids_from_another_model_are_errors_never_another_frame() {
    let arm = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    // The same URDF built twice: same names, same indices, another model.
    let twin = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    assert_ne!(arm.id(), twin.id());
    let torso = Model::from_urdf_str(TORSO, Base::Planar { height: 0.0 }).unwrap();
    for frame in twin.frames() {
        assert_refused(&arm, frame, &format!("twin frame {}", frame.index()));
    }
    // Indices past the arm's frames, from a larger model.
    for frame in torso.frames() {
        assert_refused(&arm, frame, &format!("torso frame {}", frame.index()));
    }
    // A clone is the same model: its ids are accepted.
    let clone = arm.clone();
    let tool = clone.frame("tool").unwrap();
    assert_eq!(arm.frame_name(tool).unwrap(), "tool");
    let e = arm
        .frame_name(twin.frame("tool").unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("belongs to model"), "{e}");
    // Joint ids likewise.
    let j = twin.joint("joint4").unwrap();
    assert!(arm.joint_index(j).is_err());
    assert!(arm.joint_index(torso.joint("head_tilt_joint").unwrap()).is_err());
    assert_eq!(arm.joint_index(arm.joint("joint4").unwrap()).unwrap(), 3);
    // A configuration of one model is not updated with another's q length.
    let mut cfg = arm.configure(&arm.neutral()).unwrap();
    assert!(cfg.update(&arm, &torso.neutral()).is_err());
}

/// `text` with every `<mimic .../>` removed: the mimic joints become
/// variables of their own.
fn without_mimics(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("<mimic ") {
        out.push_str(&rest[..start]);
        let end = start + rest[start..].find("/>").unwrap() + 2;
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn mimic_joints_move_their_frames_as_multiplier_times_leader_plus_offset() {
    let model = Model::from_urdf_str(MIMIC, Base::FIXED).unwrap();
    let free = Model::from_urdf_str(&without_mimics(MIMIC), Base::FIXED).unwrap();
    assert_eq!(free.nq(), 9);
    let mut rng = Rng::new(21);
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        let mimic = model.mimic_values(&q).unwrap();
        assert_eq!(mimic, [5.0 * q[6] + 0.1, -q[6]]);
        let mut qf = vec![0.0; free.nq()];
        for (i, name) in free.joint_names().iter().enumerate() {
            qf[i] = match model.joint(name) {
                Ok(id) => q[id.index()],
                Err(_) => {
                    let k = model.mimic_joints().position(|m| m.0 == name).unwrap();
                    mimic[k]
                }
            };
        }
        let (a, b) = (model.configure(&q).unwrap(), free.configure(&qf).unwrap());
        for name in model.frame_names() {
            let (pa, pb) = (
                a.world_from(model.frame(name).unwrap()).unwrap(),
                b.world_from(free.frame(name).unwrap()).unwrap(),
            );
            assert!((pa.translation - pb.translation).norm() < 1e-14, "{name}");
            assert!(rotation_vector(&(pa.rotation * pb.rotation.transpose())).norm() < 1e-14);
        }
    }
    // The fingers open symmetrically about the gripper's centre line.
    let mut q = model.neutral();
    q[6] = 0.03;
    let cfg = model.configure(&q).unwrap();
    let base = cfg
        .world_from(model.frame("gripper_base").unwrap())
        .unwrap()
        .inverse();
    let left = base * cfg.world_from(model.frame("finger_left").unwrap()).unwrap();
    let right = base * cfg.world_from(model.frame("finger_right").unwrap()).unwrap();
    assert!((left.translation.y - 0.035).abs() < 1e-12 && (right.translation.y + 0.035).abs() < 1e-12);
    // The leader's limits are those of the limits constraint.
    let limits = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).unwrap();
    assert_eq!(
        (limits.limits()[6].upper, limits.limits()[6].velocity),
        (0.035, 0.1)
    );
    // The mimic's column adds to its leader's: the fingertip's Jacobian
    // column is the sum of its own hinge (×5) and the finger's slide.
    let tip = model.frame("fingertip_left").unwrap();
    assert_eq!(model.moving_columns(tip).unwrap(), [0, 1, 2, 3, 4, 5, 6, 6]);
}

#[test]
fn locked_joints_are_fixed_at_their_value() {
    let full = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    let locked = ModelBuilder::from_urdf_str(ARM7)
        .unwrap()
        .lock("joint4", -1.5)
        .lock("joint7", 0.4)
        .build()
        .unwrap();
    assert_eq!(locked.nq(), 5);
    assert_eq!(
        locked.joint_names(),
        ["joint1", "joint2", "joint3", "joint5", "joint6"]
    );
    assert_eq!(
        locked.locked_joints(),
        [("joint4".to_string(), -1.5), ("joint7".to_string(), 0.4)]
    );
    let e = locked.joint("joint4").unwrap_err().to_string();
    assert!(e.contains("locked"), "{e}");
    let mut rng = Rng::new(31);
    for _ in 0..5 {
        let q = random_q(&locked, &mut rng);
        let qf = [q[0], q[1], q[2], -1.5, q[3], q[4], 0.4];
        let (a, b) = (locked.configure(&q).unwrap(), full.configure(&qf).unwrap());
        for name in full.frame_names() {
            let (pa, pb) = (
                a.world_from(locked.frame(name).unwrap()).unwrap(),
                b.world_from(full.frame(name).unwrap()).unwrap(),
            );
            assert!((pa.translation - pb.translation).norm() < 1e-14, "{name}");
        }
        // The links past joint 7 move with the first six joints only.
        let tool = locked.frame("tool").unwrap();
        assert_eq!(locked.moving_columns(tool).unwrap(), [0, 1, 2, 3, 4]);
        assert_eq!(
            locked.fixed_in_base(locked.frame("link1").unwrap()).unwrap(),
            None
        );
    }
    // Locking a mimic's leader locks the mimic at multiplier·value + offset.
    let gripper = ModelBuilder::from_urdf_str(MIMIC)
        .unwrap()
        .lock("finger_left_joint", 0.02)
        .build()
        .unwrap();
    assert_eq!(gripper.nq(), 6);
    assert_eq!(gripper.mimic_joints().count(), 0);
    let cfg = gripper.configure(&gripper.neutral()).unwrap();
    let gb = gripper.frame("gripper_base").unwrap();
    let right =
        cfg.base_from(gb).unwrap().inverse() * cfg.base_from(gripper.frame("finger_right").unwrap()).unwrap();
    assert!((right.translation.y - (-0.005 - 0.02)).abs() < 1e-12, "{right:?}");
    // Unknown, fixed, doubly locked and non-finite locks are refused.
    let lock = |name: &str, v: f64| ModelBuilder::from_urdf_str(ARM7).unwrap().lock(name, v);
    let e = lock("joint9", 0.0).build().unwrap_err().to_string();
    assert!(e.contains("joint9") && e.contains("joint1"), "{e}");
    assert!(lock("hand_mount", 0.0).build().is_err());
    assert!(lock("joint1", 0.0).lock("joint1", 0.1).build().is_err());
    assert!(lock("joint1", f64::NAN).build().is_err());
    // A lock outside the joint's limits is refused, naming them; one on a
    // limit is not.
    let (lo, hi) = (full.joint_limits()[0].lower, full.joint_limits()[0].upper);
    for (v, ok) in [(hi, true), (lo, true), (hi + 1e-9, false), (lo - 0.5, false)] {
        let built = lock("joint1", v).build();
        assert_eq!(built.is_ok(), ok, "{v}");
        if let Err(e) = built {
            let e = e.to_string();
            assert!(e.contains("joint1") && e.contains(&format!("{hi:?}")), "{e}");
        }
    }
    // So is a lock that puts a mimic outside its own limits (with the
    // mimics' limits on): the right finger, −1 × the left, stops at −0.035.
    let gripper = |v: f64, mimic_limits: bool| {
        ModelBuilder::from_urdf_str(MIMIC)
            .unwrap()
            .mimic_limits(mimic_limits)
            .lock("finger_left_joint", v)
            .build()
    };
    let e = gripper(0.04, true).unwrap_err().to_string();
    assert!(e.contains("finger_right_joint") && e.contains("-0.04"), "{e}");
    assert!(gripper(0.035, true).is_ok() && gripper(0.04, false).is_ok());
}

/// A mimic's limits narrow its leader's (`ModelBuilder::mimic_limits`,
/// on by default); limits that would leave the leader one value (a mimic
/// with multiplier −1 given its leader's range) or none are an error
/// naming both joints and the way to build without them.
#[test]
fn mimic_limits_narrow_the_leader_and_a_contradiction_is_refused() {
    let speed_range = |m: &Model| {
        let l = m.joint_limits()[6];
        (l.lower, l.upper, l.velocity)
    };
    let narrowed = Model::from_urdf_str(MIMIC, Base::FIXED).unwrap();
    assert_eq!(speed_range(&narrowed), (0.0, 0.035, 0.1));
    let own = ModelBuilder::from_urdf_str(MIMIC)
        .unwrap()
        .mimic_limits(false)
        .build()
        .unwrap();
    assert_eq!(speed_range(&own), (0.0, 0.04, 0.2));
    assert_eq!(own.mimic_joints().count(), 2);
    let right = "<limit lower=\"-0.035\" upper=\"0.0\" effort=\"20\" velocity=\"0.1\"/>";
    assert!(MIMIC.contains(right));
    for (lower, upper, says) in [("0.0", "0.04", "only the value 0"), ("0.01", "0.04", "no range")] {
        let text = MIMIC.replace(
            right,
            &format!("<limit lower=\"{lower}\" upper=\"{upper}\" effort=\"20\" velocity=\"0.1\"/>"),
        );
        let e = Model::from_urdf_str(&text, Base::FIXED).unwrap_err().to_string();
        for part in [
            "finger_right_joint",
            "finger_left_joint",
            says,
            "mimic_limits(false)",
        ] {
            assert!(e.contains(part), "{part}: {e}");
        }
        let own = ModelBuilder::from_urdf_str(&text)
            .unwrap()
            .mimic_limits(false)
            .build()
            .unwrap();
        assert_eq!(speed_range(&own), (0.0, 0.04, 0.2));
    }
    // An unbounded (continuous) leader is no single value to begin with: a
    // mimic that would leave it one is refused too; a leader whose own
    // range is one value already is not.
    let pair = |leader: &str, mimic: &str| {
        format!(
            "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>\
             <joint name='lead' type='{leader}'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>\
             <limit lower='0.2' upper='0.2' effort='1' velocity='1'/></joint>\
             <joint name='mim' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/>\
             <limit {mimic} effort='1' velocity='1'/><mimic joint='lead'/></joint></robot>"
        )
    };
    let e = Model::from_urdf_str(&pair("continuous", "lower='0.5' upper='0.5'"), Base::FIXED)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`mim`") && e.contains("`lead`") && e.contains("only the value 0.5"),
        "{e}"
    );
    let point = Model::from_urdf_str(&pair("revolute", "lower='0' upper='1'"), Base::FIXED).unwrap();
    let l = point.joint_limits()[0];
    assert_eq!((l.lower, l.upper), (0.2, 0.2));
}

#[test]
fn the_variables_can_be_reordered() {
    let model = Model::from_urdf_str(TORSO, Base::Planar { height: 0.0 }).unwrap();
    let nj = model.joint_count();
    let mut order: Vec<&str> = model.joint_names()[..nj].iter().map(String::as_str).collect();
    order.reverse();
    let reordered = ModelBuilder::from_urdf_str(TORSO)
        .unwrap()
        .base(Base::Planar { height: 0.0 })
        .order(&order)
        .build()
        .unwrap();
    assert_eq!(&reordered.joint_names()[..nj], order);
    assert_eq!(&reordered.joint_names()[nj..], ["base_x", "base_y", "base_yaw"]);
    let q = random_q(&model, &mut Rng::new(41));
    // Entry i of the reordered q is entry nj − 1 − i of the original.
    let mut qr = q.clone();
    qr[..nj].reverse();
    let (a, b) = (model.configure(&q).unwrap(), reordered.configure(&qr).unwrap());
    let (mut ja, mut jb) = (Jacobian::zeros(model.nv()), Jacobian::zeros(model.nv()));
    for name in ["l_tool", "r_tool", "head_camera"] {
        let (fa, fb) = (model.frame(name).unwrap(), reordered.frame(name).unwrap());
        assert!(
            (a.world_from(fa).unwrap().translation - b.world_from(fb).unwrap().translation).norm() < 1e-14
        );
        a.jacobian_world(fa, Vec3::ZERO, &mut ja).unwrap();
        b.jacobian_world(fb, Vec3::ZERO, &mut jb).unwrap();
        for j in 0..model.nv() {
            let jr = if j < nj { nj - 1 - j } else { j };
            assert_eq!(
                (ja.linear(j), ja.angular(j)),
                (jb.linear(jr), jb.angular(jr)),
                "{name} {j}"
            );
        }
    }
    let limits = reordered.joint_limits();
    assert_eq!((limits[nj - 1].lower, limits[nj - 1].upper), (0.0, 0.35));
    // Orders that are not a permutation of the joint variables are refused.
    let build = |names: &[&str]| {
        ModelBuilder::from_urdf_str(TORSO)
            .unwrap()
            .base(Base::Planar { height: 0.0 })
            .order(names)
            .build()
    };
    assert!(build(&order[1..]).is_err());
    let mut twice = order.clone();
    twice[0] = twice[1];
    assert!(build(&twice).is_err());
    let mut with_base = order.clone();
    with_base[0] = "base_x";
    assert!(build(&with_base).is_err());
    let mut unknown = order.clone();
    unknown[0] = "neck";
    let e = build(&unknown).unwrap_err().to_string();
    assert!(e.contains("neck"), "{e}");
}

#[test]
fn frames_added_in_code_ride_on_their_parent() {
    let offset = Pose::from_xyz_rpy([0.0, 0.0, 0.05], [0.0, 0.3, 0.0]);
    let model = ModelBuilder::from_urdf_str(ARM7)
        .unwrap()
        .frame("camera", "hand", offset)
        .build()
        .unwrap();
    let (camera, hand) = (model.frame("camera").unwrap(), model.frame("hand").unwrap());
    assert_eq!(model.parent(camera).unwrap(), Some(hand));
    let cfg = model.configure(&random_q(&model, &mut Rng::new(51))).unwrap();
    let expected = cfg.world_from(hand).unwrap() * offset;
    assert!((cfg.world_from(camera).unwrap().translation - expected.translation).norm() < 1e-15);
    check_every_frame(&model, 52, 1);
    let taken = ModelBuilder::from_urdf_str(ARM7)
        .unwrap()
        .frame("tool", "hand", offset);
    assert!(taken.build().is_err());
    let orphan = ModelBuilder::from_urdf_str(ARM7)
        .unwrap()
        .frame("cam", "hend", offset);
    let e = orphan.build().unwrap_err().to_string();
    assert!(e.contains("hend") && e.contains("hand"), "{e}");
}

/// The joint limits of `model` at the limits' level, with base speed limits
/// of 1 m/s forward, 1 m/s sideways (0 for a differential drive) and
/// 1 rad/s yaw for a planar base.
fn limits_of(model: &Model) -> JointLimits {
    let limits = JointLimits::from_model(model, DEFAULT_POSITION_GAIN).unwrap();
    match model.base() {
        Base::Planar { .. } => limits.with_base_speeds([1.0, 1.0, 1.0]).unwrap(),
        Base::DifferentialDrive { .. } => limits.with_base_speeds([1.0, 0.0, 1.0]).unwrap(),
        Base::Fixed(_) | Base::Floating => limits,
    }
}

/// A target configuration inside the limits: each bounded joint uniform in
/// the middle 60 % of its range (at most ±0.8 rad or m about its middle), unbounded joints within ±1 rad of 0, a
/// planar base within ±0.5 m and ±0.5 rad, a floating base within ±0.3 m
/// and ±0.5 rad of the identity.
fn target_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    let nj = model.joint_count();
    let mut q = model.neutral();
    for (i, l) in model.joint_limits()[..nj].iter().enumerate() {
        q[i] = if l.lower.is_finite() && l.upper.is_finite() {
            let half = (0.3 * (l.upper - l.lower)).min(0.8);
            rng.uniform(q[i] - half, q[i] + half)
        } else {
            rng.uniform(-1.0, 1.0)
        };
    }
    match model.base() {
        Base::Fixed(_) => {}
        Base::Planar { .. } | Base::DifferentialDrive { .. } => {
            for k in 0..3 {
                q[nj + k] = rng.uniform(-0.5, 0.5);
            }
        }
        Base::Floating => {
            let mut qdot = vec![0.0; model.nv()];
            for k in 0..6 {
                qdot[nj + k] = rng.uniform(-0.5, 0.5);
            }
            q = model.integrate(&q, &qdot, 1.0).unwrap();
        }
    }
    q
}

struct Reached {
    steps: usize,
    position_error: f64,
    orientation_error: f64,
}

/// Runs limits ≻ pose task on `tip` ≻ posture toward q0 at dt = 0.01 from
/// `q0` until the pose error is below 1e-4 m and 1e-3 rad, checking every
/// step that each joint is inside its limits and, for a differential drive,
/// that the base does not slip sideways.
fn reach(model: &Model, tip: &str, target: Pose, axes: Axes, q0: &[f64], max_steps: usize) -> Reached {
    let frame = model.frame(tip).unwrap();
    let mut stack: Stack<Configuration> = Stack::new(model.nv()).unwrap();
    let level = stack.add_level("limits");
    stack
        .add_constraint(level, "joint limits", limits_of(model))
        .unwrap();
    let level = stack.add_level("reach");
    let task = PoseTask::global(frame, target).with_axes(axes).unwrap();
    let task = stack.add_task(level, tip, task, DEFAULT_GAIN).unwrap();
    let level = stack.add_level("posture");
    let posture = PostureTask::new(model, q0).unwrap();
    stack.add_task(level, "posture", posture, 1.0).unwrap();
    let mut q = q0.to_vec();
    let mut cfg = model.configure(&q).unwrap();
    let limits = model.joint_limits();
    let options = SolveOptions::default();
    let nj = model.joint_count();
    let (mut ep, mut eo) = (f64::INFINITY, f64::INFINITY);
    for step in 0..=max_steps {
        cfg.update(model, &q).unwrap();
        let e = stack.get(task).error(&cfg).unwrap();
        ep = Vec3::new(e[0], e[1], e[2]).norm();
        eo = if axes == Axes::ALL {
            Vec3::new(e[3], e[4], e[5]).norm()
        } else {
            0.0
        };
        if ep < 1e-4 && eo < 1e-3 {
            return Reached {
                steps: step,
                position_error: ep,
                orientation_error: eo,
            };
        }
        let solution = stack.solve(&cfg, &options).unwrap();
        assert!(
            solution.all_solved(),
            "{} step {step}: {:?}",
            model.name(),
            solution.levels
        );
        if let Base::DifferentialDrive { .. } = model.base() {
            let (s, c) = q[nj + 2].sin_cos();
            let sideways = -s * solution.qdot[nj] + c * solution.qdot[nj + 1];
            assert!(
                sideways.abs() < 1e-9,
                "{} step {step}: sideways {sideways}",
                model.name()
            );
        }
        model.integrate_in_place(&mut q, &solution.qdot, 0.01).unwrap();
        for (i, l) in limits[..nj].iter().enumerate() {
            assert!(
                q[i] >= l.lower - 1e-9 && q[i] <= l.upper + 1e-9,
                "{} step {step}: {} = {} outside [{}, {}]",
                model.name(),
                model.joint_names()[i],
                q[i],
                l.lower,
                l.upper
            );
        }
    }
    Reached {
        steps: max_steps + 1,
        position_error: ep,
        orientation_error: eo,
    }
}

#[test]
fn every_fixture_reaches_a_reachable_pose_inside_its_limits() {
    for (k, f) in ALL.iter().enumerate() {
        let model = f.model();
        let mut rng = Rng::new(300 + k as u64);
        for tip in f.tips {
            for trial in 0..3 {
                let goal = target_q(&model, &mut rng);
                let target = model
                    .configure(&goal)
                    .unwrap()
                    .world_from(model.frame(tip).unwrap())
                    .unwrap();
                // A 3-dof arm on a base that cannot move sideways has five
                // directions of motion at any instant: greedy velocity
                // control of a six-row pose can stall, so it reaches a
                // position.
                let axes = if f.name == "diff_drive" {
                    Axes::POSITION
                } else {
                    Axes::ALL
                };
                let r = reach(&model, tip, target, axes, &model.neutral(), 3000);
                assert!(
                    r.steps <= 3000,
                    "{} {tip} trial {trial}: errors {} m, {} rad after 3000 steps",
                    f.name,
                    r.position_error,
                    r.orientation_error
                );
            }
        }
    }
}

#[test]
fn a_differential_drive_drives_to_a_target_beyond_its_arm_without_slipping() {
    let f = ALL[3];
    let model = f.model();
    let q0 = model.neutral();
    let tool = model.frame("tool").unwrap();
    let start = model.configure(&q0).unwrap().world_from(tool).unwrap();
    // 1.2 m ahead and 0.8 m to the left: out of the arm's reach, and
    // sideways, so the base has to turn and drive (the no-slip row is
    // checked every step inside `reach`).
    let target = Pose::from_translation(start.translation + Vec3::new(1.2, 0.8, 0.05));
    let r = reach(&model, "tool", target, Axes::POSITION, &q0, 3000);
    assert!(r.steps <= 3000, "error {} m after 3000 steps", r.position_error);
    assert!(
        r.steps > 100,
        "{} steps: the base cannot drive 1.4 m at 1 m/s faster",
        r.steps
    );
}

#[test]
fn a_differential_drive_keeps_its_no_slip_row_whichever_way_its_base_speeds_are_set() {
    let model = ALL[3].model();
    let base = model.base_columns();
    let limits = || JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).unwrap();
    for sideways in [0.5, f64::INFINITY] {
        assert!(limits().with_base_speeds([1.0, sideways, 1.0]).is_err());
        assert!(
            limits()
                .with_planar_base(base.clone(), [1.0, sideways, 1.0])
                .is_err()
        );
    }
    // Its base is its model's columns, not three others.
    let others = base.start - 3..base.start;
    assert!(limits().with_planar_base(others, [1.0, 0.0, 1.0]).is_err());
    let kept = limits().with_planar_base(base.clone(), [1.0, 0.0, 1.0]).unwrap();
    let speeds = kept.velocity_box().base.unwrap().1;
    assert_eq!(speeds, [1.0, 0.0, 1.0]);
    // An omnidirectional base takes a sideways speed.
    let planar = Model::from_urdf_str(fixtures::DIFF, Base::Planar { height: 0.0 }).unwrap();
    let limits = JointLimits::from_model(&planar, DEFAULT_POSITION_GAIN).unwrap();
    assert!(
        limits
            .with_planar_base(planar.base_columns(), [1.0, 0.5, 1.0])
            .is_ok()
    );
}

/// An orthonormal basis of the span of `vectors` (modified Gram–Schmidt,
/// twice), dropping directions shorter than `tol`.
fn orthonormal(vectors: impl IntoIterator<Item = Vec<f64>>, tol: f64) -> Vec<Vec<f64>> {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for mut v in vectors {
        let norm0 = dot(&v, &v).sqrt();
        for _ in 0..2 {
            for u in &basis {
                let c = dot(&v, u);
                v.iter_mut().zip(u).for_each(|(x, y)| *x -= c * y);
            }
        }
        let norm = dot(&v, &v).sqrt();
        if norm > tol * norm0.max(1.0) {
            basis.push(v.iter().map(|x| x / norm).collect());
        }
    }
    basis
}

#[test]
fn on_a_tree_the_higher_task_is_met_and_the_lower_one_is_optimal_in_its_null_space() {
    use taskstack::stack::Method;
    // The left tool's six rows first; below them the right tool's and the
    // head camera's twelve rows, which share the torso and the planar base
    // with the left arm: nine directions are left to them once the left
    // tool is served, so they conflict.
    let model = Model::from_urdf_str(TORSO, Base::Planar { height: 0.0 }).unwrap();
    let n = model.nv();
    let frame = |name: &str| model.frame(name).unwrap();
    let (left, right, head) = (frame("l_tool"), frame("r_tool"), frame("head_camera"));
    let mut rng = Rng::new(400);
    for trial in 0..5 {
        let q = target_q(&model, &mut rng);
        let cfg = model.configure(&q).unwrap();
        let mut target = |f| {
            let offset = Pose::from_parts(rng.vec3(0.3), Quat::from_rotation_vector(rng.vec3(0.6)));
            cfg.world_from(f).unwrap() * offset
        };
        let (tl, tr, th) = (target(left), target(right), target(head));
        let mut stack: Stack<Configuration> = Stack::new(n).unwrap();
        let high = stack.add_level("left");
        let hl = stack
            .add_task(high, "left", PoseTask::global(left, tl), DEFAULT_GAIN)
            .unwrap();
        let low = stack.add_level("right and head");
        let hr = stack
            .add_task(low, "right", PoseTask::global(right, tr), DEFAULT_GAIN)
            .unwrap();
        let hh = stack
            .add_task(low, "head", PoseTask::global(head, th), DEFAULT_GAIN)
            .unwrap();
        let solution = stack.solve(&cfg, &SolveOptions::default()).unwrap();
        assert!(solution.complete, "trial {trial}: {:?}", solution.levels);
        for level in &solution.levels {
            assert_eq!(level.method, Method::ActiveSet, "trial {trial}: {level:?}");
        }
        // The rows, built independently of the stack: world Jacobians and
        // K times the pose errors.
        let rows = |frame, error: [f64; 6]| {
            let mut jac = Jacobian::zeros(n);
            cfg.jacobian_world(frame, Vec3::ZERO, &mut jac).unwrap();
            (0..6)
                .map(|i| (jac.row(i).to_vec(), DEFAULT_GAIN * error[i]))
                .collect::<Vec<_>>()
        };
        let r1 = rows(left, stack.get(hl).error(&cfg).unwrap());
        let mut r2 = rows(right, stack.get(hr).error(&cfg).unwrap());
        r2.extend(rows(head, stack.get(hh).error(&cfg).unwrap()));
        for ((name, assembled), mine) in stack.assembled().zip([&r1, &r2]) {
            assert_eq!(assembled.len(), mine.len());
            for (k, (row, (a, b))) in assembled.iter().zip(mine.iter()).enumerate() {
                assert!(
                    row.a.iter().zip(a).all(|(x, y)| (x - y).abs() < 1e-12),
                    "{name} row {k}"
                );
                assert!((row.lo - b).abs() < 1e-12 && row.lo == row.hi, "{name} row {k}");
            }
        }
        let residual = |rows: &[(Vec<f64>, f64)], x: &[f64]| {
            rows.iter()
                .map(|(a, b)| (a.iter().zip(x).map(|(p, q)| p * q).sum::<f64>() - b).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        // The higher level is met exactly.
        assert!(residual(&r1, &solution.qdot) < 1e-9, "trial {trial}");
        assert!(solution.levels[0].slack_norm < 1e-9, "trial {trial}");
        // Brute force: x₁ the least-norm solution of the left rows, N a basis
        // of their null space, and the lower rows' least residual over
        // x₁ + N z.
        let q1 = orthonormal(r1.iter().map(|r| r.0.clone()), 1e-10);
        assert_eq!(q1.len(), 6);
        // J₁ = L Q₁ with L lower triangular: x₁ = Q₁ᵀ L⁻¹ b₁.
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut y = [0.0; 6];
        for i in 0..6 {
            let s: f64 = (0..i).map(|k| dot(&r1[i].0, &q1[k]) * y[k]).sum();
            y[i] = (r1[i].1 - s) / dot(&r1[i].0, &q1[i]);
        }
        let x1: Vec<f64> = (0..n).map(|j| (0..6).map(|k| q1[k][j] * y[k]).sum()).collect();
        assert!(residual(&r1, &x1) < 1e-9);
        let unit = (0..n).map(|j| {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            e
        });
        let both = orthonormal(q1.iter().cloned().chain(unit), 1e-8);
        let null = &both[6..];
        assert_eq!(null.len(), n - 6);
        // The lower rows' residual c = b₂ − J₂ x₁ less its projection on the
        // columns of J₂ N.
        let c: Vec<f64> = r2.iter().map(|(a, b)| b - dot(a, &x1)).collect();
        let columns = null
            .iter()
            .map(|v| r2.iter().map(|(a, _)| dot(a, v)).collect::<Vec<f64>>());
        let range = orthonormal(columns, 1e-10);
        let mut rest = c.clone();
        for u in &range {
            let k = dot(&rest, u);
            rest.iter_mut().zip(u).for_each(|(x, y)| *x -= k * y);
        }
        let best = dot(&rest, &rest).sqrt();
        let got = residual(&r2, &solution.qdot);
        assert!(best > 1e-2, "trial {trial}: the tasks do not conflict ({best})");
        assert!(
            (got - best).abs() < 1e-8 * (1.0 + best),
            "trial {trial}: {got} vs optimum {best}"
        );
        assert!((solution.levels[1].slack_norm - best).abs() < 1e-8 * (1.0 + best));
    }
}

#[test]
fn a_tool_target_half_a_turn_away_is_reached() {
    // The tool's z axis is joint 7's: turning that joint by π turns the tool
    // exactly half a turn, where the error 2ηε alone would vanish.
    let model = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    let mut q0 = model.neutral();
    q0[6] = -1.5;
    let mut qt = q0.clone();
    qt[6] += std::f64::consts::PI;
    let tool = model.frame("tool").unwrap();
    let target = model.configure(&qt).unwrap().world_from(tool).unwrap();
    let start = model.configure(&q0).unwrap();
    let e = PoseTask::global(tool, target).error(&start).unwrap();
    let orientation = Vec3::new(e[3], e[4], e[5]).norm();
    assert!((orientation - 2.0).abs() < 1e-6, "{e:?}");
    let reached = reach(&model, "tool", target, Axes::ALL, &q0, 3000);
    assert!(
        reached.position_error < 1e-4 && reached.orientation_error < 1e-3,
        "{} steps: {} m, {} rad",
        reached.steps,
        reached.position_error,
        reached.orientation_error
    );
}

#[test]
fn a_movable_joint_without_limits_is_unbounded_not_pinned() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="spin" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/></joint>
    </robot>"#;
    let model = Model::from_urdf_str(urdf, Base::FIXED).unwrap();
    for l in model.joint_limits() {
        assert_eq!(
            (l.lower, l.upper, l.velocity),
            (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
        );
    }
    // Driven, the joints move.
    let target = Pose::from_translation(Vec3::new(0.0, 0.3, 0.0));
    let reached = reach(&model, "c", target, Axes::POSITION, &[0.0, 0.1], 3000);
    assert!(reached.position_error < 1e-4, "{} m", reached.position_error);
}

/// A URDF gives no speed limits for a planar or differential-drive base:
/// the limits of such a model refuse to fill, naming them, until they are
/// set (infinite ones included); a fixed or floating base needs none. A
/// configuration of another model is refused, with both lengths if they
/// differ.
#[test]
fn a_mobile_base_needs_its_speeds_set_before_its_limits_fill() {
    for base in [
        Base::Planar { height: 0.0 },
        Base::DifferentialDrive { height: 0.0 },
    ] {
        let model = Model::from_urdf_str(fixtures::DIFF, base).unwrap();
        let q = model.neutral();
        let config = model.configure(&q).unwrap();
        let solve = |limits: JointLimits| {
            let mut stack = Stack::new(model.nv()).unwrap();
            let level = stack.add_level("limits");
            stack.add_constraint(level, "limits", limits).unwrap();
            stack.solve(&config, &SolveOptions::default())
        };
        let e = solve(JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("base speeds") && e.contains("with_base_speeds"), "{e}");
        let sideways = if matches!(base, Base::Planar { .. }) {
            1.0
        } else {
            0.0
        };
        for speeds in [[1.0, sideways, 1.0], [f64::INFINITY, sideways, f64::INFINITY]] {
            let limits = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN)
                .unwrap()
                .with_base_speeds(speeds)
                .unwrap();
            assert!(solve(limits).is_ok(), "{base:?} {speeds:?}");
        }
        let by_columns = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN)
            .unwrap()
            .with_planar_base(model.base_columns(), [1.0, sideways, 1.0])
            .unwrap();
        assert!(solve(by_columns).is_ok());
        // Three other columns would leave the base unlimited (and take
        // three joints' limits): refused, naming the base's.
        let e = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN)
            .unwrap()
            .with_planar_base(0..3, [1.0, 0.0, 1.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("{:?}", model.base_columns())), "{e}");
    }
    for (urdf, base) in [(ARM7, Base::FIXED), (FLOATING, Base::Floating)] {
        let model = Model::from_urdf_str(urdf, base).unwrap();
        let config = model.configure(&model.neutral()).unwrap();
        let mut stack = Stack::new(model.nv()).unwrap();
        let level = stack.add_level("limits");
        let limits = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).unwrap();
        stack.add_constraint(level, "limits", limits).unwrap();
        assert!(stack.solve(&config, &SolveOptions::default()).is_ok(), "{base:?}");
    }
    // Limits of a 7-joint arm filled at a configuration of another model:
    // the lengths in the message are the two models'.
    let arm = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    let other = Model::from_urdf_str(fixtures::DIFF, Base::Planar { height: 0.0 }).unwrap();
    let mut limits = JointLimits::from_model(&arm, DEFAULT_POSITION_GAIN).unwrap();
    let mut rows = taskstack::stack::Rows::new(arm.nv());
    let config = other.configure(&other.neutral()).unwrap();
    let e = taskstack::stack::Constraint::fill(&mut limits, &config, &mut rows)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("expected length {}, got {}", arm.nv(), other.nq())),
        "{e}"
    );
    // Of another model of the same size (the same URDF read again): refused
    // too, where its limits could differ unseen.
    let again = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    let config = again.configure(&again.neutral()).unwrap();
    let e = taskstack::stack::Constraint::fill(&mut limits, &config, &mut rows)
        .unwrap_err()
        .to_string();
    assert!(e.contains("another model"), "{e}");
    let config = arm.configure(&arm.neutral()).unwrap();
    assert!(taskstack::stack::Constraint::fill(&mut limits, &config, &mut rows).is_ok());
}

/// Mesh collision geometry is not read, and not silently: the model counts
/// a link's meshes, `links_without_bodies` names the links with meshes
/// only (which `from_model` gives no body), and `with_mesh_stand_ins`
/// gives each a capsule to each child's origin, fixed on it, and names
/// those it cannot (no child).
#[test]
fn links_given_as_meshes_are_named_and_can_be_given_stand_ins() {
    // link3's cylinder a mesh, a second mesh on link5 beside its box, the
    // hand's box a mesh, and a mesh on the tool (a leaf link).
    let urdf = ARM7
        .replacen(
            r#"<cylinder radius="0.06" length="0.15"/>"#,
            r#"<mesh filename="package://arm/link3.stl"/>"#,
            1,
        )
        .replacen(
            r#"<geometry><box size="0.09 0.12 0.26"/></geometry>"#,
            r#"<geometry><box size="0.09 0.12 0.26"/></geometry></collision><collision><geometry><mesh filename="l5.dae"/></geometry>"#,
            1,
        )
        .replacen(
            r#"<box size="0.06 0.20 0.07"/>"#,
            r#"<mesh filename="hand.stl" scale="1 1 1"/>"#,
            1,
        )
        .replacen(
            r#"<link name="tool">"#,
            r#"<link name="tool"><collision><geometry><mesh filename="tool.stl"/></geometry></collision>"#,
            1,
        );
    let model = Model::from_urdf_str(&urdf, Base::FIXED).unwrap();
    let meshes = |name: &str| model.collision_meshes(model.frame(name).unwrap()).unwrap();
    assert_eq!((meshes("link3"), meshes("link5"), meshes("link4")), (1, 1, 0));
    assert_eq!(
        RobotShapes::links_without_bodies(&model).unwrap(),
        ["link3", "hand", "tool"]
    );
    let shapes = RobotShapes::from_model(&model).unwrap();
    let link3 = model.frame("link3").unwrap();
    let on_link3 = |s: &RobotShapes| s.bodies().iter().filter(|b| b.frame == link3).count();
    assert_eq!(on_link3(&shapes), 0);
    assert!(shapes.find("link5").is_ok());
    let (with, bare) = shapes.with_mesh_stand_ins(&model, 0.04).unwrap();
    // link3 → link4 and hand → tool; the tool has no child.
    assert_eq!(with.len(), shapes.len() + 2);
    assert_eq!(on_link3(&with), 1);
    assert!(with.find("hand~tool").is_ok());
    assert_eq!(bare, ["tool"]);
    // The stand-in runs from link3's origin to link4's, on link3.
    let body = with.body(with.find("link3~link4").unwrap());
    let config = model.configure(&model.neutral()).unwrap();
    let link4 = model.frame("link4").unwrap();
    let to_child =
        (config.base_from(link3).unwrap().inverse() * config.base_from(link4).unwrap()).translation;
    match body.shape {
        taskstack::geometry::Shape::Capsule(c) => {
            assert!(c.p0.norm() < 1e-12 && (c.p1 - to_child).norm() < 1e-12 && c.radius == 0.04);
        }
        _ => panic!("not a capsule"),
    }
    for radius in [-1.0, f64::NAN, f64::INFINITY] {
        let e = shapes
            .with_mesh_stand_ins(&model, radius)
            .unwrap_err()
            .to_string();
        assert!(e.contains("stand-in radius"), "{e}");
        // Refused before any stand-in is made, on a model without meshes too.
        let plain = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
        assert!(
            RobotShapes::from_model(&plain)
                .unwrap()
                .with_mesh_stand_ins(&plain, radius)
                .is_err()
        );
    }
    // The original model has no meshes to name.
    let plain = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    assert!(RobotShapes::links_without_bodies(&plain).unwrap().is_empty());
}
