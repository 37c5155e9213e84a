//! Every Jacobian against central finite differences of forward kinematics.

mod common;

use common::{BRANCHING, Rng, SKEWED, assert_jacobians_close, finite_difference};
use taskstack::kinematics::{Jacobian, KinematicChain, LinkId, UrdfChain};
use taskstack::robots::yumi_ridgeback::{self, BODY};
use taskstack::spatial::Vec3;

/// Checks the point Jacobians of every link of `chain`, at the link origin
/// and at an offset point, at `configs` seeded random configurations.
fn check_chain(chain: &impl KinematicChain, seed: u64, configs: usize, q_range: f64) {
    let mut rng = Rng::new(seed);
    let mut jac = Jacobian::zeros(chain.dof());
    let names = chain.link_names();
    for _ in 0..configs {
        let q = rng.vector(chain.dof(), q_range);
        for (i, name) in names.iter().enumerate() {
            let link = chain.link_id(name).unwrap();
            assert_eq!(link.index(), i);
            for point in [Vec3::ZERO, rng.vec3(0.2)] {
                chain.point_jacobian(&q, link, point, &mut jac).unwrap();
                let fd = finite_difference(&q, point, |q| chain.link_pose(q, link).unwrap());
                assert_jacobians_close(&jac, &fd, &format!("link {name} at q = {q:?}"));
            }
        }
    }
}

#[test]
fn finite_difference_skewed_chain() {
    let chain = UrdfChain::from_str(SKEWED, None, "tool").unwrap();
    assert_eq!(chain.dof(), 4);
    check_chain(&chain, 1, 20, 1.5);
}

#[test]
fn finite_difference_branching_tree() {
    let chain = UrdfChain::from_str(BRANCHING, None, "l_hand").unwrap();
    check_chain(&chain, 2, 20, 1.5);
    let chain = UrdfChain::from_str(BRANCHING, Some("l_upper"), "l_sensor").unwrap();
    check_chain(&chain, 3, 10, 1.5);
}

#[test]
fn finite_difference_yumi_arms() {
    for tip in [yumi_ridgeback::TCP_L, yumi_ridgeback::TCP_R] {
        let chain = UrdfChain::from_str(yumi_ridgeback::URDF, Some(BODY), tip).unwrap();
        check_chain(&chain, 4, 10, 2.5);
    }
}

#[test]
fn finite_difference_whole_body_world_and_base() {
    let model = yumi_ridgeback::model().unwrap();
    let mut rng = Rng::new(6);
    let mut jac = Jacobian::zeros(model.dof());
    let mut cfg = model.configure(&vec![0.0; model.dof()]).unwrap();
    for _ in 0..10 {
        let q = rng.vector(model.dof(), 2.5);
        cfg.update(&model, &q).unwrap();
        for name in model.frame_names() {
            let frame = model.frame(name).unwrap();
            for point in [Vec3::ZERO, rng.vec3(0.15)] {
                let ctx = format!("frame {name}, point {point:?}, q = {q:?}");
                cfg.jacobian_world(frame, point, &mut jac).unwrap();
                let fd = finite_difference(&q, point, |q| {
                    model.configure(q).unwrap().world_from(frame).unwrap()
                });
                assert_jacobians_close(&jac, &fd, &format!("world: {ctx}"));

                cfg.jacobian_base(frame, point, &mut jac).unwrap();
                let fd = finite_difference(&q, point, |q| {
                    model.configure(q).unwrap().base_from(frame).unwrap()
                });
                assert_jacobians_close(&jac, &fd, &format!("base: {ctx}"));
                for j in model.base_columns() {
                    assert_eq!((jac.linear(j), jac.angular(j)), (Vec3::ZERO, Vec3::ZERO), "{ctx}");
                }
            }
        }
    }
}

#[test]
fn jacobian_of_a_left_frame_has_zero_right_arm_columns() {
    let model = yumi_ridgeback::model().unwrap();
    let q: Vec<f64> = Rng::new(7).vector(model.dof(), 1.0);
    let cfg = model.configure(&q).unwrap();
    let mut jac = Jacobian::zeros(model.dof());
    let tcp_l = model.frame(yumi_ridgeback::TCP_L).unwrap();
    cfg.jacobian_world(tcp_l, Vec3::new(0.01, 0.0, 0.02), &mut jac)
        .unwrap();
    for j in taskstack::robots::yumi_ridgeback::RIGHT_ARM {
        assert_eq!((jac.linear(j), jac.angular(j)), (Vec3::ZERO, Vec3::ZERO));
    }
    for j in taskstack::robots::yumi_ridgeback::LEFT_ARM.chain(model.base_columns()) {
        assert!(
            jac.linear(j).norm() + jac.angular(j).norm() > 1e-3,
            "column {j} is zero"
        );
    }
    // A frame on link 3 is moved by the first three left joints only.
    let link_3 = model.frame("yumi_link_3_l").unwrap();
    cfg.jacobian_base(link_3, Vec3::ZERO, &mut jac).unwrap();
    for j in (3..14).chain(model.base_columns()) {
        assert_eq!(jac.angular(j), Vec3::ZERO, "column {j}");
    }
}

#[test]
fn jacobian_base_columns_are_translations_and_a_yaw_about_the_base() {
    let model = yumi_ridgeback::model().unwrap();
    let q: Vec<f64> = Rng::new(8).vector(model.dof(), 1.0);
    let cfg = model.configure(&q).unwrap();
    let tcp_r = model.frame(yumi_ridgeback::TCP_R).unwrap();
    let mut jac = Jacobian::zeros(model.dof());
    cfg.jacobian_world(tcp_r, Vec3::ZERO, &mut jac).unwrap();
    let [x, y, yaw] = [14, 15, 16];
    assert_eq!(model.base_columns(), x..yaw + 1);
    assert_eq!((jac.linear(x), jac.angular(x)), (Vec3::X, Vec3::ZERO));
    assert_eq!((jac.linear(y), jac.angular(y)), (Vec3::Y, Vec3::ZERO));
    let lever = cfg.world_from(tcp_r).unwrap().translation - cfg.world_from_base().translation;
    assert!((jac.linear(yaw) - Vec3::Z.cross(lever)).norm() < 1e-12);
    assert_eq!(jac.angular(yaw), Vec3::Z);
}

#[test]
fn jacobian_of_the_arm_chain_matches_the_whole_body_in_base_axes() {
    let model = yumi_ridgeback::model().unwrap();
    let q: Vec<f64> = Rng::new(9).vector(model.dof(), 2.0);
    let cfg = model.configure(&q).unwrap();
    let chain = UrdfChain::from_str(yumi_ridgeback::URDF, Some(yumi_ridgeback::BODY), "yumi_tcp_r").unwrap();
    let link: LinkId = chain.link_id("yumi_link_6_r").unwrap();
    let point = Vec3::new(0.02, -0.03, 0.05);
    let mut arm = Jacobian::zeros(7);
    chain
        .point_jacobian(
            &q[taskstack::robots::yumi_ridgeback::RIGHT_ARM],
            link,
            point,
            &mut arm,
        )
        .unwrap();
    let mut whole = Jacobian::zeros(17);
    cfg.jacobian_base(model.frame("yumi_link_6_r").unwrap(), point, &mut whole)
        .unwrap();
    let r = yumi_ridgeback::base_from_body(&model).unwrap().rotation;
    for (k, j) in taskstack::robots::yumi_ridgeback::RIGHT_ARM.enumerate() {
        assert!((r * arm.linear(k) - whole.linear(j)).norm() < 1e-12);
        assert!((r * arm.angular(k) - whole.angular(j)).norm() < 1e-12);
    }
}

#[test]
fn rate_rows_are_the_normal_times_the_finite_difference_jacobian() {
    let model = yumi_ridgeback::model().unwrap();
    let mut rng = Rng::new(8);
    let mut cfg = model.configure(&vec![0.0; model.dof()]).unwrap();
    let mut row = vec![0.0; model.dof()];
    for _ in 0..10 {
        let q = rng.vector(model.dof(), 2.5);
        cfg.update(&model, &q).unwrap();
        for name in model.frame_names() {
            let frame = model.frame(name).unwrap();
            let point = rng.vec3(0.15);
            let Some(normal) = rng.vec3(1.0).try_normalize() else {
                continue;
            };
            let ctx = format!("frame {name}, point {point:?}, q = {q:?}");
            // In the world: the row replaces the point Jacobian.
            let p_world = cfg.world_from(frame).unwrap().transform_point(point);
            cfg.rate_world(frame, p_world, normal, &mut row).unwrap();
            let fd = finite_difference(&q, point, |q| {
                model.configure(q).unwrap().world_from(frame).unwrap()
            });
            for (j, r) in row.iter().enumerate() {
                let expected = normal.dot(fd.linear(j));
                assert!(
                    (r - expected).abs() < 1e-6,
                    "world column {j}: {r} vs {expected}; {ctx}"
                );
            }
            // Relative to the base, added to what is there, scaled.
            let p_base = cfg.base_from(frame).unwrap().transform_point(point);
            row.fill(1.0);
            cfg.add_rate_base(frame, p_base, normal, -2.0, &mut row).unwrap();
            let fd = finite_difference(&q, point, |q| {
                model.configure(q).unwrap().base_from(frame).unwrap()
            });
            for (j, r) in row.iter().enumerate() {
                let expected = 1.0 - 2.0 * normal.dot(fd.linear(j));
                assert!(
                    (r - expected).abs() < 2e-6,
                    "base column {j}: {r} vs {expected}; {ctx}"
                );
            }
        }
    }
    let frame = model.frame(yumi_ridgeback::TCP_R).unwrap();
    assert!(cfg.rate_world(frame, Vec3::ZERO, Vec3::X, &mut row[1..]).is_err());
}
