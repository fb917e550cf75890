//! The Rust emitter: a traced [`Graph`] becomes one straight-line function of
//! `let` temporaries over `f64`, with libm for the transcendental calls and
//! no operation that can panic (arguments are destructured, never indexed).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::banks::{FilterBank, ready_after};
use crate::graph::{Graph, Node, NodeId, Op, Stage};
use crate::model_fns::{OutputShape, TracedFunction};

/// The tokens of a constant: a float literal that reads back to exactly the
/// same `f64` (shortest round-trip form), `f64::INFINITY`/`NAN` otherwise.
pub fn float_literal(v: f64) -> TokenStream {
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let text = format!("{:?}", libm::fabs(v));
    let lit = syn::LitFloat::new(&text, Span::call_site());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// Names of a graph's values: inputs `{arg}{i}`, operations `t{k}` numbered in
/// emission order, constants inline.
struct Names<'g> {
    graph: &'g Graph,
    temp: Vec<Option<usize>>,
    /// Nodes read back from a place a bank call stored them to.
    read_from: std::collections::HashMap<NodeId, TokenStream>,
}

impl<'g> Names<'g> {
    fn new(graph: &'g Graph) -> Self {
        let mut k = 0;
        let temp = graph
            .nodes
            .iter()
            .map(|n| match n {
                Node::Op(..) => {
                    k += 1;
                    Some(k - 1)
                }
                _ => None,
            })
            .collect();
        Names {
            graph,
            temp,
            read_from: std::collections::HashMap::new(),
        }
    }

    fn input(&self, arg: u32, index: u32) -> Ident {
        format_ident!("{}{}", self.graph.args[arg as usize].name, index)
    }

    fn atom(&self, id: NodeId) -> TokenStream {
        if let Some(place) = self.read_from.get(&id) {
            return place.clone();
        }
        match self.graph.nodes[id.index()] {
            Node::Const(bits) => float_literal(f64::from_bits(bits)),
            Node::Input { arg, index } => match &self.graph.args[arg as usize].place {
                Some(place) => place
                    .parse::<TokenStream>()
                    .expect("a place is a valid Rust expression"),
                None => {
                    let i = self.input(arg, index);
                    quote!(#i)
                }
            },
            Node::Op(..) => {
                let t = format_ident!("t{}", self.temp[id.index()].unwrap_or(0));
                quote!(#t)
            }
        }
    }
}

fn operation(names: &Names<'_>, op: Op, args: &[NodeId]) -> TokenStream {
    let a: Vec<TokenStream> = args.iter().map(|&x| names.atom(x)).collect();
    match op {
        Op::Add => {
            let (x, y) = (&a[0], &a[1]);
            quote!(#x + #y)
        }
        Op::Sub => {
            let (x, y) = (&a[0], &a[1]);
            quote!(#x - #y)
        }
        Op::Mul => {
            let (x, y) = (&a[0], &a[1]);
            quote!(#x * #y)
        }
        Op::Div => {
            let (x, y) = (&a[0], &a[1]);
            quote!(#x / #y)
        }
        Op::Neg => {
            let x = &a[0];
            quote!(-#x)
        }
        // core's own (inlined, one instruction each; IEEE maxNum/minNum
        // like libm's), the same calls hydrac-core's `f64` engine makes.
        Op::Abs => {
            let x = &a[0];
            quote!(f64::abs(#x))
        }
        Op::Min => {
            let (x, y) = (&a[0], &a[1]);
            quote!(f64::min(#x, #y))
        }
        Op::Max => {
            let (x, y) = (&a[0], &a[1]);
            quote!(f64::max(#x, #y))
        }
        Op::SelectGe => {
            let (x, y, t, e) = (&a[0], &a[1], &a[2], &a[3]);
            quote!(if #x >= #y { #t } else { #e })
        }
        _ => {
            let f = format_ident!(
                "{}",
                match op {
                    Op::Sqrt => "sqrt",
                    Op::Sin => "sin",
                    Op::Cos => "cos",
                    Op::Exp => "exp",
                    Op::Tanh => "tanh",
                    Op::Abs => "fabs",
                    Op::Min => "fmin",
                    Op::Max => "fmax",
                    _ => "atan2",
                }
            );
            quote!(libm::#f(#(#a),*))
        }
    }
}

/// The body statements of `graph`: destructuring of the arguments, one `let`
/// per operation, and the result expression.
pub fn body(graph: &Graph, output: OutputShape) -> TokenStream {
    body_with(graph, |outs| match output {
        OutputShape::Vector(_) => quote!([#(#outs),*]),
        OutputShape::Matrix(n) => {
            let rows = outs.chunks(n.max(1)).map(|r| quote!([#(#r),*]));
            quote!([#(#rows),*])
        }
    })
}

/// The destructuring of the array arguments `graph` reads (`let [q0, _, q2] = *q;`).
fn destructure(graph: &Graph, names: &Names<'_>) -> TokenStream {
    let mut used = graph
        .args
        .iter()
        .map(|a| vec![false; a.len])
        .collect::<Vec<_>>();
    for n in &graph.nodes {
        if let Node::Input { arg, index } = *n {
            used[arg as usize][index as usize] = true;
        }
    }
    let lets = graph
        .args
        .iter()
        .zip(&used)
        .enumerate()
        .filter(|(_, (arg, _))| arg.place.is_none())
        .map(|(k, (arg, u))| {
            let name = format_ident!("{}", arg.name);
            let pats = u.iter().enumerate().map(|(i, &used)| {
                if used {
                    let id = names.input(k as u32, i as u32);
                    quote!(#id)
                } else {
                    quote!(_)
                }
            });
            quote!(let [#(#pats),*] = *#name;)
        });
    quote!(#(#lets)*)
}

/// One `let` per operation, in graph order, each followed by the stores of
/// its value listed in `stores` (by node). `sin a` and `cos a` of the same
/// `a` are one `libm::sincos` call (bit-identical to the two calls, which
/// share its argument reduction), at the first of the two.
fn lets(
    graph: &Graph,
    names: &Names<'_>,
    stores: &[Vec<&TokenStream>],
    markers: StageMarkers,
    calls: &Calls,
) -> Vec<TokenStream> {
    let marker_at = stage_marker_nodes(graph, markers);
    let mut cos_of = std::collections::HashMap::new();
    for (i, n) in graph.nodes.iter().enumerate() {
        if let Node::Op(Op::Cos, [a, ..]) = *n {
            cos_of.insert(a, NodeId(i as u32));
        }
    }
    // sin node → cos node of the same argument.
    let mut pair = vec![None; graph.nodes.len()];
    for (i, n) in graph.nodes.iter().enumerate() {
        if let Node::Op(Op::Sin, [a, ..]) = *n
            && let Some(&c) = cos_of.get(&a)
        {
            pair[i] = Some(c);
            pair[c.index()] = Some(NodeId(i as u32));
        }
    }
    let mut done = vec![false; graph.nodes.len()];
    let mut out = Vec::new();
    // The calls that need no operation run with the first statement, after
    // its stage mark (the stage they belong to).
    let mut at_start = Some(calls.at_start.iter().cloned());
    let mut marker = None;
    for (i, n) in graph.nodes.iter().enumerate() {
        marker = marker_at[i].or(marker);
        let after: Vec<TokenStream> = calls.after.get(&i).into_iter().flatten().cloned().collect();
        let emitted = matches!(n, Node::Op(..)) && !calls.skip[i];
        if emitted || !after.is_empty() {
            if let Some(k) = marker.take() {
                let k = Literal::usize_unsuffixed(k);
                let marker = format_ident!("{STAGE_MACRO}");
                out.push(quote!(#marker!(#k);));
            }
            out.extend(at_start.take().into_iter().flatten());
        }
        let Node::Op(op, _) = n else {
            out.extend(after);
            continue;
        };
        if calls.skip[i] {
            out.extend(after);
            continue;
        }
        let t = names.atom(NodeId(i as u32));
        match pair[i] {
            Some(other) if !done[i] => {
                let (s, c) = if *op == Op::Sin {
                    (t.clone(), names.atom(other))
                } else {
                    (names.atom(other), t.clone())
                };
                let a = names.atom(n.operands()[0]);
                out.push(quote!(let (#s, #c) = libm::sincos(#a);));
                done[other.index()] = true;
            }
            Some(_) => {}
            None => {
                let e = operation(names, *op, n.operands());
                out.push(quote!(let #t = #e;));
            }
        }
        done[i] = true;
        out.extend(
            stores
                .get(i)
                .into_iter()
                .flatten()
                .map(|p| quote!(#p = #t;)),
        );
        out.extend(after);
    }
    out.extend(at_start.into_iter().flatten());
    out
}

/// Bank calls placed among the `let`s (see [`crate::banks`]).
struct Calls {
    /// Statements with the first one emitted (banks whose inputs are all
    /// constants or arguments, stored before any `let`), and their copies.
    at_start: Vec<TokenStream>,
    /// Statements after node `i`'s `let` and stores.
    after: std::collections::HashMap<usize, Vec<TokenStream>>,
    /// Operations not emitted: computed by a call, or only used by those.
    skip: Vec<bool>,
}

impl Calls {
    fn none(graph: &Graph) -> Calls {
        Calls {
            at_start: Vec::new(),
            after: std::collections::HashMap::new(),
            skip: vec![false; graph.nodes.len()],
        }
    }
}

/// Whether emitted code marks where each traced stage begins.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageMarkers {
    /// A `// Stage …` comment at the first statement of each stage: for a
    /// file (tokens carry no comments, so the emitter writes a placeholder
    /// statement, `hydrac_stage_marker!(k);` for stage `k`, that
    /// [`stage_comments`] turns into the comment after formatting).
    Comments,
    /// None: for tokens handed to the compiler directly (the macro).
    Omit,
}

/// The placeholder macro of a stage marker (never compiled: replaced by
/// [`stage_comments`]).
const STAGE_MACRO: &str = "hydrac_stage_marker";

/// The comment of each of `graph`'s stages, in order (what
/// [`stage_comments`] writes for marker `k`).
pub fn stage_texts(graph: &Graph) -> Vec<String> {
    graph.stages.iter().map(stage_comment).collect()
}

/// `Stage 7 [joint 2]: …` for the label `7: …` of joint 2's stage.
fn stage_comment(s: &Stage) -> String {
    match (s.joint, s.label.split_once(": ")) {
        (Some(j), Some((number, what))) => format!("Stage {number} [joint {j}]: {what}"),
        (Some(j), None) => format!("Stage {} [joint {j}]", s.label),
        (None, _) => format!("Stage {}", s.label),
    }
}

/// For each node, the stage whose marker goes before its statement: the
/// first operation at or after the stage's start and before the next
/// stage's (a stage whose operations all folded away or were shared with
/// earlier ones gets none).
fn stage_marker_nodes(graph: &Graph, markers: StageMarkers) -> Vec<Option<usize>> {
    let mut at = vec![None; graph.nodes.len()];
    if markers == StageMarkers::Omit {
        return at;
    }
    let stages = &graph.stages;
    for (k, s) in stages.iter().enumerate() {
        let end = stages
            .get(k + 1)
            .map_or(graph.nodes.len(), |n| n.first as usize);
        let first_op = (s.first as usize..end.min(graph.nodes.len()))
            .find(|&i| matches!(graph.nodes[i], Node::Op(..)));
        if let Some(i) = first_op {
            at[i] = Some(k);
        }
    }
    at
}

/// Formatted code with every stage-marker placeholder line
/// (`hydrac_stage_marker!(k);`) replaced by the comment `// texts[k]` at
/// the same indentation (see [`stage_texts`]).
pub fn stage_comments(code: &str, texts: &[String]) -> String {
    let open = format!("{STAGE_MACRO}!(");
    let mut out = String::with_capacity(code.len());
    for line in code.lines() {
        let body = line.trim_start();
        let text = body
            .strip_prefix(open.as_str())
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|k| k.parse::<usize>().ok())
            .and_then(|k| texts.get(k));
        match text {
            Some(text) => {
                out.push_str(&line[..line.len() - body.len()]);
                out.push_str("// ");
                out.push_str(text);
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

/// The body statements of `graph` with the result expression built by
/// `result` from the outputs' tokens (in `graph.outputs` order).
pub fn body_with(graph: &Graph, result: impl FnOnce(&[TokenStream]) -> TokenStream) -> TokenStream {
    let names = Names::new(graph);
    let destructure = destructure(graph, &names);
    let lets = lets(graph, &names, &[], StageMarkers::Omit, &Calls::none(graph));
    let outs: Vec<TokenStream> = graph.outputs.iter().map(|&o| names.atom(o)).collect();
    let result = result(&outs);
    quote! {
        #destructure
        #(#lets)*
        #result
    }
}

/// The body statements of `graph` storing output `k` into the place
/// `places[k]` (`out.0.z1[0]`) as soon as its value is computed, instead of
/// building one result at the end: a value then lives from its `let` to its
/// store, not to the end of a function thousands of statements long, which
/// spares the register allocator hundreds of spills. Panics unless there is
/// one place per output (a bug of the caller, not of user input).
pub fn body_into(graph: &Graph, places: &[TokenStream], markers: StageMarkers) -> TokenStream {
    body_into_with(graph, places, markers, &[])
}

/// [`body_into`] with the filter banks `banks` ([`crate::banks`]) updated
/// by one loop call each instead of unrolled: a bank's outputs are read
/// back from the places the loop stores them to, and operations only they
/// used are not emitted.
pub fn body_into_with(
    graph: &Graph,
    places: &[TokenStream],
    markers: StageMarkers,
    banks: &[FilterBank],
) -> TokenStream {
    let mut names = Names::new(graph);
    let destructure = destructure(graph, &names);
    assert_eq!(graph.outputs.len(), places.len(), "one place per output");
    let texts: Vec<String> = places.iter().map(place_text).collect();
    // Outputs a bank stores, by node and place.
    let mut banked: std::collections::HashSet<(NodeId, &str)> = std::collections::HashSet::new();
    let mut calls = Calls::none(graph);
    let mut is_root = vec![false; graph.nodes.len()];
    // Per banked node: where its bank is called (`None`: at the start).
    let mut call_slot: std::collections::HashMap<NodeId, Option<usize>> =
        std::collections::HashMap::new();
    for b in banks {
        let slot = ready_after(graph, &b.inputs);
        for (r, place) in &b.roots {
            banked.insert((*r, place.as_str()));
            is_root[r.index()] = true;
            call_slot.insert(*r, slot);
            let tokens: TokenStream = place.parse().expect("a place is a valid expression");
            names.read_from.insert(*r, tokens);
        }
        match slot {
            Some(i) => calls.after.entry(i).or_default().push(b.call()),
            None => calls.at_start.push(b.call()),
        }
    }
    let mut stores: Vec<Vec<&TokenStream>> = vec![Vec::new(); graph.nodes.len()];
    let mut live = vec![false; graph.nodes.len()];
    for ((&o, place), text) in graph.outputs.iter().zip(places).zip(&texts) {
        if banked.contains(&(o, text.as_str())) {
            continue;
        }
        live[o.index()] = true;
        if is_root[o.index()] {
            // Another place of a banked value: copied after the call.
            let from = names.atom(o);
            // Behind the call, which was pushed to the same slot first.
            let copy = quote!(#place = #from;);
            match call_slot[&o] {
                Some(i) => calls.after.entry(i).or_default().push(copy),
                None => calls.at_start.push(copy),
            }
        } else {
            stores[o.index()].push(place);
        }
    }
    for b in banks {
        for i in &b.inputs {
            live[i.index()] = true;
        }
    }
    for i in (0..graph.nodes.len()).rev() {
        if live[i] && !is_root[i] {
            for a in graph.nodes[i].operands() {
                live[a.index()] = true;
            }
        }
    }
    for (i, skip) in calls.skip.iter_mut().enumerate() {
        *skip = is_root[i] || !live[i];
    }
    // Outputs that are constants or inputs first: they need no computation.
    let leaves = graph
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| !matches!(n, Node::Op(..)));
    let leaf_stores: Vec<TokenStream> = leaves
        .flat_map(|(i, _)| {
            let v = names.atom(NodeId(i as u32));
            stores[i].iter().map(move |p| quote!(#p = #v;))
        })
        .collect();
    let lets = lets(graph, &names, &stores, markers, &calls);
    quote! {
        #destructure
        #(#leaf_stores)*
        #(#lets)*
    }
}

/// A place's tokens as text without spaces (`out.state.z1[0]`).
pub(crate) fn place_text(place: &TokenStream) -> String {
    place
        .to_string()
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect()
}

/// The whole `pub fn` of a traced model function for spec `spec`, with its
/// doc comment.
pub fn function_item(f: &TracedFunction, spec: &str) -> TokenStream {
    let name = format_ident!("{}", f.function.name());
    let n = Literal::usize_unsuffixed(match f.output {
        OutputShape::Vector(n) | OutputShape::Matrix(n) => n,
    });
    let params = f.graph.args.iter().map(|a| {
        let id = format_ident!("{}", a.name);
        let len = Literal::usize_unsuffixed(a.len);
        quote!(#id: &[f64; #len])
    });
    let ret = match f.output {
        OutputShape::Vector(_) => quote!([f64; #n]),
        OutputShape::Matrix(_) => quote!([[f64; #n]; #n]),
    };
    let counts = f.graph.counts();
    let docs = [
        f.function.summary().to_string(),
        String::new(),
        format!(
            "Spec `{spec}`; traced from `{}`. {} operations after folding, \
             CSE and DCE ({} add, {} mul, {} div, {} sqrt, {} trig, {} other); \
             {} as traced.",
            f.function.source(),
            counts.total(),
            counts.add,
            counts.mul,
            counts.div,
            counts.sqrt,
            counts.trig,
            counts.other,
            f.graph.traced.total()
        ),
    ];
    let mut lines = Vec::new();
    for d in &docs {
        if d.is_empty() {
            lines.push(String::new());
        } else {
            lines.extend(wrap(d, 96).into_iter().map(|l| format!(" {l}")));
        }
    }
    let docs = lines.iter().map(|d| quote!(#[doc = #d]));
    let body = body(&f.graph, f.output);
    quote! {
        #(#docs)*
        #[must_use]
        pub fn #name(#(#params),*) -> #ret {
            #body
        }
    }
}

/// Formats a file's tokens with prettyplease.
///
/// # Panics
/// When the tokens are not a valid Rust file (a generator bug).
pub fn format_file(tokens: TokenStream) -> String {
    let file: syn::File = syn::parse2(tokens).expect("the emitter produces a valid Rust file");
    prettyplease::unparse(&file)
}

/// Splits `text` into lines of at most `width` characters at spaces.
pub(crate) fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(core::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}
