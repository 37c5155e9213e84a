#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod error;
pub mod kinematics;
pub mod robots;
pub mod spatial;
pub mod stack;
pub mod tasks;

pub use error::{Error, Result};
