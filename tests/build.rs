//! Passes the target and host triples to the crate, so that the C-building helpers
//! (src/cbuild.rs), which run inside tests rather than in a build script, can configure the
//! `cc` crate for the same target.

fn main() {
    for var in ["TARGET", "HOST"] {
        let value = std::env::var(var).expect("cargo sets TARGET and HOST for build scripts");
        println!("cargo:rustc-env=RPS3_TESTS_{var}={value}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
