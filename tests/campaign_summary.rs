//! The campaign's bookkeeping on its own: the Wilson interval, the causes
//! of failure summing to the failed runs, the people who linger at
//! furniture and walk on, and the phases' names and order.

use taskstack::scenarios::{
    CampaignOptions, Encounter, PHASES, Phase, RobotSide, RunOutcome, campaign_people, success_rate_ci95,
    summarise, walk_on,
};

#[test]
fn wilson_interval_matches_worked_values() {
    // Written out from the score interval's formula with z = 1.959964:
    // 196 of 200: p = 0.98, centre 0.970954, half-width 0.021241.
    let [lo, hi] = success_rate_ci95(196, 200);
    assert!((lo - 0.949_713).abs() < 1e-6, "{lo}");
    assert!((hi - 0.992_196).abs() < 1e-6, "{hi}");
    // All successes: the upper end is 1 and the lower end n / (n + z²).
    let [lo, hi] = success_rate_ci95(200, 200);
    let z2 = 1.959_963_984_540_054_f64.powi(2);
    assert!((lo - 200.0 / (200.0 + z2)).abs() < 1e-12, "{lo}");
    assert_eq!(hi, 1.0);
    // None: symmetric to all.
    let [lo0, hi0] = success_rate_ci95(0, 200);
    assert!(lo0.abs() < 1e-15, "{lo0}");
    assert!((hi0 - z2 / (200.0 + z2)).abs() < 1e-12, "{hi0}");
    // The interval holds the rate and narrows with more runs.
    let [a, b] = success_rate_ci95(49, 50);
    let [c, d] = success_rate_ci95(490, 500);
    assert!(a < 0.98 && 0.98 < b && c < 0.98 && 0.98 < d);
    assert!(d - c < b - a);
    assert_eq!(success_rate_ci95(0, 0), [0.0, 1.0]);
}

fn outcome(seed: u64, success: bool, cause: Option<&str>) -> RunOutcome {
    RunOutcome {
        seed,
        success,
        failed_phase: cause.map(|_| "place".into()),
        failure_cause: cause.map(String::from),
        waited_s: 1.5,
        retries: usize::from(!success),
        last_person_near_s: None,
        people_left_on_route: 0,
        held_off_phases: 0,
        error: None,
        sim_time_s: 60.0,
        cycles: 7500,
        min_person_clearance_m: 0.3,
        min_clearance_m: 0.2,
        collision_cycles: 0,
        person_collision_cycles: 0,
        first_person_contact: None,
        nonfinite_commands: 0,
        time_inside_safety_s: 0.0,
        deepest_incursion_m: 0.0,
        joint_limit_violations: 0,
        solver_failures: 0,
        over_budget_cycles: 0,
        cycle_median_us: 40.0,
        cycle_p99_us: 90.0,
        warm_start: Default::default(),
        invalid_readings: 0,
        people: Vec::new(),
        paths: Vec::new(),
        skipped_people: 0,
        replay: None,
        log: None,
    }
}

#[test]
fn failures_by_cause_sum_to_the_failed_runs_and_always_name_person_in_the_way() {
    let options = CampaignOptions::default();
    let all_good: Vec<RunOutcome> = (1..=4).map(|s| outcome(s, true, None)).collect();
    let summary = summarise(&options, &all_good);
    assert_eq!(summary.successes, 4);
    assert_eq!(summary.success_rate, 1.0);
    assert_eq!(summary.failures_by_cause.get("person_in_the_way"), Some(&0));
    assert_eq!(summary.failures_by_cause.values().sum::<usize>(), 0);

    let mixed = vec![
        outcome(1, true, None),
        outcome(2, false, Some("unreachable")),
        outcome(3, false, Some("person_in_the_way")),
        outcome(4, false, Some("unreachable")),
        outcome(5, true, None),
    ];
    let summary = summarise(&options, &mixed);
    assert_eq!(summary.successes, 2);
    assert!((summary.success_rate - 0.4).abs() < 1e-15);
    assert_eq!(summary.success_rate_ci95, success_rate_ci95(2, 5));
    assert_eq!(summary.failures_by_cause.get("unreachable"), Some(&2));
    assert_eq!(summary.failures_by_cause.get("person_in_the_way"), Some(&1));
    assert_eq!(
        summary.failures_by_cause.values().sum::<usize>(),
        summary.runs - summary.successes
    );
    assert_eq!(summary.retries, 3);
    assert!((summary.waited_s.total - 7.5).abs() < 1e-12);
    assert_eq!(summary.waited_s.max_per_run, 1.5);
}

/// A walk straight at a box: it stops short of it and lingers there; the
/// walk on leads away from the robot.
#[test]
fn a_person_stopped_by_furniture_lingers_then_walks_on() {
    // The robot (one disc at the origin) faces +x; the person passes 1 m
    // to its left walking along +x (robot on the walker's right), and a
    // box stands 2 m past the closest point, across the path.
    let outline = [([0.0, 0.0], 0.3)];
    let boxes = [([3.0, -0.5], [3.5, 3.0])];
    let mut e = Encounter {
        at_s: 0.0,
        speed_m_s: 1.0,
        lead_s: 2.0,
        heading_rad: 0.0,
        robot_side: RobotSide::Right,
        clearance_m: 0.7,
        bends_rad: [0.0, 0.0],
        linger_s: Some(4.0),
    };
    let walk = e.walk(0.0, &outline, &boxes).unwrap().expect("a free path");
    let points = walk.waypoints();
    assert_eq!(points.len(), 3, "{points:?}");
    let closest_y = 0.3 + 0.7 + 0.25;
    assert!((points[1][1] - closest_y).abs() < 1e-12 && points[1][0].abs() < 1e-12);
    // It stops within 5 cm (the sampling) short of the inflated box.
    let stop = points[2];
    assert!(stop[0] <= 3.0 - 0.25 && stop[0] > 3.0 - 0.25 - 0.05, "{stop:?}");
    assert_eq!(walk.pauses(), &[0.0, 0.0, 4.0]);
    let length = 2.0 + (stop[0] - points[1][0]);
    assert!((walk.duration() - (length + 4.0)).abs() < 1e-9);

    // It walks on away from the robot: the straight way (from the disc's
    // centre through the person) runs into the box, so it turns; every
    // point of the way stays at least as far from the robot as it stood.
    let on = walk_on(stop, &outline, &boxes).expect("a free way");
    let dist = |p: [f64; 2]| p[0].hypot(p[1]) - 0.3;
    assert!((on[0] - stop[0]).hypot(on[1] - stop[1]) >= 1.0, "{on:?}");
    for k in 0..=100 {
        let t = k as f64 / 100.0;
        let p = [stop[0] + t * (on[0] - stop[0]), stop[1] + t * (on[1] - stop[1])];
        assert!(dist(p) >= dist(stop).min(1.0) - 1e-9, "{p:?}");
        assert!(
            !(p[0] > 3.0 - 0.25 && p[0] < 3.75 && p[1] > -0.75 && p[1] < 3.25),
            "{p:?}"
        );
    }
    // With nothing around, straight away from the robot, 6 m.
    let free = walk_on([1.0, 0.0], &outline, &[]).unwrap();
    assert!((free[0] - 7.0).abs() < 1e-9 && free[1].abs() < 1e-9, "{free:?}");
    // Boxed in on every side: nowhere to go.
    let cage = [
        ([1.4, -3.0], [3.0, 3.0]),
        ([-3.0, 0.6], [3.0, 3.0]),
        ([-3.0, -3.0], [3.0, -0.6]),
    ];
    assert_eq!(walk_on([1.0, 0.0], &outline, &cage), None);

    // Without lingering the person stays where the box stopped them.
    e.linger_s = None;
    let stays = e.walk(0.0, &outline, &boxes).unwrap().unwrap();
    assert_eq!(stays.waypoints(), points);
    assert!(stays.pauses().iter().all(|p| *p == 0.0));
}

#[test]
fn campaign_people_linger_at_most_ten_seconds_and_keep_their_other_draws() {
    for seed in 1..200 {
        let people = campaign_people(seed);
        assert!((1..=3).contains(&people.len()));
        for p in &people {
            let linger = p.linger_s.expect("campaign people linger");
            assert!((2.0..=10.0).contains(&linger), "seed {seed}: {linger}");
            assert!((0.3..=1.5).contains(&p.speed_m_s));
            assert!((0.1..=1.0).contains(&p.clearance_m));
        }
    }
    // The linger times come from a stream of their own: two seeds' people
    // differ, and the same seed gives the same people.
    assert_eq!(campaign_people(7), campaign_people(7));
    assert_ne!(campaign_people(7), campaign_people(8));
}

#[test]
fn phases_are_named_in_order() {
    let names: Vec<&str> = Phase::ALL.iter().map(|p| p.name()).collect();
    assert_eq!(names, PHASES);
    for (i, p) in Phase::ALL.iter().enumerate() {
        assert_eq!(p.index(), i);
    }
    let base: Vec<Phase> = Phase::ALL.into_iter().filter(|p| p.moves_base()).collect();
    assert_eq!(base, [Phase::ApproachPick, Phase::Carry]);
    // Base phases share one tolerance; the grasp is the tightest.
    assert_eq!(Phase::ApproachPick.tolerance(), Phase::Carry.tolerance());
    assert!(
        Phase::ALL
            .iter()
            .all(|p| p.tolerance().0 >= Phase::Grasp.tolerance().0)
    );
}

#[test]
fn cycle_times_and_warm_starts_are_summed_over_the_runs() {
    use taskstack::scenarios::WarmStartStats;
    let runs: Vec<RunOutcome> = (0..5)
        .map(|k| {
            let mut r = outcome(k, true, None);
            r.cycle_median_us = [50.0, 30.0, 70.0, 40.0, 60.0][k as usize];
            r.cycle_p99_us = [120.0, 95.0, 180.0, 101.0, 99.0][k as usize];
            r.warm_start = WarmStartStats {
                tried: 10 * (k as usize + 1),
                held: 5 * (k as usize + 1),
                adjusted: 3,
                rejected: 2 * (k as usize + 1) - 1,
                hit_rate: 0.5,
            };
            r
        })
        .collect();
    let summary = summarise(&CampaignOptions::default(), &runs);
    assert_eq!((summary.cycle_median_us, summary.cycle_max_p99_us), (50.0, 180.0));
    let w = &summary.warm_start;
    assert_eq!((w.tried, w.held, w.adjusted, w.rejected), (150, 75, 15, 25));
    assert_eq!(w.hit_rate, 0.5);
}
