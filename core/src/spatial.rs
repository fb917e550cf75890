//! Small fixed-size linear algebra over [`Scalar`]: 3-vectors, 3×3 matrices,
//! spatial motion and force vectors, Plücker transforms and rigid-body
//! inertias (Featherstone's notation, body coordinates).
//!
//! Written here instead of using nalgebra because nalgebra's element bound
//! (`nalgebra::Scalar: 'static + Clone + PartialEq + Debug`) and its products
//! (`num_traits::Zero`, whose `is_zero` inspects a value) would have to become
//! supertraits of [`Scalar`], which a symbolic type should not need; the few
//! operations rigid-body dynamics uses are short, and writing them out keeps
//! every multiplication visible to the tracer.
//!
//! Conventions: matrices are row-major (`m.0[row][col]`). A spatial motion
//! vector is `(angular, linear)`, a spatial force `(moment, force)`, both
//! about the origin of the frame they are expressed in.

use core::ops::{Add, AddAssign, Mul, Neg, Sub};

use crate::scalar::Scalar;

/// A 3-vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3<S>(pub [S; 3]);

impl<S: Scalar> Vec3<S> {
    /// `(x, y, z)`.
    #[inline]
    pub fn new(x: S, y: S, z: S) -> Self {
        Vec3([x, y, z])
    }

    /// The zero vector.
    #[inline]
    pub fn zero() -> Self {
        Vec3([S::zero(); 3])
    }

    /// A constant vector.
    #[inline]
    pub fn from_f64(v: [f64; 3]) -> Self {
        Vec3([S::from_f64(v[0]), S::from_f64(v[1]), S::from_f64(v[2])])
    }

    /// Dot product.
    #[inline]
    pub fn dot(&self, o: &Self) -> S {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }

    /// Cross product `self × o`.
    #[inline]
    pub fn cross(&self, o: &Self) -> Self {
        let [a0, a1, a2] = self.0;
        let [b0, b1, b2] = o.0;
        Vec3([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    }

    /// `self · k`.
    #[inline]
    pub fn scale(&self, k: S) -> Self {
        Vec3([self.0[0] * k, self.0[1] * k, self.0[2] * k])
    }
}

impl<S: Scalar> Add for Vec3<S> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Vec3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl<S: Scalar> AddAssign for Vec3<S> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar> Sub for Vec3<S> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Vec3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl<S: Scalar> Neg for Vec3<S> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Vec3([-self.0[0], -self.0[1], -self.0[2]])
    }
}

/// A 3×3 matrix, row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3<S>(pub [[S; 3]; 3]);

impl<S: Scalar> Mat3<S> {
    /// The zero matrix.
    #[inline]
    pub fn zero() -> Self {
        Mat3([[S::zero(); 3]; 3])
    }

    /// The identity.
    #[inline]
    pub fn identity() -> Self {
        Self::from_f64([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    }

    /// A constant matrix (rows).
    #[inline]
    pub fn from_f64(m: [[f64; 3]; 3]) -> Self {
        Mat3(m.map(|r| r.map(S::from_f64)))
    }

    /// `self · v`.
    #[inline]
    pub fn mul_vec(&self, v: &Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        Vec3([
            m[0][0] * v.0[0] + m[0][1] * v.0[1] + m[0][2] * v.0[2],
            m[1][0] * v.0[0] + m[1][1] * v.0[1] + m[1][2] * v.0[2],
            m[2][0] * v.0[0] + m[2][1] * v.0[1] + m[2][2] * v.0[2],
        ])
    }

    /// `selfᵀ · v`.
    #[inline]
    pub fn tr_mul_vec(&self, v: &Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        Vec3([
            m[0][0] * v.0[0] + m[1][0] * v.0[1] + m[2][0] * v.0[2],
            m[0][1] * v.0[0] + m[1][1] * v.0[1] + m[2][1] * v.0[2],
            m[0][2] * v.0[0] + m[1][2] * v.0[1] + m[2][2] * v.0[2],
        ])
    }

    /// `self · o`.
    #[inline]
    pub fn mul(&self, o: &Self) -> Self {
        let mut r = Self::zero();
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] =
                    self.0[i][0] * o.0[0][j] + self.0[i][1] * o.0[1][j] + self.0[i][2] * o.0[2][j];
            }
        }
        r
    }

    /// The transpose.
    #[inline]
    pub fn transpose(&self) -> Self {
        let m = &self.0;
        Mat3([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }

    /// Element-wise sum.
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        let mut r = *self;
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] += o.0[i][j];
            }
        }
        r
    }

    /// Element-wise difference.
    #[inline]
    pub fn sub(&self, o: &Self) -> Self {
        let mut r = *self;
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] -= o.0[i][j];
            }
        }
        r
    }

    /// `self · k`.
    #[inline]
    pub fn scale(&self, k: S) -> Self {
        Mat3(self.0.map(|r| r.map(|x| x * k)))
    }

    /// The cross-product matrix `[v]×` with `[v]×·u = v × u`.
    #[inline]
    pub fn skew(v: &Vec3<S>) -> Self {
        let [x, y, z] = v.0;
        let o = S::zero();
        Mat3([[o, -z, y], [z, o, -x], [-y, x, o]])
    }

    /// Rotation by `angle` about the unit vector `axis` (Rodrigues):
    /// `R = cos·I + sin·[a]× + (1 − cos)·a·aᵀ`. Maps vectors in the rotated
    /// frame to the fixed one.
    #[inline]
    pub fn axis_angle(axis: [f64; 3], angle: S) -> Self {
        let (s, c) = angle.sin_cos();
        let t = S::one() - c;
        let a = axis.map(S::from_f64);
        let mut r = Self::zero();
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] = t * a[i] * a[j];
            }
            r.0[i][i] += c;
        }
        // + sin·[a]×
        r.0[0][1] -= s * a[2];
        r.0[0][2] += s * a[1];
        r.0[1][0] += s * a[2];
        r.0[1][2] -= s * a[0];
        r.0[2][0] -= s * a[1];
        r.0[2][1] += s * a[0];
        r
    }
}

/// A spatial motion vector (velocity or acceleration): angular part and the
/// linear velocity of the body point at the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<S> {
    /// Angular velocity ω.
    pub angular: Vec3<S>,
    /// Linear velocity of the point at the origin.
    pub linear: Vec3<S>,
}

impl<S: Scalar> Motion<S> {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Motion {
            angular: Vec3::zero(),
            linear: Vec3::zero(),
        }
    }

    /// `self · k`.
    #[inline]
    pub fn scale(&self, k: S) -> Self {
        Motion {
            angular: self.angular.scale(k),
            linear: self.linear.scale(k),
        }
    }

    /// Spatial cross product for motions, `self ×ₘ m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion<S>) -> Motion<S> {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }

    /// Spatial cross product for forces, `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force<S>) -> Force<S> {
        Force {
            moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force),
            force: self.angular.cross(&f.force),
        }
    }

    /// The scalar product `self · f` (power).
    #[inline]
    pub fn dot(&self, f: &Force<S>) -> S {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }
}

impl<S: Scalar> Add for Motion<S> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Motion {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl<S: Scalar> Sub for Motion<S> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Motion {
            angular: self.angular - o.angular,
            linear: self.linear - o.linear,
        }
    }
}

/// A spatial force vector: moment about the frame origin and force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<S> {
    /// Moment about the origin.
    pub moment: Vec3<S>,
    /// Force.
    pub force: Vec3<S>,
}

impl<S: Scalar> Force<S> {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Force {
            moment: Vec3::zero(),
            force: Vec3::zero(),
        }
    }

    /// `self · k`.
    #[inline]
    pub fn scale(&self, k: S) -> Self {
        Force {
            moment: self.moment.scale(k),
            force: self.force.scale(k),
        }
    }
}

impl<S: Scalar> Add for Force<S> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Force {
            moment: self.moment + o.moment,
            force: self.force + o.force,
        }
    }
}

impl<S: Scalar> AddAssign for Force<S> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar> Sub for Force<S> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Force {
            moment: self.moment - o.moment,
            force: self.force - o.force,
        }
    }
}

impl<S: Scalar> Mul<S> for Force<S> {
    type Output = Self;
    #[inline]
    fn mul(self, k: S) -> Self {
        self.scale(k)
    }
}

/// A Plücker coordinate transform `X` from frame A to frame B.
///
/// `rot` (E) maps A coordinates to B coordinates; `pos` (r) is B's origin in
/// A coordinates. A point with B coordinates `p_B` has A coordinates
/// `Eᵀ·p_B + r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<S> {
    /// Rotation E: A coordinates → B coordinates.
    pub rot: Mat3<S>,
    /// Origin of B in A coordinates.
    pub pos: Vec3<S>,
}

impl<S: Scalar> Transform<S> {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Transform {
            rot: Mat3::identity(),
            pos: Vec3::zero(),
        }
    }

    /// `X·m`: a motion in A coordinates expressed in B: `(E·ω, E·(v − r × ω))`.
    #[inline]
    pub fn apply_motion(&self, m: &Motion<S>) -> Motion<S> {
        Motion {
            angular: self.rot.mul_vec(&m.angular),
            linear: self.rot.mul_vec(&(m.linear - self.pos.cross(&m.angular))),
        }
    }

    /// `X⁻¹·m`: a motion in B coordinates expressed in A:
    /// `(Eᵀ·ω, Eᵀ·v + r × Eᵀ·ω)`.
    #[inline]
    pub fn inverse_apply_motion(&self, m: &Motion<S>) -> Motion<S> {
        let w = self.rot.tr_mul_vec(&m.angular);
        Motion {
            angular: w,
            linear: self.rot.tr_mul_vec(&m.linear) + self.pos.cross(&w),
        }
    }

    /// `Xᵀ·f`: a force in B coordinates expressed in A:
    /// `(Eᵀ·n + r × Eᵀ·f, Eᵀ·f)`.
    #[inline]
    pub fn transpose_apply_force(&self, f: &Force<S>) -> Force<S> {
        let force = self.rot.tr_mul_vec(&f.force);
        Force {
            moment: self.rot.tr_mul_vec(&f.moment) + self.pos.cross(&force),
            force,
        }
    }
}

/// A rigid-body (or composite-body) spatial inertia about the origin of the
/// frame it is expressed in: mass, first moment `h = m·c` and rotational
/// inertia about the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia<S> {
    /// Mass m.
    pub mass: S,
    /// First mass moment h = m·c (c: centre of mass).
    pub first_moment: Vec3<S>,
    /// Rotational inertia about the frame origin (symmetric).
    pub rotational: Mat3<S>,
}

impl<S: Scalar> RigidInertia<S> {
    /// No mass.
    #[inline]
    pub fn zero() -> Self {
        RigidInertia {
            mass: S::zero(),
            first_moment: Vec3::zero(),
            rotational: Mat3::zero(),
        }
    }

    /// A body of mass `mass` with centre of mass `com` and inertia tensor
    /// `inertia_com` about the centre of mass; the rotational inertia about
    /// the origin follows from the parallel-axis theorem, `I_c − m·[c]×[c]×`.
    pub fn from_com(mass: f64, com: [f64; 3], inertia_com: [[f64; 3]; 3]) -> Self {
        // I_O = I_c + m·(|c|²·1 − c·cᵀ), evaluated in f64 so a tracer sees constants.
        let cc = com[0] * com[0] + com[1] * com[1] + com[2] * com[2];
        let mut rot = [[0.0; 3]; 3];
        for (i, row) in rot.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                let delta = if i == j { cc } else { 0.0 };
                *e = inertia_com[i][j] + mass * (delta - com[i] * com[j]);
            }
        }
        RigidInertia {
            mass: S::from_f64(mass),
            first_moment: Vec3::from_f64([mass * com[0], mass * com[1], mass * com[2]]),
            rotational: Mat3::from_f64(rot),
        }
    }

    /// `I·v`: the momentum `(I_O·ω + h × v, m·v − h × ω)`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion<S>) -> Force<S> {
        Force {
            moment: self.rotational.mul_vec(&v.angular) + self.first_moment.cross(&v.linear),
            force: v.linear.scale(self.mass) - self.first_moment.cross(&v.angular),
        }
    }

    /// The sum of two inertias in the same frame (composite body).
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        RigidInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational.add(&o.rotational),
        }
    }

    /// `Xᵀ·I·X`: this inertia, given in frame B, expressed in frame A, where
    /// `x` is the transform from A to B.
    pub fn transform_to_parent(&self, x: &Transform<S>) -> Self {
        let et = x.rot.transpose();
        // Rotate to A axes (still about B's origin), then shift to A's origin.
        let h = et.mul_vec(&self.first_moment);
        let ib = et.mul(&self.rotational).mul(&x.rot);
        let r = x.pos;
        let rx = Mat3::skew(&r);
        let hx = Mat3::skew(&h);
        let shift = hx
            .mul(&rx)
            .add(&rx.mul(&hx))
            .add(&rx.mul(&rx).scale(self.mass));
        RigidInertia {
            mass: self.mass,
            first_moment: h + r.scale(self.mass),
            rotational: ib.sub(&shift),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        libm::fabs(a - b) < 1e-12
    }

    #[test]
    fn cross_and_rodrigues() {
        let x = Vec3::<f64>::new(1.0, 0.0, 0.0);
        let y = Vec3::<f64>::new(0.0, 1.0, 0.0);
        assert_eq!(x.cross(&y), Vec3::new(0.0, 0.0, 1.0));
        let r = Mat3::axis_angle([0.0, 0.0, 1.0], core::f64::consts::FRAC_PI_2);
        let v = r.mul_vec(&x);
        assert!(close(v.0[0], 0.0) && close(v.0[1], 1.0) && close(v.0[2], 0.0));
        let rt = r.transpose().mul(&r);
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(rt.0[i][j], if i == j { 1.0 } else { 0.0 }));
            }
        }
    }

    #[test]
    fn inertia_shift_matches_parallel_axis() {
        // Point mass 2 kg at (0, 0, 0) of B; B at r = (1, 0, 0) in A, no rotation.
        let ib = RigidInertia::<f64>::from_com(2.0, [0.0; 3], [[0.0; 3]; 3]);
        let x = Transform {
            rot: Mat3::identity(),
            pos: Vec3::new(1.0, 0.0, 0.0),
        };
        let ia = ib.transform_to_parent(&x);
        let direct = RigidInertia::<f64>::from_com(2.0, [1.0, 0.0, 0.0], [[0.0; 3]; 3]);
        assert_eq!(ia.first_moment, direct.first_moment);
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(ia.rotational.0[i][j], direct.rotational.0[i][j]));
            }
        }
        // I_zz about A's origin = m·r² = 2.
        assert!(close(ia.rotational.0[2][2], 2.0));
    }
}
