//! Reads a chain from a URDF and prints the tip's pose and Jacobian as JSON.
//!
//! ```text
//! cargo run --release --example inspect_urdf -- ROBOT.urdf --tip LINK [--root LINK] [--q v1,v2,...]
//! ```
//!
//! The JSON object has `root`, `tip`, `joints` (movable joints, root to
//! tip), `position` `[m]` and `quaternion_xyzw` of the tip in the root frame,
//! and `jacobian` (rows vx vy vz wx wy wz of the tip origin in the root's
//! axes, one column per joint). On bad input it exits with status 1 and one
//! line on stderr saying what is wrong.

use std::process::ExitCode;

mod args;

use args::{InspectArgs, USAGE};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    match InspectArgs::parse(args).and_then(|a| a.run()) {
        Ok(report) => {
            println!(
                "{}",
                serde_json::to_string(&report).expect("plain data serialises")
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            let message = e.to_string();
            eprintln!(
                "inspect_urdf: {}",
                message.split_whitespace().collect::<Vec<_>>().join(" ")
            );
            ExitCode::FAILURE
        }
    }
}
