//! The moving-obstacle feed-forward of the proximity dampers, its sign:
//! an obstacle approaching a sensor raises the damper's bound
//! `−ε_r (d − d_s) + u` by its approach speed `u`, so the robot retreats
//! as fast as it is approached; and each beam's smoothed gap is carried
//! forward at the gap's rate (`−u` for a robot standing still), so it
//! keeps up with the readings and averages their noise out.
//!
//! One sensor sees an obstacle coming at 1 m/s, read ±σ off alternately;
//! every other beam sees nothing; the robot stands still. The same readings
//! go to a damper with tracking and to one without: the bounds differ by
//! the fed-forward speed and the smoothing alone. The robot (its model,
//! sensors and bodies) is built in one place, `common::YumiDampers`.

use taskstack::constraints::Tracking;
use taskstack::sensors::Readings;
use taskstack::stack::{Constraint, Rows};

mod common;

use common::YumiDampers as Robot;

const GAIN: f64 = 2.0;
const SPEED: f64 = 1.0;
const DT: f64 = 0.01;

#[test]
fn an_approaching_obstacle_raises_the_damper_bound_by_its_speed() {
    let robot = Robot::new();
    let config = robot.at_home();
    let mut tracked = robot.dampers(GAIN);
    tracked.set_tracking(Some(Tracking::default())).unwrap();
    let mut plain = robot.dampers(GAIN);
    let suite = tracked.suite().clone();
    let sensor = suite.sensor("f1_r").unwrap();
    let beam = suite.sensors[sensor].beams.start;
    let (ds, sigma) = (
        suite.beams[beam].safety_distance,
        suite.sensors[sensor].noise_sigma,
    );
    let n = config.q().len();
    let mut readings = Readings::empty(suite.beam_count());
    let mut smoothed_gaps = Vec::new();
    for k in 0..25 {
        let t = k as f64 * DT;
        // The true gap, read ±σ off, alternately.
        let gap = ds + 0.3 - SPEED * t;
        let d = gap + if k % 2 == 0 { sigma } else { -sigma };
        readings.distances[beam] = d;
        let (mut with, mut without) = (Rows::new(n), Rows::new(n));
        for (dampers, rows) in [(&mut tracked, &mut with), (&mut plain, &mut without)] {
            dampers.set_time(t).unwrap();
            dampers.set_readings(&readings).unwrap();
            dampers.fill(&config, rows).unwrap();
        }
        let stats = tracked.stats();
        assert_eq!((with.len(), without.len()), (1, 1), "cycle {k}: {stats:?}");
        assert_eq!(with.row(0).a, without.row(0).a, "cycle {k}");
        assert_eq!(without.lower()[0], -GAIN * (d - ds), "cycle {k}");
        let u = stats.max_approach;
        // The smoothed gap behind the tracked bound.
        let smoothed = ds + (u - with.lower()[0]) / GAIN;
        assert!(
            (smoothed - gap).abs() < 10.0 * sigma,
            "cycle {k}: smoothed gap {smoothed} for a gap of {gap} (fed forward {u})"
        );
        smoothed_gaps.push(smoothed);
        if k >= 5 {
            // Known by now, and toward the robot: a higher bound.
            assert!(u > 0.8 * SPEED && u <= SPEED, "cycle {k}: fed forward {u}");
            let raised = with.lower()[0] - without.lower()[0];
            assert!(
                (raised - u).abs() < 10.0 * sigma * GAIN,
                "cycle {k}: bound raised by {raised}, fed forward {u}"
            );
        }
        if k >= 7 {
            // Carried forward at the approach, the smoothed gap averages
            // the noise out and moves in a straight line; carried at
            // another rate, every reading would fall outside the gate and
            // replace it, noise and all (a second difference of 4σ).
            let s = &smoothed_gaps[k - 2..];
            let bend = s[2] - 2.0 * s[1] + s[0];
            assert!(
                bend.abs() < sigma,
                "cycle {k}: the smoothed gap bends by {bend}: {s:?}"
            );
        }
    }
}
