//! Shared helpers of the differential tests: a small deterministic PRNG, random valid
//! parameter sets and random states inside the workspace, and tolerance checks.

#![allow(dead_code)]


/// The shared test generator and samplers (rps3_model's `testing` feature).
pub use rps3_model::testing::{random_params, random_state, SplitMix64 as Rng};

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
