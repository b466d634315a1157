//! Walking toward a singular pose: every engine reports `Singular` once |det JA| drops below
//! `DET_JA_MIN`, and until then its forces still mean something: the reference and the
//! generated kernels (two independent derivations) agree, and forward dynamics inverts them.

use rps3_model::{EvalError, Params, State, DET_JA_MIN};
use rps3_reference::{Chain, Loads};

fn det_ja(p: &Params, z: f64) -> f64 {
    Chain::evaluate(p, &State { q: [z, 0.0, 0.0], ..State::default() }, Loads::All).det_ja
}

/// The paper robot's singular height below the workspace, by bisection (det JA changes sign
/// between z = 0.05 and 0.07 m).
fn singular_height(p: &Params) -> f64 {
    let (mut lo, mut hi) = (0.05, 0.07);
    assert!(det_ja(p, lo) < 0.0 && det_ja(p, hi) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if det_ja(p, mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[test]
fn error_arrives_before_the_forces_become_meaningless() {
    let p = Params::paper();
    let z_star = singular_height(&p);
    let (mut accepted, mut refused) = (0, 0);
    let mut largest_force = 0.0f64;
    for k in 1..=26 {
        let distance = 10f64.powf(-(k as f64) / 2.0); // 0.3 m down to 1e-13 m
        let s = State { q: [z_star + distance, 0.0, 0.0], qd: [0.01, 0.02, -0.02], qdd: [0.1, -0.1, 0.2] };
        let det = det_ja(&p, s.q[0]);
        let reference = rps3_reference::inverse_dynamics(&p, &s);
        let generated = rps3_generated::inverse_dynamics(&p, &s);
        let c = Chain::evaluate(&p, &s, Loads::All);
        if c.det_ja.abs() < DET_JA_MIN {
            refused += 1;
            assert!(matches!(reference, Err(EvalError::Singular { .. })), "d = {distance:e}: reference {reference:?}");
            assert!(matches!(generated, Err(EvalError::Singular { .. })), "d = {distance:e}: generated {generated:?}");
            continue;
        }
        accepted += 1;
        let (r, g) = (reference.unwrap(), generated.unwrap());
        let scale = r.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        largest_force = largest_force.max(scale);
        for i in 0..3 {
            let diff = (r.force[i] - g.force[i]).abs() / scale;
            assert!(diff <= 1e-8, "d = {distance:e}, det JA = {det:e}: F{} differs by {diff:e}", i + 1);
        }
        let back = rps3_reference::forward_dynamics(&p, &s.q, &s.qd, &r.force).unwrap();
        for i in 0..3 {
            assert!((back.qdd[i] - s.qdd[i]).abs() <= 1e-6, "d = {distance:e}: qdd[{i}] {} vs {}", back.qdd[i], s.qdd[i]);
        }
    }
    assert!(accepted >= 8 && refused >= 8, "accepted {accepted}, refused {refused}");
    // Right before the threshold the forces are already far beyond anything physical.
    assert!(largest_force > 1e8, "largest accepted force {largest_force:e} N");
}
