//! A kernel: a graph plus the arrays it reads and writes, and the passes that turn it into
//! straight-line code (dead-node removal, operation counting, scheduling).

use std::fmt;

use crate::dag::{Graph, Node, NodeId, SymId};

/// An input array of a kernel: `name[k]` is the symbol `symbols[k]`.
#[derive(Clone, Debug)]
pub struct Input {
    pub name: String,
    pub symbols: Vec<SymId>,
    /// Documentation label of each element (layout names), for the emitted headers.
    pub labels: Vec<String>,
}

/// An output array of a kernel: `name[k]` is the value of `nodes[k]`.
#[derive(Clone, Debug)]
pub struct Output {
    pub name: String,
    pub nodes: Vec<NodeId>,
    pub labels: Vec<String>,
}

/// A function from input arrays to output arrays, as one expression graph.
#[derive(Clone, Debug)]
pub struct Kernel {
    /// Name without prefix, e.g. `inverse`.
    pub name: String,
    /// One sentence for the emitted doc comment.
    pub doc: String,
    pub graph: Graph,
    pub inputs: Vec<Input>,
    pub outputs: Vec<Output>,
    /// Whether the outputs are matrices built a column (one derivative pass) at a time, so
    /// that neighbouring outputs are computed far apart: the emitters then keep each store
    /// where the schedule puts it (see [`crate::emit::rust`] and [`crate::emit::c`]).
    pub columnwise: bool,
}

impl Kernel {
    pub fn output_nodes(&self) -> Vec<NodeId> {
        self.outputs
            .iter()
            .flat_map(|o| o.nodes.iter().copied())
            .collect()
    }

    /// Dead-node removal: keeps only the nodes some output needs, in their order (so the
    /// order stays topological), and renames ids and outputs accordingly. Symbols keep
    /// their ids, since the inputs refer to them.
    pub fn remove_dead_nodes(&mut self) {
        let live = live_nodes(&self.graph, &self.output_nodes());
        let mut rename = vec![NodeId(u32::MAX); self.graph.len()];
        let mut g = Graph {
            nodes: Vec::new(),
            index: Default::default(),
            symbols: self.graph.symbols.clone(),
            symbol_index: self.graph.symbol_index.clone(),
        };
        for (i, node) in self.graph.nodes.iter().enumerate() {
            if live[i] {
                let n = node.map_children(|c| rename[c.index()]);
                rename[i] = g.intern(n);
            }
        }
        for o in &mut self.outputs {
            for n in &mut o.nodes {
                *n = rename[n.index()];
            }
        }
        self.graph = g;
    }

    /// Operation counts of the live part of the graph (what the emitted code executes).
    pub fn op_counts(&self) -> OpCounts {
        let live = live_nodes(&self.graph, &self.output_nodes());
        let mut c = OpCounts::default();
        for (i, node) in self.graph.nodes.iter().enumerate() {
            if !live[i] {
                continue;
            }
            match node {
                Node::Const(_) | Node::Sym(_) => {}
                Node::Add(..) | Node::Sub(..) => c.adds += 1,
                Node::Mul(..) => c.muls += 1,
                Node::Powi(_, n) => c.muls += (n.unsigned_abs() as usize).saturating_sub(1).max(1),
                Node::Neg(_) => c.negs += 1,
                Node::Recip(_) => c.divs += 1,
                Node::Sqrt(_) => c.sqrts += 1,
                Node::Sin(_) | Node::Cos(_) => c.trig += 1,
            }
        }
        c
    }

    /// Scheduling: the straight-line statement list, in the order of [`crate::schedule`]
    /// with fewer simulated register spills (the C compiler keeps source order on x86, so
    /// the order decides how many values are live at once). Constants and symbols are not
    /// statements (they become named constants and input loads). Depth-first with
    /// Sethi-Ullman operand order alone, measured with callgrind on the inverse kernel's C
    /// (gcc -O3 -march=x86-64): 1,437 instructions per evaluation in plain operand order,
    /// 1,399 in that order.
    pub fn schedule(&self) -> Schedule {
        crate::schedule::choose(self)
    }

    /// How many leading inputs are the same for every state: the parameters, and the
    /// prepared array of a per-state kernel ([`crate::hoist`]).
    pub fn shared_inputs(&self) -> usize {
        if self.inputs.get(1).is_some_and(|i| i.name == crate::hoist::PREPARED) {
            2
        } else {
            1
        }
    }

    /// Whether the outputs depend on symbol `s` (an unread input is documented as such).
    pub fn reads(&self, s: SymId) -> bool {
        let live = live_nodes(&self.graph, &self.output_nodes());
        self.graph
            .index
            .get(&Node::Sym(s))
            .is_some_and(|id| live[id.index()])
    }

    /// Which input array element holds symbol `s`.
    pub fn locate_symbol(&self, s: SymId) -> Option<(usize, usize)> {
        self.inputs
            .iter()
            .enumerate()
            .find_map(|(a, input)| input.symbols.iter().position(|x| *x == s).map(|k| (a, k)))
    }

    /// Evaluates the kernel with the graph interpreter (the emitters' oracle in tests).
    pub fn eval(&self, inputs: &[&[f64]]) -> Vec<Vec<f64>> {
        let mut values = vec![f64::NAN; self.graph.symbols.len()];
        for (input, data) in self.inputs.iter().zip(inputs) {
            for (s, v) in input.symbols.iter().zip(data.iter()) {
                values[s.index()] = *v;
            }
        }
        self.outputs
            .iter()
            .map(|o| self.graph.eval(&o.nodes, &values))
            .collect()
    }
}


pub fn live_nodes(g: &Graph, roots: &[NodeId]) -> Vec<bool> {
    let mut live = vec![false; g.len()];
    for r in roots {
        live[r.index()] = true;
    }
    for i in (0..g.len()).rev() {
        if live[i] {
            for c in g.nodes[i].children() {
                live[c.index()] = true;
            }
        }
    }
    live
}

/// The straight-line program of a kernel.
#[derive(Clone, Debug, Default)]
pub struct Schedule {
    pub constants: Vec<(NodeId, f64)>,
    pub loads: Vec<(NodeId, SymId)>,
    /// Operation nodes in evaluation order.
    pub statements: Vec<NodeId>,
}

/// Arithmetic operations after CSE, by kind. `Powi(x, n)` counts `n-1` multiplications.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    pub adds: usize,
    pub muls: usize,
    pub negs: usize,
    pub divs: usize,
    pub sqrts: usize,
    pub trig: usize,
}

impl OpCounts {
    pub fn total(&self) -> usize {
        self.adds + self.muls + self.negs + self.divs + self.sqrts + self.trig
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ops ({} add/sub, {} mul, {} neg, {} div, {} sqrt, {} sin/cos)",
            self.total(),
            self.adds,
            self.muls,
            self.negs,
            self.divs,
            self.sqrts,
            self.trig
        )
    }
}
