//! Reading a URDF tree into a [`Model`](super::Model)'s arena.

use std::collections::{HashMap, HashSet};

use crate::error::{Error, Result, ensure_finite};
use crate::kinematics::JointKind;
use crate::kinematics::chain::JointLimit;
use crate::spatial::{Pose, Vec3};

use super::model::{Base, Coupling, Inner, ModelId, Motion, MovingJoint, Node, Variable, joint_motion};

/// A primitive collision shape of a URDF link, in the shape's own frame
/// (cylinders and capsules along its z axis, centred).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    /// A box with these half extents `[m]`.
    Box {
        /// Half the size along x, y, z `[m]`.
        half_extents: Vec3,
    },
    /// A cylinder `[m]`.
    Cylinder {
        /// Radius `[m]`.
        radius: f64,
        /// Length along z `[m]`.
        length: f64,
    },
    /// A capsule: a cylinder of `length` capped by half-balls `[m]`.
    Capsule {
        /// Radius `[m]`.
        radius: f64,
        /// Length of the cylinder part along z `[m]`.
        length: f64,
    },
    /// A ball `[m]`.
    Sphere {
        /// Radius `[m]`.
        radius: f64,
    },
}

fn invalid(reason: String) -> Error {
    Error::InvalidUrdf { reason }
}

fn origin_pose(o: &urdf_rs::Pose, what: impl Fn() -> String) -> Result<Pose> {
    ensure_finite(&o.xyz.0, || format!("origin xyz of {}", what()))?;
    ensure_finite(&o.rpy.0, || format!("origin rpy of {}", what()))?;
    Ok(Pose::from_xyz_rpy(o.xyz.0, o.rpy.0))
}

fn joint_kind(j: &urdf_rs::Joint) -> Option<JointKind> {
    use urdf_rs::JointType as T;
    match j.joint_type {
        T::Revolute | T::Continuous => Some(JointKind::Revolute),
        T::Prismatic => Some(JointKind::Prismatic),
        _ => None,
    }
}

/// The URDF limit of a movable joint: a velocity of 0 or none is
/// unlimited; a revolute or prismatic joint whose `<limit>` element is
/// missing or all zeros (the parser reads a missing one as all zeros; CAD
/// exporters write all zeros for limits not set) has no position limits
/// either.
pub(crate) fn urdf_limit(j: &urdf_rs::Joint) -> Result<JointLimit> {
    let l = &j.limit;
    let absent = l.lower == 0.0 && l.upper == 0.0 && l.effort == 0.0 && l.velocity == 0.0;
    if absent {
        return Ok(JointLimit::unbounded(f64::INFINITY));
    }
    if l.lower.is_nan() || l.upper.is_nan() || l.velocity.is_nan() {
        return Err(Error::NonFinite {
            what: format!("limits of joint `{}`", j.name),
        });
    }
    if l.velocity < 0.0 {
        return Err(invalid(format!(
            "joint `{}` has a negative velocity limit",
            j.name
        )));
    }
    let velocity = if l.velocity == 0.0 {
        f64::INFINITY
    } else {
        l.velocity
    };
    if j.joint_type == urdf_rs::JointType::Continuous {
        return Ok(JointLimit::unbounded(velocity));
    }
    if l.lower > l.upper {
        return Err(invalid(format!(
            "joint `{}` has lower limit {} above upper limit {}",
            j.name, l.lower, l.upper
        )));
    }
    Ok(JointLimit {
        lower: l.lower,
        upper: l.upper,
        velocity,
    })
}

fn primitive(g: &urdf_rs::Geometry, link: &str) -> Result<Option<Primitive>> {
    use urdf_rs::Geometry as G;
    let check = |v: &[f64]| {
        ensure_finite(v, || format!("collision geometry of link `{link}`"))?;
        if v.iter().any(|x| *x < 0.0) {
            return Err(invalid(format!("link `{link}` has a negative collision size")));
        }
        Ok(())
    };
    Ok(match g {
        G::Box { size } => {
            check(&size.0)?;
            Some(Primitive::Box {
                half_extents: Vec3::from_array(size.0) * 0.5,
            })
        }
        G::Cylinder { radius, length } => {
            check(&[*radius, *length])?;
            Some(Primitive::Cylinder {
                radius: *radius,
                length: *length,
            })
        }
        G::Capsule { radius, length } => {
            check(&[*radius, *length])?;
            Some(Primitive::Capsule {
                radius: *radius,
                length: *length,
            })
        }
        G::Sphere { radius } => {
            check(&[*radius])?;
            Some(Primitive::Sphere { radius: *radius })
        }
        G::Mesh { .. } => None,
    })
}

/// Builds the arena; see [`ModelBuilder::build`](super::ModelBuilder::build).
pub(crate) fn build(
    id: ModelId,
    robot: &urdf_rs::Robot,
    base: Base,
    locked: &[(String, f64)],
    order: Option<&[String]>,
    extra_frames: &[(String, String, Pose)],
    mimic_limits: bool,
) -> Result<Inner> {
    match base {
        Base::Fixed(p) if !p.is_finite() => {
            return Err(Error::NonFinite {
                what: "fixed base pose".into(),
            });
        }
        Base::Planar { height } | Base::DifferentialDrive { height } if !height.is_finite() => {
            return Err(Error::NonFinite {
                what: "base height".into(),
            });
        }
        _ => {}
    }
    if robot.links.is_empty() {
        return Err(invalid("no <link> elements: not a URDF <robot>".into()));
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(invalid(format!("two links are named `{}`", l.name)));
        }
    }
    let mut joint_names = HashSet::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut unsupported = Vec::new();
    for (k, j) in robot.joints.iter().enumerate() {
        if !joint_names.insert(j.name.as_str()) {
            return Err(invalid(format!("two joints are named `{}`", j.name)));
        }
        let find = |l: &str| {
            link_index
                .get(l)
                .copied()
                .ok_or_else(|| invalid(format!("joint `{}` refers to a missing link `{l}`", j.name)))
        };
        let (p, c) = (find(&j.parent.link)?, find(&j.child.link)?);
        if parent_joint[c].replace(k).is_some() {
            return Err(invalid(format!(
                "link `{}` is the child of two joints",
                j.child.link
            )));
        }
        children[p].push(k);
        use urdf_rs::JointType as T;
        if matches!(j.joint_type, T::Floating | T::Planar | T::Spherical) {
            unsupported.push(format!("`{}` ({:?})", j.name, j.joint_type).to_lowercase());
        }
    }
    if !unsupported.is_empty() {
        return Err(invalid(format!(
            "joints {} cannot be modelled: only revolute, continuous, prismatic and fixed joints are; \
             choose the robot's base in code instead (fixed, planar, diff, floating)",
            unsupported.join(", ")
        )));
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(invalid("the links form a loop: no root link".into())),
        _ => {
            let names: Vec<&str> = roots.iter().map(|&i| robot.links[i].name.as_str()).collect();
            return Err(invalid(format!(
                "several root links ({}): a model is one tree",
                names.join(", ")
            )));
        }
    };

    // Locked joints.
    let joint_by_name: HashMap<&str, usize> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.as_str(), k))
        .collect();
    let mut locked_value: HashMap<usize, f64> = HashMap::new();
    for (name, value) in locked {
        let &k = joint_by_name
            .get(name.as_str())
            .ok_or_else(|| Error::UnknownFrame {
                kind: "joint",
                name: name.clone(),
                available: crate::error::suggest(name, robot.joints.iter().map(|j| j.name.as_str())),
            })?;
        if joint_kind(&robot.joints[k]).is_none() {
            return Err(Error::InvalidParameter {
                name: "lock".into(),
                reason: format!("joint `{name}` is not movable"),
            });
        }
        if !value.is_finite() {
            return Err(Error::NonFinite {
                what: format!("locked value of joint `{name}`"),
            });
        }
        let limit = urdf_limit(&robot.joints[k])?;
        if *value < limit.lower || *value > limit.upper {
            return Err(Error::InvalidParameter {
                name: "lock".into(),
                reason: format!(
                    "joint `{name}` locked at {} lies outside its limits [{}, {}]",
                    num(*value),
                    num(limit.lower),
                    num(limit.upper)
                ),
            });
        }
        if locked_value.insert(k, *value).is_some() {
            return Err(Error::InvalidParameter {
                name: "lock".into(),
                reason: format!("joint `{name}` is locked twice"),
            });
        }
    }

    // Depth-first order of the links, children in document order.
    let mut dfs = Vec::with_capacity(robot.links.len());
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        dfs.push(l);
        for &k in children[l].iter().rev() {
            stack.push(link_index[robot.joints[k].child.link.as_str()]);
        }
    }
    if dfs.len() != robot.links.len() {
        return Err(invalid("the links form a loop".into()));
    }

    // Each movable joint's leader: itself, the joint it mimics (followed
    // through chains of mimics), or a lock.
    enum Follow {
        Variable(usize, f64, f64),
        /// The value, and the locked joint it follows from.
        Locked(f64, usize),
    }
    let follow = |k: usize| -> Result<Follow> {
        let (mut at, mut m, mut o) = (k, 1.0, 0.0);
        for _ in 0..=robot.joints.len() {
            if let Some(v) = locked_value.get(&at) {
                return Ok(Follow::Locked(m * v + o, at));
            }
            let j = &robot.joints[at];
            let Some(mimic) = &j.mimic else {
                return Ok(Follow::Variable(at, m, o));
            };
            let &leader = joint_by_name.get(mimic.joint.as_str()).ok_or_else(|| {
                invalid(format!(
                    "joint `{}` mimics an unknown joint `{}`",
                    j.name, mimic.joint
                ))
            })?;
            if joint_kind(&robot.joints[leader]).is_none() {
                return Err(invalid(format!(
                    "joint `{}` mimics `{}`, which is not movable",
                    j.name, mimic.joint
                )));
            }
            let (mm, mo) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
            ensure_finite(&[mm, mo], || format!("mimic of joint `{}`", j.name))?;
            // value(at) = mm · value(leader) + mo.
            o += m * mo;
            m *= mm;
            at = leader;
        }
        Err(invalid(format!(
            "the mimic joints from `{}` form a loop",
            robot.joints[k].name
        )))
    };

    // Variables, in depth-first order of their joints.
    let mut var_joints: Vec<usize> = Vec::new();
    for &l in &dfs {
        if let Some(k) = parent_joint[l]
            && joint_kind(&robot.joints[k]).is_some()
            && matches!(follow(k)?, Follow::Variable(leader, ..) if leader == k)
        {
            var_joints.push(k);
        }
    }
    if let Some(order) = order {
        let mut ordered = Vec::with_capacity(var_joints.len());
        for name in order {
            let pos = var_joints.iter().position(|&k| robot.joints[k].name == *name);
            match pos {
                Some(p) if !ordered.contains(&var_joints[p]) => ordered.push(var_joints[p]),
                _ => {
                    return Err(Error::InvalidParameter {
                        name: "order".into(),
                        reason: format!("`{name}` is not a joint variable, or is listed twice"),
                    });
                }
            }
        }
        if ordered.len() != var_joints.len() {
            return Err(Error::InvalidParameter {
                name: "order".into(),
                reason: format!(
                    "lists {} of the {} joint variables",
                    ordered.len(),
                    var_joints.len()
                ),
            });
        }
        var_joints = ordered;
    }
    let column_of: HashMap<usize, usize> = var_joints.iter().enumerate().map(|(v, &k)| (k, v)).collect();
    let mut variables: Vec<Variable> = var_joints
        .iter()
        .map(|&k| {
            let j = &robot.joints[k];
            Ok(Variable {
                name: j.name.clone(),
                limit: urdf_limit(j)?,
                wraps: j.joint_type == urdf_rs::JointType::Continuous,
            })
        })
        .collect::<Result<_>>()?;

    // Nodes.
    let mut nodes: Vec<Node> = Vec::with_capacity(dfs.len() + extra_frames.len());
    let mut node_of_link = vec![usize::MAX; robot.links.len()];
    let mut joints: Vec<MovingJoint> = Vec::new();
    let mut path_joints: Vec<usize> = Vec::new();
    for &l in &dfs {
        let link = &robot.links[l];
        let index = nodes.len();
        node_of_link[l] = index;
        let (parent, parent_from_joint, motion) = match parent_joint[l] {
            None => (None, Pose::IDENTITY, Motion::Fixed),
            Some(k) => {
                let j = &robot.joints[k];
                let origin = origin_pose(&j.origin, || format!("joint `{}`", j.name))?;
                let parent = node_of_link[link_index[j.parent.link.as_str()]];
                match joint_kind(j) {
                    None => (Some(parent), origin, Motion::Fixed),
                    Some(kind) => {
                        ensure_finite(&j.axis.xyz.0, || format!("axis of joint `{}`", j.name))?;
                        let axis = Vec3::from_array(j.axis.xyz.0)
                            .try_normalize()
                            .ok_or_else(|| invalid(format!("joint `{}` has a zero axis", j.name)))?;
                        match follow(k)? {
                            Follow::Locked(value, at) => {
                                if at != k && mimic_limits {
                                    let l = urdf_limit(j)?;
                                    if value < l.lower || value > l.upper {
                                        return Err(Error::InvalidParameter {
                                            name: "lock".into(),
                                            reason: format!(
                                                "joint `{}` locked at {} puts its mimic `{}` at {}, outside \
                                                 its limits [{}, {}]",
                                                robot.joints[at].name,
                                                num(locked_value[&at]),
                                                j.name,
                                                num(value),
                                                num(l.lower),
                                                num(l.upper)
                                            ),
                                        });
                                    }
                                }
                                (
                                    Some(parent),
                                    origin * joint_motion(kind, axis, value),
                                    Motion::Fixed,
                                )
                            }
                            Follow::Variable(leader, multiplier, offset) => {
                                let variable = column_of[&leader];
                                let mimic = leader != k;
                                if mimic && mimic_limits {
                                    narrow(
                                        &mut variables[variable],
                                        &urdf_limit(j)?,
                                        multiplier,
                                        offset,
                                        &j.name,
                                    )?;
                                }
                                let coupling = Coupling {
                                    variable,
                                    multiplier,
                                    offset,
                                };
                                joints.push(MovingJoint {
                                    name: j.name.clone(),
                                    node: index,
                                    kind,
                                    column: variable,
                                    scale: multiplier,
                                    coupling,
                                    mimic,
                                });
                                let joint = joints.len() - 1;
                                (
                                    Some(parent),
                                    origin,
                                    Motion::Joint {
                                        kind,
                                        axis,
                                        coupling,
                                        joint,
                                    },
                                )
                            }
                        }
                    }
                }
            }
        };
        let inertial = &link.inertial;
        let mass = inertial.mass.value;
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(invalid(format!("link `{}` has mass {mass}", link.name)));
        }
        let com = Vec3::from_array(inertial.origin.xyz.0);
        if !com.is_finite() {
            return Err(Error::NonFinite {
                what: format!("centre of mass of link `{}`", link.name),
            });
        }
        let (mut collision, mut collision_meshes) = (Vec::new(), 0);
        for c in &link.collision {
            match primitive(&c.geometry, &link.name)? {
                Some(p) => collision.push((
                    origin_pose(&c.origin, || format!("a collision of link `{}`", link.name))?,
                    p,
                )),
                None => collision_meshes += 1,
            }
        }
        nodes.push(place(
            &nodes,
            &mut path_joints,
            Node {
                name: link.name.clone(),
                parent,
                parent_from_joint,
                motion,
                moved: false,
                anchor: index,
                fixed_pose: Pose::IDENTITY,
                path: 0..0,
                mass,
                com,
                collision,
                collision_meshes,
            },
        ));
    }
    for (name, parent, pose) in extra_frames {
        if nodes.iter().any(|n| n.name == *name) {
            return Err(Error::InvalidParameter {
                name: "frame".into(),
                reason: format!("a frame is already named `{name}`"),
            });
        }
        if !pose.is_finite() {
            return Err(Error::NonFinite {
                what: format!("pose of frame `{name}`"),
            });
        }
        let p = nodes
            .iter()
            .position(|n| n.name == *parent)
            .ok_or_else(|| Error::UnknownFrame {
                kind: "frame",
                name: parent.clone(),
                available: crate::error::suggest(parent, nodes.iter().map(|n| n.name.as_str())),
            })?;
        let index = nodes.len();
        nodes.push(place(
            &nodes,
            &mut path_joints,
            Node {
                name: name.clone(),
                parent: Some(p),
                parent_from_joint: *pose,
                motion: Motion::Fixed,
                moved: false,
                anchor: index,
                fixed_pose: Pose::IDENTITY,
                path: 0..0,
                mass: 0.0,
                com: Vec3::ZERO,
                collision: Vec::new(),
                collision_meshes: 0,
            },
        ));
    }

    let mut velocity_names: Vec<String> = variables.iter().map(|v| v.name.clone()).collect();
    let base_vars: &[&str] = match base {
        Base::Fixed(_) => &[],
        Base::Planar { .. } | Base::DifferentialDrive { .. } => &["base_x", "base_y", "base_yaw"],
        Base::Floating => &[
            "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw",
        ],
    };
    for name in base_vars {
        if variables.iter().any(|v| v.name == *name) {
            return Err(invalid(format!(
                "a joint is named `{name}`, the name of a base variable"
            )));
        }
        variables.push(Variable {
            name: (*name).into(),
            limit: JointLimit::unbounded(f64::INFINITY),
            wraps: *name == "base_yaw",
        });
    }
    match base {
        Base::Floating => velocity_names
            .extend(["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"].map(String::from)),
        _ => velocity_names.extend(base_vars.iter().map(|s| s.to_string())),
    }
    let total_mass = nodes.iter().map(|n| n.mass).sum();
    let variable_names = variables.iter().map(|v| v.name.clone()).collect();
    let locked = locked.to_vec();
    Ok(Inner {
        id,
        name: robot.name.clone(),
        base,
        nodes,
        joints,
        path_joints,
        variables,
        variable_names,
        velocity_names,
        locked,
        total_mass,
    })
}

/// Fills a new node's place in the tree from its parent: whether it moves,
/// its anchor, its pose if fixed on the base, its path of moving joints.
fn place(nodes: &[Node], path_joints: &mut Vec<usize>, mut node: Node) -> Node {
    let own = match node.motion {
        Motion::Joint { joint, .. } => Some(joint),
        Motion::Fixed => None,
    };
    let start = path_joints.len();
    if let Some(p) = node.parent {
        let parent = &nodes[p];
        node.moved = parent.moved || own.is_some();
        node.anchor = if !node.moved {
            node.anchor
        } else if parent.moved {
            parent.anchor
        } else {
            p
        };
        if !node.moved {
            node.fixed_pose = parent.fixed_pose * node.parent_from_joint;
        }
        path_joints.extend_from_within(parent.path.clone());
    }
    path_joints.extend(own);
    node.path = start..path_joints.len();
    node
}

/// Narrows a leader's limits by those of a joint that mimics it:
/// `value = m · leader + o` must stay in the mimic's range, at most its speed.
fn narrow(leader: &mut Variable, mimic: &JointLimit, m: f64, o: f64, name: &str) -> Result<()> {
    if m == 0.0 {
        return Ok(());
    }
    let (a, b) = ((mimic.lower - o) / m, (mimic.upper - o) / m);
    let (lo, hi) = if m > 0.0 { (a, b) } else { (b, a) };
    let l = &mut leader.limit;
    let before = (l.lower, l.upper);
    // (`+ 0.0` makes a −0 bound +0.)
    l.lower = l.lower.max(lo) + 0.0;
    l.upper = l.upper.min(hi) + 0.0;
    l.velocity = l.velocity.min(mimic.velocity / m.abs());
    let point =
        |a: f64, b: f64| a.is_finite() && b.is_finite() && b - a <= 1e-12 * (1.0 + a.abs().max(b.abs()));
    if l.lower > l.upper || (point(l.lower, l.upper) && !point(before.0, before.1)) {
        let left = if l.lower > l.upper {
            "no range".to_owned()
        } else {
            format!("only the value {}", num(l.lower))
        };
        let offset = match o {
            0.0 => String::new(),
            o if o < 0.0 => format!(" − {}", num(-o)),
            o => format!(" + {}", num(o)),
        };
        return Err(invalid(format!(
            "mimic joint `{name}` (value = {}·leader{offset}, limits [{}, {}]) leaves its leader `{}` \
             (range [{}, {}] from its own limits and those of the mimics before) {left}; if the mimic's \
             limits are not meant to bound its leader, build without them \
             (`ModelBuilder::mimic_limits(false)`; in Python `mimic_limits=False`)",
            num(m),
            num(mimic.lower),
            num(mimic.upper),
            leader.name,
            num(before.0),
            num(before.1)
        )));
    }
    Ok(())
}

/// A number for a message: `{:?}`'s short form (`1e200`, not 201
/// digits), with −0 as 0.
fn num(x: f64) -> String {
    format!("{:?}", x + 0.0)
}
