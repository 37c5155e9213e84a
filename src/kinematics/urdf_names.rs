//! Misspelt element and attribute names in a URDF's joints and links. The
//! reader ignores names it does not know, so a misspelling reads as the
//! name left out: `<limit lower="-1" uper="1" …/>` gives the joint the
//! range [−1, 0] (before URDF 1.2 a missing `upper` is 0), `<orgin …/>` an
//! identity origin, `<inertal>` a massless link. A name the format does not
//! define for its element is refused when it is one letter (two, for names
//! of five letters or more) away from a name it does define that the
//! element lacks; other unknown names (extensions, e.g. a vendor's
//! attribute, or a namespaced one) are left alone. Checked: `<joint>` and
//! its elements (also those the model does not read: calibration,
//! dynamics, the safety controller), a `<link>`'s elements, and its
//! `<inertial>` and `<collision>`; not the visuals, `<transmission>`,
//! `<gazebo>` and the like.

use quick_xml::events::{BytesStart, Event};

use crate::error::edit_distance;

/// The attributes and child elements the format defines for an element.
struct Known {
    attributes: &'static [&'static str],
    children: &'static [&'static str],
}

/// What the format defines for the element at `path` (names from
/// `<robot>` down), if the model reads it.
fn known(path: &[Vec<u8>]) -> Option<Known> {
    let names: Vec<&[u8]> = path.iter().map(|n| n.as_slice()).collect();
    let k = |attributes, children| Some(Known { attributes, children });
    const ORIGIN: &[&str] = &["xyz", "rpy", "quat_xyzw"];
    match names.as_slice() {
        [b"robot", b"joint"] => k(
            &["name", "type"],
            &[
                "origin",
                "parent",
                "child",
                "axis",
                "calibration",
                "dynamics",
                "limit",
                "mimic",
                "safety_controller",
            ],
        ),
        [b"robot", b"joint", child] => k(
            match *child {
                b"origin" => ORIGIN,
                b"parent" | b"child" => &["link"],
                b"axis" => &["xyz"],
                b"calibration" => &["rising", "falling", "reference_position"],
                b"dynamics" => &["damping", "friction"],
                b"limit" => &[
                    "lower",
                    "upper",
                    "effort",
                    "velocity",
                    "acceleration",
                    "deceleration",
                    "jerk",
                ],
                b"mimic" => &["joint", "multiplier", "offset"],
                b"safety_controller" => &["soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"],
                _ => return None,
            },
            &[],
        ),
        [b"robot", b"link"] => k(&["name"], &["inertial", "visual", "collision"]),
        [b"robot", b"link", b"inertial"] => k(&[], &["origin", "mass", "inertia"]),
        [b"robot", b"link", b"inertial", child] => k(
            match *child {
                b"origin" => ORIGIN,
                b"mass" => &["value"],
                b"inertia" => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
                _ => return None,
            },
            &[],
        ),
        [b"robot", b"link", b"collision"] => k(&["name"], &["origin", "geometry"]),
        [b"robot", b"link", b"collision", b"origin"] => k(ORIGIN, &[]),
        [b"robot", b"link", b"collision", b"geometry"] => {
            k(&[], &["box", "cylinder", "capsule", "sphere", "mesh"])
        }
        [b"robot", b"link", b"collision", b"geometry", shape] => k(
            match *shape {
                b"box" => &["size"],
                b"cylinder" | b"capsule" => &["radius", "length"],
                b"sphere" => &["radius"],
                b"mesh" => &["filename", "scale"],
                _ => return None,
            },
            &[],
        ),
        _ => None,
    }
}

/// A misspelt name in `urdf` (a misspelt attribute as its element opens, a
/// misspelt child element as its parent closes) or a joint without a type
/// the format defines, as a message with the line of the element, the
/// joint or link it is in and the name it is close to; `None` if there is
/// none, or if the text is not well-formed XML (the reader reports that).
pub(crate) fn misspelt_name(urdf: &str) -> Option<String> {
    let mut reader = quick_xml::Reader::from_str(urdf);
    // Element names from the root down, and for each open element its
    // children so far, with their offsets.
    let mut path: Vec<Vec<u8>> = Vec::new();
    let mut children: Vec<Vec<(Vec<u8>, usize)>> = Vec::new();
    // The joint or link being read: " joint `elbow`".
    let mut owner = String::new();
    let located =
        |at: usize, owner: &str, message: String| format!("{}{owner}: {message}", line_of(urdf, at));
    loop {
        let at = reader.buffer_position() as usize;
        let (start, empty) = match reader.read_event().ok()? {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                if let (Some(seen), Some(known)) = (children.pop(), known(&path))
                    && let Some((message, at)) = check_children(&seen, known.children)
                {
                    return Some(located(at, &owner, message));
                }
                path.pop();
                continue;
            }
            Event::Eof => return None,
            _ => continue,
        };
        let name = start.name().as_ref().to_vec();
        if let Some(seen) = children.last_mut() {
            seen.push((name.clone(), at));
        }
        path.push(name);
        if path.len() == 2 {
            owner = format!(
                " {} `{}`",
                String::from_utf8_lossy(&path[1]),
                attribute(&start, b"name")
            );
        }
        if let Some(known) = known(&path)
            && let Some(message) = check_attributes(&start, known.attributes)
        {
            return Some(located(at, &owner, message));
        }
        if let [robot, joint] = path.as_slice()
            && robot.as_slice() == b"robot"
            && joint.as_slice() == b"joint"
            && let Some(message) = check_joint_type(&start)
        {
            return Some(located(at, &owner, message));
        }
        if empty {
            path.pop();
        } else {
            children.push(Vec::new());
        }
    }
}

/// "line 12," for the byte offset `at` of `urdf`.
fn line_of(urdf: &str, at: usize) -> String {
    let before = &urdf.as_bytes()[..at.min(urdf.len())];
    format!("line {},", 1 + before.iter().filter(|&&c| c == b'\n').count())
}

/// The value of attribute `key` of `start`, or "" without it.
fn attribute(start: &BytesStart<'_>, key: &[u8]) -> String {
    start
        .attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key)
        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
        .unwrap_or_default()
}

/// The joint types of the URDF format.
const JOINT_TYPES: [&str; 6] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
];

/// A message if the `<joint>` `start` has no `type` or one the format does
/// not define (naming the type it misspells, if any): the XML reader's own
/// message names neither the joint nor the line.
fn check_joint_type(start: &BytesStart<'_>) -> Option<String> {
    let types = JOINT_TYPES.join(", ");
    let Some(value) = start.attributes().flatten().find(|a| a.key.as_ref() == b"type") else {
        return Some(format!("no `type` attribute (one of {types})"));
    };
    let value = String::from_utf8_lossy(&value.value).into_owned();
    if JOINT_TYPES.contains(&value.as_str()) || value == "spherical" {
        return None;
    }
    let lower = value.to_ascii_lowercase();
    let close = JOINT_TYPES.iter().find(|t| {
        let allowed = if t.len() >= 5 { 2 } else { 1 };
        edit_distance(lower.as_bytes(), t.as_bytes()) <= allowed
    });
    Some(match close {
        Some(t) => format!("`{value}` is not a joint type ({types}): a misspelling of `{t}`?"),
        None => format!("`{value}` is not a joint type ({types})"),
    })
}

/// A message if one of `start`'s attributes is a misspelling of a name in
/// `known` it lacks.
fn check_attributes(start: &BytesStart<'_>, known: &[&str]) -> Option<String> {
    let present: Vec<Vec<u8>> = start
        .attributes()
        .flatten()
        .map(|a| a.key.as_ref().to_vec())
        .collect();
    let element = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    present.iter().find_map(|name| {
        let close = close_to(name, known, &present)?;
        Some(format!(
            "`{}` is not an attribute of `<{element}>`: a misspelling of `{close}`? (read as written, \
             `{close}` would be left out)",
            String::from_utf8_lossy(name)
        ))
    })
}

/// A message, and the offset of the child it is about, if one of the
/// child elements `seen` is a misspelling of a name in `known` that none
/// of them has.
fn check_children(seen: &[(Vec<u8>, usize)], known: &[&str]) -> Option<(String, usize)> {
    let names: Vec<Vec<u8>> = seen.iter().map(|(name, _)| name.clone()).collect();
    seen.iter().find_map(|(name, at)| {
        let close = close_to(name, known, &names)?;
        let message = format!(
            "`<{}>` is not a URDF element here: a misspelling of `<{close}>`? (read as written, \
             `<{close}>` would be left out)",
            String::from_utf8_lossy(name)
        );
        Some((message, *at))
    })
}

/// The name of `known` that `name` (not itself in `known`, without a
/// namespace prefix) misspells, if it is missing from `present`.
fn close_to<'k>(name: &[u8], known: &[&'k str], present: &[Vec<u8>]) -> Option<&'k str> {
    if name.contains(&b':') || known.iter().any(|k| k.as_bytes() == name) {
        return None;
    }
    let lower = name.to_ascii_lowercase();
    known.iter().copied().find(|k| {
        let allowed = if k.len() >= 5 { 2 } else { 1 };
        !present.iter().any(|p| p.as_slice() == k.as_bytes())
            && edit_distance(&lower, k.as_bytes()) <= allowed
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(joint_body: &str) -> String {
        format!(
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
             <joint name=\"elbow\" type=\"revolute\">\n{joint_body}\n</joint>\n</robot>"
        )
    }

    /// A joint type the format does not define, or none, is named with the
    /// joint and its line (and the type it misspells, if one); the defined
    /// ones pass.
    #[test]
    fn a_misspelt_or_missing_joint_type_is_named_with_its_line_and_joint() {
        let with_type = |t: &str| {
            format!(
                "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
                 <joint name=\"elbow\"{t}>\n<parent link=\"a\"/><child link=\"b\"/>\n</joint>\n</robot>"
            )
        };
        let m = misspelt_name(&with_type(" type=\"revolut\"")).expect("found");
        assert!(m.starts_with("line 4, joint `elbow`: "), "{m}");
        assert!(
            m.contains("`revolut` is not a joint type") && m.contains("of `revolute`?"),
            "{m}"
        );
        // Two edits from a type of five letters or more are a misspelling.
        let m = misspelt_name(&with_type(" type=\"rvolut\"")).expect("found");
        assert!(m.contains("a misspelling of `revolute`?"), "{m}");
        let m = misspelt_name(&with_type(" type=\"hinge\"")).expect("found");
        assert!(
            m.contains("`hinge` is not a joint type (revolute,") && !m.contains("misspelling"),
            "{m}"
        );
        let m = misspelt_name(&with_type("")).expect("found");
        assert!(m.contains("joint `elbow`: no `type` attribute"), "{m}");
        for t in JOINT_TYPES.iter().chain(&["spherical"]) {
            assert_eq!(misspelt_name(&with_type(&format!(" type=\"{t}\""))), None, "{t}");
        }
    }

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance(b"upper", b"upper"), 0);
        assert_eq!(edit_distance(b"uper", b"upper"), 1);
        assert_eq!(edit_distance(b"ryp", b"rpy"), 1);
        assert_eq!(edit_distance(b"velocty", b"velocity"), 1);
        assert_eq!(edit_distance(b"lwoer", b"lower"), 1);
        assert_eq!(edit_distance(b"abc", b""), 3);
        assert_eq!(edit_distance(&['é', 'a'], &['a', 'é']), 1);
        assert_eq!(edit_distance(b"kitten", b"sitting"), 3);
    }

    #[test]
    fn a_misspelt_limit_attribute_is_named_with_its_line_and_joint() {
        let urdf = robot(
            "<parent link=\"a\"/><child link=\"b\"/>\n<limit lower=\"-1\" uper=\"1\" effort=\"1\" velocity=\"1\"/>",
        );
        let m = misspelt_name(&urdf).expect("found");
        assert!(m.starts_with("line 6, joint `elbow`: "), "{m}");
        assert!(
            m.contains("`uper`") && m.contains("`upper`") && m.contains("<limit>"),
            "{m}"
        );
    }

    /// Two edits are a misspelling of a name of five letters or more,
    /// one edit of a shorter one.
    #[test]
    fn the_edits_allowed_grow_with_the_name() {
        let limit = robot("<parent link=\"a\"/><child link=\"b\"/><limit upper=\"1\" velcty=\"1\"/>");
        assert!(misspelt_name(&limit).expect("found").contains("`velocity`"));
        let axis = robot("<parent link=\"a\"/><child link=\"b\"/><axis zz=\"0 0 1\"/>");
        assert_eq!(misspelt_name(&axis), None);
        let axis = robot("<parent link=\"a\"/><child link=\"b\"/><axis xz=\"0 0 1\"/>");
        assert!(misspelt_name(&axis).expect("found").contains("`xyz`"));
    }

    #[test]
    fn a_misspelt_element_of_a_joint_is_named() {
        let urdf = robot("<parent link=\"a\"/><child link=\"b\"/><orgin xyz=\"0 0 1\"/>");
        let m = misspelt_name(&urdf).expect("found");
        assert!(m.contains("`<orgin>`") && m.contains("`<origin>`"), "{m}");
        let urdf = robot("<parent link=\"a\"/><child link=\"b\"/><limits upper=\"1\" velocity=\"1\"/>");
        assert!(misspelt_name(&urdf).expect("found").contains("`<limit>`"));
    }

    #[test]
    fn known_names_extensions_and_unread_parts_pass() {
        let joint = "<origin xyz=\"0 0 1\" rpy=\"0 0 0\"/><parent link=\"a\"/><child link=\"b\"/>\
                     <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\" \
                     acceleration=\"3\" vendor:stiffness=\"2\" torque_constant=\"0.1\"/>\
                     <dynamics damping=\"0.1\"/><mimic joint=\"x\" multiplier=\"2\"/>";
        assert_eq!(misspelt_name(&robot(joint)), None);
        // A name close to one the element already has is not a misspelling
        // of it; visuals and transmissions are not read.
        let urdf = "<robot name=\"r\"><link name=\"a\"><visual><orgin xyz=\"1 0 0\"/></visual>\
                    <collision><origin xyz=\"0 0 0\"/><geometry><box size=\"1 1 1\"/></geometry></collision>\
                    </link><transmission name=\"t\"><joint name=\"j\"><limt/></joint></transmission></robot>";
        assert_eq!(misspelt_name(urdf), None);
        // Not XML: left to the reader.
        assert_eq!(misspelt_name("<robot><link></robot>"), None);
    }

    #[test]
    fn inertial_and_collision_names_are_checked() {
        let inertia = "<robot name=\"r\"><link name=\"arm\"><inertial><mass vlaue=\"2\"/>\
                       </inertial></link></robot>";
        let m = misspelt_name(inertia).expect("found");
        assert!(m.contains("link `arm`") && m.contains("`value`"), "{m}");
        let shape = "<robot name=\"r\"><link name=\"arm\"><collision><geometry>\
                     <cylinder raduis=\"0.1\" length=\"1\"/></geometry></collision></link></robot>";
        assert!(misspelt_name(shape).expect("found").contains("`radius`"));
        let origin = "<robot name=\"r\"><link name=\"arm\"><collision><origin xyx=\"1 0 0\"/>\
                      <geometry><sphere radius=\"0.1\"/></geometry></collision></link></robot>";
        assert!(misspelt_name(origin).expect("found").contains("`xyz`"));
        // A misspelt section of a link: the link would lose its mass.
        let section = "<robot name=\"r\">\n<link name=\"arm\">\n<inertal><mass value=\"2\"/></inertal>\n</link></robot>";
        let m = misspelt_name(section).expect("found");
        assert!(
            m.starts_with("line 3, link `arm`: `<inertal>`") && m.contains("`<inertial>`"),
            "{m}"
        );
        // Other elements of a link (PR2's, Gazebo's) and URDF 1.1's quaternion pass.
        let other = "<robot name=\"r\"><link name=\"arm\"><contact/><self_collision_checking/>\
                     <collision><origin quat_xyzw=\"0 0 0 1\"/><geometry><sphere radius=\"0.1\"/></geometry>\
                     </collision></link></robot>";
        assert_eq!(misspelt_name(other), None);
    }
}
