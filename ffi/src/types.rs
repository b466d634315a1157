//! The C structs of the ABI: the parameter set, mirroring the parameter file of MODEL.md
//! section 8 field by field, and the full inverse-dynamics output.
//!
//! Every struct holds only `double`s, so `rps3_params` is exactly the 45 values of the flat
//! layout (`rps3_model::PARAM_NAMES`) in the same order, with no padding; the conversions
//! below are nonetheless written field by field so that they do not depend on that.

#![allow(non_camel_case_types)]

use rps3_model::{InverseOutput, Params, N_PARAMS};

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

/// A robot parameter set: the parameter file of MODEL.md section 8 as a plain struct.
///
/// `leg[0]` is the file's first `[[leg]]` (leg 1, revolute axis along global X). The struct is
/// the 45 values of the flat parameter layout in order, without padding. Fill it with
/// rps3_params_paper() or rps3_params_load(); after editing fields by hand, call
/// rps3_params_validate() once (see the evaluation functions for what they re-check).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct rps3_params {
    /// m/s^2, in frame A (z up).
    pub gravity: [f64; 3],
    pub platform: rps3_platform,
    pub cylinder: rps3_cylinder,
    pub piston: rps3_piston,
    pub leg: [rps3_leg; 3],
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
const _: () = assert!(std::mem::size_of::<rps3_params>() == N_PARAMS * 8);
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

    /// The struct holding the flat-layout values `v`.
    pub fn from_array(v: &[f64; N_PARAMS]) -> rps3_params {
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
        }
    }

    /// The struct of a validated parameter set.
    pub fn from_params(p: &Params) -> rps3_params {
        rps3_params::from_array(&p.to_array())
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

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::{param_index, PARAM_NAMES};

    /// Every field, reached by name, holds the value the flat layout puts at its key path.
    #[test]
    fn fields_follow_the_flat_layout() {
        let flat: [f64; N_PARAMS] = std::array::from_fn(|i| i as f64);
        let p = rps3_params::from_array(&flat);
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
    }

    #[test]
    fn paper_struct_round_trips() {
        let paper = Params::paper();
        let s = rps3_params::from_params(&paper);
        assert_eq!(s.platform.mass, 1821.55);
        assert_eq!(s.leg[1].platform, [-0.208, 2.057, -0.056]);
        assert_eq!(Params::from_array(&s.to_array()).unwrap(), paper);
    }
}
