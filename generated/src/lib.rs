//! The generated 3-RPS kernels (flat, branch-free Rust) and their safe API.
//!
//! The kernels are expanded at compile time by `rps3_codegen_macro::kernels!` from the
//! symbolic model of rps3-codegen (the same items are committed, readable, in
//! `generated/rust/kernels.rs`). The safe functions have exactly the signatures of
//! rps3-reference, so that a caller switches engines by one `use` line, and they report
//! the same errors: the kernel runs first, branch-free, and all checks happen once on its
//! inputs and outputs, in the reference's order.
//!
//! # Example
//! ```
//! use rps3_model::{paper_state, Params};
//! let out = rps3_generated::inverse_dynamics(&Params::paper(), &paper_state(0.0)).unwrap();
//! // MODEL.md section 9, t = 0.
//! assert!((out.force[0] - 8603.855443215).abs() < 1e-6);
//! ```

use rps3_model::{
    check_finite, check_output, check_pose, DesignOutput, EvalError, ForwardKernelOutput, ForwardOutput,
    HydraulicOutput, Hydraulics, InverseJacobians, InverseOutput, Linearization, Params, Reactions, State, Workspace,
    N_FORWARD_OUT, N_HYDRAULIC_OUT, N_INVERSE_OUT, N_JACOBIANS, N_LINEARIZATION, N_PARAMS, N_REACTIONS, REACTION_NAMES,
    STATE_NAMES,
};

pub mod batch;

#[cfg(not(feature = "libm"))]
rps3_codegen_macro::kernels!(math = std);
#[cfg(feature = "libm")]
rps3_codegen_macro::kernels!(math = libm);

/// The per-state kernels behind the checked functions, in two versions chosen at the first
/// call from the CPU's features by `multiversion`, like the batch's lane loops
/// (`batch::SimdLevel`): the module's own kernel on the baseline target, and with AVX2+FMA a
/// copy of it expanded inside that version, so that it is inlined there and compiled with its
/// target features. Rust never contracts a multiply and an add into an FMA, so both versions
/// give the same bits (`tests/agree.rs` compares them with the raw kernels). AVX2 executes
/// about a fifth fewer instructions (three-operand forms, no register copies; callgrind: 1,440
/// against 1,176 per inverse evaluation). The checked functions of one state prepare first
/// (12 to 15 operations) and run the same per-state kernel, so that each kernel is compiled
/// once per version.
macro_rules! dispatched {
    (fn $name:ident = $kernel:ident / $fname:ident ($($arg:ident: $ty:ty),*)) => {
        #[multiversion::multiversion(targets("x86_64+avx2+fma"))]
        fn $name($($arg: $ty),*) {
            multiversion::target::match_target! {
                "x86_64+avx2+fma" => {
                    #[cfg(not(feature = "libm"))]
                    rps3_codegen_macro::kernels!(math = std, kernels = [$kernel]);
                    #[cfg(feature = "libm")]
                    rps3_codegen_macro::kernels!(math = libm, kernels = [$kernel]);
                    $fname($($arg),*)
                },
                _ => crate::$fname($($arg),*),
            }
        }
    };
}

dispatched!(fn inverse_hoisted = inverse_prepared / inverse_prepared_kernel(
    p: &[f64; N_PARAMS], pre: &[f64; INVERSE_PRE_LEN], s: &[f64; 9], out: &mut [f64; N_INVERSE_OUT]
));
dispatched!(fn design_hoisted = design_prepared / design_prepared_kernel(
    p: &[f64; N_PARAMS], pre: &[f64; DESIGN_PRE_LEN], s: &[f64; 9], out: &mut [f64; N_DESIGN_KERNEL_OUT]
));
dispatched!(fn forward_hoisted = forward_prepared / forward_prepared_kernel(
    p: &[f64; N_PARAMS], pre: &[f64; FORWARD_PRE_LEN], q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3],
    out: &mut [f64; N_FORWARD_OUT]
));

/// Names of the inverse kernel's outputs (its layout is `InverseOutput::to_array`'s).
pub use rps3_model::INVERSE_OUT_NAMES;

/// Layout of the forward kernel's `out[20]` (`rps3_model::ForwardKernelOutput`): qdd, M
/// (row-major), h, leg lengths, det JA, det M.
pub use rps3_model::FORWARD_OUT_NAMES;

const FORCE_NAMES: [&str; 3] = ["F1", "F2", "F3"];

/// The flat parameter layout (`Params::to_array`, no allocation).
pub fn flat_params(p: &Params) -> [f64; N_PARAMS] {
    p.to_array()
}

/// A parameter set in the form the kernels and their checks take, for evaluating many
/// states with it: the flat layout (`Params::to_array`), the workspace limits with
/// `det JA(home)` (MODEL.md section 14), and what the parameter-hoisted kernels read
/// (`<name>_prepare_kernel`, computed once here; the `*_flat` functions then run the
/// per-state kernels `<name>_prepared_kernel`, bit for bit the full kernels' results).
///
/// The fields are read through methods: the prepared arrays are derived from the parameters,
/// and a parameter changed in place would leave them stale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flat {
    pub(crate) params: [f64; N_PARAMS],
    pub(crate) workspace: Workspace,
    pub(crate) pre: Prepared,
}

/// The prepared arrays of the parameter-hoisted kernels (see [`Flat`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prepared {
    pub inverse: [f64; INVERSE_PRE_LEN],
    pub forward: [f64; FORWARD_PRE_LEN],
    pub design: [f64; DESIGN_PRE_LEN],
}

impl Flat {
    pub fn new(p: &Params) -> Flat {
        Flat::from_parts(flat_params(p), *p.workspace())
    }

    /// The flat form of a validated parameter set given as its flat layout and workspace.
    pub fn from_parts(params: [f64; N_PARAMS], workspace: Workspace) -> Flat {
        let mut pre = Prepared { inverse: [0.0; INVERSE_PRE_LEN], forward: [0.0; FORWARD_PRE_LEN], design: [0.0; DESIGN_PRE_LEN] };
        inverse_prepare_kernel(&params, &mut pre.inverse);
        forward_prepare_kernel(&params, &mut pre.forward);
        design_prepare_kernel(&params, &mut pre.design);
        Flat { params, workspace, pre }
    }

    /// The flat parameter layout (`Params::to_array`).
    pub fn params(&self) -> &[f64; N_PARAMS] {
        &self.params
    }

    /// The workspace limits with `det JA(home)`.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The prepared arrays of the parameter-hoisted kernels.
    pub fn pre(&self) -> &Prepared {
        &self.pre
    }
}

/// Whether every value is finite, without early exits (the common case is all finite;
/// only then is the slower, naming check skipped).
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// Inverse dynamics of one state: the actuator forces and the leg kinematics.
pub fn inverse_dynamics(p: &Params, s: &State) -> Result<InverseOutput, EvalError> {
    let (pa, sa, mut out) = (flat_params(p), s.to_array(), [0.0; N_INVERSE_OUT]);
    let mut pre = [0.0; INVERSE_PRE_LEN];
    inverse_prepare_kernel(&pa, &mut pre);
    inverse_hoisted(&pa, &pre, &sa, &mut out);
    check_inverse(p.workspace(), &sa, &out)?;
    Ok(InverseOutput::from_array(&out))
}

/// [`inverse_dynamics`] on the flat layouts (`Params::to_array`, `State::to_array`), for
/// callers that hold flat arrays (the batch functions, the C ABI). `p` must be the flat form
/// of a validated parameter set; the state is checked as by `inverse_dynamics`.
pub fn inverse_flat(p: &Flat, sa: &[f64; 9]) -> Result<InverseOutput, EvalError> {
    let mut out = [0.0; N_INVERSE_OUT];
    inverse_hoisted(&p.params, &p.pre.inverse, sa, &mut out);
    check_inverse(&p.workspace, sa, &out)?;
    Ok(InverseOutput::from_array(&out))
}

/// The checks of [`inverse_dynamics`] on a state and the kernel's output, in the
/// reference's order: finite state, the workspace (MODEL.md section 14), finite output.
pub(crate) fn check_inverse(ws: &Workspace, sa: &[f64; 9], out: &[f64; N_INVERSE_OUT]) -> Result<(), EvalError> {
    if !all_finite(sa) {
        check_finite(sa, &STATE_NAMES)?;
    }
    check_pose(ws, &[sa[0], sa[1], sa[2]], out[16], &[out[3], out[4], out[5]])?;
    if !all_finite(out) {
        check_output(out, &INVERSE_OUT_NAMES)?;
    }
    Ok(())
}

/// Number of values of the design kernel's `out`: the inverse outputs, then the reactions.
pub const N_DESIGN_KERNEL_OUT: usize = N_INVERSE_OUT + N_REACTIONS;

/// Every design output of one state (MODEL.md sections 6, 11, 12): the motion outputs and
/// the joint reactions from the design kernel, checked like [`inverse_dynamics`], and, when
/// `p` has a `[hydraulics]` table, the hydraulic quantities (NaN otherwise; the margins are
/// NaN without a supply pressure).
pub fn design_outputs(p: &Params, s: &State) -> Result<DesignOutput, EvalError> {
    let (sa, mut out) = (s.to_array(), [0.0; N_DESIGN_KERNEL_OUT]);
    let (pa, mut pre) = (flat_params(p), [0.0; DESIGN_PRE_LEN]);
    design_prepare_kernel(&pa, &mut pre);
    design_hoisted(&pa, &pre, &sa, &mut out);
    check_design(p.workspace(), p.hydraulics(), &sa, &out)
}

/// [`design_outputs`] on the flat layouts (the parameter-hoisted kernel).
pub fn design_flat(p: &Flat, hydraulics: Option<&Hydraulics>, sa: &[f64; 9]) -> Result<DesignOutput, EvalError> {
    let mut out = [0.0; N_DESIGN_KERNEL_OUT];
    design_hoisted(&p.params, &p.pre.design, sa, &mut out);
    check_design(&p.workspace, hydraulics, sa, &out)
}

/// The checks of [`design_outputs`] on the design kernel's output, and the hydraulics.
fn check_design(
    ws: &Workspace,
    hydraulics: Option<&Hydraulics>,
    sa: &[f64; 9],
    out: &[f64; N_DESIGN_KERNEL_OUT],
) -> Result<DesignOutput, EvalError> {
    let (motion, reactions) = out.split_at(N_INVERSE_OUT);
    let motion: &[f64; N_INVERSE_OUT] = motion.try_into().expect("the inverse outputs come first");
    check_inverse(ws, sa, motion)?;
    if !all_finite(reactions) {
        check_output(reactions, &REACTION_NAMES)?;
    }
    let motion = InverseOutput::from_array(motion);
    let hydraulics = hydraulics.map_or(HydraulicOutput::from_array(&[f64::NAN; N_HYDRAULIC_OUT]), |h| {
        h.evaluate(&motion.force, &motion.leg_rate)
    });
    Ok(DesignOutput {
        motion,
        reactions: Reactions::from_array(reactions.try_into().expect("27 reactions follow")),
        hydraulics,
    })
}

/// `dF/dq`, `dF/dqd` and `M = dF/dqdd` at a state (MODEL.md section 13), exact: the
/// generator's symbolic derivatives of the same chain. Checked like [`inverse_dynamics`].
pub fn inverse_jacobians(p: &Params, s: &State) -> Result<InverseJacobians, EvalError> {
    inverse_jacobians_flat(&Flat::new(p), &s.to_array())
}

/// [`inverse_jacobians`] on the flat layouts (for the C ABI).
pub fn inverse_jacobians_flat(p: &Flat, sa: &[f64; 9]) -> Result<InverseJacobians, EvalError> {
    let mut out = [0.0; N_JACOBIANS + 4];
    jacobians_kernel(&p.params, sa, &mut out);
    if !all_finite(sa) {
        check_finite(sa, &STATE_NAMES)?;
    }
    let q = [sa[0], sa[1], sa[2]];
    check_pose(&p.workspace, &q, out[N_JACOBIANS + 3], &[out[N_JACOBIANS], out[N_JACOBIANS + 1], out[N_JACOBIANS + 2]])?;
    let j: &[f64; N_JACOBIANS] = out[..N_JACOBIANS].try_into().expect("the Jacobians come first");
    check_output(j, &["dF"; N_JACOBIANS])?;
    Ok(InverseJacobians::from_array(j))
}

/// `A = df/dx` (6x6) and `B = df/du` (6x3) of the force-driven forward dynamics
/// `xdot = (qd, M^-1 (u - h))` at `x = (q, qd)`, `u = force` (MODEL.md section 13), exact.
/// Checked like [`forward_dynamics`].
pub fn linearize(p: &Params, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<Linearization, EvalError> {
    linearize_flat(&Flat::new(p), q, qd, force)
}

/// [`linearize`] on the flat layout (for the C ABI).
pub fn linearize_flat(p: &Flat, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<Linearization, EvalError> {
    let mut out = [0.0; N_LINEARIZATION + 8];
    linearize_kernel(&p.params, q, qd, force, &mut out);
    check_finite(force, &FORCE_NAMES)?;
    check_finite(q, &STATE_NAMES[..3])?;
    check_finite(qd, &STATE_NAMES[3..6])?;
    let n = N_LINEARIZATION;
    check_pose(&p.workspace, q, out[n + 6], &[out[n + 3], out[n + 4], out[n + 5]])?;
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(out[n + 7].abs() > 0.0) {
        return Err(EvalError::SingularMass { det_m: out[n + 7] });
    }
    let lin: &[f64; N_LINEARIZATION] = out[..n].try_into().expect("A and B come first");
    check_output(lin, &["A, B"; N_LINEARIZATION])?;
    Ok(Linearization::from_array(lin))
}

/// The forward kernel's output, unpacked.
struct Forward {
    qdd: [f64; 3],
    m: [[f64; 3]; 3],
    h: [f64; 3],
    leg_len: [f64; 3],
    det_ja: f64,
    det_m: f64,
}

fn forward_raw(p: &Params, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> [f64; N_FORWARD_OUT] {
    let mut o = [0.0; N_FORWARD_OUT];
    let (pa, mut pre) = (flat_params(p), [0.0; FORWARD_PRE_LEN]);
    forward_prepare_kernel(&pa, &mut pre);
    forward_hoisted(&pa, &pre, q, qd, force, &mut o);
    o
}

fn unpack_forward(o: &[f64; N_FORWARD_OUT]) -> Forward {
    let k = ForwardKernelOutput::from_array(o);
    Forward { qdd: k.out.qdd, m: k.out.mass_matrix, h: k.out.bias, leg_len: k.leg_len, det_ja: k.det_ja, det_m: k.det_m }
}

/// The checks of `mass_and_bias`, in the reference's order.
fn check_mass_and_bias(ws: &Workspace, q: &[f64; 3], qd: &[f64; 3], f: &Forward) -> Result<(), EvalError> {
    check_finite(q, &STATE_NAMES[..3])?;
    check_finite(qd, &STATE_NAMES[3..6])?;
    check_pose(ws, q, f.det_ja, &f.leg_len)?;
    check_output(f.m.as_flattened(), &["M"; 9])?;
    check_output(&f.h, &["h"; 3])
}

/// `M(q) = dF/dqdd` and `h(q, qd) = F(qdd = 0)` (MODEL.md section 7).
pub fn mass_and_bias(
    p: &Params,
    q: &[f64; 3],
    qd: &[f64; 3],
) -> Result<([[f64; 3]; 3], [f64; 3]), EvalError> {
    let f = unpack_forward(&forward_raw(p, q, qd, &[0.0; 3]));
    check_mass_and_bias(p.workspace(), q, qd, &f)?;
    Ok((f.m, f.h))
}

/// Forward dynamics: `qdd = M^-1 (F - h)` for the actuator forces `force`.
pub fn forward_dynamics(
    p: &Params,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
) -> Result<ForwardOutput, EvalError> {
    let o = forward_raw(p, q, qd, force);
    check_forward(p.workspace(), q, qd, force, &o)
}

/// [`forward_dynamics`] on the flat parameter layout (`Params::to_array`), for the batch
/// functions (the parameter-hoisted kernel). `p` must be the flat form of a validated
/// parameter set.
pub fn forward_flat(p: &Flat, q: &[f64; 3], qd: &[f64; 3], force: &[f64; 3]) -> Result<ForwardOutput, EvalError> {
    let mut o = [0.0; N_FORWARD_OUT];
    forward_hoisted(&p.params, &p.pre.forward, q, qd, force, &mut o);
    check_forward(&p.workspace, q, qd, force, &o)
}

/// The checks of [`forward_dynamics`] on its inputs and the kernel's `out[20]`, in the
/// reference's order.
pub(crate) fn check_forward(
    ws: &Workspace,
    q: &[f64; 3],
    qd: &[f64; 3],
    force: &[f64; 3],
    o: &[f64; N_FORWARD_OUT],
) -> Result<ForwardOutput, EvalError> {
    let f = unpack_forward(o);
    check_finite(force, &FORCE_NAMES)?;
    check_mass_and_bias(ws, q, qd, &f)?;
    // Written so that a NaN determinant is singular too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(f.det_m.abs() > 0.0) {
        return Err(EvalError::SingularMass { det_m: f.det_m });
    }
    check_output(&f.qdd, &STATE_NAMES[6..9])?;
    Ok(ForwardOutput {
        qdd: f.qdd,
        mass_matrix: f.m,
        bias: f.h,
    })
}

