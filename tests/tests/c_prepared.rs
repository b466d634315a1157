//! tests/c/prepared.c (the ABI 0.1 additions from C, C89) compiled with `-std=c89 -pedantic
//! -Wall -Wextra -Werror` and run against the static and the shared librps3; and the cyclic
//! task example (examples/c/cyclic.c, from the distribution's share/rps3/examples/c with
//! `RPS3_DIST` set), whose last forces are the reference solver's.

use std::process::Command;

use rps3_tests::cbuild::{assert_summary, ffi_artifacts, run, work_dir};

fn build(name: &str, source: &std::path::Path, shared: bool) -> std::path::PathBuf {
    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir(name).unwrap_or_else(|e| panic!("{e}"));
    let exe = dir.join("program");
    let mut cc = Command::new("cc");
    cc.args(["-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-I"])
        .arg(&a.include_dir)
        .arg(source);
    if shared {
        cc.arg("-L").arg(&a.lib_dir).arg("-lrps3").arg(format!("-Wl,-rpath,{}", a.lib_dir.display()));
    } else {
        cc.arg(&a.static_lib).args(rps3::NATIVE_STATIC_LIBS.split_whitespace());
    }
    cc.args(["-lm", "-pthread", "-o"]).arg(&exe);
    let out = cc.output().unwrap();
    assert!(out.status.success(), "{cc:?}\n{}", String::from_utf8_lossy(&out.stderr));
    exe
}

fn build_and_run(name: &str, shared: bool) {
    let exe = build(name, &rps3_tests::repo_root().join("tests/c/prepared.c"), shared);
    let stdout = run(&exe, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_summary(&stdout, "prepared: ", 201);
}

#[test]
fn prepared_c_against_the_static_library() {
    build_and_run("prepared-static", false);
}

#[test]
fn prepared_c_against_the_shared_library() {
    build_and_run("prepared-shared", true);
}

#[test]
fn the_cyclic_example_runs_and_ends_at_the_reference_forces() {
    let source = match std::env::var_os("RPS3_DIST") {
        Some(dist) => std::path::PathBuf::from(dist).join("share/rps3/examples/c/cyclic.c"),
        None => rps3_tests::repo_root().join("examples/c/cyclic.c"),
    };
    for shared in [false, true] {
        let exe = build(if shared { "cyclic-shared" } else { "cyclic-static" }, &source, shared);
        let stdout = run(&exe, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(stdout.contains("2000 cycles of 0.001 s, 0 refused"), "{stdout}");
        let want = rps3_reference::inverse_dynamics(&rps3_model::Params::paper(), &rps3_model::paper_state(1.999)).unwrap();
        for (i, w) in want.force.iter().enumerate() {
            let prefix = format!("F{} = ", i + 1);
            let got: f64 = stdout
                .lines()
                .find_map(|l| l.strip_prefix(&prefix))
                .and_then(|v| v.trim_end_matches(" N").parse().ok())
                .unwrap_or_else(|| panic!("no {prefix}in {stdout}"));
            assert!((got - w).abs() <= 1e-9 * w.abs(), "F{}: {got} vs the reference {w}", i + 1);
        }
    }
}
