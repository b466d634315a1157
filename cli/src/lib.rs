//! The library behind the `rpsgen` command (also used by the fuzz targets and tests).

pub mod emit;
pub mod input;
pub mod linearize;
pub use rps3_model::motion;
pub mod plot;
pub mod report;
pub mod solve;
pub mod spline;
pub mod trajectory;
