//! Tracing the simulated plant of hydrac-core — [`plant_evaluation_with`],
//! [`plant_derivative_with`] and [`frozen_jacobian_with`] — for one nominal model with its exact
//! number of joints, every parameter a simulated plant varies an input,
//! and its emission as the module `plant` of a generated crate.
//!
//! The inputs are the state `x`, the plant input `u` (valve commands and
//! the joint disturbance) and the [`PlantParams`] `p` (β, the cylinders'
//! leakages, the friction coefficients, the links' mass scale and the
//! payload's mass), each number read from its place (`p.friction[1][0]`):
//! the true plant's deviations and every sweep draw are numbers the
//! caller passes, so one generated plant serves every run of a spec. The
//! structure — joints, links, cylinders, mountings, valves, friction
//! models, supply, tank and the payload's site ([`PlantStructure`]) — is
//! folded in, and recorded by [`plant_fingerprint`].
//!
//! Nothing here restates an equation: the rigid body is core's
//! [`ScaledBody`] (CRBA + RNEA bias of the nominal links × the mass scale
//! plus the unit payload × its mass, LDLᵀ), the rest core's plant.

use hydrac_core::Model;
use hydrac_core::plant::{
    FrozenJacobian, PlantEvaluation, PlantInput, PlantParams, PlantSignals, PlantState,
    PlantStructure, ScaledBody, frozen_jacobian_with, plant_derivative_with, plant_evaluation_with,
};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::controller_fns::{Numbers, Shape, Tree, shape_struct};
use crate::emit::{StageMarkers, body_into, wrap};
use crate::expr::{Expr, Trace, TraceOptions};
use crate::graph::{Graph, OpCounts};

shape_struct!(PlantState [N] {
    q, qd, z, p_head, p_rod, spool_head, spool_head_rate, spool_rod, spool_rod_rate,
});
shape_struct!(PlantInput [N] { u_head, u_rod, disturbance });
shape_struct!(PlantParams [N] { bulk_modulus, leakage, friction, mass_scale, payload_mass });
shape_struct!(PlantSignals [N] {
    supply_pressure, supply_flow, q_head, q_rod, force, friction, torque,
});
shape_struct!(PlantEvaluation [N] { rate, signals, slopes });
shape_struct!(FrozenJacobian [N] { mass, tau_p, p_v, beta_v, friction });

/// A function of the generated plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlantFunction {
    /// `evaluate_into(x, u, p, out)`: derivative, signals and orifice
    /// slopes ([`plant_evaluation_with`]), the integrator's first stage.
    Evaluate,
    /// `rates_into(x, u, p, out)`: the derivative only
    /// ([`plant_derivative_with`]), the integrator's second stage.
    Rates,
    /// `frozen_jacobian_into(x, p, out)`: the Jacobian parts the integrator
    /// freezes over a control period ([`frozen_jacobian_with`]).
    Frozen,
}

impl PlantFunction {
    /// All three, in emission order.
    pub const ALL: [PlantFunction; 3] = [
        PlantFunction::Evaluate,
        PlantFunction::Rates,
        PlantFunction::Frozen,
    ];

    /// The emitted function's name.
    pub fn name(self) -> &'static str {
        match self {
            PlantFunction::Evaluate => "evaluate_into",
            PlantFunction::Rates => "rates_into",
            PlantFunction::Frozen => "frozen_jacobian_into",
        }
    }
}

/// One traced function of the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedPlantFunction {
    /// Which function.
    pub function: PlantFunction,
    /// The optimized graph; inputs are places of `x`, `u`, `p`.
    pub graph: Graph,
    /// Where the outputs go (below `out`).
    pub output: Tree,
}

/// The traced plant of one spec.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedPlant {
    /// Number of joints.
    pub dof: usize,
    /// The structure beyond the nominal model.
    pub structure: PlantStructure,
    /// [`PlantFunction::ALL`], in that order.
    pub functions: Vec<TracedPlantFunction>,
    /// [`plant_fingerprint`] of the model and structure it was traced for.
    pub fingerprint: u64,
}

/// Traces `function` of the plant of `model` (`dof()` must be `N`) with
/// `structure`.
pub fn trace_plant_graph<const N: usize>(
    model: &Model<N>,
    structure: &PlantStructure,
    function: PlantFunction,
    options: TraceOptions,
) -> (Graph, Tree) {
    let unit = structure.payload.map(|s| s.unit_model(model));
    let t = Trace::with_options(options);
    let x = PlantState::<Expr, N>::declare(&t, "x");
    let u = PlantInput::<Expr, N>::declare(&t, "u");
    let p = PlantParams::<Expr, N>::declare(&t, "p");
    let body = ScaledBody {
        nominal: model,
        payload: unit.as_ref(),
        mass_scale: p.mass_scale,
        payload_mass: p.payload_mass,
    };
    let mut leaves = Vec::new();
    let tree = match function {
        PlantFunction::Evaluate => {
            plant_evaluation_with(model, &body, &p, &x, &u).flatten(&mut leaves)
        }
        PlantFunction::Rates => plant_derivative_with(model, &body, &p, &x, &u)
            .0
            .flatten(&mut leaves),
        PlantFunction::Frozen => frozen_jacobian_with(model, &body, &p, &x).flatten(&mut leaves),
    };
    (t.finish(&leaves), tree)
}

/// Traces every plant function of `model` with `structure`.
///
/// # Panics
/// When `model.dof() != N`.
pub fn trace_plant<const N: usize>(model: &Model<N>, structure: &PlantStructure) -> TracedPlant {
    assert_eq!(
        model.dof(),
        N,
        "trace a Model<N> with exactly N joints (see Model::to_capacity)"
    );
    let functions = PlantFunction::ALL
        .iter()
        .map(|&function| {
            let (graph, output) =
                trace_plant_graph(model, structure, function, TraceOptions::default());
            TracedPlantFunction {
                function,
                graph,
                output,
            }
        })
        .collect();
    TracedPlant {
        dof: N,
        structure: *structure,
        functions,
        fingerprint: plant_fingerprint(model, structure),
    }
}

pub use hydrac_core::plant::{exact_plant_fingerprint, plant_fingerprint};

fn counts_text(c: OpCounts, traced: OpCounts) -> String {
    format!(
        "{} operations after folding, CSE and DCE ({} add, {} mul, {} div, {} sqrt, {} trig, \
         {} other); {} as traced.",
        c.total(),
        c.add,
        c.mul,
        c.div,
        c.sqrt,
        c.trig,
        c.other,
        traced.total()
    )
}

fn docs(paragraphs: &[String], inner: bool) -> Vec<TokenStream> {
    let mut lines = Vec::new();
    for (k, p) in paragraphs.iter().enumerate() {
        if k > 0 {
            lines.push(String::new());
        }
        lines.extend(wrap(p, 96).into_iter().map(|l| format!(" {l}")));
    }
    lines
        .iter()
        .map(|d| {
            if inner {
                quote!(#![doc = #d])
            } else {
                quote!(#[doc = #d])
            }
        })
        .collect()
}

/// The module `plant` of a generated crate for spec `spec`.
pub fn plant_module(p: &TracedPlant, spec: &str) -> TokenStream {
    let n = Literal::usize_unsuffixed(p.dof);
    let fp = Literal::u64_unsuffixed(p.fingerprint);
    let payload = match p.structure.payload {
        Some(s) => format!(
            "a payload in the link of joint {} at [{}, {}, {}] m (its mass is `p.payload_mass`)",
            s.joint, s.com[0], s.com[1], s.com[2]
        ),
        None => "no payload".to_string(),
    };
    let module_docs = docs(
        &[
            format!(
                "The simulated plant of `{spec}` (DESIGN §5): rigid body, cylinders, chambers, \
                 valves, spools, leakage and friction, traced from \
                 `hydrac_core::plant::plant_derivative_with` (and the integrator's frozen Jacobian \
                 from `frozen_jacobian_with`) for exactly {} joints with {payload}.",
                p.dof
            ),
            "Every parameter a simulated plant varies is an input, not a constant: \
             `p: &PlantParams` carries the bulk modulus, each cylinder's leakage, each friction \
             element's coefficients, the links' mass scale and the payload's mass, and \
             `u.disturbance` the joint disturbance, so one generated plant serves the true plant \
             and every drawn plant of a sweep or tuning run (`PlantParams::of` of the drawn model \
             with the true plant's mass scale and payload). The direct plant (hydrac-core over \
             `f64`) computes the same numbers to rounding; the workspace's differential tests \
             check it."
                .to_string(),
        ],
        true,
    );
    let [
        (eval_docs, eval_body),
        (rates_docs, rates_body),
        (frozen_docs, frozen_body),
    ] = [
        (
            &p.functions[0],
            "The state derivative, the plant signals and the orifice slopes `(∂Q_i/∂P_i, \
             ∂Q_o/∂P_o)` at state `x` under input `u` with parameters `p`, written into `out` \
             (every number of it): `hydrac_core::plant::plant_evaluation_with`.",
        ),
        (
            &p.functions[1],
            "The state derivative alone (`hydrac_core::plant::plant_derivative_with`), written \
             into `out` (every number of it).",
        ),
        (
            &p.functions[2],
            "The parts of the plant's Jacobian the simulator's implicit integrator freezes over a \
             control period — the mass matrix, the cylinders' pressure and velocity couplings, \
             the friction slopes — at state `x` with parameters `p`, written into `out` (every \
             number of it): `hydrac_core::plant::frozen_jacobian_with`.",
        ),
    ]
    .map(|(f, summary)| {
        let docs = docs(
            &[
                summary.to_string(),
                counts_text(f.graph.counts(), f.graph.traced),
            ],
            false,
        );
        let mut places = Vec::new();
        f.output.places(&quote!(out), &mut places);
        (docs, body_into(&f.graph, &places, StageMarkers::Omit))
    });
    let fp_doc = " `hydrac_codegen::plant_fns::plant_fingerprint` of the nominal model and the \
                  plant structure this code was traced for.";
    quote! {
        #(#module_docs)*

        use hydrac_core::plant::{
            FrozenJacobian, PlantEvaluation, PlantInput, PlantParams, PlantState,
        };

        #[doc = #fp_doc]
        pub const FINGERPRINT: u64 = #fp;

        #(#eval_docs)*
        pub fn evaluate_into(
            x: &PlantState<f64, #n>,
            u: &PlantInput<f64, #n>,
            p: &PlantParams<f64, #n>,
            out: &mut PlantEvaluation<f64, #n>,
        ) {
            #eval_body
        }

        #(#rates_docs)*
        pub fn rates_into(
            x: &PlantState<f64, #n>,
            u: &PlantInput<f64, #n>,
            p: &PlantParams<f64, #n>,
            out: &mut PlantState<f64, #n>,
        ) {
            #rates_body
        }

        #(#frozen_docs)*
        pub fn frozen_jacobian_into(
            x: &PlantState<f64, #n>,
            p: &PlantParams<f64, #n>,
            out: &mut FrozenJacobian<f64, #n>,
        ) {
            #frozen_body
        }

        /// [`evaluate_into`] returning the evaluation.
        #[must_use]
        pub fn evaluate(
            x: &PlantState<f64, #n>,
            u: &PlantInput<f64, #n>,
            p: &PlantParams<f64, #n>,
        ) -> PlantEvaluation<f64, #n> {
            let mut out = PlantEvaluation::zero();
            evaluate_into(x, u, p, &mut out);
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_the_traced_leaf_order() {
        // The f64 flattening used by the differential tests lists the
        // evaluation's numbers in the order of its Tree's places.
        let e = PlantEvaluation::<f64, 2>::zero();
        let mut v = Vec::new();
        e.numbers("out", &mut v);
        assert_eq!(v[0].0, "out.rate.q[0]");
        assert_eq!(v.last().map(|p| p.0.as_str()), Some("out.slopes[1][1]"));
    }
}
