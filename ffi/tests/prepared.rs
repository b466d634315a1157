//! The ABI 0.1 additions through the C entry points: the prepared parameter set
//! (rps3_prepare, rps3_prepared_*: bit for bit the rps3_params functions, every status, a
//! struct not filled or edited refused), rps3_mass_and_bias (F = M qdd + h), the forward batch
//! and the batches with a status per row (against single calls), the flat form of the struct,
//! messages that report their whole length, and that none of the cyclic-task functions
//! allocates (a counting global allocator).

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use rps3::*;
use rps3_model::testing::{random_params, random_state, SplitMix64};
use rps3_model::{Params, State};

#[path = "support/counting.rs"]
mod counting;
use counting::{allocations_in, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn paper() -> rps3_params {
    let mut p = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut p) }, RPS3_OK);
    p
}

fn prepare(p: &rps3_params) -> rps3_prepared {
    let mut pp = rps3_prepared::default();
    let mut err = [0 as c_char; 64];
    let mut needed = usize::MAX;
    let status = unsafe { rps3_prepare(p, &mut pp, err.as_mut_ptr(), err.len(), &mut needed) };
    assert_eq!(status, RPS3_OK);
    assert_eq!((err[0], needed), (0, 0));
    pp
}

/// States inside and outside the workspace of `p`, with non-finite and overflowing ones.
fn states(p: &Params, seed: u64) -> Vec<[f64; 9]> {
    let mut rng = SplitMix64::new(seed);
    let mut v: Vec<[f64; 9]> = (0..300).map(|_| random_state(&mut rng, p).to_array()).collect();
    for k in 0..60 {
        let mut s = State::nominal().to_array();
        s[0] = 0.6 - k as f64 * 0.01; // down through the leg limit and the singular pose
        v.push(s);
    }
    for (i, bad) in [f64::NAN, f64::INFINITY, 1e160].into_iter().enumerate() {
        let mut s = State::nominal().to_array();
        s[3 + i] = bad;
        v.push(s);
    }
    v
}

fn robots() -> Vec<Params> {
    let mut rng = SplitMix64::new(7);
    let mut v = vec![Params::paper()];
    v.extend((0..3).map(|_| random_params(&mut rng)));
    v
}

fn seen(statuses: &mut [bool; 32], code: std::ffi::c_int) {
    statuses[code as usize] = true;
}

fn bits<const N: usize>(v: &[f64; N]) -> [u64; N] {
    v.map(f64::to_bits)
}

#[test]
fn prepared_functions_are_the_params_functions_bit_for_bit() {
    let (mut n_ok, mut n_err) = (0, 0);
    for (k, robot) in robots().iter().enumerate() {
        let p = rps3_params::from_params(robot);
        let pp = prepare(&p);
        let mut back = rps3_params::default();
        assert_eq!(unsafe { rps3_prepared_params(&pp, &mut back) }, RPS3_OK);
        assert_eq!(back, p);
        for s in states(robot, k as u64) {
            let (q, qd, qdd) = (s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr());
            let (mut a, mut b) = ([7.0; 3], [7.0; 3]);
            let sa = unsafe { rps3_inverse_dynamics(&p, q, qd, qdd, a.as_mut_ptr()) };
            let sb = unsafe { rps3_prepared_inverse_dynamics(&pp, q, qd, qdd, b.as_mut_ptr()) };
            assert_eq!((sa, bits(&a)), (sb, bits(&b)), "{s:?}");
            let (mut fa, mut fb) = (rps3_output::default(), rps3_output::default());
            let sa = unsafe { rps3_inverse_dynamics_full(&p, q, qd, qdd, &mut fa) };
            let sb = unsafe { rps3_prepared_inverse_dynamics_full(&pp, q, qd, qdd, &mut fb) };
            assert_eq!((sa, format!("{fa:?}")), (sb, format!("{fb:?}")));
            let force = [8600.0, 4700.0 + s[0], 4700.0];
            let (mut a, mut b) = ([7.0; 3], [7.0; 3]);
            let sa = unsafe { rps3_forward_dynamics(&p, q, qd, force.as_ptr(), a.as_mut_ptr()) };
            let sb = unsafe { rps3_prepared_forward_dynamics(&pp, q, qd, force.as_ptr(), b.as_mut_ptr()) };
            assert_eq!((sa, bits(&a)), (sb, bits(&b)), "{s:?}");
            let (mut ma, mut ha, mut mb, mut hb) = ([7.0; 9], [7.0; 3], [7.0; 9], [7.0; 3]);
            let sa = unsafe { rps3_mass_and_bias(&p, q, qd, ma.as_mut_ptr(), ha.as_mut_ptr()) };
            let sb = unsafe { rps3_prepared_mass_and_bias(&pp, q, qd, mb.as_mut_ptr(), hb.as_mut_ptr()) };
            assert_eq!((sa, bits(&ma), bits(&ha)), (sb, bits(&mb), bits(&hb)));
            if sa == RPS3_OK {
                n_ok += 1;
            } else {
                n_err += 1;
            }
        }
    }
    assert!(n_ok > 500 && n_err > 100, "{n_ok} accepted, {n_err} refused");
}

/// F = M qdd + h: the inverse dynamics' force from M and h of the same state.
#[test]
fn mass_and_bias_give_the_inverse_dynamics() {
    let mut checked = 0;
    for (k, robot) in robots().iter().enumerate() {
        let p = rps3_params::from_params(robot);
        for s in states(robot, 100 + k as u64) {
            let (mut m, mut h, mut f) = ([0.0; 9], [0.0; 3], [0.0; 3]);
            let st = unsafe { rps3_mass_and_bias(&p, s.as_ptr(), s[3..].as_ptr(), m.as_mut_ptr(), h.as_mut_ptr()) };
            let si = unsafe { rps3_inverse_dynamics(&p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), f.as_mut_ptr()) };
            if st != RPS3_OK || si != RPS3_OK {
                continue;
            }
            for i in 0..3 {
                let from_mh = (0..3).map(|j| m[3 * i + j] * s[6 + j]).sum::<f64>() + h[i];
                let scale = f.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                assert!((from_mh - f[i]).abs() <= 1e-9 * scale, "F{} = {} vs M qdd + h = {from_mh}", i + 1, f[i]);
            }
            checked += 1;
        }
    }
    assert!(checked > 500, "{checked}");
    // NULL outputs are refused before any work.
    let p = paper();
    let s = State::nominal().to_array();
    let mut h = [0.0; 3];
    assert_eq!(
        unsafe { rps3_mass_and_bias(&p, s.as_ptr(), s[3..].as_ptr(), null_mut(), h.as_mut_ptr()) },
        RPS3_ERR_NULL_POINTER
    );
}

#[test]
fn a_struct_rps3_prepare_did_not_fill_is_refused() {
    let pp = prepare(&paper());
    let s = State::nominal().to_array();
    let mut f = [7.0; 3];
    let call = |pp: &rps3_prepared, f: &mut [f64; 3]| unsafe {
        rps3_prepared_inverse_dynamics(pp, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), f.as_mut_ptr())
    };
    assert_eq!(call(&pp, &mut f), RPS3_OK);
    let copy = pp;
    assert_eq!(call(&copy, &mut f), RPS3_OK, "a copy is as good as the original");
    f = [7.0; 3];
    assert_eq!(call(&rps3_prepared::default(), &mut f), RPS3_ERR_NOT_PREPARED);
    for word in [0, 1, 2, 3, 10, 47, 59, 60, 63] {
        let mut edited = pp;
        edited.opaque[word] += 1.0;
        assert_eq!(call(&edited, &mut f), RPS3_ERR_NOT_PREPARED, "word {word}");
    }
    assert_eq!(f, [7.0; 3], "nothing written");
    assert_eq!(
        unsafe { rps3_prepared_inverse_dynamics(null(), s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), f.as_mut_ptr()) },
        RPS3_ERR_NULL_POINTER
    );
    let text = unsafe { CStr::from_ptr(rps3_status_string(RPS3_ERR_NOT_PREPARED)) };
    assert!(text.to_str().unwrap().contains("rps3_prepare"), "{text:?}");
}

#[test]
fn prepare_refuses_invalid_sets_with_the_whole_message_length() {
    let mut bad = paper();
    bad.platform.mass = -1.0;
    bad.cylinder.inertia_axial = 1.0;
    let mut pp = rps3_prepared::default();
    let mut needed = 0usize;
    let status = unsafe { rps3_prepare(&bad, &mut pp, null_mut(), 0, &mut needed) };
    assert_eq!(status, RPS3_ERR_INVALID_PARAMS);
    assert_eq!(pp, rps3_prepared::default(), "out is written only on success");
    assert!(needed > 40, "{needed}");
    // A buffer of needed + 1 bytes holds it whole, and it names both values.
    let mut buf = vec![0x55 as c_char; needed + 1];
    let mut again = 0usize;
    unsafe { rps3_prepare(&bad, &mut pp, buf.as_mut_ptr(), buf.len(), &mut again) };
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string();
    assert_eq!((text.len(), again), (needed, needed));
    assert!(text.contains("platform.mass") && text.contains("cylinder.inertia_axial"), "{text}");
    // A shorter one gets a prefix, and the same length.
    let mut short = [0x55 as c_char; 16];
    unsafe { rps3_params_validate_ex(&bad, short.as_mut_ptr(), short.len(), &mut again) };
    let cut = unsafe { CStr::from_ptr(short.as_ptr()) }.to_str().unwrap();
    assert_eq!((cut.len(), again), (15, needed));
    assert!(text.starts_with(cut));
    // rps3_params_load_ex: the length of the message naming a missing file.
    let missing = CString::new("/nonexistent/robot.toml").unwrap();
    let mut out = rps3_params::default();
    let status = unsafe { rps3_params_load_ex(missing.as_ptr(), &mut out, null_mut(), 0, &mut again) };
    assert_eq!(status, RPS3_ERR_IO);
    assert!(again > "/nonexistent/robot.toml".len(), "{again}");
    // NULLs.
    assert_eq!(unsafe { rps3_prepare(null(), &mut pp, null_mut(), 0, null_mut()) }, RPS3_ERR_NULL_POINTER);
    assert_eq!(unsafe { rps3_prepare(&paper(), null_mut(), null_mut(), 0, null_mut()) }, RPS3_ERR_NULL_POINTER);
}

/// Rows: every fifth outside the workspace or not finite.
fn batch_rows(robot: &Params, seed: u64, n: usize) -> Vec<[f64; 9]> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|i| {
            let mut s = random_state(&mut rng, robot).to_array();
            match i % 10 {
                3 => s[0] = 0.05,
                8 => s[4] = f64::NAN,
                _ => {}
            }
            s
        })
        .collect()
}

#[test]
fn batches_with_a_status_per_row_are_single_calls() {
    for (k, robot) in robots().iter().enumerate() {
        let p = rps3_params::from_params(robot);
        let pp = prepare(&p);
        let rows = batch_rows(robot, 50 + k as u64, 203);
        let n = rows.len();
        let flat: Vec<f64> = rows.iter().flatten().copied().collect();
        // Inverse, both forms.
        let (mut fa, mut fb) = (vec![7.0; 3 * n], vec![7.0; 3 * n]);
        let (mut ra, mut rb) = (vec![-1; n], vec![-1; n]);
        let sa = unsafe { rps3_inverse_dynamics_batch_status(&p, n, flat.as_ptr(), fa.as_mut_ptr(), ra.as_mut_ptr()) };
        let sb = unsafe { rps3_prepared_inverse_dynamics_batch(&pp, n, flat.as_ptr(), fb.as_mut_ptr(), rb.as_mut_ptr()) };
        assert_eq!(sa, sb);
        assert_eq!(fa.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), fb.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        assert_eq!(ra, rb);
        let mut first = RPS3_OK;
        for (i, s) in rows.iter().enumerate() {
            let mut f = [0.0; 3];
            let st = unsafe { rps3_inverse_dynamics(&p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), f.as_mut_ptr()) };
            assert_eq!(ra[i], st, "row {i}");
            if st == RPS3_OK {
                assert_eq!(bits(&f), [fa[3 * i], fa[3 * i + 1], fa[3 * i + 2]].map(f64::to_bits), "row {i}");
            } else {
                assert!(fa[3 * i..3 * i + 3].iter().all(|v| v.is_nan()), "row {i}");
                if first == RPS3_OK {
                    first = st;
                }
            }
        }
        assert_ne!(first, RPS3_OK);
        assert_eq!(sa, first);
        assert!(ra.iter().filter(|&&r| r != RPS3_OK).count() >= n / 5);

        // Forward: rows of 6 and forces of 3; the stop-at-first batch and both status forms.
        let states6: Vec<f64> = rows.iter().flat_map(|s| s[..6].to_vec()).collect();
        let forces: Vec<f64> = (0..n).flat_map(|i| [8600.0 + i as f64, 4700.0, 4700.0 - i as f64]).collect();
        let (mut qa, mut qb, mut qc) = (vec![7.0; 3 * n], vec![7.0; 3 * n], vec![7.0; 3 * n]);
        let (mut ra, mut rb) = (vec![-1; n], vec![-1; n]);
        let sa = unsafe {
            rps3_forward_dynamics_batch_status(&p, n, states6.as_ptr(), forces.as_ptr(), qa.as_mut_ptr(), ra.as_mut_ptr())
        };
        let sb = unsafe {
            rps3_prepared_forward_dynamics_batch(&pp, n, states6.as_ptr(), forces.as_ptr(), qb.as_mut_ptr(), rb.as_mut_ptr())
        };
        let mut failed = usize::MAX;
        let sc = unsafe { rps3_forward_dynamics_batch(&p, n, states6.as_ptr(), forces.as_ptr(), qc.as_mut_ptr(), &mut failed) };
        assert_eq!((sa, &ra), (sb, &rb));
        assert_eq!(qa.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), qb.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        let first_bad = ra.iter().position(|&r| r != RPS3_OK).unwrap();
        assert_eq!((sc, failed), (ra[first_bad], first_bad));
        for i in 0..n {
            let mut qdd = [0.0; 3];
            let st = unsafe {
                rps3_forward_dynamics(&p, states6[6 * i..].as_ptr(), states6[6 * i + 3..].as_ptr(), forces[3 * i..].as_ptr(), qdd.as_mut_ptr())
            };
            assert_eq!(ra[i], st, "row {i}");
            let got = [qa[3 * i], qa[3 * i + 1], qa[3 * i + 2]];
            if st == RPS3_OK {
                assert_eq!(bits(&qdd), bits(&got));
            } else {
                assert!(got.iter().all(|v| v.is_nan()));
            }
            let stopped = [qc[3 * i], qc[3 * i + 1], qc[3 * i + 2]];
            if i < first_bad {
                assert_eq!(bits(&qdd), bits(&stopped));
            } else {
                assert_eq!(stopped, [7.0; 3], "row {i} after the first failure is not written");
            }
        }
    }
}

#[test]
fn batch_arguments_are_checked_before_any_row() {
    let p = paper();
    let pp = prepare(&p);
    let s = State::nominal().to_array();
    let mut f = [7.0; 6];
    let mut r = [-1; 2];
    let two: Vec<f64> = s.iter().chain(&s).copied().collect();
    // n = 0: NULL arrays are fine.
    assert_eq!(unsafe { rps3_inverse_dynamics_batch_status(&p, 0, null(), null_mut(), null_mut()) }, RPS3_OK);
    assert_eq!(unsafe { rps3_prepared_forward_dynamics_batch(&pp, 0, null(), null(), null_mut(), null_mut()) }, RPS3_OK);
    assert_eq!(unsafe { rps3_inverse_dynamics_batch_status(&p, 2, two.as_ptr(), f.as_mut_ptr(), null_mut()) }, RPS3_ERR_NULL_POINTER);
    assert_eq!(unsafe { rps3_inverse_dynamics_batch_status(&p, usize::MAX / 8, two.as_ptr(), f.as_mut_ptr(), r.as_mut_ptr()) }, RPS3_ERR_BAD_ARGUMENT);
    // Outputs overlapping the inputs.
    let mut inout = two.clone();
    let out = inout.as_mut_ptr();
    assert_eq!(unsafe { rps3_inverse_dynamics_batch_status(&p, 2, out, out, r.as_mut_ptr()) }, RPS3_ERR_BAD_ARGUMENT);
    let mut bad = p;
    bad.platform.mass = 0.0;
    assert_eq!(unsafe { rps3_inverse_dynamics_batch_status(&bad, 2, two.as_ptr(), f.as_mut_ptr(), r.as_mut_ptr()) }, RPS3_ERR_INVALID_PARAMS);
    assert_eq!((f, r), ([7.0; 6], [-1; 2]), "nothing written on an argument error");
    let mut failed = 99;
    let forces = [8600.0, 4700.0, 4700.0, 8600.0, 4700.0, 4700.0];
    assert_eq!(unsafe { rps3_forward_dynamics_batch(&bad, 2, two.as_ptr(), forces.as_ptr(), f.as_mut_ptr(), &mut failed) }, RPS3_ERR_INVALID_PARAMS);
    assert_eq!(failed, 0);
    assert_eq!(unsafe { rps3_prepared_inverse_dynamics_batch(&rps3_prepared::default(), 2, two.as_ptr(), f.as_mut_ptr(), r.as_mut_ptr()) }, RPS3_ERR_NOT_PREPARED);
}

#[test]
fn the_flat_form_is_the_struct_and_the_kernel_layout() {
    let p = paper();
    let mut flat = [0.0; RPS3_N_PARAMS_ALL];
    assert_eq!(unsafe { rps3_params_to_flat(&p, flat.as_mut_ptr()) }, RPS3_OK);
    assert_eq!(flat[..RPS3_N_PARAMS], Params::paper().to_array());
    assert_eq!(flat[RPS3_N_PARAMS..], Params::paper().limits_array());
    // SAFETY: rps3_params is 57 doubles (checked at compile time in the crate).
    let raw: [f64; RPS3_N_PARAMS_ALL] = unsafe { std::mem::transmute(p) };
    assert_eq!(bits(&raw), bits(&flat));
    let mut back = rps3_params::default();
    assert_eq!(unsafe { rps3_params_from_flat(flat.as_ptr(), &mut back) }, RPS3_OK);
    assert_eq!(back, p);
    assert_eq!(unsafe { rps3_params_to_flat(&p, null_mut()) }, RPS3_ERR_NULL_POINTER);
    // The paper struct is Params::paper()'s, bit for bit.
    assert_eq!(p, rps3_params::from_params(&Params::paper()));
}

/// What a cyclic task calls allocates nothing: getting the paper robot, validating and
/// preparing a valid set, and every prepared evaluation and batch, on success and on errors.
#[test]
fn the_cyclic_task_path_allocates_nothing() {
    let mut p = rps3_params::default();
    let mut pp = rps3_prepared::default();
    let mut err = [0 as c_char; 128];
    let mut needed = 0usize;
    let n = allocations_in(|| unsafe {
        assert_eq!(rps3_params_paper(&mut p), RPS3_OK);
        assert_eq!(rps3_params_validate(&p, err.as_mut_ptr(), err.len()), RPS3_OK);
        assert_eq!(rps3_params_validate_ex(&p, err.as_mut_ptr(), err.len(), &mut needed), RPS3_OK);
        assert_eq!(rps3_prepare(&p, &mut pp, err.as_mut_ptr(), err.len(), &mut needed), RPS3_OK);
    });
    assert_eq!(n, 0, "rps3_params_paper, _validate and rps3_prepare allocated {n} times");
    let robot = Params::paper();
    let rows = batch_rows(&robot, 3, 64);
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let states6: Vec<f64> = rows.iter().flat_map(|s| s[..6].to_vec()).collect();
    let forces = vec![5000.0; 3 * rows.len()];
    let (mut f, mut qdd, mut st) = (vec![0.0; 3 * rows.len()], vec![0.0; 3 * rows.len()], vec![0; rows.len()]);
    // Which statuses were seen (a fixed array: a set would allocate inside the measurement).
    let mut statuses = [false; 32];
    let n = allocations_in(|| unsafe {
        for s in &rows {
            let (q, qd, qdd_in) = (s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr());
            let (mut out, mut full, mut m, mut h) = ([0.0; 3], rps3_output::default(), [0.0; 9], [0.0; 3]);
            seen(&mut statuses, rps3_prepared_inverse_dynamics(&pp, q, qd, qdd_in, out.as_mut_ptr()));
            seen(&mut statuses, rps3_prepared_inverse_dynamics_full(&pp, q, qd, qdd_in, &mut full));
            seen(&mut statuses, rps3_prepared_forward_dynamics(&pp, q, qd, forces.as_ptr(), out.as_mut_ptr()));
            seen(&mut statuses, rps3_prepared_mass_and_bias(&pp, q, qd, m.as_mut_ptr(), h.as_mut_ptr()));
            seen(&mut statuses, rps3_mass_and_bias(&p, q, qd, m.as_mut_ptr(), h.as_mut_ptr()));
        }
        let k = rows.len();
        rps3_prepared_inverse_dynamics_batch(&pp, k, flat.as_ptr(), f.as_mut_ptr(), st.as_mut_ptr());
        rps3_inverse_dynamics_batch_status(&p, k, flat.as_ptr(), f.as_mut_ptr(), st.as_mut_ptr());
        rps3_prepared_forward_dynamics_batch(&pp, k, states6.as_ptr(), forces.as_ptr(), qdd.as_mut_ptr(), st.as_mut_ptr());
        rps3_forward_dynamics_batch_status(&p, k, states6.as_ptr(), forces.as_ptr(), qdd.as_mut_ptr(), st.as_mut_ptr());
        let mut failed = 0;
        rps3_forward_dynamics_batch(&p, k, states6.as_ptr(), forces.as_ptr(), qdd.as_mut_ptr(), &mut failed);
        let mut all = [0.0; RPS3_N_PARAMS_ALL];
        rps3_params_to_flat(&p, all.as_mut_ptr());
        rps3_prepared_inverse_dynamics(&rps3_prepared::default(), flat.as_ptr(), flat.as_ptr(), flat.as_ptr(), f.as_mut_ptr());
    });
    assert_eq!(n, 0, "the prepared evaluation path allocated {n} times");
    for code in [RPS3_OK, RPS3_ERR_WORKSPACE, RPS3_ERR_NON_FINITE_INPUT] {
        assert!(statuses[code as usize], "status {code} not reached: {statuses:?}");
    }
}
