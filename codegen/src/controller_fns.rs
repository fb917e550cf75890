//! Tracing the adaptive robust controller of hydrac-core — [`arc_init`] and
//! [`arc_step`] for one variant with one spec's parameters — into graphs
//! (their emission as a generated engine is [`crate::controller_emit`]).
//!
//! Nothing here restates an equation: the traced functions are the ones the
//! direct engine runs. The state, measurement, reference, command and
//! telemetry are hydrac-core's own structs; [`Shape`] declares each of
//! their numbers as an input read from its place (`state.z1[0]`) and
//! lists the outputs field by field, with an exhaustive destructuring so a
//! new field in core cannot be forgotten: `init` returns them as a struct
//! literal, `step_into` stores each into its place.

use hydrac_core::Model;
use hydrac_core::arc::filter::FilterState;
use hydrac_core::arc::{
    ArcCommand, ArcMeasurement, ArcOutput, ArcParams, ArcReference, ArcState, ArcTelemetry,
    ArcVariant, arc_init, arc_step,
};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::expr::{Expr, Trace, TraceOptions};
use crate::graph::{Graph, OpCounts};

/// The structure of a traced value: where each output number goes, in the
/// emitted struct literal or as a place. Leaves are numbered in depth-first
/// order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tree {
    /// One number.
    Leaf,
    /// A fixed-size array.
    Array(Vec<Tree>),
    /// A struct literal `name { field: ..., ... }`.
    Struct {
        /// The struct's name as the generated file imports it.
        name: &'static str,
        /// Fields in declaration order.
        fields: Vec<(&'static str, Tree)>,
    },
}

impl Tree {
    /// Number of leaves.
    pub fn len(&self) -> usize {
        match self {
            Tree::Leaf => 1,
            Tree::Array(v) => v.iter().map(Tree::len).sum(),
            Tree::Struct { fields, .. } => fields.iter().map(|(_, t)| t.len()).sum(),
        }
    }

    /// Whether the tree holds no number.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The place of every leaf below `prefix` (`out.state.z1[0]`, ...), in leaf order.
    pub(crate) fn places(&self, prefix: &TokenStream, out: &mut Vec<TokenStream>) {
        match self {
            Tree::Leaf => out.push(prefix.clone()),
            Tree::Array(v) => {
                for (i, t) in v.iter().enumerate() {
                    let i = Literal::usize_unsuffixed(i);
                    t.places(&quote!(#prefix[#i]), out);
                }
            }
            Tree::Struct { fields, .. } => {
                for (f, t) in fields {
                    let f = format_ident!("{f}");
                    t.places(&quote!(#prefix.#f), out);
                }
            }
        }
    }

    /// The expression of the value, taking leaf values from `leaves` in order.
    pub(crate) fn tokens(&self, leaves: &mut core::slice::Iter<'_, TokenStream>) -> TokenStream {
        match self {
            Tree::Leaf => leaves.next().cloned().unwrap_or_else(|| quote!(0.0)),
            Tree::Array(v) => {
                let items = v.iter().map(|t| t.tokens(leaves));
                quote!([#(#items),*])
            }
            Tree::Struct { name, fields } => {
                let ty = format_ident!("{name}");
                let fs = fields.iter().map(|(f, t)| {
                    let f = format_ident!("{f}");
                    let v = t.tokens(leaves);
                    quote!(#f: #v)
                });
                quote!(#ty { #(#fs),* })
            }
        }
    }
}

/// A value made of numbers that can be traced: declared as inputs read from
/// a place, and flattened into outputs with its [`Tree`].
pub trait Shape: Sized {
    /// Declares every number of the value as an input read from `place`.
    fn declare(trace: &Trace, place: &str) -> Self;
    /// Appends the numbers to `leaves` (depth-first) and returns the shape.
    fn flatten(&self, leaves: &mut Vec<Expr>) -> Tree;
}

impl Shape for Expr {
    fn declare(trace: &Trace, place: &str) -> Self {
        trace.place(place)
    }

    fn flatten(&self, leaves: &mut Vec<Expr>) -> Tree {
        leaves.push(*self);
        Tree::Leaf
    }
}

impl<T: Shape, const N: usize> Shape for [T; N] {
    fn declare(trace: &Trace, place: &str) -> Self {
        core::array::from_fn(|i| T::declare(trace, &format!("{place}[{i}]")))
    }

    fn flatten(&self, leaves: &mut Vec<Expr>) -> Tree {
        Tree::Array(self.iter().map(|x| x.flatten(leaves)).collect())
    }
}

/// The numbers of an `f64` value with their places (`state.z1[0]`, ...), in
/// the order [`Shape::flatten`] lists the traced value's: for comparing a
/// generated engine with the direct one number by number.
pub trait Numbers {
    /// Appends `(place, value)` for every number, depth-first.
    fn numbers(&self, place: &str, out: &mut Vec<(String, f64)>);
    /// Appends every number, in the same order (no place names).
    fn values(&self, out: &mut Vec<f64>);
}

impl Numbers for f64 {
    fn numbers(&self, place: &str, out: &mut Vec<(String, f64)>) {
        out.push((place.to_string(), *self));
    }

    fn values(&self, out: &mut Vec<f64>) {
        out.push(*self);
    }
}

impl<T: Numbers, const N: usize> Numbers for [T; N] {
    fn numbers(&self, place: &str, out: &mut Vec<(String, f64)>) {
        for (i, x) in self.iter().enumerate() {
            x.numbers(&format!("{place}[{i}]"), out);
        }
    }

    fn values(&self, out: &mut Vec<f64>) {
        for x in self {
            x.values(out);
        }
    }
}

/// `impl Shape` (over [`Expr`]) and `impl Numbers` (over `f64`) for a
/// struct of hydrac-core, listing every field once; the destructurings are
/// exhaustive, so a field added in core breaks the build here instead of
/// being dropped silently.
macro_rules! shape_struct {
    ($ty:ident [$($n:ident)?] { $($f:ident),* $(,)? }) => {
        impl<$(const $n: usize)?> Shape for $ty<Expr $(, $n)?> {
            fn declare(trace: &Trace, place: &str) -> Self {
                Self {
                    $($f: Shape::declare(trace, &format!("{place}.{}", stringify!($f))),)*
                }
            }

            fn flatten(&self, leaves: &mut Vec<Expr>) -> Tree {
                let Self { $($f),* } = self;
                Tree::Struct {
                    name: stringify!($ty),
                    fields: vec![$((stringify!($f), $f.flatten(leaves))),*],
                }
            }
        }

        impl<$(const $n: usize)?> Numbers for $ty<f64 $(, $n)?> {
            fn numbers(&self, place: &str, out: &mut Vec<(String, f64)>) {
                let Self { $($f),* } = self;
                $($f.numbers(&format!("{place}.{}", stringify!($f)), out);)*
            }

            fn values(&self, out: &mut Vec<f64>) {
                let Self { $($f),* } = self;
                $($f.values(out);)*
            }
        }
    };
}

pub(crate) use shape_struct;

shape_struct!(FilterState [] { value, rate, input });
shape_struct!(ArcState [N] {
    velocity, measured_lag, z1, z2, z_model, d1, e1_integral, dp_head, dp_rod, dm, mode, mode_timer,
    spool_head, spool_rod, queue_head, queue_rod, theta_mech, theta_head, theta_rod, cov_mech, cov_head, cov_rod,
    filter_mech, filter_head, filter_rod,
});
shape_struct!(ArcMeasurement [N] { q, p_head, p_rod });
shape_struct!(ArcReference [N] { q, qd, qdd, qddd });
shape_struct!(ArcCommand [N] { u_head, u_rod });
shape_struct!(ArcOutput [N] { state, command, telemetry });
shape_struct!(ArcTelemetry [N] {
    e1, e2, qd_est, qdd_pred, friction_est, tau_d, force_desired, force_desired_rate, force,
    mode, flow_head, flow_rod, offside_error, supply_pressure,
});

/// Which function of the law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerFunction {
    /// `init(m) → state`: [`arc_init`].
    Init,
    /// `step(state, m, r) → ArcOutput { state, command, telemetry }`: [`arc_step`].
    Step,
}

impl ControllerFunction {
    /// Both, in emission order.
    pub const ALL: [ControllerFunction; 2] = [ControllerFunction::Init, ControllerFunction::Step];

    /// The emitted function's name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerFunction::Init => "init",
            ControllerFunction::Step => "step",
        }
    }

    /// The traced hydrac-core function.
    pub fn source(self) -> &'static str {
        match self {
            ControllerFunction::Init => "hydrac_core::arc::arc_init",
            ControllerFunction::Step => "hydrac_core::arc::arc_step",
        }
    }
}

/// One traced function of a controller, optimized.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedControllerFunction {
    /// Which function.
    pub function: ControllerFunction,
    /// The optimized graph; inputs are places of `state`, `m`, `r`.
    pub graph: Graph,
    /// Where the outputs go.
    pub output: Tree,
}

/// A traced controller variant: its init and step for one spec.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedController {
    /// Which controller.
    pub variant: ArcVariant,
    /// Number of joints (the arrays' length).
    pub dof: usize,
    /// The joints' mid-range positions (the pose before the first reset).
    pub rest_position: Vec<f64>,
    /// [`ControllerFunction::Init`] then [`ControllerFunction::Step`].
    pub functions: Vec<TracedControllerFunction>,
    /// [`fingerprint`] of the model and parameters the code was traced for.
    pub fingerprint: u64,
}

impl TracedController {
    /// The traced step.
    pub fn step(&self) -> &TracedControllerFunction {
        &self.functions[1]
    }
}

/// Traces `function` of the law for `model` (whose `dof()` must be `N`)
/// and `params`.
pub fn trace_controller_graph<const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    function: ControllerFunction,
    options: TraceOptions,
) -> (Graph, Tree) {
    let t = Trace::with_options(options);
    let mut leaves = Vec::new();
    let tree = match function {
        ControllerFunction::Init => {
            let m = ArcMeasurement::<Expr, N>::declare(&t, "m");
            arc_init(model, params, &m).flatten(&mut leaves)
        }
        ControllerFunction::Step => {
            let state = ArcState::<Expr, N>::declare(&t, "state");
            let m = ArcMeasurement::<Expr, N>::declare(&t, "m");
            let r = ArcReference::<Expr, N>::declare(&t, "r");
            arc_step(model, params, &state, &m, &r).flatten(&mut leaves)
        }
    };
    (t.finish(&leaves), tree)
}

/// Traces both functions of the law's `params.variant` for `model`.
///
/// # Panics
/// When `model.dof() != N`.
pub fn trace_controller<const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
) -> TracedController {
    assert_eq!(
        model.dof(),
        N,
        "trace a Model<N> with exactly N joints (see Model::to_capacity)"
    );
    let functions = ControllerFunction::ALL
        .iter()
        .map(|&function| {
            let (graph, output) =
                trace_controller_graph(model, params, function, TraceOptions::default());
            TracedControllerFunction {
                function,
                graph,
                output,
            }
        })
        .collect();
    TracedController {
        variant: params.variant,
        dof: N,
        rest_position: model.mid_range().to_vec(),
        functions,
        fingerprint: fingerprint(model, params),
    }
}

/// Operation counts of one controller function at each optimizer stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ControllerStats {
    /// Which controller.
    pub variant: ArcVariant,
    /// Which function.
    pub function: ControllerFunction,
    /// As traced (what the direct engine executes).
    pub traced: OpCounts,
    /// Folded and DCE'd, without CSE.
    pub folded: OpCounts,
    /// As emitted.
    pub emitted: OpCounts,
    /// Constants snapped to 0 or ±1 while tracing.
    pub snapped: usize,
}

/// Operation counts of both functions of `params.variant` (traces each
/// twice: with and without CSE).
pub fn controller_stats<const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
) -> Vec<ControllerStats> {
    ControllerFunction::ALL
        .iter()
        .map(|&function| {
            let (full, _) =
                trace_controller_graph(model, params, function, TraceOptions::default());
            let (folded, _) =
                trace_controller_graph(model, params, function, TraceOptions { cse: false });
            ControllerStats {
                variant: params.variant,
                function,
                traced: full.traced,
                folded: folded.counts(),
                emitted: full.counts(),
                snapped: full.snapped,
            }
        })
        .collect()
}

/// A 64-bit FNV-1a hash of the model and parameters as the law sees them
/// (their `Debug` text: every number to the last bit). A generated engine
/// records the fingerprint it was traced for, so a front end can tell
/// whether it still matches a spec before running it in place of the
/// direct engine.
pub fn fingerprint<const N: usize>(model: &Model<N>, params: &ArcParams<N>) -> u64 {
    let text = format!("{model:?}\n{params:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The [`fingerprint`] that code generated from `model` and `params` (of
/// any capacity `M`) records: the one of the model and parameters of
/// capacity exactly `model.dof()`, as [`trace_controller`] sees them
/// (`None` for a joint count outside 1..=12).
pub fn exact_fingerprint<const M: usize>(model: &Model<M>, params: &ArcParams<M>) -> Option<u64> {
    fn at<const N: usize, const M: usize>(model: &Model<M>, params: &ArcParams<M>) -> Option<u64> {
        let m = model.to_capacity::<N>()?;
        Some(fingerprint(&m, &params.to_capacity::<N>()?))
    }
    match model.dof() {
        1 => at::<1, M>(model, params),
        2 => at::<2, M>(model, params),
        3 => at::<3, M>(model, params),
        4 => at::<4, M>(model, params),
        5 => at::<5, M>(model, params),
        6 => at::<6, M>(model, params),
        7 => at::<7, M>(model, params),
        8 => at::<8, M>(model, params),
        9 => at::<9, M>(model, params),
        10 => at::<10, M>(model, params),
        11 => at::<11, M>(model, params),
        12 => at::<12, M>(model, params),
        _ => None,
    }
}
