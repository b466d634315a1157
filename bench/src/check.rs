//! The check every row passes before it is timed: its outputs equal the reference solver's
//! to 1e-10 relative, on the benchmark states (paper parameters) and on the 40 states of the
//! h2 fixture (tilted gravity, external wrench, a full inertia matrix), which exercise every
//! parameter of the flat layout.
//!
//! "Relative" is per quantity: the error of each output is measured against the largest
//! magnitude of that quantity (e.g. all three forces, all nine entries of M) in the same
//! evaluation, so exact zeros (M has some) are held to the same absolute accuracy as their
//! neighbours instead of to a meaningless relative one.

use std::fmt;
use std::path::{Path, PathBuf};

use rps3_model::{Params, State, N_INVERSE_OUT};

/// The agreement required of every row: the peer's numbers must match ours to 1e-10.
pub const REL_TOL: f64 = 1e-10;

/// Number of outputs of the forward kernels: qdd, M (row-major), h, leg lengths, det JA, det M.
pub const N_FORWARD_OUT: usize = 20;

const INVERSE_LABELS: [&str; N_INVERSE_OUT] = [
    "F1", "F2", "F3", "l1", "l2", "l3", "ld1", "ld2", "ld3", "ldd1", "ldd2", "ldd3", "x", "y",
    "xd", "yd", "detJA",
];
/// Output ranges of one quantity each (the scale of the relative error).
const INVERSE_GROUPS: [(usize, usize); 7] = [
    (0, 3),
    (3, 6),
    (6, 9),
    (9, 12),
    (12, 14),
    (14, 16),
    (16, 17),
];

const FORWARD_LABELS: [&str; N_FORWARD_OUT] = [
    "zdd", "betadd", "gammadd", "M11", "M12", "M13", "M21", "M22", "M23", "M31", "M32", "M33",
    "h1", "h2", "h3", "l1", "l2", "l3", "detJA", "detM",
];
const FORWARD_GROUPS: [(usize, usize); 6] =
    [(0, 3), (3, 12), (12, 15), (15, 18), (18, 19), (19, 20)];

/// A row that does not compute the reference's numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckError {
    Mismatch {
        row: String,
        case: String,
        output: &'static str,
        got: f64,
        expected: f64,
        /// |got - expected| / scale of the quantity.
        rel_err: f64,
    },
    /// The reference rejected a check state (the check set must contain regular poses only).
    Reference { case: String, message: String },
    /// The h2 fixture could not be read.
    Fixture { path: PathBuf, message: String },
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckError::Mismatch { row, case, output, got, expected, rel_err } => write!(
                f,
                "{row} disagrees with the reference at {case}: {output} = {got:e}, reference {expected:e} \
                 (relative error {rel_err:.2e} > {REL_TOL:e})"
            ),
            CheckError::Reference { case, message } => write!(f, "the reference rejected {case}: {message}"),
            CheckError::Fixture { path, message } => write!(f, "{}: {message}", path.display()),
        }
    }
}

impl std::error::Error for CheckError {}

/// A parameter set and states to check on, with a name for messages.
pub struct Case {
    pub name: String,
    pub params: Params,
    pub states: Vec<State>,
}

/// The benchmark states and the h2 fixture.
pub fn cases() -> Result<Vec<Case>, CheckError> {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures");
    let h2 = fixtures.join("h2.toml");
    let params = Params::load(&h2).map_err(|e| CheckError::Fixture {
        path: h2.clone(),
        message: e.to_string(),
    })?;
    Ok(vec![
        Case {
            name: "paper".into(),
            params: Params::paper(),
            states: crate::inputs::states(),
        },
        Case {
            name: "h2".into(),
            params,
            states: read_states(&fixtures.join("h2_states.csv"))?,
        },
    ])
}

/// Reads `t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd` rows.
fn read_states(path: &Path) -> Result<Vec<State>, CheckError> {
    let fail = |message: String| CheckError::Fixture {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let mut states = Vec::new();
    for (n, line) in text
        .lines()
        .enumerate()
        .skip(1)
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| fail(format!("line {}: {e}", n + 1)))?;
        let a: [f64; 9] = v.get(1..).and_then(|s| s.try_into().ok()).ok_or_else(|| {
            fail(format!(
                "line {}: expected 10 columns, found {}",
                n + 1,
                v.len()
            ))
        })?;
        states.push(State::from_array(&a));
    }
    if states.is_empty() {
        return Err(fail("no states".into()));
    }
    Ok(states)
}

fn compare(
    row: &str,
    case: &str,
    labels: &[&'static str],
    groups: &[(usize, usize)],
    got: &[f64],
    expected: &[f64],
) -> Result<f64, CheckError> {
    let mut worst: f64 = 0.0;
    for &(a, b) in groups {
        let scale = expected[a..b]
            .iter()
            .fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
        for i in a..b {
            let rel_err = (got[i] - expected[i]).abs() / scale;
            if rel_err.is_nan() || rel_err > REL_TOL {
                return Err(CheckError::Mismatch {
                    row: row.into(),
                    case: case.into(),
                    output: labels[i],
                    got: got[i],
                    expected: expected[i],
                    rel_err,
                });
            }
            worst = worst.max(rel_err);
        }
    }
    Ok(worst)
}

/// Checks an inverse-dynamics row `f(p, s) -> out[17]`; returns the largest relative error.
pub fn check_inverse(
    row: &str,
    cases: &[Case],
    mut f: impl FnMut(&[f64; 45], &[f64; 9]) -> [f64; N_INVERSE_OUT],
) -> Result<f64, CheckError> {
    let mut worst: f64 = 0.0;
    for c in cases {
        let p = c.params.to_array();
        for (k, s) in c.states.iter().enumerate() {
            let case = format!("{} state {k}", c.name);
            let expected = rps3_reference::inverse_dynamics(&c.params, s)
                .map_err(|e| CheckError::Reference {
                    case: case.clone(),
                    message: e.to_string(),
                })?
                .to_array();
            let got = f(&p, &s.to_array());
            worst = worst.max(compare(
                row,
                &case,
                &INVERSE_LABELS,
                &INVERSE_GROUPS,
                &got,
                &expected,
            )?);
        }
    }
    Ok(worst)
}

/// The reference's forward outputs in the kernels' layout.
fn forward_reference(
    p: &Params,
    s: &State,
    force: &[f64; 3],
) -> Result<[f64; N_FORWARD_OUT], String> {
    let fwd = rps3_reference::forward_dynamics(p, &s.q, &s.qd, force).map_err(|e| e.to_string())?;
    let at_rest = State {
        q: s.q,
        qd: s.qd,
        qdd: [0.0; 3],
    };
    let inv = rps3_reference::inverse_dynamics(p, &at_rest).map_err(|e| e.to_string())?;
    let m = fwd.mass_matrix;
    let det_m = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let mut out = [0.0; N_FORWARD_OUT];
    out[0..3].copy_from_slice(&fwd.qdd);
    out[3..12].copy_from_slice(m.as_flattened());
    out[12..15].copy_from_slice(&fwd.bias);
    out[15..18].copy_from_slice(&inv.leg_len);
    out[18] = inv.det_ja;
    out[19] = det_m;
    Ok(out)
}

/// Checks a forward-dynamics row `f(p, q, qd, force) -> out[20]` with the forces that the
/// reference's inverse dynamics gives for each check state (so qdd must come back); returns
/// the largest relative error.
pub fn check_forward(
    row: &str,
    cases: &[Case],
    mut f: impl FnMut(&[f64; 45], &[f64; 3], &[f64; 3], &[f64; 3]) -> [f64; N_FORWARD_OUT],
) -> Result<f64, CheckError> {
    let mut worst: f64 = 0.0;
    for c in cases {
        let p = c.params.to_array();
        for (k, s) in c.states.iter().enumerate() {
            let case = format!("{} state {k}", c.name);
            let reject = |message: String| CheckError::Reference {
                case: case.clone(),
                message,
            };
            let force = rps3_reference::inverse_dynamics(&c.params, s)
                .map_err(|e| reject(e.to_string()))?
                .force;
            let expected = forward_reference(&c.params, s, &force).map_err(reject)?;
            let got = f(&p, &s.q, &s.qd, &force);
            worst = worst.max(compare(
                row,
                &case,
                &FORWARD_LABELS,
                &FORWARD_GROUPS,
                &got,
                &expected,
            )?);
        }
    }
    Ok(worst)
}
