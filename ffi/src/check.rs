//! The parameter check of the evaluation functions: cheap, allocation-free, and never
//! stricter than the full validation of `rps3_model` (`rps3_params_validate`).
//!
//! Why not the full validation on every call: it formats the key paths of its messages and
//! computes the principal moments of the platform inertia; measured through the C ABI it
//! costs 2 to 3.5 us per call, about ten times a whole inverse-dynamics evaluation with the
//! generated kernel (0.25 to 0.3 us per call, this check included), and it allocates. A
//! struct from rps3_params_paper / rps3_params_load is valid; what a caller may break by
//! editing fields is caught here when it would make the result meaningless or
//! engine-dependent (non-finite values, non-positive masses, negative offsets or inertias, an
//! asymmetric platform inertia, legs 2 and 3 not mirror images).
//! Positive definiteness and the triangle inequality of the platform inertia are left to
//! rps3_params_validate: violating them gives finite, engine-independent numbers for a body
//! that cannot exist, which the header tells the caller to rule out by validating once.
//!
//! The limits (MODEL.md section 14) are checked by every rule of the validation, since each
//! one is cheap and a broken one would make the workspace check meaningless: finite leg
//! length bounds with `0 < min < max`; coordinate ranges without NaN, with a lower bound below
//! +inf, an upper bound above -inf and `min < max`; a finite ratio in (0, 1]; a finite home
//! pose that is not singular (`|det JA(home)| >= DET_JA_MIN`, which also makes the ratio finite)
//! and lies inside the coordinate ranges, with its leg lengths inside `leg_length`. The home
//! pose's kinematics (`rps3_model::home_pose`, the function validation uses) give
//! `det JA(home)`, so the workspace is built here, once per call (the batch: once).

use rps3_model::{home_pose, Hydraulics, Limits, Workspace, DET_JA_MIN, GEOMETRY_TOL, N_LIMITS, N_PARAMS, SYMMETRY_TOL};

use crate::types::{rps3_hydraulics, rps3_params};

// The tolerances are `rps3_model`'s validation's own (SYMMETRY_TOL, GEOMETRY_TOL), so that a
// set it accepts is never refused here; the tests below pin the two at the boundary.

/// The workspace of `p` if the evaluation functions may run on it (`flat` and `limits` are
/// its two flat layouts), `None` if they must refuse it.
pub(crate) fn evaluable(
    p: &rps3_params,
    flat: &[f64; N_PARAMS],
    limits: &[f64; N_LIMITS],
) -> Option<Workspace> {
    if !physical_ok(p, flat) {
        return None;
    }
    limits_ok(flat, &Limits::from_array(limits))
}

/// The workspace of `p` if it passes every rule of the full validation of `rps3_model`
/// (`Params::from_arrays`), `None` if not: the cheap check above and the two rules it leaves
/// out, a positive definite platform inertia whose principal moments satisfy the triangle
/// inequality, computed exactly as the validation computes them (the same closed form,
/// [`rps3_model::symmetric_eigenvalues`], and the same comparisons). Allocates nothing, so that
/// rps3_params_validate and rps3_prepare allocate only to write the message of an invalid
/// set. The tests below compare the verdict with the validation's on every rule's edge and
/// on random sets.
pub(crate) fn valid(p: &rps3_params, flat: &[f64; N_PARAMS], limits: &[f64; N_LIMITS]) -> Option<Workspace> {
    let ws = evaluable(p, flat, limits)?;
    let e = rps3_model::symmetric_eigenvalues(&p.platform.inertia);
    if e[0] <= 0.0 || e[0] + e[1] < e[2] * (1.0 - 1e-12) {
        return None;
    }
    Some(ws)
}

/// The rules on the physical parameters (sections 8 of MODEL.md).
fn physical_ok(p: &rps3_params, flat: &[f64; N_PARAMS]) -> bool {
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

/// The rules of the limits (MODEL.md section 14), exactly those of the validation; the
/// workspace with `det JA(home)` when they hold. Every comparison is written so that NaN
/// fails it.
fn limits_ok(flat: &[f64; N_PARAMS], l: &Limits) -> Option<Workspace> {
    let [lo, hi] = l.leg_length;
    let mut ok = lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi;
    for [lo, hi] in [l.z, l.beta, l.gamma] {
        ok &= !lo.is_nan()
            && lo != f64::INFINITY
            && !hi.is_nan()
            && hi != f64::NEG_INFINITY
            && lo < hi;
    }
    ok &= l.det_ja_ratio.is_finite() && l.det_ja_ratio > 0.0 && l.det_ja_ratio <= 1.0;
    ok &= l.home.iter().all(|v| v.is_finite());
    if !ok {
        return None;
    }
    let home = home_pose(flat, &l.home);
    ok &= home.det_ja.abs() >= DET_JA_MIN;
    for (k, r) in [l.z, l.beta, l.gamma].into_iter().enumerate() {
        ok &= l.home[k] >= r[0] && l.home[k] <= r[1];
    }
    for len in home.leg_len {
        ok &= len >= lo && len <= hi;
    }
    ok.then_some(Workspace {
        limits: *l,
        det_ja_home: home.det_ja,
    })
}

/// The `[hydraulics]` table of a C struct if rps3_hydraulic_quantities may run on it, `None`
/// if it must refuse it: exactly the rules of `rps3_model`'s validation (MODEL.md section 12;
/// the tests below compare the two on every edge), written here because that validation
/// allocates (its messages) and the evaluation path must not. Every comparison fails on NaN,
/// except that a NaN supply pressure is the documented "none".
pub(crate) fn hydraulics(h: &rps3_hydraulics) -> Option<Hydraulics> {
    let finite_positive = |v: f64| v.is_finite() && v > 0.0;
    let pressure = |v: f64| v.is_finite() && v >= 0.0;
    let h = h.to_model();
    let ok = finite_positive(h.bore_diameter)
        && finite_positive(h.rod_diameter)
        && h.rod_diameter < h.bore_diameter
        && pressure(h.return_pressure)
        && match h.supply_pressure {
            Some(p) => pressure(p),
            None => true,
        };
    ok.then_some(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rps3_model::{param_index, Params, LIMIT_NAMES, PAPER_LIMITS, PARAM_NAMES};

    /// The parameters and the limits, one flat array (the struct's memory order).
    type All = [f64; N_PARAMS + N_LIMITS];

    fn split(v: &All) -> ([f64; N_PARAMS], [f64; N_LIMITS]) {
        (
            v[..N_PARAMS].try_into().unwrap(),
            v[N_PARAMS..].try_into().unwrap(),
        )
    }

    fn check(v: &All) -> Option<Workspace> {
        let (flat, lim) = split(v);
        evaluable(&rps3_params::from_arrays(&flat, &lim), &flat, &lim)
    }

    fn flat_ok(v: &All) -> bool {
        check(v).is_some()
    }

    fn valid(v: &All) -> bool {
        let (flat, lim) = split(v);
        Params::from_arrays(&flat, &lim).is_ok()
    }

    fn join(p: &Params) -> All {
        let mut v = [0.0; N_PARAMS + N_LIMITS];
        v[..N_PARAMS].copy_from_slice(&p.to_array());
        v[N_PARAMS..].copy_from_slice(&p.limits_array());
        v
    }

    fn paper() -> All {
        join(&Params::paper())
    }

    fn index(name: &str) -> usize {
        param_index(name)
            .or_else(|| {
                LIMIT_NAMES
                    .iter()
                    .position(|n| *n == name)
                    .map(|i| N_PARAMS + i)
            })
            .unwrap_or_else(|| panic!("no parameter {name}"))
    }

    fn name(i: usize) -> &'static str {
        if i < N_PARAMS {
            PARAM_NAMES[i]
        } else {
            LIMIT_NAMES[i - N_PARAMS]
        }
    }

    fn with_all(edits: &[(&str, f64)]) -> All {
        let mut v = paper();
        for (name, value) in edits {
            v[index(name)] = *value;
        }
        v
    }

    fn with(name: &str, value: f64) -> All {
        with_all(&[(name, value)])
    }

    /// The paper robot's singular pose at beta = gamma = 0 (see tests/c/harness.c).
    const Z_SINGULAR: f64 = 0.086 - 0.416 * 0.101868 / 1.729312;

    fn h2() -> Params {
        Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()
    }

    #[test]
    fn valid_sets_pass_with_the_workspace_of_validation() {
        for p in [Params::paper(), h2()] {
            let v = join(&p);
            let ws = check(&v).expect("a valid set passes");
            // The workspace the evaluation functions use is validation's, bit for bit, and
            // the one rps3_generated builds from flat arrays.
            assert_eq!(ws, *p.workspace());
            assert_eq!(
                ws.det_ja_home.to_bits(),
                p.workspace().det_ja_home.to_bits()
            );
            let (flat, lim) = split(&v);
            assert_eq!(ws, Workspace::from_flat(&flat, &lim));
        }
        assert_eq!(paper()[N_PARAMS..], PAPER_LIMITS);
    }

    /// Each rule refuses what it is for, and the full validation refuses it too.
    #[test]
    fn each_rule_refuses_and_agrees_with_validation() {
        let inf = f64::INFINITY;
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
            // The limits.
            with("limits.leg_length[1]", f64::NAN),
            with("limits.leg_length[2]", inf),
            with("limits.leg_length[1]", -inf),
            with("limits.leg_length[1]", 0.0),
            with("limits.leg_length[1]", -0.1),
            with("limits.leg_length[1]", 0.6),
            with("limits.leg_length[2]", 0.2),
            with("limits.z[1]", f64::NAN),
            with("limits.z[1]", inf),
            with("limits.z[2]", f64::NAN),
            with("limits.z[2]", -inf),
            with_all(&[("limits.z[1]", 0.6), ("limits.z[2]", 0.4)]),
            with_all(&[("limits.beta[1]", 0.0), ("limits.beta[2]", 0.0)]),
            with_all(&[("limits.gamma[1]", inf), ("limits.gamma[2]", inf)]),
            with("limits.gamma[2]", f64::NAN),
            with("limits.det_ja_ratio", 0.0),
            with("limits.det_ja_ratio", -0.05),
            with("limits.det_ja_ratio", 1.5),
            with("limits.det_ja_ratio", 1.0 + f64::EPSILON),
            with("limits.det_ja_ratio", f64::NAN),
            with("limits.det_ja_ratio", inf),
            with("limits.home[1]", f64::NAN),
            with("limits.home[2]", inf),
            with("limits.home[3]", -inf),
            // Home outside a coordinate range, or with legs outside leg_length.
            with_all(&[("limits.z[1]", 0.3), ("limits.z[2]", 0.5)]),
            with_all(&[
                ("limits.gamma[1]", -0.01),
                ("limits.gamma[2]", 0.01),
                ("limits.home[3]", 0.02),
            ]),
            with("limits.beta[1]", 1e-9),
            with_all(&[
                ("limits.leg_length[1]", 0.2),
                ("limits.leg_length[2]", 0.435),
            ]),
            with("limits.leg_length[1]", 0.45),
            // Home at the singular pose (legs inside a wide range, so only det JA fails).
            with_all(&[
                ("limits.leg_length[1]", 0.01),
                ("limits.leg_length[2]", 3.0),
                ("limits.home[1]", Z_SINGULAR),
            ]),
        ];
        for v in cases {
            assert!(!flat_ok(&v), "accepted {v:?}");
            assert!(
                !valid(&v),
                "validation accepts what the check refuses: {v:?}"
            );
        }
    }

    /// At the tolerances' edges the check accepts whatever validation accepts: never stricter.
    #[test]
    fn never_stricter_than_validation_at_the_tolerances() {
        let base = paper();
        let i23 = index("platform.inertia[2,3]");
        let a3y = index("leg[3].base[2]");
        let b3z = index("leg[3].platform[3]");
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
                if valid(&v) {
                    n_valid += 1;
                    assert!(
                        flat_ok(&v),
                        "{} off by {delta:e}: valid, but refused",
                        name(idx)
                    );
                }
            }
        }
        assert!(n_valid > 10, "the sweep must reach valid sets ({n_valid})");
    }

    /// The limits' rules are validation's exactly: on edits of the limits alone the two agree
    /// on every set, at each rule's edge (closed ranges, ratio 1, |det JA(home)| = 1e-6).
    #[test]
    fn limits_agree_with_validation_at_the_edges() {
        let home_legs = Params::paper().workspace().limits.home;
        let mut cases = vec![
            with("limits.det_ja_ratio", 1.0),
            with("limits.det_ja_ratio", f64::MIN_POSITIVE),
            with("limits.det_ja_ratio", 5e-324),
            with_all(&[("limits.z[1]", 0.516), ("limits.z[2]", 0.6)]),
            with_all(&[("limits.z[1]", 0.3), ("limits.z[2]", 0.516)]),
            with_all(&[("limits.beta[1]", 0.0), ("limits.beta[2]", f64::INFINITY)]),
            with_all(&[
                ("limits.gamma[1]", -f64::INFINITY),
                ("limits.gamma[2]", 0.0),
            ]),
            with_all(&[("limits.gamma[1]", -1e-300), ("limits.gamma[2]", 5e-324)]),
            with("limits.leg_length[1]", 5e-324),
            with("limits.leg_length[2]", f64::MAX),
        ];
        assert_eq!(home_legs, [0.516, 0.0, 0.0]);
        // The home pose's shortest and longest legs as the bounds (closed range), and a hair
        // inside or outside them.
        let kin = home_pose(&paper()[..N_PARAMS].try_into().unwrap(), &home_legs);
        let (short, long) = (
            kin.leg_len.iter().copied().fold(f64::INFINITY, f64::min),
            kin.leg_len.iter().copied().fold(0.0, f64::max),
        );
        for ulps in [-1i64, 0, 1] {
            let step = |x: f64| f64::from_bits((x.to_bits() as i64 + ulps) as u64);
            cases.push(with("limits.leg_length[1]", step(short)));
            cases.push(with("limits.leg_length[2]", step(long)));
        }
        // A home pose swept through the singular pose: |det JA(home)| passes 1e-6.
        for k in -300..=300 {
            cases.push(with_all(&[
                ("limits.leg_length[1]", 0.01),
                ("limits.leg_length[2]", 3.0),
                ("limits.home[1]", Z_SINGULAR + k as f64 * 3e-10),
            ]));
        }
        let (mut n_valid, mut n_refused) = (0, 0);
        for v in &cases {
            let (ours, theirs) = (flat_ok(v), valid(v));
            assert_eq!(
                ours,
                theirs,
                "check {ours}, validation {theirs}: {:?}",
                &v[N_PARAMS..]
            );
            if theirs {
                n_valid += 1;
            } else {
                n_refused += 1;
            }
        }
        assert!(
            n_valid > 50 && n_refused > 50,
            "the edges must be reached from both sides ({n_valid} valid, {n_refused} refused)"
        );
    }

    /// Random edits of the paper set: whenever the check refuses, validation refuses too; on
    /// edits of the limits alone, the two agree.
    #[test]
    fn random_edits_refused_only_when_invalid() {
        let mut state = 0x1234_5678_9ABC_DEF0u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let n_all = N_PARAMS + N_LIMITS;
        let (mut refused, mut accepted, mut limit_edits) = (0, 0, [0, 0]);
        for _ in 0..8000 {
            let mut v = paper();
            let idx = (next() % n_all as u64) as usize;
            let r = (next() >> 11) as f64 / (1u64 << 53) as f64;
            v[idx] = match next() % 5 {
                0 => -v[idx],
                1 => v[idx] * (2.0 * r - 0.5),
                2 => v[idx] + (r - 0.5) * 1e-9,
                3 => [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0][(next() % 4) as usize],
                _ => (r - 0.5) * 10.0,
            };
            let ok = flat_ok(&v);
            if ok {
                accepted += 1;
            } else {
                refused += 1;
                assert!(
                    !valid(&v),
                    "refused a valid set: {} = {}",
                    name(idx),
                    v[idx]
                );
            }
            if idx >= N_PARAMS {
                limit_edits[ok as usize] += 1;
                assert_eq!(ok, valid(&v), "{} = {}: check {ok}", name(idx), v[idx]);
            }
        }
        assert!(
            refused > 100 && accepted > 100 && limit_edits.iter().all(|&n| n > 100),
            "refused {refused}, accepted {accepted}, limit edits refused/accepted {limit_edits:?}"
        );
    }

    fn fully_valid(v: &All) -> bool {
        let (flat, lim) = split(v);
        super::valid(&rps3_params::from_arrays(&flat, &lim), &flat, &lim).is_some()
    }

    /// `valid` is the full validation exactly: on the edit cases of the tests above, on
    /// random edits of every value, and on random platform inertias around the edges of
    /// positive definiteness and of the triangle inequality.
    #[test]
    fn valid_is_the_full_validation_exactly() {
        let mut state = 0x0BAD_5EED_1234_5678u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut cases = vec![paper(), join(&h2())];
        let n_all = N_PARAMS + N_LIMITS;
        for _ in 0..6000 {
            let mut v = paper();
            let idx = (next() % n_all as u64) as usize;
            let r = (next() >> 11) as f64 / (1u64 << 53) as f64;
            v[idx] = match next() % 5 {
                0 => -v[idx],
                1 => v[idx] * (2.0 * r - 0.5),
                2 => v[idx] + (r - 0.5) * 1e-9,
                3 => [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0][(next() % 4) as usize],
                _ => (r - 0.5) * 10.0,
            };
            cases.push(v);
        }
        // Inertias: diag(a, b, c) rotated, with a + b near c (triangle) or a near 0 (definite).
        let i11 = index("platform.inertia[1,1]");
        for k in 0..4000 {
            let mut u = || (next() >> 11) as f64 / (1u64 << 53) as f64;
            let (a, b) = (100.0 + 900.0 * u(), 100.0 + 900.0 * u());
            let c = if k % 2 == 0 { (a + b) * (1.0 + (u() - 0.5) * 4e-12) } else { 500.0 };
            let a = if k % 2 == 1 { (u() - 0.5) * 1e-9 } else { a };
            let (t, s) = (u() * 3.0, u() * 3.0);
            // R = Rz(t) Rx(s); I = R diag(a, b, c) R^T.
            let rz = [[t.cos(), -t.sin(), 0.0], [t.sin(), t.cos(), 0.0], [0.0, 0.0, 1.0]];
            let rx = [[1.0, 0.0, 0.0], [0.0, s.cos(), -s.sin()], [0.0, s.sin(), s.cos()]];
            let mut r = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    r[i][j] = (0..3).map(|m| rz[i][m] * rx[m][j]).sum();
                }
            }
            let d = [a, b, c];
            let mut v = paper();
            for i in 0..3 {
                for j in i..3 {
                    let x: f64 = (0..3).map(|m| r[i][m] * d[m] * r[j][m]).sum();
                    v[i11 + 3 * i + j] = x;
                    v[i11 + 3 * j + i] = x;
                }
            }
            cases.push(v);
        }
        let (mut n_valid, mut n_refused) = (0, 0);
        for v in &cases {
            let (ours, theirs) = (fully_valid(v), valid(v));
            assert_eq!(ours, theirs, "valid() {ours}, validation {theirs}: {v:?}");
            if theirs {
                n_valid += 1;
            } else {
                n_refused += 1;
            }
        }
        assert!(n_valid > 1000 && n_refused > 1000, "{n_valid} valid, {n_refused} refused");
    }

    /// Full validation of a `[hydraulics]` table: the paper robot (valid) with it.
    fn hydraulics_valid(h: &rps3_hydraulics) -> bool {
        let mut file = Params::paper().into_inner();
        file.hydraulics = Some(h.to_model());
        Params::new(file).is_ok()
    }

    /// The check of rps3_hydraulic_quantities is the validation exactly: on every edge of
    /// every rule and on random values, the same verdict.
    #[test]
    fn hydraulics_check_is_validation_exactly() {
        let base = rps3_hydraulics {
            bore_diameter: 0.1,
            rod_diameter: 0.05,
            return_pressure: 5e5,
            supply_pressure: 2e7,
        };
        let specials = [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::MAX,
            -1.0,
            0.05,
            0.1,
            0.1 - 1e-17,
            0.1 + 1.4e-17,
            0.05 * (1.0 + f64::EPSILON),
            1e7,
        ];
        let (mut n_valid, mut n_refused) = (0, 0);
        let mut cases = Vec::new();
        for field in 0..4 {
            for v in specials {
                let mut h = base;
                match field {
                    0 => h.bore_diameter = v,
                    1 => h.rod_diameter = v,
                    2 => h.return_pressure = v,
                    _ => h.supply_pressure = v,
                }
                cases.push(h);
            }
        }
        let mut state = 0x0123_4567_89AB_CDEFu64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..4000 {
            let mut v = [0.0; 4];
            for x in &mut v {
                *x = match next() % 4 {
                    0 => specials[(next() % specials.len() as u64) as usize],
                    1 => f64::from_bits(next()),
                    _ => ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.2) * 0.2,
                };
            }
            cases.push(rps3_hydraulics {
                bore_diameter: v[0],
                rod_diameter: v[1],
                return_pressure: v[2] * 1e7,
                supply_pressure: v[3] * 1e8,
            });
        }
        for h in &cases {
            let (ours, theirs) = (hydraulics(h).is_some(), hydraulics_valid(h));
            assert_eq!(ours, theirs, "check {ours}, validation {theirs}: {h:?}");
            if theirs {
                n_valid += 1;
            } else {
                n_refused += 1;
            }
        }
        assert!(
            n_valid > 100 && n_refused > 100,
            "both verdicts reached ({n_valid} valid, {n_refused} refused)"
        );
        // A NaN supply pressure is "none", whatever its sign or payload.
        let mut none = base;
        none.supply_pressure = f64::from_bits(0x7FF0_0000_0000_0001);
        assert_eq!(hydraulics(&none).unwrap().supply_pressure, None);
        assert_eq!(hydraulics(&base).unwrap().supply_pressure, Some(2e7));
    }
}
