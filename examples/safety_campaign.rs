//! The safety campaign: the pick-and-place run N times with randomised
//! people walking past the robot's route, sensor noise and dropouts
//! (`taskstack::scenarios::run_campaign`; the people are described in
//! `src/scenarios/campaign.rs`), judged on ground truth.
//!
//! ```text
//! cargo run --release --example safety_campaign -- [--runs N] [--seed S] [--out DIR]
//!     [--threads T] [--deadline] [--lidar-sigma M] [--tof-sigma M] [--dropout P] [--no-tracking]
//!     [--no-body-rows] [--walkers-stay] [--sweep]
//! ```
//!
//! - `--runs N` (default 200) runs with the seeds `S, S+1, …` (`--seed`,
//!   default 1); `--seed S --runs 1` replays one run exactly.
//! - `--threads T` (default: the available parallelism, at most 2) runs one
//!   run per thread.
//! - `--deadline` gives each solve the 8 ms control period (default: no
//!   deadline, so that a run replays the same on any machine).
//! - `--lidar-sigma`, `--tof-sigma`, `--dropout` change the sensor noise
//!   (defaults 0.04 m, 0.001 m, 0.01: the campaign's).
//! - `--no-tracking` runs the paper's plain dampers, without the
//!   moving-obstacle feed-forward and the filtered distances;
//!   `--no-body-rows` without the rows on the body nearest each sensed
//!   point; `--walkers-stay` keeps people whom furniture stops standing
//!   there (instead of lingering 2–10 s and walking on).
//! - writes `DIR/summary.json` and `DIR/runs.json` (every run's figures and
//!   people) into `DIR` (default `target/safety_campaign/`); with
//!   `--runs 1`, also the run's `replay.html`, `map.svg` and `log.csv`
//!   (the example's per-cycle columns).
//! - `--sweep` instead runs the head-on limit (`docs/DESIGN.md#head-on`): a person walking
//!   straight at the standing robot's base (from the front) and at its right
//!   arm (from the side), 0.1, 0.2, … 1.5 m/s until ground-truth contact,
//!   with the plain dampers and with the feed-forward, side by side;
//!   prints and writes `DIR/sweep.json`.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use taskstack::scenarios::{CampaignOptions, SweepTarget, run_campaign, run_sweep, summarise, write_csv};

fn bar(done: usize, total: usize) {
    let width = 30;
    let filled = (done * width).checked_div(total).unwrap_or(width);
    let mut err = std::io::stderr().lock();
    let _ = write!(
        err,
        "\r[{}{}] {done}/{total}",
        "#".repeat(filled),
        " ".repeat(width - filled)
    );
    if done == total {
        let _ = writeln!(err);
    }
    let _ = err.flush();
}

fn run() -> Result<bool, Box<dyn std::error::Error>> {
    let mut options = CampaignOptions {
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()).min(2),
        ..Default::default()
    };
    let mut out = PathBuf::from("target/safety_campaign");
    let mut sweep = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--runs" => options.runs = value("--runs")?.parse()?,
            "--seed" => options.seed = value("--seed")?.parse()?,
            "--threads" => options.threads = value("--threads")?.parse::<usize>()?.max(1),
            "--out" => out = PathBuf::from(value("--out")?),
            "--deadline" => options.deadline = true,
            "--lidar-sigma" => options.noise.lidar_sigma = value("--lidar-sigma")?.parse()?,
            "--tof-sigma" => options.noise.tof_sigma = value("--tof-sigma")?.parse()?,
            "--dropout" => options.noise.dropout = value("--dropout")?.parse()?,
            "--sweep" => sweep = true,
            "--no-tracking" => options.tracking = false,
            "--no-body-rows" => options.nearest_body_rows = false,
            "--walkers-stay" => options.walkers_stay = true,
            other => {
                return Err(format!("unknown argument `{other}` (see the example's docs)").into());
            }
        }
    }
    std::fs::create_dir_all(&out)?;
    if sweep {
        let mut results = Vec::new();
        let cases = [false, true]
            .into_iter()
            .flat_map(|t| [(SweepTarget::BaseFront, t), (SweepTarget::RightArmSide, t)]);
        for (target, tracking) in cases {
            let r = run_sweep(target, 0.1, 1.5, tracking)?;
            let how = if tracking {
                "campaign controller"
            } else {
                "plain dampers"
            };
            for t in &r.trials {
                println!(
                    "{target:?} ({how}) {:.1} m/s: {} min clearance {:.4} m, deepest incursion {:.4} m, base pushed {:.3} m, {:.1} s",
                    t.speed_m_s,
                    match &t.contact_body {
                        Some(b) => format!("CONTACT ({b}),"),
                        None if t.contact => "CONTACT,".to_string(),
                        None => "no contact,".to_string(),
                    },
                    t.min_clearance_m,
                    t.deepest_incursion_m,
                    t.base_displacement_m,
                    t.sim_time_s
                );
            }
            match r.limit_speed_m_s {
                Some(v) => println!("{target:?} ({how}): contact from {v:.1} m/s"),
                None => println!("{target:?} ({how}): no contact up to 1.5 m/s"),
            }
            results.push(r);
        }
        std::fs::write(out.join("sweep.json"), serde_json::to_string_pretty(&results)?)?;
        println!("wrote {}", out.join("sweep.json").display());
        return Ok(true);
    }
    eprintln!(
        "{} runs from seed {} on {} thread(s), deadline {}, noise lidar {} m, ToF {} m, dropout {}",
        options.runs,
        options.seed,
        options.threads,
        if options.deadline { "8 ms" } else { "off" },
        options.noise.lidar_sigma,
        options.noise.tof_sigma,
        options.noise.dropout
    );
    let start = std::time::Instant::now();
    // One run (`--runs 1`) is recorded as a replay and a log.
    options.replay = options.runs == 1;
    options.log = options.runs == 1;
    let outcomes = run_campaign(&options, bar)?;
    if let Some((log, names)) = outcomes.first().and_then(|o| o.log.as_ref()) {
        let path = out.join("log.csv");
        write_csv(
            &mut std::io::BufWriter::new(std::fs::File::create(&path)?),
            log,
            &names.joints,
            &names.sensors,
            &names.levels,
        )?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(replay) = outcomes.first().and_then(|o| o.replay.as_ref()) {
        replay.write(&out)?;
        eprintln!(
            "wrote {} and {}",
            out.join("replay.html").display(),
            out.join("map.svg").display()
        );
    }
    let summary = summarise(&options, &outcomes);
    let text = serde_json::to_string_pretty(&summary)?;
    println!("{text}");
    std::fs::write(out.join("summary.json"), &text)?;
    std::fs::write(out.join("runs.json"), serde_json::to_string_pretty(&outcomes)?)?;
    eprintln!(
        "{:.0} s wall; wrote {} and {}",
        start.elapsed().as_secs_f64(),
        out.join("summary.json").display(),
        out.join("runs.json").display()
    );
    Ok(summary.collisions == 0 && summary.nonfinite_commands == 0)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
