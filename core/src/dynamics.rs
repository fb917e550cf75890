//! Rigid-body dynamics of a kinematic tree of revolute and prismatic joints,
//! `M(q)·q̈ + C(q,q̇)·q̇ + G(q) = τ`, in body coordinates (Featherstone).
//!
//! - [`rnea`]: inverse dynamics, O(n).
//! - [`passivity_rnea`]: the Slotine–Li form `M(q)·a + C(q,v)·w + G(q)` with
//!   two velocity arguments, one O(n) pass — what the control law calls with
//!   `v = q̇`, `w = q̇_r`, `a = q̈_r`. Its `C` is the one whose `Ṁ − 2C` is
//!   skew-symmetric (the Christoffel-consistent factorisation of Echeandia &
//!   Wensing 2021): per body, `f = I·α + B(v)·w` with
//!   `B(v)·w = ½·(v ×* I·w + w ×* I·v − I·(v ×ₘ w))`, and
//!   `α = X·α_parent + S·a + v ×ₘ S·w` (so `α = J̇(v)·w + J·a`).
//! - [`mass_matrix`] (CRBA), [`coriolis_matrix`] (columns of the Slotine–Li
//!   pass with `w = e_k`), [`gravity`], [`forward_dynamics`] (CRBA + the
//!   generic [`ldlt_solve`]), [`kinetic_energy`], [`potential_energy`],
//!   [`forward_kinematics`].
//!
//! All functions are generic over [`Scalar`], never branch on a value, and
//! allocate nothing. Vectors are `[S; N]` with `N` the model capacity; only
//! the first `model.dof()` entries are read or written (the rest are zero).

use crate::model::{JointKind, JointModel, Model};
use crate::scalar::Scalar;
use crate::spatial::{Force, Mat3, Motion, RigidInertia, Transform, Vec3};

/// A square matrix over the joints, row-major.
pub type JointMatrix<S, const N: usize> = [[S; N]; N];

/// The joint's motion subspace column `S_i` times `x`: `(axis·x, 0)` for a
/// revolute joint, `(0, axis·x)` for a prismatic one.
#[inline]
fn joint_motion<S: Scalar>(j: &JointModel, x: S) -> Motion<S> {
    let a = Vec3::<S>::from_f64(j.axis).scale(x);
    match j.kind {
        JointKind::Revolute => Motion {
            angular: a,
            linear: Vec3::zero(),
        },
        JointKind::Prismatic => Motion {
            angular: Vec3::zero(),
            linear: a,
        },
    }
}

/// `S_iᵀ·f`: the joint torque (or force) a spatial force exerts.
#[inline]
fn project<S: Scalar>(j: &JointModel, f: &Force<S>) -> S {
    let a = Vec3::<S>::from_f64(j.axis);
    match j.kind {
        JointKind::Revolute => a.dot(&f.moment),
        JointKind::Prismatic => a.dot(&f.force),
    }
}

#[inline]
fn link_inertia<S: Scalar>(j: &JointModel) -> RigidInertia<S> {
    RigidInertia::from_com(j.link.mass, j.link.com, j.link.inertia)
}

/// The spatial acceleration that stands in for gravity at the base: `(0, −g)`.
#[inline]
fn base_acceleration<S: Scalar, const N: usize>(m: &Model<N>, with_gravity: bool) -> Motion<S> {
    if with_gravity {
        let g = m.gravity;
        Motion {
            angular: Vec3::zero(),
            linear: Vec3::from_f64([-g[0], -g[1], -g[2]]),
        }
    } else {
        Motion::zero()
    }
}

/// Sums body forces towards the root and projects them on the joints.
#[inline]
fn backward_pass<S: Scalar, const N: usize>(
    m: &Model<N>,
    xs: &[Transform<S>; N],
    f: &mut [Force<S>; N],
) -> [S; N] {
    let mut tau = [S::zero(); N];
    for (i, j) in m.joints().iter().enumerate().rev() {
        tau[i] = project(j, &f[i]);
        if let Some(p) = j.parent {
            let fp = xs[i].transpose_apply_force(&f[i]);
            f[p] += fp;
        }
    }
    tau
}

/// Recursive Newton–Euler inverse dynamics:
/// `τ = M(q)·q̈ + C(q,q̇)·q̇ + G(q)` (gravity from `model.gravity`).
pub fn rnea<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
    qdd: &[S; N],
) -> [S; N] {
    rnea_impl(m, q, qd, qdd, true)
}

fn rnea_impl<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
    qdd: &[S; N],
    with_gravity: bool,
) -> [S; N] {
    let a0 = base_acceleration::<S, N>(m, with_gravity);
    let mut xs = [Transform::identity(); N];
    let mut v = [Motion::zero(); N];
    let mut a = [Motion::zero(); N];
    let mut f = [Force::zero(); N];
    for (i, j) in m.joints().iter().enumerate() {
        let x = j.transform(q[i]);
        let (vp, ap) = match j.parent {
            Some(p) => (v[p], a[p]),
            None => (Motion::zero(), a0),
        };
        let sqd = joint_motion(j, qd[i]);
        v[i] = x.apply_motion(&vp) + sqd;
        a[i] = x.apply_motion(&ap) + joint_motion(j, qdd[i]) + v[i].cross_motion(&sqd);
        let inertia = link_inertia::<S>(j);
        f[i] = inertia.mul_motion(&a[i]) + v[i].cross_force(&inertia.mul_motion(&v[i]));
        xs[i] = x;
    }
    backward_pass(m, &xs, &mut f)
}

/// The Slotine–Li (passivity) inverse dynamics `M(q)·a + C(q,v)·w + G(q)` in
/// one O(n) pass, with `C` the skew-symmetry-preserving Coriolis matrix of
/// [`coriolis_matrix`]. With `w = v` it equals [`rnea`]`(q, v, a)`.
pub fn passivity_rnea<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    v: &[S; N],
    w: &[S; N],
    a: &[S; N],
) -> [S; N] {
    passivity_impl(m, q, v, w, a, true)
}

fn passivity_impl<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    v: &[S; N],
    w: &[S; N],
    acc: &[S; N],
    with_gravity: bool,
) -> [S; N] {
    let a0 = base_acceleration::<S, N>(m, with_gravity);
    let half = S::from_f64(0.5);
    let mut xs = [Transform::identity(); N];
    let mut vb = [Motion::zero(); N];
    let mut wb = [Motion::zero(); N];
    let mut ab = [Motion::zero(); N];
    let mut f = [Force::zero(); N];
    for (i, j) in m.joints().iter().enumerate() {
        let x = j.transform(q[i]);
        let (vp, wp, ap) = match j.parent {
            Some(p) => (vb[p], wb[p], ab[p]),
            None => (Motion::zero(), Motion::zero(), a0),
        };
        let sw = joint_motion(j, w[i]);
        vb[i] = x.apply_motion(&vp) + joint_motion(j, v[i]);
        wb[i] = x.apply_motion(&wp) + sw;
        ab[i] = x.apply_motion(&ap) + joint_motion(j, acc[i]) + vb[i].cross_motion(&sw);
        let inertia = link_inertia::<S>(j);
        let iv = inertia.mul_motion(&vb[i]);
        let iw = inertia.mul_motion(&wb[i]);
        let b = vb[i].cross_force(&iw) + wb[i].cross_force(&iv)
            - inertia.mul_motion(&vb[i].cross_motion(&wb[i]));
        f[i] = inertia.mul_motion(&ab[i]) + b.scale(half);
        xs[i] = x;
    }
    backward_pass(m, &xs, &mut f)
}

/// Gravity torques `G(q)` = [`rnea`]`(q, 0, 0)`.
pub fn gravity<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N]) -> [S; N] {
    let z = [S::zero(); N];
    rnea(m, q, &z, &z)
}

/// Velocity-dependent bias `C(q,q̇)·q̇ + G(q)` = [`rnea`]`(q, q̇, 0)`.
pub fn bias<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N], qd: &[S; N]) -> [S; N] {
    rnea(m, q, qd, &[S::zero(); N])
}

/// Coriolis and centrifugal torques `C(q,q̇)·q̇` (no gravity).
pub fn coriolis_torque<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N], qd: &[S; N]) -> [S; N] {
    rnea_impl(m, q, qd, &[S::zero(); N], false)
}

/// Joint-space inertia matrix `M(q)` by the composite-rigid-body algorithm
/// (symmetric; entries beyond `dof` are zero).
pub fn mass_matrix<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N]) -> JointMatrix<S, N> {
    let joints = m.joints();
    let mut xs = [Transform::identity(); N];
    let mut ic = [RigidInertia::zero(); N];
    for (i, j) in joints.iter().enumerate() {
        xs[i] = j.transform(q[i]);
        ic[i] = link_inertia(j);
    }
    for (i, j) in joints.iter().enumerate().rev() {
        if let Some(p) = j.parent {
            let child = ic[i].transform_to_parent(&xs[i]);
            ic[p] = ic[p].add(&child);
        }
    }
    let mut mm = [[S::zero(); N]; N];
    for (i, j) in joints.iter().enumerate() {
        let mut f = ic[i].mul_motion(&joint_motion(j, S::one()));
        mm[i][i] = project(j, &f);
        let mut k = i;
        while let Some(p) = joints[k].parent {
            f = xs[k].transpose_apply_force(&f);
            k = p;
            let e = project(&joints[k], &f);
            mm[i][k] = e;
            mm[k][i] = e;
        }
    }
    mm
}

/// The Coriolis matrix `C(q,q̇)` of the Slotine–Li factorisation (so that
/// `Ṁ − 2C` is skew-symmetric and `C(q,q̇)·q̇` is the Coriolis torque).
/// Column k is the gravity-free [`passivity_rnea`] with `a = 0`, `w = e_k`;
/// O(n²).
pub fn coriolis_matrix<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
) -> JointMatrix<S, N> {
    let z = [S::zero(); N];
    let mut c = [[S::zero(); N]; N];
    for k in 0..m.dof() {
        let mut e = [S::zero(); N];
        e[k] = S::one();
        let col = passivity_impl(m, q, qd, &e, &z, false);
        for (row, ck) in c.iter_mut().zip(col) {
            row[k] = ck;
        }
    }
    c
}

/// Solves `A·x = b` for the symmetric positive definite leading `n × n`
/// block of `a` by an LDLᵀ factorisation (no pivoting, no square roots, no
/// branches on values). Entries of `x` beyond `n` are zero.
pub fn ldlt_solve<S: Scalar, const N: usize>(
    a: &JointMatrix<S, N>,
    b: &[S; N],
    n: usize,
) -> [S; N] {
    let n = n.min(N);
    // Factor in place: l[i][j] (j < i) holds L, d[j] holds D.
    let mut l = *a;
    let mut d = [S::zero(); N];
    for j in 0..n {
        let mut dj = l[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        d[j] = dj;
        for i in (j + 1)..n {
            let mut s = l[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / dj;
        }
    }
    // L·y = b, D·z = y, Lᵀ·x = z.
    let mut x = [S::zero(); N];
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * x[k];
        }
        x[i] = s;
    }
    for i in 0..n {
        x[i] /= d[i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in (i + 1)..n {
            s -= l[k][i] * x[k];
        }
        x[i] = s;
    }
    x
}

/// Forward dynamics `q̈ = M(q)⁻¹·(τ − C(q,q̇)·q̇ − G(q))` by CRBA and
/// [`ldlt_solve`].
pub fn forward_dynamics<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
    tau: &[S; N],
) -> [S; N] {
    let mm = mass_matrix(m, q);
    let b = bias(m, q, qd);
    let mut rhs = [S::zero(); N];
    for i in 0..m.dof() {
        rhs[i] = tau[i] - b[i];
    }
    ldlt_solve(&mm, &rhs, m.dof())
}

/// A link frame in the base frame: `position` of its origin and `rotation`
/// (link axes → base axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<S> {
    /// Link → base rotation.
    pub rotation: Mat3<S>,
    /// Origin in the base frame, m.
    pub position: Vec3<S>,
}

/// The pose of every link frame in the base frame.
pub fn forward_kinematics<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N]) -> [Pose<S>; N] {
    let base = Pose {
        rotation: Mat3::identity(),
        position: Vec3::zero(),
    };
    let mut poses = [base; N];
    for (i, j) in m.joints().iter().enumerate() {
        let x = j.transform(q[i]);
        let parent = match j.parent {
            Some(p) => poses[p],
            None => base,
        };
        poses[i] = Pose {
            rotation: parent.rotation.mul(&x.rot.transpose()),
            position: parent.position + parent.rotation.mul_vec(&x.pos),
        };
    }
    poses
}

/// Kinetic energy `½·q̇ᵀ·M(q)·q̇ = ½·Σ vᵢ·(Iᵢ·vᵢ)`, J.
pub fn kinetic_energy<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N], qd: &[S; N]) -> S {
    let mut v = [Motion::zero(); N];
    let mut t = S::zero();
    for (i, j) in m.joints().iter().enumerate() {
        let x = j.transform(q[i]);
        let vp = match j.parent {
            Some(p) => v[p],
            None => Motion::zero(),
        };
        v[i] = x.apply_motion(&vp) + joint_motion(j, qd[i]);
        t += v[i].dot(&link_inertia::<S>(j).mul_motion(&v[i]));
    }
    t * S::from_f64(0.5)
}

/// Potential energy in the gravity field, `−Σ mᵢ·g·p_com,i`, J (zero at the
/// base origin); `G(q) = ∂U/∂q`.
pub fn potential_energy<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N]) -> S {
    let poses = forward_kinematics(m, q);
    let g = Vec3::<S>::from_f64(m.gravity);
    let mut u = S::zero();
    for (pose, j) in poses.iter().zip(m.joints()) {
        let com = pose.position + pose.rotation.mul_vec(&Vec3::from_f64(j.link.com));
        u -= S::from_f64(j.link.mass) * g.dot(&com);
    }
    u
}
