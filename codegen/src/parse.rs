//! A small infix parser into the DAG, for tests written as data
//! (`"d/dt sin(beta)" => "cos(beta)*betad"`).
//!
//! Grammar: `expr = ["d/dt" | "d/d<name>"] sum`, `sum = product (("+"|"-") product)*`,
//! `product = unary (("*"|"/") unary)*`, `unary = "-" unary | power`,
//! `power = atom ["^" integer]`, `atom = number | name | f "(" expr ")" | "(" expr ")"`
//! with `f` one of sin, cos, sqrt. `d/dt` is the total time derivative with
//! `z -> zd -> zdd` (likewise beta, gamma); every other name is constant in time.

use crate::dag::{Graph, NodeId};
use crate::diff::{differentiate, Partial, TimeDerivative};

/// Parses `text` into `g`; the error names the position and what was expected.
pub fn parse(g: &mut Graph, text: &str) -> Result<NodeId, String> {
    let mut p = Parser {
        g,
        s: text.as_bytes(),
        i: 0,
        text,
    };
    let e = p.expr()?;
    p.ws();
    if p.i != p.s.len() {
        return Err(p.err("end of input"));
    }
    Ok(e)
}

/// The time seed of the parser: `q -> qd`, `qd -> qdd` for z, beta, gamma.
pub fn time_seed(g: &mut Graph) -> TimeDerivative {
    let mut pairs = Vec::new();
    for q in ["z", "beta", "gamma"] {
        let (a, b, c) = (
            g.sym_id(q),
            g.sym_id(&format!("{q}d")),
            g.sym_id(&format!("{q}dd")),
        );
        pairs.push((a, b));
        pairs.push((b, c));
    }
    TimeDerivative {
        pairs,
        known: Vec::new(),
    }
}

struct Parser<'a> {
    g: &'a mut Graph,
    s: &'a [u8],
    i: usize,
    text: &'a str,
}

impl Parser<'_> {
    fn err(&self, expected: &str) -> String {
        format!("at byte {} of {:?}: expected {expected}", self.i, self.text)
    }

    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn eat(&mut self, tok: &str) -> bool {
        self.ws();
        if self.s[self.i..].starts_with(tok.as_bytes()) {
            self.i += tok.len();
            true
        } else {
            false
        }
    }

    fn name(&mut self) -> Option<String> {
        self.ws();
        let start = self.i;
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_')
        {
            self.i += 1;
        }
        (self.i > start && !self.s[start].is_ascii_digit())
            .then(|| self.text[start..self.i].to_string())
            .or_else(|| {
                self.i = start;
                None
            })
    }

    fn expr(&mut self) -> Result<NodeId, String> {
        if self.eat("d/d") {
            let var = self
                .name()
                .ok_or_else(|| self.err("a variable after d/d"))?;
            let e = self.expr()?;
            let d = if var == "t" {
                let seed = time_seed(self.g);
                differentiate(self.g, &[e], &seed)
            } else {
                let s = self.g.sym_id(&var);
                differentiate(self.g, &[e], &Partial(s))
            };
            return Ok(d[0]);
        }
        self.sum()
    }

    fn sum(&mut self) -> Result<NodeId, String> {
        let mut a = self.product()?;
        loop {
            if self.eat("+") {
                let b = self.product()?;
                a = self.g.add(a, b);
            } else if self.eat("-") {
                let b = self.product()?;
                a = self.g.sub(a, b);
            } else {
                return Ok(a);
            }
        }
    }

    fn product(&mut self) -> Result<NodeId, String> {
        let mut a = self.unary()?;
        loop {
            if self.eat("*") {
                let b = self.unary()?;
                a = self.g.mul(a, b);
            } else if self.eat("/") {
                let b = self.unary()?;
                a = self.g.div(a, b);
            } else {
                return Ok(a);
            }
        }
    }

    fn unary(&mut self) -> Result<NodeId, String> {
        if self.eat("-") {
            let a = self.unary()?;
            return Ok(self.g.neg(a));
        }
        let a = self.atom()?;
        if self.eat("^") {
            self.ws();
            let start = self.i;
            while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                self.i += 1;
            }
            let n: i32 = self.text[start..self.i]
                .parse()
                .map_err(|_| self.err("an integer exponent"))?;
            return Ok(self.g.powi(a, n));
        }
        Ok(a)
    }

    fn atom(&mut self) -> Result<NodeId, String> {
        if self.eat("(") {
            let e = self.expr()?;
            if !self.eat(")") {
                return Err(self.err("`)`"));
            }
            return Ok(e);
        }
        self.ws();
        let start = self.i;
        while self.i < self.s.len() && (self.s[self.i].is_ascii_digit() || self.s[self.i] == b'.') {
            self.i += 1;
        }
        if self.i > start {
            let v: f64 = self.text[start..self.i]
                .parse()
                .map_err(|_| self.err("a number"))?;
            return Ok(self.g.c(v));
        }
        let name = self
            .name()
            .ok_or_else(|| self.err("a number, a name or `(`"))?;
        if matches!(name.as_str(), "sin" | "cos" | "sqrt") {
            if !self.eat("(") {
                return Err(self.err("`(` after a function name"));
            }
            let a = self.expr()?;
            if !self.eat(")") {
                return Err(self.err("`)`"));
            }
            return Ok(match name.as_str() {
                "sin" => self.g.sin(a),
                "cos" => self.g.cos(a),
                _ => self.g.sqrt(a),
            });
        }
        Ok(self.g.sym(&name))
    }
}
