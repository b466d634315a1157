rps3_codegen_macro::kernels!(kernels = [inverse, backward]);

fn main() {}
