rps3_codegen_macro::kernels!(math = fast);

fn main() {}
