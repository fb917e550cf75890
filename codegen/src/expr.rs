//! [`Expr`]: a symbolic [`Scalar`] that records every operation into a
//! hash-consed DAG, folding and simplifying as it goes, and [`Trace`], the
//! session that owns the DAG.
//!
//! # Folding and simplification rules
//!
//! The IR assumes **finite values** (no NaN, no infinities, divisors and
//! square-root arguments as the direct engine meets them), as the equations
//! do. Under that assumption, at construction:
//!
//! - Constant subtrees are evaluated (with libm, bit-identical to the `f64`
//!   engine) and every constant is **snapped**: `|c| < 1e-15 → 0`,
//!   `|c ∓ 1| < 1e-15 → ±1` (so `cos(π/2) = 6.1e-17` becomes 0), and `-0.0`
//!   becomes `0.0`. A spec whose genuine SI constants lie below 1e-15 in
//!   magnitude would lose them: [`Graph::snapped`] counts the snaps,
//!   `hydrac generate --stats` prints them, and the differential tests guard
//!   the result.
//! - Identities: `x·0 → 0`, `x·1 → x`, `x·(−1) → −x`, `x + 0 → x`,
//!   `x − 0 → x`, `0 − x → −x`, `x − x → 0`, `x/1 → x`, `0/x → 0`,
//!   `x/x → 1`, `−(−x) → x`, `min(x, x) = max(x, x) → x`,
//!   `select_ge(a, a, t, e) → t`, `select_ge(a, b, t, t) → t`.
//! - Negations are absorbed where IEEE says the result is identical:
//!   `x + (−y) → x − y`, `x − (−y) → x + y`, `(−x)·y → −(x·y)`,
//!   `(−x)/y → −(x/y)`, `−(x − y) → y − x`, `−(c·x) → (−c)·x`,
//!   `x + (−c) → x − c` for a constant `c > 0`, `sin(−x) → −sin x`,
//!   `cos(−x) → cos x`, `tanh(−x) → −tanh x`, `|−x| → |x|`.
//! - Exact in real arithmetic, within rounding in `f64`: `(x − y) + y → x`,
//!   `(x + y) − y → x`, `c₁·(c₂·x) → (c₁c₂)·x`, constants gathered along
//!   sums (`(x + c₁) − c₂ → x + (c₁ − c₂)`, `c₁ − (c₂ − x) → x + (c₁ − c₂)`),
//!   like terms combined (`c₁·x + c₂·x → (c₁ + c₂)·x`; `x + x → 2·x` is
//!   exact), and `x/c → (1/c)·x` for a constant `c` whose reciprocal is a
//!   normal number that snapping leaves alone (exact when c is a power of
//!   two, otherwise one more rounding, of `1/c`; a divisor beyond 1e15 in
//!   magnitude stays a division).
//!   These reorder roundings only; the differential tests bound the effect.
//! - After dead-code elimination, `sin(x ± c)`/`cos(x ± c)` are expanded by
//!   angle addition where `sin x` or `cos x` is computed anyway
//!   ([`share_shifted_trig`]): exact in
//!   real arithmetic; in `f64` it drops the rounding of `x ± c` and adds
//!   those of the rounded `sin c`, `cos c` and the products. Then
//!   divisions by one non-constant divisor share its reciprocal
//!   ([`share_reciprocals`]): `a/d, b/d → r·a, r·b` with `r = 1/d`, one
//!   more rounding per quotient.
//! - Commutative operations (`+`, `·`, min, max) order their operands
//!   canonically, so hash-consing makes `a·b` and `b·a` one node: common
//!   subexpression elimination comes for free. Dead code is dropped when the
//!   trace is finished ([`Trace::finish`]).

use core::cell::{Cell, RefCell};
use core::fmt;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::collections::HashMap;

use hydrac_core::Scalar;

use crate::graph::{
    Arg, Graph, Node, NodeId, Op, OpCounts, Stage, live_subgraph, share_reciprocals,
    share_shifted_trig,
};

/// Constants closer than this to 0 or ±1 are snapped to it.
pub const SNAP: f64 = 1e-15;

/// How a [`Trace`] builds its graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceOptions {
    /// Hash-cons operation nodes (common-subexpression elimination). Off,
    /// every requested operation that survives folding gets its own node;
    /// used to show what CSE saves.
    pub cse: bool,
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions { cse: true }
    }
}

/// A symbolic scalar: a node of the graph of the [`Trace`] active on this
/// thread. `Copy`, 8 bytes. Equality is node identity (after folding and
/// hash-consing, so `a * b == b * a`).
///
/// Every operation needs an active `Trace` on the current thread and panics
/// without one, or with an `Expr` of an earlier trace.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Expr {
    id: u32,
    session: u32,
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Expr(#{})", self.id)
    }
}

struct Arena {
    session: u32,
    options: TraceOptions,
    nodes: Vec<Node>,
    index: HashMap<Node, u32>,
    args: Vec<Arg>,
    traced: OpCounts,
    snapped: usize,
    stages: Vec<Stage>,
}

thread_local! {
    static ARENA: RefCell<Option<Arena>> = const { RefCell::new(None) };
    static SESSIONS: Cell<u32> = const { Cell::new(0) };
}

fn with_arena<R>(session: Option<u32>, f: impl FnOnce(&mut Arena) -> R) -> R {
    ARENA.with(|cell| {
        let mut guard = cell.borrow_mut();
        let arena = guard
            .as_mut()
            .expect("hydrac_codegen::Expr used outside a Trace (start one with Trace::new)");
        if let Some(s) = session {
            assert_eq!(
                s, arena.session,
                "hydrac_codegen::Expr from an earlier Trace used in another"
            );
        }
        f(arena)
    })
}

/// The snapped value of a constant: `|c| < 1e-15 → 0`, `|c ∓ 1| < 1e-15 → ±1`,
/// `-0.0 → 0.0`; other values unchanged.
pub fn snap(c: f64) -> f64 {
    if libm::fabs(c) < SNAP {
        0.0
    } else if libm::fabs(c - 1.0) < SNAP {
        1.0
    } else if libm::fabs(c + 1.0) < SNAP {
        -1.0
    } else {
        c
    }
}

impl Arena {
    fn node(&self, id: u32) -> Node {
        self.nodes[id as usize]
    }

    fn value(&self, id: u32) -> Option<f64> {
        self.node(id).constant()
    }

    /// The operand of a negation.
    fn negated(&self, id: u32) -> Option<u32> {
        match self.node(id) {
            Node::Op(Op::Neg, [a, ..]) => Some(a.0),
            _ => None,
        }
    }

    fn binary_parts(&self, id: u32, op: Op) -> Option<(u32, u32)> {
        match self.node(id) {
            Node::Op(o, [a, b, ..]) if o == op => Some((a.0, b.0)),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node, share: bool) -> u32 {
        if share && let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = u32::try_from(self.nodes.len()).expect("graph too large");
        self.nodes.push(node);
        if share {
            self.index.insert(node, id);
        }
        id
    }

    fn constant(&mut self, c: f64) -> u32 {
        let s = snap(c);
        if s != c && c != 0.0 {
            self.snapped += 1;
        }
        self.intern(Node::Const(s.to_bits()), true)
    }

    fn input(&mut self, arg: u32, index: u32) -> u32 {
        self.intern(Node::Input { arg, index }, true)
    }

    fn op(&mut self, op: Op, args: &[u32]) -> u32 {
        let mut a = [NodeId(0); 4];
        for (slot, &x) in a.iter_mut().zip(args) {
            *slot = NodeId(x);
        }
        if op.is_commutative() {
            // Constants on the right of `+`, on the left of `·`, otherwise by id.
            let key = |id: u32| {
                let c = self.value(id).is_some();
                let rank = if op == Op::Add { c } else { !c };
                (rank, id)
            };
            if key(a[1].0) < key(a[0].0) {
                a.swap(0, 1);
            }
        }
        let share = self.options.cse;
        self.intern(Node::Op(op, a), share)
    }

    // --- folding constructors -------------------------------------------

    /// `a` as `s·x + c` when it is `x + c`, `x − c` or `c − x` (s = ±1).
    fn affine(&self, a: u32) -> Option<(u32, f64, f64)> {
        match self.node(a) {
            Node::Op(Op::Add, [x, k, ..]) => self.value(k.0).map(|c| (x.0, c, 1.0)),
            Node::Op(Op::Sub, [x, k, ..]) if self.value(k.0).is_some() => {
                self.value(k.0).map(|c| (x.0, -c, 1.0))
            }
            Node::Op(Op::Sub, [k, x, ..]) => self.value(k.0).map(|c| (x.0, c, -1.0)),
            _ => None,
        }
    }

    /// `a` as `coefficient · base`: `c·x`, `−x` or `a` itself.
    fn term(&self, a: u32) -> (f64, u32) {
        match self.node(a) {
            Node::Op(Op::Mul, [k, x, ..]) if self.value(k.0).is_some() => {
                (self.value(k.0).unwrap_or(1.0), x.0)
            }
            Node::Op(Op::Neg, [x, ..]) => (-1.0, x.0),
            _ => (1.0, a),
        }
    }

    /// `a + k` for a constant `k`: constants gather, `(x + c) + k → x + (c + k)`,
    /// and a negative offset is a subtraction (`x + (−c)` and `x − c` are the
    /// same IEEE operation).
    fn offset(&mut self, a: u32, k: f64) -> u32 {
        if let Some(x) = self.value(a) {
            return self.constant(x + k);
        }
        if k == 0.0 {
            return a;
        }
        if let Some((x, c, s)) = self.affine(a) {
            return if s > 0.0 {
                self.offset(x, c + k)
            } else {
                self.minus(c + k, x)
            };
        }
        if k > 0.0 {
            let c = self.constant(k);
            self.op(Op::Add, &[a, c])
        } else {
            let c = self.constant(-k);
            self.op(Op::Sub, &[a, c])
        }
    }

    /// `k − b` for a constant `k`.
    fn minus(&mut self, k: f64, b: u32) -> u32 {
        if let Some(y) = self.value(b) {
            return self.constant(k - y);
        }
        if k == 0.0 {
            return self.neg(b);
        }
        if let Some(nb) = self.negated(b) {
            return self.offset(nb, k);
        }
        if let Some((x, c, s)) = self.affine(b) {
            // k − (s·x + c) = (k − c) − s·x
            return if s > 0.0 {
                self.minus(k - c, x)
            } else {
                self.offset(x, k - c)
            };
        }
        let c = self.constant(k);
        self.op(Op::Sub, &[c, b])
    }

    fn add(&mut self, a: u32, b: u32) -> u32 {
        match (self.value(a), self.value(b)) {
            (_, Some(k)) => return self.offset(a, k),
            (Some(k), _) => return self.offset(b, k),
            _ => {}
        }
        if let Some(nb) = self.negated(b) {
            return self.sub(a, nb);
        }
        if let Some(na) = self.negated(a) {
            return self.sub(b, na);
        }
        // c₁·x + c₂·x → (c₁ + c₂)·x (x + x → 2·x exactly)
        let ((ca, xa), (cb, xb)) = (self.term(a), self.term(b));
        if xa == xb {
            let c = self.constant(ca + cb);
            return self.mul(c, xa);
        }
        // (x − y) + y → x, y + (x − y) → x
        if let Some((x, y)) = self.binary_parts(a, Op::Sub)
            && y == b
        {
            return x;
        }
        if let Some((x, y)) = self.binary_parts(b, Op::Sub)
            && y == a
        {
            return x;
        }
        self.op(Op::Add, &[a, b])
    }

    fn sub(&mut self, a: u32, b: u32) -> u32 {
        match (self.value(a), self.value(b)) {
            (_, Some(k)) => return self.offset(a, -k),
            (Some(k), _) => return self.minus(k, b),
            _ => {}
        }
        if let Some(nb) = self.negated(b) {
            return self.add(a, nb);
        }
        if let Some(na) = self.negated(a) {
            // −x − y = −(x + y)
            let s = self.add(na, b);
            return self.neg(s);
        }
        // c₁·x − c₂·x → (c₁ − c₂)·x (x − x → 0)
        let ((ca, xa), (cb, xb)) = (self.term(a), self.term(b));
        if xa == xb {
            let c = self.constant(ca - cb);
            return self.mul(c, xa);
        }
        // (x + y) − y → x, (x + y) − x → y
        if let Some((x, y)) = self.binary_parts(a, Op::Add) {
            if y == b {
                return x;
            }
            if x == b {
                return y;
            }
        }
        self.op(Op::Sub, &[a, b])
    }

    fn mul(&mut self, a: u32, b: u32) -> u32 {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(0.0), _) | (_, Some(0.0)) => return self.constant(0.0),
            (Some(1.0), _) => return b,
            (_, Some(1.0)) => return a,
            (Some(-1.0), _) => return self.neg(b),
            (_, Some(-1.0)) => return self.neg(a),
            _ => {}
        }
        match (self.negated(a), self.negated(b)) {
            (Some(na), Some(nb)) => return self.mul(na, nb),
            (Some(na), None) => {
                let p = self.mul(na, b);
                return self.neg(p);
            }
            (None, Some(nb)) => {
                let p = self.mul(a, nb);
                return self.neg(p);
            }
            (None, None) => {}
        }
        // c₁·(c₂·x) → (c₁c₂)·x
        let (c, x) = match (self.value(a), self.value(b)) {
            (Some(c), _) => (Some(c), b),
            (_, Some(c)) => (Some(c), a),
            _ => (None, a),
        };
        if let Some(c1) = c
            && let Some((k, y)) = self.binary_parts(x, Op::Mul)
            && let Some(c2) = self.value(k)
        {
            let c = self.constant(c1 * c2);
            return self.mul(c, y);
        }
        self.op(Op::Mul, &[a, b])
    }

    fn div(&mut self, a: u32, b: u32) -> u32 {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x / y),
            (Some(0.0), _) => return self.constant(0.0),
            (_, Some(1.0)) => return a,
            (_, Some(-1.0)) => return self.neg(a),
            // A division costs several multiplications' latency and issue
            // slots; `1/c` rounds once (exact when c is a power of two),
            // the product once more.
            (_, Some(y)) if has_normal_reciprocal(y) => {
                let r = self.constant(1.0 / y);
                return self.mul(r, a);
            }
            _ => {}
        }
        if a == b {
            return self.constant(1.0);
        }
        match (self.negated(a), self.negated(b)) {
            (Some(na), Some(nb)) => return self.div(na, nb),
            (Some(na), None) => {
                let q = self.div(na, b);
                return self.neg(q);
            }
            (None, Some(nb)) => {
                let q = self.div(a, nb);
                return self.neg(q);
            }
            (None, None) => {}
        }
        self.op(Op::Div, &[a, b])
    }

    fn neg(&mut self, a: u32) -> u32 {
        if let Some(x) = self.value(a) {
            return self.constant(-x);
        }
        match self.node(a) {
            Node::Op(Op::Neg, [x, ..]) => return x.0,
            Node::Op(Op::Sub, [x, y, ..]) => return self.sub(y.0, x.0),
            Node::Op(Op::Mul, [k, x, ..]) if self.value(k.0).is_some() => {
                let c = self.constant(-self.value(k.0).unwrap_or(0.0));
                return self.mul(c, x.0);
            }
            _ => {}
        }
        self.op(Op::Neg, &[a])
    }

    fn unary(&mut self, op: Op, a: u32) -> u32 {
        if let Some(x) = self.value(a) {
            return self.constant(op.eval(&[x]));
        }
        let neg = self.negated(a);
        match (op, neg) {
            (Op::Sin | Op::Tanh, Some(x)) => {
                let r = self.unary(op, x);
                return self.neg(r);
            }
            (Op::Cos | Op::Abs, Some(x)) => return self.unary(op, x),
            (Op::Abs, None) if matches!(self.node(a), Node::Op(Op::Abs, _)) => return a,
            _ => {}
        }
        self.op(op, &[a])
    }

    fn binary_call(&mut self, op: Op, a: u32, b: u32) -> u32 {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(op.eval(&[x, y]));
        }
        if a == b && matches!(op, Op::Min | Op::Max) {
            return a;
        }
        self.op(op, &[a, b])
    }

    fn select_ge(&mut self, a: u32, b: u32, then: u32, otherwise: u32) -> u32 {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return if x >= y { then } else { otherwise };
        }
        if then == otherwise || a == b {
            return then;
        }
        self.op(Op::SelectGe, &[a, b, then, otherwise])
    }
}

/// `c` and `1/c` are both normal numbers and `1/c` survives snapping (so
/// `x/c → (1/c)·x` neither overflows, nor loses precision to a subnormal
/// reciprocal, nor becomes `0·x` for `|c| > 1e15`).
fn has_normal_reciprocal(c: f64) -> bool {
    let r = 1.0 / c;
    c.is_normal() && r.is_normal() && snap(r) == r
}

/// A tracing session: while it lives, [`Expr`] operations on this thread
/// record into its graph. [`Trace::finish`] ends it and returns the
/// optimized [`Graph`]; dropping it without finishing discards the graph.
///
/// One trace at a time per thread.
pub struct Trace {
    session: u32,
}

impl Trace {
    /// Starts a trace with CSE on.
    ///
    /// # Panics
    /// When another trace is active on this thread.
    #[allow(clippy::new_without_default)]
    pub fn new() -> Trace {
        Trace::with_options(TraceOptions::default())
    }

    /// Starts a trace with the given options.
    ///
    /// # Panics
    /// When another trace is active on this thread.
    pub fn with_options(options: TraceOptions) -> Trace {
        let session = SESSIONS.with(|s| {
            let n = s.get().wrapping_add(1);
            s.set(n);
            n
        });
        ARENA.with(|cell| {
            let mut guard = cell.borrow_mut();
            assert!(
                guard.is_none(),
                "a hydrac_codegen::Trace is already active on this thread"
            );
            *guard = Some(Arena {
                session,
                options,
                nodes: Vec::new(),
                index: HashMap::new(),
                args: Vec::new(),
                traced: OpCounts::default(),
                snapped: 0,
                stages: Vec::new(),
            });
        });
        Trace { session }
    }

    /// Declares the next input argument, an array named `name`, and returns
    /// its elements. Its elements are emitted as `{name}0`, `{name}1`, ...
    ///
    /// # Panics
    /// When `name` is not a lowercase identifier (`[a-z][a-z0-9_]*`), ends in
    /// a digit (so `{name}{i}` names one element only), is `t` (the emitter's
    /// temporaries are `t0`, `t1`, ...), or is already taken.
    pub fn input<const N: usize>(&self, name: &str) -> [Expr; N] {
        let mut chars = name.chars();
        assert!(
            chars.next().is_some_and(|c| c.is_ascii_lowercase())
                && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                && !name.ends_with(|c: char| c.is_ascii_digit())
                && name != "t",
            "input name `{name}` must match [a-z][a-z0-9_]*, not end in a digit and not be `t`"
        );
        let session = self.session;
        with_arena(Some(session), |a| {
            assert!(
                a.args.iter().all(|x| x.name != name),
                "input `{name}` declared twice"
            );
            let arg = u32::try_from(a.args.len()).expect("too many arguments");
            a.args.push(Arg {
                name: name.to_string(),
                len: N,
                place: None,
            });
            core::array::from_fn(|i| Expr {
                id: a.input(arg, i as u32),
                session,
            })
        })
    }

    /// Declares one number read from the Rust place expression `place` of a
    /// structured argument (e.g. `state.z1[0]`, `m.q[2]`): the emitter reads
    /// it there instead of destructuring an array argument.
    ///
    /// # Panics
    /// When the same place is declared twice.
    pub fn place(&self, place: &str) -> Expr {
        let session = self.session;
        with_arena(Some(session), |a| {
            assert!(
                a.args.iter().all(|x| x.name != place),
                "place `{place}` declared twice"
            );
            let arg = u32::try_from(a.args.len()).expect("too many arguments");
            a.args.push(Arg {
                name: place.to_string(),
                len: 1,
                place: Some(place.to_string()),
            });
            Expr {
                id: a.input(arg, 0),
                session,
            }
        })
    }

    /// Ends the trace: keeps the nodes reachable from `outputs` (dead-code
    /// elimination), renumbered densely in topological order.
    pub fn finish(self, outputs: &[Expr]) -> Graph {
        let arena = ARENA
            .with(|cell| cell.borrow_mut().take())
            .expect("the trace's arena is present while it lives");
        drop(self);
        for o in outputs {
            assert_eq!(o.session, arena.session, "output Expr from another Trace");
        }
        let ids: Vec<NodeId> = outputs.iter().map(|o| NodeId(o.id)).collect();
        let (nodes, outputs, stages) = live_subgraph(&arena.nodes, &ids, &arena.stages);
        let graph = Graph {
            args: arena.args,
            nodes,
            outputs,
            traced: arena.traced,
            snapped: arena.snapped,
            stages,
        };
        // A trace without CSE shows what sharing saves; the pass shares.
        if arena.options.cse {
            share_reciprocals(share_shifted_trig(graph))
        } else {
            graph
        }
    }
}

impl Drop for Trace {
    fn drop(&mut self) {
        ARENA.with(|cell| {
            if let Ok(mut guard) = cell.try_borrow_mut() {
                *guard = None;
            }
        });
    }
}

impl Expr {
    /// A constant (snapped, see the module documentation).
    pub fn constant(c: f64) -> Expr {
        with_arena(None, |a| Expr {
            id: a.constant(c),
            session: a.session,
        })
    }

    /// The constant value of this node, if it is one.
    pub fn as_constant(self) -> Option<f64> {
        with_arena(Some(self.session), |a| a.value(self.id))
    }

    /// The node's index in the (unfinished) graph.
    pub fn id(self) -> NodeId {
        NodeId(self.id)
    }

    fn apply(self, f: impl FnOnce(&mut Arena) -> u32) -> Expr {
        with_arena(Some(self.session), |a| Expr {
            id: f(a),
            session: self.session,
        })
    }

    fn op1(self, op: Op) -> Expr {
        self.apply(|a| {
            a.traced.count(op);
            match op {
                Op::Neg => a.neg(self.id),
                _ => a.unary(op, self.id),
            }
        })
    }

    fn op2(self, op: Op, o: Expr) -> Expr {
        assert_eq!(
            self.session, o.session,
            "hydrac_codegen::Expr from an earlier Trace used in another"
        );
        self.apply(|a| {
            a.traced.count(op);
            match op {
                Op::Add => a.add(self.id, o.id),
                Op::Sub => a.sub(self.id, o.id),
                Op::Mul => a.mul(self.id, o.id),
                Op::Div => a.div(self.id, o.id),
                _ => a.binary_call(op, self.id, o.id),
            }
        })
    }
}

macro_rules! binary_ops {
    ($($tr:ident $m:ident $atr:ident $am:ident $op:expr;)*) => {$(
        impl $tr for Expr {
            type Output = Expr;
            #[inline]
            fn $m(self, o: Expr) -> Expr {
                self.op2($op, o)
            }
        }
        impl $atr for Expr {
            #[inline]
            fn $am(&mut self, o: Expr) {
                *self = self.op2($op, o);
            }
        }
    )*};
}

binary_ops! {
    Add add AddAssign add_assign Op::Add;
    Sub sub SubAssign sub_assign Op::Sub;
    Mul mul MulAssign mul_assign Op::Mul;
    Div div DivAssign div_assign Op::Div;
}

impl Neg for Expr {
    type Output = Expr;
    #[inline]
    fn neg(self) -> Expr {
        self.op1(Op::Neg)
    }
}

impl Scalar for Expr {
    fn from_f64(v: f64) -> Self {
        Expr::constant(v)
    }
    fn begin_stage(label: &'static str, joint: Option<usize>) {
        with_arena(None, |a| {
            let first = a.nodes.len() as u32;
            a.stages.push(Stage {
                first,
                label,
                joint,
            });
        });
    }
    fn sqrt(self) -> Self {
        self.op1(Op::Sqrt)
    }
    fn sin(self) -> Self {
        self.op1(Op::Sin)
    }
    fn cos(self) -> Self {
        self.op1(Op::Cos)
    }
    fn exp(self) -> Self {
        self.op1(Op::Exp)
    }
    fn tanh(self) -> Self {
        self.op1(Op::Tanh)
    }
    fn abs(self) -> Self {
        self.op1(Op::Abs)
    }
    fn min(self, o: Self) -> Self {
        self.op2(Op::Min, o)
    }
    fn max(self, o: Self) -> Self {
        self.op2(Op::Max, o)
    }
    /// Lowered to a multiplication and an addition, rounded twice like the
    /// `f64` engine's `mul_add`.
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    fn select_ge(a: Self, b: Self, then: Self, otherwise: Self) -> Self {
        for x in [b, then, otherwise] {
            assert_eq!(
                a.session, x.session,
                "hydrac_codegen::Expr from an earlier Trace used in another"
            );
        }
        a.apply(|ar| {
            ar.traced.count(Op::SelectGe);
            ar.select_ge(a.id, b.id, then.id, otherwise.id)
        })
    }
    fn atan2(self, x: Self) -> Self {
        self.op2(Op::Atan2, x)
    }
}
