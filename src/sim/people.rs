//! People as moving obstacles: a vertical capsule walking a [`Walk`].

use crate::error::{Error, Result};
use crate::geometry::Capsule;
use crate::spatial::Vec3;

/// Length of the slow stretch at the end of [`Walk::approach`] `[m]`.
pub const SLOW_STRETCH: f64 = 0.5;

/// A path on the floor: waypoints `(x, y)` `[m]` in `{w}`, a walking speed
/// per segment `[m/s]` and a pause at each waypoint `[s]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    points: Vec<[f64; 2]>,
    speeds: Vec<f64>,
    pauses: Vec<f64>,
}

fn invalid(name: &str, reason: impl Into<String>) -> Error {
    Error::InvalidParameter {
        name: name.into(),
        reason: reason.into(),
    }
}

fn unit_2d(v: [f64; 2], name: &str) -> Result<[f64; 2]> {
    let n = v[0].hypot(v[1]);
    if !(n.is_finite() && n > 0.0) {
        return Err(invalid(
            name,
            format!("must be a finite non-zero vector, got {v:?}"),
        ));
    }
    Ok([v[0] / n, v[1] / n])
}

impl Walk {
    /// A walk through `points` with `speeds[i]` on the segment from point
    /// `i` to `i + 1` and no pauses.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] without points, for a non-finite point,
    /// for `speeds.len() != points.len() − 1` or a speed that is not finite
    /// and positive.
    pub fn new(points: Vec<[f64; 2]>, speeds: Vec<f64>) -> Result<Walk> {
        if points.is_empty() {
            return Err(invalid("points", "a walk needs at least one point"));
        }
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid("points", "must be finite"));
        }
        if speeds.len() + 1 != points.len() {
            return Err(invalid(
                "speeds",
                format!(
                    "need one per segment ({}), got {}",
                    points.len() - 1,
                    speeds.len()
                ),
            ));
        }
        if let Some(s) = speeds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(invalid("speeds", format!("must be finite and positive, got {s}")));
        }
        let pauses = vec![0.0; points.len()];
        Ok(Walk {
            points,
            speeds,
            pauses,
        })
    }

    /// Standing still at `at` (one waypoint, no segment).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite point.
    pub fn standing(at: [f64; 2]) -> Result<Walk> {
        Walk::new(vec![at], vec![])
    }

    /// The same walk pausing `pauses[i]` `[s]` at waypoint `i` (the first
    /// pause delays the start, the last one the finish).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a wrong count or a pause that is not
    /// finite and ≥ 0.
    pub fn with_pauses(mut self, pauses: Vec<f64>) -> Result<Walk> {
        if pauses.len() != self.points.len() {
            return Err(invalid(
                "pauses",
                format!(
                    "need one per waypoint ({}), got {}",
                    self.points.len(),
                    pauses.len()
                ),
            ));
        }
        if let Some(p) = pauses.iter().find(|p| !(p.is_finite() && **p >= 0.0)) {
            return Err(invalid("pauses", format!("must be finite and ≥ 0, got {p}")));
        }
        self.pauses = pauses;
        Ok(self)
    }

    /// A straight walk along `heading` at `speed` `[m/s]` that passes
    /// `point` tangentially: the path's closest point is
    /// `point + offset · left`, `left` being `heading` turned +90°, so the
    /// walker's centre comes within `|offset|` `[m]` of `point` (a person's
    /// surface within `|offset| − radius`). The walk starts and ends `lead`
    /// `[m]` before and after the closest point.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a zero heading, a non-positive speed
    /// or a negative lead.
    pub fn passing(point: [f64; 2], heading: [f64; 2], offset: f64, speed: f64, lead: f64) -> Result<Walk> {
        let h = unit_2d(heading, "heading")?;
        if !(lead.is_finite() && lead >= 0.0 && offset.is_finite()) {
            return Err(invalid("lead, offset", "must be finite, lead ≥ 0"));
        }
        let c = [point[0] - offset * h[1], point[1] + offset * h[0]];
        let start = [c[0] - lead * h[0], c[1] - lead * h[1]];
        let end = [c[0] + lead * h[0], c[1] + lead * h[1]];
        Walk::new(vec![start, c, end], vec![speed, speed])
    }

    /// A head-on approach: from `from` straight toward `target` at `speed`
    /// `[m/s]`, slowing to `slow_speed` over the last [`SLOW_STRETCH`]
    /// (0.5 m) before stopping with the walker's centre `stop` `[m]` from
    /// `target` (a person's surface at `stop − radius`), lingering `linger`
    /// `[s]`, then walking back to `from` at `speed`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `from` is not farther than `stop` from
    /// `target`, or for bad speeds or times.
    pub fn approach(
        from: [f64; 2],
        target: [f64; 2],
        stop: f64,
        speed: f64,
        slow_speed: f64,
        linger: f64,
    ) -> Result<Walk> {
        let away = [from[0] - target[0], from[1] - target[1]];
        let dist = away[0].hypot(away[1]);
        if !(stop.is_finite() && stop >= 0.0 && dist > stop) {
            return Err(invalid(
                "stop",
                format!("must be ≥ 0 and less than the start's distance {dist}, got {stop}"),
            ));
        }
        let u = unit_2d(away, "from − target")?;
        let at = |r: f64| [target[0] + r * u[0], target[1] + r * u[1]];
        let stop_point = at(stop);
        let (points, speeds, pauses) = if dist - stop > SLOW_STRETCH {
            (
                vec![from, at(stop + SLOW_STRETCH), stop_point, from],
                vec![speed, slow_speed, speed],
                vec![0.0, 0.0, linger, 0.0],
            )
        } else {
            (
                vec![from, stop_point, from],
                vec![slow_speed, speed],
                vec![0.0, linger, 0.0],
            )
        };
        Walk::new(points, speeds)?.with_pauses(pauses)
    }

    /// The waypoints `[m]`.
    pub fn waypoints(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The speed of each segment `[m/s]`.
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// The pause at each waypoint `[s]`.
    pub fn pauses(&self) -> &[f64] {
        &self.pauses
    }

    /// Total time from start to finish `[s]`.
    pub fn duration(&self) -> f64 {
        let walking: f64 = (0..self.speeds.len())
            .map(|i| self.segment_length(i) / self.speeds[i])
            .sum();
        walking + self.pauses.iter().sum::<f64>()
    }

    fn segment_length(&self, i: usize) -> f64 {
        let (a, b) = (self.points[i], self.points[i + 1]);
        (b[0] - a[0]).hypot(b[1] - a[1])
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Waiting,
    Pausing { at: usize, left: f64 },
    Walking { segment: usize, s: f64 },
    Finished,
}

/// A person: a vertical capsule standing on the floor (`z = 0`), walking a
/// [`Walk`] once [`start`](Person::start)ed.
#[derive(Clone, Debug, PartialEq)]
pub struct Person {
    walk: Walk,
    radius: f64,
    height: f64,
    phase: Phase,
}

impl Person {
    /// Default capsule radius `[m]`.
    pub const DEFAULT_RADIUS: f64 = 0.25;
    /// Default height `[m]`.
    pub const DEFAULT_HEIGHT: f64 = 1.8;

    /// A person of the default size at the walk's first point, waiting.
    pub fn new(walk: Walk) -> Person {
        Person {
            walk,
            radius: Self::DEFAULT_RADIUS,
            height: Self::DEFAULT_HEIGHT,
            phase: Phase::Waiting,
        }
    }

    /// The same person with another size: `radius` `[m]` (default 0.25),
    /// `height` `[m]` (default 1.8).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `0 < radius` and `2 radius ≤ height`.
    pub fn with_size(mut self, radius: f64, height: f64) -> Result<Person> {
        if !(radius.is_finite() && height.is_finite() && radius > 0.0 && 2.0 * radius <= height) {
            return Err(invalid(
                "radius, height",
                format!("need 0 < 2·{radius} ≤ {height}"),
            ));
        }
        self.radius = radius;
        self.height = height;
        Ok(self)
    }

    /// The walk.
    pub fn walk(&self) -> &Walk {
        &self.walk
    }

    /// Capsule radius `[m]`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Starts walking (the first pause counts from here); no effect once
    /// started.
    pub fn start(&mut self) {
        if self.phase == Phase::Waiting {
            self.phase = Phase::Pausing {
                at: 0,
                left: self.walk.pauses[0],
            };
        }
    }

    /// True once [`start`](Person::start) has been called.
    pub fn started(&self) -> bool {
        self.phase != Phase::Waiting
    }

    /// True once the last waypoint and its pause are done.
    pub fn finished(&self) -> bool {
        self.phase == Phase::Finished
    }

    /// Advances the walk by `dt` `[s]` (nothing before the start or after
    /// the finish); a step may cross several waypoints.
    pub fn step(&mut self, dt: f64) {
        let mut left = dt.max(0.0);
        let last = self.walk.points.len() - 1;
        loop {
            match self.phase {
                Phase::Waiting | Phase::Finished => return,
                Phase::Pausing { at, left: rest } => {
                    if rest > left {
                        self.phase = Phase::Pausing {
                            at,
                            left: rest - left,
                        };
                        return;
                    }
                    left -= rest;
                    self.phase = if at == last {
                        Phase::Finished
                    } else {
                        Phase::Walking { segment: at, s: 0.0 }
                    };
                }
                Phase::Walking { segment, s } => {
                    let speed = self.walk.speeds[segment];
                    let need = (self.walk.segment_length(segment) - s) / speed;
                    if need > left {
                        self.phase = Phase::Walking {
                            segment,
                            s: s + left * speed,
                        };
                        return;
                    }
                    left -= need;
                    self.phase = Phase::Pausing {
                        at: segment + 1,
                        left: self.walk.pauses[segment + 1],
                    };
                }
            }
        }
    }

    /// Where the person stands: the floor point under the capsule's axis
    /// (`z = 0`) `[m]`.
    pub fn position(&self) -> Vec3 {
        let p = &self.walk.points;
        let [x, y] = match self.phase {
            Phase::Waiting => p[0],
            Phase::Pausing { at, .. } => p[at],
            Phase::Finished => p[p.len() - 1],
            Phase::Walking { segment, s } => {
                let (a, b) = (p[segment], p[segment + 1]);
                let f = s / self.walk.segment_length(segment);
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
            }
        };
        Vec3::new(x, y, 0.0)
    }

    /// The current walking velocity `[m/s]` (zero while waiting, pausing or
    /// finished).
    pub fn velocity(&self) -> Vec3 {
        match self.phase {
            Phase::Walking { segment, .. } => {
                let (a, b) = (self.walk.points[segment], self.walk.points[segment + 1]);
                let len = self.walk.segment_length(segment);
                let v = self.walk.speeds[segment] / len;
                Vec3::new((b[0] - a[0]) * v, (b[1] - a[1]) * v, 0.0)
            }
            _ => Vec3::ZERO,
        }
    }

    /// The person's capsule in `{w}`: axis from `radius` to
    /// `height − radius` above the floor point.
    pub fn shape(&self) -> Capsule {
        let p = self.position();
        Capsule {
            p0: Vec3::new(p.x, p.y, self.radius),
            p1: Vec3::new(p.x, p.y, self.height - self.radius),
            radius: self.radius,
        }
    }
}
