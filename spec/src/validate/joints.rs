//! The kinematic tree: joint names, parents, the topological order.

use super::*;

impl Validator {
    pub(super) fn resolve_joints(
        &mut self,
        tree: TreeSource<'_>,
        sources: &mut Sources,
        files: &dyn FileReader,
    ) -> Option<Vec<Joint>> {
        let joints: Vec<Joint> = match (tree.joints, tree.urdf) {
            (Some(j), None) => j.value.clone(),
            (None, Some(u)) => match crate::urdf::load(u, sources, files) {
                Ok(j) => j,
                Err(errors) => {
                    self.out.extend(errors);
                    return None;
                }
            },
            (Some(j), Some(u)) => {
                self.err(
                    "urdf",
                    u.file.loc,
                    "both `joints` and `urdf` are given",
                    format!(
                        "keep one: the URDF or the `joints` entries starting at line {}",
                        j.loc.line
                    ),
                );
                return None;
            }
            (None, None) => {
                self.err(
                    "",
                    tree.name_loc,
                    "the spec has neither `joints` nor `urdf`",
                    "describe the kinematic tree with `joints:` or name a URDF file with `urdf: { file: ... }`",
                );
                return None;
            }
        };
        if joints.is_empty() {
            let loc = tree.joints.map(|j| j.loc).unwrap_or_default();
            self.err(
                "joints",
                loc,
                "no joints",
                "a manipulator needs at least one joint",
            );
            return None;
        }
        if joints.len() > 12 {
            self.err(
                "joints",
                joints[12].name.loc,
                format!("{} joints; hydrac supports at most 12", joints.len()),
                "split the machine or lock joints that do not move",
            );
            return None;
        }
        self.tree_order(joints)
    }

    /// Checks names and parents and returns the joints parents-first.
    pub(super) fn tree_order(&mut self, joints: Vec<Joint>) -> Option<Vec<Joint>> {
        let mut ok = true;
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (i, j) in joints.iter().enumerate() {
            let path = format!("joints[{i}].name");
            if !valid_identifier(&j.name.value) {
                self.err(
                    &path,
                    j.name.loc,
                    format!(
                        "joint name `{}` is not an ASCII identifier{}",
                        j.name.value,
                        match j.name.value.chars().find(|c| !c.is_ascii()) {
                            Some(c) => format!(" (`{c}` is not ASCII)"),
                            None => String::new(),
                        }
                    ),
                    "use ASCII letters `a`–`z`, `A`–`Z`, digits and `_`, starting with a letter \
                     (e.g. `ae` for `ä`); the name is matched in CSV columns, CAN/DBC bindings and generated code",
                );
                ok = false;
            }
            if j.name.value == "base" {
                self.err(
                    &path,
                    j.name.loc,
                    "`base` is reserved for the fixed base",
                    "rename the joint",
                );
                ok = false;
            }
            if let Some(&first) = seen.get(j.name.value.as_str()) {
                self.err(
                    &path,
                    j.name.loc,
                    format!("duplicate joint name `{}`", j.name.value),
                    format!(
                        "joint names must be unique; the first is at line {}",
                        joints[first].name.loc.line
                    ),
                );
                ok = false;
            } else {
                seen.insert(&j.name.value, i);
            }
        }
        let parent_of = |j: &Joint| -> Option<usize> {
            j.parent
                .as_ref()
                .filter(|p| p.value != "base")
                .and_then(|p| seen.get(p.value.as_str()).copied())
        };
        for (i, j) in joints.iter().enumerate() {
            let Some(p) = j.parent.as_ref().filter(|p| p.value != "base") else {
                continue;
            };
            let path = format!("joints[{i}].parent");
            if p.value == j.name.value {
                self.err(
                    &path,
                    p.loc,
                    format!("joint `{}` is its own parent", p.value),
                    "name the joint it is mounted on, or omit `parent` for the base",
                );
                ok = false;
            } else if !seen.contains_key(p.value.as_str()) {
                let hint = match did_you_mean(&p.value, seen.keys().copied()) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => {
                        "name an existing joint, or omit `parent` for a joint on the base".into()
                    }
                };
                self.err(
                    &path,
                    p.loc,
                    format!("parent `{}` is not a joint", p.value),
                    hint,
                );
                ok = false;
            }
        }
        if !ok {
            return None;
        }
        // Cycles: follow parents; a chain longer than n revisits a joint.
        let n = joints.len();
        for (i, j) in joints.iter().enumerate() {
            let mut cur = Some(i);
            let mut steps = 0;
            while let Some(c) = cur {
                cur = parent_of(&joints[c]);
                steps += 1;
                if steps > n {
                    let p = j.parent.as_ref().map(|p| p.loc).unwrap_or(j.name.loc);
                    self.err(
                        format!("joints[{i}].parent"),
                        p,
                        format!(
                            "joint `{}` is part of a parent cycle; the joints do not form a tree",
                            j.name.value
                        ),
                        "every chain of parents must end at the base",
                    );
                    return None;
                }
            }
        }
        // Topological order, stable: a joint after its parent.
        let mut placed = vec![false; n];
        let mut order = Vec::with_capacity(n);
        while order.len() < n {
            for i in 0..n {
                if !placed[i] && parent_of(&joints[i]).is_none_or(|p| placed[p]) {
                    placed[i] = true;
                    order.push(i);
                }
            }
        }
        Some(order.into_iter().map(|i| joints[i].clone()).collect())
    }
}
