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
        eval_block(level, &flat, base, &(s, f), o)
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

/// Values per state row of [`forward_qdd_flat`]: z, beta, gamma, zd, betad, gammad.
pub const FORWARD_STATE_LEN: usize = 6;

/// The accelerations of every state, on flat rows: `states` holds rows of
/// [`FORWARD_STATE_LEN`] values (q, qd), `forces` and `qdd` rows of 3. `p` is the flat form
/// of a validated parameter set. Results and errors are those of [`crate::forward_flat`] for
/// each row, bit for bit; on an error, as for [`super::inverse_forces_flat`]. For the C ABI's
/// `rps3_forward_dynamics_batch`.
pub fn forward_qdd_flat(
    p: &Flat,
    states: &[f64],
    forces: &[f64],
    qdd: &mut [f64],
    parallel: Parallel,
) -> Result<(), BatchError> {
    for (name, len, row_len) in
        [("states", states.len(), FORWARD_STATE_LEN), ("forces", forces.len(), 3), ("qdd", qdd.len(), 3)]
    {
        if !len.is_multiple_of(row_len) {
            return Err(BatchError::PartialRow { name, len, row_len });
        }
    }
    let n = states.len() / FORWARD_STATE_LEN;
    if forces.len() / 3 != n {
        return Err(BatchError::ForceRows { states: n, forces: forces.len() / 3 });
    }
    if qdd.len() / 3 != n {
        return Err(BatchError::LengthMismatch { states: n, outputs: qdd.len() / 3 });
    }
    let level = SimdLevel::selected();
    let block = |base: usize, (s, f): (&[f64], &[f64]), o: &mut [f64]| eval_block(level, p, base, &(s, f), o);
    if parallel == Parallel::Auto && n >= PARALLEL_MIN_ROWS {
        run_parallel(
            states
                .par_chunks(FORWARD_STATE_LEN * BLOCK_ROWS)
                .zip(forces.par_chunks(3 * BLOCK_ROWS))
                .zip(qdd.par_chunks_mut(3 * BLOCK_ROWS)),
            block,
        )
    } else {
        block(0, (states, forces), qdd)
    }
}

/// Where a forward block's rows come from: `State`s with force rows, or flat rows.
trait Source {
    fn rows(&self) -> usize;
    /// Row `i`: q, qd and the forces.
    fn row(&self, i: usize) -> ([f64; 3], [f64; 3], [f64; 3]);
}

impl Source for (&[State], &[[f64; 3]]) {
    fn rows(&self) -> usize {
        self.0.len()
    }
    #[inline(always)]
    fn row(&self, i: usize) -> ([f64; 3], [f64; 3], [f64; 3]) {
        (self.0[i].q, self.0[i].qd, self.1[i])
    }
}

impl Source for (&[f64], &[f64]) {
    fn rows(&self) -> usize {
        self.0.len() / FORWARD_STATE_LEN
    }
    #[inline(always)]
    fn row(&self, i: usize) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let s = &self.0[FORWARD_STATE_LEN * i..FORWARD_STATE_LEN * (i + 1)];
        let f = &self.1[3 * i..3 * i + 3];
        ([s[0], s[1], s[2]], [s[3], s[4], s[5]], [f[0], f[1], f[2]])
    }
}

/// Where a forward block's results go: `ForwardOutput`s, or flat rows of qdd.
trait Sink {
    fn put(&mut self, i: usize, o: ForwardOutput);
}

impl Sink for [ForwardOutput] {
    #[inline(always)]
    fn put(&mut self, i: usize, o: ForwardOutput) {
        self[i] = o;
    }
}

impl Sink for [f64] {
    #[inline(always)]
    fn put(&mut self, i: usize, o: ForwardOutput) {
        self[3 * i..3 * i + 3].copy_from_slice(&o.qdd);
    }
}

/// As the parent module's inverse `eval_block`: lane groups, [`CHUNK_GROUPS`] at a time,
/// through the dispatched group loop with one branch-free check per group, the scalar path
/// for a failing group and the last partial group.
#[allow(clippy::needless_range_loop)] // transpositions: both indices are needed
fn eval_block<S: Source + ?Sized, D: Sink + ?Sized>(
    level: SimdLevel,
    p: &Flat,
    base: usize,
    src: &S,
    out: &mut D,
) -> Result<(), BatchError> {
    let n = src.rows();
    let groups = n / LANES;
    let mut x = [Inputs::default(); CHUNK_GROUPS];
    let mut o = [[[0.0; LANES]; N_FORWARD_OUT]; CHUNK_GROUPS];
    let mut ok = [false; CHUNK_GROUPS];
    for g0 in (0..groups).step_by(CHUNK_GROUPS) {
        let m = CHUNK_GROUPS.min(groups - g0);
        for (j, xj) in x[..m].iter_mut().enumerate() {
            let i0 = (g0 + j) * LANES;
            for l in 0..LANES {
                let (q, qd, fl) = src.row(i0 + l);
                for k in 0..3 {
                    xj.q[k][l] = q[k];
                    xj.qd[k][l] = qd[k];
                    xj.f[k][l] = fl[k];
                }
            }
        }
        forward_groups(level, p, &x[..m], &mut o[..m], &mut ok[..m]);
        for j in 0..m {
            let i0 = (g0 + j) * LANES;
            if ok[j] {
                for l in 0..LANES {
                    out.put(i0 + l, ForwardKernelOutput::from_array(&lane(&o[j], l)).out);
                }
                continue;
            }
            for l in 0..LANES {
                let i = i0 + l;
                let (q, qd, f) = src.row(i);
                let r = check_forward(&p.workspace, &q, &qd, &f, &lane(&o[j], l))
                    .map_err(|error| BatchError::Row { index: base + i, error })?;
                out.put(i, r);
            }
        }
    }
    for i in groups * LANES..n {
        let (q, qd, f) = src.row(i);
        let r = forward_flat(p, &q, &qd, &f).map_err(|error| BatchError::Row { index: base + i, error })?;
        out.put(i, r);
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
        rps3_codegen_macro::kernels!(math = std, kernels = [forward_prepared], lanes = 8);
        #[cfg(feature = "libm")]
        rps3_codegen_macro::kernels!(math = libm, kernels = [forward_prepared], lanes = 8);
        let p: &Flat = $p;
        for ((x, o), ok) in $x.iter().zip($o.iter_mut()).zip($ok.iter_mut()) {
            forward_prepared_kernel_x8(&p.params, &p.pre.forward, &x.q, &x.qd, &x.f, o);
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
