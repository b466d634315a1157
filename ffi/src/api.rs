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
/// Returns RPS3_OK, or RPS3_ERR_NULL_POINTER if `out` is NULL.
///
/// # Safety
/// `out` is NULL or points to a writable rps3_params.
#[no_mangle]
pub unsafe extern "C" fn rps3_params_paper(out: *mut rps3_params) -> c_int {
    guard(|| {
        let out = non_null(out)?;
        let p = rps3_params::from_params(&Params::paper());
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
/// expected; RPS3_ERR_NULL_POINTER if `p` is NULL. `err` as for rps3_params_load.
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
    let mut message = String::new();
    let status = guard(|| {
        // SAFETY: NULL or readable by the caller's contract.
        let p = unsafe { read_struct(p) }.inspect_err(|_| {
            message = "rps3_params_validate: p is NULL".into();
        })?;
        Params::from_arrays(&p.to_array(), &p.limits_array())
            .map(drop)
            .map_err(|e| {
                message = e.to_string();
                RPS3_ERR_INVALID_PARAMS
            })
    });
    if status == RPS3_ERR_INTERNAL && message.is_empty() {
        message = "rps3_params_validate: internal error (a bug in librps3)".into();
    }
    // SAFETY: err is NULL or err_len writable bytes, by the caller's contract.
    unsafe { write_message(err, err_len, &message) };
    status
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
            return match engine::inverse_batch(&params, s, f) {
                Ok(()) => {
                    failed = n;
                    Ok(())
                }
                Err((index, status)) => {
                    failed = index;
                    Err(status)
                }
            };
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
