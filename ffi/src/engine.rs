//! The one place that names the engine behind the C ABI: the generated kernels of
//! `rps3_generated`, through their flat-array API (`inverse_flat`, `forward_flat`,
//! `design_flat` for the joint reactions, `batch::inverse_forces_flat`), and
//! `rps3_model::Hydraulics::evaluate` for the hydraulic quantities.
//!
//! Why the flat API and not `rps3_generated::inverse_dynamics(&Params, ..)`: a `Params` is
//! built by validation, which allocates and costs more than the kernel (see `check`); the
//! flat arrays of the C struct and the workspace built by the cheap check go straight in, so
//! the evaluation path allocates nothing. The checks after the kernel, the workspace of
//! MODEL.md section 14 among them, are then rps3_generated's own, in its order (which is the
//! reference solver's): nothing here re-implements them. The tests below compare the C ABI's
//! path with the safe APIs of rps3_generated and of the reference on many states.
//!
//! To run the reference solver instead (for a comparison), `prepare` would build a `Params`
//! with `Params::from_arrays` and the two functions call `rps3_reference::inverse_dynamics`
//! and `rps3_reference::forward_dynamics`; the C ABI does not depend on which.

use std::ffi::c_int;

use rps3_generated::batch::{forward_qdd_flat, inverse_forces_flat, BatchError, Parallel};
use rps3_generated::{design_flat, forward_flat, forward_kernel, inverse_flat, Flat};
use rps3_model::{
    check_finite, check_output, check_pose, EvalError, ForwardKernelOutput, ForwardOutput, HydraulicOutput,
    Hydraulics, InverseOutput, Reactions, N_FORWARD_OUT, STATE_NAMES,
};

use crate::status::{
    eval_status, RPS3_ERR_BAD_ARGUMENT, RPS3_ERR_INVALID_PARAMS, RPS3_ERR_NON_FINITE_INPUT,
    RPS3_ERR_NON_FINITE_OUTPUT,
};
use crate::types::rps3_params;

/// A parameter set in the form the engine takes: the flat layout and the workspace (limits
/// and det JA(home)), after `check::evaluable`.
pub(crate) type Prepared = Flat;

/// The engine's form of a C struct, or RPS3_ERR_INVALID_PARAMS when the cheap check refuses
/// it. The evaluation functions call this on every call (the batch once): a struct is plain
/// data that the caller may have edited since it was validated.
pub(crate) fn prepare(p: &rps3_params) -> Result<Prepared, c_int> {
    let (params, limits) = (p.to_array(), p.limits_array());
    let workspace = crate::check::evaluable(p, &params, &limits).ok_or(RPS3_ERR_INVALID_PARAMS)?;
    Ok(Flat::from_parts(params, workspace))
}

/// Inverse dynamics of rows of 9 state values into rows of 3 forces, through the 4-lane batch
/// kernel on the calling thread (bit for bit the single call's results). `Err((index,
/// status))` names the first failing row: the rows before it are written, it and the rows
/// after it are not.
pub(crate) fn inverse_batch(
    p: &Prepared,
    states: &[f64],
    forces: &mut [f64],
) -> Result<(), (usize, c_int)> {
    inverse_forces_flat(p, states, forces, Parallel::Never).map_err(row_error)
}

/// A batch error as (index of the failed row, status).
fn row_error(e: BatchError) -> (usize, c_int) {
    match e {
        BatchError::Row { index, error } => (index, eval_status(&error)),
        // The callers build all slices from the same row count, so no other error arises;
        // should one, nothing was evaluated.
        _ => (0, RPS3_ERR_BAD_ARGUMENT),
    }
}

/// Forward dynamics of rows of 6 state values (q, qd) and 3 forces into rows of 3
/// accelerations, through the 4-lane batch kernel on the calling thread (bit for bit the
/// single call's results); `Err((index, status))` as for [`inverse_batch`].
pub(crate) fn forward_batch(
    p: &Prepared,
    states: &[f64],
    forces: &[f64],
    qdd: &mut [f64],
) -> Result<(), (usize, c_int)> {
    forward_qdd_flat(p, states, forces, qdd, Parallel::Never).map_err(row_error)
}

/// Inverse dynamics of one state (`State::to_array` layout), with rps3_generated's errors.
pub(crate) fn inverse(p: &Prepared, s: &[f64; 9]) -> Result<InverseOutput, EvalError> {
    inverse_flat(p, s)
}

/// The joint reactions of one state (MODEL.md section 11) from rps3_generated's design kernel,
/// with its errors: those of [`inverse`] in the same order (the workspace among them), then a
/// non-finite reaction.
pub(crate) fn reactions(p: &Prepared, s: &[f64; 9]) -> Result<Reactions, EvalError> {
    design_flat(p, None, s).map(|d| d.reactions)
}

/// The hydraulic quantities (MODEL.md section 12) of forces `f` and leg rates `ld` under a
/// table that passed `check::hydraulics`: `Hydraulics::evaluate`, the one implementation,
/// after the inputs' check; RPS3_ERR_NON_FINITE_INPUT for a non-finite input,
/// RPS3_ERR_NON_FINITE_OUTPUT when a result overflows (the margins are NaN by definition
/// without a supply pressure, and not checked then).
pub(crate) fn hydraulic_quantities(
    h: &Hydraulics,
    f: &[f64; 3],
    ld: &[f64; 3],
) -> Result<HydraulicOutput, c_int> {
    if !f.iter().chain(ld).all(|v| v.is_finite()) {
        return Err(RPS3_ERR_NON_FINITE_INPUT);
    }
    let out = h.evaluate(f, ld);
    let margins_defined = h.supply_pressure.is_some();
    let finite = [out.pressure, out.side, out.flow, out.power]
        .iter()
        .flatten()
        .all(|v| v.is_finite())
        && (!margins_defined || out.margin.iter().all(|v| v.is_finite()));
    if finite {
        Ok(out)
    } else {
        Err(RPS3_ERR_NON_FINITE_OUTPUT)
    }
}

/// `M(q)` and `h(q, qd)` (MODEL.md section 7: F = M qdd + h) from the forward kernel at zero
/// force, with the checks of `rps3_generated::mass_and_bias` in its order (finite q and qd,
/// the workspace, finite M and h): that function takes a validated `Params`, this one the
/// flat form; the tests below compare the two on every state.
pub(crate) fn mass_and_bias(
    p: &Prepared,
    q: &[f64; 3],
    qd: &[f64; 3],
) -> Result<([[f64; 3]; 3], [f64; 3]), EvalError> {
    let mut o = [0.0; N_FORWARD_OUT];
    forward_kernel(p.params(), q, qd, &[0.0; 3], &mut o);
    let k = ForwardKernelOutput::from_array(&o);
    check_finite(q, &STATE_NAMES[..3])?;
    check_finite(qd, &STATE_NAMES[3..6])?;
    check_pose(p.workspace(), q, k.det_ja, &k.leg_len)?;
    check_output(k.out.mass_matrix.as_flattened(), &["M"; 9])?;
    check_output(&k.out.bias, &["h"; 3])?;
    Ok((k.out.mass_matrix, k.out.bias))
}

/// Forward dynamics at (q, qd) under `force`, with rps3_generated's errors.
pub(crate) fn forward(
    p: &Prepared,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, EvalError> {
    forward_flat(p, q, qd, force)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::{Params, State};

    /// The paper robot's singular pose at beta = gamma = 0 (see tests/c/harness.c).
    const Z_SINGULAR: f64 = 0.086 - 0.416 * 0.101868 / 1.729312;

    /// States inside and far outside the workspace, with NaN, infinities, a singular pose,
    /// coincident joints and overflowing velocities mixed in, and a scan in z through the
    /// singular pose down to z = 0.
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
        for k in 0..=600 {
            let z = 0.6 - k as f64 * 1e-3;
            v.push(State {
                q: [z, 0.0, 0.0],
                qd: [0.01, 0.0, 0.0],
                ..State::default()
            });
        }
        // Through the singular pose in steps of 1e-8 m: |det JA| < 1e-6 on both sides.
        for k in -100..=100 {
            v.push(State {
                q: [Z_SINGULAR + k as f64 * 1e-8, 0.0, 0.0],
                ..State::default()
            });
        }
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

    /// The paper robot, h2 (default limits), and the paper robot with coordinate ranges, a
    /// stricter ratio and its singular limit checks reachable (a tiny det_ja_ratio).
    fn robots() -> Vec<Params> {
        let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
        let paper = Params::paper();
        let mut ranged = paper.limits_array();
        ranged[2..8].copy_from_slice(&[0.45, 0.56, -0.04, 0.05, -1.0, 0.03]);
        ranged[11] = 0.5;
        let mut loose = paper.limits_array();
        loose[..2].copy_from_slice(&[0.01, 3.0]);
        loose[11] = 1e-300;
        let ranged = Params::from_arrays(&paper.to_array(), &ranged).unwrap();
        let loose = Params::from_arrays(&paper.to_array(), &loose).unwrap();
        vec![paper, h2, ranged, loose]
    }

    fn prepared(p: &Params) -> Prepared {
        prepare(&rps3_params::from_params(p)).expect("a valid set passes the check")
    }

    /// Debug text compares NaN payloads of errors as equal, which `==` would not.
    fn same<T: std::fmt::Debug>(a: &T, b: &T) -> bool {
        format!("{a:?}") == format!("{b:?}")
    }

    #[test]
    fn prepared_is_rps3_generated_flat() {
        for p in robots() {
            assert_eq!(prepared(&p), Flat::new(&p));
        }
    }

    #[test]
    fn inverse_is_rps3_generated_exactly() {
        let mut errors = std::collections::BTreeMap::new();
        for p in robots() {
            let flat = prepared(&p);
            for s in states() {
                let ours = inverse(&flat, &s.to_array());
                let theirs = rps3_generated::inverse_dynamics(&p, &s);
                assert!(same(&ours, &theirs), "{s:?}: {ours:?} vs {theirs:?}");
                if let Err(e) = ours {
                    *errors.entry(eval_status(&e)).or_insert(0) += 1;
                }
            }
        }
        use crate::status::*;
        for status in [
            RPS3_ERR_WORKSPACE,
            RPS3_ERR_NON_FINITE_INPUT,
            RPS3_ERR_NON_FINITE_OUTPUT,
            RPS3_ERR_SINGULAR_POSE,
        ] {
            assert!(
                errors.get(&status).copied().unwrap_or(0) > 0,
                "the states must reach status {status}: {errors:?}"
            );
        }
    }

    #[test]
    fn reactions_are_rps3_generated_exactly() {
        let mut errors = 0;
        for p in robots() {
            let flat = prepared(&p);
            for s in states().iter().step_by(3) {
                let ours = reactions(&flat, &s.to_array());
                let theirs = rps3_generated::design_outputs(&p, s).map(|d| d.reactions);
                assert!(same(&ours, &theirs), "{s:?}: {ours:?} vs {theirs:?}");
                // The verdict of the inverse dynamics, unless only a reaction overflows.
                let inv = inverse(&flat, &s.to_array()).map(drop);
                match (&ours, inv) {
                    (Err(a), Err(b)) => assert_eq!(eval_status(a), eval_status(&b), "{s:?}"),
                    (Ok(_), Ok(())) | (Err(EvalError::NonFiniteOutput { .. }), Ok(())) => {}
                    (a, b) => panic!("{s:?}: reactions {a:?}, inverse {b:?}"),
                }
                errors += ours.is_err() as usize;
            }
        }
        assert!(
            errors > 500,
            "the states must reach the error paths ({errors})"
        );
    }

    #[test]
    fn forward_is_rps3_generated_exactly() {
        let mut errors = 0;
        for p in robots() {
            let flat = prepared(&p);
            for (k, s) in states().into_iter().enumerate() {
                let mut force = [8600.0, 4700.0, 4700.0];
                if k % 50 == 7 {
                    force[k % 3] = f64::NAN;
                }
                let ours = forward(&flat, &s.q, &s.qd, &force);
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

    #[test]
    fn mass_and_bias_is_rps3_generated_exactly() {
        let mut errors = 0;
        for p in robots() {
            let flat = prepared(&p);
            for s in states() {
                let ours = mass_and_bias(&flat, &s.q, &s.qd);
                let theirs = rps3_generated::mass_and_bias(&p, &s.q, &s.qd);
                assert!(same(&ours, &theirs), "{s:?}: {ours:?} vs {theirs:?}");
                errors += ours.is_err() as usize;
                // And M, h are those of the forward dynamics' output.
                if let (Ok((m, h)), Ok(f)) = (&ours, forward(&flat, &s.q, &s.qd, &[8600.0, 4700.0, 4700.0])) {
                    assert_eq!((m, h), (&f.mass_matrix, &f.bias));
                }
            }
        }
        assert!(errors > 50, "the states must reach the error paths ({errors})");
    }

    /// And the reference solver agrees: the same verdict on every state (the same error
    /// variant, the workspace limit named identically), and inside the workspace the same
    /// numbers (the golden files check 1e-10 from C; this is the same property without the
    /// files).
    #[test]
    fn agrees_with_the_reference_solver() {
        let (mut accepted, mut refused) = (0, 0);
        for p in robots() {
            let flat = prepared(&p);
            for s in states().iter().step_by(2) {
                let ours = inverse(&flat, &s.to_array());
                let reference = rps3_reference::inverse_dynamics(&p, s);
                match (&ours, &reference) {
                    (Ok(ours), Ok(reference)) => {
                        accepted += 1;
                        for (a, b) in ours.to_array().iter().zip(reference.to_array()) {
                            assert!(
                                (a - b).abs() <= 1e-10 * b.abs().max(1e-3),
                                "{s:?}: {a} vs {b}"
                            );
                        }
                    }
                    (Err(EvalError::Workspace(a)), Err(EvalError::Workspace(b))) => {
                        refused += 1;
                        assert_eq!((a.limit, a.bound), (b.limit, b.bound), "{s:?}");
                    }
                    (Err(a), Err(b)) => {
                        refused += 1;
                        assert_eq!(eval_status(a), eval_status(b), "{s:?}: {a} vs {b}");
                    }
                    _ => panic!("{s:?}: C ABI {ours:?}, reference {reference:?}"),
                }
            }
        }
        assert!(
            accepted > 1000 && refused > 1000,
            "accepted {accepted}, refused {refused}"
        );
    }
}
