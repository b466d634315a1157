// Shared by tests/header.rs and examples/write_header.rs: one definition of how the header
// is generated, so that the freshness test checks exactly what the command writes.

use std::path::{Path, PathBuf};

/// The ffi crate's directory.
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The committed header.
pub fn header_path() -> PathBuf {
    crate_dir().join("include").join("rps3.h")
}

/// A fresh generation of include/rps3.h, from the sources only (no `cargo metadata`, so it
/// works offline and does not depend on the other crates).
pub fn generate_header() -> String {
    let dir = crate_dir();
    let config =
        cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("ffi/cbindgen.toml is valid");
    let mut builder = cbindgen::Builder::new().with_config(config);
    for file in ["status.rs", "types.rs", "api.rs"] {
        builder = builder.with_src(Path::new(&dir).join("src").join(file));
    }
    let bindings = builder.generate().expect("cbindgen parses ffi/src");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("cbindgen writes UTF-8")
}
