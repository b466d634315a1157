//! Build glue, in the style of rust-analyzer's xtask: `cargo xtask <task>`.
//!
//! - `dist [--out DIR] [--params FILE]`: the main job. Builds everything a user takes away
//!   into one folder (default `dist/`), atomically: built in a sibling temporary folder and
//!   renamed over the old one only when every step succeeded.
//! - `codegen [--check]`: regenerates every committed generated file that is stale (the
//!   emitted kernels, `ffi/include/rps3.h`, `tests/golden/`, `tests/c/outputs.h`:
//!   `rps3_tests::codegen`); with `--check` it writes nothing and fails naming each stale file.
//! - `golden`: the golden part of `codegen` only (`tests/golden/`, from the reference solver).
//! - `test`: every test: `cargo test --workspace`, the distribution build, and the Python
//!   tests (fmpy, MuJoCo) in a project-local virtual environment `.venv`.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use rps3_tests::codegen::Part;

type Result<T> = std::result::Result<T, String>;

const USAGE: &str = "usage: cargo xtask dist [--out DIR] [--params FILE] | cargo xtask test | cargo xtask codegen [--check] | cargo xtask golden";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("dist") => parse_dist(&args[1..]).and_then(|(out, params)| dist(&out, params.as_deref()).map(drop)),
        Some("test") => test(),
        Some("codegen") => match &args[1..] {
            [] => codegen(&Part::ALL),
            [flag] if flag == "--check" => codegen_check(),
            _ => Err(format!("unknown arguments {:?} (expected: cargo xtask codegen [--check])", &args[1..])),
        },
        Some("golden") if args.len() == 1 => codegen(&[Part::Golden]),
        _ => Err(USAGE.into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn parse_dist(args: &[String]) -> Result<(PathBuf, Option<PathBuf>)> {
    let mut out = root().join("dist");
    let mut params = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--out" => out = PathBuf::from(value()?),
            "--params" => params = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown argument {other:?} (expected --out DIR, --params FILE)")),
        }
    }
    Ok((out, params))
}

fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("xtask: running {cmd:?}");
    let status = cmd.status().map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed ({status})"))
    }
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from)
}

fn copy(from: &Path, to: &Path) -> Result<()> {
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::copy(from, to).map_err(|e| format!("copy {} -> {}: {e}", from.display(), to.display()))?;
    Ok(())
}

/// Builds the distribution folder `out`; returns the folder of the build's binaries.
fn dist(out: &Path, params: Option<&Path>) -> Result<PathBuf> {
    // Validate the parameter file first: a bad file must not cost a build.
    let robot = match params {
        Some(p) => rps3_model::Params::load(p).map_err(|e| e.to_string())?,
        None => rps3_model::Params::paper(),
    };
    let release = build_release()?;
    write_folder_atomically(out, |staging| build_into(staging, params, &robot, &release))?;
    eprintln!("xtask: distribution written to {}", out.display());
    Ok(release)
}

/// Fills a sibling temporary folder with `fill` and swaps it in for `out` only when `fill`
/// succeeded (`rps3_atomic::write_folder`: the previous folder is kept until the new one is in
/// place, and put back if the swap fails).
fn write_folder_atomically(out: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    rps3_atomic::write_folder(out, fill).map_err(|e| match e {
        rps3_atomic::FolderError::Fill(e) => e,
        rps3_atomic::FolderError::Io(e) => format!("{}: {e}", out.display()),
    })
}

/// The layout of the distribution folder (documented in README.md):
///
/// ```text
/// bin/rpsgen                          the command
/// forces/paper_trajectory.{csv,svg}   the paper trajectory solved for this robot
/// report/paper_trajectory.html        the design report of the paper trajectory
/// include/rps3.h  lib/librps3.{so,a}  lib/pkgconfig/rps3.pc   the C ABI library
/// c/rps3_kernels.{h,c}                the standalone C99 kernel
/// share/rps3/examples/c/              the C examples (README.md, example.c, cyclic.c, ...)
/// fmu/RPS3InverseDynamics.fmu  fmu/RPS3ForwardDynamics.fmu
/// params.toml                         the robot all of the above was built for
/// ```
fn build_into(dir: &Path, params: Option<&Path>, robot: &rps3_model::Params, release: &Path) -> Result<()> {
    let rpsgen = release.join("rpsgen");
    let mut solve = Command::new(&rpsgen);
    solve.args(["solve", "--paper"]);
    if let Some(p) = params {
        solve.arg("--params").arg(p);
    }
    std::fs::create_dir_all(dir.join("forces")).map_err(|e| e.to_string())?;
    solve.arg("--output").arg(dir.join("forces/paper_trajectory.csv"));
    solve.arg("--plot").arg(dir.join("forces/paper_trajectory.svg"));
    run(&mut solve)?;
    let mut report = Command::new(&rpsgen);
    report.args(["report", "--paper"]);
    if let Some(p) = params {
        report.arg("--params").arg(p);
    }
    std::fs::create_dir_all(dir.join("report")).map_err(|e| e.to_string())?;
    report.arg("--out").arg(dir.join("report/paper_trajectory.html"));
    run(&mut report)?;
    copy(&rpsgen, &dir.join("bin/rpsgen"))?;
    strip(&dir.join("bin/rpsgen"))?;

    let root = root();
    copy(&root.join("ffi/include/rps3.h"), &dir.join("include/rps3.h"))?;
    // lib/librps3.so.0 (the SONAME) and the link-time name lib/librps3.so -> librps3.so.0.
    let shared = rps3_tests::cbuild::install_shared(&release.join("librps3.so"), &dir.join("lib"))?;
    strip(&std::fs::canonicalize(&shared).map_err(|e| format!("{}: {e}", shared.display()))?)?;
    // One pre-linked object with only the rps3_* functions global (rps3_tests::package).
    let archive = rps3_tests::package::package_static(&release.join("librps3.a"), &dir.join("lib/librps3.a"))?;
    eprintln!(
        "xtask: lib/librps3.a: {} rps3_* symbols global, {} bytes (rustc's archive: {} bytes)",
        archive.exports.len(),
        archive.output_bytes,
        archive.input_bytes
    );
    // ${pcfiledir} keeps the folder relocatable: pkg-config resolves it to lib/pkgconfig.
    write(&dir.join("lib/pkgconfig/rps3.pc"), &rps3::pkg_config("${pcfiledir}/../.."))?;
    for name in ["rps3_kernels.h", "rps3_kernels.c"] {
        copy(&root.join("generated/c").join(name), &dir.join("c").join(name))?;
    }
    // The C examples of the README, built from this folder as its link lines show.
    for name in ["README.md", "example.c", "cyclic.c", "kernel_example.c", "closed_loop.c"] {
        copy(&root.join("examples/c").join(name), &dir.join("share/rps3/examples/c").join(name))?;
    }

    // The FMUs' binaries: the C runtime cross-compiled with zig for each platform.
    let binaries = fmu_binaries(&target_dir().join("dist-fmu-c"))?;
    let binaries: Vec<(rps3_fmu::Platform, &Path)> = binaries.iter().map(|(p, f)| (*p, f.as_path())).collect();
    std::fs::create_dir_all(dir.join("fmu")).map_err(|e| e.to_string())?;
    for (kind, name) in [
        (rps3_fmu::FmuKind::Inverse, "RPS3InverseDynamics.fmu"),
        (rps3_fmu::FmuKind::Forward, "RPS3ForwardDynamics.fmu"),
    ] {
        let out = dir.join("fmu").join(name);
        rps3_fmu::write_fmu(kind, &binaries, robot, &out).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    write(&dir.join("params.toml"), &robot.get().to_toml_string())?;
    Ok(())
}

/// The target of the shipped Linux binaries: x86_64 Linux with glibc 2.17 as the oldest C
/// library they load with (RHEL/CentOS 7, Ubuntu 14.04 and later), by cargo-zigbuild, which
/// links against zig's glibc 2.17 symbol stubs. The proc-macro and the build scripts run on
/// the build machine and are built for it as usual (cargo does so for any --target).
const GLIBC_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// The oldest glibc the shipped binaries may need (tests/tests/packaging.rs checks them).
const GLIBC_BASELINE: &str = "2.17";

/// Builds the shipped Rust binaries (rpsgen, librps3) and returns the folder that
/// holds them: with cargo-zigbuild for [`GLIBC_TARGET`] on x86_64 Linux when cargo-zigbuild
/// and zig are found (`.ci/run` installs both: `cargo install cargo-zigbuild`, and zig from
/// PyPI's `ziglang` in `.venv`), else with the host tool chain, whose binaries need the
/// build machine's glibc (a warning says so, and the packaging test fails on them).
fn build_release() -> Result<PathBuf> {
    let packages = ["-p", "rpsgen", "-p", "rps3-ffi"];
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        match zigbuild() {
            Ok(python) => {
                let mut cmd = cargo();
                cmd.args(["zigbuild", "--release", "--target", GLIBC_TARGET]).args(packages);
                if let Some(python) = python {
                    cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", python);
                }
                run(&mut cmd)?;
                let triple = GLIBC_TARGET.split_once(".2.").map_or(GLIBC_TARGET, |(t, _)| t);
                return Ok(target_dir().join(triple).join("release"));
            }
            Err(why) => eprintln!(
                "xtask: warning: {why}: building with the host tool chain, whose binaries need this                  machine's glibc instead of {GLIBC_BASELINE} (install them as .ci/run does)"
            ),
        }
    }
    run(cargo().args(["build", "--release"]).args(packages))?;
    Ok(target_dir().join("release"))
}

/// Whether cargo-zigbuild and a zig are available; `Some(python)` when zig is PyPI's
/// `ziglang` in the project's `.venv` (cargo-zigbuild is told to use that Python).
fn zigbuild() -> Result<Option<PathBuf>> {
    let works = |cmd: &mut Command| cmd.output().map(|o| o.status.success()).unwrap_or(false);
    if !works(Command::new("cargo-zigbuild").arg("--version")) {
        return Err("cargo-zigbuild is not installed (cargo install cargo-zigbuild --locked)".into());
    }
    if let Some(python) = std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH") {
        return Ok(Some(python.into()));
    }
    let venv = root().join(".venv/bin/python");
    if works(Command::new(&venv).args(["-m", "ziglang", "version"])) {
        return Ok(Some(venv));
    }
    if works(Command::new("zig").arg("version")) || works(Command::new("python3").args(["-m", "ziglang", "version"])) {
        return Ok(None);
    }
    Err("no zig found (pip install ziglang into .venv)".into())
}

/// The shipped FMU binaries: `rps3_fmu::sources::C_FLAGS` (the flags of every build of the
/// runtime, as fmu/build.rs compiles the test library; only the `fmi2*` functions visible,
/// `RPS3_FMI2_EXPORT`: default visibility, `__declspec(dllexport)` on Windows) and these:
/// a shared library, stripped (`-s`).
const FMU_LINK_FLAGS: &[&str] = &["-shared", "-fPIC", "-s"];

/// The oldest macOS the darwin64 binary loads on (LC_BUILD_VERSION minos of both slices;
/// README.md states it).
const MACOS_MIN: &str = "11.0";

/// The FMU binaries: zig target, output file name (`None`: a slice of the universal darwin64
/// file), and the libraries to link.
fn fmu_targets() -> Vec<(String, Option<rps3_fmu::Platform>, &'static str, &'static [&'static str])> {
    use rps3_fmu::Platform::*;
    vec![
        // glibc 2.17, like the Rust binaries (GLIBC_TARGET).
        // -z defs: an unresolved symbol fails the link (a shared object would defer it to dlopen).
        (format!("x86_64-linux-gnu.{GLIBC_BASELINE}"), Some(Linux64), "rps3_fmu.so", &["-Wl,-z,defs", "-lm"]),
        ("x86_64-windows-gnu".into(), Some(Win64), "rps3_fmu.dll", &[]),
        (format!("x86_64-macos.{MACOS_MIN}"), None, "rps3_fmu.x86_64.dylib", &[]),
        (format!("aarch64-macos.{MACOS_MIN}"), None, "rps3_fmu.arm64.dylib", &[]),
    ]
}

/// Compiles the C FMU runtime for linux64, win64 and darwin64 with `zig cc` in `work` (from
/// the sources the archives ship, written there first: what is compiled is what ships) and
/// returns the binary of each platform; darwin64 is one universal file of the x86_64 and
/// arm64 slices (`rps3_fmu::universal_macho`: zig has no lipo).
fn fmu_binaries(work: &Path) -> Result<Vec<(rps3_fmu::Platform, PathBuf)>> {
    let sources = rps3_fmu::sources::files()?;
    let _ = std::fs::remove_dir_all(work);
    let src = work.join("sources");
    std::fs::create_dir_all(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    for (name, text) in &sources {
        std::fs::write(src.join(name), text).map_err(|e| format!("{}: {e}", src.join(name).display()))?;
    }
    let zig = zig_cc().map_err(|why| format!("{why}: the FMU binaries are cross-compiled with zig cc (.ci/run installs it)"))?;
    // The four compiles run side by side, each in a folder of its own (the Windows link
    // writes an import library and the like beside its working directory).
    let mut jobs = Vec::new();
    for (target, platform, name, libs) in fmu_targets() {
        let dir = work.join(&target);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut cmd = zig();
        cmd.args(["cc", "-target", &target]).args(FMU_LINK_FLAGS).args(rps3_fmu::sources::C_FLAGS).arg("-I").arg(&src);
        cmd.args(rps3_fmu::sources::C_FILES.iter().map(|f| src.join(f)));
        cmd.arg("-o").arg(dir.join(name)).args(libs).current_dir(&dir);
        eprintln!("xtask: running {cmd:?}");
        let child = cmd.spawn().map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
        jobs.push((cmd, child, platform, dir.join(name)));
    }
    let mut built = Vec::new();
    let mut slices = Vec::new();
    let mut failed = Vec::new();
    for (cmd, mut child, platform, file) in jobs {
        match child.wait() {
            Ok(s) if s.success() => match platform {
                Some(p) => built.push((p, file)),
                None => slices.push(file),
            },
            Ok(s) => failed.push(format!("{cmd:?} failed ({s})")),
            Err(e) => failed.push(format!("{cmd:?}: {e}")),
        }
    }
    if !failed.is_empty() {
        return Err(failed.join("\n"));
    }
    let bytes: Vec<Vec<u8>> = slices
        .iter()
        .map(|f| std::fs::read(f).map_err(|e| format!("{}: {e}", f.display())))
        .collect::<Result<_>>()?;
    let fat = rps3_fmu::universal_macho(&bytes.iter().map(Vec::as_slice).collect::<Vec<_>>())
        .map_err(|e| format!("the universal darwin64 binary: {e}"))?;
    let dylib = work.join("rps3_fmu.dylib");
    std::fs::write(&dylib, fat).map_err(|e| format!("{}: {e}", dylib.display()))?;
    built.push((rps3_fmu::Platform::Darwin64, dylib));
    Ok(built)
}

/// A maker of `zig` commands: `.venv/bin/python -m ziglang` (PyPI's ziglang, as .ci/run
/// installs it), else a `zig` or `python3 -m ziglang` found on the PATH.
fn zig_cc() -> Result<Box<dyn Fn() -> Command>> {
    let works = |cmd: &mut Command| cmd.output().map(|o| o.status.success()).unwrap_or(false);
    let venv = root().join(".venv/bin/python");
    for python in [venv, PathBuf::from("python3")] {
        if works(Command::new(&python).args(["-m", "ziglang", "version"])) {
            return Ok(Box::new(move || {
                let mut c = Command::new(&python);
                c.args(["-m", "ziglang"]);
                c
            }));
        }
    }
    if works(Command::new("zig").arg("version")) {
        return Ok(Box::new(|| Command::new("zig")));
    }
    Err("no zig found (pip install ziglang into .venv)".into())
}

/// Removes the symbol table and debug information of a shipped binary (the dynamic symbols
/// a shared library exports stay).
fn strip(path: &Path) -> Result<()> {
    run(Command::new(std::env::var_os("RPS3_STRIP").unwrap_or_else(|| "strip".into()))
        .arg("--strip-unneeded")
        .arg(path))
}

fn write(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    rps3_atomic::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Regenerates the stale generated files of `parts` (`rps3_tests::codegen::write`).
fn codegen(parts: &[Part]) -> Result<()> {
    let written = rps3_tests::codegen::write(&root(), parts)?;
    for path in &written {
        eprintln!("xtask: wrote {}", path.display());
    }
    if written.is_empty() {
        eprintln!("xtask: every generated file is up to date");
    }
    Ok(())
}

/// Fails naming every stale generated file; writes nothing.
fn codegen_check() -> Result<()> {
    let stale = rps3_tests::codegen::check(&root(), &Part::ALL)?;
    if stale.is_empty() {
        eprintln!("xtask: every generated file is up to date");
        return Ok(());
    }
    let lines: Vec<String> = stale.iter().map(|s| format!("  {s}")).collect();
    Err(format!("{} stale generated file(s):\n{}", stale.len(), lines.join("\n")))
}

/// The linux64 binary of the distribution's inverse FMU, extracted (both FMUs hold the same
/// library) to `<target>/dist-test-fmu-lib/rps3_fmu.so`.
fn shipped_fmu_lib(dist_dir: &Path) -> Result<PathBuf> {
    let fmu = dist_dir.join("fmu/RPS3InverseDynamics.fmu");
    let bytes = rps3_fmu::read_binary(&fmu, rps3_fmu::Platform::Linux64, rps3_fmu::FmuKind::Inverse)
        .map_err(|e| format!("{}: {e}", fmu.display()))?;
    let lib = target_dir().join("dist-test-fmu-lib/rps3_fmu.so");
    std::fs::create_dir_all(lib.parent().unwrap()).map_err(|e| e.to_string())?;
    std::fs::write(&lib, bytes).map_err(|e| format!("{}: {e}", lib.display()))?;
    Ok(lib)
}

fn test() -> Result<()> {
    let root = root();
    // The distribution first: it is what the Python tests and the packaging tests exercise.
    let dist_dir = target_dir().join("dist-test");
    dist(&dist_dir, None)?;
    // The shipped linux64 FMU binary (zig, glibc 2.17, stripped), which the FMU's ABI tests
    // load instead of the host build of fmu/build.rs.
    let fmu_lib = shipped_fmu_lib(&dist_dir)?;
    // The default members: the benchmarks (criterion, the CasADi peer) are not part of the tests.
    // Both point the tests at what was just built: the FMU ABI tests at the shipped linux64
    // binary, the C harness at the distribution's header and libraries (no second build of
    // librps3).
    run(cargo()
        .args(["test", "--release"])
        .env("RPS3_FMU_LIB", &fmu_lib)
        .env("RPS3_DIST", &dist_dir))?;
    let venv = root.join(".venv");
    let python = venv.join("bin/python");
    if !python.exists() {
        run(Command::new("python3").arg("-m").arg("venv").arg(&venv))?;
    }
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r"])
        .arg(root.join("tests/python/requirements.txt")))?;
    run(Command::new(&python)
        .args(["-m", "pytest", "-q", "tests/python"])
        .current_dir(&root)
        .env("RPS3_DIST", &dist_dir)
        .env("RPSGEN", dist_dir.join("bin/rpsgen")))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::write_folder_atomically;

    #[test]
    fn a_failed_build_keeps_the_previous_folder_and_leaves_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("xtask-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let out = dir.join("dist");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("old.txt"), "the previous distribution").unwrap();

        let failed = write_folder_atomically(&out, |staging| {
            std::fs::write(staging.join("half.txt"), "half of a build").unwrap();
            Err("the build failed half way".into())
        });
        assert_eq!(failed, Err("the build failed half way".to_string()));
        assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "the previous distribution");
        assert!(!out.join("half.txt").exists());
        let entries = |d: &std::path::Path| std::fs::read_dir(d).unwrap().count();
        assert_eq!(entries(&dir), 1, "temporary folders left behind");

        write_folder_atomically(&out, |staging| {
            std::fs::write(staging.join("new.txt"), "complete").map_err(|e| e.to_string())
        })
        .unwrap();
        assert!(!out.join("old.txt").exists());
        assert_eq!(std::fs::read_to_string(out.join("new.txt")).unwrap(), "complete");
        assert_eq!(entries(&dir), 1, "temporary folders left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
