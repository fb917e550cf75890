//! Static hydraulic quantities of one cylinder and its valves: orifice
//! coefficients, force capacity and chamber stiffness.
//!
//! Pressures in Pa, flows in m³/s, forces in N, bulk modulus in Pa.

use crate::cylinder::CylinderGeometry;
use crate::scalar::Scalar;

/// Turbulent-orifice coefficient `k = Q_rated / √Δp_rated` of one metering edge,
/// so that `Q = k·u·√Δp`; in m³/(s·√Pa).
pub fn orifice_coefficient(rated_flow: f64, rated_drop: f64) -> f64 {
    rated_flow / libm::sqrt(rated_drop)
}

/// Largest pushing force `A_i·P_s − A_o·P_t` (head side at supply, rod side at
/// tank), N.
pub fn max_extend_force(g: &CylinderGeometry, supply: f64, tank: f64) -> f64 {
    g.head_area() * supply - g.rod_side_area() * tank
}

/// Largest pulling force, as a positive magnitude: `A_o·P_s − A_i·P_t` (rod side
/// at supply, head side at tank), N.
pub fn max_retract_force(g: &CylinderGeometry, supply: f64, tank: f64) -> f64 {
    g.rod_side_area() * supply - g.head_area() * tank
}

/// Hydraulic stiffness of the two trapped chambers at piston position `y`,
/// `β·(A_i²/V_i + A_o²/V_o)`, N/m. It sets the hydraulic natural frequency
/// with the reflected load mass.
pub fn chamber_stiffness<S: Scalar>(g: &CylinderGeometry, bulk_modulus: S, y: S) -> S {
    let ai = S::from_f64(g.head_area());
    let ao = S::from_f64(g.rod_side_area());
    bulk_modulus * (ai * ai / g.head_volume(y) + ao * ao / g.rod_volume(y))
}

/// Axial piston force `F_L = A_i·P_i − A_o·P_o`, N (positive extends).
#[inline]
pub fn cylinder_force<S: Scalar>(g: &CylinderGeometry, p_head: S, p_rod: S) -> S {
    S::from_f64(g.head_area()) * p_head - S::from_f64(g.rod_side_area()) * p_rod
}

/// One proportional metering edge (DESIGN §5): orifice coefficient, spool
/// dynamics and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Valve {
    /// Orifice coefficient `k = Q_rated/√Δp_rated`, m³/(s·√Pa); see
    /// [`orifice_coefficient`].
    pub coefficient: f64,
    /// Spool natural frequency ω, rad/s (2π × the bandwidth in Hz).
    pub natural_frequency: f64,
    /// Spool damping ratio ζ.
    pub damping: f64,
    /// Largest command magnitude (fraction of full opening), ≤ 1.
    pub saturation: f64,
    /// Spool overlap as a fraction of full stroke (0 for none).
    pub deadband: f64,
    /// Pressure drop below which the orifice flow is laminar, Pa (> 0).
    pub laminar_drop: f64,
}

impl Valve {
    /// A valve from its datasheet: rated flow at the rated drop per edge,
    /// bandwidth in Hz, damping ratio, saturation, deadband and laminar drop.
    pub fn from_rating(
        rated_flow: f64,
        rated_drop: f64,
        bandwidth_hz: f64,
        damping: f64,
        saturation: f64,
        deadband: f64,
        laminar_drop: f64,
    ) -> Self {
        Valve {
            coefficient: orifice_coefficient(rated_flow, rated_drop),
            natural_frequency: 2.0 * core::f64::consts::PI * bandwidth_hz,
            damping,
            saturation,
            deadband,
            laminar_drop,
        }
    }

    /// The command limited to `[−saturation, saturation]`.
    #[inline]
    pub fn saturate<S: Scalar>(&self, u: S) -> S {
        let s = S::from_f64(self.saturation);
        u.clamp(-s, s)
    }

    /// Effective metering opening of spool position `x`: zero inside the
    /// overlap `|x| ≤ d`, then linear to ±1 at `x = ±1`:
    /// `(x − clamp(x, −d, d))/(1 − d)`.
    #[inline]
    pub fn opening<S: Scalar>(&self, x: S) -> S {
        if self.deadband == 0.0 {
            return x;
        }
        let d = S::from_f64(self.deadband);
        (x - x.clamp(-d, d)) / S::from_f64(1.0 - self.deadband)
    }

    /// Spool acceleration of the second-order model
    /// `ẍ_v = ω²·(sat(u) − x_v) − 2ζω·ẋ_v`.
    #[inline]
    pub fn spool_acceleration<S: Scalar>(&self, x: S, x_rate: S, u: S) -> S {
        let w = self.natural_frequency;
        S::from_f64(w * w) * (self.saturate(u) - x) - S::from_f64(2.0 * self.damping * w) * x_rate
    }

    /// Flow INTO the head chamber `Q_i` through the head valve at spool
    /// position `x`: `x > 0` connects supply → head, `x < 0` head → tank;
    /// `Q_i = k·opening(x)·φ(Δp)` with the regularized root φ of
    /// [`regularized_sqrt`].
    #[inline]
    pub fn head_flow<S: Scalar>(&self, x: S, supply: S, p_head: S, tank: S) -> S {
        let dp = S::select_ge(x, S::zero(), supply - p_head, p_head - tank);
        S::from_f64(self.coefficient) * self.opening(x) * regularized_sqrt(dp, self.laminar_drop)
    }

    /// Flow OUT OF the rod chamber `Q_o` through the rod valve at spool
    /// position `x`: `x > 0` connects rod → tank, `x < 0` supply → rod (then
    /// `Q_o < 0`).
    #[inline]
    pub fn rod_flow<S: Scalar>(&self, x: S, supply: S, p_rod: S, tank: S) -> S {
        let dp = S::select_ge(x, S::zero(), p_rod - tank, supply - p_rod);
        S::from_f64(self.coefficient) * self.opening(x) * regularized_sqrt(dp, self.laminar_drop)
    }

    /// Head spool command for a desired head flow `q` (DESIGN §6.5):
    /// `q/(k·√max(P_s − P_i, Δp_min))` for `q ≥ 0`, else
    /// `q/(k·√max(P_i − P_t, Δp_min))`; saturated.
    #[inline]
    pub fn head_command<S: Scalar>(&self, q: S, supply: S, p_head: S, tank: S, dp_min: f64) -> S {
        let dp = S::select_ge(q, S::zero(), supply - p_head, p_head - tank);
        self.saturate(q / (S::from_f64(self.coefficient) * dp.max(S::from_f64(dp_min)).sqrt()))
    }

    /// Rod spool command for a desired rod outflow `q` (DESIGN §6.5):
    /// `q/(k·√max(P_o − P_t, Δp_min))` for `q ≥ 0`, else
    /// `q/(k·√max(P_s − P_o, Δp_min))`; saturated.
    #[inline]
    pub fn rod_command<S: Scalar>(&self, q: S, supply: S, p_rod: S, tank: S, dp_min: f64) -> S {
        let dp = S::select_ge(q, S::zero(), p_rod - tank, supply - p_rod);
        self.saturate(q / (S::from_f64(self.coefficient) * dp.max(S::from_f64(dp_min)).sqrt()))
    }
}

/// Regularized signed square root `φ(Δp)`: `sign(Δp)·√|Δp|` for
/// `|Δp| ≥ p_l`, and below it the odd cubic
/// `Δp·(5 − (Δp/p_l)²)/(4·√p_l)`, which matches value and slope at `±p_l`
/// (so the orifice flow is C¹ in Δp in both directions) and is monotone.
/// `laminar_drop` is `p_l` in Pa (> 0).
#[inline]
pub fn regularized_sqrt<S: Scalar>(dp: S, laminar_drop: f64) -> S {
    let pl = S::from_f64(laminar_drop);
    let a = dp.abs();
    // Turbulent: Δp/√|Δp|, with the root floored so it is finite at Δp = 0.
    let turbulent = dp / a.max(pl).sqrt();
    let r = dp / pl;
    let laminar = dp * (S::from_f64(5.0) - r * r) / S::from_f64(4.0 * libm::sqrt(laminar_drop));
    S::select_ge(a, pl, turbulent, laminar)
}

/// Turbulent orifice flow `k·x·φ(Δp)` of one edge with opening `x` and drop
/// `Δp` (regularized below `laminar_drop`, see [`regularized_sqrt`]).
#[inline]
pub fn orifice_flow<S: Scalar>(coefficient: f64, x: S, dp: S, laminar_drop: f64) -> S {
    S::from_f64(coefficient) * x * regularized_sqrt(dp, laminar_drop)
}

/// Internal (cross-piston) leakage head → rod, `C_l·(P_i − P_o)`, m³/s.
#[inline]
pub fn leakage_flow<S: Scalar>(coefficient: f64, p_head: S, p_rod: S) -> S {
    leakage_flow_with(S::from_f64(coefficient), p_head, p_rod)
}

/// [`leakage_flow`] with the coefficient given as a number of `S` (a
/// simulated plant's, an input of the generated plant).
#[inline]
pub fn leakage_flow_with<S: Scalar>(coefficient: S, p_head: S, p_rod: S) -> S {
    coefficient * (p_head - p_rod)
}

/// Chamber volumes at piston position `y`, each clamped to at least its
/// minimum: `(max(V_i0 + A_i·y, V_i,min), max(V_o0 + A_o·(s − y), V_o,min))`.
#[inline]
pub fn clamped_volumes<S: Scalar>(
    g: &CylinderGeometry,
    y: S,
    min_head: f64,
    min_rod: f64,
) -> (S, S) {
    (
        g.head_volume(y).max(S::from_f64(min_head)),
        g.rod_volume(y).max(S::from_f64(min_rod)),
    )
}

/// Chamber pressure derivatives (DESIGN §5, the paper's convention):
/// `Ṗ_i = β/V_i·(Q_i − A_i·ẏ − Q_leak)`, `Ṗ_o = β/V_o·(A_o·ẏ − Q_o + Q_leak)`
/// with `Q_i` the flow into the head, `Q_o` the flow out of the rod chamber,
/// `Q_leak` head → rod and the volumes as given (clamp them first with
/// [`clamped_volumes`]). Returns `(Ṗ_i, Ṗ_o)` in Pa/s.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn chamber_pressure_rates<S: Scalar>(
    g: &CylinderGeometry,
    bulk_modulus: S,
    v_head: S,
    v_rod: S,
    y_rate: S,
    q_head: S,
    q_rod: S,
    q_leak: S,
) -> (S, S) {
    let ai = S::from_f64(g.head_area());
    let ao = S::from_f64(g.rod_side_area());
    (
        bulk_modulus / v_head * (q_head - ai * y_rate - q_leak),
        bulk_modulus / v_rod * (ao * y_rate - q_rod + q_leak),
    )
}

/// Cavitation limit on a pressure derivative: at or below zero pressure the
/// pressure may not fall further, `dp` if `p ≥ 0`, else `max(dp, 0)`. The
/// integrator also clamps `P ≥ 0`.
#[inline]
pub fn cavitation_limit<S: Scalar>(p: S, dp: S) -> S {
    S::select_ge(p, S::zero(), dp, dp.max(S::zero()))
}

/// The hydraulic power unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Supply {
    /// Constant supply pressure, Pa.
    ConstantPressure(f64),
    /// Ideal load-sensing pump: highest inlet demand plus `margin`, limited
    /// to `max_pressure` (Pa).
    LoadSensing {
        /// Pressure margin above the highest demand, Pa.
        margin: f64,
        /// Relief pressure, Pa.
        max_pressure: f64,
    },
}

impl Supply {
    /// Supply pressure given the highest chamber pressure fed from supply
    /// (`demand`, ignored by the constant-pressure supply):
    /// `min(demand + margin, max_pressure)` for load sensing.
    #[inline]
    pub fn pressure<S: Scalar>(&self, demand: S) -> S {
        match *self {
            Supply::ConstantPressure(p) => S::from_f64(p),
            Supply::LoadSensing {
                margin,
                max_pressure,
            } => (demand + S::from_f64(margin)).min(S::from_f64(max_pressure)),
        }
    }

    /// The highest pressure this supply can deliver, Pa.
    pub fn max_pressure(&self) -> f64 {
        match *self {
            Supply::ConstantPressure(p) => p,
            Supply::LoadSensing { max_pressure, .. } => max_pressure,
        }
    }
}

/// Load-sensing demand of one cylinder: the pressure of each chamber that
/// its valve connects to supply (head when `x_head ≥ 0`, rod when
/// `x_rod < 0`), the larger of the two, 0 when neither is fed.
#[inline]
pub fn inlet_demand<S: Scalar>(x_head: S, p_head: S, x_rod: S, p_rod: S) -> S {
    let head = S::select_ge(x_head, S::zero(), p_head, S::zero());
    let rod = S::select_ge(x_rod, S::zero(), S::zero(), p_rod);
    head.max(rod)
}

/// Flow drawn from supply by one cylinder: `Q_i` when the head edge is open
/// to supply (`x_head ≥ 0`) plus `−Q_o` when the rod edge is (`x_rod < 0`).
#[inline]
pub fn supply_flow<S: Scalar>(x_head: S, q_head: S, x_rod: S, q_rod: S) -> S {
    S::select_ge(x_head, S::zero(), q_head, S::zero())
        + S::select_ge(x_rod, S::zero(), S::zero(), -q_rod)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::derivative;

    fn valve() -> Valve {
        // 40 L/min at 35 bar, 60 Hz, ζ 0.7, laminar below 0.5 bar.
        Valve::from_rating(40.0 / 60_000.0, 35e5, 60.0, 0.7, 1.0, 0.0, 0.5e5)
    }

    #[test]
    fn regularized_root_is_c1_and_exact_outside() {
        let pl = 0.5e5;
        for dp in [-3e6, -pl * 1.0001, pl * 1.0001, 2e5, 1e7] {
            let want = if dp >= 0.0 {
                libm::sqrt(dp)
            } else {
                -libm::sqrt(-dp)
            };
            assert!((regularized_sqrt(dp, pl) - want).abs() < 1e-12 * want.abs());
        }
        assert_eq!(regularized_sqrt(0.0, pl), 0.0);
        // Value and slope continuous at ±p_l.
        for edge in [pl, -pl] {
            let lo = derivative(|x| regularized_sqrt(x, pl), edge * (1.0 - 1e-12));
            let hi = derivative(|x| regularized_sqrt(x, pl), edge * (1.0 + 1e-12));
            assert!((lo.0 - hi.0).abs() < 1e-6, "{lo:?} {hi:?}");
            assert!((lo.1 - hi.1).abs() < 1e-9 * hi.1.abs(), "{lo:?} {hi:?}");
            assert!((hi.1 - 0.5 / libm::sqrt(pl)).abs() < 1e-12);
        }
        // Odd.
        assert_eq!(regularized_sqrt(1e4, pl), -regularized_sqrt(-1e4, pl));
    }

    #[test]
    fn metering_edges_follow_the_sign_conventions() {
        let v = valve();
        let (ps, pt) = (10e6, 0.1e6);
        let k = v.coefficient;
        // Head open to supply: flow into head.
        let qi = v.head_flow(0.5, ps, 4e6, pt);
        assert!((qi - k * 0.5 * libm::sqrt(6e6)).abs() < 1e-15);
        // Head open to tank: flow out of head (negative).
        let qi = v.head_flow(-0.5, ps, 4e6, pt);
        assert!((qi + k * 0.5 * libm::sqrt(3.9e6)).abs() < 1e-15);
        // Rod open to tank: flow out of rod (positive).
        let qo = v.rod_flow(1.0, ps, 2e6, pt);
        assert!((qo - k * libm::sqrt(1.9e6)).abs() < 1e-15);
        // Rod open to supply: flow into rod (negative).
        let qo = v.rod_flow(-1.0, ps, 2e6, pt);
        assert!((qo + k * libm::sqrt(8e6)).abs() < 1e-15);
        // Rated flow at rated drop.
        assert!((v.head_flow(1.0, 35e5, 0.0, 0.0) - 40.0 / 60_000.0).abs() < 1e-15);
    }

    #[test]
    fn flow_to_spool_inverts_flow() {
        let v = valve();
        let (ps, pt, dpmin) = (10e6, 0.1e6, 0.5e6);
        for (q, pi) in [(2e-4, 4e6), (-3e-4, 4e6), (1e-5, 9.9e6)] {
            let u = v.head_command(q, ps, pi, pt, dpmin);
            let dp = if q >= 0.0 { ps - pi } else { pi - pt };
            if dp >= dpmin {
                assert!(
                    (v.head_flow(u, ps, pi, pt) - q).abs() < 1e-12 * q.abs(),
                    "q = {q}"
                );
            } else {
                assert!((u - q / (v.coefficient * libm::sqrt(dpmin))).abs() < 1e-15);
            }
            let uo = v.rod_command(q, ps, pi, pt, dpmin);
            let dpo = if q >= 0.0 { pi - pt } else { ps - pi };
            if dpo >= dpmin {
                assert!((v.rod_flow(uo, ps, pi, pt) - q).abs() < 1e-12 * q.abs());
            }
        }
        assert_eq!(v.head_command(1.0, ps, 0.0, pt, dpmin), 1.0);
        assert_eq!(v.rod_command(-1.0, ps, 0.0, pt, dpmin), -1.0);
    }

    #[test]
    fn chamber_rates_conserve_volume() {
        let g = CylinderGeometry {
            bore: 0.063,
            rod: 0.035,
            stroke: 0.35,
            dead_volume_head: 1.2e-4,
            dead_volume_rod: 1.0e-4,
            retracted_length: 0.5,
        };
        let beta = 0.9e9;
        let (vi, vo) = clamped_volumes(&g, 0.1, 1e-5, 1e-5);
        assert!((vi - (1.2e-4 + g.head_area() * 0.1)).abs() < 1e-18);
        // Flow exactly matching the piston motion keeps pressures constant.
        let yd = 0.05;
        let (dpi, dpo) = chamber_pressure_rates(
            &g,
            beta,
            vi,
            vo,
            yd,
            g.head_area() * yd,
            g.rod_side_area() * yd,
            0.0,
        );
        assert!(dpi.abs() < 1e-6 && dpo.abs() < 1e-6);
        // Blocked ports, piston extending: head pressure falls, rod rises.
        let (dpi, dpo) = chamber_pressure_rates(&g, beta, vi, vo, yd, 0.0, 0.0, 0.0);
        assert!((dpi + beta / vi * g.head_area() * yd).abs() < 1e-3);
        assert!((dpo - beta / vo * g.rod_side_area() * yd).abs() < 1e-3);
        // Leakage head → rod.
        let ql = leakage_flow(1e-13, 5e6, 1e6);
        assert!((ql - 4e-7).abs() < 1e-20);
        let (dpi, dpo) = chamber_pressure_rates(&g, beta, vi, vo, 0.0, 0.0, 0.0, ql);
        assert!((dpi + beta / vi * ql).abs() < 1e-6 && (dpo - beta / vo * ql).abs() < 1e-6);
        // Clamp at the ends.
        let (vi, _) = clamped_volumes(&g, -10.0, 1e-5, 1e-5);
        assert_eq!(vi, 1e-5);
        assert_eq!(cavitation_limit(-1.0, -5.0), 0.0);
        assert_eq!(cavitation_limit(-1.0, 5.0), 5.0);
        assert_eq!(cavitation_limit(1.0, -5.0), -5.0);
        assert!(
            (cylinder_force(&g, 1e6, 1e6) - (g.head_area() - g.rod_side_area()) * 1e6).abs() < 1e-9
        );
    }

    #[test]
    fn supplies_and_demand() {
        let ls = Supply::LoadSensing {
            margin: 1.5e6,
            max_pressure: 20e6,
        };
        assert_eq!(ls.pressure(5e6), 6.5e6);
        assert_eq!(ls.pressure(19e6), 20e6);
        assert_eq!(Supply::ConstantPressure(10e6).pressure(3e6), 10e6);
        assert_eq!(inlet_demand(0.3, 4e6, 0.2, 9e6), 4e6);
        assert_eq!(inlet_demand(-0.3, 4e6, -0.2, 9e6), 9e6);
        assert_eq!(inlet_demand(-0.3, 4e6, 0.2, 9e6), 0.0);
        assert!((supply_flow(0.3, 1e-4, -0.2, -2e-4) - 3e-4).abs() < 1e-18);
        assert_eq!(supply_flow(-0.3, -1e-4, 0.2, 2e-4), 0.0);
    }

    #[test]
    fn spool_model_and_deadband() {
        let v = valve();
        let w = v.natural_frequency;
        assert!((w - 2.0 * core::f64::consts::PI * 60.0).abs() < 1e-12);
        assert!((v.spool_acceleration(0.2, 0.0, 2.0) - w * w * 0.8).abs() < 1e-9);
        assert!((v.spool_acceleration(0.0, 1.0, 0.0) + 2.0 * 0.7 * w).abs() < 1e-9);
        let d = Valve { deadband: 0.1, ..v };
        assert_eq!(d.opening(0.05), 0.0);
        assert!((d.opening(1.0) - 1.0).abs() < 1e-15);
        assert!((d.opening(-0.55) + 0.5).abs() < 1e-15);
    }
}
