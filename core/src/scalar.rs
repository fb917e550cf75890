//! The [`Scalar`] trait every equation in hydrac is written over, its `f64`
//! implementation, and the forward-mode derivative type [`Dual`].
//!
//! Code generic over `Scalar` never inspects a value: there is no `PartialOrd`
//! bound, and choices are made with the branch-free [`Scalar::select_ge`] (and
//! `abs`, `min`, `max`, `clamp` built on it). This is what lets a symbolic
//! expression type implement the trait and trace the same code.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number type the equations can be evaluated over: `f64`, [`Dual`], or a
/// symbolic expression.
///
/// No method may need to look at a value to decide what to compute, so that a
/// symbolic implementation can record every operation.
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// A constant with value `v` (for `Dual`, a constant with zero derivative).
    fn from_f64(v: f64) -> Self;

    /// The constant 0.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }

    /// The constant 1.
    fn one() -> Self {
        Self::from_f64(1.0)
    }

    /// Square root (NaN for negative arguments, as IEEE).
    fn sqrt(self) -> Self;

    /// Sine (radians).
    fn sin(self) -> Self;

    /// Cosine (radians).
    fn cos(self) -> Self;

    /// Sine and cosine of one angle (for `f64` one argument reduction for
    /// both, the same numbers as `sin` and `cos`).
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }

    /// Cosine and sine of one angle: [`Scalar::sin_cos`] taken in the other
    /// order, so that a traced `Dual` cosine records its nodes as before.
    fn cos_sin(self) -> (Self, Self) {
        (self.cos(), self.sin())
    }

    /// Natural exponential.
    fn exp(self) -> Self;

    /// Hyperbolic tangent (smooth sign used by robust terms and friction).
    fn tanh(self) -> Self;

    /// Absolute value.
    fn abs(self) -> Self;

    /// The smaller of `self` and `o`.
    fn min(self, o: Self) -> Self;

    /// The larger of `self` and `o`.
    fn max(self, o: Self) -> Self;

    /// `self * a + b`. Not guaranteed to be fused: the `f64` implementation rounds
    /// twice, like the plain expression, so traced and direct code agree.
    fn mul_add(self, a: Self, b: Self) -> Self;

    /// Branch-free selection: `then` if `a >= b`, else `otherwise`.
    ///
    /// This replaces `if` on values in generic code; a symbolic type records it as
    /// one select node. For `f64`, a NaN comparison yields `otherwise`.
    fn select_ge(a: Self, b: Self, then: Self, otherwise: Self) -> Self;

    /// Four-quadrant arctangent of `self / x` (`self` is y), in (−π, π].
    fn atan2(self, x: Self) -> Self;

    /// `self` limited to `[lo, hi]` (assumes `lo <= hi`).
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }

    /// `self * self`.
    fn square(self) -> Self {
        self * self
    }

    /// Marks where a stage of an algorithm begins (`joint`: the stage of one
    /// joint). Numbers do nothing with it; a symbolic type records it so that
    /// generated code can say which stage each statement belongs to.
    #[inline]
    fn begin_stage(_label: &'static str, _joint: Option<usize>) {}
}

impl Scalar for f64 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cos(self)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline]
    fn cos_sin(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self);
        (c, s)
    }
    #[inline]
    fn exp(self) -> Self {
        libm::exp(self)
    }
    #[inline]
    fn tanh(self) -> Self {
        libm::tanh(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline]
    fn select_ge(a: Self, b: Self, then: Self, otherwise: Self) -> Self {
        if a >= b { then } else { otherwise }
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
}

/// Forward-mode dual number `re + eps·ε` with `ε² = 0`: carries a value and its
/// derivative with respect to one chosen variable.
///
/// `Dual<S>` is itself a [`Scalar`], so `Dual<Dual<f64>>` gives second derivatives
/// and `Dual<Expr>` traces derivative code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<S: Scalar> {
    /// The value.
    pub re: S,
    /// The derivative of the value with respect to the chosen variable.
    pub eps: S,
}

impl<S: Scalar> Dual<S> {
    /// The independent variable itself, at value `x` (derivative 1).
    #[inline]
    pub fn variable(x: S) -> Self {
        Dual {
            re: x,
            eps: S::one(),
        }
    }

    /// A constant `x` (derivative 0).
    #[inline]
    pub fn constant(x: S) -> Self {
        Dual {
            re: x,
            eps: S::zero(),
        }
    }

    /// `sin(self)` from the sine `s` and cosine `c` of its value.
    #[inline]
    fn sin_from(self, s: S, c: S) -> Self {
        Dual {
            re: s,
            eps: self.eps * c,
        }
    }

    /// `cos(self)` from the sine `s` and cosine `c` of its value.
    #[inline]
    fn cos_from(self, s: S, c: S) -> Self {
        Dual {
            re: c,
            eps: -(self.eps * s),
        }
    }
}

/// Value and derivative of `f` at `x`: returns `(f(x), f'(x))`, computed exactly
/// (to rounding) by evaluating `f` once on a [`Dual`].
pub fn derivative<S: Scalar>(f: impl Fn(Dual<S>) -> Dual<S>, x: S) -> (S, S) {
    let y = f(Dual::variable(x));
    (y.re, y.eps)
}

impl<S: Scalar> Add for Dual<S> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Dual {
            re: self.re + o.re,
            eps: self.eps + o.eps,
        }
    }
}

impl<S: Scalar> Sub for Dual<S> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Dual {
            re: self.re - o.re,
            eps: self.eps - o.eps,
        }
    }
}

impl<S: Scalar> Mul for Dual<S> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Dual {
            re: self.re * o.re,
            eps: self.eps.mul_add(o.re, self.re * o.eps),
        }
    }
}

impl<S: Scalar> Div for Dual<S> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        // (a/b)' = (a' − (a/b)·b') / b
        let q = self.re / o.re;
        Dual {
            re: q,
            eps: (self.eps - q * o.eps) / o.re,
        }
    }
}

impl<S: Scalar> Neg for Dual<S> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual {
            re: -self.re,
            eps: -self.eps,
        }
    }
}

impl<S: Scalar> AddAssign for Dual<S> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar> SubAssign for Dual<S> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<S: Scalar> MulAssign for Dual<S> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<S: Scalar> DivAssign for Dual<S> {
    #[inline]
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}

impl<S: Scalar> Scalar for Dual<S> {
    #[inline]
    fn from_f64(v: f64) -> Self {
        Dual::constant(S::from_f64(v))
    }

    #[inline]
    fn begin_stage(label: &'static str, joint: Option<usize>) {
        S::begin_stage(label, joint);
    }

    #[inline]
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        Dual {
            re: r,
            eps: self.eps / (S::from_f64(2.0) * r),
        }
    }

    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.sin_from(s, c)
    }

    #[inline]
    fn cos(self) -> Self {
        let (c, s) = self.re.cos_sin();
        self.cos_from(s, c)
    }

    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.sin_from(s, c), self.cos_from(s, c))
    }

    #[inline]
    fn exp(self) -> Self {
        let e = self.re.exp();
        Dual {
            re: e,
            eps: self.eps * e,
        }
    }

    #[inline]
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        Dual {
            re: t,
            eps: self.eps * (S::one() - t * t),
        }
    }

    #[inline]
    fn abs(self) -> Self {
        Self::select_ge(self, Self::zero(), self, -self)
    }

    #[inline]
    fn min(self, o: Self) -> Self {
        Self::select_ge(self, o, o, self)
    }

    #[inline]
    fn max(self, o: Self) -> Self {
        Self::select_ge(self, o, self, o)
    }

    #[inline]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Dual {
            re: self.re.mul_add(a.re, b.re),
            eps: self.eps.mul_add(a.re, self.re.mul_add(a.eps, b.eps)),
        }
    }

    /// Compares the real parts and selects value and derivative together.
    #[inline]
    fn select_ge(a: Self, b: Self, then: Self, otherwise: Self) -> Self {
        Dual {
            re: S::select_ge(a.re, b.re, then.re, otherwise.re),
            eps: S::select_ge(a.re, b.re, then.eps, otherwise.eps),
        }
    }

    #[inline]
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x·dy − y·dx) / (x² + y²)
        let y = self;
        Dual {
            re: y.re.atan2(x.re),
            eps: (x.re * y.eps - y.re * x.eps) / (x.re * x.re + y.re * y.re),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_basics() {
        assert_eq!(<f64 as Scalar>::zero(), 0.0);
        assert_eq!(<f64 as Scalar>::one(), 1.0);
        assert_eq!(f64::select_ge(1.0, 1.0, 5.0, 6.0), 5.0);
        assert_eq!(f64::select_ge(0.9, 1.0, 5.0, 6.0), 6.0);
        assert_eq!(f64::select_ge(f64::NAN, 1.0, 5.0, 6.0), 6.0);
        assert_eq!(Scalar::clamp(3.0_f64, -1.0, 2.0), 2.0);
        assert_eq!(Scalar::clamp(-3.0_f64, -1.0, 2.0), -1.0);
        assert_eq!(Scalar::clamp(0.5_f64, -1.0, 2.0), 0.5);
        assert_eq!(Scalar::square(-3.0_f64), 9.0);
        assert_eq!(Scalar::mul_add(2.0_f64, 3.0, 4.0), 10.0);
    }

    #[test]
    fn dual_product_rule() {
        // f(x) = x³ at 2: (8, 12)
        let (v, d) = derivative(|x| x * x * x, 2.0);
        assert_eq!((v, d), (8.0, 12.0));
        // second derivative 6x = 12
        let (_, d2) = derivative(|x| derivative(|y| y * y * y, x).1, 2.0);
        assert_eq!(d2, 12.0);
    }

    #[test]
    fn dual_abs_min_max_branches() {
        let x = Dual::variable(-2.0);
        assert_eq!(x.abs(), Dual { re: 2.0, eps: -1.0 });
        let c = Dual::constant(1.0);
        assert_eq!(x.min(c), x);
        assert_eq!(x.max(c), c);
        assert_eq!(Dual::<f64>::from_f64(3.5), Dual { re: 3.5, eps: 0.0 });
    }
}
