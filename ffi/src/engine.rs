//! The one place that names the engine behind the C ABI.
//!
//! The ABI is meant to run the generated kernels (`rps3_generated`, the same API as the
//! reference solver). Until that crate exposes them, the reference solver stands in: switch
//! the `use` line below and nothing else changes.

use rps3_reference as engine;

use rps3_model::{EvalError, ForwardOutput, InverseOutput, Params, State};

pub(crate) fn inverse(p: &Params, s: &State) -> Result<InverseOutput, EvalError> {
    engine::inverse_dynamics(p, s)
}

pub(crate) fn forward(p: &Params, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<ForwardOutput, EvalError> {
    engine::forward_dynamics(p, q, qd, force)
}
