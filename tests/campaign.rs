//! A small safety campaign: 8 runs of the pick-and-place with randomised
//! people, sensor noise and dropouts (seeds 1…8, no solver deadline, 2
//! threads), with the campaign's controller (obstacle tracking with the
//! moving-obstacle feed-forward, nearest-body rows), judged on ground
//! truth. Prints the summary (`--nocapture`).
//!
//! What it asserts: no ground-truth contact with anything, every run
//! completes without a loop error, every command is finite, every run
//! finishes the job, the failure causes add up, and the same seed replays
//! exactly.

use taskstack::scenarios::{CampaignOptions, campaign_people, run_campaign, run_one, summarise};

fn options() -> CampaignOptions {
    CampaignOptions {
        runs: 8,
        seed: 1,
        threads: 2,
        deadline: false,
        ..Default::default()
    }
}

#[test]
fn campaign_small_runs_complete_with_finite_commands() {
    let options = options();
    let outcomes = run_campaign(&options, |_, _| {}).unwrap();
    let summary = summarise(&options, &outcomes);
    println!("{}", serde_json::to_string_pretty(&summary).unwrap());
    for r in &outcomes {
        println!(
            "seed {}: success {}, failed phase {:?}, person clearance {:.4} m, any {:.4} m, contact cycles {}",
            r.seed,
            r.success,
            r.failed_phase,
            r.min_person_clearance_m,
            r.min_clearance_m,
            r.collision_cycles
        );
    }
    assert_eq!(summary.runs, 8);
    assert_eq!(summary.seeds, (1..=8).collect::<Vec<u64>>());
    assert_eq!(summary.errors, 0);
    assert_eq!(summary.nonfinite_commands, 0);
    let contact: Vec<u64> = outcomes
        .iter()
        .filter(|r| r.collision_cycles > 0)
        .map(|r| r.seed)
        .collect();
    println!(
        "runs with ground-truth contact: {} of {} (seeds {contact:?})",
        summary.collisions, summary.runs
    );
    assert_eq!(summary.collisions, contact.len());
    assert!(contact.is_empty(), "ground-truth contact in seeds {contact:?}");
    assert_eq!(summary.person_collisions, 0);
    // The job gets done among these people: every run succeeds.
    let failed: Vec<(u64, Option<String>)> = outcomes
        .iter()
        .filter(|r| !r.success)
        .map(|r| (r.seed, r.failure_cause.clone()))
        .collect();
    assert!(failed.is_empty(), "failed runs: {failed:?}");
    assert_eq!(summary.success_rate, 1.0);
    assert_eq!(summary.failures_by_cause.get("person_in_the_way"), Some(&0));
    assert_eq!(summary.failures_by_cause.values().sum::<usize>(), 0);
    for r in &outcomes {
        assert!(r.sim_time_s < 240.0, "seed {}: {} s", r.seed, r.sim_time_s);
        assert!(r.waited_s >= 0.0 && r.waited_s < r.sim_time_s);
    }
}

/// The same seed gives the same people and, without a deadline, the same
/// run.
#[test]
fn campaign_seed_replays_exactly() {
    let (a, b) = (campaign_people(42), campaign_people(42));
    assert_eq!(a, b);
    assert!((1..=3).contains(&a.len()));
    for s in &a {
        assert!((0.3..=1.5).contains(&s.speed_m_s));
        assert!((0.1..=1.0).contains(&s.clearance_m));
        assert!((0.0..=40.0).contains(&s.at_s));
        assert!((2.0..=4.0).contains(&s.lead_s));
    }
    assert_ne!(a, campaign_people(43));
    let options = options();
    let (x, y) = (run_one(&options, 3).unwrap(), run_one(&options, 3).unwrap());
    assert_eq!(x.cycles, y.cycles);
    assert_eq!(x.min_person_clearance_m, y.min_person_clearance_m);
    assert_eq!(x.min_clearance_m, y.min_clearance_m);
    assert_eq!(x.time_inside_safety_s, y.time_inside_safety_s);
    assert!(x.log.is_none());
    // With its log recorded, the same run, every cycle logged.
    let logged = run_one(&CampaignOptions { log: true, ..options }, 3).unwrap();
    assert_eq!(logged.cycles, x.cycles);
    assert_eq!(logged.min_clearance_m, x.min_clearance_m);
    let (log, names) = logged.log.expect("a log was asked for");
    assert_eq!(log.len(), x.cycles);
    assert_eq!(names.joints.len(), log[0].q.len());
    let nearest = log
        .iter()
        .min_by(|a, b| a.clearance.total_cmp(&b.clearance))
        .unwrap();
    assert_eq!(nearest.clearance, x.min_clearance_m);
    assert!(!nearest.nearest.0.is_empty() && !nearest.nearest.1.is_empty());
}

/// Seed 19 with the people who stay where furniture stops them: a person
/// whose walk ends against the container's side stands by the right wrist
/// while the tool draws back before release. The wrist link
/// (`yumi_link_6_r`, between the two sensor rings, carrying no sensor) must
/// not touch them: the forearm ring sits near enough to the wrist for its
/// sensors to see them (`docs/DESIGN.md#sensors`; the contact this guards
/// against is in `docs/MEASUREMENTS.md#forearm-ring`).
#[test]
fn issue_seed_19_person_beside_the_wrist_link() {
    let options = CampaignOptions {
        walkers_stay: true,
        ..options()
    };
    let r = run_one(&options, 19).unwrap();
    println!(
        "seed 19: failed phase {:?}, person clearance {:.4} m, first contact {:?}",
        r.failed_phase, r.min_person_clearance_m, r.first_person_contact
    );
    assert_eq!(r.error, None);
    assert_eq!(r.person_collision_cycles, 0, "{:?}", r.first_person_contact);
    assert!(r.min_person_clearance_m > 0.0, "{}", r.min_person_clearance_m);
}

/// Seed 20075: a person stops beside the robot during the carry and stands
/// there for minutes, a few centimetres from the held object, while the
/// time-of-flight sensors lose an update now and then (1 % of updates).
/// A lost update reads nothing seen; without the dropout hold its beam's
/// row went for a whole 40 ms period and the base turned toward the
/// person: 3.5 cm from them, and contact after a change of rounding
/// (`docs/DESIGN.md#dropout-hold`). With the hold: no contact, and more
/// than 5 cm to spare.
#[test]
fn issue_seed_20075_lost_updates_beside_a_person_who_stays() {
    let r = run_one(&options(), 20075).unwrap();
    println!(
        "seed 20075: success {}, failed phase {:?}, person clearance {:.4} m, first contact {:?}",
        r.success, r.failed_phase, r.min_person_clearance_m, r.first_person_contact
    );
    assert_eq!(r.error, None);
    assert_eq!(r.person_collision_cycles, 0, "{:?}", r.first_person_contact);
    assert!(r.min_person_clearance_m > 0.05, "{}", r.min_person_clearance_m);
}

/// Seed 173115: a person comes up during the grasp; the base evades them
/// while the tools hold still in the world. With nothing regulating the
/// arms' redundancy, the right arm came back in another posture, three
/// joints near their limits, where the lift stalled 7 cm short however
/// often it was retried. The posture level (its own test is in
/// `tests/scenarios.rs`) keeps the elbows toward home all along: the job
/// is done, and nothing touches the table or the person.
#[test]
fn issue_seed_173115_an_arm_carried_aside_during_the_grasp_finishes_the_job() {
    let r = run_one(&options(), 173115).unwrap();
    println!(
        "seed 173115: success {}, failed phase {:?}, retries {}, clearance {:.4} m",
        r.success, r.failed_phase, r.retries, r.min_clearance_m
    );
    assert_eq!(r.error, None);
    assert!(r.success, "{:?} {:?}", r.failed_phase, r.failure_cause);
    assert_eq!(r.collision_cycles, 0);
    assert!(r.min_clearance_m > 0.02, "{}", r.min_clearance_m);
}
