//! `Model` and `Configuration`: the robot read from its URDF and its state
//! at one q.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use taskstack::kinematics::{self as kin, Base, FrameId, Jacobian};

use crate::convert::{
    Array, IntoPy, PoseArrays, finite_scalar, guard, matrix_array, pose_tuple, value_error, vector_n,
};

/// A robot model read from a URDF: an immutable kinematic tree on a fixed,
/// planar (``"planar"``), differential-drive (``"diff"``) or floating base.
///
/// q lists the movable joints depth-first in URDF order, then the base's
/// variables (``base_x, base_y, base_yaw``; a floating base's
/// ``base_x, base_y, base_z, base_qx, base_qy, base_qz, base_qw``). Mimic
/// joints follow their leader and are not variables.
#[pyclass(module = "taskstack", frozen)]
pub struct Model {
    pub(crate) inner: kin::Model,
}

fn parse_base(base: &str, height: f64) -> PyResult<Base> {
    let parsed = Base::parse(base).py()?;
    let height = finite_scalar(height, "height")?;
    Ok(match parsed {
        Base::Planar { .. } => Base::Planar { height },
        Base::DifferentialDrive { .. } => Base::DifferentialDrive { height },
        other if height != 0.0 => {
            return Err(value_error(format!(
                "height: only a planar or diff base has a height, not `{base}` ({other:?})"
            )));
        }
        other => other,
    })
}

impl Model {
    /// Resolves a frame by name (`KeyError` listing similar names).
    pub(crate) fn frame_id(&self, name: &str) -> PyResult<FrameId> {
        self.inner.frame(name).py()
    }

    /// Checks a configuration q.
    pub(crate) fn q(&self, q: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        let q = vector_n(q, what, self.inner.nq())?;
        self.inner.check_q(&q).py()?;
        Ok(q)
    }
}

#[pymethods]
impl Model {
    /// Reads the URDF file at ``path`` on ``base`` (``"fixed"``,
    /// ``"planar"``, ``"diff"`` or ``"floating"``); a planar or diff base's
    /// root is ``height`` [m] above the floor. With ``mimic_limits`` (the
    /// default) a mimic joint's own limits also bound its leader; a URDF
    /// whose mimic limits leave a leader one value or none is refused,
    /// and reads with ``mimic_limits=False``.
    ///
    /// Raises ``FileNotFoundError`` / ``OSError`` if the file cannot be
    /// read, ``ValueError`` for an unreadable or unsupported URDF or base.
    #[staticmethod]
    #[pyo3(signature = (path, base = "fixed", height = 0.0, mimic_limits = true))]
    fn from_urdf(path: std::path::PathBuf, base: &str, height: f64, mimic_limits: bool) -> PyResult<Model> {
        guard(|| {
            let base = parse_base(base, height)?;
            let builder = kin::ModelBuilder::from_urdf_file(&path).py()?;
            Ok(Model {
                inner: builder.base(base).mimic_limits(mimic_limits).build().py()?,
            })
        })
    }

    /// Reads URDF text (as :meth:`from_urdf`).
    #[staticmethod]
    #[pyo3(signature = (urdf, base = "fixed", height = 0.0, mimic_limits = true))]
    fn from_urdf_string(urdf: &str, base: &str, height: f64, mimic_limits: bool) -> PyResult<Model> {
        guard(|| {
            let base = parse_base(base, height)?;
            let builder = kin::ModelBuilder::from_urdf_str(urdf).py()?;
            Ok(Model {
                inner: builder.base(base).mimic_limits(mimic_limits).build().py()?,
            })
        })
    }

    /// The robot's name (the URDF's).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The base: ``"fixed"``, ``"planar"``, ``"diff"`` or ``"floating"``.
    #[getter]
    fn base(&self) -> &'static str {
        match self.inner.base() {
            Base::Fixed(_) => "fixed",
            Base::Planar { .. } => "planar",
            Base::DifferentialDrive { .. } => "diff",
            Base::Floating => "floating",
        }
    }

    /// Length of q.
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    /// Length of q̇ (the columns of every row).
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }

    /// Names of q's entries, ``base_*`` included (no mimic joints).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().to_vec()
    }

    /// Names of q̇'s entries (those of q but for a floating base's
    /// ``base_vx .. base_wz``).
    #[getter]
    fn velocity_names(&self) -> Vec<String> {
        self.inner.velocity_names().to_vec()
    }

    /// Names of every frame (every URDF link), the root first.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frame_names().into_iter().map(String::from).collect()
    }

    /// The limits of q's entries as three arrays ``(lower, upper,
    /// velocity)`` [rad or m, rad/s or m/s]; ``±inf`` where unbounded.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> (Array<'py>, Array<'py>, Array<'py>) {
        let limits = self.inner.joint_limits();
        let column = |f: fn(&kin::JointLimit) -> f64| PyArray1::from_vec(py, limits.iter().map(f).collect());
        (column(|l| l.lower), column(|l| l.upper), column(|l| l.velocity))
    }

    /// The robot's total mass [kg] (0 if the URDF gives no inertials).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// The neutral configuration: the middle of each bounded joint range, 0
    /// elsewhere (the identity orientation for a floating base).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.neutral())
    }

    /// ``q ⊕ q̇·dt`` as a new array: joints and planar base variables add
    /// ``q̇·dt``; a floating base's orientation turns by ``ω·dt``.
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let q = vector_n(q, "q", self.inner.nq())?;
            let qdot = vector_n(qdot, "qdot", self.inner.nv())?;
            Ok(PyArray1::from_vec(py, self.inner.integrate(&q, &qdot, dt).py()?))
        })
    }

    /// The forward kinematics of every frame at ``q``.
    fn configuration(&self, q: &Bound<'_, PyAny>) -> PyResult<Configuration> {
        guard(|| {
            let q = self.q(q, "q")?;
            Ok(Configuration {
                inner: self.inner.configure(&q).py()?,
            })
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, base={:?}, nq={}, nv={})",
            self.inner.name(),
            self.base(),
            self.inner.nq(),
            self.inner.nv()
        )
    }
}

/// A model's state at one configuration q: the pose of every frame,
/// computed once; poses and Jacobians are read from it.
#[pyclass(module = "taskstack")]
pub struct Configuration {
    pub(crate) inner: kin::Configuration,
}

#[pymethods]
impl Configuration {
    /// The configuration q (a copy).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q())
    }

    /// The model this state belongs to.
    #[getter]
    fn model(&self) -> Model {
        Model {
            inner: self.inner.model().clone(),
        }
    }

    /// Recomputes the state at a new ``q`` in place (no new object).
    fn update(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let model = self.inner.model().clone();
            let q = vector_n(q, "q", model.nq())?;
            self.inner.update(&model, &q).py()
        })
    }

    /// ``(position, quaternion_xyzw)`` of frame ``name`` in the world:
    /// position [m] (3,), unit quaternion ``[x, y, z, w]`` (4,) with
    /// ``w ≥ 0``. Raises ``KeyError`` for an unknown frame.
    fn frame_pose<'py>(&self, py: Python<'py>, name: &str) -> PyResult<PoseArrays<'py>> {
        guard(|| {
            let frame = self.inner.model().frame(name).py()?;
            Ok(pose_tuple(py, &self.inner.world_from(frame).py()?))
        })
    }

    /// ``(position, quaternion_xyzw)`` of frame ``name`` in the base frame
    /// (the URDF root).
    fn frame_pose_in_base<'py>(&self, py: Python<'py>, name: &str) -> PyResult<PoseArrays<'py>> {
        guard(|| {
            let frame = self.inner.model().frame(name).py()?;
            Ok(pose_tuple(py, &self.inner.base_from(frame).py()?))
        })
    }

    /// The 4×4 homogeneous transform ``world_from_frame`` of frame ``name``.
    fn frame_transform<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let frame = self.inner.model().frame(name).py()?;
            let p = self.inner.world_from(frame).py()?;
            let (r, t) = (p.rotation.m, p.translation);
            let values = vec![
                r[0][0], r[0][1], r[0][2], t.x, //
                r[1][0], r[1][1], r[1][2], t.y, //
                r[2][0], r[2][1], r[2][2], t.z, //
                0.0, 0.0, 0.0, 1.0,
            ];
            matrix_array(py, 4, 4, values)
        })
    }

    /// The (6, nv) Jacobian of frame ``name``'s origin, rows
    /// ``[vx vy vz wx wy wz]``: in world axes (``"world"``, the base's
    /// columns live), relative to the base in base axes (``"base"``), or in
    /// the frame's own axes (``"local"``).
    #[pyo3(signature = (name, expressed_in = "world"))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        expressed_in: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let frame = self.inner.model().frame(name).py()?;
            let nv = self.inner.nv();
            let mut j = Jacobian::zeros(nv);
            let origin = taskstack::spatial::Vec3::ZERO;
            match expressed_in {
                "world" => self.inner.jacobian_world(frame, origin, &mut j),
                "base" => self.inner.jacobian_base(frame, origin, &mut j),
                "local" => self.inner.jacobian_local(frame, origin, &mut j),
                other => {
                    return Err(value_error(format!(
                        "expressed_in: `{other}` is not one of world, base, local"
                    )));
                }
            }
            .py()?;
            let values = (0..6).flat_map(|i| j.row(i).to_vec()).collect();
            matrix_array(py, 6, nv, values)
        })
    }

    /// The centre of mass in the world [m] (``ValueError`` if the model has
    /// no mass).
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| Ok(crate::convert::position_array(py, self.inner.com().py()?)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Configuration(model={:?}, q={:?})",
            self.inner.model().name(),
            self.inner.q()
        )
    }
}
