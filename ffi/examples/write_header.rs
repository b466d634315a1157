//! Regenerates ffi/include/rps3.h from the Rust declarations:
//! `cargo run -p rps3-ffi --example write_header`.

#[path = "../tests/common/header_gen.rs"]
mod header_gen;

fn main() {
    let text = header_gen::generate_header();
    let path = header_gen::header_path();
    // Written to a temporary file beside the header, then renamed: an interrupted run never
    // leaves a truncated header.
    let tmp = path.with_extension("h.tmp");
    std::fs::write(&tmp, &text).unwrap_or_else(|e| panic!("cannot write {}: {e}", tmp.display()));
    std::fs::rename(&tmp, &path)
        .unwrap_or_else(|e| panic!("cannot rename to {}: {e}", path.display()));
    println!("wrote {}", path.display());
}
