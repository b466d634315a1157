rps3_codegen_macro::kernels!(kernels = [inverse], lanes = 1);

fn main() {}
