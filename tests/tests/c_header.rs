//! rps3.h compiles on its own in every C and C++ language mode from C89 and C++98 on, with
//! `-pedantic -Wall -Wextra -Werror` (tests/c/header_modes.c: the header, compile-time
//! checks of its length macros against its structs, and a use of its declarations), and has
//! only `/* */` comments. The header tested is the distribution's with `RPS3_DIST` set.

use std::process::Command;

use rps3_tests::cbuild::{ffi_artifacts, work_dir};

const C_MODES: [&str; 5] = ["c89", "c99", "c11", "c17", "c2x"];
const CXX_MODES: [&str; 6] = ["c++98", "c++03", "c++11", "c++14", "c++17", "c++20"];

fn compile(compiler: &str, lang: &str, mode: &str, extra: &[&str]) -> Result<(), String> {
    let a = ffi_artifacts()?;
    let dir = work_dir(&format!("header-{}", mode.replace('+', "x")))?;
    let source = rps3_tests::repo_root().join("tests/c/header_modes.c");
    let mut cmd = Command::new(compiler);
    cmd.arg(format!("-std={mode}"))
        .args(["-pedantic", "-Wall", "-Wextra", "-Werror"])
        .args(extra)
        .arg("-I")
        .arg(&a.include_dir)
        .args(["-x", lang, "-c"])
        .arg(&source)
        .arg("-o")
        .arg(dir.join("header_modes.o"));
    let out = cmd.output().map_err(|e| format!("cannot run {compiler}: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?}:\n{}", String::from_utf8_lossy(&out.stderr)))
    }
}

#[test]
fn header_compiles_in_every_c_mode() {
    let failures: Vec<String> = C_MODES
        .iter()
        .filter_map(|m| compile("cc", "c", m, &[]).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn header_compiles_in_every_cplusplus_mode() {
    let failures: Vec<String> = CXX_MODES
        .iter()
        .filter_map(|m| compile("c++", "c++", m, &[]).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The test can fail: a `//` comment is refused in C89 mode, so a header that had one (as
/// cbindgen writes with `documentation_style = "c99"` or `cpp_compat`) fails above.
#[test]
fn c89_refuses_a_line_comment_and_the_header_has_none() {
    let dir = work_dir("header-c89-negative").unwrap();
    let bad = dir.join("bad.c");
    std::fs::write(&bad, "// a C99 comment\nint rps3_x;\n").unwrap();
    let out = Command::new("cc")
        .args(["-std=c89", "-pedantic", "-Werror", "-c"])
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("bad.o"))
        .output()
        .unwrap();
    assert!(!out.status.success(), "-std=c89 -pedantic -Werror accepted a // comment");

    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let header = std::fs::read_to_string(a.include_dir.join("rps3.h")).unwrap();
    // A "//" outside comments and string literals would be a line comment (URLs are not in
    // the header; any "//" at all is refused to keep the check simple).
    for (i, line) in header.lines().enumerate() {
        assert!(!line.contains("//"), "rps3.h:{}: `//`: {line}", i + 1);
    }
    for name in [
        "#define RPS3_VERSION_MAJOR ",
        "#define RPS3_VERSION_MINOR ",
        "#define RPS3_VERSION_PATCH ",
        "#define RPS3_N_PARAMS 45",
        "#define RPS3_N_LIMITS 12",
        "#define RPS3_N_PARAMS_ALL 57",
        "#define RPS3_STATE_LEN 9",
        "#define RPS3_N_OUTPUTS 17",
        "int rps3_version_check(int major",
        "int rps3_abi_version(void);",
        "ABI stability",
    ] {
        assert!(header.contains(name), "rps3.h lacks `{name}`");
    }
}
