//! Robot models shipped with the crate, so that tests, benchmarks and
//! examples all build the same robot.

pub mod yumi_ridgeback;
