//! The JSON problem reader on arbitrary text, and a solve of what it
//! accepts, with both solvers: an error or an answer, never a panic, and a
//! finite q̇ whenever it answers.
#![no_main]

use libfuzzer_sys::fuzz_target;
use taskstack::stack::{Method, Problem, SolveOptions};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(problem) = Problem::from_json(text) else {
        return;
    };
    for method in [Method::ActiveSet, Method::Clarabel] {
        let options = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        if let Ok(s) = problem.solve(&options) {
            assert!(s.qdot.iter().all(|v| v.is_finite()), "non-finite q̇");
        }
    }
});
