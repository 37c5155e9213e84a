//! `replay.html`: the page (`page.html`, `page.js`) with the recording
//! embedded as JSON (names, shapes, layout) and compressed typed arrays.

use serde_json::{Value, json};

use super::encode::{Filter, base64, delta, f32_bytes, f64_bytes, planes, u16_bytes, zlib};
use super::{HIDDEN, Recorder};
use crate::geometry::Shape;

const TEMPLATE: &str = include_str!("page.html");
const SCRIPT: &str = include_str!("page.js");

/// One embedded array: its name, element type, filter and bytes (before
/// compression).
struct Blob {
    name: &'static str,
    kind: &'static str,
    filter: Filter,
    bytes: Vec<u8>,
}

impl Blob {
    fn f64(name: &'static str, values: &[f64]) -> Blob {
        Blob {
            name,
            kind: "f64",
            filter: Filter::Planes,
            bytes: planes(&f64_bytes(values), 8),
        }
    }

    fn u16(name: &'static str, values: &[u16]) -> Blob {
        Blob {
            name,
            kind: "u16",
            filter: Filter::DeltaPlanes,
            bytes: planes(&u16_bytes(&delta(values)), 2),
        }
    }
}

/// Column-major values: for each column `c`, `value(frame, c)` for every
/// frame.
fn columns<T: Copy>(frames: usize, count: usize, value: impl Fn(usize, usize) -> T) -> Vec<T> {
    (0..count)
        .flat_map(|c| (0..frames).map(move |f| (f, c)))
        .map(|(f, c)| value(f, c))
        .collect()
}

fn shape_json(shape: &Shape) -> Value {
    match shape {
        Shape::Capsule(c) => json!({ "capsule": [c.p0.x, c.p0.y, c.p0.z, c.p1.x, c.p1.y, c.p1.z, c.radius] }),
        Shape::Cuboid(b) => {
            let p = super::pose_array(&b.frame_from_box);
            let h = b.half_extents;
            json!({ "box": [p[0], p[1], p[2], p[3], p[4], p[5], p[6], h.x, h.y, h.z] })
        }
    }
}

fn blobs(r: &Recorder) -> Vec<Blob> {
    let n = r.frames();
    let mut out = vec![
        Blob::f64("time", &r.times),
        Blob::f64(
            "pose",
            &columns(n, r.tracks.len() * 7, |f, c| r.tracks[c / 7].poses[f][c % 7]),
        ),
        Blob::u16("shown", &columns(n, r.tracks.len(), |f, c| r.tracks[c].shown[f])),
        Blob::f64(
            "points",
            &columns(n, r.points.len() * 3, |f, c| r.points[c / 3].at[f][c % 3]),
        ),
        Blob::u16("label", &r.frame_label),
    ];
    if let Some(b) = &r.beams {
        let (m, k) = (b.mounts.len(), b.mount.len());
        out.push(Blob::f64(
            "mount",
            &columns(n, m * 7, |f, c| b.mount_poses[f * m + c / 7][c % 7]),
        ));
        out.push(Blob::u16("reading", &columns(n, k, |f, c| b.readings[f * k + c])));
        let fixed: Vec<f32> = (0..k)
            .flat_map(|i| {
                let (o, d) = (b.origin[i], b.direction[i]);
                [o.x, o.y, o.z, d.x, d.y, d.z, b.range[i], b.safety[i]].map(|v| v as f32)
            })
            .collect();
        out.push(Blob {
            name: "beam",
            kind: "f32",
            filter: Filter::Plain,
            bytes: f32_bytes(&fixed),
        });
        let mounts: Vec<u16> = b.mount.clone();
        out.push(Blob {
            name: "beam_mount",
            kind: "u16",
            filter: Filter::Plain,
            bytes: u16_bytes(&mounts),
        });
    }
    out
}

fn meta(r: &Recorder) -> Value {
    let tracks: Vec<Value> = r
        .tracks
        .iter()
        .map(|t| {
            json!({
                "name": t.name,
                "kind": t.kind.word(),
                "on_base": t.on_base,
                "shapes": t.shapes.iter().map(shape_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    let points: Vec<Value> = r
        .points
        .iter()
        .map(|p| json!({ "name": p.name, "kind": p.kind.word() }))
        .collect();
    let (mounts, beams, sensors) = match &r.beams {
        Some(b) => (
            b.mounts.len(),
            b.mount.len(),
            b.sensors
                .iter()
                .map(|(name, range)| json!({ "name": name, "first": range.start, "count": range.len() }))
                .collect(),
        ),
        None => (0, 0, Vec::new()),
    };
    json!({
        "format": "taskstack-replay-1",
        "title": r.title,
        "frames": r.frames(),
        "hidden": HIDDEN,
        "tracks": tracks,
        "points": points,
        "labels": r.labels,
        "mounts": mounts,
        "beams": beams,
        "sensors": sensors,
    })
}

/// Text safe inside a `<script>` element and in HTML text.
fn escape_script(s: &str) -> String {
    s.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(super) fn page(r: &Recorder) -> String {
    let mut data = String::new();
    let mut layout = serde_json::Map::new();
    for blob in blobs(r) {
        let packed = zlib(&blob.bytes);
        layout.insert(
            blob.name.into(),
            json!({ "type": blob.kind, "filter": blob.filter.word(), "bytes": blob.bytes.len() }),
        );
        data.push_str(&format!(
            "<script type=\"application/octet-stream\" id=\"blob-{}\">{}</script>\n",
            blob.name,
            base64(&packed)
        ));
    }
    let mut meta = meta(r);
    meta["blobs"] = Value::Object(layout);
    fill(
        TEMPLATE,
        &[
            ("{{TITLE}}", &escape_html(&r.title)),
            ("{{META}}", &escape_script(&meta.to_string())),
            ("{{DATA}}", &data),
            ("{{SCRIPT}}", SCRIPT),
        ],
    )
}

/// `template` with each placeholder replaced, in one pass (a value is never
/// searched for placeholders).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        rest = &rest[start..];
        match values.iter().find(|(key, _)| rest.starts_with(key)) {
            Some((key, value)) => {
                out.push_str(value);
                rest = &rest[key.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &rest[2..];
            }
        }
    }
    out.push_str(rest);
    out
}
