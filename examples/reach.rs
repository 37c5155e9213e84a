//! Drives one frame of any URDF robot to a target pose and prints where it
//! ended as JSON.
//!
//! ```text
//! cargo run --release --example reach -- ROBOT.urdf --frame LINK --target x,y,z[,qx,qy,qz,qw] [--base fixed|planar|diff] [--q0 v1,v2,...] [--max-steps N] [--timing]
//! ```
//!
//! The closed loop runs at dt = 0.01 s from q0 with three levels: the joint
//! limits (the URDF's position and velocity limits with eq. (9) damping;
//! a mobile base's speed limited to 1 m/s forward, 1 m/s sideways — 0 for
//! `diff` — and 1 rad/s of yaw, in its own frame), the frame's pose task
//! toward the target (position rows only when no orientation is given), and
//! a posture task toward q0. It stops once the position error is below
//! 1e-4 m and the orientation error below 1e-3 rad, or after `--max-steps`
//! steps (3,000 by default).
//!
//! - The target is in the world `[m]`; its orientation a quaternion in x, y,
//!   z, w order (normalised here). With `--base planar` or `diff` the URDF
//!   root is the base frame, at `(base_x, base_y, 0)` with yaw `base_yaw`;
//!   with `fixed` (the default) the root is the world.
//! - q0 is the middle of each bounded joint's range and 0 elsewhere unless
//!   `--q0` gives every variable, in q order (`model.joint_names()`); it
//!   must lie inside the limits.
//! - Output: one JSON object, `joints` (the variables in q order, then each
//!   mimic joint), `q` (their values at the end, the mimic joints'
//!   derived), `position` and `quaternion_xyzw` (the frame's pose in the
//!   world at that q), `error` (`position_m`, and `orientation_rad`, the
//!   angle of target⁻¹·current, null without an orientation target),
//!   `steps` and `converged` (both final errors under their tolerances).
//! - `--timing` also prints the median time of one control cycle (forward
//!   kinematics, assembly, solve, integration) on stderr.
//! - `--replay FILE` writes a replay of the run to `FILE` (a self-contained
//!   page, see `taskstack::replay`) and its top view beside it (`FILE` with
//!   the extension `.svg`).
//!
//! On bad input (a file that cannot be read or modelled, an unknown frame,
//! a malformed number, a target of the wrong length) it exits with status 1
//! and one line on stderr.

use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

use serde_json::json;
use taskstack::constraints::{DEFAULT_POSITION_GAIN, JointLimits, RobotShapes};
use taskstack::kinematics::{Base, Configuration, Model};
use taskstack::replay::{PointKind, Recorder, link_capsules};
use taskstack::spatial::{Pose, Quat, Vec3};
use taskstack::stack::{SolveOptions, Stack};
use taskstack::tasks::{Axes, DEFAULT_GAIN, PoseTask, PostureTask};

const USAGE: &str = "usage: reach ROBOT.urdf --frame LINK --target x,y,z[,qx,qy,qz,qw] \
                     [--base fixed|planar|diff] [--q0 v1,v2,...] [--max-steps N] [--timing]";

/// The control period `[s]`.
const DT: f64 = 0.01;
/// Stop when the position error is below this `[m]`...
const POSITION_TOLERANCE: f64 = 1e-4;
/// ... and the orientation error below this `[rad]`.
const ORIENTATION_TOLERANCE: f64 = 1e-3;
/// Gain of the posture task `[1/s]`.
const POSTURE_GAIN: f64 = 1.0;

struct Args {
    urdf: String,
    frame: String,
    position: Vec3,
    orientation: Option<Quat>,
    base: Base,
    q0: Option<Vec<f64>>,
    max_steps: usize,
    timing: bool,
    replay: Option<String>,
}

/// Parses comma-separated numbers (each may start with `-`).
fn numbers(flag: &str, text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{flag}: `{s}` is not a finite number"))
        })
        .collect()
}

fn parse_args(args: Vec<String>) -> Result<Args, String> {
    let mut urdf = None;
    let (mut frame, mut target, mut base, mut q0) = (None, None, Base::FIXED, None);
    let (mut max_steps, mut timing, mut replay) = (3000, false, None);
    let mut it = args.into_iter();
    while let Some(arg) = it.next() {
        // `--flag value` and `--flag=value`; a value may start with `-`.
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f.to_string(), Some(v.to_string())),
            _ => (arg.clone(), None),
        };
        let mut value = || {
            inline
                .clone()
                .or_else(|| it.next())
                .ok_or_else(|| format!("{flag} needs a value"))
        };
        match flag.as_str() {
            "--frame" => frame = Some(value()?),
            "--target" => {
                let v = numbers("--target", &value()?)?;
                target = Some(match v.as_slice() {
                    &[x, y, z] => (Vec3::new(x, y, z), None),
                    &[x, y, z, qx, qy, qz, qw] => {
                        let q = Quat::new(qw, qx, qy, qz);
                        if q.norm() <= 1e-12 {
                            return Err("--target: the quaternion qx,qy,qz,qw has zero norm".into());
                        }
                        (Vec3::new(x, y, z), Some(q.normalized()))
                    }
                    other => {
                        return Err(format!(
                            "--target: expected 3 numbers (x,y,z) or 7 (x,y,z,qx,qy,qz,qw), got {}",
                            other.len()
                        ));
                    }
                });
            }
            "--base" => {
                base = match value()?.as_str() {
                    "fixed" => Base::FIXED,
                    "planar" => Base::Planar { height: 0.0 },
                    "diff" => Base::DifferentialDrive { height: 0.0 },
                    other => return Err(format!("--base: `{other}` is not fixed, planar or diff")),
                }
            }
            "--q0" => q0 = Some(numbers("--q0", &value()?)?),
            "--max-steps" => {
                let v = value()?;
                max_steps = v
                    .parse()
                    .map_err(|_| format!("--max-steps: `{v}` is not a whole number"))?;
            }
            "--timing" if inline.is_none() => timing = true,
            "--replay" => replay = Some(value()?),
            other if other.starts_with("--") => return Err(format!("unknown option `{other}`; {USAGE}")),
            _ if urdf.is_none() => urdf = Some(arg),
            _ => return Err(format!("unexpected argument `{arg}`; {USAGE}")),
        }
    }
    let (position, orientation) = target.ok_or(format!("--target is required; {USAGE}"))?;
    Ok(Args {
        urdf: urdf.ok_or(format!("no URDF file given; {USAGE}"))?,
        frame: frame.ok_or(format!("--frame is required; {USAGE}"))?,
        position,
        orientation,
        base,
        q0,
        max_steps,
        timing,
        replay,
    })
}

/// The position error `[m]` and orientation error `[rad]` (the angle of
/// target⁻¹·current; `None` without an orientation target) of `current`.
fn errors(current: &Pose, position: Vec3, orientation: Option<Quat>) -> (f64, Option<f64>) {
    let ep = (position - current.translation).norm();
    let eo = orientation.map(|t| (t.conjugate() * current.quat()).angle());
    (ep, eo)
}

fn converged((ep, eo): (f64, Option<f64>)) -> bool {
    ep < POSITION_TOLERANCE && eo.is_none_or(|e| e < ORIENTATION_TOLERANCE)
}

/// Time between two replay frames `[s]` (25 frames per second).
const REPLAY_PERIOD: f64 = 0.04;

fn run(args: Args) -> Result<serde_json::Value, String> {
    let model = Model::from_urdf_file(&args.urdf, args.base).map_err(|e| match e {
        taskstack::Error::Io { .. } => e.to_string(),
        _ => format!("{}: {e}", args.urdf),
    })?;
    let frame = model.frame(&args.frame).map_err(|e| e.to_string())?;
    let q0 = match args.q0 {
        None => model.neutral(),
        Some(q0) => {
            if q0.len() != model.nq() {
                return Err(format!(
                    "--q0: expected {} values ({}), got {}",
                    model.nq(),
                    model.joint_names().join(", "),
                    q0.len()
                ));
            }
            for ((v, l), name) in q0.iter().zip(model.joint_limits()).zip(model.joint_names()) {
                if *v < l.lower || *v > l.upper {
                    return Err(format!(
                        "--q0: {name} = {v} is outside its limits [{}, {}]",
                        l.lower, l.upper
                    ));
                }
            }
            q0
        }
    };

    let mut limits = JointLimits::from_model(&model, DEFAULT_POSITION_GAIN).map_err(|e| e.to_string())?;
    limits = match args.base {
        Base::Planar { .. } => limits.with_base_speeds([1.0, 1.0, 1.0]),
        Base::DifferentialDrive { .. } => limits.with_base_speeds([1.0, 0.0, 1.0]),
        _ => Ok(limits),
    }
    .map_err(|e| e.to_string())?;
    let target = Pose::from_parts(args.position, args.orientation.unwrap_or(Quat::IDENTITY));
    let axes = if args.orientation.is_some() {
        Axes::ALL
    } else {
        Axes::POSITION
    };
    let task = PoseTask::global(frame, target)
        .with_axes(axes)
        .map_err(|e| e.to_string())?;
    let posture = PostureTask::new(&model, &q0).map_err(|e| e.to_string())?;
    let mut stack: Stack<Configuration> = Stack::new(model.nv()).map_err(|e| e.to_string())?;
    let level = stack.add_level("limits");
    stack
        .add_constraint(level, "joint limits", limits)
        .map_err(|e| e.to_string())?;
    let level = stack.add_level("reach");
    stack
        .add_task(level, args.frame.clone(), task, DEFAULT_GAIN)
        .map_err(|e| e.to_string())?;
    let level = stack.add_level("posture");
    stack
        .add_task(level, "posture", posture, POSTURE_GAIN)
        .map_err(|e| e.to_string())?;

    let options = SolveOptions::default();
    let mut q = q0;
    let mut config = model.configure(&q).map_err(|e| e.to_string())?;
    let mut steps = 0;
    let mut cycles_us = Vec::with_capacity(args.max_steps);
    let mut err = errors(
        &config.world_from(frame).map_err(|e| e.to_string())?,
        args.position,
        args.orientation,
    );
    // The replay: the URDF's collision primitives, links without any drawn
    // as capsules between their joint origins, 25 frames per second.
    let mut replay = match &args.replay {
        Some(_) => {
            let shapes = RobotShapes::from_model(&model).map_err(|e| e.to_string())?;
            let shapes = link_capsules(&model, &shapes, 0.03).map_err(|e| e.to_string())?;
            Some((Recorder::new(format!("reach: {}", args.frame)), shapes))
        }
        None => None,
    };
    let mut record = |t: f64, config: &Configuration| -> Result<(), String> {
        if let Some((recorder, shapes)) = &mut replay
            && recorder.due(t, REPLAY_PERIOD)
        {
            recorder.start_frame(t).map_err(|e| e.to_string())?;
            recorder.robot(config, shapes).map_err(|e| e.to_string())?;
            let tool = config.world_from(frame).map_err(|e| e.to_string())?;
            recorder
                .point(&args.frame, PointKind::Tool, tool.translation)
                .map_err(|e| e.to_string())?;
            recorder
                .point("target", PointKind::Target, args.position)
                .map_err(|e| e.to_string())?;
            recorder.label("reach");
        }
        Ok(())
    };
    record(0.0, &config)?;
    while steps < args.max_steps && !converged(err) {
        let t0 = Instant::now();
        let solution = stack.solve(&config, &options).map_err(|e| e.to_string())?;
        model
            .integrate_in_place(&mut q, &solution.qdot, DT)
            .map_err(|e| e.to_string())?;
        config.update(&model, &q).map_err(|e| e.to_string())?;
        cycles_us.push(t0.elapsed().as_secs_f64() * 1e6);
        steps += 1;
        record(steps as f64 * DT, &config)?;
        err = errors(
            &config.world_from(frame).map_err(|e| e.to_string())?,
            args.position,
            args.orientation,
        );
    }
    if let (Some(file), Some((recorder, _))) = (&args.replay, &replay) {
        std::fs::write(file, recorder.html()).map_err(|e| format!("--replay: {file}: {e}"))?;
        let map = std::path::Path::new(file).with_extension("svg");
        std::fs::write(&map, recorder.map_svg()).map_err(|e| format!("--replay: {}: {e}", map.display()))?;
    }
    if args.timing {
        cycles_us.sort_by(f64::total_cmp);
        match cycles_us.get(cycles_us.len() / 2) {
            Some(median) => eprintln!(
                "reach: median cycle {median:.1} µs over {} cycles ({} variables)",
                cycles_us.len(),
                model.nv()
            ),
            None => eprintln!("reach: no cycle run (already at the target)"),
        }
    }

    let pose = config.world_from(frame).map_err(|e| e.to_string())?;
    let quat = pose.quat();
    let mut joints: Vec<String> = model.joint_names().to_vec();
    joints.extend(model.mimic_joints().map(|(name, ..)| name.to_string()));
    let mut values = q.clone();
    values.extend(model.mimic_values(&q).map_err(|e| e.to_string())?);
    Ok(json!({
        "joints": joints,
        "q": values,
        "position": pose.translation.to_array(),
        "quaternion_xyzw": [quat.x, quat.y, quat.z, quat.w],
        "error": {"position_m": err.0, "orientation_rad": err.1},
        "steps": steps,
        "converged": converged(err),
    }))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    match parse_args(args).and_then(run) {
        // A closed stdout (`reach … | head`) is an error, not a panic.
        Ok(out) => match writeln!(std::io::stdout().lock(), "{out}") {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("reach: cannot write the result: {e}");
                ExitCode::FAILURE
            }
        },
        Err(e) => {
            eprintln!("reach: {}", e.split_whitespace().collect::<Vec<_>>().join(" "));
            ExitCode::FAILURE
        }
    }
}
