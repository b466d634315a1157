//! A safe wrapper of the C ABI's batch function (rps3-ffi, linked as the rlib `rps3`), for
//! the batch rows of benches/batch.rs: the same entry point a C program calls.

use rps3::rps3_params;
use rps3_model::Params;

/// The C ABI's parameter struct for a parameter set.
pub fn abi_params(p: &Params) -> rps3_params {
    rps3_params::from_params(p)
}

/// `rps3_inverse_dynamics_batch` over `states` (rows of 9), forces into `forces` (rows of 3).
/// Returns the status code and the index of the first failed row on failure.
pub fn inverse_batch(
    p: &rps3_params,
    states: &[[f64; 9]],
    forces: &mut [[f64; 3]],
) -> Result<(), (i32, usize)> {
    assert_eq!(states.len(), forces.len(), "one force row per state");
    let mut failed = 0usize;
    // SAFETY: `p` is a valid struct; `states` holds 9n and `forces` 3n contiguous doubles
    // (arrays of [f64; 9] / [f64; 3] have no padding); `failed` is a writable local.
    let status = unsafe {
        rps3::rps3_inverse_dynamics_batch(
            p,
            states.len(),
            states.as_ptr().cast::<f64>(),
            forces.as_mut_ptr().cast::<f64>(),
            &mut failed,
        )
    };
    if status == 0 {
        Ok(())
    } else {
        Err((status, failed))
    }
}
