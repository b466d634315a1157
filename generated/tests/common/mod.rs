//! Shared helpers of the differential tests: a small deterministic PRNG, random valid
//! parameter sets and random states inside the workspace, and tolerance checks.

#![allow(dead_code)]

use rps3_model::{Params, State, N_PARAMS};

/// splitmix64: deterministic, so a failure reproduces from its case number.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A state inside the workspace of `p` (MODEL.md section 14): poses drawn from z in
/// [0.45, 0.58], |beta|, |gamma| <= 0.06 rad and kept when they pass `p`'s limits, random
/// velocities and accelerations.
pub fn random_state(r: &mut Rng, p: &Params) -> State {
    let flat = p.to_array();
    loop {
        let s = random_box_state(r);
        let kin = rps3_model::home_pose(&flat, &s.q);
        if p.workspace().check(&s.q, &kin.leg_len, kin.det_ja).is_ok() {
            return s;
        }
    }
}

fn random_box_state(r: &mut Rng) -> State {
    State {
        q: [
            r.uniform(0.45, 0.58),
            r.uniform(-0.06, 0.06),
            r.uniform(-0.06, 0.06),
        ],
        qd: [
            r.uniform(-0.2, 0.2),
            r.uniform(-0.3, 0.3),
            r.uniform(-0.3, 0.3),
        ],
        qdd: [
            r.uniform(-1.0, 1.0),
            r.uniform(-1.0, 1.0),
            r.uniform(-1.0, 1.0),
        ],
    }
}

/// The paper's parameters, every scalar perturbed by up to 3 %, gravity tilted and an
/// external wrench added; the geometry requirement and the symmetry of I_B are kept.
pub fn random_params(r: &mut Rng) -> Params {
    loop {
        let mut a = Params::paper().to_array();
        for v in a.iter_mut() {
            *v *= 1.0 + r.uniform(-0.03, 0.03);
        }
        a[0] = r.uniform(-0.3, 0.3);
        a[1] = r.uniform(-0.3, 0.3);
        // Symmetric inertia: [2,1] = [1,2], [3,1] = [1,3], [3,2] = [2,3].
        a[5] = r.uniform(-50.0, 50.0);
        a[6] = r.uniform(-50.0, 50.0);
        a[7] = a[5];
        a[10] = a[6];
        a[11] = a[9];
        for v in &mut a[13..16] {
            *v = r.uniform(-500.0, 500.0);
        }
        for v in &mut a[16..19] {
            *v = r.uniform(-50.0, 50.0);
        }
        // Leg 1 keeps x: its base and platform point may differ slightly.
        a[27] = r.uniform(-0.02, 0.02);
        a[30] = r.uniform(-0.02, 0.02);
        // Geometry requirement: a_3y = a_2y, b_3y = b_2y, b_3z = b_2z.
        a[40] = a[34];
        a[43] = a[37];
        a[44] = a[38];
        let arr: [f64; N_PARAMS] = a;
        if let Ok(p) = Params::from_array(&arr) {
            return p;
        }
    }
}

/// `|got - want| <= rel * max(|want|, scale)`, with a message naming the value.
pub fn assert_close(got: f64, want: f64, rel: f64, scale: f64, what: &str) {
    let tol = rel * want.abs().max(scale).max(1e-300);
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:?}, want {want:?}, difference {:e} > tolerance {tol:e}",
        (got - want).abs()
    );
}

/// Scales of the 17 inverse outputs for the relative comparison: the largest magnitude
/// of the group each output belongs to (forces, lengths, rates, accelerations, x/y,
/// xd/yd, det JA), so that a component near zero is compared relative to its group.
pub fn inverse_scales(want: &[f64; 17]) -> [f64; 17] {
    let groups: [&[usize]; 7] = [
        &[0, 1, 2],
        &[3, 4, 5],
        &[6, 7, 8],
        &[9, 10, 11],
        &[12, 13],
        &[14, 15],
        &[16],
    ];
    let mut s = [0.0; 17];
    for g in groups {
        let m = g.iter().map(|&i| want[i].abs()).fold(0.0, f64::max);
        for &i in g {
            s[i] = m;
        }
    }
    s
}

pub const INVERSE_NAMES: [&str; 17] = rps3_generated::INVERSE_OUT_NAMES;

/// Compares two inverse outputs to `rel` relative (see [`inverse_scales`]).
pub fn assert_inverse_close(got: &[f64; 17], want: &[f64; 17], rel: f64, case: &str) {
    let scales = inverse_scales(want);
    for i in 0..17 {
        assert_close(
            got[i],
            want[i],
            rel,
            scales[i],
            &format!("{case}: {}", INVERSE_NAMES[i]),
        );
    }
}

/// Workspace root (fixtures live in tests/fixtures).
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}
