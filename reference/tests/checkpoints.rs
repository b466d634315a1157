//! MODEL.md section 9 checkpoints and the h2 fixtures (tests/fixtures), to 1e-9 relative.

use std::f64::consts::FRAC_PI_2;

use rps3_model::{paper_state, Params, State};
use rps3_reference::{inverse_dynamics, mass_and_bias};

const TOL: f64 = 1e-9;

fn close(got: f64, want: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1.0);
    assert!(err <= TOL, "{what}: got {got:?}, want {want:?} (relative error {err:e} > {TOL:e})");
}

#[test]
fn paper_forces_at_three_times() {
    let p = Params::paper();
    let cases = [
        (0.0, [8603.855443215, 4696.157586098, 4696.157586098]),
        (FRAC_PI_2, [8498.678683949, 2470.346309658, 7152.317121138]),
        (2.0, [8473.619479031, 2291.498561751, 7397.340424732]),
    ];
    for (t, want) in cases {
        let out = inverse_dynamics(&p, &paper_state(t)).unwrap();
        for i in 0..3 {
            close(out.force[i], want[i], &format!("F{} at t = {t}", i + 1));
        }
    }
}

#[test]
fn paper_kinematics_at_zero() {
    let out = inverse_dynamics(&Params::paper(), &paper_state(0.0)).unwrap();
    // MODEL.md prints these to 8 digits.
    for (got, want) in out.leg_len.iter().zip([0.36869987, 0.49172594, 0.49172594]) {
        assert!((got - want).abs() < 5e-9, "leg length {got} vs {want}");
    }
    assert!(out.x.abs() < 1e-15, "x = {}", out.x);
    assert!((out.y - 0.07724583).abs() < 5e-9, "y = {}", out.y);
}

#[test]
fn static_nominal_pose() {
    let out = inverse_dynamics(&Params::paper(), &State::nominal()).unwrap();
    for (i, want) in [8525.551092122, 4777.652493743, 4777.652493743].into_iter().enumerate() {
        close(out.force[i], want, &format!("static F{}", i + 1));
    }
}

#[test]
fn mass_matrix_at_zero() {
    let s = paper_state(0.0);
    let (m, _) = mass_and_bias(&Params::paper(), &s.q, &s.qd).unwrap();
    let want = [
        [874.358083712, 0.0, -880.717133258],
        [480.047706725, 8357.200523449, 440.165063124],
        [480.047706725, -8357.200523449, 440.165063124],
    ];
    for i in 0..3 {
        for j in 0..3 {
            // Zero entries: absolute tolerance scaled by the matrix.
            let err = (m[i][j] - want[i][j]).abs() / want[i][j].abs().max(8357.0);
            assert!(err <= TOL, "M[{i}][{j}] = {} vs {}", m[i][j], want[i][j]);
        }
    }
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
