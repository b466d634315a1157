//! The reference solver: the 3-RPS inverse and forward dynamics of MODEL.md, written
//! straight from its sections 2 to 7 with nalgebra.
//!
//! Every generated artefact (Rust, C, C ABI, FMU) is checked against this crate, so it is
//! deliberately literal: it forms J1A, J2A, JA, J̄, J_ci, J_pi, J̄_ci and J̄_pi as matrices
//! and multiplies them in the order the paper does. It shares no expression code with the
//! symbolic generator. Accelerations are exact time derivatives, obtained by evaluating the
//! velocity expressions on dual numbers (see [`dual`]), never by finite differences.
//!
//! # Example
//! ```
//! use rps3_model::{paper_state, Params};
//! let out = rps3_reference::inverse_dynamics(&Params::paper(), &paper_state(0.0)).unwrap();
//! // MODEL.md section 9, t = 0.
//! assert!((out.force[0] - 8603.855443215).abs() < 1e-6);
//! ```

pub mod chain;
pub mod dual;
pub mod linear;
pub mod reactions;

pub use chain::{Chain, Loads};
pub use linear::{inverse_jacobians, linearize};
pub use reactions::joint_reactions;

use nalgebra::{Matrix3, Vector3};
use rps3_model::{
    check_finite, check_output, check_pose, EvalError, ForwardOutput, InverseOutput, Params, State,
    INVERSE_OUT_NAMES, STATE_NAMES,
};

/// Inverse dynamics of one state: the actuator forces and the leg kinematics.
pub fn inverse_dynamics(p: &Params, s: &State) -> Result<InverseOutput, EvalError> {
    check_finite(&s.to_array(), &STATE_NAMES)?;
    let c = Chain::evaluate(p, s, Loads::All);
    c.check(p, &s.q)?;
    let out = c.output();
    check_output(&out.to_array(), &INVERSE_OUT_NAMES)?;
    Ok(out)
}

/// `M(q) = dF/dqdd` and `h(q, qd) = F(qdd = 0)` (MODEL.md section 7).
///
/// F is affine in qdd and, at zero velocity and without gravity or external loads, it is
/// exactly `M qdd`; so column j of M is the inertial force of the unit acceleration e_j at
/// rest. No difference of two evaluations is taken.
pub fn mass_and_bias(
    p: &Params,
    q: &[f64; 3],
    qd: &[f64; 3],
) -> Result<([[f64; 3]; 3], [f64; 3]), EvalError> {
    check_finite(q, &STATE_NAMES[..3])?;
    check_finite(qd, &STATE_NAMES[3..6])?;
    let h_chain = Chain::evaluate(p, &State { q: *q, qd: *qd, qdd: [0.0; 3] }, Loads::All);
    h_chain.check(p, q)?;
    let mut m = [[0.0; 3]; 3];
    for j in 0..3 {
        let mut qdd = [0.0; 3];
        qdd[j] = 1.0;
        let col = Chain::evaluate(p, &State { q: *q, qd: [0.0; 3], qdd }, Loads::InertialOnly).force;
        for i in 0..3 {
            m[i][j] = col[i];
        }
    }
    let h = [h_chain.force[0], h_chain.force[1], h_chain.force[2]];
    check_output(m.as_flattened(), &["M"; 9])?;
    check_output(&h, &["h"; 3])?;
    Ok((m, h))
}

/// Forward dynamics: `qdd = M^-1 (F - h)` for the actuator forces `force`.
pub fn forward_dynamics(
    p: &Params,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, EvalError> {
    check_finite(force, &["F1", "F2", "F3"])?;
    let (m, h) = mass_and_bias(p, q, qd)?;
    let mm = Matrix3::from_fn(|i, j| m[i][j]);
    let det_m = mm.determinant();
    let inv = mm.try_inverse().filter(|_| det_m.abs() > 0.0).ok_or(EvalError::SingularMass { det_m })?;
    let rhs = Vector3::new(force[0] - h[0], force[1] - h[1], force[2] - h[2]);
    let qdd = inv * rhs;
    let qdd = [qdd[0], qdd[1], qdd[2]];
    check_output(&qdd, &["zdd", "betadd", "gammadd"])?;
    Ok(ForwardOutput { qdd, mass_matrix: m, bias: h })
}


/// Every design output of one state (MODEL.md sections 6, 11 and 12): the motion outputs,
/// the joint reactions and, when `p` has a `[hydraulics]` table, the hydraulic quantities (NaN
/// otherwise; and the margins are NaN without a supply pressure).
pub fn design_outputs(p: &Params, s: &State) -> Result<rps3_model::DesignOutput, EvalError> {
    let motion = inverse_dynamics(p, s)?;
    let reactions = joint_reactions(p, s)?;
    let hydraulics = p.hydraulics().map_or(
        rps3_model::HydraulicOutput::from_array(&[f64::NAN; rps3_model::N_HYDRAULIC_OUT]),
        |h| h.evaluate(&motion.force, &motion.leg_rate),
    );
    Ok(rps3_model::DesignOutput { motion, reactions, hydraulics })
}

impl Chain {
    /// The pose checks shared by all engines (`rps3_model::check_pose`): the workspace of
    /// MODEL.md section 14 at the pose `q` this chain was evaluated at.
    pub fn check(&self, p: &Params, q: &[f64; 3]) -> Result<(), EvalError> {
        check_pose(p.workspace(), q, self.det_ja, &self.leg_len)
    }
}
