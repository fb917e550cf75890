//! `Model::from_spec`: a checked spec resolved into the numbers hydrac-core
//! computes with ([`hydrac_core::Model`]). A thin adapter: defaults are
//! filled in here, the physics stays in core.

use core::fmt;

use hydrac_core::friction::{CoulombViscous, Friction, FrictionSite, Lugre};
use hydrac_core::hydraulics::{Supply, Valve};
use hydrac_core::{
    Actuator, HydraulicSupply, JointKind, JointModel, LinkInertia, MAX_DOF, Model, ModelError,
};

use crate::Checked;
use crate::resolve::{self, DEFAULT_LAMINAR_DROP};
use crate::schema::{self, Cylinder, Hydraulics, Joint, Spec};

/// Gravity when the spec gives none, m/s².
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Smoothing velocity ε of `tanh(q̇/ε)` when a Coulomb+viscous model gives
/// none (at a joint; a cylinder's is set from it through J_h, see
/// [`JointModel::default_friction_smoothing`]).
pub const DEFAULT_SMOOTHING_VELOCITY: f64 = hydrac_core::arc::DEFAULT_SMOOTHING;

/// The smallest chamber volume used in the pressure dynamics, as a fraction of
/// that chamber's dead volume (it only matters beyond the stroke ends).
pub const MIN_VOLUME_FRACTION: f64 = 0.1;

/// Floor of the minimum chamber volume, m³ (for a zero dead volume).
pub const MIN_VOLUME_FLOOR: f64 = 1e-7;

/// Why a checked spec does not fit a model.
#[derive(Debug, Clone, PartialEq)]
pub enum FromSpecError {
    /// The core model rejected the joint list (too many joints, bad order).
    Model(ModelError),
    /// A parent name that is not an earlier joint (cannot happen after
    /// validation).
    UnknownParent {
        /// The joint.
        joint: String,
        /// The parent it names.
        parent: String,
    },
}

impl fmt::Display for FromSpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FromSpecError::Model(e) => write!(f, "{e}"),
            FromSpecError::UnknownParent { joint, parent } => write!(
                f,
                "joint `{joint}` names parent `{parent}`, which is not an earlier joint"
            ),
        }
    }
}

impl std::error::Error for FromSpecError {}

/// The resolved model of a checked spec, with capacity [`MAX_DOF`].
pub fn model_from_checked(c: &Checked) -> Result<Model, FromSpecError> {
    model_with_capacity::<MAX_DOF>(c)
}

/// The resolved model with capacity `N` (fails when the spec has more joints).
pub fn model_with_capacity<const N: usize>(c: &Checked) -> Result<Model<N>, FromSpecError> {
    let spec = &c.spec;
    let gravity = spec
        .gravity
        .as_ref()
        .map_or(DEFAULT_GRAVITY, |g| g.value.map(|a| a.si));
    let mut model = Model::<N>::new(gravity, hydraulics(&spec.hydraulics));
    for (i, j) in c.joints.iter().enumerate() {
        let parent = parent_index(&c.joints, i)?;
        let cylinder = spec
            .cylinders
            .value
            .iter()
            .find(|cy| cy.joint.value == j.name.value);
        let (friction, site) = joint_friction(spec, &j.name.value)
            .map_or((Friction::None, FrictionSite::Joint), |(f, site)| {
                (friction(f), site)
            });
        let mut jm = joint(j, parent, cylinder.map(|c| (c, &spec.hydraulics)), friction);
        jm.friction_site = site;
        let smoothing = jm.default_friction_smoothing();
        if let (Friction::CoulombViscous(c), Some((schema::Friction::CoulombViscous(given), _))) =
            (&mut jm.friction, joint_friction(spec, &j.name.value))
            && given.smoothing_velocity.is_none()
        {
            c.smoothing = smoothing;
        }
        model.push(jm).map_err(FromSpecError::Model)?;
    }
    Ok(model)
}

/// Supply, tank and bulk modulus.
pub fn hydraulics(h: &Hydraulics) -> HydraulicSupply {
    HydraulicSupply {
        supply: match &h.supply.value {
            schema::Supply::ConstantPressure(p) => Supply::ConstantPressure(p.si),
            schema::Supply::LoadSensing(ls) => Supply::LoadSensing {
                margin: ls.margin.si,
                max_pressure: ls.max_pressure.si,
            },
        },
        tank: h.tank.si,
        bulk_modulus: h.bulk_modulus.si,
    }
}

/// One metering edge's valve.
pub fn valve(v: &schema::Valve) -> Valve {
    Valve::from_rating(
        v.rated_flow.si,
        v.rated_drop.si,
        v.bandwidth.si,
        v.damping.si,
        v.saturation.map_or(1.0, |s| s.si),
        v.deadband.map_or(0.0, |d| d.si),
        v.laminar_drop.map_or(DEFAULT_LAMINAR_DROP, |p| p.si),
    )
}

/// A joint's friction as the spec gives it, and where: under its cylinder
/// (`cylinders[..].friction`, cylinder units) or under `friction.<joint>`.
/// The validator rejects a joint with both; the cylinder's wins here.
pub fn joint_friction<'a>(
    spec: &'a Spec,
    joint: &str,
) -> Option<(&'a schema::Friction, FrictionSite)> {
    spec.cylinders
        .value
        .iter()
        .filter(|c| c.joint.value == joint)
        .find_map(|c| c.friction.as_ref())
        .map(|f| (&f.value, FrictionSite::Cylinder))
        .or_else(|| spec.friction.get(joint).map(|f| (f, FrictionSite::Joint)))
}

/// The friction model of one joint (or cylinder: the same parameters in its
/// units).
pub fn friction(f: &schema::Friction) -> Friction {
    match f {
        schema::Friction::Lugre(l) => Friction::Lugre(Lugre::from_torques(
            l.sigma0.si,
            l.sigma1.si,
            l.sigma2.si,
            l.static_friction.si,
            l.coulomb.si,
            l.stribeck.si,
            l.micro_damping_velocity.map(|v| v.si),
        )),
        schema::Friction::CoulombViscous(cv) => Friction::CoulombViscous(CoulombViscous {
            coulomb: cv.coulomb.si,
            viscous: cv.viscous.si,
            smoothing: cv
                .smoothing_velocity
                .map_or(DEFAULT_SMOOTHING_VELOCITY, |v| v.si),
        }),
    }
}

/// The cylinder and valves of one joint.
pub fn actuator(c: &Cylinder, h: &Hydraulics) -> Actuator {
    let geometry = resolve::geometry(c);
    let v = valve(resolve::valve(c, h));
    let min = |v0: f64| (MIN_VOLUME_FRACTION * v0).max(MIN_VOLUME_FLOOR);
    Actuator {
        geometry,
        mounting: resolve::mounting(&c.mounting.value),
        leakage: c.leakage.map_or(0.0, |l| l.si),
        head_valve: v,
        rod_valve: v,
        min_volume_head: min(geometry.dead_volume_head),
        min_volume_rod: min(geometry.dead_volume_rod),
    }
}

/// The model index of joint `i`'s parent (`None` on the base): joints are
/// in topological order, so the parent is an earlier entry.
pub fn parent_index(joints: &[Joint], i: usize) -> Result<Option<usize>, FromSpecError> {
    let j = &joints[i];
    match j.parent.as_ref().map(|p| p.value.as_str()) {
        None | Some("base") => Ok(None),
        Some(name) => joints[..i]
            .iter()
            .position(|p| p.name.value == name)
            .map(Some)
            .ok_or_else(|| FromSpecError::UnknownParent {
                joint: j.name.value.clone(),
                parent: name.to_string(),
            }),
    }
}

/// A joint of a model without actuators or friction (the dynamics alone).
pub fn dynamics_joint(j: &Joint, parent: Option<usize>) -> JointModel {
    joint(j, parent, None, Friction::None)
}

fn joint(
    j: &Joint,
    parent: Option<usize>,
    cylinder: Option<(&Cylinder, &Hydraulics)>,
    friction: Friction,
) -> JointModel {
    let a = j.axis.value;
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let axis = if norm > 0.0 { a.map(|x| x / norm) } else { a };
    let xyz = j.origin.xyz.map_or([0.0; 3], |x| x.map(|q| q.si));
    let rpy = j.origin.rpy.map_or([0.0; 3], |r| r.map(|q| q.si));
    let inertia = &j.link.inertia.value;
    let (ixy, ixz, iyz) = (
        inertia.ixy.map_or(0.0, |v| v.si),
        inertia.ixz.map_or(0.0, |v| v.si),
        inertia.iyz.map_or(0.0, |v| v.si),
    );
    JointModel {
        kind: match j.kind.value {
            schema::JointKind::Revolute => JointKind::Revolute,
            schema::JointKind::Prismatic => JointKind::Prismatic,
        },
        axis,
        parent,
        origin_rotation: resolve::rpy_matrix(rpy),
        origin_translation: xyz,
        limits: [j.limits.value[0].si, j.limits.value[1].si],
        link: LinkInertia {
            mass: j.link.mass.si,
            com: j.link.com.value.map(|c| c.si),
            inertia: [
                [inertia.ixx.si, ixy, ixz],
                [ixy, inertia.iyy.si, iyz],
                [ixz, iyz, inertia.izz.si],
            ],
        },
        actuator: if j.actuated {
            cylinder.map(|(c, h)| actuator(c, h))
        } else {
            None
        },
        friction,
        friction_site: FrictionSite::Joint,
    }
}

/// Which joint quantity a list holds (sets the accepted units).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointQuantity {
    /// q: rad (`deg`) or m.
    Position,
    /// q̇: rad/s or m/s.
    Velocity,
    /// q̈: rad/s² or m/s².
    Acceleration,
}

/// Parses a comma-separated list of joint values, one per joint in
/// topological order, each a bare SI number or a quantity with a unit
/// (`20 deg, 0.1 m, -0.3 rad`). The unit must fit the joint's kind.
pub fn parse_joint_values(
    text: &str,
    kinds: &[schema::JointKind],
    what: JointQuantity,
) -> Result<Vec<f64>, String> {
    use crate::units::{Dimension, parse_quantity};
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.len() != kinds.len() {
        return Err(format!(
            "expected {} comma-separated values (one per joint), got {}",
            kinds.len(),
            items.len()
        ));
    }
    items
        .iter()
        .zip(kinds)
        .enumerate()
        .map(|(i, (item, kind))| {
            let p = parse_quantity(item).map_err(|e| format!("value {} `{item}`: {e}", i + 1))?;
            let want = match (kind, what) {
                (schema::JointKind::Revolute, JointQuantity::Position) => Dimension::ANGLE,
                (schema::JointKind::Revolute, JointQuantity::Velocity) => {
                    Dimension::ANGULAR_VELOCITY
                }
                (schema::JointKind::Revolute, JointQuantity::Acceleration) => {
                    Dimension::ANGULAR_ACCELERATION
                }
                (schema::JointKind::Prismatic, JointQuantity::Position) => Dimension::LENGTH,
                (schema::JointKind::Prismatic, JointQuantity::Velocity) => Dimension::VELOCITY,
                (schema::JointKind::Prismatic, JointQuantity::Acceleration) => {
                    Dimension::ACCELERATION
                }
            };
            // Radians are dimensionless in SI: accept `1/s` for rad/s etc.
            let mut unitless = want;
            unitless.rad = 0;
            match p.dim {
                None => Ok(p.si),
                Some(d) if d == want || d == unitless => Ok(p.si),
                Some(d) => Err(format!(
                    "value {} `{item}`: expected {} for joint {}, got {}",
                    i + 1,
                    want.name(),
                    i + 1,
                    d.name()
                )),
            }
        })
        .collect()
}
