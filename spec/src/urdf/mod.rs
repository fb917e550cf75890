//! Reading the kinematic tree and link inertias from a URDF file.
//!
//! A spec may name a URDF (`urdf: { file: arm.urdf, passive: [...] }`) instead
//! of listing `joints`; this module turns the URDF into the same
//! [`schema::Joint`](crate::schema::Joint) list the YAML would give, with every value located in the
//! URDF (its own entry in [`Sources`]) so diagnostics point at the XML.
//! The XML is read with `roxmltree` rather than `urdf-rs`, because `urdf-rs`
//! discards source positions and every problem here must be located.
//!
//! What is read:
//!
//! - `<joint type="revolute|continuous|prismatic|fixed">` with `<parent link>`,
//!   `<child link>`, `<origin xyz rpy>`, `<axis xyz>` (default `1 0 0`) and
//!   `<limit lower upper velocity>`. Other joint children (`dynamics`,
//!   `mimic`, `safety_controller`, `calibration`) and top-level elements other
//!   than `<link>` and `<joint>` (`material`, `transmission`, `gazebo`, ...)
//!   are ignored.
//! - `<link>` with `<inertial><origin xyz rpy/><mass value/><inertia ixx ixy
//!   ixz iyy iyz izz/></inertial>`; visual and collision geometry is ignored.
//!
//! How it is converted:
//!
//! - Every non-fixed joint becomes one [`schema::Joint`](crate::schema::Joint), in depth-first order
//!   from the root link (parents before children). Its `parent` is the nearest
//!   non-fixed ancestor joint, or `None` when the chain reaches the root link.
//! - `continuous` joints become `revolute` joints with limits −π..π (located at
//!   the `type` attribute); a `<limit>` is then optional and only its
//!   `velocity` is used. `revolute` and `prismatic` joints need a `<limit>`
//!   with `lower` and `upper`.
//! - Fixed joints are folded away: a moving joint's `origin` is its own
//!   origin composed with the fixed joints between the parent moving joint's
//!   child link (or the root link) and it, and a moving joint's link carries
//!   the mass properties of its child link merged with every link attached to
//!   it through fixed joints (mass-weighted centre of mass, inertia tensors
//!   rotated into the link frame, I = R·I·Rᵀ, and moved to the combined centre
//!   of mass by the parallel-axis theorem). Links fixed to the root link are
//!   part of the base and contribute nothing.
//! - Rotations follow URDF: `rpy` is fixed-axis roll–pitch–yaw,
//!   R = Rz(yaw)·Ry(pitch)·Rx(roll). Values are bare SI numbers, so every
//!   [`Q`](crate::located::Q) built here has `written_dim: None`.
//! - `velocity_limit` comes from `<limit velocity>` when it is positive;
//!   `actuated` is false exactly for the joints named in `passive`.
//!
//! Range checks (lower < upper, positive mass, a physical inertia tensor) are
//! left to validation; this module reports what makes the file unreadable as
//! a kinematic tree, all at once, each with a hint.

mod convert;
mod frames;
mod read;
#[cfg(test)]
mod tests;

use convert::convert;
use read::Passive;

use crate::diag::Diagnostic;
use crate::located::Loc;
use crate::schema::{Joint, JointKind, UrdfSource};
use crate::structure::did_you_mean;
use crate::{FileReader, Sources};

/// Reads the URDF named by `source`, adds it to `sources` (so diagnostics can
/// show its lines), and converts it to joints.
///
/// A file that cannot be read is reported at `source.file` in the spec;
/// `passive` entries that are not moving joints of the URDF are reported at
/// the entry in the spec.
pub fn load(
    source: &UrdfSource,
    sources: &mut Sources,
    files: &dyn FileReader,
) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let path = &source.file.value;
    let text = match files.read(path) {
        Ok(text) => text,
        Err(e) => {
            return Err(vec![
                Diagnostic::error(
                    "urdf.file",
                    source.file.loc,
                    format!("cannot read the URDF file `{path}`: {e}"),
                )
                .hint(format!(
                    "name a readable URDF file of at most {}; the path is relative to the spec file",
                    crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                )),
            ]);
        }
    };
    let index = sources.add(path.clone(), text);
    let mut passive: Vec<Passive> = source
        .passive
        .iter()
        .enumerate()
        .map(|(i, p)| Passive {
            name: &p.value,
            loc: p.loc,
            path: format!("urdf.passive[{i}]"),
        })
        .collect();
    passive.extend(
        source
            .joints
            .iter()
            .filter(|(_, j)| j.passive.as_ref().is_some_and(|p| p.value))
            .map(|(name, _)| Passive {
                name: &name.value,
                loc: name.loc,
                path: format!("urdf.joints.{}", name.value),
            }),
    );
    let mut joints = convert(&sources.files[index].1, index, &passive)?;
    narrow_limits(source, &mut joints)?;
    Ok(joints)
}

/// Applies `urdf.joints.<name>.limits`: each must name a moving joint of
/// the URDF (did-you-mean otherwise) and lie inside its URDF limits; the
/// joint then carries the spec's limits (located in the spec).
fn narrow_limits(source: &UrdfSource, joints: &mut [Joint]) -> Result<(), Vec<Diagnostic>> {
    let mut errors = Vec::new();
    for (name, settings) in source.joints.iter() {
        let path = format!("urdf.joints.{}", name.value);
        let Some(j) = joints.iter_mut().find(|j| j.name.value == name.value) else {
            // Passive entries were checked (with did-you-mean) by `convert`.
            if !settings.passive.as_ref().is_some_and(|p| p.value) {
                let mut hint =
                    "name a moving (revolute, continuous, prismatic) joint of the URDF".to_string();
                let names: Vec<String> = joints.iter().map(|j| j.name.value.clone()).collect();
                if let Some(s) = did_you_mean(&name.value, names.iter().map(String::as_str)) {
                    hint = format!("did you mean `{s}`? {hint}");
                }
                errors.push(
                    Diagnostic::error(
                        &path,
                        name.loc,
                        format!("the URDF has no moving joint `{}`", name.value),
                    )
                    .hint(hint),
                );
            }
            continue;
        };
        let Some(limits) = &settings.limits else {
            continue;
        };
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        let [new_lo, new_hi] = [limits.value[0].si, limits.value[1].si];
        let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
        if new_lo < lo - tol || new_hi > hi + tol {
            let show = |x: f64| match j.kind.value {
                JointKind::Revolute => format!("{:.1} deg", x.to_degrees()),
                JointKind::Prismatic => format!("{:.1} mm", x * 1e3),
            };
            errors.push(
                Diagnostic::error(
                    format!("{path}.limits"),
                    limits.loc,
                    format!(
                        "[{}, {}] is outside the URDF's limits of `{}` [{}, {}]",
                        show(new_lo),
                        show(new_hi),
                        name.value,
                        show(lo),
                        show(hi)
                    ),
                )
                .hint("`limits` here can only narrow the URDF joint's range; widen the URDF's `<limit>` instead"),
            );
            continue;
        }
        j.limits = limits.clone();
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// The same from URDF text already registered as sources index
/// `source_index` (used by tests).
///
/// `passive` names joints without a cylinder; names that are not moving
/// joints of the URDF are reported without a location.
pub fn joints_from_urdf(
    text: &str,
    source_index: usize,
    passive: &[String],
) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let passive: Vec<Passive> = passive
        .iter()
        .enumerate()
        .map(|(i, p)| Passive {
            name: p,
            loc: Loc::default(),
            path: format!("urdf.passive[{i}]"),
        })
        .collect();
    convert(text, source_index, &passive)
}
