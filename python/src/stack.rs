//! `Stack`, its levels and row entries, the solution, and `solve_problem`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use taskstack::kinematics::{self as kin, Configuration as Config};
use taskstack::stack::{
    self as st, Constraint, Handle, LevelId, LevelReport as Report, Method, Problem, Rows, SolveOptions, Task,
};

use crate::convert::{Array, IntoPy, bounds, finite, guard, matrix, matrix_array, value_error, vector_n};
use crate::entries;
use crate::model::{Configuration, Model};

static NEXT_STACK: AtomicU64 = AtomicU64::new(1);

/// A [`st::Stack`] that only ever holds entries that are `Send + Sync`.
///
/// The core crate's `Stack<C>` boxes its entries as `dyn Task<C>` /
/// `dyn Constraint<C>`, which carry no `Send`/`Sync` bound, so the stack is
/// neither; a Python class must be both. Every entry goes in through
/// [`Entries::add_task`], [`Entries::add_constraint`] or
/// [`Entries::add_rows`], which require `Send + Sync`, and no other path to
/// the stack's `add_*` methods exists, so every boxed value is `Send + Sync`
/// and so is the whole.
pub(crate) struct Entries<C>(st::Stack<C>);

// SAFETY: see the type's documentation: the only values the inner stack
// owns that are not plainly `Send + Sync` are its boxed entries, and each of
// them was added with a `Send + Sync` bound. `C` is `()` or
// `Configuration`, both `Send + Sync`, and the stack holds no `C`.
unsafe impl<C> Send for Entries<C> {}
// SAFETY: as above; shared access (`&Entries`) only reads the entries.
unsafe impl<C> Sync for Entries<C> {}

impl<C: 'static> Entries<C> {
    fn new(n: usize) -> PyResult<Self> {
        Ok(Entries(st::Stack::new(n).py()?))
    }

    pub(crate) fn add_task<T: Task<C> + Send + Sync>(
        &mut self,
        level: LevelId,
        name: &str,
        task: T,
        gain: f64,
    ) -> taskstack::Result<Handle<T>> {
        self.0.add_task(level, name, task, gain)
    }

    pub(crate) fn add_constraint<T: Constraint<C> + Send + Sync>(
        &mut self,
        level: LevelId,
        name: &str,
        constraint: T,
    ) -> taskstack::Result<Handle<T>> {
        self.0.add_constraint(level, name, constraint)
    }

    fn add_rows(&mut self, level: LevelId, name: &str, rows: Rows) -> taskstack::Result<Handle<Rows>> {
        self.0.add_rows(level, name, rows)
    }

    pub(crate) fn get<T: 'static>(&self, h: Handle<T>) -> &T {
        self.0.get(h)
    }

    pub(crate) fn get_mut<T: 'static>(&mut self, h: Handle<T>) -> &mut T {
        self.0.get_mut(h)
    }

    pub(crate) fn set_enabled<T>(&mut self, h: Handle<T>, on: bool) {
        self.0.set_enabled(h, on)
    }

    pub(crate) fn set_weight<T>(&mut self, h: Handle<T>, w: f64) -> taskstack::Result<()> {
        self.0.set_weight(h, w)
    }

    pub(crate) fn set_gain<T: Task<C>>(&mut self, h: Handle<T>, gain: f64) -> taskstack::Result<()> {
        self.0.set_gain(h, gain)
    }

    fn add_level(&mut self, name: &str) -> LevelId {
        self.0.add_level(name)
    }

    fn set_weights(&mut self, w: &[f64]) -> taskstack::Result<()> {
        self.0.set_weights(w)
    }

    fn set_damping(&mut self, level: LevelId, d: f64) -> taskstack::Result<()> {
        self.0.set_damping(level, d)
    }

    fn solve(&mut self, ctx: &C, options: &SolveOptions) -> taskstack::Result<st::Solution> {
        self.0.solve(ctx, options)
    }

    fn problem(&mut self, ctx: &C) -> taskstack::Result<Problem> {
        self.0.problem(ctx)
    }

    fn n(&self) -> usize {
        self.0.n()
    }
}

enum Kind {
    Rows(Entries<()>),
    Model {
        stack: Entries<Config>,
        model: kin::Model,
    },
}

/// A priority stack: levels, highest priority first, each holding rows
/// ``lo ≤ A·q̇ ≤ hi``, tasks and constraints.
///
/// ``Stack(n)`` holds plain rows over ``n`` variables (solve with
/// ``solve()``); ``Stack(model)`` also holds the model's tasks and
/// constraints (solve with ``solve(cfg)``).
#[pyclass(module = "taskstack")]
pub struct Stack {
    id: u64,
    kind: Kind,
    levels: Vec<String>,
}

/// A level of a :class:`Stack`, returned by :meth:`Stack.add_level`.
#[pyclass(module = "taskstack", frozen)]
pub struct Level {
    stack: u64,
    id: LevelId,
    index: usize,
    name: String,
}

#[pymethods]
impl Level {
    /// The level's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The level's position in the stack (0 is the highest priority).
    #[getter]
    fn index(&self) -> usize {
        self.index
    }

    fn __repr__(&self) -> String {
        format!("Level({:?}, index={})", self.name, self.index)
    }
}

impl Stack {
    fn check_level(&self, level: &Level) -> PyResult<LevelId> {
        if level.stack != self.id {
            return Err(value_error(format!(
                "level `{}` belongs to another stack",
                level.name
            )));
        }
        Ok(level.id)
    }

    /// The model stack's entries and model.
    pub(crate) fn model_stack(&mut self) -> PyResult<(&mut Entries<Config>, &kin::Model)> {
        match &mut self.kind {
            Kind::Model { stack, model } => Ok((stack, model)),
            Kind::Rows(_) => Err(value_error(
                "this stack holds plain rows (Stack(n)); tasks and constraints need Stack(model)",
            )),
        }
    }

    pub(crate) fn model_entries(&self) -> PyResult<&Entries<Config>> {
        match &self.kind {
            Kind::Model { stack, .. } => Ok(stack),
            Kind::Rows(_) => Err(value_error("this stack holds plain rows")),
        }
    }

    pub(crate) fn check_model_level(&self, level: &Level) -> PyResult<LevelId> {
        self.check_level(level)
    }

    fn n(&self) -> usize {
        match &self.kind {
            Kind::Rows(s) => s.n(),
            Kind::Model { stack, .. } => stack.n(),
        }
    }

    pub(crate) fn rows_get(&self, h: Handle<Rows>) -> &Rows {
        match &self.kind {
            Kind::Rows(s) => s.get(h),
            Kind::Model { stack, .. } => stack.get(h),
        }
    }

    pub(crate) fn rows_mut(&mut self, h: Handle<Rows>) -> &mut Rows {
        match &mut self.kind {
            Kind::Rows(s) => s.get_mut(h),
            Kind::Model { stack, .. } => stack.get_mut(h),
        }
    }

    pub(crate) fn rows_enabled(&mut self, h: Handle<Rows>, on: bool) {
        match &mut self.kind {
            Kind::Rows(s) => s.set_enabled(h, on),
            Kind::Model { stack, .. } => stack.set_enabled(h, on),
        }
    }

    pub(crate) fn rows_weight(&mut self, h: Handle<Rows>, w: f64) -> taskstack::Result<()> {
        match &mut self.kind {
            Kind::Rows(s) => s.set_weight(h, w),
            Kind::Model { stack, .. } => stack.set_weight(h, w),
        }
    }

    /// The configuration to solve at: a `Configuration` of the stack's
    /// model, or q.
    fn context(model: &kin::Model, cfg: &Bound<'_, PyAny>) -> PyResult<Option<Config>> {
        if let Ok(c) = cfg.cast::<Configuration>() {
            let c = c.borrow();
            if c.inner.model().id() != model.id() {
                return Err(value_error(format!(
                    "the configuration is of another model than the stack's (`{}`)",
                    model.name()
                )));
            }
            return Ok(None);
        }
        let q = vector_n(cfg, "q", model.nq())?;
        Ok(Some(model.configure(&q).py()?))
    }
}

/// Rows `lo ≤ A·q̇ ≤ hi` from Python values over `n` variables.
pub(crate) fn rows_from(
    n: usize,
    a: &Bound<'_, PyAny>,
    lo: &Bound<'_, PyAny>,
    hi: &Bound<'_, PyAny>,
    level: &str,
) -> PyResult<Rows> {
    let (m, values) = matrix(a, "A", n)?;
    let lo = bounds(lo, "lo", m, f64::NEG_INFINITY)?;
    let hi = bounds(hi, "hi", m, f64::INFINITY)?;
    finite(&values, "A")?;
    let mut rows = Rows::new(n);
    for i in 0..m {
        rows.push(&values[i * n..(i + 1) * n], lo[i], hi[i]).py()?;
    }
    rows.validate(level).py()?;
    Ok(rows)
}

/// Parses the solve options.
pub(crate) fn options(method: &str, deadline_us: Option<f64>, delta: Option<f64>) -> PyResult<SolveOptions> {
    let method = match method {
        "active_set" | "active-set" => Method::ActiveSet,
        "clarabel" => Method::Clarabel,
        other => {
            return Err(value_error(format!(
                "method: `{other}` is not one of active_set, clarabel"
            )));
        }
    };
    let mut opts = match deadline_us {
        None => SolveOptions::default(),
        Some(us) if us.is_finite() && us >= 0.0 => SolveOptions::within(Duration::from_secs_f64(us * 1e-6)),
        Some(us) => {
            return Err(value_error(format!(
                "deadline_us: expected a finite number ≥ 0, got {us}"
            )));
        }
    }
    .with_method(method);
    if let Some(d) = delta {
        if !(d.is_finite() && d >= 0.0) {
            return Err(value_error(format!(
                "delta: expected a finite number ≥ 0, got {d}"
            )));
        }
        opts.delta = d;
    }
    Ok(opts)
}

#[pymethods]
impl Stack {
    /// ``Stack(n)``: plain rows over ``n ≥ 1`` variables. ``Stack(model)``:
    /// rows, tasks and constraints over the model's ``nv`` velocities.
    #[new]
    fn new(n_or_model: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard(|| {
            let kind = if let Ok(model) = n_or_model.cast::<Model>() {
                let model = model.get().inner.clone();
                Kind::Model {
                    stack: Entries::new(model.nv())?,
                    model,
                }
            } else {
                let n: i64 = n_or_model.extract().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "Stack() takes a number of variables or a Model, got {}",
                        n_or_model.get_type()
                    ))
                })?;
                if n < 1 {
                    return Err(value_error(format!("n: must be at least 1, got {n}")));
                }
                Kind::Rows(Entries::new(n as usize)?)
            };
            Ok(Stack {
                id: NEXT_STACK.fetch_add(1, Ordering::Relaxed),
                kind,
                levels: Vec::new(),
            })
        })
    }

    /// Number of variables (columns of every row).
    #[getter(n)]
    fn py_n(&self) -> usize {
        self.n()
    }

    /// The model (``None`` for a stack of plain rows).
    #[getter]
    fn model(&self) -> Option<Model> {
        match &self.kind {
            Kind::Model { model, .. } => Some(Model { inner: model.clone() }),
            Kind::Rows(_) => None,
        }
    }

    /// Names of the levels, highest priority first.
    #[getter]
    fn level_names(&self) -> Vec<String> {
        self.levels.clone()
    }

    /// Appends a level below all existing ones and returns its handle.
    fn add_level(&mut self, name: &str) -> Level {
        let id = match &mut self.kind {
            Kind::Rows(s) => s.add_level(name),
            Kind::Model { stack, .. } => stack.add_level(name),
        };
        self.levels.push(name.to_owned());
        Level {
            stack: self.id,
            id,
            index: self.levels.len() - 1,
            name: name.to_owned(),
        }
    }

    /// Places rows ``lo ≤ A·q̇ ≤ hi`` in ``level``: ``A`` (m, n), ``lo`` and
    /// ``hi`` (m,) — arrays or lists, ``±inf`` or ``None`` for an open side
    /// (``lo=None`` for all of them). Returns the live :class:`RowsEntry`.
    #[pyo3(signature = (level, A, lo, hi, name = None, weight = None))]
    #[allow(non_snake_case)]
    fn add_rows(
        slf: &Bound<'_, Self>,
        level: PyRef<'_, Level>,
        A: &Bound<'_, PyAny>,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        name: Option<String>,
        weight: Option<f64>,
    ) -> PyResult<RowsEntry> {
        guard(|| {
            let mut this = slf.try_borrow_mut()?;
            let id = this.check_level(&level)?;
            let rows = rows_from(this.n(), A, lo, hi, &level.name)?;
            let name = name.unwrap_or_else(|| format!("rows {}", level.name));
            let handle = match &mut this.kind {
                Kind::Rows(s) => s.add_rows(id, &name, rows),
                Kind::Model { stack, .. } => stack.add_rows(id, &name, rows),
            }
            .py()?;
            let mut entry = RowsEntry {
                stack: slf.clone().unbind(),
                handle,
                level: level.name.clone(),
                name,
                enabled: true,
                weight: 1.0,
            };
            if let Some(w) = weight {
                this.rows_weight(handle, w).py()?;
                entry.weight = w;
            }
            Ok(entry)
        })
    }

    /// Places a task or constraint (``FrameTask``, ``JointLimits``, …) in
    /// ``level`` and returns it: the same object, now live in this stack
    /// (its ``set_target`` changes the stack's entry). Tasks bring their
    /// ``gain``; ``weight`` (default 1) weighs the entry's squared
    /// violations inside its level.
    #[pyo3(signature = (level, entry, name = None, weight = None))]
    fn add<'py>(
        slf: &Bound<'py, Self>,
        level: PyRef<'_, Level>,
        entry: &Bound<'py, PyAny>,
        name: Option<String>,
        weight: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| entries::add(slf, &level, entry, name, weight))
    }

    /// Damps ``level`` by ``d ≥ 0``: it minimises its rows' squared
    /// violations plus ``d² ‖q̇‖²`` (damped least squares), and the levels
    /// below keep its rows at the values this gives them. Smooths the
    /// speeds near a singularity or with a target out of reach, at the cost
    /// of the level's accuracy; ``d = 0`` (the default) removes it.
    fn set_damping(&mut self, level: PyRef<'_, Level>, d: f64) -> PyResult<()> {
        guard(|| {
            let id = self.check_level(&level)?;
            match &mut self.kind {
                Kind::Rows(s) => s.set_damping(id, d),
                Kind::Model { stack, .. } => stack.set_damping(id, d),
            }
            .py()
        })
    }

    /// Sets the weights ``w`` (n,) of the final minimal-norm step
    /// ``min Σ wᵢ q̇ᵢ²`` (finite, positive).
    fn set_weights(&mut self, w: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let w = vector_n(w, "w", self.n())?;
            match &mut self.kind {
                Kind::Rows(s) => s.set_weights(&w),
                Kind::Model { stack, .. } => stack.set_weights(&w),
            }
            .py()
        })
    }

    /// Solves the stack: ``solve()`` for plain rows, ``solve(cfg)`` (a
    /// :class:`Configuration` of the stack's model, or q) for a model's.
    ///
    /// ``method``: ``"active_set"`` (default) or ``"clarabel"``;
    /// ``deadline_us``: levels not reached within this many microseconds
    /// are reported ``"not_reached"``; ``delta``: the widening δ of fixed
    /// levels (default 1e-7).
    #[pyo3(signature = (cfg = None, *, method = "active_set", deadline_us = None, delta = None))]
    fn solve(
        &mut self,
        py: Python<'_>,
        cfg: Option<&Bound<'_, PyAny>>,
        method: &str,
        deadline_us: Option<f64>,
        delta: Option<f64>,
    ) -> PyResult<Solution> {
        guard(|| {
            let opts = options(method, deadline_us, delta)?;
            let solution = match (&mut self.kind, cfg) {
                (Kind::Rows(s), None) => s.solve(&(), &opts).py()?,
                (Kind::Rows(_), Some(_)) => {
                    return Err(value_error(
                        "this stack holds plain rows: solve() takes no configuration",
                    ));
                }
                (Kind::Model { model, .. }, None) => {
                    return Err(value_error(format!(
                        "this stack is over model `{}`: solve(cfg) needs its configuration",
                        model.name()
                    )));
                }
                (Kind::Model { stack, model }, Some(cfg)) => match Stack::context(model, cfg)? {
                    Some(config) => stack.solve(&config, &opts).py()?,
                    None => {
                        let c = cfg.cast::<Configuration>()?.borrow();
                        stack.solve(&c.inner, &opts).py()?
                    }
                },
            };
            Ok(Solution::new(py, solution))
        })
    }

    /// The rows assembled at ``cfg`` (none for plain rows) as the JSON
    /// problem that ``solve_problem`` and the ``solve_stack`` example read.
    #[pyo3(signature = (cfg = None))]
    fn problem_json(&mut self, cfg: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        guard(|| {
            let problem = match (&mut self.kind, cfg) {
                (Kind::Rows(s), None) => s.problem(&()).py()?,
                (Kind::Model { stack, model }, Some(cfg)) => match Stack::context(model, cfg)? {
                    Some(config) => stack.problem(&config).py()?,
                    None => {
                        let c = cfg.cast::<Configuration>()?.borrow();
                        stack.problem(&c.inner).py()?
                    }
                },
                (Kind::Rows(_), Some(_)) => return Err(value_error("plain rows take no configuration")),
                (Kind::Model { .. }, None) => {
                    return Err(value_error("a model's stack needs its configuration"));
                }
            };
            Ok(problem.to_json())
        })
    }

    fn __repr__(&self) -> String {
        match &self.kind {
            Kind::Rows(s) => format!("Stack(n={}, levels={:?})", s.n(), self.levels),
            Kind::Model { model, .. } => format!("Stack(model={:?}, levels={:?})", model.name(), self.levels),
        }
    }
}

/// Rows placed in a stack by :meth:`Stack.add_rows`: replace them each
/// cycle with :meth:`set`.
#[pyclass(module = "taskstack")]
pub struct RowsEntry {
    stack: Py<Stack>,
    handle: Handle<Rows>,
    level: String,
    name: String,
    enabled: bool,
    weight: f64,
}

#[pymethods]
impl RowsEntry {
    /// Replaces the rows with ``lo ≤ A·q̇ ≤ hi`` (as :meth:`Stack.add_rows`).
    #[allow(non_snake_case)]
    fn set(
        &self,
        py: Python<'_>,
        A: &Bound<'_, PyAny>,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard(|| {
            let mut stack = self.stack.try_borrow_mut(py)?;
            let rows = rows_from(stack.n(), A, lo, hi, &self.level)?;
            *stack.rows_mut(self.handle) = rows;
            Ok(())
        })
    }

    /// ``(A, lo, hi)``: the rows as arrays (open sides as ``±inf``).
    #[getter]
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Array<'py>, Array<'py>)> {
        guard(|| {
            let stack = self.stack.try_borrow(py)?;
            let rows = stack.rows_get(self.handle);
            let a = matrix_array(py, rows.len(), rows.n(), rows.coefficients().to_vec())?;
            Ok((
                a.into_any(),
                PyArray1::from_slice(py, rows.lower()),
                PyArray1::from_slice(py, rows.upper()),
            ))
        })
    }

    /// The entry's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Whether the rows take part in the solve.
    #[getter]
    fn enabled(&self) -> bool {
        self.enabled
    }

    #[setter]
    fn set_enabled(&mut self, py: Python<'_>, on: bool) -> PyResult<()> {
        self.stack.try_borrow_mut(py)?.rows_enabled(self.handle, on);
        self.enabled = on;
        Ok(())
    }

    /// Weight of the rows' squared violations in their level (default 1).
    #[getter]
    fn weight(&self) -> f64 {
        self.weight
    }

    #[setter]
    fn set_weight(&mut self, py: Python<'_>, w: f64) -> PyResult<()> {
        self.stack.try_borrow_mut(py)?.rows_weight(self.handle, w).py()?;
        self.weight = w;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("RowsEntry({:?}, level={:?})", self.name, self.level)
    }
}

/// The name of a level status or method, as the JSON writes it.
fn json_word<T: serde::Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// The report of one level of a solve.
#[pyclass(module = "taskstack", frozen)]
pub struct LevelReport {
    inner: Report,
}

#[pymethods]
impl LevelReport {
    /// The level's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Number of rows the level held.
    #[getter]
    fn rows(&self) -> usize {
        self.inner.rows
    }

    /// ``‖v(q̇)‖₂``: the norm of the level's row violations at the returned
    /// q̇ (in the rows' own units).
    #[getter]
    fn slack_norm(&self) -> f64 {
        self.inner.slack_norm
    }

    /// ``"solved"``, ``"almost_solved"``, ``"not_reached"`` or ``"failed"``.
    #[getter]
    fn status(&self) -> String {
        json_word(&self.inner.status)
    }

    /// Solver iterations spent on the level.
    #[getter]
    fn iterations(&self) -> u32 {
        self.inner.iterations
    }

    /// How the level used the last solve's working set: ``"cold"``,
    /// ``"held"``, ``"adjusted"`` or ``"rejected"``.
    #[getter]
    fn warm_start(&self) -> String {
        json_word(&self.inner.warm_start)
    }

    /// Wall time spent on the level [µs].
    #[getter]
    fn time_us(&self) -> f64 {
        self.inner.time_us
    }

    /// The solver that handled the level: ``"active_set"`` or ``"clarabel"``.
    #[getter]
    fn method(&self) -> String {
        json_word(&self.inner.method)
    }

    fn __repr__(&self) -> String {
        format!(
            "LevelReport(name={:?}, rows={}, slack_norm={:e}, status={:?})",
            &*self.inner.name,
            self.inner.rows,
            self.inner.slack_norm,
            self.status()
        )
    }
}

/// The answer of :meth:`Stack.solve`.
#[pyclass(module = "taskstack", frozen)]
pub struct Solution {
    inner: st::Solution,
    qdot: Py<PyArray1<f64>>,
}

impl Solution {
    fn new(py: Python<'_>, inner: st::Solution) -> Self {
        let qdot = PyArray1::from_slice(py, &inner.qdot).unbind();
        Solution { inner, qdot }
    }
}

#[pymethods]
impl Solution {
    /// The joint velocities q̇ (nv,), finite in every case.
    #[getter]
    fn qdot(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.qdot.clone_ref(py)
    }

    /// One :class:`LevelReport` per level, highest priority first.
    #[getter]
    fn levels(&self) -> Vec<LevelReport> {
        self.inner
            .levels
            .iter()
            .map(|l| LevelReport { inner: l.clone() })
            .collect()
    }

    /// The report of the level named ``name`` (``KeyError`` if none).
    fn level(&self, name: &str) -> PyResult<LevelReport> {
        self.inner
            .level(name)
            .map(|l| LevelReport { inner: l.clone() })
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(format!("no level named `{name}`")))
    }

    /// Wall time of the whole solve [µs].
    #[getter]
    fn time_us(&self) -> f64 {
        self.inner.time_us
    }

    /// True if every level was solved: q̇ is the lexicographic optimum.
    #[getter]
    fn complete(&self) -> bool {
        self.inner.complete
    }

    /// True if every level was solved or almost solved.
    #[getter]
    fn all_solved(&self) -> bool {
        self.inner.all_solved()
    }

    /// The solution as the dict of the JSON that ``solve_stack`` prints.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| json_dict(py, &self.inner))
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(qdot={:?}, complete={}, levels={:?})",
            self.inner.qdot,
            self.inner.complete,
            self.inner
                .levels
                .iter()
                .map(|l| (l.name.to_string(), json_word(&l.status)))
                .collect::<Vec<_>>()
        )
    }
}

static JSON_LOADS: pyo3::sync::PyOnceLock<Py<PyAny>> = pyo3::sync::PyOnceLock::new();

/// `json.loads` of the solution's JSON: the very dict a Python reader of
/// `solve_stack`'s output gets.
fn json_dict<'py>(py: Python<'py>, solution: &st::Solution) -> PyResult<Bound<'py, PyDict>> {
    let text = serde_json::to_string(solution)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    let loads = JSON_LOADS.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
        Ok(py.import("json")?.getattr("loads")?.unbind())
    })?;
    Ok(loads.bind(py).call1((text,))?.cast_into::<PyDict>()?)
}

/// Solves a JSON problem (the form ``solve_stack`` reads) and returns the
/// dict equal to ``json.loads`` of what ``solve_stack`` prints for it:
/// ``{"qdot", "levels": [{"name", "rows", "slack_norm", "status",
/// "iterations", "time_us", "method"}], "time_us", "complete"}``.
///
/// Raises ``ValueError`` (with the Rust message) for malformed JSON or a
/// bad problem.
#[pyfunction]
#[pyo3(signature = (json_text, *, method = "active_set", deadline_us = None, delta = None))]
pub fn solve_problem<'py>(
    py: Python<'py>,
    json_text: &str,
    method: &str,
    deadline_us: Option<f64>,
    delta: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let problem = Problem::from_json(json_text).py()?;
        let opts = options(method, deadline_us, delta)?;
        let solution = problem.solve(&opts).py()?;
        json_dict(py, &solution)
    })
}
