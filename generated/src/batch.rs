//! Batch evaluation: inverse (and, in [`forward_dynamics_batch`], forward) dynamics of many
//! states with one parameter set.
//!
//! Why a separate path: one state at a time leaves both the SIMD width and the second core
//! unused. Here the states go through the lane form of the generated kernel
//! (`inverse_prepared_kernel_x8` of `rps3_codegen_macro::kernels!(.., lanes = 8)`, [`LANES`]
//! states per call, structure of arrays, which LLVM vectorises), and batches of at least [`PARALLEL_MIN_ROWS`] states are split over the
//! rayon thread pool in blocks of [`BLOCK_ROWS`].
//!
//! The loop over the lane groups (the lane kernel and its check, inlined into it) is compiled
//! in several versions, one per [`SimdLevel`], by the `multiversion` crate: for the baseline
//! target, for AVX2 with FMA and for AVX-512; [`SimdLevel::selected`] picks one at run time
//! from the CPU's features ([`simd_level`] names it) and every batch function, the C ABI's
//! and `rpsgen solve`'s included, goes through it.
//!
//! The results are those of [`crate::inverse_dynamics`] bit for bit, and so are the errors:
//! each group of [`LANES`] states is checked branch-free as a whole; a group with any failing
//! state (rare) is evaluated again state by state through the scalar safe path, which names
//! the first error exactly as the scalar API does. A last group of fewer than [`LANES`]
//! states also takes the scalar path.
//!
//! On an error, the rows before the failed index hold their results. The failed row and the
//! rows after it are not written by a sequential run ([`Parallel::Never`], or a batch below
//! the threshold); a parallel run may have written some rows after it (each with its own,
//! checked result) before the failure was found.
//!
//! # Example
//! ```
//! use rps3_generated::batch::{inverse_dynamics_batch, BatchError};
//! use rps3_model::{paper_state, InverseOutput, Params, State};
//! let p = Params::paper();
//! let mut states: Vec<State> = (0..1000).map(|k| paper_state(k as f64 * 1e-2)).collect();
//! let mut out = vec![InverseOutput::default(); states.len()];
//! inverse_dynamics_batch(&p, &states, &mut out).unwrap();
//! assert_eq!(out[7], rps3_generated::inverse_dynamics(&p, &states[7]).unwrap());
//! states[500].qd[1] = f64::NAN;
//! let err = inverse_dynamics_batch(&p, &states, &mut out).unwrap_err();
//! assert_eq!(err.index(), Some(500));
//! ```

use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

use multiversion::multiversion;
use rayon::prelude::*;
use rps3_model::{EvalError, InverseOutput, Params, State, Workspace, DET_JA_MIN, N_INVERSE_OUT};

use crate::{check_inverse, inverse_flat, Flat};

mod forward;
pub use forward::{forward_dynamics_batch, forward_dynamics_batch_at, forward_dynamics_batch_with, forward_qdd_flat, FORWARD_STATE_LEN};

/// `N` values of [`LANES`] states: element `k` of lane `l` at `[k][l]`.
type Lanes<const N: usize> = [[f64; LANES]; N];

/// Lane `l` of the values `v` (`v[k][l]` for every `k`). Written out rather than through
/// `array::map`, which LLVM leaves as a call on the 17 outputs: its result then went through
/// memory with a store-forwarding stall at every lane (38% of a batch's time in eval_block).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // a transposition: both indices are needed
fn lane<const N: usize>(v: &Lanes<N>, l: usize) -> [f64; N] {
    let mut r = [0.0; N];
    for k in 0..N {
        r[k] = v[k][l];
    }
    r
}

/// Lane groups per call of a dispatched group loop ([`inverse_groups`]): the buffers of
/// one call (states, outputs) take 13 kB, well inside the L1 data cache.
const CHUNK_GROUPS: usize = 8;

/// States per call of the lane kernel: 8 f64 fill an AVX-512 register (two AVX2 registers,
/// four SSE2 registers on the baseline x86-64 target). Why 8 and not 4: a group is one
/// dependency chain (the sine and cosine, a square root and divisions deep), and with 4
/// lanes the AVX2 loop waited on it (about 2.9 instructions per cycle against the scalar
/// loop's 4); with 8 the halves of a group overlap, and AVX-512's 32 registers hold a group
/// without the spills. Measured on the development machine (Xeon Sapphire Rapids, 2 cores
/// under KVM; CPU time per state on one thread, `batch_rate MODE 30 65536`, three runs each,
/// 2026-12-15 17:10 UTC): scalar kernel 97 to 107 ns; AVX-512 36 ns with 8 lanes against 61
/// to 76 with 4; AVX2 41 to 46 against 46 to 56; baseline 61 to 76 against 66 to 71.
/// Callgrind (AVX2): 397 instructions per state against 538. The sine and cosine are
/// `rps3_trig::sincos_lanes`, branch-free, so they run with the lanes (libm's `sincos` went
/// lane by lane).
pub const LANES: usize = 8;

/// Batches of at least this many states are split over the rayon thread pool; smaller ones
/// run on the calling thread. Why this value: measured on the 2-core development machine
/// (`cargo bench -p rps3-bench --bench simd_batch -- threshold`, load average about 2 from
/// other work), rayon against one thread: 256 states 27-29 against 16 us, 512 36-46 against
/// 32-35 us, 1024 55-82 against 63-68 us (break-even), 2048 87-93 against 127-128 us,
/// 4096 168-175 against 271-295 us. Below about 1024 the cost of waking the pool is not
/// repaid; 2048 is the first size where the pool wins in every run.
pub const PARALLEL_MIN_ROWS: usize = 2048;

/// States per rayon task: large enough that scheduling costs little against some tens of
/// microseconds of work, small enough that both cores stay busy to the end.
pub const BLOCK_ROWS: usize = 1024;

/// Values per state row in the flat layout (`State::to_array`).
pub const STATE_LEN: usize = 9;
/// Values per force row in the flat layout (F1, F2, F3).
pub const FORCE_LEN: usize = 3;

/// The compiled versions of the batch lane loops (the inverse and forward kernels with their
/// checks), best first. One is selected at run time, at the first batch, from the CPU's
/// features ([`SimdLevel::selected`]); every version gives the scalar kernel's results bit for
/// bit (Rust never contracts `a * b + c` into a fused multiply-add, so enabling `fma` changes
/// no result; sin, cos and sqrt are the same correctly rounded or library functions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SimdLevel {
    /// The default target (SSE2 on x86-64): what runs on any CPU.
    Baseline,
    /// x86-64 with AVX2 and FMA (256-bit vectors, 4 states in one register).
    Avx2,
    /// x86-64 with AVX-512 F, VL, DQ and BW.
    Avx512,
}

impl SimdLevel {
    /// Every level, lowest first.
    pub const ALL: [SimdLevel; 3] = [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512];

    /// The level the batch functions use on this CPU: the best it supports
    /// ([`SimdLevel::best_supported`], detected once, then cached). With 8 lanes AVX-512 is
    /// the fastest on the development machine (see [`LANES`]; the forward batch, 16,384
    /// states on one thread: AVX-512 620 us, AVX2 800 us, baseline 1.21 ms, the scalar kernel
    /// 1.76 ms, `cargo bench -p rps3-bench --bench simd_batch -- forward_batch_simd`). With 4
    /// lanes it was the slowest of the vector versions, and AVX2 was selected.
    pub fn selected() -> SimdLevel {
        SimdLevel::best_supported()
    }

    /// The best level this CPU supports (detected once, then cached).
    pub fn best_supported() -> SimdLevel {
        detect_level()
    }

    /// Whether this CPU runs this level's version (a level above
    /// [`SimdLevel::best_supported`] passed to the `_at` functions runs the baseline version
    /// instead).
    pub fn is_supported(self) -> bool {
        self <= SimdLevel::best_supported()
    }

    /// A short name: `baseline`, `avx2` or `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }
}

impl fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The name of the version the batch functions run on this CPU (`SimdLevel::selected().name()`).
pub fn simd_level() -> &'static str {
    SimdLevel::selected().name()
}

/// The best level of this CPU, by the same detection as the versions' own dispatch (the
/// targets are those of `inverse_groups_avx512` and `inverse_groups_avx2`).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx512dq+avx512bw", "x86_64+avx2+fma"))]
fn detect_level() -> SimdLevel {
    multiversion::target::match_target! {
        "x86_64+avx512f+avx512vl+avx512dq+avx512bw" => SimdLevel::Avx512,
        "x86_64+avx2+fma" => SimdLevel::Avx2,
        _ => SimdLevel::Baseline,
    }
}

/// Whether a batch may use the rayon thread pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parallel {
    /// On the calling thread only (the output is then never written past a failed row).
    Never,
    /// On the thread pool from [`PARALLEL_MIN_ROWS`] states on.
    Auto,
}

/// Why a batch failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BatchError {
    /// The output does not have one row per state (nothing was evaluated).
    LengthMismatch { states: usize, outputs: usize },
    /// A flat slice is not a whole number of rows (nothing was evaluated).
    PartialRow {
        name: &'static str,
        len: usize,
        row_len: usize,
    },
    /// The forward batch has not one force row per state (nothing was evaluated).
    ForceRows { states: usize, forces: usize },
    /// `index` is the first state that fails, with the error of the scalar API.
    Row { index: usize, error: EvalError },
}

impl BatchError {
    /// The index of the first failed state, for a [`BatchError::Row`].
    pub fn index(&self) -> Option<usize> {
        match self {
            BatchError::Row { index, .. } => Some(*index),
            _ => None,
        }
    }
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BatchError::LengthMismatch { states, outputs } => write!(
                f,
                "batch of {states} states but {outputs} output rows; expected one per state"
            ),
            BatchError::PartialRow { name, len, row_len } => write!(
                f,
                "`{name}` has {len} values, not a whole number of rows of {row_len}"
            ),
            BatchError::ForceRows { states, forces } => write!(
                f,
                "batch of {states} states but {forces} force rows; expected one per state"
            ),
            BatchError::Row { index, error } => write!(f, "state {index}: {error}"),
        }
    }
}

impl std::error::Error for BatchError {}

/// Inverse dynamics of every state, each with its own verdict: a refused state does not stop
/// the others (for maps over a grid of poses, where many lie outside the workspace). On the
/// thread pool for large batches ([`Parallel::Auto`]); each row is what
/// [`crate::inverse_dynamics`] gives for it.
pub fn inverse_dynamics_each(
    p: &Params,
    states: &[State],
    out: &mut [Result<InverseOutput, EvalError>],
    parallel: Parallel,
) -> Result<(), BatchError> {
    if states.len() != out.len() {
        return Err(BatchError::LengthMismatch { states: states.len(), outputs: out.len() });
    }
    let flat = Flat::new(p);
    let block = |s: &[State], o: &mut [Result<InverseOutput, EvalError>]| {
        for (s, o) in s.iter().zip(o) {
            *o = inverse_flat(&flat, &s.to_array());
        }
    };
    if parallel == Parallel::Auto && states.len() >= PARALLEL_MIN_ROWS {
        states.par_chunks(BLOCK_ROWS).zip(out.par_chunks_mut(BLOCK_ROWS)).for_each(|(s, o)| block(s, o));
    } else {
        block(states, out);
    }
    Ok(())
}

/// Inverse dynamics of every state of `states` into `out` (one row per state), on the thread
/// pool for large batches ([`Parallel::Auto`]).
pub fn inverse_dynamics_batch(
    p: &Params,
    states: &[State],
    out: &mut [InverseOutput],
) -> Result<(), BatchError> {
    inverse_dynamics_batch_with(p, states, out, Parallel::Auto)
}

/// [`inverse_dynamics_batch`] with a choice of threading.
pub fn inverse_dynamics_batch_with(
    p: &Params,
    states: &[State],
    out: &mut [InverseOutput],
    parallel: Parallel,
) -> Result<(), BatchError> {
    inverse_dynamics_batch_at(p, states, out, parallel, SimdLevel::selected())
}

/// [`inverse_dynamics_batch_with`] through the version `level` of the lane loop instead of
/// the selected one (for tests and benchmarks; the results are the same bit for bit). A
/// level this CPU lacks ([`SimdLevel::is_supported`]) runs the baseline version.
pub fn inverse_dynamics_batch_at(
    p: &Params,
    states: &[State],
    out: &mut [InverseOutput],
    parallel: Parallel,
    level: SimdLevel,
) -> Result<(), BatchError> {
    if states.len() != out.len() {
        return Err(BatchError::LengthMismatch {
            states: states.len(),
            outputs: out.len(),
        });
    }
    let flat = Flat::new(p);
    let n = states.len();
    let block = |base: usize, s: &[State], o: &mut [InverseOutput]| eval_block(level, &flat, base, s, o);
    if parallel == Parallel::Auto && n >= PARALLEL_MIN_ROWS {
        run_parallel(
            states
                .par_chunks(BLOCK_ROWS)
                .zip(out.par_chunks_mut(BLOCK_ROWS)),
            block,
        )
    } else {
        block(0, states, out)
    }
}

/// The actuator forces of every state, on flat rows: `states` holds rows of
/// [`STATE_LEN`] values (`State::to_array`), `forces` receives rows of [`FORCE_LEN`].
/// `p` is the flat form of a validated parameter set (`Params::to_array`; the C ABI's
/// checked struct). The states are checked exactly as by [`crate::inverse_dynamics`] (all 17
/// outputs must be finite, not only the forces). For the C ABI's
/// `rps3_inverse_dynamics_batch`.
pub fn inverse_forces_flat(
    p: &Flat,
    states: &[f64],
    forces: &mut [f64],
    parallel: Parallel,
) -> Result<(), BatchError> {
    if !states.len().is_multiple_of(STATE_LEN) {
        return Err(BatchError::PartialRow {
            name: "states",
            len: states.len(),
            row_len: STATE_LEN,
        });
    }
    if !forces.len().is_multiple_of(FORCE_LEN) {
        return Err(BatchError::PartialRow {
            name: "forces",
            len: forces.len(),
            row_len: FORCE_LEN,
        });
    }
    let n = states.len() / STATE_LEN;
    if forces.len() / FORCE_LEN != n {
        return Err(BatchError::LengthMismatch {
            states: n,
            outputs: forces.len() / FORCE_LEN,
        });
    }
    let level = SimdLevel::selected();
    let block = |base: usize, s: &[f64], f: &mut [f64]| eval_block(level, p, base, s, f);
    if parallel == Parallel::Auto && n >= PARALLEL_MIN_ROWS {
        run_parallel(
            states
                .par_chunks(STATE_LEN * BLOCK_ROWS)
                .zip(forces.par_chunks_mut(FORCE_LEN * BLOCK_ROWS)),
            block,
        )
    } else {
        block(0, states, forces)
    }
}

/// Runs `block(base, states, out)` on every (states, out) block pair in parallel and
/// returns the error of the lowest failed index. A block that starts after a failure already
/// found is skipped: its rows cannot hold the first failure.
fn run_parallel<I, S, O>(
    blocks: I,
    block: impl Fn(usize, S, O) -> Result<(), BatchError> + Sync + Send,
) -> Result<(), BatchError>
where
    I: IndexedParallelIterator<Item = (S, O)>,
{
    let first = AtomicUsize::new(usize::MAX);
    let failed = blocks
        .enumerate()
        .filter_map(|(b, (s, o))| {
            let base = b * BLOCK_ROWS;
            if first.load(Ordering::Relaxed) < base {
                return None;
            }
            let r = block(base, s, o).err();
            if let Some(e) = &r {
                first.fetch_min(e.index().unwrap_or(base), Ordering::Relaxed);
            }
            r
        })
        .min_by_key(|e| e.index().unwrap_or(0));
    failed.map_or(Ok(()), Err)
}

/// Where a block's states come from: rows of `State` or flat rows of 9 values.
trait Source {
    fn rows(&self) -> usize;
    /// State `i` in the flat layout.
    fn row(&self, i: usize) -> [f64; STATE_LEN];
    /// States `i0..i0 + LANES` into lane form: `s[k][l]` is value `k` of state `i0 + l`.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // a transposition: both indices are needed
    fn lanes(&self, i0: usize, s: &mut [[f64; LANES]; STATE_LEN]) {
        for l in 0..LANES {
            let r = self.row(i0 + l);
            for k in 0..STATE_LEN {
                s[k][l] = r[k];
            }
        }
    }
}

impl Source for [State] {
    fn rows(&self) -> usize {
        self.len()
    }
    #[inline(always)]
    fn row(&self, i: usize) -> [f64; STATE_LEN] {
        let st = &self[i];
        let (q, qd, qdd) = (st.q, st.qd, st.qdd);
        [
            q[0], q[1], q[2], qd[0], qd[1], qd[2], qdd[0], qdd[1], qdd[2],
        ]
    }
}

impl Source for [f64] {
    fn rows(&self) -> usize {
        self.len() / STATE_LEN
    }
    #[inline(always)]
    fn row(&self, i: usize) -> [f64; STATE_LEN] {
        let mut r = [0.0; STATE_LEN];
        r.copy_from_slice(&self[STATE_LEN * i..STATE_LEN * (i + 1)]);
        r
    }
}

/// Where a block's results go: rows of `InverseOutput` or flat rows of 3 forces.
trait Sink {
    /// Row `i` from the flat kernel output `o`.
    fn row(&mut self, i: usize, o: &[f64; N_INVERSE_OUT]);
    /// Row `i` from lane `l` of the lane kernel output `o`.
    fn lane(&mut self, i: usize, o: &[[f64; LANES]; N_INVERSE_OUT], l: usize);
}

impl Sink for [InverseOutput] {
    #[inline(always)]
    fn row(&mut self, i: usize, o: &[f64; N_INVERSE_OUT]) {
        self[i] = InverseOutput::from_array(o);
    }
    #[inline(always)]
    fn lane(&mut self, i: usize, o: &[[f64; LANES]; N_INVERSE_OUT], l: usize) {
        self[i] = InverseOutput::from_array(&lane(o, l));
    }
}

impl Sink for [f64] {
    #[inline(always)]
    fn row(&mut self, i: usize, o: &[f64; N_INVERSE_OUT]) {
        self[FORCE_LEN * i..FORCE_LEN * (i + 1)].copy_from_slice(&InverseOutput::from_array(o).force);
    }
    #[inline(always)]
    fn lane(&mut self, i: usize, o: &[[f64; LANES]; N_INVERSE_OUT], l: usize) {
        let force = InverseOutput::from_array(o).force;
        self[FORCE_LEN * i..FORCE_LEN * (i + 1)].copy_from_slice(&lane(&force, l));
    }
}

/// Evaluates all rows of `src` (reported as `base + i`) into `dst`, stopping at the first
/// failed row (not written). Groups of [`LANES`] rows go, [`CHUNK_GROUPS`] at a time, through
/// the dispatched lane loop [`inverse_groups`] and its branch-free check; a group that fails
/// it, and the last partial group, go row by row through the scalar checks.
fn eval_block<S: Source + ?Sized, D: Sink + ?Sized>(
    level: SimdLevel,
    p: &Flat,
    base: usize,
    src: &S,
    dst: &mut D,
) -> Result<(), BatchError> {
    let n = src.rows();
    let groups = n / LANES;
    let mut s = [[[0.0; LANES]; STATE_LEN]; CHUNK_GROUPS];
    let mut o = [[[0.0; LANES]; N_INVERSE_OUT]; CHUNK_GROUPS];
    let mut ok = [false; CHUNK_GROUPS];
    for g0 in (0..groups).step_by(CHUNK_GROUPS) {
        let m = CHUNK_GROUPS.min(groups - g0);
        for (j, sj) in s[..m].iter_mut().enumerate() {
            src.lanes((g0 + j) * LANES, sj);
        }
        inverse_groups(level, p, &s[..m], &mut o[..m], &mut ok[..m]);
        for j in 0..m {
            let i0 = (g0 + j) * LANES;
            if ok[j] {
                for l in 0..LANES {
                    dst.lane(i0 + l, &o[j], l);
                }
                continue;
            }
            for l in 0..LANES {
                let sa = lane(&s[j], l);
                let out = lane(&o[j], l);
                check_inverse(&p.workspace, &sa, &out).map_err(|error| BatchError::Row {
                    index: base + i0 + l,
                    error,
                })?;
                dst.row(i0 + l, &out);
            }
        }
    }
    for i in groups * LANES..n {
        let out = inverse_flat(p, &src.row(i)).map_err(|error| BatchError::Row {
            index: base + i,
            error,
        })?;
        dst.row(i, &out.to_array());
    }
    Ok(())
}

/// The inverse lane kernel and its check over the groups `s` into `o` and `ok` (one verdict
/// per group, [`all_pass`]), as the body of one compiled version: the kernel is expanded
/// inside it, so that it has one caller, is inlined and is compiled with the version's target
/// features.
macro_rules! inverse_group_loop {
    ($p:expr, $s:expr, $o:expr, $ok:expr) => {{
        #[cfg(not(feature = "libm"))]
        rps3_codegen_macro::kernels!(math = std, kernels = [inverse_prepared], lanes = 8);
        #[cfg(feature = "libm")]
        rps3_codegen_macro::kernels!(math = libm, kernels = [inverse_prepared], lanes = 8);
        let p: &Flat = $p;
        for ((s, o), ok) in $s.iter().zip($o.iter_mut()).zip($ok.iter_mut()) {
            inverse_prepared_kernel_x8(&p.params, &p.pre.inverse, s, o);
            *ok = all_pass(&p.workspace, s, o);
        }
    }};
}

/// The inverse group loop for `level` (a level the CPU lacks runs the baseline version).
fn inverse_groups(
    level: SimdLevel,
    p: &Flat,
    s: &[Lanes<STATE_LEN>],
    o: &mut [Lanes<N_INVERSE_OUT>],
    ok: &mut [bool],
) {
    match level {
        SimdLevel::Avx512 => inverse_groups_avx512(p, s, o, ok),
        SimdLevel::Avx2 => inverse_groups_avx2(p, s, o, ok),
        SimdLevel::Baseline => inverse_groups_baseline(p, s, o, ok),
    }
}

fn inverse_groups_baseline(p: &Flat, s: &[Lanes<STATE_LEN>], o: &mut [Lanes<N_INVERSE_OUT>], ok: &mut [bool]) {
    inverse_group_loop!(p, s, o, ok)
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn inverse_groups_avx2(p: &Flat, s: &[Lanes<STATE_LEN>], o: &mut [Lanes<N_INVERSE_OUT>], ok: &mut [bool]) {
    multiversion::target::match_target! {
        "x86_64+avx2+fma" => inverse_group_loop!(p, s, o, ok),
        _ => inverse_groups_baseline(p, s, o, ok),
    }
}

#[multiversion(targets("x86_64+avx512f+avx512vl+avx512dq+avx512bw"))]
fn inverse_groups_avx512(p: &Flat, s: &[Lanes<STATE_LEN>], o: &mut [Lanes<N_INVERSE_OUT>], ok: &mut [bool]) {
    multiversion::target::match_target! {
        "x86_64+avx512f+avx512vl+avx512dq+avx512bw" => inverse_group_loop!(p, s, o, ok),
        _ => inverse_groups_baseline(p, s, o, ok),
    }
}

/// Whether every lane passes the checks of the scalar API: finite state and output, the
/// workspace (MODEL.md section 14), positive leg lengths, `|det JA| >= DET_JA_MIN`. Without
/// early exits, so that it vectorises; a NaN fails every comparison.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane `l` of several arrays
fn all_pass(ws: &Workspace, s: &[[f64; LANES]; STATE_LEN], o: &[[f64; LANES]; N_INVERSE_OUT]) -> bool {
    let mut ok = true;
    for v in s.iter().chain(o.iter()) {
        for x in v {
            ok &= x.is_finite();
        }
    }
    let out = InverseOutput::from_array(o);
    for l in 0..LANES {
        let leg_len = lane(&out.leg_len, l);
        ok &= (leg_len[0] > 0.0) & (leg_len[1] > 0.0) & (leg_len[2] > 0.0);
        ok &= out.det_ja[l].abs() >= DET_JA_MIN;
        ok &= ws.holds(&[s[0][l], s[1][l], s[2][l]], &leg_len, out.det_ja[l]);
    }
    ok
}
