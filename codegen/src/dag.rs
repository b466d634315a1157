//! The flat, hash-consed expression DAG and its simplifying constructors.
//!
//! Nodes live in one `Vec`; a node's children always have smaller ids than the node, so
//! the vector is already a topological order and every pass is one linear sweep. Every
//! constructor first simplifies, then interns: a structurally equal node is never stored
//! twice, which makes common-subexpression elimination a property of construction.

use std::collections::HashMap;

/// Index of a node in its [`Graph`]. Only the graph that made it gives it a meaning.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct NodeId(pub(crate) u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of a symbol (a runtime input) in [`Graph::symbols`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SymId(pub(crate) u32);

impl SymId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One operation. Commutative operands are stored sorted (`a <= b`) so that `a+b` and
/// `b+a` intern to the same node. Constants are stored as their bit pattern so that the
/// node is `Eq + Hash`; `-0.0` is normalised to `0.0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    Const(u64),
    Sym(SymId),
    Add(NodeId, NodeId),
    Sub(NodeId, NodeId),
    Mul(NodeId, NodeId),
    Neg(NodeId),
    /// `1 / x`: the only division. `a / b` is built as `a * recip(b)` so that derivatives
    /// and repeated divisors share one division.
    Recip(NodeId),
    Sin(NodeId),
    Cos(NodeId),
    Sqrt(NodeId),
    Powi(NodeId, i32),
}

impl Node {
    /// The operands, in order.
    pub fn children(&self) -> impl Iterator<Item = NodeId> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Sym(_) => (None, None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Recip(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => {
                (Some(a), None)
            }
            Node::Powi(a, _) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }

    /// The same operation with its operands renamed by `f` (no simplification).
    pub fn map_children(&self, mut f: impl FnMut(NodeId) -> NodeId) -> Node {
        match *self {
            Node::Const(_) | Node::Sym(_) => *self,
            Node::Add(a, b) => Node::Add(f(a), f(b)),
            Node::Sub(a, b) => Node::Sub(f(a), f(b)),
            Node::Mul(a, b) => Node::Mul(f(a), f(b)),
            Node::Neg(a) => Node::Neg(f(a)),
            Node::Recip(a) => Node::Recip(f(a)),
            Node::Sin(a) => Node::Sin(f(a)),
            Node::Cos(a) => Node::Cos(f(a)),
            Node::Sqrt(a) => Node::Sqrt(f(a)),
            Node::Powi(a, n) => Node::Powi(f(a), n),
        }
    }
}

/// How deep [`Graph::negated`] looks for a term that carries a sign for free.
pub const NEGATED_DEPTH: usize = 3;

/// The expression DAG: nodes, the interning table and the symbol names.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    pub(crate) nodes: Vec<Node>,
    pub(crate) index: HashMap<Node, NodeId>,
    pub(crate) symbols: Vec<String>,
    pub(crate) symbol_index: HashMap<String, SymId>,
}

impl Graph {
    pub fn new() -> Graph {
        Graph::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn symbols(&self) -> &[String] {
        &self.symbols
    }

    pub fn symbol_name(&self, s: SymId) -> &str {
        &self.symbols[s.index()]
    }

    /// The symbol called `name`, if the graph has one.
    pub fn find_symbol(&self, name: &str) -> Option<SymId> {
        self.symbol_index.get(name).copied()
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is_const(&self, id: NodeId, v: f64) -> bool {
        self.as_const(id) == Some(v)
    }

    /// Stores `node` unless an equal one exists. Callers have simplified it already.
    pub(crate) fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = NodeId(u32::try_from(self.nodes.len()).expect("fewer than 2^32 nodes"));
        self.nodes.push(node);
        self.index.insert(node, id);
        id
    }

    /// A constant. Non-finite values are never folded into the graph (see the verifier).
    pub fn c(&mut self, v: f64) -> NodeId {
        assert!(v.is_finite(), "constant {v} is not finite");
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    /// The symbol called `name`, created on first use.
    pub fn sym(&mut self, name: &str) -> NodeId {
        let s = self.sym_id(name);
        self.intern(Node::Sym(s))
    }

    pub fn sym_id(&mut self, name: &str) -> SymId {
        if let Some(&s) = self.symbol_index.get(name) {
            return s;
        }
        let s = SymId(self.symbols.len() as u32);
        self.symbols.push(name.to_string());
        self.symbol_index.insert(name.to_string(), s);
        s
    }

    pub fn sym_node(&mut self, s: SymId) -> NodeId {
        self.intern(Node::Sym(s))
    }

    /// Folds only when the result is finite, so that e.g. `1/0` stays symbolic.
    fn fold(&mut self, v: f64) -> Option<NodeId> {
        v.is_finite().then(|| self.c(v))
    }

    fn neg_of(&self, a: NodeId) -> Option<NodeId> {
        match self.node(a) {
            Node::Neg(x) => Some(x),
            _ => None,
        }
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            if let Some(r) = self.fold(x + y) {
                return r;
            }
        }
        if self.is_const(a, 0.0) {
            return b;
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        match (self.neg_of(a), self.neg_of(b)) {
            (Some(x), Some(y)) => {
                let s = self.add(x, y);
                return self.neg(s);
            }
            (None, Some(y)) => return self.sub(a, y),
            (Some(x), None) => return self.sub(b, x),
            (None, None) => {}
        }
        if a == b {
            let two = self.c(2.0);
            return self.mul(two, a);
        }
        // x + (y - x) = y: cancellations of this kind are structural zeros of the model
        // (e.g. the x-component of leg 1, which stays in the plane x = a_1x).
        if let Node::Sub(x, y) = self.node(b) {
            if y == a {
                return x;
            }
        }
        if let Node::Sub(x, y) = self.node(a) {
            if y == b {
                return x;
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            if let Some(r) = self.fold(x - y) {
                return r;
            }
        }
        if a == b {
            return self.c(0.0);
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        if self.is_const(a, 0.0) {
            return self.neg(b);
        }
        if let Some(y) = self.neg_of(b) {
            return self.add(a, y);
        }
        if let Some(x) = self.neg_of(a) {
            let s = self.add(x, b);
            return self.neg(s);
        }
        // (x + y) - x = y, x - (x - y) = y, (x - y) - x = -y, x - (x + y) = -y.
        if let Node::Add(x, y) = self.node(a) {
            if x == b {
                return y;
            }
            if y == b {
                return x;
            }
        }
        if let Node::Sub(x, y) = self.node(b) {
            if x == a {
                return y;
            }
        }
        if let Node::Sub(x, y) = self.node(a) {
            if x == b {
                return self.neg(y);
            }
        }
        if let Node::Add(x, y) = self.node(b) {
            if x == a {
                return self.neg(y);
            }
            if y == a {
                return self.neg(x);
            }
        }
        self.intern(Node::Sub(a, b))
    }

    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let (a, b) = if self.as_const(b).is_some() && self.as_const(a).is_none() {
            (b, a)
        } else {
            (a, b)
        };
        if let Some(x) = self.as_const(a) {
            if let Some(y) = self.as_const(b) {
                if let Some(r) = self.fold(x * y) {
                    return r;
                }
            }
            if x == 0.0 {
                return a;
            }
            if x == 1.0 {
                return b;
            }
            if x == -1.0 {
                return self.neg(b);
            }
            if x < 0.0 {
                // Negations move outwards, so that `-c*x` and `-(c*x)` are one node.
                let m = self.c(-x);
                let p = self.mul(m, b);
                return self.neg(p);
            }
            // c1 * (c2 * x) = (c1 c2) * x
            if let Node::Mul(u, v) = self.node(b) {
                let (c2, y) = if self.as_const(u).is_some() {
                    (u, v)
                } else {
                    (v, u)
                };
                if let Some(v2) = self.as_const(c2) {
                    if let Some(k) = self.fold(x * v2) {
                        return self.mul(k, y);
                    }
                }
            }
            if let Some(y) = self.neg_of(b) {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            return self.intern(Node::Mul(a, b));
        }
        match (self.neg_of(a), self.neg_of(b)) {
            (Some(x), Some(y)) => return self.mul(x, y),
            (Some(x), None) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (None, Some(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            (None, None) => {}
        }
        // x * (1/x) = 1
        if self.node(b) == Node::Recip(a) || self.node(a) == Node::Recip(b) {
            return self.c(1.0);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    pub fn neg(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            return self.c(-x);
        }
        match self.node(a) {
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `-a` with the sign taken into a's own terms where a difference can carry it:
    /// `-(x - y) = y - x`, `-(x + y) = (-x) - y` and `-(x y) = (-x) y`, down to a difference,
    /// a negation or a constant (at most [`NEGATED_DEPTH`] levels), so that the result is no
    /// negation; otherwise `Neg(a)`. Exactly `-a` in floating point (IEEE rounding is
    /// symmetric in sign). It builds one new node per level, so it pays where the negated
    /// value replaces one that would leave a negation on many results: the LU pivots of
    /// [`crate::matrix::neg_lu`], whose reciprocals `1 / (-u_kk)` scale every solve.
    pub fn negated(&mut self, a: NodeId) -> NodeId {
        match self.negation_path(a, NEGATED_DEPTH) {
            Some(_) => self.negate_along(a, NEGATED_DEPTH),
            None => self.neg(a),
        }
    }

    /// How many new nodes [`Graph::negated`] builds for `-a` without a negation, looking
    /// `depth` levels down; `None` if it cannot.
    fn negation_path(&self, a: NodeId, depth: usize) -> Option<usize> {
        match self.node(a) {
            Node::Neg(_) | Node::Const(_) => Some(0),
            Node::Sub(..) => Some(1),
            Node::Add(x, y) | Node::Mul(x, y) if depth > 0 => {
                let cx = self.negation_path(x, depth - 1);
                let cy = self.negation_path(y, depth - 1);
                cx.into_iter().chain(cy).min().map(|c| c + 1)
            }
            _ => None,
        }
    }

    /// `-a` along the cheapest path [`Graph::negation_path`] finds within `depth` levels
    /// (each step an exact identity, so a node off the path is negated plainly).
    fn negate_along(&mut self, a: NodeId, depth: usize) -> NodeId {
        match self.node(a) {
            Node::Add(x, y) | Node::Mul(x, y) if depth > 0 => {
                let d = depth - 1;
                let (cx, cy) = (self.negation_path(x, d), self.negation_path(y, d));
                let (x, y) = if cy.is_some() && cx.is_none_or(|cx| cy < Some(cx)) { (y, x) } else { (x, y) };
                let nx = self.negate_along(x, d);
                if matches!(self.node(a), Node::Add(..)) {
                    self.sub(nx, y)
                } else {
                    self.mul(nx, y)
                }
            }
            _ => self.neg(a),
        }
    }

    pub fn recip(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            if let Some(r) = self.fold(1.0 / x) {
                return r;
            }
        }
        match self.node(a) {
            Node::Recip(x) => x,
            Node::Neg(x) => {
                let r = self.recip(x);
                self.neg(r)
            }
            _ => self.intern(Node::Recip(a)),
        }
    }

    /// `a / b`, as `a * recip(b)`.
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let r = self.recip(b);
        self.mul(a, r)
    }

    pub fn sin(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            return self.c(x.sin());
        }
        if let Some(x) = self.neg_of(a) {
            let s = self.sin(x);
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    pub fn cos(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            return self.c(x.cos());
        }
        if let Some(x) = self.neg_of(a) {
            return self.cos(x);
        }
        self.intern(Node::Cos(a))
    }

    pub fn sqrt(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            if let Some(r) = self.fold(x.sqrt()) {
                return r;
            }
        }
        self.intern(Node::Sqrt(a))
    }

    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        if n == 0 {
            return self.c(1.0);
        }
        if n == 1 {
            return a;
        }
        if let Some(x) = self.as_const(a) {
            if let Some(r) = self.fold(x.powi(n)) {
                return r;
            }
        }
        if let Some(x) = self.neg_of(a) {
            let p = self.powi(x, n);
            return if n % 2 == 0 { p } else { self.neg(p) };
        }
        if n < 0 {
            let p = self.powi(a, -n);
            return self.recip(p);
        }
        self.intern(Node::Powi(a, n))
    }

    /// Rebuilds `node` from already-built operands, through the simplifying constructors.
    pub fn rebuild(&mut self, node: Node) -> NodeId {
        match node {
            Node::Const(bits) => self.c(f64::from_bits(bits)),
            Node::Sym(s) => self.sym_node(s),
            Node::Add(a, b) => self.add(a, b),
            Node::Sub(a, b) => self.sub(a, b),
            Node::Mul(a, b) => self.mul(a, b),
            Node::Neg(a) => self.neg(a),
            Node::Recip(a) => self.recip(a),
            Node::Sin(a) => self.sin(a),
            Node::Cos(a) => self.cos(a),
            Node::Sqrt(a) => self.sqrt(a),
            Node::Powi(a, n) => self.powi(a, n),
        }
    }

    /// Evaluates `roots` with `values[s]` for symbol `s` (an interpreter for tests and for
    /// checking the emitters against the graph).
    pub fn eval(&self, roots: &[NodeId], values: &[f64]) -> Vec<f64> {
        let max = roots.iter().map(|r| r.index() + 1).max().unwrap_or(0);
        let mut v = vec![0.0; max];
        for i in 0..max {
            let x = |id: NodeId| v[id.index()];
            v[i] = match self.nodes[i] {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Sym(s) => values[s.index()],
                Node::Add(a, b) => x(a) + x(b),
                Node::Sub(a, b) => x(a) - x(b),
                Node::Mul(a, b) => x(a) * x(b),
                Node::Neg(a) => -x(a),
                Node::Recip(a) => 1.0 / x(a),
                Node::Sin(a) => x(a).sin(),
                Node::Cos(a) => x(a).cos(),
                Node::Sqrt(a) => x(a).sqrt(),
                Node::Powi(a, n) => x(a).powi(n),
            };
        }
        roots.iter().map(|r| v[r.index()]).collect()
    }

    /// A readable infix form of `id` (fully parenthesised where needed), for test messages.
    pub fn display(&self, id: NodeId) -> String {
        let mut s = String::new();
        self.write_infix(id, 0, &mut s);
        s
    }

    fn write_infix(&self, id: NodeId, parent_prec: u8, out: &mut String) {
        let (prec, text) = match self.node(id) {
            Node::Const(bits) => (9, format!("{:?}", f64::from_bits(bits))),
            Node::Sym(s) => (9, self.symbols[s.index()].clone()),
            Node::Add(a, b) => (
                1,
                format!("{}+{}", self.sub_infix(a, 1), self.sub_infix(b, 1)),
            ),
            Node::Sub(a, b) => (
                1,
                format!("{}-{}", self.sub_infix(a, 1), self.sub_infix(b, 2)),
            ),
            Node::Mul(a, b) => (
                2,
                format!("{}*{}", self.sub_infix(a, 2), self.sub_infix(b, 3)),
            ),
            Node::Neg(a) => (2, format!("-{}", self.sub_infix(a, 3))),
            Node::Recip(a) => (2, format!("1/{}", self.sub_infix(a, 3))),
            Node::Sin(a) => (9, format!("sin({})", self.display(a))),
            Node::Cos(a) => (9, format!("cos({})", self.display(a))),
            Node::Sqrt(a) => (9, format!("sqrt({})", self.display(a))),
            Node::Powi(a, n) => (4, format!("{}^{n}", self.sub_infix(a, 5))),
        };
        if prec < parent_prec {
            out.push('(');
            out.push_str(&text);
            out.push(')');
        } else {
            out.push_str(&text);
        }
    }

    fn sub_infix(&self, id: NodeId, prec: u8) -> String {
        let mut s = String::new();
        self.write_infix(id, prec, &mut s);
        s
    }
}
