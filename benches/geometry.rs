//! Capsule–capsule distance: the closed form used by the self-collision
//! constraint against parry's generic queries, on the same seeded pairs.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use parry3d_f64::math::{Pose as PPose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::Capsule as PCapsule;
use taskstack::geometry::{Capsule, Cuboid, capsule_capsule, capsule_cuboid};
use taskstack::rng::Rng;
use taskstack::spatial::{Pose, Quat, Vec3};

const PAIRS: usize = 64;

/// A point in the cube of half side `half`, and a capsule, drawn from `rng`.
trait Draw {
    fn vec(&mut self, half: f64) -> Vec3;
    fn capsule(&mut self) -> Capsule;
}

impl Draw for Rng {
    fn vec(&mut self, half: f64) -> Vec3 {
        Vec3::new(
            half * (2.0 * self.uniform() - 1.0),
            half * (2.0 * self.uniform() - 1.0),
            half * (2.0 * self.uniform() - 1.0),
        )
    }
    fn capsule(&mut self) -> Capsule {
        let p0 = self.vec(0.5);
        Capsule::new(p0, p0 + self.vec(0.3), 0.02 + 0.06 * self.uniform()).unwrap()
    }
}

fn to_parry(c: &Capsule) -> PCapsule {
    let v = |p: Vec3| Vector::new(p.x, p.y, p.z);
    PCapsule::new(v(c.p0), v(c.p1), c.radius)
}

fn capsule_pairs(c: &mut Criterion) {
    let mut rng = Rng::new(7);
    let ours: Vec<(Capsule, Capsule)> = (0..PAIRS).map(|_| (rng.capsule(), rng.capsule())).collect();
    let theirs: Vec<(PCapsule, PCapsule)> = ours.iter().map(|(a, b)| (to_parry(a), to_parry(b))).collect();
    let id = PPose::IDENTITY;

    let mut group = c.benchmark_group(format!("capsule_pair_x{PAIRS}"));
    group.bench_function("closed_form", |bench| {
        bench.iter(|| {
            let mut sum = 0.0;
            for (a, b) in &ours {
                sum += capsule_capsule(black_box(a), black_box(b)).distance;
            }
            sum
        })
    });
    group.bench_function("parry_distance", |bench| {
        bench.iter(|| {
            let mut sum = 0.0;
            for (a, b) in &theirs {
                sum += query::distance(&id, black_box(a), &id, black_box(b))
                    .unwrap()
                    .distance;
            }
            sum
        })
    });
    group.bench_function("parry_contact", |bench| {
        bench.iter(|| {
            let mut sum = 0.0;
            for (a, b) in &theirs {
                let c = query::contact(&id, black_box(a), &id, black_box(b), f64::INFINITY);
                sum += c.unwrap().map_or(0.0, |c| c.dist);
            }
            sum
        })
    });
    group.finish();

    let mut rng = Rng::new(8);
    let boxes: Vec<(Capsule, Cuboid)> = (0..PAIRS)
        .map(|_| {
            let pose = Pose::from_parts(rng.vec(0.3), Quat::from_rotation_vector(rng.vec(3.0)));
            let half = Vec3::new(0.1, 0.2, 0.3);
            (rng.capsule(), Cuboid::new(pose, half).unwrap())
        })
        .collect();
    c.bench_function(&format!("capsule_box_x{PAIRS}/parry_segment_box"), |bench| {
        bench.iter(|| {
            let mut sum = 0.0;
            for (a, b) in &boxes {
                sum += capsule_cuboid(black_box(a), black_box(b)).distance;
            }
            sum
        })
    });
}

criterion_group!(benches, capsule_pairs);
criterion_main!(benches);
