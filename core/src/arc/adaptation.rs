//! Indirect parameter adaptation (DESIGN §6.6): discrete recursive least
//! squares with forgetting, a covariance bound and projection onto the
//! parameter box.
//!
//! Each estimator fits `y = φᵀ·θ` on filtered signals. It works in
//! **normalized units**: parameter `j` is measured in box widths
//! (`θ̄_j = θ_j / (max_j − min_j)`) and the output in units of the expected
//! residual `δ` (so the `1` in the RLS gain denominator is the residual
//! variance). The covariance `P` is stored in those units, so the spec's Γ0
//! and ρ_M mean the same for every parameter. Per sample:
//!
//! ```text
//! ε  = (y − φᵀθ)/δ                       prediction error, normalized
//! φ̄_j = m_j·φ_j·w_j/δ                    m_j = 1 if θ_j adapts, else 0
//! K  = P·φ̄ / (λ + φ̄ᵀ·P·φ̄)
//! θ̄ ← clamp(θ̄ + K·ε, box)                projection: never leaves the box
//! P' = (P − K·φ̄ᵀ·P)/λ                    (Joseph form, diag ≥ 0, |P_ij| ≤ √(P_ii·P_jj))
//! P ← P' if trace(P') ≤ ρ_M, else P unchanged
//! ```
//!
//! Parameters that do not adapt have zero rows and columns in `P` from the
//! start, so they keep their nominal values exactly, with no branch on a
//! value. The trace bounds the largest eigenvalue, so freezing on the trace
//! is the conservative form of the paper's `λ_max(Γ) ≤ ρ_M` rule (eq. 32).

use crate::scalar::Scalar;

/// The admissible box of one parameter and its nominal (initial) value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamBox {
    /// Lower bound.
    pub min: f64,
    /// Nominal value, the initial estimate (inside `[min, max]`).
    pub nominal: f64,
    /// Upper bound.
    pub max: f64,
    /// Whether the parameter adapts; otherwise it stays at `nominal`.
    pub adapt: bool,
}

impl ParamBox {
    /// A parameter fixed at `v` (box `[v, v]`, not adapted).
    pub const fn fixed(v: f64) -> Self {
        ParamBox {
            min: v,
            nominal: v,
            max: v,
            adapt: false,
        }
    }

    /// An adapted parameter in `[min, max]` starting at `nominal`.
    pub const fn adapted(min: f64, nominal: f64, max: f64) -> Self {
        ParamBox {
            min,
            nominal,
            max,
            adapt: true,
        }
    }

    /// Normalization width `max − min` (1 for a degenerate or fixed box).
    pub fn width(&self) -> f64 {
        let w = self.max - self.min;
        if self.adapt && w > 0.0 { w } else { 1.0 }
    }

    /// 1 when the parameter adapts (and its box is not a point), else 0.
    pub fn mask(&self) -> f64 {
        if self.adapt && self.max > self.min {
            1.0
        } else {
            0.0
        }
    }
}

/// Settings shared by all estimators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptationSettings {
    /// Run the estimators at all; when false every parameter stays nominal.
    pub enabled: bool,
    /// Initial covariance Γ0 (× identity, normalized units).
    pub initial_covariance: f64,
    /// Forgetting factor λ in (0, 1].
    pub forgetting: f64,
    /// Covariance bound ρ_M on trace(P), normalized units.
    pub covariance_bound: f64,
}

impl AdaptationSettings {
    /// No adaptation.
    pub const OFF: Self = AdaptationSettings {
        enabled: false,
        initial_covariance: 0.0,
        forgetting: 1.0,
        covariance_bound: 0.0,
    };
}

/// The nominal estimates of a parameter vector.
pub fn nominal<S: Scalar, const P: usize>(boxes: &[ParamBox; P]) -> [S; P] {
    let mut t = [S::zero(); P];
    for (t, b) in t.iter_mut().zip(boxes) {
        *t = S::from_f64(b.nominal);
    }
    t
}

/// The initial covariance `Γ0·diag(mask)` in normalized units (zero when
/// adaptation is off).
pub fn initial_covariance<S: Scalar, const P: usize>(
    boxes: &[ParamBox; P],
    settings: &AdaptationSettings,
) -> [[S; P]; P] {
    let mut c = [[S::zero(); P]; P];
    if settings.enabled {
        for (j, b) in boxes.iter().enumerate() {
            c[j][j] = S::from_f64(settings.initial_covariance * b.mask());
        }
    }
    c
}

/// Prediction error `(y − φᵀ·θ)` in physical units.
pub fn prediction_error<S: Scalar, const P: usize>(theta: &[S; P], phi: &[S; P], y: S) -> S {
    let mut e = y;
    for (t, p) in theta.iter().zip(phi) {
        e -= *t * *p;
    }
    e
}

/// One RLS step on the sample `(φ, y)`: returns the new estimates (physical
/// units, always inside their boxes) and covariance (normalized units).
/// `residual_scale` is δ, the expected size of `y − φᵀθ` at the true θ.
pub fn rls_update<S: Scalar, const P: usize>(
    theta: &[S; P],
    cov: &[[S; P]; P],
    phi: &[S; P],
    y: S,
    boxes: &[ParamBox; P],
    residual_scale: f64,
    settings: &AdaptationSettings,
) -> ([S; P], [[S; P]; P]) {
    if !settings.enabled {
        return (nominal(boxes), [[S::zero(); P]; P]);
    }
    // A parameter that does not adapt keeps its nominal value and has zero
    // rows and columns in P: reading it as such changes nothing on a state
    // the law reaches ([`initial_covariance`] starts it so and the update
    // keeps it), and leaves a symbolic trace no arithmetic to do for it.
    let mut theta_in = *theta;
    let mut cov_in = *cov;
    for j in 0..P {
        if boxes[j].mask() == 0.0 {
            theta_in[j] = S::from_f64(boxes[j].nominal);
            cov_in[j] = [S::zero(); P];
            for row in cov_in.iter_mut() {
                row[j] = S::zero();
            }
        }
    }
    let (theta, cov) = (&theta_in, &cov_in);
    let inv_delta = 1.0 / residual_scale;
    let eps = prediction_error(theta, phi, y) * S::from_f64(inv_delta);
    let mut phin = [S::zero(); P];
    for j in 0..P {
        phin[j] = phi[j] * S::from_f64(boxes[j].mask() * boxes[j].width() * inv_delta);
    }
    // P·φ̄ (P symmetric, so also (φ̄ᵀP)ᵀ).
    let mut pphi = [S::zero(); P];
    for (i, row) in cov.iter().enumerate() {
        let mut s = S::zero();
        for (c, p) in row.iter().zip(&phin) {
            s += *c * *p;
        }
        pphi[i] = s;
    }
    let lambda = S::from_f64(settings.forgetting);
    let mut den = lambda;
    for (a, b) in phin.iter().zip(&pphi) {
        den += *a * *b;
    }
    let inv_den = S::one() / den;
    let mut out = *theta;
    for j in 0..P {
        let w = boxes[j].width();
        let step = pphi[j] * inv_den * eps * S::from_f64(w);
        out[j] = (theta[j] + step).clamp(S::from_f64(boxes[j].min), S::from_f64(boxes[j].max));
    }
    // Joseph form P' = (A·P·Aᵀ + λ·K·Kᵀ)/λ with A = I − K·φ̄ᵀ: algebraically
    // (P − K·φ̄ᵀ·P)/λ, but a sum of positive semidefinite terms, so P stays
    // symmetric positive semidefinite under rounding even for huge φ̄.
    let mut gain = [S::zero(); P];
    for (g, p) in gain.iter_mut().zip(&pphi) {
        *g = *p * inv_den;
    }
    let mut a = [[S::zero(); P]; P];
    for i in 0..P {
        for j in 0..P {
            let id = if i == j { S::one() } else { S::zero() };
            a[i][j] = id - gain[i] * phin[j];
        }
    }
    let mut ap = [[S::zero(); P]; P];
    for i in 0..P {
        for j in 0..P {
            let mut s = S::zero();
            for k in 0..P {
                s += a[i][k] * cov[k][j];
            }
            ap[i][j] = s;
        }
    }
    let inv_lambda = S::from_f64(1.0 / settings.forgetting);
    let mut next = [[S::zero(); P]; P];
    for i in 0..P {
        for j in i..P {
            let mut s = lambda * gain[i] * gain[j];
            for k in 0..P {
                s += ap[i][k] * a[j][k];
            }
            next[i][j] = s * inv_lambda;
        }
    }
    // Rounding can still leave a direction collapsed by strong excitation
    // slightly negative, and forgetting would grow it: keep the diagonal
    // ≥ 0 and every covariance within Cauchy–Schwarz, |P_ij| ≤ √(P_ii·P_jj).
    let mut trace = S::zero();
    for (i, row) in next.iter_mut().enumerate() {
        row[i] = row[i].max(S::zero());
        trace += row[i];
    }
    for i in 0..P {
        for j in (i + 1)..P {
            let r = (next[i][i] * next[j][j]).sqrt();
            next[i][j] = next[i][j].clamp(-r, r);
            next[j][i] = next[i][j];
        }
    }
    let bound = S::from_f64(settings.covariance_bound);
    let mut cov_out = *cov;
    for i in 0..P {
        for j in 0..P {
            cov_out[i][j] = S::select_ge(bound, trace, next[i][j], cov[i][j]);
        }
    }
    (out, cov_out)
}

/// Trace of a covariance (normalized units).
pub fn trace<S: Scalar, const P: usize>(cov: &[[S; P]; P]) -> S {
    let mut t = S::zero();
    for (i, row) in cov.iter().enumerate() {
        t += row[i];
    }
    t
}
