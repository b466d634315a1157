//! The linearization of MODEL.md section 13 by dual numbers: the chain evaluated on
//! `Dual<f64>` scalars (time derivatives inside, one direction of the state or the input
//! outside) gives exact partial derivatives; no finite differences, and none of the
//! generator's identities (the forward dynamics is differentiated as a whole).

use rps3_model::{EvalError, InverseJacobians, Linearization, Params, State};

use crate::chain::{det_inverse, ChainOf, Loads};
use crate::dual::{Dual, Real};

/// `dF/dq`, `dF/dqd` and `M = dF/dqdd` at a state (checked like `inverse_dynamics`).
pub fn inverse_jacobians(p: &Params, s: &State) -> Result<InverseJacobians, EvalError> {
    crate::inverse_dynamics(p, s)?;
    let mut j = InverseJacobians::default();
    for dir in 0..9 {
        let seed = |k: usize, block: usize, v: f64| Dual::new(v, if dir == 3 * block + k { 1.0 } else { 0.0 });
        let q = [0, 1, 2].map(|k| seed(k, 0, s.q[k]));
        let qd = [0, 1, 2].map(|k| seed(k, 1, s.qd[k]));
        let qdd = [0, 1, 2].map(|k| seed(k, 2, s.qdd[k]));
        let c = ChainOf::<Dual>::evaluate_at(p, q, qd, qdd, Loads::All);
        let m = match dir / 3 {
            0 => &mut j.df_dq,
            1 => &mut j.df_dqd,
            _ => &mut j.mass_matrix,
        };
        for (i, row) in m.iter_mut().enumerate() {
            row[dir % 3] = c.force[i].d;
        }
    }
    Ok(j)
}

/// The forward dynamics `qdd = M^-1 (u - h)` on any scalar: M column by column from unit
/// accelerations at rest without loads, h from qdd = 0 (as `mass_and_bias` does).
fn forward_of<S: Real>(p: &Params, q: [S; 3], qd: [S; 3], u: [S; 3]) -> Option<[S; 3]> {
    let zero = [S::zero(); 3];
    let h = ChainOf::evaluate_at(p, q, qd, zero, Loads::All).force;
    let mut m = nalgebra::Matrix3::<S>::zeros();
    for j in 0..3 {
        let mut e = zero;
        e[j] = S::one();
        let col = ChainOf::evaluate_at(p, q, zero, e, Loads::InertialOnly).force;
        for i in 0..3 {
            m[(i, j)] = col[i];
        }
    }
    let (_, inv) = det_inverse(&m);
    let qdd = inv? * nalgebra::Vector3::new(u[0] - h[0], u[1] - h[1], u[2] - h[2]);
    Some([qdd[0], qdd[1], qdd[2]])
}

/// `A = df/dx` and `B = df/du` of `xdot = (qd, M^-1 (u - h))` at `x = (q, qd)`, `u = force`
/// (checked like `forward_dynamics`).
pub fn linearize(p: &Params, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<Linearization, EvalError> {
    crate::forward_dynamics(p, q, qd, force)?;
    let mut lin = Linearization::default();
    for r in 0..3 {
        lin.a[r][3 + r] = 1.0;
    }
    for dir in 0..9 {
        let seed = |k: usize, block: usize, v: f64| Dual::new(v, if dir == 3 * block + k { 1.0 } else { 0.0 });
        let qs = [0, 1, 2].map(|k| seed(k, 0, q[k]));
        let qds = [0, 1, 2].map(|k| seed(k, 1, qd[k]));
        let us = [0, 1, 2].map(|k| seed(k, 2, force[k]));
        let qdd = forward_of(p, qs, qds, us).ok_or(EvalError::SingularMass { det_m: 0.0 })?;
        for r in 0..3 {
            if dir < 6 {
                lin.a[3 + r][dir] = qdd[r].d;
            } else {
                lin.b[3 + r][dir - 6] = qdd[r].d;
            }
        }
    }
    Ok(lin)
}
