//! The workspace of MODEL.md section 14: where the model is valid, and the check every engine
//! applies to every state it evaluates.
//!
//! The kernels stay branch-free: they return the leg lengths and det JA that the check needs,
//! and [`Workspace::check`] runs once afterwards. `det JA(home)` is a constant of the
//! parameter set, computed once when the parameters are validated (by [`home_pose`], the
//! position-level kinematics of MODEL.md sections 2 and 3; the reference solver's tests
//! check it against their own chain).

use std::fmt;

/// Number of scalars of the `[limits]` table in the flat layout ([`LIMIT_NAMES`]).
pub const N_LIMITS: usize = 12;

/// Key path of every limit scalar, in flat order (also the FMU parameter names and the C
/// struct's `rps3_limits` fields). An absent coordinate range is `[-inf, +inf]`.
pub const LIMIT_NAMES: [&str; N_LIMITS] = [
    "limits.leg_length[1]",
    "limits.leg_length[2]",
    "limits.z[1]",
    "limits.z[2]",
    "limits.beta[1]",
    "limits.beta[2]",
    "limits.gamma[1]",
    "limits.gamma[2]",
    "limits.home[1]",
    "limits.home[2]",
    "limits.home[3]",
    "limits.det_ja_ratio",
];

/// The home pose of MODEL.md section 14 when `limits.home` is not given (m, rad, rad).
pub const DEFAULT_HOME: [f64; 3] = [0.516, 0.0, 0.0];
/// `limits.det_ja_ratio` when not given.
pub const DEFAULT_DET_JA_RATIO: f64 = 0.05;
/// Without `limits.leg_length`, the range is `[0.5 l_min(home), 2 l_max(home)]`.
pub const DEFAULT_LEG_LENGTH_FACTORS: [f64; 2] = [0.5, 2.0];

/// The `[limits]` table as written in a parameter file: every key optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimitSpec {
    pub leg_length: Option<[f64; 2]>,
    pub z: Option<[f64; 2]>,
    pub beta: Option<[f64; 2]>,
    pub gamma: Option<[f64; 2]>,
    pub home: Option<[f64; 3]>,
    pub det_ja_ratio: Option<f64>,
}

impl LimitSpec {
    /// No `[limits]` table: every default applies.
    pub const NONE: LimitSpec =
        LimitSpec { leg_length: None, z: None, beta: None, gamma: None, home: None, det_ja_ratio: None };
}

/// The limits with every default filled in (MODEL.md section 14). A coordinate without a
/// range has `[-inf, +inf]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Pin-to-pin length range of every actuator (m), `0 < min < max`.
    pub leg_length: [f64; 2],
    /// Ranges of z (m), beta and gamma (rad).
    pub z: [f64; 2],
    pub beta: [f64; 2],
    pub gamma: [f64; 2],
    /// The pose that fixes the assembly branch and the reference determinant.
    pub home: [f64; 3],
    /// Smallest admitted `det JA(q) / det JA(home)`.
    pub det_ja_ratio: f64,
}

impl Limits {
    /// The flat layout of [`LIMIT_NAMES`].
    pub fn to_array(&self) -> [f64; N_LIMITS] {
        let [l, z, b, g] = [self.leg_length, self.z, self.beta, self.gamma];
        [
            l[0], l[1], z[0], z[1], b[0], b[1], g[0], g[1], self.home[0], self.home[1], self.home[2],
            self.det_ja_ratio,
        ]
    }

    pub fn from_array(v: &[f64; N_LIMITS]) -> Limits {
        Limits {
            leg_length: [v[0], v[1]],
            z: [v[2], v[3]],
            beta: [v[4], v[5]],
            gamma: [v[6], v[7]],
            home: [v[8], v[9], v[10]],
            det_ja_ratio: v[11],
        }
    }

    /// The file form: coordinate ranges that are unbounded on both sides are left out.
    pub fn to_spec(&self) -> LimitSpec {
        let range = |r: [f64; 2]| (r != [f64::NEG_INFINITY, f64::INFINITY]).then_some(r);
        LimitSpec {
            leg_length: Some(self.leg_length),
            z: range(self.z),
            beta: range(self.beta),
            gamma: range(self.gamma),
            home: Some(self.home),
            det_ja_ratio: Some(self.det_ja_ratio),
        }
    }
}

/// Which limit a state violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// `limits.leg_length` for leg 1, 2 or 3.
    LegLength { leg: usize },
    Z,
    Beta,
    Gamma,
    DetJaRatio,
}

/// Which end of a range a value passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    Min,
    Max,
}

/// A state outside the workspace: the limit, the value found and the bound it passed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkspaceError {
    pub limit: Limit,
    pub bound: Bound,
    pub value: f64,
    pub bound_value: f64,
}

impl WorkspaceError {
    /// The key path of the limit in the parameter file (`limits.leg_length`, ...).
    pub fn key(&self) -> &'static str {
        match self.limit {
            Limit::LegLength { .. } => "limits.leg_length",
            Limit::Z => "limits.z",
            Limit::Beta => "limits.beta",
            Limit::Gamma => "limits.gamma",
            Limit::DetJaRatio => "limits.det_ja_ratio",
        }
    }
}

impl fmt::Display for WorkspaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (side, end) = match self.bound {
            Bound::Min => ("below", "min"),
            Bound::Max => ("above", "max"),
        };
        let (v, b, key) = (self.value, self.bound_value, self.key());
        match self.limit {
            Limit::LegLength { leg } => write!(f, "leg {leg} length {v} m is {side} {key} {end} {b} m"),
            Limit::Z => write!(f, "z = {v} m is {side} {key} {end} {b} m"),
            Limit::Beta => write!(f, "beta = {v} rad is {side} {key} {end} {b} rad"),
            Limit::Gamma => write!(f, "gamma = {v} rad is {side} {key} {end} {b} rad"),
            Limit::DetJaRatio => write!(
                f,
                "det JA / det JA(home) = {v} is {side} {key} {b} (near a singular pose or on another \
                 assembly branch)"
            ),
        }
    }
}

/// The limits of a validated parameter set together with `det JA(home)`: everything the
/// check of a state needs. Built by validation ([`Params::workspace`](crate::Params::workspace))
/// or, for callers that hold flat arrays, by [`Workspace::from_flat`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    pub limits: Limits,
    /// `det JA` at `limits.home` (m^2); its sign fixes the assembly branch.
    pub det_ja_home: f64,
}

impl Workspace {
    /// A workspace from the flat layouts, without validation: `det JA(home)` is computed from
    /// the parameters. The caller must have validated both arrays (or checked them cheaply, as
    /// the C ABI does); with invalid limits the check may refuse every state, never accept a
    /// non-finite one.
    pub fn from_flat(params: &[f64; crate::N_PARAMS], limits: &[f64; N_LIMITS]) -> Workspace {
        let limits = Limits::from_array(limits);
        let det_ja_home = home_pose(params, &limits.home).det_ja;
        Workspace { limits, det_ja_home }
    }

    /// Checks one evaluated state: the coordinate ranges, then the leg lengths, then the
    /// determinant ratio. Every comparison is written so that NaN fails it.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn check(&self, q: &[f64; 3], leg_len: &[f64; 3], det_ja: f64) -> Result<(), WorkspaceError> {
        let l = &self.limits;
        let fail = |limit, bound, value, bound_value| Err(WorkspaceError { limit, bound, value, bound_value });
        for (limit, v, r) in [(Limit::Z, q[0], l.z), (Limit::Beta, q[1], l.beta), (Limit::Gamma, q[2], l.gamma)] {
            if !(v >= r[0]) {
                return fail(limit, Bound::Min, v, r[0]);
            }
            if !(v <= r[1]) {
                return fail(limit, Bound::Max, v, r[1]);
            }
        }
        for (i, &len) in leg_len.iter().enumerate() {
            let limit = Limit::LegLength { leg: i + 1 };
            if !(len >= l.leg_length[0]) {
                return fail(limit, Bound::Min, len, l.leg_length[0]);
            }
            if !(len <= l.leg_length[1]) {
                return fail(limit, Bound::Max, len, l.leg_length[1]);
            }
        }
        let ratio = det_ja / self.det_ja_home;
        if !(ratio >= l.det_ja_ratio) {
            return fail(Limit::DetJaRatio, Bound::Min, ratio, l.det_ja_ratio);
        }
        Ok(())
    }

    /// Whether [`check`](Self::check) passes, without early exits (for the lane kernels:
    /// the verdict is the same, computed branch-free).
    #[inline]
    pub fn holds(&self, q: &[f64; 3], leg_len: &[f64; 3], det_ja: f64) -> bool {
        let l = &self.limits;
        let mut ok = (q[0] >= l.z[0]) & (q[0] <= l.z[1]);
        ok &= (q[1] >= l.beta[0]) & (q[1] <= l.beta[1]);
        ok &= (q[2] >= l.gamma[0]) & (q[2] <= l.gamma[1]);
        for &len in leg_len {
            ok &= (len >= l.leg_length[0]) & (len <= l.leg_length[1]);
        }
        ok & (det_ja / self.det_ja_home >= l.det_ja_ratio)
    }
}

/// Leg lengths and det JA at a pose `q = (z, beta, gamma)`: the position level of MODEL.md
/// sections 2 and 3 (x, y, r_i, L_i, s_i, J1A, J2A), nothing else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseKinematics {
    pub leg_len: [f64; 3],
    pub det_ja: f64,
}

/// [`PoseKinematics`] of the flat parameter layout at `q`. Used for the home pose (defaults
/// and validation of the limits, `det JA(home)`); the engines compute their own.
pub fn home_pose(p: &[f64; crate::N_PARAMS], q: &[f64; 3]) -> PoseKinematics {
    let (sb, cb) = q[1].sin_cos();
    let (sg, cg) = q[2].sin_cos();
    let rot = [[cb, sb * sg, sb * cg], [0.0, cg, -sg], [-sb, cb * sg, cb * cg]];
    let file = crate::ParamFile::from_array(p);
    let a = |i: usize| file.legs[i].base;
    let b = |i: usize| file.legs[i].platform;
    let mul = |m: &[[f64; 3]; 3], v: [f64; 3]| {
        [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
    };
    let (b1, b2) = (b(0), b(1));
    let x = a(0)[0] - mul(&rot, b1)[0];
    let y = a(1)[1] - mul(&rot, b2)[1];
    // J2A: rows dx/dq, dy/dq, dz/dq, then w_B = (cb gd, bd, -sb gd).
    let dx = [0.0, -(-sb * b1[0] + cb * sg * b1[1] + cb * cg * b1[2]), -(sb * cg * b1[1] - sb * sg * b1[2])];
    let dy = [0.0, 0.0, -(-sg * b2[1] - cg * b2[2])];
    let j2a = [dx, dy, [1.0, 0.0, 0.0], [0.0, 0.0, cb], [0.0, 1.0, 0.0], [0.0, 0.0, -sb]];
    let mut leg_len = [0.0; 3];
    let mut ja = [[0.0; 3]; 3];
    for i in 0..3 {
        let r = mul(&rot, b(i));
        let big_l = [x + r[0] - a(i)[0], y + r[1] - a(i)[1], q[0] + r[2] - a(i)[2]];
        let len = (big_l[0] * big_l[0] + big_l[1] * big_l[1] + big_l[2] * big_l[2]).sqrt();
        let s = big_l.map(|c| c / len);
        let rxs = [r[1] * s[2] - r[2] * s[1], r[2] * s[0] - r[0] * s[2], r[0] * s[1] - r[1] * s[0]];
        let row = [s[0], s[1], s[2], rxs[0], rxs[1], rxs[2]];
        for (c, out) in ja[i].iter_mut().enumerate() {
            *out = (0..6).map(|k| row[k] * j2a[k][c]).sum();
        }
        leg_len[i] = len;
    }
    let det_ja = ja[0][0] * (ja[1][1] * ja[2][2] - ja[1][2] * ja[2][1])
        - ja[0][1] * (ja[1][0] * ja[2][2] - ja[1][2] * ja[2][0])
        + ja[0][2] * (ja[1][0] * ja[2][1] - ja[1][1] * ja[2][0]);
    PoseKinematics { leg_len, det_ja }
}
