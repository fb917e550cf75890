//! The spatial (Featherstone) RNEA, Slotine–Li pass and CRBA that
//! [`rnea`](super::rnea), [`passivity_rnea`](super::passivity_rnea) and
//! [`mass_matrix`](super::mass_matrix) replaced: 6-D motion and force
//! vectors, Plücker transforms, the link inertias as given. Kept as the
//! reference the property tests and the benchmarks compare the
//! Newton–Euler passes with.

use super::{JointMatrix, base_acceleration, joint_motion, link_inertia, project};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion, RigidInertia, Transform};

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
/// `τ = M(q)·q̈ + C(q,q̇)·q̇ + G(q)` (gravity from `model.gravity`), spatial.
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
/// [`coriolis_matrix`](super::coriolis_matrix). With `w = v` it equals [`rnea`]`(q, v, a)`.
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

/// `C(q,q̇)·q̇` by the spatial pass (no gravity).
pub fn coriolis_torque<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N], qd: &[S; N]) -> [S; N] {
    rnea_impl(m, q, qd, &[S::zero(); N], false)
}

/// Joint-space inertia matrix `M(q)` by the composite-rigid-body algorithm,
/// spatial (symmetric; entries beyond `dof` are zero).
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
