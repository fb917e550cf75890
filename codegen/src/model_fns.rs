//! Tracing the model functions of hydrac-core — RNEA, Slotine–Li, M, G, x,
//! J_h — for one [`Model<N>`] with its exact number of joints `N`.
//!
//! Nothing here restates an equation: each function calls the very
//! `hydrac_core` function the direct engine runs, with [`Expr`] as the
//! scalar.

use hydrac_core::Model;
use hydrac_core::dynamics;

use crate::expr::{Expr, Trace, TraceOptions};
use crate::graph::{Graph, OpCounts};

/// A model function the generator emits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModelFunction {
    /// `rnea(q, qd, qdd) = M(q)·q̈ + C(q,q̇)·q̇ + G(q)`.
    Rnea,
    /// `passivity_rnea(q, v, w, a) = M(q)·a + C(q,v)·w + G(q)` (Slotine–Li).
    PassivityRnea,
    /// `mass_matrix(q) = M(q)`.
    MassMatrix,
    /// `gravity(q) = G(q)`.
    Gravity,
    /// `cylinder_lengths(q) = x(q)`.
    CylinderLengths,
    /// `cylinder_jacobians(q) = diag J_h(q)`.
    CylinderJacobians,
}

/// The shape of a function's result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputShape {
    /// `[f64; n]`.
    Vector(usize),
    /// `[[f64; n]; n]`, row-major.
    Matrix(usize),
}

impl OutputShape {
    /// Number of scalars.
    pub fn len(self) -> usize {
        match self {
            OutputShape::Vector(n) => n,
            OutputShape::Matrix(n) => n * n,
        }
    }

    /// Whether the result has no entries.
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

impl ModelFunction {
    /// Every model function, in the order they are emitted.
    pub const ALL: [ModelFunction; 6] = [
        ModelFunction::Rnea,
        ModelFunction::PassivityRnea,
        ModelFunction::MassMatrix,
        ModelFunction::Gravity,
        ModelFunction::CylinderLengths,
        ModelFunction::CylinderJacobians,
    ];

    /// The Rust name of the emitted function (the same as in hydrac-core).
    pub fn name(self) -> &'static str {
        match self {
            ModelFunction::Rnea => "rnea",
            ModelFunction::PassivityRnea => "passivity_rnea",
            ModelFunction::MassMatrix => "mass_matrix",
            ModelFunction::Gravity => "gravity",
            ModelFunction::CylinderLengths => "cylinder_lengths",
            ModelFunction::CylinderJacobians => "cylinder_jacobians",
        }
    }

    /// The hydrac-core function that is traced.
    pub fn source(self) -> &'static str {
        match self {
            ModelFunction::Rnea => "hydrac_core::dynamics::rnea",
            ModelFunction::PassivityRnea => "hydrac_core::dynamics::passivity_rnea",
            ModelFunction::MassMatrix => "hydrac_core::dynamics::mass_matrix",
            ModelFunction::Gravity => "hydrac_core::dynamics::gravity",
            ModelFunction::CylinderLengths => "hydrac_core::Model::cylinder_lengths",
            ModelFunction::CylinderJacobians => "hydrac_core::Model::cylinder_jacobians",
        }
    }

    /// What the function computes, with its arguments and units (Markdown,
    /// one paragraph).
    pub fn summary(self) -> &'static str {
        match self {
            ModelFunction::Rnea => {
                "Inverse dynamics `τ = M(q)·q̈ + C(q,q̇)·q̇ + G(q)` (recursive Newton–Euler): \
                 joint positions `q` (rad or m), velocities `qd`, accelerations `qdd` → joint \
                 torques or forces (N·m or N)."
            }
            ModelFunction::PassivityRnea => {
                "Slotine–Li inverse dynamics `M(q)·a + C(q,v)·w + G(q)` in one pass, with the \
                 Christoffel-consistent `C` (so `Ṁ − 2C` is skew-symmetric): the control law \
                 calls it with `v = q̇`, `w = q̇_r`, `a = q̈_r`. Equals `rnea(q, v, a)` when \
                 `w = v`."
            }
            ModelFunction::MassMatrix => {
                "Joint-space inertia matrix `M(q)` (composite-rigid-body algorithm), row-major, \
                 symmetric positive definite (kg·m², kg·m or kg)."
            }
            ModelFunction::Gravity => {
                "Gravity torques `G(q) = rnea(q, 0, 0)` (N·m or N), gravity from the spec."
            }
            ModelFunction::CylinderLengths => {
                "Pin-to-pin cylinder lengths `x(q)` of the mountings (m); 0 for a passive joint."
            }
            ModelFunction::CylinderJacobians => {
                "Cylinder Jacobians `J_h(q) = dx/dq` (m/rad or m/m), the derivative of the \
                 mounting's `x(q)` traced through `Dual<Expr>`; 0 for a passive joint."
            }
        }
    }

    /// The names of the function's array arguments.
    pub fn arguments(self) -> &'static [&'static str] {
        match self {
            ModelFunction::Rnea => &["q", "qd", "qdd"],
            ModelFunction::PassivityRnea => &["q", "v", "w", "a"],
            _ => &["q"],
        }
    }

    /// The result's shape for `n` joints.
    pub fn output(self, n: usize) -> OutputShape {
        match self {
            ModelFunction::MassMatrix => OutputShape::Matrix(n),
            _ => OutputShape::Vector(n),
        }
    }
}

/// One traced function, optimized.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedFunction {
    /// Which function.
    pub function: ModelFunction,
    /// The result's shape.
    pub output: OutputShape,
    /// The optimized graph (folded, CSE, DCE).
    pub graph: Graph,
}

impl TracedFunction {
    /// Operation counts as emitted.
    pub fn counts(&self) -> OpCounts {
        self.graph.counts()
    }
}

/// Operation counts of one function at each stage of the optimizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FunctionStats {
    /// Which function.
    pub function: ModelFunction,
    /// Every operation the generic code performs (the direct engine's count).
    pub traced: OpCounts,
    /// After constant folding, snapping and simplification, and DCE, without
    /// common-subexpression elimination.
    pub folded: OpCounts,
    /// As emitted: folding, CSE and DCE.
    pub emitted: OpCounts,
    /// Constants snapped to 0 or ±1 while tracing (see [`crate::expr::snap`]).
    pub snapped: usize,
}

/// Traces `function` of `model` (whose `dof()` must be `N`, see
/// [`Model::to_capacity`](hydrac_core::model::Model::to_capacity)) into a graph.
pub fn trace_graph<const N: usize>(
    model: &Model<N>,
    function: ModelFunction,
    options: TraceOptions,
) -> Graph {
    let t = Trace::with_options(options);
    let outputs: Vec<Expr> = match function {
        ModelFunction::Rnea => {
            let q = t.input::<N>("q");
            let qd = t.input::<N>("qd");
            let qdd = t.input::<N>("qdd");
            dynamics::rnea(model, &q, &qd, &qdd).to_vec()
        }
        ModelFunction::PassivityRnea => {
            let q = t.input::<N>("q");
            let v = t.input::<N>("v");
            let w = t.input::<N>("w");
            let a = t.input::<N>("a");
            dynamics::passivity_rnea(model, &q, &v, &w, &a).to_vec()
        }
        ModelFunction::MassMatrix => {
            let q = t.input::<N>("q");
            dynamics::mass_matrix(model, &q)
                .iter()
                .flatten()
                .copied()
                .collect()
        }
        ModelFunction::Gravity => {
            let q = t.input::<N>("q");
            dynamics::gravity(model, &q).to_vec()
        }
        ModelFunction::CylinderLengths => {
            let q = t.input::<N>("q");
            model.cylinder_lengths(&q).to_vec()
        }
        ModelFunction::CylinderJacobians => {
            let q = t.input::<N>("q");
            model.cylinder_jacobians(&q).to_vec()
        }
    };
    t.finish(&outputs)
}

/// Traces `function` of `model` with every optimization on.
///
/// # Panics
/// When `model.dof() != N`.
pub fn trace<const N: usize>(model: &Model<N>, function: ModelFunction) -> TracedFunction {
    assert_eq!(
        model.dof(),
        N,
        "trace a Model<N> with exactly N joints (see Model::to_capacity)"
    );
    TracedFunction {
        function,
        output: function.output(N),
        graph: trace_graph(model, function, TraceOptions::default()),
    }
}

/// Operation counts of `function` at each optimizer stage (traces twice:
/// with and without CSE).
pub fn stats<const N: usize>(model: &Model<N>, function: ModelFunction) -> FunctionStats {
    let full = trace_graph(model, function, TraceOptions::default());
    let folded = trace_graph(model, function, TraceOptions { cse: false });
    FunctionStats {
        function,
        traced: full.traced,
        folded: folded.counts(),
        emitted: full.counts(),
        snapped: full.snapped,
    }
}
