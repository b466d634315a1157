//! Properties of the emitted code that the contract asks for: flat, branch-free Rust
//! (no_std-compatible with libm), standalone C with each constant printed once and exactly.

use rps3_codegen::emit::c;
use rps3_codegen::emit::rust::{write_items, Math};
use rps3_codegen::model::all_kernels;
use rps3_codegen::Node;

/// The code without comments (`//` lines and `/* ... */` blocks, also multi-line).
fn strip_comments(src: &str) -> String {
    let mut text = src.to_string();
    while let Some(a) = text.find("/*") {
        let b = text[a..]
            .find("*/")
            .map(|b| a + b + 2)
            .unwrap_or(text.len());
        text.replace_range(a..b, "");
    }
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn idents(src: &str) -> Vec<String> {
    src.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect()
}

#[test]
fn rust_is_flat_and_no_std_with_libm() {
    let kernels = all_kernels();
    let mut src = String::new();
    write_items(&kernels, Math::Libm, &mut src).unwrap();
    let code = strip_comments(&src);
    let words = idents(&code);
    for banned in [
        "for", "if", "while", "loop", "match", "else", "Vec", "Box", "String", "unwrap", "expect",
        "panic", "unsafe", "std", "alloc", "return",
    ] {
        assert!(
            !words.iter().any(|w| w == banned),
            "emitted Rust uses `{banned}`"
        );
    }
    let fns = words.iter().filter(|w| *w == "fn").count();
    assert_eq!(fns, kernels.len());
    // One `let` per scheduled statement and per constant, except the sines and cosines:
    // one `sincos` call for each two angles (all of them are inputs, beta and gamma).
    let lets = words.iter().filter(|w| *w == "let").count();
    let expected: usize = kernels
        .iter()
        .map(|k| {
            let s = k.schedule();
            let mut angles = Vec::new();
            let mut trig = 0;
            for &id in &s.statements {
                if let Node::Sin(a) | Node::Cos(a) = k.graph.node(id) {
                    assert!(matches!(k.graph.node(a), Node::Sym(_)), "{}: an angle that is not an input", k.name);
                    trig += 1;
                    if !angles.contains(&a) {
                        angles.push(a);
                    }
                }
            }
            s.statements.len() - trig + angles.len().div_ceil(2) + s.constants.len()
        })
        .sum();
    assert_eq!(lets, expected);
    // The only calls are sqrt through the chosen path, rps3_trig's sincos and, in the
    // column-wise kernels, a compiler fence after each store (from `core`).
    for (k, body) in kernels.iter().zip(code.split("pub fn ").skip(1)) {
        let (stores, fences) = (body.matches("] = ").count(), body.matches("compiler_fence(").count());
        let outputs: usize = k.outputs.iter().map(|o| o.nodes.len()).sum();
        assert_eq!((fences, stores), (if k.columnwise { outputs } else { 0 }, outputs), "{}", k.name);
    }
    assert!(code.contains("::core::sync::atomic::compiler_fence("), "the fences come from core");
    assert!(code.contains("::libm::sqrt("), "sqrt goes through ::libm");
    assert!(code.contains("::rps3_trig::sincos"), "sin and cos go through ::rps3_trig");
    for w in ["sin", "cos"] {
        assert!(!words.iter().any(|x| x == w), "a lone {w} call");
    }
}

#[test]
fn c_is_standalone_and_prints_each_constant_once_exactly() {
    let kernels = all_kernels();
    let mut src = String::new();
    c::write_source(&kernels, "generated/c", &mut src).unwrap();
    let mut hdr = String::new();
    c::write_header(&kernels, "generated/c", &mut hdr).unwrap();
    for text in [&src, &hdr] {
        assert!(text.lines().next().unwrap().contains("do not edit"));
        let includes: Vec<&str> = text.lines().filter(|l| l.starts_with("#include")).collect();
        assert!(
            includes.iter().all(|l| [
                "#include <math.h>",
                "#include <stdint.h>",
                "#include <string.h>",
                "#include \"rps3_kernels.h\""
            ]
            .contains(l)),
            "{includes:?}"
        );
        // The kernels and their sincos are branch-free; the workspace check after them (the
        // last function, not a kernel) compares and returns early by design. The one
        // `static` is the sincos (file-local: not part of the ABI).
        let kernels_only = text.split("int rps3_kernel_workspace(").next().unwrap();
        let kernels_only = kernels_only
            .replacen("static inline void rps3_kernel_sincos(", "void rps3_kernel_sincos(", 1)
            .replacen("static RPS3_KERNEL_NOINLINE void rps3_kernel_sincos2(", "void rps3_kernel_sincos2(", 1);
        // Preprocessor conditionals (the source's `#if` choosing `restrict`) are not branches.
        let code: String = strip_comments(&kernels_only)
            .lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .map(|l| format!("{l}\n"))
            .collect();
        let words = idents(&code);
        for banned in [
            "malloc", "free", "static", "for", "if", "while", "goto", "printf", "sin", "cos",
        ] {
            assert!(
                !words.iter().any(|w| w == banned),
                "emitted C uses `{banned}`"
            );
        }
    }
    // `restrict` only in the column-wise kernels' definitions: the header stays C++-clean.
    assert!(!idents(&strip_comments(&hdr)).iter().any(|w| w == "restrict"), "restrict in the header");
    for k in &kernels {
        let def = src.lines().find(|l| l.starts_with(&format!("void rps3_kernel_{}(", k.name))).unwrap();
        assert_eq!(def.contains("RPS3_KERNEL_RESTRICT"), k.columnwise, "{def}");
    }
    // Every exported symbol is prefixed.
    for line in src.lines().filter(|l| l.starts_with("void ") || l.starts_with("int ")) {
        assert!(line.starts_with("void rps3_kernel_") || line.starts_with("int rps3_kernel_"), "{line}");
    }
    assert!(src.contains("int rps3_kernel_workspace(const double limits[12]"));
    // Constants: one declaration per distinct value per kernel, and the printed text parses
    // back to the very same f64.
    for (k, body) in kernels.iter().zip(src.split("\nvoid ").skip(1)) {
        let mut seen = std::collections::HashSet::new();
        for line in body
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("const double k"))
        {
            let v = line.split(" = ").nth(1).unwrap().trim_end_matches(';');
            assert!(
                seen.insert(v.to_string()),
                "{}: constant {v} printed twice",
                k.name
            );
            let parsed: f64 = v.parse().unwrap();
            let bits = parsed.to_bits();
            assert!(
                k.graph.nodes().contains(&Node::Const(bits)),
                "{}: {v} does not round-trip",
                k.name
            );
        }
        assert_eq!(seen.len(), k.schedule().constants.len());
    }
}
