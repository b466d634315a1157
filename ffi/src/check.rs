//! The parameter check of the evaluation functions: cheap, allocation-free, and never
//! stricter than the full validation of `rps3_model` (`rps3_params_validate`).
//!
//! Why not the full validation on every call: it formats the key paths of its messages and
//! computes the principal moments of the platform inertia; measured through the C ABI it
//! costs 2 to 3.5 us per call, about ten times a whole inverse-dynamics evaluation with the
//! generated kernel (0.25 to 0.3 us per call, this check included), and it allocates. A struct from rps3_params_paper / rps3_params_load is valid; what a
//! caller may break by editing fields is caught here when it would make the result
//! meaningless or engine-dependent (non-finite values, non-positive masses, negative
//! offsets or inertias, an asymmetric platform inertia, legs 2 and 3 not mirror images).
//! Positive definiteness and the triangle inequality of the platform inertia are left to
//! rps3_params_validate: violating them gives finite, engine-independent numbers for a body
//! that cannot exist, which the header tells the caller to rule out by validating once.

use rps3_model::N_PARAMS;

use crate::types::rps3_params;

/// The tolerances of `rps3_model`'s validation (its `validate.rs`): the same numbers, so
/// that a set it accepts is never refused here. The test below pins them at the boundary.
const SYMMETRY_TOL: f64 = 1e-9;
const GEOMETRY_TOL: f64 = 1e-12;

/// True if the evaluation functions may run on `p`.
pub(crate) fn evaluable(p: &rps3_params, flat: &[f64; N_PARAMS]) -> bool {
    if !flat.iter().all(|v| v.is_finite()) {
        return false;
    }
    let parts = [
        (
            p.cylinder.mass,
            p.cylinder.com_from_base,
            p.cylinder.inertia_transverse,
            p.cylinder.inertia_axial,
        ),
        (
            p.piston.mass,
            p.piston.com_from_tip,
            p.piston.inertia_transverse,
            p.piston.inertia_axial,
        ),
    ];
    if p.platform.mass <= 0.0 {
        return false;
    }
    for (mass, com, it, ia) in parts {
        if mass <= 0.0 || com < 0.0 || it < 0.0 || ia < 0.0 || ia > 2.0 * it {
            return false;
        }
    }
    let i = &p.platform.inertia;
    let scale = i.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for (r, s) in [(0, 1), (0, 2), (1, 2)] {
        if (i[r][s] - i[s][r]).abs() > SYMMETRY_TOL * scale {
            return false;
        }
    }
    let (l2, l3) = (&p.leg[1], &p.leg[2]);
    let mirror = [
        (l3.base[1], l2.base[1]),
        (l3.platform[1], l2.platform[1]),
        (l3.platform[2], l2.platform[2]),
    ];
    mirror.iter().all(|(a, b)| (a - b).abs() <= GEOMETRY_TOL)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::{param_index, Params, PARAM_NAMES};

    fn flat_ok(v: &[f64; N_PARAMS]) -> bool {
        evaluable(&rps3_params::from_array(v), v)
    }

    fn paper() -> [f64; N_PARAMS] {
        Params::paper().to_array()
    }

    fn with(name: &str, value: f64) -> [f64; N_PARAMS] {
        let mut v = paper();
        v[param_index(name).unwrap()] = value;
        v
    }

    #[test]
    fn valid_sets_pass() {
        assert!(flat_ok(&paper()));
        let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
        assert!(flat_ok(&h2.to_array()));
    }

    /// Each rule refuses what it is for, and the full validation refuses it too.
    #[test]
    fn each_rule_refuses_and_agrees_with_validation() {
        let cases = [
            with("gravity[2]", f64::NAN),
            with("leg[3].platform[3]", f64::INFINITY),
            with("platform.mass", 0.0),
            with("cylinder.mass", -1.0),
            with("piston.mass", 0.0),
            with("cylinder.com_from_base", -0.01),
            with("piston.com_from_tip", -0.01),
            with("cylinder.inertia_transverse", -0.01),
            with("piston.inertia_axial", -1e-6),
            with("cylinder.inertia_axial", 0.1),
            with("platform.inertia[1,2]", 1.0),
            with("platform.inertia[3,2]", -1069.0),
            with("leg[3].base[2]", 2.2),
            with("leg[2].platform[2]", 2.05),
            with("leg[3].platform[3]", -0.05),
        ];
        for v in cases {
            assert!(!flat_ok(&v), "accepted {v:?}");
            assert!(
                Params::from_array(&v).is_err(),
                "validation accepts what the check refuses: {v:?}"
            );
        }
    }

    /// At the tolerances' edges the check accepts whatever validation accepts: never stricter.
    #[test]
    fn never_stricter_than_validation_at_the_tolerances() {
        let base = paper();
        let i23 = param_index("platform.inertia[2,3]").unwrap();
        let a3y = param_index("leg[3].base[2]").unwrap();
        let b3z = param_index("leg[3].platform[3]").unwrap();
        let scale = 3760.0;
        let mut n_valid = 0;
        for k in -20..=20 {
            let f = 1.0 + k as f64 * 0.05; // 0 .. 2 times each tolerance
            for (idx, delta) in [
                (i23, SYMMETRY_TOL * scale * f),
                (a3y, GEOMETRY_TOL * f),
                (b3z, -GEOMETRY_TOL * f),
            ] {
                let mut v = base;
                v[idx] += delta;
                if Params::from_array(&v).is_ok() {
                    n_valid += 1;
                    assert!(
                        flat_ok(&v),
                        "{} off by {delta:e}: valid, but refused",
                        PARAM_NAMES[idx]
                    );
                }
            }
        }
        assert!(n_valid > 10, "the sweep must reach valid sets ({n_valid})");
    }

    /// Random edits of the paper set: whenever the check refuses, validation refuses too.
    #[test]
    fn random_edits_refused_only_when_invalid() {
        let mut state = 0x1234_5678_9ABC_DEF0u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let (mut refused, mut accepted) = (0, 0);
        for _ in 0..5000 {
            let mut v = paper();
            let idx = (next() % N_PARAMS as u64) as usize;
            let r = (next() >> 11) as f64 / (1u64 << 53) as f64;
            v[idx] = match next() % 4 {
                0 => -v[idx],
                1 => v[idx] * (2.0 * r - 0.5),
                2 => v[idx] + (r - 0.5) * 1e-9,
                _ => (r - 0.5) * 10.0,
            };
            if flat_ok(&v) {
                accepted += 1;
            } else {
                refused += 1;
                assert!(
                    Params::from_array(&v).is_err(),
                    "refused a valid set: {} = {}",
                    PARAM_NAMES[idx],
                    v[idx]
                );
            }
        }
        assert!(
            refused > 100 && accepted > 100,
            "refused {refused}, accepted {accepted}"
        );
    }
}
