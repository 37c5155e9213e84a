//! A serial chain read from URDF.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Result, suggest};
use crate::kinematics::chain::{JointLimit, KinematicChain, LinkId, check_out, check_point, check_q};
use crate::kinematics::{Jacobian, joint_column};
use crate::spatial::{Mat3, Pose, Vec3};

/// The motion of a joint of a [`UrdfChain`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis `[rad]` (URDF `revolute` or
    /// `continuous`).
    Revolute,
    /// Translation along the joint axis `[m]` (URDF `prismatic`).
    Prismatic,
}

/// How a link moves relative to its parent.
#[derive(Clone, Copy, Debug)]
enum Motion {
    Fixed,
    Joint {
        kind: JointKind,
        axis: Vec3,
        index: usize,
    },
}

/// One link of the arena: its parent and the joint that carries it.
#[derive(Clone, Debug)]
struct Node {
    name: String,
    parent: Option<usize>,
    /// The joint's `<origin>`: parent link frame from joint frame.
    parent_from_joint: Pose,
    motion: Motion,
    /// Number of leading chain joints that move this link.
    moved_by: usize,
}

impl Node {
    /// `parent_from_link` for this node's joint position.
    fn local_pose(&self, q: &[f64]) -> Pose {
        match self.motion {
            Motion::Fixed => self.parent_from_joint,
            Motion::Joint { kind, axis, index } => {
                let motion = match kind {
                    JointKind::Revolute => Pose::new(Mat3::from_axis_angle(axis, q[index]), Vec3::ZERO),
                    JointKind::Prismatic => Pose::from_translation(axis * q[index]),
                };
                self.parent_from_joint * motion
            }
        }
    }
}

/// A serial kinematic chain from a root link to a tip link of a URDF tree.
///
/// Joints on the chain may be `revolute`, `continuous`, `prismatic` or
/// `fixed`, with any origin and any (non-zero, normalised) axis; the
/// transform of a joint from its parent link is
/// `Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll) · Motion(axis, q)`.
/// Links hanging off chain links through fixed joints (tool frames, sensor
/// mounts) can be addressed too; links behind movable joints off the chain
/// are left out. Meshes are never loaded.
///
/// Limits: a continuous joint has infinite position limits; a velocity limit
/// that is absent or zero is read as unlimited (`+∞`).
#[derive(Clone, Debug)]
pub struct UrdfChain {
    nodes: Vec<Node>,
    tip: usize,
    joint_names: Vec<String>,
    joint_limits: Vec<JointLimit>,
    joint_kinds: Vec<JointKind>,
    /// Arena index of the child link of each movable joint.
    joint_nodes: Vec<usize>,
}

fn invalid(reason: String) -> Error {
    Error::InvalidUrdf { reason }
}

fn finite3(v: [f64; 3], what: impl FnOnce() -> String) -> Result<()> {
    crate::error::ensure_finite(&v, what)
}

fn origin_pose(j: &urdf_rs::Joint) -> Result<Pose> {
    finite3(j.origin.xyz.0, || format!("origin xyz of joint `{}`", j.name))?;
    finite3(j.origin.rpy.0, || format!("origin rpy of joint `{}`", j.name))?;
    Ok(Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0))
}

impl UrdfChain {
    /// Reads the chain from `root` (default: the tree's root link) to `tip`
    /// out of URDF text.
    ///
    /// Errors: unreadable XML or a document that is not a URDF robot
    /// ([`Error::Urdf`], [`Error::InvalidUrdf`]); an unknown link
    /// ([`Error::UnknownFrame`], with similar names); a tip that is not below
    /// the root ([`Error::InvalidParameter`]); a floating, planar, spherical
    /// or mimic joint on the chain, a zero axis, `lower > upper`, or a
    /// non-finite number ([`Error::InvalidUrdf`], [`Error::NonFinite`]).
    pub fn from_str(urdf: &str, root: Option<&str>, tip: &str) -> Result<UrdfChain> {
        let robot = read_robot(urdf)?;
        Self::from_robot(&robot, root, tip)
    }

    /// Like [`UrdfChain::from_str`], reading the URDF from a file.
    pub fn from_file(path: impl AsRef<Path>, root: Option<&str>, tip: &str) -> Result<UrdfChain> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_str(&text, root, tip)
    }

    pub(crate) fn from_robot(robot: &urdf_rs::Robot, root: Option<&str>, tip: &str) -> Result<UrdfChain> {
        if robot.links.is_empty() {
            return Err(invalid("no <link> elements: not a URDF <robot>".into()));
        }
        let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        let unknown = |name: &str| Error::UnknownFrame {
            kind: "link",
            name: name.to_owned(),
            available: suggest(name, link_names.iter().copied()),
        };
        // The joint carrying each link, and the joints leaving each link.
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut child_joints: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            for l in [&j.parent.link, &j.child.link] {
                if !link_names.contains(&l.as_str()) {
                    return Err(invalid(format!(
                        "joint `{}` refers to a missing link `{l}`",
                        j.name
                    )));
                }
            }
            if parent_joint.insert(&j.child.link, j).is_some() {
                return Err(invalid(format!(
                    "link `{}` is the child of two joints",
                    j.child.link
                )));
            }
            child_joints.entry(&j.parent.link).or_default().push(j);
        }
        let root = match root {
            Some(r) if link_names.contains(&r) => r,
            Some(r) => return Err(unknown(r)),
            None => {
                let roots: Vec<&str> = link_names
                    .iter()
                    .copied()
                    .filter(|l| !parent_joint.contains_key(l))
                    .collect();
                match roots.as_slice() {
                    [r] => *r,
                    [] => return Err(invalid("the links form a loop: no root link".into())),
                    _ => {
                        return Err(invalid(format!(
                            "several root links ({}); name the chain's root",
                            roots.join(", ")
                        )));
                    }
                }
            }
        };
        if !link_names.contains(&tip) {
            return Err(unknown(tip));
        }

        // Walk up from the tip to the root.
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut at = tip;
        while at != root {
            match parent_joint.get(at) {
                Some(j) if path.len() <= robot.joints.len() => {
                    path.push(j);
                    at = &j.parent.link;
                }
                _ => {
                    return Err(Error::InvalidParameter {
                        name: "tip".into(),
                        reason: format!("link `{tip}` is not below the root link `{root}`"),
                    });
                }
            }
        }
        path.reverse();

        let mut chain = UrdfChain {
            nodes: vec![Node {
                name: root.to_owned(),
                parent: None,
                parent_from_joint: Pose::IDENTITY,
                motion: Motion::Fixed,
                moved_by: 0,
            }],
            tip: path.len(),
            joint_names: Vec::new(),
            joint_limits: Vec::new(),
            joint_kinds: Vec::new(),
            joint_nodes: Vec::new(),
        };
        for j in &path {
            chain.push_chain_joint(j)?;
        }
        // Links fixed to the chain (breadth first, so parents come first).
        let mut i = 0;
        while i < chain.nodes.len() {
            let name = chain.nodes[i].name.clone();
            for j in child_joints.get(name.as_str()).into_iter().flatten() {
                let on_chain = chain.nodes.iter().any(|n| n.name == j.child.link);
                if j.joint_type == urdf_rs::JointType::Fixed && !on_chain {
                    chain.nodes.push(Node {
                        name: j.child.link.clone(),
                        parent: Some(i),
                        parent_from_joint: origin_pose(j)?,
                        motion: Motion::Fixed,
                        moved_by: chain.nodes[i].moved_by,
                    });
                }
            }
            i += 1;
        }
        Ok(chain)
    }

    /// Appends the chain joint `j` and its child link.
    fn push_chain_joint(&mut self, j: &urdf_rs::Joint) -> Result<()> {
        use urdf_rs::JointType as T;
        let parent = self.nodes.len() - 1;
        let parent_from_joint = origin_pose(j)?;
        let kind = match j.joint_type {
            T::Fixed => None,
            T::Revolute | T::Continuous => Some(JointKind::Revolute),
            T::Prismatic => Some(JointKind::Prismatic),
            ref other => {
                return Err(invalid(format!(
                    "joint `{}` on the chain is {other:?}; only revolute, continuous, prismatic and \
                     fixed joints are supported",
                    j.name
                )));
            }
        };
        let motion = match kind {
            None => Motion::Fixed,
            Some(kind) => {
                if j.mimic.is_some() {
                    return Err(invalid(format!(
                        "joint `{}` on the chain is a mimic joint, which is not supported",
                        j.name
                    )));
                }
                finite3(j.axis.xyz.0, || format!("axis of joint `{}`", j.name))?;
                let axis = Vec3::from_array(j.axis.xyz.0)
                    .try_normalize()
                    .ok_or_else(|| invalid(format!("joint `{}` has a zero axis", j.name)))?;
                let limit = Self::limit(j)?;
                let index = self.joint_names.len();
                self.joint_names.push(j.name.clone());
                self.joint_limits.push(limit);
                self.joint_kinds.push(kind);
                self.joint_nodes.push(parent + 1);
                Motion::Joint { kind, axis, index }
            }
        };
        self.nodes.push(Node {
            name: j.child.link.clone(),
            parent: Some(parent),
            parent_from_joint,
            motion,
            moved_by: self.joint_names.len(),
        });
        Ok(())
    }

    fn limit(j: &urdf_rs::Joint) -> Result<JointLimit> {
        super::urdf_tree::urdf_limit(j)
    }

    /// The tip link.
    pub fn tip(&self) -> LinkId {
        LinkId(self.tip)
    }

    /// Name of the tip link.
    pub fn tip_name(&self) -> &str {
        &self.nodes[self.tip].name
    }

    /// The root link (the frame poses are expressed in).
    pub fn root(&self) -> LinkId {
        LinkId(0)
    }

    /// Number of addressable links.
    pub fn link_count(&self) -> usize {
        self.nodes.len()
    }

    /// The kind of each joint, in `q` order.
    pub fn joint_kinds(&self) -> &[JointKind] {
        &self.joint_kinds
    }

    /// The parent of `link` (`None` for the root).
    pub fn parent(&self, link: LinkId) -> Result<Option<LinkId>> {
        Ok(self.node(link)?.parent.map(LinkId))
    }

    /// The transform `parent_from_link` of `link`'s joint at joint positions
    /// `q` (the identity for the root).
    pub fn parent_from_link(&self, q: &[f64], link: LinkId) -> Result<Pose> {
        check_q(q, self.dof())?;
        Ok(self.node(link)?.local_pose(q))
    }

    /// How many joints move `link`: the joints `0..n` in `q` order (a link of
    /// a serial chain is moved by a leading run of its joints).
    pub fn moving_joint_count(&self, link: LinkId) -> Result<usize> {
        Ok(self.node(link)?.moved_by)
    }

    /// Forward kinematics of every link: `out[i]` = `root_from_link` of the
    /// link with [`LinkId::index`] `i`. `out` is resized (allocating only the
    /// first time).
    pub fn forward_kinematics(&self, q: &[f64], out: &mut Vec<Pose>) -> Result<()> {
        check_q(q, self.dof())?;
        out.resize(self.nodes.len(), Pose::IDENTITY);
        self.forward_unchecked(q, out);
        Ok(())
    }

    /// [`UrdfChain::forward_kinematics`] without the checks; `out` must have
    /// one entry per link.
    pub(crate) fn forward_unchecked(&self, q: &[f64], out: &mut [Pose]) {
        for (i, node) in self.nodes.iter().enumerate() {
            out[i] = match node.parent {
                None => Pose::IDENTITY,
                Some(p) => out[p] * node.local_pose(q),
            };
        }
    }

    fn node(&self, link: LinkId) -> Result<&Node> {
        self.nodes.get(link.0).ok_or_else(|| Error::InvalidParameter {
            name: "link".into(),
            reason: format!("link id {} out of range ({} links)", link.0, self.nodes.len()),
        })
    }
}

impl KinematicChain for UrdfChain {
    fn dof(&self) -> usize {
        self.joint_names.len()
    }

    fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.joint_limits
    }

    fn link_names(&self) -> Vec<&str> {
        self.nodes.iter().map(|n| n.name.as_str()).collect()
    }

    fn root_name(&self) -> &str {
        &self.nodes[0].name
    }

    fn link_pose(&self, q: &[f64], link: LinkId) -> Result<Pose> {
        check_q(q, self.dof())?;
        let mut node = self.node(link)?;
        let mut root_from_link = Pose::IDENTITY;
        while let Some(p) = node.parent {
            root_from_link = node.local_pose(q) * root_from_link;
            node = &self.nodes[p];
        }
        Ok(root_from_link)
    }

    fn point_jacobian(&self, q: &[f64], link: LinkId, point_in_link: Vec3, out: &mut Jacobian) -> Result<()> {
        check_out(out, self.dof())?;
        check_point(point_in_link)?;
        let root_from_link = self.link_pose(q, link)?;
        let p = root_from_link.transform_point(point_in_link);
        out.fill_zero();
        // Walk up from the link; `c_from_link` is the pose of the link in the
        // current node's frame.
        let mut i = link.0;
        let mut c_from_link = Pose::IDENTITY;
        loop {
            let node = &self.nodes[i];
            if let Motion::Joint { kind, axis, index } = node.motion {
                let root_from_c = root_from_link * c_from_link.inverse();
                let (v, w) = joint_column(kind, root_from_c.rotation * axis, root_from_c.translation, p);
                out.set_column(index, v, w);
            }
            match node.parent {
                Some(parent) => {
                    c_from_link = node.local_pose(q) * c_from_link;
                    i = parent;
                }
                None => break,
            }
        }
        Ok(())
    }
}

/// Joins a multi-line message into one line.
pub(crate) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Reads URDF text with `urdf-rs`, without the `<texture>` elements of
/// visual materials: the model reads no visual, and `urdf-rs` refuses a
/// texture without a file name, which other readers accept (iCub's and
/// Romeo's descriptions have them).
///
/// # Errors
/// [`Error::Urdf`] with the reader's message on one line; a missing
/// attribute is named as such, and so is a misspelt name the model would
/// read (`urdf_names.rs`).
pub(crate) fn read_robot(urdf: &str) -> Result<urdf_rs::Robot> {
    if urdf.trim().is_empty() {
        return Err(Error::Urdf("the text is empty".into()));
    }
    if let Some(root) = root_element(urdf).filter(|r| *r != "robot") {
        return Err(Error::Urdf(format!(
            "the root element is `<{root}>`, not `<robot>`: not a URDF"
        )));
    }
    if let Some(message) = super::urdf_names::misspelt_name(urdf) {
        return Err(Error::Urdf(message));
    }
    let text = without_textures(urdf);
    urdf_rs::read_from_string(&text).map_err(|e| {
        let mut message = one_line(&e.to_string());
        if let Some(field) = message
            .split("missing field `")
            .nth(1)
            .and_then(|r| r.split('`').next())
        {
            message.push_str(&format!(" (an element lacks its `{field}` attribute)"));
        } else if message.contains("No elements found") {
            message.push_str(" (the text holds no XML element: is it a URDF?)");
        } else if message.contains("float")
            && let Some(bad) = first_bad_number(urdf)
        {
            message.push_str(&format!(" ({bad})"));
        }
        Error::Urdf(message)
    })
}

/// The name of the document's first element, after any XML declaration,
/// comments and doctype; `None` if there is none.
fn root_element(text: &str) -> Option<&str> {
    let mut rest = text.trim_start_matches('\u{feff}');
    loop {
        rest = rest.trim_start();
        let skip = if let Some(inside) = rest.strip_prefix("<?") {
            inside.find("?>").map(|k| k + 4)
        } else if let Some(inside) = rest.strip_prefix("<!--") {
            inside.find("-->").map(|k| k + 7)
        } else if rest.starts_with("<!") {
            rest.find('>').map(|k| k + 1)
        } else {
            break;
        };
        rest = &rest[skip?..];
    }
    let name = rest.strip_prefix('<')?;
    let end = name
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .unwrap_or(name.len());
    Some(&name[..end]).filter(|n| !n.is_empty())
}

/// The attributes of a URDF whose values are numbers (or lists of them).
const NUMERIC_ATTRIBUTES: [&str; 22] = [
    "xyz",
    "rpy",
    "lower",
    "upper",
    "effort",
    "velocity",
    "value",
    "radius",
    "length",
    "size",
    "scale",
    "multiplier",
    "offset",
    "damping",
    "friction",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "rgba",
];

/// The first numeric attribute of `urdf` whose value does not read as
/// numbers, with its line: `` `lower="abc"` on line 12 ``.
fn first_bad_number(urdf: &str) -> Option<String> {
    for (line, text) in urdf.lines().enumerate() {
        for name in NUMERIC_ATTRIBUTES {
            let pattern = format!("{name}=");
            for (at, _) in text.match_indices(&pattern) {
                // The whole attribute name: at the line's start or after a space.
                if text[..at].chars().next_back().is_some_and(|c| !c.is_whitespace()) {
                    continue;
                }
                let rest = &text[at + pattern.len()..];
                let Some(quote) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                    continue;
                };
                let Some(end) = rest[1..].find(quote) else {
                    continue;
                };
                let value = &rest[1..1 + end];
                if value.split_whitespace().any(|v| v.parse::<f64>().is_err()) {
                    return Some(format!("`{name}={quote}{value}{quote}` on line {}", line + 1));
                }
            }
        }
    }
    None
}

/// `urdf` without its `<texture …/>` and `<texture …>…</texture>`
/// elements (borrowed unchanged if it has none). Comments and CDATA are
/// copied as they are, a `>` inside a quoted attribute does not end a
/// tag, and an element left open is left for the reader to report.
fn without_textures(urdf: &str) -> std::borrow::Cow<'_, str> {
    const OPEN: &str = "<texture";
    if !urdf.contains(OPEN) {
        return std::borrow::Cow::Borrowed(urdf);
    }
    let b = urdf.as_bytes();
    // The index just past the `>` that ends the tag opened before `from`.
    let tag_end = |from: usize| -> Option<usize> {
        let mut quote = None;
        for (k, &c) in b.iter().enumerate().skip(from) {
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None if c == b'"' || c == b'\'' => quote = Some(c),
                None if c == b'>' => return Some(k + 1),
                None => {}
            }
        }
        None
    };
    let skip_to = |from: usize, marker: &str| urdf[from..].find(marker).map(|k| from + k + marker.len());
    let (mut out, mut copied, mut i) = (String::with_capacity(urdf.len()), 0, 0);
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
        } else if urdf[i..].starts_with("<!--") {
            i = skip_to(i + 4, "-->").unwrap_or(b.len());
        } else if urdf[i..].starts_with("<![CDATA[") {
            i = skip_to(i + 9, "]]>").unwrap_or(b.len());
        } else if urdf[i..].starts_with(OPEN)
            && b.get(i + OPEN.len())
                .is_some_and(|c| c.is_ascii_whitespace() || *c == b'/' || *c == b'>')
        {
            let Some(after) = tag_end(i + OPEN.len()) else {
                break;
            };
            let end = if b[after - 2] == b'/' {
                Some(after)
            } else {
                // The closing tag, `</texture` then spaces and `>`.
                let mut at = after;
                loop {
                    let Some(k) = urdf[at..].find("</texture") else {
                        break None;
                    };
                    let rest = &urdf[at + k + "</texture".len()..];
                    let trimmed = rest.trim_start();
                    if trimmed.starts_with('>') {
                        break Some(urdf.len() - trimmed.len() + 1);
                    }
                    at += k + 1;
                }
            };
            let Some(end) = end else {
                break;
            };
            out.push_str(&urdf[copied..i]);
            copied = end;
            i = end;
        } else {
            i += 1;
        }
    }
    out.push_str(&urdf[copied..]);
    std::borrow::Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::root_element;

    #[test]
    fn the_root_element_is_found_after_declarations_comments_and_doctypes() {
        for (text, root) in [
            ("<robot name='r'/>", Some("robot")),
            ("\u{feff}  \n<robot\nname='r'>", Some("robot")),
            (
                "<?xml version='1.0'?><!-- <sdf> > --><!DOCTYPE robot><sdf version='1.6'>",
                Some("sdf"),
            ),
            ("<!---->\n<Robot/>", Some("Robot")),
            ("<!-->--><robot/>", Some("robot")),
            ("<?xml?><urdf:robot xmlns:urdf='u'>", Some("urdf:robot")),
            ("<!-- unterminated <robot>", None),
            ("<?xml version='1.0'", None),
            ("no element", None),
            ("", None),
            ("< robot>", None),
        ] {
            assert_eq!(root_element(text), root, "{text:?}");
        }
    }
}
