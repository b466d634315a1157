//! The C structs of the ABI: the parameter set, mirroring the parameter file of MODEL.md
//! sections 8 and 14 field by field, the full inverse-dynamics output, and the design outputs
//! of sections 11 and 12 (joint reactions; the `[hydraulics]` table and its quantities).
//!
//! Every struct holds only `double`s, so `rps3_params` is exactly the 45 values of the flat
//! parameter layout (`rps3_model::PARAM_NAMES`) followed by the 12 of the limits
//! (`rps3_model::LIMIT_NAMES`), in the same order, with no padding; the conversions below are
//! nonetheless written field by field so that they do not depend on that.

#![allow(non_camel_case_types)]

use rps3_model::{
    HydraulicOutput, Hydraulics, InverseOutput, Params, Reactions, N_HYDRAULIC_OUT, N_LIMITS,
    N_PARAMS, N_REACTIONS,
};

/// The platform: mass (kg), inertia about its centre of mass in frame B (kg m^2, symmetric),
/// external force (N) and torque (N m), both given in B and applied at the centre of mass.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_platform {
    pub mass: f64,
    /// Row-major: `inertia[i][j]` is the file's `platform.inertia[i+1,j+1]`.
    pub inertia: [[f64; 3]; 3],
    pub external_force: [f64; 3],
    pub external_torque: [f64; 3],
}

/// The cylinder of each leg (the part on the revolute joint).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_cylinder {
    /// kg.
    pub mass: f64,
    /// Distance of the centre of mass from the revolute joint (m).
    pub com_from_base: f64,
    /// Inertia about the centre of mass, across and along the leg axis (kg m^2).
    pub inertia_transverse: f64,
    pub inertia_axial: f64,
}

/// The piston of each leg (the part on the spherical joint).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_piston {
    /// kg.
    pub mass: f64,
    /// Distance of the centre of mass from the spherical joint (m).
    pub com_from_tip: f64,
    /// Inertia about the centre of mass, across and along the leg axis (kg m^2).
    pub inertia_transverse: f64,
    pub inertia_axial: f64,
}

/// One leg's attachment points (m): `base` = a_i in frame A, `platform` = b_i in frame B.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_leg {
    pub base: [f64; 3],
    pub platform: [f64; 3],
}

/// The workspace limits (the `[limits]` table of the parameter file, MODEL.md section 14):
/// every evaluation function refuses a state outside them with RPS3_ERR_WORKSPACE, and
/// rps3_inverse_dynamics_explain / rps3_forward_dynamics_explain name the limit, the value
/// and the bound. Each range is `[min, max]`, both ends included.
///
/// rps3_params_load fills in the defaults of an absent key; rps3_params_paper gives the
/// paper robot's `leg_length = [0.30, 0.60]` with the other defaults.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_limits {
    /// Pin-to-pin length range of every actuator (m), `0 < min < max`. Default (no
    /// `limits.leg_length` in the file): `[0.5 x shortest, 2 x longest]` leg length at `home`.
    pub leg_length: [f64; 2],
    /// Range of z (m). Unbounded (the default): `{-INFINITY, INFINITY}`; one end may be
    /// infinite.
    pub z: [f64; 2],
    /// Range of beta (rad); unbounded as for `z` (the default).
    pub beta: [f64; 2],
    /// Range of gamma (rad); unbounded as for `z` (the default).
    pub gamma: [f64; 2],
    /// The home pose (z m, beta rad, gamma rad), default `{0.516, 0, 0}`: it fixes the
    /// assembly branch and the reference det JA(home). It must lie inside every limit.
    pub home: [f64; 3],
    /// Smallest admitted det JA(q) / det JA(home), in (0, 1], default 0.05: refuses poses near
    /// a singularity and poses on another assembly branch (where the ratio is negative).
    pub det_ja_ratio: f64,
}

/// A robot parameter set: the parameter file of MODEL.md sections 8 and 14 as a plain struct.
///
/// `leg[0]` is the file's first `[[leg]]` (leg 1, revolute axis along global X). The struct is
/// the 45 values of the flat parameter layout followed by the 12 of the limits, in order,
/// without padding (57 doubles). Fill it with rps3_params_paper() or rps3_params_load(); after
/// editing fields by hand, call rps3_params_validate() once (see the evaluation functions for
/// what they re-check).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_params {
    /// m/s^2, in frame A (z up).
    pub gravity: [f64; 3],
    pub platform: rps3_platform,
    pub cylinder: rps3_cylinder,
    pub piston: rps3_piston,
    pub leg: [rps3_leg; 3],
    /// Where the model is valid (MODEL.md section 14); the last field.
    pub limits: rps3_limits,
}

/// The full result of one inverse-dynamics evaluation.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_output {
    /// F1..F3: actuator forces (N) along each leg, positive extends the leg.
    pub force: [f64; 3],
    /// L1..L3: leg lengths (m), joint centre to joint centre.
    pub leg_len: [f64; 3],
    /// Ld1..Ld3: leg rates (m/s).
    pub leg_rate: [f64; 3],
    /// Ldd1..Ldd3: leg accelerations (m/s^2).
    pub leg_acc: [f64; 3],
    /// The dependent coordinates of the platform centre (m) and their rates (m/s).
    pub x: f64,
    pub y: f64,
    pub xd: f64,
    pub yd: f64,
    /// det JA (m^2); a pose with |det JA| below 1e-6 is refused as singular.
    pub det_ja: f64,
}

// The C side relies on this (the header documents it); a change of the structs that breaks
// it fails the build.
const _: () = assert!(std::mem::size_of::<rps3_params>() == (N_PARAMS + N_LIMITS) * 8);
const _: () = assert!(std::mem::size_of::<rps3_limits>() == N_LIMITS * 8);
const _: () = assert!(std::mem::size_of::<rps3_output>() == rps3_model::N_INVERSE_OUT * 8);

impl rps3_params {
    /// The values in the flat layout of `rps3_model::PARAM_NAMES`.
    pub fn to_array(&self) -> [f64; N_PARAMS] {
        let mut v = [0.0; N_PARAMS];
        let mut i = 0;
        let mut push = |xs: &[f64]| {
            v[i..i + xs.len()].copy_from_slice(xs);
            i += xs.len();
        };
        push(&self.gravity);
        let pl = &self.platform;
        push(&[pl.mass]);
        push(pl.inertia.as_flattened());
        push(&pl.external_force);
        push(&pl.external_torque);
        let c = &self.cylinder;
        push(&[
            c.mass,
            c.com_from_base,
            c.inertia_transverse,
            c.inertia_axial,
        ]);
        let p = &self.piston;
        push(&[
            p.mass,
            p.com_from_tip,
            p.inertia_transverse,
            p.inertia_axial,
        ]);
        for leg in &self.leg {
            push(&leg.base);
            push(&leg.platform);
        }
        debug_assert_eq!(i, N_PARAMS);
        v
    }

    /// The limits in the flat layout of `rps3_model::LIMIT_NAMES`.
    pub fn limits_array(&self) -> [f64; N_LIMITS] {
        let l = &self.limits;
        [
            l.leg_length[0],
            l.leg_length[1],
            l.z[0],
            l.z[1],
            l.beta[0],
            l.beta[1],
            l.gamma[0],
            l.gamma[1],
            l.home[0],
            l.home[1],
            l.home[2],
            l.det_ja_ratio,
        ]
    }

    /// The struct holding the flat-layout values `v` (parameters) and `l` (limits).
    pub fn from_arrays(v: &[f64; N_PARAMS], l: &[f64; N_LIMITS]) -> rps3_params {
        let v3 = |i: usize| [v[i], v[i + 1], v[i + 2]];
        rps3_params {
            gravity: v3(0),
            platform: rps3_platform {
                mass: v[3],
                inertia: [v3(4), v3(7), v3(10)],
                external_force: v3(13),
                external_torque: v3(16),
            },
            cylinder: rps3_cylinder {
                mass: v[19],
                com_from_base: v[20],
                inertia_transverse: v[21],
                inertia_axial: v[22],
            },
            piston: rps3_piston {
                mass: v[23],
                com_from_tip: v[24],
                inertia_transverse: v[25],
                inertia_axial: v[26],
            },
            leg: [0, 1, 2].map(|k| rps3_leg {
                base: v3(27 + 6 * k),
                platform: v3(30 + 6 * k),
            }),
            limits: rps3_limits {
                leg_length: [l[0], l[1]],
                z: [l[2], l[3]],
                beta: [l[4], l[5]],
                gamma: [l[6], l[7]],
                home: [l[8], l[9], l[10]],
                det_ja_ratio: l[11],
            },
        }
    }

    /// The struct of a validated parameter set, with its resolved limits.
    pub fn from_params(p: &Params) -> rps3_params {
        rps3_params::from_arrays(&p.to_array(), &p.limits_array())
    }
}

impl From<&InverseOutput> for rps3_output {
    fn from(o: &InverseOutput) -> rps3_output {
        rps3_output {
            force: o.force,
            leg_len: o.leg_len,
            leg_rate: o.leg_rate,
            leg_acc: o.leg_acc,
            x: o.x,
            y: o.y,
            xd: o.xd,
            yd: o.yd,
            det_ja: o.det_ja,
        }
    }
}

/// The joint reactions of one state (MODEL.md section 11): 27 doubles, in N and N m, every
/// vector in the base frame A (z up); `[i][k]` is leg i+1 (`leg[i]` of rps3_params), component
/// k = x, y, z. The struct is the flat layout fS1x, fS1y, fS1z, fS2x, ..., nR3z (27 doubles in
/// this order, no padding).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_reactions {
    /// `f_S,i` (N): the force exerted by the platform on the piston of leg i at its spherical
    /// joint b_i. The platform receives `-f_S,i`.
    pub f_s: [[f64; 3]; 3],
    /// `f_R,i` (N): the force exerted by the base on the cylinder of leg i at its revolute
    /// joint a_i.
    pub f_r: [[f64; 3]; 3],
    /// `n_R,i` (N m): the moment about a_i exerted by the base on the cylinder of leg i at its
    /// revolute joint. The joint is frictionless: `n_R,i` has no component along its axis
    /// (X for leg 1, Y for legs 2 and 3), to rounding.
    pub n_r: [[f64; 3]; 3],
}

/// The cylinder sizes of the optional `[hydraulics]` table of the parameter file (MODEL.md
/// section 12): every actuator is a double-acting cylinder of these sizes. Get one from
/// rps3_hydraulics_load() or fill it by hand and call rps3_hydraulics_validate() once.
///
/// Rules (those of the parameter file): finite diameters with `0 < rod_diameter <
/// bore_diameter`; `return_pressure` finite and `>= 0`; `supply_pressure` either NaN (none)
/// or finite and `>= 0`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_hydraulics {
    /// Bore (piston) diameter D (m); cap area `A_cap = pi D^2 / 4`.
    pub bore_diameter: f64,
    /// Rod diameter d (m); annulus area `A_ann = pi (D^2 - d^2) / 4`.
    pub rod_diameter: f64,
    /// Return (tank) pressure p_T (Pa), 0 when the file has none.
    pub return_pressure: f64,
    /// Supply pressure p_S (Pa), or NAN (any NaN) for "no supply pressure": the file has no
    /// `supply_pressure`, and the margins are then NaN (not an output).
    pub supply_pressure: f64,
}

/// The hydraulic quantities of one state (MODEL.md section 12), per cylinder (`[i]` is leg
/// i+1). 15 doubles in this order (p1..3, side1..3, Q1..3, P1..3, margin1..3), no padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_hydraulic_output {
    /// p_i (Pa): pressure of the loaded chamber. `F_i >= 0`: cap side, `(F_i + p_T A_ann) /
    /// A_cap`; `F_i < 0`: rod side, `(-F_i + p_T A_cap) / A_ann`.
    pub pressure: [f64; 3],
    /// +1.0: the cap side carries the load (`F_i >= 0`); -1.0: the rod side (`F_i < 0`).
    pub side: [f64; 3],
    /// Q_i (m^3/s): flow into the cylinder, `A_cap Ld_i` when `Ld_i >= 0` (into the cap
    /// chamber), else `A_ann |Ld_i|` (into the rod chamber); never negative.
    pub flow: [f64; 3],
    /// P_i (W): mechanical power `F_i Ld_i` delivered by the actuator (negative: the load
    /// drives the cylinder).
    pub power: [f64; 3],
    /// `p_S - p_i` (Pa): negative means the supply cannot hold the load. NaN when
    /// `supply_pressure` is NaN (none).
    pub margin: [f64; 3],
}

const _: () = assert!(std::mem::size_of::<rps3_reactions>() == N_REACTIONS * 8);
const _: () = assert!(std::mem::size_of::<rps3_hydraulics>() == 4 * 8);
const _: () = assert!(std::mem::size_of::<rps3_hydraulic_output>() == N_HYDRAULIC_OUT * 8);

impl From<&Reactions> for rps3_reactions {
    fn from(r: &Reactions) -> rps3_reactions {
        rps3_reactions {
            f_s: r.f_s,
            f_r: r.f_r,
            n_r: r.n_r,
        }
    }
}

impl rps3_reactions {
    /// The flat layout of `rps3_model::REACTION_NAMES`.
    pub fn to_array(&self) -> [f64; N_REACTIONS] {
        Reactions {
            f_s: self.f_s,
            f_r: self.f_r,
            n_r: self.n_r,
        }
        .to_array()
    }
}

impl From<&HydraulicOutput> for rps3_hydraulic_output {
    fn from(h: &HydraulicOutput) -> rps3_hydraulic_output {
        rps3_hydraulic_output {
            pressure: h.pressure,
            side: h.side,
            flow: h.flow,
            power: h.power,
            margin: h.margin,
        }
    }
}

impl rps3_hydraulic_output {
    /// The flat layout of `rps3_model::HYDRAULIC_NAMES`.
    pub fn to_array(&self) -> [f64; N_HYDRAULIC_OUT] {
        HydraulicOutput {
            pressure: self.pressure,
            side: self.side,
            flow: self.flow,
            power: self.power,
            margin: self.margin,
        }
        .to_array()
    }
}

impl rps3_hydraulics {
    /// The C struct of a `[hydraulics]` table: no supply pressure is NaN.
    pub fn from_model(h: &Hydraulics) -> rps3_hydraulics {
        rps3_hydraulics {
            bore_diameter: h.bore_diameter,
            rod_diameter: h.rod_diameter,
            return_pressure: h.return_pressure,
            supply_pressure: h.supply_pressure.unwrap_or(f64::NAN),
        }
    }

    /// The `[hydraulics]` table of the struct (not validated): a NaN supply pressure is none.
    pub fn to_model(&self) -> Hydraulics {
        Hydraulics {
            bore_diameter: self.bore_diameter,
            rod_diameter: self.rod_diameter,
            return_pressure: self.return_pressure,
            supply_pressure: (!self.supply_pressure.is_nan()).then_some(self.supply_pressure),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::{param_index, LIMIT_NAMES, PAPER_LIMITS, PARAM_NAMES};

    /// Every field, reached by name, holds the value the flat layout puts at its key path.
    #[test]
    fn fields_follow_the_flat_layout() {
        let flat: [f64; N_PARAMS] = std::array::from_fn(|i| i as f64);
        let lim: [f64; N_LIMITS] = std::array::from_fn(|i| (N_PARAMS + i) as f64);
        let p = rps3_params::from_arrays(&flat, &lim);
        let at = |name: &str| param_index(name).unwrap() as f64;
        let mut checked = 0;
        let mut check = |name: &str, value: f64| {
            assert_eq!(value, at(name), "field for {name}");
            checked += 1;
        };
        for i in 0..3 {
            check(&format!("gravity[{}]", i + 1), p.gravity[i]);
            check(
                &format!("platform.external_force[{}]", i + 1),
                p.platform.external_force[i],
            );
            check(
                &format!("platform.external_torque[{}]", i + 1),
                p.platform.external_torque[i],
            );
            for j in 0..3 {
                check(
                    &format!("platform.inertia[{},{}]", i + 1, j + 1),
                    p.platform.inertia[i][j],
                );
                check(&format!("leg[{}].base[{}]", i + 1, j + 1), p.leg[i].base[j]);
                check(
                    &format!("leg[{}].platform[{}]", i + 1, j + 1),
                    p.leg[i].platform[j],
                );
            }
        }
        check("platform.mass", p.platform.mass);
        check("cylinder.mass", p.cylinder.mass);
        check("cylinder.com_from_base", p.cylinder.com_from_base);
        check("cylinder.inertia_transverse", p.cylinder.inertia_transverse);
        check("cylinder.inertia_axial", p.cylinder.inertia_axial);
        check("piston.mass", p.piston.mass);
        check("piston.com_from_tip", p.piston.com_from_tip);
        check("piston.inertia_transverse", p.piston.inertia_transverse);
        check("piston.inertia_axial", p.piston.inertia_axial);
        assert_eq!(checked, PARAM_NAMES.len());
        assert_eq!(p.to_array(), flat);

        // The limits, by name, hold the value at their key path in LIMIT_NAMES.
        let at_limit =
            |name: &str| (N_PARAMS + LIMIT_NAMES.iter().position(|n| *n == name).unwrap()) as f64;
        let l = &p.limits;
        let mut by_name = vec![("limits.det_ja_ratio".to_string(), l.det_ja_ratio)];
        for k in 0..2 {
            for (key, range) in [
                ("leg_length", l.leg_length),
                ("z", l.z),
                ("beta", l.beta),
                ("gamma", l.gamma),
            ] {
                by_name.push((format!("limits.{key}[{}]", k + 1), range[k]));
            }
        }
        for k in 0..3 {
            by_name.push((format!("limits.home[{}]", k + 1), l.home[k]));
        }
        for (name, value) in &by_name {
            assert_eq!(*value, at_limit(name), "field for {name}");
        }
        assert_eq!(by_name.len(), LIMIT_NAMES.len());
        assert_eq!(p.limits_array(), lim);

        // In memory, the struct is the two flat layouts one after the other.
        let raw: [f64; N_PARAMS + N_LIMITS] = unsafe { std::mem::transmute(p) };
        let both: Vec<f64> = flat.iter().chain(&lim).copied().collect();
        assert_eq!(raw.as_slice(), both.as_slice());
    }

    #[test]
    fn paper_struct_round_trips() {
        let paper = Params::paper();
        let s = rps3_params::from_params(&paper);
        assert_eq!(s.platform.mass, 1821.55);
        assert_eq!(s.leg[1].platform, [-0.208, 2.057, -0.056]);
        assert_eq!(s.limits.leg_length, [0.30, 0.60]);
        assert_eq!(s.limits.z, [f64::NEG_INFINITY, f64::INFINITY]);
        assert_eq!(s.limits_array(), PAPER_LIMITS);
        let back = Params::from_arrays(&s.to_array(), &s.limits_array()).unwrap();
        assert_eq!(back.to_array(), paper.to_array());
        assert_eq!(back.workspace(), paper.workspace());
    }

    /// The design structs are exactly their flat layouts (`Reactions::to_array`,
    /// `HydraulicOutput::to_array`), as the header promises C callers who treat them as rows.
    #[test]
    fn design_structs_are_their_flat_layouts() {
        let a: [f64; N_REACTIONS] = std::array::from_fn(|i| i as f64);
        let r = rps3_reactions::from(&Reactions::from_array(&a));
        // SAFETY: both are 27 doubles (checked at compile time above); any bits are valid.
        let raw: [f64; N_REACTIONS] = unsafe { std::mem::transmute(r) };
        assert_eq!(raw, a);
        assert_eq!(r.to_array(), a);
        assert_eq!(r.f_r[1][2], 14.0, "fR2z");
        let h: [f64; N_HYDRAULIC_OUT] = std::array::from_fn(|i| i as f64);
        let o = rps3_hydraulic_output::from(&HydraulicOutput::from_array(&h));
        // SAFETY: as above, 15 doubles.
        let raw: [f64; N_HYDRAULIC_OUT] = unsafe { std::mem::transmute(o) };
        assert_eq!(raw, h);
        assert_eq!(o.to_array(), h);
        for supply in [Some(2e7), None] {
            let m = Hydraulics {
                bore_diameter: 0.1,
                rod_diameter: 0.05,
                return_pressure: 1e5,
                supply_pressure: supply,
            };
            let c = rps3_hydraulics::from_model(&m);
            assert_eq!(c.supply_pressure.is_nan(), supply.is_none());
            assert_eq!(c.to_model(), m);
        }
    }
}

/// The inverse-dynamics Jacobians of one state (MODEL.md section 13), exact: `[i][j]` is the
/// derivative of F(i+1) with respect to coordinate j (z, beta, gamma), of its rate, or of its
/// second derivative. Units: N/m and N/rad; N s/m and N s/rad; N s^2/m and N s^2/rad. 27
/// doubles, no padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_jacobians {
    /// dF/dq.
    pub df_dq: [[f64; 3]; 3],
    /// dF/dqd.
    pub df_dqd: [[f64; 3]; 3],
    /// M = dF/dqdd (the mass matrix; not symmetric in these coordinates).
    pub mass_matrix: [[f64; 3]; 3],
}

/// The linearization `xdot = A x + B u` of the force-driven forward dynamics (MODEL.md
/// section 13) with x = (z, beta, gamma, zd, betad, gammad), u = (F1, F2, F3): exact, row-major.
/// 54 doubles, no padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_linearization {
    /// A = df/dx (6x6): [[0, I], [d qdd/dq, d qdd/dqd]].
    pub a: [[f64; 6]; 6],
    /// B = df/du (6x3): [[0], [M^-1]].
    pub b: [[f64; 3]; 6],
}

const _: () = assert!(std::mem::size_of::<rps3_jacobians>() == rps3_model::N_JACOBIANS * 8);
const _: () = assert!(std::mem::size_of::<rps3_linearization>() == rps3_model::N_LINEARIZATION * 8);

impl From<&rps3_model::InverseJacobians> for rps3_jacobians {
    fn from(j: &rps3_model::InverseJacobians) -> rps3_jacobians {
        rps3_jacobians { df_dq: j.df_dq, df_dqd: j.df_dqd, mass_matrix: j.mass_matrix }
    }
}

impl From<&rps3_model::Linearization> for rps3_linearization {
    fn from(l: &rps3_model::Linearization) -> rps3_linearization {
        rps3_linearization { a: l.a, b: l.b }
    }
}
