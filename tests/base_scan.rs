//! A lidar in the chassis is read in the base's frame (`base_scan.rs`);
//! every other sensor, and a lidar with a known object to match, through
//! `{w}`. The two ways must give the same rows, marks and counts: here the
//! same scans are filled once each way (the second made to take the `{w}`
//! path by a known object far out of the lidars' reach), at random base
//! poses and arm configurations, with random readings — obstacles at any
//! range, faulty readings, nothing seen, hits on a probe body hung from the
//! right arm into the lidars' plane (self-measurements), and lost updates
//! held from the cycle before.

use taskstack::constraints::{
    BodyId, JointLimits, KnownObject, ProximityConstraint, ProximityStats, RobotShapes,
};
use taskstack::geometry::{Capsule, Cuboid, Shape, ray_shape};
use taskstack::kinematics::{Configuration, Model};
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{
    self, BASE_VELOCITY_LIMITS, Frames, home_q, robot_shapes, sensor_suite, soft_limits,
};
use taskstack::sensors::{Readings, SensorKind, SensorSuite};
use taskstack::spatial::{Pose, Vec3};
use taskstack::stack::{Constraint, Rows};

struct Setup {
    model: Model,
    suite: SensorSuite,
    dampers: ProximityConstraint,
    probe: BodyId,
    probe_frame: taskstack::kinematics::FrameId,
    chassis: BodyId,
    lidars: Vec<usize>,
}

/// The dampers of `suite` over `shapes`, within the YuMi's speed box, the
/// chassis transparent to the lidars.
fn dampers(model: &Model, suite: SensorSuite, shapes: RobotShapes, chassis: BodyId) -> ProximityConstraint {
    let speeds = JointLimits::new(soft_limits(model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap()
        .velocity_box();
    let mut dampers = ProximityConstraint::new(suite, shapes, 2.0, speeds).unwrap();
    dampers.set_transparent(SensorKind::Lidar, &[chassis]);
    dampers
}

fn setup() -> Setup {
    let model = yumi_ridgeback::model().unwrap();
    let (mut shapes, bodies) = robot_shapes(&model).unwrap();
    let frames = Frames::resolve(&model).unwrap();
    // Set to a capsule in the lidars' plane for each configuration.
    let probe = shapes.add(
        "probe",
        frames.tcp_r,
        Shape::Capsule(Capsule::new(Vec3::ZERO, Vec3::ZERO, 0.0).unwrap()),
    );
    let suite = sensor_suite(&model).unwrap();
    let dampers = dampers(&model, suite.clone(), shapes, bodies.chassis);
    let lidars = (0..suite.sensors.len())
        .filter(|&s| suite.sensors[s].kind == SensorKind::Lidar)
        .collect();
    Setup {
        model,
        suite,
        dampers,
        probe,
        probe_frame: frames.tcp_r,
        chassis: bodies.chassis,
        lidars,
    }
}

/// A random configuration: the base anywhere, the arms within their limits.
fn configuration(model: &Model, rng: &mut Rng) -> Configuration {
    let base = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.2, 3.2)];
    let mut q = home_q(model, base);
    let limits = soft_limits(model);
    for (i, l) in limits.iter().enumerate() {
        if l.lower.is_finite() && l.upper.is_finite() && !model.base_columns().contains(&i) {
            q[i] = rng.range(l.lower, l.upper);
        }
    }
    model.configure(&q).unwrap()
}

/// Readings of every lidar beam: the probe where a beam meets it, else an
/// obstacle at a random range (zero included), a faulty reading or nothing
/// seen.
fn readings(s: &Setup, dampers: &ProximityConstraint, config: &Configuration, rng: &mut Rng) -> Readings {
    let mut r = Readings::empty(s.suite.beam_count());
    let mut placed = Vec::new();
    dampers.shapes().in_world(config, &mut placed).unwrap();
    let probe = &placed[s.probe.0];
    for &l in &s.lidars {
        for i in s.suite.sensors[l].beams.clone() {
            let (origin, dir) = dampers.beam_in_world(config, i).unwrap();
            let range = s.suite.beams[i].range;
            r.distances[i] = match ray_shape(origin, dir, probe, range) {
                Some(t) if rng.uniform() < 0.9 => t,
                _ => match rng.uniform() {
                    u if u < 0.02 => f64::NAN,
                    u if u < 0.04 => -1.0,
                    // A reading of zero is a hit at the sensor, not a fault.
                    u if u < 0.05 => 0.0,
                    u if u < 0.35 => f64::INFINITY,
                    _ => rng.range(0.05, range),
                },
            };
        }
    }
    r
}

/// Asserts the same rows up to rounding (a hit a fraction of a millimetre
/// off the chassis turns rounding into its normal tenfold and more), in
/// any order (the base-frame way pushes the held hits' rows after this
/// fill's); returns how many marks differ (a row implied by its neighbours
/// with no room to spare, within the marking rule's 1e-12, may be marked
/// one way and not the other, and the held hits' rows are left unmarked).
fn assert_same_rows(fast: &Rows, slow: &Rows, what: &str) -> usize {
    assert_eq!(fast.len(), slow.len(), "{what}: row counts");
    let sorted = |rows: &Rows| {
        let mut v: Vec<(f64, Vec<f64>, f64, bool)> = (0..rows.len())
            .map(|i| {
                let r = rows.row(i);
                (r.lo, r.a.to_vec(), r.hi, rows.is_redundant(i))
            })
            .collect();
        v.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1[14].total_cmp(&y.1[14])));
        v
    };
    let (fast, slow) = (sorted(fast), sorted(slow));
    let mut marks_differ = 0;
    for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
        marks_differ += usize::from(a.3 != b.3);
        let scale = 1.0 + b.0.abs();
        assert!(
            (a.0 - b.0).abs() <= 1e-9 * scale,
            "{what}: row {i} bound {} vs {}",
            a.0,
            b.0
        );
        assert_eq!(a.2, b.2, "{what}: row {i}");
        for (x, y) in a.1.iter().zip(&b.1) {
            assert!((x - y).abs() <= 1e-9, "{what}: row {i}: {:?} vs {:?}", a.1, b.1);
        }
    }
    marks_differ
}

fn assert_same_stats(fast: &ProximityStats, slow: &ProximityStats, what: &str) {
    // (Two beams may share the smallest margin; the order of the rows
    // decides which is named.)
    let strip = |s: &ProximityStats| ProximityStats {
        min_margin: 0.0,
        min_margin_beam: 0,
        redundant: 0,
        ..*s
    };
    assert_eq!(strip(fast), strip(slow), "{what}");
    assert!((fast.min_margin - slow.min_margin).abs() <= 1e-9 || fast.min_margin == slow.min_margin);
}

/// A copy of `dampers` whose `sensors` take the `{w}` way: a known object
/// for them, far out of their reach.
fn sent_through_the_world(dampers: &ProximityConstraint, sensors: Vec<usize>) -> ProximityConstraint {
    let mut slow = dampers.clone();
    let far = Cuboid::new(
        Pose::from_translation(Vec3::new(1e3, 1e3, 0.0)),
        Vec3::new(0.1, 0.1, 0.1),
    )
    .unwrap();
    slow.set_known_objects(vec![KnownObject {
        shape: Shape::Cuboid(far),
        margin: 0.01,
        sensors,
        whole_cone: false,
    }]);
    slow
}

#[test]
fn the_base_frame_scan_gives_the_rows_of_the_world_frame_path() {
    let mut s = setup();
    let mut rng = Rng::new(2024);
    let (mut self_hits, mut rows, mut held, mut marks_differ, mut rows_first) = (0, 0, 0, 0, 0);
    for case in 0..40 {
        let config = configuration(&s.model, &mut rng);
        // The probe: a capsule 0.8–1.5 m ahead of or behind the base, in
        // the lidars' plane, given in the right tool's frame.
        let world_from_base = config.world_from_base();
        let ahead = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        let (x, y) = (ahead * rng.range(0.8, 1.5), rng.range(-0.5, 0.5));
        let ends = [Vec3::new(x, y - 0.3, 0.233), Vec3::new(x, y + 0.3, 0.233)];
        let tool_from_world = config.world_from(s.probe_frame).unwrap().inverse();
        let [p0, p1] = ends.map(|p| tool_from_world.transform_point(world_from_base.transform_point(p)));
        let probe = Shape::Capsule(Capsule::new(p0, p1, 0.05).unwrap());
        s.dampers.shapes_mut().set_shape(s.probe, s.probe_frame, probe);
        let mut slow = sent_through_the_world(&s.dampers, s.lidars.clone());
        let first = readings(&s, &s.dampers, &config, &mut rng);
        // A second cycle 10 ms later in which a third of the beams lose
        // their update (read nothing): their hits are held.
        let mut second = first.clone();
        for d in &mut second.distances {
            if rng.uniform() < 0.3 {
                *d = f64::INFINITY;
            }
        }
        for (k, r) in [first, second].iter().enumerate() {
            let now = 0.01 * k as f64;
            let mut out = [Rows::new(s.model.nv()), Rows::new(s.model.nv())];
            for (d, out) in [&mut s.dampers, &mut slow].into_iter().zip(&mut out) {
                d.set_time(now).unwrap();
                d.set_readings(r).unwrap();
                d.fill(&config, out).unwrap();
            }
            let what = format!("case {case}, cycle {k}");
            let differ = assert_same_rows(&out[0], &out[1], &what);
            if k == 0 {
                marks_differ += differ;
                rows_first += out[0].len();
            }
            let (f, w) = (s.dampers.stats(), slow.stats());
            assert_same_stats(&f, &w, &what);
            self_hits += f.self_hits;
            rows += f.rows;
            held += f.held;
        }
    }
    // The cases reached every branch. Without held hits (the first cycle)
    // marks differ only at the margin (a flip also changes the row the next
    // rows rest on); with them, the base-frame way marks this fill's hits
    // among themselves and leaves the held ones unmarked, so its marks
    // differ more. `lidar_marks.rs` checks that every mark holds.
    assert!(
        self_hits > 100 && rows > 1000 && held > 100,
        "{self_hits} self hits, {rows} rows, {held} held"
    );
    assert!(
        marks_differ * 100 <= rows_first,
        "{marks_differ} marks differ over {rows_first} rows"
    );
}

/// A time-of-flight sensor (a cone) fixed in the chassis, looking out of
/// its front face, with the chassis transparent to it: cacheable like the
/// lidars, but its readings are cones, so it takes the `{w}` way. Filled
/// beside a copy sent that way by a known object out of reach, with a ball
/// in its cone off the axis (a reading beyond where the ball enters the
/// cone is a self-measurement, which the axis ray alone would not see), the
/// two give the same rows and counts.
#[test]
fn a_cone_sensor_in_the_chassis_is_read_as_a_cone() {
    let mut s = setup();
    let chassis_frame = s.dampers.shapes().body(s.chassis).frame;
    // 1 cm inside the chassis's front face (x = 0.48 m), looking along +x.
    let mut suite = s.suite.clone();
    let look_x = Pose {
        rotation: taskstack::spatial::Mat3::rot_y(std::f64::consts::FRAC_PI_2),
        translation: Vec3::new(0.47, 0.0, 0.2),
    };
    let cone = suite
        .add_time_of_flight("front_tof", chassis_frame, look_x, 0.5, 0.1, 0.04)
        .unwrap();
    let beam = suite.sensors[cone].beams.start;
    let mut fast = dampers(&s.model, suite.clone(), s.dampers.shapes().clone(), s.chassis);
    fast.set_transparent(SensorKind::TimeOfFlight, &[s.chassis]);
    s.suite = suite;
    let mut rng = Rng::new(77);
    let tan_half = taskstack::sensors::TOF_CONE_HALF_ANGLE.tan();
    let (mut own, mut rows) = (0, 0);
    for case in 0..200 {
        let config = configuration(&s.model, &mut rng);
        let (origin, dir) = fast.beam_in_world(&config, beam).unwrap();
        // A 2 cm ball in the cone, off its axis by more than its radius
        // and the self-margin (so that no point of the axis is within the
        // margin of it).
        let depth = rng.range(0.2, 0.45);
        let side = dir.cross(Vec3::Z).try_normalize().unwrap();
        let up = dir.cross(side);
        let angle = rng.range(0.0, std::f64::consts::TAU);
        let off = rng.range(0.032, 0.9 * depth * tan_half);
        let centre = origin + dir * depth + (side * angle.cos() + up * angle.sin()) * off;
        let at = config
            .world_from(s.probe_frame)
            .unwrap()
            .inverse()
            .transform_point(centre);
        let ball = Shape::Capsule(Capsule::new(at, at, 0.02).unwrap());
        fast.shapes_mut().set_shape(s.probe, s.probe_frame, ball);
        let mut slow = sent_through_the_world(&fast, vec![cone]);
        let mut r = Readings::empty(s.suite.beam_count());
        r.distances[beam] = rng.range(0.02, 0.5);
        let mut out = [Rows::new(s.model.nv()), Rows::new(s.model.nv())];
        for (d, out) in [&mut fast, &mut slow].into_iter().zip(&mut out) {
            d.set_time(0.01 * case as f64).unwrap();
            d.set_readings(&r).unwrap();
            d.fill(&config, out).unwrap();
        }
        let what = format!("case {case}: reading {}", r.distances[beam]);
        assert_same_rows(&out[0], &out[1], &what);
        let (f, w) = (fast.stats(), slow.stats());
        assert_same_stats(&f, &w, &what);
        own += f.self_hits;
        rows += f.rows;
    }
    // Both outcomes came up often.
    assert!(own > 40 && rows > 40, "{own} self-measurements, {rows} rows");
}
