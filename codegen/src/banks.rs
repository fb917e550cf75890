//! Filter banks: the second-order filters a traced step updates by the
//! dozen with one set of coefficients (the regressor filters and the
//! measurement lags of the adaptation), found in the graph and emitted as
//! one call of hydrac-core's loop
//! [`ramp_step_bank`](hydrac_core::arc::filter::ramp_step_bank) instead of
//! unrolled updates.
//!
//! Why: a straight-line step runs at the speed its machine code is fetched
//! (docs/compiler.md, "The step at scale"), and an unrolled update is ~15
//! operations on values that live in memory anyway — the previous state is
//! read from `state`, the new one stored to `out`. The loop reads and
//! writes those places directly, so nothing is marshalled.
//!
//! A filter element is recognized by the exact shape
//! [`ramp_step`](hydrac_core::arc::filter::ramp_step) traces to — its new
//! value and rate are `((k₀·x + k₁·ẋ) + k₂·u₋) + k₃·(u − u₋)` of the
//! previous state's places (`state.F[i][c].value`, `.rate`, `.input`) and
//! of the node stored as its new input (`out.state.F[i][c].input`) — so the
//! loop computes bit for bit what the unrolled code computed. Anything
//! that folded differently stays unrolled.

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::quote;

use crate::emit::float_literal;
use crate::graph::{Graph, Node, NodeId, Op};

/// One call of the bank loop: a whole filter array, or one row of it.
#[derive(Clone, Debug)]
pub struct FilterBank {
    /// The coefficients, in `ramp_coefficients` order.
    pub coefficients: [f64; 8],
    /// The previous state's place (`state.filter_mech` or
    /// `state.filter_mech[2]`).
    prev: String,
    /// The next state's place (`out.state.filter_mech`, ...).
    next: String,
    /// Whether the places are 2-D arrays passed flattened.
    flattened: bool,
    /// The nodes the loop computes — each element's new value and rate —
    /// with the place the loop stores each to.
    pub roots: Vec<(NodeId, String)>,
    /// The nodes the loop reads: each element's new input (already stored).
    pub inputs: Vec<NodeId>,
}

impl FilterBank {
    /// The call statement.
    pub fn call(&self) -> TokenStream {
        let k = self.coefficients.iter().map(|&c| float_literal(c));
        let prev: TokenStream = self.prev.parse().expect("a place is a valid expression");
        let next: TokenStream = self.next.parse().expect("a place is a valid expression");
        let (prev, next) = if self.flattened {
            (
                quote!(#prev.as_flattened()),
                quote!(#next.as_flattened_mut()),
            )
        } else {
            (quote!(&#prev), quote!(&mut #next))
        };
        quote!(hydrac_core::arc::filter::ramp_step_bank(&[#(#k),*], #prev, #next);)
    }
}

/// A place split into its base and trailing constant indices:
/// `out.state.lag[3][1]` → (`out.state.lag`, [3, 1]).
fn split_indices(place: &str) -> (&str, Vec<usize>) {
    let mut base = place;
    let mut indices = Vec::new();
    while let Some(rest) = base.strip_suffix(']') {
        let Some(open) = rest.rfind('[') else { break };
        let Ok(i) = rest[open + 1..].parse::<usize>() else {
            break;
        };
        indices.push(i);
        base = &rest[..open];
    }
    indices.reverse();
    (base, indices)
}

fn join(base: &str, indices: &[usize]) -> String {
    let mut s = base.to_string();
    for i in indices {
        s.push_str(&format!("[{i}]"));
    }
    s
}

/// The filter elements of one place prefix, matched.
struct Element {
    coefficients: [f64; 8],
    value: NodeId,
    rate: NodeId,
    input: NodeId,
}

struct Matcher<'g> {
    graph: &'g Graph,
}

impl Matcher<'_> {
    fn op(&self, id: NodeId) -> Option<(Op, [NodeId; 4])> {
        match self.graph.nodes[id.index()] {
            Node::Op(op, a) => Some((op, a)),
            _ => None,
        }
    }

    /// `k·x` (either operand order) → `k`.
    fn scaled(&self, id: NodeId, x: NodeId) -> Option<f64> {
        let (Op::Mul, [a, b, ..]) = self.op(id)? else {
            return None;
        };
        let c = |n: NodeId| self.graph.nodes[n.index()].constant();
        match (c(a), c(b)) {
            (Some(k), _) if b == x => Some(k),
            (_, Some(k)) if a == x => Some(k),
            _ => None,
        }
    }

    /// The operand pairs of an addition, both orders.
    fn sums(&self, id: NodeId) -> Vec<(NodeId, NodeId)> {
        match self.op(id) {
            Some((Op::Add, [a, b, ..])) => vec![(a, b), (b, a)],
            _ => Vec::new(),
        }
    }

    /// `((k₀·x + k₁·ẋ) + k₂·u₋) + k₃·d` → `[k₀, k₁, k₂, k₃]`.
    fn update(
        &self,
        id: NodeId,
        x: NodeId,
        xd: NodeId,
        prev_u: NodeId,
        du: NodeId,
    ) -> Option<[f64; 4]> {
        for (a3, m3) in self.sums(id) {
            let Some(k3) = self.scaled(m3, du) else {
                continue;
            };
            for (a2, m2) in self.sums(a3) {
                let Some(k2) = self.scaled(m2, prev_u) else {
                    continue;
                };
                for (m0, m1) in self.sums(a2) {
                    if let (Some(k0), Some(k1)) = (self.scaled(m0, x), self.scaled(m1, xd)) {
                        return Some([k0, k1, k2, k3]);
                    }
                }
            }
        }
        None
    }
}

/// An array element's indices and its matched update (`None`: not a filter
/// update of the banked form).
type IndexedElement = (Vec<usize>, Option<Element>);

/// The filter banks of `graph` whose outputs go to `places` (one per
/// output, without spaces, e.g. `out.state.filter_mech[0][1].value`);
/// `prev_of` names the previous state's place of an output array
/// (`out.state.filter_mech` → `state.filter_mech`), `None` where there is
/// none. A bank is a whole array when every element of it matched with the
/// same coefficients and its inputs all come before any use of its
/// outputs, else each such row of a 2-D array.
pub fn find_filter_banks(
    graph: &Graph,
    places: &[String],
    prev_of: &dyn Fn(&str) -> Option<String>,
) -> Vec<FilterBank> {
    let mut output_at: HashMap<&str, NodeId> = HashMap::new();
    for (p, &o) in places.iter().zip(&graph.outputs) {
        output_at.insert(p.as_str(), o);
    }
    let mut input_at: HashMap<&str, NodeId> = HashMap::new();
    for (i, n) in graph.nodes.iter().enumerate() {
        if let Node::Input { arg, .. } = *n
            && let Some(p) = &graph.args[arg as usize].place
        {
            input_at.insert(p.as_str(), NodeId(i as u32));
        }
    }
    // Each `a − b` by its operands (hash-consing keeps one node per pair).
    let mut difference: HashMap<(NodeId, NodeId), NodeId> = HashMap::new();
    for (i, n) in graph.nodes.iter().enumerate() {
        if let Node::Op(Op::Sub, [a, b, ..]) = *n {
            difference.entry((a, b)).or_insert(NodeId(i as u32));
        }
    }
    let matcher = Matcher { graph };
    // Per array base: its elements by index, matched or not.
    let mut arrays: Vec<(String, Vec<IndexedElement>)> = Vec::new();
    for p in places {
        let Some(element) = p.strip_suffix(".value") else {
            continue;
        };
        let (base, indices) = split_indices(element);
        if indices.is_empty() || indices.len() > 2 {
            continue;
        }
        let Some(prev) = prev_of(element) else {
            continue;
        };
        let at = |s: &str| output_at.get(s).copied();
        let inp = |s: &str| input_at.get(s).copied();
        let matched = (|| {
            let (value, rate, input) = (
                at(&format!("{element}.value"))?,
                at(&format!("{element}.rate"))?,
                at(&format!("{element}.input"))?,
            );
            let (x, xd, prev_u) = (
                inp(&format!("{prev}.value"))?,
                inp(&format!("{prev}.rate"))?,
                inp(&format!("{prev}.input"))?,
            );
            // The shared `u − u₋`.
            let du = *difference.get(&(input, prev_u))?;
            let kv = matcher.update(value, x, xd, prev_u, du)?;
            let kr = matcher.update(rate, x, xd, prev_u, du)?;
            Some(Element {
                coefficients: [kv[0], kv[1], kv[2], kv[3], kr[0], kr[1], kr[2], kr[3]],
                value,
                rate,
                input,
            })
        })();
        match arrays.iter_mut().find(|(b, _)| b == base) {
            Some((_, v)) => v.push((indices, matched)),
            None => arrays.push((base.to_string(), vec![(indices, matched)])),
        }
    }
    let mut banks = Vec::new();
    for (base, elements) in &arrays {
        let Some(prev_base) = prev_of(base) else {
            continue;
        };
        let whole = bank_of(graph, base, &prev_base, elements, None);
        if let Some(b) = whole {
            banks.push(b);
            continue;
        }
        if elements[0].0.len() != 2 {
            continue;
        }
        let rows = elements.iter().map(|(ix, _)| ix[0]).max().unwrap_or(0) + 1;
        for row in 0..rows {
            let of_row: Vec<_> = elements.iter().filter(|(ix, _)| ix[0] == row).collect();
            if let Some(b) = bank_of(graph, base, &prev_base, &of_row, Some(row)) {
                banks.push(b);
            }
        }
    }
    banks
}

/// The last operation among `inputs` (by node index), after whose `let`
/// and stores a bank reading them can be called; `None` when every input
/// is a constant or an argument (stored before the first `let`).
pub(crate) fn ready_after(graph: &Graph, inputs: &[NodeId]) -> Option<usize> {
    inputs
        .iter()
        .map(|i| i.index())
        .filter(|&i| matches!(graph.nodes[i], Node::Op(..)))
        .max()
}

/// The index of the first node using `of`, if any.
fn first_use(graph: &Graph, of: NodeId) -> Option<usize> {
    graph
        .nodes
        .iter()
        .enumerate()
        .skip(of.index() + 1)
        .find(|(_, n)| n.operands().contains(&of))
        .map(|(i, _)| i)
}

fn bank_of<E: core::borrow::Borrow<IndexedElement>>(
    graph: &Graph,
    base: &str,
    prev_base: &str,
    elements: &[E],
    row: Option<usize>,
) -> Option<FilterBank> {
    let first = elements.first()?.borrow().1.as_ref()?;
    let coefficients = first.coefficients;
    let mut roots = Vec::new();
    let mut inputs = Vec::new();
    for e in elements {
        let (ix, m) = e.borrow();
        let m = m.as_ref()?;
        if m.coefficients.map(f64::to_bits) != coefficients.map(f64::to_bits) {
            return None;
        }
        let place = join(base, ix);
        roots.push((m.value, format!("{place}.value")));
        roots.push((m.rate, format!("{place}.rate")));
        inputs.push(m.input);
    }
    // A filter fed by another of the same bank (a cascade) needs that
    // one's new value before the call: not a bank. (An input that merely
    // depends on an output is caught below: that use comes before it.)
    if inputs.iter().any(|i| roots.iter().any(|(r, _)| r == i)) {
        return None;
    }
    // Every input is computed before any output is used.
    let ready = ready_after(graph, &inputs).unwrap_or(0);
    let used = roots
        .iter()
        .filter_map(|&(r, _)| first_use(graph, r))
        .min()
        .unwrap_or(usize::MAX);
    if used <= ready {
        return None;
    }
    let (prev, next, flattened) = match row {
        None => (
            prev_base.to_string(),
            base.to_string(),
            elements[0].borrow().0.len() == 2,
        ),
        Some(r) => (format!("{prev_base}[{r}]"), format!("{base}[{r}]"), false),
    };
    Some(FilterBank {
        coefficients,
        prev,
        next,
        flattened,
        roots,
        inputs,
    })
}
