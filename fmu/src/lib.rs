//! FMI 2.0 FMUs of the 3-RPS robot, each as co-simulation and as Model Exchange:
//! `RPS3InverseDynamics` (motion in, actuator forces, joint reactions and hydraulic quantities
//! out) and `RPS3ForwardDynamics` (forces in, motion out: RK4 inside `fmi2DoStep`, or the
//! continuous states z .. gammad for the importer's integrator).
//!
//! The binary inside both archives is the C FMU runtime (`fmu/c/`: the fmi2* glue, the
//! models, parameter validation, motion files) with the generated C (`generated/c/`: the
//! kernels and the tables of this crate, [`c_tables`]), compiled for linux64, win64 and
//! darwin64 by `cargo xtask dist` and shipped as source in `sources/`. One library serves
//! both models and both interfaces; `fmi2Instantiate` tells the models apart by the GUID, a
//! hash of the model description recorded in the archive's `resources/model.txt` next to the
//! parameters (`resources/params.txt`, read by the runtime; `params.toml`, for people).
//!
//! This crate holds what the runtime is generated from and what packages it: `variables`
//! (the one table of variables, with declared value references), `state_machine` (which call
//! is legal when, for which interface), `description` (XML, GUID, HTML, icon from those
//! tables), [`c_tables`] (the tables as C), `sources` (the shipped C files), `resources`,
//! `package` ([`write_fmu`], [`universal_macho`]), and `fmi2` (the C types, for the tests'
//! importer and the fuzz target). `build.rs` compiles the runtime with the host C compiler
//! for the tests (`RPS3_FMU_C_LIB`).
//!
//! # Example
//! ```
//! use rps3_fmu::{model_description, FmuKind};
//! let xml = model_description(FmuKind::Inverse, &rps3_model::Params::paper());
//! assert!(xml.contains(r#"name="leg[2].platform[1]""#));
//! ```

pub mod c_tables;
mod description;
pub mod fmi2;
mod package;
mod resources;
pub mod sources;
pub mod state_machine;
pub mod variables;

pub use description::{documentation, guid, model_description, model_png, LOG_CATEGORIES};
pub use package::{read_binary, universal_macho, write_fmu, Platform};
pub use resources::{params_txt, EXAMPLE_MOTION, MODEL_FILE, PARAMS_FILE, PARAMS_TXT_FILE};

/// The C FMU runtime as `build.rs` compiled it for this machine (host C compiler, the flags
/// of every build): the library the tests and benchmarks load like an importer. It is absent
/// when the runtime did not compile; [`C_LIBRARY_ERROR`] then holds the compiler's message.
pub const C_LIBRARY: &str = env!("RPS3_FMU_C_LIB");
/// Where `build.rs` keeps the compile error of the runtime, if any.
pub const C_LIBRARY_ERROR: &str = env!("RPS3_FMU_C_LIB_ERROR");

/// The two models the runtime implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmuKind {
    Inverse,
    Forward,
}

impl FmuKind {
    pub const ALL: [FmuKind; 2] = [FmuKind::Inverse, FmuKind::Forward];
}
