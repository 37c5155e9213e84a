//! The 6×n geometric Jacobian buffer.

use crate::spatial::Vec3;

/// A 6×n geometric Jacobian, stored row-major.
///
/// Rows are `[vx vy vz wx wy wz]`: the linear velocity `[m/s]` of a point
/// and the angular velocity `[rad/s]` of its body, per unit joint velocity;
/// one column per joint. Which frame the rows are expressed in is said by
/// the function that fills it.
///
/// The buffer is meant to be allocated once and refilled every cycle:
/// [`Jacobian::fill_zero`] and the filling functions never allocate.
#[derive(Clone, Debug, PartialEq)]
pub struct Jacobian {
    cols: usize,
    data: Vec<f64>,
}

impl Jacobian {
    /// A 6×`cols` matrix of zeros.
    pub fn zeros(cols: usize) -> Self {
        Jacobian {
            cols,
            data: vec![0.0; 6 * cols],
        }
    }

    /// Number of rows (always 6).
    pub const fn rows(&self) -> usize {
        6
    }

    /// Number of columns (joints).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Sets every entry to zero, keeping the size.
    pub fn fill_zero(&mut self) {
        self.data.fill(0.0);
    }

    /// Changes the number of columns and zeroes the matrix. Allocates only
    /// if the matrix grows beyond its capacity.
    pub fn resize(&mut self, cols: usize) {
        self.cols = cols;
        self.data.clear();
        self.data.resize(6 * cols, 0.0);
    }

    /// Row `i` (`0..6`).
    ///
    /// # Panics
    /// If `i >= 6`.
    pub fn row(&self, i: usize) -> &[f64] {
        assert!(i < 6, "Jacobian row {i} out of range");
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Row `i` (`0..6`), mutable.
    ///
    /// # Panics
    /// If `i >= 6`.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        assert!(i < 6, "Jacobian row {i} out of range");
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Entry `(i, j)`.
    ///
    /// # Panics
    /// If `i >= 6` or `j >= cols()`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(i < 6 && j < self.cols, "Jacobian entry ({i}, {j}) out of range");
        self.data[i * self.cols + j]
    }

    /// Sets entry `(i, j)`.
    ///
    /// # Panics
    /// If `i >= 6` or `j >= cols()`.
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        assert!(i < 6 && j < self.cols, "Jacobian entry ({i}, {j}) out of range");
        self.data[i * self.cols + j] = value;
    }

    /// Sets column `j` to the linear part `v` and the angular part `w`.
    ///
    /// # Panics
    /// If `j >= cols()`.
    pub fn set_column(&mut self, j: usize, v: Vec3, w: Vec3) {
        assert!(j < self.cols, "Jacobian column {j} out of range");
        let c = self.cols;
        let d = &mut self.data;
        d[j] = v.x;
        d[c + j] = v.y;
        d[2 * c + j] = v.z;
        d[3 * c + j] = w.x;
        d[4 * c + j] = w.y;
        d[5 * c + j] = w.z;
    }

    /// Adds the linear part `v` and the angular part `w` to column `j`.
    ///
    /// # Panics
    /// If `j >= cols()`.
    pub fn add_column(&mut self, j: usize, v: Vec3, w: Vec3) {
        assert!(j < self.cols, "Jacobian column {j} out of range");
        let c = self.cols;
        let d = &mut self.data;
        d[j] += v.x;
        d[c + j] += v.y;
        d[2 * c + j] += v.z;
        d[3 * c + j] += w.x;
        d[4 * c + j] += w.y;
        d[5 * c + j] += w.z;
    }

    /// The linear part (rows 0–2) of column `j`.
    ///
    /// # Panics
    /// If `j >= cols()`.
    pub fn linear(&self, j: usize) -> Vec3 {
        Vec3::new(self.get(0, j), self.get(1, j), self.get(2, j))
    }

    /// The angular part (rows 3–5) of column `j`.
    ///
    /// # Panics
    /// If `j >= cols()`.
    pub fn angular(&self, j: usize) -> Vec3 {
        Vec3::new(self.get(3, j), self.get(4, j), self.get(5, j))
    }

    /// The twist `J·q̇` as `(v, ω)`.
    ///
    /// # Panics
    /// If `qdot.len() != cols()`.
    pub fn apply(&self, qdot: &[f64]) -> (Vec3, Vec3) {
        assert_eq!(qdot.len(), self.cols, "Jacobian::apply: wrong length");
        let r = |i: usize| self.row(i).iter().zip(qdot).map(|(a, b)| a * b).sum::<f64>();
        (Vec3::new(r(0), r(1), r(2)), Vec3::new(r(3), r(4), r(5)))
    }

    /// The entries, row-major (`6 · cols()` values).
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// A `faer` view of the matrix (6 × `cols()`).
    pub fn as_mat(&self) -> faer::MatRef<'_, f64> {
        faer::MatRef::from_row_major_slice(&self.data, 6, self.cols)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_land_in_the_right_rows() {
        let mut j = Jacobian::zeros(3);
        j.set_column(1, Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0));
        assert_eq!(j.row(2), &[0.0, 3.0, 0.0]);
        assert_eq!(j.get(5, 1), 6.0);
        assert_eq!(j.angular(1), Vec3::new(4.0, 5.0, 6.0));
        assert_eq!(j.as_mat()[(4, 1)], 5.0);
        let (v, w) = j.apply(&[0.0, 2.0, 7.0]);
        assert_eq!((v.y, w.z), (4.0, 12.0));
        // Written through `row_mut`, read through the other views.
        j.row_mut(3).copy_from_slice(&[7.0, 8.0, 9.0]);
        assert_eq!((j.get(3, 0), j.get(3, 2), j.angular(1).x), (7.0, 9.0, 8.0));
        assert_eq!(j.row(4), &[0.0, 5.0, 0.0]);
        j.fill_zero();
        assert!(j.as_slice().iter().all(|&x| x == 0.0));
        assert_eq!(j.cols(), 3);
    }
}
