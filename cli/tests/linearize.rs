//! `rpsgen linearize`: JSON at a state, CSV of eigenvalues along a motion, errors.

mod common;
use common::*;

use rps3_model::{paper_state, Params};

fn matrix(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect()
}

#[test]
fn json_at_the_paper_state_matches_the_reference_and_section_13() {
    let s = paper_state(0.0);
    let text = s.to_array().map(|v| format!("{v:?}")).join(",");
    let (ok, out, err) = rpsgen(&["linearize", "--state", &text]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = Params::paper();
    let f = rps3_reference::inverse_dynamics(&p, &s).unwrap().force;
    let want = rps3_reference::linearize(&p, &s.q, &s.qd, &f).unwrap();
    let a = matrix(&j["A"]);
    let scale = want.a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for r in 0..6 {
        for c in 0..6 {
            assert!((a[r][c] - want.a[r][c]).abs() <= 1e-9 * scale, "A[{r}][{c}]");
        }
    }
    assert_eq!(matrix(&j["B"]).len(), 6);
    let jac = rps3_reference::inverse_jacobians(&p, &s).unwrap();
    assert!((matrix(&j["M"])[1][1] - jac.mass_matrix[1][1]).abs() < 1e-9 * 8357.2);
    assert!((matrix(&j["dF_dq"])[0][0] - jac.df_dq[0][0]).abs() <= 1e-9 * jac.df_dq[0][0].abs().max(1.0));
    assert_eq!(matrix(&j["dF_dqd"]).len(), 3);
    let ev = matrix(&j["eigenvalues"]);
    // MODEL.md section 13: +-2.17242414, +-1.99811470, +-0.2521127i, sorted by real part.
    let want_ev = [(2.17242414, 0.0), (1.99811470, 0.0), (0.0, 0.2521127), (0.0, -0.2521127), (-1.99811470, 0.0), (-2.17242414, 0.0)];
    for (g, w) in ev.iter().zip(want_ev) {
        assert!((g[0] - w.0).abs() < 2e-8 && (g[1] - w.1).abs() < 2e-8, "{ev:?}");
    }
    // Given forces: the holding forces of the static pose make the same A as no --force there.
    let (ok, a1, _) = rpsgen(&["linearize", "--state", "0.516,0,0,0,0,0"]);
    let f = rps3_reference::inverse_dynamics(&p, &rps3_model::State::nominal()).unwrap().force;
    let (ok2, a2, _) = rpsgen(&["linearize", "--state", "0.516,0,0,0,0,0", "--force", &f.map(|v| format!("{v:?}")).join(",")]);
    assert!(ok && ok2);
    let (m1, m2) = (matrix(&serde_json::from_str::<serde_json::Value>(&a1).unwrap()["A"]), matrix(&serde_json::from_str::<serde_json::Value>(&a2).unwrap()["A"]));
    for (r1, r2) in m1.iter().zip(&m2) {
        for (x, y) in r1.iter().zip(r2) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
}

#[test]
fn csv_along_the_paper_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("l.svg");
    let (ok, out, err) = rpsgen(&["linearize", "--paper", "--t-end", "2", "--dt", "0.1", "--plot", svg.to_str().unwrap()]);
    assert!(ok, "{err}");
    let mut lines = out.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,lambda_max,eig1_re,eig1_im,") && header.ends_with("eig6_re,eig6_im"), "{header}");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 21);
    for r in &rows {
        let res: Vec<f64> = (0..6).map(|k| r[2 + 2 * k]).collect();
        assert_eq!(r[1], res[0]);
        assert!(res.windows(2).all(|w| w[0] >= w[1]), "sorted by real part: {res:?}");
        assert!(r[1] > 1.5, "open-loop unstable everywhere on the paper trajectory: {}", r[1]);
    }
    roxmltree::Document::parse(&std::fs::read_to_string(&svg).unwrap()).unwrap();
}

#[test]
fn bad_input_gets_one_line() {
    let cases: [(&[&str], &str); 4] = [
        (&["linearize", "--state", "0.516,0"], "--state 0.516,0: 2 values, expected 6 or 9"),
        (&["linearize", "--state", "0.516,x,0,0,0,0"], "\"x\" is not a number"),
        (&["linearize", "--state", "0.06,0,0,0,0,0"], "is below limits.leg_length min 0.3 m"),
        (&["linearize"], "linearize needs --state"),
    ];
    for (args, want) in cases {
        let (ok, out, err) = rpsgen(args);
        assert!(!ok && out.is_empty() && err.lines().count() == 1 && err.contains(want), "{args:?}: {err}");
    }
}
