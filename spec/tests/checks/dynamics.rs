//! The dynamics identities of DESIGN §10 over random poses of every shipped
//! spec (spec/manipulators/*.yaml), with the model built by
//! `model_from_checked`: M symmetric positive definite; Ṁ − 2C skew-symmetric
//! (Ṁ by Dual along q̇); RNEA(q, q̇, M⁻¹(τ − bias)) = τ; Slotine–Li with w = v
//! equals RNEA; J_h equals the finite difference of x(q); Dual derivatives
//! equal central finite differences.

// Matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use hydrac_core::dynamics::*;
use hydrac_core::{Dual, MAX_DOF, Model};
use hydrac_spec::model::model_from_checked;
use proptest::prelude::*;

const N: usize = MAX_DOF;

fn spec_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("manipulators");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

/// Every shipped spec, checked and resolved (loaded once per test binary).
fn models() -> &'static [(String, Model)] {
    static MODELS: OnceLock<Vec<(String, Model)>> = OnceLock::new();
    MODELS.get_or_init(|| {
        spec_files()
            .iter()
            .map(|p| {
                let outcome = hydrac_spec::load(p).expect("readable spec");
                let checked = match outcome.result {
                    Ok(c) => c,
                    Err(d) => panic!(
                        "{} does not check:\n{}",
                        p.display(),
                        d.render_with(&outcome.sources, false)
                    ),
                };
                let model = model_from_checked(&checked).expect("model");
                (checked.spec.name.value.clone(), model)
            })
            .collect()
    })
}

#[test]
fn the_shipped_specs_are_there() {
    let names: Vec<&str> = models().iter().map(|(n, _)| n.as_str()).collect();
    for want in ["planar2", "rig4", "subsea6", "dual12"] {
        assert!(names.contains(&want), "missing {want}: {names:?}");
    }
}

/// A pose inside the joint limits from unit-interval samples.
fn pose(model: &Model, s: &[f64; N]) -> [f64; N] {
    let mut q = [0.0; N];
    for (i, j) in model.joints().iter().enumerate() {
        q[i] = j.limits[0] + s[i] * (j.limits[1] - j.limits[0]);
    }
    q
}

fn dual_along(q: &[f64; N], dir: &[f64; N]) -> [Dual<f64>; N] {
    core::array::from_fn(|i| Dual {
        re: q[i],
        eps: dir[i],
    })
}

fn max_abs(m: &[[f64; N]; N]) -> f64 {
    m.iter().flatten().fold(0.0_f64, |a, &b| a.max(b.abs()))
}

type Case = (usize, [f64; N], [f64; N], [f64; N]);

fn case() -> impl Strategy<Value = Case> {
    let unit = prop::array::uniform12(0.0..1.0f64);
    let vel = prop::array::uniform12(-1.5..1.5f64);
    let count = models().len().max(1);
    (0..count, unit, vel.clone(), vel)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mass_matrix_symmetric_positive_definite((k, s, qd, _) in case()) {
        let (name, model) = &models()[k];
        let n = model.dof();
        let q = pose(model, &s);
        let m = mass_matrix(model, &q);
        let mut l = [[0.0; N]; N];
        for j in 0..n {
            for i in 0..n {
                prop_assert_eq!(m[i][j], m[j][i], "{} not symmetric", name);
            }
            let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            prop_assert!(d > 1e-12 * max_abs(&m), "{}: Cholesky pivot {} = {}", name, j, d);
            l[j][j] = d.sqrt();
            for i in j + 1..n {
                l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
            }
        }
        // q̇ᵀ M q̇ = 2T > 0 for q̇ ≠ 0.
        let t = kinetic_energy(model, &q, &qd);
        let quad: f64 = (0..n).map(|i| (0..n).map(|j| qd[i] * m[i][j] * qd[j]).sum::<f64>()).sum();
        prop_assert!((2.0 * t - quad).abs() <= 1e-10 * quad.max(1.0), "{}: 2T {} vs {}", name, 2.0 * t, quad);
    }

    #[test]
    fn mdot_minus_2c_skew_symmetric((k, s, qd, _) in case()) {
        let (name, model) = &models()[k];
        let n = model.dof();
        let q = pose(model, &s);
        let mdot = mass_matrix(model, &dual_along(&q, &qd));
        let c = coriolis_matrix(model, &q, &qd);
        let m = mass_matrix(model, &q);
        let vmax = qd.iter().take(n).fold(0.0_f64, |a, &b| a.max(b.abs()));
        let scale = max_abs(&m) * vmax.max(1e-3);
        for i in 0..n {
            for j in 0..n {
                let ni = mdot[i][j].eps - 2.0 * c[i][j];
                let nj = mdot[j][i].eps - 2.0 * c[j][i];
                prop_assert!((ni + nj).abs() <= 1e-11 * scale, "{}: (Ṁ−2C) + (Ṁ−2C)ᵀ at ({}, {}) = {}", name, i, j, ni + nj);
            }
        }
    }

    #[test]
    fn rnea_of_forward_dynamics_is_identity((k, s, qd, t) in case()) {
        let (name, model) = &models()[k];
        let n = model.dof();
        let q = pose(model, &s);
        // Torques of the order of gravity.
        let g = gravity(model, &q);
        let tau: [f64; N] = core::array::from_fn(|i| g[i] + 500.0 * t[i]);
        let qdd = forward_dynamics(model, &q, &qd, &tau);
        let back = rnea(model, &q, &qd, &qdd);
        for i in 0..n {
            prop_assert!((back[i] - tau[i]).abs() <= 1e-9 * (1.0 + tau[i].abs()), "{} joint {}: {} vs {}", name, i, back[i], tau[i]);
        }
    }

    #[test]
    fn slotine_li_with_w_equal_v_is_rnea((k, s, qd, qdd) in case()) {
        let (name, model) = &models()[k];
        let n = model.dof();
        let q = pose(model, &s);
        let a = passivity_rnea(model, &q, &qd, &qd, &qdd);
        let b = rnea(model, &q, &qd, &qdd);
        for i in 0..n {
            prop_assert!((a[i] - b[i]).abs() <= 1e-10 * (1.0 + b[i].abs()), "{} joint {}: {} vs {}", name, i, a[i], b[i]);
        }
    }

    #[test]
    fn cylinder_jacobian_is_the_finite_difference_of_length((k, s, _, _) in case()) {
        let (name, model) = &models()[k];
        let h = 1e-6;
        for (i, j) in model.joints().iter().enumerate() {
            let Some(a) = &j.actuator else { continue };
            // Stay h inside the limits.
            let q = j.limits[0] + h + s[i] * (j.limits[1] - j.limits[0] - 2.0 * h);
            let fd = (a.length(q + h) - a.length(q - h)) / (2.0 * h);
            let jh: f64 = a.jacobian(q);
            prop_assert!((fd - jh).abs() <= 1e-7 * (1.0 + jh.abs()), "{} joint {}: fd {} vs J_h {}", name, i, fd, jh);
            let fd2 = (a.jacobian(q + h) - a.jacobian(q - h)) / (2.0 * h);
            let djh: f64 = a.mounting.jacobian_derivative(q);
            prop_assert!((fd2 - djh).abs() <= 1e-6 * (1.0 + djh.abs()), "{} joint {}: dJ_h fd {} vs {}", name, i, fd2, djh);
        }
    }

    #[test]
    fn dual_derivatives_equal_central_differences((k, s, qd, dir) in case()) {
        let (name, model) = &models()[k];
        let n = model.dof();
        // Stay inside the limits by the step.
        let h = 1e-6;
        let q = pose(model, &s.map(|x| 0.01 + 0.98 * x));
        let shift = |e: f64| -> [f64; N] { core::array::from_fn(|i| q[i] + e * dir[i]) };
        let zero = [0.0; N];
        let exact = rnea(model, &dual_along(&q, &dir), &qd.map(Dual::constant), &zero.map(Dual::constant));
        let plus = rnea(model, &shift(h), &qd, &zero);
        let minus = rnea(model, &shift(-h), &qd, &zero);
        for i in 0..n {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let scale = 1.0 + exact[i].re.abs() + exact[i].eps.abs();
            prop_assert!((fd - exact[i].eps).abs() <= 1e-6 * scale, "{} ∂τ/∂q joint {}: fd {} vs dual {}", name, i, fd, exact[i].eps);
        }
        // Chamber volumes along the same direction.
        let (vi, vo) = model.chamber_volumes(&dual_along(&q, &dir));
        let (vip, vop) = model.chamber_volumes(&shift(h));
        let (vim, vom) = model.chamber_volumes(&shift(-h));
        for i in 0..n {
            prop_assert!(((vip[i] - vim[i]) / (2.0 * h) - vi[i].eps).abs() <= 1e-9, "{} V_i", name);
            prop_assert!(((vop[i] - vom[i]) / (2.0 * h) - vo[i].eps).abs() <= 1e-9, "{} V_o", name);
        }
    }
}

#[test]
fn model_matches_the_spec() {
    for (name, model) in models() {
        assert!(model.dof() >= 2, "{name}");
        for j in model.joints() {
            let norm: f64 = j.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12, "{name}: axis not normalized");
            assert!(j.link.mass > 0.0);
            if let Some(a) = &j.actuator {
                assert!(a.head_valve.coefficient > 0.0 && a.min_volume_head > 0.0);
                // Mid-range chamber volumes are between the dead volume and the full chamber.
                let (vi, vo) = a.chamber_volumes(j.mid_range());
                let g = &a.geometry;
                assert!(
                    vi > g.dead_volume_head && vi < g.dead_volume_head + g.head_area() * g.stroke
                );
                assert!(
                    vo > g.dead_volume_rod && vo < g.dead_volume_rod + g.rod_side_area() * g.stroke
                );
            }
        }
    }
}

mod summary_and_inputs {
    use hydrac_core::hydraulics::{Supply, Valve, chamber_stiffness, max_retract_force};
    use hydrac_core::{
        Actuator, CylinderGeometry, Friction, HydraulicSupply, JointModel, LinkInertia, Model,
        Mounting,
    };
    use hydrac_spec::model::{JointQuantity, parse_joint_values};
    use hydrac_spec::schema::JointKind;
    use hydrac_spec::summary::{GravitySampling, gravity_loads, hydraulic_frequency};

    /// A horizontal arm about +y (com at l along x, gravity −z) driven by a
    /// rack of radius r: G = −m·g·l·cos q, J_h = r.
    fn arm(m: f64, l: f64, iyy: f64, r: f64) -> Model {
        let mut model = Model::new(
            [0.0, 0.0, -9.81],
            HydraulicSupply {
                supply: Supply::ConstantPressure(10e6),
                tank: 0.1e6,
                bulk_modulus: 1e9,
            },
        );
        let valve = Valve::from_rating(40.0 / 60_000.0, 35e5, 60.0, 0.7, 1.0, 0.0, 0.5e5);
        model
            .push(JointModel {
                axis: [0.0, 1.0, 0.0],
                limits: [-1.0, 1.0],
                link: LinkInertia {
                    mass: m,
                    com: [l, 0.0, 0.0],
                    inertia: [[0.1, 0.0, 0.0], [0.0, iyy, 0.0], [0.0, 0.0, 0.1]],
                },
                actuator: Some(Actuator {
                    geometry: CylinderGeometry {
                        bore: 0.05,
                        rod: 0.028,
                        stroke: 0.4,
                        dead_volume_head: 1e-4,
                        dead_volume_rod: 1e-4,
                        retracted_length: 0.0,
                    },
                    mounting: Mounting::Linear { radius: r, x0: 0.2 },
                    leakage: 0.0,
                    head_valve: valve,
                    rod_valve: valve,
                    min_volume_head: 1e-5,
                    min_volume_rod: 1e-5,
                }),
                friction: Friction::None,
                ..JointModel::EMPTY
            })
            .unwrap();
        model
    }

    #[test]
    fn gravity_load_of_a_horizontal_arm() {
        let (m, l, iyy, r) = (20.0, 0.8, 0.5, 0.1);
        let model = arm(m, l, iyy, r);
        let loads = gravity_loads(&model);
        let g = loads[0].as_ref().unwrap();
        assert_eq!(g.sampling, GravitySampling::Grid { points: 21 });
        // Worst at q = 0 (arm horizontal): m·g·l.
        assert!((g.torque - m * 9.81 * l).abs() < 1e-9, "{}", g.torque);
        assert!(g.pose[0].abs() < 1e-12);
        // G < 0 with J_h > 0: the cylinder must pull; margin = pull·r/(m g l).
        let a = model.joints()[0].actuator.unwrap();
        let pull = max_retract_force(&a.geometry, 10e6, 0.1e6);
        let want = pull * r / (m * 9.81 * l);
        assert!(
            (g.margin.unwrap() - want).abs() < 1e-9 * want,
            "{:?} vs {want}",
            g.margin
        );
    }

    #[test]
    fn hydraulic_frequency_of_a_horizontal_arm() {
        let (m, l, iyy, r) = (20.0, 0.8, 0.5, 0.1);
        let model = arm(m, l, iyy, r);
        let h = hydraulic_frequency(&model, 0).unwrap();
        let a = model.joints()[0].actuator.unwrap();
        let k = r * r * chamber_stiffness(&a.geometry, 1e9, 0.2);
        let j = iyy + m * l * l;
        assert!((h.stiffness - k).abs() < 1e-9 * k);
        assert!((h.inertia - j).abs() < 1e-12);
        assert!((h.omega - (k / j).sqrt()).abs() < 1e-9);
        assert!(hydraulic_frequency(&model, 1).is_none());
    }

    #[test]
    fn joint_value_lists() {
        let kinds = [JointKind::Revolute, JointKind::Prismatic];
        let v = parse_joint_values("90 deg, 250 mm", &kinds, JointQuantity::Position).unwrap();
        assert!((v[0] - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((v[1] - 0.25).abs() < 1e-15);
        let v = parse_joint_values(" -0.5 ,1e-2", &kinds, JointQuantity::Velocity).unwrap();
        assert_eq!(v, vec![-0.5, 0.01]);
        let v = parse_joint_values("10 deg/s, 2 m/s", &kinds, JointQuantity::Velocity).unwrap();
        assert!((v[0] - 10f64.to_radians()).abs() < 1e-15 && v[1] == 2.0);
        let e = parse_joint_values("1, 2, 3", &kinds, JointQuantity::Position).unwrap_err();
        assert!(e.contains("expected 2"), "{e}");
        let e = parse_joint_values("1 m, 2", &kinds, JointQuantity::Position).unwrap_err();
        assert!(
            e.contains("expected angle") && e.contains("got length"),
            "{e}"
        );
        assert!(parse_joint_values("abc, 1", &kinds, JointQuantity::Position).is_err());
        assert!(parse_joint_values("1, 2 m/s^2", &kinds, JointQuantity::Acceleration).is_ok());
    }
}
