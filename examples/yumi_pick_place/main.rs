//! The paper's bimanual pick-and-place (section IV.B) on the simulated
//! YuMi-on-Ridgeback, with two people walking by.
//!
//! ```text
//! cargo run --release --example yumi_pick_place -- [--out DIR] [--no-deadline] [--cold] [--noise [--seed S]]
//! ```
//!
//! Prints one line per phase and the summary; writes `log.csv`,
//! `right_ee_world.svg` (the paper's Fig. 5), `relative_pose.svg` (Fig. 6),
//! `distances.svg` (Fig. 7), `summary.json`, `replay.html` (the run in
//! 3-D) and `map.svg` (its top view) into `DIR` (default
//! `target/yumi_pick_place/`). `--no-deadline` lets every solve finish
//! (reproducible on a loaded machine) instead of cutting it at 8 ms.
//! `--cold` solves every cycle without the warm start (each level from
//! nothing instead of the working set it ended the last cycle with), to
//! time the two side by side.
//! `--noise` runs the scene with the safety campaign's sensor noise and
//! dropouts (`taskstack::scenarios::campaign_noise`), seeded with `--seed S`
//! (default 1; `--seed` without `--noise` is an error), each beam's distance
//! smoothed as in the campaign but nothing fed forward, and the
//! nearest-body rows. Exits 0 if the
//! run succeeded, 1 otherwise.

#[path = "../common/figures.rs"]
mod figures;

use std::path::PathBuf;
use std::process::ExitCode;

use taskstack::constraints::Tracking;
use taskstack::robots::yumi_ridgeback::{FOREARM_SAFETY, WRIST_SAFETY};
use taskstack::scenarios::{PickPlaceOptions, PickPlaceScene, campaign_noise, run_pick_place, write_csv};

fn run() -> Result<bool, Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("target/yumi_pick_place");
    let mut options = PickPlaceOptions {
        log: true,
        replay: true,
        ..Default::default()
    };
    let (mut noise, mut seed) = (false, None);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--no-deadline" => options.params.deadline = None,
            "--cold" => options.params.warm_start = false,
            "--noise" => noise = true,
            "--seed" => {
                let s = args.next().ok_or("--seed needs a number")?;
                seed = Some(
                    s.parse::<u64>()
                        .map_err(|_| format!("--seed needs a non-negative integer, got `{s}`"))?,
                );
            }
            other => {
                return Err(format!(
                    "unknown argument `{other}` (try --out DIR, --no-deadline, --cold, --noise, --seed S)"
                )
                .into());
            }
        }
    }
    match (noise, seed) {
        (false, Some(_)) => return Err("--seed seeds the sensor noise: it needs --noise".into()),
        (true, s) => {
            // Each beam's distance smoothed (the campaign's filter), nothing
            // fed forward (the paper's dampers: a fed-forward approach of
            // the scripted people makes the base retreat faster than the
            // arms keep the relative pose), the nearest-body rows.
            options.noise = campaign_noise(s.unwrap_or(1));
            options.params.tracking = Some(Tracking::smoothing_only());
            options.params.nearest_body_rows = true;
        }
        (false, None) => {}
    }
    std::fs::create_dir_all(&out)?;
    let r = run_pick_place(&PickPlaceScene::default(), &options)?;
    for p in &r.phases {
        let status = match (p.reached, p.held_off) {
            (true, false) => "reached",
            (true, true) => "reached (base held off short of its target)",
            (false, _) => "FAILED (timeout)",
        };
        println!(
            "{:<14} {:7.2} s -> {:7.2} s  {status}",
            p.name, p.start_s, p.end_s
        );
    }
    for t in &r.disturbances {
        println!("disturbance at {t:.2} s");
    }
    let log = r.log.as_deref().unwrap_or_default();
    write_csv(
        &mut std::io::BufWriter::new(std::fs::File::create(out.join("log.csv"))?),
        log,
        &r.names.joints,
        &r.names.sensors,
        &r.names.levels,
    )?;
    figures::right_ee_world(&out.join("right_ee_world.svg"), log, &r.phases, &r.disturbances)?;
    figures::relative_pose(&out.join("relative_pose.svg"), log, &r.phases, &r.disturbances)?;
    let safety: Vec<f64> = (0..r.names.sensors.len())
        .map(|i| if i % 8 < 4 { FOREARM_SAFETY } else { WRIST_SAFETY })
        .collect();
    let lidar_min_safety = 0.48 - 0.3932 + 0.20;
    figures::distances(
        &out.join("distances.svg"),
        log,
        &r.phases,
        &r.disturbances,
        &r.names.sensors,
        &safety,
        lidar_min_safety,
    )?;
    if let Some(replay) = &r.replay {
        replay.write(&out)?;
    }
    let summary = serde_json::to_string_pretty(&r.summary())?;
    std::fs::write(out.join("summary.json"), &summary)?;
    println!("{summary}");
    println!("wrote {}", out.display());
    Ok(r.success)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("yumi_pick_place: the run did not succeed (see the summary)");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("yumi_pick_place: {e}");
            ExitCode::FAILURE
        }
    }
}
