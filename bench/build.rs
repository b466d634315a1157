//! Compiles the C rows of the benchmarks with the same compiler and flags (-O3 through the
//! `cc` crate): the generated C kernel (generated/c/rps3_kernels.c) and the two CasADi peers
//! (target/peer/casadi_peer.c and casadi_structured.c, made by bench/peer/generate.sh). A row whose source does
//! not exist is not compiled; its reason is passed to the crate instead, so the benchmark
//! prints why the row is missing rather than failing to build.

use std::env;
use std::path::{Path, PathBuf};

/// Flags shared by every C row, so that the rows differ only in their source.
fn build(name: &str, source: &Path, include: &Path) {
    cc::Build::new()
        .file(source)
        .include(include)
        .opt_level(3)
        .flag_if_supported("-std=c99")
        // The CasADi output trips some warnings (unused helpers); they are not ours to fix.
        .warnings(false)
        .compile(name);
}

fn row(cfg: &str, env_missing: &str, name: &str, source: PathBuf, missing_reason: String) {
    println!("cargo:rustc-check-cfg=cfg({cfg})");
    println!("cargo:rerun-if-changed={}", source.display());
    if source.is_file() {
        build(name, &source, source.parent().expect("a file has a parent"));
        println!("cargo:rustc-cfg={cfg}");
        println!("cargo:rustc-env={env_missing}=");
    } else {
        println!("cargo:rustc-env={env_missing}={missing_reason}");
    }
}

fn main() {
    let manifest =
        PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let root = manifest
        .parent()
        .expect("bench/ is inside the workspace")
        .to_path_buf();

    // RPS3_KERNEL_C_DIR times another emission of the C kernel (e.g. `rpsgen emit c --out
    // DIR` of a modified generator) against the same rows.
    println!("cargo:rerun-if-env-changed=RPS3_KERNEL_C_DIR");
    let kernel_dir = env::var_os("RPS3_KERNEL_C_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("generated/c"));
    let kernel = kernel_dir.join("rps3_kernels.c");
    row(
        "rps3_c_kernel",
        "RPS3_C_KERNEL_MISSING",
        "rps3_kernels",
        kernel.clone(),
        format!(
            "{} does not exist (run `cargo run -p rpsgen -- emit c --out generated/c`)",
            kernel.display()
        ),
    );

    println!("cargo:rerun-if-env-changed=RPS3_PEER_DIR");
    let peer_dir = env::var_os("RPS3_PEER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/peer"));
    // The two CasADi formulations (bench/peer/generate.sh writes both): the chain as the
    // paper writes it, and the structured one.
    for (cfg, env_missing, name) in [
        (
            "rps3_casadi_peer",
            "RPS3_CASADI_PEER_MISSING",
            "casadi_peer",
        ),
        (
            "rps3_casadi_structured",
            "RPS3_CASADI_STRUCTURED_MISSING",
            "casadi_structured",
        ),
    ] {
        let source = peer_dir.join(format!("{name}.c"));
        let why = format!(
            "{} does not exist (run `bash bench/peer/generate.sh`, which needs python3 and PyPI)",
            source.display()
        );
        row(cfg, env_missing, name, source, why);
    }
}
