//! The replay (`src/replay`): the page's embedded data decode (here, from
//! Rust) to what was recorded — frames, times, bodies, poses equal to the
//! forward kinematics, readings to the millimetre; the page references no
//! network address; a pick-and-place-sized run stays under 10 MiB; the map
//! is well-formed XML with its layers.

use std::collections::HashMap;

use serde_json::Value;
use taskstack::constraints::RobotShapes;
use taskstack::geometry::{Capsule, Cuboid, Shape};
use taskstack::kinematics::{Base, Model};
use taskstack::replay::{
    PointKind, READING_FAULT, READING_NOTHING, Recorder, TrackKind, link_capsules, pose_from_array,
};
use taskstack::robots::yumi_ridgeback::{Controller, ControllerParams, TCP_L, TCP_R, home_q};
use taskstack::scenarios::{PickPlaceScene, build_world};
use taskstack::sensors::{Readings, SensorSuite};
use taskstack::sim::{Person, Rng, SensorNoise, SensorSim, Walk};
use taskstack::spatial::{Pose, Vec3};

// ---- reading the page back ------------------------------------------------

/// The text between `open` and the next `</script>`.
fn script_after<'a>(page: &'a str, open: &str) -> &'a str {
    let start = page.find(open).unwrap_or_else(|| panic!("no `{open}`")) + open.len();
    let end = page[start..].find("</script>").unwrap() + start;
    &page[start..end]
}

fn meta(page: &str) -> Value {
    serde_json::from_str(script_after(
        page,
        "<script type=\"application/json\" id=\"meta\">",
    ))
    .unwrap()
}

fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let bytes: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut out = Vec::new();
    for chunk in bytes.chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let v = chunk
            .iter()
            .map(|&c| if c == b'=' { 0 } else { value(c) })
            .fold(0u32, |acc, d| (acc << 6) | d);
        out.extend_from_slice(&v.to_be_bytes()[1..4 - pad]);
    }
    out
}

/// One embedded array, decompressed and with its filter undone, as raw
/// little-endian elements of `size` bytes.
fn blob(page: &str, meta: &Value, name: &str) -> (Vec<u8>, usize) {
    let info = &meta["blobs"][name];
    let size = match info["type"].as_str().unwrap() {
        "f64" => 8,
        "f32" => 4,
        "u16" => 2,
        other => panic!("type {other}"),
    };
    let packed = base64_decode(script_after(
        page,
        &format!("<script type=\"application/octet-stream\" id=\"blob-{name}\">"),
    ));
    let bytes = miniz_oxide::inflate::decompress_to_vec_zlib(&packed).unwrap();
    assert_eq!(bytes.len() as u64, info["bytes"].as_u64().unwrap());
    let n = bytes.len() / size;
    let raw = if info["filter"] == "plain" {
        bytes
    } else {
        let mut raw = vec![0; bytes.len()];
        for k in 0..size {
            for i in 0..n {
                raw[i * size + k] = bytes[k * n + i];
            }
        }
        raw
    };
    (raw, size)
}

fn f64s(page: &str, meta: &Value, name: &str) -> Vec<f64> {
    let (raw, _) = blob(page, meta, name);
    raw.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn u16s(page: &str, meta: &Value, name: &str) -> Vec<u16> {
    let (raw, _) = blob(page, meta, name);
    let mut v: Vec<u16> = raw
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes(c.try_into().unwrap()))
        .collect();
    if meta["blobs"][name]["filter"] == "delta-planes" {
        for i in 1..v.len() {
            v[i] = v[i].wrapping_add(v[i - 1]);
        }
    }
    v
}

// ---- a small robot that is not the YuMi ---------------------------------

/// A planar-base rover with a two-joint arm: collision boxes on the chassis
/// and the upper arm, a bare forearm (drawn by `link_capsules`).
const ROVER: &str = r#"<?xml version="1.0"?>
<robot name="rover">
  <link name="chassis">
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.6 0.4 0.3"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
  </link>
  <link name="forearm"/>
  <link name="tool"/>
  <link name="lidar"/>
  <joint name="shoulder" type="revolute">
    <parent link="chassis"/><child link="upper"/><origin xyz="0.1 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="forearm"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="forearm"/><child link="tool"/><origin xyz="0.35 0 0"/>
  </joint>
  <joint name="lidar_mount" type="fixed">
    <parent link="chassis"/><child link="lidar"/><origin xyz="0.25 0 0.32"/>
  </joint>
</robot>"#;

struct Rover {
    model: Model,
    shapes: RobotShapes,
    suite: SensorSuite,
}

fn rover() -> Rover {
    let model = Model::from_urdf_str(ROVER, Base::Planar { height: 0.0 }).unwrap();
    let shapes = link_capsules(&model, &RobotShapes::from_model(&model).unwrap(), 0.03).unwrap();
    let mut suite = SensorSuite::new();
    let lidar = model.frame("lidar").unwrap();
    suite
        .add_lidar(
            "scan",
            lidar,
            Pose::IDENTITY,
            -1.5,
            0.01,
            301,
            8.0,
            0.025,
            |_, _| 0.05,
            0.3,
        )
        .unwrap();
    let tool = model.frame("tool").unwrap();
    suite
        .add_time_of_flight("tof", tool, Pose::IDENTITY, 0.5, 0.1, 0.01)
        .unwrap();
    Rover { model, shapes, suite }
}

/// The rover's q at time `t`: driving a curve, the arm waving.
fn rover_q(model: &Model, t: f64) -> Vec<f64> {
    let mut q = model.neutral();
    let names = model.joint_names();
    for (i, name) in names.iter().enumerate() {
        q[i] = match name.as_str() {
            "shoulder" => 0.8 * (0.9 * t).sin(),
            "elbow" => 1.2 * (1.3 * t).cos(),
            _ => q[i],
        };
    }
    let n = model.joint_count();
    q[n] = 0.3 * t;
    q[n + 1] = 0.5 * (0.2 * t).sin();
    q[n + 2] = 0.1 * t;
    q
}

/// Records `frames` frames of the rover at 25 fps with readings drawn from
/// `rng` (some nothing seen, some faulty); returns the recorder and the
/// readings.
fn record_rover(frames: usize) -> (Rover, Recorder, Vec<Readings>) {
    let r = rover();
    let mut rec = Recorder::new("rover");
    let mut rng = Rng::new(11);
    let mut all = Vec::new();
    let table = Shape::Cuboid(
        Cuboid::new(
            Pose::from_translation(Vec3::new(2.0, 0.0, 0.35)),
            Vec3::new(0.4, 0.6, 0.35),
        )
        .unwrap(),
    );
    for k in 0..frames {
        let t = k as f64 * 0.04;
        let config = r.model.configure(&rover_q(&r.model, t)).unwrap();
        let mut readings = Readings::empty(r.suite.beam_count());
        for (i, d) in readings.distances.iter_mut().enumerate() {
            let u = rng.uniform();
            *d = match i % 17 {
                0 => f64::INFINITY,
                1 if k % 5 == 0 => f64::NAN,
                _ => u * r.suite.beams[i].range * 0.999,
            };
        }
        rec.start_frame(t).unwrap();
        rec.robot(&config, &r.shapes).unwrap();
        rec.shape("table", TrackKind::Furniture, &table).unwrap();
        let walker = Capsule::new(
            Vec3::new(3.0 - 0.05 * k as f64, 1.0, 0.0),
            Vec3::new(3.0 - 0.05 * k as f64, 1.0, 1.7),
            0.2,
        )
        .unwrap();
        rec.shape("walker", TrackKind::Person, &Shape::Capsule(walker))
            .unwrap();
        let tool = config.world_from(r.model.frame("tool").unwrap()).unwrap();
        rec.point("tool", PointKind::Tool, tool.translation).unwrap();
        if k % 2 == 0 {
            rec.point("tool target", PointKind::Target, Vec3::new(1.0, 0.0, 0.8))
                .unwrap();
        }
        rec.label(if t < 1.0 { "start" } else { "wave" });
        rec.readings(&config, &r.suite, &r.shapes, &readings).unwrap();
        all.push(readings);
    }
    (r, rec, all)
}

// ---- tests ----------------------------------------------------------------

#[test]
fn the_page_references_no_network_address() {
    let (_, rec, _) = record_rover(30);
    let page = rec.html();
    for bad in [
        "http://", "https://", " src=", " href=", "import ", "import(", "@import", "url(",
    ] {
        assert!(!page.contains(bad), "the page contains `{bad}`");
    }
    assert!(page.contains("DecompressionStream(\"deflate\")"));
    assert!(page.starts_with("<!DOCTYPE html>"));
}

#[test]
fn poses_decode_to_the_forward_kinematics() {
    let frames = 120;
    let (r, rec, _) = record_rover(frames);
    let page = rec.html();
    let meta = meta(&page);
    assert_eq!(meta["frames"].as_u64().unwrap() as usize, frames);
    let time = f64s(&page, &meta, "time");
    assert_eq!(time, rec.times());
    let tracks: Vec<&str> = meta["tracks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    // Every body of the rover (its URDF boxes and cylinder, and a capsule
    // for the bare forearm), then the world's shapes.
    let bodies: Vec<&str> = r.shapes.bodies().iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        bodies,
        ["chassis", "upper", "forearm#link", "tool#link", "lidar#link"]
    );
    assert_eq!(tracks[..bodies.len()], bodies[..]);
    assert_eq!(&tracks[bodies.len()..], ["table", "walker"]);
    let pose = f64s(&page, &meta, "pose");
    let shown = u16s(&page, &meta, "shown");
    let mut worst: f64 = 0.0;
    for f in 0..frames {
        let config = r.model.configure(&rover_q(&r.model, time[f])).unwrap();
        for (t, body) in r.shapes.bodies().iter().enumerate() {
            assert_eq!(shown[t * frames + f], 0, "{} shown in frame {f}", body.name);
            let a: [f64; 7] = std::array::from_fn(|k| pose[(t * 7 + k) * frames + f]);
            let stored = pose_from_array(&a);
            let fk = config.world_from(body.frame).unwrap();
            worst = worst.max((stored.translation - fk.translation).norm());
            for i in 0..3 {
                worst = worst.max((stored.rotation.col(i) - fk.rotation.col(i)).norm());
            }
        }
    }
    assert!(worst < 1e-6, "largest pose difference {worst}");
    // The shapes in the page are the bodies' own.
    let upper = &meta["tracks"][1];
    assert_eq!(upper["name"], "upper");
    let c = upper["shapes"][0]["capsule"].as_array().unwrap();
    assert_eq!(c[6].as_f64().unwrap(), 0.04);
}

#[test]
fn readings_round_trip_to_the_millimetre() {
    let frames = 40;
    let (r, rec, readings) = record_rover(frames);
    let page = rec.html();
    let meta = meta(&page);
    let n = r.suite.beam_count();
    assert_eq!(meta["beams"].as_u64().unwrap() as usize, n);
    let stored = u16s(&page, &meta, "reading");
    assert_eq!(stored.len(), n * frames);
    let (mut nothing, mut faults) = (0, 0);
    for (f, frame) in readings.iter().enumerate() {
        for (i, &d) in frame.distances.iter().enumerate() {
            let s = stored[i * frames + f];
            if d.is_nan() {
                assert_eq!(s, READING_FAULT);
                faults += 1;
            } else if d >= r.suite.beams[i].range {
                assert_eq!(s, READING_NOTHING);
                nothing += 1;
            } else {
                assert!(
                    (f64::from(s) * 1e-3 - d).abs() <= 0.5e-3 + 1e-12,
                    "beam {i}: {d} stored as {s} mm"
                );
            }
        }
    }
    assert!(nothing > 0 && faults > 0);
    // The fixed beam data: the lidar's safety distance is its outline plus
    // margin, the time-of-flight sensor's its own.
    let (raw, _) = blob(&page, &meta, "beam");
    let beam: Vec<f32> = raw
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(beam.len(), 8 * n);
    assert!((beam[7] - 0.35).abs() < 1e-6 && (beam[8 * (n - 1) + 7] - 0.1).abs() < 1e-6);
}

/// A minimal XML check: every tag closes in order, attributes are quoted,
/// no stray `<` or `&`. Returns the element names in document order.
fn check_xml(text: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut rest = text.trim_start();
    while let Some(i) = rest.find(['<', '&']) {
        let (before, at) = rest.split_at(i);
        assert!(!before.contains('>'), "stray `>` in {before:?}");
        if at.starts_with('&') {
            let end = at.find(';').expect("an entity ends with `;`");
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].contains(&&at[..=end]),
                "entity {}",
                &at[..=end]
            );
            rest = &at[end + 1..];
            continue;
        }
        let end = at.find('>').expect("a tag ends");
        let tag = &at[1..end];
        rest = &at[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "closing tag");
            continue;
        }
        let self_closing = tag.ends_with('/');
        let body = tag.trim_end_matches('/');
        let name = body.split_whitespace().next().expect("a tag name");
        assert!(
            name.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':'),
            "tag name {name}"
        );
        // Attributes: name="value" pairs.
        let mut attrs = body[name.len()..].trim();
        while !attrs.is_empty() {
            let eq = attrs
                .find("=\"")
                .unwrap_or_else(|| panic!("attribute in <{tag}>"));
            let close = attrs[eq + 2..].find('"').expect("a quoted value") + eq + 2;
            assert!(!attrs[eq + 2..close].contains('<'));
            attrs = attrs[close + 1..].trim_start();
        }
        names.push(name.to_string());
        if !self_closing {
            stack.push(name.to_string());
        }
    }
    assert!(rest.trim().is_empty(), "text after the root: {rest:?}");
    assert!(stack.is_empty(), "unclosed: {stack:?}");
    names
}

#[test]
fn the_map_is_well_formed_and_has_its_layers() {
    let (_, rec, _) = record_rover(125);
    let map = rec.map_svg();
    let names = check_xml(&map);
    assert_eq!(names[0], "svg");
    for id in [
        "furniture",
        "base-outlines",
        "tool-paths",
        "base-path",
        "people",
        "phases",
        "breaches",
        "legend",
    ] {
        assert!(map.contains(&format!("<g id=\"{id}\"")), "layer {id}");
    }
    // Five seconds: the base's outline at 0, 1, … 4 s, each of its two
    // bodies fixed on the base (the chassis box, the lidar's link capsule).
    let outlines = map
        .split("<g id=\"base-outlines\"")
        .nth(1)
        .unwrap()
        .split("</g>")
        .next()
        .unwrap();
    assert_eq!(outlines.matches("<polygon").count(), 10);
    // The walker moves 1.25 m/s: a tick every second, labelled.
    assert_eq!(map.matches("class=\"tick\"").count(), 5);
    assert_eq!(map.matches("class=\"phase\"").count(), 2);
    assert!(map.contains(">start (0.0 s)<") && map.contains(">wave (1.0 s)<"));
    // Random readings fall inside their safety distances.
    assert!(!rec.breaches().is_empty());
    assert!(map.contains("class=\"breach\""));
}

/// The pick-and-place's size: the YuMi on the Ridgeback (2,178 beams),
/// 50 s at 25 fps, with readings from the simulated sensors in the
/// pick-and-place world while the base drives and the arms move.
#[test]
fn a_pick_and_place_sized_replay_stays_under_10_mib() {
    let mut controller = Controller::new(ControllerParams::default()).unwrap();
    let model = controller.model().clone();
    let suite = controller.sensors().clone();
    assert_eq!(suite.beam_count(), 2178);
    let (mut world, _, people) = build_world(&PickPlaceScene::default(), None).unwrap();
    let walk = Walk::new(vec![[0.5, -2.0], [0.5, 3.0]], vec![0.8]).unwrap();
    *world.person_mut(people[0]) = Person::new(walk);
    world.person_mut(people[0]).start();
    let chassis = controller.bodies().chassis;
    let mut sensing = SensorSim::new(&suite, vec![chassis], SensorNoise::default()).unwrap();
    let (tcp_l, tcp_r) = (model.frame(TCP_L).unwrap(), model.frame(TCP_R).unwrap());
    let mut rec = Recorder::new("pick and place (sized)");
    let frames = 50 * 25;
    let mut names = HashMap::new();
    for k in 0..frames {
        let t = k as f64 * 0.04;
        let s = t / 50.0;
        let mut q = home_q(&model, [1.2 * (std::f64::consts::PI * s).sin(), 1.2 * s, 1.5 * s]);
        for (j, v) in q.iter_mut().take(14).enumerate() {
            *v += 0.3 * (0.7 * t + j as f64).sin();
        }
        world.step(0.04);
        let config = controller.configure(&q).unwrap().clone();
        let readings = sensing.sense(t, &config, controller.shapes(), &world).clone();
        rec.start_frame(t).unwrap();
        rec.robot(&config, controller.shapes()).unwrap();
        for (obstacle, shape) in world.obstacles() {
            let name = world.name(obstacle).to_string();
            let kind = match obstacle {
                taskstack::sim::Obstacle::Box(_) => TrackKind::Furniture,
                taskstack::sim::Obstacle::Object(_) => TrackKind::Object,
                taskstack::sim::Obstacle::Person(_) => TrackKind::Person,
            };
            names.insert(name.clone(), kind);
            rec.shape(&name, kind, &shape).unwrap();
        }
        rec.point(
            "tcp_l",
            PointKind::Tool,
            config.world_from(tcp_l).unwrap().translation,
        )
        .unwrap();
        rec.point(
            "tcp_r",
            PointKind::Tool,
            config.world_from(tcp_r).unwrap().translation,
        )
        .unwrap();
        rec.label(["approach", "grasp", "carry", "place"][k * 4 / frames]);
        rec.readings(&config, &suite, controller.shapes(), &readings)
            .unwrap();
    }
    let page = rec.html();
    let size = page.len();
    println!(
        "replay of {frames} frames, {} tracks, 2178 beams: {size} bytes",
        names.len() + controller.shapes().len()
    );
    assert!(size < 10 * 1024 * 1024, "{size} bytes");
    // Lidar readings, far and near, were recorded.
    let meta = meta(&page);
    let stored = u16s(&page, &meta, "reading");
    let seen = stored.iter().filter(|&&v| v < READING_FAULT).count();
    assert!(
        seen > stored.len() / 10,
        "{seen} of {} readings saw something",
        stored.len()
    );
}
