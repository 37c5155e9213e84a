//! The constraints of the YuMi-on-Ridgeback against independent references:
//! finite differences of the quantities their rows constrain (self-collision
//! distances, distances to a sensed point, joint positions), the reading
//! filters of the proximity constraint and the home pose's clearance.

use taskstack::constraints::{
    Body, BodyId, JointLimits, KnownObject, ProximityConstraint, ProximityStats, RobotShapes, SelfCollision,
    VelocityBox, WorldCollision, point_distance,
};
use taskstack::geometry::{Capsule, Cuboid, Shape, distance};
use taskstack::kinematics::{Configuration, Model};
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{
    self, BASE_VELOCITY_LIMITS, Bodies, Controller, ControllerParams, FOREARM_SAFETY, Frames, LIDAR_RANGE,
    TOF_RANGE, WRIST_SAFETY, home_q, robot_shapes, sensor_suite, soft_limits,
};
use taskstack::sensors::{Readings, SensorKind, SensorSuite};
use taskstack::spatial::{Mat3, Pose, Vec3};
use taskstack::stack::{Constraint, Rows};

// ---------------------------------------------------------------------------
// Helpers (kept here: tests/common belongs to other test files).
// ---------------------------------------------------------------------------

/// A configuration inside the soft limits; base anywhere in a 4 m square,
/// any yaw in (−π, π).
fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    soft_limits(model)
        .iter()
        .map(|l| {
            if l.lower.is_finite() {
                rng.range(l.lower, l.upper)
            } else {
                rng.range(-3.0, 3.0)
            }
        })
        .collect()
}

fn unit_direction(n: usize, rng: &mut Rng) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.into_iter().map(|x| x / norm).collect()
}

fn step(q: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(q, d)| q + h * d).collect()
}

/// `|predicted − observed| ≤ 1e-6 · max(|predicted|, |observed|, 1e-3)`:
/// relative, with a 1e-9 absolute floor for rates that (nearly) vanish.
fn close(predicted: f64, observed: f64) -> bool {
    (predicted - observed).abs() <= 1e-6 * predicted.abs().max(observed.abs()).max(1e-3)
}

const H: f64 = 1e-6;

struct Robot {
    model: Model,
    frames: Frames,
    shapes: RobotShapes,
    bodies: Bodies,
    suite: SensorSuite,
    limits: JointLimits,
}

fn robot() -> Robot {
    let model = yumi_ridgeback::model().unwrap();
    let frames = Frames::resolve(&model).unwrap();
    let (shapes, bodies) = robot_shapes(&model).unwrap();
    // These tests check single rays: each reading's hit point on its beam's
    // axis. The cone of a time-of-flight sensor (its nearest hit anywhere in
    // 25°) has its own test below.
    let mut suite = sensor_suite(&model).unwrap();
    for sensor in &mut suite.sensors {
        sensor.cone_half_angle = 0.0;
    }
    let limits = JointLimits::new(soft_limits(&model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap();
    Robot {
        model,
        frames,
        shapes,
        bodies,
        suite,
        limits,
    }
}

impl Robot {
    fn speeds(&self) -> VelocityBox {
        self.limits.velocity_box()
    }

    fn proximity(&self, shapes: RobotShapes) -> ProximityConstraint {
        ProximityConstraint::new(self.suite.clone(), shapes, 2.0, self.speeds()).unwrap()
    }

    /// The beam of the sensor named `name` (time-of-flight: its only beam).
    fn beam(&self, name: &str) -> usize {
        self.suite.sensors[self.suite.sensor(name).unwrap()].beams.start
    }

    /// The robot point the damper moves (where the beam leaves the robot's
    /// outline: the sensor itself for time-of-flight sensors) and the beam's
    /// unit direction, in {w}.
    fn beam_in_world(&self, config: &Configuration, beam: usize) -> (Vec3, Vec3) {
        let b = &self.suite.beams[beam];
        let pose = config.world_from(b.frame).unwrap();
        (
            pose.transform_point(b.origin + b.direction * b.outline),
            pose.transform_vector(b.direction),
        )
    }
}

/// The constraint's rows at `config` (filled directly, not through a stack).
fn fill<C: Constraint<Configuration>>(c: &mut C, config: &Configuration) -> Rows {
    let mut rows = Rows::new(config.q().len());
    c.fill(config, &mut rows).unwrap();
    rows
}

/// One finite reading on `beam`, nothing on the others.
fn one_reading(suite: &SensorSuite, beam: usize, d: f64) -> Readings {
    let mut r = Readings::empty(suite.beam_count());
    r.distances[beam] = d;
    r
}

/// First point along the ray `o + t d`, `t ∈ [t0, range)`, inside one of
/// `shapes` (sphere tracing on the exact signed distances): `(index, t)`.
fn sphere_trace(shapes: &[(usize, Shape)], o: Vec3, d: Vec3, t0: f64, range: f64) -> Option<(usize, f64)> {
    let mut t = t0;
    while t < range {
        let p = o + d * t;
        let (k, m) = shapes
            .iter()
            .map(|(k, s)| (*k, point_distance(p, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if m < 1e-10 {
            return Some((k, t));
        }
        t += m;
    }
    None
}

fn assert_counts_add_up(s: &ProximityStats) {
    assert_eq!(
        s.rows + s.invalid + s.nothing_seen + s.self_hits + s.known_object + s.cannot_bind,
        s.readings,
        "{s:?}"
    );
}

// ---------------------------------------------------------------------------
// 1a. Self-collision rows against finite differences of the pair distances.
// ---------------------------------------------------------------------------

/// True if the closest points of the pair are (numerically) not unique at
/// this configuration: two capsules with nearly parallel axes.
fn nearly_parallel(a: &Shape, b: &Shape) -> bool {
    match (a, b) {
        (Shape::Capsule(a), Shape::Capsule(b)) => {
            let (da, db) = (a.p1 - a.p0, b.p1 - b.p0);
            let (la, lb) = (da.norm(), db.norm());
            if la < 1e-9 || lb < 1e-9 {
                return false; // a ball: its closest point is unique
            }
            da.cross(db).norm() / (la * lb) < 0.03
        }
        _ => false,
    }
}

/// The robot's bodies with `held` on the right tool frame as the held
/// object, switched on.
fn holding(r: &Robot, held: Cuboid) -> RobotShapes {
    let mut shapes = r.shapes.clone();
    shapes.set_shape(r.bodies.held_object, r.frames.tcp_r, Shape::Cuboid(held));
    shapes.set_active(r.bodies.held_object, true);
    shapes
}

/// A small box on the right tool frame (6 × 8 × 10 cm, 6 cm out).
fn small_held_box() -> Cuboid {
    Cuboid::new(
        Pose::from_translation(Vec3::new(0.0, 0.0, 0.06)),
        Vec3::new(0.03, 0.04, 0.05),
    )
    .unwrap()
}

#[test]
fn finite_difference_self_collision_rows_predict_pair_distances() {
    let r = robot();
    // The controller's pairs (structural ones removed, the held object's added).
    let controller = Controller::new(ControllerParams {
        deadline: None,
        ..Default::default()
    })
    .unwrap();
    let h = controller.handles();
    let pairs = controller.stack().get(h.self_collision).pairs().to_vec();
    // A held object on the right tool, so its rows are checked too.
    let shapes = holding(&r, small_held_box());
    let mut sc = SelfCollision::new(shapes.clone(), pairs.clone(), 0.5, 0.03).unwrap();

    // What each row keeps apart, in the constraint's order: per pair, the
    // pair's distance (`None` for the end), then, for a pair within 5 cm of
    // the safety distance, each capsule end (its sphere) or box corner of
    // either body within 5 cm of that distance from the other body, but
    // one at the closest point itself.
    let gaps = |placed: &[Shape]| -> Vec<(usize, Option<usize>, f64)> {
        let mut out = Vec::new();
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let d = distance(&placed[a.0], &placed[b.0]);
            out.push((k, None, d.distance));
            if d.distance > 0.03 + 0.05 {
                continue;
            }
            for (body, other, closest) in [(a, b, d.point_a), (b, a, d.point_b)] {
                for (e, (centre, radius)) in ends_of(&placed[body.0]).into_iter().enumerate() {
                    let (on, gap) = taskstack::constraints::nearest_point(centre, &placed[other.0]);
                    let way = if gap < 0.0 { on - centre } else { centre - on };
                    let point = centre - way * (radius / way.norm());
                    if gap - radius <= d.distance + 0.05 && (point - closest).norm() >= 1e-9 {
                        out.push((k, Some(e), gap - radius));
                    }
                }
            }
        }
        out
    };

    let mut rng = Rng::new(21);
    let (mut checked, mut skipped, mut worst) = (0usize, 0usize, 0.0f64);
    let (mut checked_box, mut checked_ends) = (0usize, 0usize);
    let mut placed = Vec::new();
    let at = |q: &[f64]| -> Vec<(usize, Option<usize>, f64)> {
        let mut placed = Vec::new();
        shapes
            .in_base(&r.model.configure(q).unwrap(), &mut placed)
            .unwrap();
        gaps(&placed)
    };
    for sample in 0..24 {
        let q = random_q(&r.model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = r.model.configure(&q).unwrap();
        let rows = fill(&mut sc, &config);
        let (here, minus, plus) = (at(&q), at(&step(&q, &dir, -H)), at(&step(&q, &dir, H)));
        // Screening off: every row is kept (all bodies active).
        assert_eq!(rows.len(), here.len(), "sample {sample}");
        shapes.in_base(&config, &mut placed).unwrap();
        for (i, &(k, end, d)) in here.iter().enumerate() {
            let (a, b) = pairs[k];
            let row = rows.row(i);
            // The row's bound is eq. (6)'s.
            if end.is_none() {
                assert!((sc.distances()[k] - d).abs() < 1e-15);
            }
            assert!((row.lo - (-0.5 * (d - 0.03))).abs() < 1e-15 && row.hi == f64::INFINITY);
            // Base columns are zero: the rows are relative to the base.
            assert!(
                row.a[14..].iter().all(|v| *v == 0.0),
                "pair {k}: base columns {:?}",
                &row.a[14..]
            );
            // The same rows at ±h (no end crossed the window); a kink-free
            // distance (closest points switching features within ±h make
            // the one-sided differences disagree at first order).
            if minus.len() != here.len() || plus.len() != here.len() {
                skipped += 1;
                continue;
            }
            if d <= 0.0 || (end.is_none() && nearly_parallel(&placed[a.0], &placed[b.0])) {
                skipped += 1;
                continue;
            }
            let (fwd, bwd) = (plus[i].2 - d, d - minus[i].2);
            if (fwd - bwd).abs() > 1e-3 * H {
                skipped += 1;
                continue;
            }
            let observed = (plus[i].2 - minus[i].2) / (2.0 * H);
            let predicted = row.dot(&dir);
            let err = (predicted - observed).abs() / predicted.abs().max(observed.abs()).max(1e-3);
            worst = worst.max(err);
            assert!(
                close(predicted, observed),
                "sample {sample}, pair {} – {} {end:?} (d = {d:.4} m): a·δq = {predicted:.12}, finite difference {observed:.12}",
                shapes.body(a).name,
                shapes.body(b).name,
            );
            checked += 1;
            checked_ends += usize::from(end.is_some());
            if matches!(placed[a.0], Shape::Cuboid(_)) || matches!(placed[b.0], Shape::Cuboid(_)) {
                checked_box += 1;
            }
        }
    }
    println!(
        "self-collision finite differences: {checked} rows checked ({checked_box} with a box, {checked_ends} ends and corners), {skipped} skipped, worst relative error {worst:.2e}"
    );
    assert!(
        checked >= 20 * pairs.len(),
        "only {checked} rows checked, {skipped} skipped"
    );
    assert!(checked_box >= 100, "only {checked_box} box rows checked");
    assert!(
        checked_ends >= 100,
        "only {checked_ends} ends and corners checked"
    );
}

/// A held box turned toward the torso, both boxes: with one witness
/// (the closest points) the box's face turned about it and a corner went
/// 2.3 cm into the torso with the collision level met to rounding; with a
/// row on each corner near the closest distance it stays outside the
/// safety distance. The case is one of 590 random ones (a target at the
/// torso's centre, turned by a random rotation) found by
/// `examples/self_collision_probe.rs` (seed 2).
#[test]
fn a_held_box_turned_toward_the_torso_stays_out_of_it() {
    use taskstack::constraints::{DEFAULT_COLLISION_GAIN, DEFAULT_SELF_SAFETY_DISTANCE, classify_pairs};
    use taskstack::stack::{SolveOptions, Stack};
    use taskstack::tasks::PoseTask;
    let r = robot();
    let held = Cuboid::from_corners(
        Pose::IDENTITY,
        Vec3::new(-0.12, -0.05, -0.02),
        Vec3::new(0.12, 0.05, 0.12),
    );
    let shapes = holding(&r, held.unwrap());
    let (pairs, _) = classify_pairs(&r.model, &shapes, 600, 0.02, 0.5, 1).unwrap();
    let torso_held = pairs
        .iter()
        .position(|p| *p == (r.bodies.torso, r.bodies.held_object))
        .expect("the held object and the torso are a pair");
    let safety = DEFAULT_SELF_SAFETY_DISTANCE;
    let sc = SelfCollision::new(shapes, pairs, DEFAULT_COLLISION_GAIN, safety).unwrap();
    let limits = JointLimits::new(soft_limits(&r.model), 0.5)
        .unwrap()
        .with_planar_base(r.model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap();
    let speeds = limits.velocity_box();
    let mut stack = Stack::new(r.model.nv()).unwrap();
    let (l0, l1, l2) = (
        stack.add_level("limits"),
        stack.add_level("self"),
        stack.add_level("tool"),
    );
    stack.add_constraint(l0, "limits", limits).unwrap();
    stack
        .add_constraint(l1, "self", sc.clone().with_screening(speeds))
        .unwrap();
    let target = Pose::new(
        Mat3::from_rows([
            [0.36339478634915556, 0.26485610857225955, -0.8931939716580105],
            [-0.8366538163147551, -0.3289675000079788, -0.43793923732003726],
            [-0.4098226700662214, 0.9064389806768353, 0.10204779963004101],
        ]),
        Vec3::new(0.0, 0.0, 0.626),
    );
    stack
        .add_task(l2, "tool", PoseTask::global(r.frames.tcp_r, target), 1.0)
        .unwrap();
    let mut q = vec![
        -2.427846761215526,
        0.26659961569002855,
        2.0494970865713285,
        -1.3716730773204802,
        -0.4570041970135481,
        1.2208829404642307,
        1.798232971304397,
        -0.6573005881077392,
        0.08634991822956017,
        0.45422378750719883,
        0.12013995162008317,
        -0.37818208757197525,
        1.6222850645686016,
        0.6238865645769764,
        0.0,
        0.0,
        0.0,
    ];
    let mut probe = sc;
    let (mut nearest, mut torso_min) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..500 {
        let config = r.model.configure(&q).unwrap();
        let d = probe.pair_distances(&config).unwrap();
        nearest = d.iter().map(|d| d.distance).fold(nearest, f64::min);
        torso_min = torso_min.min(d[torso_held].distance);
        let solution = stack.solve(&config, &SolveOptions::default()).unwrap();
        r.model.integrate_in_place(&mut q, &solution.qdot, 0.008).unwrap();
    }
    // The box came up to the torso (the task pulls it into it) and stopped
    // at the safety distance, to within a few millimetres of the damper's
    // discretisation.
    assert!(
        torso_min < safety + 0.02,
        "the box never came near the torso: {torso_min}"
    );
    assert!(
        nearest > safety - 0.003,
        "a pair came to {nearest} m (safety distance {safety} m)"
    );
}

/// A pair of bodies fixed to each other (the right gripper and an object
/// held on the right tool frame) has rows without coefficients: nothing
/// moves them apart. Inside the safety distance such a row would ask for a
/// speed nothing gives; it is left out, with screening and without. A pair
/// that moves keeps its rows.
#[test]
fn a_pair_fixed_to_each_other_gets_no_row() {
    let r = robot();
    let shapes = holding(&r, small_held_box());
    let config = home(&r);
    let rigid = (r.bodies.gripper_r, r.bodies.held_object);
    let moving = (r.bodies.torso, r.bodies.held_object);
    // A safety distance of 1 m: every pair is inside it.
    for screened in [false, true] {
        let dampers = |pairs: Vec<(BodyId, BodyId)>| {
            let sc = SelfCollision::new(shapes.clone(), pairs, 0.5, 1.0).unwrap();
            if screened {
                sc.with_screening(r.speeds())
            } else {
                sc
            }
        };
        let mut sc = dampers(vec![rigid]);
        assert_eq!(fill(&mut sc, &config).len(), 0, "screened {screened}");
        assert!(sc.distances()[0] < 1.0);
        let mut sc = dampers(vec![rigid, moving]);
        let rows = fill(&mut sc, &config);
        assert!(!rows.is_empty(), "screened {screened}");
        assert!(rows.iter().all(|row| row.a.iter().any(|v| *v != 0.0)));
    }
}

/// A capsule's two end centres with its radius, or a box's eight corners
/// (radius 0), in the shape's frame.
fn ends_of(shape: &Shape) -> Vec<(Vec3, f64)> {
    match shape {
        Shape::Capsule(c) => vec![(c.p0, c.radius), (c.p1, c.radius)],
        Shape::Cuboid(b) => (0..8)
            .map(|i| {
                let s = |bit: usize| if i & (1 << bit) == 0 { -1.0 } else { 1.0 };
                let h = b.half_extents;
                let corner = Vec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z);
                (b.frame_from_box.transform_point(corner), 0.0)
            })
            .collect(),
    }
}

// ---------------------------------------------------------------------------
// 1b. Proximity rows against finite differences of the distance to a fixed
//     sensed point.
// ---------------------------------------------------------------------------

#[test]
fn finite_difference_proximity_rows_predict_the_distance_to_the_sensed_point() {
    let r = robot();
    let mut px = r.proximity(r.shapes.clone());
    let mut rng = Rng::new(22);
    let tof: Vec<usize> = r
        .suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::TimeOfFlight)
        .map(|s| s.beams.start)
        .collect();
    let lidars: Vec<&_> = r
        .suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::Lidar)
        .collect();
    let (mut arm_checked, mut lidar_checked, mut self_hits) = (0, 0, 0);
    let mut worst = 0.0f64;
    for sample in 0..12 {
        let q = random_q(&r.model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = r.model.configure(&q).unwrap();
        let minus = r.model.configure(&step(&q, &dir, -H)).unwrap();
        let plus = r.model.configure(&step(&q, &dir, H)).unwrap();
        // Every arm beam, and three beams of each lidar.
        let mut beams: Vec<usize> = tof.clone();
        for l in &lidars {
            for _ in 0..3 {
                beams.push(l.beams.start + (rng.uniform() * l.beams.len() as f64) as usize);
            }
        }
        for &beam in &beams {
            let b = &r.suite.beams[beam];
            let lidar = r.suite.sensors[b.sensor].kind == SensorKind::Lidar;
            let d = b.safety_distance + rng.range(0.01, 0.08);
            px.set_readings(&one_reading(&r.suite, beam, d)).unwrap();
            let rows = fill(&mut px, &config);
            let stats = px.stats();
            assert_counts_add_up(&stats);
            if stats.self_hits == 1 {
                self_hits += 1;
                continue;
            }
            assert_eq!(
                (stats.rows, rows.len()),
                (1, 1),
                "sample {sample}, beam {}: {stats:?}",
                b.name
            );
            let row = rows.row(0);
            assert!((row.lo + 2.0 * (d - b.safety_distance)).abs() < 1e-15 && row.hi == f64::INFINITY);
            // The one row's margin is the fill's smallest, on its beam.
            assert!(
                (stats.min_margin - (d - b.safety_distance)).abs() < 1e-15 && stats.min_margin_beam == beam,
                "sample {sample}, beam {}: {stats:?}",
                b.name
            );
            // The fixed world point hit at q.
            let (o, v) = r.beam_in_world(&config, beam);
            let p_hit = o + v * d;
            let dist = |c: &Configuration| (p_hit - r.beam_in_world(c, beam).0).norm();
            assert!((dist(&config) - d).abs() < 1e-12);
            let observed = (dist(&plus) - dist(&minus)) / (2.0 * H);
            let predicted = row.dot(&dir);
            worst = worst.max((predicted - observed).abs() / predicted.abs().max(observed.abs()).max(1e-3));
            assert!(
                close(predicted, observed),
                "sample {sample}, beam {}: a·δq = {predicted:.12}, finite difference {observed:.12}",
                b.name
            );
            let (left, right, base) = (
                taskstack::robots::yumi_ridgeback::LEFT_ARM,
                taskstack::robots::yumi_ridgeback::RIGHT_ARM,
                r.model.base_columns(),
            );
            let live = |cols: std::ops::Range<usize>| cols.clone().any(|j| row.a[j] != 0.0);
            if lidar {
                // Base columns only.
                assert!(row.a[..14].iter().all(|v| *v == 0.0), "{}: {:?}", b.name, row.a);
                assert!(live(base.clone()), "{}: {:?}", b.name, row.a);
                lidar_checked += 1;
            } else {
                // This arm and the base; the other arm's columns are zero.
                let (own, other) = if b.name.ends_with("_l") {
                    (left, right)
                } else {
                    (right, left)
                };
                assert!(live(own) && live(base), "{}: {:?}", b.name, row.a);
                assert!(other.clone().all(|j| row.a[j] == 0.0), "{}: {:?}", b.name, row.a);
                arm_checked += 1;
            }
        }
    }
    println!(
        "proximity finite differences: {arm_checked} arm beams, {lidar_checked} lidar beams checked, {self_hits} self-hits skipped, worst relative error {worst:.2e}"
    );
    assert!(
        arm_checked >= 150 && lidar_checked >= 50,
        "{arm_checked} arm, {lidar_checked} lidar"
    );
}

// ---------------------------------------------------------------------------
// 1c. Joint limits, eq. (9), and the base's rotated speed rows.
// ---------------------------------------------------------------------------

#[test]
fn finite_difference_joint_limit_rows_follow_eq_9() {
    let r = robot();
    let soft = soft_limits(&r.model);
    let mut limits = r.limits.clone();
    let eps = 0.5;
    let mut rng = Rng::new(23);
    let check = |rows: &Rows, q: &[f64], what: &str| {
        assert_eq!(rows.len(), 17, "{what}");
        for i in 0..14 {
            let row = rows.row(i);
            let mut unit = [0.0; 17];
            unit[i] = 1.0;
            assert_eq!(row.a, &unit[..], "{what}: row {i}");
            let (lo_l, up_l, v) = (soft[i].lower, soft[i].upper, soft[i].velocity);
            assert!(
                row.lo <= row.hi,
                "{what}: joint {i} bounds {} > {}",
                row.lo,
                row.hi
            );
            assert!(row.lo >= -v && row.hi <= v, "{what}: joint {i} beyond ±{v}");
            if q[i] >= lo_l && q[i] <= up_l {
                // Inside: exactly eq. (9).
                let lo = (eps * (lo_l - q[i])).max(-v);
                let hi = (eps * (up_l - q[i])).min(v);
                assert!(
                    (row.lo - lo).abs() < 1e-15 && (row.hi - hi).abs() < 1e-15,
                    "{what}: joint {i}"
                );
                assert!(row.lo <= 0.0 && row.hi >= 0.0);
            } else if q[i] > up_l {
                // Above: both bounds point back inside (q̇ < 0), never faster than V.
                assert!(
                    row.hi < 0.0,
                    "{what}: joint {i} at {} above {up_l}: hi {}",
                    q[i],
                    row.hi
                );
                assert!((row.hi - (eps * (up_l - q[i])).max(-v)).abs() < 1e-15);
                assert!((row.lo - (eps * (lo_l - q[i])).max(-v)).abs() < 1e-15);
            } else {
                assert!(
                    row.lo > 0.0,
                    "{what}: joint {i} at {} below {lo_l}: lo {}",
                    q[i],
                    row.lo
                );
                assert!((row.lo - (eps * (lo_l - q[i])).min(v)).abs() < 1e-15);
                assert!((row.hi - (eps * (up_l - q[i])).min(v)).abs() < 1e-15);
            }
        }
        let (s, c) = q[16].sin_cos();
        let expect: [([f64; 3], f64); 3] = [([c, s, 0.0], 1.1), ([-s, c, 0.0], 1.1), ([0.0, 0.0, 1.0], 2.0)];
        for (k, (a, v)) in expect.iter().enumerate() {
            let row = rows.row(14 + k);
            assert!(row.a[..14].iter().all(|x| *x == 0.0), "{what}: base row {k}");
            for (x, y) in row.a[14..].iter().zip(a) {
                assert!(
                    (x - y).abs() < 1e-15,
                    "{what}: base row {k}: {:?} vs {a:?}",
                    &row.a[14..]
                );
            }
            assert_eq!((row.lo, row.hi), (-v, *v), "{what}: base row {k}");
        }
    };
    for sample in 0..12 {
        let q = random_q(&r.model, &mut rng);
        let rows = fill(&mut limits, &r.model.configure(&q).unwrap());
        check(&rows, &q, &format!("sample {sample}"));
        // The base rows are the base's own velocity: (ẋ, ẏ) turned by −ψ.
        let qdot: Vec<f64> = (0..17).map(|_| rng.range(-1.0, 1.0)).collect();
        let (s, c) = q[16].sin_cos();
        let forward = c * qdot[14] + s * qdot[15];
        let sideways = -s * qdot[14] + c * qdot[15];
        assert!((rows.row(14).dot(&qdot) - forward).abs() < 1e-15);
        assert!((rows.row(15).dot(&qdot) - sideways).abs() < 1e-15);
    }
    // Joints outside their limits, a little and far, above and below (the
    // URDF's hard limits are wider than the soft ones, so this happens).
    let mut q = home_q(&r.model, [0.3, -0.2, 2.5]);
    q[3] = soft[3].upper + 0.3; // hi = −0.15
    q[5] = soft[5].lower - 0.1; // lo = +0.05
    q[8] = soft[8].upper + 50.0; // hi clamps to −V
    q[11] = soft[11].lower - 50.0; // lo clamps to +V
    let rows = fill(&mut limits, &r.model.configure(&q).unwrap());
    check(&rows, &q, "outside");
    assert!((rows.row(3).hi - -0.15).abs() < 1e-12);
    assert!((rows.row(5).lo - 0.05).abs() < 1e-12);
    assert_eq!(
        (rows.row(8).lo, rows.row(8).hi),
        (-soft[8].velocity, -soft[8].velocity)
    );
    assert_eq!(
        (rows.row(11).lo, rows.row(11).hi),
        (soft[11].velocity, soft[11].velocity)
    );
}

// ---------------------------------------------------------------------------
// 2. The reading filters, each counted in `stats()`.
// ---------------------------------------------------------------------------

/// Arm bodies (links and grippers of both arms) of `shapes`.
fn arm_bodies(b: &Bodies) -> Vec<BodyId> {
    let mut v: Vec<BodyId> = b.links_l.iter().chain(&b.links_r).copied().collect();
    v.push(b.gripper_l);
    v.push(b.gripper_r);
    v
}

#[test]
fn filter_a_hit_on_the_robots_own_arm_adds_no_row() {
    let r = robot();
    let mut px = r.proximity(r.shapes.clone());
    // Search seeded random configurations for a time-of-flight beam whose
    // first hit is an arm body (any but the one the sensor sits on).
    let arms = arm_bodies(&r.bodies);
    let mut rng = Rng::new(31);
    let mut placed = Vec::new();
    let mut found = None;
    'search: for _ in 0..400 {
        let mut q = random_q(&r.model, &mut rng);
        q[14..].copy_from_slice(&[0.0; 3]);
        let config = r.model.configure(&q).unwrap();
        r.shapes.in_world(&config, &mut placed).unwrap();
        for s in r
            .suite
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::TimeOfFlight)
        {
            let beam = s.beams.start;
            let mount = r.suite.beams[beam].frame;
            let (o, v) = r.beam_in_world(&config, beam);
            let targets: Vec<(usize, Shape)> = r
                .shapes
                .bodies()
                .iter()
                .enumerate()
                .filter(|(_, b)| b.active && b.frame != mount)
                .map(|(k, _)| (k, placed[k]))
                .collect();
            // Start past the own capsule's margin; the own capsule (convex,
            // the beam looking out of it) cannot be hit again.
            if let Some((k, t)) = sphere_trace(&targets, o, v, 0.011, TOF_RANGE)
                && arms.contains(&BodyId(k))
                && t > 0.05
            {
                found = Some((q, beam, k, t));
                break 'search;
            }
        }
    }
    let (q, beam, body, t) = found.expect("some beam sees an arm in 400 configurations");
    let config = r.model.configure(&q).unwrap();
    println!(
        "self-hit: beam {} sees {} at {t:.3} m",
        r.suite.beams[beam].name,
        r.shapes.body(BodyId(body)).name
    );
    px.set_readings(&one_reading(&r.suite, beam, t)).unwrap();
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((rows.len(), s.rows, s.self_hits), (0, 0, 1), "{s:?}");
    // The same reading with that body switched off is an obstacle: one row
    // (it is within d_s + 0.4 m, and a ToF row always binds, see below).
    let mut shapes = r.shapes.clone();
    shapes.set_active(BodyId(body), false);
    let mut px = r.proximity(shapes);
    px.set_readings(&one_reading(&r.suite, beam, t)).unwrap();
    let rows = fill(&mut px, &config);
    assert_eq!(
        (rows.len(), px.stats().rows, px.stats().self_hits),
        (1, 1, 0),
        "{:?}",
        px.stats()
    );
}

/// The home pose, base at the origin: no beam sees the robot itself.
fn home(r: &Robot) -> Configuration {
    r.model.configure(&home_q(&r.model, [0.0; 3])).unwrap()
}

#[test]
fn filter_a_hit_on_the_held_object_adds_no_row() {
    let r = robot();
    let config = home(&r);
    let beam = r.beam("f5_r");
    let (o, v) = r.beam_in_world(&config, beam);
    // A held object (attached to the right tool) sticking out into the beam:
    // a 6 cm cube centred 0.15 m along it.
    let tcp = config.world_from(r.frames.tcp_r).unwrap();
    let centre = tcp.inverse().transform_point(o + v * 0.15);
    let object =
        Shape::Cuboid(Cuboid::new(Pose::from_translation(centre), Vec3::new(0.03, 0.03, 0.03)).unwrap());
    let in_world = object.transformed(&tcp);
    let (_, d) = sphere_trace(&[(0, in_world)], o, v, 0.0, TOF_RANGE).expect("the beam hits the object");
    assert!(d > 0.11 && d < 0.15, "{d}");
    let readings = one_reading(&r.suite, beam, d);

    // Standalone: a RobotShapes with the held body active.
    let mut px = r.proximity(r.shapes.clone());
    px.set_readings(&readings).unwrap();
    assert_eq!(fill(&mut px, &config).len(), 1, "not held: an obstacle");
    let held = r.bodies.held_object;
    px.shapes_mut().set_shape(held, r.frames.tcp_r, object);
    px.shapes_mut().set_active(held, true);
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((rows.len(), s.rows, s.self_hits), (0, 0, 1), "{s:?}");

    // Through the controller's `set_held_object`.
    let mut c = Controller::new(ControllerParams {
        deadline: None,
        ..Default::default()
    })
    .unwrap();
    let q = home_q(c.model(), [0.0; 3]);
    let report = c.step(&q, &readings).unwrap();
    assert_eq!(
        (report.proximity.rows, report.proximity.self_hits),
        (1, 0),
        "{:?}",
        report.proximity
    );
    c.set_held_object(Some(object));
    let report = c.step(&q, &readings).unwrap();
    assert_eq!(
        (report.proximity.rows, report.proximity.self_hits),
        (0, 1),
        "{:?}",
        report.proximity
    );
    c.set_held_object(None);
    let report = c.step(&q, &readings).unwrap();
    assert_eq!(
        (report.proximity.rows, report.proximity.self_hits),
        (1, 0),
        "{:?}",
        report.proximity
    );
}

#[test]
fn filter_a_known_object_is_ignored_only_by_its_sensors() {
    let r = robot();
    let config = home(&r);
    let beam = r.beam("f6_r"); // right wrist, looking down
    let (o, v) = r.beam_in_world(&config, beam);
    // A box (say the table top of the object to grasp) 0.2 m along the beam.
    let table =
        Shape::Cuboid(Cuboid::new(Pose::from_translation(o + v * 0.25), Vec3::new(0.2, 0.2, 0.05)).unwrap());
    let (_, d) = sphere_trace(&[(0, table)], o, v, 0.0, TOF_RANGE).unwrap();
    assert!((d - 0.2).abs() < 1e-3, "{d}");
    let sensor = r.suite.beams[beam].sensor;
    let other = r.suite.sensor("f6_l").unwrap();
    let known = |sensors: Vec<usize>| KnownObject {
        shape: table,
        margin: 0.01,
        sensors,
        whole_cone: false,
    };
    let mut px = r.proximity(r.shapes.clone());
    px.set_readings(&one_reading(&r.suite, beam, d)).unwrap();

    px.set_known_objects(vec![known(vec![sensor])]);
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((rows.len(), s.rows, s.known_object), (0, 0, 1), "{s:?}");

    px.set_known_objects(vec![known(vec![other])]);
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_eq!((rows.len(), s.rows, s.known_object), (1, 1, 0), "{s:?}");

    // A hit 2 cm short of the object is not on it (margin 1 cm): a row.
    px.set_known_objects(vec![known(vec![sensor])]);
    px.set_readings(&one_reading(&r.suite, beam, d - 0.02)).unwrap();
    let rows = fill(&mut px, &config);
    assert_eq!((rows.len(), px.stats().known_object), (1, 0), "{:?}", px.stats());

    // An object the axis misses but the cone sees at the reading's range:
    // on it when matched in the whole cone, an obstacle when matched on the
    // axis only. Its near face is 0.2 m ahead, starting 8° off the axis.
    let u = v.cross(Vec3::Z).try_normalize().unwrap_or(Vec3::X);
    let w = v.cross(u);
    let off = 0.2 * 8f64.to_radians().tan();
    let side = Cuboid::new(
        Pose::new(Mat3::from_cols(v, u, w), o + v * 0.25 + u * (off + 0.05)),
        Vec3::new(0.05, 0.05, 0.05),
    )
    .unwrap();
    let reading = 0.2 / 12.5f64.to_radians().cos();
    // The sensors with their 25° cones (the fixture's are single rays).
    let mut px =
        ProximityConstraint::new(sensor_suite(&r.model).unwrap(), r.shapes.clone(), 2.0, r.speeds()).unwrap();
    px.set_readings(&one_reading(&r.suite, beam, reading)).unwrap();
    for (whole_cone, rows_expected) in [(true, 0), (false, 1)] {
        px.set_known_objects(vec![KnownObject {
            shape: Shape::Cuboid(side),
            margin: 0.01,
            sensors: vec![sensor],
            whole_cone,
        }]);
        let rows = fill(&mut px, &config);
        assert_eq!(
            (rows.len(), px.stats().known_object),
            (rows_expected, 1 - rows_expected),
            "whole cone {whole_cone}: {:?}",
            px.stats()
        );
    }
}

#[test]
fn filter_far_readings_that_cannot_bind_add_no_row() {
    let r = robot();
    let config = home(&r);
    let mut px = r.proximity(r.shapes.clone());
    let speeds = r.speeds();
    let yaw = config.q()[16];
    // The front lidar's straight-ahead beam, a wall 5 m away: the base can
    // close at most 1.1 m/s, far below ε_r (d − d_s) ≈ 9.4 m/s.
    let lidar = r.suite.sensors[r.suite.sensor("lidar_front").unwrap()]
        .beams
        .start
        + 540;
    px.set_readings(&one_reading(&r.suite, lidar, 5.0)).unwrap();
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((rows.len(), s.rows, s.cannot_bind), (0, 0, 1), "{s:?}");
    // The same wall at 0.4 m binds: one row.
    px.set_readings(&one_reading(&r.suite, lidar, 0.4)).unwrap();
    let rows = fill(&mut px, &config);
    assert_eq!((rows.len(), px.stats().cannot_bind), (1, 0));
    let max_rate = speeds.max_rate(rows.row(0).a, yaw);
    println!("lidar_front[540]: max closing rate {max_rate:.3} m/s");
    assert!((max_rate - 1.1).abs() < 1e-9, "{max_rate}");
    // Exactly at the threshold ε_r (d − d_s) = max_rate: just binds; just beyond: screened.
    let d_s = r.suite.beams[lidar].safety_distance;
    let edge = d_s + max_rate / 2.0;
    px.set_readings(&one_reading(&r.suite, lidar, edge - 1e-6))
        .unwrap();
    assert_eq!(fill(&mut px, &config).len(), 1);
    px.set_readings(&one_reading(&r.suite, lidar, edge + 1e-6))
        .unwrap();
    assert_eq!((fill(&mut px, &config).len(), px.stats().cannot_bind), (0, 1));

    // A wall 0.45 m from a wrist sensor: ε_r (d − d_s) = 0.7 m/s, but an arm
    // can move the wrist faster than that (the YuMi's joints turn at up to
    // 3.1–7 rad/s), so the screening — exact — keeps the row. No
    // time-of-flight reading inside the 0.5 m range can be screened here.
    for name in ["f5_r", "f6_r", "f1_l", "f2_l"] {
        let beam = r.beam(name);
        px.set_readings(&one_reading(&r.suite, beam, 0.45)).unwrap();
        let rows = fill(&mut px, &config);
        assert_eq!((rows.len(), px.stats().cannot_bind), (1, 0), "{name}");
        let rate = speeds.max_rate(rows.row(0).a, yaw);
        let d_s = r.suite.beams[beam].safety_distance;
        println!(
            "{name}: max closing rate {rate:.3} m/s vs ε_r (0.45 − d_s) = {:.3}",
            2.0 * (0.45 - d_s)
        );
        assert!(rate >= 2.0 * (TOF_RANGE - d_s), "{name}: {rate}");
    }
}

#[test]
fn filter_a_near_person_adds_one_row() {
    let r = robot();
    let config = home(&r);
    let mut px = r.proximity(r.shapes.clone());
    let beam = r.beam("f1_r"); // right forearm
    assert_eq!(r.suite.beams[beam].safety_distance, FOREARM_SAFETY);
    px.set_readings(&one_reading(&r.suite, beam, 0.2)).unwrap();
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((rows.len(), s.rows), (1, 1), "{s:?}");
    assert_eq!(s.nothing_seen, r.suite.beam_count() - 1);
    let row = rows.row(0);
    assert!(
        (row.lo - -0.1).abs() < 1e-15 && row.hi == f64::INFINITY,
        "{} {}",
        row.lo,
        row.hi
    );
    // Moving the sensor toward the person (along its view direction) makes
    // the row's value negative; away, positive.
    let mut jac = taskstack::kinematics::Jacobian::zeros(17);
    let b = &r.suite.beams[beam];
    config
        .jacobian_world(b.frame, b.origin + b.direction * b.outline, &mut jac)
        .unwrap();
    let (_, v) = r.beam_in_world(&config, beam);
    for j in 0..17 {
        assert!((row.a[j] - -v.dot(jac.linear(j))).abs() < 1e-15);
    }
    // The same person seen by two sensors at once: two rows.
    let mut readings = one_reading(&r.suite, beam, 0.2);
    readings.distances[r.beam("f5_r")] = 0.3;
    px.set_readings(&readings).unwrap();
    assert_eq!((fill(&mut px, &config).len(), px.stats().rows), (2, 2));
    assert_eq!(WRIST_SAFETY, 0.10);
}

#[test]
fn filter_invalid_readings_and_nothing_seen_add_no_row() {
    let r = robot();
    let config = home(&r);
    // A 5 mm ball on the elbow link 8 mm beside f4_r's origin, across its
    // beam, so that f4_r sits against another body (at home no sensor
    // touches one).
    let f4 = r.beam("f4_r");
    let (o, v) = r.beam_in_world(&config, f4);
    let helper = if v.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let beside = o + v.cross(helper).try_normalize().unwrap() * 0.008;
    let elbow = r.frames.links_r[3];
    let at = config
        .world_from(elbow)
        .unwrap()
        .inverse()
        .transform_point(beside);
    let mut shapes = r.shapes.clone();
    shapes.add(
        "ball",
        elbow,
        Shape::Capsule(Capsule::new(at, at, 0.005).unwrap()),
    );
    let mut px = r.proximity(shapes);
    let mut readings = Readings::empty(r.suite.beam_count());
    // Faulty: NaN, negative, −∞ (a positive zero is a valid, very near reading).
    readings.distances[r.beam("f1_r")] = f64::NAN;
    readings.distances[r.beam("f2_r")] = -0.05;
    readings.distances[r.beam("f3_r")] = f64::NEG_INFINITY;
    readings.distances[r.beam("f4_r")] = -0.0;
    // At or beyond range: nothing seen (as are the +∞ of every other beam).
    readings.distances[r.beam("f5_r")] = TOF_RANGE;
    readings.distances[r.beam("f6_r")] = 0.7;
    let lidar = r.suite.sensors[r.suite.sensor("lidar_rear").unwrap()].beams.start + 100;
    readings.distances[lidar] = LIDAR_RANGE;
    px.set_readings(&readings).unwrap();
    let rows = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    println!("faulty/out-of-range readings: {s:?}");
    // −0.0 is not negative (`-0.0 < 0.0` is false): a reading of zero, right
    // on the sensor — within the ball's 1 cm self-margin, so a self-hit.
    assert_eq!(s.invalid, 3, "{s:?}");
    assert_eq!(s.self_hits, 1, "{s:?}");
    assert_eq!(s.nothing_seen, r.suite.beam_count() - 4, "{s:?}");
    assert_eq!(
        (rows.len(), s.rows, s.known_object, s.cannot_bind),
        (0, 0, 0, 0),
        "{s:?}"
    );
    // Readings of the wrong length are refused.
    assert!(px.set_readings(&Readings::empty(3)).is_err());
}

#[test]
fn a_reading_without_a_valid_age_is_faulty_and_ages_of_the_wrong_length_are_refused() {
    let r = robot();
    let config = home(&r);
    let mut px = r.proximity(r.shapes.clone());
    let beams = [r.beam("f1_r"), r.beam("f2_r"), r.beam("f3_r"), r.beam("f5_r")];
    // Four near hits, each a row with a valid age.
    let mut readings = Readings::empty(r.suite.beam_count());
    for &b in &beams {
        readings.distances[b] = 0.2;
    }
    px.set_readings(&readings).unwrap();
    fill(&mut px, &config);
    let (rows, invalid) = (px.stats().rows, px.stats().invalid);
    assert_eq!((rows, invalid), (4, 0), "{:?}", px.stats());
    // Each bad age alone, on one beam, then three at once; old ages and
    // −0.0 are valid.
    let bad = [f64::NAN, -0.01, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN];
    for (k, &age) in bad.iter().enumerate() {
        let mut one_bad = readings.clone();
        one_bad.age[beams[k % 4]] = age;
        one_bad.age[beams[(k + 1) % 4]] = if k % 2 == 0 { 0.5 } else { -0.0 };
        px.set_readings(&one_bad).unwrap();
        let out = fill(&mut px, &config);
        let s = px.stats();
        assert_counts_add_up(&s);
        assert_eq!((s.invalid, s.rows, out.len()), (1, 3, 3), "age {age}: {s:?}");
    }
    // The same on the suite's last beam (the ages are screened four at a
    // time; the last few apart).
    let last = r.suite.beam_count() - 1;
    for &age in &bad {
        let mut last_seen = readings.clone();
        last_seen.distances[last] = 1.0;
        px.set_readings(&last_seen).unwrap();
        fill(&mut px, &config);
        assert_eq!(px.stats().invalid, 0, "{:?}", px.stats());
        last_seen.age[last] = age;
        px.set_readings(&last_seen).unwrap();
        fill(&mut px, &config);
        assert_eq!(
            px.stats().invalid,
            1,
            "age {age} on the last beam: {:?}",
            px.stats()
        );
    }
    for (&b, age) in beams.iter().zip([f64::NAN, -0.01, f64::INFINITY, 0.5]) {
        readings.age[b] = age;
    }
    px.set_readings(&readings).unwrap();
    let out = fill(&mut px, &config);
    let s = px.stats();
    assert_counts_add_up(&s);
    assert_eq!((s.invalid, s.rows, out.len()), (3, 1, 1), "{s:?}");
    // Ages of the wrong length: refused, naming them.
    let mut short = Readings::empty(r.suite.beam_count());
    short.age.pop();
    let err = px.set_readings(&short).unwrap_err().to_string();
    assert!(err.contains("readings.age"), "{err}");
    let err = px.set_readings(&Readings::empty(3)).unwrap_err().to_string();
    assert!(err.contains("readings.distances"), "{err}");
}

#[test]
fn a_velocity_of_the_wrong_length_fails_the_fill_naming_it() {
    let r = robot();
    let config = home(&r);
    let mut px = r.proximity(r.shapes.clone());
    px.set_readings(&one_reading(&r.suite, r.beam("f1_r"), 0.2))
        .unwrap();
    let n = config.nv();
    px.set_velocity(&vec![0.1; n - 1]).unwrap();
    let mut rows = Rows::new(n);
    let err = px.fill(&config, &mut rows).unwrap_err().to_string();
    assert!(err.contains("proximity velocity"), "{err}");
    assert!(rows.is_empty());
    // One per variable: filled.
    px.set_velocity(&vec![0.1; n]).unwrap();
    px.fill(&config, &mut rows).unwrap();
    assert_eq!(px.stats().rows, 1);
}

// ---------------------------------------------------------------------------
// 3. The home pose.
// ---------------------------------------------------------------------------

#[test]
fn collision_home_pose_satisfies_the_self_collision_level() {
    let mut c = Controller::new(ControllerParams {
        deadline: None,
        ..Default::default()
    })
    .unwrap();
    let q = home_q(c.model(), [0.4, -0.3, 0.7]);
    let readings = Readings::empty(c.sensors().beam_count());
    let report = c.step(&q, &readings).unwrap();
    assert!(report.solution.complete, "{:?}", report.solution.levels);
    let level = report.solution.level("collision").unwrap();
    assert_eq!(level.slack_norm, 0.0, "{level:?}");
    let h = c.handles();
    let sc = c.stack().get(h.self_collision);
    let shapes: &RobotShapes = sc.shapes();
    let mut min = (f64::INFINITY, String::new());
    let mut kept = 0;
    for (&(a, b), &d) in sc.pairs().iter().zip(sc.distances()) {
        let (ba, bb): (&Body, &Body) = (shapes.body(a), shapes.body(b));
        if !(ba.active && bb.active) {
            assert_eq!(d, f64::INFINITY);
            continue;
        }
        kept += 1;
        assert!(d >= 0.05, "{} – {} only {d:.4} m apart", ba.name, bb.name);
        if d < min.0 {
            min = (d, format!("{} – {}", ba.name, bb.name));
        }
    }
    println!(
        "home pose: {kept} active pairs, {} collision rows after screening, closest {} at {:.4} m",
        level.rows, min.1, min.0
    );
    // Every assembled collision row holds with margin at q̇ = 0 (d > d_s).
    let rows = c.stack().assembled().nth(1).unwrap().1;
    assert_eq!(rows.len(), level.rows);
    assert!(rows.iter().all(|r| r.lo < 0.0));
}

/// A time-of-flight sensor reports the nearest hit in its 25° cone. A reading
/// no nearer than where the robot's own body enters that cone can be the
/// robot itself and adds no row; a nearer one is an obstacle.
#[test]
fn filter_a_reading_explained_by_the_robot_in_the_cone_adds_no_row() {
    let r = robot();
    let config = home(&r);
    let cone_suite = sensor_suite(&r.model).unwrap();
    let mut px = ProximityConstraint::new(cone_suite.clone(), r.shapes.clone(), 2.0, r.speeds()).unwrap();
    // Find a sensor whose cone meets the robot at the home pose between
    // 0.05 m and 0.45 m: a reading at 0.45 m is then explained by the robot.
    let mut found = None;
    for (i, s) in cone_suite.sensors.iter().enumerate() {
        if s.kind != taskstack::sensors::SensorKind::TimeOfFlight {
            continue;
        }
        let beam = s.beams.start;
        px.set_readings(&one_reading(&cone_suite, beam, 0.45)).unwrap();
        fill(&mut px, &config);
        let far_is_self = px.stats().self_hits == 1;
        px.set_readings(&one_reading(&cone_suite, beam, 0.05)).unwrap();
        fill(&mut px, &config);
        if far_is_self && px.stats().self_hits == 0 {
            found = Some((i, beam));
            break;
        }
    }
    let (sensor, beam) = found.expect("some arm sensor's cone meets the robot at the home pose");
    println!("{} sees the robot in its cone", cone_suite.sensors[sensor].name);
    // Single-ray, the same reading would be an obstacle: the body is off
    // the axis.
    let mut single = r.proximity(r.shapes.clone());
    single.set_readings(&one_reading(&r.suite, beam, 0.45)).unwrap();
    fill(&mut single, &config);
    assert_eq!(single.stats().self_hits, 0, "{:?}", single.stats());
    // A near obstacle, in front of where the body enters the cone, adds a row.
    px.set_readings(&one_reading(&cone_suite, beam, 0.05)).unwrap();
    let rows = fill(&mut px, &config);
    assert_eq!((rows.len(), px.stats().self_hits), (1, 0), "{:?}", px.stats());
}

/// With nearest-body rows, a reading whose sensed point is nearer to some
/// robot body than to the sensor adds a second row on that body, and the
/// row is the rate of the body's distance to the (fixed) sensed point
/// (central differences); the reading still counts once.
#[test]
fn finite_difference_nearest_body_rows_predict_the_body_distance() {
    let r = robot();
    let mut px = r.proximity(r.shapes.clone());
    px.set_nearest_body_rows(true);
    let mut rng = Rng::new(31);
    let tof: Vec<usize> = r
        .suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::TimeOfFlight)
        .map(|s| s.beams.start)
        .collect();
    let nearest = |c: &Configuration, p: Vec3| {
        let mut placed = Vec::new();
        r.shapes.in_world(c, &mut placed).unwrap();
        r.shapes
            .bodies()
            .iter()
            .zip(&placed)
            .filter(|(b, _)| b.active)
            .map(|(_, s)| point_distance(p, s))
            .fold(f64::INFINITY, f64::min)
    };
    let mut checked = 0;
    for sample in 0..40 {
        let q = random_q(&r.model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = r.model.configure(&q).unwrap();
        let minus = r.model.configure(&step(&q, &dir, -H)).unwrap();
        let plus = r.model.configure(&step(&q, &dir, H)).unwrap();
        for &beam in &tof {
            let b = &r.suite.beams[beam];
            let d = rng.range(0.05, 0.45);
            px.set_readings(&one_reading(&r.suite, beam, d)).unwrap();
            let rows = fill(&mut px, &config);
            let s = px.stats();
            assert_counts_add_up(&s);
            if s.body_rows == 0 {
                continue;
            }
            assert_eq!((s.rows, s.body_rows), (1, 1), "{s:?}");
            let (o, v) = r.beam_in_world(&config, beam);
            let p_hit = o + v * d;
            let gap = nearest(&config, p_hit);
            assert!(
                gap < d - 0.01,
                "sample {sample}, {}: body {gap:.4} vs sensor {d:.4}",
                b.name
            );
            let row = rows.row(0);
            assert!(
                (row.lo + 2.0 * (gap - b.safety_distance)).abs() < 1e-9,
                "{} vs {gap}",
                row.lo
            );
            let observed = (nearest(&plus, p_hit) - nearest(&minus, p_hit)) / (2.0 * H);
            let predicted = row.dot(&dir);
            assert!(
                close(predicted, observed),
                "sample {sample}, {}: a·δq = {predicted:.12}, finite difference {observed:.12}",
                b.name
            );
            checked += 1;
        }
    }
    println!("nearest-body rows checked: {checked}");
    assert!(checked >= 20, "{checked}");
}

/// A lidar in the chassis keeps the chassis off what it reads: the row of a
/// reading is the rate of the chassis footprint's signed distance to the
/// (fixed) sensed point in the plane the base moves in (central
/// differences), outside the chassis and inside it — a reading shorter than
/// the way out of the chassis, a person already within the footprint or
/// lidar noise. Inside, the row must slide the chassis off the point
/// through its nearer side face: it once drove the chassis deeper, fighting
/// the rows of the same person's other beams, and a point nearer the top
/// face than a side got a row of zeros. Both with the chassis box along the
/// base's axes (its rows made in the base's frame) and turned about the
/// vertical (made through `{w}`).
#[test]
fn finite_difference_lidar_rows_predict_the_chassis_distance_inside_and_out() {
    let r = robot();
    let Shape::Cuboid(as_built) = r.shapes.body(r.bodies.chassis).shape else {
        panic!("the chassis is a box")
    };
    let chassis_frame = r.shapes.body(r.bodies.chassis).frame;
    // The signed distance from the chassis's footprint to `p` at the
    // chassis's height, and whether it has a kink there (inside, two side
    // faces nearly equally deep).
    let footprint = |b: &Cuboid, p: Vec3| {
        let local = b.frame_from_box.inverse().transform_point(p);
        let h = b.half_extents;
        assert!(local.z.abs() < h.z, "{local:?} outside the chassis's height");
        let (dx, dy) = (h.x - local.x.abs(), h.y - local.y.abs());
        if dx > 0.0 && dy > 0.0 {
            (-dx.min(dy), (dx - dy).abs() < 1e-4)
        } else {
            (dx.min(0.0).hypot(dy.min(0.0)), false)
        }
    };
    let lidars: Vec<_> = r
        .suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::Lidar)
        .collect();
    let mut rng = Rng::new(57);
    for turn in [0.0, 0.07] {
        let mut shapes = r.shapes.clone();
        let turned = Pose {
            rotation: as_built.frame_from_box.rotation * Mat3::rot_z(turn),
            ..as_built.frame_from_box
        };
        let turned = Cuboid::new(turned, as_built.half_extents).unwrap();
        shapes.set_shape(r.bodies.chassis, chassis_frame, Shape::Cuboid(turned));
        let mut px = r.proximity(shapes.clone());
        // As the controller has it: the lidars look out through the
        // chassis, which their rows keep off what they read.
        px.set_transparent(SensorKind::Lidar, &[r.bodies.chassis]);
        let chassis = |c: &Configuration| {
            let mut placed = Vec::new();
            shapes.in_world(c, &mut placed).unwrap();
            let Shape::Cuboid(b) = placed[r.bodies.chassis.0] else {
                panic!("the chassis is a box")
            };
            b
        };
        let (mut inside, mut outside) = (0, 0);
        for sample in 0..60 {
            let q = random_q(&r.model, &mut rng);
            let dir = unit_direction(q.len(), &mut rng);
            let config = r.model.configure(&q).unwrap();
            let minus = r.model.configure(&step(&q, &dir, -H)).unwrap();
            let plus = r.model.configure(&step(&q, &dir, H)).unwrap();
            let (at, at_minus, at_plus) = (chassis(&config), chassis(&minus), chassis(&plus));
            for l in &lidars {
                let beam = l.beams.start + (rng.uniform() * l.beams.len() as f64) as usize;
                let b = &r.suite.beams[beam];
                // Up to 0.4 m beyond where the beam leaves the chassis.
                let d = rng.range(0.0, b.outline + 0.4);
                let pose = config.world_from(b.frame).unwrap();
                let hit = pose.transform_point(b.origin + b.direction * d);
                let (gap, kinked) = footprint(&at, hit);
                if gap.abs() < 1e-6 || kinked {
                    continue;
                }
                px.set_readings(&one_reading(&r.suite, beam, d)).unwrap();
                let rows = fill(&mut px, &config);
                let stats = px.stats();
                assert_counts_add_up(&stats);
                if stats.rows == 0 {
                    // A hit on another of the robot's bodies is its own;
                    // only one outside may ask for less than the speed box
                    // can give: one inside always binds.
                    assert!(
                        stats.cannot_bind + stats.self_hits == 1 && (stats.cannot_bind == 0 || gap > 0.0),
                        "turn {turn}, sample {sample}, {} (gap {gap:.4}): {stats:?}",
                        b.name
                    );
                    continue;
                }
                assert_eq!(
                    (stats.rows, rows.len()),
                    (1, 1),
                    "sample {sample}, {}: {stats:?}",
                    b.name
                );
                let row = rows.row(0);
                assert!(
                    (row.lo + 2.0 * (gap + b.outline - b.safety_distance)).abs() < 1e-9,
                    "turn {turn}, sample {sample}, {}: bound {} at gap {gap}",
                    b.name,
                    row.lo
                );
                let observed = (footprint(&at_plus, hit).0 - footprint(&at_minus, hit).0) / (2.0 * H);
                let predicted = row.dot(&dir);
                assert!(
                    close(predicted, observed),
                    "turn {turn}, sample {sample}, {} (gap {gap:.4}): a·δq = {predicted:.12}, finite difference {observed:.12}",
                    b.name
                );
                if gap < 0.0 {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
        }
        println!(
            "chassis turned {turn} rad: lidar rows checked {inside} inside the chassis, {outside} outside"
        );
        assert!(
            inside >= 20 && outside >= 40,
            "turn {turn}: {inside} inside, {outside} outside"
        );
    }
}

/// The YuMi's torso on a fixed base: its lidars sit in a chassis that
/// nothing moves, so their readings make no row (the chassis-box rows of a
/// planar base are not made: there are no base columns to make them on),
/// while an arm's time-of-flight sensor still makes a row on its arm. A
/// fill once pushed an empty block of base rows on base columns the model
/// does not have, and panicked.
#[test]
fn lidars_in_a_chassis_on_a_fixed_base_make_rows_that_move_nothing() {
    use taskstack::kinematics::{Base, ModelBuilder};
    let order: Vec<String> = ["l", "r"]
        .iter()
        .flat_map(|s| [1, 2, 7, 3, 4, 5, 6].map(|j| format!("yumi_joint_{j}_{s}")))
        .collect();
    let model = ModelBuilder::from_urdf_str(yumi_ridgeback::URDF)
        .unwrap()
        .base(Base::Fixed(Pose::IDENTITY))
        .lock("gripper_l_joint", 0.0)
        .lock("gripper_r_joint", 0.0)
        .order(&order)
        .build()
        .unwrap();
    assert!(model.base_columns().is_empty());
    let (shapes, _) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    let speeds = JointLimits::from_model(&model, 0.5).unwrap().velocity_box();
    let mut px = ProximityConstraint::new(suite.clone(), shapes, 2.0, speeds).unwrap();
    let config = model.configure(&model.neutral()).unwrap();
    let n = model.dof();
    let lidar = suite
        .sensors
        .iter()
        .find(|s| s.kind == SensorKind::Lidar)
        .unwrap();
    let mut readings = Readings::empty(suite.beam_count());
    let mut given = 0;
    for b in lidar.beams.clone().step_by(40) {
        readings.distances[b] = suite.beams[b].safety_distance + 0.02;
        given += 1;
    }
    px.set_readings(&readings).unwrap();
    let rows = fill(&mut px, &config);
    // Each reading's row would have no coefficient: it cannot bind.
    assert_eq!(
        (rows.len(), px.stats().cannot_bind),
        (0, given),
        "{:?}",
        px.stats()
    );
    let tof = suite
        .sensors
        .iter()
        .find(|s| s.kind == SensorKind::TimeOfFlight)
        .unwrap();
    let beam = tof.beams.start;
    px.set_readings(&one_reading(
        &suite,
        beam,
        suite.beams[beam].safety_distance + 0.02,
    ))
    .unwrap();
    let rows = fill(&mut px, &config);
    assert_eq!(rows.len(), 1);
    assert!(rows.row(0).a.iter().any(|v| *v != 0.0) && rows.n() == n);
}

// ---------------------------------------------------------------------------
// World collision: rows against finite differences of the body–shape
// distances, screening, ignored and inactive bodies, bad input.
// ---------------------------------------------------------------------------

/// A box in `{w}` from its corners `[m]`.
fn world_box(min: [f64; 3], max: [f64; 3]) -> Shape {
    Shape::Cuboid(Cuboid::from_corners(Pose::IDENTITY, Vec3::from_array(min), Vec3::from_array(max)).unwrap())
}

#[test]
fn finite_difference_world_collision_rows_predict_body_to_shape_distances() {
    let r = robot();
    let n = r.model.nv();
    // Limits no row can stay inside: every row is kept.
    let base_columns = r.model.base_columns();
    let unlimited = VelocityBox {
        speeds: vec![1e6; n],
        base: Some((base_columns.clone(), [1e6; 3])),
    };
    let (gain, safety) = (0.7, 0.02);
    let mut wc = WorldCollision::new(r.shapes.clone(), gain, safety, unlimited).unwrap();
    let active: Vec<usize> = (0..r.shapes.len())
        .filter(|k| r.shapes.bodies()[*k].active)
        .collect();
    // What each row keeps off, in the constraint's order: per body and
    // obstacle, the body's distance, then each capsule end's (its sphere's)
    // or box corner's within 5 cm of it, but one at the closest point
    // itself.
    // A point fixed on the planar base kept off along the vertical has a
    // row of zeros (nothing lifts it), which the constraint leaves out.
    let gaps = |config: &Configuration, placed: &[Shape], obstacles: &[Shape]| -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for &k in &active {
            let lifted = config.moves_on_base(r.shapes.bodies()[k].frame).unwrap();
            let keep = |normal: Vec3| lifted || normal.x != 0.0 || normal.y != 0.0;
            for o in obstacles {
                let d = distance(&placed[k], o);
                if keep(d.normal) {
                    out.push((k, d.distance));
                }
                for (centre, radius) in ends_of(&placed[k]) {
                    let (on, gap) = taskstack::constraints::nearest_point(centre, o);
                    let way = if gap < 0.0 { on - centre } else { centre - on };
                    let normal = way * (1.0 / way.norm());
                    let point = centre - normal * radius;
                    let near = gap - radius <= d.distance + 0.05;
                    if (point - d.point_a).norm() >= 1e-9 && keep(normal) && near {
                        out.push((k, gap - radius));
                    }
                }
            }
        }
        out
    };
    let mut rng = Rng::new(33);
    let (mut checked, mut skipped, mut worst, mut base_moves) = (0usize, 0usize, 0.0f64, 0usize);
    let mut ends_checked = 0usize;
    for sample in 0..12 {
        let q = random_q(&r.model, &mut rng);
        let dir = unit_direction(q.len(), &mut rng);
        let config = r.model.configure(&q).unwrap();
        // A table-sized box and an upright post beside the base, wherever
        // it stands.
        let b = config.world_from_base().translation;
        let obstacles = vec![
            world_box([b.x + 0.6, b.y - 0.5, 0.0], [b.x + 1.2, b.y + 0.5, 0.7]),
            world_box([b.x - 0.2, b.y + 0.9, 0.0], [b.x + 0.1, b.y + 1.2, 2.0]),
        ];
        wc.set_obstacles(obstacles.clone()).unwrap();
        let rows = fill(&mut wc, &config);
        let at = |q: &[f64]| -> Vec<(usize, f64)> {
            let c = r.model.configure(q).unwrap();
            let mut placed = Vec::new();
            r.shapes.in_world(&c, &mut placed).unwrap();
            gaps(&c, &placed, &obstacles)
        };
        let (here, minus, plus) = (at(&q), at(&step(&q, &dir, -H)), at(&step(&q, &dir, H)));
        assert_eq!(rows.len(), here.len(), "sample {sample}");
        assert!(rows.len() > active.len() * obstacles.len(), "the ends add rows");
        let nearest = here.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
        let reported = wc.nearest().unwrap().2;
        assert!(
            reported >= nearest - 1e-12 && reported <= nearest + 1e-9,
            "{reported} vs {nearest}"
        );
        let mut previous_body = usize::MAX;
        for (i, &(k, d)) in here.iter().enumerate() {
            let row = rows.row(i);
            assert!((row.lo - (-gain * (d - safety))).abs() < 1e-12 && row.hi == f64::INFINITY);
            if row.a[base_columns.clone()].iter().any(|v| *v != 0.0) {
                base_moves += 1;
            }
            let first_of_pair = previous_body != k || i == 0;
            previous_body = k;
            // Same rows at ±h (no end came within 1e-9 of the witness).
            if minus.len() != here.len() || plus.len() != here.len() {
                skipped += 1;
                continue;
            }
            let (fwd, bwd) = (plus[i].1 - d, d - minus[i].1);
            if d <= 0.0 || (fwd - bwd).abs() > 1e-3 * H {
                skipped += 1;
                continue;
            }
            let observed = (plus[i].1 - minus[i].1) / (2.0 * H);
            let predicted = row.dot(&dir);
            worst = worst.max((predicted - observed).abs() / predicted.abs().max(observed.abs()).max(1e-3));
            assert!(
                close(predicted, observed),
                "sample {sample}, {} row {i} (d = {d:.4} m): a·δq = {predicted:.12}, finite difference {observed:.12}",
                r.shapes.bodies()[k].name,
            );
            checked += 1;
            ends_checked += usize::from(!first_of_pair);
        }
    }
    println!(
        "world collision finite differences: {checked} rows checked ({ends_checked} ends), {skipped} skipped, worst {worst:.2e}"
    );
    // Every body has its closest row in each sample; nearly all rows are
    // smooth there.
    assert!(
        checked >= 12 * 2 * active.len() && skipped * 20 <= checked,
        "only {checked} checked, {skipped} skipped"
    );
    assert!(ends_checked >= checked / 2);
    // The base's columns take part (all zero only where the normal is
    // vertical: the base cannot lift a body).
    assert!(base_moves >= checked / 2, "{base_moves} of {checked}");
}

#[test]
fn world_collision_screens_ignores_and_rejects_bad_input() {
    let r = robot();
    let config = home(&r);
    let b = config.world_from_base().translation;
    let mut wc = WorldCollision::new(r.shapes.clone(), 0.5, 0.02, r.speeds()).unwrap();
    // No obstacle, no row.
    assert_eq!(fill(&mut wc, &config).len(), 0);
    assert_eq!(wc.nearest(), None);
    // Far away, no row can bind inside the velocity limits.
    wc.set_obstacles(vec![world_box(
        [b.x + 50.0, b.y, 0.0],
        [b.x + 51.0, b.y + 1.0, 1.0],
    )])
    .unwrap();
    assert_eq!(fill(&mut wc, &config).len(), 0);
    assert!(wc.nearest().unwrap().2 > 48.0);
    // A wall 1 cm behind the chassis: inside the safety distance, its row
    // pushes the chassis away at ε (d_s − d).
    let (rear, bottom) = {
        let mut placed = Vec::new();
        r.shapes.in_world(&config, &mut placed).unwrap();
        match placed[r.bodies.chassis.0] {
            Shape::Cuboid(c) => {
                let p = c.frame_from_box.translation;
                (p.x - c.half_extents.x, p.z - c.half_extents.z)
            }
            Shape::Capsule(_) => unreachable!("the chassis is a box"),
        }
    };
    let wall = world_box([rear - 0.5, b.y - 2.0, 0.0], [rear - 0.01, b.y + 2.0, 2.0]);
    wc.set_obstacles(vec![wall]).unwrap();
    let rows = fill(&mut wc, &config);
    let (body, obstacle, d) = wc.nearest().unwrap();
    assert_eq!((body, obstacle), (r.bodies.chassis, 0));
    assert!((d - 0.01).abs() < 1e-9, "{d}");
    let pushed: Vec<_> = rows
        .iter()
        .filter(|row| (row.lo - 0.5 * (0.02 - 0.01)).abs() < 1e-12)
        .collect();
    // The closest point's row and the rear corners' (the face is parallel
    // to the wall, its closest points not unique: the four corners and the
    // witness, one of them maybe the same point), all pushing forward
    // along the base's x axis (yaw 0 at home), the corners' turning the
    // base too.
    assert!((4..=5).contains(&pushed.len()), "{}", pushed.len());
    let (x, yaw) = (r.model.base_columns().start, r.model.base_columns().start + 2);
    for row in &pushed {
        assert!(
            (row.a[x] - 1.0).abs() < 1e-12 && row.a[x + 1].abs() < 1e-12,
            "{:?}",
            row.a
        );
    }
    assert!(pushed.iter().any(|row| row.a[yaw] > 0.0) && pushed.iter().any(|row| row.a[yaw] < 0.0));
    // The wall 1 cm into the chassis (and down past the floor, so that
    // its nearest face to the corners is the one they went in by): the
    // rear corners inside it, every row inside the safety distance pushes
    // the chassis out, forward.
    let into = world_box([rear - 0.5, b.y - 2.0, -1.0], [rear + 0.01, b.y + 2.0, 2.0]);
    wc.set_obstacles(vec![into]).unwrap();
    let rows = fill(&mut wc, &config);
    assert!((wc.nearest().unwrap().2 + 0.01).abs() < 1e-9);
    let out: Vec<_> = rows.iter().filter(|row| row.lo > 0.0).collect();
    assert!(out.len() >= 4, "{}", out.len());
    for row in &out {
        assert!((row.a[x] - 1.0).abs() < 1e-12, "{:?}", row.a);
        assert!((row.lo - 0.5 * (0.02 + 0.01)).abs() < 1e-12, "{}", row.lo);
    }
    // A floor slab 1 cm under the chassis: nothing moves a planar base's
    // chassis up, so its row would have no coefficient but rounding: none
    // is pushed.
    let slab = world_box(
        [b.x - 2.0, b.y - 2.0, bottom - 0.5],
        [b.x + 2.0, b.y + 2.0, bottom - 0.01],
    );
    wc.set_obstacles(vec![slab]).unwrap();
    let rows = fill(&mut wc, &config);
    assert_eq!(wc.nearest().unwrap().0, r.bodies.chassis);
    assert!(rows.iter().all(|row| row.a.iter().any(|v| v.abs() > 1e-6)));
    assert!(
        !rows
            .iter()
            .any(|row| (row.lo - 0.5 * (0.02 - 0.01)).abs() < 1e-12)
    );
    wc.set_obstacles(vec![wall]).unwrap();
    // Ignored, the chassis gets no row; an inactive body gets none either.
    let count = |wc: &mut WorldCollision| fill(wc, &config).len();
    let all = count(&mut wc);
    wc.set_ignored(&[r.bodies.chassis]).unwrap();
    let without = count(&mut wc);
    assert!(without < all, "{without} of {all}");
    assert_ne!(wc.nearest().unwrap().0, r.bodies.chassis);
    wc.set_ignored(&[]).unwrap();
    wc.shapes_mut().set_active(r.bodies.chassis, false);
    assert_eq!(count(&mut wc), without);

    // Bad input.
    for (gain, safety) in [(0.0, 0.02), (f64::NAN, 0.02), (0.5, -0.01), (0.5, f64::INFINITY)] {
        assert!(WorldCollision::new(r.shapes.clone(), gain, safety, r.speeds()).is_err());
    }
    let mut bad = Cuboid::from_corners(Pose::IDENTITY, Vec3::ZERO, Vec3::new(1.0, 1.0, 1.0)).unwrap();
    bad.half_extents.x = f64::NAN;
    let err = wc.set_obstacles(vec![wall, Shape::Cuboid(bad)]).unwrap_err();
    assert!(err.to_string().contains("obstacle 1"), "{err}");
    assert_eq!(wc.obstacles().len(), 1, "a refused set leaves the old one");
    let err = wc.set_ignored(&[BodyId(r.shapes.len())]).unwrap_err();
    assert!(err.to_string().contains("no body"), "{err}");
    let mut wrong = Rows::new(config.q().len() + 1);
    assert!(wc.fill(&config, &mut wrong).is_err());
}
