//! The controller interface: one trait and its allocation-free I/O records.
//!
//! Every controller — the direct engine, the generated crates, the baselines —
//! implements [`Controller<N>`] for arrays of `N` joint slots: the model's
//! capacity (the exact joint count in generated code; 2, 4, 6 or 12 at run
//! time), of which the first `dof()` are the spec's joints. The runtime
//! drives it once per control period (zero-order hold): it passes the latest
//! [`Measurement`] and the trajectory's [`Reference`], and gets back the spool
//! [`Command`] plus a fixed-size [`Telemetry`] record for the logs.
//!
//! Conventions (as in DESIGN.md §5–6): SI units; slot `k` is the `k`-th
//! joint of the spec (topological order), driven by its cylinder if it has
//! one; passive joints and unused slots get zero commands. "Head" is the
//! cap-end chamber, "rod" the annulus chamber. Joint
//! positions are rad for revolute and m for prismatic joints, so velocities are
//! rad/s or m/s and joint forces N·m or N. Nothing here allocates or panics.

/// Working mode of a cylinder, as stored in [`Telemetry::mode`]: the head
/// chamber is the working side (the rod chamber is regulated to `p_c`).
pub const MODE_HEAD_WORKING: i8 = 1;
/// Working mode: the rod chamber is the working side (the head is the offside).
pub const MODE_ROD_WORKING: i8 = -1;
/// Working mode: none selected (e.g. a controller without modes, or before the
/// first step).
pub const MODE_NONE: i8 = 0;

/// What the controller receives every control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize> {
    /// Sampling instant, s (experiment time; 0 at the start of a run).
    pub time: f64,
    /// Joint positions from the encoders, rad or m.
    pub q: [f64; N],
    /// Head-chamber (cap-end) pressures, Pa (gauge).
    pub p_head: [f64; N],
    /// Rod-chamber (annulus) pressures, Pa (gauge).
    pub p_rod: [f64; N],
}

impl<const N: usize> Measurement<N> {
    /// All zeros: time 0, every joint at 0 with empty chambers.
    pub const ZERO: Self = Self {
        time: 0.0,
        q: [0.0; N],
        p_head: [0.0; N],
        p_rod: [0.0; N],
    };

    /// True when every number is finite (the rig's plausibility check).
    pub fn is_finite(&self) -> bool {
        self.time.is_finite()
            && all_finite(&self.q)
            && all_finite(&self.p_head)
            && all_finite(&self.p_rod)
    }
}

impl<const N: usize> Default for Measurement<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// The desired joint motion at one instant: position and its time derivatives
/// up to jerk, provided analytically by the trajectory generators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<const N: usize> {
    /// Desired position `q_d`, rad or m.
    pub q: [f64; N],
    /// Desired velocity `q̇_d`, rad/s or m/s.
    pub qd: [f64; N],
    /// Desired acceleration `q̈_d`, rad/s² or m/s².
    pub qdd: [f64; N],
    /// Desired jerk `q⃛_d`, rad/s³ or m/s³.
    pub qddd: [f64; N],
}

impl<const N: usize> Reference<N> {
    /// Rest at position 0.
    pub const ZERO: Self = Self {
        q: [0.0; N],
        qd: [0.0; N],
        qdd: [0.0; N],
        qddd: [0.0; N],
    };

    /// Rest (all derivatives zero) at `q`.
    pub const fn hold(q: [f64; N]) -> Self {
        Self {
            q,
            qd: [0.0; N],
            qdd: [0.0; N],
            qddd: [0.0; N],
        }
    }
}

impl<const N: usize> Default for Reference<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// Spool commands for the two valves of every cylinder, normalized to [−1, 1]
/// (±1 = fully open). Head valve: `u_head > 0` connects supply → head,
/// `u_head < 0` head → tank. Rod valve: `u_rod > 0` connects rod → tank,
/// `u_rod < 0` supply → rod (DESIGN.md §5). Zero closes the valve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<const N: usize> {
    /// Head-valve spool commands, dimensionless in [−1, 1].
    pub u_head: [f64; N],
    /// Rod-valve spool commands, dimensionless in [−1, 1].
    pub u_rod: [f64; N],
}

impl<const N: usize> Command<N> {
    /// Both valves of every cylinder closed: the safe state (the load is held).
    pub const CLOSED: Self = Self {
        u_head: [0.0; N],
        u_rod: [0.0; N],
    };

    /// The command clamped to [−1, 1]; a non-finite entry becomes 0 (closed).
    pub fn saturated(mut self) -> Self {
        for u in self.u_head.iter_mut().chain(self.u_rod.iter_mut()) {
            *u = if u.is_finite() {
                u.clamp(-1.0, 1.0)
            } else {
                0.0
            };
        }
        self
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        all_finite(&self.u_head) && all_finite(&self.u_rod)
    }
}

impl<const N: usize> Default for Command<N> {
    fn default() -> Self {
        Self::CLOSED
    }
}

/// A fixed-size record of the controller's internals for one step, written to
/// the run's log. Controllers fill what they have and leave the rest at 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Telemetry<const N: usize> {
    /// Working mode per cylinder: [`MODE_HEAD_WORKING`] (+1, head works, rod
    /// regulated to `p_c`), [`MODE_ROD_WORKING`] (−1, rod works, head
    /// regulated) or [`MODE_NONE`] (0).
    pub mode: [i8; N],
    /// The controller's joint-velocity estimate `q̇̂`, rad/s or m/s.
    pub qd_est: [f64; N],
    /// Desired cylinder load force `F_Ld = J_h⁻¹·τ_d`, N (positive extends).
    pub force_desired: [f64; N],
    /// Friction estimate `T̂_f` in joint space, N·m or N.
    pub friction_est: [f64; N],
    /// Fast disturbance estimate `d̂1` in joint space, N·m or N.
    pub disturbance_est: [f64; N],
    /// Mechanical parameter estimates `θ̂ = [σ0, σ1, σ2, D_Fn]` per joint
    /// (DESIGN.md §6.6): LuGre bristle stiffness σ0 (N·m/rad or N/m), bristle
    /// damping σ1 and viscous coefficient σ2 (N·m·s/rad or N·s/m), and the
    /// nominal lumped disturbance D_Fn (N·m or N).
    pub theta: [[f64; 4]; N],
    /// Set-point the controller regulated the offside chamber to this
    /// period, Pa (the law raises it above `p_c` where a metering-out valve
    /// needs the drop); 0 where the controller has none (then `p_c` applies).
    pub offside_setpoint: [f64; N],
}

impl<const N: usize> Telemetry<N> {
    /// Everything zero, no mode selected.
    pub const ZERO: Self = Self {
        mode: [MODE_NONE; N],
        qd_est: [0.0; N],
        force_desired: [0.0; N],
        friction_est: [0.0; N],
        disturbance_est: [0.0; N],
        theta: [[0.0; 4]; N],
        offside_setpoint: [0.0; N],
    };
}

impl<const N: usize> Default for Telemetry<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// A controller for a manipulator whose joints fill the first slots of
/// `N`-entry arrays (see the [module docs](self)).
///
/// The runtime calls [`reset`](Controller::reset) once with the first
/// measurement, then [`step`](Controller::step) once per control period with
/// the latest measurement and the reference at the same instant. `step` must
/// not allocate, block or panic; its command is held until the next call.
pub trait Controller<const N: usize> {
    /// Re-initializes every internal state (observers, estimates, filters,
    /// modes) from a measurement taken at rest.
    fn reset(&mut self, m: &Measurement<N>);

    /// Computes the spool commands for this period, and the telemetry record.
    fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>);

    /// A short, stable identifier of the control law, e.g. `"pid"`, `"c1"`.
    fn name(&self) -> &'static str;
}

fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A proportional position controller through the head valve, to check the
    /// trait is usable as a generic bound and as a trait object.
    struct Proportional {
        gain: f64,
        steps: u32,
    }

    impl<const N: usize> Controller<N> for Proportional {
        fn reset(&mut self, _m: &Measurement<N>) {
            self.steps = 0;
        }
        fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
            self.steps += 1;
            let mut c = Command::CLOSED;
            let mut t = Telemetry::ZERO;
            for k in 0..N {
                c.u_head[k] = self.gain * (r.q[k] - m.q[k]);
                t.mode[k] = MODE_HEAD_WORKING;
            }
            (c.saturated(), t)
        }
        fn name(&self) -> &'static str {
            "p"
        }
    }

    fn run<const N: usize, C: Controller<N>>(
        c: &mut C,
        m: &Measurement<N>,
        r: &Reference<N>,
    ) -> Command<N> {
        c.reset(m);
        c.step(m, r).0
    }

    #[test]
    fn trait_is_object_safe_and_generic() {
        let mut p = Proportional {
            gain: 10.0,
            steps: 7,
        };
        let m = Measurement::<2> {
            time: 0.0,
            q: [0.1, 0.0],
            ..Measurement::ZERO
        };
        let r = Reference::hold([0.12, 1.0]);
        let u = run(&mut p, &m, &r);
        assert_eq!(p.steps, 1);
        assert!((u.u_head[0] - 0.2).abs() < 1e-12, "{u:?}");
        assert_eq!(u.u_head[1], 1.0, "saturated");
        let dynamic: &mut dyn Controller<2> = &mut p;
        assert_eq!(dynamic.name(), "p");
        let (_, t) = dynamic.step(&m, &r);
        assert_eq!(t.mode, [MODE_HEAD_WORKING; 2]);
    }

    #[test]
    fn saturation_clamps_and_closes_non_finite() {
        let c = Command::<3> {
            u_head: [2.0, -0.5, f64::NAN],
            u_rod: [-3.0, f64::INFINITY, 0.25],
        };
        assert!(!c.is_finite());
        let s = c.saturated();
        assert_eq!(s.u_head, [1.0, -0.5, 0.0]);
        assert_eq!(s.u_rod, [-1.0, 0.0, 0.25]);
        assert!(s.is_finite());
    }

    #[test]
    fn defaults_are_zero_and_closed() {
        assert_eq!(Command::<4>::default(), Command::CLOSED);
        assert_eq!(Telemetry::<4>::default().mode, [MODE_NONE; 4]);
        assert_eq!(Reference::<4>::default().qddd, [0.0; 4]);
        let m = Measurement::<4>::default();
        assert!(m.is_finite());
        assert!(
            !Measurement::<1> {
                time: f64::NAN,
                ..Measurement::ZERO
            }
            .is_finite()
        );
    }
}
