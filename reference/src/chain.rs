//! The chain of MODEL.md sections 2 to 6, evaluated for one state.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3};
use rps3_model::{InverseOutput, Params, State};


use crate::dual::{Dual, Real};

type V3<S> = Vector3<S>;
type V3D<S> = Vector3<Dual<S>>;
type M3<S> = Matrix3<S>;
type M3D<S> = Matrix3<Dual<S>>;
type M63<S> = SMatrix<S, 6, 3>;
type V6<S> = SVector<S, 6>;

/// Which loads enter the wrenches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loads {
    /// Inertia, gravity and the external wrench: the physical forces.
    All,
    /// Inertia only (no gravity, no external wrench): used to read off M = dF/dqdd.
    InertialOnly,
}

/// Every intermediate of the chain for one state, kept for tests and diagnostics; generic
/// over the scalar (`f64`, or dual numbers for exact partial derivatives).
#[derive(Debug, Clone)]
pub struct ChainOf<S: Real> {
    pub rot: M3<S>,
    /// Platform position P = (x, y, z) and its velocity V_B and acceleration a_B.
    pub pos: V3<S>,
    pub vel: V3<S>,
    pub acc: V3<S>,
    /// Platform angular velocity w_B and acceleration e_B.
    pub omega: V3<S>,
    pub alpha: V3<S>,
    pub j1a: SMatrix<S, 3, 6>,
    pub j2a: M63<S>,
    pub ja: M3<S>,
    pub det_ja: S,
    /// J̄ = J2A JA^-1 (zero when JA is singular; [`Chain::check`] rejects that pose).
    pub jbar: M63<S>,
    pub leg_len: [S; 3],
    pub leg_rate: [S; 3],
    pub leg_acc: [S; 3],
    /// Unit leg directions s_i and platform lever arms r_i = R b_i (in A).
    pub s: [V3<S>; 3],
    pub r: [V3<S>; 3],
    pub leg_omega: [V3<S>; 3],
    pub leg_alpha: [V3<S>; 3],
    pub jc: [Matrix6<S>; 3],
    pub jp: [Matrix6<S>; 3],
    /// Wrenches (force; torque) of the platform, the cylinders and the pistons.
    pub w_b: V6<S>,
    pub w_c: [V6<S>; 3],
    pub w_p: [V6<S>; 3],
    pub force: V3<S>,
}

/// The chain in plain numbers.
pub type Chain = ChainOf<f64>;

fn value<S: Real>(v: &V3D<S>) -> V3<S> {
    v.map(|x| x.v)
}

fn rate<S: Real>(v: &V3D<S>) -> V3<S> {
    v.map(|x| x.d)
}

fn constant<S: Real>(a: &[f64; 3]) -> V3D<S> {
    V3D::new(Dual::c(a[0]), Dual::c(a[1]), Dual::c(a[2]))
}

fn scale<S: Real>(k: Dual<S>, v: &V3D<S>) -> V3D<S> {
    v.map(|x| k * x)
}

fn skew<S: Real>(v: &V3<S>) -> M3<S> {
    let z = S::zero();
    M3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}

/// The 6x6 matrix [[a, b], [c, d]] from four 3x3 blocks.
fn blocks<S: Real>(a: M3<S>, b: M3<S>, c: M3<S>, d: M3<S>) -> Matrix6<S> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&d);
    m
}

fn wrench<S: Real>(f: V3<S>, n: V3<S>) -> V6<S> {
    V6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}

fn lift<S: Real>(a: &[f64; 3]) -> V3<S> {
    V3::new(S::c(a[0]), S::c(a[1]), S::c(a[2]))
}

/// det and inverse of a 3x3 matrix by cofactors (any scalar); `None` when singular.
pub(crate) fn det_inverse<S: Real>(m: &M3<S>) -> (S, Option<M3<S>>) {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[(r1, k1)] * m[(r2, k2)] - m[(r1, k2)] * m[(r2, k1)]
    };
    let cof = M3::from_fn(c);
    let det = m[(0, 0)] * cof[(0, 0)] + m[(0, 1)] * cof[(0, 1)] + m[(0, 2)] * cof[(0, 2)];
    let inv = (det.re() != 0.0).then(|| cof.transpose() / det);
    (det, inv)
}

impl<S: Real> ChainOf<S> {
    /// Evaluates the chain at a state given as scalars of any kind. The result may describe
    /// a singular pose; callers check it before trusting the forces.
    pub fn evaluate_at(params: &Params, q: [S; 3], qd: [S; 3], qdd: [S; 3], loads: Loads) -> ChainOf<S> {
        let p = params.get();
        // Dual inputs: q carries qd as its rate, qd carries qdd.
        let [z, beta, gamma] = [0, 1, 2].map(|i| Dual::new(q[i], qd[i]));
        let qd = [0, 1, 2].map(|i| Dual::new(qd[i], qdd[i]));
        let (sb, cb, sg, cg) = (beta.sin(), beta.cos(), gamma.sin(), gamma.cos());
        let zero = Dual::<S>::c(0.0);
        let one = Dual::<S>::c(1.0);

        // Section 2: R = Ry(beta) Rx(gamma); x, y from the revolute constraints.
        let rot_d = M3D::new(cb, sb * sg, sb * cg, zero, cg, -sg, -sb, cb * sg, cb * cg);
        let (a1, b1, a2, b2) = (&p.legs[0].base, &p.legs[0].platform, &p.legs[1].base, &p.legs[1].platform);
        let b1x = Dual::<S>::c(b1[0]);
        let b1y = Dual::c(b1[1]);
        let b1z = Dual::c(b1[2]);
        let b2y = Dual::c(b2[1]);
        let b2z = Dual::c(b2[2]);
        let x = Dual::c(a1[0]) - (cb * b1x + sb * sg * b1y + sb * cg * b1z);
        let y = Dual::c(a2[1]) - (cg * b2y - sg * b2z);
        let pos_d = V3D::new(x, y, z);

        // Section 3: J2A (exact partials of x and y), twist = J2A qd.
        let dx_db = -(-sb * b1x + cb * sg * b1y + cb * cg * b1z);
        let dx_dg = -(sb * cg * b1y - sb * sg * b1z);
        let dy_dg = sg * b2y + cg * b2z;
        #[rustfmt::skip]
        let j2a_d = SMatrix::<Dual<S>, 6, 3>::from_row_slice(&[
            zero, dx_db, dx_dg,
            zero, zero,  dy_dg,
            one,  zero,  zero,
            zero, zero,  cb,
            zero, one,   zero,
            zero, zero,  -sb,
        ]);
        let twist = j2a_d * SVector::<Dual<S>, 3>::new(qd[0], qd[1], qd[2]);
        let vel_d = V3D::new(twist[0], twist[1], twist[2]);
        let omega_d = V3D::new(twist[3], twist[4], twist[5]);

        let rot = rot_d.map(|x| x.v);
        let j2a = j2a_d.map(|x| x.v);
        let omega = value(&omega_d);

        // Per leg: positions, rates, leg angular velocities, com velocities (all dual).
        let mut j1a = SMatrix::<S, 3, 6>::zeros();
        let mut leg_len = [S::zero(); 3];
        let mut leg_rate = [S::zero(); 3];
        let mut leg_acc = [S::zero(); 3];
        let mut s_dir = [V3::zeros(); 3];
        let mut r_arm = [V3::zeros(); 3];
        let mut leg_omega = [V3::zeros(); 3];
        let mut leg_alpha = [V3::zeros(); 3];
        let mut acc_c = [V3::zeros(); 3];
        let mut acc_p = [V3::zeros(); 3];
        let hc = Dual::<S>::c(p.cylinder.com);
        let hp = Dual::<S>::c(p.piston.com);
        for i in 0..3 {
            let leg = &p.legs[i];
            let r = rot_d * constant(&leg.platform);
            let l_vec = pos_d + r - constant(&leg.base);
            let l = l_vec.dot(&l_vec).sqrt();
            let s_i = scale(Dual::<S>::c(1.0) / l, &l_vec);
            let v_bi = vel_d + omega_d.cross(&r);
            let ld = s_i.dot(&v_bi);
            let w_i = scale(Dual::<S>::c(1.0) / l, &s_i.cross(&v_bi));
            let w_x_s = w_i.cross(&s_i);
            let v_ci = scale(hc, &w_x_s);
            let v_pi = scale(l - hp, &w_x_s) + scale(ld, &s_i);

            let (sv, rv) = (value(&s_i), value(&r));
            let rxs = rv.cross(&sv);
            j1a.set_row(i, &nalgebra::RowSVector::<S, 6>::from_row_slice(&[sv.x, sv.y, sv.z, rxs.x, rxs.y, rxs.z]));
            leg_len[i] = l.v;
            leg_rate[i] = ld.v;
            leg_acc[i] = ld.d;
            s_dir[i] = sv;
            r_arm[i] = rv;
            leg_omega[i] = value(&w_i);
            leg_alpha[i] = rate(&w_i);
            acc_c[i] = rate(&v_ci);
            acc_p[i] = rate(&v_pi);
        }

        // JA, J̄ = J2A JA^-1.
        let ja = j1a * j2a;
        let (det_ja, inv) = det_inverse(&ja);
        let jbar = inv.map_or(M63::zeros(), |inv| j2a * inv);

        // J_ci, J_pi (paper 4-24, 4-25).
        let mut jc = [Matrix6::zeros(); 3];
        let mut jp = [Matrix6::zeros(); 3];
        for i in 0..3 {
            let (l, sm, xm) = (leg_len[i], skew(&s_dir[i]), skew(&r_arm[i]));
            let (h_c, h_p) = (S::c(p.cylinder.com), S::c(p.piston.com));
            let s2 = sm * sm;
            jc[i] = blocks(s2 * -h_c, s2 * xm * h_c, sm, -sm * xm) / l;
            jp[i] = blocks(M3::identity() + s2 * (h_p / l), -(xm + s2 * xm * (h_p / l)), sm / l, -sm * xm / l);
        }

        // Section 5: Newton-Euler wrenches.
        let (g, fw, nw) = match loads {
            Loads::All => (
                lift(&p.gravity),
                rot * lift(&p.platform.external_force),
                rot * lift(&p.platform.external_torque),
            ),
            Loads::InertialOnly => (V3::zeros(), V3::zeros(), V3::zeros()),
        };
        let acc = rate(&vel_d);
        let alpha = rate(&omega_d);
        let ib = M3::from_fn(|r, c| S::c(p.platform.inertia[r][c]));
        let ia = rot * ib * rot.transpose();
        let m_b = S::c(p.platform.mass);
        let w_b = wrench(acc * -m_b + g * m_b + fw, -(ia * alpha) - omega.cross(&(ia * omega)) + nw);
        let part_wrench = |mass: f64, it: f64, iax: f64, acc: V3<S>, s: V3<S>, w: V3<S>, e: V3<S>| {
            let (mass, it, iax) = (S::c(mass), S::c(it), S::c(iax));
            let ss = s * s.transpose();
            let inertia = (M3::identity() - ss) * it + ss * iax;
            wrench(acc * -mass + g * mass, -(inertia * e) - w.cross(&(inertia * w)))
        };
        let (cyl, pis) = (&p.cylinder, &p.piston);
        let w_c = [0, 1, 2].map(|i| {
            part_wrench(cyl.mass, cyl.inertia_transverse, cyl.inertia_axial, acc_c[i], s_dir[i], leg_omega[i], leg_alpha[i])
        });
        let w_p = [0, 1, 2].map(|i| {
            part_wrench(pis.mass, pis.inertia_transverse, pis.inertia_axial, acc_p[i], s_dir[i], leg_omega[i], leg_alpha[i])
        });

        // Section 6: improved virtual work.
        let mut f = -jbar.transpose() * w_b;
        for i in 0..3 {
            let jbar_c = jc[i] * jbar;
            let jbar_p = jp[i] * jbar;
            f -= jbar_c.transpose() * w_c[i] + jbar_p.transpose() * w_p[i];
        }

        ChainOf {
            rot,
            pos: value(&pos_d),
            vel: value(&vel_d),
            acc,
            omega,
            alpha,
            j1a,
            j2a,
            ja,
            det_ja,
            jbar,
            leg_len,
            leg_rate,
            leg_acc,
            s: s_dir,
            r: r_arm,
            leg_omega,
            leg_alpha,
            jc,
            jp,
            w_b,
            w_c,
            w_p,
            force: f,
        }
    }

}

impl Chain {
    /// Evaluates the chain. The result may describe a singular pose; callers check it
    /// with [`Chain::check`] before trusting the forces.
    pub fn evaluate(params: &Params, s: &State, loads: Loads) -> Chain {
        ChainOf::evaluate_at(params, s.q, s.qd, s.qdd, loads)
    }

    /// The per-state output of inverse dynamics.
    pub fn output(&self) -> InverseOutput {
        InverseOutput {
            force: [self.force[0], self.force[1], self.force[2]],
            leg_len: self.leg_len,
            leg_rate: self.leg_rate,
            leg_acc: self.leg_acc,
            x: self.pos.x,
            y: self.pos.y,
            xd: self.vel.x,
            yd: self.vel.y,
            det_ja: self.det_ja,
        }
    }
}
