//! The traced controller graphs, evaluated by the graph interpreter, agree
//! with the direct engine on rig4 and on the crane of docs/examples (friction
//! at the cylinders) for every variant (tracing and the optimizer on their
//! own, without the emitter), and the traced step's arguments are exactly
//! the places of the state, measurement and reference.

use hydrac_codegen::controller_fns::{Numbers, trace_controller};
use hydrac_core::Model;
use hydrac_core::arc::{ArcMeasurement, ArcReference, ArcVariant, arc_init, arc_step};

fn checked(path: &str) -> hydrac_spec::Checked {
    let path = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    outcome.result.expect("spec is valid")
}

#[test]
fn interpreted_step_matches_direct_engine() {
    interpreted_step_matches::<4>("spec/manipulators/rig4.yaml");
}

/// The lever of friction at a cylinder (`J_h(q)` in the estimate,
/// regressors and observers) traces like the rest of the law.
#[test]
fn interpreted_step_with_cylinder_friction_matches_direct_engine() {
    interpreted_step_matches::<2>("docs/examples/crane2.yaml");
}

fn interpreted_step_matches<const N: usize>(path: &str) {
    let c = checked(path);
    let name = c.spec.name.value.clone();
    let model: Model = hydrac_spec::model::model_from_checked(&c).expect("model");
    let exact: Model<N> = model.to_capacity().expect("N joints");
    for v in [
        ArcVariant::C1Lugre,
        ArcVariant::C2CoulombViscous,
        ArcVariant::CoupledValve,
    ] {
        let p = hydrac_spec::controller_params::arc_params(&c, &model, v);
        let p4 = p.to_capacity::<N>().expect("params");
        let traced = trace_controller(&exact, &p4);
        let step = traced.step();
        let supply = exact.hydraulics.supply.max_pressure();
        let mut m = ArcMeasurement::<f64, N> {
            q: exact.mid_range(),
            p_head: [0.3 * supply; N],
            p_rod: [0.4 * supply; N],
        };
        let mut s = arc_init(&exact, &p4, &m);
        let mut worst = 0.0_f64;
        for k in 0..300 {
            let t = k as f64 / 300.0;
            for i in 0..N {
                m.q[i] = exact.mid_range()[i] + 0.05 * (3.0 * t + i as f64).sin();
                m.p_head[i] = supply * (0.5 + 0.4 * (7.0 * t + i as f64).sin());
                m.p_rod[i] = supply * (0.5 + 0.4 * (5.0 * t - i as f64).cos());
            }
            let r = ArcReference::<f64, N> {
                q: core::array::from_fn(|i| m.q[i] + 0.01 * (11.0 * t).sin()),
                qd: core::array::from_fn(|i| 0.1 * (2.0 * t + i as f64).cos()),
                qdd: [0.2; N],
                qddd: [0.0; N],
            };
            let mut inputs = Vec::new();
            s.values(&mut inputs);
            m.values(&mut inputs);
            r.values(&mut inputs);
            assert_eq!(
                inputs.len(),
                step.graph.args.len(),
                "one argument per place"
            );
            let args: Vec<&[f64]> = inputs.iter().map(core::slice::from_ref).collect();
            let interpreted = step.graph.eval(&args);
            let out = arc_step(&exact, &p4, &s, &m, &r);
            let mut direct = Vec::new();
            out.values(&mut direct);
            assert_eq!(interpreted.len(), direct.len());
            assert_eq!(step.output.len(), direct.len());
            let scale = direct.iter().fold(0.0_f64, |a, d| a.max(d.abs()));
            for (g, d) in interpreted.iter().zip(&direct) {
                worst = worst.max((g - d).abs() / d.abs().max(1e-9 * scale));
            }
            s = out.state;
        }
        eprintln!("{name} {v:?}: interpreter vs direct, worst relative error {worst:.2e}");
        assert!(worst <= 1e-9, "{name} {v:?}: {worst:e}");
    }
}
