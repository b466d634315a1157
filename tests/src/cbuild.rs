//! Building C against librps3 from inside `cargo test`: the library's release artefacts, and
//! C programs compiled with the strict flags by the compiler the `cc` crate finds.
//!
//! librps3 is built by a nested `cargo build -p rps3-ffi --release` with a target directory
//! of its own (`<target>/c-harness`): the outer `cargo test` holds the lock on its own target
//! directory while the tests run, and a nested build there would wait for it forever.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The strict flags: every C file of the project compiles cleanly with them.
pub const STRICT_C_FLAGS: [&str; 5] = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror"];

/// Where the release build of rps3-ffi put its artefacts (the static library in its shipped
/// form).
#[derive(Debug, Clone)]
pub struct FfiArtifacts {
    /// Holds `rps3.h`.
    pub include_dir: PathBuf,
    /// Holds `librps3.so` (or `.dylib`; the nested build's `librps3.a` is the raw one, see
    /// `static_lib`).
    pub lib_dir: PathBuf,
    /// The shipped archive (`crate::package::package_static`).
    pub static_lib: PathBuf,
    pub shared_lib: PathBuf,
}

/// The target directory of the running test binary (it lives in `<target>/<profile>/deps`;
/// cargo marks the target directory with `CACHEDIR.TAG`), so that the nested build follows
/// `CARGO_TARGET_DIR` and stays under it; `<repo>/target` when that cannot be found.
pub fn outer_target_dir() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|exe| {
            exe.ancestors()
                .find(|d| d.join("CACHEDIR.TAG").is_file())
                .map(Path::to_path_buf)
        })
        .unwrap_or_else(|| crate::repo_root().join("target"))
}

/// The SONAME of librps3 (ffi/build.rs): the file name a program linked against it loads.
pub const SONAME: &str = "librps3.so.0";

/// Installs the shared library `lib` into `dir` as a distribution holds it: the file
/// `librps3.so.0` (the SONAME) and the link-time name `librps3.so` as a symbolic link to it.
/// Elsewhere than Linux, the file under its own name.
pub fn install_shared(lib: &Path, dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let name = shared_lib_name();
    if !cfg!(target_os = "linux") {
        let to = dir.join(name);
        std::fs::copy(lib, &to).map_err(|e| format!("copy {} -> {}: {e}", lib.display(), to.display()))?;
        return Ok(to);
    }
    let real = dir.join(SONAME);
    std::fs::copy(lib, &real).map_err(|e| format!("copy {} -> {}: {e}", lib.display(), real.display()))?;
    symlink(SONAME, &dir.join(name))?;
    Ok(dir.join(name))
}

/// `link` -> `target` (relative), replacing whatever `link` was.
#[cfg(unix)]
fn symlink(target: &str, link: &Path) -> Result<(), String> {
    if std::fs::symlink_metadata(link).is_ok() {
        std::fs::remove_file(link).map_err(|e| format!("{}: {e}", link.display()))?;
    }
    std::os::unix::fs::symlink(target, link).map_err(|e| format!("symlink {} -> {target}: {e}", link.display()))
}

#[cfg(not(unix))]
fn symlink(target: &str, link: &Path) -> Result<(), String> {
    let from = link.parent().map_or_else(|| PathBuf::from(target), |d| d.join(target));
    std::fs::copy(&from, link).map(drop).map_err(|e| format!("copy {} -> {}: {e}", from.display(), link.display()))
}

fn shared_lib_name() -> &'static str {
    if cfg!(target_os = "macos") {
        "librps3.dylib"
    } else {
        "librps3.so"
    }
}

/// The librps3 to test: the distribution folder named by `RPS3_DIST` (as `cargo xtask test`
/// builds it: `include/rps3.h`, `lib/librps3.{so,a}`), so that the shipped files themselves
/// are tested; otherwise a nested release build, done once per test process.
pub fn ffi_artifacts() -> Result<&'static FfiArtifacts, String> {
    static BUILT: OnceLock<Result<FfiArtifacts, String>> = OnceLock::new();
    BUILT
        .get_or_init(|| match std::env::var_os("RPS3_DIST") {
            Some(dist) => dist_artifacts(Path::new(&dist)),
            None => build_ffi(),
        })
        .as_ref()
        .map_err(Clone::clone)
}

fn dist_artifacts(dist: &Path) -> Result<FfiArtifacts, String> {
    let lib_dir = dist.join("lib");
    let artifacts = FfiArtifacts {
        include_dir: dist.join("include"),
        static_lib: lib_dir.join("librps3.a"),
        shared_lib: lib_dir.join(shared_lib_name()),
        lib_dir,
    };
    check_present(&artifacts, "RPS3_DIST")?;
    Ok(artifacts)
}

fn check_present(a: &FfiArtifacts, origin: &str) -> Result<(), String> {
    for f in [&a.static_lib, &a.shared_lib, &a.include_dir.join("rps3.h")] {
        if !f.is_file() {
            return Err(format!(
                "{} is missing (librps3 from {origin})",
                f.display()
            ));
        }
    }
    Ok(())
}

fn build_ffi() -> Result<FfiArtifacts, String> {
    let root = crate::repo_root();
    let target_dir = outer_target_dir().join("c-harness");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(&cargo)
        .args(["build", "--release", "-p", "rps3-ffi", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", &target_dir)
        .output()
        .map_err(|e| format!("cannot run {cargo:?} to build rps3-ffi: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "`cargo build --release -p rps3-ffi` failed ({}):\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let lib_dir = target_dir.join("release");
    // cargo writes librps3.so, whose SONAME is librps3.so.0: the name programs linked
    // against it load, so it must exist beside it.
    if cfg!(target_os = "linux") {
        symlink(shared_lib_name(), &lib_dir.join(SONAME))?;
    }
    // The archive as it is shipped (crate::package), as `cargo xtask dist` makes it.
    let packaged = target_dir.join("packaged").join("librps3.a");
    crate::package::package_static(&lib_dir.join("librps3.a"), &packaged)?;
    let artifacts = FfiArtifacts {
        include_dir: root.join("ffi").join("include"),
        static_lib: packaged,
        shared_lib: lib_dir.join(shared_lib_name()),
        lib_dir,
    };
    for f in [
        &artifacts.static_lib,
        &artifacts.shared_lib,
        &artifacts.include_dir.join("rps3.h"),
    ] {
        if !f.is_file() {
            return Err(format!(
                "the rps3-ffi build did not produce {}",
                f.display()
            ));
        }
    }
    Ok(artifacts)
}

/// How a C program is linked.
#[derive(Debug, Clone)]
pub enum Link<'a> {
    /// Against `librps3.a` (plus the system libraries the Rust standard library needs).
    Static(&'a FfiArtifacts),
    /// Against `librps3.so`, found at run time through an rpath.
    Shared(&'a FfiArtifacts),
    /// Only the given sources (e.g. the standalone generated C kernel).
    None,
}

/// One C program to build: sources, include directories, language, link mode.
#[derive(Debug, Clone)]
pub struct CProgram<'a> {
    pub sources: Vec<PathBuf>,
    pub include_dirs: Vec<PathBuf>,
    pub link: Link<'a>,
    /// Compile as C++ (the header's `extern "C"` check) instead of C99.
    pub cplusplus: bool,
    pub output: PathBuf,
}

fn cc_build(cplusplus: bool) -> cc::Build {
    let mut b = cc::Build::new();
    b.target(env!("RPS3_TESTS_TARGET"))
        .host(env!("RPS3_TESTS_HOST"))
        .opt_level(2)
        .debug(false)
        .cargo_metadata(false)
        .cpp(cplusplus);
    b
}

impl CProgram<'_> {
    /// Compiles and links; the error carries the compiler's full output.
    pub fn build(&self) -> Result<PathBuf, String> {
        let compiler = cc_build(self.cplusplus)
            .try_get_compiler()
            .map_err(|e| format!("no C compiler: {e}"))?;
        let mut cmd = compiler.to_command();
        if self.cplusplus {
            cmd.args([
                "-std=c++11",
                "-pedantic",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-x",
                "c++",
            ]);
        } else {
            cmd.args(STRICT_C_FLAGS);
        }
        for dir in &self.include_dirs {
            cmd.arg("-I").arg(dir);
        }
        cmd.args(&self.sources);
        if self.cplusplus {
            // Anything after this is a library or object, not C++ source.
            cmd.args(["-x", "none"]);
        }
        match &self.link {
            Link::Static(a) => {
                cmd.arg(&a.static_lib);
                cmd.args(rps3::NATIVE_STATIC_LIBS.split_whitespace());
                cmd.arg("-pthread");
            }
            Link::Shared(a) => {
                cmd.arg("-L").arg(&a.lib_dir).arg("-lrps3");
                cmd.arg(format!("-Wl,-rpath,{}", a.lib_dir.display()));
                cmd.arg("-pthread");
            }
            Link::None => {
                cmd.arg("-pthread");
            }
        }
        cmd.arg("-lm").arg("-o").arg(&self.output);
        let out = cmd
            .output()
            .map_err(|e| format!("cannot run the C compiler {cmd:?}: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "compiling {} failed:\n{:?}\n{}{}",
                self.output.display(),
                cmd,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        Ok(self.output.clone())
    }
}

/// A fresh directory under the outer target directory for one test's programs and files.
pub fn work_dir(name: &str) -> Result<PathBuf, String> {
    let dir = outer_target_dir().join("c-harness").join("work").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// Runs a built program; returns its standard output, or an error with both outputs.
///
/// `cargo test` puts `<target>/debug/deps` on `LD_LIBRARY_PATH`, and that directory holds
/// the debug `librps3.so` that rps3-tests links as a dependency; the loader searches
/// `LD_LIBRARY_PATH` before the program's run path, so the variable is removed: a program
/// linked against the release library must run against it.
pub fn run(program: &Path, args: &[&Path]) -> Result<String, String> {
    let out = command(program)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        return Err(format!(
            "{} failed ({}):\n{stdout}{}",
            program.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(stdout)
}

/// A command for a built C program, with the library search path of `cargo test` removed
/// (see [`run`]).
pub fn command(program: &Path) -> Command {
    let mut cmd = Command::new(program);
    cmd.env_remove("LD_LIBRARY_PATH")
        .env_remove("DYLD_LIBRARY_PATH")
        .env_remove("DYLD_FALLBACK_LIBRARY_PATH");
    cmd
}

/// The folder of the C test programs, `tests/c`.
pub fn c_dir() -> PathBuf {
    crate::repo_root().join("tests").join("c")
}

/// Checks the summary line the C test programs print last, `<prefix>N checks, 0 failures`
/// (possibly followed by a remark): no failure, and at least `min` checks (far fewer than a
/// program makes today means a part of it stopped running). Returns N.
pub fn assert_summary(stdout: &str, prefix: &str, min: u64) -> u64 {
    let last = stdout.lines().last().unwrap_or_default();
    let checks: u64 = last
        .strip_prefix(prefix)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no summary line \"{prefix}N checks, ...\" last in the output:\n{stdout}"));
    let rest = last.strip_prefix(prefix).unwrap_or_default();
    assert!(rest.starts_with(&format!("{checks} checks, 0 failures")), "{last}");
    assert!(checks >= min, "only {checks} checks ran (expected at least {min}):\n{stdout}");
    checks
}
