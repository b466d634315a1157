rps3_codegen_macro::kernels!(kernels = inverse);

fn main() {}
