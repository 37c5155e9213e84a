//! SVG figures of a run, drawn with `plotters` (SVG backend only, no font
//! crate: text is written as SVG `<text>` elements and laid out by the
//! viewer, so nothing here needs a system font).
//!
//! - [`right_ee_world`]: the paper's Fig. 5, the right tool's position and
//!   orientation in `{w}` over time, with its position targets dashed;
//! - [`relative_pose`]: Fig. 6, the left tool's pose in the right tool's
//!   frame `{r}` over time;
//! - [`distances`]: Fig. 7, the arm time-of-flight readings (left and right
//!   arm in separate panels) and the smallest lidar reading, with the safety
//!   distances dashed;
//! - [`errors`]: a generic multi-line time series, optionally on a log scale.
//!
//! The first three mark each phase start (grey, labelled with the phase's
//! name above the panels) and each disturbance (red, labelled
//! "disturbance"). Every line is decimated to at most [`MAX_POINTS`] points
//! (per-bucket minimum and maximum, so spikes survive), and non-finite
//! samples break the line instead of being drawn.
//!
//! Include with `#[path = "../common/figures.rs"] mod figures;`.

#![allow(dead_code)]

use std::error::Error;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use taskstack::scenarios::{CycleRecord, PhaseResult};

/// Most points drawn per line.
pub const MAX_POINTS: usize = 2000;

/// Readings at or beyond this are drawn here (the arm sensors' range) `[m]`.
pub const TOF_SATURATION: f64 = 0.5;

type Res = Result<(), Box<dyn Error>>;

const WIDTH: u32 = 1200;
const TITLE_H: u32 = 40;
const STRIP_H: u32 = 100;
const MIN_LEGEND_W: u32 = 110;
const MAX_LEGEND_W: u32 = 360;
const Y_LABEL_W: u32 = 80;
const FONT: &str = "sans-serif";

/// Categorical colours (Tableau 10).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
/// x, y, z (and the quaternion's x, y, z): blue, orange, green; w: purple.
const XYZ: [RGBColor; 3] = [PALETTE[0], PALETTE[1], PALETTE[2]];
const W_COLOUR: RGBColor = PALETTE[4];
const PHASE_LINE: RGBColor = RGBColor(110, 110, 110);
const PHASE_TEXT: RGBColor = RGBColor(80, 80, 80);
const DISTURBANCE: RGBColor = RGBColor(200, 30, 30);
const SAFETY: RGBColor = RGBColor(0, 0, 0);
/// Dash patterns of successive safety distances in a panel.
const SAFETY_DASHES: [(u32, u32); 3] = [(4, 4), (12, 5), (2, 3)];

/// One line of a panel.
struct Line {
    label: String,
    colour: RGBColor,
    width: u32,
    /// Dash and gap lengths `[px]`; `None`: solid.
    dash: Option<(u32, u32)>,
    /// Runs of finite points; a gap between runs is not drawn.
    runs: Vec<Vec<(f64, f64)>>,
}

impl Line {
    fn new(label: impl Into<String>, colour: RGBColor, t: &[f64], y: impl Fn(usize) -> f64) -> Self {
        Line {
            label: label.into(),
            colour,
            width: 2,
            dash: None,
            runs: runs(t, y, MAX_POINTS),
        }
    }

    fn dashed(mut self) -> Self {
        self.dash = Some((7, 5));
        self
    }

    fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// A dashed horizontal line at `y` over `t`.
    fn level(
        label: impl Into<String>,
        colour: RGBColor,
        dash: (u32, u32),
        (t0, t1): (f64, f64),
        y: f64,
    ) -> Self {
        Line {
            label: label.into(),
            colour,
            width: 1,
            dash: Some(dash),
            runs: if y.is_finite() {
                vec![vec![(t0, y), (t1, y)]]
            } else {
                Vec::new()
            },
        }
    }
}

/// One panel: stacked under the others, sharing their time axis.
struct Panel {
    y_desc: String,
    lines: Vec<Line>,
    /// Fixed y range; `None`: fitted to the lines.
    y_range: Option<(f64, f64)>,
    /// The lines hold `log10` of the values; ticks are labelled `10^v`.
    log_y: bool,
    /// Share of the panels' height.
    weight: f64,
}

impl Panel {
    fn new(y_desc: impl Into<String>, lines: Vec<Line>) -> Self {
        Panel {
            y_desc: y_desc.into(),
            lines,
            y_range: None,
            log_y: false,
            weight: 1.0,
        }
    }
}

/// A vertical marker line.
struct Marker {
    t: f64,
    label: String,
    line: RGBColor,
    text: RGBColor,
    /// Dash and gap lengths `[px]`; `None`: solid.
    dash: Option<(u32, u32)>,
}

fn markers(phases: &[PhaseResult], disturbances: &[f64]) -> Vec<Marker> {
    let mut m: Vec<Marker> = phases
        .iter()
        .filter(|p| p.start_s.is_finite())
        .map(|p| Marker {
            t: p.start_s,
            label: p.name.clone(),
            line: PHASE_LINE,
            text: PHASE_TEXT,
            dash: Some((5, 4)),
        })
        .chain(disturbances.iter().filter(|t| t.is_finite()).map(|&t| Marker {
            t,
            label: "disturbance".into(),
            line: DISTURBANCE,
            text: DISTURBANCE,
            dash: None,
        }))
        .collect();
    m.sort_by(|a, b| a.t.total_cmp(&b.t));
    m
}

/// Splits `(t[i], y(i))` into runs of finite points and decimates them to
/// about `max_points` in all: each run is cut into buckets and each bucket
/// keeps its minimum and maximum (in time order), plus the run's ends.
fn runs(t: &[f64], y: impl Fn(usize) -> f64, max_points: usize) -> Vec<Vec<(f64, f64)>> {
    let mut raw: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for (i, &ti) in t.iter().enumerate() {
        let yi = y(i);
        if ti.is_finite() && yi.is_finite() {
            current.push((ti, yi));
        } else if !current.is_empty() {
            raw.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        raw.push(current);
    }
    let total: usize = raw.iter().map(Vec::len).sum();
    if total <= max_points {
        return raw;
    }
    // Two points per bucket.
    let bucket = (2 * total).div_ceil(max_points.max(2)).max(2);
    raw.into_iter()
        .map(|run| {
            if run.len() <= 2 {
                return run;
            }
            let mut out = Vec::with_capacity(2 * run.len() / bucket + 3);
            out.push(run[0]);
            let inner = &run[1..run.len() - 1];
            for chunk in inner.chunks(bucket) {
                let (mut lo, mut hi) = (0, 0);
                for (k, p) in chunk.iter().enumerate() {
                    if p.1 < chunk[lo].1 {
                        lo = k;
                    }
                    if p.1 > chunk[hi].1 {
                        hi = k;
                    }
                }
                let (a, b) = (lo.min(hi), lo.max(hi));
                out.push(chunk[a]);
                if b != a {
                    out.push(chunk[b]);
                }
            }
            out.push(run[run.len() - 1]);
            out
        })
        .collect()
}

/// The time range of `t` (finite values), never empty.
fn time_range(t: &[f64]) -> (f64, f64) {
    let (lo, hi) = t
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-9 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// A y range around the lines' points, padded by 5 %, never empty.
fn fit_range(lines: &[Line], min_span: f64) -> (f64, f64) {
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| l.runs.iter().flatten())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let (mut lo, mut hi) = (lo, hi);
    if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        lo = mid - 0.5 * min_span;
        hi = mid + 0.5 * min_span;
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Tick label on an axis spanning `span`: few significant digits, no
/// trailing noise.
fn tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// Tick label of a `log10` axis.
fn log_tick(v: f64) -> String {
    let value = 10f64.powf(v);
    if (v - v.round()).abs() < 1e-6 {
        let e = v.round() as i32;
        match e {
            0 => "1".into(),
            1 => "10".into(),
            _ => format!("1e{e}"),
        }
    } else {
        format!("{value:.1e}")
    }
}

/// Draws `panels` stacked under a title (and, with markers, a strip that
/// holds their labels), each with its legend to the right.
fn draw_figure(
    path: &Path,
    height: u32,
    title: &str,
    t_range: (f64, f64),
    panels: &[Panel],
    markers: &[Marker],
) -> Res {
    let root = SVGBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE)?;
    root.draw(&Text::new(
        title.to_string(),
        (WIDTH as i32 / 2, TITLE_H as i32 / 2 + 4),
        TextStyle::from((FONT, 22).into_font()).pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    let (t0, t1) = t_range;
    let markers: Vec<&Marker> = markers.iter().filter(|m| m.t >= t0 && m.t <= t1).collect();
    let strip_h = if markers.is_empty() { 0 } else { STRIP_H };
    let (_, mut rest) = root.split_vertically(TITLE_H + strip_h);
    let total_h = height.saturating_sub(TITLE_H + strip_h) as f64;
    let weights: f64 = panels.iter().map(|p| p.weight).sum();
    let legend_w = legend_width(panels);
    // Pixel x of each marker and the top of the first plot.
    let mut marker_px: Vec<i32> = Vec::new();
    let mut plot_top = 0;
    for (k, panel) in panels.iter().enumerate() {
        let last = k + 1 == panels.len();
        let area = if last {
            rest.clone()
        } else {
            let h = (total_h * panel.weight / weights).round() as u32;
            let (a, b) = rest.split_vertically(h);
            rest = b;
            a
        };
        let (plot, legend) = area.split_horizontally(WIDTH - legend_w);
        let (y0, y1) = panel
            .y_range
            .unwrap_or_else(|| fit_range(&panel.lines, if panel.log_y { 1.0 } else { 1e-3 }));
        // An empty or non-finite range would make the clamping below panic.
        let (y0, y1) = if y0.is_finite() && y1.is_finite() && y0 < y1 {
            (y0, y1)
        } else {
            (0.0, 1.0)
        };
        let mut chart = ChartBuilder::on(&plot)
            .margin_left(10)
            .margin_right(15)
            .margin_top(8)
            .margin_bottom(4)
            .x_label_area_size(if last { 48 } else { 26 })
            .y_label_area_size(Y_LABEL_W)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        let y_fmt = |v: &f64| {
            if panel.log_y {
                log_tick(*v)
            } else {
                tick(*v, y1 - y0)
            }
        };
        let x_fmt = |v: &f64| tick(*v, t1 - t0);
        let y_labels = if panel.log_y {
            let decades = (y1 - y0).round() as usize;
            if decades <= 2 { 8 } else { (decades + 1).min(12) }
        } else {
            8
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(14)
            .y_labels(y_labels)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .y_desc(panel.y_desc.as_str())
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .x_max_light_lines(1)
            .y_max_light_lines(if panel.log_y { 0 } else { 1 })
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240));
        if last {
            mesh.x_desc("time [s]");
        }
        mesh.draw()?;
        for m in &markers {
            let pts = [(m.t, y0), (m.t, y1)];
            let style = m.line.stroke_width(1);
            match m.dash {
                Some((dash, gap)) => chart.draw_series(DashedLineSeries::new(pts, dash, gap, style))?,
                None => chart.draw_series(std::iter::once(PathElement::new(pts.to_vec(), style)))?,
            };
        }
        for line in &panel.lines {
            let style = line.colour.stroke_width(line.width);
            for run in &line.runs {
                // Clamp into the panel so nothing is drawn outside it.
                let pts = run.iter().map(|&(t, y)| (t, y.clamp(y0, y1)));
                if let Some((dash, gap)) = line.dash {
                    chart.draw_series(DashedLineSeries::new(pts, dash, gap, style))?;
                } else {
                    chart.draw_series(LineSeries::new(pts, style))?;
                }
            }
        }
        if k == 0 {
            plot_top = chart.backend_coord(&(t0, y1)).1;
            marker_px = markers
                .iter()
                .map(|m| chart.backend_coord(&(m.t, y1)).0)
                .collect();
        }
        draw_legend(&legend, &panel.lines)?;
    }
    if !markers.is_empty() {
        draw_marker_labels(&root, &markers, &marker_px, plot_top)?;
    }
    root.present()?;
    Ok(())
}

/// Width of the legend column: fits the longest label (estimated at
/// 7 px a character), the same for every panel so their time axes align.
fn legend_width(panels: &[Panel]) -> u32 {
    let longest = panels
        .iter()
        .flat_map(|p| p.lines.iter().map(|l| l.label.chars().count()))
        .max()
        .unwrap_or(0) as u32;
    (46 + 7 * longest).clamp(MIN_LEGEND_W, MAX_LEGEND_W)
}

/// The legend: a short stroke and the label per line, top to bottom.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    lines: &[Line],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let labelled: Vec<&Line> = lines.iter().filter(|l| !l.label.is_empty()).collect();
    if labelled.is_empty() {
        return Ok(());
    }
    let (_, h) = area.dim_in_pixel();
    let step = ((h as i32 - 30) / labelled.len() as i32).clamp(8, 20);
    for (i, l) in labelled.iter().enumerate() {
        let y = 18 + i as i32 * step;
        let style = l.colour.stroke_width(l.width.max(2));
        if let Some((dash, gap)) = l.dash {
            let (dash, gap) = (dash.clamp(2, 12) as i32, gap.clamp(2, 8) as i32);
            let mut x = 4;
            while x < 30 {
                area.draw(&PathElement::new(vec![(x, y), ((x + dash).min(30), y)], style))?;
                x += dash + gap;
            }
        } else {
            area.draw(&PathElement::new(vec![(4, y), (30, y)], style))?;
        }
        area.draw(&Text::new(
            l.label.clone(),
            (38, y),
            TextStyle::from((FONT, 14).into_font()).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// Labels the markers in the strip above the first panel, written upward;
/// labels too close to the previous one are pushed right, with a leader
/// to their line.
fn draw_marker_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    markers: &[&Marker],
    px: &[i32],
    plot_top: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    const GAP: i32 = 15;
    let bottom = (TITLE_H + STRIP_H) as i32 - 6;
    let mut prev = i32::MIN / 2;
    for (m, &x) in markers.iter().zip(px) {
        let lx = x.max(prev + GAP);
        prev = lx;
        let leader = if lx == x {
            vec![(x, bottom), (x, plot_top)]
        } else {
            vec![(lx, bottom), (lx, bottom + 2), (x, plot_top)]
        };
        root.draw(&PathElement::new(leader, m.line.stroke_width(1)))?;
        root.draw(&Text::new(
            m.label.clone(),
            (lx, bottom - 4),
            TextStyle::from((FONT, 14).into_font())
                .color(&m.text)
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// Quaternions `[w, x, y, z]` made continuous: each one is flipped to the
/// hemisphere of the previous finite one (q and −q are the same rotation),
/// the first to w ≥ 0.
fn continuous_quaternions(qs: impl Iterator<Item = [f64; 4]>) -> Vec<[f64; 4]> {
    let mut prev: Option<[f64; 4]> = None;
    qs.map(|q| {
        if q.iter().any(|v| !v.is_finite()) {
            return q;
        }
        let dot = match prev {
            Some(p) => p.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>(),
            None => q[0],
        };
        let q = if dot < 0.0 { q.map(|v| -v) } else { q };
        prev = Some(q);
        q
    })
    .collect()
}

/// Position (x, y, z solid, plus optional dashed targets) and quaternion
/// panels of a pose series `pose(i) = [x, y, z, qw, qx, qy, qz]`.
fn pose_panels(
    t: &[f64],
    pose: impl Fn(usize) -> [f64; 7],
    target: Option<&dyn Fn(usize) -> [f64; 3]>,
    position_desc: &str,
    quaternion_desc: &str,
) -> [Panel; 2] {
    let axes = ["x", "y", "z"];
    let mut position: Vec<Line> = (0..3)
        .map(|a| Line::new(axes[a], XYZ[a], t, |i| pose(i)[a]))
        .collect();
    if let Some(target) = target {
        for a in 0..3 {
            position.push(Line::new(format!("{} target", axes[a]), XYZ[a], t, |i| target(i)[a]).dashed());
        }
    }
    let quats = continuous_quaternions((0..t.len()).map(|i| {
        let p = pose(i);
        [p[3], p[4], p[5], p[6]]
    }));
    let names = ["qw", "qx", "qy", "qz"];
    let colours = [W_COLOUR, XYZ[0], XYZ[1], XYZ[2]];
    let quaternion = (0..4)
        .map(|c| Line::new(names[c], colours[c], t, |i| quats[i][c]))
        .collect();
    let mut q_panel = Panel::new(quaternion_desc, quaternion);
    q_panel.y_range = Some(fit_range(&q_panel.lines, 0.1));
    [Panel::new(position_desc, position), q_panel]
}

/// Fig. 5: the right tool's position in `{w}` (x, y, z solid, the targets
/// dashed where a task holds one) and orientation (unit quaternion, sign
/// kept continuous) over time, with the phase starts and disturbances
/// marked. Writes an SVG of 1200 × 800 to `path`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn right_ee_world(
    path: &Path,
    records: &[CycleRecord],
    phases: &[PhaseResult],
    disturbances: &[f64],
) -> Res {
    let t: Vec<f64> = records.iter().map(|r| r.t).collect();
    let target = |i: usize| records[i].right_target;
    let panels = pose_panels(
        &t,
        |i| records[i].right_tool,
        Some(&target),
        "position in {w} [m]",
        "orientation (quaternion)",
    );
    draw_figure(
        path,
        800,
        "Right tool pose in {w}",
        time_range(&t),
        &panels,
        &markers(phases, disturbances),
    )
}

/// Fig. 6: the left tool's pose in the right tool's frame `{r}`: position
/// (x, y, z) and orientation (unit quaternion, sign kept continuous) over
/// time, with the phase starts and disturbances marked. Writes an SVG of
/// 1200 × 800 to `path`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn relative_pose(
    path: &Path,
    records: &[CycleRecord],
    phases: &[PhaseResult],
    disturbances: &[f64],
) -> Res {
    let t: Vec<f64> = records.iter().map(|r| r.t).collect();
    let panels = pose_panels(
        &t,
        |i| records[i].relative,
        None,
        "position in {r} [m]",
        "orientation in {r} (quaternion)",
    );
    draw_figure(
        path,
        800,
        "Left tool pose relative to the right tool {r}",
        time_range(&t),
        &panels,
        &markers(phases, disturbances),
    )
}

/// Fig. 7: the arm time-of-flight readings (saturated at
/// [`TOF_SATURATION`]; sensors whose name ends in `_l` in the first panel,
/// the others in the second), each panel with its sensors' distinct safety
/// distances dashed, and the smallest lidar reading with `lidar_safety_min`
/// dashed, over time, with the phase starts and disturbances marked.
/// `tof_names[k]` and `tof_safety[k]` describe `CycleRecord::tof[k]`.
/// Writes an SVG of 1200 × 1000 to `path`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn distances(
    path: &Path,
    records: &[CycleRecord],
    phases: &[PhaseResult],
    disturbances: &[f64],
    tof_names: &[String],
    tof_safety: &[f64],
    lidar_safety_min: f64,
) -> Res {
    let t: Vec<f64> = records.iter().map(|r| r.t).collect();
    let range = time_range(&t);
    let left: Vec<usize> = (0..tof_names.len())
        .filter(|&k| tof_names[k].ends_with("_l"))
        .collect();
    let right: Vec<usize> = (0..tof_names.len())
        .filter(|&k| !tof_names[k].ends_with("_l"))
        .collect();
    let arm_panel = |sensors: &[usize], desc: &str| {
        let mut lines: Vec<Line> = sensors
            .iter()
            .enumerate()
            .map(|(c, &k)| {
                Line::new(tof_names[k].clone(), PALETTE[c % PALETTE.len()], &t, |i| {
                    let d = records[i].tof.get(k).copied().unwrap_or(f64::NAN);
                    if d.is_nan() { d } else { d.min(TOF_SATURATION) }
                })
                .width(1)
            })
            .collect();
        let mut levels: Vec<f64> = sensors
            .iter()
            .filter_map(|&k| tof_safety.get(k).copied())
            .filter(|v| v.is_finite())
            .collect();
        levels.sort_by(f64::total_cmp);
        levels.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for (j, d) in levels.into_iter().enumerate() {
            lines.push(Line::level(
                format!("safety {d:.2} m"),
                SAFETY,
                SAFETY_DASHES[j % SAFETY_DASHES.len()],
                range,
                d,
            ));
        }
        let mut p = Panel::new(desc, lines);
        p.y_range = Some((0.0, TOF_SATURATION * 1.04));
        p
    };
    let lidar = vec![
        Line::new("lidar min", PALETTE[0], &t, |i| records[i].lidar_min),
        Line::level(
            format!("safety {lidar_safety_min:.2} m"),
            SAFETY,
            SAFETY_DASHES[0],
            range,
            lidar_safety_min,
        ),
    ];
    let mut lidar_panel = Panel::new("lidar min [m]", lidar);
    let (_, hi) = fit_range(&lidar_panel.lines, 1e-3);
    lidar_panel.y_range = Some((0.0, hi));
    lidar_panel.weight = 0.6;
    let panels = [
        arm_panel(&left, "left arm ToF [m]"),
        arm_panel(&right, "right arm ToF [m]"),
        lidar_panel,
    ];
    draw_figure(
        path,
        1000,
        "Distance readings",
        range,
        &panels,
        &markers(phases, disturbances),
    )
}

/// A generic plot of several time series `series[k] = (label, values)`
/// sharing the times `t` (for instance errors over time), titled `title`,
/// the y axis labelled `y_label` (with its unit), on a log scale if
/// `log_y` (values ≤ 0 are then left out, like non-finite ones). Writes an
/// SVG of 1200 × 800 to `path`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn errors(
    path: &Path,
    t: &[f64],
    series: &[(&str, Vec<f64>)],
    title: &str,
    y_label: &str,
    log_y: bool,
) -> Res {
    let lines = series
        .iter()
        .enumerate()
        .map(|(k, (label, v))| {
            Line::new(*label, PALETTE[k % PALETTE.len()], t, |i| {
                let y = v.get(i).copied().unwrap_or(f64::NAN);
                if !log_y {
                    y
                } else if y > 0.0 {
                    y.log10()
                } else {
                    f64::NAN
                }
            })
        })
        .collect();
    let mut panel = Panel::new(y_label, lines);
    panel.log_y = log_y;
    if log_y {
        // Whole decades.
        let (lo, hi) = fit_range(&panel.lines, 1.0);
        panel.y_range = Some((lo.floor(), hi.ceil()));
    }
    draw_figure(path, 800, title, time_range(t), &[panel], &[])
}
