//! The one place that names the engine behind the C ABI: the generated kernels of
//! `rps3_generated`, called through their raw, flat-array form.
//!
//! Why the raw kernels and not `rps3_generated::inverse_dynamics(&Params, ..)`: a `Params`
//! is built by validation, which allocates and costs more than the kernel (see `check`); the
//! flat array of the C struct goes straight in, so the evaluation path allocates nothing.
//! The checks after the kernel are those of rps3_generated's safe API, in its order (which is
//! the reference solver's); the tests below compare both on many states and every error.
//!
//! To run the reference solver instead (for a comparison), `prepare` would build a `Params`
//! with `Params::from_array` and the two functions call `rps3_reference::inverse_dynamics`
//! and `rps3_reference::forward_dynamics`; the C ABI does not depend on which.

use std::ffi::c_int;

use rps3_generated::batch::{inverse_forces_flat, BatchError, Parallel};
use rps3_generated::{forward_kernel, inverse_kernel, FORWARD_OUT_NAMES, INVERSE_OUT_NAMES};
use rps3_model::{
    check_finite, check_output, check_pose, EvalError, ForwardOutput, InverseOutput, State, N_PARAMS, STATE_NAMES,
};

use crate::status::eval_status;

/// A parameter set in the form the engine takes: the flat layout, after `check::evaluable`.
pub(crate) struct Prepared([f64; N_PARAMS]);

pub(crate) fn prepare(flat: &[f64; N_PARAMS]) -> Result<Prepared, c_int> {
    Ok(Prepared(*flat))
}

/// Inverse dynamics of rows of 9 state values into rows of 3 forces, through the 4-lane batch
/// kernel on the calling thread (bit for bit the single call's results). `Err((index,
/// status))` names the first failing row: the rows before it are written, it and the rows
/// after it are not.
pub(crate) fn inverse_batch(p: &Prepared, states: &[f64], forces: &mut [f64]) -> Result<(), (usize, c_int)> {
    inverse_forces_flat(&p.0, states, forces, Parallel::Never).map_err(|e| match e {
        BatchError::Row { index, error } => (index, eval_status(&error)),
        // The caller builds both slices from the same row count, so no other error arises;
        // should one, nothing was evaluated.
        _ => (0, crate::status::RPS3_ERR_BAD_ARGUMENT),
    })
}

pub(crate) fn inverse(p: &Prepared, s: &State) -> Result<InverseOutput, c_int> {
    inverse_checked(&p.0, s).map_err(|e| eval_status(&e))
}

pub(crate) fn forward(
    p: &Prepared,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, c_int> {
    forward_checked(&p.0, q, qd, force).map_err(|e| eval_status(&e))
}

/// Inverse dynamics with the errors of `rps3_generated::inverse_dynamics`.
pub(crate) fn inverse_checked(p: &[f64; N_PARAMS], s: &State) -> Result<InverseOutput, EvalError> {
    let sa = s.to_array();
    let mut out = [0.0; 17];
    inverse_kernel(p, &sa, &mut out);
    check_finite(&sa, &STATE_NAMES)?;
    let o = InverseOutput::from_array(&out);
    check_pose(o.det_ja, &o.leg_len)?;
    check_output(&out, &INVERSE_OUT_NAMES)?;
    Ok(o)
}

/// Forward dynamics with the errors of `rps3_generated::forward_dynamics`.
pub(crate) fn forward_checked(
    p: &[f64; N_PARAMS],
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, EvalError> {
    let mut o = [0.0; 20];
    forward_kernel(p, q, qd, force, &mut o);
    let m = [[o[3], o[4], o[5]], [o[6], o[7], o[8]], [o[9], o[10], o[11]]];
    let (h, leg_len, det_ja, det_m) = ([o[12], o[13], o[14]], [o[15], o[16], o[17]], o[18], o[19]);
    check_finite(force, &["F1", "F2", "F3"])?;
    check_finite(q, &STATE_NAMES[..3])?;
    check_finite(qd, &STATE_NAMES[3..6])?;
    check_pose(det_ja, &leg_len)?;
    check_output(&o[3..12], &["M"; 9])?;
    check_output(&h, &["h"; 3])?;
    // Written so that a NaN determinant is singular too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(det_m.abs() > 0.0) {
        return Err(EvalError::SingularMass { det_m });
    }
    check_output(&o[..3], &FORWARD_OUT_NAMES[..3])?;
    Ok(ForwardOutput {
        qdd: [o[0], o[1], o[2]],
        mass_matrix: m,
        bias: h,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::Params;

    /// States inside and far outside the workspace, with NaN, infinities, a singular pose,
    /// coincident joints and overflowing velocities mixed in.
    fn states() -> Vec<State> {
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut uniform = |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        let mut v = Vec::new();
        for k in 0..3000 {
            let wide = k % 3 == 0;
            let r = if wide { 2.0 } else { 0.06 };
            let mut s = State {
                q: [uniform(0.45, 0.58), uniform(-r, r), uniform(-r, r)],
                qd: [uniform(-0.2, 0.2), uniform(-0.2, 0.2), uniform(-0.2, 0.2)],
                qdd: [uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)],
            };
            if wide {
                s.q[0] = uniform(-1.0, 2.0);
            }
            v.push(s);
        }
        let singular = 0.086 - 0.416 * 0.101868 / 1.729312;
        v.push(State {
            q: [singular, 0.0, 0.0],
            ..State::default()
        });
        v.push(State {
            q: [0.516, 0.0, 0.0],
            qd: [0.0, 1e160, 0.0],
            ..State::default()
        });
        for (i, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
            .into_iter()
            .cycle()
            .take(27)
            .enumerate()
        {
            let mut a = State::nominal().to_array();
            a[i / 3] = bad;
            v.push(State::from_array(&a));
        }
        v
    }

    fn robots() -> Vec<Params> {
        let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
        vec![Params::paper(), h2]
    }

    /// Debug text compares NaN payloads of errors as equal, which `==` would not.
    fn same<T: std::fmt::Debug>(a: &T, b: &T) -> bool {
        format!("{a:?}") == format!("{b:?}")
    }

    #[test]
    fn inverse_is_rps3_generated_exactly() {
        let mut errors = 0;
        for p in robots() {
            let flat = p.to_array();
            for s in states() {
                let ours = inverse_checked(&flat, &s);
                let theirs = rps3_generated::inverse_dynamics(&p, &s);
                assert!(same(&ours, &theirs), "{s:?}: {ours:?} vs {theirs:?}");
                errors += ours.is_err() as usize;
            }
        }
        assert!(
            errors > 50,
            "the states must reach the error paths ({errors})"
        );
    }

    #[test]
    fn forward_is_rps3_generated_exactly() {
        let mut errors = 0;
        for p in robots() {
            let flat = p.to_array();
            for (k, s) in states().into_iter().enumerate() {
                let mut force = [8600.0, 4700.0, 4700.0];
                if k % 50 == 7 {
                    force[k % 3] = f64::NAN;
                }
                let ours = forward_checked(&flat, &s.q, &s.qd, &force);
                let theirs = rps3_generated::forward_dynamics(&p, &s.q, &s.qd, &force);
                assert!(same(&ours, &theirs), "{s:?}: {ours:?} vs {theirs:?}");
                errors += ours.is_err() as usize;
            }
        }
        assert!(
            errors > 50,
            "the states must reach the error paths ({errors})"
        );
    }

    /// And the reference solver agrees inside the workspace (the golden files check 1e-10
    /// from C; this is the same property without the files).
    #[test]
    fn agrees_with_the_reference_solver() {
        for p in robots() {
            let flat = p.to_array();
            for s in states().iter().skip(1).step_by(3).take(500) {
                let ours = inverse_checked(&flat, s).unwrap();
                let reference = rps3_reference::inverse_dynamics(&p, s).unwrap();
                for (a, b) in ours.to_array().iter().zip(reference.to_array()) {
                    assert!(
                        (a - b).abs() <= 1e-10 * b.abs().max(1e-3),
                        "{s:?}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
