//! Finds a collision-free start ("home") pose for the YuMi's arms by running
//! the controller itself: joint limits ≻ self-collision (with a 0.06 m safety
//! distance) ≻ both tool poses, from a bent-arm seed, until it settles.
//! The result is committed as `yumi_ridgeback::HOME_Q`.
//!
//! ```text
//! cargo run --release --example find_home_pose
//! ```

use taskstack::robots::yumi_ridgeback::{Controller, ControllerParams, home_tool_poses_in_body};
use taskstack::sensors::Readings;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A long period: this is an offline search, not a real-time loop.
    let params = ControllerParams {
        self_safety_distance: 0.06,
        period: 1.0,
        ..Default::default()
    };
    let mut c = Controller::new(params)?;
    let n = c.model().dof();
    let seed_arm = [0.0, -1.2, 0.0, 0.4, 0.0, 0.8, 0.0];
    let mut q = vec![0.0; n];
    for (range, sign) in [
        (taskstack::robots::yumi_ridgeback::LEFT_ARM, 1.0),
        (taskstack::robots::yumi_ridgeback::RIGHT_ARM, -1.0),
    ] {
        for (i, j) in range.enumerate() {
            q[j] = if i == 0 || i == 2 || i == 4 || i == 6 {
                sign * seed_arm[i]
            } else {
                seed_arm[i]
            };
        }
    }
    let config = c.configure(&q)?.clone();
    // Local tasks (in {m}): the base stays where it is.
    let base_from_body = c.base_from_body();
    let (left, right) = home_tool_poses_in_body();
    let h = c.handles();
    c.stack_mut()
        .get_mut(h.local_l)
        .set_target(base_from_body * left)?;
    c.stack_mut()
        .get_mut(h.local_r)
        .set_target(base_from_body * right)?;
    c.stack_mut().set_enabled(h.local_l, true);
    c.stack_mut().set_enabled(h.local_r, true);
    let _ = config;
    let readings = Readings::empty(c.sensors().beam_count());
    let dt = 0.02;
    for k in 0..3000 {
        let report = c.step(&q, &readings)?;
        for (q, v) in q.iter_mut().zip(&report.solution.qdot) {
            *q += v * dt;
        }
        let speed = report.solution.qdot.iter().map(|v| v * v).sum::<f64>().sqrt();
        if k % 250 == 0 || speed < 1e-7 {
            let slacks: Vec<String> = report
                .solution
                .levels
                .iter()
                .map(|l| {
                    format!(
                        "{:.2e} {:?} {} it{}",
                        l.slack_norm, l.status, l.rows, l.iterations
                    )
                })
                .collect();
            println!("step {k}: |qdot| {speed:.2e}, slacks {slacks:?}");
        }
        if speed < 1e-7 {
            break;
        }
    }
    let arm = |r: std::ops::Range<usize>| {
        q[r].iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("left  [{}]", arm(taskstack::robots::yumi_ridgeback::LEFT_ARM));
    println!("right [{}]", arm(taskstack::robots::yumi_ridgeback::RIGHT_ARM));
    Ok(())
}
