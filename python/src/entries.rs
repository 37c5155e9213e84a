//! The entries a model's `Stack` holds: tasks and constraints. Each Python
//! object owns its Rust entry until `Stack.add` moves it into the stack;
//! from then on it is a typed handle into that stack.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use taskstack::kinematics as kin;
use taskstack::stack::{Handle, LevelId};

use crate::convert::{IntoPy, value_error};
use crate::stack::{Entries, Level, Stack};
use crate::tasks::{
    BaseTask, ComTask, FrameTask, JointLimits, PostureTask, RelativeFrameTask, SelfCollision, WorldCollision,
};

type ModelEntries = Entries<kin::Configuration>;

enum State<T> {
    /// Not in a stack yet: the object owns its entry.
    Free(T),
    /// Moved into `stack` behind `handle`.
    Bound { stack: Py<Stack>, handle: Handle<T> },
    /// Only while `Stack.add` moves it.
    Moving,
}

/// An entry's Rust value (or its place in a stack) and its settings.
pub(crate) struct Slot<T> {
    state: State<T>,
    model: kin::Model,
    name: String,
    enabled: bool,
    weight: f64,
    gain: f64,
}

impl<T: Send + Sync + 'static> Slot<T> {
    pub(crate) fn new(model: &kin::Model, name: String, gain: f64, value: T) -> Self {
        Slot {
            state: State::Free(value),
            model: model.clone(),
            name,
            enabled: true,
            weight: 1.0,
            gain,
        }
    }

    pub(crate) fn model(&self) -> &kin::Model {
        &self.model
    }

    /// Runs `f` on the entry, wherever it lives.
    pub(crate) fn with<R>(&self, py: Python<'_>, f: impl FnOnce(&T) -> PyResult<R>) -> PyResult<R> {
        match &self.state {
            State::Free(t) => f(t),
            State::Bound { stack, handle } => {
                let stack = stack.try_borrow(py)?;
                f(stack.model_entries()?.get(*handle))
            }
            State::Moving => Err(value_error("the entry is being moved into a stack")),
        }
    }

    /// Runs `f` on the entry, mutably, wherever it lives.
    pub(crate) fn with_mut<R>(
        &mut self,
        py: Python<'_>,
        f: impl FnOnce(&mut T) -> PyResult<R>,
    ) -> PyResult<R> {
        match &mut self.state {
            State::Free(t) => f(t),
            State::Bound { stack, handle } => {
                let mut stack = stack.try_borrow_mut(py)?;
                f(stack.model_stack()?.0.get_mut(*handle))
            }
            State::Moving => Err(value_error("the entry is being moved into a stack")),
        }
    }

    fn with_stack<R>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut ModelEntries, Handle<T>) -> PyResult<R>,
    ) -> PyResult<Option<R>> {
        match &self.state {
            State::Bound { stack, handle } => {
                let mut stack = stack.try_borrow_mut(py)?;
                Ok(Some(f(stack.model_stack()?.0, *handle)?))
            }
            _ => Ok(None),
        }
    }

    pub(crate) fn name(&self) -> &str {
        &self.name
    }

    pub(crate) fn in_stack(&self) -> bool {
        matches!(self.state, State::Bound { .. })
    }

    pub(crate) fn enabled(&self) -> bool {
        self.enabled
    }

    pub(crate) fn set_enabled(&mut self, py: Python<'_>, on: bool) -> PyResult<()> {
        self.with_stack(py, |s, h| {
            s.set_enabled(h, on);
            Ok(())
        })?;
        self.enabled = on;
        Ok(())
    }

    pub(crate) fn weight(&self) -> f64 {
        self.weight
    }

    pub(crate) fn set_weight(&mut self, py: Python<'_>, w: f64) -> PyResult<()> {
        check_weight(w)?;
        self.with_stack(py, |s, h| s.set_weight(h, w).py())?;
        self.weight = w;
        Ok(())
    }

    pub(crate) fn gain(&self) -> f64 {
        self.gain
    }
}

impl<T: taskstack::stack::Task<kin::Configuration> + Send + Sync + 'static> Slot<T> {
    pub(crate) fn set_gain(&mut self, py: Python<'_>, gain: f64) -> PyResult<()> {
        check_gain(gain)?;
        self.with_stack(py, |s, h| s.set_gain(h, gain).py())?;
        self.gain = gain;
        Ok(())
    }
}

pub(crate) fn check_gain(gain: f64) -> PyResult<()> {
    if gain.is_finite() && gain >= 0.0 {
        Ok(())
    } else {
        Err(value_error(format!("gain: must be finite and ≥ 0, got {gain}")))
    }
}

fn check_weight(w: f64) -> PyResult<()> {
    if w.is_finite() && w > 0.0 {
        Ok(())
    } else {
        Err(value_error(format!(
            "weight: must be finite and positive, got {w}"
        )))
    }
}

/// A Python entry class: its slot and how its value goes into a stack.
pub(crate) trait Entry: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::False> {
    type Item: Send + Sync + 'static;
    fn slot_mut(&mut self) -> &mut Slot<Self::Item>;
    /// Places `item` in `stack` (as a task with `gain`, or as a constraint).
    fn place(
        stack: &mut ModelEntries,
        level: LevelId,
        name: &str,
        item: Self::Item,
        gain: f64,
    ) -> taskstack::Result<Handle<Self::Item>>;
}

fn add_as<'py, E: Entry>(
    stack: &Bound<'py, Stack>,
    level: &Level,
    entry: &Bound<'py, E>,
    name: Option<String>,
    weight: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut e = entry.try_borrow_mut()?;
    let mut s = stack.try_borrow_mut()?;
    let id = s.check_model_level(level)?;
    let (entries, model) = s.model_stack()?;
    let slot = e.slot_mut();
    if slot.model.id() != model.id() {
        return Err(value_error(format!(
            "`{}` was built for another model than the stack's (`{}`)",
            slot.name,
            model.name()
        )));
    }
    if let Some(w) = weight {
        check_weight(w)?;
    }
    let item = match std::mem::replace(&mut slot.state, State::Moving) {
        State::Free(item) => item,
        other => {
            slot.state = other;
            return Err(value_error(format!(
                "`{}` is already in a stack (make a new entry to add another)",
                slot.name
            )));
        }
    };
    let name = name.unwrap_or_else(|| slot.name.clone());
    // The level and the gain were checked: placing cannot fail.
    let handle = E::place(entries, id, &name, item, slot.gain).py()?;
    entries.set_enabled(handle, slot.enabled);
    let w = weight.unwrap_or(slot.weight);
    entries.set_weight(handle, w).py()?;
    slot.weight = w;
    slot.name = name;
    slot.state = State::Bound {
        stack: stack.clone().unbind(),
        handle,
    };
    Ok(entry.clone().into_any())
}

/// `Stack.add`: dispatches on the entry's class.
pub(crate) fn add<'py>(
    stack: &Bound<'py, Stack>,
    level: &Level,
    entry: &Bound<'py, PyAny>,
    name: Option<String>,
    weight: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    macro_rules! try_class {
        ($($ty:ty),*) => {
            $(if let Ok(e) = entry.cast::<$ty>() {
                return add_as(stack, level, e, name, weight);
            })*
        };
    }
    try_class!(
        FrameTask,
        RelativeFrameTask,
        BaseTask,
        PostureTask,
        ComTask,
        JointLimits,
        SelfCollision,
        WorldCollision
    );
    Err(PyTypeError::new_err(format!(
        "Stack.add takes a task or constraint (FrameTask, RelativeFrameTask, BaseTask, PostureTask, \
         ComTask, JointLimits, SelfCollision, WorldCollision), got {}; use add_rows for plain rows",
        entry.get_type()
    )))
}

/// The `Entry` impl and the Python methods of an entry class: the common
/// ``name``, ``in_stack``, ``enabled``, ``weight`` (and ``gain`` for a
/// task), then the class's own.
macro_rules! entry_methods {
    (@place task, $stack:ident, $level:ident, $name:ident, $item:ident, $gain:ident) => {
        $stack.add_task($level, $name, $item, $gain)
    };
    (@place constraint, $stack:ident, $level:ident, $name:ident, $item:ident, $gain:ident) => {{
        let _ = $gain;
        $stack.add_constraint($level, $name, $item)
    }};
    (@emit $kind:ident, $ty:ty, $item_ty:ty, { $($body:tt)* }) => {
        impl crate::entries::Entry for $ty {
            type Item = $item_ty;
            fn slot_mut(&mut self) -> &mut crate::entries::Slot<$item_ty> {
                &mut self.slot
            }
            fn place(
                stack: &mut crate::stack::Entries<taskstack::kinematics::Configuration>,
                level: taskstack::stack::LevelId,
                name: &str,
                item: $item_ty,
                gain: f64,
            ) -> taskstack::Result<taskstack::stack::Handle<$item_ty>> {
                crate::entries::entry_methods!(@place $kind, stack, level, name, item, gain)
            }
        }

        #[pymethods]
        impl $ty {
            /// The entry's name in its stack.
            #[getter]
            fn name(&self) -> &str {
                self.slot.name()
            }

            /// True once the entry is in a stack (``Stack.add``).
            #[getter]
            fn in_stack(&self) -> bool {
                self.slot.in_stack()
            }

            /// Whether the entry takes part in the solve (default True).
            #[getter]
            fn enabled(&self) -> bool {
                self.slot.enabled()
            }

            #[setter]
            fn set_enabled(&mut self, py: Python<'_>, on: bool) -> PyResult<()> {
                crate::convert::guard(|| self.slot.set_enabled(py, on))
            }

            /// Weight of the entry's squared violations inside its level
            /// (default 1).
            #[getter]
            fn weight(&self) -> f64 {
                self.slot.weight()
            }

            #[setter]
            fn set_weight(&mut self, py: Python<'_>, w: f64) -> PyResult<()> {
                crate::convert::guard(|| self.slot.set_weight(py, w))
            }

            $($body)*
        }
    };
    (task $ty:ty, $item_ty:ty, { $($body:tt)* }) => {
        crate::entries::entry_methods!(@emit task, $ty, $item_ty, {
            /// The task's feedback gain K [1/s]: its rows are
            /// ``J·q̇ = K·e``.
            #[getter]
            fn gain(&self) -> f64 {
                self.slot.gain()
            }

            #[setter]
            fn set_gain(&mut self, py: Python<'_>, gain: f64) -> PyResult<()> {
                crate::convert::guard(|| self.slot.set_gain(py, gain))
            }

            $($body)*
        });
    };
    (constraint $ty:ty, $item_ty:ty, { $($body:tt)* }) => {
        crate::entries::entry_methods!(@emit constraint, $ty, $item_ty, { $($body)* });
    };
}

pub(crate) use entry_methods;
