//! The `solve_stack` example as users run it: JSON out on good files, one
//! line on stderr and a failing exit status on bad ones.

use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    // Integration tests live in target/<profile>/deps; cargo builds the
    // examples into target/<profile>/examples before running tests.
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    profile_dir.join("examples").join(name)
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskstack-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn solve_stack_prints_the_solution_as_json() {
    let out = Command::new(example("solve_stack"))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/data/two_levels.json"
        ))
        .args(["--repeat", "5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let qdot: Vec<f64> = serde_json::from_value(v["qdot"].clone()).unwrap();
    // |x0| ≤ 1 above x0 + x1 = 2; weights (1, 1, 2): the minimal-norm answer is (1, 1, 0).
    assert!(
        (qdot[0] - 1.0).abs() < 1e-5 && (qdot[1] - 1.0).abs() < 1e-5 && qdot[2].abs() < 1e-6,
        "{qdot:?}"
    );
    assert_eq!(v["levels"][0]["name"], "limits");
    assert_eq!(v["levels"][1]["status"], "solved");
    assert!(v["timing"]["median_us"].as_f64().unwrap() > 0.0);
}

#[test]
fn solve_stack_with_a_zero_deadline_reports_levels_not_reached() {
    let out = Command::new(example("solve_stack"))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/data/two_levels.json"
        ))
        .args(["--deadline-us", "0"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["levels"][1]["status"], "not_reached");
    assert!(
        v["qdot"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x.as_f64().unwrap().is_finite())
    );
}

#[test]
fn solve_stack_rejects_bad_files_with_one_line() {
    let cases = [
        ("missing.json", None, "No such file"),
        ("malformed.json", Some("{\"n\": 2, \"levels\": ["), "malformed"),
        (
            "length.json",
            Some(r#"{"n":2,"levels":[{"name":"task","rows":[{"a":[1],"lo":0,"hi":0}]}]}"#),
            "level `task`, row 0",
        ),
        (
            "order.json",
            Some(r#"{"n":1,"levels":[{"name":"lim","rows":[{"a":[1],"lo":2,"hi":1}]}]}"#),
            "exceeds",
        ),
        (
            "range.json",
            Some(r#"{"n":1,"levels":[{"name":"l","rows":[{"a":[1e400],"lo":0,"hi":1}]}]}"#),
            "malformed",
        ),
        (
            "weight.json",
            Some(r#"{"n":1,"weights":[-1],"levels":[]}"#),
            "weights[0]",
        ),
    ];
    for (name, text, expect) in cases {
        let path = match text {
            Some(t) => write(name, t),
            None => std::env::temp_dir()
                .join("taskstack-cli-does-not-exist")
                .join(name),
        };
        let out = Command::new(example("solve_stack")).arg(&path).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} was accepted");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(expect), "{name}: {stderr}");
        assert!(
            stderr.contains(name),
            "{name}: the message names the file: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}
