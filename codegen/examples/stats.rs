fn main() {
    let t = std::time::Instant::now();
    for k in rps3_codegen::model::all_kernels() {
        println!("{}: {} nodes, {}", k.name, k.graph.len(), k.op_counts());
        rps3_codegen::verify::verify_kernel(&k, true).unwrap();
    }
    println!("{:?}", t.elapsed());
}
