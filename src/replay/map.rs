//! `map.svg`: the recording seen from above.

use std::fmt::Write;

use super::{HIDDEN, PointKind, Recorder, TrackKind, pose_from_array};
use crate::geometry::Shape;

/// Pixels per metre at most, and the drawing's largest side `[px]`.
const MAX_SCALE: f64 = 160.0;
const MAX_SIDE: f64 = 1100.0;
const PAD: f64 = 40.0;

/// The top-view outline (convex hull in x, y) of `shape` placed by `pose`.
fn outline(pose: &[f64; 7], shape: &Shape) -> Vec<[f64; 2]> {
    let world = shape.transformed(&pose_from_array(pose));
    let mut pts = Vec::new();
    match world {
        Shape::Cuboid(b) => {
            for k in 0..8 {
                let h = b.half_extents;
                let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                let local = crate::spatial::Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z);
                let p = b.frame_from_box.transform_point(local);
                pts.push([p.x, p.y]);
            }
        }
        Shape::Capsule(c) => {
            for end in [c.p0, c.p1] {
                for k in 0..16 {
                    let a = k as f64 * std::f64::consts::TAU / 16.0;
                    pts.push([end.x + c.radius * a.cos(), end.y + c.radius * a.sin()]);
                }
            }
        }
    }
    hull(pts)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise.
fn hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross =
        |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut out: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Maps `{w}` x, y `[m]` to SVG pixels (y up on the page).
struct View {
    x0: f64,
    y1: f64,
    scale: f64,
}

impl View {
    fn p(&self, p: [f64; 2]) -> String {
        format!(
            "{:.1},{:.1}",
            PAD + (p[0] - self.x0) * self.scale,
            PAD + (self.y1 - p[1]) * self.scale
        )
    }

    fn polygon(&self, pts: &[[f64; 2]]) -> String {
        pts.iter().map(|&p| self.p(p)).collect::<Vec<_>>().join(" ")
    }
}

/// The first frame at or after each whole second (and the first frame).
fn each_second(times: &[f64]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut next = f64::NEG_INFINITY;
    for (f, &t) in times.iter().enumerate() {
        if t >= next - 1e-9 {
            out.push(f);
            next = t.floor() + 1.0;
        }
    }
    out
}

pub(super) fn svg(r: &Recorder) -> String {
    let n = r.frames();
    // Bounds over every shown track's outline (sampled) and every point.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut grow = |p: [f64; 2]| {
        if p[0].is_finite() && p[1].is_finite() {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    };
    let step = (n / 100).max(1);
    for t in &r.tracks {
        for f in (0..n).step_by(step).chain(n.checked_sub(1)) {
            if t.shown[f] != HIDDEN {
                outline(&t.poses[f], &t.shapes[usize::from(t.shown[f])])
                    .into_iter()
                    .for_each(&mut grow);
            }
        }
    }
    for p in &r.points {
        p.at.iter().for_each(|a| grow([a[0], a[1]]));
    }
    if !lo[0].is_finite() {
        (lo, hi) = ([-1.0, -1.0], [1.0, 1.0]);
    }
    let (lo, hi) = ([lo[0] - 0.3, lo[1] - 0.3], [hi[0] + 0.3, hi[1] + 0.3]);
    let scale = (MAX_SIDE / (hi[0] - lo[0]).max(hi[1] - lo[1])).min(MAX_SCALE);
    let v = View {
        x0: lo[0],
        y1: hi[1],
        scale,
    };
    let (w, h) = (
        2.0 * PAD + (hi[0] - lo[0]) * scale,
        2.0 * PAD + (hi[1] - lo[1]) * scale + 76.0,
    );
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(s, "<title>{} (top view)</title>", escape(&r.title));
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"#f7f8fa\"/>");
    grid(&mut s, &v, lo, hi);
    furniture(&mut s, r, &v);
    base_outlines(&mut s, r, &v);
    paths(&mut s, r, &v);
    people(&mut s, r, &v);
    phases(&mut s, r, &v);
    breaches(&mut s, r, &v);
    legend(&mut s, r, w, h);
    s.push_str("</svg>\n");
    s
}

fn grid(s: &mut String, v: &View, lo: [f64; 2], hi: [f64; 2]) {
    s.push_str("<g id=\"grid\" stroke=\"#dde1e6\" stroke-width=\"1\">\n");
    for x in (lo[0].ceil() as i64)..=(hi[0].floor() as i64) {
        let _ = writeln!(
            s,
            "<polyline points=\"{}\"/>",
            v.polygon(&[[x as f64, lo[1]], [x as f64, hi[1]]])
        );
    }
    for y in (lo[1].ceil() as i64)..=(hi[1].floor() as i64) {
        let _ = writeln!(
            s,
            "<polyline points=\"{}\"/>",
            v.polygon(&[[lo[0], y as f64], [hi[0], y as f64]])
        );
    }
    s.push_str("</g>\n");
}

fn furniture(s: &mut String, r: &Recorder, v: &View) {
    s.push_str("<g id=\"furniture\">\n");
    for t in r
        .tracks
        .iter()
        .filter(|t| matches!(t.kind, TrackKind::Furniture | TrackKind::Object))
    {
        let shown: Vec<usize> = (0..r.frames()).filter(|&f| t.shown[f] != HIDDEN).collect();
        let (Some(&first), Some(&last)) = (shown.first(), shown.last()) else {
            continue;
        };
        let (fill, stroke) = match t.kind {
            TrackKind::Furniture => ("#e3d5c1", "#8a6f4d"),
            _ => ("#bfe5c8", "#2f8a47"),
        };
        // An object that moved: where it started (dashed) and where it ended.
        let moved = t.kind == TrackKind::Object && t.poses[first] != t.poses[last];
        for (k, f) in [first, last].into_iter().enumerate() {
            if k == 1 && !moved {
                break;
            }
            let pts = outline(&t.poses[f], &t.shapes[usize::from(t.shown[f])]);
            let dash = if k == 0 && moved {
                " stroke-dasharray=\"4 3\""
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "<polygon points=\"{}\" fill=\"{fill}\" fill-opacity=\"0.8\" stroke=\"{stroke}\"{dash}><title>{}</title></polygon>",
                v.polygon(&pts),
                escape(&t.name)
            );
        }
    }
    s.push_str("</g>\n");
}

fn base_outlines(s: &mut String, r: &Recorder, v: &View) {
    s.push_str("<g id=\"base-outlines\" fill=\"none\" stroke=\"#5b6b82\" stroke-opacity=\"0.55\" stroke-width=\"1\">\n");
    for f in each_second(&r.times) {
        for t in r.tracks.iter().filter(|t| t.on_base && t.shown[f] != HIDDEN) {
            let pts = outline(&t.poses[f], &t.shapes[usize::from(t.shown[f])]);
            let _ = writeln!(s, "<polygon points=\"{}\"/>", v.polygon(&pts));
        }
    }
    s.push_str("</g>\n");
}

/// The point's path as polylines (split where it is absent).
fn polylines(at: &[[f64; 3]], v: &View) -> Vec<String> {
    let mut out = Vec::new();
    let mut run: Vec<[f64; 2]> = Vec::new();
    for a in at.iter().chain([&[f64::NAN; 3]]) {
        if a[0].is_finite() && a[1].is_finite() {
            run.push([a[0], a[1]]);
        } else if !run.is_empty() {
            out.push(v.polygon(&run));
            run.clear();
        }
    }
    out
}

fn paths(s: &mut String, r: &Recorder, v: &View) {
    for (id, kind, colour) in [
        ("tool-paths", PointKind::Tool, "#9b37c8"),
        ("base-path", PointKind::Base, "#2a62c9"),
    ] {
        let _ = writeln!(
            s,
            "<g id=\"{id}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\">"
        );
        for p in r.points.iter().filter(|p| p.kind == kind) {
            for line in polylines(&p.at, v) {
                let _ = writeln!(
                    s,
                    "<polyline points=\"{line}\"><title>{}</title></polyline>",
                    escape(&p.name)
                );
            }
        }
        s.push_str("</g>\n");
    }
}

fn people(s: &mut String, r: &Recorder, v: &View) {
    s.push_str("<g id=\"people\" stroke=\"#e0782a\" fill=\"none\">\n");
    for t in r.tracks.iter().filter(|t| t.kind == TrackKind::Person) {
        let at: Vec<[f64; 3]> = (0..r.frames())
            .map(|f| match t.shown[f] {
                HIDDEN => [f64::NAN; 3],
                _ => [t.poses[f][0], t.poses[f][1], 0.0],
            })
            .collect();
        // A person standing still all along (e.g. waiting off stage) is a
        // single dot; a walk is a line with a tick each second.
        for line in polylines(&at, v) {
            let _ = writeln!(
                s,
                "<polyline points=\"{line}\" stroke-width=\"2\"><title>{}</title></polyline>",
                escape(&t.name)
            );
        }
        let mut previous: Option<[f64; 3]> = None;
        for f in each_second(&r.times) {
            let a = at[f];
            if !a[0].is_finite() {
                continue;
            }
            let moved = previous.is_none_or(|p| (p[0] - a[0]).hypot(p[1] - a[1]) > 0.05);
            previous = Some(a);
            if !moved {
                continue;
            }
            let xy = v.p([a[0], a[1]]);
            let (x, y) = xy.split_once(',').unwrap_or(("0", "0"));
            let _ = writeln!(
                s,
                "<circle class=\"tick\" cx=\"{x}\" cy=\"{y}\" r=\"3\" fill=\"#e0782a\"/><text x=\"{x}\" y=\"{y}\" dx=\"5\" dy=\"-4\" fill=\"#a04d12\" stroke=\"none\" font-size=\"10\">{:.0} s</text>",
                r.times[f]
            );
        }
    }
    s.push_str("</g>\n");
}

fn phases(s: &mut String, r: &Recorder, v: &View) {
    let anchor = r
        .points
        .iter()
        .find(|p| p.kind == PointKind::Base)
        .or_else(|| r.points.iter().find(|p| p.kind == PointKind::Tool));
    let Some(anchor) = anchor else { return };
    s.push_str("<g id=\"phases\" font-size=\"11\">\n");
    let mut previous = HIDDEN;
    let mut placed: Vec<[f64; 2]> = Vec::new();
    for (f, &l) in r.frame_label.iter().enumerate() {
        if l == previous || l == HIDDEN {
            continue;
        }
        previous = l;
        let a = anchor.at[f];
        if !a[0].is_finite() {
            continue;
        }
        // Labels at the same place stack downwards.
        let stacked = placed
            .iter()
            .filter(|p| (p[0] - a[0]).hypot(p[1] - a[1]) < 0.3)
            .count();
        placed.push([a[0], a[1]]);
        let xy = v.p([a[0], a[1]]);
        let (x, y) = xy.split_once(',').unwrap_or(("0", "0"));
        let _ = writeln!(
            s,
            "<g class=\"phase\"><rect x=\"{x}\" y=\"{y}\" width=\"6\" height=\"6\" transform=\"translate(-3 -3)\" fill=\"#174a8b\"/><text x=\"{x}\" y=\"{y}\" dx=\"8\" dy=\"{:.0}\" fill=\"#174a8b\">{} ({:.1} s)</text></g>",
            14.0 * stacked as f64 + 4.0,
            escape(&r.labels[usize::from(l)]),
            r.times[f]
        );
    }
    s.push_str("</g>\n");
}

fn breaches(s: &mut String, r: &Recorder, v: &View) {
    s.push_str("<g id=\"breaches\" stroke=\"#d21f1b\" stroke-width=\"1.5\">\n");
    // One mark per 2 cm cell.
    let mut seen = std::collections::HashSet::new();
    for b in &r.breaches {
        let cell = (
            (b.point.x / 0.02).floor() as i64,
            (b.point.y / 0.02).floor() as i64,
        );
        if !seen.insert(cell) {
            continue;
        }
        let (x, y) = (
            PAD + (b.point.x - v.x0) * v.scale,
            PAD + (v.y1 - b.point.y) * v.scale,
        );
        let _ = writeln!(
            s,
            "<path class=\"breach\" d=\"M{:.1},{:.1}l6,6m0,-6l-6,6\"><title>{:.2} s: {:.3} m inside</title></path>",
            x - 3.0,
            y - 3.0,
            b.time,
            -b.margin
        );
    }
    s.push_str("</g>\n");
}

fn legend(s: &mut String, r: &Recorder, w: f64, h: f64) {
    let y = h - 56.0;
    let _ = writeln!(
        s,
        "<g id=\"legend\" font-size=\"11\"><text x=\"{PAD}\" y=\"{:.0}\" font-size=\"13\" font-weight=\"bold\">{} (top view, 1 m grid, {:.1} s)</text>",
        y,
        escape(&r.title),
        r.times.last().copied().unwrap_or(0.0)
    );
    let items = [
        ("#8a6f4d", "furniture"),
        ("#5b6b82", "base outline each second"),
        ("#2a62c9", "base path"),
        ("#9b37c8", "tool paths"),
        ("#e0782a", "people (tick each second)"),
        ("#174a8b", "phase start"),
        ("#d21f1b", "reading inside safety distance"),
    ];
    let (mut x, mut row) = (PAD, 0.0);
    for (colour, text) in items {
        let width = 20.0 + 6.5 * text.len() as f64;
        if x + width > w - PAD && x > PAD {
            (x, row) = (PAD, row + 16.0);
        }
        let _ = writeln!(
            s,
            "<rect x=\"{x:.0}\" y=\"{:.0}\" width=\"10\" height=\"10\" fill=\"{colour}\"/><text x=\"{:.0}\" y=\"{:.0}\">{text}</text>",
            y + 10.0 + row,
            x + 14.0,
            y + 19.0 + row
        );
        x += width;
    }
    s.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = hull(vec![[0.0, 0.0], [1.0, 0.0], [0.5, 0.5], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&[0.5, 0.5]));
    }

    #[test]
    fn seconds_pick_the_first_frame_of_each() {
        assert_eq!(each_second(&[0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.4]), vec![0, 3, 5]);
    }
}
