//! Designing a triangle mount: pivots `(a, b, φ)` for a cylinder of given
//! stroke and retracted length that move a joint over its range, and the
//! one pivot to move when a mount does not fit.
//!
//! A triangle mount has `x² = a² + b² − 2ab·cos θ` with `θ = q + φ` the
//! angle between the pivot arms. Over `θ ∈ (0, π)` the length grows with θ
//! (J_h = dx/dq = ab·sin θ/x > 0); over `(π, 2π)` it shrinks. For a joint
//! range of width Δ < π and a window `[θ1, θ1 + Δ]`, asking the cylinder to
//! be `x1` long at one end and `x2` at the other fixes
//!
//! ```text
//! ab      = (x2² − x1²) / (2·(cos θ1 − cos(θ1 + Δ)))
//! a² + b² = x1² + 2ab·cos θ1        (real a, b need a² + b² ≥ 2ab)
//! ```
//!
//! so the design has one free choice, the window's start θ1. [`propose_triangle`]
//! scans it and keeps the feasible window with the largest least leverage
//! `min |J_h|` over the range (the joint's weakest pose), away from the dead
//! points θ = 0, π by [`DEAD_POINT_CLEARANCE`].

use crate::mounting::{Mounting, RangeSummary, sweep};

/// Closest the pivot-arm angle θ may come to a dead point (0 or π), rad
/// (10°): there J_h → 0 and the joint cannot be held.
pub const DEAD_POINT_CLEARANCE: f64 = 10.0 * core::f64::consts::PI / 180.0;

/// Samples of the joint range a design is checked on.
pub const DESIGN_SAMPLES: usize = 257;

/// What a triangle mount must achieve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountRequirement {
    /// Pin-to-pin length fully retracted, m.
    pub retracted_length: f64,
    /// Stroke, m.
    pub stroke: f64,
    /// Joint range `[lower, upper]`, rad.
    pub range: [f64; 2],
    /// Piston clearance to either end stop at the joint limits, m.
    pub margin: f64,
    /// Whether extending the cylinder turns the joint positively (J_h > 0).
    pub extend_raises: bool,
}

impl MountRequirement {
    /// Whether a mount's sweep over the range stays within
    /// [`usable_lengths`](Self::usable_lengths) with J_h of one sign.
    pub fn fits(&self, range: &RangeSummary) -> bool {
        let [x1, x2] = self.usable_lengths();
        range.min_length >= x1 - 1e-9
            && range.max_length <= x2 + 1e-9
            && !range.jacobian_sign_changes
    }

    /// The shortest and longest lengths the range may use: `[retracted +
    /// margin, retracted + stroke − margin]`.
    pub fn usable_lengths(&self) -> [f64; 2] {
        [
            self.retracted_length + self.margin,
            self.retracted_length + self.stroke - self.margin,
        ]
    }
}

/// A proposed triangle mount and what it gives over the joint range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleProposal {
    /// The mount (`Mounting::Triangle`).
    pub mounting: Mounting,
    /// Its length and J_h over the range.
    pub range: RangeSummary,
}

/// Why no triangle mount fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MountDesignError {
    /// The stroke leaves no length to use after the margins.
    NoUsableStroke,
    /// The joint range is not in `(0, π − 2·clearance)` wide.
    RangeTooWide,
    /// No window of the arm angle gives real pivots.
    Infeasible,
}

/// The pivot distances `(a, b)`, `a ≥ b`, for lengths `x1` at θ1 and `x2`
/// at θ2 (`None` when no real pivots give them).
fn pivots(x1: f64, x2: f64, theta1: f64, theta2: f64) -> Option<(f64, f64)> {
    let (c1, c2) = (libm::cos(theta1), libm::cos(theta2));
    if c1 - c2 <= 1e-12 {
        return None;
    }
    let ab = (x2 * x2 - x1 * x1) / (2.0 * (c1 - c2));
    let sum_sq = x1 * x1 + 2.0 * ab * c1;
    if ab <= 0.0 || sum_sq < 2.0 * ab {
        return None;
    }
    let plus = libm::sqrt(sum_sq + 2.0 * ab);
    let minus = libm::sqrt(sum_sq - 2.0 * ab);
    let (a, b) = ((plus + minus) / 2.0, (plus - minus) / 2.0);
    (b > 0.0).then_some((a, b))
}

/// The leverage criterion of a design: its least |J_h| over the range.
fn least_leverage(r: &RangeSummary) -> f64 {
    libm::fabs(r.jacobian_min).min(libm::fabs(r.jacobian_max))
}

/// Proposes a triangle mount that keeps the piston `margin` from both end
/// stops over the joint range, with the largest least leverage (see the
/// module documentation).
pub fn propose_triangle(req: &MountRequirement) -> Result<TriangleProposal, MountDesignError> {
    let [x1, x2] = req.usable_lengths();
    if x2.partial_cmp(&x1) != Some(core::cmp::Ordering::Greater) || x1 <= 0.0 {
        return Err(MountDesignError::NoUsableStroke);
    }
    let [lo, hi] = req.range;
    let width = hi - lo;
    let span = core::f64::consts::PI - 2.0 * DEAD_POINT_CLEARANCE;
    if !(width > 0.0 && width < span) {
        return Err(MountDesignError::RangeTooWide);
    }
    let steps = 400;
    let mut best: Option<(f64, TriangleProposal)> = None;
    for k in 0..=steps {
        let theta1 = DEAD_POINT_CLEARANCE + (span - width) * (k as f64 / steps as f64);
        let Some((a, b)) = pivots(x1, x2, theta1, theta1 + width) else {
            continue;
        };
        // θ = q + φ rising with q (J_h > 0) puts x1 at the lower limit; for
        // J_h < 0 the window is mirrored (cos(2π − θ) = cos θ): θ falls
        // from θ1 + Δ at the lower limit to θ1 at the upper one.
        let phi = if req.extend_raises {
            theta1 - lo
        } else {
            let p = 2.0 * core::f64::consts::PI - theta1 - hi;
            libm::remainder(p, 2.0 * core::f64::consts::PI)
        };
        let mounting = Mounting::Triangle { a, b, phi };
        let range = sweep(&mounting, lo, hi, DESIGN_SAMPLES);
        if !req.fits(&range) {
            continue;
        }
        let score = least_leverage(&range);
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, TriangleProposal { mounting, range }));
        }
    }
    best.map(|(_, p)| p).ok_or(MountDesignError::Infeasible)
}

/// One pivot of a triangle mount.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pivot {
    /// `a`: joint axis to the cylinder's base pivot.
    Base,
    /// `b`: joint axis to the rod-end pivot.
    RodEnd,
    /// `phi`: the angle between the arms at q = 0.
    Angle,
}

/// The smallest change of one pivot that makes a triangle mount fit `req`:
/// `(pivot, new value)` (m for `a`/`b`, rad for `φ`), trying each pivot in
/// turn and keeping the one that moves least relative to its size (a
/// distance by `|Δ|/value`, the angle by `|Δφ|/π`). `None` when the mount
/// is not a triangle or no single pivot fixes it.
pub fn triangle_fix(mounting: &Mounting, req: &MountRequirement) -> Option<(Pivot, f64)> {
    let Mounting::Triangle { a, b, phi } = *mounting else {
        return None;
    };
    let fits = |m: &Mounting| req.fits(&sweep(m, req.range[0], req.range[1], DESIGN_SAMPLES));
    // The mount with `pivot` moved by `t ∈ [−1, 1]` of its span (distances
    // ±90 %, the angle ±90°), the new value, and the cost of the move
    // relative to the pivot's size.
    let moved = |pivot: Pivot, t: f64| match pivot {
        Pivot::Base => {
            let v = a * (1.0 + 0.9 * t);
            (Mounting::Triangle { a: v, b, phi }, v, libm::fabs(0.9 * t))
        }
        Pivot::RodEnd => {
            let v = b * (1.0 + 0.9 * t);
            (Mounting::Triangle { a, b: v, phi }, v, libm::fabs(0.9 * t))
        }
        Pivot::Angle => {
            let d = t * core::f64::consts::FRAC_PI_2;
            let cost = libm::fabs(d) / core::f64::consts::PI;
            (Mounting::Triangle { a, b, phi: phi + d }, phi + d, cost)
        }
    };
    let mut best: Option<(f64, Pivot, f64)> = None;
    // Scan outwards from the current value so the first fit is the nearest.
    let steps = 2000;
    // Ties keep the first found, in this order.
    for sign in [1.0, -1.0] {
        for pivot in [Pivot::Base, Pivot::RodEnd, Pivot::Angle] {
            let first = (1..=steps)
                .map(|k| moved(pivot, sign * k as f64 / steps as f64))
                .find(|(m, _, _)| fits(m));
            if let Some((_, value, cost)) = first
                && best.as_ref().is_none_or(|(c, _, _)| cost < *c)
            {
                best = Some((cost, pivot, value));
            }
        }
    }
    best.map(|(_, p, v)| (p, v))
}
