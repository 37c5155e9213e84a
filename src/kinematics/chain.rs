//! The [`KinematicChain`] trait and the small types it speaks in.

use crate::error::{Error, Result, ensure_finite};
use crate::kinematics::Jacobian;
use crate::spatial::{Pose, Vec3};

/// Position and velocity limits of one joint.
///
/// Units are those of the joint: `[rad]`, `[rad/s]` for revolute joints,
/// `[m]`, `[m/s]` for prismatic ones. A continuous joint has
/// `lower = -∞`, `upper = +∞`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest speed (≥ 0; `+∞` if unlimited).
    pub velocity: f64,
}

impl JointLimit {
    /// No position limit, the given speed limit.
    pub const fn unbounded(velocity: f64) -> Self {
        JointLimit {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity,
        }
    }
}

/// A link of one particular chain, resolved once from its name with
/// [`KinematicChain::link_id`].
///
/// An id is an index into the chain that issued it; using it with another
/// chain gives that chain's link of the same index, or an error if there is
/// none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub(crate) usize);

impl LinkId {
    /// The link's index in its chain's [`KinematicChain::link_names`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// Anything that maps joint positions to link poses and Jacobians.
///
/// Poses are `root_from_link`; Jacobians are geometric, of a point fixed on a
/// link, expressed in the root's axes, with one column per joint in
/// [`KinematicChain::joint_names`] order.
pub trait KinematicChain {
    /// Number of joints (length of `q`).
    fn dof(&self) -> usize;

    /// Names of the joints, in `q` order.
    fn joint_names(&self) -> &[String];

    /// Limits of the joints, in `q` order.
    fn joint_limits(&self) -> &[JointLimit];

    /// Names of the links that can be addressed, the root first; a link's
    /// position in this list is its [`LinkId::index`].
    fn link_names(&self) -> Vec<&str>;

    /// Name of the root link (the frame poses are expressed in).
    fn root_name(&self) -> &str {
        self.link_names()[0]
    }

    /// Resolves a link name; unknown names give [`Error::UnknownFrame`]
    /// listing similar names.
    fn link_id(&self, name: &str) -> Result<LinkId> {
        let names = self.link_names();
        match names.iter().position(|n| *n == name) {
            Some(i) => Ok(LinkId(i)),
            None => Err(Error::UnknownFrame {
                kind: "link",
                name: name.to_owned(),
                available: crate::error::suggest(name, names),
            }),
        }
    }

    /// The pose `root_from_link` at joint positions `q`.
    fn link_pose(&self, q: &[f64], link: LinkId) -> Result<Pose>;

    /// Fills `out` (6 × [`dof`](KinematicChain::dof)) with the geometric
    /// Jacobian of the point `point_in_link` `[m]` fixed on `link`: rows
    /// `[v; ω]` in the root's axes.
    fn point_jacobian(&self, q: &[f64], link: LinkId, point_in_link: Vec3, out: &mut Jacobian) -> Result<()>;
}

/// Checks a joint vector's length and values.
pub(crate) fn check_q(q: &[f64], dof: usize) -> Result<()> {
    if q.len() != dof {
        return Err(Error::DimensionMismatch {
            what: "joint positions q".into(),
            expected: dof,
            got: q.len(),
        });
    }
    ensure_finite(q, || "joint positions q".into())
}

/// Checks a vector's length.
pub(crate) fn check_len(v: &[f64], n: usize, what: &str) -> Result<()> {
    if v.len() != n {
        return Err(Error::DimensionMismatch {
            what: what.into(),
            expected: n,
            got: v.len(),
        });
    }
    Ok(())
}

/// Checks a Jacobian buffer's width.
pub(crate) fn check_out(out: &Jacobian, dof: usize) -> Result<()> {
    if out.cols() != dof {
        return Err(Error::DimensionMismatch {
            what: "Jacobian columns".into(),
            expected: dof,
            got: out.cols(),
        });
    }
    Ok(())
}

/// Checks a point given on a link.
pub(crate) fn check_point(p: Vec3) -> Result<()> {
    if p.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "point on link".into(),
        })
    }
}
