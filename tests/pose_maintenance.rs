//! The pose-maintenance experiment (the paper's section IV.C): the robot
//! holds the object while a person walks at its base and around it. The
//! figures the paper reports are asserted from the run itself, with no
//! solver deadline so the run is the same on a loaded machine.
//!
//! The measured figures are printed (`--nocapture`); `docs/MEASUREMENTS.md`
//! records them.

use taskstack::robots::yumi_ridgeback::ControllerParams;
use taskstack::scenarios::{
    APPROACH_TIMES, PoseMaintenanceOptions, PoseMaintenanceResult, Side, default_walk, outline_gap,
    run_pose_maintenance, side_walk,
};
use taskstack::sim::{Person, Walk};

fn options(walk: Option<Walk>) -> PoseMaintenanceOptions {
    PoseMaintenanceOptions {
        params: ControllerParams {
            deadline: None,
            ..Default::default()
        },
        walk,
        ..Default::default()
    }
}

fn print(r: &PoseMaintenanceResult) {
    println!("grasp took {:.2} s; hold {:.2} s", r.grasp_s, r.sim_time_s);
    for a in &r.approaches {
        println!(
            "approach at {:4.1} s: closest gap to the base outline {:.3} m at {:.2} s, base moved {:.3} m",
            a.scheduled_s, a.min_gap_m, a.at_s, a.base_displacement_m
        );
    }
    println!(
        "base: max displacement {:.4} m, max |yaw| {:.4} rad; non-finite commands {}",
        r.base_max_displacement_m, r.base_max_yaw_rad, r.stats.nonfinite_commands
    );
    println!("{}", serde_json::to_string_pretty(&r.summary()).unwrap());
}

/// The paper-level figures the run must meet; the list of those it misses.
fn misses(r: &PoseMaintenanceResult) -> Vec<String> {
    let mut out = Vec::new();
    let mut check = |ok: bool, what: String| {
        if !ok {
            out.push(what);
        }
    };
    let rel = r.relative_pose_max_error;
    let tool = r.right_tool_max_error;
    check(
        rel.position_m < 1e-3,
        format!("relative position error {:.3e} m ≥ 1e-3 m", rel.position_m),
    );
    check(
        rel.orientation_rad < 5e-3,
        format!(
            "relative orientation error {:.3e} rad ≥ 5e-3 rad",
            rel.orientation_rad
        ),
    );
    check(
        tool.orientation_rad < 5e-3,
        format!(
            "right tool orientation error {:.3e} rad ≥ 5e-3 rad",
            tool.orientation_rad
        ),
    );
    check(
        r.base_max_displacement_m >= 0.10,
        format!("base moved only {:.3} m (< 0.10 m)", r.base_max_displacement_m),
    );
    let clearance = r.stats.clearance();
    check(
        clearance.collisions == 0,
        format!("{} cycles in contact", clearance.collisions),
    );
    check(
        r.stats.nonfinite_commands == 0,
        format!("{} non-finite commands", r.stats.nonfinite_commands),
    );
    out
}

#[test]
fn the_tool_poses_hold_while_the_base_evades() {
    let r = run_pose_maintenance(&options(None)).unwrap();
    print(&r);
    assert_eq!(r.stats.cycles, 3750, "a 30 s hold at 8 ms");
    let missed = misses(&r);
    assert!(missed.is_empty(), "missed: {}", missed.join("; "));
    // The person did come within 0.15 m of the (moving) outline each time.
    assert_eq!(r.approaches.len(), APPROACH_TIMES.len());
    for a in &r.approaches {
        assert!(
            a.min_gap_m <= 0.15 && (a.at_s - a.scheduled_s).abs() < 0.5,
            "approach at {} s: closest {:.3} m at {:.2} s",
            a.scheduled_s,
            a.min_gap_m,
            a.at_s
        );
    }
}

/// The walk itself, without the robot: the person reaches each stop, 0.05 m
/// off the start outline, at its time, over at least the last 0.5 m at
/// 0.3 m/s or less, and never overlaps the start outline.
#[test]
fn the_walk_keeps_the_scenario_sheet() {
    for side in [Side::Left, Side::Right] {
        let mut p = Person::new(side_walk(side).unwrap());
        p.start();
        let dt = 1e-3;
        let mut samples = vec![(0.0, p.position(), 0.0)];
        let mut t = 0.0;
        while t < 30.0 {
            p.step(dt);
            t += dt;
            samples.push((t, p.position(), p.velocity().norm()));
        }
        let min_gap = samples
            .iter()
            .map(|s| {
                let person = Person::new(Walk::standing([s.1.x, s.1.y]).unwrap());
                outline_gap([0.0; 3], &person)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            min_gap > 0.049,
            "{side:?}: the person overlaps the start outline ({min_gap})"
        );
        for &at in &APPROACH_TIMES {
            let i = (at / dt).round() as usize;
            let here = Person::new(Walk::standing([samples[i].1.x, samples[i].1.y]).unwrap());
            let gap = outline_gap([0.0; 3], &here);
            assert!((gap - 0.05).abs() < 1e-6, "{side:?} at {at} s: gap {gap}");
            let mut path = 0.0;
            let mut k = i;
            while path < 0.5 {
                assert!(k > 0, "{side:?}: walk too short before {at} s");
                path += (samples[k].1 - samples[k - 1].1).norm();
                assert!(
                    samples[k].2 <= 0.3 + 1e-9,
                    "{side:?}: {:.2} m/s {path:.3} m before the stop at {at} s",
                    samples[k].2
                );
                k -= 1;
            }
        }
    }
    assert_eq!(default_walk().unwrap(), side_walk(Side::Left).unwrap());
}

/// The same walk mirrored to the robot's right side: the tool poses hold
/// there too. On this side the right arm's time-of-flight cones see the
/// robot's own torso and arm links with their off-axis rays; the
/// self-measurement filter must take those readings for the robot
/// (`docs/DESIGN.md#reading-filters`), or their rows hold the right arm back.
#[test]
fn the_same_walk_on_the_right() {
    let r = run_pose_maintenance(&options(Some(side_walk(Side::Right).unwrap()))).unwrap();
    print(&r);
    let missed = misses(&r);
    assert!(missed.is_empty(), "missed: {}", missed.join("; "));
}
