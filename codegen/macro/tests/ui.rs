//! Macro misuse gives a spanned compile error; correct use compiles and runs (with std and
//! with libm).

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/pass_std.rs");
    t.pass("tests/ui/pass_libm.rs");
    t.pass("tests/ui/pass_lanes.rs");
    t.compile_fail("tests/ui/unknown_argument.rs");
    t.compile_fail("tests/ui/unknown_kernel.rs");
    t.compile_fail("tests/ui/unknown_math.rs");
    t.compile_fail("tests/ui/duplicate_argument.rs");
    t.compile_fail("tests/ui/not_a_list.rs");
    t.compile_fail("tests/ui/bad_lanes.rs");
}
