//! Closed loop on the whole robot: the pick-and-place scene
//! (`src/scenarios/pick_place.rs`) runs to the end and meets the paper-level
//! figures, judged from the run itself (ground truth, the placed object, the
//! relative pose while held).

use taskstack::scenarios::{PHASES, PickPlaceOptions, PickPlaceScene, run_pick_place};

#[test]
fn closed_loop_pick_and_place_succeeds_without_contact() {
    let mut options = PickPlaceOptions::default();
    // No wall-clock deadline: the same run on a loaded machine.
    options.params.deadline = None;
    options.log = true;
    let r = run_pick_place(&PickPlaceScene::default(), &options).unwrap();
    let s = r.summary();
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
    let names: Vec<&str> = r.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, PHASES, "every phase ran");
    assert!(r.phases.iter().all(|p| p.reached), "{:?}", r.phases);
    assert!(r.success);
    assert!(
        r.object_place_error_m <= 0.01,
        "placed {} m off",
        r.object_place_error_m
    );
    assert_eq!(s.clearance.collisions, 0);
    assert!(s.clearance.min_obstacle_distance_m > 0.0);
    // The arms work over the pick table and the container while the
    // time-of-flight sensors ignore them: the support dampers keep every
    // body (the held object aside) outside their 2 cm safety distance,
    // which they enter only at the damper's rate.
    let log = r.log.as_deref().unwrap();
    for support in ["table", "container"] {
        let nearest = log
            .iter()
            .filter(|c| c.nearest.1 == support && c.nearest.0 != "held_object")
            .map(|c| c.clearance)
            .fold(f64::INFINITY, f64::min);
        assert!(nearest.is_finite() && nearest > 0.02, "{support}: {nearest} m");
    }
    assert_eq!(s.joint_limit_violations, 0);
    assert_eq!(r.stats.nonfinite_commands, 0);
    let held = s.relative_pose_max_error_while_held;
    assert!(held.position_m < 1e-3 && held.orientation_rad < 5e-3, "{held:?}");
    // Both disturbances happened, during the approach and the carry.
    assert_eq!(r.disturbances.len(), 2);
    let phase_at = |t: f64| {
        r.phases
            .iter()
            .find(|p| p.start_s <= t && t <= p.end_s)
            .map(|p| p.name.as_str())
    };
    assert_eq!(phase_at(r.disturbances[0]), Some("approach_pick"));
    assert_eq!(phase_at(r.disturbances[1]), Some("carry"));
    // The warm start, counted over the run's levels and cycle by cycle in
    // the log: the same tries and hits.
    let w = &s.solver.warm_start;
    let log = r.log.as_ref().expect("the log was asked for");
    let tried: usize = log.iter().map(|c| c.warm_tried).sum();
    let held: usize = log.iter().map(|c| c.warm_held).sum();
    assert_eq!((w.tried, w.held), (tried, held), "{w:?}");
    assert_eq!(w.tried, w.held + w.adjusted + w.rejected, "{w:?}");
    assert!(w.held > 0 && w.adjusted > 0 && w.rejected > 0, "{w:?}");
    assert_eq!(w.hit_rate, w.held as f64 / w.tried as f64);
}

/// The YuMi controller's posture level turns an arm back toward its home
/// angles in what the tool tasks leave free: with the tools held in the
/// base frame and an arm moved along its redundancy, nothing brings it
/// back until the level is switched on; then its joints come nearer home
/// while the tools stay put.
#[test]
fn the_posture_level_brings_an_arm_home_in_what_the_tools_leave_free() {
    use taskstack::robots::yumi_ridgeback::{ControllerParams, HOME_Q, RIGHT_ARM, home_q, model};
    use taskstack::scenarios::{Side, Simulation};
    use taskstack::sim::{SensorNoise, World};

    let m = model().unwrap();
    let mut q0 = home_q(&m, [0.0; 3]);
    let params = ControllerParams {
        deadline: None,
        ..Default::default()
    };
    // Hold the tools where they are at home, then move the right arm along
    // its self-motion: the tools' tasks bring the tools back, the elbow
    // stays where the motion left it.
    let d = Simulation::new(
        params.clone(),
        World::new(),
        q0.clone(),
        SensorNoise::default(),
        false,
    )
    .unwrap();
    let tools = [d.tool_base(Side::Left), d.tool_base(Side::Right)];
    q0[RIGHT_ARM.start + 2] += 0.3;
    let mut d = Simulation::new(params, World::new(), q0, SensorNoise::default(), false).unwrap();
    d.local(Side::Left, tools[0]).unwrap();
    d.local(Side::Right, tools[1]).unwrap();
    d.base([0.0; 3]).unwrap();
    let from_home = |d: &Simulation| -> f64 {
        d.q()[RIGHT_ARM]
            .iter()
            .zip(HOME_Q[1])
            .map(|(q, h)| (q - h) * (q - h))
            .sum::<f64>()
            .sqrt()
    };
    let tool_error = |d: &Simulation| (d.tool_base(Side::Right).translation - tools[1].translation).norm();
    for _ in 0..1000 {
        d.step(0).unwrap();
    }
    let (settled, error) = (from_home(&d), tool_error(&d));
    assert!(error < 1e-4, "the tool is not back: {error} m");
    assert!(
        settled > 0.05,
        "the arm came home without the posture level: {settled} rad"
    );
    for _ in 0..500 {
        d.step(0).unwrap();
    }
    assert!(
        (from_home(&d) - settled).abs() < 1e-4,
        "{} → {}",
        settled,
        from_home(&d)
    );

    d.controller_mut().set_posture(true);
    for _ in 0..1250 {
        d.step(0).unwrap();
        assert!(tool_error(&d) < 1e-4, "the tool moved: {} m", tool_error(&d));
    }
    let home = from_home(&d);
    println!("right arm from home: {settled:.4} rad → {home:.4} rad with the posture level");
    assert!(home < 0.5 * settled, "{settled} → {home}");
}
