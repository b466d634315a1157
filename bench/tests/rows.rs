//! Every compiled C row computes the reference's numbers (1e-10 relative, see check.rs);
//! the benchmark runs the same check before timing. A row that was not compiled is reported
//! with its reason (the CasADi peers need `bash bench/peer/generate.sh`).

use rps3_bench::check::{cases, check_forward, check_inverse, CheckError, REL_TOL};

#[test]
fn check_detects_a_wrong_row() {
    let cases = cases().unwrap();
    let err = check_inverse("perturbed reference", &cases, |p, s| {
        let params = rps3_model::Params::from_array(p).unwrap();
        let mut out = rps3_reference::inverse_dynamics(&params, &rps3_model::State::from_array(s))
            .unwrap()
            .to_array();
        out[1] *= 1.0 + 10.0 * REL_TOL;
        out
    })
    .unwrap_err();
    match err {
        CheckError::Mismatch {
            output, rel_err, ..
        } => {
            assert_eq!(output, "F2");
            assert!(rel_err > REL_TOL && rel_err < 20.0 * REL_TOL, "{rel_err}");
        }
        other => panic!("expected a mismatch, got {other}"),
    }
}

#[test]
fn check_sets_cover_both_parameter_files() {
    let cases = cases().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["paper", "h2"]);
    assert_eq!(cases[0].states.len(), rps3_bench::inputs::N_STATES);
    assert_eq!(cases[1].states.len(), 40);
}

#[cfg(rps3_c_kernel)]
#[test]
fn generated_c_kernel_matches_reference() {
    use rps3_bench::c_rows::generated_c;
    let cases = cases().unwrap();
    let inv = check_inverse("generated C", &cases, |p, s| {
        let mut out = [0.0; 17];
        generated_c::inverse(p, s, &mut out);
        out
    })
    .unwrap();
    let fwd = check_forward("generated C", &cases, |p, q, qd, f| {
        let mut out = [0.0; 20];
        generated_c::forward(p, q, qd, f, &mut out);
        out
    })
    .unwrap();
    eprintln!("generated C: largest relative error inverse {inv:.1e}, forward {fwd:.1e}");
}

/// Both CasADi formulations (the chain as written, the structured one), each checked.
#[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
fn casadi_row_matches_reference(row: &str) {
    let (_, new_peer) = rps3_bench::c_rows::casadi::compiled()
        .into_iter()
        .find(|(name, _)| *name == row)
        .unwrap_or_else(|| panic!("{row} is not among the compiled CasADi rows"));
    let cases = cases().unwrap();
    let mut peer = new_peer().unwrap();
    let inv = check_inverse(row, &cases, |p, s| {
        let mut out = [0.0; 17];
        peer.inverse(p, s, &mut out);
        out
    })
    .unwrap();
    let fwd = check_forward(row, &cases, |p, q, qd, f| {
        let mut out = [0.0; 20];
        peer.forward(p, q, qd, f, &mut out);
        out
    })
    .unwrap();
    eprintln!("{row}: largest relative error inverse {inv:.1e}, forward {fwd:.1e}");
}

#[cfg(rps3_casadi_peer)]
#[test]
fn casadi_peer_matches_reference() {
    casadi_row_matches_reference("casadi_c");
}

#[cfg(rps3_casadi_structured)]
#[test]
fn casadi_structured_peer_matches_reference() {
    casadi_row_matches_reference("casadi_structured_c");
}

#[test]
fn missing_rows_say_why() {
    use rps3_bench::c_rows::{CASADI_MISSING, CASADI_STRUCTURED_MISSING, GENERATED_C_MISSING};
    for (row, missing, compiled) in [
        ("generated C", GENERATED_C_MISSING, cfg!(rps3_c_kernel)),
        ("CasADi", CASADI_MISSING, cfg!(rps3_casadi_peer)),
        (
            "CasADi structured",
            CASADI_STRUCTURED_MISSING,
            cfg!(rps3_casadi_structured),
        ),
    ] {
        match missing {
            Some(why) => {
                assert!(!compiled, "{row}: compiled but reported missing");
                assert!(
                    why.contains("does not exist") && why.contains("run `"),
                    "{row}: {why}"
                );
                eprintln!("{row} row not built: {why}");
            }
            None => assert!(compiled, "{row}: neither compiled nor reported missing"),
        }
    }
}

#[test]
fn compiled_casadi_rows_are_those_not_missing() {
    let not_missing: Vec<&str> = rps3_bench::c_rows::CASADI_ROWS
        .iter()
        .filter(|(_, missing)| missing.is_none())
        .map(|(name, _)| *name)
        .collect();
    #[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
    let compiled: Vec<&str> = rps3_bench::c_rows::casadi::compiled()
        .iter()
        .map(|(name, _)| *name)
        .collect();
    #[cfg(not(any(rps3_casadi_peer, rps3_casadi_structured)))]
    let compiled: Vec<&str> = Vec::new();
    assert_eq!(compiled, not_missing);
}
