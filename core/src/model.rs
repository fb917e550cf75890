//! The resolved manipulator: every number the equations need, in SI, in
//! fixed-size storage.
//!
//! [`Model<N>`] holds up to `N` joints (its capacity, a compile-time
//! constant; [`MAX_DOF`] = 12 by default) of which the first [`Model::dof`]
//! are used, so one type serves any spec read at run time while generated
//! code can use an exact `N`. Joints are stored in topological order: a
//! joint's parent always has a smaller index. Per-joint vectors in the
//! algorithms are `[S; N]`; entries at and beyond `dof` are ignored on input
//! and zero on output.
//!
//! Frames (URDF convention): joint `i`'s frame is placed in its parent link's
//! frame by `origin_rotation` R₀ and `origin_translation` t
//! (`p_parent = R₀·p_joint + t`). The joint then rotates by `q` about `axis`
//! (revolute) or translates by `q·axis` (prismatic), giving the link frame
//! in which the link's centre of mass and inertia are written.

use core::fmt;

use crate::cylinder::CylinderGeometry;
use crate::dynamics::NeFrames;
use crate::friction::{Friction, FrictionLever, FrictionSite};
use crate::hydraulics::{Supply, Valve, clamped_volumes, cylinder_force};
use crate::mounting::Mounting;
use crate::scalar::Scalar;
use crate::spatial::{Mat3, Transform, Vec3};

/// Largest number of joints the direct engine supports for a spec read at
/// run time.
pub const MAX_DOF: usize = 12;

/// Joint type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; q in rad.
    Revolute,
    /// Translation along the axis; q in m.
    Prismatic,
}

/// Mass properties of a link, in its link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, m.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, link axes, kg·m² (symmetric).
    pub inertia: [[f64; 3]; 3],
}

/// A hydraulic cylinder with its two metering valves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Bore, rod, stroke, dead volumes, retracted length.
    pub geometry: CylinderGeometry,
    /// x(q) of the mounting.
    pub mounting: Mounting,
    /// Internal leakage coefficient head → rod, m³/(s·Pa).
    pub leakage: f64,
    /// The valve metering the head chamber.
    pub head_valve: Valve,
    /// The valve metering the rod chamber.
    pub rod_valve: Valve,
    /// Smallest head-chamber volume used in the pressure dynamics, m³.
    pub min_volume_head: f64,
    /// Smallest rod-chamber volume used in the pressure dynamics, m³.
    pub min_volume_rod: f64,
}

impl Actuator {
    /// Pin-to-pin length x(q), m.
    #[inline]
    pub fn length<S: Scalar>(&self, q: S) -> S {
        self.mounting.length(q)
    }

    /// `J_h = dx/dq` (from [`Mounting::jacobian`], i.e. by `Dual`).
    #[inline]
    pub fn jacobian<S: Scalar>(&self, q: S) -> S {
        self.mounting.jacobian(q)
    }

    /// Piston position `y = x(q) − x_retracted`, m.
    #[inline]
    pub fn piston_position<S: Scalar>(&self, q: S) -> S {
        self.geometry.piston_position(self.length(q))
    }

    /// Chamber volumes `(V_i, V_o)` at joint position `q`, clamped to the
    /// minimum volumes, m³.
    #[inline]
    pub fn chamber_volumes<S: Scalar>(&self, q: S) -> (S, S) {
        clamped_volumes(
            &self.geometry,
            self.piston_position(q),
            self.min_volume_head,
            self.min_volume_rod,
        )
    }

    /// Joint torque (or force) `J_h(q)·(A_i·P_i − A_o·P_o)` of the cylinder.
    #[inline]
    pub fn joint_torque<S: Scalar>(&self, q: S, p_head: S, p_rod: S) -> S {
        self.jacobian(q) * cylinder_force(&self.geometry, p_head, p_rod)
    }
}

/// One joint and the link it moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointModel {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Index of the parent joint (always smaller), `None` on the base.
    pub parent: Option<usize>,
    /// R₀: joint frame → parent link frame.
    pub origin_rotation: [[f64; 3]; 3],
    /// t: joint frame origin in the parent link frame, m.
    pub origin_translation: [f64; 3],
    /// Position limits `[min, max]`, rad or m.
    pub limits: [f64; 2],
    /// The moved link's mass properties.
    pub link: LinkInertia,
    /// The cylinder driving the joint; `None` for a passive joint.
    pub actuator: Option<Actuator>,
    /// The joint's friction (in the units of its site).
    pub friction: Friction,
    /// Where the friction acts: at the joint or at its cylinder.
    pub friction_site: FrictionSite,
}

impl JointModel {
    /// A massless revolute joint about z on the base, without actuator or
    /// friction; a starting point for building joints field by field.
    pub const EMPTY: JointModel = JointModel {
        kind: JointKind::Revolute,
        axis: [0.0, 0.0, 1.0],
        parent: None,
        origin_rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        origin_translation: [0.0; 3],
        limits: [0.0, 0.0],
        link: LinkInertia {
            mass: 0.0,
            com: [0.0; 3],
            inertia: [[0.0; 3]; 3],
        },
        actuator: None,
        friction: Friction::None,
        friction_site: FrictionSite::Joint,
    };

    /// The Plücker transform from the parent link frame to this link's frame
    /// at joint position `q`: `E = (R₀·R_joint(q))ᵀ`, `r = t` (revolute) or
    /// `t + R₀·axis·q` (prismatic).
    #[inline]
    pub fn transform<S: Scalar>(&self, q: S) -> Transform<S> {
        let r0t = Mat3::<S>::from_f64(self.origin_rotation).transpose();
        let t = Vec3::<S>::from_f64(self.origin_translation);
        match self.kind {
            JointKind::Revolute => Transform {
                rot: Mat3::axis_angle(self.axis, -q).mul(&r0t),
                pos: t,
            },
            JointKind::Prismatic => {
                let a = Mat3::<S>::from_f64(self.origin_rotation)
                    .mul_vec(&Vec3::from_f64(self.axis))
                    .scale(q);
                Transform {
                    rot: r0t,
                    pos: t + a,
                }
            }
        }
    }

    /// Mid-range position `(min + max)/2`.
    pub fn mid_range(&self) -> f64 {
        0.5 * (self.limits[0] + self.limits[1])
    }

    /// The lever from the joint to its friction element at `q`: `J_h(q)`
    /// when the friction sits at the joint's cylinder, none otherwise.
    #[inline]
    pub fn friction_lever<S: Scalar>(&self, q: S) -> FrictionLever<S> {
        match self.friction_site {
            FrictionSite::Cylinder => {
                self.friction_lever_with(self.actuator.as_ref().map(|a| a.jacobian(q)))
            }
            FrictionSite::Joint => FrictionLever::joint(),
        }
    }

    /// [`friction_lever`](Self::friction_lever) from a `J_h(q)` already
    /// computed (`None` for a passive joint), so a caller that has it does
    /// not evaluate the mount again.
    #[inline]
    pub fn friction_lever_with<S: Scalar>(&self, jh: Option<S>) -> FrictionLever<S> {
        match (self.friction_site, jh) {
            (FrictionSite::Cylinder, Some(jh)) => FrictionLever::cylinder(jh),
            _ => FrictionLever::joint(),
        }
    }

    /// The smoothing velocity ε of a Coulomb + viscous model that gives
    /// none: [`DEFAULT_SMOOTHING`](crate::arc::DEFAULT_SMOOTHING) at the
    /// joint, and at a cylinder the same joint velocity through the
    /// mid-range `J_h` (so a model moved from the joint to the cylinder
    /// keeps its smoothing).
    pub fn default_friction_smoothing(&self) -> f64 {
        self.friction_lever(self.mid_range())
            .velocity(crate::arc::DEFAULT_SMOOTHING)
            .abs()
    }
}

/// Fluid and supply data shared by all cylinders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydraulicSupply {
    /// The power unit.
    pub supply: Supply,
    /// Tank (return) pressure, Pa.
    pub tank: f64,
    /// Effective bulk modulus, Pa.
    pub bulk_modulus: f64,
}

/// Why a joint could not be added to a [`Model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelError {
    /// The model already holds `capacity` joints.
    TooManyJoints {
        /// The capacity N.
        capacity: usize,
    },
    /// The parent index is not that of an earlier joint.
    ParentNotBefore {
        /// Index the joint would get.
        joint: usize,
        /// The parent index given.
        parent: usize,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::TooManyJoints { capacity } => {
                write!(f, "more than {capacity} joints (the model's capacity)")
            }
            ModelError::ParentNotBefore { joint, parent } => write!(
                f,
                "joint {joint} names parent {parent}, which is not an earlier joint"
            ),
        }
    }
}

/// A resolved manipulator with capacity for `N` joints.
///
/// Equality and `Debug` cover the joints, gravity and hydraulics only (not
/// the derived Newton–Euler frames), so a generated engine's fingerprint is
/// that of the numbers a spec gives.
#[derive(Clone)]
pub struct Model<const N: usize = MAX_DOF> {
    joints: [JointModel; N],
    dof: usize,
    /// Gravity in the base frame, m/s².
    pub gravity: [f64; 3],
    /// Supply, tank and fluid.
    pub hydraulics: HydraulicSupply,
    /// The link frames and regrouped inertias of the Newton–Euler passes,
    /// rebuilt by every method that changes a joint; `false` after
    /// [`Model::joints_mut`] until [`Model::refresh`].
    ne: NeFrames<N>,
    ne_fresh: bool,
}

impl<const N: usize> PartialEq for Model<N> {
    fn eq(&self, o: &Self) -> bool {
        self.joints() == o.joints() && self.gravity == o.gravity && self.hydraulics == o.hydraulics
    }
}

impl<const N: usize> fmt::Debug for Model<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // As `#[derive(Debug)]` printed before the frames were cached.
        f.debug_struct("Model")
            .field("joints", &self.joints)
            .field("dof", &self.dof)
            .field("gravity", &self.gravity)
            .field("hydraulics", &self.hydraulics)
            .finish()
    }
}

impl<const M: usize> Model<M> {
    /// The same model at capacity exactly its joint count `N` (`None` when
    /// `dof() != N`): the shape code generated for this manipulator takes.
    pub fn to_capacity<const N: usize>(&self) -> Option<Model<N>> {
        if self.dof() != N {
            return None;
        }
        let mut out = Model::<N>::new(self.gravity, self.hydraulics);
        for j in self.joints() {
            out.push(*j).ok()?;
        }
        Some(out)
    }
}

impl<const N: usize> Model<N> {
    /// An empty model (no joints).
    pub const fn new(gravity: [f64; 3], hydraulics: HydraulicSupply) -> Self {
        Model {
            joints: [JointModel::EMPTY; N],
            dof: 0,
            gravity,
            hydraulics,
            ne: NeFrames::EMPTY,
            ne_fresh: true,
        }
    }

    /// Appends a joint; returns its index. Its parent must be an earlier joint.
    pub fn push(&mut self, joint: JointModel) -> Result<usize, ModelError> {
        let i = self.dof;
        if i >= N {
            return Err(ModelError::TooManyJoints { capacity: N });
        }
        if let Some(p) = joint.parent
            && p >= i
        {
            return Err(ModelError::ParentNotBefore {
                joint: i,
                parent: p,
            });
        }
        self.joints[i] = joint;
        self.dof += 1;
        self.refresh();
        Ok(i)
    }

    /// Rebuilds the Newton–Euler frames from the joints (after
    /// [`joints_mut`](Self::joints_mut); until then the dynamics build them
    /// on every call, correct but slower).
    pub fn refresh(&mut self) {
        self.ne = NeFrames::build(self.joints(), self.gravity);
        self.ne_fresh = true;
    }

    /// The cached Newton–Euler frames, `None` while stale.
    #[inline]
    pub fn ne_frames(&self) -> Option<&NeFrames<N>> {
        self.ne_fresh.then_some(&self.ne)
    }

    /// Number of joints in use.
    #[inline]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The joints in use, in topological order.
    #[inline]
    pub fn joints(&self) -> &[JointModel] {
        &self.joints[..self.dof]
    }

    /// The joints in use, mutable (to adjust parameters; the tree order must
    /// stay topological). Marks the Newton–Euler frames stale: call
    /// [`refresh`](Self::refresh) when done, or use
    /// [`update_joints`](Self::update_joints).
    #[inline]
    pub fn joints_mut(&mut self) -> &mut [JointModel] {
        self.ne_fresh = false;
        &mut self.joints[..self.dof]
    }

    /// Changes the joints in `f`, then refreshes the Newton–Euler frames.
    pub fn update_joints<R>(&mut self, f: impl FnOnce(&mut [JointModel]) -> R) -> R {
        let r = f(&mut self.joints[..self.dof]);
        self.refresh();
        r
    }

    /// Which slots hold a joint driven by a cylinder (false for passive
    /// joints and beyond `dof`).
    pub fn actuated(&self) -> [bool; N] {
        core::array::from_fn(|i| self.joints().get(i).is_some_and(|j| j.actuator.is_some()))
    }

    /// Mid-range position of every joint (0 beyond `dof`).
    pub fn mid_range(&self) -> [f64; N] {
        let mut q = [0.0; N];
        for (qi, j) in q.iter_mut().zip(self.joints()) {
            *qi = j.mid_range();
        }
        q
    }

    /// Cylinder lengths x(q) (0 for passive joints), m.
    pub fn cylinder_lengths<S: Scalar>(&self, q: &[S; N]) -> [S; N] {
        self.per_actuator(q, |a, q| a.length(q))
    }

    /// The diagonal of `J_h(q)` (0 for passive joints).
    pub fn cylinder_jacobians<S: Scalar>(&self, q: &[S; N]) -> [S; N] {
        self.per_actuator(q, |a, q| a.jacobian(q))
    }

    /// Clamped chamber volumes `(V_i, V_o)` of every cylinder (0 for passive
    /// joints), m³.
    pub fn chamber_volumes<S: Scalar>(&self, q: &[S; N]) -> ([S; N], [S; N]) {
        (
            self.per_actuator(q, |a, q| a.chamber_volumes(q).0),
            self.per_actuator(q, |a, q| a.chamber_volumes(q).1),
        )
    }

    fn per_actuator<S: Scalar>(&self, q: &[S; N], f: impl Fn(&Actuator, S) -> S) -> [S; N] {
        let mut out = [S::zero(); N];
        for (i, j) in self.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                out[i] = f(a, q[i]);
            }
        }
        out
    }
}
