//! MODEL.md section 9 checkpoints, evaluated on the symbolic kernels by the graph
//! interpreter (the emitted code is checked against the same interpreter and the
//! reference solver in rps3-generated's tests).

use rps3_codegen::model::{forward_kernel, inverse_kernel};
use rps3_codegen::verify::verify_kernel;
use rps3_model::{ForwardKernelOutput, InverseOutput, Params, N_FORWARD_OUT};

#[test]
fn model_checkpoints() {
    let (inv, fwd) = (inverse_kernel(), forward_kernel());
    let p = Params::paper().to_array();
    rps3_model::testing::assert_checkpoints(
        "symbolic kernels (graph interpreter)",
        |s| InverseOutput::from_array(&inv.eval(&[&p, &s.to_array()]).remove(0).try_into().unwrap()),
        |s| {
            let out: [f64; N_FORWARD_OUT] = fwd.eval(&[&p, &s.q, &s.qd, &[0.0; 3]]).remove(0).try_into().unwrap();
            ForwardKernelOutput::from_array(&out).out.mass_matrix
        },
    );
}

#[test]
fn kernels_pass_the_verifier() {
    for k in [inverse_kernel(), forward_kernel()] {
        verify_kernel(&k, true).unwrap_or_else(|e| panic!("{} kernel: {e}", k.name));
    }
}
