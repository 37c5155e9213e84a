//! The task and constraint classes: `FrameTask`, `RelativeFrameTask`,
//! `BaseTask`, `PostureTask`, `ComTask`, `JointLimits`, `SelfCollision`,
//! `WorldCollision`.

use numpy::PyArray1;
use pyo3::prelude::*;
use taskstack::constraints::{self as cons, RobotShapes};
use taskstack::kinematics as kin;
use taskstack::spatial::{Pose, Quat, Vec3};
use taskstack::tasks::{self as tk, Axes};

use crate::convert::{
    Array, IntoPy, PoseArrays, finite_scalar, guard, pose_tuple, position_array, quat_array, quat_xyzw,
    value_error, vec3, vector_n,
};
use crate::entries::{Slot, check_gain, entry_methods};
use crate::model::{Configuration, Model};

/// The configuration `cfg` of `model` (a `Configuration` or q), read by `f`.
fn at_config<R>(
    model: &kin::Model,
    cfg: &Bound<'_, PyAny>,
    f: impl FnOnce(&kin::Configuration) -> PyResult<R>,
) -> PyResult<R> {
    if let Ok(c) = cfg.cast::<Configuration>() {
        let c = c.borrow();
        if c.inner.model().id() != model.id() {
            return Err(value_error(
                "the configuration is of another model than the entry's",
            ));
        }
        return f(&c.inner);
    }
    let q = vector_n(cfg, "q", model.nq())?;
    f(&model.configure(&q).py()?)
}

fn axes_of(position: bool, orientation: bool) -> Axes {
    match (position, orientation) {
        (true, false) => Axes::POSITION,
        (false, true) => Axes::ORIENTATION,
        _ => Axes::ALL,
    }
}

/// Drives a frame of the model to a target pose in the world: rows
/// ``J q̇ = K e`` with ``e = [p_d − p; e_o]`` [m, rad] (``e_o`` the
/// rotation vector from the frame's orientation to the target's).
///
/// With only ``position`` it keeps the 3 position rows, with only
/// ``orientation_xyzw`` the 3 orientation rows, with both all 6.
/// ``expressed_in="base"`` writes the task in the base frame (the base's
/// motion does not help it); ``point`` [m] drives a point fixed on the
/// frame instead of its origin. ``gain`` K [1/s].
#[pyclass(module = "taskstack")]
pub struct FrameTask {
    slot: Slot<tk::PoseTask>,
    frame: String,
    position: bool,
    orientation: bool,
}

entry_methods!(task FrameTask, tk::PoseTask, {
    #[new]
    #[pyo3(signature = (model, frame, position = None, orientation_xyzw = None, gain = tk::DEFAULT_GAIN, *, expressed_in = "world", point = None))]
    fn new(
        model: PyRef<'_, Model>,
        frame: &str,
        position: Option<&Bound<'_, PyAny>>,
        orientation_xyzw: Option<&Bound<'_, PyAny>>,
        gain: f64,
        expressed_in: &str,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let id = model.frame_id(frame)?;
            check_gain(gain)?;
            if position.is_none() && orientation_xyzw.is_none() {
                return Err(value_error(
                    "FrameTask: give position=, orientation_xyzw= or both (the rows it keeps)",
                ));
            }
            let p = position.map(|p| vec3(p, "position")).transpose()?;
            let q = orientation_xyzw
                .map(|q| quat_xyzw(q, "orientation_xyzw"))
                .transpose()?;
            let target = Pose::from_parts(p.unwrap_or(Vec3::ZERO), q.unwrap_or(Quat::IDENTITY));
            let task = match expressed_in {
                "world" => tk::PoseTask::global(id, target),
                "base" => tk::PoseTask::local(id, target),
                other => {
                    return Err(value_error(format!(
                        "expressed_in: `{other}` is not one of world, base"
                    )));
                }
            };
            let mut task = task.with_axes(axes_of(p.is_some(), q.is_some())).py()?;
            if let Some(point) = point {
                task = task.with_point(vec3(point, "point")?).py()?;
            }
            Ok(FrameTask {
                slot: Slot::new(&model.inner, format!("frame {frame}"), gain, task),
                frame: frame.to_owned(),
                position: p.is_some(),
                orientation: q.is_some(),
            })
        })
    }

    /// The frame the task drives.
    #[getter]
    fn frame(&self) -> &str {
        &self.frame
    }

    /// Changes the target: ``position`` [m] (3,) and/or
    /// ``orientation_xyzw`` (4,); a part left out stays. A part the task
    /// does not keep is a ``ValueError``.
    #[pyo3(signature = (position = None, orientation_xyzw = None))]
    fn set_target(
        &mut self,
        py: Python<'_>,
        position: Option<&Bound<'_, PyAny>>,
        orientation_xyzw: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            if position.is_some() && !self.position {
                return Err(value_error(format!(
                    "`{}` keeps no position rows (built without position=)",
                    self.slot.name()
                )));
            }
            if orientation_xyzw.is_some() && !self.orientation {
                return Err(value_error(format!(
                    "`{}` keeps no orientation rows (built without orientation_xyzw=)",
                    self.slot.name()
                )));
            }
            let p = position.map(|p| vec3(p, "position")).transpose()?;
            let q = orientation_xyzw
                .map(|q| quat_xyzw(q, "orientation_xyzw"))
                .transpose()?;
            self.slot.with_mut(py, |task| {
                let old = task.desired();
                let new = Pose::from_parts(p.unwrap_or(old.translation), q.unwrap_or_else(|| old.quat()));
                task.set_target(new).py()
            })
        })
    }

    /// Sets the target to the frame's pose at ``cfg`` (a Configuration or q).
    fn set_target_from_configuration(&mut self, py: Python<'_>, cfg: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let model = self.slot.model().clone();
            let current = self.slot.with(py, |t| at_config(&model, cfg, |c| t.current(c).py()))?;
            self.slot.with_mut(py, |task| task.set_target(current).py())
        })
    }

    /// ``(position, quaternion_xyzw)`` of the target (``None`` for a part
    /// the task does not keep).
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<(Option<Array<'py>>, Option<Array<'py>>)> {
        let desired = self.slot.with(py, |t| Ok(t.desired()))?;
        Ok((
            self.position.then(|| position_array(py, desired.translation)),
            self.orientation.then(|| quat_array(py, desired.quat())),
        ))
    }

    /// The error of the rows the task keeps at ``cfg``: ``p_d − p`` [m]
    /// and/or the rotation vector to the target [rad].
    fn error<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let e = self.slot.with(py, |t| at_config(&model, cfg, |c| t.error(c).py()))?;
            let axes = axes_of(self.position, self.orientation);
            let kept: Vec<f64> = (0..6).filter(|&i| axes.0[i]).map(|i| e[i]).collect();
            Ok(PyArray1::from_vec(py, kept))
        })
    }

    fn __repr__(&self) -> String {
        format!("FrameTask({:?}, gain={}, in_stack={})", self.frame, self.slot.gain(), self.slot.in_stack())
    }
});

/// Keeps the pose of ``frame`` relative to ``relative_to`` (both frames of
/// the model): six rows, in ``relative_to``'s axes, toward the relative
/// pose ``position`` [m] and ``orientation_xyzw`` (default: the identity
/// rotation). The base's motion does not enter. ``gain`` K [1/s].
#[pyclass(module = "taskstack")]
pub struct RelativeFrameTask {
    slot: Slot<tk::RelativePoseTask>,
    frame: String,
    relative_to: String,
}

entry_methods!(task RelativeFrameTask, tk::RelativePoseTask, {
    #[new]
    #[pyo3(signature = (model, frame, relative_to, position, orientation_xyzw = None, gain = tk::DEFAULT_GAIN))]
    fn new(
        model: PyRef<'_, Model>,
        frame: &str,
        relative_to: &str,
        position: &Bound<'_, PyAny>,
        orientation_xyzw: Option<&Bound<'_, PyAny>>,
        gain: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let (left, right) = (model.frame_id(frame)?, model.frame_id(relative_to)?);
            check_gain(gain)?;
            let p = vec3(position, "position")?;
            let q = orientation_xyzw
                .map(|q| quat_xyzw(q, "orientation_xyzw"))
                .transpose()?
                .unwrap_or(Quat::IDENTITY);
            let task = tk::RelativePoseTask::new(left, right, Pose::from_parts(p, q));
            Ok(RelativeFrameTask {
                slot: Slot::new(&model.inner, format!("relative {frame} in {relative_to}"), gain, task),
                frame: frame.to_owned(),
                relative_to: relative_to.to_owned(),
            })
        })
    }

    /// The frame that moves.
    #[getter]
    fn frame(&self) -> &str {
        &self.frame
    }

    /// The frame it is held relative to.
    #[getter]
    fn relative_to(&self) -> &str {
        &self.relative_to
    }

    /// Changes the relative target; a part left out stays.
    #[pyo3(signature = (position = None, orientation_xyzw = None))]
    fn set_target(
        &mut self,
        py: Python<'_>,
        position: Option<&Bound<'_, PyAny>>,
        orientation_xyzw: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            let p = position.map(|p| vec3(p, "position")).transpose()?;
            let q = orientation_xyzw
                .map(|q| quat_xyzw(q, "orientation_xyzw"))
                .transpose()?;
            self.slot.with_mut(py, |task| {
                let old = task.desired();
                let new = Pose::from_parts(p.unwrap_or(old.translation), q.unwrap_or_else(|| old.quat()));
                task.set_target(new).py()
            })
        })
    }

    /// Sets the target to the relative pose at ``cfg``.
    fn set_target_from_configuration(&mut self, py: Python<'_>, cfg: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let model = self.slot.model().clone();
            let current = self.slot.with(py, |t| at_config(&model, cfg, |c| t.current(c).py()))?;
            self.slot.with_mut(py, |task| task.set_target(current).py())
        })
    }

    /// ``(position, quaternion_xyzw)`` of the relative target.
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<PoseArrays<'py>> {
        let desired = self.slot.with(py, |t| Ok(t.desired()))?;
        Ok(pose_tuple(py, &desired))
    }

    /// The error ``[p_d − p; e_o]`` (6,) [m, rad] at ``cfg``.
    fn error<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let e = self.slot.with(py, |t| at_config(&model, cfg, |c| t.error(c).py()))?;
            Ok(PyArray1::from_slice(py, &e))
        })
    }
});

/// Drives a planar (or diff) base's ``[x, y, yaw]`` [m, m, rad] in the
/// world toward ``target``; the yaw error is wrapped. ``gain`` K [1/s].
#[pyclass(module = "taskstack")]
pub struct BaseTask {
    slot: Slot<tk::BaseTask>,
}

fn xy_yaw(obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    let v = vector_n(obj, "target", 3)?;
    Ok([v[0], v[1], v[2]])
}

entry_methods!(task BaseTask, tk::BaseTask, {
    #[new]
    #[pyo3(signature = (model, target, gain = tk::DEFAULT_GAIN))]
    fn new(model: PyRef<'_, Model>, target: &Bound<'_, PyAny>, gain: f64) -> PyResult<Self> {
        guard(|| {
            check_gain(gain)?;
            let task = tk::BaseTask::for_model(&model.inner, xy_yaw(target)?).py()?;
            Ok(BaseTask {
                slot: Slot::new(&model.inner, "base".into(), gain, task),
            })
        })
    }

    /// Changes the target ``[x, y, yaw]``.
    fn set_target(&mut self, py: Python<'_>, target: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let t = xy_yaw(target)?;
            self.slot.with_mut(py, |task| task.set_target(t).py())
        })
    }

    /// The target ``[x, y, yaw]``.
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.slot.with(py, |t| Ok(t.desired()))?;
        Ok(PyArray1::from_slice(py, &t))
    }

    /// The error ``[x_d − x, y_d − y, wrap(yaw_d − yaw)]`` at ``cfg``.
    fn error<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let e = self.slot.with(py, |t| at_config(&model, cfg, |c| Ok(t.error(c))))?;
            Ok(PyArray1::from_slice(py, &e))
        })
    }
});

/// Drives variables of q toward targets: one row per variable,
/// ``q̇ᵢ = K (q0ᵢ − qᵢ)`` (angles wrapped). With ``joints=None``, every
/// joint variable (and a planar base's) toward ``q0`` (nq,); with a list
/// of names, those variables toward ``q0`` (len(joints),). ``gain`` K
/// [1/s]; put it at the lowest level.
#[pyclass(module = "taskstack")]
pub struct PostureTask {
    slot: Slot<tk::PostureTask>,
}

entry_methods!(task PostureTask, tk::PostureTask, {
    #[new]
    #[pyo3(signature = (model, q0, gain = 1.0, *, joints = None))]
    fn new(model: PyRef<'_, Model>, q0: &Bound<'_, PyAny>, gain: f64, joints: Option<Vec<String>>) -> PyResult<Self> {
        guard(|| {
            check_gain(gain)?;
            let m = &model.inner;
            let task = match joints {
                None => tk::PostureTask::new(m, &vector_n(q0, "q0", m.nq())?).py()?,
                Some(names) => {
                    let ids = names.iter().map(|n| m.joint(n)).collect::<taskstack::Result<Vec<_>>>().py()?;
                    tk::PostureTask::joints(m, &ids, &vector_n(q0, "q0", ids.len())?).py()?
                }
            };
            Ok(PostureTask {
                slot: Slot::new(m, "posture".into(), gain, task),
            })
        })
    }

    /// Changes the targets: (nq,) for a task on every variable, else one
    /// per listed joint.
    fn set_target(&mut self, py: Python<'_>, q0: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let n = self.slot.with(py, |t| Ok(t.columns().len()))?;
            let nq = self.slot.model().nq();
            let v = crate::convert::vector(q0, "q0")?;
            // A whole q for a task on every variable (a floating base's
            // entries, past the joints, are not used).
            let v = if v.len() == nq && n != nq && self.slot.model().base() == kin::Base::Floating {
                v[..n].to_vec()
            } else {
                v
            };
            self.slot.with_mut(py, |task| task.set_target(&v).py())
        })
    }

    /// The indices of q the task drives.
    #[getter]
    fn columns(&self, py: Python<'_>) -> PyResult<Vec<usize>> {
        self.slot.with(py, |t| Ok(t.columns().to_vec()))
    }

    /// The targets, in ``columns`` order.
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.slot.with(py, |t| Ok(t.targets().to_vec()))?;
        Ok(PyArray1::from_vec(py, t))
    }

    /// The errors ``q0 − q`` (wrapped for angles) at ``cfg``.
    fn error<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let e = self.slot.with(py, |t| at_config(&model, cfg, |c| t.error(c).py()))?;
            Ok(PyArray1::from_vec(py, e))
        })
    }
});

/// Drives the centre of mass (from the URDF's inertials) toward ``target``
/// [m] in the world, on the ``axes`` given as a string of ``x``, ``y``,
/// ``z`` (``"xy"`` to hold balance over the feet). ``gain`` K [1/s].
#[pyclass(module = "taskstack")]
pub struct ComTask {
    slot: Slot<tk::ComTask>,
}

entry_methods!(task ComTask, tk::ComTask, {
    #[new]
    #[pyo3(signature = (model, target, gain = tk::DEFAULT_GAIN, *, axes = "xyz"))]
    fn new(model: PyRef<'_, Model>, target: &Bound<'_, PyAny>, gain: f64, axes: &str) -> PyResult<Self> {
        guard(|| {
            check_gain(gain)?;
            if model.inner.total_mass() <= 0.0 {
                return Err(value_error(format!(
                    "ComTask: `{}` has no link with a mass (no <inertial> in the URDF)",
                    model.inner.name()
                )));
            }
            let mut keep = [false; 3];
            for c in axes.chars() {
                match c {
                    'x' => keep[0] = true,
                    'y' => keep[1] = true,
                    'z' => keep[2] = true,
                    _ => return Err(value_error(format!("axes: `{axes}` is not made of x, y, z"))),
                }
            }
            let task = tk::ComTask::new(vec3(target, "target")?).py()?.with_axes(keep).py()?;
            Ok(ComTask {
                slot: Slot::new(&model.inner, "com".into(), gain, task),
            })
        })
    }

    /// Changes the target [m].
    fn set_target(&mut self, py: Python<'_>, target: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let t = vec3(target, "target")?;
            self.slot.with_mut(py, |task| task.set_reference(t, Vec3::ZERO).py())
        })
    }

    /// The target [m].
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.slot.with(py, |t| Ok(t.target()))?;
        Ok(position_array(py, t))
    }

    /// The error ``c_d − c`` (3,) [m] at ``cfg``, on all three axes.
    fn error<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let e = self.slot.with(py, |t| at_config(&model, cfg, |c| t.error(c).py()))?;
            Ok(position_array(py, e))
        })
    }
});

/// Keeps every variable inside its URDF position limits and below its
/// speed limit: ``max(g (q_min − q), −V) ≤ q̇ ≤ min(g (q_max − q), V)``,
/// one row per limited variable, ``gain`` g [1/s]. A diff base adds its
/// no-slip row. ``base_speeds`` ``[forward, sideways, yaw]`` [m/s, m/s,
/// rad/s] limits a planar base in its own frame; a planar or diff base
/// needs them (``inf`` for none; sideways 0 for a diff base): a URDF gives
/// none, and the first solve without them fails naming them.
#[pyclass(module = "taskstack")]
pub struct JointLimits {
    slot: Slot<cons::JointLimits>,
}

entry_methods!(constraint JointLimits, cons::JointLimits, {
    #[new]
    #[pyo3(signature = (model, gain = cons::DEFAULT_POSITION_GAIN, *, base_speeds = None))]
    fn new(model: PyRef<'_, Model>, gain: f64, base_speeds: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        guard(|| {
            let gain = finite_scalar(gain, "gain")?;
            let mut limits = cons::JointLimits::from_model(&model.inner, gain).py()?;
            if let Some(s) = base_speeds {
                let v = crate::convert::vector(s, "base_speeds")?;
                if v.len() != 3 {
                    return Err(value_error(format!("base_speeds: expected shape (3,), got ({},)", v.len())));
                }
                limits = limits.with_base_speeds([v[0], v[1], v[2]]).py()?;
            }
            Ok(JointLimits {
                slot: Slot::new(&model.inner, "joint limits".into(), 0.0, limits),
            })
        })
    }

    /// Scales every speed limit by a factor in (0, 1] (1 restores them).
    fn set_speed_scale(&mut self, py: Python<'_>, scale: f64) -> PyResult<()> {
        guard(|| self.slot.with_mut(py, |l| l.set_speed_scale(scale).py()))
    }

    /// The bounds ``(lo, hi)`` [rad/s or m/s] of each variable's row at ``cfg``
    /// (the base's rows, which are rotated, are not listed).
    fn bounds<'py>(
        &self,
        py: Python<'py>,
        cfg: &Bound<'py, PyAny>,
    ) -> PyResult<PoseArrays<'py>> {
        guard(|| {
            let model = self.slot.model().clone();
            let (lo, hi): (Vec<f64>, Vec<f64>) = self.slot.with(py, |l| {
                at_config(&model, cfg, |c| {
                    let q = c.q();
                    Ok((0..model.nv())
                        .map(|i| l.bounds(i, if i < model.joint_count() { q[i] } else { 0.0 }))
                        .unzip())
                })
            })?;
            Ok((PyArray1::from_vec(py, lo), PyArray1::from_vec(py, hi)))
        })
    }
});

/// Self-collision dampers between the model's collision bodies (the URDF's
/// boxes, spheres, cylinders and capsules; meshes are not read: with
/// ``stand_in_radius`` a link given as meshes only gets a capsule to each
/// child's origin, and ``without_bodies`` names the links left without a
/// body): for each kept pair, ``nᵀ (J_a − J_b) q̇ ≥ −gain (d −
/// safety_distance)`` [m/s] on the closest points, and for a pair near its
/// safety distance the same on the capsule ends and box corners near them.
///
/// Pairs are chosen by sampling: a pair closer than ``threshold`` [m]
/// (default: ``safety_distance``, at least 0.02) in more than ``fraction``
/// of ``samples`` configurations drawn inside the joint limits (seeded by
/// ``seed``) is structural (neighbouring links) and excluded, as are a pair
/// at the same distance in every sample and bodies on the same link.
/// ``pairs`` lists the kept ones.
#[pyclass(module = "taskstack")]
pub struct SelfCollision {
    slot: Slot<cons::SelfCollision>,
    names: Vec<String>,
    excluded: Vec<(String, String, f64)>,
    without_bodies: Vec<String>,
}

entry_methods!(constraint SelfCollision, cons::SelfCollision, {
    #[new]
    #[pyo3(signature = (model, gain = cons::DEFAULT_COLLISION_GAIN, safety_distance = cons::DEFAULT_SELF_SAFETY_DISTANCE, *, samples = 200, threshold = None, fraction = 0.5, seed = 1, stand_in_radius = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, Model>,
        gain: f64,
        safety_distance: f64,
        samples: usize,
        threshold: Option<f64>,
        fraction: f64,
        seed: u64,
        stand_in_radius: Option<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let m = &model.inner;
            let threshold = threshold.unwrap_or(cons::structural_threshold(safety_distance));
            finite_scalar(threshold, "threshold")?;
            if !(0.0..=1.0).contains(&fraction) {
                return Err(value_error(format!("fraction: must be in [0, 1], got {fraction}")));
            }
            let shapes = RobotShapes::from_model(m).py()?;
            let (shapes, without_bodies) = match stand_in_radius {
                Some(r) => shapes.with_mesh_stand_ins(m, finite_scalar(r, "stand_in_radius")?).py()?,
                None => (shapes, RobotShapes::links_without_bodies(m).py()?),
            };
            let (pairs, excluded) = cons::classify_pairs(m, &shapes, samples, threshold, fraction, seed).py()?;
            let names: Vec<String> = shapes.bodies().iter().map(|b| b.name.clone()).collect();
            let excluded = excluded
                .iter()
                .map(|(a, b, share)| (names[a.0].clone(), names[b.0].clone(), *share))
                .collect();
            let sc = cons::SelfCollision::new(shapes, pairs, gain, safety_distance).py()?;
            Ok(SelfCollision {
                slot: Slot::new(m, "self collision".into(), 0.0, sc),
                names,
                excluded,
                without_bodies,
            })
        })
    }

    /// The collision bodies' names (a link's name, ``#k`` for its k-th
    /// primitive past the first, ``link~child`` for a mesh stand-in).
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The links the URDF gives as meshes only (which are not read) that
    /// have no body: all of them without ``stand_in_radius``, those without
    /// a child to reach with it.
    #[getter]
    fn without_bodies(&self) -> Vec<String> {
        self.without_bodies.clone()
    }

    /// The pairs of bodies that get a damper.
    #[getter]
    fn pairs(&self, py: Python<'_>) -> PyResult<Vec<(String, String)>> {
        self.slot.with(py, |s| {
            Ok(s.pairs()
                .iter()
                .map(|(a, b)| (self.names[a.0].clone(), self.names[b.0].clone()))
                .collect())
        })
    }

    /// The pairs left out as structural, with the share of samples in which
    /// they were closer than the threshold.
    #[getter]
    fn excluded(&self) -> Vec<(String, String, f64)> {
        self.excluded.clone()
    }

    /// The distance [m] of every pair (``pairs`` order) at ``cfg``.
    fn distances<'py>(&self, py: Python<'py>, cfg: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let model = self.slot.model().clone();
            let mut sc = self.slot.with(py, |s| Ok(s.clone()))?;
            let d = at_config(&model, cfg, |c| sc.pair_distances(c).py())?;
            Ok(PyArray1::from_vec(py, d.iter().map(|d| d.distance).collect()))
        })
    }
});

/// Velocity dampers between the robot's collision bodies (the URDF's
/// primitives) and boxes fixed in the world (a table, a wall), over every
/// column, the base's included: ``n·J(p) q̇ ≥ −gain (d − safety_distance)``
/// for each body and box. Rows that cannot bind inside the model's speed
/// limits (``base_speeds`` for a planar base, as ``JointLimits``) are left
/// out.
#[pyclass(module = "taskstack")]
pub struct WorldCollision {
    slot: Slot<cons::WorldCollision>,
    names: Vec<String>,
}

/// A box from ``(centre, half_extents)`` or ``(centre, half_extents,
/// quat_xyzw)`` `[m]`.
fn world_box(item: &Bound<'_, PyAny>, k: usize) -> PyResult<taskstack::geometry::Shape> {
    let what = format!("boxes[{k}]");
    let parts: Vec<Bound<'_, PyAny>> = item
        .try_iter()
        .map_err(|_| value_error(format!("{what}: expected (centre, half_extents[, quat_xyzw])")))?
        .collect::<PyResult<_>>()?;
    if !(2..=3).contains(&parts.len()) {
        return Err(value_error(format!(
            "{what}: expected (centre, half_extents[, quat_xyzw]), got {} parts",
            parts.len()
        )));
    }
    let centre = vec3(&parts[0], &format!("{what} centre"))?;
    let half = vec3(&parts[1], &format!("{what} half_extents"))?;
    let rotation = match parts.get(2) {
        Some(q) => taskstack::spatial::Mat3::from_quat(quat_xyzw(q, &format!("{what} quat_xyzw"))?),
        None => taskstack::spatial::Mat3::IDENTITY,
    };
    let cuboid = taskstack::geometry::Cuboid::new(Pose::new(rotation, centre), half)
        .map_err(|e| value_error(format!("{what}: {e}")))?;
    Ok(taskstack::geometry::Shape::Cuboid(cuboid))
}

entry_methods!(constraint WorldCollision, cons::WorldCollision, {
    #[new]
    #[pyo3(signature = (model, gain = cons::DEFAULT_COLLISION_GAIN, safety_distance = 0.02, *, base_speeds = None))]
    fn new(
        model: PyRef<'_, Model>,
        gain: f64,
        safety_distance: f64,
        base_speeds: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let m = &model.inner;
            let mut limits = cons::JointLimits::from_model(m, cons::DEFAULT_POSITION_GAIN).py()?;
            if let Some(s) = base_speeds {
                let v = crate::convert::vector(s, "base_speeds")?;
                if v.len() != 3 {
                    return Err(value_error(format!("base_speeds: expected shape (3,), got ({},)", v.len())));
                }
                limits = limits.with_base_speeds([v[0], v[1], v[2]]).py()?;
            }
            let shapes = RobotShapes::from_model(m).py()?;
            let names = shapes.bodies().iter().map(|b| b.name.clone()).collect();
            let wc = cons::WorldCollision::new(shapes, gain, safety_distance, limits.velocity_box()).py()?;
            Ok(WorldCollision {
                slot: Slot::new(m, "world collision".into(), 0.0, wc),
                names,
            })
        })
    }

    /// The collision bodies' names (as ``SelfCollision.bodies``).
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Sets the boxes fixed in the world: each ``(centre, half_extents)``
    /// or ``(centre, half_extents, quat_xyzw)`` [m], in the world frame.
    fn set_boxes(&mut self, py: Python<'_>, boxes: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let shapes = boxes
                .try_iter()
                .map_err(|_| value_error("boxes: expected a list of boxes"))?
                .enumerate()
                .map(|(k, item)| world_box(&item?, k))
                .collect::<PyResult<Vec<_>>>()?;
            self.slot.with_mut(py, |w| w.set_obstacles(shapes).py())
        })
    }

    /// Sets the bodies (by name, ``bodies``) kept off no box: a carried
    /// object resting on the surface it is lifted from.
    fn set_ignored(&mut self, py: Python<'_>, bodies: Vec<String>) -> PyResult<()> {
        guard(|| {
            let ids = bodies
                .iter()
                .map(|name| {
                    self.names
                        .iter()
                        .position(|n| n == name)
                        .map(cons::BodyId)
                        .ok_or_else(|| value_error(format!("set_ignored: no body `{name}`")))
                })
                .collect::<PyResult<Vec<_>>>()?;
            self.slot.with_mut(py, |w| w.set_ignored(&ids).py())
        })
    }

    /// The closest body and box at the last solve: ``(body name, box
    /// index, signed distance [m])``, or None (no box, or not solved yet).
    #[getter]
    fn nearest(&self, py: Python<'_>) -> PyResult<Option<(String, usize, f64)>> {
        self.slot
            .with(py, |w| Ok(w.nearest().map(|(b, o, d)| (self.names[b.0].clone(), o, d))))
    }
});
