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
    for k in [inverse_kernel(), forward_kernel(), rps3_codegen::model::design_kernel()] {
        verify_kernel(&k, true).unwrap_or_else(|e| panic!("{} kernel: {e}", k.name));
    }
}

/// The design kernel's joint reactions against MODEL.md section 11 (the fixture), and its
/// first 17 outputs against the inverse kernel's.
#[test]
fn design_kernel_reaction_checkpoints() {
    let (design, inv) = (rps3_codegen::model::design_kernel(), inverse_kernel());
    let p = Params::paper().to_array();
    let c = rps3_model::testing::checkpoints();
    for cp in &c.reactions {
        let s = rps3_model::paper_state(cp.t).to_array();
        let out = design.eval(&[&p, &s]).remove(0);
        let plain = inv.eval(&[&p, &s]).remove(0);
        assert_eq!(out[..17], plain[..], "t = {}", cp.t);
        let r = rps3_model::Reactions::from_array(&out[17..].try_into().unwrap());
        let leg = cp.leg - 1;
        let scale = cp.f_s.iter().chain(&cp.f_r).fold(0.0f64, |m, v| m.max(v.abs()));
        for (what, got, want) in [("f_S", r.f_s[leg], cp.f_s), ("f_R", r.f_r[leg], cp.f_r), ("n_R", r.n_r[leg], cp.n_r)] {
            for k in 0..3 {
                let err = (got[k] - want[k]).abs() / scale;
                assert!(err <= 1e-8, "t = {}, leg {}: {what}[{k}] = {} vs {}", cp.t, cp.leg, got[k], want[k]);
            }
        }
    }
}
