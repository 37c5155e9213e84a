//! The dropout hold of the proximity dampers: a beam that saw something
//! keeps that reading through readings of nothing seen for
//! `ProximityConstraint::set_dropout_hold` seconds of the readings' time
//! stamps while the hit stays in the beam's view, and no longer; a new
//! hit replaces it; without the clock, or with a hold of 0, nothing is
//! held.
//!
//! One forearm sensor of the YuMi sees an obstacle 0.2 m off; every other
//! beam sees nothing. Its updates come every 40 ms, as the YuMi's do, and
//! the controller's cycles every 8 ms read the update with its age.

use taskstack::constraints::{DEFAULT_DROPOUT_HOLD, ProximityConstraint};
use taskstack::kinematics::Configuration;
use taskstack::sensors::Readings;
use taskstack::stack::{Constraint, Rows};

mod common;

use common::YumiDampers as Robot;

const PERIOD: f64 = 0.040;
const CYCLE: f64 = 0.008;
const HIT: f64 = 0.2;

/// Fills `dampers` at time `t` with one beam reading `d`, last updated at
/// `updated`; returns the rows and how many readings were held.
fn fill_at(
    dampers: &mut ProximityConstraint,
    config: &Configuration,
    beam: usize,
    d: f64,
    updated: f64,
    t: f64,
) -> (Rows, usize) {
    let beams = dampers.suite().beam_count();
    let mut readings = Readings::empty(beams);
    readings.distances[beam] = d;
    readings.age.iter_mut().for_each(|a| *a = t - updated);
    dampers.set_readings(&readings).unwrap();
    dampers.set_time(t).unwrap();
    let mut rows = Rows::new(config.q().len());
    dampers.fill(config, &mut rows).unwrap();
    (rows, dampers.stats().held)
}

/// The first rows of `a` and `b` agree to rounding (a held hit's reading
/// is its depth along the beam, computed again from the point).
fn assert_same_row(a: &Rows, b: &Rows, what: &str) {
    let (x, y) = (a.row(0), b.row(0));
    assert_eq!(x.a, y.a, "{what}");
    assert!(
        (x.lo - y.lo).abs() < 1e-12 && x.hi == y.hi,
        "{what}: {x:?} vs {y:?}"
    );
}

fn wrist_beam(dampers: &ProximityConstraint) -> usize {
    let suite = dampers.suite();
    suite.sensors[suite.sensor("f1_r").unwrap()].beams.start
}

#[test]
fn a_lost_update_is_held_for_the_hold_and_then_believed() {
    let robot = Robot::new();
    let config = robot.at_home();
    let mut dampers = robot.dampers(2.0);
    assert_eq!(dampers.dropout_hold(), DEFAULT_DROPOUT_HOLD);
    let beam = wrist_beam(&dampers);
    // The update at 0 sees the obstacle; the controller reads it five times.
    let mut seen = None;
    for k in 0..5 {
        let (rows, held) = fill_at(&mut dampers, &config, beam, HIT, 0.0, k as f64 * CYCLE);
        assert_eq!((rows.len(), held), (1, 0), "cycle {k}: {:?}", dampers.stats());
        seen = Some(rows);
    }
    let seen = seen.unwrap();
    // The updates from 40 ms on are lost (nothing seen): the hit stands in
    // for them while their stamps are within 0.1 s of it — the updates at
    // 40 and 80 ms — and the rows are those of the hit.
    for update in 1..=4 {
        let stamp = update as f64 * PERIOD;
        for k in 0..5 {
            let t = stamp + k as f64 * CYCLE;
            let (rows, held) = fill_at(&mut dampers, &config, beam, f64::INFINITY, stamp, t);
            if stamp <= DEFAULT_DROPOUT_HOLD {
                assert_eq!((rows.len(), held), (1, 1), "update at {stamp} s, cycle {k}");
                assert_same_row(&rows, &seen, &format!("the held hit's row, at {t} s"));
            } else {
                assert_eq!(
                    (rows.len(), held),
                    (0, 0),
                    "update at {stamp} s: nothing seen is believed"
                );
            }
        }
    }
}

#[test]
fn a_new_hit_replaces_the_held_one_and_restarts_the_hold() {
    let robot = Robot::new();
    let config = robot.at_home();
    let mut dampers = robot.dampers(2.0);
    let beam = wrist_beam(&dampers);
    fill_at(&mut dampers, &config, beam, HIT, 0.0, 0.0);
    let (lost, held) = fill_at(&mut dampers, &config, beam, f64::INFINITY, PERIOD, PERIOD);
    assert_eq!((lost.len(), held), (1, 1));
    let (nearer, held) = fill_at(&mut dampers, &config, beam, 0.15, 2.0 * PERIOD, 2.0 * PERIOD);
    assert_eq!((nearer.len(), held), (1, 0));
    assert!(
        nearer.lower()[0] > lost.lower()[0],
        "the nearer hit's bound is the higher"
    );
    // Lost again at 0.16 s: the hit of 0.08 s is held (0.08 s old), not the first.
    let (again, held) = fill_at(
        &mut dampers,
        &config,
        beam,
        f64::INFINITY,
        4.0 * PERIOD,
        4.0 * PERIOD,
    );
    assert_eq!((again.len(), held), (1, 1));
    assert_same_row(&again, &nearer, "the nearer hit held");
}

#[test]
fn without_the_clock_or_with_no_hold_nothing_is_held() {
    let robot = Robot::new();
    let config = robot.at_home();
    let beam = wrist_beam(&robot.dampers(2.0));
    // A hold of 0.
    let mut off = robot.dampers(2.0);
    off.set_dropout_hold(0.0).unwrap();
    fill_at(&mut off, &config, beam, HIT, 0.0, 0.0);
    let (rows, held) = fill_at(&mut off, &config, beam, f64::INFINITY, PERIOD, PERIOD);
    assert_eq!((rows.len(), held), (0, 0));
    // No clock: the same readings without `set_time`.
    let mut no_clock = robot.dampers(2.0);
    let n = config.q().len();
    let mut readings = Readings::empty(no_clock.suite().beam_count());
    readings.distances[beam] = HIT;
    no_clock.set_readings(&readings).unwrap();
    no_clock.fill(&config, &mut Rows::new(n)).unwrap();
    readings.distances[beam] = f64::INFINITY;
    no_clock.set_readings(&readings).unwrap();
    let mut rows = Rows::new(n);
    no_clock.fill(&config, &mut rows).unwrap();
    assert_eq!((rows.len(), no_clock.stats().held), (0, 0));
}

#[test]
fn a_faulty_reading_is_not_held_and_a_bad_hold_is_an_error() {
    let robot = Robot::new();
    let config = robot.at_home();
    let mut dampers = robot.dampers(2.0);
    let beam = wrist_beam(&dampers);
    fill_at(&mut dampers, &config, beam, HIT, 0.0, 0.0);
    let (rows, held) = fill_at(&mut dampers, &config, beam, f64::NAN, PERIOD, PERIOD);
    assert_eq!((rows.len(), held, dampers.stats().invalid), (0, 0, 1));
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        let e = dampers.set_dropout_hold(bad).unwrap_err().to_string();
        assert!(e.contains("dropout_hold"), "{e}");
    }
}

#[test]
fn filling_again_from_the_same_readings_holds_the_same() {
    let robot = Robot::new();
    let config = robot.at_home();
    let mut dampers = robot.dampers(2.0);
    let beam = wrist_beam(&dampers);
    fill_at(&mut dampers, &config, beam, HIT, 0.0, 0.0);
    let (first, _) = fill_at(&mut dampers, &config, beam, f64::INFINITY, PERIOD, PERIOD);
    // The same readings filled twice more, the clock run on to the end of
    // the hold: still the hit of 0 s, not a hit of 0.04 s made of it.
    let n = config.q().len();
    for _ in 0..2 {
        let mut rows = Rows::new(n);
        dampers.fill(&config, &mut rows).unwrap();
        assert_eq!((rows.len(), dampers.stats().held), (1, 1));
        assert_same_row(&rows, &first, "filled again");
    }
    let (late, held) = fill_at(
        &mut dampers,
        &config,
        beam,
        f64::INFINITY,
        3.0 * PERIOD,
        3.0 * PERIOD,
    );
    assert_eq!(
        (late.len(), held),
        (0, 0),
        "0.12 s after the hit, nothing seen is believed"
    );
}

#[test]
fn a_beam_that_swept_off_its_last_hit_believes_nothing_seen() {
    let robot = Robot::new();
    let home = robot.at_home();
    let mut dampers = robot.dampers(2.0);
    let beam = wrist_beam(&dampers);
    fill_at(&mut dampers, &home, beam, HIT, 0.0, 0.0);
    // The right arm's first joint turned by 0.2 rad: the forearm sensor
    // looks elsewhere, its hit of 0 s is centimetres off its axis.
    let mut q = home.q().to_vec();
    let joint = robot
        .0
        .joint_index(robot.0.joint("yumi_joint_1_r").unwrap())
        .unwrap();
    q[joint] += 0.2;
    let turned = robot.0.configure(&q).unwrap();
    let (rows, held) = fill_at(&mut dampers, &turned, beam, f64::INFINITY, PERIOD, PERIOD);
    assert_eq!((rows.len(), held), (0, 0), "{:?}", dampers.stats());
    // Turned back within the hold, the hit is in view again and held.
    let (rows, held) = fill_at(&mut dampers, &home, beam, f64::INFINITY, PERIOD, PERIOD + CYCLE);
    assert_eq!((rows.len(), held), (1, 1));
}
