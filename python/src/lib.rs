//! Python bindings of `taskstack`: strictly prioritised (hierarchical)
//! velocity-level robot control. The Python package `taskstack` re-exports
//! this extension module (`taskstack._taskstack`); see `python/README.md`.

mod convert;
mod entries;
mod model;
mod stack;
mod tasks;

use pyo3::prelude::*;

/// The compiled part of the `taskstack` package.
#[pymodule]
fn _taskstack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<model::Configuration>()?;
    m.add_class::<stack::Stack>()?;
    m.add_class::<stack::Level>()?;
    m.add_class::<stack::RowsEntry>()?;
    m.add_class::<stack::Solution>()?;
    m.add_class::<stack::LevelReport>()?;
    m.add_class::<tasks::FrameTask>()?;
    m.add_class::<tasks::RelativeFrameTask>()?;
    m.add_class::<tasks::BaseTask>()?;
    m.add_class::<tasks::PostureTask>()?;
    m.add_class::<tasks::ComTask>()?;
    m.add_class::<tasks::JointLimits>()?;
    m.add_class::<tasks::SelfCollision>()?;
    m.add_class::<tasks::WorldCollision>()?;
    m.add_function(wrap_pyfunction!(stack::solve_problem, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
