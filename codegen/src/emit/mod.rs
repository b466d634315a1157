//! Emitters: the scheduled kernels printed as C99 or Rust through one `fmt::Write` sink.
//!
//! Both dialects share the statement printer below; they differ only in declarations, the
//! function signature and the path of the math functions. Constants print with Rust's
//! shortest round-trip form (`{:?}`), which is also a valid C double literal, and each is
//! printed once, as a named local.

pub mod c;
pub mod lanes;
pub mod rust;

use std::fmt::{self, Write};

use crate::dag::{Node, NodeId};
use crate::kernel::Kernel;

/// The command that regenerates each committed file, named in its first line.
pub fn command(target: &str, dir: &str) -> String {
    format!("cargo run -p rpsgen -- emit {target} --out {dir}")
}

/// How one dialect spells the pieces of a statement.
pub(crate) struct Syntax {
    /// Declaration of an immutable local, e.g. `const double ` or `let `.
    pub decl: &'static str,
    /// Type annotation after the name, e.g. `: f64` (empty in C).
    pub ty: &'static str,
    /// Prefix of sqrt, e.g. `` (C) or `::libm::`.
    pub math: String,
    /// The statement of one `sincos` call for one or two `[angle, sin, cos]` names.
    pub sincos: fn(&[[String; 3]]) -> String,
    /// Statement indent.
    pub indent: &'static str,
    /// Each output is stored right after the statement that computes it, instead of all at
    /// the end, so that no output value stays live (and spilled) through the rest of the
    /// kernel. Only where the output arrays may be assumed not to overlap the inputs.
    pub early_stores: bool,
}

/// Name of a node in the emitted code.
pub(crate) fn name(k: &Kernel, id: NodeId, const_names: &[Option<usize>]) -> String {
    match k.graph.node(id) {
        // Inputs are read where they are used, not copied into locals first: a load folds
        // into the arithmetic instruction's memory operand, whereas a local loaded at the
        // top stays live across the whole kernel and is spilled (measured: about 250 fewer
        // instructions per inverse evaluation with gcc -O3).
        Node::Sym(s) => {
            let (a, i) = k
                .locate_symbol(s)
                .expect("verified: every symbol has an input");
            format!("{}[{}]", k.inputs[a].name, i)
        }
        Node::Const(_) => format!(
            "k{}",
            const_names[id.index()].expect("constants are declared")
        ),
        _ => format!("t{}", id.index()),
    }
}

/// The sine and cosine of one angle, as one `sincos` binds them (a missing one unused).
pub(crate) struct Angle {
    pub angle: NodeId,
    pub sin: Option<NodeId>,
    pub cos: Option<NodeId>,
}

impl Angle {
    /// The names a call binds, the sine's and the cosine's (`name` of the node), `_t<angle>`
    /// for one that no statement reads.
    pub fn bound(&self, name: impl Fn(NodeId) -> String) -> [String; 2] {
        [self.sin, self.cos].map(|n| n.map_or_else(|| format!("_t{}", self.angle.index()), &name))
    }
}

/// How a scheduled sine or cosine is printed: both of an angle come from one `sincos` call,
/// placed where the first of the two is scheduled.
pub(crate) enum Trig {
    /// Not a sine or cosine.
    No,
    /// The first of its call: print it, for one angle or two.
    Call(Vec<Angle>),
    /// A call above already bound it.
    Bound,
}

/// The [`Trig`] of each scheduled statement, in schedule order. With `pair_inputs`, the
/// angles read straight from the inputs (the kernels' beta and gamma) go two to a call, in
/// their order of first use: one two-lane `sincos` costs little more than one (the two
/// lanes share each vector instruction), and inputs are available from the start.
pub(crate) fn trig_calls(k: &Kernel, statements: &[NodeId], pair_inputs: bool) -> Vec<Trig> {
    let find = |angle: NodeId, sin: bool| {
        statements.iter().copied().find(|&id| match k.graph.node(id) {
            Node::Sin(a) => sin && a == angle,
            Node::Cos(a) => !sin && a == angle,
            _ => false,
        })
    };
    let angle = |a: NodeId| Angle { angle: a, sin: find(a, true), cos: find(a, false) };
    let trig_of = |id: NodeId| match k.graph.node(id) {
        Node::Sin(a) | Node::Cos(a) => Some(a),
        _ => None,
    };
    let mut inputs: Vec<NodeId> = Vec::new();
    for a in statements.iter().filter_map(|&id| trig_of(id)) {
        if pair_inputs && matches!(k.graph.node(a), Node::Sym(_)) && !inputs.contains(&a) {
            inputs.push(a);
        }
    }
    let mut seen = Vec::new();
    statements
        .iter()
        .map(|&id| match trig_of(id) {
            None => Trig::No,
            Some(a) if seen.contains(&a) => Trig::Bound,
            Some(a) => {
                let group = match inputs.iter().position(|&x| x == a) {
                    Some(i) => inputs.chunks(2).nth(i / 2).expect("a chunk holds each input angle").to_vec(),
                    None => vec![a],
                };
                seen.extend(&group);
                Trig::Call(group.into_iter().map(angle).collect())
            }
        })
        .collect()
}

/// Prints loads, constants and statements, then the output stores with `store(array,
/// index, value_name)`.
pub(crate) fn write_body(
    k: &Kernel,
    syn: &Syntax,
    out: &mut dyn Write,
    store: &dyn Fn(&str, usize, &str) -> String,
) -> fmt::Result {
    let sched = k.schedule();
    let mut const_names = vec![None; k.graph.len()];
    for (n, (id, _)) in sched.constants.iter().enumerate() {
        const_names[id.index()] = Some(n);
    }
    let nm = |id: NodeId| name(k, id, &const_names);
    let (ind, decl, ty) = (syn.indent, syn.decl, syn.ty);
    // The output elements (array, index) of each node, and whether each is written yet.
    let mut outputs_of: Vec<Vec<(usize, usize)>> = vec![Vec::new(); k.graph.len()];
    for (a, o) in k.outputs.iter().enumerate() {
        for (i, &id) in o.nodes.iter().enumerate() {
            outputs_of[id.index()].push((a, i));
        }
    }
    let mut stored: Vec<Vec<bool>> = k.outputs.iter().map(|o| vec![false; o.nodes.len()]).collect();
    let write_store = |out: &mut dyn Write, a: usize, i: usize| -> fmt::Result {
        let o = &k.outputs[a];
        writeln!(out, "{ind}{} /* {} */", store(&o.name, i, &nm(o.nodes[i])), o.labels[i])
    };
    for (id, v) in &sched.constants {
        writeln!(out, "{ind}{decl}{}{ty} = {v:?};", nm(*id))?;
    }
    for (&id, trig) in sched.statements.iter().zip(trig_calls(k, &sched.statements, true)) {
        match trig {
            Trig::No => {}
            Trig::Bound => continue,
            Trig::Call(angles) => {
                let names: Vec<[String; 3]> = angles
                    .iter()
                    .map(|a| {
                        let [s, c] = a.bound(nm);
                        [nm(a.angle), s, c]
                    })
                    .collect();
                writeln!(out, "{ind}{}", (syn.sincos)(&names))?;
                continue;
            }
        }
        let m = &syn.math;
        let rhs = match k.graph.node(id) {
            Node::Add(a, b) => format!("{} + {}", nm(a), nm(b)),
            Node::Sub(a, b) => format!("{} - {}", nm(a), nm(b)),
            Node::Mul(a, b) => format!("{} * {}", nm(a), nm(b)),
            Node::Neg(a) => format!("-{}", nm(a)),
            Node::Recip(a) => format!("1.0 / {}", nm(a)),
            Node::Sqrt(a) => format!("{m}sqrt({})", nm(a)),
            Node::Powi(a, n) => {
                let x = nm(a);
                let mut e = x.clone();
                for _ in 1..n {
                    e = format!("{e} * {x}");
                }
                e
            }
            Node::Sin(_) | Node::Cos(_) => unreachable!("printed as sincos calls above"),
            Node::Const(_) | Node::Sym(_) => unreachable!("schedule holds operations only"),
        };
        writeln!(out, "{ind}{decl}{}{ty} = {rhs};", nm(id))?;
        if syn.early_stores {
            for &(a, i) in &outputs_of[id.index()] {
                write_store(out, a, i)?;
                stored[a][i] = true;
            }
        }
    }
    // The rest (or, without early stores, all): constants, inputs, sines and cosines.
    for (a, o) in k.outputs.iter().enumerate() {
        for i in 0..o.nodes.len() {
            if !stored[a][i] {
                write_store(out, a, i)?;
            }
        }
    }
    Ok(())
}

/// One line per kernel: its operation counts (for `--stats`).
pub fn stats(kernels: &[Kernel]) -> String {
    let mut s = String::new();
    for k in kernels {
        let _ = writeln!(s, "{:<8} {}", k.name, k.op_counts());
    }
    s
}
