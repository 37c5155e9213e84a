//! The `inspect_urdf` logic (library function), the example's command line
//! and the example binary.

#[path = "../examples/inspect_urdf/args.rs"]
mod args;
mod common;

use std::path::PathBuf;
use std::process::Command;

use args::{InspectArgs, parse_q};
use common::SKEWED;
use taskstack::Error;
use taskstack::kinematics::inspect::inspect;
use taskstack::robots::yumi_ridgeback::URDF;

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

#[test]
fn inspect_reports_the_yumi_wrist_at_zero() {
    let v = serde_json::to_value(inspect(URDF, Some("yumi_body"), "yumi_link_7_r", None).unwrap()).unwrap();
    assert_eq!(v["root"], "yumi_body");
    assert_eq!(v["tip"], "yumi_link_7_r");
    assert_eq!(v["joints"].as_array().unwrap().len(), 7);
    assert_eq!(v["joints"][2], "yumi_joint_7_r");
    let p: Vec<f64> = serde_json::from_value(v["position"].clone()).unwrap();
    for (a, b) in p.iter().zip([0.5645, 0.0015, 0.4184]) {
        assert!((a - b).abs() < 1e-4, "{p:?}");
    }
    let q: Vec<f64> = serde_json::from_value(v["quaternion_xyzw"].clone()).unwrap();
    assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
    let jac: Vec<Vec<f64>> = serde_json::from_value(v["jacobian"].clone()).unwrap();
    assert_eq!((jac.len(), jac[0].len()), (6, 7));
    // The last joint turns about link 7's own z axis through its origin: no
    // linear velocity of the link-7 origin.
    assert!((0..3).all(|i| jac[i][6].abs() < 1e-12));
}

#[test]
fn inspect_arguments_accept_negative_values_and_both_forms() {
    let a = InspectArgs::parse(args(&[
        "r.urdf",
        "--q",
        "-0.5,1.2",
        "--tip",
        "tool",
        "--root=root",
    ]))
    .unwrap();
    assert_eq!(a.q, Some(vec![-0.5, 1.2]));
    assert_eq!((a.tip.as_str(), a.root.as_deref()), ("tool", Some("root")));
    assert_eq!(a.urdf_path, PathBuf::from("r.urdf"));
    assert_eq!(parse_q(" 1e-3 , -2 ").unwrap(), vec![1e-3, -2.0]);
    let v = inspect(SKEWED, None, "tool", Some(&[-0.5, 1.2, 0.3, -1.0])).unwrap();
    assert_eq!(v.joints.len(), 4);
}

#[test]
fn inspect_rejects_bad_input() {
    assert!(matches!(
        InspectArgs::parse(args(&["r.urdf"])),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        InspectArgs::parse(args(&["--tip", "a"])),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(InspectArgs::parse(args(&["r.urdf", "--tip"])).is_err());
    assert!(InspectArgs::parse(args(&["r.urdf", "--tip", "a", "--bogus", "1"])).is_err());
    let e = parse_q("0.1,abc").unwrap_err();
    assert!(e.to_string().contains("`abc` is not a number"), "{e}");
    assert!(parse_q("0.1,nan").is_err());
    let e = inspect(SKEWED, None, "tool", Some(&[0.0; 3])).unwrap_err();
    assert!(
        matches!(
            e,
            Error::DimensionMismatch {
                expected: 4,
                got: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(matches!(
        inspect(SKEWED, None, "tol", None),
        Err(Error::UnknownFrame { .. })
    ));
    let missing = InspectArgs::parse(args(&["/nonexistent/r.urdf", "--tip", "a"])).unwrap();
    assert!(matches!(missing.run(), Err(Error::Io { .. })));
}

fn example(name: &str) -> PathBuf {
    // Integration tests live in target/<profile>/deps; `cargo test` builds
    // the examples into target/<profile>/examples first.
    let exe = std::env::current_exe().unwrap();
    exe.parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("examples")
        .join(name)
}

#[test]
fn inspect_urdf_binary_prints_json_or_one_line_of_error() {
    let urdf = std::env::temp_dir().join(format!("taskstack-inspect-{}.urdf", std::process::id()));
    std::fs::write(&urdf, SKEWED).unwrap();
    let run = |extra: &[&str]| {
        Command::new(example("inspect_urdf"))
            .arg(&urdf)
            .args(extra)
            .output()
            .unwrap()
    };
    let ok = run(&["--tip", "tool", "--q", "-0.5,1.2,0.1,0.2"]);
    let bad_count = run(&["--tip", "tool", "--q", "-0.5,1.2"]);
    let unknown = run(&["--tip", "tol"]);
    let no_tip = run(&[]);
    std::fs::remove_file(&urdf).unwrap();

    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let text = String::from_utf8(ok.stdout).unwrap();
    assert!(
        text.starts_with(r#"{"root":"root","tip":"tool","joints":["#),
        "{text}"
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["jacobian"].as_array().unwrap().len(), 6);
    for (out, needle) in [
        (bad_count, "expected length 4"),
        (unknown, "unknown link `tol`"),
        (no_tip, "--tip"),
    ] {
        assert!(!out.status.success());
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
