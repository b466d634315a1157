rps3_codegen_macro::kernels!(math = libm);

fn main() {
    // Paper parameters (MODEL.md section 8) at t = 0 of the paper trajectory.
    let p = [
        0.0, 0.0, -9.81, 1821.55, 3760.0, 0.0, 0.0, 0.0, 840.0, -1070.0, 0.0, -1070.0, 3027.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 5.32, 0.17, 0.048, 0.0028, 2.52, 0.141, 0.02, 0.0004, 0.0, -2.1,
        1.336, 0.0, -2.1, 1.25, -0.208, 2.135, 0.03, -0.208, 2.057, -0.056, 0.208, 2.135, 0.03,
        0.208, 2.057, -0.056,
    ];
    let s = [0.516, 0.0, 0.03, 0.0, 0.03, 0.0, 0.0, 0.0, -0.03];
    let mut out = [0.0; 17];
    inverse_kernel(&p, &s, &mut out);
    assert!((out[0] - 8603.855443215).abs() < 1e-6, "F1 = {}", out[0]);
}

#[allow(dead_code)]
fn forward_is_there_too() {
    let mut out = [0.0; 20];
    forward_kernel(&[0.0; 45], &[0.0; 3], &[0.0; 3], &[0.0; 3], &mut out);
}
