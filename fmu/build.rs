//! Builds the C FMU runtime (fmu/c/ and generated/c/) for the crate and its tests:
//!
//! - `$OUT_DIR/sources_embedded.rs`: every file that `src/sources.rs` lists, with its text
//!   (`include_str!`), for the packager's `sources/` folder and `cargo xtask dist`;
//! - `$OUT_DIR/librps3_fmu_c.so`: the C files compiled with the system C compiler into one
//!   shared library, strict C99 and warning-free as shipped, whose path the ABI tests get as
//!   `env!("RPS3_FMU_C_LIB")` (the shipped binaries are built by `cargo xtask dist` with zig).
//!
//! A listed file that is missing fails the build. A compile error does not (the crate
//! generates the runtime's tables and must build to repair them): it is kept in
//! `$OUT_DIR/librps3_fmu_c.error` (`RPS3_FMU_C_LIB_ERROR`) and the tests report it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

include!("sources_lists.rs");

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    let dirs = [manifest.join("c"), manifest.join("../generated/c")];
    println!("cargo:rerun-if-changed=src/sources.rs");
    println!("cargo:rerun-if-changed=sources_lists.rs");
    // A file appearing in either folder reruns this script.
    for d in &dirs {
        println!("cargo:rerun-if-changed={}", d.display());
    }
    let sources_rs = std::fs::read_to_string(manifest.join("src/sources.rs")).expect("read src/sources.rs");
    let c_files = sources_list(&sources_rs, "C_FILES");
    let flags = sources_list(&sources_rs, "C_FLAGS");
    let h_files = sources_list(&sources_rs, "H_FILES");
    assert!(!c_files.is_empty() && !h_files.is_empty(), "src/sources.rs: empty C_FILES or H_FILES");

    let locate = |name: &str| -> Option<PathBuf> {
        let found: Vec<PathBuf> = dirs.iter().map(|d| d.join(name)).filter(|p| p.is_file()).collect();
        assert!(found.len() <= 1, "{name} is in both fmu/c/ and generated/c/: {found:?}");
        found.into_iter().next().map(|p| p.canonicalize().expect("canonical path"))
    };
    let mut embedded = String::from("/// Written by fmu/build.rs.\npub(crate) const EMBEDDED: &[(&str, Option<&str>)] = &[\n");
    let mut missing = Vec::new();
    let mut c_paths = Vec::new();
    for name in c_files.iter().chain(&h_files) {
        match locate(name) {
            Some(path) => {
                println!("cargo:rerun-if-changed={}", path.display());
                writeln!(embedded, "    ({name:?}, Some(include_str!({:?}))),", path.display().to_string()).unwrap();
                if c_files.contains(name) {
                    c_paths.push(path);
                }
            }
            None => {
                writeln!(embedded, "    ({name:?}, None),").unwrap();
                missing.push(name.as_str());
            }
        }
    }
    embedded.push_str("];\n");
    std::fs::write(out.join("sources_embedded.rs"), embedded).expect("write sources_embedded.rs");

    let lib = out.join("librps3_fmu_c.so");
    let error = out.join("librps3_fmu_c.error");
    println!("cargo:rustc-env=RPS3_FMU_C_LIB={}", lib.display());
    println!("cargo:rustc-env=RPS3_FMU_C_LIB_ERROR={}", error.display());
    let _ = std::fs::remove_file(&lib);
    let _ = std::fs::remove_file(&error);
    assert!(missing.is_empty(), "src/sources.rs lists files that are in neither fmu/c/ nor generated/c/: {}", missing.join(", "));
    // A compile error does not fail this build: the crate is also the generator of
    // generated/c/rps3_fmu_tables.{h,c} (`cargo xtask codegen`), which must run to repair
    // stale tables. The error is kept in $OUT_DIR, and the tests that load the library fail
    // with it (fmu/tests/common/mod.rs), as does packaging (xtask builds with the same flags).
    if let Err(why) = compile(&dirs, &c_paths, &flags, &lib) {
        println!("cargo:warning=the C FMU runtime does not compile (the ABI tests will fail with the message)");
        std::fs::write(&error, why).expect("write the compile error");
    }
}

fn compile(include: &[PathBuf], sources: &[PathBuf], flags: &[String], lib: &Path) -> Result<(), String> {
    let compiler = cc::Build::new().cargo_metadata(false).cargo_warnings(false).get_compiler();
    let mut cmd: Command = compiler.to_command();
    cmd.args(["-shared", "-fPIC", "-Wl,-z,defs"]).args(flags);
    for d in include {
        cmd.arg("-I").arg(d);
    }
    cmd.args(sources).arg("-o").arg(lib).arg("-lm");
    let output = cmd.output().map_err(|e| format!("cannot run the C compiler {cmd:?}: {e}"))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "the C FMU runtime does not compile:\n{cmd:?}\n{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        ))
    }
}
