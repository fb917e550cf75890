//! The spec → `ArcParams` adapter on the shipped specs: gains with per-joint
//! overrides, set-points and defaults, parameter boxes (bulk moduli as
//! 1/β), adaptation flags, projection bounds, and a controller that runs
//! on every shipped spec.

use std::path::Path;

use hydrac_core::arc::{ArcController, ArcVariant, JointGains};
use hydrac_core::{Controller, MAX_DOF, Measurement, Model, Reference};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::{
    DEFAULT_ESTIMATOR_DAMPING, arc_params, arc_params_for_spec, arc_variant,
};
use hydrac_spec::model::model_from_checked;
use hydrac_spec::schema::Variant;

fn load(name: &str) -> Checked {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("manipulators")
        .join(name);
    let outcome = hydrac_spec::load(&path).expect("readable");
    outcome.result.expect("valid shipped spec")
}

fn rel(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// rig4 as it shipped with hand-picked gains (`controller.gains` plus
/// per-joint overrides), the fixture that exercises the override order.
fn load_hand_gains() -> Checked {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rig4_hand_gains.yaml");
    let outcome = hydrac_spec::load(&path).expect("readable");
    outcome.result.expect("valid fixture")
}

#[test]
fn rig4_gains_setpoints_and_estimator() {
    let c = load_hand_gains();
    let model: Model = model_from_checked(&c).unwrap();
    let p = arc_params(&c, &model, ArcVariant::C1Lugre);
    assert!(rel(p.period, 1.0 / 300.0));
    assert_eq!(p.offside_pressure, 1.5e6);
    assert_eq!(p.mode_hysteresis, 300.0);
    assert!(rel(p.mode_dwell, 0.05));
    assert_eq!(p.min_pressure_drop, 0.5e6);
    assert!(rel(
        p.velocity_estimator.omega,
        2.0 * std::f64::consts::PI * 30.0
    ));
    assert_eq!(p.velocity_estimator.zeta, 0.9);
    assert!(rel(
        p.regressor_filter.omega,
        2.0 * std::f64::consts::PI * 10.0
    ));
    assert_eq!(p.regressor_filter.zeta, 1.0);
    assert!(p.adaptation.enabled);
    assert_eq!(p.adaptation.forgetting, 0.998);
    // Defaults where the spec is silent, overrides where it speaks.
    let [swing, boom, arm, bucket] = [0, 1, 2, 3].map(|i| p.joints[i].gains);
    assert_eq!(swing.k2, 2500.0);
    // The swing overrides only k_force and gamma_force; boom keeps the defaults.
    assert_eq!((swing.k_force, swing.gamma_force), (240.0, 2500.0));
    assert_eq!(
        JointGains {
            k_force: boom.k_force,
            gamma_force: boom.gamma_force,
            ..swing
        },
        boom
    );
    assert_eq!((boom.k_force, boom.gamma_force), (120.0, 2000.0));
    assert_eq!(arm.k2, 500.0);
    assert_eq!(arm.k2s, 120.0);
    assert_eq!(arm.k_force, boom.k_force);
    assert_eq!(bucket.k2, 30.0);
    assert_eq!(bucket.k_force, 150.0);
    assert_eq!(bucket.k1, swing.k1);
    assert_eq!(DEFAULT_ESTIMATOR_DAMPING, 0.9);
}

#[test]
fn rig4_boxes_and_adaptation_flags() {
    let c = load("rig4.yaml");
    let model: Model = model_from_checked(&c).unwrap();
    let listed: Vec<_> = c
        .spec
        .controller
        .adaptation
        .as_ref()
        .unwrap()
        .parameters
        .iter()
        .map(|p| p.value.key())
        .collect();
    let p = arc_params(&c, &model, ArcVariant::C1Lugre);
    let swing = &p.joints[0];
    // σ0 box from the spec, nominal from the model's friction.
    assert_eq!(swing.mech[0].min, 1.6e4);
    assert_eq!(swing.mech[0].max, 1e5);
    assert_eq!(swing.mech[0].nominal, 4e4);
    assert_eq!(swing.mech[0].adapt, listed.contains(&"sigma0"));
    assert_eq!(swing.mech[1].adapt, listed.contains(&"sigma1"));
    assert_eq!(swing.mech[3].nominal, 0.0);
    assert_eq!(swing.mech[3].adapt, listed.contains(&"disturbance"));
    // Bulk modulus as compliance 1/β: [1/β_max, 1/β_min], nominal 1/β.
    assert!(rel(swing.head[0].min, 1.0 / 1.4e9));
    assert!(rel(swing.head[0].max, 1.0 / 0.4e9));
    assert!(rel(swing.head[0].nominal, 1.0 / 0.8e9));
    assert_eq!(swing.head[0].adapt, listed.contains(&"bulk_modulus_head"));
    assert_eq!(swing.rod[1].adapt, listed.contains(&"flow_disturbance_rod"));
    assert!(rel(swing.rod[1].max, 0.5 / 60_000.0));
    // δ's and the projection bounds derived from them.
    assert_eq!(swing.torque_residual, 20.0);
    assert_eq!(swing.disturbance_bound, 20.0 + 150.0);
    assert!(rel(swing.flow_residual, 0.2 / 60_000.0));
    assert!(swing.pressure_rate_bound > 0.0 && swing.force_rate_bound > 0.0);
    // C2 uses Coulomb/viscous nominal values from the LuGre model.
    let p2 = arc_params(&c, &model, ArcVariant::C2CoulombViscous);
    assert!(rel(p2.joints[0].mech[0].nominal, 65.0));
    assert_eq!(p2.joints[0].mech[1].nominal, 100.0);
    assert!(!p2.joints[0].mech[0].adapt, "no coulomb bounds in rig4");
    assert_eq!(p2.joints[0].mech[3].adapt, listed.contains(&"disturbance"));
    // Every box holds its nominal value.
    for pj in p.joints.iter().chain(p2.joints.iter()).take(model.dof()) {
        for b in pj.mech.iter().chain(&pj.head).chain(&pj.rod) {
            assert!(b.min <= b.nominal && b.nominal <= b.max, "{b:?}");
        }
    }
}

#[test]
fn variants_map_and_every_shipped_spec_runs() {
    assert_eq!(arc_variant(Variant::C1Lugre), Some(ArcVariant::C1Lugre));
    assert_eq!(
        arc_variant(Variant::C2CoulombViscous),
        Some(ArcVariant::C2CoulombViscous)
    );
    assert_eq!(
        arc_variant(Variant::CoupledValve),
        Some(ArcVariant::CoupledValve)
    );
    assert_eq!(arc_variant(Variant::Pid), None);
    for name in ["rig4.yaml", "planar2.yaml", "subsea6.yaml", "dual12.yaml"] {
        let c = load(name);
        let model: Model<MAX_DOF> = model_from_checked(&c).unwrap();
        let p = arc_params_for_spec(&c, &model).expect("an ARC variant");
        let mut ctl = ArcController::new(model.clone(), p);
        let mut m = Measurement::<MAX_DOF> {
            q: model.mid_range(),
            ..Measurement::ZERO
        };
        for (i, j) in model.joints().iter().enumerate() {
            if j.actuator.is_some() {
                m.p_head[i] = 3e6;
                m.p_rod[i] = 2e6;
            }
        }
        ctl.reset(&m);
        let r = Reference::hold(m.q);
        for _ in 0..10 {
            let (cmd, _) = ctl.step(&m, &r);
            assert!(cmd.is_finite(), "{name}");
            assert!(cmd.u_head.iter().chain(&cmd.u_rod).all(|u| u.abs() <= 1.0));
        }
    }
}
