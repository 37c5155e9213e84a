//! How many heap allocations a warm control cycle makes (kinematics, rows,
//! solve), counted with a counting global allocator. The bound is a guard
//! against regressions; the measured count is printed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use taskstack::robots::yumi_ridgeback::{Controller, ControllerParams, home_q, home_tool_poses_in_body};
use taskstack::sensors::Readings;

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
    c.stack_mut()
        .get_mut(h.local_l)
        .set_target(base_from_body * l)
        .unwrap();
    c.stack_mut()
        .get_mut(h.local_r)
        .set_target(base_from_body * r)
        .unwrap();
    c.stack_mut().set_enabled(h.local_l, true);
    c.stack_mut().set_enabled(h.local_r, true);
    // A person-like reading on a forearm sensor, so the collision level has
    // an active obstacle row as well as the self-collision rows.
    let mut readings = Readings::empty(c.sensors().beam_count());
    readings.distances[0] = 0.3;
    for _ in 0..5 {
        c.step(&q, &readings).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let cycles = 20;
    for _ in 0..cycles {
        c.step(&q, &readings).unwrap();
    }
    let per_cycle = (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / cycles as f64;
    println!("heap allocations per warm control cycle: {per_cycle}");
    assert!(per_cycle <= 16.0, "{per_cycle} allocations per cycle");
}
