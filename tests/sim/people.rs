//! People walking their paths.

use taskstack::sim::{Person, SLOW_STRETCH, Walk};
use taskstack::spatial::Vec3;

fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
    (a - b).norm() < tol
}

#[test]
fn a_person_walks_at_the_given_speeds_pauses_and_finishes() {
    let walk = Walk::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]], vec![0.5, 1.0])
        .unwrap()
        .with_pauses(vec![0.0, 1.0, 0.5])
        .unwrap();
    assert!((walk.duration() - 5.5).abs() < 1e-12);
    let mut p = Person::new(walk);
    p.step(3.0);
    assert!(!p.started() && p.position() == Vec3::ZERO, "moves before start");
    p.start();
    let dt = 0.01;
    let mut t = 0.0;
    let mut at = |p: &mut Person, until: f64| {
        while t < until - 1e-9 {
            p.step(dt);
            t += dt;
        }
    };
    at(&mut p, 1.0);
    assert!(
        close(p.position(), Vec3::new(0.5, 0.0, 0.0), 1e-9),
        "{:?}",
        p.position()
    );
    assert!(close(p.velocity(), Vec3::new(0.5, 0.0, 0.0), 1e-12));
    at(&mut p, 2.5);
    assert!(close(p.position(), Vec3::new(1.0, 0.0, 0.0), 1e-9), "pausing");
    assert_eq!(p.velocity(), Vec3::ZERO);
    at(&mut p, 4.0);
    assert!(
        close(p.position(), Vec3::new(1.0, 1.0, 0.0), 1e-9),
        "{:?}",
        p.position()
    );
    assert!(close(p.velocity(), Vec3::new(0.0, 1.0, 0.0), 1e-12));
    at(&mut p, 5.3);
    assert!(close(p.position(), Vec3::new(1.0, 2.0, 0.0), 1e-9) && !p.finished());
    at(&mut p, 5.6);
    assert!(p.finished() && p.velocity() == Vec3::ZERO);
    let c = p.shape();
    assert_eq!((c.radius, c.p0.z, c.p1.z), (0.25, 0.25, 1.8 - 0.25));
}

#[test]
fn one_long_step_crosses_several_waypoints() {
    let walk = Walk::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], vec![1.0, 2.0]).unwrap();
    let mut p = Person::new(walk);
    p.start();
    p.step(1.25);
    assert!(
        close(p.position(), Vec3::new(1.0, 0.5, 0.0), 1e-12),
        "{:?}",
        p.position()
    );
}

#[test]
fn the_tangential_pass_comes_within_the_requested_distance() {
    let point = [0.5, -0.3];
    let clearance = 0.15;
    let offset = clearance + Person::DEFAULT_RADIUS;
    let walk = Walk::passing(point, [1.0, 1.0], offset, 1.0, 2.0).unwrap();
    let mut p = Person::new(walk);
    p.start();
    let target = Vec3::new(point[0], point[1], 0.0);
    let (mut min, mut min_surface) = (f64::INFINITY, f64::INFINITY);
    let mut left_side = false;
    while !p.finished() {
        p.step(0.001);
        let d = (p.position() - target).norm();
        if d < min {
            min = d;
            // Offset > 0 passes with the point on the walker's right.
            let v = p.velocity();
            let w = target - p.position();
            left_side = v.x * w.y - v.y * w.x > 0.0;
        }
        let c = p.shape();
        let at_height = Vec3::new(point[0], point[1], 1.0);
        let axis_point = Vec3::new(c.p0.x, c.p0.y, 1.0);
        min_surface = min_surface.min((axis_point - at_height).norm() - c.radius);
        assert!((p.velocity().norm() - 1.0).abs() < 1e-12 || p.finished());
    }
    assert!((min - offset).abs() < 1e-3, "closest {min}");
    assert!((min_surface - clearance).abs() < 1e-3, "surface {min_surface}");
    assert!(!left_side, "the point should be on the walker's right");
}

#[test]
fn the_approach_slows_over_the_last_half_metre_lingers_then_leaves() {
    let (from, target) = ([3.0, 2.0], [0.0, 0.0]);
    let stop = 0.10 + Person::DEFAULT_RADIUS;
    let walk = Walk::approach(from, target, stop, 1.0, 0.3, 1.0).unwrap();
    let mut p = Person::new(walk);
    p.start();
    let dt = 0.001;
    let (mut min, mut lingered, mut t) = (f64::INFINITY, 0.0, 0.0);
    let mut left_again = false;
    while !p.finished() {
        let before = p.position().norm();
        p.step(dt);
        t += dt;
        let d = p.position().norm();
        min = min.min(d);
        let speed = p.velocity().norm();
        if d < before - 1e-12 && (d - stop).abs() > 1e-9 {
            // Approaching: cruise until the last half metre, then slow.
            let expected = if d < stop + SLOW_STRETCH - 1e-9 { 0.3 } else { 1.0 };
            assert!((speed - expected).abs() < 1e-12, "speed {speed} at {d}");
        }
        if (d - stop).abs() < 1e-9 && speed == 0.0 {
            lingered += dt;
        }
        left_again |= d > before + 1e-12 && (speed - 1.0).abs() < 1e-12;
        assert!(t < 20.0, "never finished");
    }
    assert!((min - stop).abs() < 1e-9, "closest {min}");
    assert!((lingered - 1.0).abs() < 2.0 * dt, "lingered {lingered}");
    assert!(left_again);
    assert!(close(p.position(), Vec3::new(3.0, 2.0, 0.0), 1e-9));
    let expected = (13f64.sqrt() - stop - 0.5) / 1.0 + 0.5 / 0.3 + 1.0 + (13f64.sqrt() - stop);
    assert!((t - expected).abs() < 2.0 * dt, "took {t}, expected {expected}");
}

#[test]
fn bad_walks_are_rejected() {
    assert!(Walk::new(vec![], vec![]).is_err());
    assert!(Walk::new(vec![[0.0, 0.0], [1.0, 0.0]], vec![]).is_err());
    assert!(Walk::new(vec![[0.0, 0.0], [1.0, 0.0]], vec![0.0]).is_err());
    assert!(Walk::new(vec![[f64::NAN, 0.0]], vec![]).is_err());
    assert!(
        Walk::standing([0.0, 0.0])
            .unwrap()
            .with_pauses(vec![-1.0])
            .is_err()
    );
    assert!(Walk::passing([0.0, 0.0], [0.0, 0.0], 0.5, 1.0, 1.0).is_err());
    assert!(Walk::approach([0.2, 0.0], [0.0, 0.0], 0.3, 1.0, 0.3, 1.0).is_err());
    assert!(
        Person::new(Walk::standing([0.0, 0.0]).unwrap())
            .with_size(1.0, 1.5)
            .is_err()
    );
}
