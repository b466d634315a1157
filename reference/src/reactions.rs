//! The joint reactions of MODEL.md section 11, by the 12x12 linear solve the section writes
//! down: the equilibrium of the platform (6 equations), of each piston along its axis and of
//! each whole leg about its revolute axis (3 + 3), in the unknowns f_S,1..3 and F. Independent
//! of the generator, which reaches the same reactions in closed form.

use nalgebra::{SMatrix, SVector, Vector3};
use rps3_model::{EvalError, Params, Reactions, State};

use crate::chain::{Chain, Loads};

type V3 = Vector3<f64>;

fn skew(v: &V3) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The revolute axes of MODEL.md section 1: global X for leg 1, global Y for legs 2 and 3.
pub const REVOLUTE_AXES: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

/// The reactions of an evaluated chain, and the actuator forces the 12x12 solve gives (equal
/// to section 6's to rounding; a test checks it). `Err` when the system is singular.
pub fn solve(p: &Params, c: &Chain) -> Result<(Reactions, [f64; 3]), EvalError> {
    let f = p.get();
    let (h_c, h_p) = (f.cylinder.com, f.piston.com);
    let force = |w: &SVector<f64, 6>| V3::new(w[0], w[1], w[2]);
    let torque = |w: &SVector<f64, 6>| V3::new(w[3], w[4], w[5]);
    let mut a = SMatrix::<f64, 12, 12>::zeros();
    let mut b = SVector::<f64, 12>::zeros();
    // Platform: sum f_S,i = W_B,force; sum r_i x f_S,i = W_B,torque.
    for i in 0..3 {
        let rx = skew(&c.r[i]);
        for k in 0..3 {
            a[(k, 3 * i + k)] = 1.0;
            for m in 0..3 {
                a[(3 + k, 3 * i + m)] = rx[(k, m)];
            }
        }
    }
    b.fixed_rows_mut::<3>(0).copy_from(&force(&c.w_b));
    b.fixed_rows_mut::<3>(3).copy_from(&torque(&c.w_b));
    let mut lever_torque = [V3::zeros(); 3];
    for i in 0..3 {
        let (s, l) = (c.s[i], c.leg_len[i]);
        let u = V3::from(REVOLUTE_AXES[i]);
        // Piston along its axis: F_i = -s_i . (W_pi,force + f_S,i).
        for k in 0..3 {
            a[(6 + i, 3 * i + k)] = s[k];
        }
        a[(6 + i, 9 + i)] = 1.0;
        b[6 + i] = -s.dot(&force(&c.w_p[i]));
        // Whole leg about its revolute axis.
        let t = torque(&c.w_c[i]) + torque(&c.w_p[i]) + (h_c * s).cross(&force(&c.w_c[i]))
            + ((l - h_p) * s).cross(&force(&c.w_p[i]));
        let row = u.transpose() * skew(&(l * s));
        for k in 0..3 {
            a[(9 + i, 3 * i + k)] = row[k];
        }
        b[9 + i] = -u.dot(&t);
        lever_torque[i] = t;
    }
    let x = a.lu().solve(&b).ok_or(EvalError::Singular { det_ja: c.det_ja })?;
    let mut r = Reactions::default();
    for i in 0..3 {
        let f_s = V3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        let f_r = -(force(&c.w_c[i]) + force(&c.w_p[i]) + f_s);
        let n_r = -(lever_torque[i] + (c.leg_len[i] * c.s[i]).cross(&f_s));
        r.f_s[i] = f_s.into();
        r.f_r[i] = f_r.into();
        r.n_r[i] = n_r.into();
    }
    Ok((r, [x[9], x[10], x[11]]))
}

/// The joint reactions of one state, checked like [`crate::inverse_dynamics`].
pub fn joint_reactions(p: &Params, s: &State) -> Result<Reactions, EvalError> {
    crate::inverse_dynamics(p, s)?;
    let c = Chain::evaluate(p, s, Loads::All);
    let (r, _) = solve(p, &c)?;
    rps3_model::check_output(&r.to_array(), &rps3_model::REACTION_NAMES)?;
    Ok(r)
}
