//! Passes the target triple to the tests, which compile the committed C kernels with the
//! `cc` crate (it needs the triple; integration tests do not get it from cargo otherwise).
fn main() {
    let target = std::env::var("TARGET").unwrap_or_default();
    println!("cargo:rustc-env=RPS3_BUILD_TARGET={target}");
    println!("cargo:rerun-if-changed=build.rs");
}
