//! librps3: the 3-RPS inverse and forward dynamics behind a C ABI, for PLC runtimes and
//! legacy C code. The declarations are in `include/rps3.h`, generated from this crate by
//! cbindgen (`cargo xtask codegen`).
//!
//! Contract of every exported function: it runs behind a panic boundary (a panic becomes
//! `RPS3_ERR_INTERNAL`), checks every pointer before doing any work, returns a status code,
//! writes its outputs only on success, and touches no global mutable state, so any number of
//! threads may call it at once. The evaluation functions run the generated kernels
//! (`rps3_generated`) on the flat parameter array and allocate nothing (tests/no_alloc.rs);
//! they refuse every state outside the workspace limits of MODEL.md section 14 carried in the
//! parameter struct (`RPS3_ERR_WORKSPACE`, explained by `rps3_*_explain`). The design outputs
//! of MODEL.md sections 11 and 12: the joint reactions (`rps3_joint_reactions*`, from
//! rps3_generated's design kernel, checked like the inverse dynamics) and the hydraulic
//! quantities (`rps3_hydraulic_quantities*`, `rps3_model::Hydraulics::evaluate`) of the
//! `[hydraulics]` table (`rps3_hydraulics_load`, `rps3_hydraulics_validate`).
//!
//! # Example (from Rust, through the same entry points C uses)
//! ```
//! use rps3::*;
//! let mut p = rps3_params::default();
//! assert_eq!(unsafe { rps3_params_paper(&mut p) }, RPS3_OK);
//! let (q, qd, qdd) = ([0.516, 0.0, 0.03], [0.0, 0.03, 0.0], [0.0, 0.0, -0.03]);
//! let mut f = [0.0; 3];
//! let status = unsafe { rps3_inverse_dynamics(&p, q.as_ptr(), qd.as_ptr(), qdd.as_ptr(), f.as_mut_ptr()) };
//! assert_eq!(status, RPS3_OK);
//! // MODEL.md section 9, t = 0.
//! assert!((f[0] - 8603.855443215).abs() < 1e-6);
//! ```

#![deny(unsafe_op_in_unsafe_fn)]

// The panic boundary catches unwinding panics; with panic = "abort" a bug would abort the host
// process instead of returning RPS3_ERR_INTERNAL, so such a build is refused.
#[cfg(panic = "abort")]
compile_error!("librps3 must be built with panic = \"unwind\": its panic boundary relies on it");

mod abi;
mod api;
mod boundary;
mod check;
mod engine;
mod pkg_config;
mod prepared;
mod status;
mod types;

pub use abi::*;
pub use api::*;
pub use pkg_config::{pkg_config, NATIVE_STATIC_LIBS};
pub use prepared::{rps3_prepared, RPS3_PREPARED_WORDS};
pub use status::*;
pub use types::*;

/// The crate version as a C string, for rps3_version.
const VERSION_C: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
