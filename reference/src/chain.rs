//! The chain of MODEL.md sections 2 to 6, evaluated for one state.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3};
use rps3_model::{InverseOutput, Params, State};

use crate::dual::Dual;

type V3 = Vector3<f64>;
type V3D = Vector3<Dual>;
type M3 = Matrix3<f64>;
type M3D = Matrix3<Dual>;
type M63 = SMatrix<f64, 6, 3>;
type V6 = SVector<f64, 6>;

/// Which loads enter the wrenches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loads {
    /// Inertia, gravity and the external wrench: the physical forces.
    All,
    /// Inertia only (no gravity, no external wrench): used to read off M = dF/dqdd.
    InertialOnly,
}

/// Every intermediate of the chain for one state, kept for tests and diagnostics.
#[derive(Debug, Clone)]
pub struct Chain {
    pub rot: M3,
    /// Platform position P = (x, y, z) and its velocity V_B and acceleration a_B.
    pub pos: V3,
    pub vel: V3,
    pub acc: V3,
    /// Platform angular velocity w_B and acceleration e_B.
    pub omega: V3,
    pub alpha: V3,
    pub j1a: SMatrix<f64, 3, 6>,
    pub j2a: M63,
    pub ja: M3,
    pub det_ja: f64,
    /// J̄ = J2A JA^-1 (zero when JA is singular; [`Chain::check`] rejects that pose).
    pub jbar: M63,
    pub leg_len: [f64; 3],
    pub leg_rate: [f64; 3],
    pub leg_acc: [f64; 3],
    /// Unit leg directions s_i and platform lever arms r_i = R b_i (in A).
    pub s: [V3; 3],
    pub r: [V3; 3],
    pub leg_omega: [V3; 3],
    pub leg_alpha: [V3; 3],
    pub jc: [Matrix6<f64>; 3],
    pub jp: [Matrix6<f64>; 3],
    /// Wrenches (force; torque) of the platform, the cylinders and the pistons.
    pub w_b: V6,
    pub w_c: [V6; 3],
    pub w_p: [V6; 3],
    pub force: V3,
}

fn value(v: &V3D) -> V3 {
    v.map(|x| x.v)
}

fn rate(v: &V3D) -> V3 {
    v.map(|x| x.d)
}

fn constant(a: &[f64; 3]) -> V3D {
    V3D::new(Dual::c(a[0]), Dual::c(a[1]), Dual::c(a[2]))
}

fn scale(k: Dual, v: &V3D) -> V3D {
    v.map(|x| k * x)
}

fn skew(v: &V3) -> M3 {
    M3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The 6x6 matrix [[a, b], [c, d]] from four 3x3 blocks.
fn blocks(a: M3, b: M3, c: M3, d: M3) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&d);
    m
}

fn wrench(f: V3, n: V3) -> V6 {
    V6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}

impl Chain {
    /// Evaluates the chain. The result may describe a singular pose; callers check it
    /// with [`Chain::check`] before trusting the forces.
    pub fn evaluate(params: &Params, s: &State, loads: Loads) -> Chain {
        let p = params.get();
        // Dual inputs: q carries qd as its rate, qd carries qdd.
        let [z, beta, gamma] = [0, 1, 2].map(|i| Dual::new(s.q[i], s.qd[i]));
        let qd = [0, 1, 2].map(|i| Dual::new(s.qd[i], s.qdd[i]));
        let (sb, cb, sg, cg) = (beta.sin(), beta.cos(), gamma.sin(), gamma.cos());
        let zero = Dual::c(0.0);
        let one = Dual::c(1.0);

        // Section 2: R = Ry(beta) Rx(gamma); x, y from the revolute constraints.
        let rot_d = M3D::new(cb, sb * sg, sb * cg, zero, cg, -sg, -sb, cb * sg, cb * cg);
        let (a1, b1, a2, b2) = (&p.legs[0].base, &p.legs[0].platform, &p.legs[1].base, &p.legs[1].platform);
        let b1x = Dual::c(b1[0]);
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
        let j2a_d = SMatrix::<Dual, 6, 3>::from_row_slice(&[
            zero, dx_db, dx_dg,
            zero, zero,  dy_dg,
            one,  zero,  zero,
            zero, zero,  cb,
            zero, one,   zero,
            zero, zero,  -sb,
        ]);
        let twist = j2a_d * SVector::<Dual, 3>::new(qd[0], qd[1], qd[2]);
        let vel_d = V3D::new(twist[0], twist[1], twist[2]);
        let omega_d = V3D::new(twist[3], twist[4], twist[5]);

        let rot = rot_d.map(|x| x.v);
        let j2a = j2a_d.map(|x| x.v);
        let omega = value(&omega_d);

        // Per leg: positions, rates, leg angular velocities, com velocities (all dual).
        let mut j1a = SMatrix::<f64, 3, 6>::zeros();
        let mut leg_len = [0.0; 3];
        let mut leg_rate = [0.0; 3];
        let mut leg_acc = [0.0; 3];
        let mut s_dir = [V3::zeros(); 3];
        let mut r_arm = [V3::zeros(); 3];
        let mut leg_omega = [V3::zeros(); 3];
        let mut leg_alpha = [V3::zeros(); 3];
        let mut acc_c = [V3::zeros(); 3];
        let mut acc_p = [V3::zeros(); 3];
        let hc = Dual::c(p.cylinder.com);
        let hp = Dual::c(p.piston.com);
        for i in 0..3 {
            let leg = &p.legs[i];
            let r = rot_d * constant(&leg.platform);
            let l_vec = pos_d + r - constant(&leg.base);
            let l = l_vec.dot(&l_vec).sqrt();
            let s_i = scale(Dual::c(1.0) / l, &l_vec);
            let v_bi = vel_d + omega_d.cross(&r);
            let ld = s_i.dot(&v_bi);
            let w_i = scale(Dual::c(1.0) / l, &s_i.cross(&v_bi));
            let w_x_s = w_i.cross(&s_i);
            let v_ci = scale(hc, &w_x_s);
            let v_pi = scale(l - hp, &w_x_s) + scale(ld, &s_i);

            let (sv, rv) = (value(&s_i), value(&r));
            let rxs = rv.cross(&sv);
            j1a.set_row(i, &nalgebra::RowSVector::<f64, 6>::from_row_slice(&[sv.x, sv.y, sv.z, rxs.x, rxs.y, rxs.z]));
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
        let det_ja = ja.determinant();
        let jbar = ja.try_inverse().map_or(M63::zeros(), |inv| j2a * inv);

        // J_ci, J_pi (paper 4-24, 4-25).
        let mut jc = [Matrix6::zeros(); 3];
        let mut jp = [Matrix6::zeros(); 3];
        for i in 0..3 {
            let (l, sm, xm) = (leg_len[i], skew(&s_dir[i]), skew(&r_arm[i]));
            let (h_c, h_p) = (p.cylinder.com, p.piston.com);
            let s2 = sm * sm;
            jc[i] = blocks(-h_c * s2, h_c * s2 * xm, sm, -sm * xm) / l;
            jp[i] = blocks(
                M3::identity() + (h_p / l) * s2,
                -(xm + (h_p / l) * s2 * xm),
                sm / l,
                -sm * xm / l,
            );
        }

        // Section 5: Newton-Euler wrenches.
        let (g, fw, nw) = match loads {
            Loads::All => (
                V3::from(p.gravity),
                rot * V3::from(p.platform.external_force),
                rot * V3::from(p.platform.external_torque),
            ),
            Loads::InertialOnly => (V3::zeros(), V3::zeros(), V3::zeros()),
        };
        let acc = rate(&vel_d);
        let alpha = rate(&omega_d);
        let ib = M3::from_fn(|r, c| p.platform.inertia[r][c]);
        let ia = rot * ib * rot.transpose();
        let m_b = p.platform.mass;
        let w_b = wrench(-m_b * acc + m_b * g + fw, -ia * alpha - omega.cross(&(ia * omega)) + nw);
        let part_wrench = |mass: f64, it: f64, iax: f64, acc: V3, s: V3, w: V3, e: V3| {
            let ss = s * s.transpose();
            let inertia = it * (M3::identity() - ss) + iax * ss;
            wrench(-mass * acc + mass * g, -inertia * e - w.cross(&(inertia * w)))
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

        Chain {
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
