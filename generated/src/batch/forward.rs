//! Forward dynamics of many states: the lane form of the forward kernel, as for inverse
//! dynamics in the parent module (same threading, same exact-error fallback).

use rayon::prelude::*;
use rps3_model::{ForwardKernelOutput, ForwardOutput, Params, State, Workspace, DET_JA_MIN, N_FORWARD_OUT};

use super::{run_parallel, BatchError, Parallel, BLOCK_ROWS, LANES, PARALLEL_MIN_ROWS};
use crate::{check_forward, forward_flat, Flat};

#[cfg(not(feature = "libm"))]
rps3_codegen_macro::kernels!(math = std, kernels = [forward], lanes = 4);
#[cfg(feature = "libm")]
rps3_codegen_macro::kernels!(math = libm, kernels = [forward], lanes = 4);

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
        eval_block(&flat, base, s, f, o)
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

/// As the parent module's inverse `eval_block`: lane groups with one branch-free check, the
/// scalar path for a failing group and the last partial group.
fn eval_block(
    p: &Flat,
    base: usize,
    states: &[State],
    forces: &[[f64; 3]],
    out: &mut [ForwardOutput],
) -> Result<(), BatchError> {
    let n = states.len();
    let groups = n / LANES;
    let mut q = [[0.0; LANES]; 3];
    let mut qd = [[0.0; LANES]; 3];
    let mut f = [[0.0; LANES]; 3];
    let mut o = [[0.0; LANES]; N_FORWARD_OUT];
    for g in 0..groups {
        let i0 = g * LANES;
        for l in 0..LANES {
            let (s, fl) = (&states[i0 + l], &forces[i0 + l]);
            for k in 0..3 {
                q[k][l] = s.q[k];
                qd[k][l] = s.qd[k];
                f[k][l] = fl[k];
            }
        }
        forward_kernel_x4(&p.params, &q, &qd, &f, &mut o);
        if all_pass(&p.workspace, &q, &qd, &f, &o) {
            for l in 0..LANES {
                out[i0 + l] = ForwardKernelOutput::from_array(&o.map(|v| v[l])).out;
            }
        } else {
            for l in 0..LANES {
                let i = i0 + l;
                let s = &states[i];
                out[i] =
                    check_forward(&p.workspace, &s.q, &s.qd, &forces[i], &o.map(|v| v[l])).map_err(|error| {
                        BatchError::Row {
                            index: base + i,
                            error,
                        }
                    })?;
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

/// Whether every lane passes the checks of the scalar API (finite inputs and outputs,
/// the workspace, positive legs, `|det JA| >= DET_JA_MIN`, `det M != 0`); a sufficient
/// condition: a lane that fails it goes through the exact scalar checks.
#[inline(always)]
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
        let leg_len = k.leg_len.map(|v| v[l]);
        ok &= (leg_len[0] > 0.0) & (leg_len[1] > 0.0) & (leg_len[2] > 0.0);
        ok &= (k.det_ja[l].abs() >= DET_JA_MIN) & (k.det_m[l].abs() > 0.0);
        ok &= ws.holds(&[q[0][l], q[1][l], q[2][l]], &leg_len, k.det_ja[l]);
    }
    ok
}
