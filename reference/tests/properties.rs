//! Properties that hold on any trajectory: power balance, the position-level constraints,
//! and forward(inverse) = identity. The power balance is computed from an independent
//! path: second-order Taylor jets of the *positions* of all seven bodies (no velocity or
//! acceleration formula of the chain is reused).

use std::ops::{Add, Mul, Neg, Sub};

use proptest::prelude::*;
use rps3_model::{Params, State};
use rps3_reference::{forward_dynamics, inverse_dynamics, Chain, Loads};

/// f, df/dt, d²f/dt² at one instant.
#[derive(Clone, Copy, Debug)]
struct Jet {
    v: f64,
    d: f64,
    dd: f64,
}

impl Jet {
    fn c(v: f64) -> Jet {
        Jet { v, d: 0.0, dd: 0.0 }
    }
    fn sin(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet { v: s, d: c * self.d, dd: c * self.dd - s * self.d * self.d }
    }
    fn cos(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet { v: c, d: -s * self.d, dd: -s * self.dd - c * self.d * self.d }
    }
    fn sqrt(self) -> Jet {
        let r = self.v.sqrt();
        let d = self.d / (2.0 * r);
        Jet { v: r, d, dd: (self.dd - 2.0 * d * d) / (2.0 * r) }
    }
    fn recip(self) -> Jet {
        let r = 1.0 / self.v;
        Jet { v: r, d: -self.d * r * r, dd: (2.0 * self.d * self.d * r - self.dd) * r * r }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet { v: self.v + o.v, d: self.d + o.d, dd: self.dd + o.dd }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet { v: -self.v, d: -self.d, dd: -self.dd }
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet { v: self.v * o.v, d: self.d * o.v + self.v * o.d, dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd }
    }
}

type J3 = [Jet; 3];

fn j3(a: [f64; 3]) -> J3 {
    a.map(Jet::c)
}
fn add3(a: J3, b: J3) -> J3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub3(a: J3, b: J3) -> J3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale3(k: Jet, a: J3) -> J3 {
    a.map(|x| k * x)
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn part(a: J3, f: impl Fn(&Jet) -> f64) -> [f64; 3] {
    [f(&a[0]), f(&a[1]), f(&a[2])]
}
fn matvec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// Rate of (kinetic + potential energy) minus the external power, from position jets.
fn energy_rate(p: &Params, s: &State) -> (f64, f64) {
    let f = p.get();
    let [z, b, g] = [0, 1, 2].map(|i| Jet { v: s.q[i], d: s.qd[i], dd: s.qdd[i] });
    let (sb, cb, sg, cg) = (b.sin(), b.cos(), g.sin(), g.cos());
    let zero = Jet::c(0.0);
    let rot = [[cb, sb * sg, sb * cg], [zero, cg, -sg], [-sb, cb * sg, cb * cg]];
    let rv = |v: [f64; 3]| -> J3 {
        [0, 1, 2].map(|r| rot[r][0] * Jet::c(v[0]) + rot[r][1] * Jet::c(v[1]) + rot[r][2] * Jet::c(v[2]))
    };
    let b1 = rv(f.legs[0].platform);
    let b2 = rv(f.legs[1].platform);
    let pos = [Jet::c(f.legs[0].base[0]) - b1[0], Jet::c(f.legs[1].base[1]) - b2[1], z];
    let grav = f.gravity;
    let mut rate = 0.0;
    let mut scale = 0.0;
    let mut add = |x: f64| {
        rate += x;
        scale += x.abs();
    };
    // Platform: translation, rotation (w = vee(Rd R^T), e = vee(Rdd R^T)), gravity.
    let m = f.platform.mass;
    let (v, a) = (part(pos, |j| j.d), part(pos, |j| j.dd));
    add(m * dot(v, a) - m * dot(grav, v));
    let rmat = |sel: fn(&Jet) -> f64| rot.map(|row| row.map(|j| sel(&j)));
    let (r0, r1, r2) = (rmat(|j| j.v), rmat(|j| j.d), rmat(|j| j.dd));
    let prod = |a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]| -> [[f64; 3]; 3] {
        [0, 1, 2].map(|i| [0, 1, 2].map(|k| (0..3).map(|j| a[i][j] * b[k][j]).sum()))
    };
    // The axial vector of the skew part (Rdd R^T also has a symmetric part, -w^2).
    let vee = |w: [[f64; 3]; 3]| {
        [0.5 * (w[2][1] - w[1][2]), 0.5 * (w[0][2] - w[2][0]), 0.5 * (w[1][0] - w[0][1])]
    };
    let omega = vee(prod(&r1, &r0));
    let alpha = vee(prod(&r2, &r0));
    let ib = f.platform.inertia;
    let ia: [[f64; 3]; 3] = [0, 1, 2].map(|i| [0, 1, 2].map(|k| {
        (0..3).map(|j| (0..3).map(|l| r0[i][j] * ib[j][l] * r0[k][l]).sum::<f64>()).sum()
    }));
    add(dot(omega, matvec(&ia, alpha)));
    // External wrench power (given in B).
    let fw = matvec(&r0, f.platform.external_force);
    let nw = matvec(&r0, f.platform.external_torque);
    let p_ext = dot(fw, v) + dot(nw, omega);
    add(-p_ext);
    // Legs: cylinder and piston coms along the leg; rotation of the leg axis only.
    for leg in &f.legs {
        let l_vec = sub3(add3(pos, rv(leg.platform)), j3(leg.base));
        let l = (l_vec[0] * l_vec[0] + l_vec[1] * l_vec[1] + l_vec[2] * l_vec[2]).sqrt();
        let s_dir = scale3(l.recip(), l_vec);
        let (sd, sdd) = (part(s_dir, |j| j.d), part(s_dir, |j| j.dd));
        for (mass, com, it) in [
            (f.cylinder.mass, Jet::c(f.cylinder.com), f.cylinder.inertia_transverse),
            (f.piston.mass, l - Jet::c(f.piston.com), f.piston.inertia_transverse),
        ] {
            let pc = add3(j3(leg.base), scale3(com, s_dir));
            let (v, a) = (part(pc, |j| j.d), part(pc, |j| j.dd));
            add(mass * dot(v, a) - mass * dot(grav, v));
            // w = s x sd (no spin about the axis), so the rotational energy is It |sd|^2 / 2.
            add(it * dot(sd, sdd));
        }
    }
    (rate, scale)
}

fn workspace_state() -> impl Strategy<Value = State> {
    (
        (0.45f64..0.58, -0.06f64..0.06, -0.06f64..0.06),
        proptest::array::uniform3(-0.3f64..0.3),
        proptest::array::uniform3(-2.0f64..2.0),
    )
        .prop_map(|((z, b, g), qd, qdd)| State { q: [z, b, g], qd, qdd })
}

/// A smooth trajectory q(t) = q0 + A sin(w t + phi), sampled at a random t.
fn smooth_trajectory_state() -> impl Strategy<Value = State> {
    (
        proptest::array::uniform3(0.0f64..0.04),
        proptest::array::uniform3(0.2f64..3.0),
        proptest::array::uniform3(0.0f64..6.3),
        0.0f64..20.0,
        0.48f64..0.55,
    )
        .prop_map(|(amp, w, phi, t, z0)| {
            let q0 = [z0, 0.0, 0.0];
            let mut s = State::default();
            for i in 0..3 {
                let (sn, cs) = (w[i] * t + phi[i]).sin_cos();
                s.q[i] = q0[i] + amp[i] * sn;
                s.qd[i] = amp[i] * w[i] * cs;
                s.qdd[i] = -amp[i] * w[i] * w[i] * sn;
            }
            s
        })
}

/// Whether `s` lies inside `p`'s workspace (MODEL.md section 14). The sampling boxes reach
/// past the paper robot's leg_length limits; states outside must be refused, and are skipped.
fn inside(p: &Params, s: &State) -> bool {
    let kin = rps3_model::home_pose(&p.to_array(), &s.q);
    p.workspace().check(&s.q, &kin.leg_len, kin.det_ja).is_ok()
}

fn robots() -> [Params; 2] {
    [Params::paper(), Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn power_balance(s in smooth_trajectory_state()) {
        for p in robots() {
            if !inside(&p, &s) {
                prop_assert!(matches!(inverse_dynamics(&p, &s), Err(rps3_model::EvalError::Workspace(_))));
                continue;
            }
            let out = inverse_dynamics(&p, &s).unwrap();
            let actuator: f64 = (0..3).map(|i| out.force[i] * out.leg_rate[i]).sum();
            let (rate, scale) = energy_rate(&p, &s);
            let scale = scale.max((0..3).map(|i| (out.force[i] * out.leg_rate[i]).abs()).sum());
            prop_assert!((actuator - rate).abs() <= 1e-9 * scale,
                "sum F ld = {actuator}, dE/dt - P_ext = {rate}, scale {scale}");
        }
    }

    #[test]
    fn constraints_hold(s in workspace_state()) {
        for p in robots() {
            let c = Chain::evaluate(&p, &s, Loads::All);
            let legs = &p.get().legs;
            let tip = |i: usize| c.pos + c.r[i];
            prop_assert!((tip(0).x - legs[0].base[0]).abs() <= 1e-14);
            prop_assert!((tip(1).y - legs[1].base[1]).abs() <= 1e-14);
            prop_assert!((tip(2).y - legs[2].base[1]).abs() <= 1e-14);
            for i in 0..3 {
                let l = (tip(i) - nalgebra::Vector3::from(legs[i].base)).norm();
                prop_assert!((l - c.leg_len[i]).abs() <= 1e-14);
            }
        }
    }

    #[test]
    fn forward_inverts_inverse(s in workspace_state()) {
        for p in robots() {
            if !inside(&p, &s) {
                prop_assert!(matches!(inverse_dynamics(&p, &s), Err(rps3_model::EvalError::Workspace(_))));
                continue;
            }
            let out = inverse_dynamics(&p, &s).unwrap();
            let fwd = forward_dynamics(&p, &s.q, &s.qd, &out.force).unwrap();
            let scale = s.qdd.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
            for i in 0..3 {
                prop_assert!((fwd.qdd[i] - s.qdd[i]).abs() <= 1e-9 * scale,
                    "qdd[{i}]: {} vs {}", fwd.qdd[i], s.qdd[i]);
            }
        }
    }
}
