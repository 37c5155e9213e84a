//! Tracking of the nearest obstacle in each sector of each sensor: its
//! approach speed, for the moving-obstacle feed-forward of the proximity
//! dampers (`docs/DESIGN.md#tracking`).
//!
//! A sensor's beams are grouped into sectors (a time-of-flight sensor is
//! one sector; a lidar's scan is cut into [`Tracking::sector_beams`]-beam
//! arcs). In each sector the quantity tracked is the smallest gap `g`
//! between a sensed point and the robot point its row acts on. The robot's
//! own motion changes `g` at the row's rate `ġ_own = aᵀ q̇` (with the
//! previous cycle's command); whatever else changes it is the obstacle:
//! `ġ = ġ_own − u`, with `u` the obstacle's approach speed. Tracking the
//! *smallest* gap rather than each beam is what makes `u` mean something:
//! a beam sliding over a static surface while the robot moves or turns
//! changes its own reading at first order, but the nearest point of a
//! surface does not move along it to first order (the gradient along the
//! surface vanishes at the minimum), so a static scene reads `u ≈ 0`.
//!
//! `(g, u)` is estimated by a constant-velocity Kalman filter per sector,
//! updated only when the sector's sensor delivers a new reading (its time
//! stamp, the clock less the reading's age, has advanced). A new smallest
//! gap beyond the gate (another obstacle becoming the nearest) restarts the
//! sector's track, and a restarted track feeds nothing forward until its
//! speed is known: the fed-forward speed is `max(0, û − k σ_û)`, capped at
//! [`Tracking::max_speed`].

use crate::error::{Error, Result};

/// How the proximity constraint tracks obstacles ([`ProximityConstraint::set_tracking`](super::ProximityConstraint::set_tracking)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracking {
    /// Beams per lidar sector. Default 40 (10° of a 0.25° scan).
    pub sector_beams: usize,
    /// Standard deviation of the obstacles' acceleration, the filter's
    /// process noise `[m/s²]`. Default 1.
    pub accel_sigma: f64,
    /// A new smallest gap farther from the prediction than this many
    /// standard deviations of the innovation restarts the track. Default 4.
    pub gate_sigmas: f64,
    /// The speed fed forward is the estimate less this many of its standard
    /// deviations, so that noise alone is not read as an approach.
    /// Default 2.
    pub feed_forward_sigmas: f64,
    /// The largest speed fed forward `[m/s]`. Default 2.
    pub max_speed: f64,
    /// A track not updated for longer than this restarts `[s]`. Default 0.2.
    pub max_age: f64,
    /// Standard deviation of a restarted track's speed `[m/s]`. Default 2.
    pub initial_speed_sigma: f64,
    /// Largest weight of a new reading in each beam's smoothed gap, in
    /// `(0, 1]` (1: the raw reading). Default 0.1.
    pub smoothing: f64,
    /// The noise a beam's smoothed gap is brought down to `[m]`: a sensor
    /// noisier than this gives each reading the smaller weight
    /// `w = 2r / (1 + r)`, `r = (smoothed_sigma / σ)²`, under which the
    /// exponential average of readings of deviation `σ` has deviation
    /// `smoothed_sigma` (`σ² w / (2 − w)`). Default 0.005: a lidar of σ =
    /// 0.04 m weighs each reading 0.031, a time-of-flight sensor of σ =
    /// 1 mm keeps [`smoothing`](Self::smoothing). The smallest of many
    /// beams' smoothed gaps on one surface is what holds the robot off it,
    /// and that smallest one lies about `2.5 σ` below the surface's
    /// distance: this is what keeps a noisy lidar from holding the base
    /// centimetres farther back than its safety distance.
    pub smoothed_sigma: f64,
    /// A reading farther than this many of its sensor's noise deviations
    /// from the smoothed gap's prediction replaces it. Default 3.
    pub smoothing_gate_sigmas: f64,
}

impl Default for Tracking {
    fn default() -> Self {
        Tracking {
            sector_beams: 40,
            accel_sigma: 1.0,
            gate_sigmas: 4.0,
            feed_forward_sigmas: 2.0,
            max_speed: 2.0,
            max_age: 0.2,
            initial_speed_sigma: 2.0,
            smoothing: 0.1,
            smoothed_sigma: 0.005,
            smoothing_gate_sigmas: 3.0,
        }
    }
}

impl Tracking {
    /// Each beam's smoothed gap ([`smoothed_sigma`](Self::smoothed_sigma))
    /// without the feed-forward: the defaults with `max_speed` 0, so the
    /// dampers are the paper's, on filtered distances.
    pub fn smoothing_only() -> Tracking {
        Tracking {
            max_speed: 0.0,
            ..Tracking::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if self.sector_beams == 0 {
            return Err(Error::InvalidParameter {
                name: "tracking.sector_beams".into(),
                reason: "must be at least 1".into(),
            });
        }
        let bad = |name: &str, what: &str, v: f64| Error::InvalidParameter {
            name: format!("tracking.{name}"),
            reason: format!("must be finite and {what}, got {v}"),
        };
        let positive = [
            ("accel_sigma", self.accel_sigma),
            ("gate_sigmas", self.gate_sigmas),
            ("max_age", self.max_age),
            ("initial_speed_sigma", self.initial_speed_sigma),
            ("smoothing", self.smoothing),
            ("smoothed_sigma", self.smoothed_sigma),
            ("smoothing_gate_sigmas", self.smoothing_gate_sigmas),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(bad(name, "positive", *v));
        }
        let non_negative = [
            ("feed_forward_sigmas", self.feed_forward_sigmas),
            ("max_speed", self.max_speed),
        ];
        if let Some((name, v)) = non_negative.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return Err(bad(name, "≥ 0", *v));
        }
        if self.smoothing > 1.0 {
            return Err(Error::InvalidParameter {
                name: "tracking.smoothing".into(),
                reason: format!("must be in (0, 1], got {}", self.smoothing),
            });
        }
        Ok(())
    }

    /// The weight of a new reading from a sensor of noise `sigma` `[m]` in
    /// a beam's smoothed gap (see [`smoothed_sigma`](Self::smoothed_sigma)).
    pub fn reading_weight(&self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            let r = (self.smoothed_sigma / sigma).powi(2);
            self.smoothing.min(2.0 * r / (1.0 + r))
        } else {
            self.smoothing
        }
    }
}

/// One beam's smoothed gap: an exponential average of its readings, each
/// first carried forward by the gap's predicted rate (the robot's own rate
/// less the sector's approach speed), so that neither the robot's motion
/// nor a tracked approach makes it lag. Two readings in a row off the
/// prediction by more than the gate (a new obstacle, an untracked
/// approach; one alone is taken for noise) replace it, so the smoothed gap
/// falls behind a sudden approach by at most the gate and one reading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BeamFilter {
    live: bool,
    stamp: f64,
    gap: f64,
    /// The last reading was off the prediction by more than the gate.
    outlier: bool,
}

impl BeamFilter {
    /// The smoothed gap after this cycle's `gap` `[m]`, predicted to change
    /// at `rate` `[m/s]`, from a sensor of noise `sigma` `[m]`, read at
    /// `stamp` `[s]`. A held reading (same stamp) changes nothing.
    pub(crate) fn filter(&mut self, p: &Tracking, gap: f64, rate: f64, sigma: f64, stamp: f64) -> f64 {
        let dt = stamp - self.stamp;
        if !self.live || !(0.0..=p.max_age).contains(&dt) {
            *self = BeamFilter {
                live: true,
                stamp,
                gap,
                outlier: false,
            };
        } else if dt > 0.0 {
            let predicted = self.gap + rate * dt;
            let e = gap - predicted;
            let off = e.abs() > p.smoothing_gate_sigmas * sigma;
            self.gap = if off && self.outlier {
                gap
            } else {
                predicted + p.reading_weight(sigma) * e
            };
            self.outlier = off;
            self.stamp = stamp;
        }
        self.gap
    }
}

/// One sector's track of its smallest gap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SectorTrack {
    live: bool,
    /// Time stamp of the last reading used `[s]`.
    stamp: f64,
    /// Smallest gap `[m]`.
    gap: f64,
    /// Approach speed of the obstacle `[m/s]`, positive toward the robot.
    speed: f64,
    /// Covariance of (gap, speed): `[p00, p01, p11]`.
    cov: [f64; 3],
    /// Readings used since the track (re)started.
    updates: u32,
    /// What fill found this cycle: smallest gap, the robot's own rate of
    /// it, the stamp of the readings and where in the sector it was (none:
    /// nothing seen).
    candidate: Option<Candidate>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Candidate {
    gap: f64,
    own: f64,
    stamp: f64,
    /// Beams of the sector from the smallest gap to the sector's nearer end.
    from_end: usize,
}

/// A sector's smallest gap this close to its ends (in beams) is its edge,
/// not a nearest point.
const EDGE_BEAMS: usize = 2;

impl SectorTrack {
    /// Offers this cycle's gap of one row: `gap` `[m]`, the robot's own rate
    /// of it `own` `[m/s]`, the reading's time stamp `[s]`, the beam's place
    /// `index` in a sector of `len` beams.
    pub(crate) fn offer(&mut self, gap: f64, own: f64, stamp: f64, index: usize, len: usize) {
        if self.candidate.is_none_or(|c| gap < c.gap) {
            let from_end = if len <= 1 {
                usize::MAX
            } else {
                index.min(len - 1 - index)
            };
            self.candidate = Some(Candidate {
                gap,
                own,
                stamp,
                from_end,
            });
        }
    }

    /// The speed to feed forward into this sector's rows `[m/s]`.
    pub(crate) fn approach(&self, p: &Tracking) -> f64 {
        if !self.live || self.updates < 3 {
            return 0.0;
        }
        (self.speed - p.feed_forward_sigmas * self.cov[2].max(0.0).sqrt()).clamp(0.0, p.max_speed)
    }

    /// Uses this cycle's candidate (sensor noise `sigma` `[m]`) and clears
    /// it. A sector that saw nothing, or whose smallest gap lies at its edge
    /// (the nearest point of the obstacle is outside the sector, so the
    /// sector's smallest gap slides with the robot's motion), forgets its
    /// track.
    pub(crate) fn update(&mut self, p: &Tracking, sigma: f64) {
        let Some(Candidate {
            gap: z,
            own,
            stamp,
            from_end,
        }) = self.candidate.take()
        else {
            self.live = false;
            return;
        };
        if from_end < EDGE_BEAMS {
            self.live = false;
            return;
        }
        let r = sigma * sigma;
        let dt = stamp - self.stamp;
        if !self.live || dt > p.max_age || dt < 0.0 {
            self.restart(p, z, r, stamp);
            return;
        }
        if dt == 0.0 {
            return;
        }
        let q = p.accel_sigma * p.accel_sigma;
        // Predict: ġ = ġ_own − u, u constant.
        let [a, b, d] = self.cov;
        let a = a - 2.0 * dt * b + dt * dt * d + q * dt.powi(4) / 4.0;
        let b = b - dt * d - q * dt.powi(3) / 2.0;
        let d = d + q * dt * dt;
        let predicted = self.gap + (own - self.speed) * dt;
        let e = z - predicted;
        let s = a + r;
        if e * e > p.gate_sigmas * p.gate_sigmas * s {
            self.restart(p, z, r, stamp);
            return;
        }
        // Measurement of the gap: H = [1, 0].
        let (k0, k1) = (a / s, b / s);
        self.gap = predicted + k0 * e;
        self.speed += k1 * e;
        self.cov = [(1.0 - k0) * a, (1.0 - k0) * b, d - k1 * b];
        self.stamp = stamp;
        self.updates += 1;
    }

    fn restart(&mut self, p: &Tracking, z: f64, r: f64, stamp: f64) {
        *self = SectorTrack {
            live: true,
            stamp,
            gap: z,
            speed: 0.0,
            cov: [r, 0.0, p.initial_speed_sigma * p.initial_speed_sigma],
            updates: 1,
            candidate: None,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        track: &mut SectorTrack,
        p: &Tracking,
        gaps: impl Fn(f64) -> (f64, f64),
        sigma: f64,
        scans: usize,
    ) {
        for k in 0..scans {
            let t = 0.025 * k as f64;
            let (g, own) = gaps(t);
            track.offer(g + 0.5, own, t, 0, 1);
            track.offer(g, own, t, 0, 1);
            track.update(p, sigma);
        }
    }

    /// An obstacle approaching at 1 m/s while the robot stands: the speed
    /// converges and is fed forward less its margin.
    #[test]
    fn constant_approach_is_fed_forward() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - t, 0.0), 0.001, 80);
        assert!((t.speed - 1.0).abs() < 1e-3, "speed {}", t.speed);
        let a = t.approach(&p);
        assert!(a > 0.9 && a < 1.0, "approach {a}");
    }

    /// The robot retreating at 0.5 m/s from a static obstacle: its own rate
    /// explains the gap, so nothing approaches.
    #[test]
    fn own_motion_is_not_an_approach() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (0.5 + 0.5 * t, 0.5), 0.001, 80);
        assert!(t.speed.abs() < 1e-6, "speed {}", t.speed);
        assert_eq!(t.approach(&p), 0.0);
    }

    /// An obstacle approaching at 1 m/s while the robot retreats at 0.4 m/s:
    /// the gap closes at 0.6 m/s, the approach is 1 m/s.
    #[test]
    fn approach_is_separated_from_own_motion() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - 0.6 * t, 0.4), 0.001, 80);
        assert!((t.speed - 1.0).abs() < 1e-3, "speed {}", t.speed);
    }

    /// A nearer obstacle appearing restarts the track: nothing is fed
    /// forward until its speed is known again.
    #[test]
    fn a_jump_restarts() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - t, 0.0), 0.001, 40);
        assert!(t.approach(&p) > 0.5);
        t.offer(0.3, 0.0, 1.0, 0, 1);
        t.update(&p, 0.001);
        assert_eq!(t.updates, 1);
        assert_eq!(t.approach(&p), 0.0);
    }

    /// Noise alone (σ 0.04 m at 40 Hz, a static obstacle) is almost never fed
    /// forward, and then only slowly.
    #[test]
    fn noise_alone_is_not_an_approach() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        let mut state = 12345_u64;
        let mut gauss = move || {
            // Sum of 12 uniforms − 6: close enough to a unit normal here.
            (0..12)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .sum::<f64>()
                - 6.0
        };
        let (mut fed, mut worst) = (0, 0.0_f64);
        for k in 0..4000 {
            let time = 0.025 * k as f64;
            t.offer(0.6 + 0.04 * gauss(), 0.0, time, 0, 1);
            t.update(&p, 0.04);
            let a = t.approach(&p);
            if a > 0.0 {
                fed += 1;
            }
            worst = worst.max(a);
        }
        assert!(fed < 200, "fed forward in {fed} of 4000 scans");
        assert!(worst < 0.3, "worst {worst}");
    }

    /// A sector that sees nothing forgets; a held reading changes nothing.
    #[test]
    fn nothing_seen_forgets_and_held_readings_are_ignored() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - t, 0.0), 0.001, 40);
        let before = t;
        t.offer(2.0 - 0.025 * 39.0, 0.0, 0.025 * 39.0, 0, 1);
        t.update(&p, 0.001);
        assert_eq!(t, before);
        t.update(&p, 0.001);
        assert_eq!(t.approach(&p), 0.0);
    }

    /// A smallest gap at the sector's edge is not tracked.
    #[test]
    fn an_edge_minimum_is_not_tracked() {
        let p = Tracking::default();
        let mut t = SectorTrack::default();
        for k in 0..40 {
            let time = 0.025 * k as f64;
            for i in 0..40 {
                t.offer(1.0 - time + 0.01 * i as f64, 0.0, time, i, 40);
            }
            t.update(&p, 0.001);
        }
        assert_eq!(t.approach(&p), 0.0);
        for k in 40..80 {
            let time = 0.025 * k as f64;
            for i in 0..40 {
                t.offer(1.0 - time + 0.01 * (i as f64 - 20.0).abs(), 0.0, time, i, 40);
            }
            t.update(&p, 0.001);
        }
        assert!(t.approach(&p) > 0.9);
    }

    #[test]
    fn bad_parameters_are_named() {
        let bad = Tracking {
            gate_sigmas: -1.0,
            ..Default::default()
        };
        let err = bad.validate().unwrap_err().to_string();
        assert!(err.contains("gate_sigmas"), "{err}");
        let bad = Tracking {
            sector_beams: 0,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("sector_beams"));
        assert!(Tracking::default().validate().is_ok());
    }

    /// A gap moving at a known rate, read without noise: the smoothed gap
    /// is carried forward at that rate, so it is the reading itself, however
    /// the rate changes (without the prediction it would lag by
    /// `rate · dt · (1 − w) / w`, 0.2 m here).
    #[test]
    fn beam_filter_carries_the_gap_forward_at_its_rate() {
        let p = Tracking::default();
        let mut f = BeamFilter::default();
        let (mut gap, mut t) = (1.5, 0.0);
        for k in 0..120 {
            let rate = if k < 60 { -0.8 } else { 0.3 + 0.01 * k as f64 };
            let dt = [0.025, 0.02, 0.03][k % 3];
            t += dt;
            gap += rate * dt;
            let smoothed = f.filter(&p, gap, rate, 1.0, t);
            assert!((smoothed - gap).abs() < 1e-12, "scan {k}: {smoothed} for {gap}");
        }
    }

    /// Within the gate, each reading moves the predicted gap by the weight
    /// times its innovation; a held reading changes nothing; a reading
    /// after a pause longer than `max_age`, or stamped earlier, restarts
    /// the filter at the reading.
    #[test]
    fn beam_filter_is_an_exponential_average_around_its_prediction() {
        let p = Tracking::default();
        let mut f = BeamFilter::default();
        assert_eq!(f.filter(&p, 0.7, 0.0, 0.05, 1.0), 0.7, "the first reading");
        let (mut model, mut t) = (0.7, 1.0);
        let readings = [0.71, 0.66, 0.73, 0.69, 0.70, 0.64, 0.75];
        for (k, z) in readings.into_iter().enumerate() {
            let rate = 0.1 * k as f64 - 0.3;
            t += 0.025;
            let predicted = model + rate * 0.025;
            model = predicted + p.reading_weight(0.05) * (z - predicted);
            let got = f.filter(&p, z, rate, 0.05, t);
            assert!((got - model).abs() < 1e-15, "reading {k}: {got} against {model}");
            // The same stamp again: held, whatever it reads.
            assert_eq!(f.filter(&p, z + 1.0, rate, 0.05, t), got);
        }
        assert_eq!(
            f.filter(&p, 0.2, 0.0, 0.05, t + 1.5 * p.max_age),
            0.2,
            "after a pause"
        );
        assert_eq!(f.filter(&p, 0.9, 0.0, 0.05, t), 0.9, "stamped earlier");
    }

    /// A sensor noisier than `smoothed_sigma` gets the weight under which
    /// the exponential average's noise is `smoothed_sigma`; a quieter one
    /// keeps `smoothing`.
    #[test]
    fn reading_weight_brings_the_smoothed_noise_down_to_its_target() {
        let p = Tracking::default();
        assert_eq!(p.reading_weight(0.001), p.smoothing);
        assert_eq!(p.reading_weight(0.0), p.smoothing);
        let w = p.reading_weight(0.04);
        assert!((w - 2.0 / 65.0).abs() < 1e-15, "{w}");
        for sigma in [0.03, 0.04, 0.1, 1.0] {
            let w = p.reading_weight(sigma);
            assert!(w < p.smoothing);
            // The stationary deviation of the average: σ √(w / (2 − w)).
            let smoothed = sigma * (w / (2.0 - w)).sqrt();
            assert!(
                (smoothed - p.smoothed_sigma).abs() < 1e-15,
                "σ {sigma}: {smoothed}"
            );
        }
        // Measured: the spread of the average of white readings.
        let mut rng = crate::rng::Rng::new(5);
        let (sigma, mut g, mut sum2, mut n) = (0.04, 0.0, 0.0, 0);
        for k in 0..200_000 {
            let z = sigma * rng.gaussian();
            g += w * (z - g);
            if k > 1000 {
                sum2 += g * g;
                n += 1;
            }
        }
        let measured = (sum2 / n as f64).sqrt();
        assert!((measured - p.smoothed_sigma).abs() < 2e-4, "{measured}");
        let bad = Tracking {
            smoothed_sigma: 0.0,
            ..p
        };
        assert!(bad.validate().is_err());
    }

    /// Smoothing only: the defaults but for the feed-forward's cap, 0.
    #[test]
    fn smoothing_only_feeds_nothing_forward() {
        let t = Tracking::smoothing_only();
        assert_eq!(t.max_speed, 0.0);
        assert!(t.validate().is_ok());
        let d = Tracking::default();
        assert_eq!(
            Tracking {
                max_speed: d.max_speed,
                ..t
            },
            d
        );
    }

    /// One reading off the prediction by more than the gate is smoothed
    /// like any other; two in a row replace the gap.
    #[test]
    fn beam_filter_takes_a_reading_off_the_gate_twice_in_a_row() {
        let p = Tracking::default();
        let sigma = 0.001;
        let mut f = BeamFilter::default();
        f.filter(&p, 0.5, 0.0, sigma, 0.0);
        // Off by 0.05 ≫ 3σ once, then back: smoothed both times.
        let once = f.filter(&p, 0.45, 0.0, sigma, 0.025);
        assert!((once - (0.5 - 0.1 * 0.05)).abs() < 1e-15, "{once}");
        let back = f.filter(&p, once, 0.0, sigma, 0.05);
        assert!((back - once).abs() < 1e-15, "{back}");
        // Off twice in a row: the second reading is taken as it is.
        let first = f.filter(&p, 0.3, 0.0, sigma, 0.075);
        assert!((first - (once + 0.1 * (0.3 - once))).abs() < 1e-15, "{first}");
        assert_eq!(f.filter(&p, 0.3, 0.0, sigma, 0.1), 0.3);
        // Just inside the gate is not off.
        let inside = 0.3 + 2.9 * sigma;
        f.filter(&p, inside, 0.0, sigma, 0.125);
        let next = f.filter(&p, inside, 0.0, sigma, 0.15);
        assert!(
            next < inside - 1e-4,
            "replaced by a reading inside the gate: {next}"
        );
    }

    /// The sector's track is the constant-velocity Kalman filter of
    /// `(g, u)` with `ġ = ġ_own − u`, written out here with matrices:
    /// `F = [[1, −dt], [0, 1]]`, process noise `q G Gᵀ` with
    /// `G = [−dt²/2, dt]`, measurement `H = [1, 0]`, restarted at the reading
    /// with speed 0 and variances `(σ², σ_u0²)`.
    #[test]
    fn sector_track_is_the_constant_velocity_kalman_filter() {
        let p = Tracking::default();
        let sigma = 0.01;
        let r = sigma * sigma;
        let q = p.accel_sigma * p.accel_sigma;
        let mut track = SectorTrack::default();
        let (mut x, mut cov) = ([0.0; 2], [[0.0; 2]; 2]);
        let (mut t, mut gap) = (0.0, 2.0);
        for k in 0..60 {
            let dt = [0.025, 0.04, 0.01, 0.03][k % 4];
            t += dt;
            // An obstacle approaching at 0.5 m/s while the robot moves, the
            // reading a little off.
            let own = 0.3 * (k as f64 * 0.2).sin();
            gap += (own - 0.5) * dt;
            let z = gap + 0.004 * ((k * 7 % 5) as f64 - 2.0);
            track.offer(z + 0.1, own, t, 3, 10);
            track.offer(z, own, t, 5, 10);
            track.update(&p, sigma);
            if k == 0 {
                (x, cov) = ([z, 0.0], [[r, 0.0], [0.0, p.initial_speed_sigma.powi(2)]]);
            } else {
                let f = [[1.0, -dt], [0.0, 1.0]];
                let g = [-dt * dt / 2.0, dt];
                x = [x[0] + (own - x[1]) * dt, x[1]];
                let mut next = [[0.0; 2]; 2];
                for i in 0..2 {
                    for j in 0..2 {
                        for a in 0..2 {
                            for b in 0..2 {
                                next[i][j] += f[i][a] * cov[a][b] * f[j][b];
                            }
                        }
                        next[i][j] += q * g[i] * g[j];
                    }
                }
                let s = next[0][0] + r;
                let gain = [next[0][0] / s, next[1][0] / s];
                let e = z - x[0];
                x = [x[0] + gain[0] * e, x[1] + gain[1] * e];
                for i in 0..2 {
                    for j in 0..2 {
                        cov[i][j] = next[i][j] - gain[i] * next[0][j];
                    }
                }
            }
            assert_eq!(track.updates, k as u32 + 1, "scan {k}: restarted");
            assert!(
                (track.gap - x[0]).abs() < 1e-12,
                "scan {k}: gap {} against {}",
                track.gap,
                x[0]
            );
            assert!(
                (track.speed - x[1]).abs() < 1e-12,
                "scan {k}: speed {} against {}",
                track.speed,
                x[1]
            );
            let want = [cov[0][0], cov[0][1], cov[1][1]];
            for (got, want) in track.cov.iter().zip(want) {
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs(),
                    "scan {k}: {:?} against {want:?}",
                    track.cov
                );
            }
        }
        assert!((track.speed - 0.5).abs() < 0.05, "speed {}", track.speed);
    }

    /// The speed fed forward is toward the robot only: the estimate less
    /// its margin, `û − k σ_û`, clamped to `[0, u_max]`, and nothing before
    /// the third reading of a track.
    #[test]
    fn the_feed_forward_is_an_approach_less_its_margin_and_capped() {
        let p = Tracking::default();
        let margin = |t: &SectorTrack| p.feed_forward_sigmas * t.cov[2].sqrt();
        // Approaching at 1 m/s: û − k σ_û exactly.
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - t, 0.0), 0.001, 80);
        assert_eq!(t.approach(&p), t.speed - margin(&t));
        // Receding at 1 m/s: a negative speed, nothing fed forward.
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (0.5 + t, 0.0), 0.001, 80);
        assert!((t.speed + 1.0).abs() < 1e-3, "speed {}", t.speed);
        assert_eq!(t.approach(&p), 0.0);
        // The robot closing on a static obstacle at 0.5 m/s: its own rate,
        // not an approach.
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (2.0 - 0.5 * t, -0.5), 0.001, 80);
        assert!(t.speed.abs() < 1e-6, "speed {}", t.speed);
        assert_eq!(t.approach(&p), 0.0);
        // Approaching at 3 m/s: capped at u_max.
        let mut t = SectorTrack::default();
        run(&mut t, &p, |t| (5.0 - 3.0 * t, 0.0), 0.001, 80);
        assert!(t.speed - margin(&t) > p.max_speed);
        assert_eq!(t.approach(&p), p.max_speed);
        // A new track: nothing until its third reading.
        let mut t = SectorTrack::default();
        for k in 0..3 {
            t.offer(2.0 - 0.025 * k as f64, 0.0, 0.025 * k as f64, 0, 1);
            t.update(&p, 0.001);
            let a = t.approach(&p);
            match k {
                0 | 1 => assert_eq!(a, 0.0, "reading {}: {:?}", k + 1, t),
                _ => assert_eq!(a, t.speed - margin(&t), "reading 3: {:?}", t),
            }
        }
        assert!(t.approach(&p) > 0.5, "{t:?}");
    }
}
