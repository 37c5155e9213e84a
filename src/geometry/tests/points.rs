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
