//! The design outputs of librps3 from C (tests/c/design.c: joint reactions and hydraulic
//! quantities, MODEL.md sections 11 and 12), compiled with the strict C99 flags and run once
//! against the static and once against the shared library.

use rps3_tests::cbuild::{assert_summary, c_dir, ffi_artifacts, run, work_dir, CProgram, FfiArtifacts, Link};

/// design.c prints "design: N checks, 0 failures" last; far fewer checks than it makes
/// today means a part of it stopped running.
const MIN_CHECKS: u64 = 1_000;

fn build_and_run(name: &str, link: fn(&FfiArtifacts) -> Link<'_>) {
    let artifacts = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir(name).unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![c_dir().join("design.c")],
        include_dirs: vec![artifacts.include_dir.clone()],
        link: link(artifacts),
        cplusplus: false,
        output: dir.join("design"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    let scratch = dir.join("scratch");
    std::fs::create_dir_all(&scratch).unwrap();
    let stdout = run(&exe, &[&rps3_tests::repo_root(), &scratch]).unwrap_or_else(|e| panic!("{e}"));
    println!("{stdout}");
    assert_summary(&stdout, "design: ", MIN_CHECKS);
}

#[test]
fn design_outputs_from_c_against_the_static_library() {
    build_and_run("design-static", |a| Link::Static(a));
}

#[test]
fn design_outputs_from_c_against_the_shared_library() {
    build_and_run("design-shared", |a| Link::Shared(a));
}
