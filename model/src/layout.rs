//! The flat parameter layout: one `f64` per scalar of the parameter file, in file order.
//! Generated kernels, the C ABI and the FMUs all index parameters this way, and the names
//! are the key paths used in error messages and as FMU variable names.

use crate::params::{LegGeometry, LegPart, ParamFile, Platform};

/// Number of scalars in a parameter set.
pub const N_PARAMS: usize = 45;

/// Key path of every scalar, in layout order (indices are 1-based, as in the messages).
pub const PARAM_NAMES: [&str; N_PARAMS] = [
    "gravity[1]",
    "gravity[2]",
    "gravity[3]",
    "platform.mass",
    "platform.inertia[1,1]",
    "platform.inertia[1,2]",
    "platform.inertia[1,3]",
    "platform.inertia[2,1]",
    "platform.inertia[2,2]",
    "platform.inertia[2,3]",
    "platform.inertia[3,1]",
    "platform.inertia[3,2]",
    "platform.inertia[3,3]",
    "platform.external_force[1]",
    "platform.external_force[2]",
    "platform.external_force[3]",
    "platform.external_torque[1]",
    "platform.external_torque[2]",
    "platform.external_torque[3]",
    "cylinder.mass",
    "cylinder.com_from_base",
    "cylinder.inertia_transverse",
    "cylinder.inertia_axial",
    "piston.mass",
    "piston.com_from_tip",
    "piston.inertia_transverse",
    "piston.inertia_axial",
    "leg[1].base[1]",
    "leg[1].base[2]",
    "leg[1].base[3]",
    "leg[1].platform[1]",
    "leg[1].platform[2]",
    "leg[1].platform[3]",
    "leg[2].base[1]",
    "leg[2].base[2]",
    "leg[2].base[3]",
    "leg[2].platform[1]",
    "leg[2].platform[2]",
    "leg[2].platform[3]",
    "leg[3].base[1]",
    "leg[3].base[2]",
    "leg[3].base[3]",
    "leg[3].platform[1]",
    "leg[3].platform[2]",
    "leg[3].platform[3]",
];

/// Index of a key path in the flat layout.
///
/// ```
/// assert_eq!(rps3_model::param_index("leg[2].platform[1]"), Some(36));
/// ```
pub fn param_index(name: &str) -> Option<usize> {
    PARAM_NAMES.iter().position(|n| *n == name)
}

pub(crate) fn to_array(f: &ParamFile) -> [f64; N_PARAMS] {
    let mut v = Vec::with_capacity(N_PARAMS);
    v.extend_from_slice(&f.gravity);
    v.push(f.platform.mass);
    for row in &f.platform.inertia {
        v.extend_from_slice(row);
    }
    v.extend_from_slice(&f.platform.external_force);
    v.extend_from_slice(&f.platform.external_torque);
    for part in [&f.cylinder, &f.piston] {
        v.extend_from_slice(&[part.mass, part.com, part.inertia_transverse, part.inertia_axial]);
    }
    for leg in &f.legs {
        v.extend_from_slice(&leg.base);
        v.extend_from_slice(&leg.platform);
    }
    // A file with the wrong number of legs has no flat form; validation rejects it first.
    v.resize(N_PARAMS, f64::NAN);
    v.try_into().expect("length fixed above")
}

pub(crate) fn from_array(v: &[f64; N_PARAMS]) -> ParamFile {
    let v3 = |i: usize| [v[i], v[i + 1], v[i + 2]];
    let part = |i: usize| LegPart {
        mass: v[i],
        com: v[i + 1],
        inertia_transverse: v[i + 2],
        inertia_axial: v[i + 3],
    };
    ParamFile {
        gravity: v3(0),
        platform: Platform {
            mass: v[3],
            inertia: [v3(4), v3(7), v3(10)],
            external_force: v3(13),
            external_torque: v3(16),
        },
        cylinder: part(19),
        piston: part(23),
        legs: (0..3)
            .map(|i| LegGeometry { base: v3(27 + 6 * i), platform: v3(30 + 6 * i) })
            .collect(),
        limits: Default::default(),
    }
}
