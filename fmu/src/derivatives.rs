//! The exact partial derivatives behind `fmi2GetDirectionalDerivative` (MODEL.md section 13):
//! one column of the Jacobian of the output slots (see `instance::output_slot`) with respect
//! to one input, at one point. No finite differences: every value is either a kernel's
//! symbolic derivative, or an exact evaluation of a map that is linear in the input:
//!
//! - the forces: `dF/dq`, `dF/dqd` and `M = dF/dqdd` from the jacobians kernel
//!   (`rps3_generated::inverse_jacobians`);
//! - the forward FMU's `qdd`: `B`'s lower block `M^-1` from the linearize kernel
//!   (`rps3_generated::linearize`) for the force inputs, and `-M^-1 G` for the wrench;
//! - what is linear in a rate or an acceleration or a load is evaluated with that input
//!   alone (the reference solver reads `M` off the same way): the leg rates and the platform
//!   velocity are `J(q) qd`, so the design kernel at `(q, e_k, 0)` gives `dL/dq_k = dLd/dqd_k`
//!   and `dx/dq_k`, `dy/dq_k`; at rest without gravity or external wrench, at `(q, 0, e_k)`,
//!   it gives `dLdd/dqdd_k` and the reactions' `d/dqdd_k`; at rest without gravity and with
//!   the unit external wrench `e_k` alone it gives `dF/dW_k` (`G e_k`) and the reactions'
//!   `d/dW_k` (the forces and reactions are affine in the accelerations and the loads, with
//!   coefficients that depend on q only);
//! - the hydraulic quantities by the chain rule on the branch their values use.
//!
//! A derivative not available that way (for example of the reactions with respect to the
//! pose, or of a leg rate with respect to the pose: they need second derivatives of the
//! kinematics that no kernel computes) is `None`, and the caller reports it as not provided.

use rps3_model::{
    DesignOutput, HydraulicOutput, InverseOutput, Params, Reactions, State, N_DESIGN_OUT, N_INVERSE_OUT,
    N_REACTIONS,
};

use crate::instance::N_OUTPUT_SLOTS;
use crate::model;

/// An input of one of the FMUs, as a direction of differentiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Known {
    /// Inverse FMU motion input: q (0..3), qd (3..6), qdd (6..9), by `State::to_array` index.
    Motion(usize),
    /// External wrench input (both FMUs): force 0..3, torque 3..6, frame B.
    Wrench(usize),
    /// Forward FMU force input F1..F3.
    Force(usize),
    /// Model Exchange: the forward FMU's continuous state z .. gammad (0..6).
    State(usize),
}

/// One column of the Jacobian of the output slots: `Some(value)`, or `None` where the FMU
/// provides no exact derivative.
pub type Column = [Option<f64>; N_OUTPUT_SLOTS];

/// The slot of every design output.
fn slots() -> DesignOutput<usize> {
    DesignOutput {
        motion: InverseOutput::from_array(&std::array::from_fn(|i| i)),
        reactions: Reactions::from_array(&std::array::from_fn(|i| N_INVERSE_OUT + i)),
        hydraulics: HydraulicOutput::from_array(&std::array::from_fn(|i| N_INVERSE_OUT + N_REACTIONS + i)),
    }
}

/// The slot of the evaluated motion's `State::to_array` entry `i`.
fn motion_slot(i: usize) -> usize {
    N_DESIGN_OUT + i
}

fn unit(k: usize) -> [f64; 3] {
    std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 })
}

/// `p` without gravity and with the external wrench `wrench` (frame B) as the only load.
fn only_wrench(p: &Params, wrench: [f64; 6]) -> Result<Params, String> {
    let mut f = p.get().clone();
    f.gravity = [0.0; 3];
    f.platform.external_force = [wrench[0], wrench[1], wrench[2]];
    f.platform.external_torque = [wrench[3], wrench[4], wrench[5]];
    Params::new(f).map_err(|e| format!("the parameters without loads are invalid: {e}"))
}

fn wrench_unit(k: usize) -> [f64; 6] {
    std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 })
}

/// The column of the inverse FMU at the state `s` with the loaded parameters `p` (the
/// external-wrench inputs included) and the outputs `out` of that state; `from_inputs`:
/// trajectory = 0 (otherwise no output depends on the motion inputs).
pub fn inverse_column(
    p: &Params,
    s: &State,
    out: &DesignOutput,
    from_inputs: bool,
    known: Known,
) -> Result<Column, String> {
    let at = slots();
    let m = &at.motion;
    let r = at.reactions.to_array();
    let h = &at.hydraulics;
    // Structural zeros first; then what this input moves.
    let mut col: Column = [Some(0.0); N_OUTPUT_SLOTS];
    let e = |x: rps3_model::EvalError| x.to_string();
    let (df, dld): ([f64; 3], [f64; 3]) = match known {
        Known::Motion(_) if !from_inputs => return Ok(col),
        Known::Motion(k) => {
            col[motion_slot(k)] = Some(1.0);
            let jac = model::jacobians(p, s).map_err(e)?;
            let (order, c) = (k / 3, k % 3);
            let block = [jac.df_dq, jac.df_dqd, jac.mass_matrix][order];
            let df = std::array::from_fn(|i| block[i][c]);
            let mut dld = [0.0; 3];
            if order < 2 {
                // J(q) e_c: the leg rates and platform velocity of the unit rate.
                let v = model::design(p, &State { q: s.q, qd: unit(c), qdd: [0.0; 3] }).map_err(e)?.motion;
                for slot in r {
                    col[slot] = None;
                }
                for i in 0..3 {
                    col[m.leg_acc[i]] = None;
                }
                if order == 0 {
                    // dL/dq = dLd/dqd, dx/dq = dxd/dqd; no second derivatives of the
                    // kinematics (the rates' dependence on the pose), so neither flows nor
                    // powers.
                    for i in 0..3 {
                        col[m.leg_len[i]] = Some(v.leg_rate[i]);
                        col[m.leg_rate[i]] = None;
                        col[h.flow[i]] = None;
                        col[h.power[i]] = None;
                    }
                    col[m.x] = Some(v.xd);
                    col[m.y] = Some(v.yd);
                    col[m.xd] = None;
                    col[m.yd] = None;
                    col[m.det_ja] = None;
                } else {
                    for i in 0..3 {
                        col[m.leg_rate[i]] = Some(v.leg_rate[i]);
                    }
                    col[m.xd] = Some(v.xd);
                    col[m.yd] = Some(v.yd);
                    dld = v.leg_rate;
                }
            } else {
                // At rest, no gravity, no wrench, unit acceleration: J_L e_c and K e_c.
                let bare = only_wrench(p, [0.0; 6])?;
                let a = model::design(&bare, &State { q: s.q, qd: [0.0; 3], qdd: unit(c) }).map_err(e)?;
                for i in 0..3 {
                    col[m.leg_acc[i]] = Some(a.motion.leg_acc[i]);
                }
                for (slot, v) in r.iter().zip(a.reactions.to_array()) {
                    col[*slot] = Some(v);
                }
            }
            (df, dld)
        }
        Known::Wrench(k) => {
            let w = only_wrench(p, wrench_unit(k))?;
            let g = model::design(&w, &State { q: s.q, ..State::default() }).map_err(e)?;
            for (slot, v) in r.iter().zip(g.reactions.to_array()) {
                col[*slot] = Some(v);
            }
            (g.motion.force, [0.0; 3])
        }
        Known::Force(_) | Known::State(_) => return Err("the inverse FMU has neither force inputs nor states".into()),
    };
    for i in 0..3 {
        col[m.force[i]] = Some(df[i]);
    }
    if let Some(hy) = p.hydraulics() {
        let (a_cap, a_ann) = hy.areas();
        let (f, ld) = (out.motion.force, out.motion.leg_rate);
        for i in 0..3 {
            // The branch the values use (F >= 0: cap side; Ld >= 0: flow into the cap side).
            let dp_df = if f[i] >= 0.0 { 1.0 / a_cap } else { -1.0 / a_ann };
            let dq_dld = if ld[i] >= 0.0 { a_cap } else { -a_ann };
            col[h.pressure[i]] = Some(dp_df * df[i]);
            col[h.margin[i]] = Some(-dp_df * df[i]);
            col[h.side[i]] = Some(0.0);
            if col[h.flow[i]].is_some() {
                col[h.flow[i]] = Some(dq_dld * dld[i]);
            }
            if col[h.power[i]].is_some() {
                col[h.power[i]] = Some(df[i] * ld[i] + f[i] * dld[i]);
            }
        }
    }
    Ok(col)
}

/// The column of the forward FMU at `(q, qd)` with the forces `force` and the loaded
/// parameters `p`: only `qdd` depends on its inputs; with respect to a state (Model
/// Exchange), the state outputs are the identity, `qdd` is A's lower block, and the leg
/// kinematics follow the velocity Jacobian (the leg rates' dependence on the pose is not
/// provided, nor det JA's).
pub fn forward_column(p: &Params, x: &[f64; 6], force: &[f64; 3], known: Known) -> Result<Column, String> {
    let (q, qd) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    let e = |x: rps3_model::EvalError| x.to_string();
    let lin = model::linearize(p, &q, &qd, force).map_err(e)?;
    let m_inv: [[f64; 3]; 3] = std::array::from_fn(|i| lin.b[3 + i]);
    if let Known::State(k) = known {
        let m = slots().motion;
        let mut col: Column = [Some(0.0); N_OUTPUT_SLOTS];
        for j in 0..6 {
            col[motion_slot(j)] = Some(if j == k { 1.0 } else { 0.0 });
        }
        for i in 0..3 {
            col[motion_slot(6 + i)] = Some(lin.a[3 + i][k]);
        }
        let v = model::inverse(p, &State { q, qd: unit(k % 3), qdd: [0.0; 3] }).map_err(e)?;
        if k < 3 {
            for i in 0..3 {
                col[m.leg_len[i]] = Some(v.leg_rate[i]);
                col[m.leg_rate[i]] = None;
            }
            col[m.x] = Some(v.xd);
            col[m.y] = Some(v.yd);
            col[m.det_ja] = None;
        } else {
            for i in 0..3 {
                col[m.leg_rate[i]] = Some(v.leg_rate[i]);
            }
        }
        return Ok(col);
    }
    let dqdd: [f64; 3] = match known {
        Known::Force(k) => std::array::from_fn(|i| m_inv[i][k]),
        Known::Wrench(k) => {
            // qdd = M^-1 (F - h(q, qd, W)), h affine in W: dqdd/dW_k = -M^-1 G e_k.
            let w = only_wrench(p, wrench_unit(k))?;
            let g = model::inverse(&w, &State { q, ..State::default() }).map_err(e)?.force;
            std::array::from_fn(|i| -(0..3).map(|j| m_inv[i][j] * g[j]).sum::<f64>())
        }
        Known::Motion(_) => return Err("the forward FMU has no motion inputs".into()),
        Known::State(_) => unreachable!("handled above"),
    };
    let mut col: Column = [Some(0.0); N_OUTPUT_SLOTS];
    for i in 0..3 {
        col[motion_slot(6 + i)] = Some(dqdd[i]);
    }
    Ok(col)
}
