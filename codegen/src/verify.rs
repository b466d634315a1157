//! The DAG verifier, run by the tests after every pass.

use std::fmt;

use crate::dag::{Graph, Node, NodeId};
use crate::kernel::{live_nodes, Kernel, Schedule};

/// A broken invariant: which node and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct VerifyError {
    pub node: Option<usize>,
    pub message: String,
}

impl fmt::Display for VerifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.node {
            Some(n) => write!(f, "node {n}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

/// Checks the graph invariants:
///
/// 1. **Topological order, no dangling ids**: every operand id is smaller than the id of
///    the node using it (hence in range).
/// 2. **Interned**: no two nodes are equal, and the interning table maps every node to
///    its own id and holds nothing else.
/// 3. **Canonical operands**: `Add` and `Mul` store their operands sorted.
/// 4. **Folded constants**: no operation has only constant operands (unless its value is
///    not finite, e.g. `1/0`, which stays symbolic), and every constant is finite and not
///    `-0.0`; no `x+0`, `x*0`, `x*1`, `--x` or `x-x` survives.
/// 5. **Symbols** refer to an entry of the symbol table, and the symbol table's index
///    agrees with it.
pub fn verify_graph(g: &Graph) -> Result<(), VerifyError> {
    let err = |node: usize, message: String| {
        Err(VerifyError {
            node: Some(node),
            message,
        })
    };
    if g.index.len() != g.nodes.len() {
        return Err(VerifyError {
            node: None,
            message: format!(
                "interning table has {} entries for {} nodes",
                g.index.len(),
                g.nodes.len()
            ),
        });
    }
    for (i, node) in g.nodes.iter().enumerate() {
        for c in node.children() {
            if c.index() >= i {
                return err(
                    i,
                    format!("operand {} is not before the node ({node:?})", c.index()),
                );
            }
        }
        if g.index.get(node) != Some(&NodeId(i as u32)) {
            return err(i, format!("{node:?} is not interned under its own id"));
        }
        let is_c = |id: NodeId| g.as_const(id);
        match *node {
            Node::Const(bits) => {
                let v = f64::from_bits(bits);
                if !v.is_finite() || bits == (-0.0f64).to_bits() {
                    return err(i, format!("constant {v:?} is not finite or is -0.0"));
                }
            }
            Node::Sym(s) => {
                let name = match g.symbols.get(s.index()) {
                    Some(n) => n,
                    None => return err(i, format!("symbol {} is not in the table", s.index())),
                };
                if g.symbol_index.get(name) != Some(&s) {
                    return err(i, format!("symbol {name} is indexed under another id"));
                }
            }
            Node::Add(a, b) | Node::Mul(a, b) if a > b => {
                return err(i, format!("commutative operands not sorted ({node:?})"));
            }
            _ => {}
        }
        let children: Vec<NodeId> = node.children().collect();
        if !children.is_empty() && children.iter().all(|&c| is_c(c).is_some()) {
            let nan = vec![f64::NAN; g.symbols.len()];
            let v = g.eval(&[NodeId(i as u32)], &nan)[0];
            if v.is_finite() {
                return err(
                    i,
                    format!("operation on constants only ({node:?}) was not folded"),
                );
            }
        }
        let trivial = match *node {
            Node::Add(a, b) => is_c(a) == Some(0.0) || is_c(b) == Some(0.0) || a == b,
            Node::Sub(a, b) => is_c(b) == Some(0.0) || a == b,
            Node::Mul(a, b) => [a, b]
                .iter()
                .any(|&x| matches!(is_c(x), Some(v) if v == 0.0 || v == 1.0)),
            Node::Neg(a) => matches!(g.node(a), Node::Neg(_)),
            Node::Powi(_, n) => n == 0 || n == 1,
            _ => false,
        };
        if trivial {
            return err(i, format!("unsimplified {node:?}"));
        }
    }
    Ok(())
}

/// [`verify_graph`] plus the kernel's own invariants:
///
/// 6. every output id is a node of the graph and every input symbol is in the table;
/// 7. the outputs depend only on symbols that some input provides (nothing undefined is
///    read by the emitted code);
/// 8. after [`Kernel::remove_dead_nodes`] (`compacted = true`) every node is live.
pub fn verify_kernel(k: &Kernel, compacted: bool) -> Result<(), VerifyError> {
    verify_graph(&k.graph)?;
    let fail = |message: String| {
        Err(VerifyError {
            node: None,
            message,
        })
    };
    for o in &k.outputs {
        if let Some(n) = o.nodes.iter().find(|n| n.index() >= k.graph.len()) {
            return fail(format!(
                "output {} refers to missing node {}",
                o.name,
                n.index()
            ));
        }
    }
    for input in &k.inputs {
        if let Some(s) = input
            .symbols
            .iter()
            .find(|s| s.index() >= k.graph.symbols.len())
        {
            return fail(format!(
                "input {} refers to missing symbol {}",
                input.name,
                s.index()
            ));
        }
    }
    let live = live_nodes(&k.graph, &k.output_nodes());
    for (i, node) in k.graph.nodes.iter().enumerate() {
        if let (true, Node::Sym(s)) = (live[i], node) {
            if k.locate_symbol(*s).is_none() {
                return fail(format!(
                    "{} kernel reads symbol {} that no input provides",
                    k.name,
                    k.graph.symbol_name(*s)
                ));
            }
        }
        if compacted && !live[i] {
            return Err(VerifyError {
                node: Some(i),
                message: "dead node after dead-node removal".into(),
            });
        }
    }
    Ok(())
}

/// Checks a schedule against its kernel:
///
/// 9. every live operation is scheduled exactly once, and nothing else is;
/// 10. every operand of a statement is a constant, an input load or an earlier statement
///     (straight-line code reads nothing undefined);
/// 11. every constant and every load is of a live node, each once.
pub fn verify_schedule(k: &Kernel, s: &Schedule) -> Result<(), VerifyError> {
    let live = live_nodes(&k.graph, &k.output_nodes());
    let fail = |node: usize, message: String| {
        Err(VerifyError {
            node: Some(node),
            message,
        })
    };
    let mut defined = vec![false; k.graph.len()];
    for &(id, _) in &s.constants {
        if !matches!(k.graph.node(id), Node::Const(_)) || defined[id.index()] || !live[id.index()] {
            return fail(
                id.index(),
                "constant entry is not a live, unique constant node".into(),
            );
        }
        defined[id.index()] = true;
    }
    for &(id, _) in &s.loads {
        if !matches!(k.graph.node(id), Node::Sym(_)) || defined[id.index()] || !live[id.index()] {
            return fail(
                id.index(),
                "load entry is not a live, unique symbol node".into(),
            );
        }
        defined[id.index()] = true;
    }
    for &id in &s.statements {
        let node = k.graph.node(id);
        if matches!(node, Node::Const(_) | Node::Sym(_)) || defined[id.index()] || !live[id.index()]
        {
            return fail(
                id.index(),
                "statement is not a live operation scheduled once".into(),
            );
        }
        if let Some(c) = node.children().find(|c| !defined[c.index()]) {
            return fail(
                id.index(),
                format!("operand {} is used before it is defined", c.index()),
            );
        }
        defined[id.index()] = true;
    }
    if let Some(i) = (0..k.graph.len()).find(|&i| live[i] && !defined[i]) {
        return fail(i, "live node is not scheduled".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Graph {
        let mut g = Graph::new();
        let x = g.sym("x");
        let y = g.sym("y");
        let s = g.add(x, y);
        let _ = g.sin(s);
        g
    }

    #[test]
    fn a_built_graph_passes() {
        assert_eq!(verify_graph(&small()), Ok(()));
    }

    #[test]
    fn each_broken_invariant_is_reported() {
        // Operand after its user.
        let mut g = small();
        g.nodes[2] = Node::Add(NodeId(0), NodeId(3));
        g.index.clear();
        for (i, n) in g.nodes.iter().enumerate() {
            g.index.insert(*n, NodeId(i as u32));
        }
        assert!(verify_graph(&g).unwrap_err().message.contains("not before"));
        // A duplicate node.
        let mut g = small();
        g.nodes.push(g.nodes[2]);
        assert!(verify_graph(&g).is_err());
        // Unsorted commutative operands.
        let mut g = small();
        let n = Node::Add(NodeId(1), NodeId(0));
        g.index.remove(&g.nodes[2]);
        g.nodes[2] = n;
        g.index.insert(n, NodeId(2));
        assert!(verify_graph(&g).unwrap_err().message.contains("sorted"));
        // An unfolded constant operation.
        let mut g = small();
        let a = g.c(2.0);
        let b = g.c(3.0);
        let n = Node::Mul(a, b);
        g.intern(n);
        assert!(verify_graph(&g)
            .unwrap_err()
            .message
            .contains("constants only"));
        // x * 1 left in place.
        let mut g = small();
        let one = g.c(1.0);
        let x = NodeId(0);
        g.intern(Node::Mul(x, one));
        assert!(verify_graph(&g)
            .unwrap_err()
            .message
            .contains("unsimplified"));
        // -0.0 constant.
        let mut g = small();
        g.intern(Node::Const((-0.0f64).to_bits()));
        assert!(verify_graph(&g).is_err());
    }
}
