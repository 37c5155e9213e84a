//! The `yumi_pick_place` example's command line: `--noise [--seed S]` runs
//! the scene with the campaign's sensor noise and exits 0 on success;
//! `--seed` without `--noise`, or a bad seed, is refused with a failing
//! status and a message naming the flag.

use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    // Integration tests live in target/<profile>/deps; cargo builds the
    // examples into target/<profile>/examples before running tests.
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    profile_dir.join("examples").join(name)
}

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskstack-pick-place-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn seed_without_noise_is_refused() {
    let out = Command::new(example("yumi_pick_place"))
        .args(["--seed", "3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--seed") && err.contains("--noise"), "{err}");
}

#[test]
fn a_bad_seed_is_refused() {
    for bad in ["-1", "x", "1.5"] {
        let out = Command::new(example("yumi_pick_place"))
            .args(["--noise", "--seed", bad])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains("--seed") && err.contains(bad), "{err}");
    }
}

#[test]
fn the_job_with_noise_succeeds_and_the_noise_is_seeded() {
    let run = |seed: &str, tag: &str| {
        let dir = out_dir(tag);
        let out = Command::new(example("yumi_pick_place"))
            .args(["--noise", "--seed", seed, "--no-deadline", "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        let log = std::fs::read_to_string(dir.join("log.csv")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        (out.status.success(), summary, log)
    };
    let (ok, summary, log) = run("4", "a");
    assert!(ok, "{summary}");
    assert_eq!(summary["success"], true);
    assert!(summary["object_place_error_m"].as_f64().unwrap() <= 0.01);
    assert_eq!(summary["clearance"]["collisions"], 0);
    // The same seed gives the same run; another seed other noise.
    let (_, _, again) = run("4", "b");
    assert_eq!(strip_timing(&log), strip_timing(&again));
    let (_, _, other) = run("5", "c");
    assert_ne!(strip_timing(&log), strip_timing(&other));
}

/// The log without its wall-clock columns.
fn strip_timing(log: &str) -> Vec<String> {
    let mut lines = log.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let skip: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| matches!(**h, "cycle_us" | "solve_us"))
        .map(|(i, _)| i)
        .collect();
    lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !skip.contains(i))
                .map(|(_, c)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}
