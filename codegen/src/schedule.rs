//! The order of a kernel's statements, chosen for few register spills.
//!
//! gcc does not reorder a basic block before register allocation on x86, so the emitted
//! order decides how many values are live at once, and with 16 vector registers the larger
//! kernels spill: in the C inverse kernel about a quarter of the instructions are spill
//! stores and reloads. Four orders are built and the one with fewer simulated spills is kept:
//!
//! * [`depth_first`]: each output's operands just before their first use, in output order,
//!   the operand that needs more registers (its Sethi-Ullman number) first;
//! * [`pressure_list`]: bottom-up list scheduling, from the last statement back, each step
//!   taking the ready statement that makes the fewest values live, ties going to the one
//!   latest in the depth-first order, to the one whose value was needed most recently, or to
//!   the one that needs fewer registers ([`Tie`]): three orders.
//!
//! [`simulated_spills`] runs a 16-register allocator over an order (Belady: the value used
//! furthest ahead is evicted) and counts its spill stores and reloads; the list order with
//! fewest replaces the depth-first one only where it saves at least [`MIN_GAIN_PERCENT`],
//! since the simulation ranks orders that are within a few percent of each other no better
//! than chance (measured with callgrind, gcc -O3 -march=x86-64: see docs/benchmarks.md).

use crate::dag::{Graph, Node, NodeId};
use crate::kernel::{Kernel, Schedule};

/// Vector registers of x86-64 without AVX-512 (xmm0 to xmm15).
pub const REGISTERS: usize = 16;

/// The simulated saving at which a list order replaces the depth-first one. Measured: the
/// design kernel's orders 4.8 % and the hoisted design kernel's 5.2 % apart in the
/// simulation executed 0 % and 2.3 % more instructions (the linearization's 4 %: 0.1 %
/// more); where the simulation saw 7 % to 21 %, callgrind saw -0.4 % to 4 %.
pub const MIN_GAIN_PERCENT: usize = 6;

/// The saving at which a list order replaces the depth-first one in a column-wise kernel
/// ([`Kernel::columnwise`]), whose stores stay where the order puts them (the Rust emitter's
/// fences), so that LLVM executes much the order simulated. Measured (callgrind, 2026-12-24):
/// the linearization's orders at 1,257 (depth-first), 1,252, 1,283 and 1,215 simulated spills
/// executed 4,589, 4,476, 4,714 and 4,413 Rust instructions (the same ranking) and 4,410,
/// 4,397, 4,391 and 4,373 C instructions; the Jacobians' depth-first order (1,266) 4,463 Rust
/// instructions, the list order 1 % fewer in the simulation (1,253) 4,497.
pub const COLUMNWISE_MIN_GAIN_PERCENT: usize = 2;

/// The kernel's schedule: the order with fewer simulated spills ([`self`]).
pub fn choose(k: &Kernel) -> Schedule {
    let dfs = depth_first(k);
    let base = simulated_spills(k, &dfs, REGISTERS);
    let (list, spills) = Tie::ALL
        .into_iter()
        .map(|tie| {
            let s = pressure_list(k, &dfs, tie);
            let n = simulated_spills(k, &s, REGISTERS);
            (s, n)
        })
        .min_by_key(|(_, n)| *n)
        .expect("three orders");
    let min_gain = if k.columnwise { COLUMNWISE_MIN_GAIN_PERCENT } else { MIN_GAIN_PERCENT };
    if spills < base && spills * 100 <= base * (100 - min_gain) {
        list
    } else {
        dfs
    }
}

/// Of two ready statements that change the live values equally, which the list takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tie {
    /// The one latest in the depth-first order.
    DepthFirst,
    /// The one whose value a placed statement needed most recently (the list's own
    /// depth-first walk).
    Recent,
    /// The one that needs fewer registers (its Sethi-Ullman number), then as `DepthFirst`.
    Need,
}

impl Tie {
    pub const ALL: [Tie; 3] = [Tie::DepthFirst, Tie::Recent, Tie::Need];
}

fn is_statement(g: &Graph, id: NodeId) -> bool {
    !matches!(g.node(id), Node::Const(_) | Node::Sym(_))
}

/// The operands of `id` that are statements, each once.
fn statement_operands(g: &Graph, id: NodeId) -> Vec<NodeId> {
    let mut ops: Vec<NodeId> = g.node(id).children().filter(|&c| is_statement(g, c)).collect();
    ops.dedup();
    ops
}

/// [`statement_operands`] of every statement of `s`, by node index (built once per order).
fn operand_lists(g: &Graph, s: &Schedule) -> Vec<Vec<NodeId>> {
    let mut ops = vec![Vec::new(); g.len()];
    for &id in &s.statements {
        ops[id.index()] = statement_operands(g, id);
    }
    ops
}

/// Depth-first from the outputs, in output order, each operand just before its first use;
/// of two operands, the one that needs more registers first.
pub fn depth_first(k: &Kernel) -> Schedule {
    let g = &k.graph;
    let mut placed = vec![false; g.len()];
    let mut s = Schedule::default();
    let need = register_need(g);
    for root in k.output_nodes() {
        // Iterative post-order: (node, operands already pushed).
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if placed[id.index()] {
                continue;
            }
            let node = g.node(id);
            if !expanded {
                stack.push((id, true));
                let mut children: Vec<NodeId> = node.children().collect();
                if let [a, b] = children[..] {
                    if need[b.index()] > need[a.index()] {
                        children.swap(0, 1);
                    }
                }
                for c in children.into_iter().rev() {
                    if !placed[c.index()] {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            placed[id.index()] = true;
            match node {
                Node::Const(bits) => s.constants.push((id, f64::from_bits(bits))),
                Node::Sym(sym) => s.loads.push((id, sym)),
                _ => s.statements.push(id),
            }
        }
    }
    s.constants.sort_by_key(|(id, _)| *id);
    s.loads.sort_by_key(|(id, _)| *id);
    s
}

/// Registers a node needs, the DAG read as a tree (Sethi-Ullman numbers).
fn register_need(g: &Graph) -> Vec<u32> {
    let mut need = vec![0u32; g.len()];
    for (i, node) in g.nodes().iter().enumerate() {
        let mut c = node.children().map(|c| need[c.index()]);
        need[i] = match (c.next(), c.next()) {
            (None, _) => 0,
            (Some(a), None) => a.max(1),
            (Some(a), Some(b)) if a == b => a + 1,
            (Some(a), Some(b)) => a.max(b),
        };
    }
    need
}

/// Bottom-up list scheduling of the statements of `dfs` (the same statements, constants and
/// loads): from the end back, a statement is ready once all its users are placed, and each
/// step places the ready statement with the smallest change in live values (operands not yet
/// live, less one if it was live itself); ties as `tie` says.
pub fn pressure_list(k: &Kernel, dfs: &Schedule, tie: Tie) -> Schedule {
    let g = &k.graph;
    let n = g.len();
    let mut position = vec![0usize; n];
    for (p, id) in dfs.statements.iter().enumerate() {
        position[id.index()] = p + 1;
    }
    let operands = operand_lists(g, dfs);
    let need = register_need(g);
    let mut pending = vec![0usize; n];
    for &id in &dfs.statements {
        for c in &operands[id.index()] {
            pending[c.index()] += 1;
        }
    }
    // When each value was last needed by a placed statement (outputs: by their order).
    let mut needed = vec![0usize; n];
    for (p, id) in k.output_nodes().iter().enumerate() {
        if needed[id.index()] == 0 {
            needed[id.index()] = p + 1;
        }
    }
    let mut clock = k.output_nodes().len() + 1;
    let mut live = vec![false; n];
    let mut ready: Vec<NodeId> = dfs.statements.iter().copied().filter(|id| pending[id.index()] == 0).collect();
    let mut reversed = Vec::with_capacity(dfs.statements.len());
    while !ready.is_empty() {
        let (at, _) = ready
            .iter()
            .enumerate()
            .map(|(r, &id)| {
                let new = operands[id.index()].iter().filter(|c| !live[c.index()]).count() as i64;
                let delta = new - i64::from(live[id.index()]);
                let (first, last) = match tie {
                    Tie::DepthFirst => (0, position[id.index()]),
                    Tie::Recent => (0, needed[id.index()]),
                    Tie::Need => (need[id.index()], position[id.index()]),
                };
                (r, (delta, first, std::cmp::Reverse(last)))
            })
            .min_by_key(|&(_, key)| key)
            .expect("ready is not empty");
        let id = ready.swap_remove(at);
        live[id.index()] = false;
        reversed.push(id);
        clock += 1;
        for &c in &operands[id.index()] {
            live[c.index()] = true;
            needed[c.index()] = clock;
            pending[c.index()] -= 1;
            if pending[c.index()] == 0 {
                ready.push(c);
            }
        }
    }
    reversed.reverse();
    Schedule { constants: dfs.constants.clone(), loads: dfs.loads.clone(), statements: reversed }
}

/// Spill stores plus reloads of a `registers`-register allocator over `s`: each statement
/// needs its statement operands in registers (one reload each that is not) and a register
/// for its result; a value is dropped after its last use (outputs: after the end, since they
/// may be stored there), and when more are live the one used furthest ahead is evicted, with
/// one store the first time. Inputs and constants are memory operands, not counted.
pub fn simulated_spills(k: &Kernel, s: &Schedule, registers: usize) -> usize {
    let g = &k.graph;
    let n = g.len();
    let operands = operand_lists(g, s);
    let mut uses: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (p, &id) in s.statements.iter().enumerate() {
        for c in &operands[id.index()] {
            uses[c.index()].push(p);
        }
    }
    let mut outputs = vec![false; n];
    for id in k.output_nodes() {
        outputs[id.index()] = true;
    }
    let mut next = vec![0usize; n];
    // The position of the next use after `p` (usize::MAX - 1 for an output, MAX for none).
    let mut next_use = |v: usize, p: usize| -> usize {
        let u = &uses[v];
        while next[v] < u.len() && u[next[v]] < p {
            next[v] += 1;
        }
        match u.get(next[v]) {
            Some(&q) => q,
            None if outputs[v] => usize::MAX - 1,
            None => usize::MAX,
        }
    };
    let mut in_register: Vec<usize> = Vec::with_capacity(registers.min(n) + 4);
    let mut stored = vec![false; n];
    let mut count = 0;
    for (p, &id) in s.statements.iter().enumerate() {
        for c in &operands[id.index()] {
            if !in_register.contains(&c.index()) {
                count += 1;
                in_register.push(c.index());
            }
        }
        in_register.retain(|&v| next_use(v, p + 1) != usize::MAX);
        in_register.push(id.index());
        while in_register.len() > registers {
            let (at, _) = in_register
                .iter()
                .enumerate()
                .filter(|&(_, &v)| v != id.index())
                .map(|(j, &v)| (j, next_use(v, p + 1)))
                .max_by_key(|&(_, q)| q)
                .expect("more values than registers");
            let v = in_register.swap_remove(at);
            if !stored[v] {
                stored[v] = true;
                count += 1;
            }
        }
    }
    count
}
