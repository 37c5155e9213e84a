//! The closed-form point queries, bounds and cone views.

use super::super::points::nearest_on_box;
use super::super::*;
use crate::spatial::{Mat3, Pose};

#[test]
fn closed_form_box_distance_agrees_with_parry() {
    let b = Cuboid::new(
        Pose::new(Mat3::from_rpy(0.3, -0.2, 0.9), Vec3::new(0.1, -0.4, 0.7)),
        Vec3::new(0.3, 0.2, 0.5),
    )
    .unwrap();
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..2000 {
        let p = Vec3::new(next(), next() - 0.4, next() + 0.7);
        let (q, d) = nearest_on_box(p, &b);
        let reference = point_cuboid(p, &b);
        assert!(
            (d - reference.distance).abs() < 1e-9,
            "{d} vs {}",
            reference.distance
        );
        assert!((q - reference.point_b).norm() < 1e-9);
    }
}

fn assert_near(a: Vec3, b: Vec3, eps: f64) {
    assert!((a - b).norm() <= eps, "{a:?} vs {b:?}");
}

/// A box turned a quarter about z: its local x runs along the world's y, so
/// in `{w}` it spans x ∈ [0.9, 1.1], y ∈ [−0.3, 0.3], z ∈ [−0.2, 0.2].
fn quarter_turned_box() -> Cuboid {
    Cuboid::new(
        Pose::new(Mat3::rot_z(std::f64::consts::FRAC_PI_2), Vec3::new(1.0, 0.0, 0.0)),
        Vec3::new(0.3, 0.1, 0.2),
    )
    .unwrap()
}

#[test]
fn nearest_point_on_a_box_outside_inside_and_on_a_face() {
    let b = quarter_turned_box();
    let shape = Shape::Cuboid(b);
    // Outside, facing the +x face (the box's local −y face).
    let (q, d) = nearest_point(Vec3::new(1.5, 0.1, 0.0), &shape);
    assert_near(q, Vec3::new(1.1, 0.1, 0.0), 1e-12);
    assert!((d - 0.4).abs() < 1e-12, "{d}");
    // Outside a corner: every coordinate clamped.
    let (q, d) = nearest_point(Vec3::new(1.4, 0.7, 0.6), &shape);
    assert_near(q, Vec3::new(1.1, 0.3, 0.2), 1e-12);
    assert!((d - 0.41f64.sqrt()).abs() < 1e-12, "{d}");
    // Inside, 0.05 from the +x face and farther from every other: out
    // through that face, negative distance.
    let (q, d) = nearest_point(Vec3::new(1.05, 0.02, -0.01), &shape);
    assert_near(q, Vec3::new(1.1, 0.02, -0.01), 1e-12);
    assert!((d + 0.05).abs() < 1e-12, "{d}");
    // Inside, nearest to the −y face (the box's local −x face).
    let (q, d) = nearest_point(Vec3::new(1.0, -0.25, 0.0), &shape);
    assert_near(q, Vec3::new(1.0, -0.3, 0.0), 1e-12);
    assert!((d + 0.05).abs() < 1e-12, "{d}");
    // On the top face: the point itself, at distance 0.
    let p = Vec3::new(0.95, 0.1, 0.2);
    let (q, d) = nearest_point(p, &shape);
    assert_near(q, p, 1e-12);
    assert!(d.abs() < 1e-12, "{d}");
    assert_eq!(point_distance(p, &shape), d);
    // With the inverse pose given, the same answers.
    let inverse = b.frame_from_box.inverse();
    for p in [
        Vec3::new(1.5, 0.1, 0.0),
        Vec3::new(1.05, 0.02, -0.01),
        Vec3::new(0.0, 2.0, -1.0),
    ] {
        assert_eq!(nearest_on_box_from(p, &b, &inverse), nearest_point(p, &shape));
    }
}

#[test]
fn nearest_point_on_a_capsule_beside_beyond_and_inside() {
    let shape = Shape::Capsule(Capsule::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), 0.1).unwrap());
    let (q, d) = nearest_point(Vec3::new(0.5, 0.0, 0.5), &shape);
    assert_near(q, Vec3::new(0.1, 0.0, 0.5), 1e-12);
    assert!((d - 0.4).abs() < 1e-12, "{d}");
    // Beyond an end: the end cap.
    let (q, d) = nearest_point(Vec3::new(0.0, 0.0, 1.5), &shape);
    assert_near(q, Vec3::new(0.0, 0.0, 1.1), 1e-12);
    assert!((d - 0.4).abs() < 1e-12, "{d}");
    // Inside, 0.05 off the axis along (0.6, 0.8, 0).
    let (q, d) = nearest_point(Vec3::new(0.03, 0.04, 0.2), &shape);
    assert_near(q, Vec3::new(0.06, 0.08, 0.2), 1e-12);
    assert!((d + 0.05).abs() < 1e-12, "{d}");
    assert_eq!(point_distance(Vec3::new(0.03, 0.04, 0.2), &shape), d);
}

#[test]
fn aligned_box_row_is_the_gap_and_the_base_columns_of_the_nearest_point() {
    let (centre, half) = (Vec3::new(0.2, 0.0, 0.3), Vec3::new(0.5, 0.4, 0.3));
    // Beside the +x face: the normal is −x, the nearest point on the x axis
    // of the base, so turning the base does not move it along the normal.
    let (gap, row) = aligned_box_row(Vec3::new(1.0, 0.0, 0.0), centre, half).unwrap();
    assert!((gap - 0.5).abs() < 1e-15, "{gap}");
    assert_eq!(row, [-1.0, 0.0, 0.0]);
    // Off a vertical edge: the normal (−0.5, −0.2, 0)/g from the point to
    // the edge point (0.7, 0.4) — yaw column n·(ẑ × p) = 0.06/g.
    let (gap, row) = aligned_box_row(Vec3::new(1.0, 0.6, 0.0), centre, half).unwrap();
    let g = 0.29f64.sqrt();
    assert!((gap - g).abs() < 1e-15, "{gap}");
    for (got, want) in row.iter().zip([-0.5 / g, -0.2 / g, 0.06 / g]) {
        assert!((got - want).abs() < 1e-12, "{row:?}");
    }
    // Inside, nearer the −y face (depth 0.2) than the +x face (0.4) and
    // nearer still the top (0.3 − 0.25): minus the depth of the side face,
    // the normal from the face's point (0.1, −0.4) to the point, +y.
    let (gap, row) = aligned_box_row(Vec3::new(0.1, -0.2, 0.25), centre, half).unwrap();
    assert!((gap + 0.2).abs() < 1e-15, "{gap}");
    assert_eq!(row, [0.0, 1.0, 0.2 + 0.1]);
    // Nearer the +x face: the normal −x, through the face's point (0.45, 0.3).
    let (gap, row) = aligned_box_row(Vec3::new(0.45, 0.3, 0.0), centre, half).unwrap();
    assert!((gap + 0.05).abs() < 1e-15, "{gap}");
    assert_eq!(row, [-1.0, 0.0, 0.3]);
    // On the surface: no row.
    assert_eq!(aligned_box_row(Vec3::new(0.5, 0.0, 0.0), centre, half), None);
    assert_eq!(aligned_box_row(Vec3::new(0.1, -0.2, 0.3), centre, half), None);
    assert_eq!([unit(0), unit(1), unit(2)], [Vec3::X, Vec3::Y, Vec3::Z]);
}

#[test]
fn cone_reading_hits_off_axis_only_with_the_cone_and_within_range() {
    let (origin, dir) = (Vec3::ZERO, Vec3::X);
    // A wall ahead: the axis meets it at 0.9, and so does the cone (its
    // rays are longer).
    let wall = Shape::Cuboid(
        Cuboid::new(
            Pose::from_translation(Vec3::new(1.0, 0.0, 0.0)),
            Vec3::new(0.1, 0.5, 0.5),
        )
        .unwrap(),
    );
    assert_eq!(cone_reading(origin, dir, 0.0, &wall, 5.0), Some(0.9));
    let t = cone_reading(origin, dir, 0.5, &wall, 5.0).unwrap();
    assert!((t - 0.9).abs() < 1e-12, "{t}");
    assert_eq!(cone_reading(origin, dir, 0.0, &wall, 0.5), None);
    // A small box off the axis: the axis misses it; the cone's outer ring
    // ray along (1, 0.5, 0) enters its near face at 0.9 √1.25.
    let small = Shape::Cuboid(
        Cuboid::new(
            Pose::from_translation(Vec3::new(1.0, 0.4, 0.0)),
            Vec3::new(0.1, 0.1, 0.1),
        )
        .unwrap(),
    );
    assert_eq!(cone_reading(origin, dir, 0.0, &small, 5.0), None);
    let t = cone_reading(origin, dir, 0.5, &small, 5.0).unwrap();
    assert!((t - 0.9 * 1.25f64.sqrt()).abs() < 1e-9, "{t}");
    // A narrower cone (its rays at most 0.25 off per metre) misses it.
    assert_eq!(cone_reading(origin, dir, 0.25, &small, 5.0), None);
    // Out of range.
    assert_eq!(cone_reading(origin, dir, 0.5, &small, 1.0), None);
    // Behind the sensor.
    assert_eq!(cone_reading(origin, -dir, 0.5, &small, 5.0), None);
}

/// The cheap reject of `cone_reading` drops only shapes no ray meets: over
/// random boxes and capsules near and far, at random ranges, the reading
/// equals the nearest hit of the axis and the two rings of 8 rays cast one
/// by one.
#[test]
fn cone_reading_is_the_nearest_hit_of_its_rays_near_or_far() {
    let mut seed = 11u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut hits, mut misses) = (0, 0);
    for case in 0..4000 {
        let origin = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        let dir = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5)
            .try_normalize()
            .unwrap();
        let tan_half = 0.05 + 0.5 * next();
        let range = 0.2 + 3.0 * next();
        // Anywhere, or along the cone's axis near its rim.
        let off = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        let centre = if case % 4 < 2 {
            origin + off * 6.0
        } else {
            let t = range * 1.2 * next();
            origin + dir * t + off * (1.2 * t * tan_half)
        };
        let shape = if case % 2 == 0 {
            Shape::Cuboid(
                Cuboid::new(
                    Pose::new(Mat3::from_rpy(next(), next(), next()), centre),
                    Vec3::new(0.05 + next(), 0.05 + next(), 0.05 + next()) * 0.3,
                )
                .unwrap(),
            )
        } else {
            let half = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.6;
            Shape::Capsule(Capsule::new(centre - half, centre + half, 0.02 + 0.2 * next()).unwrap())
        };
        let helper = if dir.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = dir.cross(helper).try_normalize().unwrap();
        let w = dir.cross(u);
        let mut want = ray_shape(origin, dir, &shape, range);
        for k in 0..8 {
            let (s, c) = (k as f64 * std::f64::consts::FRAC_PI_4).sin_cos();
            for scale in [0.5, 1.0] {
                let ray = (dir + (u * c + w * s) * (tan_half * scale))
                    .try_normalize()
                    .unwrap();
                if let Some(t) = ray_shape(origin, ray, &shape, range) {
                    want = Some(want.map_or(t, |b: f64| b.min(t)));
                }
            }
        }
        let got = cone_reading(origin, dir, tan_half, &shape, range);
        match (got, want) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12, "case {case}: {a} vs {b}"),
            (None, None) => {}
            _ => panic!("case {case}: {got:?} vs {want:?}"),
        }
        if want.is_some() {
            hits += 1;
        } else {
            misses += 1;
        }
    }
    assert!(hits > 200 && misses > 200, "{hits} hits, {misses} misses");
}

#[test]
fn cone_reaches_a_body_within_the_cone_radius_at_its_nearest_axis_point() {
    let (origin, dir) = (Vec3::ZERO, Vec3::X);
    let ball = |c: Vec3| {
        let shape = Shape::Capsule(Capsule::new(c, c, 0.05).unwrap());
        (bounding_sphere(&shape), shape)
    };
    // 0.15 off the axis at 0.8, where the cone's radius is 0.2.
    let (sphere, shape) = ball(Vec3::new(0.8, 0.2, 0.0));
    assert!(cone_reaches(origin, dir, 1.0, 0.25, 0.0, sphere, &shape));
    // 0.25 off: outside, unless the margin covers the 0.05 left.
    let (sphere, shape) = ball(Vec3::new(0.8, 0.3, 0.0));
    assert!(!cone_reaches(origin, dir, 1.0, 0.25, 0.0, sphere, &shape));
    assert!(!cone_reaches(origin, dir, 1.0, 0.25, 0.04, sphere, &shape));
    assert!(cone_reaches(origin, dir, 1.0, 0.25, 0.06, sphere, &shape));
    // On the axis but beyond the reading's length.
    let (sphere, shape) = ball(Vec3::new(1.5, 0.0, 0.0));
    assert!(!cone_reaches(origin, dir, 1.0, 0.25, 0.0, sphere, &shape));
    assert!(cone_reaches(origin, dir, 1.5, 0.25, 0.0, sphere, &shape));
}

#[test]
fn bounds_hold_what_was_added_and_turn_with_a_pose() {
    let mut b = Aabb::EMPTY;
    assert_eq!(b.distance_squared(Vec3::ZERO), f64::INFINITY);
    assert_eq!(
        b.in_frame(&Pose::IDENTITY).distance_squared(Vec3::ZERO),
        f64::INFINITY
    );
    b.add(Vec3::new(1.0, 0.0, 0.0), 0.5);
    // x ∈ [0.5, 1.5], y, z ∈ [−0.5, 0.5].
    assert_eq!(b.distance_squared(Vec3::new(1.2, 0.4, -0.4)), 0.0);
    assert_eq!(b.distance_squared(Vec3::new(3.0, 0.0, 0.0)), 2.25);
    assert_eq!(b.distance_squared(Vec3::new(2.0, 1.0, 0.0)), 0.5);
    b.add(Vec3::new(0.0, 0.0, 2.0), 0.0);
    assert_eq!(b.distance_squared(Vec3::new(0.0, 0.0, 2.0)), 0.0);
    assert_eq!(b.distance_squared(Vec3::new(0.0, 0.0, 2.5)), 0.25);
    // A quarter turn about z and a lift: x ∈ [−0.5, 0.5], y ∈ [0.5, 1.5]
    // (the old x), z ∈ [0.5, 1.5] for the first ball alone.
    let mut c = Aabb::default();
    c.add(Vec3::new(1.0, 0.0, 0.0), 0.5);
    let turned = c.in_frame(&Pose::new(
        Mat3::rot_z(std::f64::consts::FRAC_PI_2),
        Vec3::new(0.0, 0.0, 1.0),
    ));
    assert!((turned.distance_squared(Vec3::new(0.0, 3.0, 1.0)) - 2.25).abs() < 1e-12);
    assert!((turned.distance_squared(Vec3::new(2.0, 1.0, 1.0)) - 2.25).abs() < 1e-12);
    assert!(turned.distance_squared(Vec3::new(0.4, 1.4, 1.4)) < 1e-24);
    // Bounding spheres.
    let capsule = Shape::Capsule(Capsule::new(Vec3::ZERO, Vec3::new(0.0, 0.6, 0.8), 0.1).unwrap());
    let (centre, radius) = bounding_sphere(&capsule);
    assert_near(centre, Vec3::new(0.0, 0.3, 0.4), 1e-15);
    assert!((radius - 0.6).abs() < 1e-15, "{radius}");
    let (centre, radius) = bounding_sphere(&Shape::Cuboid(quarter_turned_box()));
    assert_eq!(centre, Vec3::new(1.0, 0.0, 0.0));
    assert!((radius - 0.14f64.sqrt()).abs() < 1e-15, "{radius}");
}
