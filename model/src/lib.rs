//! The data of the 3-RPS model of MODEL.md: validated robot parameters, motion states,
//! the outputs every engine produces, and the errors they report.
//!
//! This crate computes no dynamics. It is shared by the reference solver, the symbolic
//! generator, the generated kernels, the C ABI and the FMUs, so that all of them read the
//! same parameter files, agree on one flat parameter layout and apply the same pose checks.
//!
//! # Example
//! ```
//! use rps3_model::{Params, paper_state};
//! let p = Params::paper();
//! assert_eq!(p.get().platform.mass, 1821.55);
//! let s = paper_state(0.0);
//! assert_eq!(s.q, [0.516, 0.0, 0.03]);
//! ```

mod design;
mod layout;
#[cfg(feature = "files")]
pub mod motion;
mod limits;
mod linear;
#[cfg(feature = "files")]
mod load;
mod output;
mod params;
mod registry;
mod state;
#[cfg(feature = "testing")]
pub mod testing;
mod validate;

pub use design::{
    DesignOutput, HydraulicOutput, Hydraulics, Reactions, DESIGN_OUT_NAMES, HYDRAULIC_NAMES, N_DESIGN_OUT, N_HYDRAULIC_OUT,
    N_REACTIONS, REACTION_NAMES,
};
pub use layout::{param_index, N_PARAMS, PARAM_NAMES};
pub use linear::{
    jacobian_names, linearization_names, InverseJacobians, Linearization, N_JACOBIANS, N_LINEARIZATION,
};
pub use limits::{
    home_pose, Bound, Limit, LimitSpec, Limits, PoseKinematics, Workspace, WorkspaceError, DEFAULT_DET_JA_RATIO,
    DEFAULT_HOME, DEFAULT_LEG_LENGTH_FACTORS, LIMIT_NAMES, N_LIMITS,
};
#[cfg(feature = "files")]
pub use load::{Format, LoadError};
pub use output::{
    check_finite, check_output, check_pose, EvalError, ForwardKernelOutput, ForwardOutput, InverseOutput,
    DET_JA_MIN, FORWARD_OUT_NAMES, INVERSE_OUT_NAMES, N_FORWARD_OUT, N_INVERSE_OUT,
};
pub use params::{LegGeometry, LegPart, ParamFile, Params, Platform, PAPER_FLAT, PAPER_LIMITS, PAPER_TOML};
pub use registry::{csv_header, output, outputs_of, DependsOn, Group, OutputDef, OUTPUTS};
pub use state::{paper_state, PaperTrajectory, State, STATE_NAMES};
pub use validate::{symmetric_eigenvalues, ParamError, ParamErrors, GEOMETRY_TOL, SYMMETRY_TOL};
