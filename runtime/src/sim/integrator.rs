//! The integrator: ROS2 Rosenbrock–W with the per-joint analytic Jacobian, exact spool propagation, end stops and clamps (RK4 as reference).

use hydrac_core::dynamics::JointMatrix;
use hydrac_core::mounting::sweep;
use hydrac_core::plant::{
    FrozenJacobian, PlantEvaluation, PlantInput, PlantParams, PlantSignals, PlantState,
    frozen_jacobian_with, orifice_slopes, plant_derivative,
};

use super::compiled::CompiledPlant;
use hydrac_core::{Command, Model, Scalar};

use super::setup::*;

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

/// Per-step factorization of `W` (see the [module docs](crate::sim)).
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

/// An LDLᵀ factorization: unit lower `l` (below the diagonal) and `d`.
#[derive(Debug, Clone, Copy)]
struct Ldlt<const N: usize> {
    l: JointMatrix<f64, N>,
    d: [f64; N],
}

/// Factors the symmetric `a` (no pivoting; `a` is positive definite here: a
/// mass matrix plus a non-negative diagonal, identity past the joints in use).
#[allow(clippy::needless_range_loop)] // triangular loops read best with indices
fn ldlt_factor<const N: usize>(a: &JointMatrix<f64, N>) -> Ldlt<N> {
    let mut l = *a;
    let mut d = [0.0; N];
    for j in 0..N {
        let mut dj = l[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        d[j] = dj;
        for i in (j + 1)..N {
            let mut s = l[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / dj;
        }
    }
    Ldlt { l, d }
}

impl<const N: usize> Ldlt<N> {
    /// Solves `A·x = b`.
    #[allow(clippy::needless_range_loop)]
    fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let l = &self.l;
        let mut x = [0.0; N];
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * x[k];
            }
            x[i] = s;
        }
        for i in 0..N {
            x[i] /= self.d[i];
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for k in (i + 1)..N {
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

/// The per-joint numbers a ROS2 step reads, gathered once: the step's loops
/// then run over all `N` slots (unrolled at the capacity) instead of
/// walking the model's joints, and slots past `dof` stay at rest.
#[derive(Debug, Clone, Copy)]
struct JointConstants<const N: usize> {
    /// A cylinder drives the joint.
    actuated: [bool; N],
    /// Its cross-piston leakage coefficient (0 without a cylinder).
    leakage: [f64; N],
    /// Its head and rod valves' command saturation (0 without a cylinder),
    /// applied as `Valve::saturate` does (`Scalar::clamp`: no panic, a NaN
    /// command saturates).
    saturation: [[f64; 2]; N],
}

impl<const N: usize> JointConstants<N> {
    fn of(model: &Model<N>) -> Self {
        let mut c = JointConstants {
            actuated: [false; N],
            leakage: [0.0; N],
            saturation: [[0.0; 2]; N],
        };
        for (i, j) in model.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                c.actuated[i] = true;
                c.leakage[i] = a.leakage;
                c.saturation[i] = [a.head_valve.saturation, a.rod_valve.saturation];
            }
        }
        c
    }
}

/// Integrates the plant with a fixed step (see the [module docs](crate::sim)).
#[derive(Debug, Clone)]
pub struct Integrator<const N: usize> {
    model: Model<N>,
    disturbance: [f64; N],
    method: Method,
    h: f64,
    spool_head: [[[f64; 2]; 2]; N],
    spool_rod: [[[f64; 2]; 2]; N],
    joints: JointConstants<N>,
    refresh_every: u64,
    steps: u64,
    frozen: FrozenJacobian<f64, N>,
    /// The model's own plant parameters (the direct refresh's).
    own_params: PlantParams<f64, N>,
    end_stop_contacts: u64,
    /// Per joint: the piston stays inside its stroke over the whole joint
    /// range, so the end-stop check can skip joints inside their limits.
    stroke_safe: [bool; N],
    /// The generated plant and its parameters, when one runs in place of
    /// `plant_derivative(model, …)`.
    compiled: Option<(&'static CompiledPlant<N>, PlantParams<f64, N>)>,
    /// The generated plant's output buffer.
    scratch: PlantEvaluation<f64, N>,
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
        let own_params = PlantParams::of(&model);
        let joints = JointConstants::of(&model);
        Integrator {
            model,
            disturbance,
            method,
            h,
            spool_head,
            spool_rod,
            joints,
            refresh_every: u64::from(refresh_every.max(1)),
            steps: 0,
            frozen: FrozenJacobian::zero(),
            own_params,
            end_stop_contacts: 0,
            stroke_safe,
            compiled: None,
            scratch: PlantEvaluation::zero(),
        }
    }

    /// Evaluates the plant with the generated code `plant` and the
    /// parameters `params` (those of the integrated model: its β,
    /// leakages, friction coefficients, with the mass scale and payload
    /// mass folded into it) instead of `plant_derivative(model, …)`, and
    /// the Jacobian's frozen parts with its `frozen_jacobian_into`; the
    /// pressure block's leakage, end stops and clamps still read the model.
    pub fn with_compiled(
        mut self,
        plant: &'static CompiledPlant<N>,
        params: PlantParams<f64, N>,
    ) -> Self {
        self.compiled = Some((plant, params));
        self
    }

    /// The generated plant that runs, if any.
    pub fn compiled(&self) -> Option<&'static CompiledPlant<N>> {
        self.compiled.map(|(p, _)| p)
    }

    /// The derivative, signals and orifice slopes at `x` under `u`, into
    /// `self.scratch` (the ROS2 step reads them there, uncopied).
    fn evaluate_to_scratch(&mut self, x: &PlantState<f64, N>, u: &PlantInput<f64, N>) {
        match &self.compiled {
            Some((c, p)) => (c.evaluate)(x, u, p, &mut self.scratch),
            None => {
                let (f, sig) = plant_derivative(&self.model, x, u);
                self.scratch.rate = f;
                self.scratch.signals = sig;
                self.scratch.slopes = orifice_slopes(&self.model, x, sig.supply_pressure);
            }
        }
    }

    /// The derivative at `x` under `u`, into `self.scratch.rate`.
    fn rates_to_scratch(&mut self, x: &PlantState<f64, N>, u: &PlantInput<f64, N>) {
        match &self.compiled {
            Some((c, p)) => (c.rates)(x, u, p, &mut self.scratch.rate),
            None => self.scratch.rate = plant_derivative(&self.model, x, u).0,
        }
    }

    /// The derivative and signals at `x` under `u`.
    fn evaluate(
        &mut self,
        x: &PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> (PlantState<f64, N>, PlantSignals<f64, N>) {
        self.evaluate_to_scratch(x, u);
        (self.scratch.rate, self.scratch.signals)
    }

    /// The derivative at `x` under `u`.
    fn rates(&mut self, x: &PlantState<f64, N>, u: &PlantInput<f64, N>) -> PlantState<f64, N> {
        self.rates_to_scratch(x, u);
        self.scratch.rate
    }

    /// The plant signals at `x` under `u` (the plant that runs).
    pub fn signals(
        &mut self,
        x: &PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantSignals<f64, N> {
        self.evaluate_to_scratch(x, u);
        self.scratch.signals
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

    /// Recomputes the Jacobian parts that are frozen over a control period
    /// (core's `frozen_jacobian_with`: of the generated plant with its
    /// parameters when one runs, else of the model).
    fn refresh(&mut self, x: &PlantState<f64, N>) {
        match &self.compiled {
            Some((c, p)) => (c.frozen)(x, p, &mut self.frozen),
            None => {
                let m = &self.model;
                self.frozen = frozen_jacobian_with(m, m, &self.own_params, x);
            }
        }
    }

    /// `∂(Ṗ_i, Ṗ_o)/∂(P_i, P_o)` of joint `i`'s chambers (volumes frozen at
    /// the period start) from its orifice slopes `(∂Q_i/∂P_i, ∂Q_o/∂P_o)`
    /// ([`orifice_slopes`]: the core valve equations on `Dual`) and leakage.
    fn pressure_jacobian(&self, i: usize, [dqi, dqo]: [f64; 2]) -> [[f64; 2]; 2] {
        if !self.joints.actuated[i] {
            return [[0.0; 2]; 2];
        }
        let [bi, bo] = self.frozen.beta_v[i];
        let cl = self.joints.leakage[i];
        [[bi * (dqi - cl), bi * cl], [bo * cl, bo * (-dqo - cl)]]
    }

    /// `W = I − c·J` with the orifice slopes at the step's start, factored
    /// (see the [module docs](crate::sim)). Slots past `dof` get an identity
    /// row, so their increments are zero.
    fn factor(&self, slopes: &[[f64; 2]; N], c: f64) -> Factor<N> {
        let fr = &self.frozen;
        let dof = self.model.dof();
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
            },
        };
        for i in 0..dof {
            let [zz, zv, fz, fv] = fr.friction[i];
            w.z_inv[i] = 1.0 / (1.0 - c * zz);
            w.z1[i] = c * zv * w.z_inv[i];
            let mut d = fz * w.z1[i] + fv;
            if self.joints.actuated[i] {
                let [[a11, a12], [a21, a22]] = self.pressure_jacobian(i, slopes[i]);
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
        for i in dof..N {
            a_eff[i] = [0.0; N];
            for row in a_eff.iter_mut() {
                row[i] = 0.0;
            }
            a_eff[i][i] = 1.0;
        }
        w.a = ldlt_factor(&a_eff);
        w
    }

    /// Solves `W·k = r` for the non-spool components into `k` (its spool
    /// entries are left as they are: the step never reads them).
    fn solve(&self, w: &Factor<N>, r: &PlantState<f64, N>, k: &mut PlantState<f64, N>) {
        let fr = &self.frozen;
        let c = w.c;
        let mut p0 = [[0.0; 2]; N];
        let mut z0 = [0.0; N];
        let mut rhs = [0.0; N];
        for i in 0..N {
            let inv = &w.p_inv[i];
            p0[i] = [
                inv[0][0] * r.p_head[i] + inv[0][1] * r.p_rod[i],
                inv[1][0] * r.p_head[i] + inv[1][1] * r.p_rod[i],
            ];
            z0[i] = r.z[i] * w.z_inv[i];
            let mut s = 0.0;
            for l in 0..N {
                s += fr.mass[i][l] * r.qd[l];
            }
            let [t0, t1] = fr.tau_p[i];
            rhs[i] = s + c * (t0 * p0[i][0] + t1 * p0[i][1] - fr.friction[i][2] * z0[i]);
        }
        let kv = w.a.solve(&rhs);
        for i in 0..N {
            k.qd[i] = kv[i];
            k.q[i] = r.q[i] + c * kv[i];
            k.z[i] = z0[i] + w.z1[i] * kv[i];
            k.p_head[i] = p0[i][0] + w.p1[i][0] * kv[i];
            k.p_rod[i] = p0[i][1] + w.p1[i][1] * kv[i];
        }
    }

    /// `x` with its spool states one step on under `u` (exact).
    fn spools_after_step(
        &self,
        x: &PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantState<f64, N> {
        let mut y = *x;
        for i in 0..N {
            if self.joints.actuated[i] {
                let [sh, sr] = self.joints.saturation[i];
                let (xh, vh) = propagate(
                    &self.spool_head[i],
                    Scalar::clamp(u.u_head[i], -sh, sh),
                    x.spool_head[i],
                    x.spool_head_rate[i],
                );
                let (xr, vr) = propagate(
                    &self.spool_rod[i],
                    Scalar::clamp(u.u_rod[i], -sr, sr),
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
        self.evaluate_to_scratch(x, u);
        let sig = self.scratch.signals;
        let w = self.factor(&self.scratch.slopes, gamma * h);
        let mut k1 = PlantState::zero();
        self.solve(&w, &self.scratch.rate, &mut k1);
        // `x` with the spools' end states; `add_scaled` leaves those and
        // steps the rest.
        let mut y = self.spools_after_step(x, u);
        clamp_spools(&mut y);
        add_scaled(&mut y, h, &k1);
        for i in 0..N {
            y.p_head[i] = y.p_head[i].max(0.0);
            y.p_rod[i] = y.p_rod[i].max(0.0);
        }
        self.rates_to_scratch(&y, u);
        // r₂ = f(y) − 2·k₁, in place of f(y).
        add_scaled(&mut self.scratch.rate, -2.0, &k1);
        let mut k2 = PlantState::zero();
        self.solve(&w, &self.scratch.rate, &mut k2);
        x.spool_head = y.spool_head;
        x.spool_head_rate = y.spool_head_rate;
        x.spool_rod = y.spool_rod;
        x.spool_rod_rate = y.spool_rod_rate;
        for i in 0..N {
            x.q[i] += h * (1.5 * k1.q[i] + 0.5 * k2.q[i]);
            x.qd[i] += h * (1.5 * k1.qd[i] + 0.5 * k2.qd[i]);
            x.z[i] += h * (1.5 * k1.z[i] + 0.5 * k2.z[i]);
            x.p_head[i] += h * (1.5 * k1.p_head[i] + 0.5 * k2.p_head[i]);
            x.p_rod[i] += h * (1.5 * k1.p_rod[i] + 0.5 * k2.p_rod[i]);
        }
        sig
    }

    fn step_rk4(
        &mut self,
        x: &mut PlantState<f64, N>,
        u: &PlantInput<f64, N>,
    ) -> PlantSignals<f64, N> {
        let h = self.h;
        let add = |a: &PlantState<f64, N>, s: f64, k: &PlantState<f64, N>| {
            let mut y = *a;
            for_each_field(&mut y, k, |y, k| *y += s * k);
            y
        };
        let (k1, sig) = self.evaluate(x, u);
        let k2 = self.rates(&add(x, 0.5 * h, &k1), u);
        let k3 = self.rates(&add(x, 0.5 * h, &k2), u);
        let k4 = self.rates(&add(x, h, &k3), u);
        let mut s = k1;
        for_each_field(&mut s, &k2, |s, k| *s += 2.0 * k);
        for_each_field(&mut s, &k3, |s, k| *s += 2.0 * k);
        for_each_field(&mut s, &k4, |s, k| *s += k);
        for_each_field(x, &s, |x, s| *x += h / 6.0 * s);
        sig
    }

    /// Spool travel, cavitation and end stops after a step.
    fn limit(&mut self, x: &mut PlantState<f64, N>) {
        clamp_spools(x);
        for i in 0..N {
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

fn clamp_spools<const N: usize>(x: &mut PlantState<f64, N>) {
    for i in 0..N {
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

/// `y ← y + s·k` on the non-spool components.
fn add_scaled<const N: usize>(y: &mut PlantState<f64, N>, s: f64, k: &PlantState<f64, N>) {
    for i in 0..N {
        y.q[i] += s * k.q[i];
        y.qd[i] += s * k.qd[i];
        y.z[i] += s * k.z[i];
        y.p_head[i] += s * k.p_head[i];
        y.p_rod[i] += s * k.p_rod[i];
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

#[cfg(test)]
mod tests {
    use super::*;
    use hydrac_core::dynamics::mass_matrix;
    use hydrac_core::scalar::Dual;
    use std::path::Path;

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
            let jac = integ.pressure_jacobian(i, orifice_slopes(&setup.plant, &x, ps)[i]);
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
        let ours = ldlt_factor(&a).solve(&b);
        let core = hydrac_core::dynamics::ldlt_solve(&a, &b, 4);
        for (x, y) in ours.iter().zip(core) {
            assert!((x - y).abs() < 1e-12 * y.abs().max(1.0));
        }
    }
}
