//! One control cycle's kinematics for the 17-joint YuMi on Ridgeback:
//! forward kinematics of every frame, then the Jacobians a cycle needs —
//! both tool frames (in {w} and in {m}), 34 capsule end points (two per arm
//! link and gripper, plus a held object's two), and 16 sensor mounts (8 per
//! arm, two on each of links 4–7).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskstack::kinematics::{FrameId, Jacobian, Model};
use taskstack::robots::yumi_ridgeback::{self, Frames};
use taskstack::spatial::Vec3;

/// Capsule end points in each arm link's frame (links 1–7, then the gripper
/// capsule, given in link 7): `yumi_ridgeback::LINK_CAPSULES` and `GRIPPER_CAPSULE`.
const CAPSULES: [([f64; 3], [f64; 3]); 8] = [
    ([-0.0035, 0.0006, 0.0399], [0.0167, -0.0326, 0.0822]),
    ([-0.0025, -0.0006, -0.0295], [-0.0299, 0.1316, -0.0018]),
    ([-0.0397, -0.0454, 0.0801], [0.0001, -0.0066, 0.0304]),
    ([0.0037, -0.0003, -0.0378], [0.0386, 0.1187, -0.0044]),
    ([-0.0163, -0.0425, 0.0827], [0.0102, -0.003, 0.015]),
    ([0.0227, -0.0106, -0.0087], [0.0074, -0.0137, -0.0172]),
    ([0.0001, 0.0004, 0.0017], [0.0001, 0.0, 0.0018]),
    ([0.0, 0.0004, 0.0354], [0.0001, 0.0, 0.0984]),
];

fn points(frames: &Frames) -> Vec<(FrameId, Vec3)> {
    let mut pts = Vec::new();
    for links in [frames.links_l, frames.links_r] {
        for (k, (p0, p1)) in CAPSULES.iter().enumerate() {
            let frame = links[k.min(6)];
            pts.push((frame, Vec3::from_array(*p0)));
            pts.push((frame, Vec3::from_array(*p1)));
        }
        // Sensor mounts: two per link on links 4–7, on opposite sides.
        for link in &links[3..7] {
            pts.push((*link, Vec3::new(0.05, 0.0, 0.03)));
            pts.push((*link, Vec3::new(-0.05, 0.0, 0.03)));
        }
    }
    // A held object's capsule, on the right tool frame.
    pts.push((frames.tcp_r, Vec3::new(0.0, -0.03, 0.0)));
    pts.push((frames.tcp_r, Vec3::new(0.0, 0.03, 0.0)));
    pts
}

fn cycle(c: &mut Criterion) {
    let model: Model = yumi_ridgeback::model().unwrap();
    let frames = Frames::resolve(&model).unwrap();
    let pts = points(&frames);
    assert_eq!(pts.len(), 34 + 16);
    let q: Vec<f64> = (0..model.dof()).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
    let mut cfg = model.configure(&q).unwrap();
    let mut tools = [
        Jacobian::zeros(17),
        Jacobian::zeros(17),
        Jacobian::zeros(17),
        Jacobian::zeros(17),
    ];
    let mut jacs: Vec<Jacobian> = pts.iter().map(|_| Jacobian::zeros(17)).collect();
    c.bench_function("kinematics_cycle_fk_and_54_jacobians", |b| {
        b.iter(|| {
            cfg.update(&model, black_box(&q)).unwrap();
            let [wl, wr, ml, mr] = &mut tools;
            cfg.jacobian_world(frames.tcp_l, Vec3::ZERO, wl).unwrap();
            cfg.jacobian_world(frames.tcp_r, Vec3::ZERO, wr).unwrap();
            cfg.jacobian_base(frames.tcp_l, Vec3::ZERO, ml).unwrap();
            cfg.jacobian_base(frames.tcp_r, Vec3::ZERO, mr).unwrap();
            for ((frame, p), jac) in pts.iter().zip(jacs.iter_mut()) {
                cfg.jacobian_world(*frame, *p, jac).unwrap();
            }
            black_box(&jacs);
        })
    });
    c.bench_function("kinematics_fk_all_frames", |b| {
        b.iter(|| cfg.update(&model, black_box(&q)).unwrap())
    });
}

criterion_group!(benches, cycle);
criterion_main!(benches);
