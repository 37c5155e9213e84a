//! The logic of the `inspect_urdf` example: read a chain from a URDF and
//! report the tip's pose and Jacobian as JSON.
//!
//! ```text
//! inspect_urdf ROBOT.urdf --tip LINK [--root LINK] [--q v1,v2,...]
//! ```

use std::path::PathBuf;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::kinematics::{Jacobian, KinematicChain, UrdfChain};

/// Usage line of the example.
pub const USAGE: &str = "usage: inspect_urdf ROBOT.urdf --tip LINK [--root LINK] [--q v1,v2,...]";

/// What `inspect_urdf` prints (as one JSON object, fields in this order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Inspection {
    /// Root link of the chain.
    pub root: String,
    /// Tip link of the chain.
    pub tip: String,
    /// The movable joints, root to tip.
    pub joints: Vec<String>,
    /// Origin of the tip in the root frame `[m]`.
    pub position: [f64; 3],
    /// Orientation of the tip in the root frame, `[x, y, z, w]` (scalar
    /// last, `w ≥ 0`).
    pub quaternion_xyzw: [f64; 4],
    /// Six rows `[vx vy vz wx wy wz]` of the tip origin's Jacobian in the
    /// root's axes, one column per joint.
    pub jacobian: Vec<Vec<f64>>,
}

/// Parsed command line of `inspect_urdf`.
#[derive(Clone, Debug, PartialEq)]
pub struct InspectArgs {
    /// The URDF file.
    pub urdf_path: PathBuf,
    /// Root link of the chain (default: the tree's root).
    pub root: Option<String>,
    /// Tip link of the chain.
    pub tip: String,
    /// Joint positions, root to tip (default: all zero) `[rad]` or `[m]`.
    pub q: Option<Vec<f64>>,
}

fn bad(name: &str, reason: impl Into<String>) -> Error {
    Error::InvalidParameter {
        name: name.into(),
        reason: reason.into(),
    }
}

impl InspectArgs {
    /// Parses the arguments after the program name. Option values may start
    /// with `-` (`--q -0.5,1.2`) and may also be given as `--q=…`.
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<InspectArgs> {
        let mut args = args.into_iter();
        let (mut path, mut root, mut tip, mut q) = (None, None, None, None);
        while let Some(arg) = args.next() {
            let (flag, inline) = match arg.split_once('=') {
                Some((f, v)) if f.starts_with("--") => (f.to_owned(), Some(v.to_owned())),
                _ => (arg.clone(), None),
            };
            let mut value = || {
                inline
                    .clone()
                    .or_else(|| args.next())
                    .ok_or_else(|| bad(&flag, format!("{flag} needs a value")))
            };
            match flag.as_str() {
                "--tip" => tip = Some(value()?),
                "--root" => root = Some(value()?),
                "--q" => q = Some(parse_q(&value()?)?),
                f if f.starts_with("--") => return Err(bad(f, format!("unknown option {f}; {USAGE}"))),
                _ if path.is_none() => path = Some(PathBuf::from(arg)),
                _ => return Err(bad("ROBOT.urdf", format!("unexpected extra argument `{arg}`"))),
            }
        }
        Ok(InspectArgs {
            urdf_path: path.ok_or_else(|| bad("ROBOT.urdf", format!("missing URDF file; {USAGE}")))?,
            root,
            tip: tip.ok_or_else(|| bad("--tip", format!("missing --tip LINK; {USAGE}")))?,
            q,
        })
    }

    /// Reads the URDF file and runs [`inspect`].
    pub fn run(&self) -> Result<Inspection> {
        let text = std::fs::read_to_string(&self.urdf_path).map_err(|source| Error::Io {
            path: self.urdf_path.clone(),
            source,
        })?;
        inspect(&text, self.root.as_deref(), &self.tip, self.q.as_deref())
    }
}

/// Parses comma-separated joint values (`-0.5,1.2`; empty text is no
/// values).
pub fn parse_q(text: &str) -> Result<Vec<f64>> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .map(|s| {
            let v: f64 = s
                .trim()
                .parse()
                .map_err(|_| bad("--q", format!("`{}` is not a number", s.trim())))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::NonFinite { what: "--q".into() })
            }
        })
        .collect()
}

/// The chain from `root` to `tip` of `urdf` at joint positions `q`
/// (default zeros): the pose `root_from_tip` and the Jacobian of the tip
/// origin.
pub fn inspect(urdf: &str, root: Option<&str>, tip: &str, q: Option<&[f64]>) -> Result<Inspection> {
    let chain = UrdfChain::from_str(urdf, root, tip)?;
    let zeros = vec![0.0; chain.dof()];
    let q = q.unwrap_or(&zeros);
    if q.len() != chain.dof() {
        return Err(Error::DimensionMismatch {
            what: format!("--q (joints {})", chain.joint_names().join(", ")),
            expected: chain.dof(),
            got: q.len(),
        });
    }
    let pose = chain.link_pose(q, chain.tip())?;
    let mut jac = Jacobian::zeros(chain.dof());
    chain.point_jacobian(q, chain.tip(), crate::spatial::Vec3::ZERO, &mut jac)?;
    let quat = pose.quat();
    let rows: Vec<Vec<f64>> = (0..6).map(|i| jac.row(i).to_vec()).collect();
    Ok(Inspection {
        root: chain.root_name().to_owned(),
        tip: chain.tip_name().to_owned(),
        joints: chain.joint_names().to_vec(),
        position: pose.translation.to_array(),
        quaternion_xyzw: [quat.x, quat.y, quat.z, quat.w],
        jacobian: rows,
    })
}
