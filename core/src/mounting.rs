//! How a cylinder is mounted on its joint: the pin-to-pin length `x(q)` as a
//! function of the joint coordinate, and from it the joint Jacobian
//! `J_h = dx/dq` and its derivative `dJ_h/dq`.
//!
//! Only [`Mounting::length`] is written by hand. The Jacobian and its derivative
//! are obtained by evaluating `length` on [`Dual`] numbers, so there is no second
//! formula that could disagree with the first.

use crate::scalar::{Dual, Scalar, derivative};

/// Kinematic relation between a joint coordinate `q` (rad or m) and the
/// pin-to-pin length `x` (m) of the cylinder that drives it.
// No allocation in core, so a table is held inline (about 1.3 KB); a
// model holds at most 12 mountings.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mounting {
    /// Cylinder between two pivots at distances a and b from the joint axis;
    /// x = sqrt(a²+b²−2ab·cos(q+φ)).
    Triangle {
        /// Distance from the joint axis to the cylinder's base pivot, m.
        a: f64,
        /// Distance from the joint axis to the cylinder's rod-end pivot, m.
        b: f64,
        /// Angle between the two pivot arms at `q = 0`, rad.
        phi: f64,
    },
    /// Rack-and-pinion or any linear transmission: x = x0 + radius·q (radius may
    /// be negative).
    Linear {
        /// Pitch radius (m/rad); negative when extension turns the joint negatively.
        radius: f64,
        /// Length at `q = 0`, m.
        x0: f64,
    },
    /// Cylinder drives a prismatic joint directly: x = x0 + q.
    Direct {
        /// Length at `q = 0`, m.
        x0: f64,
    },
    /// x(q) given as points (from CAD or a measurement): the natural cubic
    /// spline through them (C², so J_h and dJ_h/dq are continuous).
    Table(LengthTable),
    /// Excavator bucket linkage (planar, in the plane normal to the joint axis,
    /// origin on the joint axis, coordinates in the parent link frame).
    ///
    /// The cylinder runs from `cylinder_base` (point on the parent link) to point
    /// C; the rocker from `rocker_pivot` B (on the parent link) to C with length
    /// `rocker`; the coupler from C to point D on the driven link, |CD| =
    /// `coupler`; D = r·(cos(q+φ), sin(q+φ)) with r = `crank`, φ = `crank_phi`.
    /// C is the intersection of circle(B, rocker) and circle(D, coupler) on side
    /// `branch`: the sign of the 2-D cross product (D − B) × (C − B).
    FourBar {
        /// Cylinder base pivot on the parent link, [x, y] m.
        cylinder_base: [f64; 2],
        /// Rocker pivot B on the parent link, [x, y] m.
        rocker_pivot: [f64; 2],
        /// Rocker length |BC|, m.
        rocker: f64,
        /// Coupler length |CD|, m.
        coupler: f64,
        /// Crank radius |OD| on the driven link, m.
        crank: f64,
        /// Crank angle offset: D is at angle `q + crank_phi`, rad.
        crank_phi: f64,
        /// Assembly branch, +1.0 or −1.0 (sign of (D − B) × (C − B)).
        branch: f64,
    },
}

/// Position of the four-bar joint C and the squared, normalised half-chord
/// `h²/d²` of the circle intersection (negative when the linkage cannot be
/// assembled). Branch-free: uses `sqrt(max(h²/d², 0))`.
#[allow(clippy::too_many_arguments)]
fn four_bar_point<S: Scalar>(
    rocker_pivot: [f64; 2],
    rocker: f64,
    coupler: f64,
    crank: f64,
    crank_phi: f64,
    branch: f64,
    q: S,
) -> ([S; 2], S) {
    let angle = q + S::from_f64(crank_phi);
    let r = S::from_f64(crank);
    let bx = S::from_f64(rocker_pivot[0]);
    let by = S::from_f64(rocker_pivot[1]);
    // v = D − B
    let vx = r * angle.cos() - bx;
    let vy = r * angle.sin() - by;
    let d2 = vx * vx + vy * vy;
    let r0sq = S::from_f64(rocker * rocker);
    let r1sq = S::from_f64(coupler * coupler);
    // Along-line fraction k = a/d and normalised half-chord m = h/d:
    // C = B + k·v + branch·m·perp(v), perp(v) = (−v_y, v_x).
    let k = (r0sq - r1sq + d2) / (S::from_f64(2.0) * d2);
    let h2 = r0sq / d2 - k * k;
    let m = S::from_f64(branch) * h2.max(S::zero()).sqrt();
    let cx = bx + k * vx - m * vy;
    let cy = by + k * vy + m * vx;
    ([cx, cy], h2)
}

impl Mounting {
    /// Pin-to-pin cylinder length `x(q)`, m.
    pub fn length<S: Scalar>(&self, q: S) -> S {
        match *self {
            Mounting::Triangle { a, b, phi } => {
                let c = S::from_f64(a * a + b * b);
                let ab2 = S::from_f64(2.0 * a * b);
                (c - ab2 * (q + S::from_f64(phi)).cos()).sqrt()
            }
            Mounting::Linear { radius, x0 } => S::from_f64(radius).mul_add(q, S::from_f64(x0)),
            Mounting::Direct { x0 } => q + S::from_f64(x0),
            Mounting::Table(t) => t.length(q),
            Mounting::FourBar {
                cylinder_base,
                rocker_pivot,
                rocker,
                coupler,
                crank,
                crank_phi,
                branch,
            } => {
                let ([cx, cy], _) =
                    four_bar_point(rocker_pivot, rocker, coupler, crank, crank_phi, branch, q);
                let dx = cx - S::from_f64(cylinder_base[0]);
                let dy = cy - S::from_f64(cylinder_base[1]);
                (dx * dx + dy * dy).sqrt()
            }
        }
    }

    /// Joint Jacobian `J_h = dx/dq` (m/rad or m/m), from [`Mounting::length`]
    /// evaluated on [`Dual<S>`].
    pub fn jacobian<S: Scalar>(&self, q: S) -> S {
        derivative(|x: Dual<S>| self.length(x), q).1
    }

    /// `dJ_h/dq = d²x/dq²`, from [`Mounting::length`] evaluated on
    /// `Dual<Dual<S>>`.
    pub fn jacobian_derivative<S: Scalar>(&self, q: S) -> S {
        derivative(|x: Dual<S>| self.jacobian(x), q).1
    }

    /// Whether the linkage can be assembled at `q`: false for a four-bar whose
    /// two circles do not intersect there (the length is then only a finite
    /// placeholder); always true for the other mountings.
    pub fn four_bar_assembles(&self, q: f64) -> bool {
        match *self {
            Mounting::FourBar {
                rocker_pivot,
                rocker,
                coupler,
                crank,
                crank_phi,
                branch,
                ..
            } => {
                let (_, h2) =
                    four_bar_point(rocker_pivot, rocker, coupler, crank, crank_phi, branch, q);
                h2 >= 0.0
            }
            _ => true,
        }
    }
}

/// What a sweep of a mounting over a joint range found (f64 samples).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeSummary {
    /// Joint coordinate at which the length is smallest.
    pub q_at_min_length: f64,
    /// Smallest sampled length, m.
    pub min_length: f64,
    /// Joint coordinate at which the length is largest.
    pub q_at_max_length: f64,
    /// Largest sampled length, m.
    pub max_length: f64,
    /// Smallest sampled `J_h`.
    pub jacobian_min: f64,
    /// Largest sampled `J_h`.
    pub jacobian_max: f64,
    /// True when `J_h` is strictly positive at some sample and strictly negative
    /// at another, or zero (|J_h| < 1e-9) at some sample: the mounting then passes
    /// through a singular point of the range.
    pub jacobian_sign_changes: bool,
}

/// |J_h| below this counts as zero in [`sweep`], m/rad.
const JACOBIAN_ZERO: f64 = 1e-9;

/// Samples `mounting` at `samples` evenly spaced points of `[q_min, q_max]`
/// (both ends included; fewer than 2 samples are taken as 2) and summarises the
/// length and Jacobian, so validation can check stroke reachability and the sign
/// of `J_h`.
pub fn sweep(mounting: &Mounting, q_min: f64, q_max: f64, samples: usize) -> RangeSummary {
    let n = samples.max(2);
    let mut s = RangeSummary {
        q_at_min_length: q_min,
        min_length: f64::INFINITY,
        q_at_max_length: q_min,
        max_length: f64::NEG_INFINITY,
        jacobian_min: f64::INFINITY,
        jacobian_max: f64::NEG_INFINITY,
        jacobian_sign_changes: false,
    };
    let (mut pos, mut neg, mut zero) = (false, false, false);
    let last = (n - 1) as f64;
    for i in 0..n {
        let q = if i == n - 1 {
            q_max
        } else {
            q_min + (q_max - q_min) * (i as f64 / last)
        };
        let x = mounting.length(q);
        let j = mounting.jacobian(q);
        if x < s.min_length {
            s.min_length = x;
            s.q_at_min_length = q;
        }
        if x > s.max_length {
            s.max_length = x;
            s.q_at_max_length = q;
        }
        s.jacobian_min = s.jacobian_min.min(j);
        s.jacobian_max = s.jacobian_max.max(j);
        if libm::fabs(j) < JACOBIAN_ZERO {
            zero = true;
        } else if j > 0.0 {
            pos = true;
        } else if j < 0.0 {
            neg = true;
        }
    }
    s.jacobian_sign_changes = zero || (pos && neg);
    s
}

/// Most points of a [`LengthTable`].
pub const TABLE_POINTS: usize = 32;

/// `x(q)` tabulated as up to [`TABLE_POINTS`] points: on segment `k`
/// (`q[k] ≤ q < q[k+1]`) `x = c0 + c1·d + c2·d² + c3·d³ + c4·d⁴` with
/// `d = q − q[k]`; the end segments extend beyond the first and last point.
/// From (q, x) points the natural cubic spline through them (`c4 = 0`);
/// from (q, J_h) points and the length at the first one, the integral of
/// the natural cubic spline through J_h (quartic). Evaluated branch-free:
/// one polynomial per segment and a [`Scalar::select_ge`] chain, so traced
/// code has no branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LengthTable {
    /// Number of points (at least 2).
    pub len: usize,
    /// The points' joint positions, strictly increasing.
    pub q: [f64; TABLE_POINTS],
    /// Per segment `k < len − 1`: `[c0, c1, c2, c3, c4]`.
    pub coef: [[f64; 5]; TABLE_POINTS],
    /// Whether any `c4` is used (a table of J_h).
    pub quartic: bool,
}

/// The natural cubic spline through `(q[k], y[k])`: per segment `[a, b, c,
/// d]` of `a + b·d + c·d² + d·d³`. `None` unless `2 ≤ len ≤ TABLE_POINTS`,
/// the lengths match and `q` strictly increases.
fn natural_cubic(q: &[f64], y: &[f64]) -> Option<[[f64; 4]; TABLE_POINTS]> {
    let n = q.len();
    if !(2..=TABLE_POINTS).contains(&n)
        || y.len() != n
        || q.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(core::cmp::Ordering::Greater))
    {
        return None;
    }
    // Second derivatives m: tridiagonal system, Thomas algorithm.
    let mut m = [0.0; TABLE_POINTS];
    if n > 2 {
        let mut c_prime = [0.0; TABLE_POINTS];
        let mut d_prime = [0.0; TABLE_POINTS];
        for i in 1..n - 1 {
            let h0 = q[i] - q[i - 1];
            let h1 = q[i + 1] - q[i];
            let d = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
            let denom = 2.0 * (h0 + h1) - h0 * c_prime[i - 1];
            c_prime[i] = h1 / denom;
            d_prime[i] = (d - h0 * d_prime[i - 1]) / denom;
        }
        for i in (1..n - 1).rev() {
            m[i] = d_prime[i] - c_prime[i] * m[i + 1];
        }
    }
    let mut coef = [[0.0; 4]; TABLE_POINTS];
    for k in 0..n - 1 {
        let h = q[k + 1] - q[k];
        coef[k] = [
            y[k],
            (y[k + 1] - y[k]) / h - h * (2.0 * m[k] + m[k + 1]) / 6.0,
            m[k] / 2.0,
            (m[k + 1] - m[k]) / (6.0 * h),
        ];
    }
    Some(coef)
}

impl LengthTable {
    fn with(q: &[f64]) -> Self {
        let mut t = LengthTable {
            len: q.len(),
            q: [0.0; TABLE_POINTS],
            coef: [[0.0; 5]; TABLE_POINTS],
            quartic: false,
        };
        t.q[..q.len()].copy_from_slice(q);
        t
    }

    /// The natural spline (second derivative 0 at both ends) through
    /// `(q[k], x[k])`. `None` unless `2 ≤ len ≤ TABLE_POINTS`, the lengths
    /// match and `q` strictly increases.
    pub fn natural_spline(q: &[f64], x: &[f64]) -> Option<Self> {
        let c = natural_cubic(q, x)?;
        let mut t = Self::with(q);
        for (out, &[a, b, cc, d]) in t.coef.iter_mut().zip(&c).take(q.len() - 1) {
            *out = [a, b, cc, d, 0.0];
        }
        Some(t)
    }

    /// `x(q) = x0 + ∫ J_h dq` from `q[0]`, J_h the natural cubic spline
    /// through `(q[k], jacobian[k])` (so `dx/dq` is that spline exactly, C²).
    /// `None` as for [`LengthTable::natural_spline`].
    pub fn from_jacobian(q: &[f64], jacobian: &[f64], x0: f64) -> Option<Self> {
        let c = natural_cubic(q, jacobian)?;
        let mut t = Self::with(q);
        t.quartic = true;
        let mut x = x0;
        for k in 0..q.len() - 1 {
            let [a, b, cc, d] = c[k];
            t.coef[k] = [x, a, b / 2.0, cc / 3.0, d / 4.0];
            let h = q[k + 1] - q[k];
            x += h * (a + h * (b / 2.0 + h * (cc / 3.0 + h * d / 4.0)));
        }
        Some(t)
    }

    /// The points' positions.
    pub fn positions(&self) -> &[f64] {
        &self.q[..self.len]
    }

    /// `x(q)`.
    pub fn length<S: Scalar>(&self, q: S) -> S {
        let segment = |k: usize| {
            let [c0, c1, c2, c3, c4] = self.coef[k];
            let d = q - S::from_f64(self.q[k]);
            let top = if self.quartic {
                S::from_f64(c3) + d * S::from_f64(c4)
            } else {
                S::from_f64(c3)
            };
            S::from_f64(c0) + d * (S::from_f64(c1) + d * (S::from_f64(c2) + d * top))
        };
        let mut x = segment(0);
        for k in 1..self.len.saturating_sub(1) {
            x = S::select_ge(q, S::from_f64(self.q[k]), segment(k), x);
        }
        x
    }
}
