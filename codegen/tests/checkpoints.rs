//! MODEL.md section 9 checkpoints, evaluated on the symbolic kernels by the graph
//! interpreter (the emitted code is checked against the same interpreter and the
//! reference solver in rps3-generated's tests).

use rps3_codegen::model::{forward_kernel, inverse_kernel};
use rps3_codegen::verify::verify_kernel;
use rps3_model::{paper_state, Params, State};

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

fn inverse(s: &State) -> Vec<f64> {
    let k = inverse_kernel();
    let p = Params::paper().to_array();
    k.eval(&[&p, &s.to_array()]).remove(0)
}

#[test]
fn paper_forces_at_three_times() {
    let cases = [
        (0.0, [8603.855443215, 4696.157586098, 4696.157586098]),
        (
            std::f64::consts::FRAC_PI_2,
            [8498.678683949, 2470.346309658, 7152.317121138],
        ),
        (2.0, [8473.619479031, 2291.498561751, 7397.340424732]),
    ];
    for (t, f) in cases {
        let out = inverse(&paper_state(t));
        for i in 0..3 {
            assert!(
                rel_close(out[i], f[i], 1e-9),
                "t = {t}: F{} = {} expected {}",
                i + 1,
                out[i],
                f[i]
            );
        }
    }
}

#[test]
fn paper_kinematics_at_t0_and_static_pose() {
    let out = inverse(&paper_state(0.0));
    for (i, l) in [0.36869987, 0.49172594, 0.49172594].iter().enumerate() {
        assert!((out[3 + i] - l).abs() < 1e-8, "L{} = {}", i + 1, out[3 + i]);
    }
    assert!(out[12].abs() < 1e-8, "x = {}", out[12]);
    assert!((out[13] - 0.07724583).abs() < 1e-8, "y = {}", out[13]);
    let out = inverse(&State::nominal());
    for (i, f) in [8525.551092122, 4777.652493743, 4777.652493743]
        .iter()
        .enumerate()
    {
        assert!(
            rel_close(out[i], *f, 1e-9),
            "static F{} = {}",
            i + 1,
            out[i]
        );
    }
}

#[test]
fn paper_mass_matrix_at_t0() {
    let k = forward_kernel();
    let s = paper_state(0.0);
    let p = Params::paper().to_array();
    let out = k.eval(&[&p, &s.q, &s.qd, &[0.0; 3]]).remove(0);
    let m = [
        [874.358083712, 0.0, -880.717133258],
        [480.047706725, 8357.200523449, 440.165063124],
        [480.047706725, -8357.200523449, 440.165063124],
    ];
    for i in 0..3 {
        for j in 0..3 {
            let got = out[3 + 3 * i + j];
            assert!(
                (got - m[i][j]).abs() <= 1e-9 * 8357.2,
                "M{}{} = {got} expected {}",
                i + 1,
                j + 1,
                m[i][j]
            );
        }
    }
}

#[test]
fn kernels_pass_the_verifier() {
    for k in [inverse_kernel(), forward_kernel()] {
        verify_kernel(&k, true).unwrap_or_else(|e| panic!("{} kernel: {e}", k.name));
    }
}
