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
//!   [`forward_kinematics`], [`momentum_and_rate`] (`M·q̇` and `Ṁ·q̇` in one
//!   O(n) pass).
//!
//! All functions are generic over [`Scalar`], never branch on a value, and
//! allocate nothing. Vectors are `[S; N]` with `N` the model capacity; only
//! the first `model.dof()` entries are read or written (the rest are zero).

use crate::model::{JointKind, JointModel, Model};
use crate::scalar::{Dual, Scalar};
use crate::spatial::{Force, Mat3, Motion, RigidInertia, Vec3};

pub mod frames;
pub mod reference;

pub use frames::{NeFrames, NeLink};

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

/// `Rz(θ)ᵀ·v` from `(c, s) = (cos θ, sin θ)`.
#[inline]
fn rz_t<S: Scalar>(c: S, s: S, v: &Vec3<S>) -> Vec3<S> {
    let [x, y, z] = v.0;
    Vec3([c * x + s * y, c * y - s * x, z])
}

/// `Rz(θ)·v` from `(c, s) = (cos θ, sin θ)`.
#[inline]
fn rz<S: Scalar>(c: S, s: S, v: &Vec3<S>) -> Vec3<S> {
    let [x, y, z] = v.0;
    Vec3([c * x - s * y, s * x + c * y, z])
}

/// `v × (k·e_z)`.
#[inline]
fn cross_z<S: Scalar>(v: &Vec3<S>, k: S) -> Vec3<S> {
    Vec3([v.0[1] * k, -(v.0[0] * k), S::zero()])
}

/// What a joint's axis takes of a force `f` and moment `n` about its link
/// origin, in its link frame (z along the axis): the moment's z for a
/// revolute joint, the force's z for a prismatic one.
#[inline]
fn axis_component<S: Scalar>(kind: JointKind, f: &Vec3<S>, n: &Vec3<S>) -> S {
    match kind {
        JointKind::Revolute => n.0[2],
        JointKind::Prismatic => f.0[2],
    }
}

/// `U = [α]× + [ω_w]×·[ω_v]×`, so `U·x = α × x + ω_w × (ω_v × x)`: what the
/// acceleration of a point at `x` (and the force of a first moment `x`)
/// adds. Formed once per link for its own first moment and its children's
/// origins; with `ω_w = ω_v` its products are shared.
#[inline]
fn coupling<S: Scalar>(al: &Vec3<S>, ww: &Vec3<S>, wv: &Vec3<S>) -> Mat3<S> {
    let [a0, a1, a2] = al.0;
    let p = |i: usize, j: usize| wv.0[i] * ww.0[j];
    // ω_w × (ω_v × x) = ω_v·(ω_w·x) − x·(ω_w·ω_v): the diagonal is minus
    // the other two products.
    Mat3([
        [-(p(1, 1) + p(2, 2)), p(0, 1) - a2, p(0, 2) + a1],
        [p(1, 0) + a2, -(p(0, 0) + p(2, 2)), p(1, 2) - a0],
        [p(2, 0) - a1, p(2, 1) + a0, -(p(0, 0) + p(1, 1))],
    ])
}

/// The Newton–Euler frames of `m`: its cache, or computed now (after
/// [`Model::joints_mut`] until the model is refreshed).
macro_rules! ne_frames {
    ($m:expr, $local:ident) => {
        match $m.ne_frames() {
            Some(f) => f,
            None => {
                $local = NeFrames::build($m.joints(), $m.gravity);
                &$local
            }
        }
    };
}

/// How link `i` sits in its parent at the current `q`.
#[derive(Clone, Copy)]
struct Placement<S> {
    /// `C`: constant rotation.
    rot: Mat3<S>,
    /// `(cos, sin)` of `q + θ₀` (revolute), `(1, 0)` for prismatic.
    cs: (S, S),
    /// The link origin in the parent frame.
    pos: Vec3<S>,
}

impl<S: Scalar> Placement<S> {
    /// The link at its parent's origin, axes aligned (an unused slot).
    #[inline]
    fn identity() -> Self {
        Placement {
            rot: Mat3::identity(),
            cs: (S::one(), S::zero()),
            pos: Vec3::zero(),
        }
    }

    #[inline]
    fn new(j: &JointModel, l: &NeLink, q: S) -> Self {
        let rot = Mat3::from_f64(l.rot);
        match j.kind {
            JointKind::Revolute => {
                let th = q + S::from_f64(l.theta0);
                Placement {
                    rot,
                    cs: th.cos_sin(),
                    pos: Vec3::from_f64(l.pos),
                }
            }
            JointKind::Prismatic => Placement {
                rot,
                cs: (S::one(), S::zero()),
                pos: Vec3::from_f64(l.pos) + Vec3::from_f64(l.axis).scale(q),
            },
        }
    }

    /// A parent-frame vector in the link frame.
    #[inline]
    fn in_child(&self, kind: JointKind, v: &Vec3<S>) -> Vec3<S> {
        let w = self.rot.tr_mul_vec(v);
        match kind {
            JointKind::Revolute => rz_t(self.cs.0, self.cs.1, &w),
            JointKind::Prismatic => w,
        }
    }

    /// A link-frame vector in the parent frame.
    #[inline]
    fn in_parent(&self, kind: JointKind, v: &Vec3<S>) -> Vec3<S> {
        match kind {
            JointKind::Revolute => self.rot.mul_vec(&rz(self.cs.0, self.cs.1, v)),
            JointKind::Prismatic => self.rot.mul_vec(v),
        }
    }

    /// A force `f` and moment `n` about this link's origin as the force and
    /// moment about the parent's origin, in the parent's axes.
    #[inline]
    fn wrench_in_parent(&self, kind: JointKind, f: &Vec3<S>, n: &Vec3<S>) -> (Vec3<S>, Vec3<S>) {
        let fp = self.in_parent(kind, f);
        let np = self.in_parent(kind, n) + self.pos.cross(&fp);
        (fp, np)
    }
}

/// The Newton–Euler pass behind [`rnea`] (`w = None`: the second velocity
/// is `v`) and [`passivity_rnea`] (`w = Some(..)`): link frames and
/// regrouped inertias from [`NeFrames`], 3-vectors only — angular velocity
/// `ω`, angular acceleration `α`, the acceleration `ã` of the link origin
/// (no linear velocities), forces and moments about the link origin.
///
/// Slotine–Li in these terms (from the spatial per-body form of
/// [`passivity_rnea`]): `α = Eα_p + e_z·a + (Eω_v,p) × e_z·w`,
/// `ã = E(ã_p + U_p·r)`, `F = m·ã + U·h`,
/// `N = J·α + h × ã + ½(ω_v × Jω_w + ω_w × Jω_v − J(ω_v × ω_w))`, with
/// `U = [α]× + [ω_w]×[ω_v]×`; with `w = v` the last term is `ω × Jω`.
fn ne_impl<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    v: &[S; N],
    w: Option<&[S; N]>,
    acc: &[S; N],
    with_gravity: bool,
) -> [S; N] {
    let local;
    let fr = ne_frames!(m, local);
    let a0 = if with_gravity {
        let g = m.gravity;
        Mat3::<S>::from_f64(fr.base).mul_vec(&Vec3::from_f64([-g[0], -g[1], -g[2]]))
    } else {
        Vec3::zero()
    };
    let half = S::from_f64(0.5);
    let mut place = [Placement::identity(); N];
    let mut wv = [Vec3::zero(); N];
    let mut ww = [Vec3::zero(); N];
    let mut al = [Vec3::zero(); N];
    let mut lin = [Vec3::zero(); N];
    let mut cpl = [Mat3::zero(); N];
    let mut f = [Vec3::zero(); N];
    let mut n = [Vec3::zero(); N];
    for (i, j) in m.joints().iter().enumerate() {
        let l = &fr.links[i];
        let x = Placement::new(j, l, q[i]);
        let vi = v[i];
        let wi = w.map_or(vi, |w| w[i]);
        // Parent quantities in the link frame (the base does not move).
        let (pv, pw, pal, plin) = match j.parent {
            Some(p) => {
                let pv = x.in_child(j.kind, &wv[p]);
                let pw = match w {
                    Some(_) => x.in_child(j.kind, &ww[p]),
                    None => pv,
                };
                let origin = lin[p] + cpl[p].mul_vec(&x.pos);
                (
                    pv,
                    pw,
                    x.in_child(j.kind, &al[p]),
                    x.in_child(j.kind, &origin),
                )
            }
            None => (
                Vec3::zero(),
                Vec3::zero(),
                Vec3::zero(),
                x.in_child(j.kind, &a0),
            ),
        };
        match j.kind {
            JointKind::Revolute => {
                wv[i] = pv + Vec3([S::zero(), S::zero(), vi]);
                ww[i] = pw + Vec3([S::zero(), S::zero(), wi]);
                al[i] = pal + Vec3([S::zero(), S::zero(), acc[i]]) + cross_z(&pv, wi);
                lin[i] = plin;
            }
            JointKind::Prismatic => {
                wv[i] = pv;
                ww[i] = pw;
                al[i] = pal;
                let cor = match w {
                    Some(_) => cross_z(&pv, wi) + cross_z(&pw, vi),
                    None => cross_z(&pv, vi + vi),
                };
                lin[i] = plin + Vec3([S::zero(), S::zero(), acc[i]]) + cor;
            }
        }
        let (omv, omw) = (wv[i], if w.is_some() { ww[i] } else { wv[i] });
        cpl[i] = coupling(&al[i], &omw, &omv);
        let mass = S::from_f64(l.mass);
        let h = Vec3::<S>::from_f64(l.first_moment);
        let jm = Mat3::<S>::from_f64(l.inertia);
        f[i] = lin[i].scale(mass) + cpl[i].mul_vec(&h);
        let gyro = match w {
            Some(_) => {
                let jv = jm.mul_vec(&omv);
                let jw = jm.mul_vec(&omw);
                (omv.cross(&jw) + omw.cross(&jv) - jm.mul_vec(&omv.cross(&omw))).scale(half)
            }
            None => omv.cross(&jm.mul_vec(&omv)),
        };
        n[i] = jm.mul_vec(&al[i]) + h.cross(&lin[i]) + gyro;
        place[i] = x;
    }
    let mut tau = [S::zero(); N];
    for (i, j) in m.joints().iter().enumerate().rev() {
        tau[i] = axis_component(j.kind, &f[i], &n[i]);
        if let Some(p) = j.parent {
            let (fp, np) = place[i].wrench_in_parent(j.kind, &f[i], &n[i]);
            f[p] += fp;
            n[p] += np;
        }
    }
    tau
}

/// Recursive Newton–Euler inverse dynamics:
/// `τ = M(q)·q̈ + C(q,q̇)·q̇ + G(q)` (gravity from `model.gravity`), in the
/// link frames and regrouped inertias of [`NeFrames`] (the spatial
/// algorithm it replaces is [`reference::rnea`]).
pub fn rnea<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
    qdd: &[S; N],
) -> [S; N] {
    ne_impl(m, q, qd, None, qdd, true)
}

/// The Slotine–Li (passivity) inverse dynamics `M(q)·a + C(q,v)·w + G(q)` in
/// one O(n) pass, with `C` the skew-symmetry-preserving Coriolis matrix of
/// [`coriolis_matrix`]. With `w = v` it equals [`rnea`]`(q, v, a)`. The
/// spatial form it is derived from is [`reference::passivity_rnea`].
pub fn passivity_rnea<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    v: &[S; N],
    w: &[S; N],
    a: &[S; N],
) -> [S; N] {
    ne_impl(m, q, v, Some(w), a, true)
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
    ne_impl(m, q, qd, None, &[S::zero(); N], false)
}

/// The generalized momentum `M(q)·q̇` and its rate at fixed `q̇`,
/// `Ṁ(q,q̇)·q̇`: `M(q)·q̇` is the gravity-free [`rnea`]`(q, 0, q̇)`, and one
/// such O(n) pass on duals seeded with `q̇` gives both. (Through `Ṁ` it
/// takes one CRBA on duals and n² products.)
pub fn momentum_and_rate<S: Scalar, const N: usize>(
    m: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
) -> ([S; N], [S; N]) {
    let mut q_dual = [Dual::constant(S::zero()); N];
    let mut acc = [Dual::constant(S::zero()); N];
    for i in 0..N {
        q_dual[i] = Dual {
            re: q[i],
            eps: qd[i],
        };
        acc[i] = Dual::constant(qd[i]);
    }
    let rest = [Dual::constant(S::zero()); N];
    let p = ne_impl(m, &q_dual, &rest, None, &acc, false);
    (p.map(|x| x.re), p.map(|x| x.eps))
}

/// `Rz(θ)·J·Rz(θ)ᵀ` of a symmetric `J`, from `(c, s) = (cos θ, sin θ)`.
#[inline]
fn rz_sandwich<S: Scalar>(c: S, s: S, j: &Mat3<S>) -> Mat3<S> {
    let [[a, b, e], [_, d, f], [_, _, g]] = j.0;
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let xx = cc * a - (cs + cs) * b + ss * d;
    let yy = ss * a + (cs + cs) * b + cc * d;
    let xy = cs * (a - d) + (cc - ss) * b;
    let xz = c * e - s * f;
    let yz = s * e + c * f;
    Mat3([[xx, xy, xz], [xy, yy, yz], [xz, yz, g]])
}

/// `C·K·Cᵀ` of a symmetric `K` (the upper triangle, mirrored).
#[inline]
fn sandwich<S: Scalar>(c: &Mat3<S>, k: &Mat3<S>) -> Mat3<S> {
    let ck = c.mul(k);
    let mut out = Mat3::zero();
    for a in 0..3 {
        for b in a..3 {
            let mut t = S::zero();
            for i in 0..3 {
                t += ck.0[a][i] * c.0[b][i];
            }
            out.0[a][b] = t;
            out.0[b][a] = t;
        }
    }
    out
}

/// Joint-space inertia matrix `M(q)` by the composite-rigid-body algorithm
/// in the Newton–Euler frames and regrouped inertias of [`NeFrames`]
/// (symmetric; entries beyond `dof` are zero): each link's composite mass,
/// first moment and rotational inertia about its origin, gathered towards
/// the root, then per joint the momentum of the composite body moving with
/// that joint alone, carried up the chain and projected on each ancestor's
/// axis. 3-vectors only, like [`rnea`]; the spatial algorithm it replaces is
/// [`reference::mass_matrix`].
pub fn mass_matrix<S: Scalar, const N: usize>(m: &Model<N>, q: &[S; N]) -> JointMatrix<S, N> {
    let local;
    let fr = ne_frames!(m, local);
    let joints = m.joints();
    let mut place = [Placement::identity(); N];
    let mut mass = [S::zero(); N];
    let mut moment = [Vec3::zero(); N];
    let mut inertia = [Mat3::zero(); N];
    for (i, j) in joints.iter().enumerate() {
        let l = &fr.links[i];
        place[i] = Placement::new(j, l, q[i]);
        mass[i] = S::from_f64(l.mass);
        moment[i] = Vec3::from_f64(l.first_moment);
        inertia[i] = Mat3::from_f64(l.inertia);
    }
    for (i, j) in joints.iter().enumerate().rev() {
        let Some(p) = j.parent else { continue };
        let x = &place[i];
        let mi = mass[i];
        // The child's first moment and inertia turned into the parent's
        // axes, then shifted to its origin (r: the child origin there):
        // J' = R·J·Rᵀ + m(|r|²·1 − r·rᵀ) + 2(r·h')·1 − (r·h'ᵀ + h'·rᵀ).
        let h = x.in_parent(j.kind, &moment[i]);
        let turned = match j.kind {
            JointKind::Revolute => rz_sandwich(x.cs.0, x.cs.1, &inertia[i]),
            JointKind::Prismatic => inertia[i],
        };
        let mut jp = sandwich(&x.rot, &turned);
        let r = x.pos;
        let diagonal = mi * r.dot(&r) + S::from_f64(2.0) * r.dot(&h);
        for a in 0..3 {
            for b in a..3 {
                let mut t =
                    jp.0[a][b] - (mi * r.0[a] * r.0[b] + (r.0[a] * h.0[b] + h.0[a] * r.0[b]));
                if a == b {
                    t += diagonal;
                }
                jp.0[a][b] = t;
                jp.0[b][a] = t;
            }
        }
        mass[p] += mi;
        moment[p] = moment[p] + r.scale(mi) + h;
        inertia[p] = inertia[p].add(&jp);
    }
    let mut mm = [[S::zero(); N]; N];
    for (i, j) in joints.iter().enumerate() {
        // The composite body's momentum (force f, moment n about the link
        // origin) at unit rate of joint i alone.
        let (mut f, mut n) = match j.kind {
            // f = e_z × h, n = J·e_z.
            JointKind::Revolute => (
                Vec3([-moment[i].0[1], moment[i].0[0], S::zero()]),
                Vec3([inertia[i].0[0][2], inertia[i].0[1][2], inertia[i].0[2][2]]),
            ),
            // f = m·e_z, n = h × e_z.
            JointKind::Prismatic => (
                Vec3([S::zero(), S::zero(), mass[i]]),
                Vec3([moment[i].0[1], -moment[i].0[0], S::zero()]),
            ),
        };
        mm[i][i] = axis_component(j.kind, &f, &n);
        let mut k = i;
        while let Some(p) = joints[k].parent {
            (f, n) = place[k].wrench_in_parent(joints[k].kind, &f, &n);
            k = p;
            let e = axis_component(joints[k].kind, &f, &n);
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
        let col = ne_impl(m, q, qd, Some(&e), &z, false);
        for (row, ck) in c.iter_mut().zip(col) {
            row[k] = ck;
        }
    }
    c
}

/// Solves `A·x = b` for the symmetric positive definite leading `n × n`
/// block of `a` by an `LᵀDL` factorisation (Featherstone's, RBDA §6.5: `L`
/// unit lower triangular, eliminated from the last row up; no pivoting, no
/// square roots, no branches on values). Entries of `x` beyond `n` are zero.
///
/// Eliminating from the last index up is what a mass matrix wants: its
/// joints number parents before children, so row `k`'s nonzeros are `k`'s
/// ancestors and every update lands on an entry that is already nonzero —
/// no fill-in between the branches of a tree (in `LDLᵀ` order the two arms
/// of a dual-arm machine fill each other's block). Traced, the zeros fold
/// away; over `f64` the work is the same as `LDLᵀ`'s.
#[allow(clippy::needless_range_loop)] // triangular loops read best indexed
pub fn ldlt_solve<S: Scalar, const N: usize>(
    a: &JointMatrix<S, N>,
    b: &[S; N],
    n: usize,
) -> [S; N] {
    let n = n.min(N);
    // Factor in place, lower triangle: l[k][i] (i < k) holds L, l[k][k] D.
    let mut l = *a;
    let mut row = [S::zero(); N];
    for k in (0..n).rev() {
        let dk = l[k][k];
        for i in 0..k {
            // D_k·L_ki, then L_ki.
            row[i] = l[k][i];
            l[k][i] = row[i] / dk;
        }
        for i in 0..k {
            for j in 0..=i {
                l[i][j] -= l[k][i] * row[j];
            }
        }
    }
    // Lᵀ·z = b (from the last row up), D·y = z, L·x = y.
    let mut x = *b;
    for v in &mut x[n..] {
        *v = S::zero();
    }
    for k in (0..n).rev() {
        for i in 0..k {
            x[i] -= l[k][i] * x[k];
        }
    }
    for i in 0..n {
        x[i] /= l[i][i];
    }
    for i in 0..n {
        for k in 0..i {
            x[i] -= l[i][k] * x[k];
        }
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
