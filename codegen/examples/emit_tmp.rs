fn main() {
    let target = std::env::args().nth(1).unwrap();
    let dir = std::env::args().nth(2).unwrap();
    let t = match target.as_str() { "c" => rps3_codegen::write::Target::C, _ => rps3_codegen::write::Target::Rust };
    let k = rps3_codegen::model::all_kernels();
    rps3_codegen::write::emit_to_dir(t, &k, std::path::Path::new(&dir)).unwrap();
}
