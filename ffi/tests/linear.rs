//! The linearization through the C ABI (rps3_inverse_jacobians, rps3_linearize) against the
//! reference solver's dual numbers, and their statuses.


use rps3::*;
use rps3_model::testing::{random_params, random_state, SplitMix64};

#[test]
fn jacobians_and_linearization_agree_with_the_reference() {
    let mut r = SplitMix64::new(51);
    let params: Vec<rps3_model::Params> = std::iter::once(rps3_model::Params::paper()).chain((0..5).map(|_| random_params(&mut r))).collect();
    let mut worst = 0.0f64;
    for case in 0..600 {
        let p = &params[case % params.len()];
        let s = random_state(&mut r, p);
        let cp = rps3_params::from_params(p);
        let mut j = rps3_jacobians::default();
        // SAFETY: valid pointers to initialised values.
        let st = unsafe { rps3_inverse_jacobians(&cp, s.q.as_ptr(), s.qd.as_ptr(), s.qdd.as_ptr(), &mut j) };
        assert_eq!(st, RPS3_OK);
        let want = rps3_reference::inverse_jacobians(p, &s).unwrap();
        for (g, w) in [(j.df_dq, want.df_dq), (j.df_dqd, want.df_dqd), (j.mass_matrix, want.mass_matrix)] {
            let scale = w.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in g.iter().flatten().zip(w.iter().flatten()) {
                worst = worst.max((a - b).abs() / scale);
                assert!((a - b).abs() <= 1e-9 * scale, "case {case}: {a} vs {b}");
            }
        }
        let f = rps3_reference::inverse_dynamics(p, &s).unwrap().force;
        let mut l = rps3_linearization::default();
        // SAFETY: as above.
        let st = unsafe { rps3_linearize(&cp, s.q.as_ptr(), s.qd.as_ptr(), f.as_ptr(), &mut l) };
        assert_eq!(st, RPS3_OK);
        let want = rps3_reference::linearize(p, &s.q, &s.qd, &f).unwrap();
        let scale = want.a.iter().flatten().chain(want.b.iter().flatten()).fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in l.a.iter().flatten().chain(l.b.iter().flatten()).zip(want.a.iter().flatten().chain(want.b.iter().flatten())) {
            assert!((a - b).abs() <= 1e-9 * scale, "case {case}: {a} vs {b}");
        }
    }
    println!("C ABI Jacobians: largest difference {worst:e} of the largest entry");
}

#[test]
fn statuses_as_for_the_other_evaluations() {
    let cp = rps3_params::from_params(&rps3_model::Params::paper());
    let (q, z3) = ([0.516, 0.0, 0.03], [0.0; 3]);
    let mut j = rps3_jacobians { df_dq: [[7.0; 3]; 3], ..Default::default() };
    let mut l = rps3_linearization::default();
    // SAFETY: valid pointers, or NULL where the test says so.
    unsafe {
        assert_eq!(rps3_inverse_jacobians(std::ptr::null(), q.as_ptr(), z3.as_ptr(), z3.as_ptr(), &mut j), RPS3_ERR_NULL_POINTER);
        assert_eq!(rps3_inverse_jacobians(&cp, q.as_ptr(), z3.as_ptr(), z3.as_ptr(), std::ptr::null_mut()), RPS3_ERR_NULL_POINTER);
        let low = [0.06, 0.0, 0.0];
        assert_eq!(rps3_inverse_jacobians(&cp, low.as_ptr(), z3.as_ptr(), z3.as_ptr(), &mut j), RPS3_ERR_WORKSPACE);
        assert_eq!(j.df_dq, [[7.0; 3]; 3], "untouched on error");
        let nan = [f64::NAN, 0.0, 0.0];
        assert_eq!(rps3_linearize(&cp, q.as_ptr(), z3.as_ptr(), nan.as_ptr(), &mut l), RPS3_ERR_NON_FINITE_INPUT);
        assert_eq!(rps3_linearize(&cp, low.as_ptr(), z3.as_ptr(), z3.as_ptr(), &mut l), RPS3_ERR_WORKSPACE);
        let mut bad = cp;
        bad.platform.mass = -1.0;
        assert_eq!(rps3_linearize(&bad, q.as_ptr(), z3.as_ptr(), z3.as_ptr(), &mut l), RPS3_ERR_INVALID_PARAMS);
    }
}
