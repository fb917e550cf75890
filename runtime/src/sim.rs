//! The plant simulator (DESIGN §5): the true plant integrated between control
//! instants, encoder and pressure sensors with seeded noise, the controller
//! sampled with a zero-order hold at the control rate, metrics and an
//! observer hook for logs, figures and progress.
//!
//! # Integrator
//!
//! The plant ([`plant_derivative`], one call = the whole §5 model) is stiff:
//! near the laminar region of an open metering edge the chamber pressure has
//! an eigenvalue `β/V·∂Q/∂p` of 1e4–4e4 1/s, while the hydraulic modes
//! (5–75 Hz) are lightly damped and must keep their damping. The default
//! method, [`Method::Ros2`], is the two-stage linearly implicit
//! Rosenbrock–W method ROS2 (Verwer, Spee, Blom, Hundsdorfer 1999):
//!
//! ```text
//! W·k1 = f(y_n),  W·k2 = f(y_n + h·k1) − 2·k1,  y_{n+1} = y_n + h·(3/2·k1 + 1/2·k2),
//! W = I − γ·h·J
//! ```
//!
//! It is second order for *any* matrix `J` (a W-method), so `J` only has to
//! be good enough for stability; with the exact Jacobian it is A- and
//! L-stable. `γ = 1 − 1/√2` (the smaller root of the order condition) is
//! used: its numerical damping of an undamped oscillation is only
//! `1 − |R(iωh)|² ≈ 0.0074·(ωh)⁴` per step, against `8.5·(ωh)⁴` for the
//! usual `γ = 1 + 1/√2`, so hydraulic modes keep their physical damping.
//!
//! `J` is structured: per joint the chamber-pressure block (∂Ṗ/∂P from the
//! orifice slopes, evaluated with `Dual` on the core valve equations at every
//! step, plus leakage), the pressure–velocity coupling `∓β/V·A·J_h`, the
//! force of the pressures on the joint, the LuGre terms `∂T_f/∂(z, q̇)` and
//! `∂ż/∂(z, q̇)`, and the mass matrix `M(q)`. Position derivatives and the
//! load-sensing coupling are left out. The mass matrix, `J_h`, the volumes
//! and the friction slopes are frozen over a control period (allowed: any
//! `J` keeps the order). The linear system is solved by eliminating the
//! per-joint pressures and bristle states, leaving `(M + γh·D)·k_v = rhs`
//! with a diagonal `D ≥ 0` from the hydraulic stiffness and friction —
//! one small LDLᵀ solve per stage.
//!
//! The spools are linear with an input held constant over the control
//! period, so they are propagated *exactly*: `[x_v − u, ẋ_v]` is multiplied
//! by `exp(A·h)` (computed once per step size). Two `plant_derivative` calls
//! per step in all. [`Method::Rk4`] (classical RK4 over the whole state) is
//! kept as an independent reference for tests.
//!
//! The step is the control period divided into [`SimOptions::substeps`]
//! (default [`DEFAULT_SUBSTEPS`]); steps always end on control instants, so
//! the input is smooth within every step. `runtime/tests/sim_convergence.rs`
//! shows that halving the step changes e_max and ITAE by far less than 1 %.
//!
//! # State limits
//!
//! After every step: spools are clamped to `|x_v| ≤ 1` (and stopped there),
//! pressures to `P ≥ 0`; `V ≥ V_min` is applied inside the derivative.
//! **End stops are a velocity reset** (an inelastic stop): when a piston
//! leaves `[0, stroke]` its joint is moved back onto the stop (Newton on
//! `y(q)`) and a joint velocity that drives it further in is set to zero;
//! the chamber pressures keep acting, so the stop carries the force. A
//! passive joint stops the same way at its joint limits. Contacts are counted
//! ([`RunReport::end_stop_contacts`]).
//!
//! # Sensors and hold
//!
//! At every control instant `t_k = k/rate` the controller gets the true
//! positions plus Gaussian noise (`sensors.encoder_noise`), rounded to
//! `sensors.encoder_resolution` when given, and the true pressures plus
//! noise (`sensors.pressure_noise`). Normals come from one ChaCha8 stream
//! seeded by the experiment's `seed` (or [`SimOptions::seed`]), drawn in a
//! fixed order (per joint: q, p_head, p_rod) whether or not a noise is zero,
//! so a seed gives the same run everywhere.
//!
//! # Latency
//!
//! A command computed from the samples at `t_k` reaches the valves at
//! `t_k + L`, with `L` the spec's `control.latency` (default one control
//! period, as on a CAN rig and in the rig emulator; [`SimOptions::latency`]
//! overrides it, `0` is the ideal timing). With `L = m·T + f·T`
//! (`0 ≤ f < 1`) the valves see `u_{k−m−1}` over `[t_k, t_k + f·T)` and
//! `u_{k−m}` over `[t_k + f·T, t_{k+1})`; a fractional latency splits the
//! period's integration at the switch, so no step straddles it. Before
//! the first command arrives the valves are closed. Each command is then
//! held until the next one arrives (zero-order hold).
//!
//! # Metrics
//!
//! Tracking and offside-pressure metrics are recorded at the control instants
//! from the *true* (noise-free) plant; energies (supply, load sensing,
//! throttling, mechanical work) at every integration step, so fast flows are
//! integrated with the state, not sampled at the control rate.

use std::io;
use std::path::Path;

use hydrac_core::dynamics::{JointMatrix, gravity, mass_matrix};
use hydrac_core::hydraulics::{Supply, inlet_demand};
use hydrac_core::mounting::sweep;
use hydrac_core::plant::{PlantInput, PlantSignals, PlantState, plant_derivative};
use hydrac_core::scalar::{Dual, derivative};
use hydrac_core::{Command, Controller, Measurement, Model, Reference, Telemetry};
use hydrac_spec::Checked;
use hydrac_spec::model::{FromSpecError, model_with_capacity};

use crate::metrics::{Metrics, MetricsConfig, MetricsRecorder, Sample};
use crate::noise::Gaussian;
use crate::plant::{true_disturbance, true_model};
use crate::trajectory::{Experiment, TrajectoryError};

/// Integration steps per control period by default (600 Hz at a 300 Hz
/// control rate).
pub const DEFAULT_SUBSTEPS: u32 = 2;

/// `γ = 1 − 1/√2` of ROS2 (see the [module docs](self)).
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
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupError::Model(e) => write!(f, "{e}"),
            SetupError::Experiment(e) => write!(f, "{e}"),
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
        let plant = true_model::<N>(checked).map_err(SetupError::Model)?;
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
        Ok(SimSetup {
            spec_name: checked.spec.name.value.clone(),
            nominal,
            plant,
            disturbance: true_disturbance::<N>(checked),
            experiment,
            tracked,
            prismatic,
            control_rate: checked.spec.control.rate.si,
            latency: hydrac_spec::controller_params::latency(checked),
            sensors,
            metrics,
        })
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

// ----------------------------------------------------------------- integrator

/// `exp(A·t)` of a 2×2 matrix by scaling and squaring of a Taylor series.
pub fn expm2(a: [[f64; 2]; 2], t: f64) -> [[f64; 2]; 2] {
    let mut norm = (a[0][0].abs() + a[0][1].abs()).max(a[1][0].abs() + a[1][1].abs()) * t.abs();
    let mut squarings = 0;
    let mut scale = t;
    while norm > 0.25 && squarings < 60 {
        scale *= 0.5;
        norm *= 0.5;
        squarings += 1;
    }
    let b = [
        [a[0][0] * scale, a[0][1] * scale],
        [a[1][0] * scale, a[1][1] * scale],
    ];
    let mul = |x: [[f64; 2]; 2], y: [[f64; 2]; 2]| {
        [
            [
                x[0][0] * y[0][0] + x[0][1] * y[1][0],
                x[0][0] * y[0][1] + x[0][1] * y[1][1],
            ],
            [
                x[1][0] * y[0][0] + x[1][1] * y[1][0],
                x[1][0] * y[0][1] + x[1][1] * y[1][1],
            ],
        ]
    };
    let mut sum = [[1.0, 0.0], [0.0, 1.0]];
    let mut term = sum;
    for k in 1..=16 {
        term = mul(term, b);
        let f = 1.0 / k as f64;
        term = [
            [term[0][0] * f, term[0][1] * f],
            [term[1][0] * f, term[1][1] * f],
        ];
        sum = [
            [sum[0][0] + term[0][0], sum[0][1] + term[0][1]],
            [sum[1][0] + term[1][0], sum[1][1] + term[1][1]],
        ];
    }
    for _ in 0..squarings {
        sum = mul(sum, sum);
    }
    sum
}

/// The exact one-step propagator of a spool `ẍ = ω²(u − x) − 2ζω·ẋ` with
/// `u` constant: `[x − u, ẋ] ← Φ·[x − u, ẋ]`.
fn spool_propagator(omega: f64, zeta: f64, h: f64) -> [[f64; 2]; 2] {
    expm2([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]], h)
}

/// Parts of the solver's Jacobian frozen over a control period.
#[derive(Debug, Clone, Copy)]
struct Frozen<const N: usize> {
    mass: JointMatrix<f64, N>,
    /// `∂τ/∂(P_i, P_o) = (J_h·A_i, −J_h·A_o)`.
    tau_p: [[f64; 2]; N],
    /// `∂(Ṗ_i, Ṗ_o)/∂q̇ = (−β/V_i·A_i·J_h, β/V_o·A_o·J_h)`.
    p_v: [[f64; 2]; N],
    /// `(β/V_i, β/V_o)`.
    beta_v: [[f64; 2]; N],
    /// `(∂ż/∂z, ∂ż/∂q̇, ∂T_f/∂z, ∂T_f/∂q̇)`.
    friction: [[f64; 4]; N],
}

/// Per-step factorization of `W` (see the [module docs](self)).
#[derive(Debug, Clone, Copy)]
struct Factor<const N: usize> {
    c: f64,
    /// `(I − c·A_p)⁻¹` of each pressure block.
    p_inv: [[[f64; 2]; 2]; N],
    /// `c·(I − c·A_p)⁻¹·∂Ṗ/∂q̇`.
    p1: [[f64; 2]; N],
    /// `1/(1 − c·∂ż/∂z)`.
    z_inv: [f64; N],
    /// `c·∂ż/∂q̇·z_inv`.
    z1: [f64; N],
    /// `M + c·D`, factored by [`ldlt_factor`].
    a: Ldlt<N>,
}

/// An LDLᵀ factorization of the leading `n × n` block: unit lower `l`
/// (below the diagonal) and `d`.
#[derive(Debug, Clone, Copy)]
struct Ldlt<const N: usize> {
    l: JointMatrix<f64, N>,
    d: [f64; N],
    n: usize,
}

/// Factors the symmetric leading `n × n` block of `a` (no pivoting; `a` is
/// positive definite here: a mass matrix plus a non-negative diagonal).
#[allow(clippy::needless_range_loop)] // triangular loops read best with indices
fn ldlt_factor<const N: usize>(a: &JointMatrix<f64, N>, n: usize) -> Ldlt<N> {
    let mut l = *a;
    let mut d = [0.0; N];
    for j in 0..n {
        let mut dj = l[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        d[j] = dj;
        for i in (j + 1)..n {
            let mut s = l[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / dj;
        }
    }
    Ldlt { l, d, n }
}

impl<const N: usize> Ldlt<N> {
    /// Solves `A·x = b`.
    #[allow(clippy::needless_range_loop)]
    fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let (l, n) = (&self.l, self.n);
        let mut x = [0.0; N];
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * x[k];
            }
            x[i] = s;
        }
        for i in 0..n {
            x[i] /= self.d[i];
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in (i + 1)..n {
                s -= l[k][i] * x[k];
            }
            x[i] = s;
        }
        x
    }
}

/// Every actuated joint's head and rod spool propagators over a step `h`
/// (identity for passive joints).
fn spool_propagators<const N: usize>(model: &Model<N>, h: f64) -> SpoolPropagators<N> {
    let mut head = [[[1.0, 0.0], [0.0, 1.0]]; N];
    let mut rod = head;
    for (i, j) in model.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            head[i] = spool_propagator(a.head_valve.natural_frequency, a.head_valve.damping, h);
            rod[i] = spool_propagator(a.rod_valve.natural_frequency, a.rod_valve.damping, h);
        }
    }
    (head, rod)
}

/// Head and rod spool propagators per joint.
type SpoolPropagators<const N: usize> = ([[[f64; 2]; 2]; N], [[[f64; 2]; 2]; N]);

/// Integrates the plant with a fixed step (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct Integrator<const N: usize> {
    model: Model<N>,
    disturbance: [f64; N],
    method: Method,
    h: f64,
    spool_head: [[[f64; 2]; 2]; N],
    spool_rod: [[[f64; 2]; 2]; N],
    refresh_every: u64,
    steps: u64,
    frozen: Frozen<N>,
    end_stop_contacts: u64,
    /// Per joint: the piston stays inside its stroke over the whole joint
    /// range, so the end-stop check can skip joints inside their limits.
    stroke_safe: [bool; N],
}

impl<const N: usize> Integrator<N> {
    /// An integrator of `model` under the constant joint disturbance
    /// `disturbance` with step `h`; the frozen Jacobian parts are refreshed
    /// every `refresh_every` steps (the substeps of a control period).
    pub fn new(
        model: Model<N>,
        disturbance: [f64; N],
        method: Method,
        h: f64,
        refresh_every: u32,
    ) -> Self {
        let (spool_head, spool_rod) = spool_propagators(&model, h);
        let mut stroke_safe = [false; N];
        for (i, j) in model.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                let [lo, hi] = j.limits;
                let r = sweep(&a.mounting, lo, hi, 201);
                let g = &a.geometry;
                stroke_safe[i] = lo < hi
                    && !r.jacobian_sign_changes
                    && r.min_length >= g.retracted_length
                    && r.max_length <= g.extended_length();
            }
        }
        Integrator {
            model,
            disturbance,
            method,
            h,
            spool_head,
            spool_rod,
            refresh_every: u64::from(refresh_every.max(1)),
            steps: 0,
            frozen: Frozen {
                mass: [[0.0; N]; N],
                tau_p: [[0.0; 2]; N],
                p_v: [[0.0; 2]; N],
                beta_v: [[0.0; 2]; N],
                friction: [[0.0; 4]; N],
            },
            end_stop_contacts: 0,
            stroke_safe,
        }
    }

    /// Changes the step to `h` (the spool propagators follow); a no-op when
    /// it is the current step.
    pub fn set_step(&mut self, h: f64) {
        if h == self.h {
            return;
        }
        self.h = h;
        (self.spool_head, self.spool_rod) = spool_propagators(&self.model, h);
    }

    /// The model integrated.
    pub fn model(&self) -> &Model<N> {
        &self.model
    }

    /// The step, s.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps that ended with a piston (or passive joint) on an end stop.
    pub fn end_stop_contacts(&self) -> u64 {
        self.end_stop_contacts
    }

    /// The plant input for spool commands `c` (with the true disturbance).
    pub fn input(&self, c: &Command<N>) -> PlantInput<f64, N> {
        PlantInput {
            u_head: c.u_head,
            u_rod: c.u_rod,
            disturbance: self.disturbance,
        }
    }

    /// Advances `x` by one step under input `u` (held over the step) and
    /// returns the plant signals at the state the step started from.
    pub fn step(
        &mut self,
        x: &mut PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantSignals<f64, N> {
        let sig = match self.method {
            Method::Ros2 { gamma } => {
                if self.steps.is_multiple_of(self.refresh_every) {
                    self.refresh(x);
                }
                self.step_ros2(x, u, gamma)
            }
            Method::Rk4 => self.step_rk4(x, u),
        };
        self.limit(x);
        self.steps += 1;
        sig
    }

    /// Recomputes the Jacobian parts that are frozen over a control period.
    fn refresh(&mut self, x: &PlantState<f64, N>) {
        let m = &self.model;
        let beta = m.hydraulics.bulk_modulus;
        let fr = &mut self.frozen;
        fr.mass = mass_matrix(m, &x.q);
        for (i, j) in m.joints().iter().enumerate() {
            let (v, z) = (x.qd[i], x.z[i]);
            let f = &j.friction;
            let zz = derivative(|z| f.z_rate(Dual::constant(v), z), z).1;
            let zv = derivative(|v| f.z_rate(v, Dual::constant(z)), v).1;
            let fz = derivative(|z| f.torque(Dual::constant(v), z), z).1;
            let fv = derivative(|v| f.torque(v, Dual::constant(z)), v).1;
            fr.friction[i] = [zz, zv, fz, fv];
            if let Some(a) = &j.actuator {
                let jh = a.jacobian(x.q[i]);
                let (vi, vo) = a.chamber_volumes(x.q[i]);
                let (ai, ao) = (a.geometry.head_area(), a.geometry.rod_side_area());
                fr.tau_p[i] = [jh * ai, -jh * ao];
                fr.beta_v[i] = [beta / vi, beta / vo];
                fr.p_v[i] = [-beta / vi * ai * jh, beta / vo * ao * jh];
            }
        }
    }

    /// `∂(Ṗ_i, Ṗ_o)/∂(P_i, P_o)` of joint `i`'s chambers at `x` (volumes
    /// frozen at the period start): the orifice slopes from the core valve
    /// equations on `Dual`, and leakage.
    fn pressure_jacobian(&self, x: &PlantState<f64, N>, i: usize, supply: f64) -> [[f64; 2]; 2] {
        let Some(a) = &self.model.joints()[i].actuator else {
            return [[0.0; 2]; 2];
        };
        let tank = self.model.hydraulics.tank;
        let (xh, xr) = (
            Dual::constant(x.spool_head[i]),
            Dual::constant(x.spool_rod[i]),
        );
        let (ps, pt) = (Dual::constant(supply), Dual::constant(tank));
        let dqi = derivative(|p| a.head_valve.head_flow(xh, ps, p, pt), x.p_head[i]).1;
        let dqo = derivative(|p| a.rod_valve.rod_flow(xr, ps, p, pt), x.p_rod[i]).1;
        let [bi, bo] = self.frozen.beta_v[i];
        let cl = a.leakage;
        [[bi * (dqi - cl), bi * cl], [bo * cl, bo * (-dqo - cl)]]
    }

    /// `W = I − c·J` at `x`, factored (see the [module docs](self)).
    fn factor(&self, x: &PlantState<f64, N>, supply: f64, c: f64) -> Factor<N> {
        let m = &self.model;
        let fr = &self.frozen;
        let mut a_eff = fr.mass;
        let mut w = Factor {
            c,
            p_inv: [[[0.0; 2]; 2]; N],
            p1: [[0.0; 2]; N],
            z_inv: [1.0; N],
            z1: [0.0; N],
            a: Ldlt {
                l: [[0.0; N]; N],
                d: [0.0; N],
                n: 0,
            },
        };
        for (i, j) in m.joints().iter().enumerate() {
            let [zz, zv, fz, fv] = fr.friction[i];
            w.z_inv[i] = 1.0 / (1.0 - c * zz);
            w.z1[i] = c * zv * w.z_inv[i];
            let mut d = fz * w.z1[i] + fv;
            if j.actuator.is_some() {
                let [[a11, a12], [a21, a22]] = self.pressure_jacobian(x, i, supply);
                let (b11, b12, b21, b22) = (1.0 - c * a11, -c * a12, -c * a21, 1.0 - c * a22);
                let det = b11 * b22 - b12 * b21;
                let inv = [[b22 / det, -b12 / det], [-b21 / det, b11 / det]];
                let [pv0, pv1] = fr.p_v[i];
                let p1 = [
                    c * (inv[0][0] * pv0 + inv[0][1] * pv1),
                    c * (inv[1][0] * pv0 + inv[1][1] * pv1),
                ];
                let [t0, t1] = fr.tau_p[i];
                d -= t0 * p1[0] + t1 * p1[1];
                w.p_inv[i] = inv;
                w.p1[i] = p1;
            }
            a_eff[i][i] += c * d;
        }
        w.a = ldlt_factor(&a_eff, m.dof());
        w
    }

    /// Solves `W·k = r` for the non-spool components (spool entries of the
    /// result are zero).
    fn solve(&self, w: &Factor<N>, r: &PlantState<f64, N>) -> PlantState<f64, N> {
        let m = &self.model;
        let n = m.dof();
        let fr = &self.frozen;
        let c = w.c;
        let mut p0 = [[0.0; 2]; N];
        let mut z0 = [0.0; N];
        let mut rhs = [0.0; N];
        for i in 0..n {
            let inv = &w.p_inv[i];
            p0[i] = [
                inv[0][0] * r.p_head[i] + inv[0][1] * r.p_rod[i],
                inv[1][0] * r.p_head[i] + inv[1][1] * r.p_rod[i],
            ];
            z0[i] = r.z[i] * w.z_inv[i];
            let mut s = 0.0;
            for l in 0..n {
                s += fr.mass[i][l] * r.qd[l];
            }
            let [t0, t1] = fr.tau_p[i];
            rhs[i] = s + c * (t0 * p0[i][0] + t1 * p0[i][1] - fr.friction[i][2] * z0[i]);
        }
        let kv = w.a.solve(&rhs);
        let mut k = PlantState::zero();
        for i in 0..n {
            k.qd[i] = kv[i];
            k.q[i] = r.q[i] + c * kv[i];
            k.z[i] = z0[i] + w.z1[i] * kv[i];
            k.p_head[i] = p0[i][0] + w.p1[i][0] * kv[i];
            k.p_rod[i] = p0[i][1] + w.p1[i][1] * kv[i];
        }
        k
    }

    /// The exact spool states one step on under `u`.
    fn spools_after_step(
        &self,
        x: &PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantState<f64, N> {
        let mut y = *x;
        for (i, j) in self.model.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                let (xh, vh) = propagate(
                    &self.spool_head[i],
                    a.head_valve.saturate(u.u_head[i]),
                    x.spool_head[i],
                    x.spool_head_rate[i],
                );
                let (xr, vr) = propagate(
                    &self.spool_rod[i],
                    a.rod_valve.saturate(u.u_rod[i]),
                    x.spool_rod[i],
                    x.spool_rod_rate[i],
                );
                y.spool_head[i] = xh;
                y.spool_head_rate[i] = vh;
                y.spool_rod[i] = xr;
                y.spool_rod_rate[i] = vr;
            }
        }
        y
    }

    fn step_ros2(
        &mut self,
        x: &mut PlantState<f64, N>,
        u: &PlantInput<f64, N>,
        gamma: f64,
    ) -> PlantSignals<f64, N> {
        let h = self.h;
        let n = self.model.dof();
        let (f0, sig) = plant_derivative(&self.model, x, u);
        let w = self.factor(x, sig.supply_pressure, gamma * h);
        let k1 = self.solve(&w, &f0);
        let mut y = self.spools_after_step(x, u);
        clamp_spools(&mut y, n);
        let spools = y;
        axpy(&mut y, x, h, &k1, n);
        for i in 0..n {
            y.p_head[i] = y.p_head[i].max(0.0);
            y.p_rod[i] = y.p_rod[i].max(0.0);
        }
        let (f1, _) = plant_derivative(&self.model, &y, u);
        let mut r2 = f1;
        axpy(&mut r2, &f1, -2.0, &k1, n);
        let k2 = self.solve(&w, &r2);
        let x0 = *x;
        *x = spools;
        for i in 0..n {
            x.q[i] = x0.q[i] + h * (1.5 * k1.q[i] + 0.5 * k2.q[i]);
            x.qd[i] = x0.qd[i] + h * (1.5 * k1.qd[i] + 0.5 * k2.qd[i]);
            x.z[i] = x0.z[i] + h * (1.5 * k1.z[i] + 0.5 * k2.z[i]);
            x.p_head[i] = x0.p_head[i] + h * (1.5 * k1.p_head[i] + 0.5 * k2.p_head[i]);
            x.p_rod[i] = x0.p_rod[i] + h * (1.5 * k1.p_rod[i] + 0.5 * k2.p_rod[i]);
        }
        sig
    }

    fn step_rk4(
        &mut self,
        x: &mut PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantSignals<f64, N> {
        let h = self.h;
        let m = &self.model;
        let add = |a: &PlantState<f64, N>, s: f64, k: &PlantState<f64, N>| {
            let mut y = *a;
            for_each_field(&mut y, k, |y, k| *y += s * k);
            y
        };
        let (k1, sig) = plant_derivative(m, x, u);
        let (k2, _) = plant_derivative(m, &add(x, 0.5 * h, &k1), u);
        let (k3, _) = plant_derivative(m, &add(x, 0.5 * h, &k2), u);
        let (k4, _) = plant_derivative(m, &add(x, h, &k3), u);
        let mut s = k1;
        for_each_field(&mut s, &k2, |s, k| *s += 2.0 * k);
        for_each_field(&mut s, &k3, |s, k| *s += 2.0 * k);
        for_each_field(&mut s, &k4, |s, k| *s += k);
        for_each_field(x, &s, |x, s| *x += h / 6.0 * s);
        sig
    }

    /// Spool travel, cavitation and end stops after a step.
    fn limit(&mut self, x: &mut PlantState<f64, N>) {
        let n = self.model.dof();
        clamp_spools(x, n);
        for i in 0..n {
            x.p_head[i] = x.p_head[i].max(0.0);
            x.p_rod[i] = x.p_rod[i].max(0.0);
        }
        let mut contact = false;
        for (i, j) in self.model.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                let [lo, hi] = j.limits;
                if self.stroke_safe[i] && (lo..=hi).contains(&x.q[i]) {
                    continue;
                }
                let stroke = a.geometry.stroke;
                let y = a.piston_position(x.q[i]);
                if !(0.0..=stroke).contains(&y) {
                    contact = true;
                    let target = y.clamp(0.0, stroke);
                    for _ in 0..3 {
                        let e = a.piston_position(x.q[i]) - target;
                        x.q[i] -= e / a.jacobian(x.q[i]);
                    }
                    let y_rate = a.jacobian(x.q[i]) * x.qd[i];
                    if (y < 0.0 && y_rate < 0.0) || (y > stroke && y_rate > 0.0) {
                        x.qd[i] = 0.0;
                    }
                }
            } else {
                let [lo, hi] = j.limits;
                if lo < hi && !(lo..=hi).contains(&x.q[i]) {
                    contact = true;
                    let q = x.q[i];
                    x.q[i] = q.clamp(lo, hi);
                    if (q < lo && x.qd[i] < 0.0) || (q > hi && x.qd[i] > 0.0) {
                        x.qd[i] = 0.0;
                    }
                }
            }
        }
        if contact {
            self.end_stop_contacts += 1;
        }
    }
}

fn propagate(phi: &[[f64; 2]; 2], u: f64, x: f64, v: f64) -> (f64, f64) {
    let e = x - u;
    (
        u + phi[0][0] * e + phi[0][1] * v,
        phi[1][0] * e + phi[1][1] * v,
    )
}

fn clamp_spools<const N: usize>(x: &mut PlantState<f64, N>, n: usize) {
    for i in 0..n {
        for (p, v) in [
            (&mut x.spool_head[i], &mut x.spool_head_rate[i]),
            (&mut x.spool_rod[i], &mut x.spool_rod_rate[i]),
        ] {
            if p.abs() > 1.0 {
                *p = p.clamp(-1.0, 1.0);
                *v = 0.0;
            }
        }
    }
}

/// `y = x + s·k` on the non-spool components of the first `n` joints.
fn axpy<const N: usize>(
    y: &mut PlantState<f64, N>,
    x: &PlantState<f64, N>,
    s: f64,
    k: &PlantState<f64, N>,
    n: usize,
) {
    for i in 0..n {
        y.q[i] = x.q[i] + s * k.q[i];
        y.qd[i] = x.qd[i] + s * k.qd[i];
        y.z[i] = x.z[i] + s * k.z[i];
        y.p_head[i] = x.p_head[i] + s * k.p_head[i];
        y.p_rod[i] = x.p_rod[i] + s * k.p_rod[i];
    }
}

fn for_each_field<const N: usize>(
    y: &mut PlantState<f64, N>,
    k: &PlantState<f64, N>,
    f: impl Fn(&mut f64, f64),
) {
    let pairs: [(&mut [f64; N], &[f64; N]); 9] = [
        (&mut y.q, &k.q),
        (&mut y.qd, &k.qd),
        (&mut y.z, &k.z),
        (&mut y.p_head, &k.p_head),
        (&mut y.p_rod, &k.p_rod),
        (&mut y.spool_head, &k.spool_head),
        (&mut y.spool_head_rate, &k.spool_head_rate),
        (&mut y.spool_rod, &k.spool_rod),
        (&mut y.spool_rod_rate, &k.spool_rod_rate),
    ];
    for (a, b) in pairs {
        for (a, b) in a.iter_mut().zip(b) {
            f(a, *b);
        }
    }
}

// ------------------------------------------------------------------ the loop

/// What an observer sees at every control instant.
#[derive(Debug, Clone, Copy)]
pub struct PeriodRecord<'a, const N: usize> {
    /// The run's setup (tracked joints, names, rates).
    pub setup: &'a SimSetup<N>,
    /// The controller's input (with noise).
    pub measurement: &'a Measurement<N>,
    /// The reference.
    pub reference: &'a Reference<N>,
    /// The command computed at this instant (held until the next).
    pub command: &'a Command<N>,
    /// The controller's telemetry.
    pub telemetry: &'a Telemetry<N>,
    /// The true plant state at this instant.
    pub state: &'a PlantState<f64, N>,
    /// The plant signals at this instant.
    pub signals: &'a PlantSignals<f64, N>,
    /// The true disturbance.
    pub disturbance: &'a [f64; N],
    /// Fraction of the run done, 0..=1.
    pub progress: f64,
}

/// Receives every control instant of a run (logs, figures, progress).
pub trait Observer<const N: usize> {
    /// One control instant.
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()>;
    /// The run ended (normally or not); flush here.
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl<const N: usize> Observer<N> for () {
    fn period(&mut self, _: &PeriodRecord<'_, N>) -> io::Result<()> {
        Ok(())
    }
}

impl<const N: usize, A: Observer<N>, B: Observer<N>> Observer<N> for (A, B) {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
        self.0.period(r)?;
        self.1.period(r)
    }
    fn finish(&mut self) -> io::Result<()> {
        let a = self.0.finish();
        let b = self.1.finish();
        a.and(b)
    }
}

impl<const N: usize, T: Observer<N> + ?Sized> Observer<N> for &mut T {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
        (**self).period(r)
    }
    fn finish(&mut self) -> io::Result<()> {
        (**self).finish()
    }
}

impl<const N: usize, T: Observer<N>> Observer<N> for Option<T> {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
        match self {
            Some(o) => o.period(r),
            None => Ok(()),
        }
    }
    fn finish(&mut self) -> io::Result<()> {
        match self {
            Some(o) => o.finish(),
            None => Ok(()),
        }
    }
}

/// An observer that calls a function with the fraction done.
pub struct Progress<F: FnMut(f64)>(pub F);

impl<const N: usize, F: FnMut(f64)> Observer<N> for Progress<F> {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
        (self.0)(r.progress);
        Ok(())
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunReport<const N: usize> {
    /// The metrics (up to the end, or up to the divergence).
    pub metrics: Metrics,
    /// Control periods simulated.
    pub periods: usize,
    /// Integration steps taken.
    pub steps: u64,
    /// The integration step, s.
    pub step: f64,
    /// Steps that ended on an end stop.
    pub end_stop_contacts: u64,
    /// The true state at the end.
    pub final_state: PlantState<f64, N>,
}

/// Why a run failed.
#[derive(Debug)]
pub enum SimError<const N: usize> {
    /// The state became non-finite or absurd; the report covers the run up to
    /// the last good control instant.
    Diverged {
        /// Time of the step that failed, s.
        time: f64,
        /// What went wrong.
        what: String,
        /// The run until then.
        report: Box<RunReport<N>>,
    },
    /// An observer (log writer) failed.
    Observer(io::Error),
}

impl<const N: usize> std::fmt::Display for SimError<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Diverged { time, what, .. } => {
                write!(f, "the simulation diverged at t = {time:.4} s: {what}")
            }
            SimError::Observer(e) => write!(f, "writing the run's output failed: {e}"),
        }
    }
}

impl<const N: usize> std::error::Error for SimError<N> {}

/// Scratch arrays for one metrics sample.
struct SampleData<const N: usize> {
    error: [f64; N],
    p_head: [f64; N],
    p_rod: [f64; N],
    mode: [i8; N],
    setpoint: [f64; N],
    velocity: [f64; N],
    torque: [f64; N],
    flow: [[f64; 2]; N],
    drop: [[f64; 2]; N],
    spool: [[f64; 2]; N],
    demand: f64,
}

impl<const N: usize> SampleData<N> {
    fn new(
        setup: &SimSetup<N>,
        x: &PlantState<f64, N>,
        sig: &PlantSignals<f64, N>,
        q_d: Option<&[f64; N]>,
        tel: Option<&Telemetry<N>>,
    ) -> Self {
        let m = &setup.plant;
        let tank = m.hydraulics.tank;
        let ps = sig.supply_pressure;
        let mut s = SampleData {
            error: [0.0; N],
            p_head: [0.0; N],
            p_rod: [0.0; N],
            mode: [0; N],
            setpoint: [0.0; N],
            velocity: [0.0; N],
            torque: [0.0; N],
            flow: [[0.0; 2]; N],
            drop: [[0.0; 2]; N],
            spool: [[0.0; 2]; N],
            demand: 0.0,
        };
        for (k, &i) in setup.tracked.iter().enumerate() {
            if let Some(qd) = q_d {
                s.error[k] = x.q[i] - qd[i];
            }
            if let Some(t) = tel {
                s.mode[k] = t.mode[i];
                s.setpoint[k] = t.offside_setpoint[i];
            }
            s.p_head[k] = x.p_head[i];
            s.p_rod[k] = x.p_rod[i];
            s.velocity[k] = x.qd[i];
            // J_h·F_L = net torque + friction − disturbance.
            s.torque[k] = sig.torque[i] + sig.friction[i] - setup.disturbance[i];
            s.flow[k] = [sig.q_head[i], sig.q_rod[i]];
            s.spool[k] = [x.spool_head[i], x.spool_rod[i]];
            let (ph, pr) = (x.p_head[i], x.p_rod[i]);
            s.drop[k] = [
                if x.spool_head[i] >= 0.0 {
                    ps - ph
                } else {
                    ph - tank
                },
                if x.spool_rod[i] >= 0.0 {
                    pr - tank
                } else {
                    ps - pr
                },
            ];
        }
        for (i, j) in m.joints().iter().enumerate() {
            if j.actuator.is_some() {
                let d = inlet_demand(x.spool_head[i], x.p_head[i], x.spool_rod[i], x.p_rod[i]);
                s.demand = s.demand.max(d);
            }
        }
        s
    }

    fn sample(&self, n: usize, time: f64, sig: &PlantSignals<f64, N>) -> Sample<'_> {
        Sample {
            time,
            error: &self.error[..n],
            p_head: &self.p_head[..n],
            p_rod: &self.p_rod[..n],
            mode: &self.mode[..n],
            offside_setpoint: &self.setpoint[..n],
            velocity: &self.velocity[..n],
            torque: &self.torque[..n],
            edge_flow: &self.flow[..n],
            edge_drop: &self.drop[..n],
            spool: &self.spool[..n],
            supply_pressure: sig.supply_pressure,
            supply_flow: sig.supply_flow,
            demand_pressure: self.demand,
        }
    }
}

/// Noisy, quantized measurement of the true state at `time` (`noisy`:
/// with the spec's sensor noise). Draw order, per model joint: q, p_head,
/// p_rod — the rig emulator uses the same function, so it sees what the
/// simulator sees.
pub fn measure<const N: usize>(
    setup: &SimSetup<N>,
    x: &PlantState<f64, N>,
    time: f64,
    noise: &mut Gaussian,
    noisy: bool,
) -> Measurement<N> {
    let s = &setup.sensors;
    let scale = if noisy { 1.0 } else { 0.0 };
    let mut m = Measurement {
        time,
        ..Measurement::ZERO
    };
    for (i, j) in setup.plant.joints().iter().enumerate() {
        let nq = noise.sample();
        let (nh, nr) = (noise.sample(), noise.sample());
        let mut q = x.q[i] + scale * s.encoder_noise * nq;
        if s.encoder_resolution > 0.0 {
            q = (q / s.encoder_resolution).round() * s.encoder_resolution;
        }
        m.q[i] = q;
        if j.actuator.is_some() {
            m.p_head[i] = x.p_head[i] + scale * s.pressure_noise * nh;
            m.p_rod[i] = x.p_rod[i] + scale * s.pressure_noise * nr;
        }
    }
    m
}

/// Why a state is not acceptable, if it is not.
fn check_state<const N: usize>(m: &Model<N>, x: &PlantState<f64, N>) -> Option<String> {
    for i in 0..m.dof() {
        let vals = [
            ("q", x.q[i]),
            ("q̇", x.qd[i]),
            ("z", x.z[i]),
            ("p_head", x.p_head[i]),
            ("p_rod", x.p_rod[i]),
            ("spool_head", x.spool_head[i]),
            ("spool_rod", x.spool_rod[i]),
        ];
        for (name, v) in vals {
            if !v.is_finite() {
                return Some(format!("{name} of joint {i} is {v}"));
            }
        }
        if x.p_head[i].max(x.p_rod[i]) > PRESSURE_DIVERGED {
            return Some(format!("a chamber pressure of joint {i} exceeds 1000 MPa"));
        }
        if x.qd[i].abs() > SPEED_DIVERGED {
            return Some(format!("joint {i} moves faster than {SPEED_DIVERGED}"));
        }
    }
    None
}

/// Runs `controller` on the setup's experiment (see the [module docs](self))
/// and reports every control instant to `observer`. The observer's `finish`
/// is called whatever happens, so a log is flushed even after a divergence.
pub fn simulate<const N: usize, C: Controller<N> + ?Sized, O: Observer<N> + ?Sized>(
    setup: &SimSetup<N>,
    controller: &mut C,
    options: &SimOptions,
    observer: &mut O,
) -> Result<RunReport<N>, SimError<N>> {
    let result = run_loop(setup, controller, options, observer);
    let flushed = observer.finish();
    match (result, flushed) {
        (Ok(r), Ok(())) => Ok(r),
        (Ok(_), Err(e)) => Err(SimError::Observer(e)),
        (Err(e), _) => Err(e),
    }
}

fn run_loop<const N: usize, C: Controller<N> + ?Sized, O: Observer<N> + ?Sized>(
    setup: &SimSetup<N>,
    controller: &mut C,
    options: &SimOptions,
    observer: &mut O,
) -> Result<RunReport<N>, SimError<N>> {
    let period = 1.0 / setup.control_rate;
    let duration = options.duration.unwrap_or(setup.experiment.duration);
    let periods = (duration * setup.control_rate).round().max(0.0) as usize;
    let substeps = options.substeps.max(1);
    let h = period / f64::from(substeps);
    let mut integ = Integrator::new(
        setup.plant.clone(),
        setup.disturbance,
        options.method,
        h,
        substeps,
    );
    let mut noise = Gaussian::new(options.seed.unwrap_or(setup.experiment.seed));
    let mut coarse = MetricsRecorder::new(setup.metrics.clone());
    let mut fine = MetricsRecorder::new(setup.metrics.clone());
    let n = setup.tracked.len();
    let mut x = setup.initial_state();
    let hold = x.q;
    let actuated = setup.plant.actuated();
    let mut delay = CommandDelay::new(options.latency.unwrap_or(setup.latency), period);
    let report =
        |integ: &Integrator<N>, coarse: &MetricsRecorder, fine: &MetricsRecorder, k, x| RunReport {
            metrics: merge(coarse.finish(), fine.finish()),
            periods: k,
            steps: integ.steps(),
            step: h,
            end_stop_contacts: integ.end_stop_contacts(),
            final_state: x,
        };
    for k in 0..=periods {
        let t = k as f64 * period;
        let meas = measure(setup, &x, t, &mut noise, options.noise);
        let r = setup.reference(t, &hold);
        if k == 0 {
            controller.reset(&meas);
        }
        let (cmd, tel) = controller.step(&meas, &r);
        let mut cmd = cmd.saturated();
        for (i, &a) in actuated.iter().enumerate() {
            if !a {
                cmd.u_head[i] = 0.0;
                cmd.u_rod[i] = 0.0;
            }
        }
        delay.push(cmd);
        let (u_early, u_late) = (integ.input(&delay.early()), integ.input(&delay.late()));
        let u = if delay.split.is_some() {
            u_early
        } else {
            u_late
        };
        let xk = x;
        let sig_k = if k < periods {
            let mut sig_k = None;
            let mut ts = t;
            for &(steps, step, late) in delay.segments(substeps, h).iter().flatten() {
                integ.set_step(step);
                let u = if late { &u_late } else { &u_early };
                for _ in 0..steps {
                    let before = x;
                    let sig = integ.step(&mut x, u);
                    let d = SampleData::new(setup, &before, &sig, None, None);
                    fine.record(&d.sample(n, ts, &sig));
                    sig_k.get_or_insert(sig);
                    ts += step;
                }
            }
            sig_k.unwrap_or_else(|| plant_derivative(&setup.plant, &xk, &u).1)
        } else {
            let sig = plant_derivative(&setup.plant, &xk, &u).1;
            let d = SampleData::new(setup, &xk, &sig, None, None);
            fine.record(&d.sample(n, t, &sig));
            sig
        };
        let d = SampleData::new(setup, &xk, &sig_k, Some(&r.q), Some(&tel));
        coarse.record(&d.sample(n, t, &sig_k));
        observer
            .period(&PeriodRecord {
                setup,
                measurement: &meas,
                reference: &r,
                command: &cmd,
                telemetry: &tel,
                state: &xk,
                signals: &sig_k,
                disturbance: &setup.disturbance,
                progress: if periods > 0 {
                    k as f64 / periods as f64
                } else {
                    1.0
                },
            })
            .map_err(SimError::Observer)?;
        if let Some(what) = check_state(&setup.plant, &x) {
            return Err(SimError::Diverged {
                time: t + period,
                what,
                report: Box::new(report(&integ, &coarse, &fine, k + 1, xk)),
            });
        }
    }
    Ok(report(&integ, &coarse, &fine, periods, x))
}

/// The commands in flight between the controller and the valves (see the
/// [module docs](self#latency)).
#[derive(Debug, Clone)]
struct CommandDelay<const N: usize> {
    /// Whole periods of the latency (m).
    periods: usize,
    /// The fractional part f·T as a share of the period, when not 0.
    split: Option<f64>,
    /// The last `m + 2` commands, newest last (closed before the first).
    queue: std::collections::VecDeque<Command<N>>,
}

impl<const N: usize> CommandDelay<N> {
    fn new(latency: f64, period: f64) -> Self {
        // The law's own split (whole periods snapped), without its cap.
        let (periods, fraction) = hydrac_core::arc::split_periods(latency, period);
        let split = (fraction > 0.0).then_some(fraction);
        let queue = std::iter::repeat_n(Command::CLOSED, periods + 2).collect();
        CommandDelay {
            periods,
            split,
            queue,
        }
    }

    /// Records the command computed this period.
    fn push(&mut self, c: Command<N>) {
        self.queue.pop_front();
        self.queue.push_back(c);
    }

    /// The command acting at the start of this period (`u_{k−m−1}`).
    fn early(&self) -> Command<N> {
        self.queue[self.queue.len() - self.periods - 2]
    }

    /// The command acting from `t_k + f·T` on (`u_{k−m}`).
    fn late(&self) -> Command<N> {
        self.queue[self.queue.len() - self.periods - 1]
    }

    /// The period's integration as (steps, step size, late command?)
    /// segments: `substeps` steps of `h`, or with a fractional latency two
    /// segments that end on the switch, their step counts in proportion
    /// (at least one each).
    fn segments(&self, substeps: u32, h: f64) -> [Option<(u32, f64, bool)>; 2] {
        let Some(f) = self.split else {
            return [Some((substeps, h, true)), None];
        };
        let period = h * f64::from(substeps);
        let first = ((f * f64::from(substeps)).round() as u32).clamp(1, substeps.max(2) - 1);
        let second = substeps.max(2) - first;
        [
            Some((first, f * period / f64::from(first), false)),
            Some((second, (1.0 - f) * period / f64::from(second), true)),
        ]
    }
}

/// Tracking and offside metrics of `coarse` with the energies of `fine`.
fn merge(mut coarse: Metrics, fine: Metrics) -> Metrics {
    for (c, f) in coarse.joints.iter_mut().zip(&fine.joints) {
        // Mode switches at the control instants, spools at every step.
        c.chatter.saturated = f.chatter.saturated;
        c.chatter.valve_travel = f.chatter.valve_travel;
        c.work = f.work;
        c.work_positive = f.work_positive;
        c.throttling_loss = f.throttling_loss;
    }
    coarse.supply_energy = fine.supply_energy;
    coarse.load_sensing_energy = fine.load_sensing_energy;
    coarse.throttling_loss = fine.throttling_loss;
    coarse.mechanical_work = fine.mechanical_work;
    coarse
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_matches_the_damped_oscillator() {
        let (w, z, t) = (2.0 * core::f64::consts::PI * 60.0, 0.7, 1.0 / 600.0);
        let phi = spool_propagator(w, z, t);
        // Closed form for ζ < 1 from x(0) = 1, v(0) = 0.
        let wd = w * (1.0 - z * z).sqrt();
        let e = (-z * w * t).exp();
        let x = e * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let v = -e * w * w / wd * (wd * t).sin();
        assert!((phi[0][0] - x).abs() < 1e-13, "{phi:?} {x}");
        assert!((phi[1][0] - v).abs() < 1e-10 * v.abs(), "{phi:?} {v}");
        assert_eq!(expm2([[0.0; 2]; 2], 1.0), [[1.0, 0.0], [0.0, 1.0]]);
    }

    fn rig4() -> (hydrac_spec::Checked, std::path::PathBuf) {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators");
        let c = hydrac_spec::load(&dir.join("rig4.yaml"))
            .unwrap()
            .result
            .unwrap();
        (c, dir)
    }

    #[test]
    fn solver_jacobian_matches_the_plant_derivative() {
        // The W-method only needs an approximate J, but the parts it does use
        // should be the plant's own slopes: compare with plant_derivative on
        // Dual numbers, one seeded state at a time.
        let (c, dir) = rig4();
        let setup = SimSetup::<4>::from_checked(&c, "set1", &dir).unwrap();
        let mut x = setup.initial_state();
        for i in 0..4 {
            x.qd[i] = 0.1 * (i as f64 + 1.0);
            x.z[i] = 1e-4;
            x.spool_head[i] = 0.3 - 0.2 * i as f64;
            x.spool_rod[i] = -0.1 + 0.15 * i as f64;
        }
        let mut integ = Integrator::new(setup.plant.clone(), [0.0; 4], Method::default(), 1e-3, 1);
        integ.refresh(&x);
        let u = PlantInput {
            u_head: [0.0; 4],
            u_rod: [0.0; 4],
            disturbance: [0.0; 4],
        };
        let dual = |seed: &dyn Fn(&mut PlantState<Dual<f64>, 4>)| {
            let mut xd: PlantState<Dual<f64>, 4> = PlantState::zero();
            macro_rules! copy {
                ($($f:ident),*) => { $(for i in 0..4 { xd.$f[i] = Dual::constant(x.$f[i]); })* };
            }
            copy!(
                q,
                qd,
                z,
                p_head,
                p_rod,
                spool_head,
                spool_head_rate,
                spool_rod,
                spool_rod_rate
            );
            seed(&mut xd);
            let ud = PlantInput {
                u_head: [Dual::constant(0.0); 4],
                u_rod: [Dual::constant(0.0); 4],
                disturbance: [Dual::constant(0.0); 4],
            };
            plant_derivative(&setup.plant, &xd, &ud)
        };
        let ps = plant_derivative(&setup.plant, &x, &u).1.supply_pressure;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-9);
        for i in 0..4 {
            let jac = integ.pressure_jacobian(&x, i, ps);
            let (d, _) = dual(&|xd| xd.p_head[i].eps = 1.0);
            assert!(
                close(jac[0][0], d.p_head[i].eps) && close(jac[1][0], d.p_rod[i].eps),
                "{i}"
            );
            let (d, sig) = dual(&|xd| xd.p_rod[i].eps = 1.0);
            assert!(
                close(jac[0][1], d.p_head[i].eps) && close(jac[1][1], d.p_rod[i].eps),
                "{i}"
            );
            let fr = &integ.frozen;
            assert!(close(fr.tau_p[i][1], sig.torque[i].eps), "{i}");
            let (d, sig) = dual(&|xd| xd.qd[i].eps = 1.0);
            assert!(close(fr.p_v[i][0], d.p_head[i].eps) && close(fr.p_v[i][1], d.p_rod[i].eps));
            assert!(
                close(fr.friction[i][1], d.z[i].eps)
                    && close(fr.friction[i][3], sig.friction[i].eps)
            );
            let (d, sig) = dual(&|xd| xd.z[i].eps = 1.0);
            assert!(
                close(fr.friction[i][0], d.z[i].eps)
                    && close(fr.friction[i][2], sig.friction[i].eps)
            );
            // The mass matrix block: ∂q̈/∂P_i = M⁻¹·e_i·J_h·A_i.
            let (d, _) = dual(&|xd| xd.p_head[i].eps = 1.0);
            let mut mq = [0.0; 4];
            for (r, row) in fr.mass.iter().enumerate() {
                mq[r] = (0..4).map(|k| row[k] * d.qd[k].eps).sum();
            }
            for (r, v) in mq.iter().enumerate() {
                let want = if r == i { fr.tau_p[i][0] } else { 0.0 };
                assert!((v - want).abs() < 1e-9 * fr.tau_p[i][0].abs(), "{i} {r}");
            }
        }
    }

    #[test]
    fn ldlt_matches_the_core_solver() {
        let (c, dir) = rig4();
        let setup = SimSetup::<4>::from_checked(&c, "set1", &dir).unwrap();
        let mut a = mass_matrix(&setup.plant, &setup.initial_state().q);
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 10.0 * i as f64;
        }
        let b = [1.0, -2.0, 0.5, 3.0];
        let ours = ldlt_factor(&a, 4).solve(&b);
        let core = hydrac_core::dynamics::ldlt_solve(&a, &b, 4);
        for (x, y) in ours.iter().zip(core) {
            assert!((x - y).abs() < 1e-12 * y.abs().max(1.0));
        }
    }
}
