//! A small hydraulic manipulator for the controller tests: a swing joint
//! (vertical axis, rack and pinion), a boom (triangle mounting, gravity
//! load) and a passive wrist, in a model of capacity 4 (so one entry is
//! unused), with LuGre friction; and typical controller settings.
#![allow(dead_code)]

use hydrac_core::arc::adaptation::{AdaptationSettings, ParamBox};
use hydrac_core::arc::{ArcParams, ArcSettings, ArcVariant, JointGains};
use hydrac_core::hydraulics::{Supply, Valve};
use hydrac_core::{
    Actuator, CylinderGeometry, Friction, HydraulicSupply, JointModel, LinkInertia, Lugre, Model,
    Mounting,
};

pub const N: usize = 4;

fn valve() -> Valve {
    Valve::from_rating(25.0 / 60_000.0, 35e5, 60.0, 0.7, 1.0, 0.0, 0.5e5)
}

fn lugre(scale: f64) -> Friction {
    Friction::Lugre(Lugre::from_torques(
        4e4 * scale,
        250.0 * scale,
        100.0 * scale,
        90.0 * scale,
        65.0 * scale,
        0.02,
        None,
    ))
}

/// Swing (rack, J_h = 0.15 m/rad), boom (triangle), passive wrist.
pub fn arm() -> Model<N> {
    let hyd = HydraulicSupply {
        supply: Supply::ConstantPressure(10e6),
        tank: 0.2e6,
        bulk_modulus: 0.8e9,
    };
    let mut m = Model::<N>::new([0.0, 0.0, -9.81], hyd);
    let swing = Actuator {
        geometry: CylinderGeometry {
            bore: 0.05,
            rod: 0.028,
            stroke: 0.24,
            dead_volume_head: 1e-4,
            dead_volume_rod: 0.9e-4,
            retracted_length: 0.0,
        },
        mounting: Mounting::Linear {
            radius: 0.15,
            x0: 0.045,
        },
        leakage: 1e-13,
        head_valve: valve(),
        rod_valve: valve(),
        min_volume_head: 1e-5,
        min_volume_rod: 1e-5,
    };
    m.push(JointModel {
        axis: [0.0, 0.0, 1.0],
        origin_translation: [0.0, 0.0, 0.3],
        limits: [-0.2, 1.2],
        link: LinkInertia {
            mass: 60.0,
            com: [0.05, 0.0, 0.15],
            inertia: [[1.4, 0.0, 0.0], [0.0, 1.6, 0.0], [0.0, 0.0, 1.8]],
        },
        actuator: Some(swing),
        friction: lugre(1.0),
        ..JointModel::EMPTY
    })
    .unwrap();
    let mounting = Mounting::Triangle {
        a: 0.26,
        b: 0.75,
        phi: 46.5f64.to_radians(),
    };
    let boom = Actuator {
        geometry: CylinderGeometry {
            bore: 0.063,
            rod: 0.035,
            stroke: 0.36,
            dead_volume_head: 1.5e-4,
            dead_volume_rod: 1.2e-4,
            retracted_length: 0.515,
        },
        mounting,
        leakage: 1e-13,
        head_valve: valve(),
        rod_valve: valve(),
        min_volume_head: 1.5e-5,
        min_volume_rod: 1.2e-5,
    };
    m.push(JointModel {
        axis: [0.0, -1.0, 0.0],
        parent: Some(0),
        origin_translation: [0.15, 0.0, 0.35],
        limits: [-0.35, 1.05],
        link: LinkInertia {
            mass: 45.0,
            com: [0.55, 0.0, 0.03],
            inertia: [[0.12, 0.0, 0.0], [0.0, 5.5, 0.0], [0.0, 0.0, 5.4]],
        },
        actuator: Some(boom),
        friction: lugre(2.0),
        ..JointModel::EMPTY
    })
    .unwrap();
    m.push(JointModel {
        axis: [0.0, -1.0, 0.0],
        parent: Some(1),
        origin_translation: [1.2, 0.0, 0.0],
        limits: [-1.0, 1.0],
        link: LinkInertia {
            mass: 5.0,
            com: [0.2, 0.0, 0.0],
            inertia: [[0.02, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        },
        friction: lugre(0.05),
        ..JointModel::EMPTY
    })
    .unwrap();
    m
}

pub fn gains() -> JointGains {
    JointGains {
        k1: 20.0,
        k_integral: 100.0,
        k2: 2500.0,
        k2s: 600.0,
        k_force: 120.0,
        k_pressure: 50.0,
        gamma1: 0.1,
        gamma2: 0.1,
        gamma_force: 2000.0,
        gamma_pressure: 500.0,
        gamma_mismatch: 1500.0,
        coupling_weight: 1e4,
    }
}

pub fn settings() -> ArcSettings {
    ArcSettings {
        rate: 300.0,
        gains: gains(),
        offside_pressure: 1.5e6,
        mode_hysteresis: 300.0,
        mode_dwell: 0.05,
        min_pressure_drop: 0.5e6,
        velocity_bandwidth: 25.0,
        velocity_damping: 0.9,
        regressor_bandwidth: 10.0,
        adaptation: AdaptationSettings {
            enabled: true,
            initial_covariance: 1.0,
            forgetting: 0.998,
            covariance_bound: 1000.0,
        },
        // The closed-loop tests here apply each command over the next
        // period (no transport delay).
        latency: 0.0,
    }
}

/// Parameters with every parameter of the actuated joints adapting in a
/// box around its nominal value.
pub fn params(model: &Model<N>, variant: ArcVariant) -> ArcParams<N> {
    let mut p = ArcParams::from_model(model, variant, &settings());
    for (j, jm) in p.joints.iter_mut().zip(model.joints()) {
        if jm.actuator.is_none() {
            continue;
        }
        for (k, b) in j.mech.iter_mut().enumerate().take(4) {
            let v = b.nominal;
            *b = if k == 3 {
                ParamBox::adapted(-150.0, 0.0, 150.0)
            } else if k == 2 && variant == ArcVariant::C2CoulombViscous {
                ParamBox::fixed(0.0)
            } else {
                ParamBox::adapted(0.4 * v, v, 2.5 * v)
            };
        }
        for c in [&mut j.head, &mut j.rod] {
            c[0] = ParamBox::adapted(1.0 / 1.4e9, 1.0 / 0.8e9, 1.0 / 0.4e9);
            c[1] = ParamBox::adapted(-8e-6, 0.0, 8e-6);
        }
        j.torque_residual = 20.0;
        j.disturbance_bound = 170.0;
        j.integral_bound = 0.01;
        j.flow_residual = 3.3e-6;
    }
    p
}
