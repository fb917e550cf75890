//! Exact discretizations of the second-order system
//! `ẍ + 2ζω·ẋ + ω²·x = ω²·u` that the control law uses three times:
//!
//! - the velocity estimator (tracking differentiator) on the encoder,
//!   `x → q`, `ẋ → q̇̂` (ω = 2π·bandwidth, ζ from the spec);
//! - the regressor filter `H_f(s) = ω_f²/(s+ω_f)²` of the indirect
//!   adaptation (ζ = 1): `x = H_f[u]` and `ẋ = s·H_f[u]`, so derivatives of
//!   measured signals are never formed;
//! - the spool model of each valve (ω, ζ of the valve), driven by the held
//!   spool command, to know the actual opening during the last period.
//!
//! State space `d/dt [x, ẋ] = A·[x, ẋ] + B·u` with `A = [[0, 1], [−ω², −2ζω]]`,
//! `B = [0, ω²]`. The coefficients are computed once, in `f64`, from the
//! matrix exponential of an augmented system (scaling and squaring), and are
//! exact for an input that is **linear between samples** (first-order hold,
//! [`SecondOrderFilter::step`]) or **held** (zero-order hold,
//! [`SecondOrderFilter::step_held`]). The first-order hold is what a sampled
//! encoder signal looks like between samples; it makes the velocity estimate
//! exact (after the transient) for ramps, with no half-period lag.

use crate::scalar::Scalar;

/// State of one filtered channel: the output `x`, its rate `ẋ`, and the input
/// of the previous sample (the start of the hold interval).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterState<S> {
    /// Filtered value `x` (for the velocity estimator: the position estimate).
    pub value: S,
    /// Its time derivative `ẋ` (for the velocity estimator: `q̇̂`).
    pub rate: S,
    /// The input at the previous sample.
    pub input: S,
}

impl<S: Scalar> FilterState<S> {
    /// All zero.
    pub fn zero() -> Self {
        FilterState {
            value: S::zero(),
            rate: S::zero(),
            input: S::zero(),
        }
    }

    /// At rest on a constant input `u`: `x = u`, `ẋ = 0` (as if `u` had been
    /// applied forever).
    pub fn at_rest(u: S) -> Self {
        FilterState {
            value: u,
            rate: S::zero(),
            input: u,
        }
    }
}

/// Discrete coefficients of `ẍ + 2ζω·ẋ + ω²·x = ω²·u` at period `T`:
/// `x[k] = Φ·x[k−1] + Γ_hold·u[k−1] + Γ_ramp·(u[k] − u[k−1])`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondOrderFilter {
    /// Natural frequency ω, rad/s.
    pub omega: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Sampling period T, s.
    pub period: f64,
    /// Transition matrix `Φ = e^{A·T}`.
    pub phi: [[f64; 2]; 2],
    /// `Γ_hold = ∫₀ᵀ e^{A·s}·B ds`: response to the input held over the period.
    pub hold: [f64; 2],
    /// `Γ_ramp = ∫₀ᵀ e^{A·s}·B·(T − s)/T ds`: response to the input's change
    /// over the period when it varies linearly.
    pub ramp: [f64; 2],
}

impl SecondOrderFilter {
    /// Coefficients for natural frequency `omega` (rad/s, > 0), damping `zeta`
    /// (≥ 0) and period `period` (s, > 0).
    pub fn new(omega: f64, zeta: f64, period: f64) -> Self {
        // Work in the scaled state [x, ẋ/ω] (well conditioned: every entry of
        // the generator is O(ωT)), augmented with [w, v], ẇ = v/T (w the
        // input, linear over the period), v̇ = 0.
        let wt = omega * period;
        let mut m = [[0.0; 4]; 4];
        m[0][1] = wt;
        m[1][0] = -wt;
        m[1][1] = -2.0 * zeta * wt;
        m[1][2] = wt;
        m[2][3] = 1.0;
        let e = expm4(&m);
        // Back to [x, ẋ]: Φ = D·Φ̃·D⁻¹, Γ = D·Γ̃ with D = diag(1, ω).
        SecondOrderFilter {
            omega,
            zeta,
            period,
            phi: [[e[0][0], e[0][1] / omega], [e[1][0] * omega, e[1][1]]],
            hold: [e[0][2], e[1][2] * omega],
            ramp: [e[0][3], e[1][3] * omega],
        }
    }

    /// One period with the input varying linearly from the stored previous
    /// input to `u` (first-order hold); stores `u` as the new previous input.
    #[inline]
    pub fn step<S: Scalar>(&self, s: &FilterState<S>, u: S) -> FilterState<S> {
        ramp_step(&self.ramp_coefficients(), s, u)
    }

    /// The coefficients of [`step`](Self::step) in the order
    /// [`ramp_step`] reads them: `[Φ₀₀, Φ₀₁, Γ_hold₀, Γ_ramp₀, Φ₁₀, Φ₁₁,
    /// Γ_hold₁, Γ_ramp₁]`.
    #[inline]
    pub fn ramp_coefficients(&self) -> [f64; 8] {
        [
            self.phi[0][0],
            self.phi[0][1],
            self.hold[0],
            self.ramp[0],
            self.phi[1][0],
            self.phi[1][1],
            self.hold[1],
            self.ramp[1],
        ]
    }

    /// One period with the stored input held constant (zero-order hold, as
    /// for a spool command); the stored input is kept.
    #[inline]
    pub fn step_held<S: Scalar>(&self, s: &FilterState<S>) -> FilterState<S> {
        let c = |a: f64| S::from_f64(a);
        FilterState {
            value: c(self.phi[0][0]) * s.value
                + c(self.phi[0][1]) * s.rate
                + c(self.hold[0]) * s.input,
            rate: c(self.phi[1][0]) * s.value
                + c(self.phi[1][1]) * s.rate
                + c(self.hold[1]) * s.input,
            input: s.input,
        }
    }
}

/// One first-order-hold period ([`SecondOrderFilter::step`]) with the
/// coefficients `k` of [`SecondOrderFilter::ramp_coefficients`]: the one
/// place the filter equation is written.
#[inline]
pub fn ramp_step<S: Scalar>(k: &[f64; 8], s: &FilterState<S>, u: S) -> FilterState<S> {
    let du = u - s.input;
    let c = |a: f64| S::from_f64(a);
    FilterState {
        value: c(k[0]) * s.value + c(k[1]) * s.rate + c(k[2]) * s.input + c(k[3]) * du,
        rate: c(k[4]) * s.value + c(k[5]) * s.rate + c(k[6]) * s.input + c(k[7]) * du,
        input: u,
    }
}

/// A bank of filters with the same coefficients `k`
/// ([`SecondOrderFilter::ramp_coefficients`]), one period: `next[j]` from
/// `prev[j]` and its new input, already stored in `next[j].input`
/// ([`ramp_step`] per element; extra elements of the longer slice are
/// left alone).
///
/// Generated controllers call this for their regressor and measurement
/// filters instead of unrolling dozens of identical updates: a straight-line
/// step runs at the speed its machine code is fetched, and one loop here is
/// a few hundred bytes where the unrolled updates were kilobytes. It is
/// never inlined, for the same reason.
#[inline(never)]
pub fn ramp_step_bank(k: &[f64; 8], prev: &[FilterState<f64>], next: &mut [FilterState<f64>]) {
    for (p, n) in prev.iter().zip(next.iter_mut()) {
        *n = ramp_step(k, p, n.input);
    }
}

/// `e^M` of a 4×4 matrix by scaling and squaring with a degree-18 Taylor
/// polynomial (relative error near machine precision for the well-scaled
/// generators used here).
fn expm4(m: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let norm = m
        .iter()
        .map(|r| r.iter().map(|x| libm::fabs(*x)).sum::<f64>())
        .fold(0.0, f64::max);
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.25 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let mut a = *m;
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    // Horner: I + A(I + A/2(I + A/3(...))).
    let mut e = identity4();
    for k in (1..=18).rev() {
        let mut t = mul4(&a, &e);
        for row in t.iter_mut() {
            for x in row.iter_mut() {
                *x /= k as f64;
            }
        }
        e = t;
        for (i, row) in e.iter_mut().enumerate() {
            row[i] += 1.0;
        }
    }
    for _ in 0..squarings {
        e = mul4(&e, &e);
    }
    e
}

fn identity4() -> [[f64; 4]; 4] {
    let mut e = [[0.0; 4]; 4];
    for (i, row) in e.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    e
}

fn mul4(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = [[0.0; 4]; 4];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critically_damped_step_matches_closed_form() {
        // ζ = 1: step response x(t) = 1 − (1 + ωt)e^{−ωt}, ẋ = ω²t·e^{−ωt}.
        let (w, t) = (40.0, 1.0 / 300.0);
        let f = SecondOrderFilter::new(w, 1.0, t);
        let mut s = FilterState::at_rest(0.0);
        s.input = 1.0; // held step applied at t = 0
        for k in 1..=50 {
            s = f.step_held(&s);
            let tk = k as f64 * t;
            let x = 1.0 - (1.0 + w * tk) * libm::exp(-w * tk);
            let xd = w * w * tk * libm::exp(-w * tk);
            assert!((s.value - x).abs() < 1e-13, "k {k}");
            assert!((s.rate - xd).abs() < 1e-11, "k {k}");
        }
    }

    #[test]
    fn first_order_hold_is_exact_for_ramps() {
        let f = SecondOrderFilter::new(2.0 * core::f64::consts::PI * 25.0, 0.9, 1.0 / 300.0);
        let mut s = FilterState::at_rest(0.0);
        let v = 0.37;
        for k in 1..=600 {
            s = f.step(&s, v * k as f64 / 300.0);
        }
        // Steady state on a ramp: ẋ = v exactly, x lags by 2ζv/ω.
        assert!((s.rate - v).abs() < 1e-9, "{}", s.rate);
        let lag = 2.0 * 0.9 * v / f.omega;
        assert!((s.value - (2.0 * v - lag)).abs() < 1e-9);
        // At rest stays at rest.
        let r = f.step(&FilterState::at_rest(3.0), 3.0);
        assert!((r.value - 3.0).abs() < 1e-14 && r.rate.abs() < 1e-12);
    }
}
