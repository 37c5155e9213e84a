//! The committed fixture robots read as the URDF says (variables, limits,
//! mimic joints, frames, inertials, collision shapes), and bad URDFs are
//! refused with errors that name what is wrong.

mod fixtures;

use fixtures::{ALL, ARM7, DIFF, FLOATING, MIMIC, TORSO};
use taskstack::Error;
use taskstack::kinematics::{Base, Model, Primitive};

fn names(model: &Model) -> Vec<&str> {
    model.joint_names().iter().map(String::as_str).collect()
}

#[test]
fn the_seven_dof_arm_has_its_joints_masses_and_shapes() {
    let model = Model::from_urdf_str(ARM7, Base::FIXED).unwrap();
    assert_eq!((model.nq(), model.nv()), (7, 7));
    assert_eq!(
        names(&model),
        [
            "joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"
        ]
    );
    let limits = model.joint_limits();
    assert_eq!((limits[3].lower, limits[3].upper), (-3.0718, -0.0698));
    assert_eq!(limits[6].velocity, 2.61);
    // Every link is a frame, the fixed hand and tool included.
    assert_eq!(model.frames().len(), 10);
    let tool = model.frame("tool").unwrap();
    assert_eq!(model.moving_columns(tool).unwrap(), (0..7).collect::<Vec<_>>());
    let mut total = 0.0;
    for f in model.frames() {
        let (mass, _) = model.inertial(f).unwrap();
        assert!(mass > 0.0, "{}", model.frame_name(f).unwrap());
        total += mass;
    }
    assert!((model.total_mass() - total).abs() < 1e-12);
    assert!((total - 18.74).abs() < 1e-9, "{total}");
    let link2 = model.frame("link2").unwrap();
    assert!(matches!(
        model.collision(link2).unwrap(),
        [(_, Primitive::Capsule { radius, length })] if *radius == 0.06 && *length == 0.14
    ));
    let link5 = model.frame("link5").unwrap();
    let [(pose, Primitive::Box { half_extents })] = model.collision(link5).unwrap() else {
        panic!("link5 has one box");
    };
    assert!((half_extents.z - 0.13).abs() < 1e-15 && (pose.translation.z + 0.14).abs() < 1e-15);
    assert!(model.collision(tool).unwrap().is_empty());
}

#[test]
fn the_torso_is_shared_by_both_arms_and_the_head() {
    let model = Model::from_urdf_str(TORSO, Base::Planar { height: 0.0 }).unwrap();
    let joints = [
        "torso_lift_joint",
        "torso_yaw_joint",
        "l_shoulder_pan_joint",
        "l_shoulder_lift_joint",
        "l_upper_arm_roll_joint",
        "l_elbow_joint",
        "r_shoulder_pan_joint",
        "r_shoulder_lift_joint",
        "r_upper_arm_roll_joint",
        "r_elbow_joint",
        "head_pan_joint",
        "head_tilt_joint",
        "base_x",
        "base_y",
        "base_yaw",
    ];
    assert_eq!(names(&model), joints);
    assert_eq!((model.nq(), model.nv()), (15, 15));
    let columns = |f: &str| model.moving_columns(model.frame(f).unwrap()).unwrap();
    assert_eq!(columns("l_tool"), [0, 1, 2, 3, 4, 5]);
    assert_eq!(columns("r_tool"), [0, 1, 6, 7, 8, 9]);
    assert_eq!(columns("head_camera"), [0, 1, 10, 11]);
    assert!(columns("base_link").is_empty());
    let lift = model.joint_limits()[0];
    assert_eq!((lift.lower, lift.upper, lift.velocity), (0.0, 0.35, 0.07));
    // The base's variables are unbounded until the limits are given in code.
    assert!(
        model.joint_limits()[12..]
            .iter()
            .all(|l| l.lower == f64::NEG_INFINITY)
    );
    assert!((model.total_mass() - 51.4).abs() < 1e-9, "{}", model.total_mass());
}

#[test]
fn mimic_joints_are_no_variables_and_narrow_their_leader() {
    let model = Model::from_urdf_str(MIMIC, Base::FIXED).unwrap();
    assert_eq!(model.nq(), 7);
    assert_eq!(names(&model)[6], "finger_left_joint");
    let mimics: Vec<_> = model.mimic_joints().collect();
    assert_eq!(
        mimics,
        [
            ("fingertip_left_joint", 6, 5.0, 0.1),
            ("finger_right_joint", 6, -1.0, 0.0)
        ]
    );
    // The leader's own range is [0, 0.04] at 0.2 m/s; the right finger
    // (−q in [−0.035, 0], 0.1 m/s) narrows it to [0, 0.035] at 0.1 m/s;
    // the fingertip (5q + 0.1 in [0.1, 0.4]) allows [0, 0.06].
    let leader = model.joint_limits()[6];
    assert_eq!((leader.lower, leader.upper, leader.velocity), (0.0, 0.035, 0.1));
    let err = model.joint("finger_right_joint").unwrap_err().to_string();
    assert!(err.contains("mimic"), "{err}");
}

#[test]
fn the_differential_drive_keeps_its_wheels_as_continuous_variables() {
    let model = Model::from_urdf_str(DIFF, Base::DifferentialDrive { height: 0.0 }).unwrap();
    assert_eq!(
        names(&model),
        [
            "wheel_left_joint",
            "wheel_right_joint",
            "caster_swivel_joint",
            "caster_wheel_joint",
            "arm_joint1",
            "arm_joint2",
            "arm_joint3",
            "base_x",
            "base_y",
            "base_yaw"
        ]
    );
    let limits = model.joint_limits();
    for i in 0..4 {
        assert!(model.wraps(i), "{i}");
        assert_eq!(
            (limits[i].lower, limits[i].upper),
            (f64::NEG_INFINITY, f64::INFINITY)
        );
    }
    assert_eq!(limits[0].velocity, 10.0);
    // A URDF velocity of 0 is unlimited.
    assert_eq!(limits[2].velocity, f64::INFINITY);
    assert!(!model.wraps(4) && model.wraps(9));
    // The root link has no inertial: mass 0.
    assert_eq!(model.inertial(model.base_frame()).unwrap().0, 0.0);
    assert_eq!(model.frame_name(model.base_frame()).unwrap(), "base_footprint");
}

#[test]
fn the_floating_trunk_ends_q_with_a_quaternion() {
    let model = Model::from_urdf_str(FLOATING, Base::Floating).unwrap();
    assert_eq!((model.nq(), model.nv()), (15, 14));
    // Depth first in document order: the chest's fixed joint comes first,
    // so the arm precedes the legs.
    assert_eq!(
        &names(&model)[..8],
        [
            "shoulder_pitch",
            "elbow_pitch",
            "l_hip_yaw",
            "l_hip_pitch",
            "l_knee",
            "r_hip_yaw",
            "r_hip_pitch",
            "r_knee"
        ]
    );
    assert_eq!(
        &names(&model)[8..],
        [
            "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"
        ]
    );
    assert_eq!(
        &model.velocity_names()[8..],
        ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]
    );
    assert_eq!(model.base_columns(), 8..14);
}

#[test]
fn every_fixture_reads_on_every_base() {
    for f in ALL {
        for base in [
            Base::FIXED,
            Base::Planar { height: 0.1 },
            Base::DifferentialDrive { height: 0.0 },
            Base::Floating,
        ] {
            let model = Model::from_urdf_str(f.urdf, base).unwrap();
            assert_eq!(model.nq(), model.joint_count() + base.nq(), "{}", f.name);
            assert_eq!(model.nv(), model.joint_count() + base.nv(), "{}", f.name);
            assert_eq!(model.frame_names().len(), model.frames().len());
            for tip in f.tips {
                model.frame(tip).unwrap();
            }
        }
    }
}

fn invalid(urdf: &str) -> String {
    match Model::from_urdf_str(urdf, Base::FIXED) {
        Err(e @ (Error::InvalidUrdf { .. } | Error::Urdf(_))) => e.to_string(),
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

const REVOLUTE: &str = r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
    )
}

#[test]
fn several_roots_are_refused_naming_them() {
    let urdf = format!(
        r#"<robot name="r"><link name="base"/><link name="arm"/><link name="stray"/><link name="loose"/>{}</robot>"#,
        joint("j", "revolute", "base", "arm", REVOLUTE)
    );
    let e = invalid(&urdf);
    assert!(e.contains("several root links") && e.contains("base"), "{e}");
    assert!(e.contains("stray") && e.contains("loose"), "{e}");
}

#[test]
fn a_floating_or_planar_joint_is_refused_naming_it() {
    for kind in ["floating", "planar"] {
        let urdf = format!(
            r#"<robot name="r"><link name="world"/><link name="trunk"/><link name="arm"/>{}{}</robot>"#,
            joint("free_flyer", kind, "world", "trunk", ""),
            joint("j", "revolute", "trunk", "arm", REVOLUTE)
        );
        let e = invalid(&urdf);
        assert!(e.contains("`free_flyer`") && e.contains(kind), "{e}");
        assert!(e.contains("base in code"), "{e}");
    }
    // A link named `world` is an ordinary link.
    let urdf = format!(
        r#"<robot name="r"><link name="world"/><link name="arm"/>{}</robot>"#,
        joint("j", "revolute", "world", "arm", REVOLUTE)
    );
    let model = Model::from_urdf_str(&urdf, Base::FIXED).unwrap();
    assert_eq!(model.frame_name(model.base_frame()).unwrap(), "world");
}

#[test]
fn a_mimic_of_an_unknown_joint_is_refused_naming_both() {
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{}{}</robot>"#,
        joint("j1", "revolute", "a", "b", REVOLUTE),
        joint(
            "j2",
            "revolute",
            "b",
            "c",
            &format!(r#"{REVOLUTE}<mimic joint="j_missing" multiplier="2"/>"#)
        )
    );
    let e = invalid(&urdf);
    assert!(e.contains("`j2`") && e.contains("`j_missing`"), "{e}");
}

#[test]
fn a_mimic_whose_limits_leave_its_leader_no_range_is_refused() {
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{}{}</robot>"#,
        joint("j1", "revolute", "a", "b", REVOLUTE),
        joint(
            "j2",
            "revolute",
            "b",
            "c",
            r#"<axis xyz="0 0 1"/><limit lower="3" upper="4" effort="1" velocity="1"/><mimic joint="j1"/>"#
        )
    );
    let e = invalid(&urdf);
    assert!(
        e.contains("`j2`") && e.contains("`j1`") && e.contains("no range"),
        "{e}"
    );
}

#[test]
fn duplicate_link_and_joint_names_are_refused_naming_them() {
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="hand"/><link name="hand"/>{}</robot>"#,
        joint("j", "revolute", "a", "hand", REVOLUTE)
    );
    let e = invalid(&urdf);
    assert!(e.contains("two links are named `hand`"), "{e}");
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{}{}</robot>"#,
        joint("j", "revolute", "a", "b", REVOLUTE),
        joint("j", "revolute", "b", "c", REVOLUTE)
    );
    let e = invalid(&urdf);
    assert!(e.contains("two joints are named `j`"), "{e}");
}

#[test]
fn a_joint_to_a_missing_link_and_a_loop_are_refused() {
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="b"/>{}</robot>"#,
        joint("j", "revolute", "a", "elbow", REVOLUTE)
    );
    let e = invalid(&urdf);
    assert!(e.contains("`j`") && e.contains("`elbow`"), "{e}");
    let urdf = format!(
        r#"<robot name="r"><link name="a"/><link name="b"/>{}{}</robot>"#,
        joint("j1", "revolute", "a", "b", REVOLUTE),
        joint("j2", "revolute", "b", "a", REVOLUTE)
    );
    let e = invalid(&urdf);
    assert!(e.contains("loop"), "{e}");
    let e = invalid("<robot name=\"r\"><link name=\"a\"></robot>");
    assert!(!e.contains('\n'), "{e}");
}
