//! The closed loop: zero-order hold, latency, sensors, observers, metrics and the run report.

use std::io;

use hydrac_core::hydraulics::inlet_demand;
use hydrac_core::plant::{PlantSignals, PlantState};
use hydrac_core::{Command, Controller, Measurement, Model, Reference, Telemetry};

use super::compiled::CompiledPlant;
use super::integrator::*;
use super::setup::*;
use crate::metrics::{MetricParts, Metrics, MetricsRecorder, Sample};
use crate::noise::Gaussian;

/// What an observer sees at every control instant.
#[derive(Debug, Clone, Copy)]
pub struct SimInstant<'a, const N: usize> {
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
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()>;
    /// The run ended (normally or not); flush here.
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl<const N: usize> Observer<N> for () {
    fn period(&mut self, _: &SimInstant<'_, N>) -> io::Result<()> {
        Ok(())
    }
}

impl<const N: usize, A: Observer<N>, B: Observer<N>> Observer<N> for (A, B) {
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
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
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
        (**self).period(r)
    }
    fn finish(&mut self) -> io::Result<()> {
        (**self).finish()
    }
}

impl<const N: usize, T: Observer<N>> Observer<N> for Option<T> {
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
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
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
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
    /// The generated plant that was integrated (its label), `None` for the
    /// direct plant.
    pub plant: Option<&'static str>,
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
    const ZERO: Self = SampleData {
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

    /// Writes the inputs of [`MetricParts::TRACKING`] at a control instant
    /// (the others stay as they are: zero in a buffer only this fills).
    fn fill_tracking(
        &mut self,
        setup: &SimSetup<N>,
        x: &PlantState<f64, N>,
        q_d: &[f64; N],
        tel: &Telemetry<N>,
    ) {
        for (k, &i) in setup.tracked.iter().enumerate() {
            self.error[k] = x.q[i] - q_d[i];
            self.mode[k] = tel.mode[i];
            self.setpoint[k] = tel.offside_setpoint[i];
            self.p_head[k] = x.p_head[i];
            self.p_rod[k] = x.p_rod[i];
        }
    }

    /// Writes the inputs of [`MetricParts::ENERGY`] at a step's start (the
    /// others stay as they are: zero in a buffer only this fills).
    fn fill_energy(
        &mut self,
        setup: &SimSetup<N>,
        x: &PlantState<f64, N>,
        sig: &PlantSignals<f64, N>,
    ) {
        let m = &setup.plant;
        let tank = m.hydraulics.tank;
        let ps = sig.supply_pressure;
        for (k, &i) in setup.tracked.iter().enumerate() {
            self.velocity[k] = x.qd[i];
            // J_h·F_L = net torque + friction − disturbance.
            self.torque[k] = sig.torque[i] + sig.friction[i] - setup.disturbance[i];
            self.flow[k] = [sig.q_head[i], sig.q_rod[i]];
            self.spool[k] = [x.spool_head[i], x.spool_rod[i]];
            let (ph, pr) = (x.p_head[i], x.p_rod[i]);
            self.drop[k] = [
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
        self.demand = 0.0;
        for (i, j) in m.joints().iter().enumerate() {
            if j.actuator.is_some() {
                let d = inlet_demand(x.spool_head[i], x.p_head[i], x.spool_rod[i], x.p_rod[i]);
                self.demand = self.demand.max(d);
            }
        }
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

/// The generated plant a run of `setup` under `options` integrates: the one
/// of `options.plants` traced for the setup's plant
/// ([`SimSetup::plant_fingerprint`]), if any.
pub fn plant_code<const N: usize>(
    setup: &SimSetup<N>,
    options: &SimOptions,
) -> Option<&'static CompiledPlant<N>> {
    options.plants.find::<N>(setup.plant_fingerprint?)
}

/// Runs `controller` on the setup's experiment (see the [module docs](crate::sim))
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
    if let Some(code) = plant_code(setup, options) {
        integ = integ.with_compiled(code, setup.plant_params());
    }
    let mut noise = Gaussian::new(options.seed.unwrap_or(setup.experiment.seed));
    // Tracking at the control instants, energies at every step (`merge`).
    let mut coarse = MetricsRecorder::with_parts(setup.metrics.clone(), MetricParts::TRACKING);
    let mut fine = MetricsRecorder::with_parts(setup.metrics.clone(), MetricParts::ENERGY);
    let (mut coarse_data, mut fine_data) = (SampleData::ZERO, SampleData::ZERO);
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
            plant: integ.compiled().map(|c| c.label),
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
                    fine_data.fill_energy(setup, &before, &sig);
                    fine.record(&fine_data.sample(n, ts, &sig));
                    sig_k.get_or_insert(sig);
                    ts += step;
                }
            }
            sig_k.unwrap_or_else(|| integ.signals(&xk, &u))
        } else {
            let sig = integ.signals(&xk, &u);
            fine_data.fill_energy(setup, &xk, &sig);
            fine.record(&fine_data.sample(n, t, &sig));
            sig
        };
        coarse_data.fill_tracking(setup, &xk, &r.q, &tel);
        coarse.record(&coarse_data.sample(n, t, &sig_k));
        observer
            .period(&SimInstant {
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
