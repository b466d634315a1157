//! The tangent kernels (directional derivatives of the design outputs and of the forward
//! dynamics, MODEL.md section 13) against independent computations:
//! - the forces and the kinematics along a state direction against the reference chain on
//!   dual numbers (the outer dual carries the direction, exactly);
//! - what is affine in the accelerations and the loads (forces, reactions) along those
//!   directions against exact evaluations of the affine maps (the reference at rest without
//!   gravity, with only the direction as the acceleration or the load);
//! - the reactions along a pose or rate direction, where the reference has no dual form,
//!   by the order of the Taylor remainder of the design kernel (a test-side check only: it
//!   confirms that the kernel's value is the derivative, it computes no value of its own);
//! - the forward tangent against the reference's A and B (nested duals) and the design
//!   tangent's kinematics.

mod common;

use common::*;
use rps3_model::{Params, State, N_INVERSE_OUT, N_PARAMS, N_REACTIONS};

/// Where the tangent kernel's check values (L1..L3, det JA) start.
const CHECKS: usize = N_INVERSE_OUT + N_REACTIONS;
use rps3_reference::dual::Dual;
use rps3_reference::chain::{ChainOf, Loads};

const REL: f64 = 1e-9;

/// The flat indices of the external force and torque (the kernels' `dw` directions).
fn wrench_params() -> [usize; 6] {
    let at = rps3_model::ParamFile::<usize>::from_array(&std::array::from_fn(|i| i));
    let (f, n) = (at.platform.external_force, at.platform.external_torque);
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// `p` without gravity, with `wrench` as the only external load.
fn bare(p: &Params, wrench: [f64; 6]) -> Params {
    let mut f = p.get().clone();
    f.gravity = [0.0; 3];
    f.platform.external_force = [wrench[0], wrench[1], wrench[2]];
    f.platform.external_torque = [wrench[3], wrench[4], wrench[5]];
    Params::new(f).unwrap()
}

fn design_tangent(p: &Params, s: &State, ds: &[f64; 9], dw: &[f64; 6]) -> [f64; 48] {
    let mut out = [0.0; 48];
    rps3_generated::design_tangent_kernel(&p.to_array(), &s.to_array(), ds, dw, &mut out);
    out
}

fn close(got: f64, want: f64, scale: f64, what: &str) {
    let tol = REL * (1.0 + want.abs().max(scale));
    assert!((got - want).abs() <= tol, "{what}: {got} vs {want} (tol {tol:e})");
}

fn random_dir<const N: usize>(r: &mut Rng) -> [f64; N] {
    std::array::from_fn(|_| r.uniform(-1.0, 1.0))
}

#[test]
fn design_tangent_forces_and_kinematics_agree_with_the_reference_on_duals() {
    let mut r = Rng::new(71);
    for case in 0..400 {
        let p = if case % 3 == 0 { Params::paper() } else { random_params(&mut r) };
        let s = random_state(&mut r, &p);
        let ds: [f64; 9] = random_dir(&mut r);
        let dw: [f64; 6] = std::array::from_fn(|_| r.uniform(-500.0, 500.0));
        let got = design_tangent(&p, &s, &ds, &dw);
        // The state direction on the outer dual; the wrench direction by the affine map.
        let q = [0, 1, 2].map(|i| Dual::new(s.q[i], ds[i]));
        let qd = [0, 1, 2].map(|i| Dual::new(s.qd[i], ds[3 + i]));
        let qdd = [0, 1, 2].map(|i| Dual::new(s.qdd[i], ds[6 + i]));
        let c = ChainOf::<Dual>::evaluate_at(&p, q, qd, qdd, Loads::All);
        let g = rps3_reference::inverse_dynamics(&bare(&p, dw), &State { q: s.q, ..State::default() }).unwrap().force;
        let scale = rps3_reference::inverse_dynamics(&p, &s).unwrap().force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        let out = rps3_model::InverseOutput::from_array(&std::array::from_fn(|i| got[i]));
        for i in 0..3 {
            close(out.force[i], c.force[i].d + g[i], scale, &format!("case {case} dF{}", i + 1));
            close(out.leg_len[i], c.leg_len[i].d, 1.0, &format!("case {case} dL{}", i + 1));
            close(out.leg_rate[i], c.leg_rate[i].d, 1.0, &format!("case {case} dLd{}", i + 1));
            close(out.leg_acc[i], c.leg_acc[i].d, 1.0, &format!("case {case} dLdd{}", i + 1));
        }
        close(out.x, c.pos[0].d, 1.0, &format!("case {case} dx"));
        close(out.y, c.pos[1].d, 1.0, &format!("case {case} dy"));
        close(out.xd, c.vel[0].d, 1.0, &format!("case {case} dxd"));
        close(out.yd, c.vel[1].d, 1.0, &format!("case {case} dyd"));
        close(out.det_ja, c.det_ja.d, 1.0, &format!("case {case} ddetJA"));
        // The values for the checks.
        let v = rps3_reference::inverse_dynamics(&p, &s).unwrap();
        for i in 0..3 {
            close(got[CHECKS + i], v.leg_len[i], 1.0, "L");
        }
        close(got[CHECKS + 3], v.det_ja, 1.0, "detJA");
    }
}

#[test]
fn design_tangent_reactions_are_exact_along_accelerations_and_loads() {
    let mut r = Rng::new(72);
    for case in 0..300 {
        let p = if case % 3 == 0 { Params::paper() } else { random_params(&mut r) };
        let s = random_state(&mut r, &p);
        let dqdd: [f64; 3] = random_dir(&mut r);
        let dw: [f64; 6] = std::array::from_fn(|_| r.uniform(-500.0, 500.0));
        let mut ds = [0.0; 9];
        ds[6..].copy_from_slice(&dqdd);
        let got = design_tangent(&p, &s, &ds, &dw);
        // Reactions are affine in qdd and in the loads, with coefficients of q only.
        let want = rps3_reference::joint_reactions(&bare(&p, dw), &State { q: s.q, qd: [0.0; 3], qdd: dqdd }).unwrap().to_array();
        let scale = rps3_reference::joint_reactions(&p, &s).unwrap().to_array().iter().fold(0.0f64, |m, f| m.max(f.abs()));
        for (i, w) in want.iter().enumerate() {
            close(got[N_INVERSE_OUT + i], *w, scale, &format!("case {case} reaction {i}"));
        }
    }
}

/// The design kernel's outputs at `s + h ds` (wrench `h dw` added).
fn design_at(p: &Params, s: &State, ds: &[f64; 9], dw: &[f64; 6], h: f64) -> [f64; 44] {
    let mut flat = p.to_array();
    for (k, i) in wrench_params().into_iter().enumerate() {
        flat[i] += h * dw[k];
    }
    let sa = s.to_array();
    let x: [f64; 9] = std::array::from_fn(|i| sa[i] + h * ds[i]);
    let mut out = [0.0; 44];
    rps3_generated::design_kernel(&flat, &x, &mut out);
    out
}

#[test]
fn design_tangent_is_the_derivative_by_its_taylor_remainder() {
    // |f(x + h d) - f(x) - h f'(x) d| = O(h^2): halving h divides the remainder by 4 (more
    // where the second-order term vanishes). A wrong derivative leaves an O(h) remainder:
    // halving h only halves it.
    let mut r = Rng::new(73);
    let mut checked = 0;
    for case in 0..60 {
        let p = if case % 3 == 0 { Params::paper() } else { random_params(&mut r) };
        let s = random_state(&mut r, &p);
        let ds: [f64; 9] = random_dir(&mut r);
        let dw: [f64; 6] = std::array::from_fn(|_| r.uniform(-100.0, 100.0));
        let d = design_tangent(&p, &s, &ds, &dw);
        let f0 = design_at(&p, &s, &ds, &dw, 0.0);
        let (h1, h2) = (1e-3, 5e-4);
        let (f1, f2) = (design_at(&p, &s, &ds, &dw, h1), design_at(&p, &s, &ds, &dw, h2));
        for i in 0..N_INVERSE_OUT + N_REACTIONS {
            let r1 = (f1[i] - f0[i] - h1 * d[i]).abs();
            let r2 = (f2[i] - f0[i] - h2 * d[i]).abs();
            let scale = f0[i].abs().max(1.0);
            // Remainders at rounding level carry no information about the order.
            if r1 < 1e-9 * scale {
                continue;
            }
            let ratio = r1 / r2;
            assert!(ratio > 3.0, "case {case} output {i}: remainder ratio {ratio} ({r1:e}, {r2:e})");
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} remainders were large enough to judge");
}

#[test]
fn forward_tangent_agrees_with_the_linearization_and_the_design_tangent() {
    let mut r = Rng::new(74);
    for case in 0..300 {
        let p = if case % 3 == 0 { Params::paper() } else { random_params(&mut r) };
        let s = random_state(&mut r, &p);
        let force = rps3_reference::inverse_dynamics(&p, &s).unwrap().force;
        let dx: [f64; 6] = random_dir(&mut r);
        let df: [f64; 3] = std::array::from_fn(|_| r.uniform(-1e3, 1e3));
        let dw: [f64; 6] = std::array::from_fn(|_| r.uniform(-500.0, 500.0));
        let mut out = [0.0; 20];
        let flat: [f64; N_PARAMS] = p.to_array();
        rps3_generated::forward_tangent_kernel(
            &flat,
            &s.q,
            &s.qd,
            &force,
            &[dx[0], dx[1], dx[2]],
            &[dx[3], dx[4], dx[5]],
            &df,
            &dw,
            &mut out,
        );
        let lin = rps3_reference::linearize(&p, &s.q, &s.qd, &force).unwrap();
        // qdd = M^-1 (F - h(q, qd, W)): along W, -M^-1 G dw with G dw the forces of dw alone.
        let g = rps3_reference::inverse_dynamics(&bare(&p, dw), &State { q: s.q, ..State::default() }).unwrap().force;
        for i in 0..3 {
            let a: f64 = (0..6).map(|k| lin.a[3 + i][k] * dx[k]).sum();
            let b: f64 = (0..3).map(|k| lin.b[3 + i][k] * (df[k] - g[k])).sum();
            close(out[i], a + b, 1.0, &format!("case {case} dqdd{}", i + 1));
        }
        let mut ds = [0.0; 9];
        ds[..6].copy_from_slice(&dx);
        let d = design_tangent(&p, &State { qdd: [0.0; 3], ..s }, &ds, &[0.0; 6]);
        let m = rps3_model::InverseOutput::from_array(&std::array::from_fn(|i| d[i]));
        for i in 0..3 {
            close(out[3 + i], m.leg_len[i], 1.0, "dL");
            close(out[6 + i], m.leg_rate[i], 1.0, "dLd");
        }
        close(out[9], m.x, 1.0, "dx");
        close(out[10], m.y, 1.0, "dy");
        close(out[11], m.det_ja, 1.0, "ddetJA");
        let fw = rps3_reference::forward_dynamics(&p, &s.q, &s.qd, &force).unwrap();
        for i in 0..3 {
            close(out[12 + i], fw.qdd[i], 1.0, "qdd");
        }
    }
}
