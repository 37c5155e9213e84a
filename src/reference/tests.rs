use super::*;
use crate::spatial::Mat3;
use approx::assert_relative_eq;
use std::f64::consts::{PI, TAU};

const DT: f64 = 0.008;

fn generator(start: Pose, target: Pose) -> ReferenceGenerator {
    let mut g = ReferenceGenerator::new(start, ReferenceParams::default()).unwrap();
    g.set_target(target).unwrap();
    g
}

fn skewed_axis() -> Vec3 {
    Vec3::new(0.3, -0.8, 0.52).try_normalize().unwrap()
}

#[test]
fn default_gains_give_poles_minus_one_and_minus_four() {
    let p = ReferenceParams::default();
    assert_eq!((p.alpha, p.beta), (5.0, 0.8));
    let (slow, fast) = p.poles();
    assert_relative_eq!(slow, -1.0, epsilon = 1e-12);
    assert_relative_eq!(fast, -4.0, epsilon = 1e-12);
}

#[test]
fn translation_from_rest_has_no_overshoot_and_follows_the_continuous_solution() {
    let start = Pose::from_translation(Vec3::new(0.1, 0.2, 0.3));
    let target = Pose::from_translation(Vec3::new(0.4, -0.3, 0.5));
    let mut g = generator(start, target);
    let e0 = g.position_error();
    let dir = e0.try_normalize().unwrap();
    let mut prev = e0.norm();
    let mut worst_model_gap: f64 = 0.0;
    for k in 1..=2500 {
        g.step(DT).unwrap();
        let e = g.position_error();
        // Along the initial error direction the error keeps its sign...
        assert!(e.dot(dir) >= 0.0, "overshoot at step {k}: {e:?}");
        // ...and its norm never grows.
        assert!(e.norm() <= prev, "error grew at step {k}");
        // It stays on the initial line.
        assert!(e.cross(dir).norm() < 1e-12);
        prev = e.norm();
        // Continuous solution from rest: e(t) = e0 (4/3 e^{−t} − 1/3 e^{−4t}).
        let t = k as f64 * DT;
        let model = e0.norm() * (4.0 / 3.0 * (-t).exp() - 1.0 / 3.0 * (-4.0 * t).exp());
        worst_model_gap = worst_model_gap.max((e.norm() - model).abs());
    }
    assert!(
        worst_model_gap < 0.01 * e0.norm(),
        "discrete motion departs from eq. (11): {worst_model_gap}"
    );
}

#[test]
fn rotation_of_170_degrees_about_a_skewed_axis_has_no_overshoot() {
    let q0 = Quat::from_axis_angle(Vec3::new(0.0, 0.6, 0.8), 0.7);
    let axis = skewed_axis();
    let start = Pose::from_parts(Vec3::ZERO, q0);
    let qt = Quat::from_axis_angle(axis, 170f64.to_radians()) * q0;
    let mut g = generator(start, Pose::from_parts(Vec3::ZERO, qt));
    // Q_e = Q_d ⊗ Q_T⁻¹ starts as a rotation of 170° about −axis.
    assert_relative_eq!(g.orientation_error_angle(), 170f64.to_radians(), epsilon = 1e-9);
    let e_dir = g.orientation_error().try_normalize().unwrap();
    assert!(e_dir.dot(axis) < -0.999_999);
    let mut prev = g.orientation_error_angle();
    for k in 1..=3000 {
        let r = g.step(DT).unwrap();
        let e = g.orientation_error();
        let angle = g.orientation_error_angle();
        assert!(e.dot(e_dir) >= 0.0, "overshoot at step {k}");
        assert!(angle <= prev + 1e-12, "angle grew at step {k}: {prev} -> {angle}");
        // The motion stays about the initial axis, in the task frame.
        assert!(r.angular_velocity.cross(axis).norm() < 1e-9);
        prev = angle;
    }
    assert!(g.reached(1e-9, 1e-6), "angle left: {prev}");
}

#[test]
fn quaternion_stays_unit_over_many_steps() {
    let start = Pose::from_xyz_rpy([0.0; 3], [0.3, -0.2, 1.0]);
    let mut g = generator(start, Pose::from_xyz_rpy([1.0, 0.0, 0.0], [-2.0, 1.0, 3.0]));
    let mut worst: f64 = 0.0;
    for k in 0..5000 {
        // Keep it moving: a new target every second.
        if k % 125 == 0 {
            let a = k as f64 * 1e-3;
            g.set_target(Pose::from_xyz_rpy(
                [a, -a, 0.5],
                [3.0 * a, -2.0 + a, 1.0 - 4.0 * a],
            ))
            .unwrap();
        }
        let r = g.step(DT).unwrap();
        worst = worst.max((r.orientation.norm() - 1.0).abs());
    }
    assert!(worst < 1e-12, "quaternion norm drifted by {worst}");
}

#[test]
fn converges_at_the_slow_pole_and_velocities_vanish() {
    let start = Pose::from_xyz_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
    let target = Pose::from_xyz_rpy([0.3, 0.2, -0.1], [0.4, -0.3, 0.5]);
    let mut g = generator(start, target);
    let run = |g: &mut ReferenceGenerator, seconds: f64| {
        for _ in 0..(seconds / DT).round() as usize {
            g.step(DT).unwrap();
        }
    };
    run(&mut g, 5.0);
    let (p5, o5) = (g.position_error().norm(), g.orientation_error().norm());
    assert!(p5 < 0.01 && o5 < 0.01, "after 5 s: {p5} m, {o5} rad");
    run(&mut g, 1.0);
    // One more second at the slow pole −1 s⁻¹ divides the error by e.
    let ratio = g.position_error().norm() / p5;
    assert_relative_eq!(ratio, (-1.0f64).exp(), max_relative = 0.01);
    run(&mut g, 9.0);
    assert!(g.reached(1e-6, 1e-6), "{:?}", g.position_error());
    let r = g.current();
    assert!(r.linear_velocity.norm() < 1e-6 && r.angular_velocity.norm() < 1e-6);
    // At the target, the reference stays put.
    let before = g.current();
    for _ in 0..100 {
        g.step(DT).unwrap();
    }
    assert!((g.current().position - before.position).norm() < 1e-7);
}

#[test]
fn long_steps_are_split_and_agree_with_short_ones() {
    let target = Pose::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    let mut a = generator(Pose::IDENTITY, target);
    let mut b = generator(Pose::IDENTITY, target);
    a.step(0.08).unwrap();
    for _ in 0..8 {
        b.step(0.01).unwrap();
    }
    assert!((a.current().position - b.current().position).norm() < 1e-14);
}

#[test]
fn invalid_parameters_are_rejected() {
    for (alpha, beta) in [
        (0.0, 0.8),
        (-5.0, 0.8),
        (5.0, 0.0),
        (f64::NAN, 0.8),
        (5.0, f64::INFINITY),
    ] {
        let e = ReferenceGenerator::new(Pose::IDENTITY, ReferenceParams { alpha, beta }).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
        let e = PlanarReferenceGenerator::new([0.0; 3], ReferenceParams { alpha, beta }).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
    }
    let mut g = ReferenceGenerator::new(Pose::IDENTITY, ReferenceParams::default()).unwrap();
    let bad = Pose::from_translation(Vec3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(g.set_target(bad), Err(Error::NonFinite { .. })));
    assert!(matches!(g.reset(bad), Err(Error::NonFinite { .. })));
    assert!(ReferenceGenerator::new(bad, ReferenceParams::default()).is_err());
    let mut rot = Mat3::IDENTITY;
    rot.m[0][1] = f64::INFINITY;
    assert!(g.set_target(Pose::new(rot, Vec3::ZERO)).is_err());
    for dt in [0.0, -0.008, f64::NAN, f64::INFINITY, 2.0] {
        assert!(
            matches!(g.step(dt), Err(Error::InvalidParameter { .. })),
            "dt = {dt}"
        );
    }
    assert_eq!(g.target(), Pose::IDENTITY);
}

#[test]
fn reset_puts_the_reference_at_rest_and_keeps_the_target() {
    let target = Pose::from_translation(Vec3::new(1.0, 0.0, 0.0));
    let mut g = generator(Pose::IDENTITY, target);
    for _ in 0..50 {
        g.step(DT).unwrap();
    }
    assert!(g.current().linear_velocity.norm() > 0.0);
    let here = Pose::from_translation(Vec3::new(0.0, 1.0, 0.0));
    g.reset(here).unwrap();
    assert_eq!(g.current().linear_velocity, Vec3::ZERO);
    assert_eq!(g.current().position, here.translation);
    assert_eq!(g.target().translation, target.translation);
}

#[test]
fn wrap_angle_maps_to_the_half_open_interval() {
    assert_relative_eq!(wrap_angle(PI), PI);
    assert_relative_eq!(wrap_angle(-PI), PI);
    assert_relative_eq!(wrap_angle(3.0 * PI / 2.0), -PI / 2.0, epsilon = 1e-15);
    assert_relative_eq!(wrap_angle(-0.25), -0.25);
    assert_relative_eq!(wrap_angle(7.0 * TAU + 0.5), 0.5, epsilon = 1e-12);
}

#[test]
fn planar_reference_turns_the_short_way_without_overshoot() {
    let mut g = PlanarReferenceGenerator::new([0.0, 0.0, 3.0], ReferenceParams::default()).unwrap();
    g.set_target([1.0, -0.5, -3.0]).unwrap();
    let e0 = g.error();
    // 3 → −3 is 2π − 6 ≈ 0.28 rad forwards, not 6 rad backwards.
    assert_relative_eq!(e0[2], 6.0 - TAU, epsilon = 1e-12);
    let mut prev = e0;
    for _ in 0..2500 {
        let r = g.step(DT).unwrap();
        let e = g.error();
        for i in 0..3 {
            assert!(e[i] * e0[i] >= 0.0 && e[i].abs() <= prev[i].abs(), "axis {i}");
        }
        assert!(r.velocity[2] >= 0.0);
        prev = e;
    }
    assert!(g.reached(1e-6, 1e-6), "{prev:?}");
    // The yaw is continuous: it ends near 3 + 0.283, not at −3.
    assert_relative_eq!(g.current().pose[2], TAU - 3.0, epsilon = 1e-6);
    assert!(g.current().velocity.iter().all(|v| v.abs() < 1e-6));
}

/// The documented discrete step on one coordinate, written out here: the
/// error `e` and rate `v` after `dt`, in `⌈dt / 10 ms⌉` equal sub-steps
/// `v ← (v − h α β e) / (1 + h α)`, `e ← e + h v`.
fn recurrence(params: ReferenceParams, e: f64, v: f64, dt: f64) -> (f64, f64) {
    let ReferenceParams { alpha, beta } = params;
    let n = (dt / 0.01).ceil().max(1.0) as usize;
    let h = dt / n as f64;
    let (mut e, mut v) = (e, v);
    for _ in 0..n {
        v = (v - h * alpha * beta * e) / (1.0 + h * alpha);
        e += h * v;
    }
    (e, v)
}

/// Step lengths cycled through by the recurrence tests: one sub-step, a
/// period split in three, one split in ten.
const STEPS: [f64; 3] = [0.008, 0.025, 0.1];

/// Other gains than the defaults, still overdamped: poles −1.5 ± √0.45.
fn other_gains() -> ReferenceParams {
    ReferenceParams {
        alpha: 3.0,
        beta: 0.6,
    }
}

#[test]
fn translation_follows_the_semi_implicit_recurrence_exactly() {
    for params in [ReferenceParams::default(), other_gains()] {
        let start = Pose::from_translation(Vec3::new(0.1, 0.2, 0.3));
        let target = Pose::from_translation(Vec3::new(0.4, -0.3, 0.5));
        let mut g = ReferenceGenerator::new(start, params).unwrap();
        g.set_target(target).unwrap();
        let mut model = [0, 1, 2].map(|i| (g.position_error()[i], 0.0));
        for k in 0..600 {
            let dt = STEPS[k % 3];
            let r = g.step(dt).unwrap();
            let (e, v) = (g.position_error(), r.linear_velocity);
            for i in 0..3 {
                model[i] = recurrence(params, model[i].0, model[i].1, dt);
                assert!(
                    (e[i] - model[i].0).abs() < 1e-12 && (v[i] - model[i].1).abs() < 1e-12,
                    "{params:?}, step {k}, axis {i}: error {} rate {} against {:?}",
                    e[i],
                    v[i],
                    model[i]
                );
            }
        }
    }
}

#[test]
fn rotation_angle_follows_the_semi_implicit_recurrence_exactly() {
    // About a fixed axis u, Q_e = exp(θ u) and its error vector is
    // f(θ) · u, f = sin θ up to a quarter turn and 2 − sin θ past it: θ
    // obeys the recurrence with the stiffness term h α β f(θ), and
    // ω_d = ω u.
    let f = |theta: f64| {
        if theta <= std::f64::consts::FRAC_PI_2 {
            theta.sin()
        } else {
            2.0 - theta.sin()
        }
    };
    let params = other_gains();
    let ReferenceParams { alpha, beta } = params;
    let axis = skewed_axis();
    let target = Quat::from_axis_angle(Vec3::new(0.0, 0.6, 0.8), 0.7);
    let theta0 = 2.5;
    let start = Quat::from_axis_angle(axis, theta0) * target;
    let mut g = ReferenceGenerator::new(Pose::from_parts(Vec3::ZERO, start), params).unwrap();
    g.set_target(Pose::from_parts(Vec3::ZERO, target)).unwrap();
    let (mut theta, mut omega) = (theta0, 0.0);
    for k in 0..600 {
        let dt = STEPS[k % 3];
        let r = g.step(dt).unwrap();
        let n = (dt / 0.01).ceil() as usize;
        let h = dt / n as f64;
        for _ in 0..n {
            omega = (omega - h * alpha * beta * f(theta)) / (1.0 + h * alpha);
            theta += h * omega;
        }
        let e = g.orientation_error();
        assert!(
            (e - axis * f(theta)).norm() < 1e-12,
            "step {k}: error {e:?}, recurrence θ = {theta}"
        );
        assert!(
            (r.angular_velocity - axis * omega).norm() < 1e-12,
            "step {k}: ω_d {:?}, recurrence ω = {omega}",
            r.angular_velocity
        );
    }
    assert!(theta < 0.1, "θ = {theta} after 600 steps");
}

#[test]
fn planar_reference_follows_the_semi_implicit_recurrence_exactly() {
    for params in [ReferenceParams::default(), other_gains()] {
        // The yaw error starts wrapped: 3 → −3 is 2π − 6 forwards.
        let mut g = PlanarReferenceGenerator::new([0.2, -0.1, 3.0], params).unwrap();
        g.set_target([1.0, -0.5, -3.0]).unwrap();
        let mut model = g.error().map(|e| (e, 0.0));
        for k in 0..600 {
            let dt = STEPS[k % 3];
            let r = g.step(dt).unwrap();
            let e = g.error();
            for i in 0..3 {
                model[i] = recurrence(params, model[i].0, model[i].1, dt);
                assert!(
                    (e[i] - model[i].0).abs() < 1e-12 && (r.velocity[i] - model[i].1).abs() < 1e-12,
                    "{params:?}, step {k}, coordinate {i}: error {} rate {} against {:?}",
                    e[i],
                    r.velocity[i],
                    model[i]
                );
            }
        }
    }
}

#[test]
fn discrete_poles_are_those_of_the_semi_implicit_step() {
    // One sub-step h maps (e, v) linearly: with d = 1 / (1 + h α),
    //   v' = d (v − h α β e),  e' = e + h v',
    // a matrix of trace 1 + d (1 − h² α β) and determinant d. Its
    // eigenvalues are the discrete poles: real, in (0, 1) (overdamped),
    // and, a first-order scheme's, within h² α |s| of e^{s h} for the
    // continuous poles s.
    for params in [ReferenceParams::default(), other_gains()] {
        let ReferenceParams { alpha, beta } = params;
        let h = 0.008;
        let d = 1.0 / (1.0 + h * alpha);
        let trace = 1.0 + d * (1.0 - h * h * alpha * beta);
        let disc = trace * trace - 4.0 * d;
        assert!(disc > 0.0, "{params:?}: complex discrete poles");
        let z = [0.5 * (trace + disc.sqrt()), 0.5 * (trace - disc.sqrt())];
        let (slow, fast) = params.poles();
        for (z, s) in z.into_iter().zip([slow, fast]) {
            assert!(z > 0.0 && z < 1.0, "{params:?}: pole {z}");
            assert!(
                (z - (s * h).exp()).abs() < h * h * alpha * s.abs(),
                "{params:?}: discrete pole {z} against e^(sh) = {}",
                (s * h).exp()
            );
        }
        let mut g = PlanarReferenceGenerator::new([0.0; 3], params).unwrap();
        g.set_target([1.0, -2.0, 0.5]).unwrap();
        let mut e = vec![g.error()];
        for _ in 0..400 {
            g.step(h).unwrap();
            e.push(g.error());
        }
        // Each coordinate's error is c₁ z₁ᵏ + c₂ z₂ᵏ, fitted on its first
        // two values.
        for i in 0..3 {
            let c2 = (e[1][i] - z[0] * e[0][i]) / (z[1] - z[0]);
            let c1 = e[0][i] - c2;
            for (k, ek) in e.iter().enumerate() {
                let modal = c1 * z[0].powi(k as i32) + c2 * z[1].powi(k as i32);
                assert!(
                    (ek[i] - modal).abs() < 1e-12,
                    "{params:?}, step {k}, coordinate {i}: {} against {modal}",
                    ek[i]
                );
            }
        }
    }
}

#[test]
fn poles_are_the_roots_of_the_characteristic_polynomial() {
    // s² + 6 s + 6: −3 ± √3.
    let p = ReferenceParams {
        alpha: 6.0,
        beta: 1.0,
    };
    let (slow, fast) = p.poles();
    assert!((slow - (-3.0 + 3f64.sqrt())).abs() < 1e-14, "{slow}");
    assert!((fast - (-3.0 - 3f64.sqrt())).abs() < 1e-14, "{fast}");
    for s in [slow, fast] {
        assert!((s * s + p.alpha * s + p.alpha * p.beta).abs() < 1e-12);
    }
    // β = α / 4: a double pole at −α / 2.
    let p = ReferenceParams {
        alpha: 4.0,
        beta: 1.0,
    };
    assert_eq!(p.poles(), (-2.0, -2.0));
    // Underdamped (β > α / 4): the common real part −α / 2.
    let p = ReferenceParams {
        alpha: 2.0,
        beta: 3.0,
    };
    assert_eq!(p.poles(), (-1.0, -1.0));
}
