//! The batch functions against the scalar safe API: the same results bit for bit, the same
//! first error at the right index, every size class (empty, below one lane group, partial
//! last group, around the threading threshold and the block size), length errors; for
//! inverse and forward dynamics.

mod common;

use common::*;
use rps3_generated::batch::{
    forward_dynamics_batch, forward_dynamics_batch_with, inverse_dynamics_batch,
    forward_qdd_flat, inverse_dynamics_batch_with, inverse_forces_flat, BatchError, Parallel, BLOCK_ROWS, FORCE_LEN,
    FORWARD_STATE_LEN, LANES, PARALLEL_MIN_ROWS, STATE_LEN,
};
use rps3_generated::{forward_dynamics, inverse_dynamics, Flat};
use rps3_model::{EvalError, ForwardOutput, InverseOutput, Params, State};

const BOTH: [Parallel; 2] = [Parallel::Never, Parallel::Auto];

/// A value no evaluation produces, to see which rows a failed batch wrote.
const SENTINEL: f64 = -1.234_567e300;

fn sentinel_output() -> InverseOutput {
    InverseOutput::from_array(&[SENTINEL; 17])
}

fn bits(o: &InverseOutput) -> [u64; 17] {
    o.to_array().map(f64::to_bits)
}

fn states(r: &mut Rng, n: usize) -> Vec<State> {
    (0..n).map(|_| random_state(r, &Params::paper())).collect()
}

/// The paper's robot at its nearest singular pose (legs folded down): |det JA| ~ 0.
fn singular_state() -> State {
    State {
        q: [0.086 - 0.416 * 0.101868 / 1.729312, 0.0, 0.0],
        ..State::default()
    }
}

/// Runs both batch forms with `par` and checks every row against the scalar API bit for bit.
fn check_all(p: &Params, states: &[State], par: Parallel, case: &str) {
    let mut out = vec![sentinel_output(); states.len()];
    inverse_dynamics_batch_with(p, states, &mut out, par)
        .unwrap_or_else(|e| panic!("{case}: batch failed: {e}"));
    let flat: Vec<f64> = states.iter().flat_map(|s| s.to_array()).collect();
    let mut forces = vec![SENTINEL; FORCE_LEN * states.len()];
    inverse_forces_flat(&Flat::new(p), &flat, &mut forces, par)
        .unwrap_or_else(|e| panic!("{case}: flat batch failed: {e}"));
    for (i, s) in states.iter().enumerate() {
        let want = inverse_dynamics(p, s).unwrap_or_else(|e| panic!("{case}: state {i}: {e}"));
        assert_eq!(bits(&out[i]), bits(&want), "{case}: state {i} ({par:?})");
        let f = &forces[FORCE_LEN * i..FORCE_LEN * (i + 1)];
        assert_eq!(
            f.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want.force.map(f64::to_bits).to_vec(),
            "{case}: flat forces of state {i} ({par:?})"
        );
    }
}

#[test]
fn batch_equals_scalar_bit_for_bit_on_random_states_and_params() {
    let mut r = Rng::new(0xBA7C);
    let paper = Params::paper();
    check_all(&paper, &states(&mut r, 10_000), Parallel::Auto, "paper");
    check_all(
        &paper,
        &states(&mut r, 3_001),
        Parallel::Never,
        "paper, 1 thread",
    );
    for k in 0..6 {
        let p = random_params(&mut r);
        let n = 2_000 + k;
        for par in BOTH {
            check_all(&p, &states(&mut r, n), par, &format!("random params {k}"));
        }
    }
}

#[test]
fn every_size_class() {
    let mut r = Rng::new(7);
    let p = Params::paper();
    let sizes = [
        0,
        1,
        LANES - 1,
        LANES,
        LANES + 1,
        1000,
        PARALLEL_MIN_ROWS - 1,
        PARALLEL_MIN_ROWS,
        PARALLEL_MIN_ROWS + 1,
        2 * BLOCK_ROWS + 3,
    ];
    for n in sizes {
        let s = states(&mut r, n);
        for par in BOTH {
            check_all(&p, &s, par, &format!("size {n}"));
        }
    }
}

/// Puts `bad` at each index of `at` in a batch of `n` and checks the error: the lowest
/// index, the scalar API's error for that state, the rows before it written; without
/// threads the failed row and all after it are left as they were.
fn check_failure(n: usize, at: &[usize], bad: State, what: &str) {
    let mut r = Rng::new(n as u64 * 31 + at[0] as u64);
    let p = Params::paper();
    let mut s = states(&mut r, n);
    for &i in at {
        s[i] = bad;
    }
    let first = *at.iter().min().unwrap();
    let want = inverse_dynamics(&p, &bad).expect_err("the bad state fails alone");
    let flat: Vec<f64> = s.iter().flat_map(|x| x.to_array()).collect();
    for par in BOTH {
        let case = format!("{what} at {at:?} of {n} ({par:?})");
        let mut out = vec![sentinel_output(); n];
        let err = inverse_dynamics_batch_with(&p, &s, &mut out, par).expect_err(&case);
        assert_eq!(
            format!("{err:?}"),
            format!(
                "{:?}",
                BatchError::Row {
                    index: first,
                    error: want
                }
            ),
            "{case}"
        );
        assert_eq!(err.index(), Some(first), "{case}");
        let mut forces = vec![SENTINEL; FORCE_LEN * n];
        let ferr = inverse_forces_flat(&Flat::new(&p), &flat, &mut forces, par).expect_err(&case);
        assert_eq!(format!("{ferr:?}"), format!("{err:?}"), "{case}: flat");
        for i in 0..first {
            let w = inverse_dynamics(&p, &s[i]).unwrap();
            assert_eq!(
                bits(&out[i]),
                bits(&w),
                "{case}: row {i} before the failure"
            );
            assert_eq!(
                forces[FORCE_LEN * i].to_bits(),
                w.force[0].to_bits(),
                "{case}"
            );
        }
        assert_eq!(
            bits(&out[first]),
            bits(&sentinel_output()),
            "{case}: failed row written"
        );
        if par == Parallel::Never {
            for i in first..n {
                assert_eq!(
                    bits(&out[i]),
                    bits(&sentinel_output()),
                    "{case}: row {i} written"
                );
                assert_eq!(
                    forces[FORCE_LEN * i],
                    SENTINEL,
                    "{case}: flat row {i} written"
                );
            }
        }
    }
}

#[test]
fn first_failed_index_nan_input() {
    let mut bad = State::nominal();
    bad.qd[1] = f64::NAN;
    // In a lane group (4k + 2), in the partial last group, first and last rows.
    check_failure(1000, &[502], bad, "NaN betad");
    check_failure(1003, &[1001], bad, "NaN betad");
    check_failure(10, &[0], bad, "NaN betad");
    check_failure(9, &[8], bad, "NaN betad");
    let mut inf = State::nominal();
    inf.qdd[2] = f64::NEG_INFINITY;
    check_failure(100, &[41], inf, "-inf gammadd");
}

#[test]
fn first_failed_index_singular_and_non_finite_output() {
    check_failure(1000, &[333], singular_state(), "singular pose");
    let overflow = State {
        q: [0.516, 0.0, 0.0],
        qd: [0.0, 1e160, 0.0],
        ..State::default()
    };
    assert!(matches!(
        inverse_dynamics(&Params::paper(), &overflow),
        Err(EvalError::NonFiniteOutput { .. })
    ));
    check_failure(1000, &[777], overflow, "overflowing velocity");
}

#[test]
fn first_failed_index_across_parallel_blocks() {
    let n = 5 * BLOCK_ROWS + 17;
    assert!(
        n >= PARALLEL_MIN_ROWS,
        "the batch must take the parallel path"
    );
    let mut bad = State::nominal();
    bad.q[0] = f64::NAN;
    // Only in a late block; in an early and a late block (the early one is reported);
    // several in one block.
    check_failure(n, &[4 * BLOCK_ROWS + 5], bad, "NaN z");
    check_failure(n, &[4 * BLOCK_ROWS + 1, BLOCK_ROWS + 2], bad, "NaN z");
    check_failure(
        n,
        &[3 * BLOCK_ROWS + 9, 3 * BLOCK_ROWS + 3, 5 * BLOCK_ROWS + 16],
        bad,
        "NaN z",
    );
    check_failure(
        PARALLEL_MIN_ROWS,
        &[PARALLEL_MIN_ROWS - 1],
        singular_state(),
        "singular",
    );
}

#[test]
fn length_errors_write_nothing() {
    let p = Params::paper();
    let s = vec![State::nominal(); 5];
    let mut out = vec![sentinel_output(); 4];
    assert_eq!(
        inverse_dynamics_batch(&p, &s, &mut out),
        Err(BatchError::LengthMismatch {
            states: 5,
            outputs: 4
        })
    );
    assert!(out.iter().all(|o| bits(o) == bits(&sentinel_output())));
    let pa = Flat::new(&p);
    let flat: Vec<f64> = s.iter().flat_map(|x| x.to_array()).collect();
    let mut forces = vec![SENTINEL; FORCE_LEN * 5];
    assert_eq!(
        inverse_forces_flat(&pa, &flat[..44], &mut forces, Parallel::Auto),
        Err(BatchError::PartialRow {
            name: "states",
            len: 44,
            row_len: STATE_LEN
        })
    );
    assert_eq!(
        inverse_forces_flat(&pa, &flat, &mut forces[..14], Parallel::Auto),
        Err(BatchError::PartialRow {
            name: "forces",
            len: 14,
            row_len: FORCE_LEN
        })
    );
    assert_eq!(
        inverse_forces_flat(&pa, &flat, &mut forces[..12], Parallel::Auto),
        Err(BatchError::LengthMismatch {
            states: 5,
            outputs: 4
        })
    );
    assert!(forces.iter().all(|&f| f == SENTINEL));
    let e = BatchError::PartialRow {
        name: "states",
        len: 44,
        row_len: STATE_LEN,
    };
    assert_eq!(
        e.to_string(),
        "`states` has 44 values, not a whole number of rows of 9"
    );
}

fn forward_bits(o: &ForwardOutput) -> Vec<u64> {
    o.qdd
        .iter()
        .chain(o.mass_matrix.as_flattened())
        .chain(&o.bias)
        .map(|v| v.to_bits())
        .collect()
}

/// Random states and forces near the ones that hold them (inverse dynamics, perturbed).
fn forward_inputs(r: &mut Rng, p: &Params, n: usize) -> (Vec<State>, Vec<[f64; 3]>) {
    let s = states(r, n);
    let f = s
        .iter()
        .map(|x| {
            let f = inverse_dynamics(p, x).unwrap().force;
            f.map(|v| v * (1.0 + r.uniform(-0.1, 0.1)))
        })
        .collect();
    (s, f)
}

#[test]
fn forward_batch_equals_scalar_bit_for_bit() {
    let mut r = Rng::new(0xF0);
    let mut params = vec![Params::paper()];
    params.extend((0..3).map(|_| random_params(&mut r)));
    let sizes = [
        0,
        1,
        3,
        4,
        5,
        1000,
        PARALLEL_MIN_ROWS - 1,
        PARALLEL_MIN_ROWS + 1,
        4003,
    ];
    for (k, p) in params.iter().enumerate() {
        for n in sizes {
            let (s, f) = forward_inputs(&mut r, p, n);
            for par in BOTH {
                let mut out = vec![ForwardOutput::default(); n];
                forward_dynamics_batch_with(p, &s, &f, &mut out, par)
                    .unwrap_or_else(|e| panic!("params {k}, size {n}: {e}"));
                for i in 0..n {
                    let want = forward_dynamics(p, &s[i].q, &s[i].qd, &f[i]).unwrap();
                    assert_eq!(
                        forward_bits(&out[i]),
                        forward_bits(&want),
                        "params {k}, size {n}, state {i} ({par:?})"
                    );
                }
            }
        }
    }
}

/// The flat-row form (the C ABI's forward batch): every row's qdd of the scalar API, bit for
/// bit; the first failed row named with the rows before it written; partial rows refused.
#[test]
fn forward_qdd_flat_equals_scalar_bit_for_bit() {
    let mut r = Rng::new(0xF1);
    let p = random_params(&mut r);
    let flat = Flat::new(&p);
    for n in [0, 1, 5, 1000, PARALLEL_MIN_ROWS + 3] {
        let (s, f) = forward_inputs(&mut r, &p, n);
        let rows: Vec<f64> = s.iter().flat_map(|x| [x.q, x.qd].concat()).collect();
        let forces: Vec<f64> = f.iter().flatten().copied().collect();
        for par in BOTH {
            let mut qdd = vec![0.0; 3 * n];
            forward_qdd_flat(&flat, &rows, &forces, &mut qdd, par).unwrap();
            for i in 0..n {
                let want = forward_dynamics(&p, &s[i].q, &s[i].qd, &f[i]).unwrap().qdd.map(f64::to_bits);
                assert_eq!([qdd[3 * i], qdd[3 * i + 1], qdd[3 * i + 2]].map(f64::to_bits), want, "size {n}, row {i}");
            }
        }
    }
    let (s, f) = forward_inputs(&mut r, &p, 10);
    let mut rows: Vec<f64> = s.iter().flat_map(|x| [x.q, x.qd].concat()).collect();
    let forces: Vec<f64> = f.iter().flatten().copied().collect();
    rows[FORWARD_STATE_LEN * 6 + 4] = f64::NAN;
    let mut qdd = vec![7.0; 30];
    let err = forward_qdd_flat(&flat, &rows, &forces, &mut qdd, Parallel::Never).unwrap_err();
    assert_eq!(err.index(), Some(6));
    assert!(qdd[..18].iter().all(|v| *v != 7.0) && qdd[18..].iter().all(|v| *v == 7.0));
    let short = forward_qdd_flat(&flat, &rows[..59], &forces, &mut qdd, Parallel::Never).unwrap_err();
    assert_eq!(short, BatchError::PartialRow { name: "states", len: 59, row_len: FORWARD_STATE_LEN });
}

#[test]
fn forward_batch_first_failed_index_and_lengths() {
    let mut r = Rng::new(0xF1);
    let p = Params::paper();
    for (n, at) in [
        (1000, 501),
        (1003, 1002),
        (5 * BLOCK_ROWS, 3 * BLOCK_ROWS + 2),
    ] {
        for bad in ["nan force", "singular"] {
            let (mut s, mut f) = forward_inputs(&mut r, &p, n);
            if bad == "nan force" {
                f[at][1] = f64::NAN;
            } else {
                s[at] = singular_state();
            }
            let want = forward_dynamics(&p, &s[at].q, &s[at].qd, &f[at]).unwrap_err();
            for par in BOTH {
                let mut out = vec![ForwardOutput::default(); n];
                let err = forward_dynamics_batch_with(&p, &s, &f, &mut out, par).unwrap_err();
                assert_eq!(
                    format!("{err:?}"),
                    format!(
                        "{:?}",
                        BatchError::Row {
                            index: at,
                            error: want
                        }
                    ),
                    "{bad} at {at} of {n} ({par:?})"
                );
            }
        }
    }
    let s = vec![State::nominal(); 3];
    let mut out = vec![ForwardOutput::default(); 3];
    assert_eq!(
        forward_dynamics_batch(&p, &s, &[[0.0; 3]; 2], &mut out),
        Err(BatchError::ForceRows {
            states: 3,
            forces: 2
        })
    );
    assert_eq!(
        forward_dynamics_batch(&p, &s, &[[0.0; 3]; 3], &mut out[..1]),
        Err(BatchError::LengthMismatch {
            states: 3,
            outputs: 1
        })
    );
}

/// Every row of `inverse_dynamics_each` is the scalar API's verdict for it, refused rows
/// included (a grid through and past the workspace), on one thread and on the pool.
#[test]
fn each_row_gets_its_own_verdict() {
    let p = Params::paper();
    let states: Vec<State> = (0..5_000)
        .map(|k| State { q: [0.2 + 1e-4 * k as f64, 0.03 * ((k % 7) as f64 - 3.0), 0.01], ..State::default() })
        .collect();
    for par in [Parallel::Never, Parallel::Auto] {
        let mut out = vec![Ok(InverseOutput::default()); states.len()];
        rps3_generated::batch::inverse_dynamics_each(&p, &states, &mut out, par).unwrap();
        let (mut ok, mut refused) = (0, 0);
        for (s, o) in states.iter().zip(&out) {
            assert_eq!(*o, inverse_dynamics(&p, s));
            if o.is_ok() { ok += 1 } else { refused += 1 }
        }
        assert!(ok > 500 && refused > 500, "{ok} {refused}");
    }
    let mut short = vec![Ok(InverseOutput::default()); 3];
    assert!(rps3_generated::batch::inverse_dynamics_each(&p, &states[..4], &mut short, Parallel::Never).is_err());
}
