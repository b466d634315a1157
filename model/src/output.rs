//! What the engines return, the errors they report, and the pose checks they share.

use crate::limits::{Workspace, WorkspaceError};

/// Singularity threshold on `|det JA|` (units m^2: JA's columns are m/m, m/rad, m/rad).
///
/// Why this value: the driving forces are `J̄^T W` with `J̄ = J2A JA^-1`, so they grow like
/// `1/det JA`. Over the paper's workspace (z in 0.45..0.58 m, |beta|, |gamma| <= 0.06 rad)
/// `|det JA|` stays between 1.25 and 1.81 m^2; the nearest singular pose of the paper's robot
/// is at z = 0.0614 m (legs folded down). Walking toward it (`tests/tests/singular_walk.rs`)
/// the largest force grows from 8.4e3 N to 7.2e9 N at `|det JA|` = 2.1e-6, while the reference
/// and the generated kernels still agree to 1e-16: the arithmetic is sound down to the
/// threshold, but the numbers have long stopped describing a hydraulic cylinder (a million
/// times the platform's weight). Below 1e-6 the amplification passes 1e6 and keeps growing
/// without bound as the pose approaches the singularity, so the result is an error, not output.
pub const DET_JA_MIN: f64 = 1e-6;

/// Number of values in [`InverseOutput::to_array`].
pub const N_INVERSE_OUT: usize = 17;

/// Names of the values of [`InverseOutput::to_array`], in order (error messages, CSV and C
/// headers use them).
pub const INVERSE_OUT_NAMES: [&str; N_INVERSE_OUT] = [
    "F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "Ldd1", "Ldd2", "Ldd3", "x", "y", "xd",
    "yd", "detJA",
];

/// Inverse dynamics of one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InverseOutput {
    /// Actuator forces F1..F3 (N), positive extends the leg.
    pub force: [f64; 3],
    /// Leg lengths l_i (m), joint centre to joint centre.
    pub leg_len: [f64; 3],
    /// Leg rates (m/s).
    pub leg_rate: [f64; 3],
    /// Leg accelerations (m/s^2).
    pub leg_acc: [f64; 3],
    /// The dependent coordinates x, y of the platform (m) and their rates (m/s).
    pub x: f64,
    pub y: f64,
    pub xd: f64,
    pub yd: f64,
    /// det JA (m^2); see [`DET_JA_MIN`].
    pub det_ja: f64,
}

impl InverseOutput {
    /// Flat layout: F1..3, L1..3, Ld1..3, Ldd1..3, x, y, xd, yd, detJA.
    pub fn to_array(&self) -> [f64; N_INVERSE_OUT] {
        let mut a = [0.0; N_INVERSE_OUT];
        a[..3].copy_from_slice(&self.force);
        a[3..6].copy_from_slice(&self.leg_len);
        a[6..9].copy_from_slice(&self.leg_rate);
        a[9..12].copy_from_slice(&self.leg_acc);
        a[12..].copy_from_slice(&[self.x, self.y, self.xd, self.yd, self.det_ja]);
        a
    }

    pub fn from_array(a: &[f64; N_INVERSE_OUT]) -> InverseOutput {
        let v3 = |i: usize| [a[i], a[i + 1], a[i + 2]];
        InverseOutput {
            force: v3(0),
            leg_len: v3(3),
            leg_rate: v3(6),
            leg_acc: v3(9),
            x: a[12],
            y: a[13],
            xd: a[14],
            yd: a[15],
            det_ja: a[16],
        }
    }
}

/// Forward dynamics of one state: `qdd = M^-1 (F - h)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForwardOutput {
    /// Second derivatives of (z, beta, gamma).
    pub qdd: [f64; 3],
    /// `M = dF/dqdd`, rows F1..F3, columns zdd, betadd, gammadd.
    pub mass_matrix: [[f64; 3]; 3],
    /// `h = F(qdd = 0)`.
    pub bias: [f64; 3],
}

/// Why an engine refused a state.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EvalError {
    #[error("non-finite input: {name} = {value}")]
    NonFiniteInput { name: &'static str, value: f64 },
    #[error("singular pose: |det JA| = {det_ja:e} m^2 is below the threshold {DET_JA_MIN:e}")]
    Singular { det_ja: f64 },
    #[error("leg {leg} has non-positive length {length} m")]
    LegLength { leg: usize, length: f64 },
    #[error("singular mass matrix: det M = {det_m:e}")]
    SingularMass { det_m: f64 },
    #[error("the result is not finite ({name} = {value}); the state is out of range")]
    NonFiniteOutput { name: &'static str, value: f64 },
    /// The state is outside the workspace of MODEL.md section 14.
    #[error("{0}")]
    Workspace(WorkspaceError),
}

/// Checks inputs for finiteness; `names` label the values in the message.
pub fn check_finite(values: &[f64], names: &[&'static str]) -> Result<(), EvalError> {
    for (v, name) in values.iter().zip(names) {
        if !v.is_finite() {
            return Err(EvalError::NonFiniteInput { name, value: *v });
        }
    }
    Ok(())
}

/// Checks results for finiteness; `names` label the values in the message.
pub fn check_output(values: &[f64], names: &[&'static str]) -> Result<(), EvalError> {
    match values.iter().zip(names).find(|(v, _)| !v.is_finite()) {
        Some((v, name)) => Err(EvalError::NonFiniteOutput { name, value: *v }),
        None => Ok(()),
    }
}

/// The pose checks every engine applies once after evaluating a state: the workspace of
/// MODEL.md section 14 (coordinate ranges, leg lengths, `det JA / det JA(home)`), then, as a
/// safety net that valid limits make unreachable, positive leg lengths and
/// `|det JA| >= DET_JA_MIN`. A NaN fails every one of them.
pub fn check_pose(ws: &Workspace, q: &[f64; 3], det_ja: f64, leg_len: &[f64; 3]) -> Result<(), EvalError> {
    ws.check(q, leg_len, det_ja).map_err(EvalError::Workspace)?;
    for (i, &l) in leg_len.iter().enumerate() {
        if !(l > 0.0) {
            return Err(EvalError::LegLength { leg: i + 1, length: l });
        }
    }
    if !(det_ja.abs() >= DET_JA_MIN) {
        return Err(EvalError::Singular { det_ja });
    }
    Ok(())
}
