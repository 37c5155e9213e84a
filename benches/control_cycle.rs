//! One whole control cycle of the YuMi pick-and-place controller:
//! kinematics, rows from all 2,178 readings and every self-collision pair,
//! and the solve — not the simulator. Two situations: the robot at the pick
//! table with a person walking by 1 m off, and a cluttered one with a person
//! 0.25 m in front of the base, between the arms. Each is timed with the
//! active-set solver — with a new lidar scan every cycle
//! (`control_cycle/…/new_scan`) and with the scan of the cycle before, whose
//! rows are reused (`…/repeated_scan`) — and, side by side in the same run,
//! with the reference Clarabel cascade (`control_cycle_clarabel_cascade/…`);
//! the two answers' difference in q̇ is printed, and so are the median, p99
//! and maximum of 2,000 cycles with a new scan, timed one by one.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskstack::robots::yumi_ridgeback::{Controller, ControllerParams, home_q, home_tool_poses_in_body};
use taskstack::scenarios::{PickPlaceScene, build_world};
use taskstack::sensors::{Readings, SensorKind};
use taskstack::sim::{Person, SensorNoise, SensorSim, Walk};
use taskstack::stack::Method;

fn setup(base: [f64; 3], person: [f64; 2], method: Method) -> (Controller, Vec<f64>, Readings) {
    let params = ControllerParams {
        deadline: None,
        method,
        ..Default::default()
    };
    let mut c = Controller::new(params).expect("the controller builds");
    let person = Person::new(Walk::standing(person).expect("a valid walk"));
    let (world, _, _) =
        build_world(&PickPlaceScene::default(), Some(vec![person])).expect("the scene builds");
    let q = home_q(c.model(), base);
    let config = c.configure(&q).expect("q is valid").clone();
    let chassis = c.bodies().chassis;
    let mut sensing = SensorSim::new(c.sensors(), vec![chassis], SensorNoise::default()).expect("sensors");
    let readings = sensing.sense(0.0, &config, c.shapes(), &world).clone();
    let h = c.handles();
    let base_from_body = c.base_from_body();
    let (l, r) = home_tool_poses_in_body();
    let stack = c.stack_mut();
    stack
        .get_mut(h.local_l)
        .set_target(base_from_body * l)
        .expect("finite");
    stack
        .get_mut(h.local_r)
        .set_target(base_from_body * r)
        .expect("finite");
    stack
        .get_mut(h.base)
        .set_target([base[0] + 0.05, base[1], base[2]])
        .expect("finite");
    for e in [h.local_l, h.local_r] {
        stack.set_enabled(e, true);
    }
    stack.set_enabled(h.base, true);
    (c, q, readings)
}

const CASES: [(&str, [f64; 3], [f64; 2]); 2] = [
    ("pick_table_person_1m", [1.2, 0.0, 0.0], [1.0, -1.7]),
    ("cluttered_person_between_arms", [0.0, 0.0, 0.0], [0.98, 0.0]),
];

fn cycle(crit: &mut Criterion) {
    let mut group = crit.benchmark_group("control_cycle");
    for (name, base, person) in CASES {
        let (mut c, q, readings) = setup(base, person, Method::ActiveSet);
        let report = c.step(&q, &readings).expect("a cycle runs");
        let rows: Vec<usize> = report.solution.levels.iter().map(|l| l.rows).collect();
        eprintln!(
            "{name}: rows per level {rows:?}, proximity {:?}",
            report.proximity
        );
        assert!(report.solution.complete, "{name}: {:?}", report.solution.levels);
        // A new scan every cycle: two sets of readings, alternately, each
        // lidar's nearest reading 1 µm apart (nothing can be reused).
        let mut other = readings.clone();
        for sensor in c.sensors().sensors.iter().filter(|s| s.kind == SensorKind::Lidar) {
            if let Some(i) = sensor
                .beams
                .clone()
                .min_by(|&a, &b| readings.distances[a].total_cmp(&readings.distances[b]))
            {
                other.distances[i] += 1e-6;
            }
        }
        let scans = [readings.clone(), other];
        let mut k = 0;
        group.bench_function(format!("{name}/new_scan"), |b| {
            b.iter(|| {
                k += 1;
                black_box(c.step(&q, &scans[k % 2]).expect("a cycle runs"))
            })
        });
        // The tail, which criterion's summary does not give: 2,000 cycles
        // with a new scan each, timed one by one.
        let mut times: Vec<f64> = (0..2000)
            .map(|k| {
                let t = std::time::Instant::now();
                black_box(c.step(&q, &scans[k % 2]).expect("a cycle runs"));
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        times.sort_by(f64::total_cmp);
        eprintln!(
            "{name}/new_scan over 2,000 cycles: median {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            times[1000], times[1980], times[1999]
        );
        // The scan of the cycle before (two cycles in three at 8 ms against
        // the lidars' 25 ms): their rows are reused.
        c.step(&q, &readings).expect("a cycle runs");
        let report = c.step(&q, &readings).expect("a cycle runs");
        eprintln!("{name}: {} sensors reused", report.proximity.reused_sensors);
        group.bench_function(format!("{name}/repeated_scan"), |b| {
            b.iter(|| black_box(c.step(&q, &readings).expect("a cycle runs")))
        });
    }
    group.finish();
    // The same cycles with the reference cascade, side by side (several
    // milliseconds each, so fewer samples).
    let mut group = crit.benchmark_group("control_cycle_clarabel_cascade");
    group.sample_size(20);
    for (name, base, person) in CASES {
        let (mut fast, q, readings) = setup(base, person, Method::ActiveSet);
        let (mut c, _, _) = setup(base, person, Method::Clarabel);
        let a = fast.step(&q, &readings).expect("a cycle runs").solution;
        let b = c.step(&q, &readings).expect("a cycle runs").solution;
        let gap = a
            .qdot
            .iter()
            .zip(&b.qdot)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: the active set and the cascade differ by {gap:.2e} in q̇");
        group.bench_function(name, |bench| {
            bench.iter(|| black_box(c.step(&q, &readings).expect("a cycle runs")))
        });
    }
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
