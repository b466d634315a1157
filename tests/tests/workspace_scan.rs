//! The workspace of MODEL.md section 14, scanned: down through the paper robot's singular
//! pose (z = 0.0615 m) to z = 0, and across tilts. Every state beyond a limit is refused by
//! both engines with that limit named; every state inside is accepted, and the engines agree.
//! The expected verdict is computed here from the reference chain's leg lengths and det JA,
//! not by `rps3_model::Workspace::check`.

use rps3_model::{EvalError, Format, Limit, Params, State, PAPER_TOML};
use rps3_reference::{Chain, Loads};

fn chain(p: &Params, q: [f64; 3]) -> Chain {
    Chain::evaluate(p, &State { q, ..State::default() }, Loads::All)
}

/// The paper robot's singular height below the workspace, by bisection (det JA changes sign
/// between z = 0.05 and 0.07 m).
fn singular_height(p: &Params) -> f64 {
    let det = |z: f64| chain(p, [z, 0.0, 0.0]).det_ja;
    let (mut lo, mut hi) = (0.05, 0.07);
    assert!(det(lo) < 0.0 && det(hi) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if det(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// What must happen to `s`: `None` inside, else the limit it violates first (coordinate
/// ranges are not set in these robots, so legs come first, then the ratio).
fn expected(p: &Params, s: &State) -> Option<Limit> {
    let l = p.limits();
    let c = chain(p, s.q);
    let home = chain(p, l.home);
    for i in 0..3 {
        if !(c.leg_len[i] >= l.leg_length[0] && c.leg_len[i] <= l.leg_length[1]) {
            return Some(Limit::LegLength { leg: i + 1 });
        }
    }
    (c.det_ja / home.det_ja < l.det_ja_ratio).then_some(Limit::DetJaRatio)
}

/// Scans `states`: both engines give the expected verdict, the same error, and agree to
/// 1e-9 relative when they accept. Returns (accepted, refused, largest accepted force).
fn scan(p: &Params, states: impl Iterator<Item = State>) -> (usize, usize, f64) {
    let (mut accepted, mut refused, mut largest) = (0, 0, 0.0f64);
    for s in states {
        let want = expected(p, &s);
        let reference = rps3_reference::inverse_dynamics(p, &s);
        let generated = rps3_generated::inverse_dynamics(p, &s);
        let forward = rps3_generated::forward_dynamics(p, &s.q, &s.qd, &[8e3, 4e3, 4e3]);
        match want {
            Some(limit) => {
                refused += 1;
                let Err(EvalError::Workspace(w)) = reference else { panic!("{:?}: reference {reference:?}", s.q) };
                assert_eq!(w.limit, limit, "{:?}: {w}", s.q);
                // The same limit and bound; the values differ in the last bits (two derivations).
                let Err(EvalError::Workspace(g)) = generated else { panic!("{:?}: generated {generated:?}", s.q) };
                assert_eq!((g.limit, g.bound, g.bound_value), (w.limit, w.bound, w.bound_value), "{:?}", s.q);
                assert!((g.value - w.value).abs() <= 1e-9 * w.value.abs().max(1e-3), "{:?}: {g} vs {w}", s.q);
                assert!(matches!(forward, Err(EvalError::Workspace(f)) if f.limit == limit), "{:?}: {forward:?}", s.q);
                let key = if matches!(limit, Limit::DetJaRatio) { "limits.det_ja_ratio" } else { "limits.leg_length" };
                assert!(w.to_string().contains(key), "{w}");
            }
            None => {
                accepted += 1;
                let (r, g) = (reference.unwrap(), generated.unwrap());
                let scale = r.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
                largest = largest.max(scale);
                for i in 0..3 {
                    let diff = (r.force[i] - g.force[i]).abs() / scale;
                    assert!(diff <= 1e-9, "{:?}: F{} differs by {diff:e}", s.q, i + 1);
                }
                assert!(forward.is_ok(), "{:?}: {forward:?}", s.q);
            }
        }
    }
    (accepted, refused, largest)
}

fn moving(q: [f64; 3]) -> State {
    State { q, qd: [0.01, 0.02, -0.02], qdd: [0.1, -0.1, 0.2] }
}

#[test]
fn paper_robot_scan_down_through_the_singularity_to_zero() {
    let p = Params::paper();
    let z_star = singular_height(&p);
    // z from 0.62 m down to 0 in steps of 0.1 mm, then 2001 states within 1e-6 m of z*.
    let coarse = (0..=6_200).map(|k| moving([0.62 - 1e-4 * k as f64, 0.0, 0.0]));
    let fine = (0..=2_000).map(|k| moving([z_star - 1e-6 + 1e-9 * k as f64, 0.0, 0.0]));
    let (accepted, refused, _) = scan(&p, coarse.chain(fine));
    println!("z scan: {accepted} accepted, {refused} refused");
    // Leg 1 passes 0.30 m near z = 0.38 m and 0.60 m near z = 0.68 m (MODEL.md section 14's
    // range holds the paper trajectory's 0.368 to 0.507 m).
    assert!(accepted > 1_000 && refused > 5_000, "accepted {accepted}, refused {refused}");
    // Tilts past the legs' range, both ways.
    let tilts = (0..=800).flat_map(|k| {
        let a = -0.4 + 1e-3 * k as f64;
        [moving([0.516, a, 0.0]), moving([0.516, 0.0, a])]
    });
    let (accepted, refused, _) = scan(&p, tilts);
    println!("tilt scan: {accepted} accepted, {refused} refused");
    assert!(accepted > 50 && refused > 50, "accepted {accepted}, refused {refused}");
}

/// With a leg range wide enough to reach the singular pose, the determinant ratio is what
/// refuses it: before the forces grow beyond about 20x those of the home pose, and on the
/// other assembly branch beyond it.
#[test]
fn det_ja_ratio_refuses_the_singular_pose_and_the_other_branch() {
    let wide = PAPER_TOML.replacen("leg_length = [0.30, 0.60]", "leg_length = [0.01, 2.0]", 1);
    let p = Params::parse(&wide, Format::Toml, "wide.toml").unwrap();
    let z_star = singular_height(&p);
    let walk = (1..=26).map(|k| moving([z_star + 10f64.powf(-(k as f64) / 2.0), 0.0, 0.0]));
    let below = (1..=26).map(|k| moving([z_star - 10f64.powf(-(k as f64) / 2.0) * 0.05, 0.0, 0.0]));
    let (accepted, refused, largest) = scan(&p, walk.chain(below));
    assert!(accepted >= 2 && refused >= 30, "accepted {accepted}, refused {refused}");
    let home = rps3_reference::inverse_dynamics(&p, &State { q: p.limits().home, ..State::default() }).unwrap();
    let home_force = home.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    println!("ratio walk: {accepted} accepted, {refused} refused, largest accepted force {largest:.1} N, home {home_force:.1} N");
    // Forces grow like 1/det JA: a ratio of 0.05 bounds them near 20x (the bias terms differ).
    assert!(largest < 40.0 * home_force, "largest accepted force {largest:e} N, home {home_force:e} N");
}
