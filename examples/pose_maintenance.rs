//! The paper's pose-maintenance experiment (section IV.C) on the simulated
//! YuMi-on-Ridgeback: the robot holds the object while a person walks at its
//! base and around it.
//!
//! ```text
//! cargo run --release --example pose_maintenance -- [--out DIR] [--no-deadline]
//! ```
//!
//! Prints one line per close approach and the summary; writes
//! `summary.json`, `tool_errors.svg` (right tool position and orientation
//! errors), `relative_errors.svg` (relative pose errors) and
//! `base_and_clearance.svg` (base displacement and the person's gap to the
//! base outline), `replay.html` (the run in 3-D) and `map.svg` (its top
//! view) into `DIR` (default `target/pose_maintenance/`).
//! `--no-deadline` lets every solve finish (reproducible on a loaded
//! machine) instead of cutting it at 8 ms.

#[path = "common/figures.rs"]
mod figures;

use std::path::PathBuf;
use std::process::ExitCode;

use taskstack::scenarios::{PoseMaintenanceOptions, run_pose_maintenance};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("target/pose_maintenance");
    let mut options = PoseMaintenanceOptions {
        replay: true,
        ..Default::default()
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--no-deadline" => options.params.deadline = None,
            other => return Err(format!("unknown argument `{other}` (try --out DIR, --no-deadline)").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let r = run_pose_maintenance(&options)?;
    println!("grasped at {:.2} s; ran {:.2} s", r.grasp_s, r.sim_time_s);
    println!("approach   closest gap to the outline    base moved");
    for a in &r.approaches {
        println!(
            "{:6.1} s   {:6.3} m at {:6.2} s          {:6.3} m",
            a.scheduled_s, a.min_gap_m, a.at_s, a.base_displacement_m
        );
    }
    if let Some(replay) = &r.replay {
        replay.write(&out)?;
    }
    let s = &r.series;
    figures::errors(
        &out.join("tool_errors.svg"),
        &s.t,
        &[
            ("position [m]", s.right_position_m.clone()),
            ("orientation [rad]", s.right_orientation_rad.clone()),
        ],
        "Right tool pose error in {w}",
        "error (log10)",
        true,
    )?;
    figures::errors(
        &out.join("relative_errors.svg"),
        &s.t,
        &[
            ("position [m]", s.relative_position_m.clone()),
            ("orientation [rad]", s.relative_orientation_rad.clone()),
        ],
        "Relative pose error (left tool in {r})",
        "error (log10)",
        true,
    )?;
    figures::errors(
        &out.join("base_and_clearance.svg"),
        &s.t,
        &[
            ("base displacement [m]", s.base_displacement_m.clone()),
            (
                "person to base outline [m] (drawn at most 1 m)",
                s.person_gap_m.iter().map(|g| g.min(1.0)).collect(),
            ),
        ],
        "Base displacement and the person's clearance",
        "[m]",
        false,
    )?;
    let summary = serde_json::to_string_pretty(&r.summary())?;
    std::fs::write(out.join("summary.json"), &summary)?;
    println!("{summary}");
    println!("wrote {}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pose_maintenance: {e}");
            ExitCode::FAILURE
        }
    }
}
