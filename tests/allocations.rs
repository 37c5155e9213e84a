//! How many heap allocations a warm control cycle makes (kinematics, rows,
//! solve), counted with a counting global allocator, while the robot moves:
//! the arms reach for targets away from where they are, the base drives,
//! and the readings change from cycle to cycle. The bound is a guard
//! against regressions; the measured count is printed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use taskstack::robots::yumi_ridgeback::{Controller, ControllerParams, home_q, home_tool_poses_in_body};
use taskstack::sensors::Readings;
use taskstack::spatial::{Pose, Vec3};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn warm_control_cycle_allocations_are_few() {
    let params = ControllerParams {
        deadline: None,
        ..Default::default()
    };
    let mut c = Controller::new(params).unwrap();
    let q = home_q(c.model(), [0.0; 3]);
    let h = c.handles();
    let base_from_body = c.base_from_body();
    let (l, r) = home_tool_poses_in_body();
    // Targets 5 cm from where the tools start, and the base driven ahead
    // and turning: every joint moves.
    let away = |p: Pose, dz: f64| Pose::new(p.rotation, p.translation + Vec3::new(0.05, 0.03, dz));
    c.stack_mut()
        .get_mut(h.local_l)
        .set_target(away(base_from_body * l, 0.05))
        .unwrap();
    c.stack_mut()
        .get_mut(h.local_r)
        .set_target(away(base_from_body * r, -0.05))
        .unwrap();
    c.stack_mut().set_enabled(h.local_l, true);
    c.stack_mut().set_enabled(h.local_r, true);
    c.stack_mut().get_mut(h.base).set_target([1.0, 0.5, 0.8]).unwrap();
    c.stack_mut().set_enabled(h.base, true);
    // A person-like reading on a forearm sensor, so the collision level has
    // an active obstacle row as well as the self-collision rows.
    // A wall ahead of the front lidar, whose readings change as the base
    // drives.
    let mut readings = Readings::empty(c.sensors().beam_count());
    let front = c.sensors().sensors[c.sensors().sensor("lidar_front").unwrap()]
        .beams
        .clone();
    let mut q = q;
    let mut step = |c: &mut Controller, q: &mut Vec<f64>, k: usize| {
        readings.distances[0] = 0.3 - 0.001 * k as f64;
        for i in front.clone().step_by(7) {
            readings.distances[i] = 1.5 - 0.002 * k as f64 + 0.01 * (i % 3) as f64;
        }
        let report = c.step(q, &readings).unwrap();
        *q = c.model().integrate(q, &report.solution.qdot, 0.008).unwrap();
    };
    for k in 0..5 {
        step(&mut c, &mut q, k);
    }
    let start = q.clone();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let cycles = 20;
    for k in 5..5 + cycles {
        step(&mut c, &mut q, k);
    }
    let per_cycle = (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / cycles as f64;
    println!("heap allocations per warm control cycle: {per_cycle}");
    // The robot moved: the arms and the base.
    let moved = |cols: std::ops::Range<usize>| cols.map(|j| (q[j] - start[j]).abs()).fold(0.0, f64::max);
    let (arms, base) = (moved(0..14), moved(14..17));
    assert!(arms > 1e-3 && base > 1e-3, "arms moved {arms}, base {base}");
    assert!(per_cycle <= 16.0, "{per_cycle} allocations per cycle");
}
