//! The workspace of MODEL.md section 14 through the C entry points, against the reference
//! solver: a scan in z from 0.6 m down to 0 (steps of 1 mm) and through the singular pose
//! (z = 0.0615 m for the paper robot, +-3 mm in steps of 0.01 mm), at three tilts, for the
//! paper robot, the paper robot with wide leg limits (so that det JA / det JA(home) is what
//! refuses near the singular pose and on the other assembly branch below it), with coordinate
//! ranges, and h2 with the default limits.
//!
//! Every state the reference refuses for the workspace gets RPS3_ERR_WORKSPACE from every
//! evaluation function, and the explain functions name the same limit and side; every state
//! the reference accepts is accepted, with all 17 outputs within 1e-10 (relative) of the
//! reference's. The batch stops at the first refused state. The tests/c harness runs the same
//! scan from C against a verdict it computes itself.

use std::ffi::{c_char, CStr};

use rps3::*;
use rps3_model::{Bound, EvalError, InverseOutput, Limit, Params, State, WorkspaceError};

const Z_SINGULAR: f64 = 0.086 - 0.416 * 0.101868 / 1.729312;
const TILTS: [[f64; 2]; 3] = [[0.0, 0.0], [0.02, -0.03], [-0.03, 0.03]];
/// For the coordinate ranges: one tilt beyond the beta range, one beyond the gamma range.
const RANGE_TILTS: [[f64; 2]; 3] = [[0.0, 0.0], [-0.03, 0.0], [0.0, 0.03]];

fn scan_states(beta: f64, gamma: f64) -> Vec<[f64; 9]> {
    let coarse = (0..=600).map(|k| 0.6 - 1e-3 * k as f64);
    let fine = (0..=600).map(|k| Z_SINGULAR + 3e-3 - 1e-5 * k as f64);
    coarse
        .chain(fine)
        .map(|z| [z, beta, gamma, 0.01, 0.02, -0.01, 0.1, -0.05, 0.02])
        .collect()
}

#[derive(Default, Debug)]
struct Stats {
    states: usize,
    accepted: usize,
    refused: usize,
    near_bound: usize,
    by_limit: std::collections::BTreeMap<&'static str, usize>,
    max_rel_err: f64,
}

fn explain_inverse(p: &rps3_params, s: &[f64; 9]) -> (i32, String) {
    let mut buf = [0 as c_char; 256];
    let status = unsafe {
        rps3_inverse_dynamics_explain(
            p,
            s.as_ptr(),
            s[3..].as_ptr(),
            s[6..].as_ptr(),
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    (
        status,
        unsafe { CStr::from_ptr(buf.as_ptr()) }
            .to_str()
            .unwrap()
            .to_string(),
    )
}

fn explain_forward(p: &rps3_params, s: &[f64; 9], f: &[f64; 3]) -> (i32, String) {
    let mut buf = [0 as c_char; 256];
    let status = unsafe {
        rps3_forward_dynamics_explain(
            p,
            s.as_ptr(),
            s[3..].as_ptr(),
            f.as_ptr(),
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    (
        status,
        unsafe { CStr::from_ptr(buf.as_ptr()) }
            .to_str()
            .unwrap()
            .to_string(),
    )
}

/// Whether the reference's refusal is within 1e-9 (relative) of its bound, where two
/// engines may round to different sides.
fn near_bound(e: &WorkspaceError) -> bool {
    near(e.value, e.bound_value)
}

fn near(v: f64, bound: f64) -> bool {
    bound.is_finite() && (v - bound).abs() <= 1e-9 * bound.abs().max(1e-3)
}

/// Whether any value the check compares is within 1e-9 of its bound at an accepted state.
fn accepted_near_bound(params: &Params, q: &[f64], r: &InverseOutput) -> bool {
    let ws = params.workspace();
    let l = &ws.limits;
    let mut any = near(r.det_ja / ws.det_ja_home, l.det_ja_ratio);
    for (k, range) in [l.z, l.beta, l.gamma].iter().enumerate() {
        any |= near(q[k], range[0]) || near(q[k], range[1]);
    }
    for len in r.leg_len {
        any |= near(len, l.leg_length[0]) || near(len, l.leg_length[1]);
    }
    any
}

/// What the message must contain for a refusal: the key, the side and, for a leg, which.
fn expected_parts(e: &WorkspaceError) -> Vec<String> {
    let side = match e.bound {
        Bound::Min => " is below ",
        Bound::Max => " is above ",
    };
    let mut parts = vec![format!(" {} ", e.key()), side.to_string()];
    if let Limit::LegLength { leg } = e.limit {
        parts.push(format!("leg {leg} length "));
    }
    parts
}

fn scan(p: &rps3_params, tilts: &[[f64; 2]; 3], stats: &mut Stats) {
    let params = Params::from_arrays(&p.to_array(), &p.limits_array()).expect("a valid robot");
    for &[beta, gamma] in tilts {
        let states = scan_states(beta, gamma);
        let mut single = vec![f64::NAN; 3 * states.len()];
        let mut first_refused = None;
        // Whether the first refusal is within 1e-9 of a bound (the C ABI may then stop later).
        let mut first_refused_near = false;
        for (i, s) in states.iter().enumerate() {
            stats.states += 1;
            let reference = rps3_reference::inverse_dynamics(&params, &State::from_array(s));
            let mut out = rps3_output::default();
            let full = unsafe {
                rps3_inverse_dynamics_full(
                    p,
                    s.as_ptr(),
                    s[3..].as_ptr(),
                    s[6..].as_ptr(),
                    &mut out,
                )
            };
            let mut f = [f64::NAN; 3];
            let inv = unsafe {
                rps3_inverse_dynamics(
                    p,
                    s.as_ptr(),
                    s[3..].as_ptr(),
                    s[6..].as_ptr(),
                    f.as_mut_ptr(),
                )
            };
            single[3 * i..3 * i + 3].copy_from_slice(&f);
            let force = [8600.0, 4700.0, 4700.0];
            let mut qdd = [f64::NAN; 3];
            let fwd = unsafe {
                rps3_forward_dynamics(
                    p,
                    s.as_ptr(),
                    s[3..].as_ptr(),
                    force.as_ptr(),
                    qdd.as_mut_ptr(),
                )
            };
            let (inv_x, msg) = explain_inverse(p, s);
            let (fwd_x, fmsg) = explain_forward(p, s, &force);
            assert_eq!(
                [inv, inv_x, fwd_x],
                [full, full, fwd],
                "z = {}: statuses",
                s[0]
            );
            match reference {
                Ok(r) if full != RPS3_OK && accepted_near_bound(&params, s, &r) => {
                    stats.near_bound += 1;
                    first_refused.get_or_insert(i);
                }
                Ok(r) => {
                    stats.accepted += 1;
                    assert_eq!(
                        (full, fwd),
                        (RPS3_OK, RPS3_OK),
                        "z = {} beta {beta} gamma {gamma}: {msg:?}",
                        s[0]
                    );
                    assert!(msg.is_empty() && fmsg.is_empty());
                    let ours = InverseOutput {
                        force: out.force,
                        leg_len: out.leg_len,
                        leg_rate: out.leg_rate,
                        leg_acc: out.leg_acc,
                        x: out.x,
                        y: out.y,
                        xd: out.xd,
                        yd: out.yd,
                        det_ja: out.det_ja,
                    }
                    .to_array();
                    let theirs = r.to_array();
                    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
                        let e = (a - b).abs() / b.abs().max(1e-3);
                        stats.max_rel_err = stats.max_rel_err.max(e);
                        assert!(
                            e <= 1e-10,
                            "z = {}: output {k}: C ABI {a}, reference {b}",
                            s[0]
                        );
                    }
                    assert_eq!(f, out.force);
                }
                Err(EvalError::Workspace(e)) => {
                    if first_refused.is_none() {
                        first_refused = Some(i);
                        first_refused_near = near_bound(&e);
                    }
                    if near_bound(&e) {
                        stats.near_bound += 1;
                        continue;
                    }
                    stats.refused += 1;
                    *stats.by_limit.entry(e.key()).or_insert(0) += 1;
                    assert_eq!(
                        (full, fwd),
                        (RPS3_ERR_WORKSPACE, RPS3_ERR_WORKSPACE),
                        "z = {}: {e}",
                        s[0]
                    );
                    assert!(
                        f.iter().all(|v| v.is_nan()) && qdd.iter().all(|v| v.is_nan()),
                        "outputs written"
                    );
                    for part in expected_parts(&e) {
                        assert!(
                            msg.contains(&part) && fmsg.contains(&part),
                            "z = {}: reference {e:?}; {msg:?}, {fmsg:?}",
                            s[0]
                        );
                    }
                }
                Err(other) => panic!(
                    "z = {}: the reference refuses with {other}, not for the workspace",
                    s[0]
                ),
            }
        }
        // The batch stops at the first refused state.
        let n = states.len();
        let mut forces = vec![f64::NAN; 3 * n];
        let mut first_failed = usize::MAX;
        let status = unsafe {
            rps3_inverse_dynamics_batch(
                p,
                n,
                states.as_flattened().as_ptr(),
                forces.as_mut_ptr(),
                &mut first_failed,
            )
        };
        match first_refused {
            Some(i) if first_refused_near => {
                assert!(
                    first_failed >= i && (status == RPS3_OK) == (first_failed == n),
                    "batch"
                );
            }
            Some(i) => {
                assert_eq!((status, first_failed), (RPS3_ERR_WORKSPACE, i), "batch");
            }
            None => assert_eq!((status, first_failed), (RPS3_OK, n)),
        }
        let done = first_failed.min(n);
        assert_eq!(
            forces[..3 * done],
            single[..3 * done],
            "batch rows vs single calls"
        );
        assert!(
            forces[3 * done..].iter().all(|v| v.is_nan()),
            "batch rows from the failed one written"
        );
    }
}

#[test]
fn scan_through_the_singular_pose_to_z_zero_agrees_with_the_reference() {
    let mut paper = rps3_params::default();
    assert_eq!(unsafe { rps3_params_paper(&mut paper) }, RPS3_OK);
    let mut wide = paper;
    wide.limits.leg_length = [0.01, 3.0];
    let mut ranged = paper;
    ranged.limits.z = [0.45, 0.58];
    ranged.limits.beta[0] = -0.025;
    ranged.limits.gamma[1] = 0.025;
    let h2 = rps3_params::from_params(
        &Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap(),
    );
    let mut all = Stats::default();
    for (name, p) in [
        ("paper", &paper),
        ("legs 0.01 to 3 m", &wide),
        ("coordinate ranges", &ranged),
        ("h2", &h2),
    ] {
        let mut stats = Stats::default();
        scan(
            p,
            if name == "coordinate ranges" {
                &RANGE_TILTS
            } else {
                &TILTS
            },
            &mut stats,
        );
        println!("{name}: {stats:?}");
        all.states += stats.states;
        all.accepted += stats.accepted;
        all.refused += stats.refused;
        all.near_bound += stats.near_bound;
        all.max_rel_err = all.max_rel_err.max(stats.max_rel_err);
        for (k, v) in stats.by_limit {
            *all.by_limit.entry(k).or_insert(0) += v;
        }
    }
    println!("all: {all:?}");
    assert!(all.accepted > 3000 && all.refused > 8000, "{all:?}");
    for key in [
        "limits.leg_length",
        "limits.det_ja_ratio",
        "limits.z",
        "limits.beta",
        "limits.gamma",
    ] {
        assert!(
            all.by_limit.get(key).copied().unwrap_or(0) > 100,
            "{key} reached rarely: {all:?}"
        );
    }
    assert!(all.near_bound < 20, "{all:?}");
}
