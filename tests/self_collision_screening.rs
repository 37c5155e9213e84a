//! The self-collision constraint's screening (`docs/DESIGN.md#cannot-bind`)
//! is exact: with screening, a pair's row is dropped exactly when it cannot
//! bind inside the velocity box (`max a·q̇ < −bound`, the maximum taken
//! here independently as `Σ |aⱼ| Vⱼ`), and a stack solves to the same q̇
//! with the screened rows as with every row.
//!
//! The cases are built at the threshold: in each random configuration one
//! pair is picked and the velocity box is scaled so that the fastest its
//! distance can fall is 2 % above (the row can just bind) or 2 % below
//! (it just cannot) what its damper allows. Above, the pair is the one
//! that binds first as the box grows, so that no other row is in its way;
//! a task then asks it to close as fast as the box allows, and its row
//! binds.

use taskstack::constraints::{
    BodyId, DEFAULT_COLLISION_GAIN, DEFAULT_SELF_SAFETY_DISTANCE, JointLimits, RobotShapes, SelfCollision,
    VelocityBox, classify_pairs,
};
use taskstack::kinematics::{Configuration, Model};
use taskstack::rng::Rng;
use taskstack::robots::yumi_ridgeback::{self, BASE_VELOCITY_LIMITS, robot_shapes, soft_limits};
use taskstack::stack::{Constraint, Method, Rows, SolveOptions, Stack};

struct Robot {
    model: Model,
    shapes: RobotShapes,
    pairs: Vec<(BodyId, BodyId)>,
    /// The joints' speed limits (the base's in its own frame).
    speeds: VelocityBox,
}

/// The YuMi with the pairs its controller keeps (`classify_pairs`).
fn robot() -> Robot {
    let model = yumi_ridgeback::model().unwrap();
    let (shapes, _) = robot_shapes(&model).unwrap();
    let (pairs, _) = classify_pairs(&model, &shapes, 600, 0.02, 0.5, 1).unwrap();
    let speeds = JointLimits::new(soft_limits(&model), 0.5)
        .unwrap()
        .with_planar_base(model.base_columns(), BASE_VELOCITY_LIMITS)
        .unwrap()
        .velocity_box();
    Robot {
        model,
        shapes,
        pairs,
        speeds,
    }
}

impl Robot {
    fn dampers(&self) -> SelfCollision {
        SelfCollision::new(
            self.shapes.clone(),
            self.pairs.clone(),
            DEFAULT_COLLISION_GAIN,
            DEFAULT_SELF_SAFETY_DISTANCE,
        )
        .unwrap()
    }

    /// A configuration drawn inside the soft limits, the base anywhere.
    fn random_config(&self, rng: &mut Rng) -> Configuration {
        let limits = soft_limits(&self.model);
        let mut q: Vec<f64> = limits.iter().map(|l| rng.range(l.lower, l.upper)).collect();
        let base = self.model.base_columns();
        q[base.start] = rng.range(-2.0, 2.0);
        q[base.start + 1] = rng.range(-2.0, 2.0);
        q[base.start + 2] = rng.range(-3.0, 3.0);
        self.model.configure(&q).unwrap()
    }

    /// The speed box scaled by `s`.
    fn scaled(&self, s: f64) -> VelocityBox {
        VelocityBox {
            speeds: self.speeds.speeds.iter().map(|v| v * s).collect(),
            base: self
                .speeds
                .base
                .as_ref()
                .map(|(c, v)| (c.clone(), v.map(|v| v * s))),
        }
    }
}

fn fill(c: &mut SelfCollision, config: &Configuration) -> Rows {
    let mut rows = Rows::new(config.nv());
    c.fill(config, &mut rows).unwrap();
    rows
}

/// `max a·q̇` over `|q̇ⱼ| ≤ Vⱼ`, for a row with zero base columns.
fn max_rate(a: &[f64], speeds: &[f64]) -> f64 {
    a.iter().zip(speeds).map(|(a, v)| a.abs() * v).sum()
}

/// The box `|q̇ⱼ| ≤ Vⱼ` as a level's rows (the base's columns stay free of
/// self-collision rows, so its box may be axis-aligned here).
fn box_rows(speeds: &[f64]) -> Rows {
    let mut rows = Rows::new(speeds.len());
    for (j, v) in speeds.iter().enumerate() {
        rows.push_with(-v, *v, |a| a[j] = 1.0);
    }
    rows
}

/// The row `a·q̇ = −max a·q̇`: close the pair as fast as the box allows.
fn closing_task(a: &[f64], speeds: &[f64]) -> Rows {
    let mut rows = Rows::new(a.len());
    rows.push_equality(a, -max_rate(a, speeds)).unwrap();
    rows
}

fn solve(speeds: &[f64], collision: Rows, task: Rows) -> Vec<f64> {
    let mut stack: Stack<()> = Stack::new(speeds.len()).unwrap();
    let l = stack.add_level("box");
    stack.add_rows(l, "box", box_rows(speeds)).unwrap();
    let l = stack.add_level("collision");
    stack.add_rows(l, "self-collision", collision).unwrap();
    let l = stack.add_level("task");
    stack.add_rows(l, "closing", task).unwrap();
    let s = stack.solve(&(), &SolveOptions::default()).unwrap();
    assert!(s.complete, "{:?}", s.levels);
    assert!(s.levels.iter().all(|l| l.method == Method::ActiveSet));
    s.qdot
}

fn same_row(rows: &Rows, i: usize, other: &Rows, j: usize) -> bool {
    let (a, b) = (rows.row(i), other.row(j));
    a.a == b.a && a.lo == b.lo && a.hi == b.hi
}

#[test]
fn screened_rows_are_exactly_those_that_can_bind_and_solve_alike() {
    let robot = robot();
    let base = robot.model.base_columns();
    let mut rng = Rng::new(20);
    let (mut binding, mut dropped_at_threshold, mut screened_total) = (0, 0, 0);
    for case in 0..60 {
        // Every pair apart by more than its safety distance, so that q̇ = 0
        // meets the collision level and no row is pinned.
        let (config, plain, all) = loop {
            let config = robot.random_config(&mut rng);
            let mut plain = robot.dampers();
            let all = fill(&mut plain, &config);
            if all.lower().iter().all(|b| *b < -1e-3) {
                break (config, plain, all);
            }
        };
        // A row per active pair, and one on each end or corner near the
        // closest distance of a pair near its safety distance.
        let active = (0..robot.pairs.len())
            .filter(|&k| plain.distances()[k].is_finite())
            .count();
        let near = (0..robot.pairs.len())
            .filter(|&k| plain.distances()[k] <= DEFAULT_SELF_SAFETY_DISTANCE + 0.05)
            .count();
        assert!(
            all.len() >= active && (near > 0 || all.len() == active),
            "case {case}: {} rows for {active} pairs ({near} near)",
            all.len()
        );
        for i in 0..all.len() {
            assert!(
                base.clone().all(|j| all.row(i).a[j] == 0.0),
                "a self-collision row leaves the base alone"
            );
        }
        // The scale of the box at which a row's threshold lies, where
        // max a·q̇ = −bound (every bound is negative here).
        let threshold = |i: usize| -all.row(i).lo / max_rate(all.row(i).a, &robot.speeds.speeds);
        let above = case % 2 == 0;
        let pick = if above {
            // The pair that binds first as the box grows: just above its
            // threshold it is the one row that can bind (give or take 2 %).
            (0..all.len())
                .min_by(|&i, &j| threshold(i).total_cmp(&threshold(j)))
                .unwrap()
        } else {
            // Any pair that moves, just below its threshold.
            let moving: Vec<usize> = (0..all.len()).filter(|&i| threshold(i).is_finite()).collect();
            moving[(rng.uniform() * moving.len() as f64) as usize % moving.len()]
        };
        let at_threshold = threshold(pick);
        let speeds = robot.scaled(at_threshold * if above { 1.02 } else { 0.98 });

        let mut screened_dampers = robot.dampers().with_screening(speeds.clone());
        let screened = fill(&mut screened_dampers, &config);
        // Exactly the rows that can bind, in order.
        let mut next = 0;
        for i in 0..all.len() {
            let (rate, bound) = (max_rate(all.row(i).a, &speeds.speeds), all.row(i).lo);
            let tie = (rate + bound).abs() <= 1e-12 * (1.0 + bound.abs());
            let kept = next < screened.len() && same_row(&all, i, &screened, next);
            if tie {
                next += kept as usize;
                continue;
            }
            let can_bind = rate >= -bound;
            assert_eq!(
                kept,
                can_bind,
                "case {case}, row {i}: max rate {rate} against the damper's {} (picked row {pick}: {})",
                -bound,
                if above { "can bind" } else { "cannot bind" }
            );
            next += kept as usize;
            if i == pick {
                assert_eq!(kept, above, "case {case}: the picked row");
                dropped_at_threshold += (!kept) as usize;
            }
        }
        assert_eq!(next, screened.len(), "case {case}: rows left over");
        screened_total += all.len() - screened.len();

        // The same answer with the screened rows as with all of them, and
        // the picked row binds when it can.
        let task = || closing_task(all.row(pick).a, &speeds.speeds);
        let with_all = solve(&speeds.speeds, all.clone(), task());
        let with_screened = solve(&speeds.speeds, screened, task());
        let gap = with_all
            .iter()
            .zip(&with_screened)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            gap <= 1e-9,
            "case {case}: screened and unscreened solves differ by {gap}"
        );
        let value = all.row(pick).dot(&with_all);
        let bound = all.row(pick).lo;
        assert!(value >= bound - 1e-9, "case {case}: the picked row is violated");
        if above && (value - bound).abs() <= 1e-9 * (1.0 + bound.abs()) {
            binding += 1;
        }
    }
    println!(
        "{binding} picked rows bind; {dropped_at_threshold} dropped just below the threshold; \
         {screened_total} rows screened in all"
    );
    // The solves compared are ones where dropping the picked row would
    // change the answer.
    assert!(binding >= 25, "only {binding} of 30 picked rows bind");
    assert_eq!(dropped_at_threshold, 30);
}

/// A pair no joint moves apart is excluded whatever its distance: a link
/// turning about an axis through both spheres' centres keeps them 0.2 m
/// apart in every configuration (a damper's row on it would have no
/// coefficients, and inside a safety distance it could never be met). A
/// sphere off the axis is kept.
#[test]
fn a_pair_at_a_fixed_distance_in_every_configuration_is_structural() {
    let urdf = r#"<robot name="spin">
      <link name="a"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
      <link name="b"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.05"/></geometry></collision></link>
      <link name="c"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
      <joint name="spin" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="bend" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 0.2"/>
        <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let model =
        taskstack::kinematics::Model::from_urdf_str(urdf, taskstack::kinematics::Base::FIXED).unwrap();
    let shapes = RobotShapes::from_model(&model).unwrap();
    let name = |id: taskstack::constraints::BodyId| shapes.body(id).name.clone();
    let (kept, excluded) = classify_pairs(&model, &shapes, 200, 0.03, 0.5, 7).unwrap();
    let kept: Vec<(String, String)> = kept.iter().map(|&(x, y)| (name(x), name(y))).collect();
    let excluded: Vec<(String, String, f64)> =
        excluded.iter().map(|&(x, y, s)| (name(x), name(y), s)).collect();
    assert!(excluded.contains(&("a".into(), "b".into(), 0.0)), "{excluded:?}");
    assert!(kept.contains(&("a".into(), "c".into())), "{kept:?}");
    assert!(kept.contains(&("b".into(), "c".into())), "{kept:?}");
    // A continuous joint turns over a whole turn in the samples: a pair
    // only it moves is not taken for one at a fixed distance.
    let urdf = r#"<robot name="wheel">
      <link name="a"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
      <link name="b"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
      <joint name="turn" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/>
        <axis xyz="0 0 1"/></joint>
    </robot>"#;
    let model =
        taskstack::kinematics::Model::from_urdf_str(urdf, taskstack::kinematics::Base::FIXED).unwrap();
    let shapes = RobotShapes::from_model(&model).unwrap();
    let (kept, excluded) = classify_pairs(&model, &shapes, 200, 0.03, 0.5, 7).unwrap();
    assert_eq!((kept.len(), excluded.len()), (1, 0), "{excluded:?}");
}
