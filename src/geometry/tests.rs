use super::convert::{from_parry_vec, to_parry_capsule, to_parry_vec};
use super::*;
use crate::rng::Rng;
use crate::spatial::Mat3;
use approx::assert_relative_eq;
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query;
use parry3d_f64::shape::Segment;
use proptest::prelude::*;

/// The draws these cases need, on the crate's seeded generator.
trait Draw {
    fn vec(&mut self, half: f64) -> Vec3;
    fn unit(&mut self) -> Vec3;
}

impl Draw for Rng {
    fn vec(&mut self, half: f64) -> Vec3 {
        Vec3::new(
            self.range(-half, half),
            self.range(-half, half),
            self.range(-half, half),
        )
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            if let Some(u) = self.vec(1.0).try_normalize() {
                return u;
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    General,
    NearParallel,
    Parallel,
    Crossing,
    Degenerate,
}

/// A pair of capsules of the given kind, and whether its closest axis
/// points are unique (and well conditioned).
fn random_pair(rng: &mut Rng, kind: Kind) -> (Capsule, Capsule, bool) {
    let ra = rng.range(0.0, 0.08);
    let rb = rng.range(0.0, 0.08);
    let a0 = rng.vec(0.5);
    let ua = rng.unit();
    let la = rng.range(0.05, 0.5);
    let a1 = a0 + ua * la;
    let (b0, b1, unique) = match kind {
        Kind::General => {
            let b0 = rng.vec(0.5);
            let b1 = b0 + rng.unit() * rng.range(0.05, 0.5);
            let sin = ua.cross((b1 - b0).try_normalize().unwrap()).norm();
            (b0, b1, sin > 1e-3)
        }
        Kind::NearParallel => {
            let ub = (ua + rng.unit() * 1e-7).try_normalize().unwrap();
            let b0 = a0 + rng.vec(0.3);
            (b0, b0 + ub * rng.range(0.05, 0.5), false)
        }
        Kind::Parallel => {
            let sign = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            let b0 = a0 + rng.vec(0.3);
            (b0, b0 + ua * (sign * rng.range(0.05, 0.5)), false)
        }
        Kind::Crossing => {
            // Both axes pass through a common point x.
            let x = a0 + ua * (la * rng.range(0.0, 1.0));
            let ub = rng.unit();
            let (lb, f) = (rng.range(0.05, 0.5), rng.range(0.0, 1.0));
            let b0 = x - ub * (lb * f);
            (b0, b0 + ub * lb, ua.cross(ub).norm() > 1e-3)
        }
        Kind::Degenerate => {
            let b0 = rng.vec(0.5);
            if rng.uniform() < 0.5 {
                (b0, b0, true)
            } else {
                // Both are points.
                let a = Capsule::new(a0, a0, ra).unwrap();
                return (a, Capsule::new(b0, b0, rb).unwrap(), true);
            }
        }
    };
    (
        Capsule::new(a0, a1, ra).unwrap(),
        Capsule::new(b0, b1, rb).unwrap(),
        unique,
    )
}

/// Parry's generic answer for two capsules: GJK when apart, EPA when
/// overlapping.
fn parry_capsules(a: &Capsule, b: &Capsule) -> Distance {
    let c = query::contact(
        &PPose::IDENTITY,
        &to_parry_capsule(a),
        &PPose::IDENTITY,
        &to_parry_capsule(b),
        f64::INFINITY,
    )
    .unwrap()
    .unwrap();
    Distance {
        distance: c.dist,
        point_a: from_parry_vec(c.point1),
        point_b: from_parry_vec(c.point2),
        normal: -from_parry_vec(c.normal1),
    }
}

/// Parry's analytic segment–segment closest points of the two axes.
fn parry_axes(a: &Capsule, b: &Capsule) -> (Vec3, Vec3) {
    let sa = Segment::new(to_parry_vec(a.p0), to_parry_vec(a.p1));
    let sb = Segment::new(to_parry_vec(b.p0), to_parry_vec(b.p1));
    match query::closest_points(&PPose::IDENTITY, &sa, &PPose::IDENTITY, &sb, f64::INFINITY).unwrap() {
        query::ClosestPoints::WithinMargin(pa, pb) => (from_parry_vec(pa), from_parry_vec(pb)),
        other => panic!("parry returned {other:?} for segments"),
    }
}

#[test]
fn closed_form_capsules_agree_with_parry_on_random_pairs() {
    let mut rng = Rng::new(0x5eed_0001);
    let kinds = [
        Kind::General,
        Kind::NearParallel,
        Kind::Parallel,
        Kind::Crossing,
        Kind::Degenerate,
    ];
    // Worst gaps: to parry's segment query (distance, points), to the KKT
    // oracle, to parry's generic capsule query (GJK/EPA).
    let (mut seg_dist, mut seg_point, mut to_oracle): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let (mut gjk_dist, mut epa_depth): (f64, f64) = (0.0, 0.0);
    let mut unique_pairs = 0;
    let mut parry_excess: f64 = 0.0;
    for i in 0..2000 {
        let kind = kinds[i % kinds.len()];
        let (a, b, unique) = random_pair(&mut rng, kind);
        let ours = capsule_capsule(&a, &b);
        // Invariants of our own result.
        assert_relative_eq!(ours.normal.norm(), 1.0, epsilon = 1e-12);
        let gap = ours.point_a - ours.point_b - ours.normal * ours.distance;
        assert!(gap.norm() < 1e-12, "{kind:?} #{i}: witness points inconsistent");

        // Parry's segment query with the radii taken off, as a capsule
        // distance with witness points on the surfaces.
        let (pa, pb) = parry_axes(&a, &b);
        let d = (pa - pb).norm();
        let gap = ours.distance - (d - a.radius - b.radius);
        if kind == Kind::NearParallel {
            // Parry's segment query loses up to ~5e-8 m here; ours must
            // never be the farther of the two.
            assert!(
                gap <= 1e-15,
                "#{i}: near-parallel pair {gap} farther than parry's"
            );
            parry_excess = parry_excess.max(-gap);
        } else {
            seg_dist = seg_dist.max(gap.abs());
        }
        if unique && d > 1e-9 {
            unique_pairs += 1;
            let n = (pa - pb) * (1.0 / d);
            let e_a = (ours.point_a - (pa - n * a.radius)).norm();
            let e_b = (ours.point_b - (pb + n * b.radius)).norm();
            seg_point = seg_point.max(e_a).max(e_b);
        }
        let axis = segment_closest_points(a.p0, a.p1, b.p0, b.p1).distance;
        to_oracle = to_oracle.max((axis - oracle(a.p0, a.p1, b.p0, b.p1)).abs());

        let generic = parry_capsules(&a, &b);
        if ours.distance > 1e-6 {
            gjk_dist = gjk_dist.max((ours.distance - generic.distance).abs());
        } else {
            epa_depth = epa_depth.max((ours.distance - generic.distance).abs());
        }
    }
    println!(
        "capsule pairs vs parry: segment query {seg_dist:.1e} (points {seg_point:.1e}, \
         {unique_pairs} unique; near-parallel: parry farther by up to {parry_excess:.1e}), KKT oracle {to_oracle:.1e}, GJK {gjk_dist:.1e}, EPA {epa_depth:.1e}"
    );
    assert!(
        seg_dist < 1e-9,
        "distance off parry's segment query by {seg_dist}"
    );
    assert!(seg_point < 1e-9, "witness points off parry's by {seg_point}");
    assert!(unique_pairs > 700, "only {unique_pairs} unique pairs");
    assert!(
        to_oracle < 1e-12,
        "axis distance off the KKT oracle by {to_oracle}"
    );
    // Parry's generic support-map queries stop at a relative tolerance of
    // about 5e-8 and converge slowly on round shapes; they are looser.
    assert!(gjk_dist < 1e-4, "distance off parry's GJK by {gjk_dist}");
    assert!(epa_depth < 1e-2, "depth off parry's EPA by {epa_depth}");
}

#[test]
fn parallel_and_degenerate_segments_have_known_answers() {
    // Parallel, overlapping in x: distance is the offset.
    let c = segment_closest_points(
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(0.5, 0.3, 0.0),
        Vec3::new(2.0, 0.3, 0.0),
    );
    assert_relative_eq!(c.distance, 0.3, epsilon = 1e-15);
    // Anti-parallel, disjoint in x: end to end.
    let c = segment_closest_points(
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(3.0, 0.0, 0.4),
        Vec3::new(2.0, 0.0, 0.4),
    );
    assert_relative_eq!(c.distance, (1.0f64 + 0.16).sqrt(), epsilon = 1e-15);
    assert_eq!((c.s, c.t), (1.0, 1.0));
    // A point against a segment, and two points.
    let c = segment_closest_points(
        Vec3::new(0.5, 2.0, 0.0),
        Vec3::new(0.5, 2.0, 0.0),
        Vec3::ZERO,
        Vec3::X,
    );
    assert_relative_eq!(c.distance, 2.0);
    assert_relative_eq!(c.t, 0.5);
    let c = segment_closest_points(Vec3::ZERO, Vec3::ZERO, Vec3::Y, Vec3::Y);
    assert_relative_eq!(c.distance, 1.0);
}

#[test]
fn crossing_capsules_use_the_normal_of_both_axes() {
    let a = Capsule::new(Vec3::new(-1.0, 0.0, 0.1), Vec3::new(1.0, 0.0, 0.1), 0.05).unwrap();
    let b = Capsule::new(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.2).unwrap();
    // Apart: along z.
    let d = capsule_capsule(&a, &b);
    assert_relative_eq!(d.distance, 0.1 - 0.25, epsilon = 1e-15);
    assert_relative_eq!(d.normal.z, 1.0, epsilon = 1e-15);
    // Axes intersect: fallback along x × y = z, oriented from b to a.
    let a = Capsule {
        p0: a.p0 - Vec3::Z * 0.1,
        p1: a.p1 - Vec3::Z * 0.1,
        ..a
    };
    let d = capsule_capsule(&a, &b);
    assert_relative_eq!(d.distance, -0.25, epsilon = 1e-15);
    assert_relative_eq!(d.normal.z.abs(), 1.0, epsilon = 1e-15);
    assert_relative_eq!(d.point_a.z, -0.05 * d.normal.z, epsilon = 1e-15);
    // Coincident parallel axes: some unit normal perpendicular to them.
    let d = capsule_capsule(&b, &b);
    assert_relative_eq!(d.distance, -0.4, epsilon = 1e-15);
    assert_relative_eq!(d.normal.norm(), 1.0, epsilon = 1e-15);
    assert!(d.normal.y.abs() < 1e-15);
}

/// The box spanning x ∈ [1.5, 2.5], y ∈ [−1, 1], z ∈ [−0.25, 0.25]: half
/// extents (1, 0.5, 0.25) turned by 90° about z, centred at (2, 0, 0).
fn turned_box() -> Cuboid {
    let pose = Pose::new(Mat3::rot_z(std::f64::consts::FRAC_PI_2), Vec3::new(2.0, 0.0, 0.0));
    Cuboid::new(pose, Vec3::new(1.0, 0.5, 0.25)).unwrap()
}

fn assert_vec_eq(a: Vec3, b: Vec3, eps: f64) {
    assert!((a - b).norm() < eps, "{a:?} != {b:?}");
}

#[test]
fn point_box_distances_match_hand_worked_answers() {
    let b = turned_box();
    let d = point_cuboid(Vec3::ZERO, &b);
    assert_relative_eq!(d.distance, 1.5, epsilon = 1e-12);
    assert_vec_eq(d.point_b, Vec3::new(1.5, 0.0, 0.0), 1e-12);
    assert_vec_eq(d.normal, -Vec3::X, 1e-12);
    // Beyond a corner.
    let d = point_cuboid(Vec3::new(3.0, 2.0, 1.0), &b);
    assert_relative_eq!(d.distance, 1.8125f64.sqrt(), epsilon = 1e-12);
    assert_vec_eq(d.point_b, Vec3::new(2.5, 1.0, 0.25), 1e-12);
    // Inside, 0.2 below the +x face (0.25 from z faces, 0.8 from y faces).
    let d = point_cuboid(Vec3::new(2.3, 0.2, 0.0), &b);
    assert_relative_eq!(d.distance, -0.2, epsilon = 1e-12);
    assert_vec_eq(d.point_b, Vec3::new(2.5, 0.2, 0.0), 1e-12);
    assert_vec_eq(d.normal, Vec3::X, 1e-12);
    // On the surface.
    let d = point_cuboid(Vec3::new(2.0, 0.0, 0.25), &b);
    assert!(d.distance.abs() < 1e-12);
    assert_vec_eq(d.normal, Vec3::Z, 1e-12);
}

#[test]
fn capsule_box_distances_match_hand_worked_answers() {
    let b = turned_box();
    // Vertical capsule at the origin, facing the −x face.
    let c = Capsule::new(Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0), 0.1).unwrap();
    let d = capsule_cuboid(&c, &b);
    assert_relative_eq!(d.distance, 1.4, epsilon = 1e-9);
    assert_vec_eq(d.normal, -Vec3::X, 1e-8);
    assert_relative_eq!(d.point_a.x, 0.1, epsilon = 1e-9);
    assert_relative_eq!(d.point_b.x, 1.5, epsilon = 1e-9);
    // Horizontal capsule 0.75 above the top face, radius 0.25.
    let c = Capsule::new(Vec3::new(1.0, 0.0, 1.0), Vec3::new(3.0, 0.0, 1.0), 0.25).unwrap();
    let d = capsule_cuboid(&c, &b);
    assert_relative_eq!(d.distance, 0.5, epsilon = 1e-9);
    assert_vec_eq(d.normal, Vec3::Z, 1e-8);
    // Through the box along y, 0.05 below the top face: it leaves upwards
    // after 0.05 + 0.1 = 0.15 (sideways would take 0.6).
    let c = Capsule::new(Vec3::new(2.0, -2.0, 0.2), Vec3::new(2.0, 2.0, 0.2), 0.1).unwrap();
    let d = capsule_cuboid(&c, &b);
    assert_relative_eq!(d.distance, -0.15, epsilon = 1e-9);
    assert_vec_eq(d.normal, Vec3::Z, 1e-8);
    // The generic entry point agrees, both ways round.
    let (sc, sb) = (Shape::Capsule(c), Shape::Cuboid(b));
    assert_eq!(distance(&sc, &sb), d);
    assert_eq!(distance(&sb, &sc), d.swapped());
}

#[test]
fn box_box_and_corner_construction() {
    let a = Cuboid::from_corners(
        Pose::IDENTITY,
        Vec3::new(-0.5, -0.5, -0.5),
        Vec3::new(0.5, 0.5, 0.5),
    )
    .unwrap();
    let b = Cuboid::from_corners(
        Pose::from_translation(Vec3::new(2.0, 0.0, 0.0)),
        Vec3::new(-0.5, -0.2, -0.2),
        Vec3::new(0.5, 0.2, 0.2),
    )
    .unwrap();
    let d = cuboid_cuboid(&a, &b);
    assert_relative_eq!(d.distance, 1.0, epsilon = 1e-9);
    assert_vec_eq(d.normal, -Vec3::X, 1e-9);
    let c = Cuboid::from_corners(Pose::IDENTITY, Vec3::new(1.0, 2.0, 3.0), Vec3::new(2.0, 4.0, 7.0)).unwrap();
    assert_vec_eq(c.centre(), Vec3::new(1.5, 3.0, 5.0), 1e-15);
    assert_vec_eq(c.half_extents, Vec3::new(0.5, 1.0, 2.0), 1e-15);
    assert!(matches!(
        Cuboid::from_corners(Pose::IDENTITY, Vec3::X, Vec3::ZERO),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Capsule::new(Vec3::ZERO, Vec3::X, -0.1),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Capsule::new(Vec3::ZERO, Vec3::X * f64::NAN, 0.1),
        Err(Error::NonFinite { .. })
    ));
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    // A fixed seed, so that a run is repeatable; other seeds are tried
    // by raising the cases or changing the seed.
    #![proptest_config(ProptestConfig {
        cases: 512,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6e0_5eed),
        ..ProptestConfig::default()
    })]

    #[test]
    fn closest_points_are_no_farther_than_any_sampled_pair(
        a0 in vec3(), a1 in vec3(), b0 in vec3(), b1 in vec3(),
        samples in prop::collection::vec((0.0..=1.0f64, 0.0..=1.0f64), 32),
        parallel in any::<bool>(),
    ) {
        // Half the cases with b parallel to a.
        let b1 = if parallel { b0 + (a1 - a0) * 0.7 } else { b1 };
        let c = segment_closest_points(a0, a1, b0, b1);
        prop_assert!((0.0..=1.0).contains(&c.s) && (0.0..=1.0).contains(&c.t));
        prop_assert!((c.point_a - (a0 + (a1 - a0) * c.s)).norm() < 1e-12);
        prop_assert!((c.point_b - (b0 + (b1 - b0) * c.t)).norm() < 1e-12);
        for (s, t) in samples {
            let d = ((a0 + (a1 - a0) * s) - (b0 + (b1 - b0) * t)).norm();
            prop_assert!(c.distance <= d + 1e-12, "{} > {} at ({s}, {t})", c.distance, d);
        }
    }
}

/// Minimum of ‖a(s) − b(t)‖ over the unit square by enumerating the
/// candidates of the KKT conditions: the interior stationary point and the
/// best point on each of the four edges.
fn oracle(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> f64 {
    let da = a1 - a0;
    let db = b1 - b0;
    let dist = |s: f64, t: f64| ((a0 + da * s) - (b0 + db * t)).norm();
    let best_t = |s: f64| {
        let p = a0 + da * s;
        if db.norm_squared() == 0.0 {
            0.0
        } else {
            ((p - b0).dot(db) / db.norm_squared()).clamp(0.0, 1.0)
        }
    };
    let best_s = |t: f64| {
        let p = b0 + db * t;
        if da.norm_squared() == 0.0 {
            0.0
        } else {
            ((p - a0).dot(da) / da.norm_squared()).clamp(0.0, 1.0)
        }
    };
    let mut m = f64::INFINITY;
    for e in [0.0, 1.0] {
        m = m.min(dist(e, best_t(e))).min(dist(best_s(e), e));
    }
    let (aa, bb, ab) = (da.dot(da), db.dot(db), da.dot(db));
    let r = a0 - b0;
    let det = aa * bb - ab * ab;
    if det > 0.0 {
        let s = (ab * db.dot(r) - bb * da.dot(r)) / det;
        let t = (aa * db.dot(r) - ab * da.dot(r)) / det;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            m = m.min(dist(s, t));
        }
    }
    m
}

#[test]
fn capsule_box_agrees_with_points_sampled_along_the_axis() {
    let mut rng = Rng::new(0x5eed_0002);
    for i in 0..300 {
        let pose = Pose::from_parts(
            rng.vec(0.3),
            crate::spatial::Quat::from_rotation_vector(rng.vec(3.0)),
        );
        let b = Cuboid::new(
            pose,
            Vec3::new(rng.range(0.05, 0.4), rng.range(0.05, 0.4), rng.range(0.05, 0.4)),
        )
        .unwrap();
        let p0 = rng.vec(1.5);
        let c = Capsule::new(p0, p0 + rng.unit() * rng.range(0.0, 0.6), rng.range(0.0, 0.1)).unwrap();
        let d = capsule_cuboid(&c, &b);
        // The minimum over sampled axis points, minus the radius, bounds
        // the distance from above, and when apart it is within the
        // sampling step of it.
        let n = 2000;
        let sampled = (0..=n)
            .map(|k| point_cuboid(c.p0 + (c.p1 - c.p0) * (k as f64 / n as f64), &b).distance)
            .fold(f64::INFINITY, f64::min)
            - c.radius;
        assert!(
            d.distance <= sampled + 1e-9,
            "#{i}: {} > sampled {}",
            d.distance,
            sampled
        );
        if d.distance > 0.0 {
            let step = c.length() / n as f64;
            assert!(
                d.distance >= sampled - step - 1e-9,
                "#{i}: {} vs {}",
                d.distance,
                sampled
            );
        }
        let gap = d.point_a - d.point_b - d.normal * d.distance;
        assert!(
            gap.norm() < 1e-8,
            "#{i}: witness points inconsistent by {}",
            gap.norm()
        );
    }
}

#[test]
fn closed_form_segment_box_distance_agrees_with_parry() {
    let mut rng = Rng::new(0x5eed_0003);
    let mut apart = 0;
    for i in 0..3000 {
        let pose = Pose::from_parts(
            rng.vec(0.3),
            crate::spatial::Quat::from_rotation_vector(rng.vec(3.0)),
        );
        let b = Cuboid::new(
            pose,
            Vec3::new(rng.range(0.0, 0.4), rng.range(0.05, 0.4), rng.range(0.05, 0.4)),
        )
        .unwrap();
        let p0 = rng.vec(1.0);
        // Every fourth segment is parallel to one of the box's axes, where
        // the nearest points are not unique.
        let dir = if i % 4 == 0 {
            pose.transform_vector([Vec3::X, Vec3::Y, Vec3::Z][i % 3])
        } else {
            rng.unit()
        };
        let p1 = p0 + dir * rng.range(0.0, 0.8);
        let (pose_b, shape_b) = super::convert::to_parry_cuboid(&b);
        let axis = Segment::new(to_parry_vec(p0), to_parry_vec(p1));
        let reference = query::contact(&PPose::IDENTITY, &axis, &pose_b, &shape_b, f64::INFINITY)
            .unwrap()
            .unwrap();
        let ours = super::boxes::segment_cuboid_apart(p0, p1, &b);
        if reference.dist > 1e-6 {
            let d = ours.unwrap_or_else(|| panic!("#{i}: apart by {} but not found so", reference.dist));
            apart += 1;
            assert_relative_eq!(d.distance, reference.dist, epsilon = 1e-8);
            // Witnesses: a on the segment, b on the box, a − b = d n.
            let t = (d.point_a - p0).dot(p1 - p0) / (p1 - p0).norm_squared().max(1e-300);
            let on_segment = p0 + (p1 - p0) * t.clamp(0.0, 1.0);
            assert!((d.point_a - on_segment).norm() < 1e-9, "#{i}: a off the segment");
            assert!(
                point_cuboid(d.point_b, &b).distance.abs() < 1e-9,
                "#{i}: b off the box"
            );
            let gap = d.point_a - d.point_b - d.normal * d.distance;
            assert!(
                gap.norm() < 1e-9,
                "#{i}: witnesses inconsistent by {}",
                gap.norm()
            );
        } else if reference.dist < -1e-6 {
            assert!(
                ours.is_none(),
                "#{i}: the segment enters the box by {}",
                -reference.dist
            );
        }
    }
    assert!(apart > 1000, "only {apart} apart cases");
}

mod points;
