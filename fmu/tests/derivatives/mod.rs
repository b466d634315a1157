//! `fmi2GetDirectionalDerivative` of both FMUs (MODEL.md section 13) through the C ABI,
//! against rps3-reference: its exact Jacobians (`inverse_jacobians`, `linearize`, both by
//! dual numbers), its chain on dual numbers for the kinematics, and its design outputs for the
//! maps that are linear in the accelerations and the loads. No finite differences on either
//! side. Every output has a derivative with respect to every input.
//!
//! A module of the `abi` test crate, so that `.ci/sanitize.sh` runs it under valgrind too.
//! Run with `--nocapture` to see the measured numbers.

use std::path::PathBuf;

use crate::common::*;
use rps3_fmu::variables::WRENCH_NAMES;
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::testing::{random_state, SplitMix64};
use rps3_model::{paper_state, Hydraulics, Params, State, STATE_NAMES};
use rps3_reference::chain::{ChainOf, Loads};
use rps3_reference::dual::Dual;

const TOL: f64 = 1e-9;

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rps3-fmu-dd-{name}-{}", std::process::id()))
}

/// fmi2GetDirectionalDerivative by names.
fn dd(i: &Inst, unknowns: &[&str], knowns: &[&str], seeds: &[f64]) -> (St, Vec<f64>) {
    let u: Vec<u32> = unknowns.iter().map(|n| i.vr(n)).collect();
    let k: Vec<u32> = knowns.iter().map(|n| i.vr(n)).collect();
    let mut out = vec![f64::NAN; u.len()];
    let st = unsafe {
        (api().get_directional_derivative)(i.c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seeds.as_ptr(), out.as_mut_ptr())
    };
    (st, out)
}

/// The column of `unknowns` for the unit seed of `known` (asserting fmi2OK).
fn column(i: &Inst, unknowns: &[&str], known: &str) -> Vec<f64> {
    let (st, out) = dd(i, unknowns, &[known], &[1.0]);
    assert_eq!(st, St::Ok, "d{unknowns:?}/d{known}: {}", i.log.dump());
    out
}

fn hydraulic(base: Params) -> Params {
    let mut f = base.into_inner();
    f.hydraulics = Some(Hydraulics { bore_diameter: 0.125, rod_diameter: 0.07, return_pressure: 3e5, supply_pressure: Some(2.1e7) });
    Params::new(f).unwrap()
}

fn with_wrench(p: &Params, w: [f64; 6]) -> Params {
    let mut f = p.get().clone();
    for k in 0..3 {
        f.platform.external_force[k] += w[k];
        f.platform.external_torque[k] += w[3 + k];
    }
    Params::new(f).unwrap()
}

/// `p` without gravity, with the wrench `w` as its only load.
fn only_wrench(p: &Params, w: [f64; 6]) -> Params {
    let mut f = p.get().clone();
    f.gravity = [0.0; 3];
    f.platform.external_force = [w[0], w[1], w[2]];
    f.platform.external_torque = [w[3], w[4], w[5]];
    Params::new(f).unwrap()
}

fn unit6(k: usize) -> [f64; 6] {
    std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 })
}

/// The reference chain on dual numbers seeded along the state's entry `dir`.
fn dual_chain(p: &Params, s: &State, dir: usize) -> ChainOf<Dual> {
    let a = s.to_array();
    let d = |i: usize| Dual::new(a[i], if i == dir { 1.0 } else { 0.0 });
    ChainOf::<Dual>::evaluate_at(p, [d(0), d(1), d(2)], [d(3), d(4), d(5)], [d(6), d(7), d(8)], Loads::All)
}

/// Accumulates the largest difference relative to the block's largest magnitude.
struct Worst(f64);

impl Worst {
    fn check(&mut self, got: &[f64], want: &[f64], what: &str) {
        let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs())).max(1e-300);
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            let r = (g - w).abs() / scale;
            assert!(r <= TOL, "{what} [{k}]: FMU {g} vs reference {w} (rel {r:.3e}; got {got:?}, want {want:?})");
            self.0 = self.0.max(r);
        }
    }
}

const FORCES: [&str; 3] = ["F1", "F2", "F3"];
const REACTIONS: [&str; 6] = ["fS1x", "fS2y", "fS3z", "fR2x", "nR1y", "nR3z"];

/// Every provided entry of the inverse FMU's Jacobian in input mode, at random states of
/// three robots (the paper's, h2 with its wrench and tilted gravity, the paper's with
/// hydraulics) with nonzero wrench inputs, against the reference.
#[test]
fn inverse_fmu_derivatives_equal_the_reference() {
    let mut worst = Worst(0.0);
    let robots = [("paper", Params::paper()), ("h2", Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()), ("hydraulic", hydraulic(Params::paper()))];
    for (n, (label, p)) in robots.iter().enumerate() {
        let dir = scratch(&format!("inv{n}"));
        let i = Inst::of(Inverse, p, &dir);
        input_mode(&i);
        let u = [40.0, -25.0, -300.0, 15.0, -8.0, 20.0];
        assert_eq!(i.set(&WRENCH_NAMES, &u), St::Ok);
        let loaded = with_wrench(p, u);
        let mut rng = SplitMix64::new(900 + n as u64);
        for _ in 0..25 {
            let s = random_state(&mut rng, p);
            assert_eq!(i.set(&STATE_NAMES, &s.to_array()), St::Ok);
            let jac = rps3_reference::inverse_jacobians(&loaded, &s).unwrap();
            let out = rps3_reference::design_outputs(&loaded, &s).unwrap();
            for (k, known) in STATE_NAMES.iter().enumerate() {
                let block = [jac.df_dq, jac.df_dqd, jac.mass_matrix][k / 3];
                let want: Vec<f64> = (0..3).map(|r| block[r][k % 3]).collect();
                let df = column(&i, &FORCES, known);
                worst.check(&df, &want, &format!("{label}: dF/d{known}"));
                let c = dual_chain(&loaded, &s, k);
                // Every kinematic output along every motion input, on the reference's duals.
                let kin = ["L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "Ldd1", "Ldd2", "Ldd3", "x", "y", "xd", "yd", "detJA"];
                let want: Vec<f64> = (0..3)
                    .map(|r| c.leg_len[r].d)
                    .chain((0..3).map(|r| c.leg_rate[r].d))
                    .chain((0..3).map(|r| c.leg_acc[r].d))
                    .chain([c.pos[0].d, c.pos[1].d, c.vel[0].d, c.vel[1].d, c.det_ja.d])
                    .collect();
                worst.check(&column(&i, &kin, known), &want, &format!("{label}: kinematics/d{known}"));
                // The reactions: along the accelerations against the reference (they are affine
                // in qdd: the reactions of a unit acceleration at rest without loads); along
                // the pose and the rates against the Rust build of the same tangent kernel
                // (generated/tests/tangent.rs checks its mathematics).
                if k >= 6 {
                    let mut e = [0.0; 3];
                    e[k % 3] = 1.0;
                    let bare = only_wrench(p, [0.0; 6]);
                    let r = rps3_reference::design_outputs(&bare, &State { q: s.q, qd: [0.0; 3], qdd: e }).unwrap().to_array();
                    let want: Vec<f64> = REACTIONS.iter().map(|n| rps3_model::output(n).unwrap().of(&r)).collect();
                    worst.check(&column(&i, &REACTIONS, known), &want, &format!("{label}: dR/d{known}"));
                } else {
                    let mut ds = [0.0; 9];
                    ds[k] = 1.0;
                    let mut t = [0.0; 48];
                    rps3_generated::design_tangent_kernel(&loaded.to_array(), &s.to_array(), &ds, &[0.0; 6], &mut t);
                    let mut design = [0.0; rps3_model::N_DESIGN_OUT];
                    design[..44].copy_from_slice(&t[..44]);
                    let want: Vec<f64> = REACTIONS.iter().map(|n| rps3_model::output(n).unwrap().of(&design)).collect();
                    worst.check(&column(&i, &REACTIONS, known), &want, &format!("{label}: dR/d{known}"));
                }
                // traj_* is its input.
                let traj: Vec<String> = STATE_NAMES.iter().map(|q| format!("traj_{q}")).collect();
                let traj: Vec<&str> = traj.iter().map(String::as_str).collect();
                let want: Vec<f64> = (0..9).map(|j| if j == k { 1.0 } else { 0.0 }).collect();
                assert_eq!(column(&i, &traj, known), want);
                // The hydraulic quantities by the chain rule from the reference's dF.
                if let Some(h) = p.hydraulics() {
                    let (a_cap, a_ann) = h.areas();
                    let f = out.motion.force;
                    let dp: Vec<f64> = (0..3).map(|r| want_dp(f[r], a_cap, a_ann) * block[r][k % 3]).collect();
                    let names = vec!["p1", "p2", "p3", "margin1", "side2", "P1", "P2", "P3", "Q2"];
                    let mut want = vec![dp[0], dp[1], dp[2], -dp[0], 0.0];
                    let dld: Vec<f64> = (0..3).map(|r| c.leg_rate[r].d).collect();
                    want.extend((0..3).map(|r| block[r][k % 3] * out.motion.leg_rate[r] + f[r] * dld[r]));
                    let ld = out.motion.leg_rate[1];
                    want.push(if ld >= 0.0 { a_cap } else { -a_ann } * dld[1]);
                    worst.check(&column(&i, &names, known), &want, &format!("{label}: hydraulics/d{known}"));
                }
            }
            // The wrench: the forces and reactions of the unit wrench alone at rest without
            // gravity (affine in the loads).
            for (k, known) in WRENCH_NAMES.iter().enumerate() {
                let g = rps3_reference::design_outputs(&only_wrench(p, unit6(k)), &State { q: s.q, ..State::default() }).unwrap().to_array();
                let names: Vec<&str> = FORCES.iter().chain(&REACTIONS).copied().collect();
                let want: Vec<f64> = names.iter().map(|n| rps3_model::output(n).unwrap().of(&g)).collect();
                worst.check(&column(&i, &names, known), &want, &format!("{label}: d(F, R)/d{known}"));
                let zero = column(&i, &["L1", "Ld2", "Ldd3", "x", "yd", "detJA", "traj_z"], known);
                assert!(zero.iter().all(|v| *v == 0.0), "{label}: kinematics/d{known} = {zero:?}");
            }
            // A direction mixing every input is the sum of the columns.
            let knowns: Vec<&str> = STATE_NAMES.iter().chain(&WRENCH_NAMES).copied().collect();
            let seeds: Vec<f64> = (0..15).map(|j| 0.3 + 0.1 * j as f64 * if j % 2 == 0 { 1.0 } else { -1.0 }).collect();
            let (st, mixed) = dd(&i, &FORCES, &knowns, &seeds);
            assert_eq!(st, St::Ok, "{}", i.log.dump());
            let sum: Vec<f64> = (0..3)
                .map(|r| knowns.iter().zip(&seeds).map(|(k, s)| column(&i, &FORCES, k)[r] * s).sum())
                .collect();
            worst.check(&mixed, &sum, &format!("{label}: a mixed direction"));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
    println!("inverse FMU, fmi2GetDirectionalDerivative vs rps3_reference (75 states, 3 robots): max rel. diff {:.3e}", worst.0);
}

fn want_dp(f: f64, a_cap: f64, a_ann: f64) -> f64 {
    if f >= 0.0 {
        1.0 / a_cap
    } else {
        -1.0 / a_ann
    }
}

/// Every output has a derivative with respect to every input (one tangent kernel call);
/// trajectory mode has no dependence on the motion inputs; the arguments are checked.
#[test]
fn every_pair_is_provided_and_the_arguments_are_checked() {
    let p = hydraulic(Params::paper());
    let dir = scratch("every");
    // The pairs the first version refused (second derivatives of the kinematics) are there
    // and finite.
    let i = Inst::of(Inverse, &p, &dir);
    input_mode(&i);
    for (unknown, known) in [("fS1x", "z"), ("nR2y", "betad"), ("Ld1", "beta"), ("xd", "gamma"), ("detJA", "z"), ("Ldd2", "zd"), ("Ldd1", "gamma"), ("Q1", "z"), ("P3", "beta")] {
        let (st, v) = dd(&i, &["F1", unknown], &[known], &[1.0]);
        assert_eq!(st, St::Ok, "d{unknown}/d{known}: {}", i.log.dump());
        assert!(v.iter().all(|x| x.is_finite()), "d{unknown}/d{known} = {v:?}");
    }
    // Trajectory mode: nothing depends on the motion inputs, everything is provided (0).
    let i = Inst::of(Inverse, &p, &dir);
    i.init();
    let all: Vec<String> = i.names(rps3_fmu::variables::Causality::Output);
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    for known in STATE_NAMES {
        let got = column(&i, &all, known);
        assert!(got.iter().all(|v| *v == 0.0), "trajectory mode, d/d{known}: {got:?}");
    }
    // ... but on the wrench, at the trajectory's state.
    let s = paper_state(0.0);
    let g = rps3_reference::design_outputs(&only_wrench(&p, unit6(2)), &State { q: s.q, ..State::default() }).unwrap();
    let mut w = Worst(0.0);
    w.check(&column(&i, &FORCES, "F_ext_z"), &g.motion.force, "trajectory mode, dF/dF_ext_z");
    // Knowns that are not inputs, unknowns that are not outputs, non-finite seeds, NULLs.
    for (unknowns, knowns, why) in [
        (&["F1"][..], &["platform.mass"][..], "platform.mass (value reference 3) is not a known: the knowns are the inputs"),
        (&["z"][..], &["zd"][..], "z (value reference 62) is not an output"),
    ] {
        let j = Inst::of(Inverse, &p, &dir);
        j.init();
        assert_eq!(dd(&j, unknowns, knowns, &[1.0]).0, St::Error);
        assert!(j.last("logStatusError").unwrap().contains(why), "{}", j.log.dump());
    }
    let j = Inst::new(Inverse);
    j.init();
    assert_eq!(dd(&j, &["F1"], &["z"], &[f64::NAN]).0, St::Error);
    assert!(j.last("logStatusError").unwrap().contains("dvKnown for z = NaN"));
    let k = Inst::new(Inverse);
    k.init();
    let vr = [k.vr("F1")];
    let mut out = [0.0];
    unsafe {
        assert_eq!((api().get_directional_derivative)(k.c, vr.as_ptr(), 1, std::ptr::null(), 1, [1.0].as_ptr(), out.as_mut_ptr()), St::Error);
        assert!(k.last("logStatusError").unwrap().contains("vKnown_ref is NULL but 1 values were announced"));
        assert_eq!((api().reset)(k.c), St::Ok);
        // Before initialization: an illegal call.
        assert_eq!((api().get_directional_derivative)(k.c, vr.as_ptr(), 1, vr.as_ptr(), 0, std::ptr::null(), out.as_mut_ptr()), St::Error);
        assert!(k.last("logStatusError").unwrap().contains("illegal call sequence"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The forward FMU: qdd with respect to the forces is M^-1 (B's lower block), with respect
/// to the wrench -M^-1 G; no other output depends on an input; a refused state is a discard.
#[test]
fn forward_fmu_derivatives_equal_the_reference() {
    let mut worst = Worst(0.0);
    let p = Params::paper();
    let i = Inst::new(Forward);
    i.init();
    let u = [-30.0, 60.0, 200.0, 10.0, 5.0, -12.0];
    assert_eq!(i.set(&WRENCH_NAMES, &u), St::Ok);
    let loaded = with_wrench(&p, u);
    let qdd = ["zdd", "betadd", "gammadd"];
    let others = ["z", "beta", "gamma", "zd", "betad", "gammad", "L1", "Ld2", "x", "y", "detJA"];
    for step in 0..20 {
        let f = [8525.0 + 40.0 * step as f64, 4777.0, 4770.0];
        assert_eq!(i.set(&FORCES, &f), St::Ok);
        let x = i.get(&["z", "beta", "gamma", "zd", "betad", "gammad"]);
        let (q, qd) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
        let lin = rps3_reference::linearize(&loaded, &q, &qd, &f).unwrap();
        for (k, known) in FORCES.iter().enumerate() {
            let want: Vec<f64> = (0..3).map(|r| lin.b[3 + r][k]).collect();
            worst.check(&column(&i, &qdd, known), &want, &format!("dqdd/d{known}"));
            assert!(column(&i, &others, known).iter().all(|v| *v == 0.0));
        }
        for (k, known) in WRENCH_NAMES.iter().enumerate() {
            let g = rps3_reference::inverse_dynamics(&only_wrench(&p, unit6(k)), &State { q, ..State::default() }).unwrap().force;
            let want: Vec<f64> = (0..3).map(|r| -(0..3).map(|j| lin.b[3 + r][j] * g[j]).sum::<f64>()).collect();
            worst.check(&column(&i, &qdd, known), &want, &format!("dqdd/d{known}"));
        }
        assert_eq!(i.step(step as f64 * 0.01, 0.01), St::Ok, "{}", i.log.dump());
    }
    println!("forward FMU, fmi2GetDirectionalDerivative vs rps3_reference::linearize (20 states): max rel. diff {:.3e}", worst.0);
    // A state the model refuses: fmi2Discard, naming why.
    let j = Inst::new(Inverse);
    input_mode(&j);
    assert_eq!(j.set(&["z"], &[0.35]), St::Ok);
    let (st, _) = dd(&j, &FORCES, &["zdd"], &[1.0]);
    assert_eq!(st, St::Discard);
    assert!(j.last("logStatusDiscard").unwrap().contains("below limits.leg_length min 0.3 m"), "{}", j.log.dump());
}
