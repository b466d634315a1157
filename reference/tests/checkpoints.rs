//! MODEL.md section 9 checkpoints and the h2 fixtures (tests/fixtures), to 1e-9 relative.

use rps3_model::{Params, State};
use rps3_reference::{inverse_dynamics, mass_and_bias};

const TOL: f64 = 1e-9;

fn close(got: f64, want: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1.0);
    assert!(err <= TOL, "{what}: got {got:?}, want {want:?} (relative error {err:e} > {TOL:e})");
}

#[test]
fn model_checkpoints() {
    let p = Params::paper();
    rps3_model::testing::assert_checkpoints(
        "reference",
        |s| inverse_dynamics(&p, s).unwrap(),
        |s| mass_and_bias(&p, &s.q, &s.qd).unwrap().0,
    );
}

fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn h2_fixture_states() {
    let p = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/h2.toml")).unwrap();
    let (sh, states) = read_csv(include_str!("../../tests/fixtures/h2_states.csv"));
    let (eh, expected) = read_csv(include_str!("../../tests/fixtures/h2_expected.csv"));
    assert_eq!(sh[1..], rps3_model::STATE_NAMES.map(String::from));
    assert_eq!(eh, ["t", "F1", "F2", "F3", "L1", "L2", "L3", "x", "y"]);
    assert_eq!(states.len(), 40);
    for (row, want) in states.iter().zip(&expected) {
        let s = State::from_array(row[1..].try_into().unwrap());
        let out = inverse_dynamics(&p, &s).unwrap();
        let got = [out.force[0], out.force[1], out.force[2], out.leg_len[0], out.leg_len[1], out.leg_len[2], out.x, out.y];
        for (k, (g, w)) in got.iter().zip(&want[1..]).enumerate() {
            close(*g, *w, &format!("h2 state {}: {}", row[0], eh[k + 1]));
        }
    }
}

/// det JA(home) comes from rps3-model's position-level kinematics (validation needs it);
/// the reference's own chain must give the same value, on both robots.
#[test]
fn home_determinant_matches_the_chain() {
    let h2 = rps3_model::Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    for p in [rps3_model::Params::paper(), h2] {
        let ws = p.workspace();
        let home = rps3_model::State { q: ws.limits.home, ..Default::default() };
        let c = rps3_reference::Chain::evaluate(&p, &home, rps3_reference::Loads::All);
        assert!((c.det_ja - ws.det_ja_home).abs() <= 1e-12 * c.det_ja.abs(), "{} vs {}", c.det_ja, ws.det_ja_home);
        let kin = rps3_model::home_pose(&p.to_array(), &home.q);
        for i in 0..3 {
            assert!((kin.leg_len[i] - c.leg_len[i]).abs() <= 1e-14, "leg {i}");
        }
    }
}

/// The checkpoint check has teeth: an engine off by 2e-9 of one force fails it.
#[test]
fn checkpoints_catch_a_small_error() {
    let p = Params::paper();
    let off = std::panic::catch_unwind(|| {
        rps3_model::testing::assert_checkpoints(
            "reference, F2 scaled by 1 + 2e-9",
            |s| {
                let mut o = inverse_dynamics(&p, s).unwrap();
                o.force[1] *= 1.0 + 2e-9;
                o
            },
            |s| mass_and_bias(&p, &s.q, &s.qd).unwrap().0,
        )
    });
    assert!(off.is_err());
}

/// MODEL.md section 11: the F of the 12x12 solve equals section 6's, and the reactions hold
/// the section's checkpoints (printed to 9 significant digits).
#[test]
fn joint_reaction_checkpoints() {
    let p = Params::paper();
    let c = rps3_model::testing::checkpoints();
    for cp in &c.reactions {
        let s = rps3_model::paper_state(cp.t);
        let chain = rps3_reference::Chain::evaluate(&p, &s, rps3_reference::Loads::All);
        let (r, f) = rps3_reference::reactions::solve(&p, &chain).unwrap();
        for i in 0..3 {
            close(f[i], chain.force[i], &format!("F{} of the solve at t = {}", i + 1, cp.t));
        }
        let leg = cp.leg - 1;
        let scale = cp.f_s.iter().chain(&cp.f_r).fold(0.0f64, |m, v| m.max(v.abs()));
        for (what, got, want) in [("f_S", r.f_s[leg], cp.f_s), ("f_R", r.f_r[leg], cp.f_r), ("n_R", r.n_r[leg], cp.n_r)] {
            for k in 0..3 {
                let err = (got[k] - want[k]).abs() / scale;
                assert!(err <= 1e-8, "t = {}, leg {}: {what}[{k}] = {} vs {} (relative {err:e})", cp.t, cp.leg, got[k], want[k]);
            }
        }
        // The frictionless revolute joint transmits no moment about its axis.
        let u = rps3_reference::reactions::REVOLUTE_AXES[leg];
        let nu: f64 = (0..3).map(|k| r.n_r[leg][k] * u[k]).sum();
        assert!(nu.abs() <= 1e-9 * scale, "n_R . u = {nu}");
    }
    assert!(c.reactions.len() >= 5);
}

/// MODEL.md section 13: at the paper state t = 0 with u = F(t = 0), the eigenvalues of A are
/// +-1.99811470, +-2.17242414 and +-0.2521127i (1/s): the robot is open-loop unstable.
#[test]
fn linearization_eigenvalues_at_the_paper_checkpoint() {
    let p = Params::paper();
    let s = rps3_model::paper_state(0.0);
    let f = inverse_dynamics(&p, &s).unwrap().force;
    let lin = rps3_reference::linearize(&p, &s.q, &s.qd, &f).unwrap();
    let a = nalgebra::Matrix6::from_fn(|r, c| lin.a[r][c]);
    let mut ev: Vec<(f64, f64)> = a.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
    ev.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    let want = [(-2.17242414, 0.0), (-1.99811470, 0.0), (0.0, -0.2521127), (0.0, 0.2521127), (1.99811470, 0.0), (2.17242414, 0.0)];
    for (g, w) in ev.iter().zip(want) {
        assert!((g.0 - w.0).abs() < 2e-8 && (g.1 - w.1).abs() < 2e-8, "eigenvalues {ev:?}");
    }
    // B = [0; M^-1]: M B_lower = I.
    let (m, _) = mass_and_bias(&p, &s.q, &s.qd).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            let mb: f64 = (0..3).map(|k| m[i][k] * lin.b[3 + k][j]).sum();
            assert!((mb - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "M B[{i}][{j}] = {mb}");
        }
    }
}
