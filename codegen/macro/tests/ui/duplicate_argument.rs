rps3_codegen_macro::kernels!(math = std, math = libm);

fn main() {}
