//! The generated Rust kernels against the reference solver (differential tests) and the
//! MODEL.md section 9 checkpoints.

mod common;

use common::*;
use rps3_model::{paper_state, EvalError, Params, State};

const REL: f64 = 1e-10;

#[test]
fn inverse_agrees_with_reference_on_10000_random_states_and_params() {
    let mut r = Rng::new(1);
    let paper = Params::paper();
    let mut params = vec![paper.clone()];
    for _ in 0..19 {
        params.push(random_params(&mut r));
    }
    for case in 0..10_000 {
        let p = &params[case % params.len()];
        let s = random_state(&mut r, p);
        let want = rps3_reference::inverse_dynamics(p, &s).unwrap().to_array();
        let got = rps3_generated::inverse_dynamics(p, &s).unwrap().to_array();
        assert_inverse_close(&got, &want, REL, &format!("case {case}"));
    }
}

#[test]
fn forward_and_mass_matrix_agree_with_reference() {
    let mut r = Rng::new(2);
    for case in 0..2_000 {
        let p = if case % 2 == 0 {
            Params::paper()
        } else {
            random_params(&mut r)
        };
        let s = random_state(&mut r, &p);
        let force = [
            r.uniform(5e3, 12e3),
            r.uniform(1e3, 9e3),
            r.uniform(1e3, 9e3),
        ];
        let want = rps3_reference::forward_dynamics(&p, &s.q, &s.qd, &force).unwrap();
        let got = rps3_generated::forward_dynamics(&p, &s.q, &s.qd, &force).unwrap();
        let m_scale = want
            .mass_matrix
            .iter()
            .flatten()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        for i in 0..3 {
            for j in 0..3 {
                assert_close(
                    got.mass_matrix[i][j],
                    want.mass_matrix[i][j],
                    REL,
                    m_scale,
                    &format!("case {case}: M{}{}", i + 1, j + 1),
                );
            }
        }
        let h_scale = want.bias.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let a_scale = want.qdd.iter().map(|v| v.abs()).fold(1e-3, f64::max);
        for i in 0..3 {
            assert_close(
                got.bias[i],
                want.bias[i],
                REL,
                h_scale,
                &format!("case {case}: h{}", i + 1),
            );
            // qdd = M^-1 (F - h) amplifies the rounding of F - h by cond(M).
            assert_close(
                got.qdd[i],
                want.qdd[i],
                1e-8,
                a_scale,
                &format!("case {case}: qdd{}", i + 1),
            );
        }
        let (m, h) = rps3_generated::mass_and_bias(&p, &s.q, &s.qd).unwrap();
        assert_eq!(
            (m, h),
            (got.mass_matrix, got.bias),
            "case {case}: mass_and_bias is the forward kernel's M, h"
        );
    }
}

#[test]
fn forward_of_inverse_recovers_qdd() {
    let mut r = Rng::new(3);
    for case in 0..2_000 {
        let p = if case % 2 == 0 {
            Params::paper()
        } else {
            random_params(&mut r)
        };
        let s = random_state(&mut r, &p);
        let f = rps3_generated::inverse_dynamics(&p, &s).unwrap().force;
        let back = rps3_generated::forward_dynamics(&p, &s.q, &s.qd, &f).unwrap();
        let scale = s.qdd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for i in 0..3 {
            assert_close(
                back.qdd[i],
                s.qdd[i],
                1e-9,
                scale,
                &format!("case {case}: qdd{}", i + 1),
            );
        }
    }
}

#[test]
fn model_checkpoints() {
    let p = Params::paper();
    rps3_model::testing::assert_checkpoints(
        "generated Rust",
        |s| rps3_generated::inverse_dynamics(&p, s).unwrap(),
        |s| rps3_generated::mass_and_bias(&p, &s.q, &s.qd).unwrap().0,
    );
}

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn h2_fixtures() {
    let root = workspace_root().join("tests/fixtures");
    let p = Params::load(root.join("h2.toml")).unwrap();
    let (sh, states) = read_csv(&root.join("h2_states.csv"));
    let (eh, expected) = read_csv(&root.join("h2_expected.csv"));
    assert_eq!(sh[1..10], rps3_model::STATE_NAMES.map(String::from));
    assert_eq!(eh, ["t", "F1", "F2", "F3", "L1", "L2", "L3", "x", "y"]);
    assert_eq!(states.len(), expected.len());
    assert!(states.len() >= 40);
    for (row, e) in states.iter().zip(&expected) {
        let s = State::from_array(&row[1..10].try_into().unwrap());
        let out = rps3_generated::inverse_dynamics(&p, &s).unwrap();
        let got = [
            out.force[0],
            out.force[1],
            out.force[2],
            out.leg_len[0],
            out.leg_len[1],
            out.leg_len[2],
            out.x,
            out.y,
        ];
        let fscale = e[1..4].iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (k, name) in eh[1..].iter().enumerate() {
            let scale = if k < 3 { fscale } else { 1.0 };
            assert_close(
                got[k],
                e[k + 1],
                1e-9,
                scale,
                &format!("h2 t = {}: {name}", row[0]),
            );
        }
    }
}

#[test]
fn flat_params_is_the_model_layout() {
    let mut r = Rng::new(4);
    for _ in 0..20 {
        let p = random_params(&mut r);
        assert_eq!(rps3_generated::flat_params(&p), p.to_array());
    }
}

/// Same verdict as the reference: both Ok (close) or the same error.
fn same_verdict(p: &Params, s: &State, case: &str) {
    let want = rps3_reference::inverse_dynamics(p, s);
    let got = rps3_generated::inverse_dynamics(p, s);
    match (&got, &want) {
        (Ok(g), Ok(w)) => assert_inverse_close(&g.to_array(), &w.to_array(), 1e-9, case),
        (Err(g), Err(w)) => assert_eq!(
            std::mem::discriminant(g),
            std::mem::discriminant(w),
            "{case}: {g} vs {w}"
        ),
        _ => panic!("{case}: generated {got:?}, reference {want:?}"),
    }
    let force = [8e3, 4e3, 4e3];
    let want = rps3_reference::forward_dynamics(p, &s.q, &s.qd, &force);
    let got = rps3_generated::forward_dynamics(p, &s.q, &s.qd, &force);
    match (&got, &want) {
        (Ok(_), Ok(_)) => {}
        (Err(g), Err(w)) => assert_eq!(
            std::mem::discriminant(g),
            std::mem::discriminant(w),
            "{case}: {g} vs {w}"
        ),
        _ => panic!("{case} (forward): generated {got:?}, reference {want:?}"),
    }
}

#[test]
fn errors_match_the_reference() {
    let p = Params::paper();
    for k in 0..9 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut a = paper_state(0.3).to_array();
            a[k] = bad;
            let s = State::from_array(&a);
            let got = rps3_generated::inverse_dynamics(&p, &s).unwrap_err();
            let want = rps3_reference::inverse_dynamics(&p, &s).unwrap_err();
            match (got, want) {
                (
                    EvalError::NonFiniteInput { name: g, .. },
                    EvalError::NonFiniteInput { name: w, .. },
                ) => assert_eq!(g, w),
                other => panic!("state[{k}] = {bad}: {other:?}"),
            }
        }
    }
    let s = paper_state(0.0);
    for k in 0..3 {
        let mut f = [8e3, 4e3, 4e3];
        f[k] = f64::NAN;
        let got = rps3_generated::forward_dynamics(&p, &s.q, &s.qd, &f).unwrap_err();
        let want = rps3_reference::forward_dynamics(&p, &s.q, &s.qd, &f).unwrap_err();
        match (got, want) {
            (
                EvalError::NonFiniteInput { name: g, .. },
                EvalError::NonFiniteInput { name: w, .. },
            ) => assert_eq!(g, w),
            other => panic!("F{} = NaN: {other:?}", k + 1),
        }
    }
    // Poses far outside the workspace: singular, degenerate, or merely odd.
    let odd = [
        [0.0, 0.0, 0.0],
        [-1.336, 0.0, 0.0],
        [0.516, std::f64::consts::FRAC_PI_2, 0.0],
        [0.516, 0.0, std::f64::consts::FRAC_PI_2],
        [0.516, 3.0, -3.0],
        [5.0, 0.5, 0.5],
        [1e6, 0.0, 0.0],
        [0.516, 1e6, 0.0],
    ];
    // Singular poses (det JA changes sign there; found by bisection on the kernel's det JA).
    let singular = [
        [0.06149482800096229, 0.0, 0.0],
        [0.516, 0.0, 0.19005249477677827],
        [0.516, 0.24444237353662057, 0.0],
        [0.516, -0.8813526585453646, 0.0],
    ];
    for q in singular {
        let s = State {
            q,
            qd: [0.1, 0.2, -0.1],
            qdd: [0.5, -0.5, 0.2],
        };
        for (engine, r) in [
            (
                "generated",
                rps3_generated::inverse_dynamics(&p, &s).map(|_| ()),
            ),
            (
                "reference",
                rps3_reference::inverse_dynamics(&p, &s).map(|_| ()),
            ),
            (
                "generated forward",
                rps3_generated::forward_dynamics(&p, &s.q, &s.qd, &[8e3, 4e3, 4e3]).map(|_| ()),
            ),
            (
                "reference forward",
                rps3_reference::forward_dynamics(&p, &s.q, &s.qd, &[8e3, 4e3, 4e3]).map(|_| ()),
            ),
            (
                "generated mass_and_bias",
                rps3_generated::mass_and_bias(&p, &s.q, &s.qd).map(|_| ()),
            ),
        ] {
            // Refused by the workspace limits (MODEL.md section 14) before the absolute
            // singularity threshold is reached.
            assert!(
                matches!(r, Err(EvalError::Workspace(_))),
                "{engine} at {q:?}: {r:?}"
            );
        }
    }
    for (n, q) in odd.iter().enumerate() {
        let s = State {
            q: *q,
            qd: [0.1, 0.2, -0.1],
            qdd: [0.5, -0.5, 0.2],
        };
        same_verdict(&p, &s, &format!("odd pose {n} {q:?}"));
        let got = rps3_generated::inverse_dynamics(&p, &s);
        assert!(matches!(got, Err(EvalError::Workspace(_))), "odd pose {n} {q:?} accepted: {got:?}");
        assert_eq!(got, rps3_reference::inverse_dynamics(&p, &s).map(|o| o.force).map(|_| unreachable!()));
    }
}

/// The design kernel's joint reactions and hydraulics against the reference (its 12x12
/// solve of MODEL.md section 11) on 5,000 random states of 20 parameter sets, 1e-9 relative
/// to the largest reaction; the motion outputs equal the inverse kernel's bit for bit.
#[test]
fn design_outputs_agree_with_reference() {
    let mut r = Rng::new(31);
    let hyd = rps3_model::PAPER_TOML
        .replacen("[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\nreturn_pressure = 3e5\nsupply_pressure = 2e7\n[limits]", 1);
    let mut params = vec![Params::paper(), Params::parse(&hyd, rps3_model::Format::Toml, "hyd.toml").unwrap()];
    for _ in 0..18 {
        params.push(random_params(&mut r));
    }
    let mut worst = 0.0f64;
    for case in 0..5_000 {
        let p = &params[case % params.len()];
        let s = random_state(&mut r, p);
        let want = rps3_reference::design_outputs(p, &s).unwrap();
        let got = rps3_generated::design_outputs(p, &s).unwrap();
        assert_eq!(got.motion, rps3_generated::inverse_dynamics(p, &s).unwrap(), "case {case}");
        let (g, w) = (got.reactions.to_array(), want.reactions.to_array());
        let scale = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..g.len() {
            let err = (g[k] - w[k]).abs() / scale;
            worst = worst.max(err);
            assert!(err <= 1e-9, "case {case}: {} = {} vs {} ({err:e})", rps3_model::REACTION_NAMES[k], g[k], w[k]);
        }
        let (gh, wh) = (got.hydraulics.to_array(), want.hydraulics.to_array());
        for k in 0..gh.len() {
            let same = (gh[k].is_nan() && wh[k].is_nan()) || (gh[k] - wh[k]).abs() <= 1e-9 * wh[k].abs().max(1.0);
            assert!(same, "case {case}: {} = {} vs {}", rps3_model::HYDRAULIC_NAMES[k], gh[k], wh[k]);
        }
        assert_eq!(p.hydraulics().is_some(), !gh[0].is_nan());
    }
    println!("design outputs: largest reaction difference {worst:e} of the largest reaction");
}

/// The generator's exact Jacobians and A, B against the reference's dual numbers (the
/// forward dynamics differentiated as a whole) on 2,000 random states of 20 parameter sets,
/// 1e-9 relative to each matrix's largest entry.
#[test]
fn jacobians_and_linearization_agree_with_reference() {
    let mut r = Rng::new(41);
    let mut params = vec![Params::paper()];
    for _ in 0..19 {
        params.push(random_params(&mut r));
    }
    let close = |got: &[f64], want: &[f64], what: &str| {
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..got.len() {
            assert!((got[k] - want[k]).abs() <= 1e-9 * scale, "{what}[{k}]: {} vs {}", got[k], want[k]);
        }
    };
    for case in 0..2_000 {
        let p = &params[case % params.len()];
        let s = random_state(&mut r, p);
        let (g, w) = (rps3_generated::inverse_jacobians(p, &s).unwrap(), rps3_reference::inverse_jacobians(p, &s).unwrap());
        close(g.df_dq.as_flattened(), w.df_dq.as_flattened(), &format!("case {case}: dF/dq"));
        close(g.df_dqd.as_flattened(), w.df_dqd.as_flattened(), &format!("case {case}: dF/dqd"));
        close(g.mass_matrix.as_flattened(), w.mass_matrix.as_flattened(), &format!("case {case}: M"));
        let force = rps3_reference::inverse_dynamics(p, &s).unwrap().force;
        let (g, w) = (rps3_generated::linearize(p, &s.q, &s.qd, &force).unwrap(), rps3_reference::linearize(p, &s.q, &s.qd, &force).unwrap());
        close(&g.to_array()[..36], &w.to_array()[..36], &format!("case {case}: A"));
        close(&g.to_array()[36..], &w.to_array()[36..], &format!("case {case}: B"));
    }
}

/// The parameter-hoisted kernels (`<name>_prepare_kernel`, then `<name>_prepared_kernel`, as
/// `Flat` runs them) give the full kernels' outputs bit for bit, and the `*_flat` functions
/// the safe API's results.
#[test]
fn prepared_kernels_equal_the_full_kernels_bit_for_bit() {
    use rps3_generated::*;
    use rps3_model::DesignOutput;
    let mut r = Rng::new(43);
    let params: Vec<Params> = std::iter::once(Params::paper()).chain((0..19).map(|_| random_params(&mut r))).collect();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for n in 0..4_000 {
        let p = &params[n % params.len()];
        let (flat, pa) = (Flat::new(p), p.to_array());
        let s = random_state(&mut r, p);
        let sa = s.to_array();
        let (mut want, mut got) = ([0.0; 17], [0.0; 17]);
        inverse_kernel(&pa, &sa, &mut want);
        inverse_prepared_kernel(&pa, &flat.pre().inverse, &sa, &mut got);
        assert_eq!(bits(&got), bits(&want), "inverse, case {n}");
        // The checked functions run the CPU-dispatched copies (AVX2 where the CPU has it):
        // the raw kernel's bits too.
        let o = inverse_flat(&flat, &sa).expect("a state of random_state holds");
        assert_eq!(bits(&o.to_array()), bits(&want), "inverse_flat, case {n}");
        let (mut want, mut got) = ([0.0; N_DESIGN_KERNEL_OUT], [0.0; N_DESIGN_KERNEL_OUT]);
        design_kernel(&pa, &sa, &mut want);
        design_prepared_kernel(&pa, &flat.pre().design, &sa, &mut got);
        assert_eq!(bits(&got), bits(&want), "design, case {n}");
        let o = design_flat(&flat, None, &sa).expect("a state of random_state holds");
        assert_eq!(bits(&o.reactions.to_array()), bits(&want[17..]), "design_flat, case {n}");
        let force = rps3_reference::inverse_dynamics(p, &s).unwrap().force;
        let (mut want, mut got) = ([0.0; 20], [0.0; 20]);
        forward_kernel(&pa, &s.q, &s.qd, &force, &mut want);
        forward_prepared_kernel(&pa, &flat.pre().forward, &s.q, &s.qd, &force, &mut got);
        assert_eq!(bits(&got), bits(&want), "forward, case {n}");
        let o = forward_flat(&flat, &s.q, &s.qd, &force).expect("the state's own forces");
        assert_eq!(bits(&o.qdd), bits(&want[..3]), "forward_flat, case {n}");
        assert_eq!(inverse_flat(&flat, &sa), inverse_dynamics(p, &s), "inverse_flat, case {n}");
        // (Debug form: the hydraulic outputs of a set without [hydraulics] are NaN.)
        let design = |r: Result<DesignOutput, EvalError>| format!("{r:?}");
        assert_eq!(design(design_flat(&flat, p.hydraulics(), &sa)), design(design_outputs(p, &s)), "design_flat, case {n}");
        assert_eq!(forward_flat(&flat, &s.q, &s.qd, &force), forward_dynamics(p, &s.q, &s.qd, &force), "forward_flat, case {n}");
    }
    // Preparing reads the parameters: another parameter set gives other prepared values.
    assert_ne!(Flat::new(&params[0]).pre(), Flat::new(&params[1]).pre());
}
