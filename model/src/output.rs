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

/// Inverse dynamics of one state; generic over the element type, so that one declaration
/// serves the values (`InverseOutput<f64>`), their names ([`INVERSE_OUT_NAMES`]) and the
/// generator's nodes (`InverseOutput<NodeId>`: the kernel's output order is this struct's
/// by construction).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InverseOutput<T = f64> {
    /// Actuator forces F1..F3 (N), positive extends the leg.
    pub force: [T; 3],
    /// Leg lengths l_i (m), joint centre to joint centre.
    pub leg_len: [T; 3],
    /// Leg rates (m/s).
    pub leg_rate: [T; 3],
    /// Leg accelerations (m/s^2).
    pub leg_acc: [T; 3],
    /// The dependent coordinates x, y of the platform (m) and their rates (m/s).
    pub x: T,
    pub y: T,
    pub xd: T,
    pub yd: T,
    /// det JA (m^2); see [`DET_JA_MIN`] and the workspace limits.
    pub det_ja: T,
}

/// The name of every value of [`InverseOutput`] (CSV columns, C harness columns, FMU
/// variables): the one declaration the name list and the registry derive from.
pub(crate) const INVERSE_NAMES: InverseOutput<&str> = InverseOutput {
    force: ["F1", "F2", "F3"],
    leg_len: ["L1", "L2", "L3"],
    leg_rate: ["Ld1", "Ld2", "Ld3"],
    leg_acc: ["Ldd1", "Ldd2", "Ldd3"],
    x: "x",
    y: "y",
    xd: "xd",
    yd: "yd",
    det_ja: "detJA",
};

/// Names of the values of [`InverseOutput::to_array`], in that (the kernel's) order.
pub const INVERSE_OUT_NAMES: [&str; N_INVERSE_OUT] = INVERSE_NAMES.to_array();

impl<T: Copy> InverseOutput<T> {
    /// Flat layout (the kernel's): F1..3, L1..3, Ld1..3, Ldd1..3, x, y, xd, yd, detJA.
    #[rustfmt::skip]
    pub const fn to_array(&self) -> [T; N_INVERSE_OUT] {
        let (f, l, ld, ldd) = (&self.force, &self.leg_len, &self.leg_rate, &self.leg_acc);
        [f[0], f[1], f[2], l[0], l[1], l[2], ld[0], ld[1], ld[2], ldd[0], ldd[1], ldd[2],
         self.x, self.y, self.xd, self.yd, self.det_ja]
    }

    pub fn from_array(a: &[T; N_INVERSE_OUT]) -> InverseOutput<T> {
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

    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> InverseOutput<U> {
        InverseOutput::from_array(&self.to_array().map(f))
    }
}

/// Forward dynamics of one state: `qdd = M^-1 (F - h)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForwardOutput<T = f64> {
    /// Second derivatives of (z, beta, gamma).
    pub qdd: [T; 3],
    /// `M = dF/dqdd`, rows F1..F3, columns zdd, betadd, gammadd.
    pub mass_matrix: [[T; 3]; 3],
    /// `h = F(qdd = 0)`.
    pub bias: [T; 3],
}

/// Number of values of [`ForwardKernelOutput::to_array`].
pub const N_FORWARD_OUT: usize = 20;

/// What the forward kernel returns: [`ForwardOutput`] and what its checks need (the leg
/// lengths, det JA and det M).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForwardKernelOutput<T = f64> {
    pub out: ForwardOutput<T>,
    pub leg_len: [T; 3],
    pub det_ja: T,
    pub det_m: T,
}

const FORWARD_NAMES: ForwardKernelOutput<&str> = ForwardKernelOutput {
    out: ForwardOutput {
        qdd: ["zdd", "betadd", "gammadd"],
        mass_matrix: [["M11", "M12", "M13"], ["M21", "M22", "M23"], ["M31", "M32", "M33"]],
        bias: ["h1", "h2", "h3"],
    },
    leg_len: ["L1", "L2", "L3"],
    det_ja: "detJA",
    det_m: "detM",
};

/// Names of the forward kernel's outputs, in its order.
pub const FORWARD_OUT_NAMES: [&str; N_FORWARD_OUT] = FORWARD_NAMES.to_array();

impl<T: Copy> ForwardKernelOutput<T> {
    /// Flat layout: qdd, M (row-major), h, leg lengths, det JA, det M.
    #[rustfmt::skip]
    pub const fn to_array(&self) -> [T; N_FORWARD_OUT] {
        let (q, m, h, l) = (&self.out.qdd, &self.out.mass_matrix, &self.out.bias, &self.leg_len);
        [q[0], q[1], q[2], m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
         h[0], h[1], h[2], l[0], l[1], l[2], self.det_ja, self.det_m]
    }

    pub fn from_array(a: &[T; N_FORWARD_OUT]) -> ForwardKernelOutput<T> {
        let v3 = |i: usize| [a[i], a[i + 1], a[i + 2]];
        ForwardKernelOutput {
            out: ForwardOutput { qdd: v3(0), mass_matrix: [v3(3), v3(6), v3(9)], bias: v3(12) },
            leg_len: v3(15),
            det_ja: a[18],
            det_m: a[19],
        }
    }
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
// NaN must fail these comparisons: written as negations on purpose.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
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
