//! The lane emitter: the Rust kernels over `L` states at once (structure of arrays).
//!
//! Why a second Rust form: a batch evaluates many states with one parameter set, and the
//! scalar kernel leaves the SIMD width of the machine unused. Here every value that depends
//! on a state is a `[f64; L]` and every statement is written out once per lane, element by
//! element, so LLVM's straight-line (SLP) vectoriser packs them into vector instructions of
//! whatever width the target has (SSE2 by default, AVX2 with `-C target-cpu`), with no SIMD
//! crate and no `unsafe` (measured: faster than the same statements over `wide::f64x4`,
//! 78 against 89 to 95 ns per state on the baseline target). Values that depend on the parameters only stay scalar `f64` (one
//! operation for all lanes; the loop around the kernel hoists them). Each lane performs
//! exactly the scalar kernel's operations in its order, so the results are bit-identical.
//!
//! The shared inputs of a kernel (`p`, the parameters, and `pre` of a per-state kernel) are the same for all lanes; the other inputs and
//! all outputs are `[[f64; L]; N]`: element `k` of lane `l` is `name[k][l]`.

use std::fmt::{self, Write};

use super::rust::{fn_name, Math};
use super::Trig;
use crate::dag::{Node, NodeId};
use crate::kernel::Kernel;

/// The Rust name of a kernel's lane form, e.g. `inverse_kernel_x4`.
pub fn lane_fn_name(k: &Kernel, lanes: usize) -> String {
    format!("{}_x{lanes}", fn_name(k))
}

/// Which nodes vary between lanes: the symbols of inputs after the shared ones, and every
/// node with a varying operand (one sweep: children precede parents).
pub fn varying_nodes(k: &Kernel) -> Vec<bool> {
    let g = &k.graph;
    let mut varying = vec![false; g.len()];
    for (i, node) in g.nodes().iter().enumerate() {
        varying[i] = match node {
            Node::Sym(s) => k.locate_symbol(*s).is_some_and(|(a, _)| a >= k.shared_inputs()),
            Node::Const(_) => false,
            n => n.children().any(|c| varying[c.index()]),
        };
    }
    varying
}

/// The lane kernels as Rust items (what `kernels!(lanes = L, ..)` expands to).
pub fn write_lane_items(
    kernels: &[Kernel],
    math: Math,
    lanes: usize,
    out: &mut dyn Write,
) -> fmt::Result {
    for k in kernels {
        let mut args: Vec<String> = k
            .inputs
            .iter()
            .enumerate()
            .map(|(a, i)| {
                let n = i.symbols.len();
                if a < k.shared_inputs() {
                    format!("{}: &[f64; {n}]", i.name)
                } else {
                    format!("{}: &[[f64; {lanes}]; {n}]", i.name)
                }
            })
            .collect();
        args.extend(
            k.outputs
                .iter()
                .map(|o| format!("{}: &mut [[f64; {lanes}]; {}]", o.name, o.nodes.len())),
        );
        writeln!(out, "/// {} ({lanes} states at once)", k.doc)?;
        writeln!(out, "///")?;
        writeln!(
            out,
            "/// The lane form of [`{}`]: `{}` is shared, every other array holds element `k` of",
            fn_name(k),
            k.inputs[0].name
        )?;
        writeln!(
            out,
            "/// lane `l` at `[k][l]`; each lane computes bit for bit what the scalar kernel does."
        )?;
        writeln!(out, "/// Branch-free; the caller checks the outputs.")?;
        writeln!(
            out,
            "#[allow(clippy::all, clippy::pedantic, unused_parens)]"
        )?;
        // Always inlined: the batch compiles its group loop once per CPU level (runtime
        // dispatch), and only a kernel inlined into each version runs that version's
        // instructions (LLVM declined to inline the 8-lane form on its own).
        writeln!(out, "#[inline(always)]")?;
        writeln!(
            out,
            "pub fn {}({}) {{",
            lane_fn_name(k, lanes),
            args.join(", ")
        )?;
        write_lane_body(k, math, lanes, out)?;
        writeln!(out, "}}")?;
        writeln!(out)?;
    }
    Ok(())
}

fn write_lane_body(k: &Kernel, math: Math, lanes: usize, out: &mut dyn Write) -> fmt::Result {
    // The depth-first order, not the scalar kernels' choice: the spill simulation models
    // scalar registers, and for the lanes the list order measured worse (callgrind on
    // `batch_rate batch`: 615 instructions per state against 589).
    let sched = crate::schedule::depth_first(k);
    let varying = varying_nodes(k);
    let mut const_names = vec![None; k.graph.len()];
    for (n, (id, _)) in sched.constants.iter().enumerate() {
        const_names[id.index()] = Some(n);
    }
    // The value of `id` in lane `l` (a scalar node is the same in every lane).
    let at = |id: NodeId, l: usize| {
        let base = super::name(k, id, &const_names);
        if varying[id.index()] {
            format!("{base}[{l}]")
        } else {
            base
        }
    };
    let m = math.prefix();
    for (id, v) in &sched.constants {
        writeln!(out, "    let {}: f64 = {v:?};", at(*id, 0))?;
    }
    let trig = super::rust::TRIG;
    // (One angle per call: the lanes already fill the vector registers.)
    for (&id, call) in sched.statements.iter().zip(super::trig_calls(k, &sched.statements, false)) {
        match call {
            Trig::No => {}
            Trig::Bound => continue,
            Trig::Call(angles) => {
                let [s, c] = angles[0].bound(|n| super::name(k, n, &const_names));
                let angle = angles[0].angle;
                let a = super::name(k, angle, &const_names);
                if varying[angle.index()] {
                    writeln!(out, "    let ({s}, {c}): ([f64; {lanes}], [f64; {lanes}]) = {trig}sincos_lanes({a});")?;
                } else {
                    writeln!(out, "    let ({s}, {c}): (f64, f64) = {trig}sincos({a});")?;
                }
                continue;
            }
        }
        let lane_rhs = |l: usize| match k.graph.node(id) {
            Node::Add(a, b) => format!("{} + {}", at(a, l), at(b, l)),
            Node::Sub(a, b) => format!("{} - {}", at(a, l), at(b, l)),
            Node::Mul(a, b) => format!("{} * {}", at(a, l), at(b, l)),
            Node::Neg(a) => format!("-{}", at(a, l)),
            Node::Recip(a) => format!("1.0 / {}", at(a, l)),
            Node::Sqrt(a) => format!("{m}sqrt({})", at(a, l)),
            Node::Powi(a, n) => {
                let x = at(a, l);
                let mut e = x.clone();
                for _ in 1..n {
                    e = format!("{e} * {x}");
                }
                e
            }
            Node::Sin(_) | Node::Cos(_) => unreachable!("printed as sincos calls above"),
            Node::Const(_) | Node::Sym(_) => unreachable!("schedule holds operations only"),
        };
        let name = format!("t{}", id.index());
        if varying[id.index()] {
            let elems: Vec<String> = (0..lanes).map(lane_rhs).collect();
            writeln!(
                out,
                "    let {name}: [f64; {lanes}] = [{}];",
                elems.join(", ")
            )?;
        } else {
            writeln!(out, "    let {name}: f64 = {};", lane_rhs(0))?;
        }
    }
    for o in &k.outputs {
        for (i, &id) in o.nodes.iter().enumerate() {
            let v = super::name(k, id, &const_names);
            let rhs = if varying[id.index()] {
                v
            } else {
                format!("[{v}; {lanes}]")
            };
            writeln!(out, "    {}[{i}] = {rhs}; /* {} */", o.name, o.labels[i])?;
        }
    }
    Ok(())
}
