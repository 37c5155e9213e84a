//! The lidar rows the proximity constraint marks redundant
//! (`docs/DESIGN.md#lidar-marks`), on scans of many shapes: straight and
//! oblique walls, convex and concave corners, saw-tooth walls, people,
//! random polygons and random point clouds, noisy or not, at any base yaw.
//!
//! - Every marked row is implied, inside the base's speed limits, by the two
//!   rows the rule rests it on — the last unmarked row before it and the
//!   row after it: the least value of the marked row over the set those two
//!   rows and the speed box allow (a three-variable linear programme,
//!   solved here by enumerating the vertices) is not below its bound.
//! - A stack solves to the same q̇ with the marks as without them, for base
//!   commands driving the robot into the scene in every direction, turning
//!   or not.

use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use taskstack::constraints::{JointLimits, ProximityConstraint};
use taskstack::kinematics::{Configuration, Model};
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{
    self, BASE_VELOCITY_LIMITS, home_q, robot_shapes, sensor_suite, soft_limits,
};
use taskstack::sensors::{Readings, SensorKind, SensorSuite};
use taskstack::stack::{Constraint, Method, Rows, SolveOptions, Stack};

/// One obstacle outline in the base's frame (metres, horizontal plane).
#[derive(Clone, Debug)]
enum Outline {
    /// A polyline through these points.
    Polyline(Vec<[f64; 2]>),
    /// A circle: centre and radius.
    Circle([f64; 2], f64),
}

/// What the front lidar reads: outlines ray-cast, or, for a point cloud,
/// a reading per beam.
#[derive(Clone, Debug)]
enum Scene {
    Outlines(Vec<Outline>),
    Cloud(Vec<f64>),
}

struct Robot {
    model: Model,
    suite: SensorSuite,
    dampers: ProximityConstraint,
    front: std::ops::Range<usize>,
}

/// The YuMi's proximity dampers; with `housed`, as in the controller, the
/// lidars look out through the chassis and their rows act on its nearest
/// point, otherwise on the lidar itself (eq. 8).
fn robot(housed: bool) -> Robot {
    let model = yumi_ridgeback::model().unwrap();
    let (shapes, bodies) = robot_shapes(&model).unwrap();
    let suite = sensor_suite(&model).unwrap();
    let speeds = JointLimits::new(soft_limits(&model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap()
        .velocity_box();
    let mut dampers = ProximityConstraint::new(suite.clone(), shapes, 2.0, speeds).unwrap();
    if housed {
        dampers.set_transparent(SensorKind::Lidar, &[bodies.chassis]);
    }
    let front = suite.sensors[suite.sensor("lidar_front").unwrap()].beams.clone();
    Robot {
        model,
        suite,
        dampers,
        front,
    }
}

/// The first hit along the ray `o + t d` on `outline`, `t > 0`.
fn cast(o: [f64; 2], d: [f64; 2], outline: &Outline) -> Option<f64> {
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    match outline {
        Outline::Polyline(points) => points
            .windows(2)
            .filter_map(|w| {
                let (p, q) = (w[0], w[1]);
                let e = [q[0] - p[0], q[1] - p[1]];
                let den = cross(d, e);
                if den.abs() < 1e-15 {
                    return None;
                }
                let op = [p[0] - o[0], p[1] - o[1]];
                let t = cross(op, e) / den;
                let s = cross(op, d) / den;
                (t > 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
            })
            .min_by(f64::total_cmp),
        Outline::Circle(c, r) => {
            let oc = [c[0] - o[0], c[1] - o[1]];
            let along = oc[0] * d[0] + oc[1] * d[1];
            let disc = along * along - (oc[0] * oc[0] + oc[1] * oc[1] - r * r);
            (disc >= 0.0 && along - disc.sqrt() > 0.0).then(|| along - disc.sqrt())
        }
    }
}

impl Robot {
    fn readings(&self, scene: &Scene, noise: f64, rng: &mut Rng) -> Readings {
        let mut readings = Readings::empty(self.suite.beam_count());
        for (k, i) in self.front.clone().enumerate() {
            let beam = &self.suite.beams[i];
            let d = match scene {
                Scene::Cloud(d) => d[k],
                Scene::Outlines(outlines) => {
                    let (o, dir) = (
                        [beam.origin.x, beam.origin.y],
                        [beam.direction.x, beam.direction.y],
                    );
                    let t = outlines
                        .iter()
                        .filter_map(|s| cast(o, dir, s))
                        .fold(f64::INFINITY, f64::min);
                    t + noise * rng.gaussian()
                }
            };
            readings.distances[i] = if d.is_finite() {
                d.min(beam.range)
            } else {
                beam.range
            };
        }
        readings
    }

    fn config(&self, yaw: f64) -> Configuration {
        self.model
            .configure(&home_q(&self.model, [0.4, -0.3, yaw]))
            .unwrap()
    }
}

/// A row's base columns `(ẋ, ẏ, ψ̇)` and its bound, checking that it has no
/// other column and one open side.
fn base_row(rows: &Rows, i: usize, model: &Model) -> ([f64; 3], f64) {
    let b = model.base_columns();
    let r = rows.row(i);
    assert!(
        r.a.iter().enumerate().all(|(j, v)| b.contains(&j) || *v == 0.0),
        "a lidar row moves only the base"
    );
    assert_eq!(r.hi, f64::INFINITY);
    ([r.a[b.start], r.a[b.start + 1], r.a[b.start + 2]], r.lo)
}

/// The speed box at base yaw `yaw` as rows `n·v ≥ b` on `(ẋ, ẏ, ψ̇)`.
fn box_halfspaces(yaw: f64) -> Vec<([f64; 3], f64)> {
    let (s, c) = yaw.sin_cos();
    let [vx, vy, vw] = BASE_VELOCITY_LIMITS;
    let mut out = Vec::new();
    for (n, v) in [([c, s, 0.0], vx), ([-s, c, 0.0], vy), ([0.0, 0.0, 1.0], vw)] {
        out.push((n, -v));
        out.push((n.map(|x| -x), -v));
    }
    out
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn det3(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let cross = [
        b[1] * c[2] - b[2] * c[1],
        b[2] * c[0] - b[0] * c[2],
        b[0] * c[1] - b[1] * c[0],
    ];
    dot3(a, cross)
}

/// `min a·v` over `{v : n·v ≥ b for every halfspace}`, a bounded set here
/// (the speed box is among the halfspaces), by enumerating the vertices:
/// every three planes that meet in one point inside all the others.
/// `None` if the set is empty.
fn lp_min(a: [f64; 3], halfspaces: &[([f64; 3], f64)]) -> Option<f64> {
    let m = halfspaces.len();
    let mut best: Option<f64> = None;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let (n0, n1, n2) = (halfspaces[i].0, halfspaces[j].0, halfspaces[k].0);
                let det = det3(n0, n1, n2);
                if det.abs() < 1e-12 {
                    continue;
                }
                // Cramer's rule for n_r·v = b_r, r = i, j, k.
                let b = [halfspaces[i].1, halfspaces[j].1, halfspaces[k].1];
                let col = |c: usize| [n0[c], n1[c], n2[c]];
                let v = [0, 1, 2].map(|c| {
                    let mut cols = [col(0), col(1), col(2)];
                    cols[c] = b;
                    det3(cols[0], cols[1], cols[2]) / det
                });
                // det3 of columns equals det3 of rows.
                let feasible = halfspaces
                    .iter()
                    .all(|(n, lo)| dot3(*n, v) >= lo - 1e-9 * (1.0 + lo.abs()));
                if feasible {
                    let value = dot3(a, v);
                    best = Some(best.map_or(value, |x: f64| x.min(value)));
                }
            }
        }
    }
    best
}

/// The rows of one fill, with their marks; every marked row checked
/// against the two rows it rests on. Returns the rows and how many were
/// marked.
fn check_marks(r: &mut Robot, scene: &Scene, noise: f64, yaw: f64, seed: u64) -> (Rows, usize) {
    let mut rng = Rng::new(seed);
    let readings = r.readings(scene, noise, &mut rng);
    let config = r.config(yaw);
    r.dampers.set_readings(&readings).unwrap();
    let mut rows = Rows::new(r.model.dof());
    r.dampers.fill(&config, &mut rows).unwrap();
    let stats = r.dampers.stats();
    assert_eq!(stats.redundant, rows.redundant_count());
    assert_eq!(stats.rows, rows.len(), "{stats:?}");
    let boxed = box_halfspaces(yaw);
    let mut last_kept = None;
    for i in 0..rows.len() {
        if !rows.is_redundant(i) {
            last_kept = Some(i);
            continue;
        }
        let p = last_kept.expect("a marked row rests on an unmarked row before it");
        assert!(i + 1 < rows.len(), "a marked row rests on the row after it");
        let (a, b) = base_row(&rows, i, &r.model);
        let mut halfspaces = boxed.clone();
        halfspaces.push(base_row(&rows, p, &r.model));
        halfspaces.push(base_row(&rows, i + 1, &r.model));
        if let Some(min) = lp_min(a, &halfspaces) {
            assert!(
                min >= b - 1e-9 * (1.0 + b.abs()),
                "row {i} (bound {b}, a {a:?}) marked, but rows {p} and {} allow {min} \
                 inside the speed box (yaw {yaw})\n{scene:?}",
                i + 1
            );
        }
    }
    (rows, stats.redundant)
}

/// The same rows without their marks.
fn unmarked(rows: &Rows) -> Rows {
    let mut out = Rows::new(rows.n());
    for r in rows.iter() {
        out.push(r.a, r.lo, r.hi).unwrap();
    }
    out
}

/// The speed box, the lidar rows, then the base driven at `drive`
/// (`ẋ, ẏ, ψ̇`): q̇, and whether the active set solved it (it hands a
/// level that needs more than its iteration limit to the Clarabel
/// cascade: a base driven along a scan of a round obstacle walks its
/// rows one facet at a time).
fn solve(model: &Model, yaw: f64, lidar: Rows, drive: [f64; 3]) -> (Vec<f64>, bool) {
    let n = model.dof();
    let b = model.base_columns().start;
    let mut stack: Stack<()> = Stack::new(n).unwrap();
    let mut limits = Rows::new(n);
    for (dir, v) in box_halfspaces(yaw).iter().step_by(2) {
        limits.push_with(-v.abs(), v.abs(), |a| a[b..b + 3].copy_from_slice(dir));
    }
    let l = stack.add_level("limits");
    stack.add_rows(l, "box", limits).unwrap();
    let l = stack.add_level("lidar");
    stack.add_rows(l, "lidar", lidar).unwrap();
    let mut task = Rows::new(n);
    for (k, v) in drive.iter().enumerate() {
        task.push_with(*v, *v, |a| a[b + k] = 1.0);
    }
    let l = stack.add_level("drive");
    stack.add_rows(l, "drive", task).unwrap();
    let s = stack.solve(&(), &SolveOptions::default()).unwrap();
    assert!(s.complete, "{:?}", s.levels);
    let fast = s.levels.iter().all(|l| l.method == Method::ActiveSet);
    assert!(fast || s.levels.iter().all(|l| l.method == Method::Clarabel));
    (s.qdot, fast)
}

/// Base commands into the scene and around it, in the base's frame turned
/// to the world's at `yaw`: eight headings at 1.5 m/s (past the box), with
/// and without turning.
fn drives(yaw: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for k in 0..8 {
        let heading = yaw + k as f64 * std::f64::consts::FRAC_PI_4;
        for turn in [0.0, 1.5, -2.5] {
            out.push([1.5 * heading.cos(), 1.5 * heading.sin(), turn]);
        }
    }
    out
}

/// Solves with the marks and without them for every drive: the same q̇
/// within 1e-9 where the active set solved both, within the two solvers'
/// agreement (1e-5) where one of them went to the cascade; returns how
/// many did. `fallbacks` of the drives may go to the cascade.
fn check_solves(r: &Robot, rows: &Rows, yaw: f64, scene: &Scene, fallbacks: usize) -> usize {
    let plain = unmarked(rows);
    let mut slow = 0;
    for drive in drives(yaw) {
        let (with, fast_with) = solve(&r.model, yaw, rows.clone(), drive);
        let (without, fast_without) = solve(&r.model, yaw, plain.clone(), drive);
        let gap = with
            .iter()
            .zip(&without)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let tol = if fast_with && fast_without { 1e-9 } else { 1e-5 };
        slow += usize::from(!(fast_with && fast_without));
        assert!(
            gap <= tol,
            "drive {drive:?}, yaw {yaw}: with and without marks differ by {gap}\n{scene:?}"
        );
    }
    assert!(
        slow <= fallbacks,
        "yaw {yaw}: {slow} drives went to the cascade\n{scene:?}"
    );
    slow
}

/// Points along a line from `a` to `b`, as a polyline.
fn wall(a: [f64; 2], b: [f64; 2]) -> Outline {
    Outline::Polyline(vec![a, b])
}

/// The fixed scenes, in the base's frame (the chassis spans x ±0.48 m,
/// y ±0.3965 m; the front lidar sits at x = 0.3932 m on the centre line).
fn fixed_scenes() -> Vec<(&'static str, Scene)> {
    let o = |v: Vec<Outline>| Scene::Outlines(v);
    let saw: Vec<[f64; 2]> = (0..=12)
        .map(|k| [0.75 + if k % 2 == 0 { 0.0 } else { 0.12 }, -1.2 + 0.2 * k as f64])
        .collect();
    vec![
        ("straight wall", o(vec![wall([0.8, -3.0], [0.8, 3.0])])),
        ("oblique wall", o(vec![wall([0.6, -1.5], [1.4, 1.5])])),
        ("steep oblique wall", o(vec![wall([0.55, -0.3], [3.0, 1.2])])),
        (
            "convex corner",
            o(vec![Outline::Polyline(vec![[1.4, -1.2], [0.7, 0.1], [1.5, 1.3]])]),
        ),
        (
            "concave corner",
            o(vec![Outline::Polyline(vec![
                [0.6, -1.4],
                [1.3, 0.05],
                [0.65, 1.5],
            ])]),
        ),
        (
            "room corner to the side",
            o(vec![Outline::Polyline(vec![
                [0.7, -3.0],
                [0.7, 0.7],
                [-2.0, 0.7],
            ])]),
        ),
        ("saw-tooth wall", o(vec![Outline::Polyline(saw)])),
        (
            "people",
            o(vec![
                Outline::Circle([0.9, 0.0], 0.25),
                Outline::Circle([0.75, 0.6], 0.2),
                Outline::Circle([0.7, -0.7], 0.25),
            ]),
        ),
        (
            "person before a wall",
            o(vec![
                wall([1.2, -3.0], [1.2, 3.0]),
                Outline::Circle([0.85, 0.2], 0.2),
            ]),
        ),
    ]
}

#[test]
fn marked_rows_are_implied_and_change_no_answer_on_fixed_scenes() {
    let mut total = 0;
    for (housed, (name, scene)) in [true, false]
        .into_iter()
        .flat_map(|h| fixed_scenes().into_iter().map(move |s| (h, s)))
    {
        let mut r = robot(housed);
        for (k, yaw) in [0.0, 0.7, -2.2].into_iter().enumerate() {
            for noise in [0.0, 0.04] {
                let seed = 100 * k as u64 + (noise > 0.0) as u64;
                let (rows, marked) = check_marks(&mut r, &scene, noise, yaw, seed);
                assert!(rows.len() > 10, "{name}: {} rows", rows.len());
                println!(
                    "{name} (housed {housed}), yaw {yaw}, noise {noise}: {} rows, {marked} marked",
                    rows.len()
                );
                total += marked;
                check_solves(&r, &rows, yaw, &scene, 0);
            }
        }
    }
    assert!(total > 2000, "{total} rows marked");
}

/// A random scene: a polygon of a few vertices, a few circles, or a
/// point cloud (every beam of a window reading on its own), near enough to
/// the chassis to make rows.
fn random_scene(seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    match seed % 3 {
        0 => {
            let count = 3 + (rng.uniform() * 6.0) as usize;
            let mut angle = -2.2;
            let points = (0..count)
                .map(|_| {
                    angle += rng.range(0.2, 4.4 / count as f64 + 0.2);
                    let range = rng.range(0.65, 1.3);
                    [0.3932 + range * angle.cos(), range * angle.sin()]
                })
                .collect();
            Scene::Outlines(vec![Outline::Polyline(points)])
        }
        1 => Scene::Outlines(
            (0..1 + (rng.uniform() * 4.0) as usize)
                .map(|_| {
                    let angle = rng.range(-2.0, 2.0);
                    let range = rng.range(0.75, 1.2);
                    Outline::Circle(
                        [0.3932 + range * angle.cos(), range * angle.sin()],
                        rng.range(0.05, 0.3),
                    )
                })
                .collect(),
        ),
        _ => {
            let (lo, hi) = (rng.range(0.0, 600.0) as usize, rng.range(650.0, 1081.0) as usize);
            let spread = rng.range(0.0, 0.5);
            let sparse = rng.range(0.0, 0.7);
            Scene::Cloud(
                (0..1081)
                    .map(|k| {
                        if k < lo || k >= hi || rng.uniform() < sparse {
                            f64::INFINITY
                        } else {
                            // Beyond the chassis outline (under 0.6 m from
                            // the lidar in every direction).
                            0.62 + rng.range(0.0, spread)
                        }
                    })
                    .collect(),
            )
        }
    }
}

proptest! {
    // A fixed seed, so that a run is repeatable. Over 1,500 cases on each
    // of four seeds every answer agrees; a few drives go to the cascade
    // (allowed, below).
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x11da_2a5c),
        ..ProptestConfig::default()
    })]

    #[test]
    fn marked_rows_are_implied_and_change_no_answer_on_random_scenes(
        seed in any::<u64>(),
        yaw in -3.1f64..3.1,
        noisy in any::<bool>(),
        housed in any::<bool>(),
    ) {
        let mut r = robot(housed);
        let scene = random_scene(seed);
        let noise = if noisy { 0.04 } else { 0.0 };
        let (rows, _) = check_marks(&mut r, &scene, noise, yaw, seed);
        check_solves(&r, &rows, yaw, &scene, 4);
    }
}

/// A random scene (found by the test above) where the base, driven at
/// 1.5 m/s into a cloud of points, slides along its scan one row at a time
/// (a stop at each row's far end and a multiplier drop there) for longer
/// than the active set's iteration limit: that drive goes to the cascade,
/// with and without the marks, and the answers still agree.
#[test]
fn a_drive_along_a_cloud_beyond_the_iteration_limit_goes_to_the_cascade() {
    let (seed, yaw) = (705_610_069_540_023_447, 0.0);
    let mut r = robot(true);
    let scene = random_scene(seed);
    let (rows, _) = check_marks(&mut r, &scene, 0.0, yaw, seed);
    let slow = check_solves(&r, &rows, yaw, &scene, 4);
    assert!(slow >= 1, "every drive solved by the active set");
}

/// A random scene (found by the test above) whose scan, without the marks,
/// gives the drive level a working set of nearly dependent rows (`R`
/// conditioned about 4·10⁵). The active set once took the rounding of the
/// drive's projection onto its free directions for a direction and ended
/// 4e-5 m/s away from the answer with the marks; the answers must agree.
/// `tests/fixtures/degenerate_scan.json` holds the rows that matter.
#[test]
fn marks_do_not_change_the_answer_on_a_degenerate_scan() {
    let (seed, yaw) = (15_483_301_949_637_636_243, 0.0);
    let mut r = robot(true);
    let scene = random_scene(seed);
    let (rows, _) = check_marks(&mut r, &scene, 0.0, yaw, seed);
    check_solves(&r, &rows, yaw, &scene, 0);
}

/// A random scene (found by the property above with another seed) whose
/// scan cannot be met: the level pins all three of the base's directions
/// with nearly dependent rows, and the drive's rows keep a rounding part in
/// the free directions the pins leave. Taken for a direction, it moved the
/// columns no row touches by 10⁹ and left them 1.4e-6 (with the marks) and
/// 2e-8 (without) from zero; the answers must agree.
#[test]
fn marks_do_not_change_the_answer_when_the_scan_pins_the_base() {
    let (seed, yaw) = (6_045_011_227_393_337_615, 0.0);
    let mut r = robot(true);
    let scene = random_scene(seed);
    let (rows, _) = check_marks(&mut r, &scene, 0.0, yaw, seed);
    check_solves(&r, &rows, yaw, &scene, 0);
}
