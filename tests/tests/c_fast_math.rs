//! The standalone C kernel refuses to compile under -ffast-math (and -Ofast,
//! -ffinite-math-only): they let the compiler assume no NaN or infinity, so the finiteness
//! checks its caller owns would silently disappear. `RPS3_ALLOW_FAST_MATH` compiles it
//! knowingly. The kernel tested is the distribution's `c/` with `RPS3_DIST` set, else
//! generated/c.

use std::path::PathBuf;
use std::process::{Command, Output};

fn kernel_dir() -> PathBuf {
    match std::env::var_os("RPS3_DIST") {
        Some(dist) => PathBuf::from(dist).join("c"),
        None => rps3_tests::repo_root().join("generated/c"),
    }
}

fn compile(flags: &[&str]) -> Output {
    let dir = kernel_dir();
    Command::new("cc")
        .args(["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-I"])
        .arg(&dir)
        .args(flags)
        .arg(dir.join("rps3_kernels.c"))
        .arg(rps3_tests::repo_root().join("examples/c/kernel_example.c"))
        .output()
        .expect("a C compiler (cc)")
}

#[test]
fn fast_math_is_refused() {
    for flags in [&["-ffast-math"][..], &["-Ofast"], &["-O2", "-ffinite-math-only"]] {
        let out = compile(flags);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flags:?} compiled");
        assert!(stderr.contains("#error") && stderr.contains("RPS3_ALLOW_FAST_MATH"), "{flags:?}: {stderr}");
    }
}

#[test]
fn the_opt_in_macro_compiles_it_knowingly() {
    for flags in [&["-ffast-math", "-DRPS3_ALLOW_FAST_MATH"][..], &["-O2"]] {
        let out = compile(flags);
        assert!(out.status.success(), "{flags:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
}
