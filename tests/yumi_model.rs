//! The example robot's model: structural pairs by the stated rule, the
//! home pose, the sensor layout.

use taskstack::constraints::classify_pairs;
use taskstack::geometry::distance;
use taskstack::robots::yumi_ridgeback::{
    self, Controller, ControllerParams, HOME_Q, home_q, robot_shapes, sensor_suite, soft_limits,
};
use taskstack::sensors::SensorKind;

#[test]
fn collision_structural_pairs_follow_the_stated_rule() {
    let model = yumi_ridgeback::model().unwrap();
    let (shapes, _) = robot_shapes(&model).unwrap();
    let (_, excluded) = classify_pairs(&model, &shapes, 600, 0.03, 0.5, 1).unwrap();
    let mut names: Vec<String> = excluded
        .iter()
        .filter(|(a, b, _)| shapes.body(*a).name != "held_object" && shapes.body(*b).name != "held_object")
        .map(|(a, b, _)| format!("{}-{}", shapes.body(*a).name, shapes.body(*b).name))
        .collect();
    names.sort();
    // The rule's list (docs/DESIGN.md#structural-pairs): within each arm 1-2, 2-3,
    // 2-4, 3-4, 4-5, 4-6, 5-6, 5-7, 5-gripper, 6-7, 6-gripper (7-gripper share a
    // frame); the two shoulders; the torso against links 1 and 2 of both arms; and
    // the torso on its pedestal; the torso and the chassis, at a fixed distance.
    let mut expect = vec![
        "torso-chassis".to_string(),
        "torso-pedestal".to_string(),
        "yumi_link_1_l-yumi_link_1_r".to_string(),
    ];
    for s in ["l", "r"] {
        for (a, b) in [
            ("1", "2"),
            ("2", "3"),
            ("2", "4"),
            ("3", "4"),
            ("4", "5"),
            ("4", "6"),
            ("5", "6"),
            ("5", "7"),
            ("6", "7"),
        ] {
            expect.push(format!("yumi_link_{a}_{s}-yumi_link_{b}_{s}"));
        }
        expect.push(format!("yumi_link_5_{s}-gripper_{s}"));
        expect.push(format!("yumi_link_6_{s}-gripper_{s}"));
        expect.push(format!("yumi_link_1_{s}-torso"));
        expect.push(format!("yumi_link_2_{s}-torso"));
    }
    expect.sort();
    assert_eq!(names, expect);
}

#[test]
fn collision_free_home_pose_keeps_every_pair_apart() {
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    let q = home_q(c.model(), [0.0; 3]);
    let limits = soft_limits(c.model());
    for (j, (v, l)) in q.iter().zip(&limits).enumerate() {
        assert!(
            *v >= l.lower && *v <= l.upper,
            "joint {j} = {v} outside [{}, {}]",
            l.lower,
            l.upper
        );
    }
    let config = c.configure(&q).unwrap().clone();
    let h = c.handles();
    let sc = c.stack_mut().get_mut(h.self_collision);
    let d = sc.pair_distances(&config).unwrap();
    let (min_pair, min) = sc
        .pairs()
        .iter()
        .zip(&d)
        .filter(|((a, b), _)| sc.shapes().body(*a).active && sc.shapes().body(*b).active)
        .map(|(p, d)| (p, d.distance))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(min >= 0.05, "closest pair {min_pair:?} at {min} m");
    // The tool points are where the documentation says.
    let (left, right) = yumi_ridgeback::home_tool_poses_in_body();
    let f = *c.frames();
    let body = config.world_from(f.body).unwrap().inverse();
    for (frame, target) in [(f.tcp_l, left), (f.tcp_r, right)] {
        let p = (body * config.world_from(frame).unwrap()).translation;
        assert!(
            (p - target.translation).norm() < 2e-3,
            "{p:?} vs {:?}",
            target.translation
        );
    }
    assert_eq!(HOME_Q.len(), 2);
}

#[test]
fn sensor_layout_has_sixteen_time_of_flight_sensors_and_two_lidars() {
    let model = yumi_ridgeback::model().unwrap();
    let suite = sensor_suite(&model).unwrap();
    let tof = suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::TimeOfFlight)
        .count();
    let lidars = suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::Lidar)
        .count();
    assert_eq!((tof, lidars, suite.beam_count()), (16, 2, 2178));
    // The front lidar's straight-ahead beam: outline 0.48 − 0.3932 m ahead, plus 0.20 m.
    let front = &suite.sensors[suite.sensor("lidar_front").unwrap()];
    let ahead = &suite.beams[front.beams.start + 540];
    assert!(
        (ahead.safety_distance - (0.48 - 0.3932 + 0.20)).abs() < 1e-9,
        "{}",
        ahead.safety_distance
    );
    // Sideways (±90°) the outline is 0.3965 m away.
    let side = &suite.beams[front.beams.start + 180];
    assert!(
        (side.safety_distance - 0.5965).abs() < 1e-9,
        "{}",
        side.safety_distance
    );
    // Every time-of-flight sensor looks outward from its own capsule: the origin
    // sits on the surface and the beam leaves along the outward normal, so 1 cm
    // behind the sensor is 1 cm inside its capsule and 1 cm ahead 1 cm outside.
    // Any other body 1 cm ahead is one the sensor sits inside and looks out
    // through: link 6's capsule, which overlaps the forearm's at the f1 sensors.
    let (shapes, _) = robot_shapes(&model).unwrap();
    let config = model.configure(&home_q(&model, [0.0; 3])).unwrap();
    let mut placed = Vec::new();
    shapes.in_world(&config, &mut placed).unwrap();
    let mut around = Vec::new();
    for s in suite
        .sensors
        .iter()
        .filter(|s| s.kind == SensorKind::TimeOfFlight)
    {
        let b = &suite.beams[s.beams.start];
        let pose = config.world_from(b.frame).unwrap();
        let at = |t: f64| pose.transform_point(b.origin + b.direction * t);
        let mut own = 0;
        for (body, p) in shapes.bodies().iter().zip(&placed) {
            let d = |t: f64| taskstack::constraints::point_distance(at(t), p);
            if body.frame == b.frame {
                // Bodies on the sensor's own frame are not seen by it; the
                // one it sits on is the one whose surface holds its origin.
                if d(0.0).abs() > 1e-9 {
                    continue;
                }
                own += 1;
                assert!(
                    (d(-0.01) + 0.01).abs() < 1e-6 && (d(0.01) - 0.01).abs() < 1e-6,
                    "{} does not look along {}'s outward normal: {} behind, {} ahead",
                    s.name,
                    body.name,
                    d(-0.01),
                    d(0.01)
                );
            } else if d(0.01) <= 0.0 {
                assert!(
                    d(0.0) < 0.0,
                    "{} looks into {} ({} m 1 cm ahead) from outside it",
                    s.name,
                    body.name,
                    d(0.01)
                );
                around.push(format!("{} in {}", s.name, body.name));
            }
        }
        assert_eq!(own, 1, "{}: on the surface of one body of its own frame", s.name);
    }
    around.sort();
    assert_eq!(around, ["f1_l in yumi_link_6_l", "f1_r in yumi_link_6_r"]);
    let _ = distance;
}
