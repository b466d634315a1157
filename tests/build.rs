//! Passes the target and host triples to the crate, so that the C-building helpers
//! (src/cbuild.rs), which run inside tests rather than in a build script, can configure the
//! `cc` crate for the same target.
//!
//! Builds the static library of tests/tests/c_fmu_checks.rs: the C FMU runtime's parameter and
//! motion files (fmu/c/rps3_fmu_params.c, rps3_fmu_motion.c), the generated kernels and tables
//! (generated/c/) and a test shim (tests/c/fmu_test_shim.c: malloc-based callbacks and flat
//! wrappers), strict C99 and warning-free. Only that test links it (`#[link]` in the test); if
//! the C does not compile, the other tests still build and c_fmu_checks fails with the
//! compiler's message.

use std::path::PathBuf;

include!("../fmu/sources_lists.rs");

fn c_fmu_checks_library() -> Result<(), String> {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap()).join("..");
    let sources = [
        "fmu/c/rps3_fmu_params.c",
        "fmu/c/rps3_fmu_motion.c",
        "generated/c/rps3_kernels.c",
        "generated/c/rps3_fmu_tables.c",
        "tests/c/fmu_test_shim.c",
    ];
    for dir in ["fmu/c", "generated/c"] {
        println!("cargo:rerun-if-changed={}", root.join(dir).display());
    }
    println!("cargo:rerun-if-changed={}", root.join("tests/c/fmu_test_shim.c").display());
    // The flags of every build of the runtime (fmu/src/sources.rs C_FLAGS), but hidden
    // visibility: this static library is linked into the test, not loaded.
    let sources_rs = root.join("fmu/src/sources.rs");
    println!("cargo:rerun-if-changed={}", sources_rs.display());
    let text = std::fs::read_to_string(&sources_rs).map_err(|e| format!("{}: {e}", sources_rs.display()))?;
    let mut b = cc::Build::new();
    b.include(root.join("fmu/c")).include(root.join("generated/c")).opt_level(2).cargo_metadata(false).warnings(false);
    for f in sources_list(&text, "C_FLAGS") {
        if f != "-fvisibility=hidden" && f != "-O2" {
            b.flag(&f);
        }
    }
    for s in sources {
        let path = root.join(s);
        if !path.is_file() {
            return Err(format!("{s} is missing"));
        }
        b.file(path);
    }
    b.try_compile("rps3_c_fmu_checks").map_err(|e| e.to_string())?;
    let out = std::env::var("OUT_DIR").unwrap();
    println!("cargo:rustc-link-search=native={out}");
    Ok(())
}

fn main() {
    for var in ["TARGET", "HOST"] {
        let value = std::env::var(var).expect("cargo sets TARGET and HOST for build scripts");
        println!("cargo:rustc-env=RPS3_TESTS_{var}={value}");
    }
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo::rustc-check-cfg=cfg(rps3_c_fmu_checks)");
    match c_fmu_checks_library() {
        Ok(()) => println!("cargo:rustc-cfg=rps3_c_fmu_checks"),
        Err(e) => {
            println!("cargo:warning=the C FMU runtime's check library was not built: {}", e.lines().next().unwrap_or(""));
            let one_line: String = e.replace(['\n', '\r'], " | ");
            println!("cargo:rustc-env=RPS3_C_FMU_CHECKS_ERROR={one_line}");
        }
    }
}
