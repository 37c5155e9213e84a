//! The command line of `inspect_urdf`:
//!
//! ```text
//! inspect_urdf ROBOT.urdf --tip LINK [--root LINK] [--q v1,v2,...]
//! ```
//!
//! (also compiled into `tests/inspect_urdf.rs`).

use std::path::PathBuf;

use taskstack::error::{Error, Result};
use taskstack::kinematics::inspect::{Inspection, inspect};

/// Usage line of the example.
pub const USAGE: &str = "usage: inspect_urdf ROBOT.urdf --tip LINK [--root LINK] [--q v1,v2,...]";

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
