#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod constraints;
pub mod error;
pub mod geometry;
pub mod kinematics;
pub mod reference;
pub mod replay;
pub mod rng;
pub mod robots;
#[cfg(feature = "sim")]
pub mod scenarios;
pub mod sensors;
#[cfg(feature = "sim")]
pub mod sim;
pub mod spatial;
pub mod stack;
pub mod tasks;

pub use error::{Error, Result};
