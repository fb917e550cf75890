//! The expression graph a [`Trace`](crate::Trace) records: nodes, operations,
//! the optimized (dead-code-free) [`Graph`] of one traced function, its
//! operation counts and an interpreter that evaluates it as the emitted code
//! does, bit for bit (the folding and passes reassociate, so to rounding as
//! the `f64` direct engine would), and the passes over finished graphs.

use core::fmt;
use std::collections::HashMap;

/// Index of a node in a graph (children always have smaller indices than
/// their users, so index order is a topological order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An operation of the IR. Every one maps to one `f64` operation or libm call
/// with the same semantics as `hydrac_core::Scalar for f64`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Op {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `-a`.
    Neg,
    /// `libm::sqrt(a)`.
    Sqrt,
    /// `libm::sin(a)`.
    Sin,
    /// `libm::cos(a)`.
    Cos,
    /// `libm::exp(a)`.
    Exp,
    /// `libm::tanh(a)`.
    Tanh,
    /// `libm::fabs(a)`.
    Abs,
    /// `libm::fmin(a, b)`.
    Min,
    /// `libm::fmax(a, b)`.
    Max,
    /// `libm::atan2(a, b)` (a is y).
    Atan2,
    /// `if a >= b { then } else { otherwise }`.
    SelectGe,
}

impl Op {
    /// Number of operands.
    pub fn arity(self) -> usize {
        match self {
            Op::Neg | Op::Sqrt | Op::Sin | Op::Cos | Op::Exp | Op::Tanh | Op::Abs => 1,
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Min | Op::Max | Op::Atan2 => 2,
            Op::SelectGe => 4,
        }
    }

    /// Whether `a op b == b op a` for all finite operands (so the operands can
    /// be put in a canonical order and `a·b`, `b·a` share one node).
    pub fn is_commutative(self) -> bool {
        matches!(self, Op::Add | Op::Mul | Op::Min | Op::Max)
    }

    /// The statistics class of the operation.
    pub fn class(self) -> OpClass {
        match self {
            Op::Add | Op::Sub => OpClass::Add,
            Op::Mul => OpClass::Mul,
            Op::Div => OpClass::Div,
            Op::Sqrt => OpClass::Sqrt,
            Op::Sin | Op::Cos | Op::Atan2 | Op::Exp | Op::Tanh => OpClass::Trig,
            Op::Neg | Op::Abs | Op::Min | Op::Max | Op::SelectGe => OpClass::Other,
        }
    }

    /// Evaluates the operation on `f64` exactly as `hydrac_core`'s `f64`
    /// implementation of `Scalar` does. `args` has [`Op::arity`] entries.
    pub fn eval(self, args: &[f64]) -> f64 {
        let a = args[0];
        match self {
            Op::Add => a + args[1],
            Op::Sub => a - args[1],
            Op::Mul => a * args[1],
            Op::Div => a / args[1],
            Op::Neg => -a,
            Op::Sqrt => libm::sqrt(a),
            Op::Sin => libm::sin(a),
            Op::Cos => libm::cos(a),
            Op::Exp => libm::exp(a),
            Op::Tanh => libm::tanh(a),
            Op::Abs => f64::abs(a),
            Op::Min => f64::min(a, args[1]),
            Op::Max => f64::max(a, args[1]),
            Op::Atan2 => libm::atan2(a, args[1]),
            Op::SelectGe => {
                if a >= args[1] {
                    args[2]
                } else {
                    args[3]
                }
            }
        }
    }
}

/// The classes operations are counted in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpClass {
    /// Additions and subtractions.
    Add,
    /// Multiplications.
    Mul,
    /// Divisions.
    Div,
    /// Square roots.
    Sqrt,
    /// Transcendental libm calls: sin, cos, atan2, exp, tanh.
    Trig,
    /// Negation, abs, min, max, select.
    Other,
}

/// Operation counts of a function, by class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Square roots.
    pub sqrt: usize,
    /// sin, cos, atan2, exp, tanh calls.
    pub trig: usize,
    /// Negations, abs, min, max, selects.
    pub other: usize,
}

impl OpCounts {
    /// Counts one operation.
    pub fn count(&mut self, op: Op) {
        match op.class() {
            OpClass::Add => self.add += 1,
            OpClass::Mul => self.mul += 1,
            OpClass::Div => self.div += 1,
            OpClass::Sqrt => self.sqrt += 1,
            OpClass::Trig => self.trig += 1,
            OpClass::Other => self.other += 1,
        }
    }

    /// All operations, trigonometric calls included.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.sqrt + self.trig + self.other
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ops ({} add, {} mul, {} div, {} sqrt, {} trig, {} other)",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.sqrt,
            self.trig,
            self.other
        )
    }
}

/// One node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, as the bits of its `f64` (never `-0.0`: zeros are
    /// normalized to `+0.0` under the finite-value assumption).
    Const(u64),
    /// Element `index` of input argument `arg`.
    Input {
        /// Argument position.
        arg: u32,
        /// Element within the argument.
        index: u32,
    },
    /// An operation on earlier nodes; unused operand slots hold `NodeId(0)`.
    Op(Op, [NodeId; 4]),
}

impl Node {
    /// The constant's value, if this is a constant.
    #[inline]
    pub fn constant(&self) -> Option<f64> {
        match *self {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// The operands of an operation (empty for constants and inputs).
    #[inline]
    pub fn operands(&self) -> &[NodeId] {
        match self {
            Node::Op(op, args) => &args[..op.arity()],
            _ => &[],
        }
    }
}

/// A named input argument: an array of `len` numbers, or one number read
/// from a place of a structured argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Arg {
    /// Argument name (`q`, `qd`, ...); input element `i` is emitted as
    /// `{name}{i}`. For a place, the place expression itself.
    pub name: String,
    /// Array length (1 for a place).
    pub len: usize,
    /// A Rust place expression the number is read from, e.g.
    /// `state.velocity[0].rate` (constant indices into fixed-size arrays,
    /// which cannot fail); `None` for an array argument of the signature.
    pub place: Option<String>,
}

/// A traced function after dead-code elimination: only the nodes reachable
/// from the outputs, in topological order, densely renumbered.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    /// The input arguments, in signature order.
    pub args: Vec<Arg>,
    /// The nodes; a node's operands always have smaller ids.
    pub nodes: Vec<Node>,
    /// The outputs, flattened row-major.
    pub outputs: Vec<NodeId>,
    /// Operations requested while tracing (what the direct engine executes),
    /// before any folding, CSE or DCE.
    pub traced: OpCounts,
    /// How many constants were snapped (a nonzero value within 1e-15 of 0,
    /// or a value within 1e-15 of ±1 but not equal to it).
    pub snapped: usize,
    /// The stages the traced code marked ([`Scalar::begin_stage`](hydrac_core::Scalar::begin_stage)),
    /// in order: each starts at its `first` node (the nodes before the next
    /// stage's `first` were created in it, or are shared with a later one).
    pub stages: Vec<Stage>,
}

/// Where a marked stage of the traced code begins in a graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stage {
    /// Index of the first node created at or after the mark.
    pub first: u32,
    /// The stage's label.
    pub label: &'static str,
    /// The joint, for a stage of one joint.
    pub joint: Option<usize>,
}

impl Graph {
    /// Operation counts of the graph as emitted.
    pub fn counts(&self) -> OpCounts {
        let mut c = OpCounts::default();
        for n in &self.nodes {
            if let Node::Op(op, _) = n {
                c.count(*op);
            }
        }
        c
    }

    /// Evaluates the graph on `f64` inputs (`inputs[k]` is argument `k`;
    /// missing elements read as 0) with the semantics of the `f64` engine.
    pub fn eval(&self, inputs: &[&[f64]]) -> Vec<f64> {
        let mut v = vec![0.0; self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            v[i] = match *n {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Input { arg, index } => inputs
                    .get(arg as usize)
                    .and_then(|a| a.get(index as usize))
                    .copied()
                    .unwrap_or(0.0),
                Node::Op(op, args) => {
                    let mut x = [0.0; 4];
                    for (xi, a) in x.iter_mut().zip(&args[..op.arity()]) {
                        *xi = v[a.index()];
                    }
                    op.eval(&x[..op.arity()])
                }
            };
        }
        self.outputs.iter().map(|o| v[o.index()]).collect()
    }

    /// How many nodes use each node (outputs count as uses).
    pub fn use_counts(&self) -> Vec<usize> {
        let mut uses = vec![0; self.nodes.len()];
        for n in &self.nodes {
            for a in n.operands() {
                uses[a.index()] += 1;
            }
        }
        for o in &self.outputs {
            uses[o.index()] += 1;
        }
        uses
    }
}

/// The angle-addition pass: `sin(x ± c)` and `cos(x ± c)` for a constant `c`
/// become `sin x·cos c ± cos x·sin c` and `cos x·cos c ∓ sin x·sin c` when the
/// graph already computes `sin x` or `cos x` (a cylinder mounted at a fixed
/// angle to its joint needs the trigonometry of the joint angle, which the
/// dynamics computes anyway), or when `x` is shifted by two or more offsets
/// (a leaf's Newton–Euler frame offset `θ₀` and its cylinder's mounting
/// angle). Applied per angle `x` only where it removes more libm calls than
/// it adds: `k` shifted calls against the `2 − have` of `sin x`, `cos x` not
/// yet computed. Exact in real arithmetic; in `f64` it no
/// longer rounds `x ± c` before the call.
pub fn share_shifted_trig(g: Graph) -> Graph {
    let constant = |id: NodeId| g.nodes[id.index()].constant();
    // The angle x and the signed offset c of a node `x + c` / `x − c`.
    let shifted = |id: NodeId| match g.nodes[id.index()] {
        Node::Op(Op::Add, [x, k, ..]) if constant(x).is_none() => constant(k).map(|c| (x, c)),
        Node::Op(Op::Sub, [x, k, ..]) if constant(x).is_none() => constant(k).map(|c| (x, -c)),
        _ => None,
    };
    let mut calls_of: HashMap<NodeId, usize> = HashMap::new();
    let mut shifted_calls: HashMap<NodeId, Vec<usize>> = HashMap::new();
    for (i, node) in g.nodes.iter().enumerate() {
        if let Node::Op(Op::Sin | Op::Cos, [a, ..]) = *node {
            *calls_of.entry(a).or_default() += 1;
            if let Some((x, _)) = shifted(a) {
                shifted_calls.entry(x).or_default().push(i);
            }
        }
    }
    let mut rewrite: HashMap<usize, (NodeId, f64)> = HashMap::new();
    for (x, calls) in &shifted_calls {
        let have = calls_of.get(x).copied().unwrap_or(0);
        if calls.len() > 2_usize.saturating_sub(have) {
            for &i in calls {
                if let Node::Op(_, [a, ..]) = g.nodes[i]
                    && let Some((_, c)) = shifted(a)
                {
                    rewrite.insert(i, (*x, c));
                }
            }
        }
    }
    if rewrite.is_empty() {
        return g;
    }
    // The rewritten calls (and `x ± c`, if nothing else uses it) are dead
    // after the rebuild.
    rewrite_nodes(&g, |b, map, i, node| {
        let (&(x, c), Node::Op(op, _)) = (rewrite.get(&i)?, node) else {
            return None;
        };
        let x = map[x.index()];
        let sin_x = b.op(Op::Sin, &[x]);
        let cos_x = b.op(Op::Cos, &[x]);
        let cos_c = b.constant(libm::cos(c));
        let sin_c = b.constant(libm::sin(c));
        Some(if op == Op::Sin {
            let a = b.op(Op::Mul, &[cos_c, sin_x]);
            let d = b.op(Op::Mul, &[sin_c, cos_x]);
            b.op(Op::Add, &[a.min(d), a.max(d)])
        } else {
            let a = b.op(Op::Mul, &[cos_c, cos_x]);
            let d = b.op(Op::Mul, &[sin_c, sin_x]);
            b.op(Op::Sub, &[a, d])
        })
    })
}

/// The shared-reciprocal pass: where two or more divisions share a
/// non-constant divisor `d` (or `1/d` is computed anyway), `r = 1/d` is
/// computed once and each `a/d` becomes `r·a`. A division's latency and
/// issue cost are several multiplications' (an `LᵀDL` solve divides every
/// row by its pivot; a `Dual` quotient divides value and derivative by the
/// same number). Exact in real arithmetic; in `f64` each quotient rounds
/// twice instead of once — for the finite, normal divisors the IR assumes
/// (`1/d` overflows for a subnormal `d`, where `a/d` might not).
pub fn share_reciprocals(g: Graph) -> Graph {
    let is_one = |id: NodeId| g.nodes[id.index()].constant() == Some(1.0);
    // Divisions per non-constant divisor (`1/d` itself among them).
    let mut divisions: HashMap<NodeId, usize> = HashMap::new();
    for node in &g.nodes {
        if let Node::Op(Op::Div, [_, d, ..]) = *node
            && g.nodes[d.index()].constant().is_none()
        {
            *divisions.entry(d).or_default() += 1;
        }
    }
    // Shared: one reciprocal then serves two quotients (or one, and itself).
    let shared = |d: NodeId| divisions.get(&d).copied().unwrap_or(0) >= 2;
    if !divisions.keys().any(|&d| shared(d)) {
        return g;
    }
    rewrite_nodes(&g, |b, map, _, node| {
        let Node::Op(Op::Div, [a, d, ..]) = node else {
            return None;
        };
        if !shared(d) {
            return None;
        }
        let one = b.constant(1.0);
        let r = b.op(Op::Div, &[one, map[d.index()]]);
        if is_one(a) {
            return Some(r);
        }
        // Constants on the left of `·`, otherwise by id, as traced.
        let x = map[a.index()];
        let pair = if g.nodes[a.index()].constant().is_some() {
            [x, r]
        } else {
            [x.min(r), x.max(r)]
        };
        Some(b.op(Op::Mul, &pair))
    })
}

/// `g` rebuilt node by node in order, with the stage marks carried over:
/// `rewrite(builder, map, i, node)` gives node `i`'s replacement built from
/// the new ids in `map` (the nodes before `i`), or `None` to copy it with
/// its operands mapped. Nodes the rewrites leave unused are dropped.
fn rewrite_nodes(
    g: &Graph,
    mut rewrite: impl FnMut(&mut Builder, &[NodeId], usize, Node) -> Option<NodeId>,
) -> Graph {
    let mut b = Builder::default();
    let mut map = vec![NodeId(0); g.nodes.len()];
    let mut stages = g.stages.clone();
    let mut next_stage = 0;
    for (i, node) in g.nodes.iter().enumerate() {
        while next_stage < stages.len() && stages[next_stage].first as usize <= i {
            stages[next_stage].first = b.nodes.len() as u32;
            next_stage += 1;
        }
        map[i] = match rewrite(&mut b, &map, i, *node) {
            Some(id) => id,
            None => match *node {
                Node::Op(op, args) => {
                    let args: Vec<NodeId> =
                        args[..op.arity()].iter().map(|a| map[a.index()]).collect();
                    b.op(op, &args)
                }
                leaf => b.node(leaf),
            },
        };
    }
    let outputs: Vec<NodeId> = g.outputs.iter().map(|o| map[o.index()]).collect();
    for s in &mut stages[next_stage..] {
        s.first = b.nodes.len() as u32;
    }
    b.finish(g, outputs, stages)
}

/// Builds a graph node by node, sharing identical nodes.
#[derive(Default)]
struct Builder {
    nodes: Vec<Node>,
    index: HashMap<Node, NodeId>,
}

impl Builder {
    fn node(&mut self, node: Node) -> NodeId {
        *self.index.entry(node).or_insert_with(|| {
            self.nodes.push(node);
            NodeId(self.nodes.len() as u32 - 1)
        })
    }

    fn constant(&mut self, c: f64) -> NodeId {
        // +0.0 only, as the tracer keeps it.
        self.node(Node::Const((c + 0.0).to_bits()))
    }

    fn op(&mut self, op: Op, args: &[NodeId]) -> NodeId {
        let mut a = [NodeId(0); 4];
        a[..args.len()].copy_from_slice(args);
        self.node(Node::Op(op, a))
    }

    /// The live part of the built nodes as a graph with `from`'s arguments
    /// and statistics.
    fn finish(self, from: &Graph, outputs: Vec<NodeId>, stages: Vec<Stage>) -> Graph {
        let (nodes, outputs, stages) = live_subgraph(&self.nodes, &outputs, &stages);
        Graph {
            args: from.args.clone(),
            nodes,
            outputs,
            traced: from.traced,
            snapped: from.snapped,
            stages,
        }
    }
}

/// Dead-code elimination: the nodes reachable from `outputs`, in their
/// order (so still topological), densely renumbered, the outputs' new ids
/// and the stages' new first nodes.
pub(crate) fn live_subgraph(
    nodes: &[Node],
    outputs: &[NodeId],
    stages: &[Stage],
) -> (Vec<Node>, Vec<NodeId>, Vec<Stage>) {
    let mut live = vec![false; nodes.len()];
    for o in outputs {
        live[o.index()] = true;
    }
    for i in (0..nodes.len()).rev() {
        if live[i] {
            for a in nodes[i].operands() {
                live[a.index()] = true;
            }
        }
    }
    let mut map = vec![NodeId(u32::MAX); nodes.len()];
    // kept_before[i]: how many nodes before raw node i are kept.
    let mut kept_before = Vec::with_capacity(nodes.len() + 1);
    let mut kept = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        kept_before.push(kept.len() as u32);
        if !live[i] {
            continue;
        }
        let mut node = *node;
        if let Node::Op(op, args) = &mut node {
            // Unused operand slots stay NodeId(0).
            for a in args.iter_mut().take(op.arity()) {
                *a = map[a.index()];
            }
        }
        map[i] = NodeId(kept.len() as u32);
        kept.push(node);
    }
    kept_before.push(kept.len() as u32);
    let outputs = outputs.iter().map(|o| map[o.index()]).collect();
    let stages = stages
        .iter()
        .map(|s| Stage {
            first: kept_before[(s.first as usize).min(nodes.len())],
            ..*s
        })
        .collect();
    (kept, outputs, stages)
}
