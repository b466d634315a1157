//! Symbolic differentiation by forward accumulation over the DAG.
//!
//! The derivative of every node reachable from the roots is built once, in index order
//! (children first), and memoised; the result nodes are interned like any other, so the
//! derivative of a shared subexpression is itself shared. Zero derivatives are pruned as
//! they arise, so only the part of the graph that depends on the seeded symbols grows.

use crate::dag::{Graph, Node, NodeId, SymId};

/// How each symbol moves: its derivative, or none (a constant of the differentiation).
pub trait Seed {
    fn derivative(&self, g: &mut Graph, s: SymId) -> Option<NodeId>;

    /// A derivative known for an intermediate node (a kinematic identity such as
    /// `d/dt l_i = ld_i`), used instead of the rules; `None` applies the rules.
    fn known(&self, _id: NodeId) -> Option<NodeId> {
        None
    }
}

/// `d/dx`: one for the symbol `x`, zero for every other.
pub struct Partial(pub SymId);

impl Seed for Partial {
    fn derivative(&self, g: &mut Graph, s: SymId) -> Option<NodeId> {
        (s == self.0).then(|| g.c(1.0))
    }
}

/// `d/dx` with known partials of intermediate nodes (kinematic identities such as
/// `dl_i/dq_j = JA_ij`), used instead of the rules; each is checked against the rules by a
/// test where it is added.
pub struct PartialWithKnown {
    pub of: SymId,
    pub known: Vec<(NodeId, NodeId)>,
}

impl Seed for PartialWithKnown {
    fn derivative(&self, g: &mut Graph, s: SymId) -> Option<NodeId> {
        Partial(self.of).derivative(g, s)
    }

    fn known(&self, id: NodeId) -> Option<NodeId> {
        lookup(&self.known, id)
    }
}

/// The total time derivative along a trajectory: `d/dt x = pairs[x]` for each pair
/// (`q -> qd`, `qd -> qdd`); symbols without a pair (parameters) are constant in time.
/// `known` lists exact time derivatives of intermediate nodes (each one an identity of the
/// model, proven where it is added and checked against the plain rules by a test).
pub struct TimeDerivative {
    pub pairs: Vec<(SymId, SymId)>,
    pub known: Vec<(NodeId, NodeId)>,
}

impl Seed for TimeDerivative {
    fn derivative(&self, g: &mut Graph, s: SymId) -> Option<NodeId> {
        self.pairs
            .iter()
            .find(|(x, _)| *x == s)
            .map(|&(_, d)| g.sym_node(d))
    }

    fn known(&self, id: NodeId) -> Option<NodeId> {
        lookup(&self.known, id)
    }
}

/// The derivative listed for `id` in a seed's known pairs `(node, its derivative)`.
fn lookup(known: &[(NodeId, NodeId)], id: NodeId) -> Option<NodeId> {
    known.iter().find(|(x, _)| *x == id).map(|&(_, d)| d)
}

/// Derivatives of `roots` along `seed`; one result per root.
pub fn differentiate(g: &mut Graph, roots: &[NodeId], seed: &dyn Seed) -> Vec<NodeId> {
    let max = roots.iter().map(|r| r.index() + 1).max().unwrap_or(0);
    let mut reachable = vec![false; max];
    for r in roots {
        reachable[r.index()] = true;
    }
    for i in (0..max).rev() {
        if reachable[i] {
            for c in g.nodes[i].children() {
                reachable[c.index()] = true;
            }
        }
    }
    // None stands for an exact zero, so that no zero node is built and then multiplied.
    let mut d: Vec<Option<NodeId>> = vec![None; max];
    for i in 0..max {
        if !reachable[i] {
            continue;
        }
        let this = NodeId(i as u32);
        if let Some(k) = seed.known(this) {
            d[i] = (g.as_const(k) != Some(0.0)).then_some(k);
            continue;
        }
        let dd = |id: NodeId| d[id.index()];
        d[i] = match g.nodes[i] {
            Node::Const(_) => None,
            Node::Sym(s) => seed.derivative(g, s),
            Node::Add(a, b) => combine(g, dd(a), dd(b), false),
            Node::Sub(a, b) => combine(g, dd(a), dd(b), true),
            Node::Mul(a, b) => {
                let da = dd(a).map(|da| g.mul(da, b));
                let db = dd(b).map(|db| g.mul(a, db));
                combine(g, da, db, false)
            }
            Node::Neg(a) => dd(a).map(|da| g.neg(da)),
            // d(1/x) = -(1/x)^2 dx
            Node::Recip(a) => dd(a).map(|da| {
                let sq = g.mul(this, this);
                let p = g.mul(sq, da);
                g.neg(p)
            }),
            Node::Sin(a) => dd(a).map(|da| {
                let c = g.cos(a);
                g.mul(c, da)
            }),
            Node::Cos(a) => dd(a).map(|da| {
                let s = g.sin(a);
                let p = g.mul(s, da);
                g.neg(p)
            }),
            // d sqrt(x) = dx / (2 sqrt(x))
            Node::Sqrt(a) => dd(a).map(|da| {
                let half = g.c(0.5);
                let r = g.recip(this);
                let h = g.mul(half, da);
                g.mul(h, r)
            }),
            Node::Powi(a, n) => dd(a).map(|da| {
                let k = g.c(n as f64);
                let p = g.powi(a, n - 1);
                let kp = g.mul(k, p);
                g.mul(kp, da)
            }),
        };
        // A derivative that simplified to the constant 0 is an exact zero too.
        if let Some(id) = d[i] {
            if g.as_const(id) == Some(0.0) {
                d[i] = None;
            }
        }
    }
    roots
        .iter()
        .map(|r| d[r.index()].unwrap_or_else(|| g.c(0.0)))
        .collect()
}

fn combine(g: &mut Graph, a: Option<NodeId>, b: Option<NodeId>, subtract: bool) -> Option<NodeId> {
    match (a, b) {
        (None, None) => None,
        (Some(a), None) => Some(a),
        (None, Some(b)) => Some(if subtract { g.neg(b) } else { b }),
        (Some(a), Some(b)) => Some(if subtract { g.sub(a, b) } else { g.add(a, b) }),
    }
}

/// Replaces symbols by nodes (`map[s] = Some(node)`) in `roots`, re-simplifying on the way.
pub fn substitute(g: &mut Graph, roots: &[NodeId], map: &[(SymId, NodeId)]) -> Vec<NodeId> {
    let max = roots.iter().map(|r| r.index() + 1).max().unwrap_or(0);
    let mut new: Vec<NodeId> = Vec::with_capacity(max);
    for i in 0..max {
        let node = g.nodes[i];
        let id = match node {
            Node::Sym(s) => match map.iter().find(|(x, _)| *x == s) {
                Some(&(_, to)) => to,
                None => NodeId(i as u32),
            },
            _ => {
                let renamed = node.map_children(|c| new[c.index()]);
                if renamed == node {
                    NodeId(i as u32)
                } else {
                    g.rebuild(renamed)
                }
            }
        };
        new.push(id);
    }
    roots.iter().map(|r| new[r.index()]).collect()
}
