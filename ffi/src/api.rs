//! The exported functions. Each one runs behind [`guard`], checks every pointer before any
//! work, and writes its outputs only on success (the batch: only the rows before the first
//! failure), so a failed call leaves the caller's memory as it was.

use std::ffi::{c_char, c_int, CStr};
use std::fmt::Write as _;
use std::path::PathBuf;

use rps3_model::{EvalError, Params};

use crate::boundary::{
    guard, guard_str, non_null, read, read_struct, write_message, MessageWriter,
};
use crate::status::*;
use crate::types::{
    rps3_hydraulic_output, rps3_hydraulics, rps3_jacobians, rps3_linearization, rps3_output, rps3_params,
    rps3_reactions,
};
use crate::{check, engine};

/// The parameter set of a C struct, checked and in the engine's form. The evaluation
/// functions call this on every call (the batch once): a struct is plain data that the caller
/// may have edited since it was validated. See `check` for what is checked, and why not all.
fn checked(p: &rps3_params) -> Result<engine::Prepared, c_int> {
    engine::prepare(p)
}

/// The state's flat layout (`State::to_array`).
fn state(q: [f64; 3], qd: [f64; 3], qdd: [f64; 3]) -> [f64; 9] {
    [
        q[0], q[1], q[2], qd[0], qd[1], qd[2], qdd[0], qdd[1], qdd[2],
    ]
}

fn status_of(e: EvalError) -> c_int {
    eval_status(&e)
}

/// Writes `v` to C memory.
///
/// # Safety
/// `ptr` is non-NULL and points to `N` writable, aligned doubles.
unsafe fn write<const N: usize>(ptr: *mut f64, v: [f64; N]) {
    // SAFETY: guaranteed by the caller.
    unsafe { ptr.cast::<[f64; N]>().write(v) }
}

/// Fills `*out` with the paper's robot (MODEL.md section 8, the embedded default), with its
/// limits: leg_length = {0.30, 0.60} m, no coordinate ranges, home {0.516, 0, 0},
/// det_ja_ratio 0.05.
///
/// Returns RPS3_OK, or RPS3_ERR_NULL_POINTER if `out` is NULL. Allocates nothing (a copy of
/// constants).
///
/// # Safety
/// `out` is NULL or points to a writable rps3_params.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_paper(out: *mut rps3_params) -> c_int {
    guard(|| {
        let out = non_null(out)?;
        // The constants of rps3-model (what Params::paper() validates): no parsing, no heap.
        let p = rps3_params::from_arrays(&rps3_model::PAPER_FLAT, &rps3_model::PAPER_LIMITS);
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(p) };
        Ok(())
    })
}

/// Reads and validates a parameter file (TOML or JSON, chosen by the extension .toml or
/// .json) into `*out`, its `[limits]` table resolved: every absent key gets its default (see
/// rps3_limits), so `out->limits` holds the limits the evaluation functions will apply.
///
/// `err` receives a NUL-terminated message on failure, cut to `err_len - 1` bytes (at a UTF-8
/// character boundary); on success it receives "". With `err` NULL or `err_len` 0 nothing is
/// written there. The message names the file, and for
/// invalid contents every problem found: key path, value, what was expected.
///
/// Returns RPS3_OK; RPS3_ERR_NULL_POINTER (`path` or `out` NULL); RPS3_ERR_IO (the file is
/// missing or unreadable); RPS3_ERR_INVALID_PARAMS (malformed or invalid contents);
/// RPS3_ERR_BAD_ARGUMENT (not a .toml or .json name, or a path that is not valid text here).
/// `*out` is written only on success.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable; `err` is NULL or
/// points to `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_load(
    path: *const c_char,
    out: *mut rps3_params,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    const NAME: &str = "rps3_params_load";
    let mut message = String::new();
    let status = guard(|| {
        // SAFETY: passed on from the caller's contract.
        let (params, _) = unsafe { load_file(NAME, path, out.is_null(), &mut message) }?;
        // SAFETY: non-null (checked by load_file), writable by the caller's contract.
        unsafe { out.write(rps3_params::from_params(&params)) };
        Ok(())
    });
    if status == RPS3_ERR_INTERNAL && message.is_empty() {
        message = format!("{NAME}: internal error (a bug in librps3)");
    }
    // SAFETY: err is NULL or err_len writable bytes, by the caller's contract.
    unsafe { write_message(err, err_len, &message) };
    status
}

/// The parameter file at the C string `path`, read and validated, and its path: the common
/// part of the load functions named `function`. `out_null` says whether their output pointer
/// is NULL (refused after a NULL path, before any IO). On failure `message` says why.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string.
unsafe fn load_file(
    function: &str,
    path: *const c_char,
    out_null: bool,
    message: &mut String,
) -> Result<(Params, PathBuf), c_int> {
    if path.is_null() {
        *message = format!("{function}: path is NULL");
        return Err(RPS3_ERR_NULL_POINTER);
    }
    if out_null {
        *message = format!("{function}: out is NULL");
        return Err(RPS3_ERR_NULL_POINTER);
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    let bytes = unsafe { CStr::from_ptr(path) }.to_bytes();
    let path = path_from_bytes(bytes).ok_or_else(|| {
        *message = format!(
            "{function}: the path {:?} is not a valid file name on this system",
            String::from_utf8_lossy(bytes)
        );
        RPS3_ERR_BAD_ARGUMENT
    })?;
    match Params::load(&path) {
        Ok(p) => Ok((p, path)),
        Err(e) => {
            *message = e.to_string();
            Err(load_status(&e))
        }
    }
}

#[cfg(unix)]
fn path_from_bytes(bytes: &[u8]) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStrExt;
    Some(std::ffi::OsStr::from_bytes(bytes).into())
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: &[u8]) -> Option<PathBuf> {
    std::str::from_utf8(bytes).ok().map(PathBuf::from)
}

/// Checks a parameter set against every rule of the parameter file (finite values, positive
/// masses, non-negative offsets and inertias, a symmetric positive definite platform inertia
/// satisfying the triangle inequalities, the mirror geometry of legs 2 and 3) and of its
/// limits (MODEL.md section 14: `0 < leg_length min < max`, finite; coordinate ranges with
/// `min < max`, no NaN, an infinite end only on its own side; `det_ja_ratio` in (0, 1]; a
/// finite home pose away from singular poses, inside the coordinate ranges, with every leg
/// length inside `leg_length`).
///
/// Returns RPS3_OK (and "" in `err`) or RPS3_ERR_INVALID_PARAMS with every problem in `err`,
/// one per line, each naming the key path (e.g. `leg[2].platform[1]`), the value and what was
/// expected; RPS3_ERR_NULL_POINTER if `p` is NULL. `err` as for rps3_params_load
/// (rps3_params_validate_ex also gives the length of the whole message). Allocates nothing
/// when the set is valid; only an invalid set's message is built on the heap.
///
/// # Safety
/// `p` is NULL or points to a readable rps3_params; `err` is NULL or points to `err_len`
/// writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_validate(
    p: *const rps3_params,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    // SAFETY: passed on from the caller's contract (a NULL err_needed is allowed).
    unsafe { rps3_params_validate_ex(p, err, err_len, std::ptr::null_mut()) }
}

/// Inverse dynamics: the actuator forces F1..F3 (N) that drive the state (q, qd, qdd).
///
/// `q` = (z, beta, gamma) in m and rad, `qd` and `qdd` their first and second time
/// derivatives; 3 doubles each. `force` receives 3 doubles (may alias an input).
///
/// Returns RPS3_OK; RPS3_ERR_NULL_POINTER; RPS3_ERR_INVALID_PARAMS (`p` fails the cheap
/// check described at the top of this header; rps3_params_validate gives the message);
/// RPS3_ERR_NON_FINITE_INPUT; RPS3_ERR_WORKSPACE (the state is outside `p->limits`: z, beta,
/// gamma, then each leg length, then det JA / det JA(home));
/// RPS3_ERR_LEG_LENGTH; RPS3_ERR_SINGULAR_POSE; RPS3_ERR_NON_FINITE_OUTPUT. Checks run in
/// that order. No force is ever returned for a state outside the limits.
/// rps3_inverse_dynamics_explain returns the same status with a message saying why.
///
/// # Safety
/// Every pointer is NULL or points to the documented number of aligned doubles (`p` to a
/// readable rps3_params).
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_dynamics(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    force: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(qdd)?) };
        let force = non_null(force)?;
        let out = engine::inverse(&checked(&p)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, 3 writable doubles by the caller's contract.
        unsafe { write(force, out.force) };
        Ok(())
    })
}

/// Inverse dynamics with every output: forces, leg lengths, rates and accelerations, x, y,
/// their rates and det JA (see rps3_output). Arguments and status codes as for
/// rps3_inverse_dynamics; `*out` is written only on success.
///
/// # Safety
/// As for rps3_inverse_dynamics; `out` is NULL or points to a writable rps3_output.
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_dynamics_full(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    out: *mut rps3_output,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(qdd)?) };
        let out = non_null(out)?;
        let result = engine::inverse(&checked(&p)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_output::from(&result)) };
        Ok(())
    })
}

/// Forward dynamics: the accelerations qdd = M(q)^-1 (F - h(q, qd)) produced by the actuator
/// forces `force` (3 doubles, N) at the pose `q` moving with `qd`. `qdd` receives 3 doubles
/// (may alias an input).
///
/// Returns the codes of rps3_inverse_dynamics (RPS3_ERR_WORKSPACE for a pose outside
/// `p->limits`), plus RPS3_ERR_SINGULAR_MASS; in the order: NULL pointers, parameters,
/// non-finite force, q, qd, the workspace, leg lengths, singular pose, non-finite M or h,
/// singular M, non-finite result. rps3_forward_dynamics_explain returns the same status with
/// a message saying why.
///
/// # Safety
/// As for rps3_inverse_dynamics.
#[no_mangle]
pub unsafe extern "C" fn rps3_forward_dynamics(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    force: *const f64,
    qdd: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, f) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(force)?) };
        let qdd = non_null(qdd)?;
        let out = engine::forward(&checked(&p)?, &q, &qd, &f).map_err(status_of)?;
        // SAFETY: non-null, 3 writable doubles by the caller's contract.
        unsafe { write(qdd, out.qdd) };
        Ok(())
    })
}

/// Inverse dynamics of `n` states: `states` is n rows of 9 doubles (z, beta, gamma, zd,
/// betad, gammad, zdd, betadd, gammadd), `forces` receives n rows of 3 doubles (F1..F3).
///
/// Stops at the first state that fails and returns its status (RPS3_ERR_WORKSPACE for a
/// state outside `p->limits`); rows before it are written, that row and the ones after it
/// are not; rps3_inverse_dynamics_explain on that row says why. `*first_failed` (if
/// `first_failed` is not NULL) receives the index of that row, `n` when all succeed, and 0
/// for an error in the arguments (a NULL pointer, invalid parameters, a too large `n`). With `n == 0`, `states` and
/// `forces` may be NULL. The parameter set is checked once for the whole batch.
///
/// Returns the codes of rps3_inverse_dynamics, and RPS3_ERR_BAD_ARGUMENT when `n` rows of 9
/// doubles exceed the address space.
///
/// # Safety
/// `p` is NULL or readable; `states` is NULL or points to 9n readable doubles; `forces` is
/// NULL or points to 3n writable doubles; `first_failed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_dynamics_batch(
    p: *const rps3_params,
    n: usize,
    states: *const f64,
    forces: *mut f64,
    first_failed: *mut usize,
) -> c_int {
    let mut failed = 0usize;
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        if n == 0 {
            return Ok(());
        }
        if states.is_null() || forces.is_null() {
            return Err(RPS3_ERR_NULL_POINTER);
        }
        // An allocation of 9n doubles must fit in isize::MAX bytes; a larger n cannot describe
        // real C arrays and would overflow the offsets below.
        match n.checked_mul(9 * std::mem::size_of::<f64>()) {
            Some(bytes) if bytes <= isize::MAX as usize => {}
            _ => return Err(RPS3_ERR_BAD_ARGUMENT),
        }
        let params = checked(&p)?;
        // The usual case, aligned and separate arrays, goes through the vectorised batch
        // kernel; overlapping or misaligned ones (legal C) row by row, reading before writing.
        let (s_addr, f_addr) = (states as usize, forces as usize);
        let aligned =
            s_addr % std::mem::align_of::<f64>() == 0 && f_addr % std::mem::align_of::<f64>() == 0;
        let disjoint = f_addr + 3 * n * 8 <= s_addr || s_addr + 9 * n * 8 <= f_addr;
        if aligned && disjoint {
            // SAFETY: non-null, aligned, 9n readable and 3n writable doubles by the caller's
            // contract, and the two ranges do not overlap.
            let (s, f) = unsafe {
                (
                    std::slice::from_raw_parts(states, 9 * n),
                    std::slice::from_raw_parts_mut(forces, 3 * n),
                )
            };
            return batch_status(&mut failed, n, engine::inverse_batch(&params, s, f));
        }
        for i in 0..n {
            failed = i;
            // SAFETY: row i of 9 doubles lies within the caller's 9n doubles.
            let row: [f64; 9] = unsafe { read(states.add(9 * i)) }?;
            let out = engine::inverse(&params, &row).map_err(status_of)?;
            // SAFETY: row i of 3 doubles lies within the caller's 3n doubles.
            unsafe { write(forces.add(3 * i), out.force) };
        }
        failed = n;
        Ok(())
    });
    if !first_failed.is_null() {
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { first_failed.write(failed) };
    }
    status
}

/// Why rps3_inverse_dynamics refuses a state: takes its arguments (without `force`),
/// returns the status it returns for them (with a non-NULL `force`), and writes the reason
/// into `err`: "" for RPS3_OK, else a NUL-terminated message cut to `err_len - 1` bytes (at
/// a UTF-8 character boundary; NULL `err` or `err_len` 0 write nothing). 256 bytes hold
/// every message about values of ordinary size (numbers are printed in full decimal, so a
/// value like z = 1e300 makes a long one). For RPS3_ERR_WORKSPACE the message names the
/// limit's key in the parameter file, the value and the bound, e.g. "leg 2 length 0.027 m
/// is below limits.leg_length min 0.3 m", "z = 0.3 m is below limits.z min 0.4 m",
/// "det JA / det JA(home) = 0.01 is below limits.det_ja_ratio 0.05 (near a singular pose or
/// on another assembly branch)"; the other statuses name the value too ("non-finite input:
/// zd = NaN", "singular pose: |det JA| = 3e-7 m^2 is below the threshold 1e-6", ...), a
/// NULL pointer names the argument.
///
/// Allocates nothing, except for RPS3_ERR_INVALID_PARAMS: the message is then that of
/// rps3_params_validate (every rule broken), whose full validation allocates.
///
/// # Safety
/// As for rps3_inverse_dynamics; `err` is NULL or points to `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_dynamics_explain(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    const NAME: &str = "rps3_inverse_dynamics_explain";
    // SAFETY: NULL or err_len writable bytes by the caller's contract; nothing else touches
    // the buffer while the writer lives.
    let mut msg = unsafe { MessageWriter::new(err, err_len) };
    let status = guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe {
            (
                read_struct(p).inspect_err(|_| null_message(&mut msg, NAME, "p"))?,
                read(q).inspect_err(|_| null_message(&mut msg, NAME, "q"))?,
                read(qd).inspect_err(|_| null_message(&mut msg, NAME, "qd"))?,
                read(qdd).inspect_err(|_| null_message(&mut msg, NAME, "qdd"))?,
            )
        };
        let params = checked(&p).inspect_err(|_| params_message(&mut msg, &p))?;
        engine::inverse(&params, &state(q, qd, qdd))
            .map(drop)
            .map_err(|e| eval_message(&mut msg, e))
    });
    finish_explained(msg, status, NAME)
}

/// Why rps3_forward_dynamics refuses a state: as rps3_inverse_dynamics_explain, for the
/// arguments of rps3_forward_dynamics without `qdd` (a non-finite force, for example, is
/// "non-finite input: F2 = NaN", a singular mass matrix gives "singular mass matrix: det M =
/// 0e0").
///
/// # Safety
/// As for rps3_forward_dynamics; `err` is NULL or points to `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_forward_dynamics_explain(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    force: *const f64,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    const NAME: &str = "rps3_forward_dynamics_explain";
    // SAFETY: as in rps3_inverse_dynamics_explain.
    let mut msg = unsafe { MessageWriter::new(err, err_len) };
    let status = guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, f) = unsafe {
            (
                read_struct(p).inspect_err(|_| null_message(&mut msg, NAME, "p"))?,
                read(q).inspect_err(|_| null_message(&mut msg, NAME, "q"))?,
                read(qd).inspect_err(|_| null_message(&mut msg, NAME, "qd"))?,
                read(force).inspect_err(|_| null_message(&mut msg, NAME, "force"))?,
            )
        };
        let params = checked(&p).inspect_err(|_| params_message(&mut msg, &p))?;
        engine::forward(&params, &q, &qd, &f)
            .map(drop)
            .map_err(|e| eval_message(&mut msg, e))
    });
    finish_explained(msg, status, NAME)
}

fn null_message(msg: &mut MessageWriter, function: &str, arg: &str) {
    let _ = write!(msg, "{function}: {arg} is NULL");
}

/// The evaluation error's own text (no allocation: the numbers are formatted on the stack).
fn eval_message(msg: &mut MessageWriter, e: EvalError) -> c_int {
    let _ = write!(msg, "{e}");
    eval_status(&e)
}

/// The full validation's problems (it allocates; the only path of the explain functions
/// that does). The cheap check is never stricter than validation, so there are some.
fn params_message(msg: &mut MessageWriter, p: &rps3_params) {
    match Params::from_arrays(&p.to_array(), &p.limits_array()) {
        Err(e) => {
            let _ = write!(msg, "{e}");
        }
        Ok(_) => {
            let _ = write!(
                msg,
                "the parameter set fails the evaluation functions' check"
            );
        }
    }
}

/// Terminates the message; a caught panic replaces whatever was written.
fn finish_explained(mut msg: MessageWriter, status: c_int, function: &str) -> c_int {
    if status == RPS3_ERR_INTERNAL {
        msg.clear();
        let _ = write!(msg, "{function}: internal error (a bug in librps3)");
    }
    msg.finish();
    status
}

/// Joint reactions (MODEL.md section 11): the forces and moments the joints of every leg
/// carry at the state (q, qd, qdd), in frame A (see rps3_reactions for what each one is).
/// They are the Newton-Euler by-product of the same inverse dynamics as
/// rps3_inverse_dynamics: inertia, gravity and the platform's external wrench included.
///
/// Arguments as for rps3_inverse_dynamics (`q`, `qd`, `qdd`: 3 doubles each); `*out` receives
/// the 27 reactions (may alias an input). Returns the codes of rps3_inverse_dynamics in the
/// same order (RPS3_ERR_WORKSPACE for a state outside `p->limits`), RPS3_ERR_NON_FINITE_OUTPUT
/// also when a reaction is not finite; `*out` is written only on success.
/// rps3_joint_reactions_explain returns the same status with a message saying why.
///
/// # Safety
/// As for rps3_inverse_dynamics; `out` is NULL or points to a writable rps3_reactions.
#[no_mangle]
pub unsafe extern "C" fn rps3_joint_reactions(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    out: *mut rps3_reactions,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(qdd)?) };
        let out = non_null(out)?;
        let r = engine::reactions(&checked(&p)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_reactions::from(&r)) };
        Ok(())
    })
}

/// Joint reactions of `n` states: `states` is n rows of 9 doubles (as for
/// rps3_inverse_dynamics_batch), `reactions` receives n rps3_reactions (n rows of 27
/// doubles), bit for bit what rps3_joint_reactions gives for each row.
///
/// Stops at the first state that fails and returns its status (RPS3_ERR_WORKSPACE for a
/// state outside `p->limits`); rows before it are written, that row and the ones after it
/// are not; rps3_joint_reactions_explain on that row says why. `*first_failed` (if not NULL)
/// receives the index of that row, `n` when all succeed, and 0 for an error in the
/// arguments. With `n == 0`, `states` and `reactions` may be NULL. The parameter set is
/// checked once for the whole batch.
///
/// Returns the codes of rps3_joint_reactions, and RPS3_ERR_BAD_ARGUMENT when n rows of 27
/// doubles exceed the address space or when the `reactions` array overlaps `states` (a row
/// of 27 would overwrite states not yet read).
///
/// # Safety
/// `p` is NULL or readable; `states` is NULL or points to 9n readable doubles; `reactions`
/// is NULL or points to n writable rps3_reactions; `first_failed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_joint_reactions_batch(
    p: *const rps3_params,
    n: usize,
    states: *const f64,
    reactions: *mut rps3_reactions,
    first_failed: *mut usize,
) -> c_int {
    let mut failed = 0usize;
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        if n == 0 {
            return Ok(());
        }
        if states.is_null() || reactions.is_null() {
            return Err(RPS3_ERR_NULL_POINTER);
        }
        let out_bytes = array_bytes::<rps3_reactions>(n)?;
        let in_bytes = array_bytes::<[f64; 9]>(n)?;
        if overlaps(
            reactions as usize,
            out_bytes,
            &[(states as usize, in_bytes)],
        ) {
            return Err(RPS3_ERR_BAD_ARGUMENT);
        }
        let params = checked(&p)?;
        for i in 0..n {
            failed = i;
            // SAFETY: row i of 9 doubles lies within the caller's 9n doubles.
            let row: [f64; 9] = unsafe { read(states.add(9 * i)) }?;
            let r = engine::reactions(&params, &row).map_err(status_of)?;
            // SAFETY: element i lies within the caller's n structs, apart from `states`.
            unsafe { reactions.add(i).write(rps3_reactions::from(&r)) };
        }
        failed = n;
        Ok(())
    });
    if !first_failed.is_null() {
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { first_failed.write(failed) };
    }
    status
}

/// Why rps3_joint_reactions refuses a state: as rps3_inverse_dynamics_explain (the same
/// arguments, messages and allocation rule), for rps3_joint_reactions; a non-finite reaction
/// is named, e.g. "the result is not finite (fS2y = inf); the state is out of range".
///
/// # Safety
/// As for rps3_joint_reactions; `err` is NULL or points to `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_joint_reactions_explain(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    const NAME: &str = "rps3_joint_reactions_explain";
    // SAFETY: as in rps3_inverse_dynamics_explain.
    let mut msg = unsafe { MessageWriter::new(err, err_len) };
    let status = guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe {
            (
                read_struct(p).inspect_err(|_| null_message(&mut msg, NAME, "p"))?,
                read(q).inspect_err(|_| null_message(&mut msg, NAME, "q"))?,
                read(qd).inspect_err(|_| null_message(&mut msg, NAME, "qd"))?,
                read(qdd).inspect_err(|_| null_message(&mut msg, NAME, "qdd"))?,
            )
        };
        let params = checked(&p).inspect_err(|_| params_message(&mut msg, &p))?;
        engine::reactions(&params, &state(q, qd, qdd))
            .map(drop)
            .map_err(|e| eval_message(&mut msg, e))
    });
    finish_explained(msg, status, NAME)
}

/// Reads and validates a parameter file as rps3_params_load does (the whole file, robot and
/// limits included, with the same statuses and messages), and writes its `[hydraulics]` table
/// into `*out`: `return_pressure` 0 when the file has none, `supply_pressure` NAN when the
/// file has none.
///
/// Returns RPS3_OK; RPS3_ERR_NO_HYDRAULICS when the file is valid but has no `[hydraulics]`
/// table (the message names the keys to add); otherwise the codes of rps3_params_load.
/// `err` as for rps3_params_load; `*out` is written only on success. To get both structs,
/// call rps3_params_load and rps3_hydraulics_load on the same file.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable; `err` is NULL or
/// points to `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_hydraulics_load(
    path: *const c_char,
    out: *mut rps3_hydraulics,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    const NAME: &str = "rps3_hydraulics_load";
    let mut message = String::new();
    let status = guard(|| {
        let out_null = out.is_null();
        // SAFETY: passed on from the caller's contract.
        let (params, path) = unsafe { load_file(NAME, path, out_null, &mut message) }?;
        let h = params.hydraulics().ok_or_else(|| {
            message = format!(
                "{}: no [hydraulics] table: add one with bore_diameter and rod_diameter (m), \
                 optionally return_pressure and supply_pressure (Pa) (MODEL.md section 12)",
                path.display()
            );
            RPS3_ERR_NO_HYDRAULICS
        })?;
        // SAFETY: non-null (checked by load_file), writable by the caller's contract.
        unsafe { out.write(rps3_hydraulics::from_model(h)) };
        Ok(())
    });
    if status == RPS3_ERR_INTERNAL && message.is_empty() {
        message = format!("{NAME}: internal error (a bug in librps3)");
    }
    // SAFETY: err is NULL or err_len writable bytes, by the caller's contract.
    unsafe { write_message(err, err_len, &message) };
    status
}

/// Checks cylinder sizes against every rule of the `[hydraulics]` table (MODEL.md section 12;
/// see rps3_hydraulics): finite diameters with `0 < rod_diameter < bore_diameter`, a finite
/// `return_pressure >= 0`, and a `supply_pressure` that is NaN (none) or finite and `>= 0`.
///
/// Returns RPS3_OK (and "" in `err`) or RPS3_ERR_INVALID_PARAMS with every problem in `err`,
/// one per line, each naming the key (e.g. `hydraulics.rod_diameter`), the value and what was
/// expected; RPS3_ERR_NULL_POINTER if `h` is NULL. `err` as for rps3_params_load.
/// rps3_hydraulic_quantities applies the same rules (cheaply) on every call.
///
/// # Safety
/// `h` is NULL or points to a readable rps3_hydraulics; `err` is NULL or points to `err_len`
/// writable bytes.
#[no_mangle]
pub unsafe extern "C" fn rps3_hydraulics_validate(
    h: *const rps3_hydraulics,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    let mut message = String::new();
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let h = unsafe { read_struct(h) }.inspect_err(|_| {
            message = "rps3_hydraulics_validate: h is NULL".into();
        })?;
        // rps3-model's validation of the table, on the paper robot (valid, so every problem
        // reported is the table's).
        let mut file = Params::paper().into_inner();
        file.hydraulics = Some(h.to_model());
        Params::new(file).map(drop).map_err(|e| {
            message = e.to_string();
            RPS3_ERR_INVALID_PARAMS
        })
    });
    if status == RPS3_ERR_INTERNAL && message.is_empty() {
        message = "rps3_hydraulics_validate: internal error (a bug in librps3)".into();
    }
    // SAFETY: err is NULL or err_len writable bytes, by the caller's contract.
    unsafe { write_message(err, err_len, &message) };
    status
}

/// Hydraulic quantities (MODEL.md section 12) of the actuator forces `force` (3 doubles, N)
/// and leg rates `leg_rate` (3 doubles, m/s; `Ld_i`, positive extends), for cylinders of the
/// sizes `*h`: per cylinder the load pressure and its side, the flow, the mechanical power
/// and, with a supply pressure, the margin (see rps3_hydraulic_output). Take both inputs from
/// one rps3_inverse_dynamics_full call (`out.force`, `out.leg_rate`).
///
/// The forces F of this library already include the legs' own inertia and weight (cylinder
/// and piston of each leg, MODEL.md sections 5 and 6), with the platform's: F is the force
/// the actuator itself must produce between its two joints. A hydraulic model fed with F
/// must not add the leg masses again; the pressures here are those of F alone (plus the
/// return pressure's load, no seal friction).
///
/// Returns RPS3_OK; RPS3_ERR_NULL_POINTER; RPS3_ERR_INVALID_PARAMS (`*h` breaks a rule of
/// rps3_hydraulics_validate, which gives the message); RPS3_ERR_NON_FINITE_INPUT (a force or
/// rate is NaN or infinite); RPS3_ERR_NON_FINITE_OUTPUT (a result overflows: forces or rates
/// of absurd size). `*out` is written only on success, and then every value is finite except
/// the margins without a supply pressure (NaN). Allocates nothing.
///
/// # Safety
/// `h` is NULL or points to a readable rps3_hydraulics; `force` and `leg_rate` are NULL or
/// point to 3 doubles; `out` is NULL or points to a writable rps3_hydraulic_output.
#[no_mangle]
pub unsafe extern "C" fn rps3_hydraulic_quantities(
    h: *const rps3_hydraulics,
    force: *const f64,
    leg_rate: *const f64,
    out: *mut rps3_hydraulic_output,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (h, f, ld) = unsafe { (read_struct(h)?, read(force)?, read(leg_rate)?) };
        let out = non_null(out)?;
        let h = check::hydraulics(&h).ok_or(RPS3_ERR_INVALID_PARAMS)?;
        let result = engine::hydraulic_quantities(&h, &f, &ld)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_hydraulic_output::from(&result)) };
        Ok(())
    })
}

/// Hydraulic quantities of `n` rows: `forces` and `leg_rates` are n rows of 3 doubles each
/// (row i: F1..F3 and Ld1..Ld3 of one state, e.g. from rps3_inverse_dynamics_batch and the
/// state's leg rates), `out` receives n rps3_hydraulic_output, bit for bit what
/// rps3_hydraulic_quantities gives for each row.
///
/// Stops at the first row that fails and returns its status; rows before it are written,
/// that row and the ones after it are not. `*first_failed` (if not NULL) receives its index,
/// `n` when all succeed, and 0 for an error in the arguments. With `n == 0`, the arrays may
/// be NULL. `*h` is checked once for the whole batch.
///
/// Returns the codes of rps3_hydraulic_quantities, and RPS3_ERR_BAD_ARGUMENT when n
/// rps3_hydraulic_output exceed the address space or when `out` overlaps `forces` or
/// `leg_rates` (an output row would overwrite inputs not yet read).
///
/// # Safety
/// `h` is NULL or readable; `forces` and `leg_rates` are NULL or point to 3n readable doubles;
/// `out` is NULL or points to n writable rps3_hydraulic_output; `first_failed` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_hydraulic_quantities_batch(
    h: *const rps3_hydraulics,
    n: usize,
    forces: *const f64,
    leg_rates: *const f64,
    out: *mut rps3_hydraulic_output,
    first_failed: *mut usize,
) -> c_int {
    let mut failed = 0usize;
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let h = unsafe { read_struct(h) }?;
        if n == 0 {
            return Ok(());
        }
        if forces.is_null() || leg_rates.is_null() || out.is_null() {
            return Err(RPS3_ERR_NULL_POINTER);
        }
        let out_bytes = array_bytes::<rps3_hydraulic_output>(n)?;
        let in_bytes = array_bytes::<[f64; 3]>(n)?;
        let inputs = [(forces as usize, in_bytes), (leg_rates as usize, in_bytes)];
        if overlaps(out as usize, out_bytes, &inputs) {
            return Err(RPS3_ERR_BAD_ARGUMENT);
        }
        let h = check::hydraulics(&h).ok_or(RPS3_ERR_INVALID_PARAMS)?;
        for i in 0..n {
            failed = i;
            // SAFETY: row i of 3 doubles lies within each of the caller's 3n doubles.
            let (f, ld) = unsafe { (read(forces.add(3 * i))?, read(leg_rates.add(3 * i))?) };
            let row = engine::hydraulic_quantities(&h, &f, &ld)?;
            // SAFETY: element i lies within the caller's n structs, apart from the inputs.
            unsafe { out.add(i).write(rps3_hydraulic_output::from(&row)) };
        }
        failed = n;
        Ok(())
    });
    if !first_failed.is_null() {
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { first_failed.write(failed) };
    }
    status
}

/// The size in bytes of an array of `n` values of `T`, or RPS3_ERR_BAD_ARGUMENT when no C
/// array can be that large (more than isize::MAX bytes; offsets into it would overflow).
fn array_bytes<T>(n: usize) -> Result<usize, c_int> {
    match n.checked_mul(std::mem::size_of::<T>()) {
        Some(bytes) if bytes <= isize::MAX as usize => Ok(bytes),
        _ => Err(RPS3_ERR_BAD_ARGUMENT),
    }
}

/// Whether the byte range `[out, out + len)` overlaps any of `inputs` (address, length).
fn overlaps(out: usize, len: usize, inputs: &[(usize, usize)]) -> bool {
    inputs.iter().any(|&(start, n)| {
        // Real arrays end inside the address space; saturating keeps a bogus pointer near
        // its top from overflowing the sum (it then counts as overlapping, and is refused).
        out < start.saturating_add(n) && start < out.saturating_add(len)
    })
}

/// A static, NUL-terminated description of a status code ("unknown rps3 status code" for a
/// value that is not one). Never NULL; the caller must not free it.
#[no_mangle]
pub extern "C" fn rps3_status_string(status: c_int) -> *const c_char {
    guard_str(|| crate::status::status_str(status))
}

/// The library version ("MAJOR.MINOR.PATCH"), static and NUL-terminated. Never NULL.
#[no_mangle]
pub extern "C" fn rps3_version() -> *const c_char {
    guard_str(|| crate::VERSION_C.as_ptr().cast())
}

/// The inverse-dynamics Jacobians (MODEL.md section 13) at the state (q, qd, qdd): dF/dq,
/// dF/dqd and M = dF/dqdd, exact (the generator's symbolic derivatives; no finite
/// differences). Arguments, checks and statuses as for rps3_inverse_dynamics (the state must
/// lie inside `p->limits`); `*out` is written only on success.
///
/// # Safety
/// As for rps3_inverse_dynamics; `out` is NULL or points to a writable rps3_jacobians.
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_jacobians(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    out: *mut rps3_jacobians,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, qdd) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(qdd)?) };
        let out = non_null(out)?;
        let j = rps3_generated::inverse_jacobians_flat(&checked(&p)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_jacobians::from(&j)) };
        Ok(())
    })
}

/// The linearization `xdot = A x + B u` of the force-driven forward dynamics (MODEL.md
/// section 13) at x = (q, qd) and u = `force` (3 doubles, N): exact. Driven by forces alone the
/// robot is open-loop unstable (A has eigenvalues with positive real part). Arguments, checks
/// and statuses as for rps3_forward_dynamics; `*out` is written only on success.
///
/// # Safety
/// As for rps3_forward_dynamics; `out` is NULL or points to a writable rps3_linearization.
#[no_mangle]
pub unsafe extern "C" fn rps3_linearize(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    force: *const f64,
    out: *mut rps3_linearization,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd, f) = unsafe { (read_struct(p)?, read(q)?, read(qd)?, read(force)?) };
        let out = non_null(out)?;
        let l = rps3_generated::linearize_flat(&checked(&p)?, &q, &qd, &f).map_err(status_of)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_linearization::from(&l)) };
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------
// ABI 0.1 additions: the flat form of the struct, M and h, the forward batch, batches with a
// status per row, messages whose whole length is returned, and the prepared parameter set.
// ---------------------------------------------------------------------------------------------

/// Writes the 57 doubles of `*p` into `out`: the 45 physical parameters in the flat layout
/// (the standalone kernel's `p[45]`, generated/c/rps3_kernels.h), then the 12 limit values
/// in the order of rps3_limits (what rps3_kernel_workspace takes). The struct has that memory
/// layout already; this function states it and does not depend on it. Checks nothing else.
///
/// Returns RPS3_OK or RPS3_ERR_NULL_POINTER.
///
/// # Safety
/// `p` is NULL or points to a readable rps3_params; `out` is NULL or points to
/// RPS3_N_PARAMS_ALL writable doubles (may overlap `*p`).
#[no_mangle]
pub unsafe extern "C" fn rps3_params_to_flat(p: *const rps3_params, out: *mut f64) -> c_int {
    guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        let out = non_null(out)?;
        let mut all = [0.0; crate::abi::RPS3_N_PARAMS_ALL];
        all[..rps3_model::N_PARAMS].copy_from_slice(&p.to_array());
        all[rps3_model::N_PARAMS..].copy_from_slice(&p.limits_array());
        // SAFETY: non-null, 57 writable doubles by the caller's contract.
        unsafe { write(out, all) };
        Ok(())
    })
}

/// The inverse of rps3_params_to_flat: `*out` receives the struct of the 57 doubles at
/// `flat` (45 parameters, 12 limits). Validates nothing (call rps3_params_validate or
/// rps3_prepare next).
///
/// Returns RPS3_OK or RPS3_ERR_NULL_POINTER.
///
/// # Safety
/// `flat` is NULL or points to RPS3_N_PARAMS_ALL readable doubles; `out` is NULL or points to
/// a writable rps3_params (may overlap `flat`).
#[no_mangle]
pub unsafe extern "C" fn rps3_params_from_flat(flat: *const f64, out: *mut rps3_params) -> c_int {
    guard(|| {
        // SAFETY: NULL or 57 readable doubles by the caller's contract.
        let all: [f64; crate::abi::RPS3_N_PARAMS_ALL] = unsafe { read(flat) }?;
        let out = non_null(out)?;
        let (v, l) = all.split_at(rps3_model::N_PARAMS);
        let p = rps3_params::from_arrays(v.try_into().expect("45"), l.try_into().expect("12"));
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(p) };
        Ok(())
    })
}

/// The message of a function with an `err` buffer: a static text, or the validation's.
type Message = std::borrow::Cow<'static, str>;

/// Validation of a struct: every rule of rps3_params_validate, without allocating when the
/// set is valid (`check::valid`, which agrees with the full validation); the full
/// validation runs only to write the message of an invalid set.
fn validated(p: &rps3_params, message: &mut Message) -> Result<engine::Prepared, c_int> {
    let (params, limits) = (p.to_array(), p.limits_array());
    if let Some(workspace) = check::valid(p, &params, &limits) {
        return Ok(engine::Prepared::from_parts(params, workspace));
    }
    match Params::from_arrays(&params, &limits) {
        Ok(valid) => Ok(rps3_generated::Flat::new(&valid)),
        Err(e) => {
            *message = e.to_string().into();
            Err(RPS3_ERR_INVALID_PARAMS)
        }
    }
}

/// Writes `message` into `err` and its whole length into `*err_needed` (if not NULL).
///
/// # Safety
/// `err` is NULL or points to `err_len` writable bytes; `err_needed` is NULL or writable.
unsafe fn report(status: c_int, message: &str, function: &str, err: *mut c_char, err_len: usize, err_needed: *mut usize) {
    let internal;
    let text = if status == RPS3_ERR_INTERNAL && message.is_empty() {
        internal = format!("{function}: internal error (a bug in librps3)");
        internal.as_str()
    } else {
        message
    };
    // SAFETY: err is NULL or err_len writable bytes, by the caller's contract.
    let needed = unsafe { write_message(err, err_len, text) };
    if !err_needed.is_null() {
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { err_needed.write(needed) };
    }
}

/// rps3_params_validate with the length of the whole message: `*err_needed` (if not NULL)
/// receives it in bytes without the terminating NUL, whatever `err_len` is, as snprintf
/// returns it (0 on success). A message cut short (err_len <= *err_needed) can be had whole
/// by calling again with a buffer of *err_needed + 1 bytes.
///
/// Allocates nothing when the set is valid (a cyclic task may call it); only the message of
/// an invalid set is built on the heap.
///
/// # Safety
/// As for rps3_params_validate; `err_needed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_validate_ex(
    p: *const rps3_params,
    err: *mut c_char,
    err_len: usize,
    err_needed: *mut usize,
) -> c_int {
    const NAME: &str = "rps3_params_validate";
    let mut message = Message::Borrowed("");
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }.inspect_err(|_| message = "rps3_params_validate: p is NULL".into())?;
        validated(&p, &mut message).map(drop)
    });
    // SAFETY: passed on from the caller's contract.
    unsafe { report(status, &message, NAME, err, err_len, err_needed) };
    status
}

/// rps3_params_load with the length of the whole message in `*err_needed` (if not NULL), as
/// for rps3_params_validate_ex. Reads a file and allocates: call it at initialization.
///
/// # Safety
/// As for rps3_params_load; `err_needed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_load_ex(
    path: *const c_char,
    out: *mut rps3_params,
    err: *mut c_char,
    err_len: usize,
    err_needed: *mut usize,
) -> c_int {
    const NAME: &str = "rps3_params_load";
    let mut message = String::new();
    let status = guard(|| {
        // SAFETY: passed on from the caller's contract.
        let (params, _) = unsafe { load_file(NAME, path, out.is_null(), &mut message) }?;
        // SAFETY: non-null (checked by load_file), writable by the caller's contract.
        unsafe { out.write(rps3_params::from_params(&params)) };
        Ok(())
    });
    // SAFETY: passed on from the caller's contract.
    unsafe { report(status, &message, NAME, err, err_len, err_needed) };
    status
}

/// M(q) and h(q, qd) of the equations of motion F = M(q) qdd + h(q, qd) (MODEL.md section
/// 7): `mass_matrix` receives M row-major (9 doubles, `mass_matrix[3 i + j]` = dF_(i+1) /
/// dqdd_j; N s^2/m and N s^2/rad; not symmetric in these coordinates), `bias` receives h (3
/// doubles, N: gravity, Coriolis and centrifugal terms, the external wrench). Exactly the M
/// and h of the forward dynamics at the same (q, qd).
///
/// Returns RPS3_OK; RPS3_ERR_NULL_POINTER; RPS3_ERR_INVALID_PARAMS; RPS3_ERR_NON_FINITE_INPUT;
/// RPS3_ERR_WORKSPACE (q outside `p->limits`); RPS3_ERR_LEG_LENGTH; RPS3_ERR_SINGULAR_POSE;
/// RPS3_ERR_NON_FINITE_OUTPUT; in that order. The outputs may alias the inputs and are
/// written only on success. Allocates nothing.
///
/// # Safety
/// As for rps3_forward_dynamics; `mass_matrix` is NULL or points to 9 writable doubles,
/// `bias` to 3.
#[no_mangle]
pub unsafe extern "C" fn rps3_mass_and_bias(
    p: *const rps3_params,
    q: *const f64,
    qd: *const f64,
    mass_matrix: *mut f64,
    bias: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (p, q, qd) = unsafe { (read_struct(p)?, read(q)?, read(qd)?) };
        let (m_out, h_out) = (non_null(mass_matrix)?, non_null(bias)?);
        let (m, h) = engine::mass_and_bias(&checked(&p)?, &q, &qd).map_err(status_of)?;
        // SAFETY: non-null, 9 and 3 writable doubles by the caller's contract.
        unsafe {
            write(m_out, *m.as_flattened().first_chunk::<9>().expect("9"));
            write(h_out, h);
        }
        Ok(())
    })
}

/// Whether `ptr` is aligned for `T`.
fn aligned<T>(ptr: *const T) -> bool {
    (ptr as usize).is_multiple_of(std::mem::align_of::<T>())
}

/// The arrays of a batch of inverse dynamics with a status per row, as slices: non-NULL,
/// aligned, within the address space and not overlapping (RPS3_ERR_NULL_POINTER,
/// RPS3_ERR_BAD_ARGUMENT); `None` for n = 0.
///
/// # Safety
/// The pointers are NULL or point to 9n readable doubles, 3n writable doubles and n writable
/// ints.
#[allow(clippy::type_complexity)]
unsafe fn inverse_rows_args<'a>(
    n: usize,
    states: *const f64,
    forces: *mut f64,
    row_status: *mut c_int,
) -> Result<Option<(&'a [f64], &'a mut [f64], &'a mut [c_int])>, c_int> {
    if n == 0 {
        return Ok(None);
    }
    if states.is_null() || forces.is_null() || row_status.is_null() {
        return Err(RPS3_ERR_NULL_POINTER);
    }
    let (sb, fb, rb) = (array_bytes::<[f64; 9]>(n)?, array_bytes::<[f64; 3]>(n)?, array_bytes::<c_int>(n)?);
    if !(aligned(states) && aligned(forces) && aligned(row_status))
        || overlaps(forces as usize, fb, &[(states as usize, sb)])
        || overlaps(row_status as usize, rb, &[(states as usize, sb), (forces as usize, fb)])
    {
        return Err(RPS3_ERR_BAD_ARGUMENT);
    }
    // SAFETY: non-null, aligned, the sizes of the caller's contract, pairwise disjoint.
    Ok(Some(unsafe {
        (
            std::slice::from_raw_parts(states, 9 * n),
            std::slice::from_raw_parts_mut(forces, 3 * n),
            std::slice::from_raw_parts_mut(row_status, n),
        )
    }))
}

/// Every row of a batch with its status: `batch(start, out_from_start)` evaluates the rows
/// from `start` on, stopping at the first failure (`Err((index from start, status))`, the
/// rows before it written); a failing row gets its status and NaN in its `width` outputs, and
/// the batch resumes after it. The first failure's status, or Ok.
/// The status of an engine batch of `n` rows, with `failed` set as the row-by-row loops set
/// it: the index of the first failed row, or `n` when every row passed.
fn batch_status(failed: &mut usize, n: usize, result: Result<(), (usize, c_int)>) -> Result<(), c_int> {
    let (index, status) = match result {
        Ok(()) => (n, Ok(())),
        Err((i, code)) => (i, Err(code)),
    };
    *failed = index;
    status
}

fn rows_with_status(
    out: &mut [f64],
    width: usize,
    status: &mut [c_int],
    mut batch: impl FnMut(usize, &mut [f64]) -> Result<(), (usize, c_int)>,
) -> Result<(), c_int> {
    let n = status.len();
    let (mut start, mut first) = (0, RPS3_OK);
    while start < n {
        match batch(start, &mut out[width * start..]) {
            Ok(()) => {
                status[start..].fill(RPS3_OK);
                break;
            }
            Err((index, code)) => {
                let i = start + index;
                status[start..i].fill(RPS3_OK);
                status[i] = code;
                out[width * i..width * (i + 1)].fill(f64::NAN);
                if first == RPS3_OK {
                    first = code;
                }
                start = i + 1;
            }
        }
    }
    if first == RPS3_OK {
        Ok(())
    } else {
        Err(first)
    }
}

/// Every row of an inverse batch, through the vectorised batch kernel (see
/// [`rows_with_status`]).
fn inverse_rows(p: &engine::Prepared, states: &[f64], forces: &mut [f64], status: &mut [c_int]) -> Result<(), c_int> {
    rows_with_status(forces, 3, status, |start, out| engine::inverse_batch(p, &states[9 * start..], out))
}

/// Inverse dynamics of `n` states with a status per row: unlike rps3_inverse_dynamics_batch
/// it evaluates every row. `states` is n rows of RPS3_STATE_LEN doubles, `forces` receives n
/// rows of 3, `row_status` n ints: `row_status[i]` is what rps3_inverse_dynamics returns for
/// row i (RPS3_OK, RPS3_ERR_WORKSPACE, ...), and a failed row's forces are NaN. The rows are
/// evaluated by the vectorised batch kernel, bit for bit the single call's results.
///
/// Returns RPS3_OK when every row succeeded, else the status of the first failed row (the
/// others are in `row_status`). An error in the arguments writes nothing and returns
/// RPS3_ERR_NULL_POINTER, RPS3_ERR_INVALID_PARAMS, or RPS3_ERR_BAD_ARGUMENT (n rows exceed
/// the address space; the three arrays overlap or are misaligned). With `n == 0` the arrays
/// may be NULL. Allocates nothing.
///
/// # Safety
/// `p` is NULL or readable; `states` is NULL or points to 9n readable doubles, `forces` to 3n
/// writable doubles, `row_status` to n writable ints.
#[no_mangle]
pub unsafe extern "C" fn rps3_inverse_dynamics_batch_status(
    p: *const rps3_params,
    n: usize,
    states: *const f64,
    forces: *mut f64,
    row_status: *mut c_int,
) -> c_int {
    guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        // SAFETY: passed on from the caller's contract.
        let Some((s, f, r)) = (unsafe { inverse_rows_args(n, states, forces, row_status) })? else {
            return Ok(());
        };
        inverse_rows(&checked(&p)?, s, f, r)
    })
}

/// The arrays of a forward batch (n rows of 6 state values, 3 forces, 3 accelerations, and n
/// statuses when `row_status` is not NULL), as for [`inverse_rows_args`].
///
/// # Safety
/// The pointers are NULL or point to 6n and 3n readable doubles, 3n writable doubles and n
/// writable ints.
#[allow(clippy::type_complexity)]
unsafe fn forward_rows_args<'a>(
    n: usize,
    states: *const f64,
    forces: *const f64,
    qdd: *mut f64,
    row_status: Option<*mut c_int>,
) -> Result<Option<(&'a [f64], &'a [f64], &'a mut [f64], Option<&'a mut [c_int]>)>, c_int> {
    if n == 0 {
        return Ok(None);
    }
    if states.is_null() || forces.is_null() || qdd.is_null() || row_status.is_some_and(|r| r.is_null()) {
        return Err(RPS3_ERR_NULL_POINTER);
    }
    let (sb, fb, rb) = (array_bytes::<[f64; 6]>(n)?, array_bytes::<[f64; 3]>(n)?, array_bytes::<c_int>(n)?);
    let inputs = [(states as usize, sb), (forces as usize, fb)];
    let status_ok = match row_status {
        Some(r) => {
            aligned(r) && !overlaps(r as usize, rb, &[(states as usize, sb), (forces as usize, fb), (qdd as usize, fb)])
        }
        None => true,
    };
    if !(aligned(states) && aligned(forces) && aligned(qdd) && status_ok) || overlaps(qdd as usize, fb, &inputs) {
        return Err(RPS3_ERR_BAD_ARGUMENT);
    }
    // SAFETY: non-null, aligned, the sizes of the caller's contract; the outputs overlap
    // neither the inputs nor each other (the inputs may overlap each other: both are read).
    Ok(Some(unsafe {
        (
            std::slice::from_raw_parts(states, 6 * n),
            std::slice::from_raw_parts(forces, 3 * n),
            std::slice::from_raw_parts_mut(qdd, 3 * n),
            row_status.map(|r| std::slice::from_raw_parts_mut(r, n)),
        )
    }))
}

/// Every row of a forward batch, through the vectorised batch kernel (see
/// [`rows_with_status`]).
fn forward_rows(p: &engine::Prepared, states: &[f64], forces: &[f64], qdd: &mut [f64], status: &mut [c_int]) -> Result<(), c_int> {
    rows_with_status(qdd, 3, status, |start, out| {
        engine::forward_batch(p, &states[6 * start..], &forces[3 * start..], out)
    })
}

/// Forward dynamics of `n` rows: `states` is n rows of RPS3_FORWARD_STATE_LEN doubles (z,
/// beta, gamma, zd, betad, gammad), `forces` n rows of 3 (F1..F3), `qdd` receives n rows of 3,
/// bit for bit what rps3_forward_dynamics gives for each row.
///
/// Stops at the first row that fails and returns its status, as rps3_inverse_dynamics_batch
/// does: rows before it are written, it and the rows after it are not; `*first_failed` (if not
/// NULL) receives its index, `n` when all succeed, and 0 for an error in the arguments. With
/// `n == 0` the arrays may be NULL. The parameter set is checked once. Returns the codes of
/// rps3_forward_dynamics, and RPS3_ERR_BAD_ARGUMENT when n rows exceed the address space or
/// `qdd` overlaps `states` or `forces`, or an array is misaligned. Allocates nothing.
///
/// # Safety
/// `p` is NULL or readable; `states` is NULL or points to 6n readable doubles, `forces` to 3n
/// readable doubles, `qdd` to 3n writable doubles; `first_failed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_forward_dynamics_batch(
    p: *const rps3_params,
    n: usize,
    states: *const f64,
    forces: *const f64,
    qdd: *mut f64,
    first_failed: *mut usize,
) -> c_int {
    let mut failed = 0usize;
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        // SAFETY: passed on from the caller's contract.
        let Some((s, f, out, _)) = (unsafe { forward_rows_args(n, states, forces, qdd, None) })? else {
            return Ok(());
        };
        batch_status(&mut failed, n, engine::forward_batch(&checked(&p)?, s, f, out))
    });
    if !first_failed.is_null() {
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { first_failed.write(failed) };
    }
    status
}

/// Forward dynamics of `n` rows with a status per row, as rps3_inverse_dynamics_batch_status
/// for the arrays of rps3_forward_dynamics_batch: every row is evaluated, `row_status[i]` is
/// what rps3_forward_dynamics returns for row i, a failed row's accelerations are NaN.
/// Returns RPS3_OK when every row succeeded, else the first failed row's status; an error in
/// the arguments writes nothing. Allocates nothing.
///
/// # Safety
/// As for rps3_forward_dynamics_batch; `row_status` is NULL or points to n writable ints.
#[no_mangle]
pub unsafe extern "C" fn rps3_forward_dynamics_batch_status(
    p: *const rps3_params,
    n: usize,
    states: *const f64,
    forces: *const f64,
    qdd: *mut f64,
    row_status: *mut c_int,
) -> c_int {
    guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }?;
        // SAFETY: passed on from the caller's contract.
        let Some((s, f, out, Some(r))) = (unsafe { forward_rows_args(n, states, forces, qdd, Some(row_status)) })? else {
            return Ok(());
        };
        forward_rows(&checked(&p)?, s, f, out, r)
    })
}

// --- The prepared parameter set -------------------------------------------------------------

/// Validates `*p` with every rule of rps3_params_validate and, when it is valid, fills the
/// caller's `*out` with it in the form the rps3_prepared_* functions evaluate without any
/// further parameter check. Call it once (at initialization, or whenever the parameters
/// change); the evaluation functions on `out` are then the ones for a cyclic task.
///
/// Returns RPS3_OK; RPS3_ERR_NULL_POINTER (`p` or `out` NULL); RPS3_ERR_INVALID_PARAMS with
/// every problem in `err` (as rps3_params_validate writes them). `err` receives "" on success
/// (NULL `err` or `err_len` 0: nothing), `*err_needed` (if not NULL) the length of the whole
/// message as for rps3_params_validate_ex. `*out` is written only on success. Allocates
/// nothing for a valid set.
///
/// # Safety
/// `p` is NULL or readable; `out` is NULL or points to a writable rps3_prepared; `err` is NULL
/// or points to `err_len` writable bytes; `err_needed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepare(
    p: *const rps3_params,
    out: *mut crate::prepared::rps3_prepared,
    err: *mut c_char,
    err_len: usize,
    err_needed: *mut usize,
) -> c_int {
    const NAME: &str = "rps3_prepare";
    let mut message = Message::Borrowed("");
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }.inspect_err(|_| message = "rps3_prepare: p is NULL".into())?;
        let out = non_null(out).inspect_err(|_| message = "rps3_prepare: out is NULL".into())?;
        let prepared = crate::prepared::pack(&validated(&p, &mut message)?);
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(prepared) };
        Ok(())
    });
    // SAFETY: passed on from the caller's contract.
    unsafe { report(status, &message, NAME, err, err_len, err_needed) };
    status
}

/// The parameter set of a prepared struct, as rps3_prepare received it.
///
/// Returns RPS3_OK, RPS3_ERR_NULL_POINTER or RPS3_ERR_NOT_PREPARED.
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_params(
    pp: *const crate::prepared::rps3_prepared,
    out: *mut rps3_params,
) -> c_int {
    guard(|| {
        // SAFETY: passed on from the caller's contract.
        let pp = unsafe { read_struct(pp) }?;
        let out = non_null(out)?;
        let flat = crate::prepared::unpack(&pp)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(crate::prepared::params_of(&flat)) };
        Ok(())
    })
}

/// rps3_inverse_dynamics on a prepared parameter set: the same arguments, results (bit for
/// bit) and statuses, without the per-call parameter check; RPS3_ERR_NOT_PREPARED for a
/// struct rps3_prepare did not fill. Allocates nothing.
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; the rest as for rps3_inverse_dynamics.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_inverse_dynamics(
    pp: *const crate::prepared::rps3_prepared,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    force: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (pp, q, qd, qdd) = unsafe { (read_struct(pp)?, read(q)?, read(qd)?, read(qdd)?) };
        let force = non_null(force)?;
        let out = engine::inverse(&crate::prepared::unpack(&pp)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, 3 writable doubles by the caller's contract.
        unsafe { write(force, out.force) };
        Ok(())
    })
}

/// rps3_inverse_dynamics_full on a prepared parameter set (see
/// rps3_prepared_inverse_dynamics).
///
/// # Safety
/// As for rps3_prepared_inverse_dynamics; `out` is NULL or points to a writable rps3_output.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_inverse_dynamics_full(
    pp: *const crate::prepared::rps3_prepared,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    out: *mut rps3_output,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (pp, q, qd, qdd) = unsafe { (read_struct(pp)?, read(q)?, read(qd)?, read(qdd)?) };
        let out = non_null(out)?;
        let r = engine::inverse(&crate::prepared::unpack(&pp)?, &state(q, qd, qdd)).map_err(status_of)?;
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { out.write(rps3_output::from(&r)) };
        Ok(())
    })
}

/// rps3_forward_dynamics on a prepared parameter set (see rps3_prepared_inverse_dynamics).
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; the rest as for rps3_forward_dynamics.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_forward_dynamics(
    pp: *const crate::prepared::rps3_prepared,
    q: *const f64,
    qd: *const f64,
    force: *const f64,
    qdd: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (pp, q, qd, f) = unsafe { (read_struct(pp)?, read(q)?, read(qd)?, read(force)?) };
        let qdd = non_null(qdd)?;
        let out = engine::forward(&crate::prepared::unpack(&pp)?, &q, &qd, &f).map_err(status_of)?;
        // SAFETY: non-null, 3 writable doubles by the caller's contract.
        unsafe { write(qdd, out.qdd) };
        Ok(())
    })
}

/// rps3_mass_and_bias on a prepared parameter set (see rps3_prepared_inverse_dynamics).
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; the rest as for rps3_mass_and_bias.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_mass_and_bias(
    pp: *const crate::prepared::rps3_prepared,
    q: *const f64,
    qd: *const f64,
    mass_matrix: *mut f64,
    bias: *mut f64,
) -> c_int {
    guard(|| {
        // SAFETY (all reads): NULL or valid by the caller's contract; read checks NULL.
        let (pp, q, qd) = unsafe { (read_struct(pp)?, read(q)?, read(qd)?) };
        let (m_out, h_out) = (non_null(mass_matrix)?, non_null(bias)?);
        let (m, h) = engine::mass_and_bias(&crate::prepared::unpack(&pp)?, &q, &qd).map_err(status_of)?;
        // SAFETY: non-null, 9 and 3 writable doubles by the caller's contract.
        unsafe {
            write(m_out, *m.as_flattened().first_chunk::<9>().expect("9"));
            write(h_out, h);
        }
        Ok(())
    })
}

/// rps3_inverse_dynamics_batch_status on a prepared parameter set: every row evaluated, a
/// status per row (see there).
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; the rest as for
/// rps3_inverse_dynamics_batch_status.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_inverse_dynamics_batch(
    pp: *const crate::prepared::rps3_prepared,
    n: usize,
    states: *const f64,
    forces: *mut f64,
    row_status: *mut c_int,
) -> c_int {
    guard(|| {
        // SAFETY: passed on from the caller's contract.
        let pp = unsafe { read_struct(pp) }?;
        // SAFETY: passed on from the caller's contract.
        let Some((s, f, r)) = (unsafe { inverse_rows_args(n, states, forces, row_status) })? else {
            return Ok(());
        };
        inverse_rows(&crate::prepared::unpack(&pp)?, s, f, r)
    })
}

/// rps3_forward_dynamics_batch_status on a prepared parameter set: every row evaluated, a
/// status per row (see there).
///
/// # Safety
/// `pp` is NULL or points to a readable rps3_prepared; the rest as for
/// rps3_forward_dynamics_batch_status.
#[no_mangle]
pub unsafe extern "C" fn rps3_prepared_forward_dynamics_batch(
    pp: *const crate::prepared::rps3_prepared,
    n: usize,
    states: *const f64,
    forces: *const f64,
    qdd: *mut f64,
    row_status: *mut c_int,
) -> c_int {
    guard(|| {
        // SAFETY: passed on from the caller's contract.
        let pp = unsafe { read_struct(pp) }?;
        // SAFETY: passed on from the caller's contract.
        let Some((s, f, out, Some(r))) = (unsafe { forward_rows_args(n, states, forces, qdd, Some(row_status)) })? else {
            return Ok(());
        };
        forward_rows(&crate::prepared::unpack(&pp)?, s, f, out, r)
    })
}
