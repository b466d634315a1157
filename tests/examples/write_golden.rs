//! Regenerates tests/golden/ (what `cargo xtask golden` does):
//! `cargo run -p rps3-tests --example write_golden`.

fn main() {
    let dir = rps3_tests::golden_dir();
    if let Err(e) = rps3_tests::write_golden(&dir) {
        eprintln!(
            "error: cannot write the golden files into {}: {e}",
            dir.display()
        );
        std::process::exit(1);
    }
    println!("wrote the golden files into {}", dir.display());
}
