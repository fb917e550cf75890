//! The link frames and regrouped inertias the Newton–Euler passes run in,
//! computed once in `f64` when a [`Model`](crate::Model) is built.
//!
//! Two exact transformations, both chosen so that the constants a tracer
//! sees are as sparse as possible:
//!
//! - **Re-framing.** Each link gets a frame `F_i` whose z axis is its joint
//!   axis, whose origin is the foot on that axis of the common normal from
//!   the parent's axis, and whose x axis lies along the common normal to its
//!   first child's axis (modified Denavit–Hartenberg in all but name). The
//!   parent→child rotation is then `C·Rz(q + θ₀)` with `C = Rx(α)` and the
//!   child origin at `(a, 0, d)` in the parent frame. The base frame has z
//!   along the first root axis and gravity in its xz plane. A leaf's x axis
//!   is free: it is turned so the leaf's first moment has no y component.
//! - **Regrouping** (the base inertial parameters of Khalil & Kleinfinger):
//!   the part of a revolute link's inertia that is invariant under rotation
//!   about its axis and has no momentum along it — mass `m`, first moment
//!   `(0, 0, h_z)` and rotational inertia `diag(J_yy, J_yy, 0)` — is moved
//!   to the parent (dropped at the base); of a prismatic link, its rotational
//!   inertia about the origin. The kinetic and potential energies, hence
//!   `M(q)`, the Christoffel `C(q, q̇)` and `G(q)`, are unchanged, and every
//!   revolute link keeps `m = 0`, `h_z = 0`, `J_yy = 0`.

use crate::model::{JointKind, JointModel};
use crate::spatial::{Mat3, RigidInertia, Transform, Vec3};

/// Below this, a geometric quantity is taken as zero (parallel or
/// intersecting axes) and a frame constant is snapped to 0 or ±1.
const EPS: f64 = 1e-12;

/// Axes closer than this (sine of the angle) are treated as parallel.
const PARALLEL: f64 = 1e-9;

/// One link in its Newton–Euler frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeLink {
    /// `C`: the constant rotation from the link frame at `q = 0` (before
    /// `Rz(q + θ₀)` for a revolute joint) to the parent frame.
    pub rot: [[f64; 3]; 3],
    /// `θ₀`: the joint angle offset of a revolute joint (0 for prismatic).
    pub theta0: f64,
    /// The link origin at `q = 0` in the parent frame, m.
    pub pos: [f64; 3],
    /// A prismatic joint's axis in the parent frame (`C·e_z`).
    pub axis: [f64; 3],
    /// Regrouped mass, kg.
    pub mass: f64,
    /// Regrouped first moment about the origin, kg·m.
    pub first_moment: [f64; 3],
    /// Regrouped rotational inertia about the origin, kg·m².
    pub inertia: [[f64; 3]; 3],
}

impl NeLink {
    const EMPTY: NeLink = NeLink {
        rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        theta0: 0.0,
        pos: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        mass: 0.0,
        first_moment: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };
}

/// Every link of a model in its Newton–Euler frame, and the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeFrames<const N: usize> {
    /// Per joint, in the model's order.
    pub links: [NeLink; N],
    /// The base frame's axes in the model's base frame, as rows: a base
    /// vector `g` is `base·g` in the Newton–Euler base frame.
    pub base: [[f64; 3]; 3],
}

impl<const N: usize> NeFrames<N> {
    /// Frames of no joints.
    pub const EMPTY: NeFrames<N> = NeFrames {
        links: [NeLink::EMPTY; N],
        base: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    /// The frames and regrouped inertias of `joints` (topological order,
    /// at most `N`) under `gravity`.
    pub fn build(joints: &[JointModel], gravity: [f64; 3]) -> Self {
        let n = joints.len().min(N);
        let joints = &joints[..n];
        // Each link's frame in its URDF link frame: axes (columns) and origin.
        let mut axes = [Mat3::<f64>::identity(); N];
        let mut origin = [Vec3::<f64>::zero(); N];
        let mut x_dir = [None::<Vec3<f64>>; N];
        // Axis lines: joint i's axis through the link origin along `axis`.
        for (i, j) in joints.iter().enumerate() {
            let u = unit(Vec3::from_f64(j.axis));
            // The first child fixes the x axis and that child's origin.
            if let Some(c) = (i + 1..n).find(|&c| joints[c].parent == Some(i)) {
                let jc = &joints[c];
                let r0 = Mat3::from_f64(jc.origin_rotation);
                let t = Vec3::from_f64(jc.origin_translation);
                let w = unit(r0.mul_vec(&Vec3::from_f64(jc.axis)));
                let (x, s_child) = common_normal(origin[i], u, t, w);
                x_dir[i] = x;
                origin[c] = unit(Vec3::from_f64(jc.axis)).scale(s_child);
            }
            // Other children: the foot of the normal from this axis.
            for c in (i + 1..n).filter(|&c| joints[c].parent == Some(i)).skip(1) {
                let jc = &joints[c];
                let r0 = Mat3::from_f64(jc.origin_rotation);
                let t = Vec3::from_f64(jc.origin_translation);
                let w = unit(r0.mul_vec(&Vec3::from_f64(jc.axis)));
                let (_, s_child) = common_normal(origin[i], u, t, w);
                origin[c] = unit(Vec3::from_f64(jc.axis)).scale(s_child);
            }
            // Orthogonalized: nearly parallel axes leave a normal slightly off.
            let x = match x_dir[i] {
                Some(x) if norm(x - u.scale(x.dot(&u))) > 0.5 => unit(x - u.scale(x.dot(&u))),
                _ => perpendicular(u),
            };
            axes[i] = columns(x, u.cross(&x), u);
        }
        // Link inertias in the new frames, about the new origins.
        let mut inertia = [RigidInertia::<f64>::zero(); N];
        for (i, j) in joints.iter().enumerate() {
            let l = j.link;
            let at_link = RigidInertia::<f64>::from_com(l.mass, l.com, l.inertia);
            // X: F_i → link frame (E = the axes, r = the link origin in F_i).
            inertia[i] = at_link.transform_to_parent(&Transform {
                rot: axes[i],
                pos: -axes[i].tr_mul_vec(&origin[i]),
            });
        }
        // A leaf's x axis is free: turn it so the first moment is in xz.
        for i in 0..n {
            let leaf = !joints[i + 1..].iter().any(|c| c.parent == Some(i));
            if leaf && joints[i].kind == JointKind::Revolute {
                let h = inertia[i].first_moment.0;
                let r = libm::hypot(h[0], h[1]);
                if r > EPS * (1.0 + libm::fabs(h[2])) {
                    let (c, s) = (h[0] / r, h[1] / r);
                    let rz = Mat3([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]);
                    inertia[i] = rotate(&inertia[i], &rz);
                    axes[i] = axes[i].mul(&rz);
                }
            }
        }
        // Base frame: z along the first root axis, gravity in its xz plane.
        let mut base = Mat3::<f64>::identity();
        let mut base_origin = Vec3::<f64>::zero();
        if let Some(r) = joints.iter().position(|j| j.parent.is_none()) {
            let j = &joints[r];
            let r0 = Mat3::from_f64(j.origin_rotation);
            let z = unit(r0.mul_vec(&Vec3::from_f64(j.axis)));
            let g = Vec3::from_f64(gravity);
            let gp = g - z.scale(g.dot(&z));
            let x = if norm(gp) > EPS * (1.0 + norm(g)) {
                unit(gp)
            } else {
                perpendicular(z)
            };
            base = columns(x, z.cross(&x), z);
            base_origin = Vec3::from_f64(j.origin_translation) + r0.mul_vec(&origin[r]);
        }
        // Parent → child constants.
        let mut out = Self::EMPTY;
        out.base = snap_mat(base.transpose()).0;
        for (i, j) in joints.iter().enumerate() {
            let r0 = Mat3::from_f64(j.origin_rotation);
            let t = Vec3::from_f64(j.origin_translation);
            let (pa, po) = match j.parent {
                Some(p) => (axes[p], origin[p]),
                None => (base, base_origin),
            };
            // p_parent_frame = paᵀ·(R₀·(A·x + o) + t − po).
            let full = pa.transpose().mul(&r0).mul(&axes[i]);
            let pos = pa.tr_mul_vec(&(r0.mul_vec(&origin[i]) + t - po));
            let link = &mut out.links[i];
            let ps = norm(pos);
            link.pos = pos.0.map(|v| tiny_to_zero(v, ps));
            link.axis = snap_vec(Vec3(full.0.map(|row| row[2]))).0;
            match j.kind {
                JointKind::Revolute => {
                    // θ₀ turns the reference x (parent x projected on the plane
                    // ⟂ the joint axis) onto the link's x: C = full·Rz(−θ₀).
                    let z = Vec3(full.0.map(|row| row[2]));
                    let xl = Vec3(full.0.map(|row| row[0]));
                    let ex = Vec3::new(1.0, 0.0, 0.0);
                    let xr = ex - z.scale(ex.dot(&z));
                    let xr = if norm(xr) > EPS {
                        unit(xr)
                    } else {
                        perpendicular(z)
                    };
                    let th = libm::atan2(xr.cross(&xl).dot(&z), xr.dot(&xl));
                    let (s, c) = (libm::sin(th), libm::cos(th));
                    let rz_minus = Mat3([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]);
                    // A quarter-turn offset stays in C (a signed permutation
                    // there costs nothing; q + θ₀ costs an addition).
                    let quarter = libm::round(th / core::f64::consts::FRAC_PI_2);
                    if libm::fabs(th - quarter * core::f64::consts::FRAC_PI_2) < EPS {
                        link.rot = snap_mat(full).0;
                        link.theta0 = 0.0;
                    } else {
                        link.rot = snap_mat(full.mul(&rz_minus)).0;
                        link.theta0 = th;
                    }
                }
                JointKind::Prismatic => link.rot = snap_mat(full).0,
            }
        }
        // Regroup from the leaves to the root.
        for i in (0..n).rev() {
            let j = &joints[i];
            let moved = match j.kind {
                JointKind::Revolute => {
                    let yy = inertia[i].rotational.0[1][1];
                    RigidInertia {
                        mass: inertia[i].mass,
                        first_moment: Vec3::new(0.0, 0.0, inertia[i].first_moment.0[2]),
                        rotational: Mat3([[yy, 0.0, 0.0], [0.0, yy, 0.0], [0.0, 0.0, 0.0]]),
                    }
                }
                JointKind::Prismatic => RigidInertia {
                    mass: 0.0,
                    first_moment: Vec3::zero(),
                    rotational: inertia[i].rotational,
                },
            };
            let kept = &mut inertia[i];
            kept.mass -= moved.mass;
            kept.first_moment = kept.first_moment - moved.first_moment;
            kept.rotational = kept.rotational.sub(&moved.rotational);
            // Exact zeros where the regrouping empties an entry.
            if j.kind == JointKind::Revolute {
                kept.mass = 0.0;
                kept.first_moment.0[2] = 0.0;
                kept.rotational.0[1][1] = 0.0;
            } else {
                kept.rotational = Mat3::zero();
            }
            if let Some(p) = j.parent {
                // Any q: the moved part is invariant under the joint's motion.
                let l = &out.links[i];
                let x = Transform {
                    rot: Mat3(l.rot).mul(&rz(l.theta0)).transpose(),
                    pos: Vec3(l.pos),
                };
                inertia[p] = inertia[p].add(&moved.transform_to_parent(&x));
            }
        }
        for (link, inertia) in out.links.iter_mut().zip(&inertia) {
            // Rounding residue of entries that are zero by symmetry.
            let r = &inertia.rotational.0;
            let scale = libm::fabs(r[0][0]) + libm::fabs(r[1][1]) + libm::fabs(r[2][2]);
            let hs = norm(inertia.first_moment);
            link.mass = inertia.mass;
            link.first_moment = inertia.first_moment.0.map(|v| tiny_to_zero(v, hs));
            link.inertia = r.map(|row| row.map(|v| tiny_to_zero(v, scale)));
        }
        out
    }
}

/// `Rz(θ)` (maps rotated coordinates to fixed ones).
fn rz(th: f64) -> Mat3<f64> {
    let (s, c) = (libm::sin(th), libm::cos(th));
    Mat3([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
}

/// The inertia re-expressed in axes `r` (columns: the new axes in the old).
fn rotate(i: &RigidInertia<f64>, r: &Mat3<f64>) -> RigidInertia<f64> {
    i.transform_to_parent(&Transform {
        rot: *r,
        pos: Vec3::zero(),
    })
}

fn norm(v: Vec3<f64>) -> f64 {
    libm::sqrt(v.dot(&v))
}

fn unit(v: Vec3<f64>) -> Vec3<f64> {
    v.scale(1.0 / norm(v))
}

fn columns(x: Vec3<f64>, y: Vec3<f64>, z: Vec3<f64>) -> Mat3<f64> {
    Mat3([
        [x.0[0], y.0[0], z.0[0]],
        [x.0[1], y.0[1], z.0[1]],
        [x.0[2], y.0[2], z.0[2]],
    ])
}

/// A unit vector perpendicular to the unit vector `u`.
fn perpendicular(u: Vec3<f64>) -> Vec3<f64> {
    let e = if libm::fabs(u.0[0]) < 0.9 {
        Vec3::new(1.0, 0.0, 0.0)
    } else {
        Vec3::new(0.0, 1.0, 0.0)
    };
    unit(e - u.scale(e.dot(&u)))
}

/// The common normal from the line `o + s·u` to the line `t + s·w` (unit
/// directions): its direction (`None` when the lines coincide) and the
/// parameter on the second line of its foot. Parallel lines take the
/// normal through `o`.
fn common_normal(
    o: Vec3<f64>,
    u: Vec3<f64>,
    t: Vec3<f64>,
    w: Vec3<f64>,
) -> (Option<Vec3<f64>>, f64) {
    let n = u.cross(&w);
    let d = t - o;
    if norm(n) > PARALLEL {
        let b = u.dot(&w);
        let (e, f) = (u.dot(&d), w.dot(&d));
        let den = 1.0 - b * b;
        let s1 = (e - b * f) / den;
        let s2 = (b * e - f) / den;
        let gap = d + w.scale(s2) - u.scale(s1);
        // Intersecting axes: the normal is u × w.
        let x = if norm(gap) > EPS { unit(gap) } else { unit(n) };
        (Some(x), s2)
    } else {
        let s2 = -w.dot(&d);
        let gap = d + w.scale(s2);
        let x = (norm(gap) > EPS).then(|| unit(gap));
        (x, s2)
    }
}

fn snap(c: f64) -> f64 {
    if libm::fabs(c) < EPS {
        0.0
    } else if libm::fabs(c - 1.0) < EPS {
        1.0
    } else if libm::fabs(c + 1.0) < EPS {
        -1.0
    } else {
        c
    }
}

/// `v`, or 0 when it is rounding residue next to `scale`.
fn tiny_to_zero(v: f64, scale: f64) -> f64 {
    if libm::fabs(v) <= 1e-14 * scale {
        0.0
    } else {
        v
    }
}

fn snap_vec(v: Vec3<f64>) -> Vec3<f64> {
    Vec3(v.0.map(snap))
}

fn snap_mat(m: Mat3<f64>) -> Mat3<f64> {
    Mat3(m.0.map(|r| r.map(snap)))
}
