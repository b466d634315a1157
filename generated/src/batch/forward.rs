//! Forward dynamics of many states: the lane form of the forward kernel, as for inverse
//! dynamics in the parent module (same threading, same exact-error fallback).

use multiversion::multiversion;
use rayon::prelude::*;
use rps3_model::{ForwardKernelOutput, ForwardOutput, Params, State, Workspace, DET_JA_MIN, N_FORWARD_OUT};

use super::{lane, run_parallel, BatchError, Lanes, Parallel, SimdLevel, BLOCK_ROWS, CHUNK_GROUPS, LANES, PARALLEL_MIN_ROWS};
use crate::{check_forward, forward_flat, Flat};

/// Forward dynamics of every state: `qdd` of `states[i]` (its `q` and `qd`; its `qdd` is not
/// read) under the actuator forces `forces[i]`, into `out[i]`, on the thread pool for large
/// batches. Results and errors are those of [`crate::forward_dynamics`], bit for bit.
pub fn forward_dynamics_batch(
    p: &Params,
    states: &[State],
    forces: &[[f64; 3]],
    out: &mut [ForwardOutput],
) -> Result<(), BatchError> {
    forward_dynamics_batch_with(p, states, forces, out, Parallel::Auto)
}

/// [`forward_dynamics_batch`] with a choice of threading.
pub fn forward_dynamics_batch_with(
    p: &Params,
    states: &[State],
    forces: &[[f64; 3]],
    out: &mut [ForwardOutput],
    parallel: Parallel,
) -> Result<(), BatchError> {
    forward_dynamics_batch_at(p, states, forces, out, parallel, SimdLevel::selected())
}

/// [`forward_dynamics_batch_with`] through the version `level` of the lane loop instead of
/// the selected one (for tests and benchmarks; the results are the same bit for bit). A
/// level this CPU lacks runs the baseline version.
pub fn forward_dynamics_batch_at(
    p: &Params,
    states: &[State],
    forces: &[[f64; 3]],
    out: &mut [ForwardOutput],
    parallel: Parallel,
    level: SimdLevel,
) -> Result<(), BatchError> {
    if forces.len() != states.len() {
        return Err(BatchError::ForceRows {
            states: states.len(),
            forces: forces.len(),
        });
    }
    if out.len() != states.len() {
        return Err(BatchError::LengthMismatch {
            states: states.len(),
            outputs: out.len(),
        });
    }
    let flat = Flat::new(p);
    let block = |base: usize, (s, f): (&[State], &[[f64; 3]]), o: &mut [ForwardOutput]| {
        eval_block(level, &flat, base, s, f, o)
    };
    if parallel == Parallel::Auto && states.len() >= PARALLEL_MIN_ROWS {
        run_parallel(
            states
                .par_chunks(BLOCK_ROWS)
                .zip(forces.par_chunks(BLOCK_ROWS))
                .zip(out.par_chunks_mut(BLOCK_ROWS)),
            block,
        )
    } else {
        block(0, (states, forces), out)
    }
}

/// As the parent module's inverse `eval_block`: lane groups, [`CHUNK_GROUPS`] at a time,
/// through the dispatched group loop with one branch-free check per group, the scalar path
/// for a failing group and the last partial group.
#[allow(clippy::needless_range_loop)] // transpositions: both indices are needed
fn eval_block(
    level: SimdLevel,
    p: &Flat,
    base: usize,
    states: &[State],
    forces: &[[f64; 3]],
    out: &mut [ForwardOutput],
) -> Result<(), BatchError> {
    let n = states.len();
    let groups = n / LANES;
    let mut x = [Inputs::default(); CHUNK_GROUPS];
    let mut o = [[[0.0; LANES]; N_FORWARD_OUT]; CHUNK_GROUPS];
    let mut ok = [false; CHUNK_GROUPS];
    for g0 in (0..groups).step_by(CHUNK_GROUPS) {
        let m = CHUNK_GROUPS.min(groups - g0);
        for (j, xj) in x[..m].iter_mut().enumerate() {
            let i0 = (g0 + j) * LANES;
            for l in 0..LANES {
                let (s, fl) = (&states[i0 + l], &forces[i0 + l]);
                for k in 0..3 {
                    xj.q[k][l] = s.q[k];
                    xj.qd[k][l] = s.qd[k];
                    xj.f[k][l] = fl[k];
                }
            }
        }
        forward_groups(level, p, &x[..m], &mut o[..m], &mut ok[..m]);
        for j in 0..m {
            let i0 = (g0 + j) * LANES;
            if ok[j] {
                for l in 0..LANES {
                    out[i0 + l] = ForwardKernelOutput::from_array(&lane(&o[j], l)).out;
                }
                continue;
            }
            for l in 0..LANES {
                let i = i0 + l;
                let s = &states[i];
                out[i] = check_forward(&p.workspace, &s.q, &s.qd, &forces[i], &lane(&o[j], l)).map_err(
                    |error| BatchError::Row {
                        index: base + i,
                        error,
                    },
                )?;
            }
        }
    }
    for i in groups * LANES..n {
        let s = &states[i];
        out[i] = forward_flat(p, &s.q, &s.qd, &forces[i]).map_err(|error| BatchError::Row {
            index: base + i,
            error,
        })?;
    }
    Ok(())
}

/// The inputs of one lane group: positions, velocities and forces.
#[derive(Clone, Copy, Default)]
struct Inputs {
    q: Lanes<3>,
    qd: Lanes<3>,
    f: Lanes<3>,
}

/// The forward lane kernel and its check over the groups `x` into `o` and `ok`, as the body
/// of one compiled version (see the parent module's `inverse_group_loop`).
macro_rules! forward_group_loop {
    ($p:expr, $x:expr, $o:expr, $ok:expr) => {{
        #[cfg(not(feature = "libm"))]
        rps3_codegen_macro::kernels!(math = std, kernels = [forward_prepared], lanes = 4);
        #[cfg(feature = "libm")]
        rps3_codegen_macro::kernels!(math = libm, kernels = [forward_prepared], lanes = 4);
        let p: &Flat = $p;
        for ((x, o), ok) in $x.iter().zip($o.iter_mut()).zip($ok.iter_mut()) {
            forward_prepared_kernel_x4(&p.params, &p.pre.forward, &x.q, &x.qd, &x.f, o);
            *ok = all_pass(&p.workspace, &x.q, &x.qd, &x.f, o);
        }
    }};
}

/// The forward group loop for `level` (a level the CPU lacks runs the baseline version).
fn forward_groups(level: SimdLevel, p: &Flat, x: &[Inputs], o: &mut [Lanes<N_FORWARD_OUT>], ok: &mut [bool]) {
    match level {
        SimdLevel::Avx512 => forward_groups_avx512(p, x, o, ok),
        SimdLevel::Avx2 => forward_groups_avx2(p, x, o, ok),
        SimdLevel::Baseline => forward_groups_baseline(p, x, o, ok),
    }
}

fn forward_groups_baseline(p: &Flat, x: &[Inputs], o: &mut [Lanes<N_FORWARD_OUT>], ok: &mut [bool]) {
    forward_group_loop!(p, x, o, ok)
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn forward_groups_avx2(p: &Flat, x: &[Inputs], o: &mut [Lanes<N_FORWARD_OUT>], ok: &mut [bool]) {
    multiversion::target::match_target! {
        "x86_64+avx2+fma" => forward_group_loop!(p, x, o, ok),
        _ => forward_groups_baseline(p, x, o, ok),
    }
}

#[multiversion(targets("x86_64+avx512f+avx512vl+avx512dq+avx512bw"))]
fn forward_groups_avx512(p: &Flat, x: &[Inputs], o: &mut [Lanes<N_FORWARD_OUT>], ok: &mut [bool]) {
    multiversion::target::match_target! {
        "x86_64+avx512f+avx512vl+avx512dq+avx512bw" => forward_group_loop!(p, x, o, ok),
        _ => forward_groups_baseline(p, x, o, ok),
    }
}

/// Whether every lane passes the checks of the scalar API (finite inputs and outputs,
/// the workspace, positive legs, `|det JA| >= DET_JA_MIN`, `det M != 0`); a sufficient
/// condition: a lane that fails it goes through the exact scalar checks.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane `l` of several arrays
fn all_pass(
    ws: &Workspace,
    q: &[[f64; LANES]; 3],
    qd: &[[f64; LANES]; 3],
    f: &[[f64; LANES]; 3],
    o: &[[f64; LANES]; N_FORWARD_OUT],
) -> bool {
    let mut ok = true;
    for v in q.iter().chain(qd).chain(f).chain(o) {
        for x in v {
            ok &= x.is_finite();
        }
    }
    let k = ForwardKernelOutput::from_array(o);
    for l in 0..LANES {
        let leg_len = lane(&k.leg_len, l);
        ok &= (leg_len[0] > 0.0) & (leg_len[1] > 0.0) & (leg_len[2] > 0.0);
        ok &= (k.det_ja[l].abs() >= DET_JA_MIN) & (k.det_m[l].abs() > 0.0);
        ok &= ws.holds(&[q[0][l], q[1][l], q[2][l]], &leg_len, k.det_ja[l]);
    }
    ok
}
