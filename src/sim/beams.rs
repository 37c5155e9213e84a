//! How a sensor's rays are cast, fast: culling the targets a sensor can
//! see at all, and for a planar fan of rays from one origin (a lidar
//! scan), testing each target only against the rays inside its angular
//! window.

use crate::spatial::{Mat3, Vec3};

use crate::geometry::Target;

/// Two unit vectors completing the unit `d` to an orthonormal basis.
pub(super) fn perpendiculars(d: Vec3) -> (Vec3, Vec3) {
    let helper = if d.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let u = d.cross(helper).try_normalize().unwrap_or(Vec3::Y);
    (u, d.cross(u))
}

/// The axis `d` and `ring` rays at `half_angle` `[rad]` around it.
pub(super) fn cone(d: Vec3, half_angle: f64, ring: usize) -> Vec<Vec3> {
    let (u, w) = perpendiculars(d);
    let basis = Mat3::from_cols(u, w, d);
    let mut rays = vec![d];
    let (s, c) = half_angle.sin_cos();
    for k in 0..ring {
        let phi = std::f64::consts::TAU * k as f64 / ring as f64;
        rays.push(basis * Vec3::new(s * phi.cos(), s * phi.sin(), c));
    }
    rays
}

/// Rays in one plane from one origin, sorted by angle: `angles[i]` `[rad]`
/// of ray i from `e1` toward `e2`, in `[0, 2π)`, nondecreasing.
#[derive(Clone, Debug)]
pub(super) struct Fan {
    e1: Vec3,
    e2: Vec3,
    angles: Vec<f64>,
}

impl Fan {
    /// The fan of `dirs` (unit, in the sensor's frame), if they are
    /// coplanar, span the plane and are sorted by angle.
    pub(super) fn new(dirs: &[Vec3]) -> Option<Fan> {
        let e1 = *dirs.first()?;
        let e2 = dirs
            .iter()
            .map(|d| *d - e1 * d.dot(e1))
            .find(|p| p.norm() > 1e-6)?
            .try_normalize()?;
        let normal = e1.cross(e2);
        if dirs.iter().any(|d| normal.dot(*d).abs() > 1e-9) {
            return None;
        }
        let angles: Vec<f64> = dirs
            .iter()
            .map(|d| {
                // Rays a rounding error below e1 are at 0, not just under 2π.
                let a = d.dot(e2).atan2(d.dot(e1));
                if a < 0.0 && a > -1e-9 {
                    0.0
                } else {
                    a.rem_euclid(std::f64::consts::TAU)
                }
            })
            .collect();
        angles
            .windows(2)
            .all(|w| w[0] <= w[1])
            .then_some(Fan { e1, e2, angles })
    }

    /// The plane's unit normal in the sensor's frame.
    pub(super) fn normal(&self) -> Vec3 {
        self.e1.cross(self.e2)
    }

    /// Casts every ray (`dirs`: the fan's rays in `{w}`, from `o`) against
    /// `candidates`, lowering `best[i]` (initially each ray's range) to the
    /// nearest hit. `rotation` maps the sensor's frame to `{w}`.
    pub(super) fn cast(
        &self,
        o: Vec3,
        rotation: &Mat3,
        dirs: &[Vec3],
        targets: &[(Option<crate::constraints::BodyId>, Target)],
        candidates: &[usize],
        best: &mut [f64],
    ) {
        use std::f64::consts::TAU;
        let (e1, e2) = (*rotation * self.e1, *rotation * self.e2);
        for &j in candidates {
            let target = &targets[j].1;
            let (c, r) = target.bounding_sphere();
            let w = c - o;
            let (x, y) = (w.dot(e1), w.dot(e2));
            let in_plane = x.hypot(y);
            // The sphere's section by the plane (the caller culled spheres
            // that miss it).
            let n = w - e1 * x - e2 * y;
            let section = (r * r - n.norm_squared()).max(0.0).sqrt();
            let ranges: [(f64, f64); 3] = if in_plane <= section {
                [(f64::NEG_INFINITY, f64::INFINITY), (1.0, 0.0), (1.0, 0.0)]
            } else {
                let a = y.atan2(x).rem_euclid(TAU);
                let half = (section / in_plane).asin() + 1e-9;
                [-TAU, 0.0, TAU].map(|shift| (a - half + shift, a + half + shift))
            };
            for (lo, hi) in ranges {
                let i0 = self.angles.partition_point(|&v| v < lo);
                let i1 = self.angles.partition_point(|&v| v <= hi);
                for i in i0..i1.max(i0) {
                    if let Some(t) = target.cast(o, dirs[i], best[i]) {
                        best[i] = t;
                    }
                }
            }
        }
    }
}

/// False if the sphere `(c, r)` lies outside the cone of `axis` (unit) and
/// `half_angle` `[rad]` from `o`.
pub(super) fn in_cone(o: Vec3, axis: Vec3, half_angle: f64, c: Vec3, r: f64) -> bool {
    let w = c - o;
    let dist = w.norm();
    if dist <= r {
        return true;
    }
    let angle = (w.dot(axis) / dist).clamp(-1.0, 1.0).acos();
    angle <= half_angle + (r / dist).asin() + 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Capsule, Shape};

    #[test]
    fn a_fan_finds_the_same_hits_as_casting_every_ray() {
        let dirs: Vec<Vec3> = (0..1081)
            .map(|i| {
                let a = (-135.0 + 0.25 * i as f64).to_radians();
                Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let fan = Fan::new(&dirs).expect("a sorted planar fan");
        let mut targets = Vec::new();
        for (k, (x, y)) in [(1.0, 0.0), (-0.5, 0.9), (-1.06, -1.06), (0.2, -2.0), (-3.0, 0.0)]
            .into_iter()
            .enumerate()
        {
            let c = Capsule::new(Vec3::new(x, y, -1.0), Vec3::new(x, y, 1.0), 0.1 + 0.05 * k as f64).unwrap();
            targets.push((None, Target::new(&Shape::Capsule(c))));
        }
        // Balls are their own bounding spheres: the windows must be exact.
        for (x, y, z) in [(2.0, 0.3, 0.0), (-0.2, 1.5, 0.1), (-1.4, -1.45, -0.2)] {
            let ball = Capsule::new(Vec3::new(x, y, z), Vec3::new(x, y, z), 0.3).unwrap();
            targets.push((None, Target::new(&Shape::Capsule(ball))));
        }
        let candidates: Vec<usize> = (0..targets.len()).collect();
        let mut best = vec![10.0; dirs.len()];
        fan.cast(
            Vec3::ZERO,
            &Mat3::IDENTITY,
            &dirs,
            &targets,
            &candidates,
            &mut best,
        );
        let mut hits = 0;
        for (i, d) in dirs.iter().enumerate() {
            let brute = targets
                .iter()
                .filter_map(|(_, t)| t.cast(Vec3::ZERO, *d, 10.0))
                .fold(10.0, f64::min);
            assert_eq!(best[i], brute, "ray {i}");
            hits += usize::from(brute < 10.0);
        }
        assert!(hits > 100, "{hits}");
        // Unsorted or non-planar rays make no fan.
        let diagonal = Vec3::new(1.0, 1.0, 0.0).try_normalize().unwrap();
        assert!(Fan::new(&[Vec3::X, Vec3::Y, diagonal]).is_none());
        assert!(Fan::new(&[Vec3::X, Vec3::Y, Vec3::Z]).is_none());
    }
}
