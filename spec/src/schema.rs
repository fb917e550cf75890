//! The manipulator description language: one YAML document per manipulator.
//!
//! Every type here derives `Deserialize` (read by serde-saphyr with locations)
//! and `JsonSchema` (printed by `hydrac schema` for editors, and walked by the
//! structural pass so that the checker and the editor schema agree). Doc
//! comments are the reference text: `hydrac schema --markdown` turns them into
//! docs/spec-reference.md. Quantities (`Q<...>`) are SI internally; write a
//! bare number (SI) or a string with a unit.

use std::fmt;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};

use crate::located::*;

/// A whole manipulator: kinematics and inertia, actuators, hydraulics,
/// friction, uncertainty, controller, experiments and the rig's CAN map.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Manipulator name; names the generated controller crate. Letters, digits, `_` and `-`.
    pub name: Located<String>,
    /// Free text describing the machine.
    #[serde(default)]
    pub description: Option<String>,
    /// Control loop settings.
    pub control: Control,
    /// Gravity vector in the base frame. Default: `[0, 0, -9.81]` m/s².
    #[serde(default)]
    pub gravity: Option<Located<[Q<Acceleration>; 3]>>,
    /// The kinematic tree, one entry per joint with the link it moves. Give
    /// either `joints` or `urdf`.
    #[serde(default)]
    pub joints: Option<Located<Vec<Joint>>>,
    /// Read the kinematic tree and link inertias from a URDF file instead of
    /// `joints`; the rest of the spec refers to the URDF's joint names.
    #[serde(default)]
    pub urdf: Option<UrdfSource>,
    /// One hydraulic cylinder per actuated joint.
    pub cylinders: Located<Vec<Cylinder>>,
    /// Supply, tank, fluid and valves.
    pub hydraulics: Hydraulics,
    /// Friction model per joint, keyed by joint name, in joint units (N·m,
    /// rad/s for a revolute joint). Joints not listed here nor under their
    /// cylinder's `friction` are frictionless.
    #[serde(default)]
    pub friction: NamedMap<Friction>,
    /// Sensor characteristics (used by the simulator and the rig's plausibility checks).
    #[serde(default)]
    pub sensors: Sensors,
    /// Parameter bounds for adaptation and the robust design, and how the
    /// simulated plant deviates from the nominal model.
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// The controller to generate and its tuning.
    pub controller: Controller,
    /// Named experiments (trajectory sets), e.g. `set1`, `set2`.
    #[serde(default)]
    pub experiments: NamedMap<Experiment>,
    /// The real rig: CAN interface, frame map, limits and fault reaction.
    #[serde(default)]
    pub rig: Option<Rig>,
}

/// A spec of the dynamics alone (`hydrac generate --only model`): the
/// kinematic tree with its link inertias and gravity; no cylinders,
/// hydraulics, controller or experiments. The keys mean what they mean in a
/// full spec (the `Spec` section).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DynamicsSpec {
    /// Manipulator name; names the generated crate. Letters, digits, `_` and `-`.
    pub name: Located<String>,
    /// Free text describing the machine.
    #[serde(default)]
    pub description: Option<String>,
    /// Gravity vector in the base frame. Default: `[0, 0, -9.81]` m/s².
    #[serde(default)]
    pub gravity: Option<Located<[Q<Acceleration>; 3]>>,
    /// The kinematic tree, one entry per joint with the link it moves. Give
    /// either `joints` or `urdf`.
    #[serde(default)]
    pub joints: Option<Located<Vec<Joint>>>,
    /// Read the kinematic tree and link inertias from a URDF file instead of
    /// `joints`.
    #[serde(default)]
    pub urdf: Option<UrdfSource>,
}

/// Control loop settings.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Control {
    /// Control (sampling) rate, e.g. `300 Hz`.
    pub rate: Q<Frequency>,
    /// Sensor-to-valve latency: the time from sampling the sensors to the
    /// valves acting on the command computed from them (CAN transport,
    /// computation, amplifier). The simulator applies every command this
    /// much later and the controller's spool model knows it. At most four
    /// control periods. Default: one control period, which is how a CAN rig
    /// (and the rig emulator) behaves.
    #[serde(default)]
    pub latency: Option<Q<Time>>,
}

/// Where to read links and joints from a URDF file.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UrdfSource {
    /// Path of the URDF file, relative to the spec file.
    pub file: Located<String>,
    /// Joints of the URDF that carry no cylinder (passive). Default: none.
    #[serde(default)]
    pub passive: Vec<Located<String>>,
    /// Per-joint settings by URDF joint name, e.g.
    /// `joints: { boom: { limits: [-20 deg, 60 deg] }, slew: { passive: true } }`.
    #[serde(default)]
    pub joints: NamedMap<UrdfJoint>,
}

/// Settings of one URDF joint, next to `urdf.file`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UrdfJoint {
    /// Position limits `[min, max]` (rad or m) inside the URDF's: a
    /// cylinder-driven joint moves less than its URDF joint (a continuous
    /// joint's −π..π, a generous `<limit>`). Default: the URDF's.
    #[serde(default)]
    pub limits: Option<Located<[Q<JointPosition>; 2]>>,
    /// `true` when no cylinder drives the joint (as listing it in
    /// `passive`). Default: false.
    #[serde(default)]
    pub passive: Option<Located<bool>>,
}

/// Joint type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about `axis`; positions in rad.
    Revolute,
    /// Translation along `axis`; positions in m.
    Prismatic,
}

/// A joint and the link it moves (the link is the joint's child).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Unique joint name, used by every other section: an ASCII identifier
    /// (letters `a`–`z`, `A`–`Z`, digits and `_`, starting with a letter;
    /// not `base`). Names are matched byte for byte in the spec, CSV
    /// columns, CAN/DBC bindings (DBC names are ASCII) and generated code,
    /// where two Unicode spellings that look the same (`ä` composed, or `a`
    /// with a combining mark) would be different joints.
    pub name: Located<String>,
    /// Name of the parent joint; omit (or `base`) for a joint on the fixed base.
    #[serde(default)]
    pub parent: Option<Located<String>>,
    /// `revolute` or `prismatic`.
    pub kind: Located<JointKind>,
    /// Joint axis in the joint frame (normalized on load).
    pub axis: Located<[f64; 3]>,
    /// Pose of the joint frame in the parent link frame (URDF convention).
    #[serde(default)]
    pub origin: Origin,
    /// Position limits `[min, max]` (rad or m).
    pub limits: Located<[Q<JointPosition>; 2]>,
    /// Velocity limit (rad/s or m/s). Optional.
    #[serde(default)]
    pub velocity_limit: Option<Q<JointVelocity>>,
    /// Whether a cylinder drives this joint. Default: true.
    #[serde(default = "default_true")]
    pub actuated: bool,
    /// The link this joint moves.
    pub link: Link,
}

fn default_true() -> bool {
    true
}

/// A rigid transform: translation then roll-pitch-yaw (fixed-axis X-Y-Z, as URDF).
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// Translation in the parent frame. Default: `[0, 0, 0]`.
    #[serde(default)]
    pub xyz: Option<[Q<Length>; 3]>,
    /// Roll, pitch, yaw. Default: `[0, 0, 0]`.
    #[serde(default)]
    pub rpy: Option<[Q<Angle>; 3]>,
}

/// Mass properties of a link, in the joint (link) frame.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Link mass.
    pub mass: Q<Mass>,
    /// Centre of mass in the link frame.
    pub com: Located<[Q<Length>; 3]>,
    /// Inertia tensor about the centre of mass, link-frame axes.
    pub inertia: Located<Inertia>,
}

/// Inertia tensor entries (kg·m²); products default to zero.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// I_xx.
    pub ixx: Q<crate::located::Inertia>,
    /// I_yy.
    pub iyy: Q<crate::located::Inertia>,
    /// I_zz.
    pub izz: Q<crate::located::Inertia>,
    /// I_xy. Default 0.
    #[serde(default)]
    pub ixy: Option<Q<crate::located::Inertia>>,
    /// I_xz. Default 0.
    #[serde(default)]
    pub ixz: Option<Q<crate::located::Inertia>>,
    /// I_yz. Default 0.
    #[serde(default)]
    pub iyz: Option<Q<crate::located::Inertia>>,
}

/// A double-acting hydraulic cylinder driving one joint.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Cylinder name. Default: the joint's name.
    #[serde(default)]
    pub name: Option<Located<String>>,
    /// The joint it drives.
    pub joint: Located<String>,
    /// Piston (bore) diameter.
    pub bore: Q<Length>,
    /// Rod diameter (must be smaller than the bore).
    pub rod: Q<Length>,
    /// Stroke.
    pub stroke: Q<Length>,
    /// Pin-to-pin length when fully retracted; the piston position is
    /// y = x(q) − retracted_length and must stay within [0, stroke]. Required
    /// for `triangle` and `four_bar`. Default 0 for `linear`, `rack_pinion`
    /// and `direct`, where x = x0 + r·q then is the piston position itself.
    #[serde(default)]
    pub retracted_length: Option<Q<Length>>,
    /// Dead volumes at the ends of the stroke, hoses included.
    pub dead_volume: DeadVolume,
    /// How the cylinder is mounted; its length x(q) and J_h = dx/dq follow from it.
    pub mounting: Located<Mounting>,
    /// Internal (cross-piston) leakage coefficient. Default: 0.
    #[serde(default)]
    pub leakage: Option<Q<Leakage>>,
    /// Valves of this cylinder if they differ from `hydraulics.valves`.
    #[serde(default)]
    pub valves: Option<Valve>,
    /// Friction of the cylinder's seals and guides, as data sheets and
    /// friction measurements give it: the keys of `friction.<joint>` in
    /// cylinder units (forces in N, σ0 in N/m, σ1, σ2 and viscous in N·s/m,
    /// velocities in m/s). The joint sees `J_h(q)·F_f(J_h(q)·q̇)`, so the
    /// leverage's change over the range is modelled, not approximated; the
    /// joint's `uncertainty` bounds on σ0, σ1, σ2, coulomb and viscous are
    /// then in these units too. Give a joint's friction here or under
    /// `friction`, not both.
    #[serde(default)]
    pub friction: Option<Located<Friction>>,
}

/// Dead volumes of the two chambers.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DeadVolume {
    /// Head (cap) side, including hoses.
    pub head: Q<Volume>,
    /// Rod side, including hoses.
    pub rod: Q<Volume>,
}

/// Cylinder mounting geometry.
// A spec holds a handful of these; boxing the four-bar would only complicate matching.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Mounting {
    /// Pivots at distances `a`, `b` from the joint axis, offset angle `phi`:
    /// x = √(a² + b² − 2ab·cos(q + φ)).
    Triangle(Triangle),
    /// Linear transmission x = x0 + radius·q.
    Linear(LinearMount),
    /// Rack and pinion: x = x0 + radius·q (radius = pitch radius).
    RackPinion(LinearMount),
    /// Cylinder drives a prismatic joint directly: x = x0 + q.
    Direct(DirectMount),
    /// Excavator bucket linkage (planar four-bar) between the cylinder and the joint.
    FourBar(FourBar),
    /// x(q) or J_h(q) given as points (CAD or measurement), interpolated by a
    /// natural cubic spline (C²): `table: { q: [-20 deg, ...], x: [530 mm, ...] }`
    /// or `table: { q: [...], jacobian: [250 mm, ...], x0: 530 mm }`.
    Table(TableMount),
}

/// Triangle mounting parameters.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Triangle {
    /// Distance from the joint axis to the cylinder's base pivot.
    pub a: Q<Length>,
    /// Distance from the joint axis to the cylinder's rod pivot.
    pub b: Q<Length>,
    /// Angle between the two pivot arms at q = 0.
    pub phi: Q<Angle>,
}

/// Linear or rack-and-pinion transmission.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinearMount {
    /// Lever or pitch radius (m per rad); negative when extending the cylinder decreases q.
    pub radius: Q<Length>,
    /// Cylinder length at q = 0. Default 0.
    #[serde(default)]
    pub x0: Option<Q<Length>>,
}

/// A mounting given at joint positions, either as cylinder lengths `x` or
/// as the Jacobian `jacobian` (J_h = dx/dq) with the length `x0` at the
/// first point: at least 4 and at most 32 points, `q` strictly increasing
/// and covering the joint limits, J_h of one sign (`x` strictly monotone).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TableMount {
    /// Joint positions of the points, increasing.
    pub q: Located<Vec<Q<JointPosition>>>,
    /// Pin-to-pin cylinder length at each `q` (natural cubic spline through
    /// them). Give `x` or `jacobian`.
    #[serde(default)]
    pub x: Option<Located<Vec<Q<Length>>>>,
    /// J_h = dx/dq at each `q`, in length per radian for a revolute joint
    /// (`250 mm` is 0.25 m/rad, as a linear mount's `radius`), dimensionless
    /// length per length for a prismatic one; x(q) is `x0` plus the integral
    /// of the natural cubic spline through them.
    #[serde(default)]
    pub jacobian: Option<Located<Vec<Q<Length>>>>,
    /// With `jacobian`: the cylinder length at the first point `q[0]`.
    #[serde(default)]
    pub x0: Option<Q<Length>>,
}

/// Direct drive of a prismatic joint.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DirectMount {
    /// Cylinder length at q = 0. Default 0.
    #[serde(default)]
    pub x0: Option<Q<Length>>,
}

/// Four-bar (excavator bucket) linkage, planar, in the plane normal to the
/// joint axis, origin on the joint axis, coordinates in the parent link frame.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FourBar {
    /// Cylinder base pivot on the parent link `[x, y]`.
    pub cylinder_base: [Q<Length>; 2],
    /// Rocker (side link) pivot on the parent link `[x, y]`.
    pub rocker_pivot: [Q<Length>; 2],
    /// Rocker length, from its pivot to the cylinder rod pin.
    pub rocker: Q<Length>,
    /// Coupler (H-link) length, from the rod pin to the crank pin on the driven link.
    pub coupler: Q<Length>,
    /// Distance from the joint axis to the crank pin on the driven link.
    pub crank: Q<Length>,
    /// Angle of the crank pin at q = 0.
    pub crank_phi: Q<Angle>,
    /// Assembly branch: `1` or `-1` (side of the rocker–coupler triangle). Default 1.
    #[serde(default)]
    pub branch: Option<Located<i8>>,
}

/// Hydraulic supply, tank and valves.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hydraulics {
    /// Supply kind and pressure.
    pub supply: Located<Supply>,
    /// Tank (return) pressure.
    pub tank: Q<Pressure>,
    /// Effective bulk modulus of the oil including hoses.
    pub bulk_modulus: Q<Pressure>,
    /// Valve data for each metering edge (two valves per cylinder).
    pub valves: Valve,
}

/// Supply model.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Supply {
    /// Constant supply pressure, e.g. `{ constant_pressure: 10 MPa }`.
    ConstantPressure(Q<Pressure>),
    /// Ideal load-sensing pump: highest inlet demand plus `margin`, limited to `max_pressure`.
    LoadSensing(LoadSensing),
}

/// Load-sensing supply.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LoadSensing {
    /// Pressure margin above the highest demand.
    pub margin: Q<Pressure>,
    /// Relief (maximum) pressure.
    pub max_pressure: Q<Pressure>,
}

impl Supply {
    /// The highest pressure the supply can deliver.
    pub fn max_pressure(&self) -> &Q<Pressure> {
        match self {
            Supply::ConstantPressure(p) => p,
            Supply::LoadSensing(ls) => &ls.max_pressure,
        }
    }
}

/// A proportional valve (one metering edge).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Valve {
    /// Rated flow at full opening and `rated_drop`.
    pub rated_flow: Q<Flow>,
    /// Pressure drop across the edge at which `rated_flow` is rated (often 35 bar or 5 bar/edge).
    pub rated_drop: Q<Pressure>,
    /// Spool natural frequency (second-order model).
    pub bandwidth: Q<Frequency>,
    /// Spool damping ratio.
    pub damping: Q<Ratio>,
    /// Largest command magnitude, as a fraction of full opening. Default 1.
    #[serde(default)]
    pub saturation: Option<Q<Ratio>>,
    /// Spool overlap as a fraction of full stroke. Default 0.
    #[serde(default)]
    pub deadband: Option<Q<Ratio>>,
    /// Pressure drop below which the orifice flow is regularized as laminar. Default 0.5 bar.
    #[serde(default)]
    pub laminar_drop: Option<Q<Pressure>>,
}

/// Friction model of one joint (joint space, as in the paper) or of one
/// cylinder (`cylinders[..].friction`, cylinder units).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Friction {
    /// LuGre model with Stribeck effect.
    Lugre(Lugre),
    /// Smooth Coulomb + viscous: T = coulomb·tanh(q̇/ε) + viscous·q̇.
    CoulombViscous(CoulombViscous),
}

/// LuGre parameters.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lugre {
    /// Bristle stiffness σ0 (N·m/rad or N/m).
    pub sigma0: Q<BristleStiffness>,
    /// Bristle damping σ1 (N·m·s/rad or N·s/m).
    pub sigma1: Q<JointDamping>,
    /// Viscous coefficient σ2 (N·m·s/rad or N·s/m).
    pub sigma2: Q<JointDamping>,
    /// Static (breakaway) friction σ0·α_s (N·m or N).
    #[serde(rename = "static")]
    pub static_friction: Q<JointForce>,
    /// Coulomb friction σ0·α_c (N·m or N); at most `static`.
    pub coulomb: Q<JointForce>,
    /// Stribeck velocity v_s.
    pub stribeck: Q<JointVelocity>,
    /// Velocity v_d of the micro-damping shaping h(v) = exp(−(v/v_d)²). Omit for h ≡ 1.
    #[serde(default)]
    pub micro_damping_velocity: Option<Q<JointVelocity>>,
}

/// Coulomb + viscous parameters.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoulombViscous {
    /// Coulomb friction (N·m or N).
    pub coulomb: Q<JointForce>,
    /// Viscous coefficient (N·m·s/rad or N·s/m).
    pub viscous: Q<JointDamping>,
    /// Smoothing velocity ε of tanh(q̇/ε). Default 0.01 (rad/s or m/s); at a
    /// cylinder, 0.01 rad/s of the joint through J_h at mid-range.
    #[serde(default)]
    pub smoothing_velocity: Option<Q<JointVelocity>>,
}

/// Sensors of the rig.
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Encoder noise standard deviation. Default 0 (the paper: 1e-4 rad).
    #[serde(default)]
    pub encoder_noise: Option<Q<JointPosition>>,
    /// Encoder quantization step. Default: none.
    #[serde(default)]
    pub encoder_resolution: Option<Q<JointPosition>>,
    /// Pressure sensor noise standard deviation. Default 0.
    #[serde(default)]
    pub pressure_noise: Option<Q<Pressure>>,
}

/// Parameter bounds and plant deviations.
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Per joint: bounds of the adapted parameters and disturbance bounds.
    #[serde(default)]
    pub joints: NamedMap<JointBounds>,
    /// How the simulated plant differs from the nominal model.
    #[serde(default)]
    pub plant: PlantDeviation,
}

/// A parameter box `[min, max]` with an optional nominal value (otherwise the
/// model's value).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, bound(deserialize = "K: QuantityKind"))]
#[schemars(bound = "K: QuantityKind + JsonSchema")]
pub struct Bound<K> {
    /// Lower bound.
    pub min: Q<K>,
    /// Nominal (initial) estimate. Default: the value in the model (friction, hydraulics), or 0.
    #[serde(default)]
    pub nominal: Option<Q<K>>,
    /// Upper bound.
    pub max: Q<K>,
}

/// Bounds for one joint's estimators (DESIGN §6.6) and robust design.
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct JointBounds {
    /// LuGre σ0.
    #[serde(default)]
    pub sigma0: Option<Bound<BristleStiffness>>,
    /// LuGre σ1.
    #[serde(default)]
    pub sigma1: Option<Bound<JointDamping>>,
    /// LuGre σ2.
    #[serde(default)]
    pub sigma2: Option<Bound<JointDamping>>,
    /// Coulomb coefficient (C2).
    #[serde(default)]
    pub coulomb: Option<Bound<JointForce>>,
    /// Viscous coefficient (C2).
    #[serde(default)]
    pub viscous: Option<Bound<JointDamping>>,
    /// Nominal lumped joint disturbance D_Fn (θ4).
    #[serde(default)]
    pub disturbance: Option<Bound<JointForce>>,
    /// Effective bulk modulus seen by the head chamber.
    #[serde(default)]
    pub bulk_modulus_head: Option<Bound<Pressure>>,
    /// Effective bulk modulus seen by the rod chamber.
    #[serde(default)]
    pub bulk_modulus_rod: Option<Bound<Pressure>>,
    /// Nominal head-chamber flow disturbance D_Qin.
    #[serde(default)]
    pub flow_disturbance_head: Option<Bound<Flow>>,
    /// Nominal rod-chamber flow disturbance D_Qon.
    #[serde(default)]
    pub flow_disturbance_rod: Option<Bound<Flow>>,
    /// Bound δ on the time-varying joint disturbance |D_F − D_Fn|.
    #[serde(default)]
    pub delta_force: Option<Q<JointForce>>,
    /// Bound on the time-varying flow disturbances |D_Q − D_Qn|.
    #[serde(default)]
    pub delta_flow: Option<Q<Flow>>,
}

/// True plant values that differ from the nominal model (simulation only).
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct PlantDeviation {
    /// A payload carried by one link that the nominal model does not know.
    #[serde(default)]
    pub payload: Option<Payload>,
    /// True bulk modulus = nominal × this. Default 1.
    #[serde(default)]
    pub bulk_modulus_scale: Option<Q<Ratio>>,
    /// True friction parameters = nominal × this. Default 1.
    #[serde(default)]
    pub friction_scale: Option<Q<Ratio>>,
    /// True link masses and inertias = nominal × this. Default 1.
    #[serde(default)]
    pub mass_scale: Option<Q<Ratio>>,
    /// Extra internal leakage added to every cylinder.
    #[serde(default)]
    pub extra_leakage: Option<Q<Leakage>>,
    /// Constant external joint disturbance per joint (N·m or N).
    #[serde(default)]
    pub disturbance: NamedMap<Q<JointForce>>,
}

/// An unmodelled payload.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// The joint whose link carries it.
    pub joint: Located<String>,
    /// Payload mass.
    pub mass: Q<Mass>,
    /// Payload position in that link's frame.
    pub com: [Q<Length>; 3],
}

/// Controller variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Adaptive robust control with LuGre friction compensation (the paper's C1).
    C1Lugre,
    /// Same law with Coulomb + viscous friction (the paper's C2).
    C2CoulombViscous,
    /// Conventional single 4-way valve per cylinder, same force design (baseline).
    CoupledValve,
    /// Joint PID with flow feed-forward (baseline).
    Pid,
}

/// Controller selection and tuning.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// The controller to generate by default.
    pub variant: Located<Variant>,
    /// Gains for every joint, each replacing the designed one (DESIGN §6.8:
    /// every gain left out comes from the rule `hydrac check` prints, so a
    /// spec may give none).
    #[serde(default)]
    pub gains: GainOverrides,
    /// Per-joint changes of individual gains, keyed by joint name.
    #[serde(default)]
    pub joint_gains: NamedMap<GainOverrides>,
    /// Offside pressure set-point p_c (between tank and supply). `compare`
    /// scores the offside chamber as regulated within ±20 % of p_c (at
    /// least ±0.1 MPa) from 1 s on.
    pub offside_pressure: Q<Pressure>,
    /// Working-mode hysteresis ΔF on the desired load force. Default: 30 %
    /// of the smallest `F0 = (A_i − A_o)·p_c` of the cylinders.
    #[serde(default)]
    pub mode_hysteresis: Option<Q<Force>>,
    /// Minimum time between working-mode switches. Default 0.05 s.
    #[serde(default)]
    pub mode_dwell: Option<Q<Time>>,
    /// Smallest pressure drop used in the flow-to-spool inversion (Δp_min). Default 0.5 MPa.
    #[serde(default)]
    pub min_pressure_drop: Option<Q<Pressure>>,
    /// Velocity estimator (the rig measures positions only). Default: a
    /// tenth of the control rate, damping 0.9.
    #[serde(default)]
    pub velocity_estimator: Option<VelocityEstimator>,
    /// Indirect parameter adaptation.
    #[serde(default)]
    pub adaptation: Option<Adaptation>,
}

/// Gains of the control law (DESIGN §6), SI units; each one given replaces
/// the designed value (`controller.gains`: for every joint;
/// `controller.joint_gains.<joint>`: for one joint, over `controller.gains`).
#[derive(Debug, Clone, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct GainOverrides {
    /// K1, position error to velocity reference (1/s).
    #[serde(default)]
    pub k1: Option<Q<Rate>>,
    /// K2, velocity-error feedback (N·m·s/rad).
    #[serde(default)]
    pub k2: Option<Q<JointDamping>>,
    /// K2s, robust feedback gain (N·m·s/rad); should exceed h²/(4η).
    #[serde(default)]
    pub k2s: Option<Q<JointDamping>>,
    /// k_F, force-tracking rate (1/s).
    #[serde(default)]
    pub k_force: Option<Q<Rate>>,
    /// k_p, offside-pressure rate (1/s).
    #[serde(default)]
    pub k_pressure: Option<Q<Rate>>,
    /// γ1, LuGre observer 1 gain.
    #[serde(default)]
    pub gamma1: Option<Q<Gain>>,
    /// γ2, LuGre observer 2 gain.
    #[serde(default)]
    pub gamma2: Option<Q<Gain>>,
    /// γ_F, fast joint-disturbance compensation gain.
    #[serde(default)]
    pub gamma_force: Option<Q<Gain>>,
    /// γ_p, offside-pressure disturbance gain.
    #[serde(default)]
    pub gamma_pressure: Option<Q<Gain>>,
    /// γ_m, working-side force disturbance gain.
    #[serde(default)]
    pub gamma_mismatch: Option<Q<Gain>>,
    /// w1/w2, weight ratio of the e2–e_F coupling term (N/m).
    #[serde(default)]
    pub coupling_weight: Option<Q<Gain>>,
    /// K_I, integral of the position error in the velocity reference
    /// (1/s², `q̇_r = q̇_d − K1·e1 − K_I·∫e1`). Default `K1²/4`; 0 gives the
    /// paper's surface.
    #[serde(default)]
    pub k_integral: Option<Q<Gain>>,
}

/// Second-order velocity estimator (tracking differentiator) on the encoder.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityEstimator {
    /// Estimator bandwidth; well below the control rate's Nyquist frequency.
    pub bandwidth: Q<Frequency>,
    /// Damping ratio. Default 0.9.
    #[serde(default)]
    pub damping: Option<Q<Ratio>>,
}

/// Parameters that can be adapted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AdaptedParameter {
    /// LuGre σ0.
    Sigma0,
    /// LuGre σ1.
    Sigma1,
    /// LuGre σ2.
    Sigma2,
    /// Coulomb coefficient (C2).
    Coulomb,
    /// Viscous coefficient (C2).
    Viscous,
    /// Nominal joint disturbance D_Fn.
    Disturbance,
    /// Head-chamber bulk modulus (as 1/β).
    BulkModulusHead,
    /// Rod-chamber bulk modulus (as 1/β).
    BulkModulusRod,
    /// Head-chamber flow disturbance D_Qin.
    FlowDisturbanceHead,
    /// Rod-chamber flow disturbance D_Qon.
    FlowDisturbanceRod,
}

impl AdaptedParameter {
    /// The spec key of the parameter (as in `uncertainty.joints.<joint>`).
    pub fn key(self) -> &'static str {
        match self {
            AdaptedParameter::Sigma0 => "sigma0",
            AdaptedParameter::Sigma1 => "sigma1",
            AdaptedParameter::Sigma2 => "sigma2",
            AdaptedParameter::Coulomb => "coulomb",
            AdaptedParameter::Viscous => "viscous",
            AdaptedParameter::Disturbance => "disturbance",
            AdaptedParameter::BulkModulusHead => "bulk_modulus_head",
            AdaptedParameter::BulkModulusRod => "bulk_modulus_rod",
            AdaptedParameter::FlowDisturbanceHead => "flow_disturbance_head",
            AdaptedParameter::FlowDisturbanceRod => "flow_disturbance_rod",
        }
    }
}

/// Indirect adaptation settings (DESIGN §6.6).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Adaptation {
    /// Which parameters adapt; each needs bounds in `uncertainty.joints`.
    pub parameters: Vec<Located<AdaptedParameter>>,
    /// Initial covariance Γ0 (scalar × identity, in normalized parameter units).
    pub initial_covariance: Q<Gain>,
    /// Forgetting factor λ in (0, 1].
    pub forgetting: Q<Ratio>,
    /// Covariance bound ρ_M; adaptation freezes above it.
    pub covariance_bound: Q<Gain>,
    /// Regressor filter bandwidth ω_f of H_f(s) = ω_f²/(s+ω_f)².
    pub regressor_filter: Q<Frequency>,
}

/// One experiment: trajectories for the joints, run for `duration`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Run length.
    pub duration: Q<Time>,
    /// Noise seed. Default 1.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Trajectory per joint name; joints not listed hold mid-range.
    pub joints: NamedMap<Trajectory>,
}

/// A joint trajectory with analytic derivatives.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Trajectory {
    /// Hold a position.
    Hold(Hold),
    /// Back and forth between `from` and `to` with smooth velocity limits.
    PointToPoint(PointToPoint),
    /// `center + amplitude·sin(omega·t + phase)` with a smooth ramp-in.
    Sine(Sine),
    /// A sequence of moves, dwells and sines from a start position.
    Segments(Segments),
    /// Samples from a CSV file, interpolated smoothly.
    Csv(CsvTrajectory),
}

/// Hold a position.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hold {
    /// The position held.
    pub position: Q<JointPosition>,
}

/// Point-to-point motion.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointToPoint {
    /// Start position.
    pub from: Q<JointPosition>,
    /// Target position.
    pub to: Q<JointPosition>,
    /// Peak velocity.
    pub v_max: Q<JointVelocity>,
    /// Peak acceleration.
    pub a_max: Q<JointAcceleration>,
    /// Rest at each end. Default 1 s.
    #[serde(default)]
    pub dwell: Option<Q<Time>>,
}

/// Sine motion.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// Mid position.
    pub center: Q<JointPosition>,
    /// Amplitude.
    pub amplitude: Q<JointPosition>,
    /// Angular frequency ω (rad/s).
    pub omega: Q<AngularFrequency>,
    /// Phase. Default 0.
    #[serde(default)]
    pub phase: Option<Q<Angle>>,
    /// Duration of the smooth amplitude ramp-in. Default 2 s.
    #[serde(default)]
    pub ramp_in: Option<Q<Time>>,
}

/// Multi-segment motion.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Segments {
    /// Start position.
    pub start: Q<JointPosition>,
    /// The segments, in order.
    pub steps: Vec<Located<Segment>>,
}

/// One segment.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// Move to a position under velocity/acceleration limits.
    Move(Move),
    /// Rest for a time.
    Dwell(Q<Time>),
}

/// A limited move.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Move {
    /// Target position.
    pub to: Q<JointPosition>,
    /// Peak velocity.
    pub v_max: Q<JointVelocity>,
    /// Peak acceleration.
    pub a_max: Q<JointAcceleration>,
}

/// A trajectory sampled in a CSV file.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CsvTrajectory {
    /// Path relative to the spec file.
    pub file: Located<String>,
    /// Column holding time in s. Default `t`.
    #[serde(default)]
    pub time_column: Option<String>,
    /// Column holding the position (SI).
    pub column: Located<String>,
}

/// The rig: CAN bus, frame map, limits and fault reaction.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Rig {
    /// SocketCAN interface, e.g. `can0`.
    pub interface: Located<String>,
    /// A sensor frame older than this puts the rig in the safe state.
    pub sensor_timeout: Q<Time>,
    /// Safety limits.
    pub limits: RigLimits,
    /// What the safe state does. Default `close_valves`.
    #[serde(default)]
    pub fault_reaction: Option<Located<FaultReaction>>,
    /// Frames and signals written out here. Give `frames` or `dbc`.
    #[serde(default)]
    pub frames: Option<Vec<Frame>>,
    /// Frames and signals from a DBC file with bindings.
    #[serde(default)]
    pub dbc: Option<DbcMap>,
}

/// Safety limits of the rig.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RigLimits {
    /// Highest plausible chamber pressure.
    pub max_pressure: Q<Pressure>,
    /// Margin inside the joint limits at which the rig stops.
    #[serde(default)]
    pub joint_margin: Option<Q<JointPosition>>,
}

/// The safe-state reaction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FaultReaction {
    /// Close both valves of every cylinder (the load is held).
    CloseValves,
    /// Close the valves and send the pump-unload frame.
    CloseValvesAndUnload,
}

/// Direction of a frame as seen by the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Sent by the rig (sensors).
    Rx,
    /// Sent by the controller (valve commands).
    Tx,
}

/// A CAN frame.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Frame name.
    pub name: Located<String>,
    /// Identifier (11-bit unless `extended`).
    pub id: Located<u32>,
    /// 29-bit identifier. Default false.
    #[serde(default)]
    pub extended: bool,
    /// Data length code (0..=8). Default 8.
    #[serde(default)]
    pub dlc: Option<Located<u8>>,
    /// `rx` (sensors, from the rig) or `tx` (commands, to the rig).
    pub direction: Direction,
    /// Signals in the frame.
    pub signals: Vec<Signal>,
}

/// Byte order of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ByteOrder {
    /// Intel.
    LittleEndian,
    /// Motorola (DBC start bit convention).
    BigEndian,
}

/// A signal in a frame, bound to a controller quantity.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    /// What it carries: `<joint>.position`, `<joint>.head_pressure`,
    /// `<joint>.rod_pressure`, `<joint>.head_valve`, `<joint>.rod_valve`,
    /// `operator.stop`, `rig.heartbeat`, or `rig.sample_counter`: in a sensor
    /// frame, the rolling index of the sample it carries, +1 per control
    /// period at the sensor and wrapped at the signal's width (as a J1939
    /// message counter or a CANopen SYNC counter; unsigned, scale 1, offset
    /// 0, 2–32 bits, one per frame). With it the driver counts the sensor
    /// periods between two samples from the counter instead of its own
    /// clock, and a frame whose counter did not advance is not fresh.
    pub binds: Located<String>,
    /// Start bit (DBC convention).
    pub start_bit: Located<u16>,
    /// Length in bits (1..=64).
    pub length: Located<u16>,
    /// Signed two's complement. Default false.
    #[serde(default)]
    pub signed: bool,
    /// Default `little_endian`.
    #[serde(default)]
    pub byte_order: Option<ByteOrder>,
    /// Physical = raw·scale + offset (SI units of the bound quantity). Default 1.
    #[serde(default)]
    pub scale: Option<f64>,
    /// Default 0.
    #[serde(default)]
    pub offset: Option<f64>,
}

/// A DBC file with bindings from controller quantities to `Message.Signal`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DbcMap {
    /// Path relative to the spec file.
    pub file: Located<String>,
    /// Quantity (as in `Signal.binds`) → `Message.Signal` in the DBC.
    pub bindings: NamedMap<Located<String>>,
}

/// A YAML mapping from names to values that keeps key locations and order.
#[derive(Debug, Clone)]
pub struct NamedMap<T>(pub Vec<(Located<String>, T)>);

impl<T> Default for NamedMap<T> {
    fn default() -> Self {
        NamedMap(Vec::new())
    }
}

impl<T> NamedMap<T> {
    /// Looks a value up by name.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(k, _)| k.value == name).map(|(_, v)| v)
    }
    /// Iterates entries in file order.
    pub fn iter(&self) -> impl Iterator<Item = (&Located<String>, &T)> {
        self.0.iter().map(|(k, v)| (k, v))
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for NamedMap<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = NamedMap<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping from names to entries")
            }
            fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
                Ok(NamedMap(Vec::new()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(key) = map.next_key::<Located<String>>()? {
                    out.push((key, map.next_value()?));
                }
                Ok(NamedMap(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

impl<T: JsonSchema> JsonSchema for NamedMap<T> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("Map_of_{}", T::schema_name()).into()
    }
    fn inline_schema() -> bool {
        true
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let value = generator.subschema_for::<T>();
        json_schema!({ "type": "object", "additionalProperties": value })
    }
}

/// The JSON Schema (draft 2020-12) of the language, built once per process.
pub fn json_schema() -> &'static serde_json::Value {
    static SCHEMA: std::sync::OnceLock<serde_json::Value> = std::sync::OnceLock::new();
    SCHEMA.get_or_init(|| serde_json::to_value(schemars::schema_for!(Spec)).unwrap_or_default())
}

/// The JSON Schema of a [`DynamicsSpec`], built once per process.
pub fn dynamics_json_schema() -> &'static serde_json::Value {
    static SCHEMA: std::sync::OnceLock<serde_json::Value> = std::sync::OnceLock::new();
    SCHEMA.get_or_init(|| {
        serde_json::to_value(schemars::schema_for!(DynamicsSpec)).unwrap_or_default()
    })
}
