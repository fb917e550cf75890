//! Rigid transforms and 3×3 algebra of the URDF conversion (URDF's
//! fixed-axis roll–pitch–yaw).

// ---------------------------------------------------------------------------
// Rigid transforms.

pub(super) type M3 = [[f64; 3]; 3];

/// A rigid transform: x_parent = r·x_child + p.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tf {
    pub(super) r: M3,
    pub(super) p: [f64; 3],
}

impl Tf {
    pub(super) const IDENTITY: Tf = Tf {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    /// `self` followed by `next` (next is expressed in self's child frame).
    pub(super) fn then(&self, next: &Tf) -> Tf {
        Tf {
            r: mul(&self.r, &next.r),
            p: self.apply(next.p),
        }
    }

    pub(super) fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        let rx = mul_vec(&self.r, x);
        [rx[0] + self.p[0], rx[1] + self.p[1], rx[2] + self.p[2]]
    }
}

pub(super) fn mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

pub(super) fn mul_vec(a: &M3, x: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * x[k]).sum())
}

pub(super) fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// R·I·Rᵀ.
pub(super) fn rotate(r: &M3, i: &M3) -> M3 {
    mul(&mul(r, i), &transpose(r))
}

/// The tensor of URDF entries ixx, ixy, ixz, iyy, iyz, izz.
pub(super) fn tensor(e: &[f64; 6]) -> M3 {
    [[e[0], e[1], e[2]], [e[1], e[3], e[4]], [e[2], e[4], e[5]]]
}

/// URDF roll–pitch–yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub(super) fn rpy_to_matrix([roll, pitch, yaw]: [f64; 3]) -> M3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The inverse of [`rpy_to_matrix`]; at pitch ±π/2 the roll is taken as 0.
pub(super) fn matrix_to_rpy(r: &M3) -> [f64; 3] {
    let cp = (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
    let pitch = (-r[2][0]).atan2(cp);
    if cp > 1e-10 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else {
        [0.0, pitch, (-r[0][1]).atan2(r[1][1])]
    }
}
