//! The C harness of tests/c (harness.c + golden.c), compiled with the strict flags and run
//! once against the static and once against the shared librps3, plus the header compiled as
//! C++ and linked, and the standalone generated C kernel through kernel_harness.c. See
//! tests/c/README.md for the same builds by hand.

use rps3_tests::cbuild::{assert_summary, c_dir, ffi_artifacts, run, work_dir, CProgram, FfiArtifacts, Link};

/// The harness prints "harness: N checks, 0 failures" last; far fewer checks than it makes
/// today means a part of it stopped running.
const MIN_CHECKS: u64 = 50_000;

fn build_and_run(name: &str, link: fn(&FfiArtifacts) -> Link<'_>) {
    let artifacts = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir(name).unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![c_dir().join("harness.c"), c_dir().join("golden.c")],
        include_dirs: vec![artifacts.include_dir.clone(), c_dir()],
        link: link(artifacts),
        cplusplus: false,
        output: dir.join("harness"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    let scratch = dir.join("scratch");
    std::fs::create_dir_all(&scratch).unwrap();
    let stdout = run(&exe, &[&rps3_tests::repo_root(), &scratch]).unwrap_or_else(|e| panic!("{e}"));
    println!("{stdout}");
    assert_summary(&stdout, "harness: ", MIN_CHECKS);
}

#[test]
fn harness_against_the_static_library() {
    build_and_run("harness-static", |a| Link::Static(a));
}

#[test]
fn harness_against_the_shared_library() {
    build_and_run("harness-shared", |a| Link::Shared(a));
}

/// The standalone generated C kernel (generated/c: rps3_kernels.h/.c, no Rust) against the
/// same golden files, through tests/c/kernel_harness.c.
#[test]
fn kernel_harness_against_the_standalone_generated_c() {
    let generated = rps3_tests::repo_root().join("generated").join("c");
    let dir = work_dir("kernel-harness").unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![
            c_dir().join("kernel_harness.c"),
            c_dir().join("golden.c"),
            generated.join("rps3_kernels.c"),
        ],
        include_dirs: vec![generated.clone(), c_dir()],
        link: Link::None,
        cplusplus: false,
        output: dir.join("kernel_harness"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    let stdout = run(&exe, &[&rps3_tests::repo_root()]).unwrap_or_else(|e| panic!("{e}"));
    println!("{stdout}");
    assert_summary(&stdout, "kernel harness: ", MIN_CHECKS);
}

#[test]
fn header_compiles_as_cplusplus_and_links() {
    let artifacts = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir("header-cpp").unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![c_dir().join("header_cpp.cpp")],
        include_dirs: vec![artifacts.include_dir.clone()],
        link: Link::Shared(artifacts),
        cplusplus: true,
        output: dir.join("header_cpp"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    let stdout = run(&exe, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(stdout.contains("C++: F1 = 8603.85544321"), "{stdout}");
}
