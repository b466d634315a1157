//! The compiled versions of the batch lane loops (`SimdLevel`): the one selected is the one
//! the CPU's features call for, and every version gives the scalar API's results and errors
//! bit for bit (enabling FMA must change no result: Rust does not contract `a * b + c`).
//! A level this CPU lacks runs the baseline version, so every level is run here; on a CPU
//! with AVX-512 (the development machine) all three versions are exercised.

mod common;

use common::*;
use rps3_generated::batch::{
    forward_dynamics_batch_at, inverse_dynamics_batch_at, simd_level, BatchError, Parallel, SimdLevel, BLOCK_ROWS,
    LANES, PARALLEL_MIN_ROWS,
};
use rps3_generated::{forward_dynamics, inverse_dynamics};
use rps3_model::{ForwardOutput, InverseOutput, Params, State};

const BOTH: [Parallel; 2] = [Parallel::Never, Parallel::Auto];

/// Sizes: a partial lane group, several group chunks with a partial last chunk and group,
/// and a parallel batch over several blocks.
const SIZES: [usize; 4] = [3, 16 * LANES * 3 + 4 * 5 + 3, 1000, PARALLEL_MIN_ROWS + BLOCK_ROWS / 2 + 1];

fn inverse_bits(o: &InverseOutput) -> [u64; 17] {
    o.to_array().map(f64::to_bits)
}

fn forward_bits(o: &ForwardOutput) -> Vec<u64> {
    o.qdd.iter().chain(o.mass_matrix.as_flattened()).chain(&o.bias).map(|v| v.to_bits()).collect()
}

/// The level std's own feature detection calls for (independent of the crate's dispatch).
fn expected_best() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        let has = |f: &[bool]| f.iter().all(|&x| x);
        use std::arch::is_x86_feature_detected as d;
        let avx2 = has(&[d!("avx2"), d!("fma")]);
        let avx512 = has(&[d!("avx512f"), d!("avx512vl"), d!("avx512dq"), d!("avx512bw")]);
        if avx2 && avx512 {
            return SimdLevel::Avx512;
        }
        if avx2 {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::Baseline
}

#[test]
fn the_selected_version_is_the_one_the_cpu_calls_for() {
    let best = expected_best();
    assert_eq!(SimdLevel::best_supported(), best);
    // The best the CPU supports (with 8 lanes AVX-512 measured fastest; `SimdLevel::selected`).
    assert_eq!(SimdLevel::selected(), best);
    assert_eq!(simd_level(), SimdLevel::selected().name());
    for level in SimdLevel::ALL {
        assert_eq!(level.is_supported(), level <= best, "{level}");
    }
    assert_eq!(SimdLevel::ALL.map(SimdLevel::name), ["baseline", "avx2", "avx512"]);
    assert_eq!(SimdLevel::Avx2.to_string(), "avx2");
}

#[test]
fn every_version_equals_the_scalar_api_bit_for_bit() {
    let mut r = Rng::new(0x51D);
    let mut params = vec![Params::paper()];
    params.extend((0..2).map(|_| random_params(&mut r)));
    for (k, p) in params.iter().enumerate() {
        for n in SIZES {
            let states: Vec<State> = (0..n).map(|_| random_state(&mut r, p)).collect();
            let want: Vec<InverseOutput> = states
                .iter()
                .enumerate()
                .map(|(i, s)| inverse_dynamics(p, s).unwrap_or_else(|e| panic!("params {k}, state {i}: {e}")))
                .collect();
            // The forces that hold each state, perturbed: forward dynamics away from rest.
            let forces: Vec<[f64; 3]> =
                want.iter().map(|o| o.force.map(|f| f * (1.0 + r.uniform(-0.1, 0.1)))).collect();
            let fwant: Vec<ForwardOutput> = states
                .iter()
                .zip(&forces)
                .map(|(s, f)| forward_dynamics(p, &s.q, &s.qd, f).unwrap())
                .collect();
            for level in SimdLevel::ALL {
                for par in BOTH {
                    let case = format!("params {k}, {n} states, {level} ({par:?})");
                    let mut out = vec![InverseOutput::default(); n];
                    inverse_dynamics_batch_at(p, &states, &mut out, par, level)
                        .unwrap_or_else(|e| panic!("{case}: {e}"));
                    for i in 0..n {
                        assert_eq!(inverse_bits(&out[i]), inverse_bits(&want[i]), "{case}: state {i}");
                    }
                    let mut fout = vec![ForwardOutput::default(); n];
                    forward_dynamics_batch_at(p, &states, &forces, &mut fout, par, level)
                        .unwrap_or_else(|e| panic!("{case}: forward: {e}"));
                    for i in 0..n {
                        assert_eq!(forward_bits(&fout[i]), forward_bits(&fwant[i]), "{case}: forward state {i}");
                    }
                }
            }
        }
    }
}

/// The paper's robot at its nearest singular pose (legs folded down): |det JA| ~ 0.
fn singular_state() -> State {
    State { q: [0.086 - 0.416 * 0.101868 / 1.729312, 0.0, 0.0], ..State::default() }
}

#[test]
fn every_version_reports_the_scalar_api_first_error() {
    let p = Params::paper();
    let mut nan = State::nominal();
    nan.qd[1] = f64::NAN;
    let overflow = State { q: [0.516, 0.0, 0.0], qd: [0.0, 1e160, 0.0], ..State::default() };
    let outside = State { q: [10.0, 0.0, 0.0], ..State::default() };
    let mut r = Rng::new(0xE77);
    let n = 16 * LANES * 2 + 9;
    let base: Vec<State> = (0..n).map(|_| random_state(&mut r, &p)).collect();
    // In the second chunk of lane groups, in a later group of the same chunk, in the last
    // partial group.
    for (bad, what) in [(nan, "NaN betad"), (singular_state(), "singular"), (overflow, "overflow"), (outside, "outside")] {
        let want = inverse_dynamics(&p, &bad).expect_err(what);
        for at in [16 * LANES + 6, n - 2] {
            let mut states = base.clone();
            states[at] = bad;
            states[n - 1] = bad;
            let forces: Vec<[f64; 3]> = states
                .iter()
                .map(|s| inverse_dynamics(&p, s).map_or([f64::NAN; 3], |o| o.force))
                .collect();
            for level in SimdLevel::ALL {
                let case = format!("{what} at {at} of {n}, {level}");
                let mut out = vec![InverseOutput::default(); n];
                let err = inverse_dynamics_batch_at(&p, &states, &mut out, Parallel::Never, level).expect_err(&case);
                // As Debug text: an error may hold a NaN value, which == would refuse.
                assert_eq!(format!("{err:?}"), format!("{:?}", BatchError::Row { index: at, error: want }), "{case}");
                for i in 0..at {
                    assert_eq!(inverse_bits(&out[i]), inverse_bits(&inverse_dynamics(&p, &states[i]).unwrap()), "{case}");
                }
                // Forward: the same bad state (its forces are NaN where inverse dynamics failed).
                let fwant = forward_dynamics(&p, &states[at].q, &states[at].qd, &forces[at]).expect_err(&case);
                let mut fout = vec![ForwardOutput::default(); n];
                let ferr =
                    forward_dynamics_batch_at(&p, &states, &forces, &mut fout, Parallel::Never, level).expect_err(&case);
                assert_eq!(
                    format!("{ferr:?}"),
                    format!("{:?}", BatchError::Row { index: at, error: fwant }),
                    "{case}: forward"
                );
            }
        }
    }
}
