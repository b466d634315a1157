//! `rpsgen emit` without the rpsgen binary: `cargo run -p rps3-codegen --example emit -- c
//! generated/c` writes the same files (same library call) as
//! `cargo run -p rpsgen -- emit c --out generated/c`.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (target, dir) = match args.as_slice() {
        [t, d] if t == "c" => (rps3_codegen::write::Target::C, d),
        [t, d] if t == "rust" => (rps3_codegen::write::Target::Rust, d),
        _ => {
            eprintln!("usage: emit c|rust DIR");
            std::process::exit(2);
        }
    };
    let kernels = rps3_codegen::model::all_kernels();
    if let Err(e) = rps3_codegen::write::emit_to_dir(target, &kernels, std::path::Path::new(dir)) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
