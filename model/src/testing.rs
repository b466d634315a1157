//! What the test suites of every crate share (feature `testing`): one deterministic random
//! generator, one sampler of states inside a robot's workspace, random valid parameter sets,
//! and the checkpoints of MODEL.md section 9 from their one fixture file.

use serde::Deserialize;

use crate::{home_pose, Params, State, N_PARAMS};

/// SplitMix64 (Steele, Lea and Flood 2014), written out here instead of taken from a crate
/// so that the golden files cannot change when a dependency changes its algorithm.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`: 53 random bits scaled, exact in every IEEE implementation.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * unit
    }
}

/// A random state inside `p`'s workspace (MODEL.md section 14): poses drawn from the box
/// z in [0.45, 0.58] m, |beta|, |gamma| <= 0.06 rad and kept only when they pass the limits,
/// with velocities and accelerations of the size the paper trajectory reaches and more.
pub fn random_state(rng: &mut SplitMix64, p: &Params) -> State {
    let flat = p.to_array();
    loop {
        let q = [rng.uniform(0.45, 0.58), rng.uniform(-0.06, 0.06), rng.uniform(-0.06, 0.06)];
        let qd = [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)];
        let qdd = [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)];
        let kin = home_pose(&flat, &q);
        if p.workspace().check(&q, &kin.leg_len, kin.det_ja).is_ok() {
            return State { q, qd, qdd };
        }
    }
}

/// The paper's parameters, every scalar perturbed by up to 3 %, gravity tilted and an
/// external wrench added; the geometry requirement and the symmetry of I_B are kept. The
/// limits are the defaults of MODEL.md section 14 for the perturbed robot.
pub fn random_params(r: &mut SplitMix64) -> Params {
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

/// Forces at one time of the paper trajectory.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceCheckpoint {
    pub t: f64,
    pub force: [f64; 3],
}

/// Kinematics and the mass matrix at t = 0.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtZero {
    pub leg_len: [f64; 3],
    pub x: f64,
    pub y: f64,
    pub mass_matrix: [[f64; 3]; 3],
}

/// The static nominal pose.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Static {
    pub q: [f64; 3],
    pub force: [f64; 3],
}

/// The joint reactions of one leg at one time (MODEL.md section 11).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactionCheckpoint {
    pub t: f64,
    /// 1, 2 or 3.
    pub leg: usize,
    pub f_s: [f64; 3],
    pub f_r: [f64; 3],
    pub n_r: [f64; 3],
}

/// MODEL.md sections 9 and 11, as `tests/fixtures/checkpoints.toml` holds them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoints {
    pub forces: Vec<ForceCheckpoint>,
    pub reactions: Vec<ReactionCheckpoint>,
    pub t0: AtZero,
    #[serde(rename = "static")]
    pub static_pose: Static,
}

/// Relative tolerance of the force and mass-matrix checkpoints (their printed precision).
pub const CHECKPOINT_RTOL: f64 = 1e-9;
/// Absolute tolerance of the leg lengths and y (printed to 8 digits).
pub const CHECKPOINT_LENGTH_ATOL: f64 = 5e-9;

/// The checkpoints of MODEL.md section 9.
pub fn checkpoints() -> Checkpoints {
    toml::from_str(include_str!("../../tests/fixtures/checkpoints.toml")).expect("the checkpoint fixture parses")
}

/// Checks an engine against every checkpoint of MODEL.md section 9 and panics with a message
/// naming the engine, the value and both numbers when one fails. `inverse` gives the inverse
/// dynamics of a state of the paper robot, `mass` its mass matrix M at a state.
pub fn assert_checkpoints(
    engine: &str,
    inverse: impl Fn(&State) -> crate::InverseOutput,
    mass: impl Fn(&State) -> [[f64; 3]; 3],
) {
    let c = checkpoints();
    let rel = |got: f64, want: f64, scale: f64, what: &str| {
        let err = (got - want).abs() / want.abs().max(scale);
        assert!(err <= CHECKPOINT_RTOL, "{engine}: {what} = {got:?}, MODEL.md section 9 says {want:?} (relative {err:e})");
    };
    for f in &c.forces {
        let out = inverse(&crate::paper_state(f.t));
        for i in 0..3 {
            rel(out.force[i], f.force[i], 1.0, &format!("F{} at t = {}", i + 1, f.t));
        }
    }
    let out = inverse(&crate::paper_state(0.0));
    for i in 0..3 {
        let (got, want) = (out.leg_len[i], c.t0.leg_len[i]);
        assert!((got - want).abs() < CHECKPOINT_LENGTH_ATOL, "{engine}: L{} at t = 0 = {got}, expected {want}", i + 1);
    }
    assert!((out.x - c.t0.x).abs() < CHECKPOINT_LENGTH_ATOL, "{engine}: x at t = 0 = {}", out.x);
    assert!((out.y - c.t0.y).abs() < CHECKPOINT_LENGTH_ATOL, "{engine}: y at t = 0 = {}", out.y);
    let out = inverse(&State { q: c.static_pose.q, ..State::default() });
    for i in 0..3 {
        rel(out.force[i], c.static_pose.force[i], 1.0, &format!("static F{}", i + 1));
    }
    let m = mass(&crate::paper_state(0.0));
    let scale = c.t0.mass_matrix.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..3 {
        for j in 0..3 {
            // Zero entries: compared relative to the matrix's largest entry.
            rel(m[i][j], c.t0.mass_matrix[i][j], scale, &format!("M[{i}][{j}] at t = 0"));
        }
    }
}

/// A parameter file read through the syntax and the schema walk only, not validated: for the
/// tests that give its values to another implementation of the rules (the C FMU runtime).
pub fn parse_unvalidated(text: &str, format: crate::Format, source: &str) -> Result<crate::ParamFile, crate::LoadError> {
    crate::load::parse_file(text, format, source)
}
