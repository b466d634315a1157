//! The status codes every function returns, their descriptions, and how the Rust errors
//! map onto them.

use std::ffi::{c_char, c_int};

use rps3_model::{EvalError, LoadError};

/// Success.
pub const RPS3_OK: c_int = 0;
/// A pointer argument that must not be NULL was NULL.
pub const RPS3_ERR_NULL_POINTER: c_int = 1;
/// An input value (state or force) was NaN or infinite.
pub const RPS3_ERR_NON_FINITE_INPUT: c_int = 2;
/// The pose is singular: |det JA| is below 1e-6 m^2 (with the default limits a pose near a
/// singularity gets RPS3_ERR_WORKSPACE first; this code remains for a det JA(home) close to
/// 1e-6 or a very small limits.det_ja_ratio).
pub const RPS3_ERR_SINGULAR_POSE: c_int = 3;
/// The parameter set (or parameter file) is invalid. The functions with an `err` buffer
/// (rps3_params_load, rps3_params_validate, rps3_prepare, the explain functions) say which
/// value and why; the evaluation functions return the code alone (rps3_params_validate or
/// the explain function of the call gives the message).
pub const RPS3_ERR_INVALID_PARAMS: c_int = 4;
/// A file could not be read (missing, unreadable).
pub const RPS3_ERR_IO: c_int = 5;
/// A bug in the library (a caught panic); please report it.
pub const RPS3_ERR_INTERNAL: c_int = 6;
/// A leg length is not positive at this pose. Limits that pass the evaluation functions'
/// check (leg_length min > 0) refuse such a pose first, with RPS3_ERR_WORKSPACE; the code is
/// kept so that existing callers' switch statements stay valid.
pub const RPS3_ERR_LEG_LENGTH: c_int = 7;
/// Forward dynamics: the mass matrix M is singular at this pose.
pub const RPS3_ERR_SINGULAR_MASS: c_int = 8;
/// The result is not finite: the state is far outside the workspace.
pub const RPS3_ERR_NON_FINITE_OUTPUT: c_int = 9;
/// An argument is outside its documented range (a file name without .toml or .json, a
/// batch size whose arrays cannot exist, a path that is not valid text on this system).
pub const RPS3_ERR_BAD_ARGUMENT: c_int = 10;
/// The state is outside the workspace limits (rps3_params.limits, MODEL.md section 14): a
/// leg length, z, beta or gamma outside its range, or det JA / det JA(home) below
/// limits.det_ja_ratio (near a singular pose, or another assembly branch).
/// rps3_inverse_dynamics_explain / rps3_forward_dynamics_explain say which limit, the value
/// and the bound.
pub const RPS3_ERR_WORKSPACE: c_int = 11;
/// rps3_hydraulics_load: the parameter file is valid but has no `[hydraulics]` table (the
/// cylinder sizes of MODEL.md section 12); the message names the keys to add.
pub const RPS3_ERR_NO_HYDRAULICS: c_int = 12;
/// rps3_version_check: the library is older than the header the program was compiled with
/// (its RPS3_VERSION_MINOR is smaller), or of another ABI (another RPS3_VERSION_MAJOR).
pub const RPS3_ERR_VERSION: c_int = 13;
/// An rps3_prepared_* function got a struct that rps3_prepare did not fill, or whose
/// contents were changed since (it is opaque: copy it, never edit it).
pub const RPS3_ERR_NOT_PREPARED: c_int = 14;

/// Every code with its description, NUL-terminated for C. Kept as one table so that
/// rps3_status_string and the tests cannot disagree about which codes exist.
pub(crate) const STATUS_TABLE: [(c_int, &str); 15] = [
    (RPS3_OK, "success\0"),
    (
        RPS3_ERR_NULL_POINTER,
        "a required pointer argument is NULL\0",
    ),
    (
        RPS3_ERR_NON_FINITE_INPUT,
        "an input value is NaN or infinite\0",
    ),
    (
        RPS3_ERR_SINGULAR_POSE,
        "singular pose: |det JA| is below 1e-6 m^2\0",
    ),
    (
        RPS3_ERR_INVALID_PARAMS,
        "invalid parameters (rps3_params_validate names each wrong value)\0",
    ),
    (RPS3_ERR_IO, "cannot read the file\0"),
    (
        RPS3_ERR_INTERNAL,
        "internal error in librps3 (a bug; please report it)\0",
    ),
    (
        RPS3_ERR_LEG_LENGTH,
        "a leg length is not positive at this pose\0",
    ),
    (
        RPS3_ERR_SINGULAR_MASS,
        "singular mass matrix at this pose\0",
    ),
    (
        RPS3_ERR_NON_FINITE_OUTPUT,
        "the result is not finite: the state is out of range\0",
    ),
    (
        RPS3_ERR_BAD_ARGUMENT,
        "an argument is outside its documented range\0",
    ),
    (
        RPS3_ERR_WORKSPACE,
        "the state is outside the workspace limits (the explain functions say which)\0",
    ),
    (
        RPS3_ERR_NO_HYDRAULICS,
        "the parameter file has no [hydraulics] table\0",
    ),
    (
        RPS3_ERR_VERSION,
        "this librps3 is older than the header or of another ABI (see rps3_version)\0",
    ),
    (
        RPS3_ERR_NOT_PREPARED,
        "the rps3_prepared struct was not filled by rps3_prepare, or was changed since\0",
    ),
];

const UNKNOWN_STATUS: &str = "unknown rps3 status code\0";

/// The description of a status code, as a static NUL-terminated C string.
pub(crate) fn status_str(status: c_int) -> *const c_char {
    let text = STATUS_TABLE
        .iter()
        .find(|(code, _)| *code == status)
        .map_or(UNKNOWN_STATUS, |(_, t)| t);
    text.as_ptr().cast()
}

pub(crate) fn eval_status(e: &EvalError) -> c_int {
    match e {
        EvalError::NonFiniteInput { .. } => RPS3_ERR_NON_FINITE_INPUT,
        EvalError::Singular { .. } => RPS3_ERR_SINGULAR_POSE,
        EvalError::LegLength { .. } => RPS3_ERR_LEG_LENGTH,
        EvalError::SingularMass { .. } => RPS3_ERR_SINGULAR_MASS,
        EvalError::NonFiniteOutput { .. } => RPS3_ERR_NON_FINITE_OUTPUT,
        EvalError::Workspace(_) => RPS3_ERR_WORKSPACE,
    }
}

pub(crate) fn load_status(e: &LoadError) -> c_int {
    match e {
        LoadError::Io { .. } => RPS3_ERR_IO,
        LoadError::Extension { .. } => RPS3_ERR_BAD_ARGUMENT,
        LoadError::Syntax { .. } | LoadError::Invalid(_) => RPS3_ERR_INVALID_PARAMS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_distinct_and_described() {
        for (i, (a, text)) in STATUS_TABLE.iter().enumerate() {
            assert_eq!(*a, i as c_int, "codes are 0..n in table order");
            assert!(
                text.ends_with('\0') && text.len() > 1 && !text[..text.len() - 1].contains('\0')
            );
        }
        assert_eq!(status_str(-1), UNKNOWN_STATUS.as_ptr().cast());
        assert_eq!(
            status_str(STATUS_TABLE.len() as c_int),
            UNKNOWN_STATUS.as_ptr().cast()
        );
    }
}
