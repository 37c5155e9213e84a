//! Closed-form ray casts against parry3d-f64's.

use parry3d_f64::math::{Pose as PPose, Rotation, Vector};
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{Capsule as PCapsule, Cuboid as PCuboid};
use taskstack::geometry::{Capsule, Cuboid, Shape};
use taskstack::sim::{Rng, Target, ray_shape};
use taskstack::spatial::{Pose, Quat, Vec3};

fn v(p: Vec3) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn unit(rng: &mut Rng) -> Vec3 {
    loop {
        let p = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        if let Some(u) = p.try_normalize().filter(|_| p.norm() <= 1.0) {
            return u;
        }
    }
}

fn random_shape(rng: &mut Rng) -> Shape {
    let centre = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
    if rng.uniform() < 0.5 {
        let q = Quat::from_axis_angle(unit(rng), rng.range(-3.0, 3.0));
        let half = Vec3::new(rng.range(0.01, 0.8), rng.range(0.01, 0.8), rng.range(0.01, 0.8));
        Shape::Cuboid(Cuboid::new(Pose::from_parts(centre, q), half).unwrap())
    } else {
        let axis = unit(rng) * rng.range(0.0, 0.8);
        let r = rng.range(0.01, 0.5);
        Shape::Capsule(Capsule::new(centre - axis, centre + axis, r).unwrap())
    }
}

/// Parry's answer (solid, so 0 from inside) and the origin's signed
/// distance to the surface.
fn parry_cast(shape: &Shape, o: Vec3, d: Vec3, max: f64) -> (Option<f64>, f64) {
    let ray = Ray::new(v(o), v(d));
    match shape {
        Shape::Cuboid(b) => {
            let q = b.frame_from_box.quat();
            let pose = PPose::from_parts(v(b.centre()), Rotation::from_xyzw(q.x, q.y, q.z, q.w));
            let s = PCuboid::new(v(b.half_extents));
            (
                s.cast_ray(&pose, &ray, max, true),
                s.distance_to_point(&pose, v(o), false),
            )
        }
        Shape::Capsule(c) => {
            let s = PCapsule::new(v(c.p0), v(c.p1), c.radius);
            let pose = PPose::IDENTITY;
            (
                s.cast_ray(&pose, &ray, max, true),
                s.distance_to_point(&pose, v(o), false),
            )
        }
    }
}

#[test]
fn ray_casts_match_parry_on_seeded_random_rays() {
    let mut rng = Rng::new(0x5eed);
    let (mut hits, mut inside, mut n) = (0, 0, 0);
    for _ in 0..4000 {
        let shape = random_shape(&mut rng);
        let target = Target::new(&shape);
        let mut o = Vec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        if rng.uniform() < 0.1 {
            // Near the shape, often inside it.
            o = target.bounding_sphere().0 + unit(&mut rng) * rng.range(0.0, 0.5);
        }
        // Half the rays aimed near the shape, so that many of them hit.
        let d = if rng.uniform() < 0.5 {
            let (c, _) = target.bounding_sphere();
            (c + unit(&mut rng) * rng.range(0.0, 0.6) - o)
                .try_normalize()
                .unwrap_or(Vec3::X)
        } else {
            unit(&mut rng)
        };
        let max = rng.range(0.5, 8.0);
        let (theirs, origin_distance) = parry_cast(&shape, o, d, max);
        let ours = ray_shape(o, d, &shape, max);
        assert_eq!(ours, target.cast(o, d, max));
        n += 1;
        if origin_distance <= 1e-9 {
            inside += 1;
            assert_eq!(ours, None, "origin inside {shape:?}");
            continue;
        }
        match (ours, theirs) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert!((a - b).abs() < 1e-9, "{a} vs {b} for {shape:?} o {o:?} d {d:?}");
            }
            (None, None) => {}
            other => panic!("{other:?} for {shape:?} o {o:?} d {d:?} max {max}"),
        }
    }
    assert!(hits > n / 4, "only {hits} hits of {n}");
    assert!(inside > 20, "only {inside} origins inside");
}

#[test]
fn the_bounding_sphere_early_out_never_drops_a_hit() {
    let mut rng = Rng::new(11);
    for _ in 0..2000 {
        let shape = random_shape(&mut rng);
        let target = Target::new(&shape);
        let o = Vec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let d = unit(&mut rng);
        if parry_cast(&shape, o, d, 10.0).0.is_some_and(|t| t > 0.0) {
            assert!(target.may_hit(o, d, 10.0));
        }
    }
}
