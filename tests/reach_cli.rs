//! The `reach` example as users run it on the fixture robots: it converges
//! for fixed, planar and differential-drive bases, prints one JSON object
//! with the contract's fields, keeps every joint inside its URDF limits,
//! and refuses bad input with a failing status and one line on stderr.

mod fixtures;

use std::path::PathBuf;
use std::process::Command;

use fixtures::Fixture;
use serde_json::Value;
use taskstack::kinematics::{Base, Model};
use taskstack::spatial::{Pose, Vec3};

fn example(name: &str) -> PathBuf {
    // Integration tests live in target/<profile>/deps; cargo builds the
    // examples into target/<profile>/examples before running tests.
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    profile_dir.join("examples").join(name)
}

struct Run {
    ok: bool,
    stdout: String,
    stderr: String,
}

fn reach(args: &[&str]) -> Run {
    let out = Command::new(example("reach")).args(args).output().unwrap();
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    }
}

fn csv(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(",")
}

fn fixture(name: &str) -> Fixture {
    fixtures::ALL.into_iter().find(|f| f.name == name).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The URDF limits of every entry of `joints` as printed (variables and
/// mimic joints alike), read back from the text by name.
fn urdf_limits(urdf: &str, name: &str) -> Option<(f64, f64)> {
    let start = urdf.find(&format!("<joint name=\"{name}\""))?;
    let joint = &urdf[start..start + urdf[start..].find("</joint>")?];
    if joint.contains("type=\"continuous\"") {
        return None;
    }
    let attr = |key: &str| -> f64 {
        let at = joint.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
        joint[at..at + joint[at..].find('"').unwrap()].parse().unwrap()
    };
    Some((attr("lower"), attr("upper")))
}

/// Runs `reach`, checks the contract's fields and the joints' limits, and
/// returns the JSON.
fn run_ok(f: &Fixture, base: &str, frame: &str, target: &[f64], extra: &[&str]) -> Value {
    let path = f.path();
    let target = csv(target);
    let mut args = vec![
        path.as_str(),
        "--frame",
        frame,
        "--target",
        &target,
        "--base",
        base,
    ];
    args.extend(extra);
    let run = reach(&args);
    assert!(run.ok, "{args:?}: {}", run.stderr);
    assert_eq!(run.stdout.lines().count(), 1, "{}", run.stdout);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    for key in [
        "joints",
        "q",
        "position",
        "quaternion_xyzw",
        "error",
        "steps",
        "converged",
    ] {
        assert!(v.get(key).is_some(), "no `{key}` in {v}");
    }
    let joints: Vec<&str> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    let q = floats(&v["q"]);
    assert_eq!(joints.len(), q.len());
    // The variables in q order, then the mimic joints.
    let model = Model::from_urdf_str(f.urdf, Base::parse(base).unwrap()).unwrap();
    let mut expected: Vec<String> = model.joint_names().to_vec();
    expected.extend(model.mimic_joints().map(|m| m.0.to_string()));
    assert_eq!(joints, expected);
    for (name, value) in joints.iter().zip(&q) {
        if let Some((lo, hi)) = urdf_limits(f.urdf, name) {
            assert!(
                *value >= lo && *value <= hi,
                "{name} = {value} outside [{lo}, {hi}]"
            );
        }
    }
    // The pose printed is the frame's at the printed q.
    let nq = model.nq();
    assert_eq!(model.mimic_values(&q[..nq]).unwrap(), &q[nq..]);
    let pose = model
        .configure(&q[..nq])
        .unwrap()
        .world_from(model.frame(frame).unwrap())
        .unwrap();
    let position = floats(&v["position"]);
    assert!((Vec3::new(position[0], position[1], position[2]) - pose.translation).norm() < 1e-12);
    let quat = floats(&v["quaternion_xyzw"]);
    let norm: f64 = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-12, "{quat:?}");
    let qp = pose.quat();
    let dot = qp.x * quat[0] + qp.y * quat[1] + qp.z * quat[2] + qp.w * quat[3];
    assert!(dot.abs() > 1.0 - 1e-12, "{quat:?} vs {qp:?}");
    assert!(v["steps"].as_u64().is_some(), "{v}");
    v
}

/// The world pose of `frame` at `q` as `x,y,z,qx,qy,qz,qw`.
fn pose_at(f: &Fixture, base: Base, frame: &str, q: &[f64]) -> Vec<f64> {
    let model = Model::from_urdf_str(f.urdf, base).unwrap();
    let p: Pose = model
        .configure(q)
        .unwrap()
        .world_from(model.frame(frame).unwrap())
        .unwrap();
    let r = p.quat();
    vec![
        p.translation.x,
        p.translation.y,
        p.translation.z,
        r.x,
        r.y,
        r.z,
        r.w,
    ]
}

fn assert_converged(v: &Value, target: &[f64], orientation: bool) {
    assert_eq!(v["converged"], true, "{v}");
    let position = floats(&v["position"]);
    let miss = (0..3)
        .map(|i| (position[i] - target[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let reported = v["error"]["position_m"].as_f64().unwrap();
    assert!(reported < 1e-4 && (miss - reported).abs() < 1e-12, "{v}");
    if orientation {
        assert!(v["error"]["orientation_rad"].as_f64().unwrap() < 1e-3, "{v}");
    } else {
        assert!(v["error"]["orientation_rad"].is_null(), "{v}");
    }
    assert!(v["steps"].as_u64().unwrap() > 0);
}

#[test]
fn reach_converges_on_a_fixed_arm_to_a_pose() {
    let f = fixture("arm7");
    let q = [0.4, -0.3, 0.2, -2.0, 0.3, 1.9, -0.5];
    let target = pose_at(&f, Base::FIXED, "tool", &q);
    let v = run_ok(&f, "fixed", "tool", &target, &[]);
    assert_converged(&v, &target, true);
    // The same position alone: no orientation error reported.
    let v = run_ok(&f, "fixed", "tool", &target[..3], &[]);
    assert_converged(&v, &target, false);
}

#[test]
fn reach_converges_with_a_mimic_gripper_and_prints_the_mimic_joints() {
    let f = fixture("mimic_gripper");
    let q = [0.5, -1.2, 1.0, -0.8, 0.4, 0.3, 0.01];
    let target = pose_at(&f, Base::FIXED, "tool", &q);
    let v = run_ok(&f, "fixed", "tool", &target, &[]);
    assert_converged(&v, &target, true);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints[7], "fingertip_left_joint");
    assert_eq!(joints[8], "finger_right_joint");
    let q = floats(&v["q"]);
    assert_eq!((q[7], q[8]), (5.0 * q[6] + 0.1, -q[6]));
}

#[test]
fn reach_converges_on_a_planar_base_with_negative_numbers() {
    let f = fixture("torso_two_arms_head");
    let model = Model::from_urdf_str(f.urdf, Base::Planar { height: 0.0 }).unwrap();
    let mut q = model.neutral();
    q[..12].copy_from_slice(&[0.2, 0.3, 0.5, -0.4, 0.6, -1.0, -0.5, 0.3, -0.2, -1.2, 0.3, -0.2]);
    q[12..].copy_from_slice(&[-0.6, 0.4, -0.7]);
    let target = pose_at(&f, Base::Planar { height: 0.0 }, "l_tool", &q);
    assert!(target[0] < 0.0, "a negative x is what this test is about");
    let v = run_ok(&f, "planar", "l_tool", &target, &[]);
    assert_converged(&v, &target, true);
    // The base moved: its variables are printed with the joints.
    let printed = floats(&v["q"]);
    assert!(printed[12].abs() + printed[13].abs() > 0.1, "{printed:?}");
    // --q0 with negative entries, and the `--flag=value` form.
    let mut start = model.neutral();
    start[1] = -0.4;
    start[14] = -0.3;
    let q0 = format!("--q0={}", csv(&start));
    let v = run_ok(&f, "planar", "r_tool", &target[..3], &[&q0, "--max-steps", "0"]);
    assert_eq!(v["steps"], 0);
    assert_eq!(floats(&v["q"])[..15], start[..]);
}

#[test]
fn reach_drives_a_differential_drive_to_a_point_behind_it() {
    let f = fixture("diff_drive");
    let target = [-1.5, -0.8, 0.6];
    let v = run_ok(&f, "diff", "tool", &target, &[]);
    assert_converged(&v, &target, false);
    let q = floats(&v["q"]);
    // The base drove there: the arm reaches 0.55 m.
    assert!(q[7].hypot(q[8]) > 1.0, "{q:?}");
}

#[test]
fn an_unreachable_target_ends_unconverged_inside_the_limits() {
    let f = fixture("arm7");
    let v = run_ok(&f, "fixed", "tool", &[2.0, 0.0, 0.5], &["--max-steps", "400"]);
    assert_eq!(v["converged"], false);
    assert_eq!(v["steps"], 400);
    assert!(v["error"]["position_m"].as_f64().unwrap() > 0.9);
}

#[test]
fn timing_is_printed_on_stderr_only_when_asked() {
    let f = fixture("arm7");
    let path = f.path();
    let args = ["--frame", "tool", "--target", "0.4,-0.2,0.5"];
    let quiet = reach(&[&[path.as_str()], &args[..]].concat());
    assert!(quiet.ok && quiet.stderr.is_empty(), "{}", quiet.stderr);
    let timed = reach(&[&[path.as_str()], &args[..], &["--timing"]].concat());
    assert!(timed.ok);
    assert_eq!(timed.stdout, quiet.stdout);
    assert_eq!(timed.stderr.lines().count(), 1, "{}", timed.stderr);
    assert!(
        timed.stderr.contains("median cycle") && timed.stderr.contains("µs"),
        "{}",
        timed.stderr
    );
}

#[test]
fn bad_input_exits_non_zero_with_one_line_on_stderr() {
    let arm = fixture("arm7").path();
    let torso = fixture("torso_two_arms_head").path();
    let bad_urdf = std::env::temp_dir().join(format!("taskstack-reach-{}.urdf", std::process::id()));
    std::fs::write(
        &bad_urdf,
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
           <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let bad = bad_urdf.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["/no/such/robot.urdf", "--frame", "tool", "--target", "0,0,0"],
            "No such file",
        ),
        (
            vec![bad, "--frame", "b", "--target", "0,0,0"],
            "several root links",
        ),
        (
            vec![&arm, "--frame", "tol", "--target", "0,0,0"],
            "available: tool",
        ),
        (vec![&torso, "--frame", "l_tol", "--target", "0,0,0"], "l_tool"),
        (
            vec![&arm, "--frame", "tool", "--target", "0.1,zero,0.3"],
            "`zero`",
        ),
        (vec![&arm, "--frame", "tool", "--target", "0.1,0.2"], "got 2"),
        (
            vec![&arm, "--frame", "tool", "--target", "0.1,0.2,0.3,0,0,1"],
            "got 6",
        ),
        (
            vec![&arm, "--frame", "tool", "--target", "0.1,0.2,0.3,0,0,0,0"],
            "zero norm",
        ),
        (
            vec![&arm, "--frame", "tool", "--target", "0,0,0", "--q0", "0,0"],
            "expected 7",
        ),
        (
            vec![
                &arm,
                "--frame",
                "tool",
                "--target",
                "0,0,0",
                "--q0",
                "0,0,0,0,0,0,0",
            ],
            "joint4",
        ),
        (
            vec![&arm, "--frame", "tool", "--target", "0,0,0", "--base", "omni"],
            "`omni`",
        ),
        (
            vec![&arm, "--frame", "tool", "--target", "0,0,0", "--max-steps", "-3"],
            "--max-steps",
        ),
        (
            vec![&arm, "--frame", "tool", "--target", "0,0,0", "--speed", "2"],
            "--speed",
        ),
        (vec![&arm, "--frame", "tool"], "--target"),
        (vec![&arm, "--target", "0,0,0"], "--frame"),
    ];
    for (args, needle) in cases {
        let run = reach(&args);
        assert!(!run.ok, "{args:?} succeeded: {}", run.stdout);
        assert!(run.stdout.is_empty(), "{args:?}: {}", run.stdout);
        assert_eq!(run.stderr.lines().count(), 1, "{args:?}: {}", run.stderr);
        assert!(
            run.stderr.contains(needle),
            "{args:?}: {} lacks {needle}",
            run.stderr
        );
    }
    std::fs::remove_file(bad_urdf).unwrap();
}

#[test]
fn a_closed_stdout_is_a_one_line_error_not_a_panic() {
    use std::process::Stdio;
    let path = fixture("arm7").path();
    // An unreachable target keeps it busy for all its steps, long after the
    // reading end is closed here.
    let mut child = Command::new(example("reach"))
        .args([
            &path,
            "--frame",
            "tool",
            "--target",
            "2,0,0.5",
            "--max-steps",
            "3000",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success());
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("cannot write") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn reach_writes_a_replay_of_a_robot_that_is_not_the_yumi() {
    let f = fixture("torso_two_arms_head");
    let dir = std::env::temp_dir().join(format!("reach-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("torso.html");
    let model = Model::from_urdf_str(f.urdf, Base::Planar { height: 0.0 }).unwrap();
    let mut q = model.neutral();
    q[..4].copy_from_slice(&[0.1, 0.2, 0.3, -0.3]);
    q[12..].copy_from_slice(&[0.3, -0.2, 0.4]);
    let target = pose_at(&f, Base::Planar { height: 0.0 }, "l_tool", &q);
    let v = run_ok(
        &f,
        "planar",
        "l_tool",
        &target,
        &["--replay", file.to_str().unwrap()],
    );
    assert_converged(&v, &target, true);
    let html = std::fs::read_to_string(&file).unwrap();
    assert!(html.contains("<canvas") || html.contains("canvas"), "not a page");
    for needle in [
        "src=\"http",
        "href=\"http",
        "import \"http",
        "from \"http",
        "src='http",
        "href='http",
    ] {
        assert!(!html.contains(needle), "network reference {needle}");
    }
    let svg = std::fs::read_to_string(file.with_extension("svg")).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..svg.len().min(80)]
    );
    // A file that cannot be written is one line of error, not a panic.
    let bad = reach(&[
        &f.path(),
        "--frame",
        "l_tool",
        "--target",
        "0.5,0.3,1.0",
        "--base",
        "planar",
        "--replay",
        "/nonexistent-dir/x.html",
    ]);
    assert!(!bad.ok);
    assert_eq!(bad.stderr.trim().lines().count(), 1, "{}", bad.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}
