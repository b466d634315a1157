//! Parameter hoisting: a kernel split into a `prepare` kernel, which depends on the
//! parameters only (evaluated once per parameter set), and a per-state kernel that reads what
//! `prepare` wrote instead of recomputing it for every state.
//!
//! Which values are hoisted: every operation whose operands all come from input 0 (the
//! parameters; see [`crate::emit::lanes::varying_nodes`]) and that a state-dependent operation
//! or an output uses: the frontier between the two parts. Parameters that a state-dependent
//! operation reads directly are read from `p`, as before, so the per-state kernel takes
//! `(p, pre, state inputs...)` and `pre` holds only computed values. Constants are not hoisted.
//!
//! The split changes no operation and no order of operations: the per-state kernel is the
//! original graph with the frontier nodes replaced by symbols, so `prepare` followed by the
//! per-state kernel gives the original kernel's outputs bit for bit.

use crate::dag::{Graph, Node, NodeId};
use crate::emit::lanes::varying_nodes;
use crate::kernel::{live_nodes, Input, Kernel, Output};

/// The name of the prepared array (input 1 of the per-state kernel, after `p`; the output of
/// `prepare`).
pub const PREPARED: &str = "pre";

/// A kernel split by [`split`].
#[derive(Clone, Debug)]
pub struct Split {
    /// `(p) -> pre`: the hoisted values, named `<kernel>_prepare`.
    pub prepare: Kernel,
    /// `(p, pre, inputs 1..) -> outputs`: the kernel's outputs, named `<kernel>_prepared`.
    pub state: Kernel,
}

/// Splits `k` (input 0: the parameters) into its parameter-only and per-state parts.
pub fn split(k: &Kernel) -> Split {
    let g = &k.graph;
    let live = live_nodes(g, &k.output_nodes());
    let varying = varying_nodes(k);
    // The frontier: live, parameter-only, not a constant, and an output or an operand of a
    // state-dependent node.
    let mut frontier = vec![false; g.len()];
    for o in k.output_nodes() {
        frontier[o.index()] = !varying[o.index()];
    }
    for (i, node) in g.nodes().iter().enumerate() {
        if live[i] && varying[i] {
            for c in node.children() {
                if !varying[c.index()] {
                    frontier[c.index()] = true;
                }
            }
        }
    }
    for (i, node) in g.nodes().iter().enumerate() {
        if matches!(node, Node::Const(_) | Node::Sym(_)) {
            frontier[i] = false;
        }
    }
    let hoisted: Vec<NodeId> = (0..g.len()).filter(|&i| frontier[i]).map(|i| NodeId(i as u32)).collect();

    // prepare: the original graph, pruned to the hoisted values.
    let labels: Vec<String> = hoisted.iter().map(|&h| g.display(h)).collect();
    let mut prepare = Kernel {
        name: format!("{}_prepare", k.name),
        doc: format!(
            "The parameter-only part of the `{}` kernel: what its per-state form `{}_prepared` reads, once per parameter set.",
            k.name, k.name
        ),
        graph: g.clone(),
        inputs: vec![k.inputs[0].clone()],
        outputs: vec![Output { name: PREPARED.into(), nodes: hoisted.clone(), labels: labels.clone() }],
        columnwise: false,
    };
    prepare.remove_dead_nodes();

    // The per-state kernel: state-dependent nodes rebuilt as they are (no simplification,
    // so no operation changes), hoisted nodes as the symbols pre[n].
    let mut sg = Graph {
        nodes: Vec::new(),
        index: Default::default(),
        symbols: Vec::new(),
        symbol_index: Default::default(),
    };
    let pre_syms: Vec<_> = (0..hoisted.len()).map(|n| sg.sym_id(&format!("{PREPARED}[{n}]"))).collect();
    let p = &k.inputs[0];
    let mut inputs = vec![
        Input { name: p.name.clone(), symbols: p.symbols.iter().map(|&s| sg.sym_id(g.symbol_name(s))).collect(), labels: p.labels.clone() },
        Input { name: PREPARED.into(), symbols: pre_syms.clone(), labels },
    ];
    for input in &k.inputs[1..] {
        let symbols = input.symbols.iter().map(|&s| sg.sym_id(g.symbol_name(s))).collect();
        inputs.push(Input { name: input.name.clone(), symbols, labels: input.labels.clone() });
    }
    let mut rename = vec![None; g.len()];
    for (n, &h) in hoisted.iter().enumerate() {
        rename[h.index()] = Some(sg.intern(Node::Sym(pre_syms[n])));
    }
    for (i, node) in g.nodes().iter().enumerate() {
        if rename[i].is_some() || !(live[i] && (varying[i] || matches!(node, Node::Const(_) | Node::Sym(_)))) {
            continue;
        }
        let node = match node {
            Node::Sym(s) => Node::Sym(sg.sym_id(g.symbol_name(*s))),
            n => n.map_children(|c| rename[c.index()].expect("operands precede their users")),
        };
        rename[i] = Some(sg.intern(node));
    }
    let outputs = k
        .outputs
        .iter()
        .map(|o| Output {
            name: o.name.clone(),
            nodes: o.nodes.iter().map(|n| rename[n.index()].expect("outputs are live")).collect(),
            labels: o.labels.clone(),
        })
        .collect();
    let mut state = Kernel {
        name: format!("{}_prepared", k.name),
        doc: format!("{} From the prepared array of `{}_prepare`.", k.doc, k.name),
        graph: sg,
        inputs,
        outputs,
        columnwise: k.columnwise,
    };
    state.remove_dead_nodes();
    Split { prepare, state }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model;

    /// prepare then the per-state kernel equals the kernel, bit for bit, and the per-state
    /// kernel has no parameter-only operation left.
    #[test]
    fn split_kernels_compute_the_kernel_bit_for_bit() {
        let p = rps3_model::Params::paper().to_array();
        for k in [model::inverse_kernel(), model::forward_kernel(), model::design_kernel()] {
            let s = split(&k);
            let pre = &s.prepare.eval(&[&p])[0];
            assert_eq!(pre.len(), s.state.inputs[1].symbols.len());
            let rest: Vec<Vec<f64>> = k.inputs[1..]
                .iter()
                .enumerate()
                .map(|(a, i)| (0..i.symbols.len()).map(|j| 0.1 + 0.05 * (a * 3 + j) as f64).collect())
                .collect();
            let mut full_in: Vec<&[f64]> = vec![&p];
            full_in.extend(rest.iter().map(|v| v.as_slice()));
            let mut split_in: Vec<&[f64]> = vec![&p, pre];
            split_in.extend(rest.iter().map(|v| v.as_slice()));
            let want = k.eval(&full_in);
            let got = s.state.eval(&split_in);
            for (w, g) in want.iter().zip(&got) {
                let (w, g): (Vec<u64>, Vec<u64>) =
                    (w.iter().map(|x| x.to_bits()).collect(), g.iter().map(|x| x.to_bits()).collect());
                assert_eq!(w, g, "{}", k.name);
            }
            let varying = varying_nodes(&s.state);
            for (i, node) in s.state.graph.nodes().iter().enumerate() {
                let hoistable = !varying[i] && !matches!(node, Node::Const(_) | Node::Sym(_));
                assert!(!hoistable, "{}: node {i} depends on the prepared values only", k.name);
            }
            let total = k.op_counts().total();
            let (pre_ops, state_ops) = (s.prepare.op_counts().total(), s.state.op_counts().total());
            assert!(state_ops < total && pre_ops + state_ops == total, "{}: {pre_ops} + {state_ops} vs {total}", k.name);
        }
    }
}
