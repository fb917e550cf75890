//! Emitting a traced controller ([`crate::controller_fns`]) as the module
//! of a generated crate: `init`, `step`, `step_into`, the engine type and
//! the controller alias, with the module's documentation.

use hydrac_core::arc::ArcVariant;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::banks::find_filter_banks;
use crate::controller_fns::TracedController;
use crate::emit::{StageMarkers, body_into_with, body_with, float_literal, place_text, wrap};
use crate::graph::OpCounts;

/// The names of a variant's generated items: module, engine, controller
/// (from [`ArcVariant::name`] and [`ArcVariant::type_name`]).
pub fn variant_names(v: ArcVariant) -> (&'static str, String, &'static str) {
    (v.name(), format!("{}Engine", v.type_name()), v.type_name())
}

fn describe(v: ArcVariant) -> &'static str {
    match v {
        ArcVariant::C1Lugre => {
            "The paper's C1: adaptive robust control with LuGre friction compensation (dual \
             observer with projection) and independent metering — per-cylinder working-mode \
             selection, offside pressure regulation at p_c and working-side force tracking on \
             two valves per cylinder."
        }
        ArcVariant::C2CoulombViscous => {
            "The paper's C2: C1 with smooth Coulomb + viscous friction compensation instead of \
             LuGre."
        }
        ArcVariant::CoupledValve => {
            "Baseline: one 4-way valve per cylinder (meter-in and meter-out edges coupled, \
             u_rod = u_head) with C1's force design; force tracking only, no offside regulation."
        }
    }
}

fn doc_attrs(paragraphs: &[String]) -> Vec<TokenStream> {
    let mut lines = Vec::new();
    for (k, p) in paragraphs.iter().enumerate() {
        if k > 0 {
            lines.push(String::new());
        }
        lines.extend(wrap(p, 96).into_iter().map(|l| format!(" {l}")));
    }
    lines.iter().map(|d| quote!(#[doc = #d])).collect()
}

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

/// The module file of one traced controller (`src/c1.rs`, ...) for spec
/// `spec`: `init`, `step`, `step_into`, the engine type implementing
/// `hydrac_core::arc::ArcEngine`, and the controller type.
pub fn controller_module(c: &TracedController, spec: &str, markers: StageMarkers) -> TokenStream {
    let (module, engine, ty) = variant_names(c.variant);
    let engine = format_ident!("{engine}");
    let ty = format_ident!("{ty}");
    let n = Literal::usize_unsuffixed(c.dof);
    let init = &c.functions[0];
    let step = &c.functions[1];
    let module_docs = wrap(
        &format!(
            "Controller `{module}` of `{spec}`, generated: {}",
            describe(c.variant)
        ),
        96,
    )
    .into_iter()
    .map(|l| {
        let l = format!(" {l}");
        quote!(#![doc = #l])
    });
    let init_docs = doc_attrs(&[
        "The state at rest from a measurement taken at rest with the valves closed (filters in \
         steady state on the current signals, estimates at their nominal values, each \
         cylinder's mode from its current force)."
            .to_string(),
        format!(
            "Traced from `{}`. {}",
            init.function.source(),
            counts_text(init.graph.counts(), init.graph.traced)
        ),
    ]);
    let step_docs = doc_attrs(&[
        "One control period (DESIGN §6), in the order of hydrac-core's `arc_step`: velocity \
         estimator; spool models and the flows of the last period; M, G, the bias, the \
         momentum M q̇ and its rate Ṁ q̇; indirect adaptation on filtered regressors (RLS \
         with forgetting, covariance bound, projection); observer and compensation rates; \
         desired load force by one Slotine–Li pass and its rate Ḟ_Ldc by dual numbers; per cylinder the working mode, \
         offside pressure regulation, working-side force tracking and the flow-to-spool \
         inversion; integration of observers and compensations. Returns the next state, the \
         spool commands and the telemetry."
            .to_string(),
        format!(
            "Traced from `{}`. {}",
            step.function.source(),
            counts_text(step.graph.counts(), step.graph.traced)
        ),
    ]);
    let init_body = body_with(&init.graph, |outs| init.output.tokens(&mut outs.iter()));
    let mut out_places = Vec::new();
    step.output.places(&quote!(out), &mut out_places);
    let texts: Vec<String> = out_places.iter().map(place_text).collect();
    let banks = find_filter_banks(&step.graph, &texts, &|p| {
        p.starts_with("out.state.")
            .then(|| p["out.".len()..].to_string())
    });
    let step_body = body_into_with(&step.graph, &out_places, markers, &banks);
    let rest = c.rest_position.iter().map(|&v| float_literal(v));
    let variant = match c.variant {
        ArcVariant::C1Lugre => quote!(ArcVariant::C1Lugre),
        ArcVariant::C2CoulombViscous => quote!(ArcVariant::C2CoulombViscous),
        ArcVariant::CoupledValve => quote!(ArcVariant::CoupledValve),
    };
    let fp = Literal::u64_unsuffixed(c.fingerprint);
    let fp_doc = doc_attrs(&[format!(
        "Fingerprint of the model and parameters this code was traced for \
         (`hydrac_codegen::controller_fns::fingerprint`): the CLI runs [`{ty}`] in place of the \
         direct engine only for a spec with the same fingerprint."
    )]);
    let engine_doc = doc_attrs(&[format!(
        "The generated engine of `{module}`: [`init`], [`step`] and [`step_into`] of this \
         module behind `hydrac_core::arc::ArcEngine`."
    )]);
    let ty_doc = doc_attrs(&[format!(
        "Controller `{module}` of `{spec}` (implements `hydrac_core::Controller<{}>`); build it \
         with [`controller`].",
        c.dof
    )]);
    quote! {
        #(#module_docs)*

        use hydrac_core::arc::filter::FilterState;
        use hydrac_core::arc::{
            ArcController, ArcEngine, ArcMeasurement, ArcOutput, ArcReference, ArcState,
            ArcVariant,
        };

        #(#fp_doc)*
        pub const FINGERPRINT: u64 = #fp;

        /// The joints' mid-range positions: the pose the state starts at before the first reset.
        pub const REST_POSITION: [f64; #n] = [#(#rest),*];

        #(#init_docs)*
        #[must_use]
        pub fn init(m: &ArcMeasurement<f64, #n>) -> ArcState<f64, #n> {
            #init_body
        }

        #(#step_docs)*
        #[must_use]
        pub fn step(
            state: &ArcState<f64, #n>,
            m: &ArcMeasurement<f64, #n>,
            r: &ArcReference<f64, #n>,
        ) -> ArcOutput<f64, #n> {
            let mut out = ArcOutput::zero();
            step_into(state, m, r, &mut out);
            out
        }

        /// [`step`] writing the next state, the commands and the telemetry into `out`, each
        /// number as soon as it is computed (every number of `out` is written).
        pub fn step_into(
            state: &ArcState<f64, #n>,
            m: &ArcMeasurement<f64, #n>,
            r: &ArcReference<f64, #n>,
            out: &mut ArcOutput<f64, #n>,
        ) {
            #step_body
        }

        #(#engine_doc)*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #engine;

        impl ArcEngine<#n> for #engine {
            fn variant(&self) -> ArcVariant {
                #variant
            }

            fn dof(&self) -> usize {
                #n
            }

            fn rest_position(&self) -> [f64; #n] {
                REST_POSITION
            }

            fn init(&self, m: &ArcMeasurement<f64, #n>) -> ArcState<f64, #n> {
                init(m)
            }

            fn step(
                &self,
                state: &ArcState<f64, #n>,
                m: &ArcMeasurement<f64, #n>,
                r: &ArcReference<f64, #n>,
            ) -> ArcOutput<f64, #n> {
                step(state, m, r)
            }

            fn step_into(
                &self,
                state: &ArcState<f64, #n>,
                m: &ArcMeasurement<f64, #n>,
                r: &ArcReference<f64, #n>,
                out: &mut ArcOutput<f64, #n>,
            ) {
                step_into(state, m, r, out);
            }
        }

        #(#ty_doc)*
        pub type #ty = ArcController<#n, #engine>;

        /// A new controller, its state at rest at mid-range until `reset`.
        #[must_use]
        pub fn controller() -> #ty {
            ArcController::with_engine(#engine)
        }
    }
}
