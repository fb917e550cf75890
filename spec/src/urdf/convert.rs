//! Converting the raw URDF tree into the spec's joints: the root, the
//! depth-first order, fixed joints folded away, link inertias merged.

use std::collections::HashMap;
use std::f64::consts::PI;

use roxmltree::{Document, Node, ParsingOptions};

use super::frames::*;
use super::read::*;
use crate::diag::Diagnostic;
use crate::located::{Loc, Located, Q};
use crate::schema::{self, Joint, JointKind};
use crate::structure::did_you_mean;

// ---------------------------------------------------------------------------
// Conversion.

pub(super) fn convert(
    text: &str,
    source: usize,
    passive: &[Passive],
) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let mut r = Reader::new(text, source);
    let options = ParsingOptions {
        allow_dtd: true,
        ..ParsingOptions::default()
    };
    let doc = match Document::parse_with_options(text, options) {
        Ok(doc) => doc,
        Err(e) => {
            let pos = e.pos();
            let loc = r.loc_at(pos.row, pos.col);
            r.error(
                "",
                loc,
                format!("XML syntax error: {e}"),
                "a URDF must be well-formed XML; fix the markup at this position".into(),
            );
            return Err(r.diags);
        }
    };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        let loc = r.elem(robot);
        r.error(
            "",
            loc,
            format!(
                "the root element is `<{}>`, but a URDF's root element is `<robot>`",
                robot.tag_name().name()
            ),
            "name a URDF file here (SDF, MJCF and xacro files must be converted to URDF first)"
                .into(),
        );
        return Err(r.diags);
    }
    if let Some(x) = robot.descendants().find(|n| {
        n.is_element()
            && n.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains("xacro"))
    }) {
        let loc = r.elem(x);
        r.error(
            "",
            loc,
            "the file contains xacro macros, which hydrac does not expand".into(),
            "run `xacro file.urdf.xacro > file.urdf` and name the expanded URDF".into(),
        );
        return Err(r.diags);
    }

    // Links.
    let mut links: Vec<RawLink> = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    for (k, node) in robot
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "link")
        .enumerate()
    {
        let loc = r.elem(node);
        let Some((name, name_loc)) = r.attr_str(node, "name") else {
            r.error(
                &format!("link[#{}]", k + 1),
                loc,
                "`<link>` has no `name`".into(),
                "give every link a unique name, e.g. `<link name=\"forearm\">`".into(),
            );
            continue;
        };
        let path = format!("link[{name}]");
        if link_index.contains_key(name) {
            r.error(
                &path,
                name_loc,
                format!("link `{name}` is declared twice"),
                "link names must be unique; rename or remove one of them".into(),
            );
            continue;
        }
        let inertial_node = child(node, "inertial");
        let inertial = inertial_node.and_then(|i| r.inertial(i, &path));
        link_index.insert(name.to_string(), links.len());
        links.push(RawLink {
            name: name.to_string(),
            loc,
            path,
            inertial_error: inertial_node.is_some() && inertial.is_none(),
            inertial,
        });
    }
    let link_names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();

    // Joints.
    let mut joints: Vec<RawJoint> = Vec::new();
    let mut joint_names: HashMap<String, Kind> = HashMap::new();
    let mut broken = false;
    for (k, node) in robot
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "joint")
        .enumerate()
    {
        let loc = r.elem(node);
        let (name, name_loc) = match r.attr_str(node, "name") {
            Some((n, l)) => (n.to_string(), l),
            None => {
                r.error(
                    &format!("joint[#{}]", k + 1),
                    loc,
                    "`<joint>` has no `name`".into(),
                    "give every joint a unique name, e.g. `<joint name=\"elbow\" type=\"revolute\">`; the spec refers to joints by name".into(),
                );
                broken = true;
                continue;
            }
        };
        let path = format!("joint[{name}]");
        let mut ok = true;
        if joint_names.contains_key(&name) {
            r.error(
                &path,
                name_loc,
                format!("joint `{name}` is declared twice"),
                "joint names must be unique; rename or remove one of them".into(),
            );
            ok = false;
        }
        let kind = match r.attr_str(node, "type") {
            None => {
                r.error(
                    &path,
                    loc,
                    format!("joint `{name}` has no `type`"),
                    "add `type=\"revolute\"`, `\"continuous\"`, `\"prismatic\"` or `\"fixed\"`"
                        .into(),
                );
                None
            }
            Some((t, tloc)) => match t {
                "revolute" => Some((Kind::Revolute, tloc)),
                "continuous" => Some((Kind::Continuous, tloc)),
                "prismatic" => Some((Kind::Prismatic, tloc)),
                "fixed" => Some((Kind::Fixed, tloc)),
                "floating" | "planar" => {
                    r.error(
                        &format!("{path}.type"),
                        tloc,
                        format!("`{t}` joints are not supported (joint `{name}`)"),
                        "hydrac handles revolute, continuous, prismatic and fixed joints; model the motion as a chain of revolute/prismatic joints, or make the joint fixed".into(),
                    );
                    None
                }
                _ => {
                    let mut hint = "use one of revolute, continuous, prismatic, fixed".to_string();
                    if let Some(s) =
                        did_you_mean(t, ["revolute", "continuous", "prismatic", "fixed"])
                    {
                        hint = format!("did you mean `{s}`? {hint}");
                    }
                    r.error(
                        &format!("{path}.type"),
                        tloc,
                        format!("unknown joint type `{t}`"),
                        hint,
                    );
                    None
                }
            },
        };
        let end = |r: &mut Reader, which: &str| -> Option<(usize, Loc)> {
            let Some(e) = child(node, which) else {
                r.error(
                    &path,
                    loc,
                    format!("joint `{name}` has no `<{which}>`"),
                    format!("add `<{which} link=\"...\"/>` naming the joint's {which} link"),
                );
                return None;
            };
            let Some((link, lloc)) = r.attr_str(e, "link") else {
                let eloc = r.elem(e);
                r.error(
                    &format!("{path}.{which}"),
                    eloc,
                    format!("`<{which}>` of joint `{name}` has no `link`"),
                    format!("write `<{which} link=\"...\"/>` with the name of a declared link"),
                );
                return None;
            };
            match link_index.get(link) {
                Some(i) => Some((*i, lloc)),
                None => {
                    let mut hint =
                        "declare it with `<link name=\"...\">` or name a declared link".to_string();
                    if let Some(s) = did_you_mean(link, link_names.iter().copied()) {
                        hint = format!("did you mean `{s}`? {hint}");
                    }
                    r.error(
                        &format!("{path}.{which}"),
                        lloc,
                        format!("{which} link `{link}` of joint `{name}` is not declared"),
                        hint,
                    );
                    None
                }
            }
        };
        let parent = end(&mut r, "parent");
        let child_link = end(&mut r, "child");
        let origin = r.pose(child(node, "origin"), &path);
        let axis = child(node, "axis").and_then(|a| r.nums::<3>(a, "xyz", &format!("{path}.axis")));
        let limit = child(node, "limit").map(|l| {
            let lpath = format!("{path}.limit");
            RawLimit {
                lower: r.num(l, "lower", &lpath),
                upper: r.num(l, "upper", &lpath),
                velocity: r.num(l, "velocity", &lpath),
                loc: r.elem(l),
            }
        });
        if let Some((kind @ (Kind::Revolute | Kind::Prismatic), _)) = kind {
            let word = if kind == Kind::Revolute {
                "revolute"
            } else {
                "prismatic"
            };
            let unit = if kind == Kind::Revolute { "rad" } else { "m" };
            match &limit {
                None => r.error(
                    &path,
                    loc,
                    format!("{word} joint `{name}` has no `<limit>`"),
                    format!("add `<limit lower=\"..\" upper=\"..\" effort=\"..\" velocity=\"..\"/>` ({unit}); hydrac needs the joint's range (use type=\"continuous\" for an unlimited revolute joint)"),
                ),
                Some(l) => {
                    for (bound, v) in [("lower", &l.lower), ("upper", &l.upper)] {
                        if v.is_none() && child(node, "limit").is_some_and(|n| !n.has_attribute(bound)) {
                            r.error(
                                &format!("{path}.limit"),
                                l.loc,
                                format!("`<limit>` of {word} joint `{name}` has no `{bound}`"),
                                format!("write `{bound}=\"..\"` ({unit}); hydrac needs the joint's range"),
                            );
                        }
                    }
                }
            }
        }
        let (Some((kind, type_loc)), Some((parent, parent_loc)), Some((child, child_loc)), true) =
            (kind, parent, child_link, ok)
        else {
            broken = true;
            continue;
        };
        joint_names.insert(name.clone(), kind);
        joints.push(RawJoint {
            name,
            name_loc,
            loc,
            path,
            kind,
            type_loc,
            parent,
            parent_loc,
            child,
            child_loc,
            origin,
            axis,
            limit,
        });
    }

    // Passive joints must be moving joints of this file.
    for p in passive {
        match joint_names.get(p.name) {
            Some(Kind::Fixed) => r.error(
                &p.path,
                p.loc,
                format!("`{}` is a fixed joint in the URDF", p.name),
                "only moving (revolute, continuous, prismatic) joints can be passive; remove it from `passive`".into(),
            ),
            Some(_) => {}
            None if broken => {}
            None => {
                let moving = joints
                    .iter()
                    .filter(|j| j.kind != Kind::Fixed)
                    .map(|j| j.name.as_str());
                let mut hint = "list names of moving joints of the URDF".to_string();
                if let Some(s) = did_you_mean(p.name, moving) {
                    hint = format!("did you mean `{s}`? {hint}");
                }
                r.error(
                    &p.path,
                    p.loc,
                    format!("the URDF has no joint `{}`", p.name),
                    hint,
                );
            }
        }
    }

    // The tree: every link has at most one parent joint and there is one root.
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (j, joint) in joints.iter().enumerate() {
        match parent_joint[joint.child] {
            Some(first) => {
                broken = true;
                let link = &links[joint.child].name;
                r.error(
                    &format!("{}.child", joint.path),
                    joint.child_loc,
                    format!(
                        "link `{link}` has two parent joints, `{}` and `{}`",
                        joints[first].name, joint.name
                    ),
                    "a URDF is a tree: each link is the child of exactly one joint; closed chains are not supported".into(),
                );
            }
            None => {
                parent_joint[joint.child] = Some(j);
                children[joint.parent].push(j);
            }
        }
    }
    let mut result = Vec::new();
    // Only a complete graph is walked, so that one mistake is reported once.
    if !broken
        && let Some(root) = find_root(&mut r, &links, &joints, &parent_joint, &children, robot)
    {
        result = walk(&mut r, &links, &joints, &children, root, passive);
    }
    if r.diags.is_empty() {
        Ok(result)
    } else {
        Err(r.diags)
    }
}

/// Picks the root link (the parentless link with the largest subtree) and
/// reports the other parentless links.
pub(super) fn find_root(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    parent_joint: &[Option<usize>],
    children: &[Vec<usize>],
    robot: Node,
) -> Option<usize> {
    let robot_loc = r.elem(robot);
    if links.is_empty() {
        r.error(
            "",
            robot_loc,
            "the URDF declares no links".into(),
            "declare the base link and the links of the arm with `<link name=\"...\">`".into(),
        );
        return None;
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|l| parent_joint[*l].is_none())
        .collect();
    if roots.is_empty() {
        r.error(
            "",
            robot_loc,
            "every link is the child of a joint, so the joints form a loop and there is no root link".into(),
            "the base link must not be the child of any joint; break the loop".into(),
        );
        return None;
    }
    // Subtree sizes; a link is counted once even if a loop leads back to it.
    let size = |root: usize| {
        let mut seen = vec![false; links.len()];
        let mut stack = vec![root];
        let mut n = 0;
        while let Some(l) = stack.pop() {
            if std::mem::replace(&mut seen[l], true) {
                continue;
            }
            n += 1;
            stack.extend(children[l].iter().map(|&j| joints[j].child));
        }
        n
    };
    let mut best = roots[0];
    let mut best_size = 0;
    for &root in &roots {
        let s = size(root);
        if s > best_size {
            best = root;
            best_size = s;
        }
    }
    for &other in roots.iter().filter(|l| **l != best) {
        let link = &links[other];
        r.error(
            &link.path,
            link.loc,
            format!(
                "link `{}` is not connected to the tree rooted at `{}`: the URDF has more than one root link",
                link.name, links[best].name
            ),
            format!(
                "attach `{}` to the tree with a `<joint>` (type=\"fixed\" if it does not move), or remove it",
                link.name
            ),
        );
    }
    (roots.len() == 1).then_some(best)
}

/// A joint waiting to be visited, with the transform from the frame of its
/// nearest moving ancestor's child link (or the root link) to its parent link.
pub(super) struct Pending {
    pub(super) joint: usize,
    pub(super) parent: Option<usize>,
    pub(super) tf: Tf,
    pub(super) composed: bool,
}

/// Visits the tree depth-first from `root`, folding fixed joints away.
pub(super) fn walk(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    root: usize,
    passive: &[Passive],
) -> Vec<Joint> {
    let mut out = Vec::new();
    let mut visited = vec![false; joints.len()];
    let pending = |link: usize, parent: Option<usize>, tf: Tf, composed: bool| {
        children[link].iter().rev().map(move |&joint| Pending {
            joint,
            parent,
            tf,
            composed,
        })
    };
    let mut stack: Vec<Pending> = pending(root, None, Tf::IDENTITY, false).collect();
    while let Some(p) = stack.pop() {
        if std::mem::replace(&mut visited[p.joint], true) {
            continue;
        }
        let joint = &joints[p.joint];
        if joint.kind == Kind::Fixed {
            let tf = p.tf.then(&joint.origin.tf());
            stack.extend(pending(joint.child, p.parent, tf, true));
        } else {
            if let Some(j) = moving_joint(r, links, joints, children, &p, passive) {
                out.push(j);
            }
            stack.extend(pending(joint.child, Some(p.joint), Tf::IDENTITY, false));
        }
    }
    for (joint, _) in joints.iter().zip(&visited).filter(|(_, v)| !**v) {
        r.error(
            &joint.path,
            joint.loc,
            format!(
                "joint `{}` is part of a loop of joints that is not connected to the root link `{}`",
                joint.name, links[root].name
            ),
            "a URDF is a tree; make sure following the parent links from every joint reaches the root link".into(),
        );
    }
    out
}

/// Converts one moving joint.
pub(super) fn moving_joint(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    p: &Pending,
    passive: &[Passive],
) -> Option<Joint> {
    let joint = &joints[p.joint];
    let origin = if p.composed {
        let tf = p.tf.then(&joint.origin.tf());
        let fallback = joint.origin.loc.unwrap_or(joint.loc);
        let xyz_loc = joint.origin.xyz.map_or(fallback, |n| n.loc);
        let rpy_loc = joint.origin.rpy.map_or(fallback, |n| n.loc);
        schema::Origin {
            xyz: Some(tf.p.map(|v| Q::new(snap(v), xyz_loc))),
            rpy: Some(matrix_to_rpy(&tf.r).map(|v| Q::new(snap(v), rpy_loc))),
        }
    } else {
        schema::Origin {
            xyz: joint.origin.xyz.map(quantities),
            rpy: joint.origin.rpy.map(quantities),
        }
    };
    let (kind, limits) = match joint.kind {
        Kind::Continuous => (
            JointKind::Revolute,
            Located {
                value: [Q::new(-PI, joint.type_loc), Q::new(PI, joint.type_loc)],
                loc: joint.type_loc,
            },
        ),
        Kind::Revolute | Kind::Prismatic => {
            let limit = joint.limit.as_ref()?;
            let (lower, lower_loc) = limit.lower?;
            let (upper, upper_loc) = limit.upper?;
            let kind = if joint.kind == Kind::Revolute {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            };
            (
                kind,
                Located {
                    value: [Q::new(lower, lower_loc), Q::new(upper, upper_loc)],
                    loc: limit.loc,
                },
            )
        }
        Kind::Fixed => return None,
    };
    let velocity_limit = joint
        .limit
        .as_ref()
        .and_then(|l| l.velocity)
        .filter(|(v, _)| *v > 0.0)
        .map(|(v, loc)| Q::new(v, loc));
    let link = merged_link(r, links, joints, children, joint)?;
    Some(Joint {
        name: Located {
            value: joint.name.clone(),
            loc: joint.name_loc,
        },
        parent: p.parent.map(|pj| Located {
            value: joints[pj].name.clone(),
            loc: joint.parent_loc,
        }),
        kind: Located {
            value: kind,
            loc: joint.type_loc,
        },
        axis: joint.axis.map_or(
            Located {
                value: [1.0, 0.0, 0.0],
                loc: joint.loc,
            },
            |a| Located {
                value: a.v,
                loc: a.loc,
            },
        ),
        origin,
        limits,
        velocity_limit,
        actuated: !passive.iter().any(|p| p.name == joint.name),
        link,
    })
}

/// The mass properties of `joint`'s child link with every link fixed to it
/// merged in, in the child link's frame.
pub(super) fn merged_link(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    joint: &RawJoint,
) -> Option<schema::Link> {
    let own = &links[joint.child];
    // Every link rigidly attached to the child link, with its pose.
    let mut parts: Vec<(&RawInertial, Tf)> = Vec::new();
    let mut stack = vec![(joint.child, Tf::IDENTITY)];
    let mut seen = vec![false; links.len()];
    while let Some((l, tf)) = stack.pop() {
        if std::mem::replace(&mut seen[l], true) {
            continue;
        }
        if links[l].inertial_error {
            return None;
        }
        if let Some(inertial) = &links[l].inertial {
            parts.push((inertial, tf));
        }
        for &k in &children[l] {
            if joints[k].kind == Kind::Fixed {
                stack.push((joints[k].child, tf.then(&joints[k].origin.tf())));
            }
        }
    }
    let total: f64 = parts.iter().map(|(i, _)| i.mass).sum();
    if parts.is_empty() || total == 0.0 {
        r.error(
            &own.path,
            own.loc,
            format!(
                "link `{}`, moved by joint `{}`, has no mass",
                own.name, joint.name
            ),
            format!(
                "add an `<inertial>` with a positive `<mass>` and an `<inertia>` to `{}` or to a link fixed to it; the dynamics need the mass of every moving link",
                own.name
            ),
        );
        return None;
    }
    let own_inertial = own.inertial.as_ref();
    let mass_loc = own_inertial.map_or(own.loc, |i| i.mass_loc);
    let com_loc = own_inertial.map_or(own.loc, |i| {
        i.origin
            .xyz
            .map_or(i.origin.loc.unwrap_or(i.loc), |n| n.loc)
    });
    let inertia_loc = own_inertial.map_or(own.loc, |i| i.inertia_loc);

    // The child link alone: keep the numbers (and their locations) as written.
    if let ([(only, _)], Some(own_i)) = (parts.as_slice(), own_inertial)
        && std::ptr::eq(*only, own_i)
    {
        let com = match own_i.origin.xyz {
            Some(n) => quantities(n),
            None => [0.0; 3].map(|v| Q::new(v, com_loc)),
        };
        let inertia = if own_i.origin.has_rotation() {
            let rot = rpy_to_matrix(own_i.origin.rpy.map_or([0.0; 3], |n| n.v));
            inertia_entries(rotate(&rot, &tensor(&own_i.inertia)), inertia_loc)
        } else {
            let q = |k: usize| Q::new(own_i.inertia[k], own_i.inertia_locs[k]);
            schema::Inertia {
                ixx: q(0),
                ixy: Some(q(1)),
                ixz: Some(q(2)),
                iyy: q(3),
                iyz: Some(q(4)),
                izz: q(5),
            }
        };
        return Some(schema::Link {
            mass: Q::new(own_i.mass, own_i.mass_loc),
            com: Located {
                value: com,
                loc: com_loc,
            },
            inertia: Located {
                value: inertia,
                loc: inertia_loc,
            },
        });
    }

    // Several parts: mass-weighted centre of mass, then parallel axes.
    let coms: Vec<[f64; 3]> = parts
        .iter()
        .map(|(i, tf)| tf.apply(i.origin.xyz.map_or([0.0; 3], |n| n.v)))
        .collect();
    let mut com = [0.0; 3];
    for ((i, _), c) in parts.iter().zip(&coms) {
        for k in 0..3 {
            com[k] += i.mass * c[k] / total;
        }
    }
    let mut sum = [[0.0; 3]; 3];
    for ((i, tf), c) in parts.iter().zip(&coms) {
        let rot = mul(
            &tf.r,
            &rpy_to_matrix(i.origin.rpy.map_or([0.0; 3], |n| n.v)),
        );
        let about_com = rotate(&rot, &tensor(&i.inertia));
        let d = [c[0] - com[0], c[1] - com[1], c[2] - com[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                sum[a][b] += about_com[a][b] + i.mass * (d2 * delta - d[a] * d[b]);
            }
        }
    }
    Some(schema::Link {
        mass: Q::new(total, mass_loc),
        com: Located {
            value: com.map(|v| Q::new(snap(v), com_loc)),
            loc: com_loc,
        },
        inertia: Located {
            value: inertia_entries(sum, inertia_loc),
            loc: inertia_loc,
        },
    })
}

/// Quantities for numbers read from one attribute, each at its token.
pub(super) fn quantities<K, const N: usize>(n: Nums<N>) -> [Q<K>; N] {
    std::array::from_fn(|k| Q::new(n.v[k], n.locs[k]))
}

/// Schema inertia entries from a symmetric tensor; round-off products far
/// below the diagonal are set to zero.
pub(super) fn inertia_entries(t: M3, loc: Loc) -> schema::Inertia {
    let scale = t[0][0].abs().max(t[1][1].abs()).max(t[2][2].abs());
    let clean = |v: f64| if v.abs() <= 1e-12 * scale { 0.0 } else { v };
    let q = |v: f64| Q::new(clean(v), loc);
    schema::Inertia {
        ixx: q(t[0][0]),
        ixy: Some(q(0.5 * (t[0][1] + t[1][0]))),
        ixz: Some(q(0.5 * (t[0][2] + t[2][0]))),
        iyy: q(t[1][1]),
        iyz: Some(q(0.5 * (t[1][2] + t[2][1]))),
        izz: q(t[2][2]),
    }
}

/// Sets round-off residue of lengths and angles (e.g. cos(π/2)) to zero.
pub(super) fn snap(v: f64) -> f64 {
    if v.abs() < 1e-14 { 0.0 } else { v }
}
