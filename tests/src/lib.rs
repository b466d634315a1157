//! Cross-crate tests: the golden files of `tests/golden/` (written by the reference solver),
//! the C harness of `tests/c/` and the C example of `examples/c/`, built and run from
//! `cargo test`.
//!
//! The library part is what the tests and the xtask share: [`codegen`] regenerates or checks
//! every committed generated file (`cargo xtask codegen [--check]`), [`golden`] computes the
//! golden files, [`cbuild`] builds librps3 and C programs, [`package`] makes the shipped
//! static library (one pre-linked object, only `rps3_*` global).

pub mod cbuild;
pub mod codegen;
pub mod csv;
pub mod golden;
pub mod package;

pub use golden::{golden_dir, golden_files};

/// The repository root (the workspace directory), found from this crate's manifest.
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}
