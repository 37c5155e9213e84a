//! Simulated sensing of the YuMi on its Ridgeback in the pick-and-place
//! scene: one full update (every sensor due: 2,162 lidar rays and 16
//! time-of-flight cones of 7 rays against the robot's bodies and the
//! world), and one ground-truth evaluation.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskstack::geometry::Cuboid;
use taskstack::robots::yumi_ridgeback::{model as yumi_model, robot_shapes, sensor_suite};
use taskstack::sim::{Exclusions, Person, SensorNoise, SensorSim, Walk, World, ground_truth};
use taskstack::spatial::{Pose, Vec3};

fn aabb(min: [f64; 3], max: [f64; 3]) -> Cuboid {
    Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(min), Vec3::from_array(max)).unwrap()
}

/// Tables, the object, a container, a shelf corner and two people.
fn scene() -> World {
    let mut w = World::new();
    w.add_box("table", aabb([2.0, -0.5, 0.0], [2.6, 0.5, 0.72]));
    w.add_object("object", aabb([2.0, -0.15, 0.72], [2.2, 0.15, 0.92]));
    w.add_box("container", aabb([0.75, 1.95, 0.0], [1.25, 2.45, 0.6]));
    w.add_box("shelf", aabb([1.6, 1.0, 0.0], [2.0, 1.4, 1.8]));
    w.add_person("crossing", Person::new(Walk::standing([1.2, -0.6]).unwrap()));
    w.add_person("behind", Person::new(Walk::standing([-1.5, 0.4]).unwrap()));
    w
}

fn bench(c: &mut Criterion) {
    let model = yumi_model().unwrap();
    let (robot, bodies) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    let mut q = vec![0.0; model.dof()];
    q[model.base_columns()][0] = 0.6;
    q[model.base_columns()][1] = 0.1;
    q[model.base_columns()][2] = 0.2;
    let config = model.configure(&q).unwrap();
    let world = scene();
    let noise = SensorNoise {
        lidar_sigma: 0.04,
        tof_sigma: 0.001,
        dropout: 0.01,
        seed: 1,
    };
    let mut sim = SensorSim::new(&suite, vec![bodies.chassis], noise).unwrap();
    let mut t = 0.0;
    c.bench_function("sensing/full_update", |b| {
        b.iter(|| {
            // A second apart: every sensor is due at every call.
            t += 1.0;
            black_box(sim.sense(t, &config, &robot, &world).distances[0]);
        })
    });
    c.bench_function("sensing/held", |b| {
        b.iter(|| {
            t += 1e-6;
            black_box(sim.sense(t, &config, &robot, &world).distances[0]);
        })
    });
    c.bench_function("ground_truth", |b| {
        b.iter(|| {
            black_box(ground_truth(&config, &robot, &world, &Exclusions::obstacles(&["object"])).nearest)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
