//! The one place that names the engine behind the C ABI.
//!
//! The ABI is meant to run the generated kernels (`rps3_generated`, the same API as the
//! reference solver). Until that crate exposes them, the reference solver stands in: switch
//! the `use` line below and nothing else changes.

use rps3_reference as engine;

use std::ffi::c_int;

use rps3_model::{ForwardOutput, InverseOutput, Params, State, N_PARAMS};

use crate::status::{eval_status, RPS3_ERR_INVALID_PARAMS};

/// A parameter set in the form the engine takes, converted once per call (once per batch).
pub(crate) struct Prepared(Params);

/// Converts a parameter set that passed `check::evaluable`. The engine API takes a validated
/// `Params`, so this also runs the full validation (and allocates); a refusal here is an
/// invalid set that the cheap check let through (e.g. an inertia that is not positive definite).
pub(crate) fn prepare(flat: &[f64; N_PARAMS]) -> Result<Prepared, c_int> {
    Params::from_array(flat)
        .map(Prepared)
        .map_err(|_| RPS3_ERR_INVALID_PARAMS)
}

pub(crate) fn inverse(p: &Prepared, s: &State) -> Result<InverseOutput, c_int> {
    engine::inverse_dynamics(&p.0, s).map_err(|e| eval_status(&e))
}

pub(crate) fn forward(
    p: &Prepared,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, c_int> {
    engine::forward_dynamics(&p.0, q, qd, force).map_err(|e| eval_status(&e))
}
