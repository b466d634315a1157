//! tests/c/prepared.c (the ABI 0.1 additions from C, C89) compiled with `-std=c89 -pedantic
//! -Wall -Wextra -Werror` and run against the static and the shared librps3.

use std::process::Command;

use rps3_tests::cbuild::{ffi_artifacts, run, work_dir};

fn build_and_run(name: &str, shared: bool) {
    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir(name).unwrap_or_else(|e| panic!("{e}"));
    let exe = dir.join("prepared");
    let mut cc = Command::new("cc");
    cc.args(["-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-I"])
        .arg(&a.include_dir)
        .arg(rps3_tests::repo_root().join("tests/c/prepared.c"));
    if shared {
        cc.arg("-L").arg(&a.lib_dir).arg("-lrps3").arg(format!("-Wl,-rpath,{}", a.lib_dir.display()));
    } else {
        cc.arg(&a.static_lib).args(rps3::NATIVE_STATIC_LIBS.split_whitespace());
    }
    cc.args(["-lm", "-pthread", "-o"]).arg(&exe);
    let out = cc.output().unwrap();
    assert!(out.status.success(), "{cc:?}\n{}", String::from_utf8_lossy(&out.stderr));
    let stdout = run(&exe, &[]).unwrap_or_else(|e| panic!("{e}"));
    let last = stdout.lines().last().unwrap_or_default();
    let checks: u32 = last
        .strip_prefix("prepared: ")
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no summary line:\n{stdout}"));
    assert!(last.contains(" 0 failures") && checks > 200, "{stdout}");
}

#[test]
fn prepared_c_against_the_static_library() {
    build_and_run("prepared-static", false);
}

#[test]
fn prepared_c_against_the_shared_library() {
    build_and_run("prepared-shared", true);
}
