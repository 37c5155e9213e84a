//! Small fixed-size spatial maths: 3-vectors, rotation matrices, unit
//! quaternions, rigid poses and skew matrices.
//!
//! Conventions (see the crate docs): a pose named `a_from_b` maps
//! b-coordinates to a-coordinates; twists are `[v; ω]`, linear first;
//! quaternions use the Hamilton product and are stored scalar first,
//! `Quat { w, x, y, z }` = `[η, ε]`. Units: metres and radians.

use std::ops::{Add, AddAssign, Index, Mul, Neg, Sub, SubAssign};

/// A 3-vector `[m]` or `[rad]`, depending on use.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

impl Vec3 {
    /// The zero vector.
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);
    /// The unit x axis.
    pub const X: Vec3 = Vec3::new(1.0, 0.0, 0.0);
    /// The unit y axis.
    pub const Y: Vec3 = Vec3::new(0.0, 1.0, 0.0);
    /// The unit z axis.
    pub const Z: Vec3 = Vec3::new(0.0, 0.0, 1.0);

    /// A vector from its components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }
    /// A vector from an array.
    pub const fn from_array(a: [f64; 3]) -> Self {
        Vec3::new(a[0], a[1], a[2])
    }
    /// The components as an array.
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    /// Dot product.
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product `self × o`.
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Euclidean norm.
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// Squared Euclidean norm.
    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }
    /// The unit vector along `self`, or `None` if its norm is below `1e-12`
    /// or not finite.
    pub fn try_normalize(self) -> Option<Vec3> {
        let n = self.norm();
        (n > 1e-12 && n.is_finite()).then(|| self * (1.0 / n))
    }
    /// True if every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Component-wise absolute value.
    pub fn abs(self) -> Vec3 {
        Vec3::new(self.x.abs(), self.y.abs(), self.z.abs())
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl AddAssign for Vec3 {
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl SubAssign for Vec3 {
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
impl Index<usize> for Vec3 {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        match i {
            0 => &self.x,
            1 => &self.y,
            2 => &self.z,
            _ => panic!("Vec3 index {i} out of range"),
        }
    }
}

/// The skew-symmetric matrix `S(v)` with `S(v)·u = v × u`.
pub fn skew(v: Vec3) -> Mat3 {
    Mat3::from_rows([[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]])
}

/// A 3×3 matrix, row-major. Used for rotations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3 {
    /// Rows of the matrix.
    pub m: [[f64; 3]; 3],
}

impl Default for Mat3 {
    fn default() -> Self {
        Mat3::IDENTITY
    }
}

impl Mat3 {
    /// The identity.
    pub const IDENTITY: Mat3 = Mat3 {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    /// A matrix from its rows.
    pub const fn from_rows(m: [[f64; 3]; 3]) -> Self {
        Mat3 { m }
    }
    /// A matrix from its columns.
    pub fn from_cols(c0: Vec3, c1: Vec3, c2: Vec3) -> Self {
        Mat3::from_rows([[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]])
    }
    /// Column `j`.
    pub fn col(&self, j: usize) -> Vec3 {
        Vec3::new(self.m[0][j], self.m[1][j], self.m[2][j])
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> Vec3 {
        Vec3::from_array(self.m[i])
    }
    /// How far the matrix is from a rotation: the largest entry of
    /// `|RᵀR − I|`, or ∞ if its determinant is not positive (a reflection,
    /// or a singular matrix). Rounding leaves about 1e-15 in a rotation
    /// made in `f64`.
    pub fn rotation_deviation(&self) -> f64 {
        let m = &self.m;
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if det.is_nan() || det <= 0.0 {
            return f64::INFINITY;
        }
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                let g = self.col(i).dot(self.col(j)) - if i == j { 1.0 } else { 0.0 };
                worst = worst.max(g.abs());
            }
        }
        worst
    }
    /// The transpose (for a rotation, its inverse).
    pub fn transpose(&self) -> Mat3 {
        let m = &self.m;
        Mat3::from_rows([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }
    /// Rotation about the x axis by `a` `[rad]`.
    pub fn rot_x(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::from_rows([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    }
    /// Rotation about the y axis by `a` `[rad]`.
    pub fn rot_y(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::from_rows([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    }
    /// Rotation about the z axis by `a` `[rad]`.
    pub fn rot_z(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::from_rows([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    }
    /// URDF's roll-pitch-yaw: `Rz(yaw) · Ry(pitch) · Rx(roll)`.
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
        Mat3::rot_z(yaw) * Mat3::rot_y(pitch) * Mat3::rot_x(roll)
    }
    /// Rotation by `angle` `[rad]` about the unit vector `axis` (Rodrigues).
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Mat3 {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        Mat3::IDENTITY + k * s + (k * k) * (1.0 - c)
    }
    /// The rotation of a unit quaternion. A quaternion whose norm is not
    /// 1 (to 10⁻⁹ in its square) gives `‖q‖²` times that rotation — the
    /// zero matrix for the zero quaternion — which a check of the result
    /// refuses, not the identity.
    pub fn from_quat(q: Quat) -> Mat3 {
        let Quat { w, x, y, z } = q;
        let n2 = w * w + x * x + y * y + z * z;
        if (n2 - 1.0).abs() > 1e-9 {
            let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
            return Mat3::from_rows([
                [ww + xx - yy - zz, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), ww - xx + yy - zz, 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), ww - xx - yy + zz],
            ]);
        }
        Mat3::from_rows([
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ])
    }
    /// The unit quaternion of this rotation, with `w ≥ 0`.
    pub fn to_quat(&self) -> Quat {
        Quat::from_rotation(self)
    }
    /// True if every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.m.iter().flatten().all(|v| v.is_finite())
    }
}

impl Mul for Mat3 {
    type Output = Mat3;
    fn mul(self, o: Mat3) -> Mat3 {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.m[i][0] * o.m[0][j] + self.m[i][1] * o.m[1][j] + self.m[i][2] * o.m[2][j];
            }
        }
        Mat3 { m: r }
    }
}
impl Mul<Vec3> for Mat3 {
    type Output = Vec3;
    fn mul(self, v: Vec3) -> Vec3 {
        Vec3::new(self.row(0).dot(v), self.row(1).dot(v), self.row(2).dot(v))
    }
}
impl Mul<f64> for Mat3 {
    type Output = Mat3;
    fn mul(self, s: f64) -> Mat3 {
        let mut r = self.m;
        r.iter_mut().flatten().for_each(|v| *v *= s);
        Mat3 { m: r }
    }
}
impl Add for Mat3 {
    type Output = Mat3;
    fn add(self, o: Mat3) -> Mat3 {
        let mut r = self.m;
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] += o.m[i][j];
            }
        }
        Mat3 { m: r }
    }
}

/// A quaternion `w + x i + y j + z k`, scalar first (`[η, ε]`), Hamilton
/// product. Rotations are unit quaternions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// Scalar part η.
    pub w: f64,
    /// Vector part ε, x.
    pub x: f64,
    /// Vector part ε, y.
    pub y: f64,
    /// Vector part ε, z.
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    /// The identity rotation.
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// A quaternion from scalar `w` and vector part `(x, y, z)`.
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Quat { w, x, y, z }
    }
    /// The vector part ε.
    pub fn vector(self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }
    /// Rotation by `angle` `[rad]` about the unit vector `axis`.
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let (s, c) = (0.5 * angle).sin_cos();
        Quat::new(c, axis.x * s, axis.y * s, axis.z * s)
    }
    /// The exponential map of a rotation vector `r` (`[rad]`): rotation by
    /// `‖r‖` about `r/‖r‖`.
    pub fn from_rotation_vector(r: Vec3) -> Quat {
        let angle = r.norm();
        if angle < 1e-12 {
            // First order: exp(r) ≈ (1, r/2), renormalised.
            Quat::new(1.0, 0.5 * r.x, 0.5 * r.y, 0.5 * r.z).normalized()
        } else {
            Quat::from_axis_angle(r * (1.0 / angle), angle)
        }
    }
    /// The unit quaternion of a rotation matrix, with `w ≥ 0`.
    pub fn from_rotation(r: &Mat3) -> Quat {
        let m = &r.m;
        let tr = m[0][0] + m[1][1] + m[2][2];
        let q = if tr > 0.0 {
            let s = 2.0 * (tr + 1.0).sqrt();
            Quat::new(
                0.25 * s,
                (m[2][1] - m[1][2]) / s,
                (m[0][2] - m[2][0]) / s,
                (m[1][0] - m[0][1]) / s,
            )
        } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
            let s = 2.0 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
            Quat::new(
                (m[2][1] - m[1][2]) / s,
                0.25 * s,
                (m[0][1] + m[1][0]) / s,
                (m[0][2] + m[2][0]) / s,
            )
        } else if m[1][1] > m[2][2] {
            let s = 2.0 * (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt();
            Quat::new(
                (m[0][2] - m[2][0]) / s,
                (m[0][1] + m[1][0]) / s,
                0.25 * s,
                (m[1][2] + m[2][1]) / s,
            )
        } else {
            let s = 2.0 * (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt();
            Quat::new(
                (m[1][0] - m[0][1]) / s,
                (m[0][2] + m[2][0]) / s,
                (m[1][2] + m[2][1]) / s,
                0.25 * s,
            )
        };
        q.normalized().positive()
    }
    /// Norm of the quaternion.
    pub fn norm(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }
    /// The quaternion scaled to unit norm.
    pub fn normalized(self) -> Quat {
        let n = self.norm();
        Quat::new(self.w / n, self.x / n, self.y / n, self.z / n)
    }
    /// The conjugate; for a unit quaternion, its inverse.
    pub fn conjugate(self) -> Quat {
        Quat::new(self.w, -self.x, -self.y, -self.z)
    }
    /// The same rotation with a non-negative scalar part (the short way round).
    pub fn positive(self) -> Quat {
        if self.w < 0.0 {
            Quat::new(-self.w, -self.x, -self.y, -self.z)
        } else {
            self
        }
    }
    /// Dot product of the four components.
    pub fn dot(self, o: Quat) -> f64 {
        self.w * o.w + self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// The orientation error of `self` (an error quaternion such as
    /// `Q_d ⊗ Q⁻¹`), taken the short way round, along the rotation's axis:
    /// `e_o = 2η ε` (= `sin θ · axis`) up to a quarter turn, where for small
    /// errors it is the rotation vector `[rad]`; past a quarter turn
    /// `(2 − sin θ) · axis`, so that the error keeps growing up to a half
    /// turn (where `2η ε` would vanish) and stays continuously
    /// differentiable in θ.
    pub fn error_vector(self) -> Vec3 {
        let q = self.positive();
        if q.w >= std::f64::consts::FRAC_1_SQRT_2 {
            return q.vector() * (2.0 * q.w);
        }
        let s = q.vector().norm();
        q.vector() * ((2.0 - 2.0 * q.w * s) / s)
    }
    /// The rotation angle `[rad]` in `[0, π]`.
    pub fn angle(self) -> f64 {
        let q = self.positive();
        2.0 * q.vector().norm().atan2(q.w)
    }
    /// Rotates a vector.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        Mat3::from_quat(self) * v
    }
    /// Integrates a world-frame (left) angular velocity `omega` `[rad/s]`
    /// over `dt` `[s]` with the exponential map: `Q ← exp(ω dt) ⊗ Q`, the
    /// solution of `Q̇ = ½ (0, ω) ⊗ Q`; the result is renormalised.
    pub fn integrate_world(self, omega: Vec3, dt: f64) -> Quat {
        (Quat::from_rotation_vector(omega * dt) * self).normalized()
    }
}

impl Mul for Quat {
    type Output = Quat;
    /// The Hamilton product.
    fn mul(self, o: Quat) -> Quat {
        Quat::new(
            self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        )
    }
}

/// A rigid transform `a_from_b`: `p_a = rotation · p_b + translation`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Orientation of frame b in frame a.
    pub rotation: Mat3,
    /// Origin of frame b in frame a `[m]`.
    pub translation: Vec3,
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rotation: Mat3::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// A pose from a rotation and a translation.
    pub const fn new(rotation: Mat3, translation: Vec3) -> Self {
        Pose {
            rotation,
            translation,
        }
    }
    /// A pure translation.
    pub const fn from_translation(t: Vec3) -> Self {
        Pose::new(Mat3::IDENTITY, t)
    }
    /// A pose from a translation and a unit quaternion (see
    /// [`Mat3::from_quat`] for one that is not).
    pub fn from_parts(translation: Vec3, q: Quat) -> Self {
        Pose::new(Mat3::from_quat(q), translation)
    }
    /// URDF's origin: `Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Pose::new(Mat3::from_rpy(rpy[0], rpy[1], rpy[2]), Vec3::from_array(xyz))
    }
    /// The planar pose `(x, y, yaw)` at height `z`.
    pub fn planar(x: f64, y: f64, yaw: f64, z: f64) -> Self {
        Pose::new(Mat3::rot_z(yaw), Vec3::new(x, y, z))
    }
    /// The inverse transform `b_from_a`.
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose::new(rt, -(rt * self.translation))
    }
    /// Maps a point from b- to a-coordinates.
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }
    /// Maps a direction from b- to a-coordinates (rotation only).
    pub fn transform_vector(&self, v: Vec3) -> Vec3 {
        self.rotation * v
    }
    /// The orientation as a unit quaternion with `w ≥ 0`.
    pub fn quat(&self) -> Quat {
        self.rotation.to_quat()
    }
    /// True if every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.is_finite() && self.translation.is_finite()
    }
}

impl Mul for Pose {
    type Output = Pose;
    /// Composition: `a_from_b * b_from_c = a_from_c`.
    fn mul(self, o: Pose) -> Pose {
        Pose::new(self.rotation * o.rotation, self.transform_point(o.translation))
    }
}

/// Wraps an angle `[rad]` to `(−π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn assert_mat_eq(a: &Mat3, b: &Mat3, eps: f64) {
        for i in 0..3 {
            for j in 0..3 {
                assert_relative_eq!(a.m[i][j], b.m[i][j], epsilon = eps);
            }
        }
    }

    #[test]
    fn quaternion_and_matrix_round_trip() {
        for (axis, angle) in [
            (Vec3::X, 0.3),
            (Vec3::new(1.0, -2.0, 0.5), 2.9),
            (Vec3::Z, 3.1),
            (Vec3::Y, -1.0),
        ] {
            let axis = axis.try_normalize().unwrap();
            let r = Mat3::from_axis_angle(axis, angle);
            let q = Quat::from_rotation(&r);
            assert_mat_eq(&Mat3::from_quat(q), &r, 1e-12);
            assert_mat_eq(&Mat3::from_quat(Quat::from_axis_angle(axis, angle)), &r, 1e-12);
            assert_relative_eq!(q.angle(), angle.abs(), epsilon = 1e-12);
        }
    }

    #[test]
    fn hamilton_product_composes_rotations_like_matrices() {
        let a = Quat::from_axis_angle(Vec3::X, 0.7);
        let b = Quat::from_axis_angle(Vec3::new(0.0, 0.6, 0.8), -1.3);
        assert_mat_eq(
            &Mat3::from_quat(a * b),
            &(Mat3::from_quat(a) * Mat3::from_quat(b)),
            1e-12,
        );
    }

    #[test]
    fn rpy_follows_the_urdf_convention() {
        let r = Mat3::from_rpy(0.1, 0.2, 0.3);
        let expect = Mat3::rot_z(0.3) * Mat3::rot_y(0.2) * Mat3::rot_x(0.1);
        assert_mat_eq(&r, &expect, 1e-15);
        // Rx(π/2) maps y to z.
        let v = Mat3::from_rpy(std::f64::consts::FRAC_PI_2, 0.0, 0.0) * Vec3::Y;
        assert_relative_eq!(v.z, 1.0, epsilon = 1e-15);
    }

    #[test]
    fn pose_inverse_and_composition() {
        let p = Pose::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        let id = p * p.inverse();
        assert_mat_eq(&id.rotation, &Mat3::IDENTITY, 1e-14);
        assert!(id.translation.norm() < 1e-14);
    }

    #[test]
    fn world_rate_integration_matches_the_exponential_map() {
        let q0 = Quat::from_axis_angle(Vec3::Y, 0.4);
        let omega = Vec3::new(0.0, 0.0, 2.0);
        let mut q = q0;
        for _ in 0..1000 {
            q = q.integrate_world(omega, 1e-3);
        }
        // Constant world rate about z for 1 s: Rz(2) · R0.
        let expect = Mat3::rot_z(2.0) * Mat3::from_quat(q0);
        assert_mat_eq(&Mat3::from_quat(q), &expect, 1e-10);
        assert_relative_eq!(q.norm(), 1.0, epsilon = 1e-14);
    }

    #[test]
    fn error_vector_is_short_way_round() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let axis = Vec3::new(0.2, 0.9, -0.4).try_normalize().unwrap();
        // Either side of a half turn, and on to a full one: a rotation by θ
        // is one by θ − 2π, the shorter way past a half turn.
        for theta in [0.1, 1.2, PI - 0.05, PI + 0.05, 2.0 * PI - 1.2, 2.0 * PI - 0.1] {
            let short = if theta > PI { theta - 2.0 * PI } else { theta };
            let size = if short.abs() <= FRAC_PI_2 {
                short.abs().sin()
            } else {
                2.0 - short.abs().sin()
            };
            let q = Quat::from_axis_angle(axis, theta);
            for q in [q, Quat::new(-q.w, -q.x, -q.y, -q.z)] {
                let e = q.error_vector();
                let along = e.dot(axis);
                assert!((e - axis * along).norm() < 1e-12, "θ = {theta}: {e:?}");
                assert_relative_eq!(along, short.signum() * size, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn error_vector_follows_the_axis_the_short_way_round_up_to_a_half_turn() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let axis = Vec3::new(1.0, -2.0, 0.5).try_normalize().unwrap();
        let magnitude = |theta: f64| {
            let e = Quat::from_axis_angle(axis, theta).error_vector();
            // Always along the rotation's own axis, the short way round.
            let along = e.dot(axis);
            assert!((e - axis * along).norm() < 1e-12, "θ = {theta}: {e:?}");
            along
        };
        for theta in [0.0, 0.3, 1.0, FRAC_PI_2 - 1e-9] {
            assert_relative_eq!(magnitude(theta), theta.sin(), epsilon = 1e-12);
        }
        for theta in [FRAC_PI_2 + 1e-9, 2.0, 3.0, PI] {
            assert_relative_eq!(magnitude(theta), 2.0 - theta.sin(), epsilon = 1e-9);
        }
        // Growing all the way: a half turn is the largest error, not zero.
        let samples: Vec<f64> = (0..=100).map(|k| magnitude(PI * k as f64 / 100.0)).collect();
        assert!(samples.windows(2).all(|w| w[1] > w[0]), "{samples:?}");
        assert_relative_eq!(magnitude(PI), 2.0, epsilon = 1e-12);
        // Past a half turn it is the other way round.
        assert!(magnitude(PI + 0.2) < 0.0);
        // Continuous (and flat) where the two forms meet.
        assert!((magnitude(FRAC_PI_2 + 1e-7) - magnitude(FRAC_PI_2 - 1e-7)).abs() < 1e-12);
    }

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vec3::new(0.3, -1.0, 2.0);
        let b = Vec3::new(-0.5, 0.25, 1.5);
        let d = skew(a) * b - a.cross(b);
        assert!(d.norm() < 1e-15);
    }
}
