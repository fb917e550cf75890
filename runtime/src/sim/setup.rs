//! The simulated rig of one experiment: options, sensors, the true plant and its start ([`SimSetup`]).

use std::path::Path;

use hydrac_core::dynamics::gravity;
use hydrac_core::hydraulics::Supply;
use hydrac_core::plant::{PlantParams, PlantState, exact_plant_fingerprint};
use hydrac_core::{Model, Reference};
use hydrac_spec::Checked;
use hydrac_spec::model::{FromSpecError, model_with_capacity};

use crate::metrics::MetricsConfig;
use crate::trajectory::{Experiment, TrajectoryError};
use crate::true_plant::{true_disturbance, true_mass_scale, true_model_from, true_payload_mass};

use super::PlantCatalog;

/// Integration steps per control period by default (600 Hz at a 300 Hz
/// control rate).
pub const DEFAULT_SUBSTEPS: u32 = 2;

/// `γ = 1 − 1/√2` of ROS2 (see the [module docs](crate::sim)).
pub const ROS2_GAMMA: f64 = 1.0 - core::f64::consts::FRAC_1_SQRT_2;

/// Half-width of the band around `p_c` that counts as regulated, as a
/// fraction of `p_c` (at least [`OFFSIDE_BAND_MIN`]).
pub const OFFSIDE_BAND_FRACTION: f64 = 0.2;
/// Smallest offside band half-width, Pa.
pub const OFFSIDE_BAND_MIN: f64 = 0.1e6;
/// Offside pressures are scored from this time on (start-up transient), s.
pub const OFFSIDE_START: f64 = 1.0;
/// Margin of the ideal load-sensing pump the load-sensing energy is scored
/// against, when the spec's supply is a constant pressure, Pa.
pub const DEFAULT_LS_MARGIN: f64 = 1.5e6;

/// A state is declared diverged when a pressure exceeds this, Pa.
pub const PRESSURE_DIVERGED: f64 = 1e9;
/// ... or a joint speed exceeds this, rad/s or m/s.
pub const SPEED_DIVERGED: f64 = 1e3;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Linearly implicit Rosenbrock–W ROS2 with exact spools (the default).
    Ros2 {
        /// The method's γ; [`ROS2_GAMMA`] by default.
        gamma: f64,
    },
    /// Explicit classical RK4 over the whole state (a reference; needs small
    /// steps on stiff specs).
    Rk4,
}

impl Default for Method {
    fn default() -> Self {
        Method::Ros2 { gamma: ROS2_GAMMA }
    }
}

/// Options of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Integration steps per control period (≥ 1).
    pub substeps: u32,
    /// Integration method.
    pub method: Method,
    /// Noise seed; `None` takes the experiment's.
    pub seed: Option<u64>,
    /// Run length, s; `None` takes the experiment's duration.
    pub duration: Option<f64>,
    /// Sensor noise on (false: the controller sees the true state, still
    /// quantized).
    pub noise: bool,
    /// Sensor-to-valve latency, s; `None` takes the spec's
    /// (`control.latency`, default one control period).
    pub latency: Option<f64>,
    /// Generated plants to run in place of the direct one, where one was
    /// traced for the setup's plant ([`SimSetup::plant_fingerprint`]).
    pub plants: PlantCatalog,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            substeps: DEFAULT_SUBSTEPS,
            method: Method::default(),
            seed: None,
            duration: None,
            noise: true,
            latency: None,
            plants: PlantCatalog::DIRECT,
        }
    }
}

/// The rig's sensors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorModel {
    /// Encoder noise standard deviation, rad or m.
    pub encoder_noise: f64,
    /// Encoder quantization step, rad or m (0: none).
    pub encoder_resolution: f64,
    /// Pressure sensor noise standard deviation, Pa.
    pub pressure_noise: f64,
}

/// Why a simulation could not be set up.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupError {
    /// The spec does not fit the model capacity.
    Model(FromSpecError),
    /// The experiment is unknown or its trajectories do not build.
    Experiment(TrajectoryError),
    /// The spec whose plant was asked for has other joints.
    PlantMismatch {
        /// The plant spec's name.
        plant: String,
        /// What differs.
        reason: String,
    },
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupError::Model(e) => write!(f, "{e}"),
            SetupError::Experiment(e) => write!(f, "{e}"),
            SetupError::PlantMismatch { plant, reason } => write!(
                f,
                "the plant of `{plant}` cannot stand in for this spec's: {reason} (a plant spec must have the same joints, in the same order)"
            ),
        }
    }
}

impl std::error::Error for SetupError {}

/// Everything a run needs besides the controller and the options.
#[derive(Debug, Clone)]
pub struct SimSetup<const N: usize> {
    /// The spec's name.
    pub spec_name: String,
    /// The nominal model (what the controller is built from).
    pub nominal: Model<N>,
    /// The true plant (nominal + `uncertainty.plant`).
    pub plant: Model<N>,
    /// The true constant joint disturbance per model joint.
    pub disturbance: [f64; N],
    /// The true plant's link mass scale (`uncertainty.plant.mass_scale`),
    /// already folded into [`plant`](Self::plant): a generated plant's
    /// `PlantParams::mass_scale`.
    pub mass_scale: f64,
    /// The true plant's payload mass, kg (0 without one), already in
    /// [`plant`](Self::plant): a generated plant's `PlantParams::payload_mass`.
    pub payload_mass: f64,
    /// The [`exact_plant_fingerprint`] of the plant's nominal model and
    /// structure: the generated plant that may stand in for
    /// [`plant`](Self::plant). Whoever replaces `plant` by a model of other
    /// joints, links or payload site must update it ([`Self::on_plant_of`]
    /// does); drawn parameters (β, friction, leakage) need not.
    pub plant_fingerprint: Option<u64>,
    /// The experiment: one trajectory per actuated (tracked) joint.
    pub experiment: Experiment,
    /// Model joint index of each tracked joint, in the experiment's order.
    pub tracked: Vec<usize>,
    /// True for tracked joints that are prismatic.
    pub prismatic: Vec<bool>,
    /// Control rate, Hz.
    pub control_rate: f64,
    /// Sensor-to-valve latency, s (the spec's `control.latency`).
    pub latency: f64,
    /// Sensors.
    pub sensors: SensorModel,
    /// How pressure regulation and load sensing are scored.
    pub metrics: MetricsConfig,
}

impl<const N: usize> SimSetup<N> {
    /// The setup of experiment `name` of a checked spec (CSV trajectories are
    /// read relative to `spec_dir`).
    pub fn from_checked(
        checked: &Checked,
        name: &str,
        spec_dir: &Path,
    ) -> Result<Self, SetupError> {
        let nominal = model_with_capacity::<N>(checked).map_err(SetupError::Model)?;
        Self::with_nominal(checked, &nominal, name, spec_dir)
    }

    /// [`from_checked`](Self::from_checked) with the spec's nominal model
    /// already built (a study builds it once for all its experiments).
    pub fn with_nominal(
        checked: &Checked,
        nominal: &Model<N>,
        name: &str,
        spec_dir: &Path,
    ) -> Result<Self, SetupError> {
        let nominal = nominal.clone();
        let plant = true_model_from(&nominal, checked);
        let experiment =
            Experiment::from_checked(checked, name, spec_dir).map_err(SetupError::Experiment)?;
        let tracked = experiment.joint_slots(checked);
        let prismatic = tracked
            .iter()
            .map(|&i| checked.joints[i].kind.value == hydrac_spec::schema::JointKind::Prismatic)
            .collect();
        let s = &checked.spec.sensors;
        let sensors = SensorModel {
            encoder_noise: s.encoder_noise.map_or(0.0, |v| v.si),
            encoder_resolution: s.encoder_resolution.map_or(0.0, |v| v.si),
            pressure_noise: s.pressure_noise.map_or(0.0, |v| v.si),
        };
        let p_c = checked.spec.controller.offside_pressure.si;
        let (margin, max) = match nominal.hydraulics.supply {
            Supply::LoadSensing {
                margin,
                max_pressure,
            } => (margin, max_pressure),
            Supply::ConstantPressure(p) => (DEFAULT_LS_MARGIN, p),
        };
        let mut metrics = MetricsConfig::uniform(
            tracked.len(),
            p_c,
            (OFFSIDE_BAND_FRACTION * p_c).max(OFFSIDE_BAND_MIN),
            OFFSIDE_START,
            margin,
        );
        metrics.load_sensing_max = max;
        let plant_fingerprint = exact_plant_fingerprint(
            &nominal,
            &hydrac_spec::controller_params::plant_structure(checked),
        );
        Ok(SimSetup {
            spec_name: checked.spec.name.value.clone(),
            nominal,
            plant,
            disturbance: true_disturbance::<N>(checked),
            mass_scale: true_mass_scale(checked),
            payload_mass: true_payload_mass(checked),
            plant_fingerprint,
            experiment,
            tracked,
            prismatic,
            control_rate: checked.spec.control.rate.si,
            latency: hydrac_spec::controller_params::latency(checked),
            sensors,
            metrics,
        })
    }

    /// Simulate the true plant of another spec (its model with its
    /// `uncertainty.plant` deviations and disturbances) under this setup's
    /// controllers and experiment: a model-mismatch study, e.g. controllers
    /// designed with joint-space friction on a plant with cylinder friction.
    /// The two specs must have the same joints in the same order.
    pub fn on_plant_of(&mut self, plant: &Checked, own: &Checked) -> Result<(), SetupError> {
        let names = |c: &Checked| {
            c.joints
                .iter()
                .map(|j| j.name.value.clone())
                .collect::<Vec<_>>()
        };
        let (theirs, ours) = (names(plant), names(own));
        if theirs != ours {
            return Err(SetupError::PlantMismatch {
                plant: plant.spec.name.value.clone(),
                reason: format!(
                    "its joints are [{}], this spec's [{}]",
                    theirs.join(", "),
                    ours.join(", ")
                ),
            });
        }
        let nominal = model_with_capacity::<N>(plant).map_err(SetupError::Model)?;
        self.plant = true_model_from(&nominal, plant);
        self.disturbance = true_disturbance::<N>(plant);
        self.mass_scale = true_mass_scale(plant);
        self.payload_mass = true_payload_mass(plant);
        self.plant_fingerprint = exact_plant_fingerprint(
            &nominal,
            &hydrac_spec::controller_params::plant_structure(plant),
        );
        Ok(())
    }

    /// The parameters a generated plant takes for [`plant`](Self::plant):
    /// its β, leakages and friction coefficients, the true mass scale and
    /// payload mass.
    pub fn plant_params(&self) -> PlantParams<f64, N> {
        PlantParams {
            mass_scale: self.mass_scale,
            payload_mass: self.payload_mass,
            ..PlantParams::of(&self.plant)
        }
    }

    /// Names of the tracked joints.
    pub fn joint_names(&self) -> Vec<&str> {
        self.experiment.joint_names()
    }

    /// The reference at time `t` for all `N` joints: tracked joints follow
    /// their trajectory, the others hold `hold`.
    pub fn reference(&self, t: f64, hold: &[f64; N]) -> Reference<N> {
        let mut r = Reference::hold(*hold);
        for (plan, &i) in self.experiment.joints.iter().zip(&self.tracked) {
            let [q, qd, qdd, qddd] = plan.trajectory.eval(t);
            r.q[i] = q;
            r.qd[i] = qd;
            r.qdd[i] = qdd;
            r.qddd[i] = qddd;
        }
        r
    }

    /// The initial plant state: at rest at the reference's start (passive
    /// joints mid-range), bristles relaxed, valves closed, and chamber
    /// pressures that hold the static load with the offside chamber at `p_c`
    /// (see [`holding_pressures`]).
    pub fn initial_state(&self) -> PlantState<f64, N> {
        let mut x = PlantState::zero();
        x.q = self.plant.mid_range();
        let r = self.reference(0.0, &x.q);
        x.q = r.q;
        let p_c = self
            .metrics
            .offside_setpoint
            .first()
            .copied()
            .unwrap_or(0.0);
        let (ph, pr) = holding_pressures(&self.plant, &x.q, &self.disturbance, p_c);
        x.p_head = ph;
        x.p_rod = pr;
        x
    }
}

/// Chamber pressures that hold `model` at rest at `q` against gravity and
/// the joint disturbance `d`: per cylinder the force `F = (G(q) − d)/J_h`,
/// with the offside chamber at `p_c` — the rod side when `F ≥ (A_i − A_o)·p_c`,
/// else the head side — and the working side solving `A_i·P_i − A_o·P_o = F`;
/// both clamped to `[0, max supply]`.
pub fn holding_pressures<const N: usize>(
    model: &Model<N>,
    q: &[f64; N],
    d: &[f64; N],
    p_c: f64,
) -> ([f64; N], [f64; N]) {
    let g = gravity(model, q);
    let ps = model.hydraulics.supply.max_pressure();
    let (mut ph, mut pr) = ([0.0; N], [0.0; N]);
    for (i, j) in model.joints().iter().enumerate() {
        let Some(a) = &j.actuator else { continue };
        let jh = a.jacobian(q[i]);
        let f = (g[i] - d[i]) / jh;
        let (ai, ao) = (a.geometry.head_area(), a.geometry.rod_side_area());
        let (h, r) = if f >= (ai - ao) * p_c {
            ((f + ao * p_c) / ai, p_c)
        } else {
            (p_c, (ai * p_c - f) / ao)
        };
        ph[i] = h.clamp(0.0, ps);
        pr[i] = r.clamp(0.0, ps);
    }
    (ph, pr)
}
