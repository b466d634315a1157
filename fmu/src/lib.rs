//! FMI 2.0 FMUs of the 3-RPS robot, each as co-simulation and as Model Exchange:
//! `RPS3InverseDynamics` (motion in, actuator forces, joint reactions and hydraulic quantities
//! out) and `RPS3ForwardDynamics` (forces in, motion out: RK4 inside `fmi2DoStep`, or the
//! continuous states z .. gammad for the importer's integrator).
//!
//! One shared library (this crate's cdylib) serves both models and both interfaces;
//! `fmi2Instantiate` tells the models apart by the GUID, which is a hash of the model
//! description (recorded in the archive's `resources/model.txt`, next to the parameters in
//! `resources/params.toml`), and the interface by `fmuType`. The rlib side offers the
//! packager: [`write_fmu`] builds an archive around the shared library.
//!
//! Code map: `fmi2` (the C types), `variables` (the one table of variables), `description`
//! (XML, GUID, HTML from that table), `model` (the kernels' calls, RK4, motion files),
//! `derivatives` (the exact Jacobian columns of `fmi2GetDirectionalDerivative`), `instance`
//! (values and operations), `state_machine` (which call is legal when, for which interface),
//! `logging`, `snapshot` (FMU states), `exports` (the 44 `extern "C"` functions), `resources`,
//! `package`.
//!
//! # Example
//! ```
//! use rps3_fmu::{model_description, FmuKind};
//! let xml = model_description(FmuKind::Inverse, &rps3_model::Params::paper());
//! assert!(xml.contains(r#"name="leg[2].platform[1]""#));
//! ```

mod derivatives;
mod description;
pub mod exports;
pub mod fmi2;
mod instance;
mod logging;
mod model;
mod package;
mod resources;
mod snapshot;
pub mod c_tables;
pub mod sources;
pub mod state_machine;
pub mod variables;

pub use description::{documentation, guid, model_description, model_png, LOG_CATEGORIES};
pub use package::{read_binary, universal_macho, write_fmu, Platform};
pub use resources::{params_txt, EXAMPLE_MOTION, MODEL_FILE, PARAMS_FILE, PARAMS_TXT_FILE};

/// The two models the shared library implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmuKind {
    Inverse,
    Forward,
}

impl FmuKind {
    pub const ALL: [FmuKind; 2] = [FmuKind::Inverse, FmuKind::Forward];
}
