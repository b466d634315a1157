// The lane form computes, lane by lane, bit for bit what the scalar kernel computes.
mod scalar {
    rps3_codegen_macro::kernels!(kernels = [inverse]);
}
mod lanes {
    rps3_codegen_macro::kernels!(kernels = [inverse], lanes = 4);
}

fn main() {
    // The paper's parameters (MODEL.md section 8) in the flat layout.
    let p = [
        0.0, 0.0, -9.81, 1821.55, 3760.0, 0.0, 0.0, 0.0, 840.0, -1070.0, 0.0, -1070.0, 3027.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.32, 0.17, 0.048, 0.0028, 2.52, 0.141, 0.02, 0.0004,
        0.0, -2.1, 1.336, 0.0, -2.1, 1.25, -0.208, 2.135, 0.03, -0.208, 2.057, -0.056,
        0.208, 2.135, 0.03, 0.208, 2.057, -0.056,
    ];
    let rows = [
        [0.516, 0.0, 0.03, 0.0, 0.03, 0.0, 0.0, 0.0, -0.03],
        [0.5, 0.01, -0.02, 0.1, 0.0, 0.02, 0.3, -0.1, 0.2],
        [0.55, -0.04, 0.05, -0.1, 0.05, -0.03, -0.5, 0.4, 0.1],
        [0.47, 0.02, 0.0, 0.0, -0.02, 0.01, 0.0, 0.2, -0.4],
    ];
    let mut s = [[0.0; 4]; 9];
    for (l, row) in rows.iter().enumerate() {
        for k in 0..9 {
            s[k][l] = row[k];
        }
    }
    let mut out = [[0.0; 4]; 17];
    lanes::inverse_kernel_x4(&p, &s, &mut out);
    for (l, row) in rows.iter().enumerate() {
        let mut one = [0.0; 17];
        scalar::inverse_kernel(&p, row, &mut one);
        for k in 0..17 {
            assert_eq!(out[k][l].to_bits(), one[k].to_bits(), "lane {l}, output {k}");
        }
    }
    assert!((out[0][0] - 8603.855443215).abs() < 1e-6); // MODEL.md section 9
}
