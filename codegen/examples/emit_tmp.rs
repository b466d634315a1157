fn main() {
    let dir = std::env::args().nth(1).unwrap();
    let k = rps3_codegen::model::all_kernels();
    rps3_codegen::write::emit_to_dir(rps3_codegen::write::Target::C, &k, std::path::Path::new(&dir)).unwrap();
    rps3_codegen::write::emit_to_dir(rps3_codegen::write::Target::Rust, &k, std::path::Path::new(&dir)).unwrap();
}
