//! Names the simulator through a core-only dependency: this must fail to
//! compile (`.ci/run` checks that it does, and why).

fn main() {
    let _ = taskstack::sim::World::new();
}
