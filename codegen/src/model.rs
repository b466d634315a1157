//! The 3-RPS model of MODEL.md sections 2 to 7, built symbolically.
//!
//! Parameters and state are symbols, so one kernel serves every validated parameter set.
//! The chain is evaluated in the cheap order, which is the same mathematics as the paper's:
//!
//! * `J̄ci = Jci J̄` and `J̄pi = Jpi J̄` (6x3) are never formed. Since
//!   `J̄ci^T W = J̄^T (Jci^T W)`, the kernel maps the 6-vector
//!   `G = W_B + sum_i (Jci^T W_ci + Jpi^T W_pi)` to `H = J2A^T G` and then
//!   `F = -J̄^T G = -JA^-T H`, with `JA^-T = cof(JA) / det JA` (one division). Each leg's
//!   share of G is a wrench `[w; r_i x w]` at its platform joint (below), and
//!   `J2A^T [w; r_i x w] = Jpa_i^T w` with `Jpa_i = dp_ai/dq`, whose row across the leg's
//!   plane is zero: H takes the legs' shares as `sum_i Jpa_i^T w_i` and J2A^T only for
//!   the platform's own wrench.
//! * With `S = skew(s_i)`, `X = skew(r_i)`, `S^T = -S`, `X^T = -X`, MODEL.md 3 gives
//!   `Jci^T [f; n] = [u; r_i x u]` with `u = -(h_c S^2 f + S n) / l_i`, and
//!   `Jpi^T [f; n] = [v; r_i x v]` with `v = f + (h_p/l_i) S^2 f - S n / l_i`. The sum of
//!   the two leg terms is therefore `[w; r_i x w]` with
//!   `w = f_p + (1/l_i) s_i x (s_i x (h_p f_p - h_c f_c) - (n_c + n_p))`, which the chain
//!   forms in an equivalent compact form that needs neither du_i/dt nor ldd_i
//!   ([`leg_wrench`]).
//! * The leg's angular velocity `w_i = s_i x V_bi / l_i` is orthogonal to `s_i`, so the
//!   axisymmetric inertias act on it as `It w_i` and the gyroscopic terms
//!   `w_i x (I w_i) = (Ia - It)(s_i . w_i)(w_i x s_i)` vanish exactly. For the same reason
//!   `s_i x (n_c + n_p) = -(It_c + It_p) s_i x e_i`: the axial inertias drop out of F.
//! * The platform's inertial torque is formed in frame B: `I_A e = R I_B R^T e`, with the
//!   body-frame angular velocity `R^T w_B = (gd, cg bd, -sg bd)` and its exact derivative
//!   `R^T e_B` (`d/dt (R^T w_B) = R^T e_B`, because `Rdot^T w_B = -(R^T w_B) x (R^T w_B) = 0`).
//!
//! All accelerations are total time derivatives of the velocity expressions, taken on the
//! graph ([`crate::diff`]); there are no finite differences.

use crate::dag::{Graph, NodeId, SymId};
use crate::diff::{differentiate, substitute, Partial, PartialWithKnown, TimeDerivative};
use crate::kernel::{Input, Kernel, Output};
use crate::matrix::{self as mx, Mat3, Mat6x3, Vec3};

/// The layouts (parameters, state, outputs) are the model crate's declarations, generic over
/// the element type: the kernels are built from `ParamFile<NodeId>` and return
/// `InverseOutput<NodeId>` / `ForwardKernelOutput<NodeId>`, so the output order is the
/// names' order by construction. (Without its file readers, the model crate costs the
/// proc-macro nothing.)
pub use rps3_model::{FORWARD_OUT_NAMES, INVERSE_OUT_NAMES, N_PARAMS, PARAM_NAMES, STATE_NAMES};
use rps3_model::{
    jacobian_names, linearization_names, ForwardKernelOutput, ForwardOutput, InverseJacobians, InverseOutput,
    Linearization, ParamFile, Reactions, REACTION_NAMES,
};

/// How the model reads its parameter symbols.
struct P(ParamFile<NodeId>);

impl P {
    fn gravity(&self) -> Vec3 {
        self.0.gravity
    }
    fn platform_mass(&self) -> NodeId {
        self.0.platform.mass
    }
    fn platform_inertia(&self) -> Mat3 {
        self.0.platform.inertia
    }
    fn external_force(&self) -> Vec3 {
        self.0.platform.external_force
    }
    fn external_torque(&self) -> Vec3 {
        self.0.platform.external_torque
    }
    /// (mass, com distance, transverse inertia) of the cylinder (0) or piston (1).
    fn part(&self, k: usize) -> (NodeId, NodeId, NodeId) {
        let part = if k == 0 { &self.0.cylinder } else { &self.0.piston };
        (part.mass, part.com, part.inertia_transverse)
    }
    /// `a_i`. For leg 3 the y-component is leg 2's: validated parameters satisfy the
    /// geometry requirement `a_2y = a_3y` (MODEL.md section 1, to 1e-12 m), and reading one
    /// value for both makes `L_3y = 0` structurally, as it is in exact arithmetic.
    fn base(&self, leg: usize) -> Vec3 {
        let mut v = self.0.legs[leg].base;
        if leg == 2 {
            v[1] = self.0.legs[1].base[1];
        }
        v
    }
    /// `b_i`; for leg 3, `b_3y = b_2y` and `b_3z = b_2z` are read from leg 2 (see `base`).
    fn platform(&self, leg: usize) -> Vec3 {
        let mut v = self.0.legs[leg].platform;
        if leg == 2 {
            v[1] = self.0.legs[1].platform[1];
            v[2] = self.0.legs[1].platform[2];
        }
        v
    }
}

/// What the joint reactions need of one leg (nodes the chain already has).
#[derive(Clone, Copy)]
pub struct LegTerms {
    pub r: Vec3,
    pub s: Vec3,
    pub l: NodeId,
    /// d/dt (w_i x s_i): the cylinder's centre of mass accelerates at h_c du.
    pub du: Vec3,
    /// W_pi,force = m_p (g - a_pi).
    pub f_p: Vec3,
}

/// What the joint reactions need of the platform and the parameters.
pub struct DesignTerms {
    pub legs: Vec<LegTerms>,
    /// W_B,force (in A).
    pub f_b: Vec3,
    /// (cos beta, sin beta, cos gamma, sin gamma), which give R ([`rotate`]), and the
    /// platform torque in frame B (W_B,torque = R n_body).
    pub trig: [NodeId; 4],
    pub n_body: Vec3,
    pub params: ParamFile<NodeId>,
}

/// Everything the inverse dynamics computes, as nodes of one graph.
pub struct Chain {
    pub out: InverseOutput<NodeId>,
    pub design: DesignTerms,
    /// `H = J2A^T G`, the summed wrenches mapped to the generalized coordinates (the
    /// platform torque's share included), and JA, with `along_s` the factors sigma_i of the
    /// legs' shares along s_i left out of G ([`Axial::InForce`]; zero otherwise): the forces
    /// solve `JA^T (F - sigma) = -H` (a share `-sigma_i s_i` maps to `-sigma_i JA_i^T`), so
    /// `F = -JA^-T H + sigma`. With a load u on the legs ([`Axial::Loaded`]), H is the whole
    /// generalized wrench plus `JA^T u`, and `out.force` is `F - u`.
    pub generalized: Vec3,
    pub along_s: Vec3,
    pub ja: Mat3,
    /// Position-level nodes `x(q)` with their exact first and second time derivatives
    /// `(x, dx/dt, d2x/dt2)`: x and y, and per leg the length, the axis (s_i, u_i, du_i) and
    /// the platform joint (p_ai, V_ai, a_ai). For such a node `d(dx/dt)/dqd_j = dx/dq_j`,
    /// `d(d2x/dt2)/dqd_j = 2 d(dx/dt)/dq_j` and `d(d2x/dt2)/dqdd_j = dx/dq_j`.
    pub rates: Vec<[NodeId; 3]>,
    /// `K = dH/dqdd` (H is affine in qdd), in closed form: see [`inertia_matrix`].
    pub inertia: Mat3,
    /// Per leg, the platform joint and its partials along q, `(p_ai, dp_ai/dq)`
    /// ([`joint_jacobian`]).
    pub joints: Vec<(Vec3, Mat3)>,
    /// Vectors fixed in the platform, `R b` (the arms r_i and the external force R f_ext),
    /// with their partials along q: `d(R b)/dq_j = (Jw e_j) x R b` ([`rotated_partials`]).
    pub rotated: Vec<(Vec3, Mat3)>,
    /// `-JA^-T = cof(JA) (-1 / det JA)` as its two factors ([`Chain::neg_ja_inv_t`]).
    pub ja_cofactor: Mat3,
    pub neg_inv_det_ja: NodeId,
    /// The known time derivatives used (node, its derivative), for the test that checks
    /// each against the plain differentiation rules.
    pub known: Vec<(NodeId, NodeId)>,
}

/// Symbols of the state, in [`STATE_NAMES`] order.
pub struct StateSyms {
    pub ids: [SymId; 9],
    pub nodes: [NodeId; 9],
}

pub fn param_symbols(g: &mut Graph) -> Vec<SymId> {
    (0..N_PARAMS).map(|i| g.sym_id(&format!("p{i}"))).collect()
}

pub fn state_symbols(g: &mut Graph) -> StateSyms {
    let ids = STATE_NAMES.map(|n| g.sym_id(n));
    let nodes = ids.map(|s| g.sym_node(s));
    StateSyms { ids, nodes }
}

/// `d/dt q = qd`, `d/dt qd = qdd`.
pub fn time_seed(s: &StateSyms) -> TimeDerivative {
    TimeDerivative {
        pairs: (0..6).map(|k| (s.ids[k], s.ids[k + 3])).collect(),
        known: Vec::new(),
    }
}

fn dt3(g: &mut Graph, v: Vec3, seed: &TimeDerivative) -> Vec3 {
    let d = differentiate(g, &v, seed);
    [d[0], d[1], d[2]]
}

/// Where the chain puts each leg wrench's share along the leg's axis, `-sigma_i s_i`
/// ([`leg_wrench`]); J2A^T maps it to `-sigma_i JA_i^T`, so `-JA^-T` maps it to `+sigma_i`.
#[derive(Clone, Copy)]
pub enum Axial {
    /// In the wrenches: `F = -JA^-T H`. The one-state kernels: the share is consumed where
    /// it is formed. (In the forces, sigma stays live to the end: with 12 fewer operations
    /// the C inverse kernel executed 1 to 2 % more instructions, in every statement order.)
    InWrench,
    /// Out of the wrenches, added to the forces: `F = -JA^-T H + sigma`
    /// ([`Chain::along_s`]). The force derivatives then take `dsigma/dx` directly instead of
    /// the derivative of `sigma s` through J2A^T: 150 fewer operations in the Jacobians
    /// kernel (2,686 -> 2,536), 30 in each tangent kernel.
    InForce,
    /// In the wrenches with the actuator forces u held on the legs (`w_i + u_i s_i`), so the
    /// chain's generalized wrench is `H + JA^T u`: differentiated with u held, this carries
    /// the `(dJA/dx)^T u` of the linearization without differentiating JA.
    Loaded(Vec3),
}

/// Builds MODEL.md sections 2 to 6 on `g` for the parameter symbols `psyms` and state `st`,
/// the legs' axial shares in the wrenches ([`Axial::InWrench`]).
pub fn build_chain(g: &mut Graph, psyms: &[SymId], st: &StateSyms) -> Chain {
    build_chain_with(g, psyms, st, Axial::InWrench)
}

/// [`build_chain`] with the legs' axial shares where `axial` says.
pub fn build_chain_with(g: &mut Graph, psyms: &[SymId], st: &StateSyms, axial: Axial) -> Chain {
    let nodes: Vec<NodeId> = psyms.iter().map(|&s| g.sym_node(s)).collect();
    let p = P(ParamFile::from_array(&nodes.try_into().expect("one symbol per parameter")));
    let seed = time_seed(st);
    let [z, beta, gamma, zd, betad, gammad, _, _, _] = st.nodes;
    let qd = [zd, betad, gammad];
    let zero = g.c(0.0);
    let one = g.c(1.0);

    // Section 2: position level, R = Ry(beta) Rx(gamma).
    let (cb, sb, cg, sg) = (g.cos(beta), g.sin(beta), g.cos(gamma), g.sin(gamma));
    let nsb = g.neg(sb);
    let nsg = g.neg(sg);
    let trig = [cb, sb, cg, sg];
    let rb: Vec<Vec3> = (0..3).map(|i| rotate(g, trig, p.platform(i))).collect();
    let x = g.sub(p.base(0)[0], rb[0][0]);
    let y = g.sub(p.base(1)[1], rb[1][1]);
    let pos = [x, y, z];

    // Section 3: J2A from the exact partials of x and y, the twist, and JA.
    let qsyms = [st.ids[0], st.ids[1], st.ids[2]];
    let dx: Vec<NodeId> = qsyms
        .iter()
        .map(|&q| differentiate(g, &[x], &Partial(q))[0])
        .collect();
    let dy: Vec<NodeId> = qsyms
        .iter()
        .map(|&q| differentiate(g, &[y], &Partial(q))[0])
        .collect();
    let j2a: Mat6x3 = [
        [dx[0], dx[1], dx[2]],
        [dy[0], dy[1], dy[2]],
        [one, zero, zero],
        [zero, zero, cb],
        [zero, one, zero],
        [zero, zero, nsb],
    ];
    let twist = mx::mat6x3_vec(g, &j2a, qd);
    let v_b = [twist[0], twist[1], twist[2]];
    let w_b = [twist[3], twist[4], twist[5]];

    let (m_c, h_c, it_c) = p.part(0);
    let (m_p, h_p, it_p) = p.part(1);
    let grav = p.gravity();
    // Leg-independent parameter combinations of the leg wrench (see the module doc).
    let hm_p = g.mul(h_p, m_p);
    let hm_c = g.mul(h_c, m_c);
    let c_g = g.sub(hm_p, hm_c);
    let hhm_c = g.mul(h_c, hm_c);
    let it = g.add(it_c, it_p);
    let c_du = g.add(hhm_c, it);
    let m_p_g = mx::scale(g, m_p, grav);
    let c_g_g = mx::scale(g, c_g, grav);
    let hhm_p = g.mul(h_p, hm_p);
    let c2 = g.add(hhm_p, c_du);

    // Velocity level of every leg first: the known derivatives below refer to it.
    struct Leg {
        pa: Vec3,
        v: Vec3,
        r: Vec3,
        l: NodeId,
        il: NodeId,
        s: Vec3,
        wxr: Vec3,
        ld: NodeId,
        u: Vec3,
        /// `d r_i/dq` ([`rotated_partials`]) and `Jpa_i = dp_ai/dq` ([`joint_jacobian`]).
        dr: Mat3,
        jpa: Mat3,
    }
    let mut legs = Vec::with_capacity(3);
    let mut leg_terms = Vec::with_capacity(3);
    let mut ja: Mat3 = [[zero; 3]; 3];
    for i in 0..3 {
        let r = rb[i];
        let pa = mx::add(g, pos, r);
        let big_l = mx::sub(g, pa, p.base(i));
        let l2 = mx::dot(g, big_l, big_l);
        let l = g.sqrt(l2);
        let il = g.recip(l);
        let s = mx::scale(g, il, big_l);
        // Row i of JA is dl_i/dq = s_i^T Jpa_i (the Jpa_i the H shares and K read).
        let dr = rotated_partials(g, &j2a, r);
        let jpa = joint_jacobian(g, &j2a, &dr, i);
        for j in 0..3 {
            ja[i][j] = mx::dot(g, s, [jpa[0][j], jpa[1][j], jpa[2][j]]);
        }
        let wxr = mx::cross(g, w_b, r);
        let mut v = mx::add(g, v_b, wxr);
        // The joint stays in its leg's plane (x = a_1x, y = a_2y: the structural zero of L
        // above), so its velocity's component across the plane is zero; as written,
        // V_B + w_B x r_i, it is a difference of equal terms (dx/dq . qd against
        // d r_1x/dt), which the graph cannot see.
        v[plane_normal(i)] = zero;
        let ld = mx::dot(g, s, v);
        // u = w_i x s_i = (V_bi - ld s_i) / l_i, the transverse velocity over l_i.
        let lds = mx::scale(g, ld, s);
        let trans = mx::sub(g, v, lds);
        let u = mx::scale(g, il, trans);
        legs.push(Leg {
            pa,
            v,
            r,
            l,
            il,
            s,
            wxr,
            ld,
            u,
            dr,
            jpa,
        });
    }

    // Exact time derivatives of intermediates (kinematic identities):
    // d/dt r_i = w_B x r_i (Rdot = skew(w_B) R); d/dt l_i = s_i . V_bi = ld_i (l = |L|,
    // d/dt L_i = V_bi); d/dt s_i = (V_bi - ld_i s_i) / l_i = u_i.
    let mut known = Vec::new();
    for leg in &legs {
        for k in 0..3 {
            known.push((leg.r[k], leg.wxr[k]));
            known.push((leg.s[k], leg.u[k]));
        }
        known.push((leg.l, leg.ld));
    }
    let mut seed = TimeDerivative {
        pairs: seed.pairs,
        known,
    };
    // a_B: x = a_1x - r_1x and y = a_2y - r_2y, so d/dt V_B = (-d/dt (w_B x r_1)_x,
    // -d/dt (w_B x r_2)_y, zdd); the same terms appear in the accelerations of b_1, b_2.
    let d1 = dt3(g, legs[0].wxr, &seed);
    let d2 = dt3(g, legs[1].wxr, &seed);
    let a_b = [g.neg(d1[0]), g.neg(d2[1]), st.nodes[6]];
    let mut rates = vec![[x, v_b[0], a_b[0]], [y, v_b[1], a_b[1]]];
    for k in 0..3 {
        seed.known.push((v_b[k], a_b[k]));
    }

    let mut leg_len = [zero; 3];
    let mut leg_rate = [zero; 3];
    let mut leg_acc = [zero; 3];
    let mut along_s = [zero; 3];
    // Each leg's wrench [w_i; r_i x w_i] at the platform joint maps to the generalized
    // coordinates as J2A^T [w_i; r_i x w_i] = Jpa_i^T w_i, with Jpa_i = dp_ai/dq, whose row
    // across the leg's plane is zero: 6 products per leg, where the torque r_i x w_i and its
    // share of J2A^T G took more (the linearization's columns then differentiate
    // Jpa_i^T w_i, with dJpa_i/dq from the plain rules).
    let mut h_legs = [zero; 3];
    for (i, leg) in legs.iter().enumerate() {
        let Leg {
            pa,
            v,
            r,
            l,
            il,
            s,
            ld,
            u,
            ..
        } = *leg;
        // w_i = s_i x u_i (u_i is orthogonal to s_i), so e_i = s_i x du_i/dt.
        let ldd = differentiate(g, &[ld], &seed)[0];
        // The platform joint's acceleration a_ai = d/dt V_ai (V_ai = V_B + w_B x r_i).
        let a_a = dt3(g, v, &seed);
        // du/dt = d/dt ((V_ai - ld s) / l) = (a_ai - ldd s - 2 ld u) / l,
        // given as a known derivative so that the product rule does not expand 1/l^2.
        let ld2 = g.add(ld, ld);
        let ldds = mx::scale(g, ldd, s);
        let ld2u = mx::scale(g, ld2, u);
        let along = mx::add(g, ldds, ld2u);
        let dt_minus = mx::sub(g, a_a, along);
        let du = mx::scale(g, il, dt_minus);
        for k in 0..3 {
            seed.known.push((u[k], du[k]));
        }
        // The piston's centre of mass is at a_i + (l_i - h_p) s_i = p_ai - h_p s_i, so
        // a_pi = a_ai - h_p du_i.
        let hdu = mx::scale(g, h_p, du);
        let a_p = mx::sub(g, a_a, hdu);
        for k in 0..3 {
            rates.push([pa[k], v[k], a_a[k]]);
        }
        // The piston's force W_pi,force = m_p (g - a_pi) (for the joint reactions).
        let mpa = mx::scale(g, m_p, a_p);
        let f_p = mx::sub(g, m_p_g, mpa);
        let (fx, kappa, sigma) = leg_wrench(g, [m_p, hm_p, c2], m_p_g, c_g_g, LegState { s, il, ld, u, a: a_a });
        let in_wrench = |g: &mut Graph, sigma: NodeId| {
            let ss = mx::scale(g, sigma, s);
            let kappa_u = mx::scale(g, kappa, u);
            let t = mx::add(g, ss, kappa_u);
            mx::sub(g, fx, t)
        };
        let w = match axial {
            Axial::InWrench => in_wrench(g, sigma),
            Axial::Loaded(f) => {
                let held = g.sub(sigma, f[i]);
                in_wrench(g, held)
            }
            Axial::InForce => {
                along_s[i] = sigma;
                let kappa_u = mx::scale(g, kappa, u);
                mx::sub(g, fx, kappa_u)
            }
        };
        let jw = mx::mat_vec(g, &mx::transpose(&leg.jpa), w);
        h_legs = mx::add(g, h_legs, jw);

        leg_len[i] = l;
        leg_rate[i] = ld;
        leg_acc[i] = ldd;
        rates.push([l, ld, ldd]);
        for k in 0..3 {
            rates.push([s[k], u[k], du[k]]);
        }
        leg_terms.push(LegTerms { r, s, l, du, f_p });
    }

    // Section 5: the platform wrench. The torque is formed in frame B and rotated back.
    let m_b = p.platform_mass();
    let ga = mx::sub(g, grav, a_b);
    let f_b0 = mx::scale(g, m_b, ga);
    let rfw = rotate(g, trig, p.external_force());
    let f_b = mx::add(g, f_b0, rfw);
    let cgbd = g.mul(cg, betad);
    let sgbd = g.mul(sg, betad);
    let nsgbd = g.neg(sgbd);
    let w_body = [gammad, cgbd, nsgbd];
    let e_body = dt3(g, w_body, &seed);
    let ib = p.platform_inertia();
    let ie = mx::mat_vec(g, &ib, e_body);
    let iw = mx::mat_vec(g, &ib, w_body);
    let gyro = mx::cross(g, w_body, iw);
    let t = mx::add(g, ie, gyro);
    let n_body = mx::sub(g, p.external_torque(), t);

    // Section 6: F = -JA^-T H, JA^-T = cof(JA) / det JA, with H = J2A^T G: the legs'
    // shares as above, the platform force through J2A^T's translational rows.
    let gv = [f_b[0], f_b[1], f_b[2], zero, zero, zero];
    let h_b = mx::mat6x3_tvec(g, &j2a, gv);
    let h_legs = mx::add(g, h_legs, h_b);
    // The platform torque R n_body enters J2A^T G through the rotational columns of J2A,
    // (0, 1, 0) = R (0, cg, -sg) and (cb, 0, -sb) = R (1, 0, 0): so its share of J2A^T G is
    // (0, cg n_y - sg n_z, n_x) in frame B, without rotating n_body.
    let cny = g.mul(cg, n_body[1]);
    let sgnz = g.mul(sg, n_body[2]);
    let hb = g.sub(cny, sgnz);
    let h = [h_legs[0], g.add(h_legs[1], hb), g.add(h_legs[2], n_body[0])];
    let mut rotated: Vec<(Vec3, Mat3)> = legs.iter().map(|leg| (leg.r, leg.dr)).collect();
    rotated.push((rfw, rotated_partials(g, &j2a, rfw)));
    let joints: Vec<(Vec3, Mat3)> = legs.iter().map(|leg| (leg.pa, leg.jpa)).collect();
    let legs_k: Vec<(NodeId, Mat3)> = legs.iter().map(|leg| (leg.il, leg.jpa)).collect();
    let t = [[zero, zero, one], [zero, cg, zero], [zero, nsg, zero]];
    let inertia = inertia_matrix(g, &j2a, &ja, &legs_k, [m_p, hm_p, c2], m_b, &ib, &t);
    let cof = mx::cofactor(g, &ja);
    let det_ja = mx::det_from_cofactor(g, &ja, &cof);
    let inv_det = g.recip(det_ja);
    let ninv = g.neg(inv_det);
    // F = -JA^-T H + sigma, with sigma the axial shares left out of G (if any).
    let f_g = neg_inv_t(g, &cof, ninv, h);
    let force = mx::add(g, f_g, along_s);

    Chain {
        out: InverseOutput { force, leg_len, leg_rate, leg_acc, x, y, xd: v_b[0], yd: v_b[1], det_ja },
        design: DesignTerms { legs: leg_terms, f_b, trig, n_body, params: p.0 },
        generalized: h,
        along_s,
        ja,
        rates,
        inertia,
        joints,
        rotated,
        ja_cofactor: cof,
        neg_inv_det_ja: ninv,
        known: seed.known,
    }
}

/// `R v = Ry(beta) (Rx(gamma) v)` from `trig` = (cos beta, sin beta, cos gamma, sin gamma):
/// 12 operations instead of R's 4 products and 15, and legs 2 and 3, whose `b_y`, `b_z` are
/// one pair (see `P::platform`), share `Rx(gamma) b`.
fn rotate(g: &mut Graph, trig: [NodeId; 4], v: Vec3) -> Vec3 {
    let [cb, sb, cg, sg] = trig;
    let (cy, sz) = (g.mul(cg, v[1]), g.mul(sg, v[2]));
    let (sy, cz) = (g.mul(sg, v[1]), g.mul(cg, v[2]));
    let y = g.sub(cy, sz);
    let z = g.add(sy, cz);
    let (cx, sx) = (g.mul(cb, v[0]), g.mul(sb, v[0]));
    let (sbz, cbz) = (g.mul(sb, z), g.mul(cb, z));
    [g.add(cx, sbz), y, g.sub(cbz, sx)]
}

/// `cof v (-1 / det)` with `ninv = -1 / det`: `-JA^-T v` for JA's cofactor and determinant.
fn neg_inv_t(g: &mut Graph, cof: &Mat3, ninv: NodeId, v: Vec3) -> Vec3 {
    let cv = mx::mat_vec(g, cof, v);
    mx::scale(g, ninv, cv)
}

impl Chain {
    /// The whole generalized wrench, `H - JA^T sigma` ([`Chain::generalized`]): the forces
    /// solve `JA^T F = -(H - JA^T sigma)`.
    pub fn whole_generalized(&self, g: &mut Graph) -> Vec3 {
        let ja_t_sigma = mx::mat_vec(g, &mx::transpose(&self.ja), self.along_s);
        mx::sub(g, self.generalized, ja_t_sigma)
    }

    /// `-JA^-T v`, the forces of a generalized wrench v (`JA^T F = -v`), from the chain's
    /// own factors.
    pub fn neg_ja_inv_t(&self, g: &mut Graph, v: Vec3) -> Vec3 {
        neg_inv_t(g, &self.ja_cofactor, self.neg_inv_det_ja, v)
    }
}

/// What the summed wrench of one leg reads: its axis s, 1/l, ld, `u = w_i x s_i` (the axis's
/// rate) and the platform joint's acceleration a_ai.
struct LegState {
    s: Vec3,
    il: NodeId,
    ld: NodeId,
    u: Vec3,
    a: Vec3,
}

/// `(c_a, c_u)` of [`leg_wrench`]: `c_a = (2 h_p m_p - c2 / l) / l` (also the leg's
/// coefficient in [`inertia_matrix`]) and `c_u = (h_p m_p - c2 / l) / l`.
fn leg_coefficients(g: &mut Graph, hm_p: NodeId, c2: NodeId, il: NodeId) -> [NodeId; 2] {
    let c2il = g.mul(c2, il);
    let two_hm_p = g.add(hm_p, hm_p);
    let ka = g.sub(two_hm_p, c2il);
    let ku = g.sub(hm_p, c2il);
    [g.mul(il, ka), g.mul(il, ku)]
}

/// The summed wrench of one leg (cylinder and piston) on the platform joint, the `w` of the
/// module doc, in a form that reads the axis's acceleration du/dt and ldd not at all.
/// With `P = I - s s^T`, `du = (a - ldd s - 2 ld u) / l`, `a_p = a - h_p du`,
/// `m = c_g g - h_p m_p a_p + c_du du` (c_g = h_p m_p - h_c m_c,
/// c_du = h_c^2 m_c + It_c + It_p), `w = m_p (g - a_p) - P m / l`: since `P s = 0`,
/// `P u = u`, `a = P a + (s . a) s` and `ldd = s . a + l (u . u)` (`u . V = l (u . u)`),
/// the `(s . a) s` terms cancel and
/// `w = m_p (g - a) + P (c_a a - (c_g / l) g) - 2 c_u ld u - h_p m_p (u . u) s`
/// with `c_a = (2 h_p m_p - c2 / l) / l`, `c_u = (h_p m_p - c2 / l) / l`,
/// `c2 = h_p^2 m_p + c_du`. `coef` = (m_p, h_p m_p, c2); `m_p_g`, `c_g_g` = m_p g, c_g g.
/// It returns `(m_p (g - a) + x, kappa, sigma)` (x, kappa and sigma below): `w` is the first
/// less `kappa u` and `sigma s`, whose share the chain places ([`Axial`]).
fn leg_wrench(g: &mut Graph, coef: [NodeId; 3], m_p_g: Vec3, c_g_g: Vec3, leg: LegState) -> (Vec3, NodeId, NodeId) {
    let [m_p, hm_p, c2] = coef;
    let LegState { s, il, ld, u, a } = leg;
    let [c_a, c_u] = leg_coefficients(g, hm_p, c2, il);
    // x = c_a a - (c_g / l) g, and everything along s in one factor:
    // w = m_p (g - a) + x - sigma s - 2 c_u ld u, sigma = s . x + h_p m_p (u . u).
    let ca_a = mx::scale(g, c_a, a);
    let cg_l = mx::scale(g, il, c_g_g);
    let x = mx::sub(g, ca_a, cg_l);
    let sx = mx::dot(g, s, x);
    let uu = mx::dot(g, u, u);
    let huu = g.mul(hm_p, uu);
    let sigma = g.add(sx, huu);
    let cu_ld = g.mul(c_u, ld);
    let kappa = g.add(cu_ld, cu_ld);
    let mpa = mx::scale(g, m_p, a);
    let f = mx::sub(g, m_p_g, mpa);
    let fx = mx::add(g, f, x);
    (fx, kappa, sigma)
}

/// `d(R b)/dq` (3x3) of a vector `v = R b` fixed in the platform: column j is
/// `(Jw e_j) x v`, with `Jw` the angular rows of J2A (`dR/dq_j = skew(Jw e_j) R`, as
/// `Rdot = skew(w_B) R`).
fn rotated_partials(g: &mut Graph, j2a: &Mat6x3, v: Vec3) -> Mat3 {
    let mut m = [[v[0]; 3]; 3];
    for j in 0..3 {
        let dv = mx::cross(g, [j2a[3][j], j2a[4][j], j2a[5][j]], v);
        for k in 0..3 {
            m[k][j] = dv[k];
        }
    }
    m
}

/// `dp_ai/dq` (3x3) of the platform joint `p_ai = (x, y, z) + r_i`: `Jv + dr_i/dq`, with
/// `Jv` the translational rows of J2A and `dr_i/dq` from [`rotated_partials`]; the row
/// across the leg's plane is zero ([`plane_normal`]).
fn joint_jacobian(g: &mut Graph, j2a: &Mat6x3, dr: &Mat3, leg: usize) -> Mat3 {
    let zero = g.c(0.0);
    std::array::from_fn(|k| {
        std::array::from_fn(|j| if k == plane_normal(leg) { zero } else { g.add(j2a[k][j], dr[k][j]) })
    })
}

/// The axis across leg `leg`'s plane (MODEL.md section 1: the revolute axes): leg 1 moves in
/// `x = a_1x`, legs 2 and 3 in `y = a_2y`, so that component of the platform joint is a
/// constant and its velocity, acceleration and partials are zero.
fn plane_normal(leg: usize) -> usize {
    if leg == 0 {
        0
    } else {
        1
    }
}

/// `M^T M` (3x3, symmetric: each product is formed once).
fn gram(g: &mut Graph, m: &Mat3) -> Mat3 {
    let mut out = [[m[0][0]; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let col = |k: usize| [m[0][k], m[1][k], m[2][k]];
            out[i][j] = mx::dot(g, col(i), col(j));
            out[j][i] = out[i][j];
        }
    }
    out
}

/// `K = dH/dqdd` in closed form. H is affine in qdd and, per leg, `J2A^T [w_i; r_i x w_i]
/// = Jpa_i^T w_i` with `Jpa_i = dp_ai/dq` ([`joint_jacobian`]). The leg wrench w_i depends on
/// qdd only through the platform joint's acceleration a_ai (`d a_ai/dqdd = Jpa_i`), and
/// linearly: with `du_i/da_ai = (I - s s^T) / l_i` and `d ldd_i/da_ai = s^T`, the chain's
/// `w = m_p (g - a_p) - (m - s (s . m)) / l` gives `dw_i/da_ai = -m_p I + c_i (I - s s^T)`,
/// `c_i = (2 h_p m_p - c2 / l_i) / l_i`, `c2 = h_p^2 m_p + h_c^2 m_c + It_c + It_p`. Since
/// `s_i^T Jpa_i` is row i of JA, the leg's share is
/// `(c_i - m_p) Jpa_i^T Jpa_i - c_i JA_i^T JA_i`. The platform adds `-m_B Jv^T Jv`
/// (`d a_B/dqdd = Jv`, the first three rows of J2A) and `-T^T I_B T`, with
/// `T = d e_body/dqdd`, whose transpose also maps the body torque into H.
/// `coef` = (m_p, h_p m_p, c2); `legs` = (1/l_i, Jpa_i).
#[allow(clippy::too_many_arguments)]
fn inertia_matrix(
    g: &mut Graph,
    j2a: &Mat6x3,
    ja: &Mat3,
    legs: &[(NodeId, Mat3)],
    coef: [NodeId; 3],
    m_b: NodeId,
    ib: &Mat3,
    t: &Mat3,
) -> Mat3 {
    let [m_p, hm_p, c2] = coef;
    let jv = [j2a[0], j2a[1], j2a[2]];
    let gv = gram(g, &jv);
    let it = mx::mat_mul(g, ib, t);
    let tit = mx::mat_mul(g, &mx::transpose(t), &it);
    let mut k: Mat3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let a = g.mul(m_b, gv[i][j]);
            let s = g.add(a, tit[i][j]);
            g.neg(s)
        })
    });
    for (i, &(il, jpa)) in legs.iter().enumerate() {
        let [c, _] = leg_coefficients(g, hm_p, c2, il);
        let c_m = g.sub(c, m_p);
        let gp = gram(g, &jpa);
        for r in 0..3 {
            for cc in r..3 {
                let a = g.mul(c_m, gp[r][cc]);
                let jj = g.mul(ja[i][r], ja[i][cc]);
                let b = g.mul(c, jj);
                let share = g.sub(a, b);
                k[r][cc] = g.add(k[r][cc], share);
                if cc != r {
                    k[cc][r] = g.add(k[cc][r], share);
                }
            }
        }
    }
    k
}

/// The joint reactions of MODEL.md section 11 in closed form, from the chain's wrenches and
/// forces. Per leg, in the orthonormal basis (s_i, c_i = s_i x u_i, u_i) with u_i the
/// revolute axis (X for leg 1, Y for legs 2 and 3; s_i is orthogonal to it):
/// the piston's axial equilibrium gives `s_i . f_S,i = -F_i - s_i . W_pi,force`; the leg's
/// moment about u_i gives `c_i . f_S,i = u_i . T_i / l_i` (T_i: the leg's wrench moment about
/// a_i); the components along u_i follow from the platform's force equilibrium (x: leg 1;
/// y: legs 2 + 3) and its moment about z (splitting legs 2 and 3, whose arms differ in x by
/// cos(beta) (b_2x - b_3x), never zero in the workspace). Then
/// `f_R,i = -(W_ci,force + W_pi,force + f_S,i)`, `n_R,i = -(T_i + L_i x f_S,i)`.
pub fn build_reactions(g: &mut Graph, c: &Chain) -> Reactions<NodeId> {
    let d = &c.design;
    let p = &d.params;
    let zero = g.c(0.0);
    let one = g.c(1.0);
    let grav = p.gravity;
    let (m_c, h_c, it_c) = (p.cylinder.mass, p.cylinder.com, p.cylinder.inertia_transverse);
    let (h_p, it_p) = (p.piston.com, p.piston.inertia_transverse);
    let hm_c = g.mul(h_c, m_c);
    let m_c_g = mx::scale(g, m_c, grav);
    let axes = [[one, zero, zero], [zero, one, zero], [zero, one, zero]];
    let mut known = [[zero; 3]; 3];
    let mut lever = [[zero; 3]; 3];
    let mut w_cp = [[zero; 3]; 3];
    for (i, leg) in d.legs.iter().enumerate() {
        let LegTerms { s, l, du, f_p, .. } = *leg;
        let hdu = mx::scale(g, hm_c, du);
        let w_cf = mx::sub(g, m_c_g, hdu);
        let e = mx::cross(g, s, du);
        let it = g.add(it_c, it_p);
        let n = mx::scale(g, it, e);
        let sxc = mx::cross(g, s, w_cf);
        let sxp = mx::cross(g, s, f_p);
        let lhp = g.sub(l, h_p);
        let a = mx::scale(g, h_c, sxc);
        let b = mx::scale(g, lhp, sxp);
        let ab = mx::add(g, a, b);
        let t = mx::sub(g, ab, n);
        let sfp = mx::dot(g, s, f_p);
        let f_plus = g.add(c.out.force[i], sfp);
        let alpha = g.neg(f_plus);
        let ut = mx::dot(g, axes[i], t);
        let il = g.recip(l);
        let beta = g.mul(ut, il);
        let cdir = mx::cross(g, s, axes[i]);
        let as_ = mx::scale(g, alpha, s);
        let bc = mx::scale(g, beta, cdir);
        known[i] = mx::add(g, as_, bc);
        lever[i] = t;
        w_cp[i] = mx::add(g, w_cf, f_p);
    }
    // Platform force equilibrium: sum f_S,i = W_B,force.
    let k01 = mx::add(g, known[0], known[1]);
    let k = mx::add(g, k01, known[2]);
    let rest = mx::sub(g, d.f_b, k);
    let gamma1 = rest[0];
    let c_y = rest[1];
    // Its moment about z: sum r_i x f_S,i = R n_body; (r x X)_z = -r_y, (r x Y)_z = r_x.
    let w_bt = rotate(g, d.trig, d.n_body);
    let mut tz = w_bt[2];
    for i in 0..3 {
        let rk = mx::cross(g, d.legs[i].r, known[i]);
        tz = g.sub(tz, rk[2]);
    }
    let g1r = g.mul(gamma1, d.legs[0].r[1]);
    let c_z = g.add(tz, g1r);
    let (r2x, r3x) = (d.legs[1].r[0], d.legs[2].r[0]);
    let r3cy = g.mul(r3x, c_y);
    let num = g.sub(c_z, r3cy);
    let den = g.sub(r2x, r3x);
    let iden = g.recip(den);
    let gamma2 = g.mul(num, iden);
    let gamma3 = g.sub(c_y, gamma2);
    let mut out = Reactions { f_s: [[zero; 3]; 3], f_r: [[zero; 3]; 3], n_r: [[zero; 3]; 3] };
    for (i, gamma) in [gamma1, gamma2, gamma3].into_iter().enumerate() {
        let along = mx::scale(g, gamma, axes[i]);
        let f_s = mx::add(g, known[i], along);
        let total = mx::add(g, w_cp[i], f_s);
        let LegTerms { s, l, .. } = d.legs[i];
        let sxf = mx::cross(g, s, f_s);
        let lsxf = mx::scale(g, l, sxf);
        let moment = mx::add(g, lever[i], lsxf);
        out.f_s[i] = f_s;
        out.f_r[i] = mx::neg(g, total);
        out.n_r[i] = mx::neg(g, moment);
    }
    out
}

fn input(name: &str, symbols: Vec<SymId>, labels: &[&str]) -> Input {
    Input {
        name: name.into(),
        symbols,
        labels: labels.iter().map(|s| s.to_string()).collect(),
    }
}

fn output(name: &str, nodes: Vec<NodeId>, labels: &[&str]) -> Output {
    Output {
        name: name.into(),
        nodes,
        labels: labels.iter().map(|s| s.to_string()).collect(),
    }
}

/// The inverse-dynamics kernel: `(p[45], s[9]) -> out[17]`, after the passes.
pub fn inverse_kernel() -> Kernel {
    pruned(inverse_kernel_built())
}

/// The inverse-dynamics kernel as built, before dead-node removal.
pub fn inverse_kernel_built() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let c = build_chain(&mut g, &ps, &st);
    let out = c.out.to_array().to_vec();
    Kernel {
        name: "inverse".into(),
        doc: "Inverse dynamics: actuator forces and leg kinematics of one state.".into(),
        graph: g,
        inputs: vec![
            input("p", ps, &PARAM_NAMES),
            input("s", st.ids.to_vec(), &STATE_NAMES),
        ],
        outputs: vec![output("out", out, &INVERSE_OUT_NAMES)],
        columnwise: false,
    }
}

/// The forward-dynamics kernel: `(p[45], q[3], qd[3], force[3]) -> out[20]`:
/// `qdd = M^-1 (F - h)` with `M = dF/dqdd`, `h = F(qdd = 0)`, and M, h, the leg lengths,
/// det JA and det M for the pose checks.
pub fn forward_kernel() -> Kernel {
    pruned(forward_kernel_built())
}

/// `qdd = M^-1 (F - h)` of the chain `c` for the force symbols `fsyms`, with
/// `M = dF/dqdd` and `h = F(qdd = 0)`: shared by the forward and forward tangent kernels.
struct ForwardDynamics {
    m: Mat3,
    h: Vec3,
    det_m: NodeId,
    acc: Vec3,
}

fn forward_dynamics(g: &mut Graph, c: &Chain, st: &StateSyms, fsyms: [SymId; 3]) -> ForwardDynamics {
    let qdd = [st.ids[6], st.ids[7], st.ids[8]];
    // M = dF/dqdd = -JA^-T K, from the chain's closed-form K (F is affine in qdd), and
    // h = F(qdd = 0).
    let mut m = c.inertia;
    for j in 0..3 {
        let col = c.neg_ja_inv_t(g, [c.inertia[0][j], c.inertia[1][j], c.inertia[2][j]]);
        for i in 0..3 {
            m[i][j] = col[i];
        }
    }
    let zero = g.c(0.0);
    let at_rest: Vec<(SymId, NodeId)> = qdd.iter().map(|&a| (a, zero)).collect();
    let sub = substitute(g, &c.out.force, &at_rest);
    let h = [sub[0], sub[1], sub[2]];
    let f_in = fsyms.map(|s| g.sym_node(s));
    let rhs = mx::sub(g, f_in, h);
    let (minv, det_m) = mx::inverse_adjugate(g, &m);
    let acc = mx::mat_vec(g, &minv, rhs);
    ForwardDynamics { m, h, det_m, acc }
}

/// The forward-dynamics kernel as built, before dead-node removal.
pub fn forward_kernel_built() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let fsyms = ["F1", "F2", "F3"].map(|n| g.sym_id(n));
    let c = build_chain(&mut g, &ps, &st);
    let ForwardDynamics { m, h, det_m, acc, .. } = forward_dynamics(&mut g, &c, &st, fsyms);
    let out = ForwardKernelOutput {
        out: ForwardOutput { qdd: acc, mass_matrix: m, bias: h },
        leg_len: c.out.leg_len,
        det_ja: c.out.det_ja,
        det_m,
    }
    .to_array()
    .to_vec();
    Kernel {
        name: "forward".into(),
        doc: "Forward dynamics: qdd = M^-1 (F - h), with M = dF/dqdd and h = F(qdd = 0).".into(),
        graph: g,
        inputs: vec![
            input("p", ps, &PARAM_NAMES),
            input("q", qdd_free(&st, 0), &STATE_NAMES[..3]),
            input("qd", qdd_free(&st, 3), &STATE_NAMES[3..6]),
            input("force", fsyms.to_vec(), &["F1", "F2", "F3"]),
        ],
        outputs: vec![output("out", out, &FORWARD_OUT_NAMES)],
        columnwise: false,
    }
}

fn qdd_free(st: &StateSyms, from: usize) -> Vec<SymId> {
    st.ids[from..from + 3].to_vec()
}

/// The design kernel: `(p[45], s[9]) -> out[44]`, the inverse kernel's 17 outputs followed
/// by the 27 joint reactions of MODEL.md section 11 (`rps3_model::Reactions::to_array`).
pub fn design_kernel() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let c = build_chain(&mut g, &ps, &st);
    let reactions = build_reactions(&mut g, &c);
    let mut out = c.out.to_array().to_vec();
    out.extend(reactions.to_array());
    let labels: Vec<&str> = INVERSE_OUT_NAMES.iter().chain(REACTION_NAMES.iter()).copied().collect();
    pruned(Kernel {
        name: "design".into(),
        doc: "Inverse dynamics with the joint reactions (MODEL.md section 11) of one state.".into(),
        graph: g,
        inputs: vec![input("p", ps, &PARAM_NAMES), input("s", st.ids.to_vec(), &STATE_NAMES)],
        outputs: vec![output("out", out, &labels)],
        columnwise: false,
    })
}

/// `dF/dq_j`, `dF/dqd_j`, `dF/dqdd_j` of the chain's forces (3x3 each, rows F1..F3), from the
/// generalized wrench: differentiating `JA^T (F - sigma) = -H` ([`Chain::generalized`]) gives
/// `dF/dx = -JA^-T (dH/dx + (dJA/dx)^T (F - sigma)) + dsigma/dx` with
/// `-JA^-T = cof(JA) (-1 / det JA)`, the chain's own factors ([`generalized_columns`]).
/// M is `-JA^-T K` with the closed-form K of the whole wrench ([`inertia_matrix`]).
fn force_jacobians(g: &mut Graph, c: &Chain, st: &StateSyms) -> [Mat3; 3] {
    let held = mx::sub(g, c.out.force, c.along_s);
    let (cols, dsigma) = generalized_columns(g, c, st, Some(held));
    let mut out = [[[c.out.force[0]; 3]; 3]; 3];
    for (x, v) in cols.chunks(3).enumerate() {
        let d = c.neg_ja_inv_t(g, [v[0], v[1], v[2]]);
        let d = mx::add(g, d, [dsigma[3 * x], dsigma[3 * x + 1], dsigma[3 * x + 2]]);
        for i in 0..3 {
            out[x / 3][i][x % 3] = d[i];
        }
    }
    for j in 0..3 {
        let d = c.neg_ja_inv_t(g, [c.inertia[0][j], c.inertia[1][j], c.inertia[2][j]]);
        for i in 0..3 {
            out[2][i][j] = d[i];
        }
    }
    out
}

/// The inverse-dynamics Jacobians kernel: `(p[45], s[9]) -> out[31]`: dF/dq, dF/dqd and
/// M = dF/dqdd (`rps3_model::InverseJacobians::to_array`), then the leg lengths and det JA
/// for the workspace check. Exact symbolic derivatives of the same chain.
pub fn jacobians_kernel() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let c = build_chain_with(&mut g, &ps, &st, Axial::InForce);
    let [df_dq, df_dqd, mass_matrix] = force_jacobians(&mut g, &c, &st);
    let mut out = InverseJacobians { df_dq, df_dqd, mass_matrix }.to_array().to_vec();
    out.extend(c.out.leg_len);
    out.push(c.out.det_ja);
    let names = jacobian_names();
    let mut labels: Vec<&str> = names.iter().map(String::as_str).collect();
    labels.extend(["L1", "L2", "L3", "detJA"]);
    pruned(Kernel {
        name: "jacobians".into(),
        doc: "Inverse-dynamics Jacobians dF/dq, dF/dqd, M = dF/dqdd of one state (MODEL.md section 13).".into(),
        graph: g,
        inputs: vec![input("p", ps, &PARAM_NAMES), input("s", st.ids.to_vec(), &STATE_NAMES)],
        outputs: vec![output("out", out, &labels)],
        columnwise: true,
    })
}

/// The derivatives of the generalized wrench H along the six state coordinates, with the
/// partials known from the kinematics instead of the plain rules where they are cheaper:
/// along q_j, `dl_i/dq_j = JA_ij`, those of the platform joints and of the vectors fixed in
/// the platform ([`Chain::joints`], [`Chain::rotated`]) and, with `u`, `dld_i/dq_j =
/// (dJA_i/dq_j) . qd` (from dJA/dq_j, taken first, for the columns' `(dJA/dq_j)^T u`); along
/// qd_j, the rates' `d(dx/dt)/dqd_j = dx/dq_j` and `d(d2x/dt2)/dqd_j = 2 d(dx/dt)/dq_j` from
/// the q_j pass ([`Chain::rates`]). Each identity is checked against the plain rules in
/// codegen/tests/passes.rs. The columns are `dH/dq_j (+ (dJA/dq_j)^T u)`, then `dH/dqd_j`;
/// with them, in the same order, the partials of [`Chain::along_s`].
fn generalized_columns(g: &mut Graph, c: &Chain, st: &StateSyms, u: Option<Vec3>) -> (Vec<NodeId>, Vec<NodeId>) {
    let ja = c.ja;
    let mut h = c.generalized.to_vec();
    h.extend(c.along_s);
    let qd = [st.nodes[3], st.nodes[4], st.nodes[5]];
    let mut cols = Vec::with_capacity(18);
    let mut rate_partials = Vec::with_capacity(3);
    let mut djas: Vec<Vec<NodeId>> = Vec::with_capacity(3);
    let mut dsigma = Vec::with_capacity(18);
    for j in 0..3 {
        let mut known: Vec<(NodeId, NodeId)> = (0..3).map(|i| (c.out.leg_len[i], ja[i][j])).collect();
        // dJA_ik/dq_j = d2 l_i/(dq_k dq_j) = dJA_ij/dq_k, taken in the q_k pass for k < j.
        for (k, dja_k) in djas.iter().enumerate() {
            known.extend((0..3).map(|i| (ja[i][k], dja_k[3 * i + j])));
        }
        for (x, dx) in c.joints.iter().chain(&c.rotated) {
            known.extend((0..3).map(|k| (x[k], dx[k][j])));
        }
        let mut seed = PartialWithKnown { of: st.ids[j], known };
        // With u, dJA/dq_j first: the columns' (dJA/dq_j)^T u and the leg rates' partials.
        let dja = u.map(|_| differentiate(g, ja.as_flattened(), &seed));
        for (i, row) in dja.iter().flat_map(|d| d.chunks(3)).enumerate() {
            let dld = mx::dot(g, [row[0], row[1], row[2]], qd);
            seed.known.push((c.out.leg_rate[i], dld));
        }
        let mut roots = h.to_vec();
        roots.extend(c.rates.iter().flat_map(|&[x, xd, _]| [x, xd]));
        let d = differentiate(g, &roots, &seed);
        rate_partials.push(d[6..].chunks(2).map(|p| [p[0], p[1]]).collect::<Vec<_>>());
        let dh = [d[0], d[1], d[2]];
        dsigma.extend(&d[3..6]);
        match (u, dja) {
            (Some(u), Some(dja)) => {
                let dja_t: Mat3 = std::array::from_fn(|r| std::array::from_fn(|cc| dja[3 * cc + r]));
                let dju = mx::mat_vec(g, &dja_t, u);
                cols.extend(mx::add(g, dh, dju));
                djas.push(dja);
            }
            _ => cols.extend(dh),
        }
    }
    for (j, partials) in rate_partials.iter().enumerate() {
        let mut known = Vec::with_capacity(2 * c.rates.len());
        for (&[_, xd, xdd], &[dx, dxd]) in c.rates.iter().zip(partials) {
            let two_dxd = g.add(dxd, dxd);
            known.extend([(xd, dx), (xdd, two_dxd)]);
        }
        let d = differentiate(g, &h, &PartialWithKnown { of: st.ids[3 + j], known });
        cols.extend(&d[..3]);
        dsigma.extend(&d[3..]);
    }
    (cols, dsigma)
}

/// The linearization kernel: `(p[45], q[3], qd[3], force[3]) -> out[62]`: A (6x6) and B
/// (6x3) of `xdot = (qd, M^-1 (u - h))` (`rps3_model::Linearization::to_array`), then qdd,
/// the leg lengths, det JA and det M for the checks. Exact: the derivatives are symbolic and
/// the forward qdd is substituted.
///
/// It works on the chain's generalized wrench `H = J2A^T G` rather than on the forces: the
/// forces solve `JA^T F = -H`, so with `K = dH/dqdd` (H is affine in qdd; closed form,
/// [`inertia_matrix`]) the forward dynamics is `K qdd = -(JA^T u + H(qdd = 0))`,
/// `M = -JA^-T K`, `B = [0; M^-1]` with `M^-1 = -K^-1 JA^T`, and `det M = -det K / det JA`.
/// Differentiating `JA^T F = -H` along a coordinate x at the forward qdd (where F = u) gives
/// `dF/dx = -JA^-T (dH/dx + (dJA/dx)^T u)`, so the lower blocks of A,
/// `d qdd/dx = -M^-1 dF/dx`, are `-K^-1 (dH/dx + (dJA/dx)^T u)`: neither JA nor M is
/// inverted, and no derivative of the cofactors or of det JA is taken. The chain carries u
/// on the legs (`H' = H + JA^T u`, [`build_chain_with`]), so the columns are `dH'/dx` with u
/// held and the forward dynamics `K qdd = -H'(qdd = 0)`. The partials of the kinematics
/// come from identities where they are cheaper than the rules ([`generalized_columns`]).
pub fn linearize_kernel() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let fsyms = ["F1", "F2", "F3"].map(|n| g.sym_id(n));
    let u = fsyms.map(|s| g.sym_node(s));
    let c = build_chain_with(&mut g, &ps, &st, Axial::Loaded(u));
    let (h, ja) = (c.generalized, c.ja);
    let zero = g.c(0.0);
    let one = g.c(1.0);
    let qdd_syms = [st.ids[6], st.ids[7], st.ids[8]];
    let (cols, _) = generalized_columns(&mut g, &c, &st, None);
    // K = dH/dqdd (closed form, free of qdd) and H(qdd = 0).
    let k = c.inertia;
    let at_rest: Vec<(SymId, NodeId)> = qdd_syms.iter().map(|&a| (a, zero)).collect();
    let sub = substitute(&mut g, &h, &at_rest);
    let h0 = [sub[0], sub[1], sub[2]];
    // -K^-1 applied through K = L U ([`mx::neg_lu`]: 18 operations where adj(K) (-1/det K)
    // took 42, and the same 15 per vector as a product with -K^-1): the forward
    // acceleration, B = M^-1 = -K^-1 JA^T (by JA's rows), det M = -det K / det JA.
    let lu = mx::neg_lu(&mut g, &k);
    let acc = mx::neg_lu_solve(&mut g, &lu, h0);
    let mut minv = [[zero; 3]; 3];
    for j in 0..3 {
        let col = mx::neg_lu_solve(&mut g, &lu, ja[j]);
        for r in 0..3 {
            minv[r][j] = col[r];
        }
    }
    let [nu11, u22, u33] = lu.neg_u11_u22_u33;
    let inv_det_ja = g.recip(c.out.det_ja);
    let u22_u33 = g.mul(u22, u33);
    let neg_det_k = g.mul(nu11, u22_u33);
    let det_m = g.mul(neg_det_k, inv_det_ja);
    // The columns at the forward qdd, mapped by -K^-1.
    let at_acc: Vec<(SymId, NodeId)> = qdd_syms.iter().copied().zip(acc).collect();
    let cols = substitute(&mut g, &cols, &at_acc);
    let mut lin = Linearization { a: [[zero; 6]; 6], b: [[zero; 3]; 6] };
    for (x, col) in cols.chunks(3).enumerate() {
        let a = mx::neg_lu_solve(&mut g, &lu, [col[0], col[1], col[2]]);
        for r in 0..3 {
            lin.a[3 + r][x] = a[r];
        }
    }
    for r in 0..3 {
        lin.a[r][3 + r] = one;
        lin.b[3 + r] = minv[r];
    }
    let mut out = lin.to_array().to_vec();
    out.extend(acc);
    out.extend(c.out.leg_len);
    out.extend([c.out.det_ja, det_m]);
    let names = linearization_names();
    let mut labels: Vec<&str> = names.iter().map(String::as_str).collect();
    labels.extend(["zdd", "betadd", "gammadd", "L1", "L2", "L3", "detJA", "detM"]);
    pruned(Kernel {
        name: "linearize".into(),
        doc: "Linearization A = df/dx, B = df/du of the force-driven forward dynamics (MODEL.md section 13).".into(),
        graph: g,
        inputs: vec![
            input("p", ps, &PARAM_NAMES),
            input("q", qdd_free(&st, 0), &STATE_NAMES[..3]),
            input("qd", qdd_free(&st, 3), &STATE_NAMES[3..6]),
            input("force", fsyms.to_vec(), &["F1", "F2", "F3"]),
        ],
        outputs: vec![output("out", out, &labels)],
        columnwise: true,
    })
}

/// The flat parameter indices of the platform's external force and torque (frame B): the
/// directions `dw` of the tangent kernels (the FMUs' external-wrench inputs add to them).
pub fn wrench_params() -> [usize; 6] {
    let at = ParamFile::<usize>::from_array(&std::array::from_fn(|i| i));
    let (f, n) = (at.platform.external_force, at.platform.external_torque);
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// The names of the wrench directions.
const DW_NAMES: [&str; 6] = ["dF_ext_x", "dF_ext_y", "dF_ext_z", "dN_ext_x", "dN_ext_y", "dN_ext_z"];

/// Symbols `d<name>` for a direction of the inputs `names`.
fn direction(g: &mut Graph, names: &[&str]) -> Vec<SymId> {
    names.iter().map(|n| g.sym_id(&format!("d{n}"))).collect()
}

/// The seed of a directional derivative: each symbol of `of` moves along the symbol of the
/// same position in `along` (a total derivative along one direction, without the kinematic
/// identities of the time seed: the plain rules, exact).
fn along(of: &[SymId], along: &[SymId]) -> TimeDerivative {
    TimeDerivative { pairs: of.iter().copied().zip(along.iter().copied()).collect(), known: Vec::new() }
}

fn labels_d(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| format!("d{n}")).collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// The design tangent kernel: `(p[45], s[9], ds[9], dw[6]) -> out[48]`: the directional
/// derivative of the design kernel's 44 outputs along the state direction `ds` and the
/// external-wrench direction `dw` (frame B, added to the parameters `platform.external_force`
/// and `external_torque`), then the leg lengths and det JA for the workspace check. One
/// call gives `fmi2GetDirectionalDerivative` of the inverse FMU for any seed: exact, every
/// output with respect to every input.
pub fn design_tangent_kernel() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let c = build_chain_with(&mut g, &ps, &st, Axial::InForce);
    let reactions = build_reactions(&mut g, &c);
    let ds = direction(&mut g, &STATE_NAMES);
    let dw: Vec<SymId> = DW_NAMES.iter().map(|n| g.sym_id(n)).collect();
    let mut of = st.ids.to_vec();
    of.extend(wrench_params().map(|i| ps[i]));
    let mut dirs = ds.clone();
    dirs.extend(&dw);
    let mut roots = c.out.to_array().to_vec();
    roots.extend(reactions.to_array());
    let mut out = differentiate(&mut g, &roots, &along(&of, &dirs));
    out.extend(c.out.leg_len);
    out.push(c.out.det_ja);
    let names: Vec<&str> = INVERSE_OUT_NAMES.iter().chain(REACTION_NAMES.iter()).copied().collect();
    let d = labels_d(&names);
    let mut labels: Vec<&str> = d.iter().map(String::as_str).collect();
    labels.extend(["L1", "L2", "L3", "detJA"]);
    let dlabels = labels_d(&STATE_NAMES);
    let dl: Vec<&str> = dlabels.iter().map(String::as_str).collect();
    pruned(Kernel {
        name: "design_tangent".into(),
        doc: "Directional derivative of the design outputs along a state and external-wrench direction (MODEL.md section 13).".into(),
        graph: g,
        inputs: vec![
            input("p", ps, &PARAM_NAMES),
            input("s", st.ids.to_vec(), &STATE_NAMES),
            input("ds", ds, &dl),
            input("dw", dw, &DW_NAMES),
        ],
        outputs: vec![output("out", out, &labels)],
        columnwise: false,
    })
}

/// The forward tangent kernel: `(p[45], q[3], qd[3], force[3], dq[3], dqd[3], dforce[3],
/// dw[6]) -> out[20]`: the directional derivative of the forward FMU's outputs, `qdd`, the
/// leg lengths and rates, x, y and det JA, along a direction of the state, the forces and
/// the external wrench; then qdd, the leg lengths, det JA and det M for the checks.
pub fn forward_tangent_kernel() -> Kernel {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let fsyms = ["F1", "F2", "F3"].map(|n| g.sym_id(n));
    let c = build_chain_with(&mut g, &ps, &st, Axial::InForce);
    let ForwardDynamics { det_m, acc, .. } = forward_dynamics(&mut g, &c, &st, fsyms);
    let dq = direction(&mut g, &STATE_NAMES[..3]);
    let dqd = direction(&mut g, &STATE_NAMES[3..6]);
    let dforce = direction(&mut g, &["F1", "F2", "F3"]);
    let dw: Vec<SymId> = DW_NAMES.iter().map(|n| g.sym_id(n)).collect();
    let mut of = st.ids[..6].to_vec();
    of.extend(fsyms);
    of.extend(wrench_params().map(|i| ps[i]));
    let dirs: Vec<SymId> = dq.iter().chain(&dqd).chain(&dforce).chain(&dw).copied().collect();
    let mut roots = acc.to_vec();
    roots.extend(c.out.leg_len);
    roots.extend(c.out.leg_rate);
    roots.extend([c.out.x, c.out.y, c.out.det_ja]);
    let mut out = differentiate(&mut g, &roots, &along(&of, &dirs));
    out.extend(acc);
    out.extend(c.out.leg_len);
    out.extend([c.out.det_ja, det_m]);
    let d = labels_d(&["zdd", "betadd", "gammadd", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA"]);
    let mut labels: Vec<&str> = d.iter().map(String::as_str).collect();
    labels.extend(["zdd", "betadd", "gammadd", "L1", "L2", "L3", "detJA", "detM"]);
    let (lq, lqd, lf) = (labels_d(&STATE_NAMES[..3]), labels_d(&STATE_NAMES[3..6]), labels_d(&["F1", "F2", "F3"]));
    let (lq, lqd, lf) = (strs(&lq), strs(&lqd), strs(&lf));
    pruned(Kernel {
        name: "forward_tangent".into(),
        doc: "Directional derivative of the forward dynamics and leg kinematics along a state, force and external-wrench direction (MODEL.md section 13).".into(),
        graph: g,
        inputs: vec![
            input("p", ps, &PARAM_NAMES),
            input("q", qdd_free(&st, 0), &STATE_NAMES[..3]),
            input("qd", qdd_free(&st, 3), &STATE_NAMES[3..6]),
            input("force", fsyms.to_vec(), &["F1", "F2", "F3"]),
            input("dq", dq, &lq),
            input("dqd", dqd, &lqd),
            input("dforce", dforce, &lf),
            input("dw", dw, &DW_NAMES),
        ],
        outputs: vec![output("out", out, &labels)],
        columnwise: false,
    })
}

/// `k` after dead-node removal: every kernel is emitted from what its outputs need.
fn pruned(mut k: Kernel) -> Kernel {
    k.remove_dead_nodes();
    k
}

/// The kernels that also get a parameter-hoisted form ([`crate::hoist`]): the ones evaluated
/// state after state with one parameter set (the C ABI's prepared set, the FMUs' steps). The
/// derivative kernels are not among them: 12 to 15 hoisted operations of thousands.
pub const HOISTED: [&str; 3] = ["inverse", "forward", "design"];

/// All kernels, in emission order: the seven kernels, then `<name>_prepare` and
/// `<name>_prepared` of each of [`HOISTED`].
pub fn all_kernels() -> Vec<Kernel> {
    let mut ks = vec![
        inverse_kernel(),
        forward_kernel(),
        design_kernel(),
        jacobians_kernel(),
        linearize_kernel(),
        design_tangent_kernel(),
        forward_tangent_kernel(),
    ];
    let hoisted: Vec<Kernel> = ks
        .iter()
        .filter(|k| HOISTED.contains(&k.name.as_str()))
        .flat_map(|k| {
            let s = crate::hoist::split(k);
            [s.prepare, s.state]
        })
        .collect();
    ks.extend(hoisted);
    ks
}
