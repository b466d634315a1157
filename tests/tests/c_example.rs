//! The C examples of the README: examples/c/example.c compiled with the strict flags against
//! the shared and the static librps3, and through the pkg-config file of the distribution
//! (`rps3::pkg_config`); examples/c/kernel_example.c with the standalone generated kernel.
//! Each is run; the forces they print are MODEL.md's t = 0 checkpoint.

use std::path::{Path, PathBuf};
use std::process::Command;

use rps3_tests::cbuild::{command, ffi_artifacts, run, work_dir, CProgram, Link, STRICT_C_FLAGS};

fn example_c() -> PathBuf {
    rps3_tests::repo_root()
        .join("examples")
        .join("c")
        .join("example.c")
}

fn check_output(stdout: &str) {
    // MODEL.md section 9, t = 0.
    let f_t0 = rps3_model::testing::checkpoints().forces[0].clone();
    assert_eq!(f_t0.t, 0.0);
    for (i, want) in f_t0.force.iter().enumerate() {
        let prefix = format!("F{} = ", i + 1);
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&prefix))
            .unwrap_or_else(|| panic!("no {prefix}in:\n{stdout}"));
        let got: f64 = line[prefix.len()..].trim_end_matches(" N").parse().unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "F{} = {got}, MODEL.md {want}",
            i + 1
        );
    }
}

fn paper_toml() -> PathBuf {
    rps3_tests::repo_root().join("params").join("paper.toml")
}

#[test]
fn example_runs_against_both_libraries() {
    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir("example").unwrap_or_else(|e| panic!("{e}"));
    for (name, link) in [
        ("example-shared", Link::Shared(a)),
        ("example-static", Link::Static(a)),
    ] {
        let exe = CProgram {
            sources: vec![example_c()],
            include_dirs: vec![a.include_dir.clone()],
            link,
            cplusplus: false,
            output: dir.join(name),
        }
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
        check_output(&run(&exe, &[&paper_toml()]).unwrap_or_else(|e| panic!("{e}")));
        // Without an argument: the built-in paper robot, the same forces.
        check_output(&run(&exe, &[]).unwrap_or_else(|e| panic!("{e}")));

        // A missing file: exit status 1, and the message names the file and the status.
        let missing = dir.join("missing.toml");
        let out = command(&exe).arg(&missing).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("missing.toml") && stderr.contains("cannot read the file"),
            "{stderr}"
        );
    }
}

/// A distribution laid out as `cargo xtask dist` does (include/, lib/, lib/pkgconfig/rps3.pc),
/// and the example built from it with nothing but `pkg-config`, shared and `--static`.
#[test]
fn example_builds_through_pkg_config() {
    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let prefix = work_dir("pkg-config-dist").unwrap_or_else(|e| panic!("{e}"));
    let copy = |from: &Path, to: &str| {
        let to = prefix.join(to);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(from, &to)
            .unwrap_or_else(|e| panic!("copy {} -> {}: {e}", from.display(), to.display()));
    };
    copy(&a.include_dir.join("rps3.h"), "include/rps3.h");
    rps3_tests::cbuild::install_shared(&a.shared_lib, &prefix.join("lib")).unwrap_or_else(|e| panic!("{e}"));
    copy(&a.static_lib, "lib/librps3.a");
    std::fs::create_dir_all(prefix.join("lib/pkgconfig")).unwrap();
    std::fs::write(
        prefix.join("lib/pkgconfig/rps3.pc"),
        rps3::pkg_config(prefix.to_str().unwrap()),
    )
    .unwrap();

    let pkg = |args: &[&str]| {
        let out = Command::new("pkg-config")
            .args(args)
            .arg("rps3")
            .env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig"))
            .output()
            .unwrap_or_else(|e| panic!("pkg-config is needed for this test (install it): {e}"));
        assert!(
            out.status.success(),
            "pkg-config {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let cflags = pkg(&["--cflags"]);
    assert!(cflags.contains("include"), "{cflags}");
    let libs = pkg(&["--libs"]);
    let static_libs = pkg(&["--static", "--libs"]);
    assert!(libs.contains("-lrps3"), "{libs}");

    for (name, link_flags, extra) in [
        (
            "shared",
            libs,
            Some(format!("-Wl,-rpath,{}/lib", prefix.display())),
        ),
        ("static", static_libs, None),
    ] {
        let exe = prefix.join(format!("example-{name}"));
        let mut cmd = Command::new("cc");
        cmd.args(STRICT_C_FLAGS)
            .arg(example_c())
            .args(cflags.split_whitespace());
        if name == "static" {
            // Ask the linker for the archive even though the shared library sits beside it.
            cmd.arg("-Wl,-Bstatic").arg("-lrps3").arg("-Wl,-Bdynamic");
            cmd.args(link_flags.split_whitespace().filter(|f| *f != "-lrps3"));
        } else {
            cmd.args(link_flags.split_whitespace());
        }
        cmd.args(extra).arg("-o").arg(&exe);
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{cmd:?}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        check_output(&run(&exe, &[&paper_toml()]).unwrap_or_else(|e| panic!("{e}")));
    }
}

/// The README's second way: the standalone generated kernel compiled straight into the
/// program (examples/c/kernel_example.c + generated/c/rps3_kernels.c, no library).
#[test]
fn kernel_example_runs_with_the_standalone_kernel() {
    let generated = rps3_tests::repo_root().join("generated").join("c");
    let dir = work_dir("kernel-example").unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![
            rps3_tests::repo_root().join("examples/c/kernel_example.c"),
            generated.join("rps3_kernels.c"),
        ],
        include_dirs: vec![generated],
        link: Link::None,
        cplusplus: false,
        output: dir.join("kernel_example"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    check_output(&run(&exe, &[]).unwrap_or_else(|e| panic!("{e}")));
}
