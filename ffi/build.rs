//! The shared library's SONAME: `librps3.so.0`, the ABI version (`RPS3_VERSION_MAJOR`,
//! ffi/src/abi.rs, which checks at compile time that the number here is the same). Programs
//! linked against `librps3.so` record `librps3.so.0` and load that file at run time, so an
//! incompatible librps3.so.1 installed beside it is never picked up by them.
//!
//! Only the cdylib gets the argument (`rustc-cdylib-link-arg`): the other crates of the
//! workspace, the rlib and the staticlib are built as before.

/// The N of `librps3.so.N`; equal to `RPS3_VERSION_MAJOR` (checked in src/abi.rs).
const ABI_MAJOR: u32 = 0;

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" || os == "android" || os.ends_with("bsd") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,librps3.so.{ABI_MAJOR}");
    }
    println!("cargo:rustc-env=RPS3_SONAME_MAJOR={ABI_MAJOR}");
    println!("cargo:rerun-if-changed=build.rs");
}
