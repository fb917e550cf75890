//! Models shared by the core tests: closed-form textbook cases and random trees.
#![allow(dead_code)]

use hydrac_core::FrictionSite;
use hydrac_core::hydraulics::{Supply, Valve};
use hydrac_core::{
    Actuator, CylinderGeometry, Friction, HydraulicSupply, JointKind, JointModel, LinkInertia,
    Lugre, Model, Mounting,
};

pub const G: f64 = 9.81;

pub fn supply() -> HydraulicSupply {
    HydraulicSupply {
        supply: Supply::ConstantPressure(10e6),
        tank: 0.1e6,
        bulk_modulus: 0.9e9,
    }
}

fn rod_inertia(mass: f64, izz: f64) -> LinkInertia {
    LinkInertia {
        mass,
        com: [0.0; 3],
        inertia: [[0.01, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, izz]],
    }
}

/// Parameters of the planar 2-link arm (joints about z, links along x,
/// gravity −y).
pub struct Planar2 {
    pub l1: f64,
    pub lc1: f64,
    pub lc2: f64,
    pub m1: f64,
    pub m2: f64,
    pub i1: f64,
    pub i2: f64,
}

pub const PLANAR2: Planar2 = Planar2 {
    l1: 1.1,
    lc1: 0.45,
    lc2: 0.6,
    m1: 12.0,
    m2: 7.5,
    i1: 0.9,
    i2: 0.55,
};

pub fn planar2() -> Model<2> {
    let p = &PLANAR2;
    let mut m = Model::<2>::new([0.0, -G, 0.0], supply());
    let mut l1 = rod_inertia(p.m1, p.i1);
    l1.com = [p.lc1, 0.0, 0.0];
    m.push(JointModel {
        axis: [0.0, 0.0, 1.0],
        limits: [-3.0, 3.0],
        link: l1,
        ..JointModel::EMPTY
    })
    .unwrap();
    let mut l2 = rod_inertia(p.m2, p.i2);
    l2.com = [p.lc2, 0.0, 0.0];
    m.push(JointModel {
        axis: [0.0, 0.0, 1.0],
        parent: Some(0),
        origin_translation: [p.l1, 0.0, 0.0],
        limits: [-3.0, 3.0],
        link: l2,
        ..JointModel::EMPTY
    })
    .unwrap();
    m
}

/// Closed-form M, C (Christoffel) and G of the planar arm.
pub fn planar2_closed_form(q: [f64; 2], qd: [f64; 2]) -> ([[f64; 2]; 2], [[f64; 2]; 2], [f64; 2]) {
    let p = &PLANAR2;
    let c2 = q[1].cos();
    let m11 = p.m1 * p.lc1 * p.lc1
        + p.i1
        + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2.0 * p.l1 * p.lc2 * c2)
        + p.i2;
    let m12 = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.i2;
    let m22 = p.m2 * p.lc2 * p.lc2 + p.i2;
    let h = -p.m2 * p.l1 * p.lc2 * q[1].sin();
    let c = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]];
    let g1 = (p.m1 * p.lc1 + p.m2 * p.l1) * G * q[0].cos() + p.m2 * p.lc2 * G * (q[0] + q[1]).cos();
    let g2 = p.m2 * p.lc2 * G * (q[0] + q[1]).cos();
    ([[m11, m12], [m12, m22]], c, [g1, g2])
}

/// A pendulum: revolute about y, point-like bob of mass `m` and inertia
/// `iyy` at distance `l` below the axis (q = 0 hanging), gravity −z.
pub fn pendulum(m: f64, l: f64, iyy: f64) -> Model<1> {
    let mut model = Model::<1>::new([0.0, 0.0, -G], supply());
    model
        .push(JointModel {
            axis: [0.0, 1.0, 0.0],
            limits: [-3.0, 3.0],
            link: LinkInertia {
                mass: m,
                com: [0.0, 0.0, -l],
                inertia: [[0.3, 0.0, 0.0], [0.0, iyy, 0.0], [0.0, 0.0, 0.2]],
            },
            ..JointModel::EMPTY
        })
        .unwrap();
    model
}

/// A prismatic joint along `axis` (in a joint frame rotated by `origin_rotation`)
/// carrying mass `m`, gravity −z.
pub fn prismatic(m: f64, axis: [f64; 3], origin_rotation: [[f64; 3]; 3]) -> Model<1> {
    let mut model = Model::<1>::new([0.0, 0.0, -G], supply());
    model
        .push(JointModel {
            kind: JointKind::Prismatic,
            axis,
            origin_rotation,
            origin_translation: [0.3, -0.2, 0.5],
            limits: [0.0, 1.0],
            link: LinkInertia {
                mass: m,
                com: [0.1, 0.05, -0.2],
                inertia: [[0.4, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.6]],
            },
            ..JointModel::EMPTY
        })
        .unwrap();
    model
}

/// Revolute about z carrying a prismatic joint along x with a point mass `m`
/// at radius `r = x0 + q2`; the revolute link has inertia `i0` about z.
/// Gravity along −z (no effect in the plane).
pub fn polar(i0: f64, m: f64, x0: f64) -> Model<2> {
    let mut model = Model::<2>::new([0.0, 0.0, -G], supply());
    model
        .push(JointModel {
            limits: [-3.0, 3.0],
            link: LinkInertia {
                mass: 3.0,
                com: [0.0; 3],
                inertia: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, i0]],
            },
            ..JointModel::EMPTY
        })
        .unwrap();
    model
        .push(JointModel {
            kind: JointKind::Prismatic,
            axis: [1.0, 0.0, 0.0],
            parent: Some(0),
            origin_translation: [x0, 0.0, 0.0],
            limits: [0.0, 1.0],
            link: LinkInertia {
                mass: m,
                com: [0.0; 3],
                inertia: [[0.0; 3]; 3],
            },
            ..JointModel::EMPTY
        })
        .unwrap();
    model
}

/// Deterministic random numbers (splitmix64) for model generation.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

fn rpy_matrix(r: f64, p: f64, y: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

/// A physically valid random inertia tensor (principal moments obeying the
/// triangle inequality, random orientation).
pub fn random_inertia(rng: &mut Rng, mass: f64) -> [[f64; 3]; 3] {
    // Principal moments from a random mass distribution along three axes.
    let (a, b, c) = (
        rng.uniform(0.05, 0.8),
        rng.uniform(0.05, 0.8),
        rng.uniform(0.05, 0.8),
    );
    let d = [
        mass * (b * b + c * c) / 5.0,
        mass * (a * a + c * c) / 5.0,
        mass * (a * a + b * b) / 5.0,
    ];
    let r = rpy_matrix(
        rng.uniform(-3.0, 3.0),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-3.0, 3.0),
    );
    let mut rd = r;
    for row in rd.iter_mut() {
        for (k, e) in row.iter_mut().enumerate() {
            *e *= d[k];
        }
    }
    let rt = [
        [r[0][0], r[1][0], r[2][0]],
        [r[0][1], r[1][1], r[2][1]],
        [r[0][2], r[1][2], r[2][2]],
    ];
    let i = mat_mul(&rd, &rt);
    // Symmetrize exactly.
    let mut s = i;
    for p in 0..3 {
        for q in 0..3 {
            s[p][q] = 0.5 * (i[p][q] + i[q][p]);
        }
    }
    s
}

/// A random kinematic tree with `n` joints (mixed revolute/prismatic, random
/// axes, origins, masses and inertias, random gravity direction), with a
/// triangle-mounted cylinder on the revolute joints and LuGre friction.
pub fn random_model(seed: u64, n: usize) -> Model<8> {
    let mut rng = Rng(seed);
    let g = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), -G];
    let mut m = Model::<8>::new(g, supply());
    for i in 0..n.min(8) {
        let kind = if rng.below(4) == 0 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut axis = [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ];
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
            .sqrt()
            .max(1e-3);
        axis = axis.map(|a| a / norm);
        let mass = rng.uniform(0.5, 60.0);
        let parent = if i == 0 { None } else { Some(rng.below(i)) };
        let actuator = (kind == JointKind::Revolute).then(cylinder);
        m.push(JointModel {
            kind,
            axis,
            parent,
            origin_rotation: rpy_matrix(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.5, 1.5),
                rng.uniform(-3.0, 3.0),
            ),
            origin_translation: [
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            ],
            limits: [-1.0, 1.0],
            link: LinkInertia {
                mass,
                com: [
                    rng.uniform(-0.8, 0.8),
                    rng.uniform(-0.8, 0.8),
                    rng.uniform(-0.8, 0.8),
                ],
                inertia: random_inertia(&mut rng, mass),
            },
            friction: Friction::Lugre(Lugre::from_torques(
                4e4,
                250.0,
                60.0,
                55.0,
                40.0,
                0.02,
                Some(0.01),
            )),
            // Every other cylinder carries the friction (its J_h maps it).
            friction_site: if i % 2 == 1 && actuator.is_some() {
                FrictionSite::Cylinder
            } else {
                FrictionSite::Joint
            },
            actuator,
        })
        .unwrap();
    }
    m
}

/// A triangle-mounted cylinder (the DESIGN example: a 0.55 m, b 0.28 m, φ 35°).
pub fn cylinder() -> Actuator {
    let mounting = Mounting::Triangle {
        a: 0.55,
        b: 0.28,
        phi: 35f64.to_radians(),
    };
    let x_min = mounting.length(-1.0_f64).min(mounting.length(1.0_f64)) - 0.01;
    let valve = Valve::from_rating(40.0 / 60_000.0, 35e5, 60.0, 0.7, 1.0, 0.0, 0.5e5);
    Actuator {
        geometry: CylinderGeometry {
            bore: 0.063,
            rod: 0.035,
            stroke: 0.6,
            dead_volume_head: 1.2e-4,
            dead_volume_rod: 1.0e-4,
            retracted_length: x_min,
        },
        mounting,
        leakage: 1e-13,
        head_valve: valve,
        rod_valve: valve,
        min_volume_head: 1.2e-5,
        min_volume_rod: 1.0e-5,
    }
}
