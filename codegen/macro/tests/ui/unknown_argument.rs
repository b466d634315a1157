rps3_codegen_macro::kernels!(math = std, precision = f32);

fn main() {}
