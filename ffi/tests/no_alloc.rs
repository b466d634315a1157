//! The evaluation functions allocate nothing (issue 4): a counting global allocator sees no
//! allocation during any of them (inverse and forward dynamics, joint reactions, hydraulic
//! quantities, single and batch), on success and on every error path, the refusal of a
//! state outside the workspace included; nor do the explain functions, whose messages are
//! formatted straight into the caller's buffer (except for invalid parameters, whose message
//! comes from the full validation).

use std::ffi::{c_char, c_int};

use rps3::*;

#[path = "support/counting.rs"]
mod counting;
use counting::{allocations_in, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn evaluation_allocates_nothing() {
    let mut p = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut p) }, RPS3_OK);
    let mut bad = p;
    bad.platform.mass = -1.0;
    let z_singular = 0.086 - 0.416 * 0.101868 / 1.729312;
    let singular = [z_singular, 0.0, 0.0];
    // Limits that let a pose get within 1e-6 of det JA = 0 (a tiny ratio, wide leg range),
    // so that the absolute singularity check is reached.
    let mut loose = p;
    loose.limits.leg_length = [0.01, 3.0];
    loose.limits.det_ja_ratio = 1e-300;
    assert_eq!(
        unsafe { rps3_params_validate(&loose, std::ptr::null_mut(), 0) },
        RPS3_OK
    );
    // (q, qd, qdd, parameters, expected status)
    type Case<'a> = ([f64; 3], [f64; 3], [f64; 3], &'a rps3_params, c_int);
    let cases: [Case; 8] = [
        (
            [0.516, 0.01, 0.03],
            [0.0, 0.03, 0.0],
            [0.0, 0.0, -0.03],
            &p,
            RPS3_OK,
        ),
        (
            [f64::NAN, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            &p,
            RPS3_ERR_NON_FINITE_INPUT,
        ),
        (singular, [0.0; 3], [0.0; 3], &p, RPS3_ERR_WORKSPACE),
        ([0.0; 3], [0.0; 3], [0.0; 3], &p, RPS3_ERR_WORKSPACE),
        (
            [0.516, 0.3, 0.0],
            [0.0; 3],
            [0.0; 3],
            &p,
            RPS3_ERR_WORKSPACE,
        ),
        (
            [z_singular + 2e-8, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            &loose,
            RPS3_ERR_SINGULAR_POSE,
        ),
        (
            [0.516, 0.0, 0.0],
            [0.0, 1e160, 0.0],
            [0.0; 3],
            &p,
            RPS3_ERR_NON_FINITE_OUTPUT,
        ),
        (
            [0.516, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            &bad,
            RPS3_ERR_INVALID_PARAMS,
        ),
    ];
    for (q, qd, qdd, params, want) in cases {
        let (mut f, mut out, mut qdd_out) = ([0.0; 3], rps3_output::default(), [0.0; 3]);
        let mut statuses = [0; 3];
        let n = allocations_in(|| unsafe {
            statuses[0] = rps3_inverse_dynamics(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                f.as_mut_ptr(),
            );
            statuses[1] =
                rps3_inverse_dynamics_full(params, q.as_ptr(), qd.as_ptr(), qdd.as_ptr(), &mut out);
            statuses[2] = rps3_forward_dynamics(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                f.as_ptr(),
                qdd_out.as_mut_ptr(),
            );
        });
        assert_eq!(statuses[0], want, "{q:?} {qd:?}");
        assert_eq!(statuses[1], want, "{q:?} {qd:?}");
        assert_eq!(
            n, 0,
            "{n} allocations evaluating {q:?} {qd:?} (status {want})"
        );
        // The Jacobians and the linearization: the same statuses, no allocation.
        let (mut jac, mut lin) = (rps3_jacobians::default(), rps3_linearization::default());
        let mut lin_status = [-1; 2];
        let n = allocations_in(|| unsafe {
            lin_status[0] = rps3_inverse_jacobians(params, q.as_ptr(), qd.as_ptr(), qdd.as_ptr(), &mut jac);
            lin_status[1] = rps3_linearize(params, q.as_ptr(), qd.as_ptr(), f.as_ptr(), &mut lin);
        });
        assert_eq!(lin_status[0], want, "Jacobians at {q:?} {qd:?}");
        assert_eq!(n, 0, "{n} allocations in rps3_inverse_jacobians/rps3_linearize at {q:?} {qd:?}");
        // The joint reactions: the same statuses, no allocation.
        let mut reactions = rps3_reactions::default();
        let mut status = -1;
        let n = allocations_in(|| unsafe {
            status = rps3_joint_reactions(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                &mut reactions,
            );
        });
        assert_eq!(status, want, "reactions at {q:?} {qd:?}");
        assert_eq!(
            n, 0,
            "{n} allocations in rps3_joint_reactions at {q:?} {qd:?} (status {want})"
        );
        let mut msg = [0 as c_char; 256];
        let n = allocations_in(|| unsafe {
            status = rps3_joint_reactions_explain(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                msg.as_mut_ptr(),
                msg.len(),
            );
        });
        assert_eq!(status, want, "reactions explained at {q:?} {qd:?}");
        if want != RPS3_ERR_INVALID_PARAMS {
            assert_eq!(
                n, 0,
                "{n} allocations in rps3_joint_reactions_explain at {q:?} (status {want})"
            );
        }
        // The explain functions: the same statuses, a message, and no allocation.
        let mut msg = [[0 as c_char; 256]; 2];
        let mut explained = [0; 2];
        let n = allocations_in(|| unsafe {
            explained[0] = rps3_inverse_dynamics_explain(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                msg[0].as_mut_ptr(),
                256,
            );
            explained[1] = rps3_forward_dynamics_explain(
                params,
                q.as_ptr(),
                qd.as_ptr(),
                f.as_ptr(),
                msg[1].as_mut_ptr(),
                256,
            );
        });
        assert_eq!(explained, [statuses[0], statuses[2]], "{q:?} {qd:?}");
        for m in &msg {
            let text = unsafe { std::ffi::CStr::from_ptr(m.as_ptr()) }.to_string_lossy();
            assert_eq!(text.is_empty(), want == RPS3_OK, "{q:?}: {text:?}");
            if want == RPS3_ERR_WORKSPACE {
                assert!(text.contains("limits."), "{q:?}: {text:?}");
            }
        }
        if want != RPS3_ERR_INVALID_PARAMS {
            assert_eq!(
                n, 0,
                "{n} allocations explaining {q:?} {qd:?} (status {want})"
            );
        }
    }

    let states: Vec<f64> = (0..100)
        .flat_map(|k| [0.5, 0.0005 * k as f64, 0.03, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0])
        .collect();
    let mut forces = vec![0.0; 300];
    let mut first_failed = 0usize;
    let n = allocations_in(|| unsafe {
        let status = rps3_inverse_dynamics_batch(
            &p,
            100,
            states.as_ptr(),
            forces.as_mut_ptr(),
            &mut first_failed,
        );
        assert_eq!(status, RPS3_OK);
    });
    assert_eq!(first_failed, 100);
    assert_eq!(n, 0, "{n} allocations in a batch of 100");

    // A batch that leaves the workspace at row 60 (z below the leg-length limit).
    let mut states = states;
    for k in 0..100 {
        states[9 * k] = 0.5 - 0.004 * k as f64;
    }
    let n = allocations_in(|| unsafe {
        let status = rps3_inverse_dynamics_batch(
            &p,
            100,
            states.as_ptr(),
            forces.as_mut_ptr(),
            &mut first_failed,
        );
        assert_eq!(status, RPS3_ERR_WORKSPACE);
    });
    assert!(
        first_failed > 0 && first_failed < 100,
        "first_failed {first_failed}"
    );
    assert_eq!(n, 0, "{n} allocations in a batch refused for the workspace");
    // The joint reactions batch, whole and stopped at its failing row.
    let mut reactions = vec![rps3_reactions::default(); 100];
    let mut status = -1;
    let n = allocations_in(|| unsafe {
        status = rps3_joint_reactions_batch(
            &p,
            100,
            states.as_ptr(),
            reactions.as_mut_ptr(),
            &mut first_failed,
        );
    });
    assert_eq!(status, RPS3_ERR_WORKSPACE);
    assert!(first_failed > 0 && first_failed < 100);
    assert_eq!(n, 0, "{n} allocations in a reactions batch");
    let ok_rows = first_failed;
    let n = allocations_in(|| unsafe {
        status = rps3_joint_reactions_batch(
            &p,
            ok_rows,
            states.as_ptr(),
            reactions.as_mut_ptr(),
            &mut first_failed,
        );
    });
    assert_eq!((status, first_failed), (RPS3_OK, ok_rows));
    assert_eq!(n, 0, "{n} allocations in a reactions batch");

    // The hydraulic quantities: success (with and without a supply pressure), invalid sizes,
    // a non-finite input, an overflowing result; single and batch.
    let h = rps3_hydraulics {
        bore_diameter: 0.1,
        rod_diameter: 0.056,
        return_pressure: 3e5,
        supply_pressure: 2.1e7,
    };
    let no_supply = rps3_hydraulics {
        supply_pressure: f64::NAN,
        ..h
    };
    let bad_h = rps3_hydraulics {
        rod_diameter: 0.1,
        ..h
    };
    let hydraulic_cases: [(&rps3_hydraulics, [f64; 3], [f64; 3], c_int); 5] = [
        (&h, [8600.0, -4700.0, 0.0], [0.01, -0.02, 0.0], RPS3_OK),
        (
            &no_supply,
            [8600.0, -4700.0, 0.0],
            [0.01, -0.02, 0.0],
            RPS3_OK,
        ),
        (
            &bad_h,
            [8600.0, -4700.0, 0.0],
            [0.01, -0.02, 0.0],
            RPS3_ERR_INVALID_PARAMS,
        ),
        (
            &h,
            [8600.0, f64::NAN, 0.0],
            [0.01, -0.02, 0.0],
            RPS3_ERR_NON_FINITE_INPUT,
        ),
        (
            &h,
            [f64::MAX, 0.0, 0.0],
            [0.0; 3],
            RPS3_ERR_NON_FINITE_OUTPUT,
        ),
    ];
    for (h, f, ld, want) in hydraulic_cases {
        let mut out = rps3_hydraulic_output::default();
        let n = allocations_in(|| unsafe {
            status = rps3_hydraulic_quantities(h, f.as_ptr(), ld.as_ptr(), &mut out);
        });
        assert_eq!(status, want, "{h:?} {f:?}");
        assert_eq!(
            n, 0,
            "{n} allocations in rps3_hydraulic_quantities (status {want})"
        );
    }
    let rows: Vec<f64> = (0..300).map(|k| 1000.0 * (k as f64 - 150.0)).collect();
    let rates: Vec<f64> = (0..300).map(|k| 1e-3 * (k as f64 - 140.0)).collect();
    let mut out = vec![rps3_hydraulic_output::default(); 100];
    let n = allocations_in(|| unsafe {
        status = rps3_hydraulic_quantities_batch(
            &h,
            100,
            rows.as_ptr(),
            rates.as_ptr(),
            out.as_mut_ptr(),
            &mut first_failed,
        );
    });
    assert_eq!((status, first_failed), (RPS3_OK, 100));
    assert_eq!(n, 0, "{n} allocations in a hydraulics batch");

    // The counter does count: the parameter file reader allocates.
    assert!(allocations_in(|| drop(vec![1u8; 16])) > 0);
}
