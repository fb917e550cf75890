//! The rig's safety layer: what puts the rig into the safe state, and the
//! fault report.
//!
//! The safe state is [`Command::CLOSED`] — both valves of every cylinder
//! closed, the load held — encoded and sent in the same period the fault is
//! detected, then repeated every period of the safe hold; the fault is
//! latched: nothing restarts the controller (a new run is a new process).
//!
//! Triggers ([`Trigger`]), checked every period in this order:
//!
//! 1. bus errors and bus-off (error frames, failed sends);
//! 2. operator stop: the stop signal of a frame (≥ 0.5), or SIGINT/SIGTERM;
//! 3. sensor frames missing (never received within the start-up time) or
//!    stale (older than `rig.sensor_timeout`);
//! 4. sensor values: non-finite; implausible — a pressure below
//!    [`IMPLAUSIBLE_PRESSURE`] (under vacuum), or a position step between two
//!    periods faster than [`PLAUSIBLE_SPEED_FACTOR`] × the joint's
//!    `velocity_limit` (an encoder glitch); a position outside the joint
//!    limits shrunk by `rig.limits.joint_margin`; a pressure above
//!    `rig.limits.max_pressure`;
//! 5. the controller's command not finite.
//!
//! Before the first controller step the measured pose must be within
//! [`DEFAULT_START_TOLERANCE`] of the reference's start ([`Trigger::StartPose`]):
//! the controller never starts with a jump.

use hydrac_core::{Command, Measurement};
use hydrac_spec::Checked;
use hydrac_spec::schema::JointKind;
use serde::Serialize;

use super::codec::{CanMap, Quantity};

/// A measured gauge pressure below this is implausible (absolute vacuum is
/// −0.1 MPa gauge; the rest is sensor tolerance), Pa.
pub const IMPLAUSIBLE_PRESSURE: f64 = -0.5e6;
/// A position step between two periods faster than this multiple of the
/// joint's velocity limit is implausible.
pub const PLAUSIBLE_SPEED_FACTOR: f64 = 5.0;
/// Plausible speed of a revolute joint without a velocity limit, rad/s.
pub const DEFAULT_PLAUSIBLE_SPEED_REVOLUTE: f64 = 5.0;
/// Plausible speed of a prismatic joint without a velocity limit, m/s.
pub const DEFAULT_PLAUSIBLE_SPEED_PRISMATIC: f64 = 1.0;
/// Largest distance between the measured pose and the reference's start at
/// which the controller may start, rad or m.
pub const DEFAULT_START_TOLERANCE: f64 = 0.05;

/// What put the rig into the safe state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// A sensor frame was not received for longer than `rig.sensor_timeout`.
    SensorStale,
    /// A sensor frame never arrived within the start-up time.
    SensorMissing,
    /// A sensor value is NaN or infinite.
    SensorNonFinite,
    /// A sensor value is physically impossible (pressure under vacuum,
    /// position jump).
    Implausible,
    /// A joint left its limits minus `rig.limits.joint_margin`.
    JointLimit,
    /// A chamber pressure exceeds `rig.limits.max_pressure`.
    PressureLimit,
    /// The controller returned a non-finite command.
    ControllerNonFinite,
    /// A bus error (error frame, failed send, socket error).
    BusError,
    /// The CAN controller is bus-off.
    BusOff,
    /// The operator stop signal of a frame.
    OperatorStopFrame,
    /// SIGINT or SIGTERM.
    OperatorStopSignal,
    /// The measured pose is too far from the reference's start.
    StartPose,
}

impl Trigger {
    /// A short, stable code (`sensor_stale`, ...).
    pub fn code(self) -> &'static str {
        match self {
            Trigger::SensorStale => "sensor_stale",
            Trigger::SensorMissing => "sensor_missing",
            Trigger::SensorNonFinite => "sensor_non_finite",
            Trigger::Implausible => "implausible",
            Trigger::JointLimit => "joint_limit",
            Trigger::PressureLimit => "pressure_limit",
            Trigger::ControllerNonFinite => "controller_non_finite",
            Trigger::BusError => "bus_error",
            Trigger::BusOff => "bus_off",
            Trigger::OperatorStopFrame => "operator_stop_frame",
            Trigger::OperatorStopSignal => "operator_stop_signal",
            Trigger::StartPose => "start_pose",
        }
    }
}

/// The fault report: which trigger, where, what value, when.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fault {
    /// The trigger.
    pub trigger: Trigger,
    /// Time since the driver started, s.
    pub time: f64,
    /// The driver's period index.
    pub period: u64,
    /// Experiment time, s, if the controller was running.
    pub experiment_time: Option<f64>,
    /// The joint concerned.
    pub joint: Option<String>,
    /// The frame concerned (`name (0x181)`).
    pub frame: Option<String>,
    /// The quantity (`position`, `head_pressure`, `u_head`, ...).
    pub quantity: Option<String>,
    /// The offending value (SI).
    pub value: Option<f64>,
    /// The limit it crossed (SI).
    pub limit: Option<f64>,
    /// A sentence for the operator.
    pub message: String,
}

impl Fault {
    /// A fault with only a message (time and period are set when latched).
    pub fn new(trigger: Trigger, message: impl Into<String>) -> Self {
        Fault {
            trigger,
            time: 0.0,
            period: 0,
            experiment_time: None,
            joint: None,
            frame: None,
            quantity: None,
            value: None,
            limit: None,
            message: message.into(),
        }
    }

    /// With the joint.
    pub fn joint(mut self, name: &str) -> Self {
        self.joint = Some(name.to_string());
        self
    }

    /// With the frame.
    pub fn frame(mut self, label: String) -> Self {
        self.frame = Some(label);
        self
    }

    /// With the quantity.
    pub fn quantity(mut self, q: &str) -> Self {
        self.quantity = Some(q.to_string());
        self
    }

    /// With the value and the limit.
    pub fn value(mut self, value: f64, limit: Option<f64>) -> Self {
        self.value = Some(value);
        self.limit = limit;
        self
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "FAULT {} at t = {:.4} s (period {}",
            self.trigger.code(),
            self.time,
            self.period
        )?;
        if let Some(t) = self.experiment_time {
            write!(f, ", experiment t = {t:.4} s")?;
        }
        write!(f, "): {}", self.message)
    }
}

/// Per-joint limits of the safety checks.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Joint name.
    pub name: String,
    /// The joint's limits `[lo, hi]`, rad or m.
    pub limits: [f64; 2],
    /// The stop band: the rig stops outside `[lo + margin, hi − margin]`.
    pub margin: f64,
    /// Largest plausible position change per period, rad or m.
    pub max_step: f64,
    /// The position is carried by a signal (checked only then).
    pub position: bool,
    /// The head / rod pressures are carried by signals.
    pub pressures: [bool; 2],
}

/// The configuration of the safety checks.
#[derive(Clone, Debug, PartialEq)]
pub struct SafetyConfig {
    /// Control period, s.
    pub period: f64,
    /// `rig.sensor_timeout`, s.
    pub sensor_timeout: f64,
    /// `rig.limits.max_pressure`, Pa.
    pub max_pressure: f64,
    /// Pressures below this are implausible, Pa.
    pub min_pressure: f64,
    /// Largest start-pose error, rad or m.
    pub start_tolerance: f64,
    /// Per model slot.
    pub joints: Vec<JointLimits>,
}

impl SafetyConfig {
    /// The checks of a checked spec's `rig` section for its CAN map.
    pub fn from_checked(checked: &Checked, map: &CanMap) -> Result<Self, String> {
        let rig = checked
            .spec
            .rig
            .as_ref()
            .ok_or("the spec has no `rig` section")?;
        let period = 1.0 / checked.spec.control.rate.si;
        let margin = rig.limits.joint_margin.map_or(0.0, |m| m.si);
        let joints = checked
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let speed = j.velocity_limit.map_or(
                    match j.kind.value {
                        JointKind::Revolute => DEFAULT_PLAUSIBLE_SPEED_REVOLUTE,
                        JointKind::Prismatic => DEFAULT_PLAUSIBLE_SPEED_PRISMATIC,
                    },
                    |v| PLAUSIBLE_SPEED_FACTOR * v.si,
                );
                JointLimits {
                    name: j.name.value.clone(),
                    limits: [j.limits.value[0].si, j.limits.value[1].si],
                    margin,
                    max_step: speed * period,
                    position: map.find(Quantity::Position(i)).is_some(),
                    pressures: [
                        map.find(Quantity::HeadPressure(i)).is_some(),
                        map.find(Quantity::RodPressure(i)).is_some(),
                    ],
                }
            })
            .collect();
        Ok(SafetyConfig {
            period,
            sensor_timeout: rig.sensor_timeout.si,
            max_pressure: rig.limits.max_pressure.si,
            min_pressure: IMPLAUSIBLE_PRESSURE,
            start_tolerance: DEFAULT_START_TOLERANCE,
            joints,
        })
    }
}

/// The value checks, with the previous measurement for the step check.
#[derive(Clone, Debug)]
pub struct Safety<const N: usize> {
    /// The configuration.
    pub config: SafetyConfig,
    previous: Option<[f64; N]>,
    /// Periods each position has held its previous value (no new sample):
    /// the step check allows the motion of all of them once it changes.
    held: [u32; N],
}

impl<const N: usize> Safety<N> {
    /// Checks with `config`.
    pub fn new(config: SafetyConfig) -> Self {
        Safety {
            config,
            previous: None,
            held: [0; N],
        }
    }

    /// Checks a measurement (non-finite, implausible, joint limits,
    /// pressure limit — the first category that fails is reported);
    /// `periods` is the number of periods since the previous call.
    pub fn check_measurement(&mut self, m: &Measurement<N>, periods: u32) -> Option<Fault> {
        self.check_measurement_timed(m, periods, &[None; N])
    }

    /// [`check_measurement`](Self::check_measurement) where the sensors say
    /// how many of their sample periods lie between this position and the
    /// previous one (`samples[k]`, from the frames' sample counters): the
    /// plausible step is then that many periods' worth, whatever the host's
    /// clock did (a starved host that reads several samples in one period
    /// does not fake a jump; a sensor that sends no new sample moves zero).
    pub fn check_measurement_timed(
        &mut self,
        m: &Measurement<N>,
        periods: u32,
        samples: &[Option<u32>; N],
    ) -> Option<Fault> {
        let joints = &self.config.joints;
        let n = joints.len().min(N);
        let quantities = |k: usize| {
            let j = &joints[k];
            [
                ("position", j.position, m.q[k]),
                ("head_pressure", j.pressures[0], m.p_head[k]),
                ("rod_pressure", j.pressures[1], m.p_rod[k]),
            ]
        };
        for (k, j) in joints.iter().enumerate().take(n) {
            for (q, carried, v) in quantities(k) {
                if carried && !v.is_finite() {
                    return Some(
                        Fault::new(Trigger::SensorNonFinite, format!("{}.{q} is {v}", j.name))
                            .joint(&j.name)
                            .quantity(q)
                            .value(v, None),
                    );
                }
            }
        }
        for (k, j) in joints.iter().enumerate().take(n) {
            for (q, carried, v) in quantities(k).into_iter().skip(1) {
                if carried && v < self.config.min_pressure {
                    return Some(
                        Fault::new(
                            Trigger::Implausible,
                            format!(
                                "{}.{q} = {:.3} MPa is below vacuum (plausible ≥ {:.3} MPa)",
                                j.name,
                                v * 1e-6,
                                self.config.min_pressure * 1e-6
                            ),
                        )
                        .joint(&j.name)
                        .quantity(q)
                        .value(v, Some(self.config.min_pressure)),
                    );
                }
            }
            if let Some(prev) = &self.previous
                && j.position
            {
                let step = (m.q[k] - prev[k]).abs();
                // A value repeated because no new frame came in (a burst
                // after a gap) does not restart the clock: the step since
                // the last new sample may cover every held period, up to the
                // sensor timeout (beyond it the frame is stale anyway).
                let cap = (self.config.sensor_timeout / self.config.period)
                    .ceil()
                    .max(1.0);
                let span = match samples[k] {
                    Some(s) => f64::from(s),
                    None => (f64::from(periods.max(1)) + f64::from(self.held[k])).min(cap + 1.0),
                };
                let allowed = j.max_step * span;
                if step > allowed {
                    self.previous = Some(m.q);
                    return Some(
                        Fault::new(
                            Trigger::Implausible,
                            format!(
                                "{}.position jumped by {step:.6} in {span:.0} period(s) since its last new sample{} (plausible ≤ {allowed:.6}): encoder glitch?",
                                j.name,
                                if samples[k].is_some() { " (by its sample counter)" } else { "" }
                            ),
                        )
                        .joint(&j.name)
                        .quantity("position")
                        .value(m.q[k], Some(allowed)),
                    );
                }
            }
        }
        if let Some(prev) = &self.previous {
            for (k, h) in self.held.iter_mut().enumerate().take(n) {
                *h = if m.q[k] == prev[k] {
                    h.saturating_add(periods.max(1))
                } else {
                    0
                };
            }
        }
        self.previous = Some(m.q);
        for (k, j) in joints.iter().enumerate().take(n) {
            let (lo, hi) = (j.limits[0] + j.margin, j.limits[1] - j.margin);
            let q = m.q[k];
            if j.position && !(lo..=hi).contains(&q) {
                let limit = if q < lo { lo } else { hi };
                return Some(
                    Fault::new(
                        Trigger::JointLimit,
                        format!(
                            "{}.position = {q:.5} is outside [{lo:.5}, {hi:.5}] (limits [{:.5}, {:.5}] minus the margin {:.5})",
                            j.name, j.limits[0], j.limits[1], j.margin
                        ),
                    )
                    .joint(&j.name)
                    .quantity("position")
                    .value(q, Some(limit)),
                );
            }
        }
        for (k, j) in joints.iter().enumerate().take(n) {
            for (q, carried, v) in quantities(k).into_iter().skip(1) {
                if carried && v > self.config.max_pressure {
                    return Some(
                        Fault::new(
                            Trigger::PressureLimit,
                            format!(
                                "{}.{q} = {:.3} MPa exceeds rig.limits.max_pressure {:.3} MPa",
                                j.name,
                                v * 1e-6,
                                self.config.max_pressure * 1e-6
                            ),
                        )
                        .joint(&j.name)
                        .quantity(q)
                        .value(v, Some(self.config.max_pressure)),
                    );
                }
            }
        }
        None
    }

    /// Checks the controller's raw command (before saturation).
    pub fn check_command(&self, c: &Command<N>) -> Option<Fault> {
        for k in 0..N {
            for (q, v) in [("u_head", c.u_head[k]), ("u_rod", c.u_rod[k])] {
                if !v.is_finite() {
                    let name = self
                        .config
                        .joints
                        .get(k)
                        .map_or_else(|| format!("slot {k}"), |j| j.name.clone());
                    return Some(
                        Fault::new(
                            Trigger::ControllerNonFinite,
                            format!("the controller commanded {name}.{q} = {v}"),
                        )
                        .joint(&name)
                        .quantity(q)
                        .value(v, None),
                    );
                }
            }
        }
        None
    }

    /// Checks the start pose against the reference's start for the joints
    /// `tracked` (slots).
    pub fn check_start(
        &self,
        m: &Measurement<N>,
        start: &[f64; N],
        tracked: &[usize],
    ) -> Option<Fault> {
        let tol = self.config.start_tolerance;
        for &k in tracked.iter().filter(|k| **k < N) {
            let e = m.q[k] - start[k];
            if e.abs() > tol {
                let name = self.config.joints.get(k).map_or("?", |j| j.name.as_str());
                return Some(
                    Fault::new(
                        Trigger::StartPose,
                        format!(
                            "{name} is at {:.5}, the experiment starts at {:.5} (|error| {:.5} > {tol:.5}); move the rig to the start pose first",
                            m.q[k], start[k], e.abs()
                        ),
                    )
                    .joint(name)
                    .quantity("position")
                    .value(m.q[k], Some(start[k])),
                );
            }
        }
        None
    }

    /// Forgets the previous measurement (the next step check is skipped).
    pub fn reset(&mut self) {
        self.previous = None;
        self.held = [0; N];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn safety() -> Safety<1> {
        Safety::new(SafetyConfig {
            period: 0.01,
            sensor_timeout: 0.1,
            max_pressure: 20e6,
            min_pressure: 0.0,
            start_tolerance: 0.1,
            joints: vec![JointLimits {
                name: "j".into(),
                limits: [-1.0, 1.0],
                margin: 0.0,
                max_step: 0.01,
                position: true,
                pressures: [false, false],
            }],
        })
    }

    fn at(q: f64) -> Measurement<1> {
        let mut m = Measurement::<1>::ZERO;
        m.q = [q];
        m
    }

    /// A position held for several periods (no new frame) and then updated
    /// in a burst may have moved by all of those periods' motion; a jump
    /// larger than that is still a glitch, and so is one after a fresh sample.
    #[test]
    fn held_samples_extend_the_step_allowance() {
        let mut s = safety();
        assert!(s.check_measurement(&at(0.0), 1).is_none());
        for _ in 0..7 {
            assert!(s.check_measurement(&at(0.0), 1).is_none());
        }
        // 8 periods of 0.009 motion arrive at once.
        assert!(s.check_measurement(&at(0.072), 1).is_none());
        // The next sample is fresh again: one period's step only.
        let f = s.check_measurement(&at(0.09), 1).expect("glitch");
        assert_eq!(f.trigger, Trigger::Implausible);
        // Beyond the sensor timeout the allowance stops growing.
        let mut s = safety();
        for _ in 0..50 {
            assert!(s.check_measurement(&at(0.0), 1).is_none());
        }
        assert!(s.check_measurement(&at(0.2), 1).is_some());
    }
}
