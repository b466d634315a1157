//! The shipped C library as a C build sees it, checked with readelf on the distribution folder
//! when `RPS3_DIST` names one (as `cargo xtask test` does), otherwise on the nested release
//! build of the C tests (`rps3_tests::cbuild`, whose archive is packaged as `cargo xtask
//! dist` packages it):
//!
//! - librps3.a holds one pre-linked object whose only global symbols are the `rps3_*`
//!   functions (the ones librps3.so exports), without debug information or LLVM bitcode, a
//!   few MB in size; a plug-in `.so` built from it exports nothing else;
//! - librps3.so exports only `rps3_*` and has the SONAME librps3.so.0 (in the distribution:
//!   the file `lib/librps3.so.0` and the link `lib/librps3.so` -> `librps3.so.0`);
//! - `cc -static` links through `pkg-config --static --libs rps3` and the program runs;
//! - (the distribution) every shipped Linux binary, `bin/rpsgen`, `lib/librps3.so.0` and the
//!   FMUs' `binaries/linux64/<id>.so` (the C runtime), needs glibc 2.17 at most (the highest
//!   `GLIBC_` version `objdump -T` lists) and is stripped (no `.symtab`, no debug sections).

use std::path::{Path, PathBuf};
use std::process::Command;

use rps3_tests::cbuild::{command, ffi_artifacts, work_dir, FfiArtifacts, SONAME, STRICT_C_FLAGS};
use rps3_tests::package::{global_definitions, section_names};

/// An upper bound on the shipped archive: it is 2.4 MB (rustc's archive: 25 MB).
const MAX_ARCHIVE_BYTES: u64 = 6_000_000;

fn artifacts() -> &'static FfiArtifacts {
    ffi_artifacts().unwrap_or_else(|e| panic!("{e}"))
}

fn dist() -> Option<PathBuf> {
    std::env::var_os("RPS3_DIST").map(PathBuf::from)
}

fn shared_exports() -> Vec<String> {
    global_definitions(&artifacts().shared_lib, true).unwrap_or_else(|e| panic!("{e}"))
}

fn not_rps3(names: &[String]) -> Vec<&String> {
    names.iter().filter(|n| !n.starts_with("rps3_")).collect()
}

#[test]
fn the_static_archive_defines_only_the_rps3_functions() {
    let a = artifacts();
    let globals = global_definitions(&a.static_lib, false).unwrap_or_else(|e| panic!("{e}"));
    let exports = shared_exports();
    println!(
        "{}: {} global symbols, {} bytes",
        a.static_lib.display(),
        globals.len(),
        std::fs::metadata(&a.static_lib).unwrap().len()
    );
    assert!(not_rps3(&globals).is_empty(), "librps3.a has global symbols besides rps3_*: {:?}", not_rps3(&globals));
    assert_eq!(globals, exports, "librps3.a and librps3.so define different rps3_* functions");
    assert!(globals.len() >= 20, "{globals:?}");

    let sections = section_names(&a.static_lib).unwrap_or_else(|e| panic!("{e}"));
    let unwanted: Vec<&String> =
        sections.iter().filter(|s| s.starts_with(".debug") || s.starts_with(".llvm")).collect();
    assert!(unwanted.is_empty(), "librps3.a carries debug information or bitcode: {unwanted:?}");
    let bytes = std::fs::metadata(&a.static_lib).unwrap().len();
    assert!(bytes <= MAX_ARCHIVE_BYTES, "librps3.a is {bytes} bytes (at most {MAX_ARCHIVE_BYTES})");
}

#[test]
fn the_shared_library_exports_only_rps3_and_names_its_abi() {
    let a = artifacts();
    let exports = shared_exports();
    println!("{}: {} exported symbols", a.shared_lib.display(), exports.len());
    assert!(not_rps3(&exports).is_empty(), "librps3.so exports {:?}", not_rps3(&exports));
    for f in ["rps3_inverse_dynamics", "rps3_version_check", "rps3_abi_version", "rps3_params_paper"] {
        assert!(exports.iter().any(|e| e == f), "librps3.so does not export {f}");
    }
    let dynamic = Command::new("readelf").args(["-d", "-W"]).arg(&a.shared_lib).output().unwrap();
    let dynamic = String::from_utf8_lossy(&dynamic.stdout);
    assert!(dynamic.contains(&format!("Library soname: [{SONAME}]")), "no SONAME {SONAME}:\n{dynamic}");

    if let Some(dist) = dist() {
        let lib = dist.join("lib");
        let link = std::fs::read_link(lib.join("librps3.so")).expect("dist/lib/librps3.so is a symbolic link");
        assert_eq!(link, Path::new(SONAME));
        assert!(std::fs::symlink_metadata(lib.join(SONAME)).unwrap().file_type().is_file());
    }
}

/// A PLC runtime plug-in: a shared object of the user's own, with librps3.a linked in. Its
/// dynamic symbols are its own function, the rps3_* functions it pulls in, and nothing of
/// the Rust standard library.
#[test]
fn a_plugin_built_from_the_archive_exports_nothing_of_rust() {
    let a = artifacts();
    let dir = work_dir("packaging-plugin").unwrap_or_else(|e| panic!("{e}"));
    let source = dir.join("plugin.c");
    std::fs::write(
        &source,
        "#include \"rps3.h\"\n\
         int plugin_forces(const double *q, const double *qd, const double *qdd, double *f) {\n\
         \x20   rps3_params p;\n\
         \x20   int s = rps3_params_paper(&p);\n\
         \x20   return s != RPS3_OK ? s : rps3_inverse_dynamics(&p, q, qd, qdd, f);\n\
         }\n",
    )
    .unwrap();
    let plugin = dir.join("plugin.so");
    let out = Command::new("cc")
        .args(STRICT_C_FLAGS)
        .args(["-shared", "-fPIC", "-I"])
        .arg(&a.include_dir)
        .arg(&source)
        .arg(&a.static_lib)
        .args(rps3::NATIVE_STATIC_LIBS.split_whitespace())
        .arg("-o")
        .arg(&plugin)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let exports = global_definitions(&plugin, true).unwrap_or_else(|e| panic!("{e}"));
    // What the linker itself defines in every shared object.
    let linker = ["_init", "_fini", "__bss_start", "_edata", "_end"];
    let foreign: Vec<&String> = exports
        .iter()
        .filter(|n| !n.starts_with("rps3_") && *n != "plugin_forces" && !linker.contains(&n.as_str()))
        .collect();
    println!("plugin.so: {} exported symbols: {exports:?}", exports.len());
    assert!(foreign.is_empty(), "the plug-in re-exports {} symbols of librps3.a: {foreign:?}", foreign.len());
    assert!(exports.iter().any(|n| n == "plugin_forces"));
}

/// The README's static link: `cc -static` with nothing but pkg-config's flags.
#[test]
fn a_fully_static_program_links_through_pkg_config() {
    let a = artifacts();
    let pc_dir = match dist() {
        Some(dist) => dist.join("lib/pkgconfig"),
        None => {
            // A distribution laid out as `cargo xtask dist` does, around the tested files.
            let prefix = work_dir("packaging-prefix").unwrap_or_else(|e| panic!("{e}"));
            std::fs::create_dir_all(prefix.join("include")).unwrap();
            std::fs::copy(a.include_dir.join("rps3.h"), prefix.join("include/rps3.h")).unwrap();
            rps3_tests::cbuild::install_shared(&a.shared_lib, &prefix.join("lib")).unwrap_or_else(|e| panic!("{e}"));
            std::fs::copy(&a.static_lib, prefix.join("lib/librps3.a")).unwrap();
            std::fs::create_dir_all(prefix.join("lib/pkgconfig")).unwrap();
            std::fs::write(prefix.join("lib/pkgconfig/rps3.pc"), rps3::pkg_config("${pcfiledir}/../..")).unwrap();
            prefix.join("lib/pkgconfig")
        }
    };
    let flags = Command::new("pkg-config")
        .args(["--static", "--cflags", "--libs", "rps3"])
        .env("PKG_CONFIG_PATH", &pc_dir)
        .output()
        .unwrap_or_else(|e| panic!("pkg-config is needed for this test: {e}"));
    assert!(flags.status.success(), "{}", String::from_utf8_lossy(&flags.stderr));
    let flags = String::from_utf8(flags.stdout).unwrap();
    assert!(!flags.contains("gcc_s"), "pkg-config --static names libgcc_s, which has no static form: {flags}");

    let dir = work_dir("packaging-static").unwrap_or_else(|e| panic!("{e}"));
    let exe = dir.join("example-static");
    let mut cc = Command::new("cc");
    cc.arg("-static")
        .args(STRICT_C_FLAGS)
        .arg(match dist() {
            // The README's line, from the distribution's own copy of the example.
            Some(dist) => dist.join("share/rps3/examples/c/example.c"),
            None => rps3_tests::repo_root().join("examples/c/example.c"),
        })
        .args(flags.split_whitespace())
        .arg("-o")
        .arg(&exe);
    let out = cc.output().unwrap();
    assert!(out.status.success(), "{cc:?}\n{}", String::from_utf8_lossy(&out.stderr));
    // A static executable has no dynamic section (and so loads no librps3.so).
    let dynamic = Command::new("readelf").arg("-d").arg(&exe).output().unwrap();
    let dynamic = String::from_utf8_lossy(&dynamic.stdout);
    assert!(!dynamic.contains("NEEDED"), "not static:\n{dynamic}");
    let run = command(&exe).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("F1 = 8603.8554432"), "{stdout}");
}

/// The oldest glibc the shipped binaries must load with (xtask's GLIBC_TARGET).
const GLIBC_BASELINE: (u32, u32) = (2, 17);

/// The highest `GLIBC_x.y` version among the dynamic symbols `objdump -T` lists for `file`.
fn max_glibc(file: &Path) -> (u32, u32) {
    let out = Command::new("objdump").arg("-T").arg(file).output().expect("objdump (binutils) is needed");
    assert!(out.status.success(), "objdump -T {}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut max = (0, 0);
    for word in text.split(|c: char| c.is_whitespace() || c == '(' || c == ')') {
        if let Some(v) = word.strip_prefix("GLIBC_") {
            let mut parts = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
            let version = (parts.next().unwrap_or(0), parts.next().unwrap_or(0));
            max = max.max(version);
        }
    }
    max
}

/// The shared objects inside an `.fmu` (a zip archive: `binaries/<platform>/*.so`), extracted
/// into `dir` with Python's zipfile (no zip tool is assumed).
fn fmu_binaries(fmu: &Path, dir: &Path) -> Vec<PathBuf> {
    let script = "import sys, zipfile\n\
                  z = zipfile.ZipFile(sys.argv[1])\n\
                  for n in z.namelist():\n\
                  \x20   if n.startswith('binaries/') and n.endswith('.so'):\n\
                  \x20       print(z.extract(n, sys.argv[2]))\n";
    let out = Command::new("python3").arg("-c").arg(script).arg(fmu).arg(dir).output().expect("python3 is needed");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().lines().map(PathBuf::from).collect()
}

fn stripped(file: &Path) -> bool {
    section_names(file).unwrap_or_else(|e| panic!("{e}")).iter().all(|s| s != ".symtab" && !s.starts_with(".debug"))
}

#[test]
fn every_shipped_binary_needs_at_most_glibc_2_17_and_is_stripped() {
    let Some(dist) = dist() else {
        // Without a distribution there is no shipped binary: check the reader on the host
        // build instead (it needs some glibc, and its version parses).
        let host = max_glibc(&artifacts().shared_lib);
        assert!(host >= (2, 2), "no GLIBC_ version read from the host librps3.so: {host:?}");
        println!("no RPS3_DIST: the host librps3.so needs glibc {}.{} (not a shipped binary)", host.0, host.1);
        return;
    };
    let work = work_dir("packaging-fmu").unwrap_or_else(|e| panic!("{e}"));
    let mut binaries = vec![dist.join("bin/rpsgen"), dist.join("lib").join(SONAME)];
    for fmu in ["RPS3InverseDynamics.fmu", "RPS3ForwardDynamics.fmu"] {
        let found = fmu_binaries(&dist.join("fmu").join(fmu), &work.join(fmu));
        // The C runtime's linux64 library (zig cc for x86_64-linux-gnu.2.17); the win64 and
        // darwin64 binaries beside it are no Linux binaries (fmu/tests/binaries.rs).
        let id = fmu.trim_end_matches(".fmu");
        let expected = work.join(fmu).join(format!("binaries/linux64/{id}.so"));
        assert_eq!(found, [expected], "{fmu}: expected exactly one Linux binary");
        binaries.extend(found);
    }
    let mut report = Vec::new();
    for b in &binaries {
        let v = max_glibc(b);
        report.push(format!("{}: GLIBC_{}.{}, stripped {}", b.display(), v.0, v.1, stripped(b)));
    }
    println!("{}", report.join("\n"));
    for b in &binaries {
        let v = max_glibc(b);
        assert!(
            v <= GLIBC_BASELINE,
            "{} needs glibc {}.{}, above the {}.{} baseline: build the distribution with cargo-zigbuild \
             and zig (`cargo install cargo-zigbuild --locked`, `.venv/bin/pip install ziglang`, as .ci/run does)",
            b.display(),
            v.0,
            v.1,
            GLIBC_BASELINE.0,
            GLIBC_BASELINE.1
        );
        assert!(v >= (2, 2), "{}: no GLIBC_ version found", b.display());
        assert!(stripped(b), "{} is not stripped", b.display());
    }
}
