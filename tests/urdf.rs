//! Reading chains from URDF: structure, known answers, properties, errors.

mod common;

use common::{BRANCHING, SKEWED};
use proptest::prelude::*;
use taskstack::Error;
use taskstack::kinematics::{Base, Jacobian, JointKind, KinematicChain, Model, UrdfChain};
use taskstack::robots::yumi_ridgeback::{self, BODY, URDF};
use taskstack::spatial::{Mat3, Pose, Vec3};

fn assert_close(a: Vec3, b: Vec3, tol: f64) {
    assert!((a - b).norm() <= tol, "{a:?} vs {b:?}");
}

#[test]
fn yumi_zero_configuration_matches_the_known_answer() {
    let model = yumi_ridgeback::model().unwrap();
    let cfg = model.configure(&[0.0; 17]).unwrap();
    let body = model.frame(BODY).unwrap();
    for (link, expect) in [
        ("yumi_link_7_r", Vec3::new(0.5645, 0.0015, 0.4184)),
        ("yumi_link_7_l", Vec3::new(0.5646, -0.0006, 0.4174)),
    ] {
        let body_from_link =
            cfg.base_from(body).unwrap().inverse() * cfg.base_from(model.frame(link).unwrap()).unwrap();
        assert_close(body_from_link.translation, expect, 1e-4);
        // The tool frame sits 0.1212 m along link 7's z axis, with its axes.
        let tcp = model.frame(&link.replace("link_7", "tcp")).unwrap();
        let link_from_tcp =
            cfg.world_from(model.frame(link).unwrap()).unwrap().inverse() * cfg.world_from(tcp).unwrap();
        assert_close(link_from_tcp.translation, Vec3::new(0.0, 0.0, 0.1212), 1e-12);
        assert_close(link_from_tcp.rotation * Vec3::X, Vec3::X, 1e-12);
    }
    // base_link is 0.026 m above the floor; yumi_body 0.53 m above base_link.
    assert_close(
        cfg.world_from(body).unwrap().translation,
        Vec3::new(0.26, 0.0, 0.556),
        1e-12,
    );
    let rear = cfg.base_from(model.frame("lidar_rear").unwrap()).unwrap();
    assert_close(rear.translation, Vec3::new(-0.3932, 0.0, 0.233), 1e-12);
    assert_close(rear.rotation * Vec3::X, -Vec3::X, 1e-12);
}

#[test]
#[allow(clippy::approx_constant)] // 3.1416 rad/s is the URDF's speed limit, not π
fn yumi_arm_joints_follow_the_serial_order_with_the_sheets_limits() {
    let chain = UrdfChain::from_str(URDF, Some(BODY), "yumi_tcp_r").unwrap();
    let order = ["1", "2", "7", "3", "4", "5", "6"].map(|k| format!("yumi_joint_{k}_r"));
    assert_eq!(chain.joint_names(), order);
    let l = chain.joint_limits();
    assert_eq!(
        (l[1].lower, l[1].upper, l[1].velocity),
        (-2.504547, 0.759218, 3.1416)
    );
    assert_eq!(l[6].velocity, 6.9813);
    // The gripper base hangs off link 7 and is addressable; the fingers,
    // behind prismatic joints off the chain, are not.
    assert!(chain.link_id("gripper_r_base").is_ok());
    assert!(matches!(
        chain.link_id("gripper_r_finger_l"),
        Err(Error::UnknownFrame { .. })
    ));
}

#[test]
fn branching_tree_gives_the_chain_and_its_fixed_attachments() {
    let chain = UrdfChain::from_str(BRANCHING, None, "l_hand").unwrap();
    assert_eq!(chain.root_name(), "torso");
    assert_eq!(chain.joint_names(), ["l_shoulder", "l_elbow", "l_wrist"]);
    assert_eq!(
        chain.joint_kinds(),
        [JointKind::Revolute, JointKind::Revolute, JointKind::Prismatic]
    );
    let names = chain.link_names();
    for l in ["torso", "l_upper", "l_fore", "l_hand", "camera", "l_sensor"] {
        assert!(names.contains(&l), "{l} missing from {names:?}");
    }
    for l in ["r_upper", "l_finger_a", "l_finger_b"] {
        assert!(!names.contains(&l), "{l} should be off the chain");
    }
    let sensor = chain.link_id("l_sensor").unwrap();
    assert_eq!(chain.moving_joint_count(sensor).unwrap(), 2);
    assert_eq!(
        chain
            .moving_joint_count(chain.link_id("camera").unwrap())
            .unwrap(),
        0
    );
    let camera = chain
        .link_pose(&[0.3, -0.2, 0.05], chain.link_id("camera").unwrap())
        .unwrap();
    assert_close(camera.translation, Vec3::new(0.1, 0.0, 0.5), 1e-12);
    // A continuous joint on the other branch.
    let right = UrdfChain::from_str(BRANCHING, Some("r_upper"), "r_fore").unwrap();
    assert_eq!(right.dof(), 1);
    assert!(right.joint_limits()[0].lower.is_infinite() && right.joint_limits()[0].upper.is_infinite());
}

#[test]
fn a_model_of_a_branching_tree_orders_its_variables_depth_first() {
    let model = Model::from_urdf_str(BRANCHING, Base::Planar { height: 0.1 }).unwrap();
    assert_eq!(
        model.joint_names(),
        [
            "l_shoulder",
            "l_elbow",
            "l_wrist",
            "l_finger_a_joint",
            "r_shoulder",
            "r_elbow",
            "base_x",
            "base_y",
            "base_yaw"
        ]
    );
    assert_eq!((model.nq(), model.nv(), model.base_columns()), (9, 9, 6..9));
    // The mimic finger is no variable but a frame, moved by its leader.
    let mimics: Vec<_> = model.mimic_joints().collect();
    assert_eq!(mimics, [("l_finger_b_joint", 3, 1.0, 0.0)]);
    let names = model.frame_names();
    for l in ["torso", "camera", "l_sensor", "l_finger_b", "r_fore"] {
        assert!(names.contains(&l), "{l} missing from {names:?}");
    }
    let q = [0.1, 0.2, 0.03, 0.01, -0.4, 0.5, 1.0, 2.0, 0.7];
    let cfg = model.configure(&q).unwrap();
    let camera = cfg.world_from(model.frame("camera").unwrap()).unwrap();
    let expect = Pose::planar(1.0, 2.0, 0.7, 0.1) * Pose::from_xyz_rpy([0.1, 0.0, 0.5], [0.0, 0.4, 0.0]);
    assert_close(camera.translation, expect.translation, 1e-12);
    assert_eq!(
        model.moving_columns(model.frame("r_fore").unwrap()).unwrap(),
        [4, 5]
    );
    assert_eq!(
        model.moving_columns(model.frame("l_finger_b").unwrap()).unwrap(),
        [0, 1, 2, 3]
    );
    assert!(
        model
            .moving_columns(model.frame("camera").unwrap())
            .unwrap()
            .is_empty()
    );
    // The mimic finger moves opposite its leader (its axis is −y).
    let a = cfg.base_from(model.frame("l_finger_a").unwrap()).unwrap();
    let b = cfg.base_from(model.frame("l_finger_b").unwrap()).unwrap();
    let hand = cfg.base_from(model.frame("l_hand").unwrap()).unwrap();
    let (la, lb) = (
        hand.inverse().transform_point(a.translation),
        hand.inverse().transform_point(b.translation),
    );
    assert_close(la, Vec3::new(0.05, 0.02, 0.0), 1e-12);
    assert_close(lb, Vec3::new(0.05, -0.02, 0.0), 1e-12);
}

#[test]
fn axes_are_normalised_and_missing_speed_limits_are_unlimited() {
    let chain = UrdfChain::from_str(SKEWED, None, "slider").unwrap();
    // Axis "1 2 -0.5": a slide of 0.3 m moves 0.3 m, whatever the axis norm.
    let p0 = chain.link_pose(&[0.0], chain.tip()).unwrap().translation;
    let p1 = chain.link_pose(&[0.3], chain.tip()).unwrap().translation;
    assert!(((p1 - p0).norm() - 0.3).abs() < 1e-12);
    let spin = UrdfChain::from_str(SKEWED, None, "spinner").unwrap();
    assert_eq!(spin.joint_limits()[1].velocity, f64::INFINITY);
    assert_eq!(spin.joint_limits()[0].velocity, 0.5);
}

#[test]
fn chains_read_from_a_file_match_chains_read_from_text() {
    let path = std::env::temp_dir().join(format!("taskstack-urdf-test-{}.urdf", std::process::id()));
    std::fs::write(&path, SKEWED).unwrap();
    let from_file = UrdfChain::from_file(&path, None, "tool");
    std::fs::remove_file(&path).unwrap();
    let from_file = from_file.unwrap();
    let from_text = UrdfChain::from_str(SKEWED, None, "tool").unwrap();
    let q = [0.1, 2.0, -0.3, 0.7];
    assert_eq!(
        from_file.link_pose(&q, from_file.tip()).unwrap(),
        from_text.link_pose(&q, from_text.tip()).unwrap()
    );
    let missing = UrdfChain::from_file("/nonexistent/robot.urdf", None, "tool");
    assert!(matches!(missing, Err(Error::Io { .. })), "{missing:?}");
}

// ---- errors ----------------------------------------------------------------

fn err(urdf: &str, root: Option<&str>, tip: &str) -> Error {
    UrdfChain::from_str(urdf, root, tip).expect_err("expected an error")
}

#[test]
fn unknown_links_list_similar_names() {
    let e = err(URDF, Some(BODY), "yumi_link_7");
    let Error::UnknownFrame { available, .. } = &e else {
        panic!("{e:?}")
    };
    assert!(available.starts_with("yumi_link_7_"), "{available}");
    assert!(matches!(
        err(URDF, Some("yumi_bdy"), "yumi_tcp_r"),
        Error::UnknownFrame { .. }
    ));
}

#[test]
fn a_tip_not_below_the_root_is_refused() {
    let e = err(URDF, Some("yumi_link_3_r"), "yumi_tcp_l");
    assert!(
        matches!(&e, Error::InvalidParameter { name, .. } if name == "tip"),
        "{e:?}"
    );
    assert!(e.to_string().contains("not below"), "{e}");
    // Upwards is not below either.
    assert!(matches!(
        err(URDF, Some("yumi_tcp_r"), BODY),
        Error::InvalidParameter { .. }
    ));
}

#[test]
fn malformed_xml_and_other_xml_are_refused() {
    assert!(matches!(
        err("<robot name='x'><link name='a'>", None, "a"),
        Error::Urdf(_)
    ));
    assert!(matches!(err("not xml at all", None, "a"), Error::Urdf(_)));
    let e = err("<html><body><p>hello</p></body></html>", None, "a");
    assert!(e.to_string().contains("not a URDF"), "{e:?}");
}

/// The reader's terse messages get what they lack: an empty text says so,
/// text without XML asks whether it is a URDF, a number that does not
/// read names its attribute and line, and a file's errors name the file.
#[test]
fn unreadable_urdf_errors_say_what_and_where() {
    for (text, says) in [("", "empty"), ("  \n ", "empty"), ("hello", "is it a URDF")] {
        let e = Model::from_urdf_str(text, Base::FIXED).unwrap_err();
        assert!(
            matches!(e, Error::Urdf(_)) && e.to_string().contains(says),
            "{text:?}: {e}"
        );
    }
    let bad = URDF.replacen("lower=\"", "lower=\"abc", 1);
    let line = bad.lines().position(|l| l.contains("lower=\"abc")).unwrap() + 1;
    let e = Model::from_urdf_str(&bad, Base::FIXED).unwrap_err();
    println!("{e}");
    assert!(
        e.to_string().contains("lower=") && e.to_string().contains(&format!("line {line}")),
        "{e}"
    );
    let path = std::env::temp_dir().join(format!("taskstack-bad-{}.urdf", std::process::id()));
    std::fs::write(&path, &bad).unwrap();
    let e = Model::from_urdf_file(&path, Base::FIXED).unwrap_err();
    let _ = std::fs::remove_file(&path);
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
}

/// A document whose root element is not `<robot>` (an SDF, say) is named
/// as such; a byte-order mark, a declaration, comments and a doctype
/// before `<robot>` are passed over.
#[test]
fn a_root_element_other_than_robot_is_named() {
    let sdf = "<?xml version='1.0'?>\n<!-- a world -->\n<sdf version='1.6'><model name='m'><link name='a'/></model></sdf>";
    for prefix in ["", "\u{feff}", "<!-- a > <robot> -->"] {
        let text = format!("{prefix}{}", sdf.replacen("<?xml version='1.0'?>", "", 1));
        let e = Model::from_urdf_str(&text, Base::FIXED).unwrap_err();
        assert!(
            matches!(e, Error::Urdf(_)) && e.to_string().contains("`<sdf>`"),
            "{prefix:?}: {e}"
        );
    }
    let robot = "<robot name='r'><link name='a'/><link name='b'/>\
        <joint name='j' type='continuous'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>";
    for prefix in [
        "",
        "\u{feff}",
        "<?xml version=\"1.0\"?>\n<!-- <sdf> -->\n<!DOCTYPE robot>\n  ",
    ] {
        let model = Model::from_urdf_str(&format!("{prefix}{robot}"), Base::FIXED);
        assert_eq!(model.map(|m| m.nq()).ok(), Some(1), "{prefix:?}");
    }
}

#[test]
fn visual_textures_are_passed_over_and_a_missing_attribute_is_named() {
    // A material with a texture without a file (iCub's), one with a file,
    // and one written out with a closing tag; `<textures>` is another name.
    let urdf = |material: &str| {
        format!(
            r#"<robot name="t"><link name="a"><visual><geometry><box size="1 1 1"/></geometry>{material}</visual></link>
            <link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    for material in [
        r#"<material name="m"><texture/></material>"#,
        r#"<material name="m"><texture filename="skin.png"/><color rgba="1 0 0 1"/></material>"#,
        r#"<material name="m"><texture filename="skin.png"></texture></material>"#,
        r#"<material name="m"><texture
            /></material>"#,
        // A `>` inside an attribute, a closing tag with a space, and a
        // comment that mentions a texture: the link after it stays.
        r#"<material name="m"><texture filename="a>b.png"></texture ></material>"#,
        r#"<!-- <texture> --><material name="m"><texture filename="x.png"></texture></material>"#,
    ] {
        let model =
            Model::from_urdf_str(&urdf(material), Base::FIXED).unwrap_or_else(|e| panic!("{material}: {e}"));
        assert_eq!(model.nv(), 1);
        assert!(
            UrdfChain::from_str(&urdf(material), None, "b").is_ok(),
            "{material}"
        );
    }
    // A joint without its `type`: the attribute and the joint are named.
    let e = Model::from_urdf_str(
        r#"<robot name="t"><link name="a"/><link name="b"/><joint name="j"><parent link="a"/><child link="b"/></joint></robot>"#,
        Base::FIXED,
    )
    .unwrap_err();
    println!("{e}");
    assert!(
        matches!(e, Error::Urdf(_)) && e.to_string().contains("joint `j`: no `type` attribute"),
        "{e}"
    );
}

/// A misspelt name the model would read is refused, naming the line, the
/// joint or link, the name and the one it is close to: read as written,
/// the joint would silently get the range [−1, 0] (before URDF 1.2 a
/// missing `upper` is 0), or an identity origin. Unknown names far from any (extensions) pass.
#[test]
fn a_misspelt_name_is_refused_and_an_extension_is_not() {
    let joint = |body: &str| {
        format!(
            "<robot name=\"t\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"elbow\" type=\"revolute\">\n\
             <parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>\n{body}\n</joint>\n</robot>"
        )
    };
    let cases = [
        (
            r#"<limit lower="-1" uper="1" effort="1" velocity="1"/>"#,
            "line 6, joint `elbow`",
            "`uper`",
            "`upper`",
        ),
        (
            r#"<limit lower="-1" upper="1" effort="1" velocty="1"/>"#,
            "line 6, joint `elbow`",
            "`velocty`",
            "`velocity`",
        ),
        (
            r#"<orgin xyz="0 0 1"/>"#,
            "line 6, joint `elbow`",
            "`<orgin>`",
            "`<origin>`",
        ),
        (
            r#"<mimic joint="x" multipler="2"/>"#,
            "line 6, joint `elbow`",
            "`multipler`",
            "`multiplier`",
        ),
    ];
    for (body, place, bad, meant) in cases {
        let text = joint(body);
        for e in [
            Model::from_urdf_str(&text, Base::FIXED).map(|_| ()).unwrap_err(),
            UrdfChain::from_str(&text, None, "b").map(|_| ()).unwrap_err(),
        ] {
            let m = e.to_string();
            assert!(matches!(e, Error::Urdf(_)), "{body}: {m}");
            assert!(
                m.contains(place) && m.contains(bad) && m.contains(meant),
                "{body}: {m}"
            );
        }
    }
    let link = r#"<robot name="t"><link name="arm"><inertial><mass value="1"/><origin xyz="0 0 1" ryp="0 0 0"/>
        <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"#;
    let m = Model::from_urdf_str(link, Base::FIXED).unwrap_err().to_string();
    assert!(
        m.contains("link `arm`") && m.contains("`ryp`") && m.contains("`rpy`"),
        "{m}"
    );
    // Extensions (attributes other readers define) and the
    // visuals, which the model does not read, are left alone.
    let extended = joint(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1" current="3" gear_velocity="2" torque_constant="0.1"/>
        <calibration rising="0.1" reference_position="0"/><dynamics damping="0.1" mu_viscous="0.2"/>"#,
    );
    let model = Model::from_urdf_str(&extended, Base::FIXED).expect("extensions are read past");
    assert_eq!(model.joint_limits()[0].upper, 1.0);
}

fn one_joint(joint_type: &str, extra: &str) -> String {
    format!(
        r#"<robot name="one"><link name="a"/><link name="b"/>
        <joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/>{extra}</joint></robot>"#
    )
}

#[test]
fn bad_joints_on_the_chain_are_refused() {
    let limit = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let lower_above_upper = one_joint(
        "revolute",
        r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
    );
    let e = err(&lower_above_upper, None, "b");
    assert!(
        matches!(e, Error::InvalidUrdf { .. }) && e.to_string().contains("above upper"),
        "{e:?}"
    );
    let v12 = lower_above_upper.replace("<robot name=\"one\">", "<robot name=\"one\" version=\"1.2\">");
    assert!(matches!(err(&v12, None, "b"), Error::Urdf(_)));
    let zero_axis = one_joint("revolute", &format!(r#"<axis xyz="0 0 0"/>{limit}"#));
    assert!(err(&zero_axis, None, "b").to_string().contains("zero axis"));
    let nan_origin = one_joint("revolute", &format!(r#"<origin xyz="0 NaN 0"/>{limit}"#));
    assert!(matches!(err(&nan_origin, None, "b"), Error::NonFinite { .. }));
    let nan_axis = one_joint("revolute", &format!(r#"<axis xyz="0 nan 1"/>{limit}"#));
    assert!(matches!(err(&nan_axis, None, "b"), Error::NonFinite { .. }));
    let nan_limit = one_joint(
        "revolute",
        r#"<limit lower="nan" upper="1" effort="1" velocity="1"/>"#,
    );
    assert!(matches!(err(&nan_limit, None, "b"), Error::NonFinite { .. }));
    for kind in ["floating", "planar"] {
        let e = err(&one_joint(kind, ""), None, "b");
        assert!(e.to_string().contains("only revolute"), "{kind}: {e}");
    }
    // The fixture's mimic finger is fine off the chain but not on it.
    assert!(UrdfChain::from_str(BRANCHING, None, "l_hand").is_ok());
    let e = err(BRANCHING, None, "l_finger_b");
    assert!(e.to_string().contains("mimic"), "{e}");
}

#[test]
fn wrong_joint_vectors_and_buffers_are_refused() {
    let chain = UrdfChain::from_str(SKEWED, None, "tool").unwrap();
    let mut jac = Jacobian::zeros(4);
    let tip = chain.tip();
    assert!(matches!(
        chain.link_pose(&[0.0; 3], tip),
        Err(Error::DimensionMismatch {
            expected: 4,
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        chain.link_pose(&[0.0, f64::NAN, 0.0, 0.0], tip),
        Err(Error::NonFinite { .. })
    ));
    assert!(
        chain
            .point_jacobian(&[0.0; 5], tip, Vec3::ZERO, &mut jac)
            .is_err()
    );
    assert!(
        chain
            .point_jacobian(&[0.0; 4], tip, Vec3::new(f64::NAN, 0.0, 0.0), &mut jac)
            .is_err()
    );
    assert!(
        chain
            .point_jacobian(&[0.0; 4], tip, Vec3::ZERO, &mut Jacobian::zeros(3))
            .is_err()
    );
    let model = yumi_ridgeback::model().unwrap();
    assert!(matches!(
        model.configure(&[0.0; 16]),
        Err(Error::DimensionMismatch { expected: 17, .. })
    ));
    let mut q = [0.0; 17];
    q[15] = f64::INFINITY;
    assert!(matches!(model.configure(&q), Err(Error::NonFinite { .. })));
    let e = model.frame("yumi_tcp").unwrap_err();
    assert!(e.to_string().contains("yumi_tcp_l"), "{e}");
}

// ---- properties over random chains ----------------------------------------

/// One random joint: type (0 fixed, 1 revolute, 2 continuous, 3 prismatic),
/// origin xyz, rpy, axis.
type JointSpec = (u8, [f64; 3], [f64; 3], [f64; 3]);

fn joint_spec() -> impl Strategy<Value = JointSpec> {
    let v = |r: f64| [-r..r, -r..r, -r..r];
    (0u8..4, v(0.4), v(3.0), v(1.0)).prop_filter("axis must not vanish", |(_, _, _, a)| {
        Vec3::from_array(*a).norm() > 0.1
    })
}

fn chain_text(joints: &[JointSpec]) -> String {
    let mut s = String::from(r#"<robot name="random"><link name="l0"/>"#);
    for (i, (kind, xyz, rpy, axis)) in joints.iter().enumerate() {
        let kind = ["fixed", "revolute", "continuous", "prismatic"][*kind as usize];
        let f = |a: &[f64; 3]| format!("{:e} {:e} {:e}", a[0], a[1], a[2]);
        s += &format!(
            r#"<link name="l{n}"/><joint name="j{n}" type="{kind}"><parent link="l{i}"/><child link="l{n}"/>
            <origin xyz="{}" rpy="{}"/><axis xyz="{}"/><limit lower="-4" upper="4" effort="1" velocity="1"/></joint>"#,
            f(xyz),
            f(rpy),
            f(axis),
            n = i + 1,
        );
    }
    s + "</robot>"
}

/// The pose of the last link composed joint by joint, independently of the
/// crate's chain code.
fn composed(joints: &[JointSpec], q: &[f64]) -> Pose {
    let mut pose = Pose::IDENTITY;
    let mut k = 0;
    for (kind, xyz, rpy, axis) in joints {
        pose = pose * Pose::from_xyz_rpy(*xyz, *rpy);
        let a = Vec3::from_array(*axis).try_normalize().unwrap();
        match kind {
            1 | 2 => pose = pose * Pose::new(Mat3::from_axis_angle(a, q[k]), Vec3::ZERO),
            3 => pose = pose * Pose::from_translation(a * q[k]),
            _ => continue,
        }
        k += 1;
    }
    pose
}

proptest! {
    // A fixed seed, so that a run is repeatable; other seeds are tried
    // by raising the cases or changing the seed.
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x0dd_5eed),
        ..ProptestConfig::default()
    })]

    #[test]
    fn composing_joint_poses_gives_the_tip_pose(
        joints in prop::collection::vec(joint_spec(), 1..8),
        q_raw in prop::collection::vec(-3.0..3.0f64, 8),
    ) {
        let chain = UrdfChain::from_str(&chain_text(&joints), None, &format!("l{}", joints.len())).unwrap();
        let q = &q_raw[..chain.dof()];
        let tip = chain.link_pose(q, chain.tip()).unwrap();
        let expect = composed(&joints, q);
        prop_assert!((tip.translation - expect.translation).norm() < 1e-12);
        for c in 0..3 {
            prop_assert!((tip.rotation.col(c) - expect.rotation.col(c)).norm() < 1e-12);
        }
        // Composing the chain's own per-joint transforms agrees as well.
        let mut link = Some(chain.tip());
        let mut pose = Pose::IDENTITY;
        while let Some(l) = link {
            pose = chain.parent_from_link(q, l).unwrap() * pose;
            link = chain.parent(l).unwrap();
        }
        prop_assert!((pose.translation - tip.translation).norm() < 1e-12);
    }

    #[test]
    fn a_point_jacobian_is_the_origin_jacobian_moved_by_the_lever_arm(
        joints in prop::collection::vec(joint_spec(), 1..8),
        q_raw in prop::collection::vec(-3.0..3.0f64, 8),
        point in [-0.5..0.5f64, -0.5..0.5f64, -0.5..0.5f64],
    ) {
        let chain = UrdfChain::from_str(&chain_text(&joints), None, &format!("l{}", joints.len())).unwrap();
        let q = &q_raw[..chain.dof()];
        let (mut jo, mut jp) = (Jacobian::zeros(chain.dof()), Jacobian::zeros(chain.dof()));
        let point = Vec3::from_array(point);
        chain.point_jacobian(q, chain.tip(), Vec3::ZERO, &mut jo).unwrap();
        chain.point_jacobian(q, chain.tip(), point, &mut jp).unwrap();
        let pose = chain.link_pose(q, chain.tip()).unwrap();
        let lever = pose.transform_vector(point);
        for j in 0..chain.dof() {
            let w = jo.angular(j);
            prop_assert!((jp.linear(j) - (jo.linear(j) + w.cross(lever))).norm() < 1e-12);
            prop_assert!((jp.angular(j) - w).norm() < 1e-15);
        }
    }
}
