//! The paper's bimanual pick-and-place (section IV.B) on the simulated
//! YuMi-on-Ridgeback with two people walking by.
//!
//! ```text
//! cargo run --release --example yumi_pick_place [-- --out DIR]
//! ```
use taskstack::scenarios::{PickPlaceOptions, PickPlaceScene, run_pick_place};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let mut options = PickPlaceOptions {
        log: true,
        ..Default::default()
    };
    if std::env::args().any(|a| a == "--no-deadline") {
        options.params.deadline = None;
    }
    let r = run_pick_place(&PickPlaceScene::default(), &options)?;
    let log = r.log.as_ref().unwrap();
    let mut f = std::fs::File::create("/tmp/pp_log.csv")?;
    taskstack::scenarios::write_csv(&mut f, log, &r.names.0, &r.names.1, &r.names.2)?;
    for p in &r.phases {
        println!(
            "{:<14} {:7.2} s -> {:7.2} s  reached {}",
            p.name, p.start_s, p.end_s, p.reached
        );
    }
    println!("{}", serde_json::to_string_pretty(&r.summary())?);
    println!("wall time {:?}", t0.elapsed());
    Ok(())
}
