//! The joints' speed limits as a box, for exact screening of rows that can
//! never bind.

use std::ops::Range;

/// The speed limits `|q̇ᵢ| ≤ Vᵢ`, with a planar base's limits held in its own
/// frame (`|cos ψ ẋ + sin ψ ẏ| ≤ V_x`, `|−sin ψ ẋ + cos ψ ẏ| ≤ V_y`,
/// `|ψ̇| ≤ V_ψ`), as the joint-limit constraint imposes them.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityBox {
    /// Speed limit per joint `[rad/s]` or `[m/s]` (base entries unused if
    /// `base` is set).
    pub speeds: Vec<f64>,
    /// The base's joints (x, y, yaw) and its limits in its own frame.
    pub base: Option<(Range<usize>, [f64; 3])>,
}

impl VelocityBox {
    /// `max a·q̇` over the box at base yaw `yaw` `[rad]`: the fastest the
    /// row's value can change. A row `a·q̇ ≥ lo` with `lo < −max_rate` can
    /// never bind inside the box.
    pub fn max_rate(&self, a: &[f64], yaw: f64) -> f64 {
        self.max_rate_at(a, yaw.sin_cos())
    }

    /// [`VelocityBox::max_rate`] with the base yaw's `(sin, cos)` computed
    /// once for many rows.
    pub fn max_rate_at(&self, a: &[f64], (s, co): (f64, f64)) -> f64 {
        let n = a.len().min(self.speeds.len());
        let (a, speeds) = (&a[..n], &self.speeds[..n]);
        let base = self
            .base
            .as_ref()
            .map_or(n..n, |(c, _)| c.start.min(n)..c.end.min(n));
        // Four independent sums, so the additions do not wait on each other.
        let joints = |a: &[f64], v: &[f64]| -> f64 {
            let (a4, v4) = (a.chunks_exact(4), v.chunks_exact(4));
            let tail = a4
                .remainder()
                .iter()
                .zip(v4.remainder())
                .fold(0.0, |t, (a, v)| t + a.abs() * v);
            let mut s = [0.0f64; 4];
            for (a, v) in a4.zip(v4) {
                for k in 0..4 {
                    s[k] += a[k].abs() * v[k];
                }
            }
            (s[0] + s[1]) + (s[2] + s[3]) + tail
        };
        let total =
            joints(&a[..base.start], &speeds[..base.start]) + joints(&a[base.end..], &speeds[base.end..]);
        total + self.base_rate(a, (s, co))
    }

    /// `max a·q̇_base` over the base's limits for the base columns' entries
    /// `a` (x, y, yaw) of a row; `None` without a base.
    pub fn max_rate_of_base(&self, a: [f64; 3], (s, co): (f64, f64)) -> Option<f64> {
        let (_, [vx, vy, vw]) = self.base.as_ref()?;
        let [ax, ay, aw] = a;
        Some((co * ax + s * ay).abs() * vx + (-s * ax + co * ay).abs() * vy + aw.abs() * vw)
    }

    /// The base columns' share of [`VelocityBox::max_rate_at`].
    fn base_rate(&self, a: &[f64], (s, co): (f64, f64)) -> f64 {
        let Some((c, _)) = &self.base else {
            return 0.0;
        };
        // In base axes the box is |u| ≤ V_x, |w| ≤ V_y.
        self.max_rate_of_base([a[c.start], a[c.start + 1], a[c.start + 2]], (s, co))
            .unwrap_or(0.0)
    }
}
