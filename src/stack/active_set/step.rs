//! Along a Newton direction: the exact line search on the level's
//! piecewise quadratic, and the ratio test on the hard rows.

use super::super::dense::{dot2, norm};
use super::super::levels::LevelInput;
use super::super::rows::Rows;
use super::hard::Active;
use super::{BLOCK_TOL, SLOPE_TOL, Workspace};

impl Workspace {
    /// Exact line search on the level's piecewise quadratic along
    /// `step.dx` (of norm `dnorm`), which also sets each soft row's rate
    /// `level.beta`: the optimal step length and the number of
    /// breakpoints crossed before it, or `None` if the direction does not
    /// descend.
    pub(super) fn line_search(&mut self, rows: &Rows, dnorm: f64) -> Option<(f64, usize)> {
        let m = self.level.rows.len();
        // Exact line search on the piecewise quadratic.
        let mut slope = 0.0;
        let mut curv = 0.0;
        self.step.events.clear();
        for k in 0..m {
            let r = rows.row(self.level.rows[k]);
            let mut beta = rows.dot(self.level.rows[k], &self.step.dx);
            if beta.abs() <= BLOCK_TOL * self.level.norm2[k].sqrt() * dnorm {
                // Rounding noise of a row whose direction is pinned.
                beta = 0.0;
            }
            self.level.beta[k] = beta;
            let alpha = self.level.alpha[k];
            let b2 = beta * beta;
            if r.lo == r.hi {
                slope += beta * (alpha - r.lo);
                curv += b2;
                continue;
            }
            if beta == 0.0 {
                continue;
            }
            let mut event = |t: f64, dc: f64| self.step.events.push((t.max(0.0), dc));
            if alpha < r.lo {
                slope += beta * (alpha - r.lo);
                curv += b2;
                if beta > 0.0 {
                    event((r.lo - alpha) / beta, -b2);
                    if r.hi < f64::INFINITY {
                        event((r.hi - alpha) / beta, b2);
                    }
                }
            } else if alpha > r.hi {
                slope += beta * (alpha - r.hi);
                curv += b2;
                if beta < 0.0 {
                    event((r.hi - alpha) / beta, -b2);
                    if r.lo > f64::NEG_INFINITY {
                        event((r.lo - alpha) / beta, b2);
                    }
                }
            } else if beta > 0.0 && r.hi < f64::INFINITY {
                event((r.hi - alpha) / beta, b2);
            } else if beta < 0.0 && r.lo > f64::NEG_INFINITY {
                event((r.lo - alpha) / beta, b2);
            }
        }
        if slope >= 0.0 {
            return None;
        }
        // Slope and curvature below these are rounding noise.
        let flat_slope = -SLOPE_TOL * slope;
        let mut flat_curv = SLOPE_TOL * curv;
        let mut t_cur = 0.0;
        let mut step = None;
        let mut crossed = 0usize;
        // Walk the breakpoints in order; only the first few are usually
        // reached, so they are selected in growing chunks, not sorted.
        let cmp = |a: &(f64, f64), b: &(f64, f64)| a.0.total_cmp(&b.0);
        let (mut lo, mut chunk) = (0, 16);
        'walk: while lo < self.step.events.len() {
            let hi = self.step.events.len().min(lo + chunk);
            if hi < self.step.events.len() {
                self.step.events[lo..].select_nth_unstable_by(hi - lo - 1, cmp);
            }
            self.step.events[lo..hi].sort_unstable_by(cmp);
            for &(te, dc) in &self.step.events[lo..hi] {
                if curv > 0.0 {
                    let root = t_cur - slope / curv;
                    if root <= te {
                        step = Some(root);
                        break 'walk;
                    }
                }
                slope += curv * (te - t_cur);
                t_cur = te;
                curv += dc;
                flat_curv = flat_curv.max(SLOPE_TOL * curv);
                if curv <= flat_curv {
                    curv = 0.0;
                }
                crossed += 1;
                if slope >= -flat_slope {
                    step = Some(t_cur);
                    break 'walk;
                }
            }
            lo = hi;
            chunk *= 4;
        }
        // Past every breakpoint: the minimum of the last piece, or, where
        // no curvature is left (none, or less than rounding's share of the
        // largest met), the last breakpoint: a step without end would
        // follow a slope of the same size, not a descent.
        let t_soft = step.unwrap_or(if curv > 0.0 { t_cur - slope / curv } else { t_cur });
        Some((t_soft, crossed))
    }

    /// The ratio test on the hard rows outside the working set, up to
    /// `t_soft` along `step.dx` (of norm `dnorm`): the step length and the
    /// row that blocks it, if one does.
    pub(super) fn ratio_test(
        &mut self,
        earlier: &[LevelInput<'_>],
        t_soft: f64,
        dnorm: f64,
    ) -> (f64, Option<Active>) {
        // Ratio test on the hard rows outside the working set, up to
        // t_soft. A row whose distance (a lower bound, kept from its
        // last evaluation minus the path length since) exceeds the step
        // length cannot block and is not evaluated.
        let mut t = t_soft;
        let mut rate_best = 0.0;
        let mut block: Option<Active> = None;
        self.hard.span_step.clear();
        for r in &self.hard.spans {
            self.hard.span_step.push(norm(&self.step.dx[r.clone()]));
        }
        // Chunks in the order a step along d could first reach them:
        // once one is beyond the step, so are the rest.
        let mut order = std::mem::take(&mut self.hard.order);
        order.clear();
        for (c, k) in self.hard.chunks.iter().enumerate() {
            let gap = k.clear - self.hard.span_moved[k.span];
            let speed = self.hard.span_step[k.span];
            if speed > 0.0 && gap <= t * speed {
                order.push((gap / speed, c));
            }
        }
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (rows, clear) = (&mut self.hard.rows, &mut self.hard.clear);
        for &(reached_at, c) in &order {
            if reached_at > t {
                break;
            }
            let chunk = self.hard.chunks[c];
            let (speed, moved) = (self.hard.span_step[chunk.span], self.hard.span_moved[chunk.span]);
            let start = if c == 0 { 0 } else { self.hard.chunks[c - 1].end };
            // A row whose `clear` lies beyond the step's end (in its
            // columns) stays strictly inside over the step.
            let mut reach = moved + t * speed;
            let mut nearest = f64::INFINITY;
            // A chunk's rows are of one level.
            let coefficients = earlier[rows[start].level as usize].rows.coefficients();
            for j in start..chunk.end {
                if clear[j] > reach {
                    if clear[j] < nearest {
                        nearest = clear[j];
                    }
                    continue;
                }
                let h = &rows[j];
                if h.in_work || h.set_aside {
                    clear[j] = moved;
                    nearest = nearest.min(moved);
                    continue;
                }
                // Over the row's own columns, inside the chunk's.
                let cols = h.cols();
                let a = &h.a_in(coefficients, self.n)[cols.clone()];
                let (alpha, beta) = dot2(a, &self.x[cols.clone()], &self.step.dx[cols]);
                let (lo, hi, a_norm) = (h.lo, h.hi, h.norm);
                clear[j] = moved + (alpha - lo).min(hi - alpha).max(0.0) / a_norm;
                nearest = nearest.min(clear[j]);
                let thr = BLOCK_TOL * a_norm * dnorm;
                let (gap, upper) = if beta > thr && hi < f64::INFINITY {
                    (hi - alpha, true)
                } else if beta < -thr && lo > f64::NEG_INFINITY {
                    (lo - alpha, false)
                } else {
                    continue;
                };
                let tj = (gap / beta).max(0.0);
                // Ties (degenerate vertices) go to the row crossed fastest.
                let rate = beta.abs() / a_norm;
                if tj < t || (block.is_some() && tj == t && rate > rate_best) {
                    t = tj;
                    reach = moved + t * speed;
                    rate_best = rate;
                    block = Some(Active { row: j, upper });
                }
            }
            self.hard.chunks[c].clear = nearest;
        }
        self.hard.order = order;
        (t, block)
    }
}
