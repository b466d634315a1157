//! The Rust emitter: flat kernels, one `let` per statement, no loops, branches,
//! allocation or panics; only float arithmetic, sqrt through a chosen path, and
//! `rps3_trig::sincos` (branch-free, `no_std`) for the sine and cosine of each angle.

use std::fmt::{self, Write};

use super::{command, write_body, Syntax};
use crate::hoist::PREPARED;
use crate::kernel::Kernel;

pub const FILE_NAME: &str = "kernels.rs";

/// The path of the sine and cosine in the emitted Rust (a dependency of every crate that
/// expands the kernels, `no_std` and without dependencies of its own).
pub const TRIG: &str = "::rps3_trig::";

/// One `sincos` statement: `rps3_trig::sincos` for one angle, its two-lane form for two.
fn sincos_call(names: &[[String; 3]]) -> String {
    match names {
        [[a, s, c]] => format!("let ({s}, {c}): (f64, f64) = {TRIG}sincos({a});"),
        [[a0, s0, c0], [a1, s1, c1]] => {
            format!("let ([{s0}, {s1}], [{c0}, {c1}]): ([f64; 2], [f64; 2]) = {TRIG}sincos2({a0}, {a1});")
        }
        _ => unreachable!("one or two angles per call"),
    }
}

/// The compiler fence after each store of a column-wise kernel (`core`: `no_std` builds have it).
const FENCE: &str = "::core::sync::atomic::compiler_fence(::core::sync::atomic::Ordering::SeqCst);";

/// Where sqrt comes from in the emitted Rust.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Math {
    /// The inherent `f64` methods (needs std).
    Std,
    /// The `libm` crate, for `no_std` builds.
    Libm,
}

impl Math {
    pub(crate) fn prefix(self) -> &'static str {
        match self {
            Math::Std => "::std::primitive::f64::",
            Math::Libm => "::libm::",
        }
    }
}

/// Kernels up to this many operations are marked `#[inline]`, larger ones `#[inline(never)]`.
pub const INLINE_MAX_OPS: usize = 2000;

/// The Rust name of a kernel function.
pub fn fn_name(k: &Kernel) -> String {
    format!("{}_kernel", k.name)
}

/// The kernels as Rust items (what the proc-macro expands to).
pub fn write_items(kernels: &[Kernel], math: Math, out: &mut dyn Write) -> fmt::Result {
    let syn = Syntax {
        decl: "let ",
        ty: ": f64",
        math: math.prefix().to_string(),
        sincos: sincos_call,
        indent: "    ",
        // Each output stored as soon as it is computed (`&mut` outputs cannot overlap the
        // inputs), so that it need not stay live to the end: callgrind, raw inverse kernel
        // 1,362 -> 1,332 instructions, forward 1,639 -> 1,629, the dispatched forward
        // 1,226 -> 1,174, the linearization 5,766 -> 5,747.
        early_stores: true,
    };
    for k in kernels {
        let mut args: Vec<String> = k
            .inputs
            .iter()
            .map(|i| format!("{}: &[f64; {}]", i.name, i.symbols.len()))
            .collect();
        args.extend(
            k.outputs
                .iter()
                .map(|o| format!("{}: &mut [f64; {}]", o.name, o.nodes.len())),
        );
        writeln!(out, "/// {}", k.doc)?;
        writeln!(out, "///")?;
        for i in &k.inputs {
            writeln!(out, "/// `{}`: {}.", i.name, i.labels.join(", "))?;
        }
        for o in &k.outputs {
            writeln!(out, "/// `{}` (written): {}.", o.name, o.labels.join(", "))?;
        }
        let unread: Vec<String> = k
            .inputs
            .iter()
            .flat_map(|i| {
                i.symbols
                    .iter()
                    .zip(&i.labels)
                    .filter(|(s, _)| !k.reads(**s))
                    .map(move |(_, l)| format!("{}.{l}", i.name))
            })
            .collect();
        if !unread.is_empty() {
            writeln!(out, "///")?;
            writeln!(
                out,
                "/// Not read (see the C header): {}.",
                unread.join(", ")
            )?;
        }
        writeln!(out, "///")?;
        writeln!(
            out,
            "/// {}. Branch-free; the caller checks the outputs.",
            k.op_counts()
        )?;
        writeln!(
            out,
            "#[allow(clippy::all, clippy::pedantic, unused_parens)]"
        )?;
        // The derivative kernels (thousands of statements) are not inlined into their callers:
        // nothing is gained, and a caller built with debug info would hand LLVM's debug-info
        // pass a function it overflows its stack on.
        let inline = if k.op_counts().total() <= INLINE_MAX_OPS { "#[inline]" } else { "#[inline(never)]" };
        writeln!(out, "{inline}")?;
        writeln!(out, "pub fn {}({}) {{", fn_name(k), args.join(", "))?;
        // In the column-wise kernels each store is followed by a compiler fence, so that it
        // stays where the schedule put it. Without, LLVM's straight-line vectoriser pairs the
        // stores of neighbouring outputs, which there come from different derivative passes
        // (the linearization's 62 outputs: 24 paired stores), keeps the first of each pair
        // live until the second is computed, and packs what feeds them, with 344 shuffles and
        // a 4.5 KB stack frame. With the fences (which emit no instruction) nothing is packed:
        // callgrind, linearization 4,719 -> 4,589 instructions, frame 2.4 KB, and 480-540 ->
        // 280-310 ns; the Jacobians 440-490 -> 250-280 ns (best of 15 in one process, in two
        // code placements, AMD EPYC, 2026-12-24). The tangent kernels, whose neighbouring
        // outputs come from one pass, ran 3 to 6 % slower with them, and have none.
        let fence = if k.columnwise { format!(" {FENCE}") } else { String::new() };
        write_body(k, &syn, out, &|a, i, v| format!("{a}[{i}] = {v};{fence}"))?;
        writeln!(out, "}}")?;
        writeln!(out)?;
        // The length of a prepared array, for the caller's storage (the C header's
        // RPS3_KERNEL_<NAME>_PREPARE_PRE_LEN).
        for o in k.outputs.iter().filter(|o| o.name == PREPARED) {
            let base = k.name.trim_end_matches("_prepare").to_uppercase();
            writeln!(out, "/// Values in the prepared array of [`{}`] (written by [`{}`]).", fn_name(k).replace("_prepare_", "_prepared_"), fn_name(k))?;
            writeln!(out, "pub const {base}_PRE_LEN: usize = {};", o.nodes.len())?;
            writeln!(out)?;
        }
    }
    Ok(())
}

/// The readable file `generated/rust/kernels.rs`.
pub fn write_file(kernels: &[Kernel], math: Math, dir: &str, out: &mut dyn Write) -> fmt::Result {
    writeln!(
        out,
        "// Generated by `{}`; do not edit.",
        command("rust", dir)
    )?;
    writeln!(
        out,
        "// The same items that `rps3_codegen_macro::kernels!` expands to."
    )?;
    writeln!(out)?;
    write_items(kernels, math, out)
}
