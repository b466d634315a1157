//! The flat parameter layout: one value per scalar of the parameter file, in file order.
//! Generated kernels, the C ABI and the FMUs all index parameters this way, and the names
//! are the key paths used in error messages and as FMU variable names. Everything here is
//! derived from the one declaration, [`ParamFile`]'s fields.

use crate::limits::LimitSpec;
use crate::params::{LegGeometry, LegPart, ParamFile, Platform};

/// Number of scalars in a parameter set.
pub const N_PARAMS: usize = 45;

/// The key path of every scalar (1-based indices, as in the messages).
const NAMES: ParamFile<&str> = ParamFile {
    gravity: ["gravity[1]", "gravity[2]", "gravity[3]"],
    platform: Platform {
        mass: "platform.mass",
        inertia: [
            ["platform.inertia[1,1]", "platform.inertia[1,2]", "platform.inertia[1,3]"],
            ["platform.inertia[2,1]", "platform.inertia[2,2]", "platform.inertia[2,3]"],
            ["platform.inertia[3,1]", "platform.inertia[3,2]", "platform.inertia[3,3]"],
        ],
        external_force: ["platform.external_force[1]", "platform.external_force[2]", "platform.external_force[3]"],
        external_torque: ["platform.external_torque[1]", "platform.external_torque[2]", "platform.external_torque[3]"],
    },
    cylinder: LegPart {
        mass: "cylinder.mass",
        com: "cylinder.com_from_base",
        inertia_transverse: "cylinder.inertia_transverse",
        inertia_axial: "cylinder.inertia_axial",
    },
    piston: LegPart {
        mass: "piston.mass",
        com: "piston.com_from_tip",
        inertia_transverse: "piston.inertia_transverse",
        inertia_axial: "piston.inertia_axial",
    },
    legs: [
        LegGeometry {
            base: ["leg[1].base[1]", "leg[1].base[2]", "leg[1].base[3]"],
            platform: ["leg[1].platform[1]", "leg[1].platform[2]", "leg[1].platform[3]"],
        },
        LegGeometry {
            base: ["leg[2].base[1]", "leg[2].base[2]", "leg[2].base[3]"],
            platform: ["leg[2].platform[1]", "leg[2].platform[2]", "leg[2].platform[3]"],
        },
        LegGeometry {
            base: ["leg[3].base[1]", "leg[3].base[2]", "leg[3].base[3]"],
            platform: ["leg[3].platform[1]", "leg[3].platform[2]", "leg[3].platform[3]"],
        },
    ],
    limits: LimitSpec::NONE,
    hydraulics: None,
};

/// Key path of every scalar, in layout order (the names of [`ParamFile::to_array`]).
pub const PARAM_NAMES: [&str; N_PARAMS] = NAMES.to_array();

/// Index of a key path in the flat layout.
///
/// ```
/// assert_eq!(rps3_model::param_index("leg[2].platform[1]"), Some(36));
/// ```
pub fn param_index(name: &str) -> Option<usize> {
    PARAM_NAMES.iter().position(|n| *n == name)
}

impl<T: Copy> ParamFile<T> {
    /// The flat layout: gravity, platform (mass, inertia row-major, external force and
    /// torque), cylinder and piston (mass, com, transverse and axial inertia), then per leg
    /// base and platform point.
    #[rustfmt::skip]
    pub const fn to_array(&self) -> [T; N_PARAMS] {
        let (g, p, c, q, l) = (&self.gravity, &self.platform, &self.cylinder, &self.piston, &self.legs);
        let (i, f, n) = (&p.inertia, &p.external_force, &p.external_torque);
        [
            g[0], g[1], g[2],
            p.mass, i[0][0], i[0][1], i[0][2], i[1][0], i[1][1], i[1][2], i[2][0], i[2][1], i[2][2],
            f[0], f[1], f[2], n[0], n[1], n[2],
            c.mass, c.com, c.inertia_transverse, c.inertia_axial,
            q.mass, q.com, q.inertia_transverse, q.inertia_axial,
            l[0].base[0], l[0].base[1], l[0].base[2], l[0].platform[0], l[0].platform[1], l[0].platform[2],
            l[1].base[0], l[1].base[1], l[1].base[2], l[1].platform[0], l[1].platform[1], l[1].platform[2],
            l[2].base[0], l[2].base[1], l[2].base[2], l[2].platform[0], l[2].platform[1], l[2].platform[2],
        ]
    }

    /// The inverse of [`to_array`](Self::to_array), with no `[limits]` table.
    pub fn from_array(v: &[T; N_PARAMS]) -> ParamFile<T> {
        let v3 = |i: usize| [v[i], v[i + 1], v[i + 2]];
        let part = |i: usize| LegPart { mass: v[i], com: v[i + 1], inertia_transverse: v[i + 2], inertia_axial: v[i + 3] };
        let leg = |i: usize| LegGeometry { base: v3(27 + 6 * i), platform: v3(30 + 6 * i) };
        ParamFile {
            gravity: v3(0),
            platform: Platform { mass: v[3], inertia: [v3(4), v3(7), v3(10)], external_force: v3(13), external_torque: v3(16) },
            cylinder: part(19),
            piston: part(23),
            legs: [leg(0), leg(1), leg(2)],
            limits: LimitSpec::NONE,
            hydraulics: None,
        }
    }

    /// Every scalar through `f`, in layout order; the limits are kept.
    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> ParamFile<U> {
        let mut out = ParamFile::from_array(&self.to_array().map(f));
        out.limits = self.limits;
        out.hydraulics = self.hydraulics;
        out
    }
}

impl<T: Copy> ParamFile<T> {
    /// `a_i`, the base point of leg `leg` (0-based) in frame A.
    pub fn base(&self, leg: usize) -> [T; 3] {
        self.legs[leg].base
    }
    /// `b_i`, the platform point of leg `leg` (0-based) in frame B.
    pub fn platform_point(&self, leg: usize) -> [T; 3] {
        self.legs[leg].platform
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_values_share_the_layout() {
        assert_eq!(PARAM_NAMES[36], "leg[2].platform[1]");
        assert_eq!(PARAM_NAMES.len(), N_PARAMS);
        let unique: std::collections::HashSet<_> = PARAM_NAMES.iter().collect();
        assert_eq!(unique.len(), N_PARAMS);
        let values: [f64; N_PARAMS] = std::array::from_fn(|i| i as f64);
        let f = ParamFile::from_array(&values);
        assert_eq!(f.to_array(), values);
        assert_eq!(f.map(|v| v * 2.0).to_array(), values.map(|v| v * 2.0));
        assert_eq!(f.legs[1].platform[0], 36.0);
        assert_eq!(f.piston.com, 24.0);
    }
}
